//! What a sweep's records become: the crash-safe results store ([`store`]), the branches
//! tracked across the grid ([`tracked`]), the zero-damping crossings ([`boundaries`]) and their
//! bisection refinement ([`refine`], which evaluates points again through the engine), what is
//! charted and how ([`chart_data`], [`charts`]) and the report page ([`report`]).

pub mod boundaries;
pub mod chart_data;
pub mod charts;
pub mod refine;
pub mod report;
pub mod store;
pub mod tracked;
