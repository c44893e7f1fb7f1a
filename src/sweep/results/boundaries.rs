//! Stability boundaries: where a tracked mode's damping crosses zero along a grid line.
//!
//! Between two neighbouring points of a line whose stability differs (stable means damping
//! `> 0`), the crossing is located by linear interpolation of the damping; it can be refined by
//! bisection through a callback that evaluates the damping at any coordinate of the line.
//! Points that failed break a line: no crossing is interpolated across them.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::tracked::TrackedSweep;
use crate::sweep::input::grid::Grid;
use crate::sweep::running::record::PointRecord;

/// Which way stability changes, in the direction of increasing coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CrossingDirection {
    /// Damping goes from positive to zero or below.
    StableToUnstable,
    /// Damping goes from zero or below to positive.
    UnstableToStable,
}

/// A zero crossing along one segment of a 1-D line: between entries `before` and `before + 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineCrossing {
    /// Index of the first bracketing point along the line.
    pub before: usize,
    /// Interpolated coordinate of zero damping.
    pub coordinate: f64,
    /// Direction, along increasing coordinate.
    pub direction: CrossingDirection,
}

/// Zero crossings of `damping` (per point, `None` where unknown) along a line with coordinates
/// `values` (strictly monotonic), by linear interpolation between bracketing points.
#[must_use]
pub fn crossings_along(values: &[f64], damping: &[Option<f64>]) -> Vec<LineCrossing> {
    let mut out = Vec::new();
    for k in 0..values
        .len()
        .saturating_sub(1)
        .min(damping.len().saturating_sub(1))
    {
        let (Some(d0), Some(d1)) = (damping[k], damping[k + 1]) else {
            continue;
        };
        if !(d0.is_finite() && d1.is_finite()) || (d0 > 0.0) == (d1 > 0.0) {
            continue;
        }
        let (x0, x1) = (values[k], values[k + 1]);
        // d0 and d1 differ in sign (or one is zero), so d0 - d1 != 0.
        let coordinate = x0 + (x1 - x0) * d0 / (d0 - d1);
        let stable_first = d0 > 0.0;
        let increasing = x1 > x0;
        let direction = if stable_first == increasing {
            CrossingDirection::StableToUnstable
        } else {
            CrossingDirection::UnstableToStable
        };
        out.push(LineCrossing {
            before: k,
            coordinate,
            direction,
        });
    }
    out
}

/// A stability boundary point: a mode of a case crossing zero damping along a grid line.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Crossing {
    /// Case name.
    pub case: String,
    /// The tracked branch's name (as in `modes.csv` and `summary.json` `tracking.branches`).
    pub mode: String,
    /// The axis the line runs along.
    pub axis: String,
    /// The line: the other axes' coordinates.
    pub line: BTreeMap<String, f64>,
    /// Grid index of the bracketing point before the crossing (in grid order).
    pub index_before: Vec<usize>,
    /// Coordinate of zero damping along `axis`.
    pub coordinate: f64,
    /// Damping (1/s) at the two bracketing points.
    pub damping_per_s: [f64; 2],
    /// Direction along increasing coordinate.
    pub direction: CrossingDirection,
    /// True when `coordinate` was refined by bisection.
    pub refined: bool,
}

/// Every zero crossing of every tracked branch of every case, along every grid line of every
/// axis with more than one value. Each crossing names its branch; modes at round-off
/// ([`TrackedSweep::is_roundoff`]) are left out (a line is broken at them as at a failed point).
#[must_use]
pub fn find_boundaries(
    grid: &Grid,
    records: &[Option<PointRecord>],
    tracked: &TrackedSweep,
) -> Vec<Crossing> {
    let shape = grid.shape();
    let mut out = Vec::new();
    for (case, case_name) in grid.cases.iter().enumerate() {
        // Labels present in this case, in first-seen order.
        let mut labels: Vec<String> = Vec::new();
        let per_case = grid.points_per_case();
        for id in case * per_case..(case + 1) * per_case {
            for label in tracked
                .labels
                .get(id)
                .and_then(Option::as_ref)
                .into_iter()
                .flatten()
            {
                if !labels.contains(label) {
                    labels.push(label.clone());
                }
            }
        }
        let damping_of = |id: usize, label: &str| -> Option<f64> {
            let record = records.get(id)?.as_ref()?;
            let k = tracked
                .labels
                .get(id)?
                .as_ref()?
                .iter()
                .position(|l| l == label)?;
            // A mode at round-off has no physical damping to cross zero with.
            if tracked.is_roundoff(id, k) {
                return None;
            }
            record.modes().get(k).map(|m| m.damping_per_s)
        };
        for (axis, axis_spec) in grid.axes.iter().enumerate() {
            if axis_spec.values.len() < 2 {
                continue;
            }
            // Line starts: every index with index[axis] == 0.
            for start in case * per_case..(case + 1) * per_case {
                let (_, index) = grid.case_and_index(start);
                if index[axis] != 0 {
                    continue;
                }
                let ids: Vec<usize> = (0..shape[axis])
                    .filter_map(|k| {
                        let mut i = index.clone();
                        i[axis] = k;
                        grid.id_of(case, &i)
                    })
                    .collect();
                let line: BTreeMap<String, f64> = grid
                    .axes
                    .iter()
                    .enumerate()
                    .filter(|(a, _)| *a != axis)
                    .map(|(a, ax)| (ax.name.clone(), ax.values[index[a]]))
                    .collect();
                for label in &labels {
                    let damping: Vec<Option<f64>> =
                        ids.iter().map(|&id| damping_of(id, label)).collect();
                    for c in crossings_along(&axis_spec.values, &damping) {
                        let mut index_before = index.clone();
                        index_before[axis] = c.before;
                        out.push(Crossing {
                            case: case_name.clone(),
                            mode: label.clone(),
                            axis: axis_spec.name.clone(),
                            line: line.clone(),
                            index_before,
                            coordinate: c.coordinate,
                            damping_per_s: [
                                damping[c.before].unwrap_or(f64::NAN),
                                damping[c.before + 1].unwrap_or(f64::NAN),
                            ],
                            direction: c.direction,
                            refined: false,
                        });
                    }
                }
            }
        }
    }
    out
}

/// Why a refinement stopped without a result.
#[derive(Debug, thiserror::Error)]
pub enum RefineError<E: std::error::Error + 'static> {
    /// The bracket's ends have the same stability.
    #[error("damping {0} and {1} at the bracket's ends do not bracket zero")]
    NotBracketed(f64, f64),
    /// The callback failed.
    #[error("evaluating the damping at {coordinate}: {source}")]
    Evaluation {
        /// Where.
        coordinate: f64,
        /// The callback's error.
        source: E,
    },
    /// The bracket did not shrink below the tolerance within the iteration cap.
    #[error("bracket [{lo}, {hi}] still wider than {tolerance} after {iterations} bisections")]
    NotConverged {
        /// Bracket end.
        lo: f64,
        /// Bracket end.
        hi: f64,
        /// Tolerance asked for.
        tolerance: f64,
        /// Bisections done.
        iterations: usize,
    },
}

/// A refined crossing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Refinement {
    /// Coordinate of zero damping (linear interpolation in the final bracket).
    pub coordinate: f64,
    /// The final bracket, no wider than the tolerance.
    pub bracket: [f64; 2],
    /// Evaluations of the callback.
    pub evaluations: usize,
}

/// Refines a zero crossing bracketed by `(x0, d0)` and `(x1, d1)` by bisection: `damping_at`
/// evaluates the mode's damping at a coordinate of the line. Stops when the bracket is no wider
/// than `tolerance`, or fails after `max_bisections`.
pub fn refine_crossing<E: std::error::Error + 'static>(
    (x0, d0): (f64, f64),
    (x1, d1): (f64, f64),
    tolerance: f64,
    max_bisections: usize,
    mut damping_at: impl FnMut(f64) -> Result<f64, E>,
) -> Result<Refinement, RefineError<E>> {
    if (d0 > 0.0) == (d1 > 0.0) || !d0.is_finite() || !d1.is_finite() {
        return Err(RefineError::NotBracketed(d0, d1));
    }
    let (mut lo, mut dlo, mut hi, mut dhi) = (x0, d0, x1, d1);
    let mut evaluations = 0;
    while (hi - lo).abs() > tolerance {
        if evaluations >= max_bisections {
            return Err(RefineError::NotConverged {
                lo,
                hi,
                tolerance,
                iterations: evaluations,
            });
        }
        let mid = 0.5 * (lo + hi);
        let dmid = damping_at(mid).map_err(|source| RefineError::Evaluation {
            coordinate: mid,
            source,
        })?;
        evaluations += 1;
        if (dmid > 0.0) == (dlo > 0.0) {
            lo = mid;
            dlo = dmid;
        } else {
            hi = mid;
            dhi = dmid;
        }
    }
    let coordinate = if dlo == dhi {
        0.5 * (lo + hi)
    } else {
        lo + (hi - lo) * dlo / (dlo - dhi)
    };
    Ok(Refinement {
        coordinate,
        bracket: [lo, hi],
        evaluations,
    })
}
