//! # tiltsweep
//!
//! Aeroelastic stability of tiltrotor aircraft in conversion flight: a rotor on a rigid tilting
//! pylon at the tip of an elastic wing, trimmed, linearized about its periodic orbit and analysed
//! by Floquet theory, swept over grids of pylon tilt and flight speed.
//!
//! Modules follow the data's path and depend only downward:
//!
//! | module | content |
//! |---|---|
//! | [`model`] | aircraft and airfoil input, state layout, kinematics, loads, inflow: the residual |
//! | [`analysis`] | trim, time simulation, linearization |
//! | [`stability`] | multi-blade coordinates, Floquet theory, eigen-analysis, test systems |
//! | [`sweep`] | sweep file, grid, parallel engine, mode tracking, boundaries, results store |
//! | [`plot`] | SVG charts: line charts, stacked frequency and damping panels, heat maps with contours |
//! | [`tui`] | the terminal workstation (ratatui): model, update, pure view, worker bridge |
//! | [`cli`] | the command line: one thin function per command |
//!
//! The reference paper is "Aeroelastic modelling and stability analysis of tiltrotor aircraft
//! in conversion flight"; equation numbers in doc comments refer to it.
#![deny(missing_docs)]

pub mod analysis;
pub mod cli;
pub mod model;
pub mod plot;
pub mod stability;
pub mod sweep;
pub mod tui;
