//! The default linearization resolution (azimuth samples of A(psi) and Magnus-6 steps) is
//! converged: doubling both changes no mode of the baseline by more than the tolerance below.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::load_baseline;
use tiltsweep::analysis::modes::{PointSettings, PointWorkspace, analyze_point};
use tiltsweep::model::system::{FlightCondition, Model};

#[test]
fn default_azimuth_samples_and_steps_are_converged() {
    let (spec, base) = load_baseline();
    let model = Model::new(&spec, &base).unwrap();
    let ct = spec.target_thrust_coefficient();
    for (tilt, speed) in [(30.0, 0.4), (0.0, 0.6)] {
        let cond = FlightCondition::steady(tilt, speed);
        let coarse = PointSettings::for_model(&model);
        let mut fine = coarse;
        fine.azimuth_samples *= 2;
        fine.steps *= 2;
        let mut ws = PointWorkspace::new(&model);
        let a = analyze_point(&model, &cond, ct, &coarse, None, &mut ws).unwrap();
        let b = analyze_point(&model, &cond, ct, &fine, None, &mut ws).unwrap();
        assert_eq!(a.modes.len(), b.modes.len());
        for (x, y) in a.modes.iter().zip(&b.modes) {
            // 1e-3 (1/s, Hz) is far below what a chart or a zero-crossing interpolation on a 5 deg
            // grid resolves; Magnus-6 and Fourier interpolation converge much faster than this
            // where the coefficients are smooth (30 deg, 0.4: ~1e-10), and at mu = 0.6 the
            // reversed-flow kink in the blade loads limits the samples' convergence (~1e-4).
            let dd = (x.damping_per_s - y.damping_per_s).abs();
            let df = (x.frequency_hz - y.frequency_hz).abs();
            assert!(
                dd < 1e-3 && df < 1e-3,
                "{tilt} deg, {speed}: {} changes by {dd:.2e} 1/s, {df:.2e} Hz",
                x.label
            );
            assert_eq!(x.label, y.label);
        }
    }
}
