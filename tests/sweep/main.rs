//! The sweep layer (`tiltsweep::sweep`): sweep files, the parallel engine, the crash-safe store,
//! stability boundaries and their refinement, mostly with the synthetic evaluator of
//! `support::synthetic`.

#[path = "../support/mod.rs"]
mod support;

mod boundaries;
mod charts;
mod engine;
mod files;
mod fuzz_inputs;
mod refine;
mod spec;
mod store;
mod thrust_schedule;
