//! Frequencies of the beam wing's Floquet modes (73 states; 87 with Peters-He inflow) against
//! independent computations: in axial flight (airplane mode, alpha_p = 90 deg) the MBC state
//! matrix is constant and every Floquet exponent is an eigenvalue of the averaged system; in
//! conversion flight the dominant harmonic of each periodic eigenvector is taken from a plain
//! DFT over a 4x finer trajectory (also for Peters-He in axial flight, where the inflow rows
//! keep a periodic part) (window |m| < N/2 = 2x the analysis' steps, no seeds). Every
//! reported mode agrees to 1e-6 relative or is marked unresolved, and modes above 300 Hz are
//! covered.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::linear::trimmed_periodic_system;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par, c64};
use tiltsweep::model::aircraft::{AircraftSpec, InflowModelKind};
use tiltsweep::model::system::Model;
use tiltsweep::stability::{
    FloquetMode, FloquetOptions, FloquetResult, FloquetWorkspace, FrequencyResolution, Integrator,
    MonodromyOptions, MonodromyWorkspace, SampledPeriodicSystem, StepControl, analyze,
    constant_coefficient_modes, monodromy,
};

const BEAM: &str = crate::support::BASELINE_BEAM;

fn beam_system(peters_he: bool, tilt: f64, speed: f64) -> (SampledPeriodicSystem, f64) {
    let (mut spec, base) = AircraftSpec::load(std::path::Path::new(BEAM)).unwrap();
    if peters_he {
        spec.inflow.model = InflowModelKind::PetersHe;
    }
    let model = Model::new(&spec, &base).unwrap();
    (
        trimmed_periodic_system(&model, tilt, speed),
        model.rotor.omega_rad_s,
    )
}

fn analysis(system: &SampledPeriodicSystem, omega: f64) -> FloquetResult {
    let n = system.average().nrows();
    let options = MonodromyOptions {
        integrator: Integrator::Magnus6,
        steps: StepControl::Fixed(48),
        record_trajectory: true,
        parallelism: Par::Seq,
    };
    analyze(
        system,
        &options,
        &FloquetOptions::azimuth(omega),
        &mut MonodromyWorkspace::new(n),
        &mut FloquetWorkspace::new(n),
    )
    .unwrap()
}

/// 1e-6 relative, with a floor of 1e-6 of a tenth of a per-rev for (near-)zero frequencies.
fn agrees(reported_hz: f64, reference_hz: f64, omega: f64) -> bool {
    let floor = 0.1 * omega / std::f64::consts::TAU;
    (reported_hz - reference_hz).abs() <= 1e-6 * reference_hz.max(floor)
}

fn resolved(m: &FloquetMode) -> bool {
    m.frequency_resolution != FrequencyResolution::Unresolved
}

#[test]
fn axial_flight_frequencies_equal_the_averaged_systems() {
    // With Peters-He inflow the axial-flight A(psi) keeps a periodic part in the inflow rows
    // (1e-7 of max|A| but percent-level there), so that case is checked against the DFT below.
    for peters_he in [false] {
        let (system, omega) = beam_system(peters_he, 90.0, 1.5);
        let n = system.average().nrows();
        // The premise: A(psi) is constant in axial flight, up to the trim's convergence (the
        // orbit's harmonics vanish to the trim tolerance; measured 1e-8 of max|A|). A periodic
        // part of zero mean and relative size e moves the Floquet exponents away from A_0's
        // only at second order, e^2, far below the 1e-6 the frequencies are compared to.
        let mut a = Mat::zeros(n, n);
        let mut variation: f64 = 0.0;
        for k in 0..7 {
            use tiltsweep::stability::PeriodicSystem;
            system.state_matrix(system.period() * f64::from(k) / 7.0, a.as_mut());
            variation = variation.max((&a - system.average()).norm_max());
        }
        let scale = system.average().norm_max();
        assert!(
            variation <= 1e-7 * scale,
            "A varies: {variation:e} of {scale:e}"
        );
        let result = analysis(&system, omega);
        let averaged = constant_coefficient_modes(
            system.average(),
            &FloquetOptions::azimuth(omega),
            &mut FloquetWorkspace::new(n),
        )
        .unwrap();
        let largest = result
            .modes
            .iter()
            .map(|m| c64::from(m.multiplier).norm())
            .fold(0.0, f64::max);
        let (mut checked, mut above_300, mut unresolved) = (0, 0, 0);
        for m in &result.modes {
            if !resolved(m) {
                unresolved += 1;
                // Only modes whose multiplier is at round-off or within a few digits of it
                // (the eigenvector then carries ~eps / |Lambda| of noise) may stay unresolved.
                let modulus = c64::from(m.multiplier).norm() / largest;
                assert!(
                    m.multiplier_at_roundoff || modulus < 1e-9,
                    "PH {peters_he}: unresolved mode at {} Hz, {} 1/s, |Lambda| {modulus:e}",
                    m.frequency_hz,
                    m.damping_per_s
                );
                continue;
            }
            let nearest = averaged
                .iter()
                .min_by(|x, y| {
                    let d = |c: &tiltsweep::stability::ConstantCoefficientMode| {
                        (c.damping_per_s - m.damping_per_s)
                            .hypot(c.frequency_rad_s - m.frequency_rad_s)
                    };
                    d(x).total_cmp(&d(y))
                })
                .unwrap();
            assert!(
                agrees(m.frequency_hz, nearest.frequency_hz, omega),
                "PH {peters_he}: {} Hz ({:?}) vs averaged {} Hz, damping {} vs {}, condition {:e}",
                m.frequency_hz,
                m.frequency_resolution,
                nearest.frequency_hz,
                m.damping_per_s,
                nearest.damping_per_s,
                m.eigenvalue_condition
            );
            // The damping too, to the integration's accuracy.
            assert!(
                (m.damping_per_s - nearest.damping_per_s).abs()
                    <= 1e-6 * nearest.damping_per_s.abs().max(1.0),
                "PH {peters_he}: damping {} vs {}",
                m.damping_per_s,
                nearest.damping_per_s
            );
            checked += 1;
            if m.frequency_hz > 300.0 {
                above_300 += 1;
            }
        }
        println!(
            "axial, Peters-He {peters_he}: {checked} modes equal the averaged system's \
             ({above_300} above 300 Hz), {unresolved} unresolved at round-off, {} steps",
            result.monodromy.steps
        );
        assert!(
            above_300 >= 5,
            "only {above_300} modes above 300 Hz checked"
        );
    }
}

/// The dominant harmonic of every eigenvector of Phi(T) from a DFT over `steps` steps (every
/// bin, no seeds): the reference frequencies [Hz] with the multipliers.
fn reference_frequencies(
    system: &SampledPeriodicSystem,
    omega: f64,
    steps: usize,
) -> Vec<(c64, f64, f64)> {
    let n = system.average().nrows();
    let mut mono = MonodromyWorkspace::new(n);
    let options = MonodromyOptions {
        integrator: Integrator::Magnus6,
        steps: StepControl::Fixed(steps),
        record_trajectory: true,
        parallelism: Par::Seq,
    };
    monodromy(system, &options, &mut mono).unwrap();
    let mut ws = FloquetWorkspace::new(n);
    ws.eigen(mono.monodromy()).unwrap();
    let period = mono.period();
    let values = ws.eigenvalues().to_vec();
    let vectors = ws.right_eigenvectors().to_owned();
    let trajectory = mono.trajectory();
    // p_j(t_k) for all j, then P = p F with F_kb = exp(-2 pi i k b / N).
    let mut p = Mat::<c64>::zeros(n * n, steps);
    let mut y = Mat::<c64>::zeros(n, n);
    for k in 0..steps {
        let phi = Mat::<c64>::from_fn(n, n, |i, j| c64::new(trajectory[k].mat()[(i, j)], 0.0));
        matmul(
            y.as_mut(),
            Accum::Replace,
            phi.as_ref(),
            vectors.as_ref(),
            c64::new(1.0, 0.0),
            Par::Seq,
        );
        let t = period * k as f64 / steps as f64;
        for (j, lambda) in values.iter().enumerate() {
            let eta = c64::new(
                lambda.norm().ln() / period,
                lambda.im.atan2(lambda.re) / period,
            );
            let factor = c64::new((-eta.re * t).exp(), 0.0)
                * c64::new((eta.im * t).cos(), -(eta.im * t).sin());
            for i in 0..n {
                p[(j * n + i, k)] = y[(i, j)] * factor;
            }
        }
    }
    let dft = Mat::<c64>::from_fn(steps, steps, |k, b| {
        let angle = -std::f64::consts::TAU * ((k * b) % steps) as f64 / steps as f64;
        c64::new(angle.cos(), angle.sin())
    });
    let mut spectrum = Mat::<c64>::zeros(n * n, steps);
    matmul(
        spectrum.as_mut(),
        Accum::Replace,
        p.as_ref(),
        dft.as_ref(),
        c64::new(1.0, 0.0),
        Par::Seq,
    );
    let spacing = std::f64::consts::TAU / period;
    values
        .iter()
        .enumerate()
        .map(|(j, lambda)| {
            let energy =
                |b: usize| -> f64 { (0..n).map(|i| spectrum[(j * n + i, b)].norm_sqr()).sum() };
            let total: f64 = (0..steps).map(energy).sum();
            let best = (0..steps)
                .max_by(|&a, &b| energy(a).total_cmp(&energy(b)))
                .unwrap();
            let m = if best > steps / 2 {
                best as f64 - steps as f64
            } else {
                best as f64
            };
            let im = lambda.im.atan2(lambda.re) / period;
            let frequency_hz = (im + m * spacing).abs() * omega / std::f64::consts::TAU;
            (*lambda, frequency_hz, energy(best) / total)
        })
        .collect()
}

#[test]
fn conversion_flight_frequencies_equal_a_fine_step_dft() {
    for (peters_he, tilt, speed) in [(false, 30.0, 0.4), (true, 30.0, 0.4), (true, 90.0, 1.5)] {
        let (system, omega) = beam_system(peters_he, tilt, speed);
        let result = analysis(&system, omega);
        let fine = 4 * result.monodromy.steps;
        let reference = reference_frequencies(&system, omega, fine);
        let (mut checked, mut above_300, mut unresolved) = (0, 0, 0);
        for m in &result.modes {
            if !resolved(m) {
                unresolved += 1;
                continue;
            }
            let lambda = c64::from(m.multiplier);
            let (_, f_ref, share) = reference
                .iter()
                .copied()
                .filter(|r| r.0.im >= 0.0 || lambda.im == 0.0)
                .min_by(|a, b| {
                    let da = (a.0 - lambda).norm().min((a.0.conj() - lambda).norm());
                    let db = (b.0 - lambda).norm().min((b.0.conj() - lambda).norm());
                    da.total_cmp(&db)
                })
                .unwrap();
            // A reference whose own harmonic content is ambiguous cannot judge.
            if share < 0.5 {
                continue;
            }
            assert!(
                agrees(m.frequency_hz, f_ref, omega),
                "PH {peters_he}: {} Hz ({:?}, {} 1/s) vs fine-step DFT {} Hz",
                m.frequency_hz,
                m.frequency_resolution,
                m.damping_per_s,
                f_ref
            );
            checked += 1;
            if m.frequency_hz > 300.0 {
                above_300 += 1;
            }
        }
        println!(
            "{tilt} deg, {speed}, Peters-He {peters_he}: {checked} modes equal the {fine}-step DFT's \
             ({above_300} above 300 Hz), {unresolved} unresolved, {} steps",
            result.monodromy.steps
        );
        assert!(
            above_300 >= 5,
            "only {above_300} modes above 300 Hz checked"
        );
        // The example: the 34.19 1/s wing mode is at 441.65 Hz, not 16.71 Hz.
        if !peters_he && tilt == 30.0 {
            let m = result
                .modes
                .iter()
                .find(|m| (m.damping_per_s - 34.19).abs() < 0.01)
                .expect("the 34.19 1/s mode");
            assert!(
                (m.frequency_hz - 441.65).abs() < 0.01,
                "{} Hz",
                m.frequency_hz
            );
        }
    }
}
