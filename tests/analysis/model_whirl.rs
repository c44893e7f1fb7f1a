//! Coupled rotor-pylon-wing check in closed form: a rigid propeller (lag locked, flap made very
//! stiff: the model needs one blade DOF) on a pylon with pitch and yaw springs (two rotational wing coordinates), in airplane mode. In
//! vacuum the rotor acts on the pylon only through its inertia: its mass at the hub, its
//! diametral inertia J/2 (N_b >= 3 blades: isotropic) and its angular momentum J Omega along the
//! shaft, which couples pitch and yaw gyroscopically (the mechanism of whirl):
//!
//!   I_theta theta'' + C_theta theta' + K_theta theta - J Omega psi' = 0,
//!   I_psi   psi''   + C_psi   psi'   + K_psi   psi   + J Omega theta' = 0,
//!
//! theta about the wing-root y axis (pylon pitch), psi about z (pylon yaw), the shaft along -x;
//! I = wing generalized inertia + pylon inertia about the pivot + rotor diametral inertia J/2 +
//! rotor mass h^2. Without damping and with K_theta = K_psi, I_theta = I_psi = I the whirl
//! frequencies are omega = (sqrt(J^2 Omega^2 + 4 I K) +- J Omega) / (2 I) (forward and backward).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::linear::{sorted_eigenvalue_pairs, state_matrix_at_rest};
use crate::support::rotor::{ROTOR_SPEED_RAD_S as OMEGA, TestRotor};
use faer::Mat;
use tiltsweep::model::system::{Controls, FlightCondition, Model};

fn propeller_in_air(
    flap_frequency_per_rev: f64,
    k_pitch: f64,
    k_yaw: f64,
    c_pitch: f64,
    c_yaw: f64,
    roll_inertia: f64,
    density: f64,
) -> Model {
    // nu_beta^2 = 1 + 3 e / (2 (1 - e)) + K_beta / (I_b Omega^2), e = 0.05.
    let k_flap = (flap_frequency_per_rev.powi(2) - 1.0 - 1.5 * 0.05 / 0.95) * 142.0 * OMEGA * OMEGA;
    let rotor = format!(
        "flap_spring_n_m_per_rad = {k_flap}\nlag_hinge_offset = 0.05\nflap_hinge_offset = 0.05\nroot_cutout = 0.15"
    );
    let pylon_and_wing = format!(
        r#"
[pylon]
length_m = 1.31
mass_kg = 700.0
cg_from_pivot_m = 0.5
pitch_inertia_kg_m2 = 16205.0
roll_inertia_kg_m2 = {roll_inertia}
yaw_inertia_kg_m2 = 500.0
[wing]
model = "modal"
span_m = 5.09
aerodynamics = false
[[wing.modes]]
name = "pitch"
mass = 200.0
stiffness = {k_pitch}
damping = {c_pitch}
tip_shape = [0.0, 0.0, 0.0, 0.0, 1.0, 0.0]
[[wing.modes]]
name = "yaw"
mass = 300.0
stiffness = {k_yaw}
damping = {c_yaw}
tip_shape = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]"#
    );
    TestRotor {
        rotor: &rotor,
        pylon: &pylon_and_wing,
        density_kg_m3: density,
        speed_of_sound_m_s: 1.0e9,
        wing: true,
        ..TestRotor::default()
    }
    .model()
}

/// The closed-form 4 x 4 state matrix (per second) of the gyroscopic pylon, states
/// (theta, psi, theta', psi'), from the model's input values (not from its matrices).
fn closed_form(model: &Model) -> (Mat<f64>, f64, f64, f64) {
    let spec = &model.spec;
    let r = &spec.rotor;
    let p = &spec.pylon;
    let radius = r.radius_m;
    let e = r.lag_hinge_offset * radius;
    let length = radius - e;
    // Uniform blade from the lag hinge to the tip with I_b = 142 kg m^2 about the flap hinge
    // (at the same offset): m = 3 I_b / L^3 per unit length.
    let m = 3.0 * r.flap_inertia_kg_m2.unwrap() / length.powi(3);
    let blade_mass = m * length;
    // Polar inertia about the shaft: int m (e + s)^2 ds over the blade, times N_b.
    let polar = f64::from(r.blades as u32) * m * ((e + length).powi(3) - e.powi(3)) / 3.0;
    let rotor_mass = f64::from(r.blades as u32) * blade_mass;
    let h = p.length_m;
    let pylon_about_pivot = p.mass_kg * p.cg_from_pivot_m.powi(2);
    let Some(tiltsweep::model::wing::WingSpec::Modal(w)) = spec.wing.as_ref() else {
        panic!("modal wing")
    };
    let (pitch, yaw) = (&w.modes[0], &w.modes[1]);
    // Airplane mode: the pylon's pitch axis is the root y axis (shaft y), its yaw axis the root
    // z axis, which is the shaft x axis (roll inertia in shaft axes).
    let i_theta = pitch.mass.unwrap()
        + p.pitch_inertia_kg_m2
        + pylon_about_pivot
        + polar / 2.0
        + rotor_mass * h * h;
    let i_psi = yaw.mass.unwrap()
        + p.roll_inertia_kg_m2
        + pylon_about_pivot
        + polar / 2.0
        + rotor_mass * h * h;
    let g = polar * OMEGA;
    let mut a = Mat::<f64>::zeros(4, 4);
    a[(0, 2)] = 1.0;
    a[(1, 3)] = 1.0;
    a[(2, 0)] = -pitch.stiffness / i_theta;
    a[(2, 2)] = -pitch.damping.unwrap_or(0.0) / i_theta;
    a[(2, 3)] = g / i_theta;
    a[(3, 1)] = -yaw.stiffness / i_psi;
    a[(3, 3)] = -yaw.damping.unwrap_or(0.0) / i_psi;
    a[(3, 2)] = -g / i_psi;
    (a, i_theta, i_psi, polar)
}

fn model_state_matrix(model: &Model, psi: f64) -> Mat<f64> {
    state_matrix_at_rest(
        model,
        &FlightCondition::steady(90.0, 0.0),
        &Controls::default(),
        psi,
    )
}

/// The model's pylon eigenvalues (per rev times Omega: 1/s) equal the closed form's, for isotropic
/// and anisotropic supports, with and without damping; and A(psi) is constant (the three blades'
/// inertia is isotropic). Tolerance: the blades are not rigid but flap at nu_beta = 1000/rev; a
/// stiff coordinate coupled to a slow one by inertia shifts the slow eigenvalue by the relative
/// amount kappa (omega / omega_beta)^2 with kappa = m_c^2 / (m_1 m_2) <= 1 (the mass matrix is
/// positive definite), here (0.25/1000)^2 ~ 6e-8; round-off and the 1e-9 kg/m^3 air are below.
/// Asserted: relative 2 (omega_max / omega_beta)^2, and the error falls by ~(1000/300)^2 = 11
/// from nu_beta = 300/rev (checked > 5: the limit is approached as derived).
#[test]
fn gyroscopic_whirl_of_a_rigid_propeller_on_pitch_and_yaw_springs() {
    // (K_pitch, K_yaw, C_pitch, C_yaw, roll inertia): isotropic case first (equal inertias).
    let isotropic_roll = 16205.0 + 200.0 - 300.0;
    for (kp, ky, cp, cy, roll) in [
        (1.8e6, 1.8e6, 0.0, 0.0, isotropic_roll),
        (1.8e6, 4.0e6, 955.0, 3000.0, 9000.0),
        (5.0e5, 2.0e6, 0.0, 2.0e4, 16205.0),
    ] {
        let mut errors = Vec::new();
        let mut got = Vec::new();
        let mut tol = 0.0;
        let (mut i_theta, mut i_psi, mut polar) = (0.0, 0.0, 0.0);
        for nu_beta in [300.0, 1000.0] {
            // In (almost) vacuum: 1e-9 kg/m^3.
            let model = propeller_in_air(nu_beta, kp, ky, cp, cy, roll, 1e-9);
            // Wing pitch and yaw, three MBC flap coordinates.
            assert_eq!(model.n_states(), 10);
            let a0 = model_state_matrix(&model, 0.0);
            for psi in [0.3, 1.1, 2.0] {
                let d = (&model_state_matrix(&model, psi) - &a0).norm_max();
                assert!(d < 1e-9 * a0.norm_max(), "A(psi) varies by {d:e}");
            }
            // The four pylon eigenvalues: those far below the flap frequency.
            got = sorted_eigenvalue_pairs(&a0, OMEGA)
                .into_iter()
                .filter(|z| z.0.hypot(z.1) < 0.1 * nu_beta * OMEGA)
                .collect();
            let exact;
            (exact, i_theta, i_psi, polar) = closed_form(&model);
            let want = sorted_eigenvalue_pairs(&exact, 1.0);
            assert_eq!(got.len(), want.len(), "{got:?}");
            let scale = want.iter().fold(0.0_f64, |m, z| m.max(z.0.hypot(z.1)));
            tol = 2.0 * (scale / (nu_beta * OMEGA)).powi(2);
            let err = got
                .iter()
                .zip(&want)
                .map(|(g, w)| (g.0 - w.0).hypot(g.1 - w.1) / scale)
                .fold(0.0_f64, f64::max);
            assert!(
                err < tol,
                "K = ({kp}, {ky}), nu_beta = {nu_beta}: {got:?} vs closed form {want:?}"
            );
            errors.push(err);
        }
        eprintln!(
            "K = ({kp}, {ky}): relative errors at nu_beta 300, 1000: {errors:?} (tol {tol:e})"
        );
        assert!(
            errors[0] > 5.0 * errors[1],
            "no (omega/omega_beta)^2 trend: {errors:?}"
        );
        if cp == 0.0 && cy == 0.0 && kp == ky {
            assert!((i_theta - i_psi).abs() < 1e-9);
            let (i, k, jw) = (i_theta, kp, polar * OMEGA);
            let root = (jw * jw + 4.0 * i * k).sqrt();
            let forward = (root + jw) / (2.0 * i);
            let backward = (root - jw) / (2.0 * i);
            for f in [forward, backward] {
                assert!(
                    got.iter().any(|z| (z.1.abs() - f).abs() < tol * forward),
                    "whirl frequency {f} rad/s missing from {got:?}"
                );
            }
            // The gyroscopic split is real: forward and backward differ by J Omega / I.
            assert!((forward - backward - jw / i).abs() < 1e-12 * forward);
            assert!(
                jw / i > 0.05 * forward,
                "the test must see the gyroscopic split"
            );
        }
    }
}

/// Blade-section loads of the model's aerodynamics, written independently: normal force F_n
/// (along the shaft) and in-plane force F_t (along the direction of rotation) per unit span for
/// tangential and perpendicular velocities (u_T, u_P): lift (rho c / 2) U^2 C_l normal to the
/// section-plane wind, C_l = (a/2) sin 2 alpha, alpha = theta - atan2(u_P, u_T), no drag.
fn section_loads(u_t: f64, u_p: f64, theta: f64, rho: f64, chord: f64, a: f64) -> (f64, f64) {
    let u = u_t.hypot(u_p);
    let cl = 0.5 * a * (2.0 * (theta - u_p.atan2(u_t))).sin();
    let q = 0.5 * rho * chord * u * cl;
    (q * u_t, -q * u_p)
}

/// Quasi-steady whirl flutter of the rigid propeller in axial flow V (closed form, derived
/// here). Pylon pitch theta (about root y) and yaw phi (about root z), shaft s along -x, hub at h:
/// the hub moves by (h theta', -h phi') in the disk axes (X up, Y span), the shaft turns the free
/// stream into an in-plane wind V (theta, -phi), and the pylon rates add r (phi' sin psi -
/// theta' cos psi) to the blade's normal velocity. So, per blade at azimuth psi,
/// du_T = a sin psi - b cos psi with a = V theta - h theta', b = -V phi + h phi', and
/// du_P = r (phi' sin psi - theta' cos psi). Summing over three blades (sum sin^2 = sum cos^2 =
/// 3/2, sum sin cos = 0) the moments about the pivot are
///   Q_theta = A1 b + A2 theta' - h A3 a - h A4 phi' - M_s phi,
///   Q_phi   = A1 a + A2 phi'   + h A3 b + h A4 theta',
/// A1 = (3/2) int r dF_n/du_T, A2 = (3/2) int r^2 dF_n/du_P, A3 = (3/2) int dF_t/du_T,
/// A4 = (3/2) int r dF_t/du_P over the aerodynamic span, and M_s = 3 int r F_t the steady
/// aerodynamic torque about the shaft, a follower moment that turns with the pylon (the thrust
/// passes through the pivot and gives none). The wing's tip rotations are Euler angles in the
/// sequence x, y, z (the model's tip chain), so the virtual rotation of the yaw coordinate is
/// about z'' = z + theta x, not z: the steady torque's projection on that turned axis,
/// -M_s theta, cancels the follower term +M_s theta in the yaw equation, while the pitch axis
/// (y' = y, no roll) keeps -M_s phi. (A first draft of this closed form projected on the fixed
/// axes; its damping differed from the model's by +-0.015 1/s, exactly the torque terms.) With
/// the gyroscopic pylon of the vacuum test, the 4 x 4 state matrix. Integrals by composite Simpson (smooth integrands, u_T = Omega r > 0),
/// section derivatives by central differences (relative error ~1e-10).
fn reed_state_matrix(model: &Model, speed_m_s: f64, collective: f64) -> Mat<f64> {
    let (mut a_mat, i_theta, i_phi, _) = closed_form(model);
    let spec = &model.spec;
    let r_spec = &spec.rotor;
    let radius = r_spec.radius_m;
    let rho = spec.atmosphere.density_kg_m3;
    let chord = r_spec.chord_m.unwrap();
    let tiltsweep::model::airfoil::AirfoilSpec::Analytic {
        lift_slope_per_rad, ..
    } = &r_spec.airfoil
    else {
        panic!("analytic airfoil")
    };
    let lift = *lift_slope_per_rad;
    let h = spec.pylon.length_m;
    let (r0, r1) = (r_spec.root_cutout * radius, radius);
    let panels = 2000;
    let dr = (r1 - r0) / f64::from(panels);
    let (mut a1, mut a2, mut a3, mut a4, mut torque) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in 0..=panels {
        let r = r0 + f64::from(k) * dr;
        let w = if k == 0 || k == panels {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        } * dr
            / 3.0;
        let (u_t, u_p) = (OMEGA * r, speed_m_s);
        let d = 1e-6 * OMEGA * radius;
        let f = |ut: f64, up: f64| section_loads(ut, up, collective, rho, chord, lift);
        let (fn_tp, ft_tp) = f(u_t + d, u_p);
        let (fn_tm, ft_tm) = f(u_t - d, u_p);
        let (fn_pp, ft_pp) = f(u_t, u_p + d);
        let (fn_pm, ft_pm) = f(u_t, u_p - d);
        let (_, ft0) = f(u_t, u_p);
        a1 += w * 1.5 * r * (fn_tp - fn_tm) / (2.0 * d);
        a2 += w * 1.5 * r * r * (fn_pp - fn_pm) / (2.0 * d);
        a3 += w * 1.5 * (ft_tp - ft_tm) / (2.0 * d);
        a4 += w * 1.5 * r * (ft_pp - ft_pm) / (2.0 * d);
        torque += w * 3.0 * r * ft0;
    }
    let v = speed_m_s;
    // Rows of theta'' and phi'': add the aerodynamic terms divided by the inertias.
    let q_theta = [
        -h * a3 * v,
        -a1 * v - torque,
        a2 + h * h * a3,
        a1 * h - h * a4,
    ];
    // The yaw joint axis is turned by the pitch angle (Euler sequence x, y, z of the tip chain):
    // z'' = z + theta x; the projection -M_s theta on it cancels the follower term +M_s theta.
    let q_phi = [a1 * v, -h * a3 * v, -a1 * h + h * a4, a2 + h * h * a3];
    for j in 0..4 {
        a_mat[(2, j)] += q_theta[j] / i_theta;
        a_mat[(3, j)] += q_phi[j] / i_phi;
    }
    a_mat
}

fn model_state_matrix_at(model: &Model, speed_ratio: f64, collective: f64) -> Mat<f64> {
    state_matrix_at_rest(
        model,
        &FlightCondition::steady(90.0, speed_ratio),
        &Controls {
            collective,
            ..Controls::default()
        },
        0.0,
    )
}

/// Least damped pylon eigenvalue's real part (1/s) of the model and of the closed form.
/// Eigenvalues (re, im) in 1/s.
type Spectrum = Vec<(f64, f64)>;

fn max_real_parts(model: &Model, speed_ratio: f64) -> (f64, f64, Spectrum, Spectrum) {
    let v = speed_ratio * OMEGA * model.rotor.radius_m;
    // Collective for zero lift at 3/4 radius (a windmilling propeller): the blades stay at
    // small angles of attack over the speed range.
    let collective = (v / (0.75 * OMEGA * model.rotor.radius_m)).atan();
    let got: Vec<(f64, f64)> = sorted_eigenvalue_pairs(
        &model_state_matrix_at(model, speed_ratio, collective),
        OMEGA,
    )
    .into_iter()
    .filter(|z| z.0.hypot(z.1) < 100.0 * OMEGA)
    .collect();
    let want = sorted_eigenvalue_pairs(&reed_state_matrix(model, v, collective), 1.0);
    let max_re = |z: &[(f64, f64)]| z.iter().map(|e| e.0).fold(f64::NEG_INFINITY, f64::max);
    (max_re(&got), max_re(&want), got, want)
}

/// Whirl flutter of the rigid propeller on a soft isotropic pylon in axial flow: the model's
/// pylon eigenvalues equal the closed form's at several speeds (relative 1e-6: the flap at
/// 1000/rev, ~6e-8 as in the vacuum test, plus the coning under load, beta_0 ~ 1e-7, about
/// which the model is linearized at beta = 0), and the flutter speed (the damping of the backward
/// whirl mode crossing zero), found by bisection on each, agrees to 1e-5.
#[test]
fn reed_whirl_flutter_boundary_of_a_rigid_propeller() {
    let (k, c) = (1.5e5, 2000.0);
    let model = propeller_in_air(1000.0, k, k, c, c, 16105.0, 1.2586);
    for speed_ratio in [0.2, 0.6, 1.0] {
        let (_, _, got, want) = max_real_parts(&model, speed_ratio);
        assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
        let scale = want.iter().fold(0.0_f64, |m, z| m.max(z.0.hypot(z.1)));
        for (g, w) in got.iter().zip(&want) {
            assert!(
                (g.0 - w.0).hypot(g.1 - w.1) < 1e-6 * scale,
                "V/(Omega R) = {speed_ratio}: model {got:?} vs closed form {want:?}"
            );
        }
    }
    // Bracket the boundary on the closed form, then bisect both.
    let speeds = (0.1, 3.0);
    assert!(
        max_real_parts(&model, speeds.0).1 < 0.0,
        "stable at low speed"
    );
    assert!(
        max_real_parts(&model, speeds.1).1 > 0.0,
        "whirl flutter within V/(Omega R) = 3"
    );
    let bisect = |pick: &dyn Fn(f64) -> f64| {
        let (mut lo, mut hi) = speeds;
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if pick(mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let boundary_model = bisect(&|s| max_real_parts(&model, s).0);
    let boundary_exact = bisect(&|s| max_real_parts(&model, s).1);
    eprintln!(
        "whirl flutter at V/(Omega R) = {boundary_model} (model), {boundary_exact} (closed form)"
    );
    assert!(
        (boundary_model - boundary_exact).abs() < 1e-5 * boundary_exact,
        "flutter speed {boundary_model} vs {boundary_exact}"
    );
}
