//! Strip aerodynamics against closed forms: lift on a rigid pitched wing, heave damping,
//! pitch-rate and aerodynamic-stiffness terms, static beam deflection under aerodynamic load,
//! and exact (dual-number) derivatives against central differences.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use crate::support::beam::UniformBeam;
use crate::support::linear::nalgebra_of;
use tiltsweep::model::multidual::Dual;
use tiltsweep::model::wing::{
    BeamWingSpec, ModalWingSpec, WingAeroSpec, WingModeSpec, WingShapeKind, WingSpec, WingStructure,
};

const SPAN_M: f64 = 5.09;
const CHORD_M: f64 = 1.6;
const LIFT_SLOPE: f64 = 5.7;
const EA_AHEAD_M: f64 = 0.12;
const DENSITY: f64 = 1.225;
const SPEED: f64 = 140.0;

fn aero(incidence_deg: f64, drag: f64, moment: f64, pitch_rate_term: bool) -> WingAeroSpec {
    WingAeroSpec {
        chord_m: CHORD_M,
        lift_slope_per_rad: LIFT_SLOPE,
        incidence_deg,
        elastic_axis_aft_of_quarter_chord_m: EA_AHEAD_M,
        drag_coefficient: drag,
        moment_coefficient: moment,
        pitch_rate_term,
    }
}

fn modal_wing(shapes: &[WingShapeKind], aero: WingAeroSpec) -> WingStructure {
    let modes = shapes
        .iter()
        .enumerate()
        .map(|(i, &shape)| WingModeSpec {
            name: format!("m{i}"),
            mass: Some(100.0),
            stiffness: 1e6,
            damping: Some(0.0),
            shape: Some(shape),
            tip_shape: None,
            ..WingModeSpec::default()
        })
        .collect();
    WingSpec::Modal(ModalWingSpec {
        span_m: SPAN_M,
        modes,
        aerodynamics: true,
        aero: Some(aero),
        calibration_tilt_deg: None,
    })
    .build()
    .unwrap()
}

fn dynamic_pressure() -> f64 {
    0.5 * DENSITY * SPEED * SPEED
}

fn forces(wing: &WingStructure, q: &[f64], q_dot: &[f64], speed: f64) -> Vec<f64> {
    let mut out = vec![f64::NAN; wing.n_dofs()];
    wing.aero_generalized_forces(q, q_dot, speed, DENSITY, &mut out);
    out
}

/// Derivative of the generalized forces along a direction of (q, q_dot, speed), by Dual.
fn dual_derivative(
    wing: &WingStructure,
    q: &[f64],
    q_dot: &[f64],
    dq: &[f64],
    dq_dot: &[f64],
    dspeed: f64,
) -> Vec<f64> {
    let qd: Vec<Dual> = q.iter().zip(dq).map(|(v, d)| Dual::new(*v, *d)).collect();
    let qdd: Vec<Dual> = q_dot
        .iter()
        .zip(dq_dot)
        .map(|(v, d)| Dual::new(*v, *d))
        .collect();
    let mut out = vec![Dual::default(); wing.n_dofs()];
    wing.aero_generalized_forces(&qd, &qdd, Dual::new(SPEED, dspeed), DENSITY, &mut out);
    out.iter().map(|d| d.derivative()).collect()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(f64::MIN_POSITIVE)
}

#[test]
fn lift_on_a_rigid_pitched_wing() {
    use WingShapeKind::{RigidFlap, RigidPitch};
    let incidence_deg = 2.0;
    let pitch = 3.0_f64.to_radians();
    let moment_coefficient = -0.02;
    let wing = modal_wing(
        &[RigidFlap, RigidPitch],
        aero(incidence_deg, 0.0, moment_coefficient, true),
    );
    let q = [0.0, pitch];
    let alpha = incidence_deg.to_radians() + pitch;
    // Closed form: L = 1/2 rho V^2 c a alpha span (uniform, steady, no drag).
    let lift = dynamic_pressure() * CHORD_M * LIFT_SLOPE * alpha * SPAN_M;
    let resultant = wing.aero_resultant(&q, &[0.0, 0.0], SPEED, DENSITY);
    // Quadrature of a constant is exact: round-off only.
    assert!(
        close(resultant.force_z_n, lift, 1e-13),
        "{} vs {lift}",
        resultant.force_z_n
    );
    assert!(resultant.force_x_n.abs() < 1e-12 * lift);
    let moment =
        EA_AHEAD_M * lift + dynamic_pressure() * CHORD_M * CHORD_M * moment_coefficient * SPAN_M;
    assert!(close(resultant.pitching_moment_n_m, moment, 1e-13));
    // Generalized forces: the root-hinged flap mode (heave y/L) gets integral L' y/L = lift/2;
    // the uniform pitch mode gets the whole pitching moment about the elastic axis.
    let out = forces(&wing, &q, &[0.0, 0.0], SPEED);
    assert!(
        close(out[0], 0.5 * lift, 1e-13),
        "{} vs {}",
        out[0],
        0.5 * lift
    );
    assert!(close(out[1], moment, 1e-13));
}

#[test]
fn drag_acts_aft_and_loads_the_chordwise_mode() {
    let drag_coefficient = 0.012;
    let wing = modal_wing(
        &[WingShapeKind::RigidLag],
        aero(0.0, drag_coefficient, 0.0, true),
    );
    let out = forces(&wing, &[0.0], &[0.0], SPEED);
    let drag = dynamic_pressure() * CHORD_M * drag_coefficient * SPAN_M;
    assert!(
        close(out[0], 0.5 * drag, 1e-13),
        "{} vs {}",
        out[0],
        0.5 * drag
    );
    let resultant = wing.aero_resultant(&[0.0], &[0.0], SPEED, DENSITY);
    assert!(close(resultant.force_x_n, drag, 1e-13));
}

#[test]
fn heave_damping_equals_the_closed_form() {
    // dF_z/dh' = -(1/2) rho V c (a + c_d0) per unit span (lift slope and drag tilting), at any
    // incidence; on the cantilever bending shape integral f_b^2 dy = L / 4, so
    // dQ/dq' = -(1/2) rho V c (a + c_d0) L / 4.
    let drag_coefficient = 0.01;
    for incidence_deg in [0.0, 4.0] {
        let wing = modal_wing(
            &[WingShapeKind::VerticalBending],
            aero(incidence_deg, drag_coefficient, 0.0, true),
        );
        let d = dual_derivative(&wing, &[0.0], &[0.0], &[0.0], &[1.0], 0.0);
        let expected =
            -0.5 * DENSITY * SPEED * CHORD_M * (LIFT_SLOPE + drag_coefficient) * SPAN_M / 4.0;
        // 10-point Gauss on an entire function of bandwidth b = 1.875: error far below round-off.
        assert!(
            close(d[0], expected, 1e-12),
            "incidence {incidence_deg}: {} vs {expected}",
            d[0]
        );
    }
}

#[test]
fn pitch_rate_and_aerodynamic_stiffness_terms() {
    let drag_coefficient = 0.008;
    let half_chord_arm = 0.5 * CHORD_M - EA_AHEAD_M;
    for pitch_rate_term in [true, false] {
        let wing = modal_wing(
            &[WingShapeKind::RigidPitch, WingShapeKind::Torsion],
            aero(1.0, drag_coefficient, 0.0, pitch_rate_term),
        );
        let q = [0.0, 0.0];
        // Pitch-rate term: alpha at 3/4 chord gains (c/2 - e) theta'/V; lift (and drag tilt)
        // ahead of the elastic axis by e: dM/dtheta' = e (1/2) rho V c (a + c_d) (c/2 - e) L.
        let d = dual_derivative(&wing, &q, &q, &[0.0; 2], &[1.0, 0.0], 0.0);
        let expected = if pitch_rate_term {
            EA_AHEAD_M
                * 0.5
                * DENSITY
                * SPEED
                * CHORD_M
                * (LIFT_SLOPE + drag_coefficient)
                * half_chord_arm
                * SPAN_M
        } else {
            0.0
        };
        assert!(
            (d[0] - expected).abs() <= 1e-12 * expected.abs().max(1.0),
            "{} vs {expected}",
            d[0]
        );
        // Aerodynamic stiffness: dM/dtheta = e q c a integral shape^2: L for rigid pitch,
        // L/2 for sin(pi y / 2L); the cross term integral sin(pi y / 2L) = 2L/pi.
        let d = dual_derivative(&wing, &q, &q, &[1.0, 0.0], &[0.0; 2], 0.0);
        let stiffness = EA_AHEAD_M * dynamic_pressure() * CHORD_M * LIFT_SLOPE;
        assert!(close(d[0], stiffness * SPAN_M, 1e-13));
        assert!(close(
            d[1],
            stiffness * 2.0 * SPAN_M / std::f64::consts::PI,
            1e-12
        ));
        let d = dual_derivative(&wing, &q, &q, &[0.0, 1.0], &[0.0; 2], 0.0);
        assert!(
            close(d[1], stiffness * SPAN_M / 2.0, 1e-12),
            "{} vs {}",
            d[1],
            stiffness * SPAN_M / 2.0
        );
    }
}

fn beam_wing(aero_spec: WingAeroSpec, reduce: Option<usize>) -> WingStructure {
    let beam = UniformBeam {
        span_m: SPAN_M,
        mass_kg_m: 150.0,
        ei_vertical: 3.0e6,
        ei_chordwise: 1.2e7,
        gj: 9.0e5,
        ea: 1e9,
        torsional_inertia: 8.0,
        cg_aft_m: 0.05,
    };
    WingSpec::Beam(BeamWingSpec {
        reduce_to_modes: reduce,
        aerodynamics: true,
        aero: Some(aero_spec),
        ..beam.spec(5, 0.0, [0.0; 3])
    })
    .build()
    .unwrap()
}

#[test]
fn beam_under_steady_aerodynamic_load_deflects_as_the_closed_forms() {
    // Uniform lift p, drag d and torque t per span: a cantilever's tip deflection is p L^4/(8 EI),
    // twist t L^2/(2 GJ). Hermite cubics with consistent loads give exact nodal values for a
    // uniform load, linear elements exact nodal values for a uniform torque.
    let (incidence_deg, drag_coefficient, moment_coefficient) = (3.0, 0.01, -0.03);
    let wing = beam_wing(
        aero(incidence_deg, drag_coefficient, moment_coefficient, true),
        None,
    );
    let n = wing.n_dofs();
    let loads = forces(&wing, &vec![0.0; n], &vec![0.0; n], SPEED);
    let q = nalgebra_of(wing.stiffness())
        .cholesky()
        .unwrap()
        .solve(&nalgebra::DVector::from_vec(loads));
    let tip = &nalgebra_of(wing.tip_motion_matrix()) * q;
    let qc = dynamic_pressure() * CHORD_M;
    let lift = qc * LIFT_SLOPE * incidence_deg.to_radians();
    let drag = qc * drag_coefficient;
    let torque = EA_AHEAD_M * lift + qc * CHORD_M * moment_coefficient;
    let l4 = SPAN_M.powi(4);
    assert!(
        close(tip[2], lift * l4 / (8.0 * 3.0e6), 1e-11),
        "heave {}",
        tip[2]
    );
    assert!(
        close(tip[0], drag * l4 / (8.0 * 1.2e7), 1e-11),
        "chordwise {}",
        tip[0]
    );
    assert!(
        close(tip[4], torque * SPAN_M * SPAN_M / (2.0 * 9.0e5), 1e-11),
        "twist {}",
        tip[4]
    );
    // Slopes: p L^3 / (6 EI).
    assert!(close(tip[3], lift * SPAN_M.powi(3) / (6.0 * 3.0e6), 1e-11));
    assert!(close(tip[5], -drag * SPAN_M.powi(3) / (6.0 * 1.2e7), 1e-11));
}

#[test]
fn dual_derivatives_match_central_differences() {
    for reduce in [None, Some(6)] {
        let wing = beam_wing(aero(2.0, 0.01, -0.02, true), reduce);
        let n = wing.n_dofs();
        // A state with sizeable rates, so the inflow angle and dynamic pressure nonlinearity show.
        let q: Vec<f64> = (0..n).map(|i| 0.02 * ((i as f64) * 0.7).sin()).collect();
        let q_dot: Vec<f64> = (0..n)
            .map(|i| 3.0 * ((i as f64) * 1.3 + 0.4).cos())
            .collect();
        let dq: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.37 + 1.0).cos()).collect();
        let dq_dot: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.91).sin()).collect();
        let dspeed = 2.0;
        let exact = dual_derivative(&wing, &q, &q_dot, &dq, &dq_dot, dspeed);
        let h = 1e-5;
        let shifted = |sign: f64| {
            let qs: Vec<f64> = q.iter().zip(&dq).map(|(v, d)| v + sign * h * d).collect();
            let qds: Vec<f64> = q_dot
                .iter()
                .zip(&dq_dot)
                .map(|(v, d)| v + sign * h * d)
                .collect();
            forces(&wing, &qs, &qds, SPEED + sign * h * dspeed)
        };
        let (plus, minus) = (shifted(1.0), shifted(-1.0));
        let scale = exact.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for i in 0..n {
            let fd = (plus[i] - minus[i]) / (2.0 * h);
            // Central differences: truncation O(h^2) ~ 1e-10 relative, round-off eps |Q| / h.
            assert!(
                (fd - exact[i]).abs() < 1e-7 * scale,
                "{reduce:?} dof {i}: {fd} vs {}",
                exact[i]
            );
        }
    }
}

#[test]
fn forces_are_overwritten_and_zero_without_aerodynamics() {
    let mut wing_spec = ModalWingSpec {
        span_m: SPAN_M,
        modes: vec![WingModeSpec {
            name: "q1".into(),
            mass: Some(1.0),
            stiffness: 1.0,
            damping: Some(0.0),
            shape: Some(WingShapeKind::VerticalBending),
            tip_shape: None,
            ..WingModeSpec::default()
        }],
        aerodynamics: false,
        aero: Some(aero(5.0, 0.0, 0.0, true)),
        calibration_tilt_deg: None,
    };
    let off = WingSpec::Modal(wing_spec.clone()).build().unwrap();
    assert!(!off.has_aerodynamics());
    assert_eq!(forces(&off, &[0.1], &[1.0], SPEED), [0.0]);
    wing_spec.aerodynamics = true;
    let on = WingSpec::Modal(wing_spec).build().unwrap();
    let f = forces(&on, &[0.0], &[0.0], SPEED);
    assert!(f[0].is_finite() && f[0] > 0.0);
    // Zero airspeed and no motion: no loads, no NaN.
    assert_eq!(forces(&on, &[0.0], &[0.0], 0.0), [0.0]);
}
