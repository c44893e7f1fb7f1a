//! Bisection refinement of zero-damping crossings with an evaluator whose damping is known in
//! closed form and curved, so that linear interpolation on the grid is visibly wrong.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::synthetic::mode_report;
use std::collections::BTreeMap;
use std::sync::atomic::AtomicBool;
use tiltsweep::stability::tracking::TrackingOptions;
use tiltsweep::sweep::input::grid::GridPoint;
use tiltsweep::sweep::results::boundaries::find_boundaries;
use tiltsweep::sweep::results::refine::{BRACKET_FRACTION, refine_boundaries};
use tiltsweep::sweep::results::tracked::track_sweep;
use tiltsweep::sweep::running::engine::{
    EngineOptions, PointEvaluator, PointFailure, PointSolution, WarmStart, run_sweep,
};
use tiltsweep::sweep::running::record::{ModeReport, TrimRecord};

/// Damping d = 0.25 - mu^2 (1 + tilt/90): zero at mu = 0.5 / sqrt(1 + tilt/90).
fn damping(tilt: f64, mu: f64) -> f64 {
    0.25 - mu * mu * (1.0 + tilt / 90.0)
}

struct Curved;

impl PointEvaluator for Curved {
    type Scratch = ();
    fn new_scratch(&self) {}
    fn evaluate(
        &self,
        point: &GridPoint,
        _warm: Option<&WarmStart>,
        (): &mut (),
    ) -> Result<PointSolution, PointFailure> {
        let d = damping(point.tilt_deg, point.speed.value);
        let mode = |label: &str, f: f64, d: f64, shape: Vec<[f64; 2]>| ModeReport {
            shape,
            ..mode_report(label, f, f / 8.0, d, d / (2.0 * std::f64::consts::PI * f))
        };
        Ok(PointSolution {
            trim: TrimRecord {
                collective_deg: 0.0,
                cyclic_cos_deg: 0.0,
                cyclic_sin_deg: 0.0,
                thrust_coefficient: 0.0,
                coning_deg: 0.0,
                inflow_mean: 0.0,
                iterations: 0,
                residual_norm: 0.0,
                extras: BTreeMap::new(),
            },
            modes: vec![
                mode("wing.q2", 5.0, d, vec![[1.0, 0.0], [0.0, 0.0]]),
                mode("wing.q1", 6.0, 1.0, vec![[0.0, 0.0], [1.0, 0.0]]),
            ],
            warm: WarmStart(vec![]),
            timings_s: BTreeMap::new(),
            floquet: None,
        })
    }
}

#[test]
fn refined_crossings_are_within_the_bracket_tolerance_of_the_exact_zero() {
    let grid = crate::support::synthetic::grid(1, 4, 7); // tilt 0, 30, 60, 90; mu 0..0.6 by 0.1
    let sink = |_: &tiltsweep::sweep::running::record::PointRecord| Ok(());
    let run = run_sweep(
        &Curved,
        &grid,
        &EngineOptions::default(),
        &[],
        &AtomicBool::new(false),
        &sink,
        &|_| {},
    )
    .unwrap();
    let tracked = track_sweep(&grid, &run.records, &TrackingOptions::default()).unwrap();
    let mut boundaries = find_boundaries(&grid, &run.records, &tracked);
    let along_speed: Vec<_> = boundaries
        .iter()
        .filter(|b| b.axis == "speed_ratio")
        .collect();
    assert_eq!(along_speed.len(), 4, "one crossing per tilt line");
    // Linear interpolation of a parabola over h = 0.1 misses by ~h^2 f''/(8 f') ~ 2e-3.
    let interp_error = along_speed
        .iter()
        .map(|b| (b.coordinate - 0.5 / (1.0 + b.line["tilt_deg"] / 90.0).sqrt()).abs())
        .fold(0.0, f64::max);
    assert!(
        interp_error > 1e-3,
        "the test field must be curved enough: {interp_error}"
    );
    let refined = refine_boundaries(
        &Curved,
        &grid,
        &run.records,
        &tracked,
        &mut boundaries,
        &TrackingOptions::default(),
    );
    assert_eq!(refined, boundaries.len());
    for b in boundaries.iter().filter(|b| b.axis == "speed_ratio") {
        let exact = 0.5 / (1.0 + b.line["tilt_deg"] / 90.0).sqrt();
        assert!(b.refined);
        // The final bracket is narrower than BRACKET_FRACTION * h, and the zero lies inside it.
        assert!(
            (b.coordinate - exact).abs() <= BRACKET_FRACTION * 0.1,
            "{} vs {exact}",
            b.coordinate
        );
    }
}
