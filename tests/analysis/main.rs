//! The coupled system through `tiltsweep::analysis`: trim, Jacobians, time simulation and point
//! Floquet analysis of rotors, pylons, wings and inflow against closed forms.

#[path = "../support/mod.rs"]
mod support;

mod calibration;
mod floquet_frequency;
mod floquet_resolution;
mod floquet_steps;
mod inflow_coupled;
mod model_floquet;
mod model_jacobian_time;
mod model_rotor;
mod model_whirl;
mod model_wing;
mod rotor_drive_train;
mod rotor_elastic_coupling;
mod rotor_gimbal_flexure;
mod rotor_gimbal_model;
mod rotor_hover;
mod rotor_pitch_dynamics;
mod rotor_pitch_horn;
mod section_apparent_mass;
mod trim_agreement;
mod vacuum_modes;
