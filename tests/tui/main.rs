//! The terminal workstation (`tiltsweep::tui`): screens as snapshots of the test backend, and
//! the real binary driven in tmux.

#[path = "../support/mod.rs"]
mod support;

mod overrides;
mod save;
mod snapshots;
mod tmux;
