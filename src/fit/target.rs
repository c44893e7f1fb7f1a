//! Measuring a target on one candidate: its small sweep run through the study layer
//! ([`crate::sweep::study::run_target_sweep`]: the engine's continuation segments, warm-started
//! trims along a line, the modes tracked and named as `tiltsweep run` tracks them), its
//! zero-damping crossings found by [`find_boundaries`], then the wanted quantity read off.

use serde::{Deserialize, Serialize};

use super::spec::{FittedKey, ModeQuantity, Target, TargetKind};
use crate::sweep::input::keypath;
use crate::sweep::input::spec::SweepSpec;
use crate::sweep::results::boundaries::find_boundaries;
use crate::sweep::results::tracked::TrackedSweep;
use crate::sweep::running::record::PointRecord;
use crate::sweep::study::StudyError;

/// What one target gave on one candidate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TargetOutcome {
    /// The measured value (`None` when the target could not be measured).
    pub value: Option<f64>,
    /// (value - wanted) / tolerance (`None` when not measured).
    pub residual: Option<f64>,
    /// What the target adds to the objective: weight x residual^2, or weight x the failure
    /// penalty (plus a guide, see [`evaluate_target`]) when it could not be measured.
    pub contribution: f64,
    /// Why it could not be measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
}

/// The target's sweep with the candidate's values of the fitted keys.
pub fn candidate_sweep(
    target: &Target,
    keys: &[FittedKey],
    values: &[f64],
) -> Result<SweepSpec, String> {
    let mut sweep = target.sweep.clone();
    for (key, x) in keys.iter().zip(values) {
        keypath::set_existing(&mut sweep.aircraft, &key.key, &toml::Value::Float(*x))
            .map_err(|reason| format!("{}: {reason}", key.key))?;
    }
    Ok(sweep)
}

/// Runs a sweep on one thread and tracks its modes ([`crate::sweep::study::run_target_sweep`]);
/// `None` records are points that failed.
pub fn run_small_sweep(
    sweep: &SweepSpec,
) -> Result<(Vec<Option<PointRecord>>, TrackedSweep), String> {
    crate::sweep::study::run_target_sweep(sweep).map_err(|e| match e {
        StudyError::Failed { step, source } if step == "tracking" => format!("tracking: {source}"),
        StudyError::Failed { source, .. } => source.to_string(),
        StudyError::Input(e) => e.to_string(),
    })
}

/// Measures `target` with the fitted keys at `values`. A target that cannot be measured (no
/// trim, no mode of that name, no crossing) is a failure that adds `weight x failure_penalty`;
/// a crossing that is not found adds the square of the named mode's damping nearest zero on
/// the line (1/s) on top, so that the search is led toward a crossing.
#[must_use]
pub fn evaluate_target(
    target: &Target,
    keys: &[FittedKey],
    values: &[f64],
    failure_penalty: f64,
) -> TargetOutcome {
    let failed = |reason: String, guide: f64| TargetOutcome {
        value: None,
        residual: None,
        contribution: target.weight * (failure_penalty + guide),
        failure: Some(reason),
    };
    let sweep = match candidate_sweep(target, keys, values) {
        Ok(s) => s,
        Err(reason) => return failed(reason, 0.0),
    };
    let (records, tracked) = match run_small_sweep(&sweep) {
        Ok(r) => r,
        Err(reason) => return failed(reason, 0.0),
    };
    let measured = match &target.kind {
        TargetKind::Crossing {
            mode,
            axis,
            direction,
            value,
            component_match,
        } => measure_crossing(
            &sweep,
            &records,
            &tracked,
            &ModeName {
                name: mode,
                component_match: *component_match,
            },
            axis,
            *direction,
            *value,
        ),
        TargetKind::Mode { mode, quantity, .. } => {
            measure_mode(&records, &tracked, mode, *quantity).map_err(|r| (r, 0.0))
        }
        TargetKind::FrequencyOrder { modes } => {
            measure_order(&records, &tracked, modes).map_err(|r| (r, 0.0))
        }
        TargetKind::DampingTrend { mode, axis, .. } => {
            measure_trend(&sweep, &records, &tracked, mode, axis).map_err(|r| (r, 0.0))
        }
    };
    match measured {
        Ok(x) => {
            let r = target.kind.residual(x, target.tolerance);
            TargetOutcome {
                value: Some(x),
                residual: Some(r),
                contribution: target.weight * r * r,
                failure: None,
            }
        }
        Err((reason, guide)) => failed(reason, guide),
    }
}

/// The first point's record, or why it failed.
fn first_point(records: &[Option<PointRecord>]) -> Result<&PointRecord, String> {
    let record = records
        .first()
        .and_then(Option::as_ref)
        .ok_or_else(|| "the point was not evaluated".to_string())?;
    match &record.outcome {
        crate::sweep::running::record::PointOutcome::Failed { stage, reason } => {
            Err(format!("{stage}: {reason}"))
        }
        crate::sweep::running::record::PointOutcome::Ok { .. } => Ok(record),
    }
}

/// The name a target looks for, and whether coupled branches of it count.
struct ModeName<'a> {
    name: &'a str,
    component_match: bool,
}

impl ModeName<'_> {
    /// Whether a branch label is this mode: the same name, or (component matching) a name
    /// whose `+`-joined components include it.
    fn matches(&self, label: &str) -> bool {
        label == self.name || (self.component_match && label.split('+').any(|c| c == self.name))
    }
}

/// The least-squares slope of the named mode's damping (1/s) against the line's coordinate,
/// over the points where the mode is found and not at round-off (at least two).
fn measure_trend(
    sweep: &SweepSpec,
    records: &[Option<PointRecord>],
    tracked: &TrackedSweep,
    name: &str,
    axis: &str,
) -> Result<f64, String> {
    let mut samples: Vec<(f64, f64)> = Vec::new();
    let mut failed = 0_usize;
    for (id, record) in records.iter().enumerate() {
        let Some(record) = record.as_ref().filter(|r| r.is_ok()) else {
            failed += 1;
            continue;
        };
        let Some(&x) = sweep.grid.point(id).coords().get(axis) else {
            return Err(format!("the target's sweep has no axis {axis}"));
        };
        if let Ok(k) = mode_index(tracked, id, name)
            && !tracked.is_roundoff(id, k)
        {
            let d = record.modes()[k].damping_per_s;
            if d.is_finite() {
                samples.push((x, d));
            }
        }
    }
    if samples.len() < 2 {
        return Err(format!(
            "{name} is found at {} point(s) along {axis}{}: a trend needs two",
            samples.len(),
            if failed > 0 {
                format!(" ({failed} points failed)")
            } else {
                String::new()
            }
        ));
    }
    Ok(least_squares_slope(&samples))
}

/// The slope of the least-squares line through `(x, y)` samples (at least two distinct x).
#[must_use]
pub fn least_squares_slope(samples: &[(f64, f64)]) -> f64 {
    #[allow(clippy::cast_precision_loss)]
    let n = samples.len() as f64;
    let mean_x = samples.iter().map(|s| s.0).sum::<f64>() / n;
    let mean_y = samples.iter().map(|s| s.1).sum::<f64>() / n;
    let sxy: f64 = samples
        .iter()
        .map(|s| (s.0 - mean_x) * (s.1 - mean_y))
        .sum();
    let sxx: f64 = samples.iter().map(|s| (s.0 - mean_x).powi(2)).sum();
    sxy / sxx
}

/// The index of the mode named `name` at point `id`, or a failure listing the names there.
fn mode_index(tracked: &TrackedSweep, id: usize, name: &str) -> Result<usize, String> {
    let labels = tracked
        .labels
        .get(id)
        .and_then(Option::as_ref)
        .ok_or_else(|| "no tracked modes at the point".to_string())?;
    labels.iter().position(|l| l == name).ok_or_else(|| {
        let mut names: Vec<&str> = labels
            .iter()
            .enumerate()
            .filter(|(k, _)| !tracked.is_roundoff(id, *k))
            .map(|(_, l)| l.as_str())
            .collect();
        names.sort_unstable();
        format!("no mode named {name:?} (modes: {})", names.join(", "))
    })
}

fn measure_mode(
    records: &[Option<PointRecord>],
    tracked: &TrackedSweep,
    name: &str,
    quantity: ModeQuantity,
) -> Result<f64, String> {
    let record = first_point(records)?;
    let k = mode_index(tracked, 0, name)?;
    let mode = &record.modes()[k];
    let x = match quantity {
        ModeQuantity::DampingPerS => mode.damping_per_s,
        ModeQuantity::DampingRatio => mode.damping_ratio.unwrap_or(f64::NAN),
        ModeQuantity::FrequencyHz => mode.frequency_hz,
        ModeQuantity::FrequencyPerRev => mode.frequency_per_rev,
    };
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("{name}: {} is not finite", quantity.key()))
    }
}

/// The ordering's violation in Hz: the sum over neighbouring names of how far the first's
/// frequency lies above the second's (0 when the order holds).
fn measure_order(
    records: &[Option<PointRecord>],
    tracked: &TrackedSweep,
    names: &[String],
) -> Result<f64, String> {
    let record = first_point(records)?;
    let mut frequencies = Vec::with_capacity(names.len());
    for name in names {
        let k = mode_index(tracked, 0, name)?;
        frequencies.push(record.modes()[k].frequency_hz);
    }
    Ok(frequencies.windows(2).map(|w| (w[0] - w[1]).max(0.0)).sum())
}

/// The crossing of `name` along `axis` nearest the wanted coordinate; when there is none, the
/// reason and the square of the mode's damping nearest zero on the line (1/s).
fn measure_crossing(
    sweep: &SweepSpec,
    records: &[Option<PointRecord>],
    tracked: &TrackedSweep,
    mode: &ModeName<'_>,
    axis: &str,
    direction: Option<crate::sweep::results::boundaries::CrossingDirection>,
    wanted: f64,
) -> Result<f64, (String, f64)> {
    let name = mode.name;
    let crossings = find_boundaries(&sweep.grid, records, tracked);
    let best = crossings
        .iter()
        .filter(|c| mode.matches(&c.mode) && c.axis == axis)
        .filter(|c| direction.is_none_or(|d| c.direction == d))
        .min_by(|a, b| {
            (a.coordinate - wanted)
                .abs()
                .total_cmp(&(b.coordinate - wanted).abs())
        });
    if let Some(c) = best {
        return Ok(c.coordinate);
    }
    let failed = records.iter().flatten().filter(|r| !r.is_ok()).count();
    let mut nearest: Option<f64> = None;
    for (id, record) in records.iter().enumerate() {
        let Some(record) = record.as_ref().filter(|r| r.is_ok()) else {
            continue;
        };
        let Some(labels) = tracked.labels.get(id).and_then(Option::as_ref) else {
            continue;
        };
        for (k, label) in labels.iter().enumerate() {
            if !mode.matches(label) || tracked.is_roundoff(id, k) {
                continue;
            }
            let d = record.modes()[k].damping_per_s;
            if d.is_finite() && nearest.is_none_or(|n| d.abs() < n.abs()) {
                nearest = Some(d);
            }
        }
    }
    let line = sweep
        .grid
        .axes
        .iter()
        .find(|a| a.name == axis)
        .map(|a| {
            format!(
                "{}..{}",
                a.values.first().copied().unwrap_or(f64::NAN),
                a.values.last().copied().unwrap_or(f64::NAN)
            )
        })
        .unwrap_or_default();
    let reason = match nearest {
        Some(d) => format!(
            "{name} does not cross zero damping along {axis} {line} (damping nearest zero {d:.4} 1/s{})",
            if failed > 0 {
                format!(", {failed} points failed")
            } else {
                String::new()
            }
        ),
        None => format!(
            "no mode named {name:?} along {axis} {line}{}",
            if failed > 0 {
                format!(" ({failed} points failed)")
            } else {
                String::new()
            }
        ),
    };
    Err((reason, nearest.map_or(0.0, |d| d * d)))
}
