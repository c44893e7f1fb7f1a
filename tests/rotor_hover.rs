//! Hover checks of the rotor model against closed forms (MODEL.md section 6, rotor).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use tiltsweep::analysis::linearize::{
    JacobianScratch, central_difference_jacobians, jacobians, max_abs, max_abs_difference,
    state_matrix,
};
use tiltsweep::analysis::trim::{TrimSettings, trim};
use tiltsweep::model::aircraft::AircraftSpec;
use tiltsweep::model::system::{Controls, FlightCondition, Model};

fn isolated_rotor(extra: &str) -> AircraftSpec {
    let text = format!(
        r#"
[rotor]
blades = 3
radius_m = 3.82
chord_m = 0.356
rotor_speed_rad_s = 48.0
flap_inertia_kg_m2 = 142.0
airfoil = {{ model = "analytic", lift_slope_per_rad = 5.7, drag_coefficient = 0.0 }}
unsteady_terms = false
{extra}
[pylon]
length_m = 0.0
mass_kg = 0.0
[atmosphere]
density_kg_m3 = 1.2586
speed_of_sound_m_s = 340.0
[inflow]
model = "uniform"
[dofs]
flap = true
lag = false
wing = false
[trim]
thrust_coefficient = 0.0
collocation_points = 9
max_iterations = 20
tolerance = 1e-11
"#
    );
    AircraftSpec::parse(&text, "<test>").expect("valid test aircraft")
}

fn eigenvalues(a: &faer::Mat<f64>) -> Vec<(f64, f64)> {
    let ev = a.eigenvalues().expect("eigenvalues");
    let mut v: Vec<(f64, f64)> = ev.iter().map(|z| (z.re, z.im)).collect();
    v.sort_by(|x, y| x.1.partial_cmp(&y.1).unwrap());
    v
}

#[test]
fn hover_flap_eigenvalue_matches_lock_number_closed_form() {
    let spec = isolated_rotor("");
    let model = Model::new(&spec, std::path::Path::new(".")).unwrap();
    let gamma = model.rotor.lock_number;
    assert!((gamma - 3.83).abs() < 0.01, "Lock number {gamma}");
    let cond = FlightCondition::steady(0.0, 0.0);
    let n = model.n_states();
    let x = vec![0.0; n];
    let mut scratch = JacobianScratch::default();
    let jac = jacobians(
        &model,
        &cond,
        &Controls::default(),
        0.3,
        &x,
        &x,
        false,
        &mut scratch,
    )
    .unwrap();
    let a = state_matrix(&jac).unwrap();
    // Each MBC flap coordinate: eigenvalue -gamma/16 +- i sqrt(1 - (gamma/16)^2) per rev in
    // the rotating frame; in the fixed frame the cyclic pair shifts by +-1/rev.
    let re = -gamma / 16.0;
    let im = (1.0 - (gamma / 16.0).powi(2)).sqrt();
    let ev = eigenvalues(&a);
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
    spec.rotor.lag_spring_n_m_per_rad = 2.0e4;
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
    // Uniform inflow, no twist, no cut-out, C_l = a alpha (small angles), no drag:
    // C_T / sigma = (a / 6) (theta_0.75 ... ) with theta at 0.75R: C_T = sigma a / 2 (theta/3 - lambda/2).
    let mut spec = isolated_rotor("");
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
    let lam = sol.condition.uniform_inflow;
    assert!((lam - (0.006_f64 / 2.0).sqrt()).abs() < 1e-12);
    let sigma = spec.solidity();
    let a = 5.7;
    let theta = sol.controls.collective;
    // The analytic airfoil is (a/2) sin 2 alpha and the exact inflow angle atan(lambda / r): the
    // closed form holds to second order in the angles, O(alpha^3) ~ 1e-3 relative.
    let ct_closed = sigma * a / 2.0 * (theta / 3.0 - lam / 2.0);
    assert!(
        ((ct_closed - 0.006) / 0.006).abs() < 0.02,
        "{ct_closed} vs 0.006 at theta {theta}"
    );
    assert!(sol.mean_thrust_coefficient() - 0.006 < 1e-10);
}
