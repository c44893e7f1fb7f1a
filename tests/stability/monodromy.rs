//! Monodromy integrators against closed forms: constant A (matrix exponential), Meissner's
//! square-wave equation, Mathieu transition curves, Liouville's formula, and the measured order
//! of convergence of each integrator.
#![allow(clippy::unwrap_used)]

use crate::support::linear::monodromy_matrix;
use faer::{Mat, MatRef};
use tiltsweep::stability::test_systems::{
    Mathieu, Meissner, RandomPeriodicSystem, exp_2x2, mul_2x2,
};
use tiltsweep::stability::{
    ConstantSystem, Integrator, MonodromyOptions, MonodromyWorkspace, PeriodicSystem,
    SampledPeriodicSystem, StabilityError, StepControl, monodromy,
};

const ALL: [Integrator; 3] = [Integrator::Rk4, Integrator::Magnus4, Integrator::Magnus6];

fn phi_of<S: PeriodicSystem>(system: &S, integrator: Integrator, steps: usize) -> Mat<f64> {
    monodromy_matrix(system, integrator, steps)
}

fn max_diff_2x2(phi: MatRef<'_, f64>, exact: [[f64; 2]; 2]) -> f64 {
    let mut d = 0.0_f64;
    for i in 0..2 {
        for j in 0..2 {
            d = d.max((phi[(i, j)] - exact[i][j]).abs());
        }
    }
    d
}

/// Constant A: Phi(T) = exp(A T), against the closed-form 2x2 exponential and against
/// V exp(D) V^-1 for a diagonalizable 4x4 with a complex pair.
#[test]
fn constant_system_gives_matrix_exponential() {
    let a = [[-0.1, 2.0], [-3.0, -0.2]];
    let period = 1.7;
    let exact = exp_2x2([
        [a[0][0] * period, a[0][1] * period],
        [a[1][0] * period, a[1][1] * period],
    ]);
    let system = ConstantSystem::new(
        faer::mat![[a[0][0], a[0][1]], [a[1][0], a[1][1]]].as_ref(),
        period,
    )
    .unwrap();
    let steps = 200;
    // RK4 on constant A is the degree-4 Taylor polynomial per step: local error at most
    // (h ||A||)^5 / 5! e^(h ||A||), amplified by at most e^(||A|| T) over N steps.
    // ||A||_2 <= ||A||_F = 3.607.
    let norm = 3.61_f64;
    let h = period / steps as f64;
    let bound =
        steps as f64 * (h * norm).powi(5) / 120.0 * (h * norm).exp() * (norm * period).exp();
    let rk4 = phi_of(&system, Integrator::Rk4, steps);
    let err_rk4 = max_diff_2x2(rk4.as_ref(), exact);
    assert!(err_rk4 < bound, "RK4 {err_rk4:e} vs bound {bound:e}");
    // Magnus: all commutators vanish, exp(hA)^N is exact up to round-off (~N eps).
    for integ in [Integrator::Magnus4, Integrator::Magnus6] {
        let phi = phi_of(&system, integ, 20);
        let err = max_diff_2x2(phi.as_ref(), exact);
        assert!(err < 100.0 * f64::EPSILON * 20.0, "{integ:?}: {err:e}");
    }

    // 4x4: A = V blockdiag([[s, w], [-w, s]], l3, l4) V^-1.
    let v = faer::mat![
        [1.0, 0.3, 0.0, 0.2],
        [0.1, 1.0, -0.4, 0.0],
        [0.0, 0.2, 1.0, 0.5],
        [-0.3, 0.0, 0.1, 1.0]
    ];
    let v_inv = {
        use faer::linalg::solvers::DenseSolveCore;
        v.as_ref().partial_piv_lu().inverse()
    };
    let (s, w, l3, l4): (f64, f64, f64, f64) = (-0.2, 5.0, 0.3, -1.1);
    let mut d = Mat::zeros(4, 4);
    d[(0, 0)] = s;
    d[(0, 1)] = w;
    d[(1, 0)] = -w;
    d[(1, 1)] = s;
    d[(2, 2)] = l3;
    d[(3, 3)] = l4;
    let a4 = &v * &d * &v_inv;
    let t: f64 = 2.0;
    let mut e = Mat::zeros(4, 4);
    let (sn, cs) = (w * t).sin_cos();
    e[(0, 0)] = (s * t).exp() * cs;
    e[(0, 1)] = (s * t).exp() * sn;
    e[(1, 0)] = -(s * t).exp() * sn;
    e[(1, 1)] = (s * t).exp() * cs;
    e[(2, 2)] = (l3 * t).exp();
    e[(3, 3)] = (l4 * t).exp();
    let exact4 = &v * &e * &v_inv;
    let system4 = ConstantSystem::new(a4.as_ref(), t).unwrap();
    for integ in [Integrator::Magnus4, Integrator::Magnus6] {
        let phi = phi_of(&system4, integ, 16);
        let err = (&phi - &exact4).norm_max();
        assert!(err < 1e-12, "{integ:?}: {err:e}");
    }
}

/// Meissner's equation: closed-form Phi(T) = exp(A2 T/2) exp(A1 T/2), to 1e-10 for every
/// integrator. Magnus samples A only at interior Gauss points, so with an even step count it is
/// exact on each constant half (round-off only); RK4 uses the left limit at step ends and has
/// global error C h^4 (at N = 4000, h = 1.6e-3: h^4 ~ 6e-12).
#[test]
fn meissner_monodromy_to_1e_10() {
    for (k1, k2, c) in [(1.5, 0.5, 0.0), (2.0, -0.3, 0.1), (0.2, 4.0, 0.05)] {
        let system = Meissner {
            stiffness_first_half: k1,
            stiffness_second_half: k2,
            damping: c,
            period: std::f64::consts::TAU,
        };
        let exact = system.exact_monodromy();
        for (integ, steps) in [
            (Integrator::Rk4, 4000),
            (Integrator::Magnus4, 64),
            (Integrator::Magnus6, 64),
        ] {
            let phi = phi_of(&system, integ, steps);
            let err = max_diff_2x2(phi.as_ref(), exact);
            assert!(err < 1e-10, "k = ({k1}, {k2}), c = {c}, {integ:?}: {err:e}");
        }
    }
    // Check of the closed form itself: the product rule against exp_2x2 over full period of a
    // constant system (k1 = k2).
    let same = Meissner {
        stiffness_first_half: 1.3,
        stiffness_second_half: 1.3,
        damping: 0.2,
        period: 2.0,
    };
    let direct = exp_2x2([[0.0, 2.0], [-1.3 * 2.0, -0.2 * 2.0]]);
    let prod = same.exact_monodromy();
    let half = exp_2x2([[0.0, 1.0], [-1.3, -0.2]]);
    assert!(
        max_diff_2x2(
            faer::mat![[prod[0][0], prod[0][1]], [prod[1][0], prod[1][1]]].as_ref(),
            direct
        ) < 1e-14
    );
    assert!(
        max_diff_2x2(
            faer::mat![[prod[0][0], prod[0][1]], [prod[1][0], prod[1][1]]].as_ref(),
            mul_2x2(half, half)
        ) < 1e-14
    );
}

/// Eigenvalues of a symmetric tridiagonal matrix below x (Sturm count of the LDL^T pivots).
fn count_below(diag: &[f64], off: &[f64], x: f64) -> usize {
    let mut count = 0;
    let mut d = 1.0;
    for i in 0..diag.len() {
        let o2 = if i == 0 { 0.0 } else { off[i - 1] * off[i - 1] };
        d = diag[i] - x - if i == 0 { 0.0 } else { o2 / d };
        if d == 0.0 {
            d = -1e-300;
        }
        if d < 0.0 {
            count += 1;
        }
    }
    count
}

/// The smallest eigenvalue of a symmetric tridiagonal matrix, by bisection (60 halvings).
fn lowest_eigenvalue(diag: &[f64], off: &[f64]) -> f64 {
    let bound = diag
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let left = if i > 0 { off[i - 1].abs() } else { 0.0 };
            let right = if i < off.len() { off[i].abs() } else { 0.0 };
            (d - left - right, d + left + right)
        })
        .fold((f64::MAX, f64::MIN), |acc, (lo, hi)| {
            (acc.0.min(lo), acc.1.max(hi))
        });
    let (mut lo, mut hi) = bound;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if count_below(diag, off, mid) >= 1 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Mathieu characteristic values from the Hill recurrences (truncated at 40 terms, exact to
/// round-off for q <= 5): a_0 (even, pi-periodic), b_1, a_1 (2 pi-periodic), b_2.
fn mathieu_characteristic(kind: &str, q: f64) -> f64 {
    let terms = 40;
    let (diag, mut off): (Vec<f64>, Vec<f64>) = match kind {
        "a0" => (
            (0..terms).map(|r| (2.0 * r as f64).powi(2)).collect(),
            vec![q; terms - 1],
        ),
        "b1" => (
            (0..terms)
                .map(|r| (2.0 * r as f64 + 1.0).powi(2) - if r == 0 { q } else { 0.0 })
                .collect(),
            vec![q; terms - 1],
        ),
        "a1" => (
            (0..terms)
                .map(|r| (2.0 * r as f64 + 1.0).powi(2) + if r == 0 { q } else { 0.0 })
                .collect(),
            vec![q; terms - 1],
        ),
        _ => (
            (1..=terms).map(|r| (2.0 * r as f64).powi(2)).collect(),
            vec![q; terms - 1],
        ),
    };
    if kind == "a0" {
        off[0] = 2.0_f64.sqrt() * q;
    }
    lowest_eigenvalue(&diag, &off)
}

#[test]
fn mathieu_characteristic_values_match_tables() {
    // Abramowitz & Stegun, Table 20.1, q = 1.
    for (kind, table) in [
        ("a0", -0.455_138_604),
        ("b1", -0.110_248_817),
        ("a1", 1.859_108_073),
        ("b2", 3.917_024_772),
    ] {
        let a = mathieu_characteristic(kind, 1.0);
        assert!((a - table).abs() < 2e-9, "{kind}(1) = {a} vs {table}");
    }
}

/// On a transition curve the multipliers are a double +1 (a_0, b_2: trace 2) or a double -1
/// (b_1, a_1: trace -2). Magnus 6 with 200 steps has error ~1e-13; the Hill values are exact
/// to round-off, so |trace -+ 2| < 1e-9 leaves a wide margin for d(trace)/da.
#[test]
fn mathieu_transition_curves_give_trace_plus_minus_two() {
    for q in [0.5, 1.0, 2.0, 5.0] {
        for (kind, trace) in [("a0", 2.0), ("b1", -2.0), ("a1", -2.0), ("b2", 2.0)] {
            let system = Mathieu {
                a: mathieu_characteristic(kind, q),
                q,
                damping: 0.0,
            };
            let phi = phi_of(&system, Integrator::Magnus6, 200);
            let tr = phi[(0, 0)] + phi[(1, 1)];
            assert!((tr - trace).abs() < 1e-9, "{kind}({q}): trace {tr}");
            // Just off the curve the trace moves: the test can fail.
            let off = Mathieu {
                a: system.a + 1e-3,
                ..system
            };
            let phi_off = phi_of(&off, Integrator::Magnus6, 200);
            assert!((phi_off[(0, 0)] + phi_off[(1, 1)] - trace).abs() > 1e-7);
        }
    }
}

/// Liouville: det Phi(T) = exp(int_0^T tr A dt). Mathieu with damping c: exp(-c pi); the random
/// 33-state system: exp(2 pi tr A0). Magnus preserves det exactly for the Gauss-quadrature
/// integral of the trace; the trig trace terms integrate to 0 over whole periods with an error
/// far below the tolerance at these step counts.
#[test]
fn liouville_determinant() {
    let mathieu = Mathieu {
        a: 1.3,
        q: 0.7,
        damping: 0.15,
    };
    let expected = (-0.15 * std::f64::consts::PI).exp();
    // RK4 does not preserve det: its error is O(h^4) (1.2e-10 at 400 steps), hence 1600.
    for (integ, steps) in [
        (Integrator::Rk4, 1600),
        (Integrator::Magnus4, 400),
        (Integrator::Magnus6, 400),
    ] {
        let phi = phi_of(&mathieu, integ, steps);
        let det = phi[(0, 0)] * phi[(1, 1)] - phi[(0, 1)] * phi[(1, 0)];
        assert!(
            (det - expected).abs() < 1e-10,
            "{integ:?}: {det} vs {expected}"
        );
    }
    let random = RandomPeriodicSystem::new(33, 7, 1.0);
    let trace: f64 = (0..33).map(|i| random.average()[(i, i)]).sum();
    let log_expected = std::f64::consts::TAU * trace;
    // RK4: O(h^4) error in ln det (9e-9 relative at 256 steps), hence 1024 steps.
    for (integ, steps) in [
        (Integrator::Rk4, 1024),
        (Integrator::Magnus4, 256),
        (Integrator::Magnus6, 256),
    ] {
        let phi = phi_of(&random, integ, steps);
        let log_det = phi.as_ref().determinant().abs().ln();
        // det > 0 for a fundamental matrix continuous from I.
        assert!(
            ((log_det - log_expected) / log_expected).abs() < 1e-9,
            "{integ:?}: ln det {log_det} vs {log_expected}"
        );
    }
}

/// Measured order of convergence from the step-halving sequence: with e_N = ||Phi_N - Phi_2N||,
/// p ~ log2(e_N / e_2N) approaches 4 (RK4, Magnus 4) and 6 (Magnus 6).
#[test]
fn measured_order_of_convergence() {
    let system = Mathieu {
        a: 2.3,
        q: 0.8,
        damping: 0.1,
    };
    for (integ, base) in [
        (Integrator::Rk4, 32),
        (Integrator::Magnus4, 16),
        (Integrator::Magnus6, 8),
    ] {
        let phis: Vec<Mat<f64>> = (0..4).map(|k| phi_of(&system, integ, base << k)).collect();
        let e: Vec<f64> = phis
            .windows(2)
            .map(|w| (&w[0] - &w[1]).norm_max())
            .collect();
        let orders: Vec<f64> = e.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        let expected = f64::from(integ.order());
        let last = *orders.last().unwrap();
        eprintln!("{integ:?}: measured orders {orders:?}");
        assert!(
            (last - expected).abs() < 0.3,
            "{integ:?}: differences {e:?}, orders {orders:?}"
        );
    }
}

/// Step doubling meets its target: the accepted Phi is within the tolerance of a far finer
/// reference, and the cap returns an error instead of running on.
#[test]
fn step_doubling_meets_target_or_errors() {
    let system = Mathieu {
        a: 2.3,
        q: 0.8,
        damping: 0.1,
    };
    let reference = phi_of(&system, Integrator::Magnus6, 1024);
    for integ in ALL {
        let mut ws = MonodromyWorkspace::new(2);
        let opts = MonodromyOptions {
            integrator: integ,
            steps: StepControl::Tolerance {
                relative_tolerance: 1e-9,
                initial_steps: 8,
                max_steps: 1 << 16,
            },
            record_trajectory: false,
            ..MonodromyOptions::default()
        };
        let report = monodromy(&system, &opts, &mut ws).unwrap();
        let rel = (ws.monodromy().to_owned() - &reference).norm_l2() / reference.norm_l2();
        // The Richardson estimate is asymptotically sharp; allow a factor 10.
        assert!(rel < 1e-8, "{integ:?}: {rel:e} with {report:?}");
        let capped = MonodromyOptions {
            steps: StepControl::Tolerance {
                relative_tolerance: 1e-15,
                initial_steps: 4,
                max_steps: 16,
            },
            ..opts
        };
        assert!(matches!(
            monodromy(&system, &capped, &mut ws),
            Err(StabilityError::AccuracyNotMet { .. })
        ));
    }
}

/// Sampled interpolation: exact for harmonics below N/2 at arbitrary t, passes through the
/// samples, and its average is the period mean.
#[test]
fn sampled_system_interpolates_exactly() {
    let random = RandomPeriodicSystem::new(5, 3, 0.5);
    for count in [3, 4, 7, 16] {
        let sampled = SampledPeriodicSystem::sample(&random, count).unwrap();
        let mut exact = Mat::zeros(5, 5);
        let mut interp = Mat::zeros(5, 5);
        for t in [0.0, 0.37, 1.9, 4.4, 6.1] {
            random.state_matrix(t, exact.as_mut());
            sampled.state_matrix(t, interp.as_mut());
            assert!(
                (&exact - &interp).norm_max() < 1e-13,
                "N = {count}, t = {t}"
            );
        }
        assert!((sampled.average().to_owned() - random.average()).norm_max() < 1e-14);
    }
    // With N = 2 the first harmonic is not representable: the interpolant still hits samples.
    let two = SampledPeriodicSystem::sample(&random, 2).unwrap();
    let mut exact = Mat::zeros(5, 5);
    let mut interp = Mat::zeros(5, 5);
    for t in [0.0, std::f64::consts::PI] {
        random.state_matrix(t, exact.as_mut());
        two.state_matrix(t, interp.as_mut());
        assert!((&exact - &interp).norm_max() < 1e-14);
    }
    // Monodromy of the sampled system equals that of the analytic one.
    let sampled = SampledPeriodicSystem::sample(&random, 8).unwrap();
    let a = phi_of(&random, Integrator::Magnus6, 64);
    let b = phi_of(&sampled, Integrator::Magnus6, 64);
    assert!((&a - &b).norm_max() < 1e-12 * a.norm_max());
}

#[test]
fn recorded_trajectory_starts_at_identity_and_ends_at_phi() {
    let system = Mathieu {
        a: 1.0,
        q: 0.3,
        damping: 0.0,
    };
    let mut ws = MonodromyWorkspace::new(2);
    let opts = MonodromyOptions {
        integrator: Integrator::Magnus4,
        steps: StepControl::Fixed(10),
        record_trajectory: true,
        ..MonodromyOptions::default()
    };
    monodromy(&system, &opts, &mut ws).unwrap();
    let traj = ws.trajectory();
    assert_eq!(traj.len(), 11);
    assert_eq!(traj[0].mat(), Mat::<f64>::identity(2, 2));
    assert_eq!(traj[10].mat(), ws.monodromy());
    // Wrong workspace size is an error, not a panic.
    let mut small = MonodromyWorkspace::new(3);
    assert!(matches!(
        monodromy(&system, &opts, &mut small),
        Err(StabilityError::DimensionMismatch { .. })
    ));
}
