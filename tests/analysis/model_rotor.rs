//! Rotor checks of the model against closed forms (MODEL.md section 6, rotor): rotating flap and
//! lag frequencies from hinge offsets and springs (in vacuum, and flap with aerodynamics), the
//! fixed-frame frequencies omega +- Omega of the cyclic modes by Floquet with frequency
//! resolution, and the flapping response phase to cyclic pitch in hover.
//!
//! Hover thrust against blade-element momentum is `tests/analysis/rotor_hover.rs`; momentum inflow is
//! `tests/model/inflow_momentum.rs`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::linear::{eigenvalue_pairs, fixed_steps, jacobians_at_rest};
use crate::support::rotor::{
    FLAP_INERTIA_KG_M2 as FLAP_INERTIA, ROTOR_SPEED_RAD_S as OMEGA, TestRotor,
};
use faer::Mat;
use tiltsweep::analysis::linearize::{PointJacobians, state_matrix};
use tiltsweep::model::system::{Controls, FlightCondition, Model};
use tiltsweep::stability::mbc::MbcHarmonic;
use tiltsweep::stability::{
    ConstantSystem, FloquetOptions, FloquetWorkspace, Integrator, MonodromyWorkspace, analyze,
};

/// An isolated rotor on a rigid hub in hover: uniform blade outboard of the hinges (both at
/// `hinge_offset`), aerodynamic blade from the hinge, no twist, no drag, quasi-steady.
fn rotor(density: f64, hinge_offset: f64, lag: bool, extra: &str) -> Model {
    TestRotor {
        rotor: &format!(
            "flap_hinge_offset = {hinge_offset}\nlag_hinge_offset = {hinge_offset}\nroot_cutout = {hinge_offset}\n{extra}"
        ),
        density_kg_m3: density,
        lag,
        ..TestRotor::default()
    }
    .model()
}

/// Jacobians at the hover equilibrium x = 0 with zero controls and zero inflow.
fn hover_jacobians(model: &Model) -> PointJacobians {
    let jac = jacobians_at_rest(
        model,
        &FlightCondition::steady(0.0, 0.0),
        &Controls::default(),
        0.4,
        true,
    );
    // x = 0 is an equilibrium: zero controls, zero inflow, no spring preload.
    assert!(jac.residual.iter().all(|r| r.abs() < 1e-15));
    jac
}

/// Every eigenvalue is one of `expected` (re, im), and every expected one is present.
fn assert_same_set(got: &[(f64, f64)], expected: &[(f64, f64)], tol: f64, what: &str) {
    for g in got {
        assert!(
            expected
                .iter()
                .any(|e| (g.0 - e.0).abs() < tol && (g.1 - e.1).abs() < tol),
            "{what}: eigenvalue {g:?} not in {expected:?}"
        );
    }
    for e in expected {
        assert!(
            got.iter()
                .any(|g| (g.0 - e.0).abs() < tol && (g.1 - e.1).abs() < tol),
            "{what}: expected {e:?} missing from {got:?}"
        );
    }
}

/// The rotating roots `re +- i im` of one blade mode seen in the MBC (fixed) frame: collective
/// at +-im, cyclic at +-(im + 1) and +-(im - 1) (3 blades: no differential coordinate).
fn mbc_roots(re: f64, im: f64) -> Vec<(f64, f64)> {
    let mut v = Vec::new();
    for shift in [0.0, 1.0, -1.0] {
        v.push((re, im + shift));
        v.push((re, -im - shift));
    }
    v
}

/// Closed forms for a uniform blade from the hinge (offset e R) to the tip:
/// I = m L^3 / 3, S = m L^2 / 2, L = R (1 - e); centrifugal stiffness of the lag hinge
/// e R S / I = 3 e / (2 (1 - e)) per rev^2, of the flap hinge 1 + 3 e / (2 (1 - e)).
/// nu_beta^2 = 1 + 3e/(2(1-e)) + K_beta / (I Omega^2), nu_xi^2 = 3e/(2(1-e)) + K_xi / (I Omega^2);
/// the lag damper C_xi gives the rotating roots -c/2 +- i sqrt(nu_xi^2 - c^2/4),
/// c = C_xi / (I Omega). In vacuum flap and lag decouple at beta = xi = 0 (the Coriolis coupling
/// is proportional to the coning).
#[test]
fn vacuum_flap_and_lag_frequencies_match_hinge_offset_closed_forms() {
    for (e, k_beta, k_xi, c_xi) in [
        (0.0, 0.0, 2.0e5, 0.0),
        (0.05, 0.0, 5.7e5, 370.0),
        (0.08, 1.5e5, 1.0e5, 900.0),
    ] {
        let extra = format!(
            "flap_spring_n_m_per_rad = {k_beta}\nlag_spring_n_m_per_rad = {k_xi}\nlag_damper_n_m_s_per_rad = {c_xi}"
        );
        // Density 1e-9 kg/m^3: aerodynamic terms ~ gamma ~ 3e-9 per rev, far below the tolerance.
        let model = rotor(1e-9, e, true, &extra);
        assert!((model.rotor.flap_inertia - FLAP_INERTIA).abs() < 1e-9);
        let a = state_matrix(&hover_jacobians(&model)).unwrap();
        let i_omega2 = FLAP_INERTIA * OMEGA * OMEGA;
        let offset_term = 1.5 * e / (1.0 - e);
        let nu_beta = (1.0 + offset_term + k_beta / i_omega2).sqrt();
        let nu_xi2 = offset_term + k_xi / i_omega2;
        let c = c_xi / (FLAP_INERTIA * OMEGA);
        let lag_im = (nu_xi2 - c * c / 4.0).sqrt();
        let mut expected = mbc_roots(0.0, nu_beta);
        expected.extend(mbc_roots(-c / 2.0, lag_im));
        // Round-off of the exact kinematics plus the 1e-9 aerodynamic terms.
        assert_same_set(
            &eigenvalue_pairs(&a),
            &expected,
            1e-7,
            &format!("e = {e}, K_beta = {k_beta}, K_xi = {k_xi}"),
        );
    }
}

/// Hover flap with aerodynamics, hinge offset e = root cut-out, spring K_beta, zero pitch and
/// inflow: beta'' + C beta' + nu^2 beta = 0 with C = (gamma/2) int_e^1 r (r - e)^2 dr
/// = (gamma/2) ((1-e)^4/4 + e (1-e)^3/3) (lift ~ u_T u_P = r (r - e) beta', arm r - e): rotating
/// roots -C/2 +- i sqrt(nu^2 - C^2/4). Gauss-Legendre integrates the polynomial exactly: round-off.
#[test]
fn hover_flap_frequency_and_damping_with_aerodynamics() {
    for (e, k_beta) in [(0.0, 0.0), (0.06, 0.0), (0.04, 2.0e5)] {
        let model = rotor(
            1.2586,
            e,
            false,
            &format!("flap_spring_n_m_per_rad = {k_beta}"),
        );
        let gamma = model.rotor.lock_number;
        let a = state_matrix(&hover_jacobians(&model)).unwrap();
        let nu2 = 1.0 + 1.5 * e / (1.0 - e) + k_beta / (FLAP_INERTIA * OMEGA * OMEGA);
        let c = gamma / 2.0 * ((1.0 - e).powi(4) / 4.0 + e * (1.0 - e).powi(3) / 3.0);
        let expected = mbc_roots(-c / 2.0, (nu2 - c * c / 4.0).sqrt());
        assert_same_set(&eigenvalue_pairs(&a), &expected, 1e-10, &format!("e = {e}"));
    }
}

/// Floquet analysis of the MBC hover system (period 2 pi / 3) must resolve the fixed-frame
/// frequencies: flap nu_beta, nu_beta + 1 (progressing), |nu_beta - 1| (regressing), lag
/// likewise. With nu_xi = 1.35 the progressing lag mode is at 2.35/rev, beyond the principal
/// range +-1.5/rev of the 3/rev period: only the eigenvector's harmonic content places it.
/// Magnus 6 on a constant system is exact to round-off.
#[test]
fn floquet_resolves_fixed_frame_frequencies_of_the_cyclic_modes() {
    let e = 0.05;
    let i_omega2 = FLAP_INERTIA * OMEGA * OMEGA;
    let offset_term = 1.5 * e / (1.0 - e);
    let k_xi = (1.35f64.powi(2) - offset_term) * i_omega2;
    let model = rotor(1.2586, e, true, &format!("lag_spring_n_m_per_rad = {k_xi}"));
    let a = state_matrix(&hover_jacobians(&model)).unwrap();
    let system = ConstantSystem::new(a.as_ref(), model.period()).unwrap();
    let n = model.n_states();
    let mut mono = MonodromyWorkspace::new(n);
    let mut ws = FloquetWorkspace::new(n);
    let result = analyze(
        &system,
        &fixed_steps(Integrator::Magnus6, 48, true),
        &FloquetOptions::azimuth(OMEGA),
        &mut mono,
        &mut ws,
    )
    .unwrap();
    // Rotating flap root with aerodynamics (previous test's closed form).
    let gamma = model.rotor.lock_number;
    let c = gamma / 2.0 * ((1.0 - e).powi(4) / 4.0 + e * (1.0 - e).powi(3) / 3.0);
    let flap_im = (1.0 + offset_term - c * c / 4.0).sqrt();
    let lag_im = 1.35;
    let expected = [
        flap_im,
        flap_im + 1.0,
        (flap_im - 1.0).abs(),
        lag_im,
        lag_im + 1.0,
        lag_im - 1.0,
    ];
    let got: Vec<f64> = result.modes.iter().map(|m| m.frequency_per_rev).collect();
    assert_eq!(got.len(), 6, "six oscillatory modes: {got:?}");
    for f in expected {
        assert!(
            got.iter().any(|g| (g - f).abs() < 1e-9),
            "frequency {f}/rev not resolved: {got:?}"
        );
    }
    let progressing_lag = result
        .modes
        .iter()
        .find(|m| (m.frequency_per_rev - 2.35).abs() < 1e-9)
        .unwrap();
    assert!((progressing_lag.frequency_hz - 2.35 * OMEGA / std::f64::consts::TAU).abs() < 1e-8);
}

/// Hover, centrally hinged blade without spring (nu = 1), zero inflow: the blade is a resonant
/// oscillator forced by cyclic pitch, beta'' + C beta' + beta = C theta with the same integral
/// C = (gamma/2) int r^3 dr for damping and forcing (lift ~ u_T (theta u_T - u_P), u_T = r), so
/// the steady response lags the pitch by exactly 90 deg with unit gain:
/// beta_1c = -theta_1s, beta_1s = theta_1c. Linear steady response x = -(dG/dx)^-1 (dG/du) u
/// of the MBC system (constant in hover); exact up to round-off.
#[test]
fn flapping_responds_ninety_degrees_after_cyclic_pitch() {
    for cutout in [0.0, 0.15] {
        let model = rotor_with_cutout(cutout);
        let jac = hover_jacobians(&model);
        let ic = model.layout.flap_index(MbcHarmonic::Cos(1)).unwrap();
        let is = model.layout.flap_index(MbcHarmonic::Sin(1)).unwrap();
        let i0 = model.layout.flap_index(MbcHarmonic::Collective).unwrap();
        let lu = jac.d_state.partial_piv_lu();
        for (u, theta_1c, theta_1s) in [(1usize, 1.0, 0.0), (2usize, 0.0, 1.0)] {
            let mut rhs = Mat::<f64>::zeros(model.n_states(), 1);
            for i in 0..model.n_states() {
                rhs[(i, 0)] = -jac.d_controls[(i, u)];
            }
            let x = faer::linalg::solvers::Solve::solve(&lu, &rhs);
            assert!(
                (x[(ic, 0)] + theta_1s).abs() < 1e-12,
                "beta_1c {}",
                x[(ic, 0)]
            );
            assert!(
                (x[(is, 0)] - theta_1c).abs() < 1e-12,
                "beta_1s {}",
                x[(is, 0)]
            );
            assert!(x[(i0, 0)].abs() < 1e-12, "no coning from cyclic");
        }
    }
}

fn rotor_with_cutout(cutout: f64) -> Model {
    let model = rotor(1.2586, 0.0, false, "");
    let mut spec = model.spec.clone();
    spec.rotor.root_cutout = cutout;
    Model::new(&spec, std::path::Path::new(".")).unwrap()
}
