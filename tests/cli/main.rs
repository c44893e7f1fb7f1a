//! The `tiltsweep` binary as a user runs it: commands, exit codes and messages, `convert`,
//! `check` of C81 tables, a SIGKILLed and resumed `run`, and a Slurm array on a single-node
//! cluster (skipped when Slurm is not installed).

#[path = "../support/mod.rs"]
mod support;

mod check_c81;
mod commands;
mod convert;
mod modes_overrides;
mod run_kill_resume;
mod slurm_cluster;
