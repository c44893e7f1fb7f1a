//! What a sweep is made of, before anything runs: the sweep file ([`spec`]) and its chart
//! choices ([`chart_units`]), the key paths into
//! aircraft documents ([`keypath`]), the grid and its lines ([`grid`]), the thrust demanded in
//! physical units ([`thrust_schedule`]) and the stable hash that identifies a resolved sweep
//! ([`hash`]).

pub mod chart_units;
pub mod grid;
pub mod hash;
pub mod keypath;
pub mod spec;
pub mod thrust_schedule;
