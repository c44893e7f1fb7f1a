//! The aeroelastic model: aircraft and airfoil input, state layout, kinematics, loads, inflow.

pub mod inflow;
pub mod input;
pub mod scalar;
