//! The aeroelastic model: aircraft and airfoil input, state layout, kinematics, loads, inflow.
//!
//! [`system::Model::residual`] is the one residual `G(x, x', psi) = 0` used by time
//! simulation, trim and linearization.

pub mod aircraft;
pub mod airfoil;
pub mod blade;
pub mod dense;
pub mod gimbal;
pub mod inflow;
pub mod input;
pub mod kinematics;
pub mod layout;
pub mod multidual;
pub mod piecewise;
pub mod pitch_horn;
pub mod plausibility;
pub mod quadrature;
pub mod scalar;
pub mod system;
pub mod units;
pub mod wing;
