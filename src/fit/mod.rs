//! The inverse search (`tiltsweep fit`): aircraft keys varied within bounds until targets
//! stated in the words of a stability study are met (a named mode's zero-damping crossing
//! along a grid line, a mode's damping, damping ratio or frequency at a flight condition, a
//! frequency ordering).
//!
//! The parts: [`spec`] reads and validates the fit file and forms each target's small sweep;
//! [`target`] measures a target on a candidate by running that sweep through the sweep engine
//! and the mode tracker, so names and crossings are those `tiltsweep run` reports; [`search`]
//! runs several Nelder-Mead starts (argmin) in parallel with an append-only evaluation log
//! that `--resume` replays; [`outputs`] writes the fitted aircraft file, `fit.json`, the
//! convergence chart and the sweep files that redraw the targets. docs/fit.md describes the
//! file format and the method.

pub mod outputs;
pub mod search;
pub mod spec;
pub mod target;

pub use search::{EvaluationLog, FitProgress, FitResult, run_fit};
pub use spec::FitSpec;
