//! The sections' apparent mass (paper eq. 14, `unsteady_terms = true`) against closed forms.
//!
//! The non-circulatory normal force of a thin section is `-m_a dV_n/dt` with
//! `m_a = rho pi c^2 / 4` and `dV_n/dt` the rate of the section's normal velocity through the
//! air seen in the blade frame (Kirchhoff's added-mass force of a body in potential flow). A
//! coned blade turning steadily in still air at zero pitch keeps `V_n = 0`, so:
//! 1. it feels no apparent-mass force: the collective flap stiffness in hover at zero pitch and
//!    inflow is `K_beta + I_b Omega^2` with the unsteady terms on as with them off (the
//!    inertial acceleration's normal component, `Omega^2 s sin(beta) cos(beta)`, is the frame's
//!    turning of a constant `V_n`, not a rate of it);
//! 2. a flap acceleration does: the flap row's acceleration coefficient is
//!    `I_b + m_a int_{r_0}^{R} s^2 ds` (hinge at the shaft, sections from the root cutout).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::linear::jacobians_at_rest;
use crate::support::rotor::model_of;
use crate::support::rotor::uniform_blade::{
    self, CHORD, DENSITY, MASS_PER_LENGTH, OMEGA, RADIUS, ROOT_CUTOUT,
};
use std::f64::consts::PI;
use tiltsweep::model::system::{Controls, FlightCondition, Model};
use tiltsweep::stability::mbc::MbcHarmonic;

const FLAP_SPRING: f64 = 20_000.0;

fn rotor(unsteady: bool) -> Model {
    model_of(&uniform_blade::text(3, unsteady, Some(FLAP_SPRING), ""))
}

/// The collective flap row's stiffness (N m/rad) and acceleration coefficient (kg m^2) at
/// rest in hover, zero pitch.
fn collective_flap_row(model: &Model) -> (f64, f64) {
    let cond = FlightCondition::steady(0.0, 0.0);
    let controls = Controls {
        collective: 0.0,
        cyclic_cos: 0.0,
        cyclic_sin: 0.0,
        ..Default::default()
    };
    let jac = jacobians_at_rest(model, &cond, &controls, 0.3, false);
    let n2 = model.layout.n_second();
    let i = model.layout.flap_index(MbcHarmonic::Collective).unwrap();
    let i_b = model.rotor.flap_inertia;
    // Rows are scaled by 1 / (I_b Omega^2); the acceleration state is d^2/dpsi^2.
    (
        jac.d_state[(n2 + i, i)] * i_b * OMEGA * OMEGA,
        jac.d_rate[(n2 + i, n2 + i)] * i_b,
    )
}

#[test]
fn a_coned_blade_turning_steadily_feels_no_apparent_mass_force() {
    let i_b = MASS_PER_LENGTH * RADIUS.powi(3) / 3.0;
    let want = FLAP_SPRING + i_b * OMEGA * OMEGA;
    for unsteady in [false, true] {
        let (stiffness, _) = collective_flap_row(&rotor(unsteady));
        let e = (stiffness - want).abs() / want;
        println!("unsteady {unsteady}: K_beta0 {stiffness:.6} against {want} ({e:.2e})");
        assert!(e < 1e-12, "unsteady {unsteady}: {stiffness} against {want}");
    }
}

#[test]
fn a_flap_acceleration_carries_the_sections_apparent_mass() {
    let i_b = MASS_PER_LENGTH * RADIUS.powi(3) / 3.0;
    let r0 = ROOT_CUTOUT * RADIUS;
    let added = DENSITY * PI * CHORD * CHORD / 4.0 * (RADIUS.powi(3) - r0.powi(3)) / 3.0;
    for (unsteady, want) in [(false, i_b), (true, i_b + added)] {
        let (_, inertia) = collective_flap_row(&rotor(unsteady));
        let e = (inertia - want).abs() / want;
        println!(
            "unsteady {unsteady}: flap acceleration coefficient {inertia:.9} against {want:.9}"
        );
        assert!(e < 1e-12, "unsteady {unsteady}: {inertia} against {want}");
    }
}
