//! The pitch-horn geometry's kinematic couplings (`[rotor.pitch_horn]`, `model::pitch_horn`).
//!
//! 1. Against the geometry itself: the horn's end `P(beta, xi, theta)` is built here with
//!    explicit rotation matrices (feathering about the span axis, lag about the lag hinge's
//!    normal, flap about the flap hinge's lead axis), its partial derivatives taken exactly by
//!    dual numbers, and the couplings follow from the link's constraint `d . dP = 0`:
//!    `K_p = (d . P_beta) / (d . P_theta)`, `K_xi = (d . P_xi) / (d . P_theta)`. For a link
//!    along the shaft and a horn in the chord plane this is the closed form
//!    `K_p = (x_h - e_f) / (h cos theta)`, `K_xi = 0`.
//! 2. Through the residual: a rotor with the horn has, at each collective, the Jacobian of a
//!    rotor with the constant couplings the geometry gives there.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::linear::jacobians_at_rest;
use crate::support::rotor::{HOVER_TRIM, MASSLESS_PYLON, model_of};
use tiltsweep::model::multidual::DualVec;
use tiltsweep::model::pitch_horn::PitchHorn;
use tiltsweep::model::scalar::Real;
use tiltsweep::model::system::{Controls, FlightCondition};

type D3 = DualVec<3>;

/// `R_axis(angle) v` for a rotation about coordinate axis `axis` (right-handed).
fn rotate(axis: usize, angle: D3, v: [D3; 3]) -> [D3; 3] {
    let (s, c) = angle.sin_cos();
    let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut out = v;
    out[i] = c * v[i] - s * v[j];
    out[j] = s * v[i] + c * v[j];
    out
}

/// The horn's end after feathering `theta` (about x), lag `xi` (rotation `-xi` about z at
/// `e_l`) and flap `beta` (rotation `-beta` about y at `e_f`).
fn horn_end(
    (x_h, h, z_h): (f64, f64, f64),
    (e_f, e_l): (f64, f64),
    [beta, xi, theta]: [D3; 3],
) -> [D3; 3] {
    let c = D3::constant;
    let pitched = rotate(0, theta, [c(x_h), c(h), c(z_h)]);
    let mut about_lag = pitched;
    about_lag[0] -= c(e_l);
    let mut lagged = rotate(2, -xi, about_lag);
    lagged[0] += c(e_l - e_f);
    let mut flapped = rotate(1, -beta, lagged);
    flapped[0] += c(e_f);
    flapped
}

/// `(K_p, K_xi)` of the geometry at pitch `theta` from the dual-number derivatives of `P`.
fn couplings_by_geometry(
    horn: (f64, f64, f64),
    hinges: (f64, f64),
    link: [f64; 3],
    theta: f64,
) -> (f64, f64) {
    let p = horn_end(
        horn,
        hinges,
        [D3::seeded(0.0, 0), D3::seeded(0.0, 1), D3::seeded(theta, 2)],
    );
    let along = |k: usize| (0..3).map(|i| link[i] * p[i].eps[k]).sum::<f64>();
    (along(0) / along(2), along(1) / along(2))
}

#[test]
fn horn_couplings_match_the_geometry_at_several_collectives() {
    let hinges = (0.2, 0.35);
    let mut worst: f64 = 0.0;
    for (horn, lean) in [
        ((0.45, -0.18, 0.0), (0.0, 0.0)),
        ((0.45, -0.18, 0.04), (12.0, -7.0)),
        ((0.30, 0.15, -0.03), (-20.0, 15.0)),
    ] {
        let geometry = PitchHorn::new(horn.0, horn.1, horn.2, lean.0, lean.1);
        for theta_deg in [-10.0_f64, 0.0, 15.0, 30.0, 45.0, 60.0] {
            let theta = theta_deg.to_radians();
            let got = geometry.couplings(theta, hinges.0, hinges.1);
            let (k_p, k_xi) = couplings_by_geometry(horn, hinges, geometry.link_direction, theta);
            for (g, w) in [(got.pitch_flap, k_p), (got.pitch_lag, k_xi)] {
                let e = (g - w).abs() / w.abs().max(1.0);
                worst = worst.max(e);
                assert!(
                    e < 1e-12,
                    "{horn:?} {lean:?} at {theta_deg} deg: {g} against {w}"
                );
            }
            if lean == (0.0, 0.0) && horn.2 == 0.0 {
                let closed = (horn.0 - hinges.0) / (horn.1 * theta.cos());
                assert!((got.pitch_flap - closed).abs() < 1e-12 * closed.abs());
                assert!(got.pitch_lag.abs() < 1e-15);
            }
            // The slopes against central differences of the couplings themselves.
            let step = 1e-6;
            let up = geometry.couplings(theta + step, hinges.0, hinges.1);
            let down = geometry.couplings(theta - step, hinges.0, hinges.1);
            let slope_flap = (up.pitch_flap - down.pitch_flap) / (2.0 * step);
            let slope_lag = (up.pitch_lag - down.pitch_lag) / (2.0 * step);
            assert!((got.pitch_flap_slope - slope_flap).abs() < 1e-7 * slope_flap.abs().max(1.0));
            assert!((got.pitch_lag_slope - slope_lag).abs() < 1e-7 * slope_lag.abs().max(1.0));
        }
    }
    println!("pitch-horn couplings: worst relative error {worst:.2e}");
}

/// An articulated rotor with flap and lag hinges at 0.05 R and either a pitch horn or the
/// constant couplings `(K_p, K_xi)`.
fn rotor_text(rotor_lines: &str) -> String {
    format!(
        r#"
[rotor]
blades = 3
radius_m = 5.0
chord_m = 0.4
rotor_speed_rad_s = 40.0
mass_per_length_kg_m = 12.0
flap_hinge_offset = 0.05
lag_hinge_offset = 0.05
root_cutout = 0.2
flap_spring_n_m_per_rad = 20000.0
lag_spring_n_m_per_rad = 400000.0
twist_deg = -20.0
airfoil = {{ model = "analytic", lift_slope_per_rad = 5.7, drag_coefficient = 0.01 }}
{rotor_lines}
{MASSLESS_PYLON}
[atmosphere]
density_kg_m3 = 1.2
speed_of_sound_m_s = 1e9
[inflow]
model = "uniform"
[dofs]
flap = true
lag = true
wing = false
{HOVER_TRIM}
"#
    )
}

#[test]
fn a_rotor_with_the_horn_has_the_jacobian_of_its_couplings_at_the_collective() {
    let horn_lines = "[rotor.pitch_horn]\nradial_m = 0.6\nchordwise_m = -0.2\nnormal_m = 0.03\nlink_lead_deg = 10.0";
    let with_horn = model_of(&rotor_text(horn_lines));
    let geometry = with_horn.rotor.pitch_horn.unwrap();
    let cond = FlightCondition::steady(0.0, 0.0);
    let mut worst: f64 = 0.0;
    for theta_deg in [0.0_f64, 20.0, 45.0] {
        let theta = theta_deg.to_radians();
        let k = geometry.couplings(theta, 0.25, 0.25);
        let constant = model_of(&rotor_text(&format!(
            "pitch_flap_coupling = {}\npitch_lag_coupling = {}",
            k.pitch_flap, k.pitch_lag
        )));
        let controls = Controls {
            collective: theta,
            cyclic_cos: 0.0,
            cyclic_sin: 0.0,
            ..Default::default()
        };
        let a = jacobians_at_rest(&with_horn, &cond, &controls, 0.4, false);
        let b = jacobians_at_rest(&constant, &cond, &controls, 0.4, false);
        let scale = (0..b.d_state.nrows())
            .flat_map(|i| (0..b.d_state.ncols()).map(move |j| (i, j)))
            .fold(0.0_f64, |m, (i, j)| m.max(b.d_state[(i, j)].abs()));
        for i in 0..a.d_state.nrows() {
            for j in 0..a.d_state.ncols() {
                let e = (a.d_state[(i, j)] - b.d_state[(i, j)]).abs() / scale;
                worst = worst.max(e);
                assert!(e < 1e-12, "({i}, {j}) at {theta_deg} deg: {e:e}");
            }
        }
        assert!(
            k.pitch_lag.abs() > 1e-3,
            "the leaning link couples lag: {}",
            k.pitch_lag
        );
    }
    println!("horn against constant couplings: worst Jacobian difference {worst:.2e}");
}
