//! The blade's feathering degree of freedom (`[rotor.pitch_dynamics]`) against closed forms.
//!
//! 1. Rigid feathering on a control spring in vacuum, flap and lag locked: the blade's
//!    moment about the feathering axis is `-I_theta (theta'' + Omega^2 sin theta cos theta)`
//!    (the propeller moment) `- K_theta theta_e`, so about the collective `theta_0` the rotating
//!    feathering frequency is `nu^2 = K_theta / (I_theta Omega^2) + cos 2 theta_0` (at
//!    `theta_0 = 0` the issue's `K / (I Omega^2) + 1`), seen at `nu` in the collective and at
//!    `nu +- 1` in the cyclic pair.
//! 2. Pitch-flap divergence in hover of the two-degree-of-freedom blade (flap on a spring at
//!    the shaft, feathering on the control spring) with chordwise c.g. and aerodynamic-centre
//!    offsets, at zero collective and inflow (every section at zero angle of attack). The
//!    static generalized forces of the collective pair are, with `I_x = x_I int m r dr`,
//!    `A_b = (rho/2) Omega^2 c a (R^4 - r_0^4)/4` and
//!    `A_t = (rho/2) Omega^2 c (a + c_d) (R^3 - r_0^3)/3`:
//!    `Q_beta = -(K_beta + I_b Omega^2) beta + (I_x Omega^2 + A_b) theta`,
//!    `Q_theta = I_x Omega^2 beta - (K_theta + I_theta Omega^2 + x_A A_t) theta`
//!    (centrifugal potential `(Omega^2/2)(I_b beta^2 - 2 I_x beta theta + I_theta theta^2)`; the
//!    lift `q c a theta` acts at `x_A` behind the axis, and the drag `q c c_d`, turned with the
//!    pitch, adds its moment there), so the collective diverges where the static stiffness is
//!    singular: `K_theta,div = I_x Omega^2 (I_x Omega^2 + A_b) / (K_beta + I_b Omega^2)
//!    - I_theta Omega^2 - x_A A_t`. These closed forms are quasi-steady; they hold with the
//!    unsteady terms on as well (the 3/4-chord term acts on rates, the apparent mass on the
//!    blade-frame rate of the normal velocity, zero in this static state: see
//!    `section_apparent_mass.rs`), and both are checked.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::linear::{eigenvalue_pairs, jacobians_at_rest, state_matrix_at_rest};
use crate::support::rotor::model_of;
use crate::support::rotor::uniform_blade::{
    self, CHORD, DENSITY, DRAG, LIFT_SLOPE, MASS_PER_LENGTH, OMEGA, RADIUS, ROOT_CUTOUT,
};
use tiltsweep::model::layout::CoordinateId;
use tiltsweep::model::system::{Controls, FlightCondition, Model};
use tiltsweep::stability::mbc::MbcHarmonic;

const TORSIONAL_INERTIA: f64 = 0.9;

/// A rotor of `blades` blades of [`uniform_blade`] with the feathering DOF on the given
/// control spring and offsets, flap on `flap_spring` (none: flap locked), lag locked;
/// `unsteady` sets `unsteady_terms` (the 3/4-chord pitch-rate term and apparent mass).
fn rotor(
    blades: usize,
    unsteady: bool,
    control_stiffness: f64,
    cg_offset: f64,
    ac_offset: f64,
    flap_spring: Option<f64>,
) -> Model {
    let pitch = format!(
        "[rotor.pitch_dynamics]\n\
         control_stiffness_n_m_per_rad = {control_stiffness}\n\
         control_damping_n_m_s_per_rad = 0.0\n\
         torsional_inertia_kg_m2 = {TORSIONAL_INERTIA}\n\
         cg_offset_m = {cg_offset}\n\
         ac_offset_m = {ac_offset}"
    );
    model_of(&uniform_blade::text(blades, unsteady, flap_spring, &pitch))
}

fn collective(theta: f64) -> Controls<f64> {
    Controls {
        collective: theta,
        cyclic_cos: 0.0,
        cyclic_sin: 0.0,
        ..Default::default()
    }
}

/// The imaginary parts (per rev) of the vacuum eigenvalues at rest, collective `theta` (rad).
fn vacuum_frequencies(model: &mut Model, theta: f64) -> Vec<(f64, f64)> {
    model.density = 0.0;
    let cond = FlightCondition::steady(0.0, 0.0);
    eigenvalue_pairs(&state_matrix_at_rest(model, &cond, &collective(theta), 0.3))
}

fn assert_root(got: &[(f64, f64)], nu: f64, tol: f64, what: &str) {
    let nearest = got
        .iter()
        .map(|g| g.0.abs().max((g.1 - nu).abs()))
        .fold(f64::INFINITY, f64::min);
    assert!(
        nearest < tol,
        "{what}: +i {nu} missing (nearest {nearest:.3e}) from {got:?}"
    );
}

#[test]
fn feathering_layout_is_one_coordinate_per_blade_after_the_lag() {
    let model = rotor(4, true, 5000.0, 0.0, 0.0, Some(1000.0));
    let layout = &model.layout;
    assert_eq!(layout.pitch, (4, 4), "{:?}", layout.state_names());
    for h in [
        MbcHarmonic::Collective,
        MbcHarmonic::Cos(1),
        MbcHarmonic::Sin(1),
        MbcHarmonic::Differential,
    ] {
        let i = layout.index_of(CoordinateId::Pitch(h)).unwrap();
        assert_eq!(layout.second_order[i].name, format!("theta_{}", h.suffix()));
    }
}

#[test]
fn rigid_feathering_on_a_control_spring_rotates_at_the_propeller_moment_frequency() {
    let mut worst: f64 = 0.0;
    for blades in [3, 4] {
        for stiffness in [2000.0, 20_000.0] {
            let mut model = rotor(blades, true, stiffness, 0.0, 0.0, None);
            for theta_deg in [0.0_f64, 20.0, 50.0] {
                let theta = theta_deg.to_radians();
                let nu =
                    (stiffness / (TORSIONAL_INERTIA * OMEGA * OMEGA) + (2.0 * theta).cos()).sqrt();
                let got = vacuum_frequencies(&mut model, theta);
                assert_eq!(got.len(), 2 * blades);
                assert_root(&got, nu, 1e-10, "collective feathering");
                assert_root(&got, nu + 1.0, 1e-10, "progressive cyclic feathering");
                assert_root(&got, nu - 1.0, 1e-10, "regressive cyclic feathering");
                for g in &got {
                    let d = [nu, nu + 1.0, nu - 1.0, -nu, -nu - 1.0, 1.0 - nu]
                        .iter()
                        .map(|n| (g.1 - n).abs().max(g.0.abs()))
                        .fold(f64::INFINITY, f64::min);
                    worst = worst.max(d / nu);
                }
            }
        }
    }
    println!("rigid feathering: worst relative error {worst:.2e}");
    assert!(worst < 1e-10, "{worst}");
}

/// The collective (flap, feathering) static stiffness of the model, rows and columns
/// `[beta_0, theta_0]`, in N m/rad (the residual's rows are scaled by `1 / (I_b Omega^2)`).
fn collective_stiffness(model: &Model) -> [[f64; 2]; 2] {
    let cond = FlightCondition::steady(0.0, 0.0);
    let jac = jacobians_at_rest(model, &cond, &collective(0.0), 0.3, false);
    let n2 = model.layout.n_second();
    let scale = model.rotor.flap_inertia * OMEGA * OMEGA;
    let idx = [
        model.layout.flap_index(MbcHarmonic::Collective).unwrap(),
        model
            .layout
            .index_of(CoordinateId::Pitch(MbcHarmonic::Collective))
            .unwrap(),
    ];
    let mut k = [[0.0; 2]; 2];
    for (a, &i) in idx.iter().enumerate() {
        for (b, &j) in idx.iter().enumerate() {
            k[a][b] = jac.d_state[(n2 + i, j)] * scale;
        }
    }
    k
}

struct Divergence {
    flap_spring: f64,
    cg_offset: f64,
    ac_offset: f64,
}

impl Divergence {
    fn blade_constants(&self) -> (f64, f64, f64, f64) {
        let r0 = ROOT_CUTOUT * RADIUS;
        let i_b = MASS_PER_LENGTH * RADIUS.powi(3) / 3.0;
        let i_x = self.cg_offset * MASS_PER_LENGTH * RADIUS.powi(2) / 2.0;
        let q = 0.5 * DENSITY * OMEGA * OMEGA * CHORD;
        let a_b = q * LIFT_SLOPE * (RADIUS.powi(4) - r0.powi(4)) / 4.0;
        let a_t = q * (LIFT_SLOPE + DRAG) * (RADIUS.powi(3) - r0.powi(3)) / 3.0;
        (i_b, i_x, a_b, a_t)
    }

    /// The closed-form static stiffness at control stiffness `k_theta`.
    fn stiffness(&self, k_theta: f64) -> [[f64; 2]; 2] {
        let (i_b, i_x, a_b, a_t) = self.blade_constants();
        let w2 = OMEGA * OMEGA;
        [
            [self.flap_spring + i_b * w2, -(i_x * w2 + a_b)],
            [
                -(i_x * w2),
                k_theta + TORSIONAL_INERTIA * w2 + self.ac_offset * a_t,
            ],
        ]
    }

    /// The closed-form divergence control stiffness.
    fn control_stiffness(&self) -> f64 {
        let (i_b, i_x, a_b, a_t) = self.blade_constants();
        let w2 = OMEGA * OMEGA;
        i_x * w2 * (i_x * w2 + a_b) / (self.flap_spring + i_b * w2)
            - TORSIONAL_INERTIA * w2
            - self.ac_offset * a_t
    }

    fn model(&self, k_theta: f64, unsteady: bool) -> Model {
        rotor(
            3,
            unsteady,
            k_theta,
            self.cg_offset,
            self.ac_offset,
            Some(self.flap_spring),
        )
    }
}

#[test]
fn offsets_give_the_closed_form_static_pitch_flap_stiffness() {
    let mut worst: f64 = 0.0;
    for case in [
        Divergence {
            flap_spring: 20_000.0,
            cg_offset: 0.03,
            ac_offset: -0.05,
        },
        Divergence {
            flap_spring: 0.0,
            cg_offset: -0.02,
            ac_offset: 0.04,
        },
    ] {
        let k_theta = 30_000.0;
        let want = case.stiffness(k_theta);
        let norm = want.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
        for unsteady in [false, true] {
            let got = collective_stiffness(&case.model(k_theta, unsteady));
            for a in 0..2 {
                for b in 0..2 {
                    let e = (got[a][b] - want[a][b]).abs() / norm;
                    worst = worst.max(e);
                    assert!(
                        e < 1e-10,
                        "unsteady {unsteady}: K[{a}][{b}]: {} against {}",
                        got[a][b],
                        want[a][b]
                    );
                }
            }
        }
    }
    println!("static pitch-flap stiffness: worst error {worst:.2e} of the largest entry");
}

#[test]
fn pitch_flap_divergence_boundary_matches_its_closed_form() {
    let case = Divergence {
        flap_spring: 20_000.0,
        cg_offset: 0.03,
        ac_offset: -0.05,
    };
    let k_div = case.control_stiffness();
    assert!(
        k_div > 0.0,
        "choose a case that diverges at a positive stiffness: {k_div}"
    );
    let cond = FlightCondition::steady(0.0, 0.0);
    // The largest real part of the state matrix's real eigenvalues.
    for unsteady in [false, true] {
        let divergent_root = |k: f64| {
            let model = case.model(k, unsteady);
            eigenvalue_pairs(&state_matrix_at_rest(&model, &cond, &collective(0.0), 0.3))
                .into_iter()
                .filter(|e| e.1.abs() < 1e-12)
                .map(|e| e.0)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let at = divergent_root(k_div);
        println!(
            "pitch-flap divergence (unsteady {unsteady}): K_div = {k_div:.6} N m/rad, root there {at:.3e}/rev"
        );
        assert!(
            at.abs() < 1e-9,
            "unsteady {unsteady}: the root at the boundary: {at}"
        );
        assert!(
            divergent_root(k_div * 0.99) > 1e-6,
            "unsteady {unsteady}: below the boundary: divergent"
        );
        assert!(
            divergent_root(k_div * 1.01) < -1e-9,
            "unsteady {unsteady}: above the boundary: stable"
        );
    }
}

/// 3. Aerodynamic damping of the feathering in hover (flap and lag locked, zero collective and
///    inflow, c.g. and aerodynamic centre on the feathering axis). The circulatory lift then
///    acts on the axis, and Theodorsen's non-circulatory loads about the quarter chord leave
///    the pitch damping `-pi rho b^3 U theta'` per unit span (`b = c/2`, `U = Omega r`), so
///    `I_theta theta'' + C theta' + (K_theta + I_theta Omega^2) theta = 0` with
///    `C = pi rho b^3 Omega (R^2 - r_0^2) / 2`: the collective root is
///    `-C / (2 I_theta) +- i sqrt(omega_0^2 - (C / (2 I_theta))^2)` and the cyclic pair's are
///    shifted by `+- i Omega` in the rotating frame's multi-blade coordinates.
#[test]
fn feathering_in_hover_has_the_pitch_damping_of_the_non_circulatory_moment() {
    let stiffness = 2000.0;
    let model = rotor(3, true, stiffness, 0.0, 0.0, None);
    let cond = FlightCondition::steady(0.0, 0.0);
    let got = eigenvalue_pairs(&state_matrix_at_rest(&model, &cond, &collective(0.0), 0.3));
    let b = CHORD / 2.0;
    let r0 = ROOT_CUTOUT * RADIUS;
    let damping =
        std::f64::consts::PI * DENSITY * b.powi(3) * OMEGA * (RADIUS * RADIUS - r0 * r0) / 2.0;
    let decay = damping / (2.0 * TORSIONAL_INERTIA);
    let omega_0_sq = stiffness / TORSIONAL_INERTIA + OMEGA * OMEGA;
    let (re, im) = (-decay / OMEGA, (omega_0_sq - decay * decay).sqrt() / OMEGA);
    println!("feathering in hover: want {re:.12} +- {im:.12} i per rev; got {got:?}");
    for (what, shift) in [
        ("collective", 0.0),
        ("progressive", 1.0),
        ("regressive", -1.0),
    ] {
        let nearest = got
            .iter()
            .map(|g| (g.0 - re).abs().max((g.1 - (im + shift)).abs()))
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-10, "{what}: {nearest:.3e} from {got:?}");
    }
}
