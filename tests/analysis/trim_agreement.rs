//! The two trims agree: Fourier-collocation Newton trim and the paper's time-domain auto-pilot
//! (eq. 31) integrated with the full nonlinear model.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::load_baseline;
use tiltsweep::analysis::simulate::{AutopilotGains, SimulationSettings, TiltSchedule, simulate};
use tiltsweep::analysis::trim::{TrimSettings, trim};
use tiltsweep::model::system::{FlightCondition, Model};

#[test]
fn autopilot_settles_on_the_collocation_trim() {
    let (mut spec, base) = load_baseline();
    // A rigid wing removes the lightly damped pylon-torsion transient, so the auto-pilot
    // settles within the simulated time.
    spec.dofs.wing = false;
    let model = Model::new(&spec, &base).unwrap();
    let ct = spec.target_thrust_coefficient();
    let (tilt, speed) = (30.0, 0.3);
    let sol = trim(
        &model,
        &FlightCondition::steady(tilt, speed),
        ct,
        &TrimSettings::from_model(&model),
        None,
    )
    .unwrap();
    let steps_per_rev = 72;
    let settings = SimulationSettings {
        speed_ratio: speed,
        schedule: TiltSchedule::constant(tilt),
        target_thrust_coefficient: ct,
        gains: AutopilotGains::default(),
        steps_per_rev,
        duration_s: 6.0,
        record_every: 1,
    };
    let history = simulate(&model, &settings).unwrap();
    // Average the controls over the last revolution: the auto-pilot's fixed point has a period
    // mean of C_T equal to its target and zero mean beta_1c, beta_1s, as the collocation trim.
    let last = &history[history.len() - steps_per_rev..];
    let mean = |f: &dyn Fn(&tiltsweep::analysis::simulate::Sample) -> f64| {
        last.iter().map(f).sum::<f64>() / last.len() as f64
    };
    let c0 = mean(&|s| s.collective_deg);
    let cc = mean(&|s| s.cyclic_cos_deg);
    let cs = mean(&|s| s.cyclic_sin_deg);
    // Tolerance: the residual transient after 6 s (slowest closed-loop pole ~ K = 2/s, so
    // e^-12 of the initial 1-2 deg error) plus the 3/rev control ripple, both < 0.01 deg.
    let tol = 0.01;
    assert!(
        (c0 - sol.controls.collective.to_degrees()).abs() < tol,
        "collective {c0} vs {}",
        sol.controls.collective.to_degrees()
    );
    assert!(
        (cc - sol.controls.cyclic_cos.to_degrees()).abs() < tol,
        "theta_1c {cc} vs {}",
        sol.controls.cyclic_cos.to_degrees()
    );
    assert!(
        (cs - sol.controls.cyclic_sin.to_degrees()).abs() < tol,
        "theta_1s {cs} vs {}",
        sol.controls.cyclic_sin.to_degrees()
    );
}
