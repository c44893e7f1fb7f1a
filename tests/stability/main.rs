//! The stability layer (`tiltsweep::stability`): monodromy integrators, Floquet modes,
//! multi-blade coordinates and mode tracking, on test systems with known answers.

#[path = "../support/mod.rs"]
mod support;

mod floquet;
mod mbc;
mod monodromy;
mod tracking;
