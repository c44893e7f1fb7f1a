//! The default step control (step doubling until the least-damped exponents of N and 2N
//! Magnus-6 steps agree to 1e-6 1/s) is converged for every aircraft: the least-damped
//! exponents (damping below 20 1/s) are within 1e-6 1/s of a 16x finer fixed-step reference,
//! for the modal, Peters-He, beam and beam + Peters-He aircraft at V/(Omega R) = 0.6 in
//! helicopter mode (tilt 0) and 1.5 in airplane mode (tilt 90).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::linear::trimmed_periodic_system;
use faer::{Par, c64};
use tiltsweep::model::aircraft::{AircraftSpec, InflowModelKind};
use tiltsweep::model::system::Model;
use tiltsweep::stability::{
    FloquetOptions, FloquetWorkspace, Integrator, MonodromyOptions, MonodromyWorkspace,
    StepControl, analyze, monodromy,
};

#[test]
fn default_steps_reach_the_exponent_tolerance() {
    let mut worst_overall: f64 = 0.0;
    for (file, peters_he) in [
        (crate::support::BASELINE, false),
        (crate::support::BASELINE, true),
        (crate::support::BASELINE_BEAM, false),
        (crate::support::BASELINE_BEAM, true),
    ] {
        let (mut spec, base) = AircraftSpec::load(std::path::Path::new(file)).unwrap();
        if peters_he {
            spec.inflow.model = InflowModelKind::PetersHe;
        }
        let model = Model::new(&spec, &base).unwrap();
        let omega = model.rotor.omega_rad_s;
        let n = model.n_states();
        for (tilt, speed) in [(0.0, 0.6), (90.0, 1.5)] {
            let system = trimmed_periodic_system(&model, tilt, speed);
            let mut mono = MonodromyWorkspace::new(n);
            let options = MonodromyOptions {
                integrator: Integrator::Magnus6,
                steps: StepControl::default_accuracy(omega),
                record_trajectory: true,
                parallelism: Par::Seq,
            };
            let result = analyze(
                &system,
                &options,
                &FloquetOptions::azimuth(omega),
                &mut mono,
                &mut FloquetWorkspace::new(n),
            )
            .unwrap();
            let steps = result.monodromy.steps;
            let reference_options = MonodromyOptions {
                steps: StepControl::Fixed(16 * steps),
                record_trajectory: false,
                ..options
            };
            monodromy(&system, &reference_options, &mut mono).unwrap();
            let mut ws = FloquetWorkspace::new(n);
            ws.eigen(mono.monodromy()).unwrap();
            let period = mono.period();
            let mut worst: f64 = 0.0;
            let mut compared = 0;
            for m in &result.modes {
                if m.damping_per_s > 20.0 {
                    continue;
                }
                let lambda = c64::from(m.multiplier);
                let nearest = ws
                    .eigenvalues()
                    .iter()
                    .copied()
                    .min_by(|a, b| (a - lambda).norm().total_cmp(&(b - lambda).norm()))
                    .unwrap();
                let ratio = nearest / lambda;
                // |ln(Lambda_ref / Lambda)| / T in 1/s: the change of the complex exponent.
                let change = ratio.norm().ln().hypot(ratio.im.atan2(ratio.re)) / period * omega;
                worst = worst.max(change);
                compared += 1;
            }
            println!(
                "{file} Peters-He {peters_he}, tilt {tilt}, speed {speed}: {steps} steps, \
                 {compared} least-damped exponents within {worst:.2e} 1/s of {} steps",
                16 * steps
            );
            assert!(compared > 0);
            assert!(
                worst <= 1e-6,
                "{file} PH {peters_he} {tilt} {speed}: {worst:e} 1/s"
            );
            worst_overall = worst_overall.max(worst);
        }
    }
    println!("largest change {worst_overall:.2e} 1/s");
}
