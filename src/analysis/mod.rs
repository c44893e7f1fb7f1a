//! Trim, time simulation and linearization about the periodic trim orbit.

pub mod calibration;
pub mod linearize;
pub mod modes;
pub mod simulate;
pub mod trim;
pub mod vacuum_modes;
