//! Bisection refinement of zero-damping crossings along the tilt and speed axes, evaluating new
//! points with the sweep's own evaluator and identifying the mode by its shape.

use crate::stability::tracking::{ModeSample, TrackingOptions, similarity};
use crate::sweep::input::grid::Grid;
use crate::sweep::results::boundaries::{Crossing, refine_crossing};
use crate::sweep::results::tracked::TrackedSweep;
use crate::sweep::running::engine::{PointEvaluator, PointFailure, WarmStart};
use crate::sweep::running::record::{ModeReport, PointOutcome, PointRecord};

/// Bisection stops when the bracket is narrower than this fraction of the grid spacing.
pub const BRACKET_FRACTION: f64 = 1e-3;

/// Bisections allowed per crossing (2^-12 < 1e-3).
const MAX_BISECTIONS: usize = 12;

/// A mode as the tracker's similarity sees it, without label or class (refinement compares
/// shapes and eigenvalues only).
fn unlabelled_sample(m: &ModeReport) -> ModeSample<'_> {
    ModeSample {
        frequency_hz: m.frequency_hz,
        damping_per_s: m.damping_per_s,
        shape: &m.shape,
        candidate_label: None,
        join_class: None,
        dominance: 0.0,
    }
}

/// Refines every crossing along the tilt or speed axis in place (`coordinate`, `refined`);
/// crossings along parameter axes, and those whose mode cannot be followed, keep their
/// interpolated coordinate. Returns how many were refined.
pub fn refine_boundaries<E: PointEvaluator>(
    evaluator: &E,
    grid: &Grid,
    records: &[Option<PointRecord>],
    tracked: &TrackedSweep,
    boundaries: &mut [Crossing],
    options: &TrackingOptions,
) -> usize {
    let mut scratch = evaluator.new_scratch();
    let mut refined = 0;
    for crossing in boundaries.iter_mut() {
        let Some(axis) = grid.axes.iter().position(|a| a.name == crossing.axis) else {
            continue;
        };
        let Some(case) = grid.cases.iter().position(|c| *c == crossing.case) else {
            continue;
        };
        if axis > 1 {
            continue;
        }
        let mut index_after = crossing.index_before.clone();
        index_after[axis] += 1;
        let (Some(id0), Some(id1)) = (
            grid.id_of(case, &crossing.index_before),
            grid.id_of(case, &index_after),
        ) else {
            continue;
        };
        let mode_of = |id: usize| {
            let rec = records.get(id)?.as_ref()?;
            let k = (0..rec.modes().len())
                .find(|&k| tracked.label(id, k) == Some(crossing.mode.as_str()))?;
            Some(&rec.modes()[k])
        };
        let (Some(m0), Some(m1)) = (mode_of(id0), mode_of(id1)) else {
            continue;
        };
        let warm = records[id0].as_ref().and_then(|r| match &r.outcome {
            PointOutcome::Ok { warm_start, .. } if !warm_start.is_empty() => {
                Some(WarmStart(warm_start.clone()))
            }
            _ => None,
        });
        let x0 = grid.axes[axis].values[crossing.index_before[axis]];
        let x1 = grid.axes[axis].values[index_after[axis]];
        let references = [m0, m1].map(unlabelled_sample);
        let damping_at = |x: f64| -> Result<f64, PointFailure> {
            let mut point = grid.point(id0);
            if axis == 0 {
                point.tilt_deg = x;
            } else {
                point.speed.value = x;
            }
            let solution = evaluator.evaluate(&point, warm.as_ref(), &mut scratch)?;
            solution
                .modes
                .iter()
                .map(|m| {
                    let sample = unlabelled_sample(m);
                    let s = references
                        .iter()
                        .map(|r| similarity(r, &sample, options))
                        .fold(0.0, f64::max);
                    (s, m.damping_per_s)
                })
                .max_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, d)| d)
                .ok_or_else(|| PointFailure::new("refine", "no modes at the refinement point"))
        };
        let tolerance = BRACKET_FRACTION * (x1 - x0).abs();
        if let Ok(r) = refine_crossing(
            (x0, m0.damping_per_s),
            (x1, m1.damping_per_s),
            tolerance,
            MAX_BISECTIONS,
            damping_at,
        ) {
            crossing.coordinate = r.coordinate;
            crossing.refined = true;
            refined += 1;
        }
    }
    refined
}
