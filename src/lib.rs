//! # tiltsweep
//!
//! Aeroelastic stability of tiltrotor aircraft in conversion flight: a rotor on a rigid tilting
//! pylon at the tip of an elastic wing, trimmed, linearized about its periodic orbit and analysed
//! by Floquet theory, swept over grids of pylon tilt and flight speed.
//!
//! Modules are layers: each imports only those below it, and none imports back up
//! (`tests/architecture` checks this table and that no files form an import cycle). Lowest
//! first:
//!
//! | module | content | imports |
//! |---|---|---|
//! | [`stability`] | multi-blade coordinates, monodromy, Floquet theory, eigen-analysis, mode tracking, row-major grid indices, test systems | (leaf) |
//! | [`plot`] | SVG charts: line charts, stacked frequency and damping panels, heat maps with contours | (leaf) |
//! | [`model`] | aircraft and airfoil input, state layout, kinematics, loads, inflow: the residual | `stability` (multi-blade coordinates: `stability::mbc`) |
//! | [`analysis`] | trim, time simulation, linearization, point analysis and mode labels, vacuum modes, wing-mode calibration | `model`, `stability` |
//! | [`sweep`] | `input` (sweep file, key paths, grid, thrust schedules, chart units, sweep hash), `running` (parallel engine, point evaluator, point records), `results` (store, tracked sweeps, boundaries and their refinement, sweep charts, report) and the study pipeline every job runs through (`study`) | `model`, `analysis`, `stability`, `plot` |
//! | [`fit`] | the inverse search: the fit file, each target's small sweep through `sweep::study`, the Nelder-Mead starts, the fitted aircraft | `model`, `sweep`, `plot` |
//! | [`tui`] | the terminal workstation (ratatui): model, update, pure view, worker bridge | `model`, `stability`, `sweep` |
//! | [`cli`] | the command line: one file per command, each with an `exec` | `model`, `analysis`, `sweep`, `fit`, `plot`, `tui` (`stability` through `analysis` and `sweep`) |
//!
//! The reference paper is "Aeroelastic modelling and stability analysis of tiltrotor aircraft
//! in conversion flight"; equation numbers in doc comments refer to it.
#![deny(missing_docs)]

pub mod analysis;
pub mod cli;
pub mod fit;
pub mod model;
pub mod plot;
pub mod stability;
pub mod sweep;
pub mod tui;
