//! Cyclic blade bending on the gimballed hub (`rotor.cyclic_blade_bending`) against closed forms.
//!
//! A massless gimbal with spring `K_g` carries `N_b` rigid blades, each flapping about the shaft
//! on a flexure with the spring matrix `K_s = [K_bb, K_bx; K_bx, K_xx]` (Ormiston and Hodges'
//! series of an unturned and a pitch-turned part, written here independently of the model).
//! Eliminating the gimbal's tilt from its moment balance puts the per-blade gimbal spring
//! `k_g = 2 K_g / N_b` in series with the flexure's flap on the cyclic coordinates:
//! `K_cyc = [k_g K_bb, k_g K_bx; k_g K_bx, K_xx (K_bb + k_g) - K_bx^2] / (K_bb + k_g)`, while
//! coning (and a four-bladed rotor's differential) bends the flexure alone. In vacuum the
//! blade at zero offset then rotates at `nu^2 = eig((K + diag(I Omega^2, 0)) / (I Omega^2))`
//! with `K = K_s` (collective, seen at `nu`) and `K = K_cyc` (cyclic, seen at `nu +- 1`).
//! Limits: a locked gimbal is the articulated blade on the same springs; a stiff flexure is
//! the rigid gimbal of `rotor_gimbal_model.rs`, aerodynamics and pitch-flap couplings included.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use faer::Mat;
use nalgebra::{Matrix2, SymmetricEigen};
use tiltsweep::analysis::linearize::{JacobianScratch, jacobians, state_matrix};
use tiltsweep::model::aircraft::AircraftSpec;
use tiltsweep::model::system::{Controls, FlightCondition, Model};

use crate::support::rotor::{
    MASSLESS_PYLON, XV15_FLAP_INERTIA_KG_M2 as INERTIA, XV15_ROTOR_SPEED_RAD_S as OMEGA,
    after_pylon, model_of, xv15_rotor_head,
};

/// Hub and springs of one test rotor.
struct Rotor {
    blades: usize,
    /// `None`: articulated; `Some((K_g, cyclic bending))`: gimballed.
    gimbal: Option<(f64, bool)>,
    k_flap: f64,
    k_lag: f64,
    /// Ormiston-Hodges `R` (0: diagonal springs).
    coupling: f64,
    /// `(K_pg, K_p0)`.
    pitch_flap: (f64, f64),
    /// Lag damper (N m s/rad): zero in vacuum, so that the roots are the undamped frequencies.
    lag_damper: f64,
    density: f64,
}

impl Rotor {
    fn model(&self) -> Model {
        let hub = match self.gimbal {
            None => format!("pitch_flap_coupling = {}\n", self.pitch_flap.0),
            Some((k_g, bending)) => format!(
                "hub = \"gimballed\"\ngimbal_spring_n_m_per_rad = {k_g}\n\
                 cyclic_blade_bending = {bending}\npitch_flap_coupling = {}\n\
                 coning_pitch_flap_coupling = {}\n",
                self.pitch_flap.0, self.pitch_flap.1
            ),
        };
        let coupling = if self.coupling > 0.0 {
            format!("elastic_coupling = {}\n", self.coupling)
        } else {
            String::new()
        };
        let text = format!(
            r#"{head}
root_cutout = 0.1
twist_deg = -30.0
precone_deg = 2.0
flap_spring_n_m_per_rad = {k_flap}
lag_spring_n_m_per_rad = {k_lag}
lag_damper_n_m_s_per_rad = {lag_damper}
{hub}{coupling}airfoil = {{ model = "analytic", lift_slope_per_rad = 5.7, drag_coefficient = 0.01 }}
unsteady_terms = true
{MASSLESS_PYLON}
{tail}"#,
            head = xv15_rotor_head(self.blades),
            tail = after_pylon(1.225, 340.0, true, false),
            k_flap = self.k_flap,
            k_lag = self.k_lag,
            lag_damper = self.lag_damper,
        );
        let mut model = model_of(&text);
        // Vacuum (no air loads) is a model density of zero, as in `analysis::vacuum_modes`.
        model.density = self.density;
        model
    }
}

/// Eigenvalues (per rev, MBC frame) of `model` at zero deflection with collective `theta`
/// (rad), in hover.
fn eigenvalues(model: &Model, theta: f64) -> Vec<(f64, f64)> {
    let x = vec![0.0; model.n_states()];
    let mut scratch = JacobianScratch::default();
    let controls = Controls {
        collective: theta,
        cyclic_cos: 0.0,
        cyclic_sin: 0.0,
        ..Default::default()
    };
    let jac = jacobians(
        model,
        &FlightCondition::steady(0.0, 0.0),
        &controls,
        0.3,
        &x,
        &x,
        true,
        &mut scratch,
    )
    .unwrap();
    let a: Mat<f64> = state_matrix(&jac).unwrap();
    let mut out: Vec<(f64, f64)> = a
        .eigenvalues()
        .unwrap()
        .iter()
        .map(|z| (z.re, z.im))
        .collect();
    out.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0)));
    out
}

fn contains(got: &[(f64, f64)], nu: f64, tol: f64, what: &str) {
    assert!(
        got.iter()
            .any(|g| g.0.abs() < tol && (g.1 - nu).abs() < tol),
        "{what}: +i {nu} missing from {got:?}"
    );
}

/// The flexure's spring matrix: principal springs with the fraction `r` of their compliance
/// turned by the pitch `theta`.
fn flexure(k_flap: f64, k_lag: f64, r: f64, theta: f64) -> Matrix2<f64> {
    let to_principal = Matrix2::new(-theta.cos(), -theta.sin(), theta.sin(), -theta.cos());
    let principal = Matrix2::new(1.0 / k_flap, 0.0, 0.0, 1.0 / k_lag);
    let outboard = to_principal.transpose() * principal * to_principal;
    (principal * (1.0 - r) + outboard * r)
        .try_inverse()
        .unwrap()
}

/// The cyclic spring matrix: the per-blade gimbal spring `k_g` in series with the flexure's flap.
fn in_series(k: Matrix2<f64>, k_g: f64) -> Matrix2<f64> {
    let (k_bb, k_bx, k_xx) = (k[(0, 0)], k[(0, 1)], k[(1, 1)]);
    let sum = k_bb + k_g;
    Matrix2::new(
        k_g * k_bb / sum,
        k_g * k_bx / sum,
        k_g * k_bx / sum,
        k_xx - k_bx * k_bx / sum,
    )
}

/// Rotating frequencies (per rev) of the blade at zero offset with the spring matrix `k`.
fn hinged_blade_frequencies(k: Matrix2<f64>) -> [f64; 2] {
    let i_omega2 = INERTIA * OMEGA * OMEGA;
    let eig = SymmetricEigen::new((k + Matrix2::new(i_omega2, 0.0, 0.0, 0.0)) / i_omega2);
    let mut nu = [eig.eigenvalues[0].sqrt(), eig.eigenvalues[1].sqrt()];
    nu.sort_by(f64::total_cmp);
    nu
}

#[test]
fn cyclic_modes_have_the_gimbal_in_series_with_the_flexure() {
    let i_omega2 = INERTIA * OMEGA * OMEGA;
    let (k_flap, k_lag, r, theta) = (2.9 * i_omega2, 1.45 * i_omega2, 0.7, 0.6);
    for blades in [3usize, 4] {
        // A stiff gimbal (nu_g = 1.3/rev as a rigid tilt) so that the series is far from both
        // limits.
        let k_g = 0.69 * 0.5 * blades as f64 * i_omega2;
        let rotor = Rotor {
            blades,
            gimbal: Some((k_g, true)),
            k_flap,
            k_lag,
            coupling: r,
            pitch_flap: (-0.27, 0.1),
            lag_damper: 0.0,
            density: 0.0,
        };
        let got = eigenvalues(&rotor.model(), theta);
        assert_eq!(got.len(), 4 * blades);
        let k_s = flexure(k_flap, k_lag, r, theta);
        let k_cyc = in_series(k_s, 2.0 * k_g / blades as f64);
        let coning = hinged_blade_frequencies(k_s);
        let cyclic = hinged_blade_frequencies(k_cyc);
        let rigid_tilt = hinged_blade_frequencies(Matrix2::new(
            2.0 * k_g / blades as f64,
            0.0,
            0.0,
            k_s[(1, 1)],
        ));
        println!(
            "{blades} blades: coning family {coning:?}, cyclic family {cyclic:?} \
             (rigid gimbal tilt, flexure frozen: {rigid_tilt:?})"
        );
        // The series differs from the rigid tilt: the test tells the two models apart.
        assert!(
            (cyclic[0] - rigid_tilt[0]).abs() > 1e-2 && (cyclic[1] - rigid_tilt[1]).abs() > 1e-3
        );
        let what = format!("{blades} blades");
        for n in coning {
            contains(&got, n, 1e-7, &what);
        }
        for n in cyclic {
            for im in [n + 1.0, n - 1.0] {
                contains(&got, im, 1e-7, &what);
            }
        }
    }
}

#[test]
fn a_locked_gimbal_is_the_articulated_blade_on_the_same_springs() {
    let i_omega2 = INERTIA * OMEGA * OMEGA;
    let (k_flap, k_lag, r, theta) = (2.9 * i_omega2, 1.45 * i_omega2, 0.7, 0.6);
    // k_g / K_bb near 1e9: the series differs from the flexure alone by about 1e-9.
    let k_g = 1.5e9 * 2.9 * i_omega2;
    for density in [0.0, 1.225] {
        let gimbal = Rotor {
            blades: 3,
            gimbal: Some((k_g, true)),
            k_flap,
            k_lag,
            coupling: r,
            pitch_flap: (-0.27, -0.27),
            lag_damper: if density > 0.0 { 200.0 } else { 0.0 },
            density,
        };
        let articulated = Rotor {
            gimbal: None,
            ..gimbal
        };
        let got = eigenvalues(&gimbal.model(), theta);
        let want = eigenvalues(&articulated.model(), theta);
        if density == 0.0 {
            let nu = hinged_blade_frequencies(flexure(k_flap, k_lag, r, theta));
            println!("locked gimbal in vacuum: articulated blade at {nu:?}/rev");
            for n in nu {
                for im in [n, n + 1.0, n - 1.0] {
                    contains(&got, im, 1e-7, "locked gimbal");
                }
            }
        }
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(&want) {
            assert!(
                (g.0 - w.0).abs() < 1e-7 && (g.1 - w.1).abs() < 1e-7,
                "density {density}: {g:?} vs articulated {w:?}"
            );
        }
    }
}

#[test]
fn a_stiff_flexure_is_the_rigid_gimbal() {
    let i_omega2 = INERTIA * OMEGA * OMEGA;
    let k_g = 0.036 * 1.5 * i_omega2;
    // The flexure 1e8 times the per-blade gimbal spring: the series and the pitch-flap split
    // move the roots by about 1e-8 of the gimbal's share; the coning root near 1900/rev has a
    // round-off near 1e-9 of its size.
    let k_flap = 1e8 * 2.0 * k_g / 3.0;
    for (blades, density) in [(3usize, 0.0), (3, 1.225), (4, 1.225)] {
        let bending = Rotor {
            blades,
            gimbal: Some((k_g * blades as f64 / 3.0, true)),
            k_flap,
            k_lag: 1.45 * i_omega2,
            coupling: 0.0,
            pitch_flap: (-0.27, 0.1),
            lag_damper: 200.0,
            density,
        };
        let rigid = Rotor {
            gimbal: Some((k_g * blades as f64 / 3.0, false)),
            ..bending
        };
        let got = eigenvalues(&bending.model(), 0.25);
        let want = eigenvalues(&rigid.model(), 0.25);
        assert_eq!(got.len(), want.len());
        // Differences relative to the root's size (the coning root's round-off scales with it).
        let worst = got
            .iter()
            .zip(&want)
            .map(|(g, w)| (g.0 - w.0).abs().max((g.1 - w.1).abs()) / w.1.abs().max(1.0))
            .fold(0.0, f64::max);
        println!(
            "{blades} blades, density {density}: largest root difference {worst:.2e} (relative \
             to max(1, |root|))"
        );
        assert!(worst < 1e-7, "{got:?} vs rigid gimbal {want:?}");
    }
}

/// The XV-15 blade table on its gimbal (rigid support, vacuum): the cyclic lag frequency with
/// the flexure in series against the rigid gimbal tilt's, from the table's own spring matrix.
#[test]
fn xv15_cyclic_lag_with_bending_on_the_gimbal() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/aircraft/xv15_thick_antisymmetric.toml"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let mut value: toml::Value = toml::from_str(&text).unwrap();
    let rotor = value["rotor"].as_table_mut().unwrap();
    rotor.insert("cyclic_blade_bending".into(), toml::Value::Boolean(true));
    value["rotor"]["lag_damper_n_m_s_per_rad"] = toml::Value::Float(0.0);
    value["dofs"]["wing"] = toml::Value::Boolean(false);
    value["inflow"]["model"] = toml::Value::String("uniform".into());
    let text = toml::to_string(&value).unwrap();
    let spec = AircraftSpec::parse(&text, path).unwrap();
    let base = std::path::Path::new(path).parent().unwrap();
    let mut model = Model::new(&spec, base).unwrap();
    model.density = 0.0;
    let omega = model.rotor.omega_rad_s;
    let i_omega2 = model.rotor.flap_inertia * omega * omega;
    let k_g = 2.0 * spec.rotor.gimbal_spring_n_m_per_rad.unwrap() / 3.0;
    for theta_deg in [31.0, 50.0, 60.0] {
        let theta: f64 = f64::to_radians(theta_deg);
        let [k_bb, k_bx, k_xx] = model.rotor.elastic.as_ref().unwrap().matrix(theta);
        let k_s = Matrix2::new(k_bb, k_bx, k_bx, k_xx);
        let eig = |k: Matrix2<f64>| {
            let e = SymmetricEigen::new((k + Matrix2::new(i_omega2, 0.0, 0.0, 0.0)) / i_omega2);
            let mut nu = [e.eigenvalues[0].sqrt(), e.eigenvalues[1].sqrt()];
            nu.sort_by(f64::total_cmp);
            nu
        };
        let cyclic = eig(in_series(k_s, k_g));
        let rigid = eig(Matrix2::new(k_g, 0.0, 0.0, k_xx));
        println!(
            "theta_0 = {theta_deg} deg: K_s / (I Omega^2) = [{:.4}, {:.4}, {:.4}]; cyclic flap \
             {:.5}, lag {:.5}/rev with bending on the gimbal (rigid tilt: {:.5}, {:.5})",
            k_bb / i_omega2,
            k_bx / i_omega2,
            k_xx / i_omega2,
            cyclic[0],
            cyclic[1],
            rigid[0],
            rigid[1]
        );
        let got = eigenvalues(&model, theta);
        for n in cyclic {
            for im in [n + 1.0, n - 1.0] {
                contains(&got, im, 1e-7, &format!("{theta_deg} deg"));
            }
        }
    }
}
