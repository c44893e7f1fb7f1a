//! What a fit writes: the fitted aircraft file (the input file with the fitted keys changed
//! and marked, its comments and layout kept, through `toml_edit`), `fit.json`, the
//! convergence chart and sweep files that redraw the targets with the fitted aircraft.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use toml_edit::{DocumentMut, Item, Value};

use crate::sweep::input::keypath::{self, EditSlot};

use super::search::FitResult;
use super::spec::{FitSpec, Scale, TargetKind};
use crate::plot::{ColourKey, LineChart, RenderOptions, Series, render_line_chart};

/// The fitted aircraft's file name in the output directory.
pub const FITTED_AIRCRAFT_FILE: &str = "aircraft_fitted.toml";
/// The result table's file name.
pub const FIT_JSON_FILE: &str = "fit.json";
/// The convergence chart's file name.
pub const CONVERGENCE_FILE: &str = "convergence.svg";
/// The folder of the sweep files that redraw the targets.
pub const SWEEPS_DIR: &str = "sweeps";

/// Sets the leaf at `path` of `document` to `new`, keeping its layout; a leaf on a line of
/// its own gets the comment `mark` in front of its old comment. Returns false when the path
/// is not in the document.
fn set_marked(document: &mut DocumentMut, path: &str, new: Value, mark: &str) -> bool {
    let Some(slot) = keypath::edit_slot_mut(document.as_table_mut(), path) else {
        return false;
    };
    match slot {
        EditSlot::Line(item) => {
            let mut new = new;
            if let Some(old) = item.as_value() {
                let prefix = old
                    .decor()
                    .prefix()
                    .and_then(|p| p.as_str())
                    .unwrap_or(" ")
                    .to_string();
                let old_suffix = old
                    .decor()
                    .suffix()
                    .and_then(|s| s.as_str())
                    .unwrap_or("")
                    .to_string();
                let mut bare = old.clone();
                bare.decor_mut().clear();
                let old_text = bare.to_string();
                let old_text = old_text.trim();
                let comment = old_suffix.trim().trim_start_matches('#').trim();
                let padding: String = old_suffix
                    .chars()
                    .take_while(|c| c.is_whitespace())
                    .collect();
                let padding = if padding.is_empty() {
                    " ".to_string()
                } else {
                    padding
                };
                let suffix = if comment.is_empty() {
                    format!("{padding}# {mark}; was {old_text}")
                } else {
                    format!("{padding}# {mark}; was {old_text}: {comment}")
                };
                new.decor_mut().set_prefix(prefix);
                new.decor_mut().set_suffix(suffix);
            }
            *item = Item::Value(new);
        }
        EditSlot::Inner(value) => {
            let decor = value.decor().clone();
            *value = new;
            *value.decor_mut() = decor;
        }
    }
    true
}

/// A TOML value as `toml_edit` writes it.
fn edit_value(value: &toml::Value) -> Option<Value> {
    let text = match value {
        toml::Value::String(s) => format!("{s:?}"),
        other => other.to_string(),
    };
    text.parse::<Value>().ok()
}

/// The bound text of a fitted key: `1000..30000, log`.
fn bound_text(min: f64, max: f64, scale: Scale) -> String {
    match scale {
        Scale::Linear => format!("{min}..{max}"),
        Scale::Log => format!("{min}..{max}, log scale"),
    }
}

/// The fitted aircraft file: the input aircraft text with the fit's fixed overrides and the
/// fitted keys at `values`, each marked on its line (`# FITTED (bound lo..hi)`), and a header
/// listing them.
pub fn fitted_aircraft_text(
    spec: &FitSpec,
    values: &[f64],
    fit_json: &Path,
) -> Result<String, String> {
    let mut document: DocumentMut = spec
        .aircraft_text
        .parse()
        .map_err(|e| format!("{}: {e}", spec.aircraft_file.display()))?;
    let mut header = format!(
        "# Fitted by `tiltsweep fit {}` (results: {}):\n",
        spec.file,
        fit_json.display()
    );
    for (path, value) in &spec.overrides {
        let new = edit_value(value).ok_or_else(|| format!("{path}: cannot write {value}"))?;
        if !set_marked(&mut document, path, new, "SET BY FIT (fixed override)") {
            return Err(format!("{path}: not in {}", spec.aircraft_file.display()));
        }
        let _ = writeln!(header, "#   {path} = {value} (fixed override of the fit)");
    }
    for (key, x) in spec.keys.iter().zip(values) {
        let bound = bound_text(key.min, key.max, key.scale);
        if !set_marked(
            &mut document,
            &key.key,
            Value::from(*x),
            &format!("FITTED (bound {bound})"),
        ) {
            return Err(format!(
                "{}: not in {}",
                key.key,
                spec.aircraft_file.display()
            ));
        }
        let _ = writeln!(
            header,
            "#   {} = {x} FITTED (bound {bound}; was {})",
            key.key, key.aircraft_value
        );
    }
    Ok(format!("{header}{document}"))
}

/// The result table as JSON.
#[must_use]
pub fn fit_json(spec: &FitSpec, result: &FitResult) -> serde_json::Value {
    let best = result.best_start();
    let keys: Vec<serde_json::Value> = spec
        .keys
        .iter()
        .zip(&best.values)
        .map(|(k, x)| {
            serde_json::json!({
                "key": k.key, "min": k.min, "max": k.max, "scale": k.scale,
                "start": k.start, "aircraft_value": k.aircraft_value, "fitted": x,
            })
        })
        .collect();
    let targets: Vec<serde_json::Value> = spec
        .targets
        .iter()
        .zip(&best.targets)
        .map(|(t, o)| {
            let (mode, axis) = match &t.kind {
                TargetKind::Crossing { mode, axis, .. }
                | TargetKind::DampingTrend { mode, axis, .. } => {
                    (serde_json::json!(mode), Some(axis.clone()))
                }
                TargetKind::Mode { mode, .. } => (serde_json::json!(mode), None),
                TargetKind::FrequencyOrder { modes } => (serde_json::json!(modes), None),
            };
            let trend = match &t.kind {
                TargetKind::DampingTrend { rises, .. } => {
                    Some(if *rises { "rises" } else { "falls" })
                }
                _ => None,
            };
            serde_json::json!({
                "name": t.name, "kind": t.kind.key(), "mode": mode, "along": axis, "trend": trend,
                "wanted": t.kind.wanted(), "value": o.value, "residual": o.residual,
                "difference": o.value.map(|v| v - t.kind.wanted()),
                "tolerance": t.tolerance, "weight": t.weight, "contribution": o.contribution,
                "met": t.kind.is_met(o.residual),
                "failure": o.failure,
            })
        })
        .collect();
    serde_json::json!({
        "fit_file": spec.file,
        "aircraft_file": spec.aircraft_file.display().to_string(),
        "fitted_aircraft": FITTED_AIRCRAFT_FILE,
        "fit_hash": spec.fit_hash,
        "objective": best.objective,
        "best_start": result.best,
        "evaluations": result.starts.iter().map(|s| s.evaluations).sum::<usize>(),
        "keys": keys,
        "targets": targets,
        "starts": result.starts,
        "options": spec.options,
    })
}

/// The convergence chart: per start, log10 of the least objective so far against the
/// evaluation number (floored at 1e-16, the objective's round-off).
pub fn convergence_svg(result: &FitResult) -> Result<String, String> {
    let mut chart = LineChart::new(
        "Fit convergence: least objective so far, per start",
        "evaluation of the start",
        "log10 objective",
    );
    for s in &result.starts {
        let mut best = f64::INFINITY;
        let points = s
            .trace
            .iter()
            .enumerate()
            .map(|(i, j)| {
                best = best.min(*j);
                (i as f64, Some(best.max(1e-16).log10()))
            })
            .collect();
        let name = if s.start == result.best {
            format!("start {} (best)", s.start)
        } else {
            format!("start {}", s.start)
        };
        chart
            .series
            .push(Series::new(name, ColourKey(s.start), points));
    }
    render_line_chart(&chart, &RenderOptions::default()).map_err(|e| e.to_string())
}

/// The sweep files that redraw the targets with the fitted aircraft (`aircraft` relative to
/// the sweeps folder): each target's own line or point, and each target's `figure` sweep file
/// with its aircraft replaced (comments kept). Returns (file name, text).
pub fn target_sweeps(spec: &FitSpec) -> Result<Vec<(String, String)>, String> {
    let aircraft = format!("../{FITTED_AIRCRAFT_FILE}");
    let mut out = Vec::new();
    for (i, t) in spec.targets.iter().enumerate() {
        let mut table = toml::Table::new();
        table.insert("aircraft".into(), toml::Value::String(aircraft.clone()));
        for (k, v) in &t.sweep_table {
            table.insert(k.clone(), v.clone());
        }
        let text = toml::to_string(&table).map_err(|e| e.to_string())?;
        out.push((
            format!("target-{i}.toml"),
            format!(
                "# Target {i} of {} ({}) with the fitted aircraft.\n{text}",
                spec.file, t.name
            ),
        ));
        if let Some(figure) = &t.figure {
            let name = figure.file_name().map_or_else(
                || format!("figure-{i}.toml"),
                |n| n.to_string_lossy().to_string(),
            );
            if out.iter().any(|(n, _)| *n == name) {
                continue;
            }
            let text = std::fs::read_to_string(figure)
                .map_err(|e| format!("{}: {e}", figure.display()))?;
            let mut document: DocumentMut = text
                .parse()
                .map_err(|e| format!("{}: {e}", figure.display()))?;
            // The new path in place of the old value (a path, or an inline table): the
            // comments around the key are kept.
            match document.get_mut("aircraft").and_then(Item::as_value_mut) {
                Some(value) => {
                    let decor = value.decor().clone();
                    *value = Value::from(aircraft.clone());
                    *value.decor_mut() = decor;
                }
                None => {
                    document.insert("aircraft", toml_edit::value(aircraft.clone()));
                }
            }
            out.push((
                name,
                format!(
                    "# {} with the aircraft fitted by {} (target {i}: {}).\n{document}",
                    figure.display(),
                    spec.file,
                    t.name
                ),
            ));
        }
    }
    Ok(out)
}

/// Writes `text` to `dir/name` through a temporary file and a rename.
pub fn write_file(dir: &Path, name: &str, text: &str) -> Result<PathBuf, String> {
    let path = dir.join(name);
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
    }
    crate::sweep::results::store::write_atomic(&path, text.as_bytes())
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}
