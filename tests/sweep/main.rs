//! The sweep layer (`tiltsweep::sweep`): sweep files, the parallel engine, the crash-safe store,
//! stability boundaries and their refinement, mostly with the synthetic evaluator of
//! `support::synthetic`; the fit's targets, bounds and fitted aircraft file.

#[path = "../support/mod.rs"]
mod support;

mod boundaries;
mod charts;
mod engine;
mod files;
mod fit_targets;
mod fuzz_inputs;
mod refine;
mod spec;
mod store;
mod thrust_schedule;
