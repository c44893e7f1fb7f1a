//! What a sweep leaves: the point records ([`record`]) in the crash-safe results store
//! ([`store`]), the branches tracked across the grid ([`tracked`]), the zero-damping crossings
//! ([`boundaries`]), what is charted and how ([`chart_data`], [`charts`]) and the report page
//! ([`report`]).

pub mod boundaries;
pub mod chart_data;
pub mod charts;
pub mod record;
pub mod report;
pub mod store;
pub mod tracked;
