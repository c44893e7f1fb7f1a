//! Hover checks of the rotor model against closed forms (MODEL.md section 6, rotor).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::linear::{eigenvalue_pairs, state_matrix_at_rest};
use crate::support::rotor::TestRotor;
use tiltsweep::analysis::linearize::{
    JacobianScratch, central_difference_jacobians, jacobians, max_abs, max_abs_difference,
};
use tiltsweep::analysis::trim::{TrimSettings, trim};
use tiltsweep::model::aircraft::AircraftSpec;
use tiltsweep::model::system::{Controls, FlightCondition, Model};
use tiltsweep::stability::mbc::MbcHarmonic;

fn isolated_rotor(extra: &str) -> AircraftSpec {
    TestRotor {
        rotor: extra,
        ..TestRotor::default()
    }
    .spec()
}

#[test]
fn hover_flap_eigenvalue_matches_lock_number_closed_form() {
    let spec = isolated_rotor("");
    let model = Model::new(&spec, std::path::Path::new(".")).unwrap();
    let gamma = model.rotor.lock_number;
    assert!((gamma - 3.83).abs() < 0.01, "Lock number {gamma}");
    let cond = FlightCondition::steady(0.0, 0.0);
    let a = state_matrix_at_rest(&model, &cond, &Controls::default(), 0.3);
    // Each MBC flap coordinate: eigenvalue -gamma/16 +- i sqrt(1 - (gamma/16)^2) per rev in
    // the rotating frame; in the fixed frame the cyclic pair shifts by +-1/rev.
    let re = -gamma / 16.0;
    let im = (1.0 - (gamma / 16.0).powi(2)).sqrt();
    let ev = eigenvalue_pairs(&a);
    // Gauss quadrature of the polynomial integrands is exact: round-off only.
    for (r, i) in &ev {
        assert!((r - re).abs() < 1e-10, "real part {r} vs {re}");
        let ok = [im, -im, im + 1.0, im - 1.0, -im + 1.0, -im - 1.0]
            .iter()
            .any(|t| (i - t).abs() < 1e-10);
        assert!(ok, "imag part {i}");
    }
}

#[test]
fn dual_jacobian_matches_central_differences_in_forward_flight() {
    let spec = isolated_rotor(
        "twist_deg = -10.0\nlag_hinge_offset = 0.05\nflap_hinge_offset = 0.05\nroot_cutout = 0.1\npitch_flap_coupling = 0.3",
    );
    let mut spec = spec;
    spec.dofs.lag = true;
    spec.rotor.lag_spring_n_m_per_rad = Some(2.0e4);
    let model = Model::new(&spec, std::path::Path::new(".")).unwrap();
    let cond = FlightCondition {
        uniform_inflow: 0.04,
        ..FlightCondition::steady(30.0, 0.35)
    };
    let n = model.n_states();
    let x: Vec<f64> = (0..n).map(|i| 0.02 * ((i as f64) * 1.3).sin()).collect();
    let xd: Vec<f64> = (0..n).map(|i| 0.01 * ((i as f64) * 0.7).cos()).collect();
    let u = Controls {
        collective: 0.15,
        cyclic_cos: 0.02,
        cyclic_sin: -0.03,
        ..Default::default()
    };
    let mut scratch = JacobianScratch::default();
    let jac = jacobians(&model, &cond, &u, 1.1, &x, &xd, false, &mut scratch).unwrap();
    let (fx, fxd) = central_difference_jacobians(&model, &cond, &u, 1.1, &x, &xd, 1e-6).unwrap();
    // Central differences: truncation h^2 |G'''| ~ 1e-12 relative, round-off eps |G| / h ~ 1e-10.
    let scale = max_abs(&jac.d_state).max(1.0);
    assert!(max_abs_difference(&jac.d_state, &fx) < 1e-7 * scale);
    assert!(max_abs_difference(&jac.d_rate, &fxd) < 1e-7 * scale);
}

#[test]
fn hover_trim_thrust_matches_blade_element_momentum() {
    // Momentum inflow lambda = sqrt(C_T / 2), and the blade-element thrust of a coned rigid
    // blade computed independently here by composite Simpson quadrature:
    //   C_T = (sigma / 2) int_0^1 U^2 C_l(theta - phi) (U_T cos beta / U) ds,
    //   U_T = s cos beta, U_P = lambda cos beta, phi = atan(U_P / U_T), C_l = (a/2) sin 2 alpha.
    let mut spec = isolated_rotor("quadrature_points = 64");
    spec.trim.thrust_coefficient = Some(0.006);
    let model = Model::new(&spec, std::path::Path::new(".")).unwrap();
    let cond = FlightCondition::steady(0.0, 0.0);
    let sol = trim(
        &model,
        &cond,
        0.006,
        &TrimSettings::from_model(&model),
        None,
    )
    .unwrap();
    let lam = sol.uniform_inflow;
    assert!((lam - (0.006_f64 / 2.0).sqrt()).abs() < 1e-12);
    assert!((sol.mean_thrust_coefficient() - 0.006).abs() < 1e-10);
    let sigma = spec.solidity();
    let a = 5.7;
    let theta = sol.controls.collective;
    let beta = sol.mean_state(model.layout.flap_index(MbcHarmonic::Collective).unwrap());
    let integrand = |s: f64| {
        let (u_t, u_p) = (s * beta.cos(), lam * beta.cos());
        let u = u_t.hypot(u_p);
        let alpha = theta - u_p.atan2(u_t);
        u * u * (0.5 * a * (2.0 * alpha).sin()) * (u_t * beta.cos() / u)
    };
    let panels = 20_000;
    let h = 1.0 / f64::from(panels);
    let mut sum = integrand(1.0) + integrand(0.0);
    for k in 1..panels {
        sum += integrand(f64::from(k) * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    let ct_bem = 0.5 * sigma * sum * h / 3.0;
    // Simpson: h^4 max|f^(4)| / 180 with h = 5e-5 and |f^(4)| ~ 1/lambda^2 ~ 3e2 near the
    // root: ~1e-17. Gauss-Legendre with 64 points on an integrand analytic inside the Bernstein
    // ellipse through s = +-i lambda (rho ~ 1.47): rho^-128 ~ 1e-21. Both far below 1e-9.
    assert!(((ct_bem - 0.006) / 0.006).abs() < 1e-9, "{ct_bem} vs 0.006");
}
