//! Elastic flap-lag coupling in the residual against closed forms.
//!
//! A rigid blade on coincident flap and lag hinges at `e` (inertia `I`, first moment `S`)
//! with the pitch-dependent spring matrix `K_s(theta)` has, rotating at `Omega` in vacuum, the
//! coupled rotating frequencies `nu^2 = eig((K_s + K_c) / (I Omega^2))` with the centrifugal
//! stiffness `K_c = Omega^2 diag(I + e S, e S)`. For explicit springs `K_s` is Ormiston and
//! Hodges' series of an unrotated part `(1 - R)` and a part `R` turned by the pitch, written here
//! with an explicit rotation of the principal compliances (independently of the model's form).
//! For a blade table it is the matrix that reproduces the rotating cantilever's first two
//! coupled modes, so the model's collective flap and lag roots are the cantilever's.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::linear::{eigenvalue_pairs, state_matrix_at_rest};
use crate::support::rotor::{MASSLESS_PYLON, after_pylon, model_of};
use nalgebra::{Matrix2, SymmetricEigen};
use tiltsweep::model::aircraft::AircraftSpec;
use tiltsweep::model::system::{Controls, FlightCondition, Model};

const OMEGA: f64 = 40.0;
const RADIUS: f64 = 5.0;
const INERTIA: f64 = 300.0;
const OFFSET: f64 = 0.05;

/// Vacuum eigenvalues (per rev, MBC frame) of `model` at zero deflection with collective
/// `theta` (rad).
fn vacuum_eigenvalues(model: &mut Model, theta: f64) -> Vec<(f64, f64)> {
    model.density = 0.0;
    let controls = Controls {
        collective: theta,
        cyclic_cos: 0.0,
        cyclic_sin: 0.0,
        ..Default::default()
    };
    let cond = FlightCondition::steady(0.0, 0.0);
    eigenvalue_pairs(&state_matrix_at_rest(model, &cond, &controls, 0.3))
}

fn contains(got: &[(f64, f64)], nu: f64, tol: f64, what: &str) {
    assert!(
        got.iter()
            .any(|g| g.0.abs() < tol && (g.1 - nu).abs() < tol),
        "{what}: +i {nu} missing from {got:?}"
    );
}

fn articulated(k_flap: f64, k_lag: f64, coupling: f64) -> Model {
    let text = format!(
        r#"
[rotor]
blades = 3
radius_m = {RADIUS}
chord_m = 0.4
rotor_speed_rad_s = {OMEGA}
flap_inertia_kg_m2 = {INERTIA}
flap_hinge_offset = {OFFSET}
lag_hinge_offset = {OFFSET}
root_cutout = 0.1
flap_spring_n_m_per_rad = {k_flap}
lag_spring_n_m_per_rad = {k_lag}
elastic_coupling = {coupling}
twist_deg = -20.0
airfoil = {{ model = "analytic", lift_slope_per_rad = 5.7, drag_coefficient = 0.0 }}
unsteady_terms = false
{MASSLESS_PYLON}
{}"#,
        after_pylon(1.225, 340.0, true, false)
    );
    model_of(&text)
}

/// Rotating frequencies (per rev) of the hinged blade with Ormiston-Hodges springs.
fn hinged_blade_frequencies(
    k_flap: f64,
    k_lag: f64,
    r: f64,
    theta: f64,
    model: &Model,
) -> [f64; 2] {
    let [s0, s1, s2] = model.rotor.mass_moments;
    let e = OFFSET * RADIUS;
    // About the (coincident) hinges: I = int m s^2, S = int m s, s from the hinge.
    let (i, s) = (s2, s1);
    assert!(s0 > 0.0);
    // Principal compliances, turned by the pitch: a rotation vector (0, -beta, -xi) has
    // components -(beta cos + xi sin) about the chord and beta sin - xi cos about the normal.
    let to_principal = Matrix2::new(-theta.cos(), -theta.sin(), theta.sin(), -theta.cos());
    let principal = Matrix2::new(1.0 / k_flap, 0.0, 0.0, 1.0 / k_lag);
    let outboard = to_principal.transpose() * principal * to_principal;
    let compliance = principal * (1.0 - r) + outboard * r;
    let k_s = compliance.try_inverse().unwrap();
    let k_c = Matrix2::new(OMEGA * OMEGA * (i + e * s), 0.0, 0.0, OMEGA * OMEGA * e * s);
    let eig = SymmetricEigen::new((k_s + k_c) / (i * OMEGA * OMEGA));
    let mut nu = [eig.eigenvalues[0].sqrt(), eig.eigenvalues[1].sqrt()];
    nu.sort_by(f64::total_cmp);
    nu
}

#[test]
fn ormiston_hodges_springs_give_the_hinged_blade_frequencies() {
    let k_flap = 0.3 * INERTIA * OMEGA * OMEGA;
    let k_lag = 1.5 * INERTIA * OMEGA * OMEGA;
    for (r, theta_deg) in [(0.6, 35.0), (1.0, 50.0), (0.25, -20.0)] {
        let theta = f64::to_radians(theta_deg);
        let mut model = articulated(k_flap, k_lag, r);
        let nu = hinged_blade_frequencies(k_flap, k_lag, r, theta, &model);
        let uncoupled = hinged_blade_frequencies(k_flap, k_lag, 0.0, theta, &model);
        println!("R = {r}, theta = {theta_deg} deg: nu = {nu:?} (uncoupled {uncoupled:?})");
        // The coupling moves both roots (the test can tell coupled from uncoupled springs).
        assert!((nu[0] - uncoupled[0]).abs() > 1e-3 && (nu[1] - uncoupled[1]).abs() > 1e-3);
        let got = vacuum_eigenvalues(&mut model, theta);
        assert_eq!(got.len(), 12);
        for n in nu {
            // Every multi-blade family: collective at nu, cyclic at nu +- 1 (Jacobian round-off).
            for im in [n, n + 1.0, n - 1.0] {
                contains(&got, im, 1e-7, &format!("R = {r}, theta = {theta_deg}"));
            }
        }
    }
}

#[test]
fn zero_coupling_leaves_the_springs_diagonal() {
    let k_flap = 0.3 * INERTIA * OMEGA * OMEGA;
    let k_lag = 1.5 * INERTIA * OMEGA * OMEGA;
    let mut model = articulated(k_flap, k_lag, 0.0);
    assert!(model.rotor.elastic.is_none());
    let got = vacuum_eigenvalues(&mut model, 0.6);
    for n in hinged_blade_frequencies(k_flap, k_lag, 0.0, 0.6, &model) {
        contains(&got, n, 1e-7, "R = 0");
    }
}

/// The XV-15 blade table with the coupled springs at the blade pitch, on a rigid support.
fn xv15_coupled() -> (AircraftSpec, Model) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/aircraft/xv15_thick_antisymmetric.toml"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let mut value: toml::Value = toml::from_str(&text).unwrap();
    let table = value["rotor"]["blade_table"].as_table_mut().unwrap();
    table.insert("flap_lag_coupling".into(), toml::Value::Boolean(true));
    table.insert("springs_at_blade_pitch".into(), toml::Value::Boolean(true));
    value["dofs"]["wing"] = toml::Value::Boolean(false);
    value["rotor"]["lag_damper_n_m_s_per_rad"] = toml::Value::Float(0.0);
    value["inflow"]["model"] = toml::Value::String("uniform".into());
    let text = toml::to_string(&value).unwrap();
    let spec = AircraftSpec::parse(&text, path).unwrap();
    let base = std::path::Path::new(path).parent().unwrap();
    let model = Model::new(&spec, base).unwrap();
    (spec, model)
}

#[test]
fn coupled_table_springs_give_the_cantilever_modes_at_the_blade_pitch() {
    let (spec, mut model) = xv15_coupled();
    let table = spec.rotor.blade_table.clone().unwrap();
    let r = &spec.rotor;
    let blade = table.to_distribution(r.radius_m);
    let bearing = table.pitch_bearing_r_over_r.unwrap() * r.radius_m;
    for theta_deg in [30.0, 50.0, 60.0] {
        let theta0 = f64::to_radians(theta_deg);
        // The full cantilever at this collective (sections pitched by it plus the twist).
        let modes = blade
            .coupled_modes(
                r.rotor_speed_rad_s,
                bearing,
                |x| {
                    theta0
                        + f64::to_radians(
                            r.twist_deg * (x / r.radius_m - r.collective_reference_station),
                        )
                },
                2,
            )
            .unwrap();
        let got = vacuum_eigenvalues(&mut model, theta0);
        println!(
            "theta_0 = {theta_deg} deg: cantilever {:.6} {:.6}/rev (out-of-plane {:.3} {:.3})",
            modes[0].0 / r.rotor_speed_rad_s,
            modes[1].0 / r.rotor_speed_rad_s,
            modes[0].1,
            modes[1].1
        );
        for (omega, _) in &modes {
            // Collective flap-lag pair (the gimbal takes the cyclic flap). The Ritz reduction
            // of the cantilever is an upper bound within 1e-6 of the full model (blade tests).
            contains(
                &got,
                omega / r.rotor_speed_rad_s,
                1e-5,
                &format!("{theta_deg} deg"),
            );
        }
    }
}
