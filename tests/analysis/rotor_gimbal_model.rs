//! The gimballed hub in the residual against closed forms: in vacuum the coning mode sits at
//! `nu_0 = sqrt(1 + K_0 / (I_b Omega^2))` and the gimbal's cyclic modes at
//! `nu_g = sqrt(1 + K_g / ((N_b / 2) I_b Omega^2))`, seen in the fixed frame at `nu_g +- 1`;
//! in hover with aerodynamics each family has the Lock damping `gamma / 8` and its own
//! pitch-flap stiffness `gamma K_p / 8` (delta-3 of the gimbal on the cyclic coordinates, the
//! coning coupling on `beta_0`).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::linear::{eigenvalue_pairs, state_matrix_at_rest};
use crate::support::rotor::{
    MASSLESS_PYLON, XV15_FLAP_INERTIA_KG_M2 as FLAP_INERTIA, XV15_ROTOR_SPEED_RAD_S as OMEGA,
    after_pylon, model_of, xv15_rotor_head,
};
use tiltsweep::model::gimbal::{coning_frequency_per_rev, gimbal_frequency_per_rev};
use tiltsweep::model::system::{Controls, FlightCondition, Model};

fn gimballed(density: f64, blades: usize, k_g: f64, k_0: f64, kp_g: f64, kp_0: f64) -> Model {
    let text = format!(
        r#"{}
hub = "gimballed"
gimbal_spring_n_m_per_rad = {k_g}
flap_spring_n_m_per_rad = {k_0}
pitch_flap_coupling = {kp_g}
coning_pitch_flap_coupling = {kp_0}
airfoil = {{ model = "analytic", lift_slope_per_rad = 5.7, drag_coefficient = 0.0 }}
unsteady_terms = false
{MASSLESS_PYLON}
{}"#,
        xv15_rotor_head(blades),
        after_pylon(density, 340.0, false, false)
    );
    model_of(&text)
}

fn hover_eigenvalues(model: &Model) -> Vec<(f64, f64)> {
    let cond = FlightCondition::steady(0.0, 0.0);
    eigenvalue_pairs(&state_matrix_at_rest(
        model,
        &cond,
        &Controls::default(),
        0.4,
    ))
}

fn assert_same_set(got: &[(f64, f64)], expected: &[(f64, f64)], tol: f64, what: &str) {
    assert_eq!(got.len(), expected.len(), "{what}: {got:?} vs {expected:?}");
    for e in expected {
        assert!(
            got.iter()
                .any(|g| (g.0 - e.0).abs() < tol && (g.1 - e.1).abs() < tol),
            "{what}: expected {e:?} missing from {got:?}"
        );
    }
    for g in got {
        assert!(
            expected
                .iter()
                .any(|e| (g.0 - e.0).abs() < tol && (g.1 - e.1).abs() < tol),
            "{what}: eigenvalue {g:?} not expected in {expected:?}"
        );
    }
}

/// Roots (per rev, MBC frame) of a collective family at `re +- i im0` and a cyclic family whose
/// rotating roots are `re +- i img`, seen at `+-(img + 1)` and `+-(img - 1)`.
fn roots(re: f64, im0: f64, img: f64) -> Vec<(f64, f64)> {
    vec![
        (re, im0),
        (re, -im0),
        (re, img + 1.0),
        (re, -img - 1.0),
        (re, img - 1.0),
        (re, 1.0 - img),
    ]
}

#[test]
fn vacuum_gimbal_and_coning_frequencies() {
    let k_g = 12_587.0 * 1.355_817_948_331_4;
    let k_0 = 4.2e5;
    let model = gimballed(1e-9, 3, k_g, k_0, -0.27, -0.1);
    let nu_g = gimbal_frequency_per_rev(k_g, 3, FLAP_INERTIA, OMEGA);
    let nu_0 = coning_frequency_per_rev(k_0, FLAP_INERTIA, OMEGA);
    println!("vacuum: nu_g = {nu_g:.5}, nu_0 = {nu_0:.5}");
    assert!((nu_g - 1.018).abs() < 5e-4);
    assert_same_set(
        &hover_eigenvalues(&model),
        &roots(0.0, nu_0, nu_g),
        1e-7,
        "vacuum",
    );
}

#[test]
fn hover_lock_damping_and_pitch_flap_stiffness_per_family() {
    let (k_g, k_0, kp_g, kp_0) = (3.0e4, 2.5e5, -0.2679, 0.15);
    let model = gimballed(1.225, 3, k_g, k_0, kp_g, kp_0);
    let gamma = model.rotor.lock_number;
    let c = gamma / 8.0;
    let nu_g2 = gimbal_frequency_per_rev(k_g, 3, FLAP_INERTIA, OMEGA).powi(2) + gamma * kp_g / 8.0;
    let nu_02 = coning_frequency_per_rev(k_0, FLAP_INERTIA, OMEGA).powi(2) + gamma * kp_0 / 8.0;
    let expected = roots(
        -c / 2.0,
        (nu_02 - c * c / 4.0).sqrt(),
        (nu_g2 - c * c / 4.0).sqrt(),
    );
    assert_same_set(&hover_eigenvalues(&model), &expected, 1e-10, "hover");
}

#[test]
fn four_blades_add_the_differential_coordinate_with_the_bending_spring() {
    let (k_g, k_0) = (2.0e4, 3.0e5);
    let model = gimballed(1e-9, 4, k_g, k_0, 0.0, 0.0);
    let nu_g = gimbal_frequency_per_rev(k_g, 4, FLAP_INERTIA, OMEGA);
    let nu_0 = coning_frequency_per_rev(k_0, FLAP_INERTIA, OMEGA);
    let mut expected = roots(0.0, nu_0, nu_g);
    // beta_d: the reactionless mode bends the blades like coning.
    expected.push((0.0, nu_0));
    expected.push((0.0, -nu_0));
    assert_same_set(&hover_eigenvalues(&model), &expected, 1e-7, "4 blades");
}
