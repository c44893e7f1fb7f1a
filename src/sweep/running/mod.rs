//! Running a sweep's points: the parallel engine ([`engine`]) over the model's point evaluator
//! ([`evaluator`]) and the bisection refinement of zero-damping crossings ([`refine`]).

pub mod engine;
pub mod evaluator;
pub mod refine;
