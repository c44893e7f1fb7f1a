//! Mode tracking applied to a sweep's records: one tracking per case over the grid's axes.

use serde::{Deserialize, Serialize};

use super::grid::Grid;
use super::record::PointRecord;
use crate::stability::tracking::{
    Disagreement, ModeSample, TrackingError, TrackingOptions, WeakMatch, track_grid,
};

/// What tracking found in one case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseTracking {
    /// Case name.
    pub case: String,
    /// Grid index of the point where labels were seeded.
    pub seed: Option<Vec<usize>>,
    /// Neighbouring points across lines whose matched modes disagree in label.
    pub disagreements: Vec<Disagreement>,
    /// Weak matches along the tracking tree.
    pub weak_matches: Vec<WeakMatch>,
}

/// Tracked labels for a whole sweep.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct TrackedSweep {
    /// By flat point id: the tracked label of each mode of the record (in record order).
    pub labels: Vec<Option<Vec<String>>>,
    /// Per case, what the tracking found.
    pub cases: Vec<CaseTracking>,
}

impl TrackedSweep {
    /// The tracked label of mode `mode` of point `id`.
    #[must_use]
    pub fn label(&self, id: usize, mode: usize) -> Option<&str> {
        self.labels.get(id)?.as_ref()?.get(mode).map(String::as_str)
    }
}

/// Tracks the modes of `records` (by flat id; `None` or failed points have no modes) over the
/// grid, case by case, along the grid's line axis. The evaluator's `label` of a mode is the
/// candidate and its largest participation share (`dominant_states[0]`) its dominance.
pub fn track_sweep(
    grid: &Grid,
    records: &[Option<PointRecord>],
    options: &TrackingOptions,
) -> Result<TrackedSweep, TrackingError> {
    let per_case = grid.points_per_case();
    let shape = grid.shape();
    let mut out = TrackedSweep {
        labels: vec![None; grid.len()],
        cases: Vec::with_capacity(grid.cases.len()),
    };
    for (case, name) in grid.cases.iter().enumerate() {
        let offset = case * per_case;
        let points: Vec<Option<Vec<ModeSample<'_>>>> = (0..per_case)
            .map(|k| {
                let record = records.get(offset + k)?.as_ref()?;
                if !record.is_ok() {
                    return None;
                }
                Some(
                    record
                        .modes()
                        .iter()
                        .map(|m| ModeSample {
                            frequency_hz: m.frequency_hz,
                            shape: &m.shape,
                            candidate_label: Some(m.label.as_str()),
                            dominance: m.label_share,
                        })
                        .collect(),
                )
            })
            .collect();
        let tracked = track_grid(&shape, grid.line_axis(), &points, options)?;
        for (k, labels) in tracked.labels.into_iter().enumerate() {
            out.labels[offset + k] = labels;
        }
        out.cases.push(CaseTracking {
            case: name.clone(),
            seed: tracked.seed,
            disagreements: tracked.disagreements,
            weak_matches: tracked.weak_matches,
        });
    }
    Ok(out)
}
