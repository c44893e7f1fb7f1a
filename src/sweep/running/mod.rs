//! Running a sweep's points: the parallel engine ([`engine`]) over the model's point evaluator
//! ([`evaluator`]), and what each point leaves: its record ([`record`]).

pub mod engine;
pub mod evaluator;
pub mod record;
