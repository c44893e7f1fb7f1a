//! Stability boundaries on synthetic damping fields whose zero sets are known.
#![allow(clippy::unwrap_used, clippy::missing_panics_doc)]

use tiltsweep::sweep::results::boundaries::{
    CrossingDirection, RefineError, crossings_along, refine_crossing,
};

#[derive(Debug, thiserror::Error)]
#[error("evaluation failed")]
struct EvalError;

#[test]
fn linear_damping_is_located_exactly() {
    // d(x) = 0.3 - 0.5 x: zero at 0.6, stable before.
    let xs: Vec<f64> = (0..11).map(|i| 0.1 * i as f64).collect();
    let d: Vec<Option<f64>> = xs.iter().map(|x| Some(0.3 - 0.5 * x)).collect();
    let c = crossings_along(&xs, &d);
    assert_eq!(c.len(), 1);
    assert_eq!(c[0].before, 5);
    assert!((c[0].coordinate - 0.6).abs() < 1e-15);
    assert_eq!(c[0].direction, CrossingDirection::StableToUnstable);
    // Reversed axis order: same crossing, same direction along increasing coordinate.
    let xs_rev: Vec<f64> = xs.iter().rev().copied().collect();
    let d_rev: Vec<Option<f64>> = d.iter().rev().copied().collect();
    let c = crossings_along(&xs_rev, &d_rev);
    assert_eq!(c.len(), 1);
    assert!((c[0].coordinate - 0.6).abs() < 1e-15);
    assert_eq!(c[0].direction, CrossingDirection::StableToUnstable);
}

#[test]
fn quadratic_damping_within_the_interpolation_bound() {
    // d(x) = x^2 - 2 x + 0.5 has zeros at 1 -+ sqrt(0.5): unstable between them. Linear
    // interpolation misplaces a root by at most max|d''| h^2 / (8 |secant slope|).
    let h = 0.1;
    let xs: Vec<f64> = (0..=25).map(|i| h * i as f64).collect();
    let f = |x: f64| x * x - 2.0 * x + 0.5;
    let d: Vec<Option<f64>> = xs.iter().map(|&x| Some(f(x))).collect();
    let c = crossings_along(&xs, &d);
    assert_eq!(c.len(), 2);
    let roots = [1.0 - 0.5_f64.sqrt(), 1.0 + 0.5_f64.sqrt()];
    let directions = [
        CrossingDirection::StableToUnstable,
        CrossingDirection::UnstableToStable,
    ];
    for ((crossing, root), direction) in c.iter().zip(roots).zip(directions) {
        let (x0, x1) = (xs[crossing.before], xs[crossing.before + 1]);
        assert!(x0 <= root && root <= x1);
        let secant = (f(x1) - f(x0)) / h;
        let bound = 2.0 * h * h / (8.0 * secant.abs());
        assert!(
            (crossing.coordinate - root).abs() <= bound,
            "{crossing:?} vs {root}"
        );
        assert!(
            (crossing.coordinate - root).abs() > 1e-6,
            "the bound is not vacuous here"
        );
        assert_eq!(crossing.direction, direction);
    }
}

#[test]
fn gaps_and_exact_zeros() {
    let xs = [0.0, 1.0, 2.0, 3.0, 4.0];
    // A failed point between opposite signs: no crossing is interpolated across it.
    let d = [Some(1.0), None, Some(-1.0), Some(-1.0), Some(0.0)];
    assert!(
        crossings_along(&xs, &d).is_empty(),
        "0 counts as not stable"
    );
    // Exactly zero at a grid point: the crossing is at that point.
    let d = [Some(1.0), Some(0.0), Some(-1.0), Some(-2.0), Some(-3.0)];
    let c = crossings_along(&xs, &d);
    assert_eq!(c.len(), 1);
    assert_eq!(c[0].coordinate, 1.0);
}

#[test]
fn bisection_refines_to_the_tolerance() {
    let f = |x: f64| Ok::<f64, EvalError>(x.cos() - 0.5); // zero at pi/3, stable before
    let (a, b) = (1.0, 1.2);
    let r = refine_crossing((a, f(a).unwrap()), (b, f(b).unwrap()), 1e-10, 60, f).unwrap();
    assert!(r.bracket[1] - r.bracket[0] <= 1e-10);
    assert!(
        r.bracket[0] <= std::f64::consts::FRAC_PI_3 && std::f64::consts::FRAC_PI_3 <= r.bracket[1]
    );
    // Bisection halves the bracket each step: ceil(log2(0.2 / 1e-10)) evaluations.
    assert_eq!(r.evaluations, (0.2_f64 / 1e-10).log2().ceil() as usize);
    assert!((r.coordinate - std::f64::consts::FRAC_PI_3).abs() <= 1e-10);

    let err = refine_crossing((a, 1.0), (b, 2.0), 1e-10, 60, f).unwrap_err();
    assert!(matches!(err, RefineError::NotBracketed(..)));
    let err = refine_crossing((a, f(a).unwrap()), (b, f(b).unwrap()), 1e-10, 5, f).unwrap_err();
    assert!(
        matches!(err, RefineError::NotConverged { iterations: 5, .. }),
        "{err}"
    );
    let err = refine_crossing((a, 0.1), (b, -0.1), 1e-10, 60, |_| Err(EvalError)).unwrap_err();
    assert!(
        err.to_string().contains("evaluating the damping at 1.1"),
        "{err}"
    );
}
