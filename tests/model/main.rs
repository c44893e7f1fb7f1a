//! The model layer on its own (`tiltsweep::model`): airfoil tables and the synthetic airfoil,
//! momentum and Peters-He inflow with wake bending, the wing (beam, modal, aerodynamics, input),
//! and the input parsers fuzzed.

#[path = "../support/mod.rs"]
mod support;

mod airfoil_c81;
mod airfoil_synthetic;
mod blade_distribution;
mod fuzz_inputs;
mod inflow_momentum;
mod inflow_peters_he;
mod inflow_wake_bending;
mod rotor_gimbal;
mod wing_aero;
mod wing_beam;
mod wing_hub_modes;
mod wing_modal;
mod wing_spec;
