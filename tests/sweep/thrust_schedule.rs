//! Thrust schedules along speed (`src/sweep/input/thrust_schedule.rs`): the level-flight law and its
//! torque limit, tables along any axis, unit conversions, and the secant torque iteration on
//! closed-form torque curves.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use tiltsweep::analysis::torque_trim::{solve_for_torque, thrust_coefficient, torque_coefficient};
use tiltsweep::sweep::input::thrust_schedule::{ThrustDemand, ThrustSchedule, interpolate};

#[test]
fn level_flight_scales_with_speed_squared_up_to_the_torque_limit() {
    let s = ThrustSchedule::LevelFlight {
        torque_limit_n_m: 14_690.0,
        torque_limit_speed_m_s: 141.5,
    };
    match s.demand(70.75, 0.0) {
        ThrustDemand::ScaledThrustAtTorque {
            factor,
            torque_n_m,
            speed_m_s,
        } => {
            assert!((factor - 0.25).abs() < 1e-15);
            assert_eq!((torque_n_m, speed_m_s), (14_690.0, 141.5));
        }
        other => panic!("{other:?}"),
    }
    // At and above the limit speed: the limit torque (constant power at constant rpm).
    assert_eq!(s.demand(141.5, 0.0), ThrustDemand::Torque(14_690.0));
    assert_eq!(s.demand(200.0, 0.0), ThrustDemand::Torque(14_690.0));
    let d = ThrustSchedule::DragLaw {
        reference_thrust_n: 4000.0,
        reference_speed_m_s: 100.0,
    };
    assert_eq!(d.demand(150.0, 0.0), ThrustDemand::Thrust(9000.0));
}

#[test]
fn tables_interpolate_along_their_axis_and_clamp() {
    let t = ThrustSchedule::Table {
        axis: "speed_knots".into(),
        points: vec![150.0, 300.0, 450.0],
        thrust_n: vec![1000.0, 4000.0, 5000.0],
    };
    assert_eq!(t.demand(0.0, 225.0), ThrustDemand::Thrust(2500.0));
    assert_eq!(t.demand(0.0, 100.0), ThrustDemand::Thrust(1000.0));
    assert_eq!(t.demand(0.0, 500.0), ThrustDemand::Thrust(5000.0));
    assert_eq!(interpolate(&[1.0], &[7.0], 3.0), 7.0);
}

#[test]
fn coefficients_use_disk_area_and_tip_speed() {
    // rho pi R^2 (Omega R)^2 = 1.225 pi 3.81^2 182.7^2 for the XV-15 at 458 rpm.
    let (rho, r, om) = (1.225, 3.81, 47.962);
    let reference = rho * std::f64::consts::PI * r * r * (om * r).powi(2);
    assert!((thrust_coefficient(reference, rho, r, om) - 1.0).abs() < 1e-14);
    assert!((torque_coefficient(reference * r, rho, r, om) - 1.0).abs() < 1e-14);
}

#[test]
fn secant_meets_the_torque_of_closed_form_curves() {
    // Linear: one secant step is exact.
    let mut calls = 0;
    let t = solve_for_torque(0.003, 0.005, 1e-10, 10, |ct| {
        calls += 1;
        Ok::<f64, String>(0.001 + 0.2 * ct)
    })
    .unwrap();
    assert!((t - 0.01).abs() < 1e-12, "{t}");
    assert_eq!(calls, 3);
    // Induced-power-like curve C_Q = c0 + k C_T^1.5: superlinear convergence.
    let q = |ct: f64| 2e-4 + 0.7 * ct.powf(1.5);
    let target = q(0.008);
    let t = solve_for_torque(target, 0.004, 1e-12, 12, |ct| Ok::<f64, String>(q(ct))).unwrap();
    assert!((t - 0.008).abs() < 1e-9, "{t}");
    // A torque that cannot be met is an error, not a number.
    let e = solve_for_torque(1.0, 0.01, 1e-9, 6, |_| Ok::<f64, String>(0.5)).unwrap_err();
    assert!(e.to_string().contains("no thrust meets the torque"), "{e}");
}

/// The torque the trim meets is the shaft torque that drives the rotor: positive when the rotor
/// absorbs power (a propeller in level flight), negative when it windmills.
#[test]
fn shaft_torque_is_positive_for_a_thrusting_propeller() {
    use tiltsweep::analysis::torque_trim::mean_torque_coefficient;
    use tiltsweep::analysis::trim::{TrimSettings, trim};
    use tiltsweep::model::aircraft::AircraftSpec;
    use tiltsweep::model::system::{FlightCondition, Model};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/aircraft/xv15_thick_antisymmetric.toml");
    let (spec, base) = AircraftSpec::load(&path).unwrap();
    let model = Model::new(&spec, &base).unwrap();
    let settings = TrimSettings::from_model(&model);
    let cond = FlightCondition::steady(90.0, 0.8);
    let up = trim(&model, &cond, 0.002, &settings, None).unwrap();
    let down = trim(&model, &cond, -0.002, &settings, None).unwrap();
    let (q_up, q_down) = (mean_torque_coefficient(&up), mean_torque_coefficient(&down));
    println!("C_Q at C_T = +0.002: {q_up:.3e}, at -0.002: {q_down:.3e}");
    assert!(q_up > 0.0 && q_down < q_up, "{q_up} {q_down}");
}
