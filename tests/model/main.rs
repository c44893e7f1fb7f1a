//! The model layer on its own (`tiltsweep::model`): airfoil tables and the synthetic airfoil,
//! momentum and Peters-He inflow with wake bending, the wing (beam, modal, aerodynamics, input).

#[path = "../support/mod.rs"]
mod support;

mod airfoil_c81;
mod airfoil_synthetic;
mod inflow_momentum;
mod inflow_peters_he;
mod inflow_wake_bending;
mod wing_aero;
mod wing_beam;
mod wing_modal;
mod wing_spec;
