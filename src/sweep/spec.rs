//! The sweep file: what to compute, and the one place where a grid point's inputs are formed.
//!
//! A sweep names an aircraft (a file relative to the sweep file, or an inline `[aircraft]`
//! table) with `[overrides]`, a `[grid]` of pylon tilt x speed x any aircraft parameters,
//! `[[case]]`s compared side by side (each with its own overrides), the `[trim]` target (fixed
//! or scheduled with tilt), `[charts]` and `[run]` defaults. Every key is documented in
//! `docs/sweeps.md`.
//!
//! Overrides and parameter values are applied to the aircraft parsed as a `toml::Value`, by
//! dotted key path, creating nothing: a path that does not exist in the aircraft is an error
//! naming the sweep file, the key and the value. The resulting value is handed to a deserialize
//! callback the model supplies, so this module needs to know nothing of the model's types.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::grid::{Axis, Grid, GridPoint, Shard, Speed, SpeedUnit};
use super::store::StoreIdentity;
use crate::model::input::{InputError, InputIssue, Validator, from_toml_error};

/// Largest number of values one axis may have.
pub const MAX_AXIS_VALUES: usize = 100_000;
/// Largest number of points a sweep may have (cases x axes).
pub const MAX_GRID_POINTS: usize = 10_000_000;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSweep {
    aircraft: toml::Value,
    #[serde(default)]
    overrides: toml::Table,
    grid: RawGrid,
    #[serde(default, rename = "case")]
    cases: Vec<RawCase>,
    trim: RawTrim,
    #[serde(default)]
    charts: RawCharts,
    #[serde(default)]
    run: RawRun,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGrid {
    tilt_deg: RawAxis,
    advance_ratio: Option<RawAxis>,
    speed_m_s: Option<RawAxis>,
    speed_knots: Option<RawAxis>,
    #[serde(default)]
    parameter: Vec<RawParameter>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAxis {
    start: Option<f64>,
    stop: Option<f64>,
    step: Option<f64>,
    values: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParameter {
    key: String,
    start: Option<f64>,
    stop: Option<f64>,
    step: Option<f64>,
    values: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCase {
    name: String,
    #[serde(default)]
    overrides: toml::Table,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTrim {
    thrust_coefficient: Option<toml::Value>,
    thrust_over_solidity: Option<toml::Value>,
    thrust_n: Option<toml::Value>,
    level_flight: Option<toml::Value>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCharts {
    vs: Option<Vec<String>>,
    frequency_damping: Option<bool>,
    map: Option<bool>,
    trim: Option<bool>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRun {
    jobs: Option<i64>,
    integrator_steps: Option<i64>,
}

/// One case: a name and the aircraft overrides that make it.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseSpec {
    /// Case name (unique).
    pub name: String,
    /// (dotted aircraft key path, value), applied after the sweep's `[overrides]`.
    pub overrides: Vec<(String, toml::Value)>,
}

/// Which thrust quantity the trim targets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ThrustQuantity {
    /// C_T.
    ThrustCoefficient,
    /// C_T / sigma.
    ThrustOverSolidity,
}

/// The trim target over the grid.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TrimSchedule {
    /// The same target everywhere.
    Fixed(f64),
    /// Linear interpolation in tilt between the given (tilt_deg, value) pairs.
    Tilt {
        /// Tilt angles in degrees, strictly increasing.
        tilt_deg: Vec<f64>,
        /// Target values at those angles.
        values: Vec<f64>,
    },
}

/// The `[trim]` table.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TrimSpec {
    /// The quantity targeted.
    pub quantity: ThrustQuantity,
    /// Its value over the grid.
    pub schedule: TrimSchedule,
    /// A thrust in physical units instead (`thrust_n` or `level_flight`): when present it is
    /// the target and `quantity`, `schedule` are unused.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thrust: Option<super::thrust_schedule::ThrustSchedule>,
}

/// The trim target at one point (besides zero first-harmonic flapping).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrimTarget {
    /// The quantity targeted.
    pub quantity: ThrustQuantity,
    /// Its value.
    pub value: f64,
}

impl TrimSpec {
    /// The target at a pylon tilt (degrees).
    #[must_use]
    pub fn target_at(&self, tilt_deg: f64) -> TrimTarget {
        let value = match &self.schedule {
            TrimSchedule::Fixed(v) => *v,
            TrimSchedule::Tilt {
                tilt_deg: xs,
                values,
            } => {
                let k = xs
                    .windows(2)
                    .position(|w| tilt_deg <= w[1])
                    .unwrap_or(xs.len().saturating_sub(2));
                let (x0, x1) = (xs[k], xs[k + 1]);
                let t = (tilt_deg - x0) / (x1 - x0);
                values[k] + t * (values[k + 1] - values[k])
            }
        };
        TrimTarget {
            quantity: self.quantity,
            value,
        }
    }
}

/// The `[charts]` table: which charts to draw.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ChartsSpec {
    /// Axes to draw frequency, damping (and trim) against.
    pub vs: Vec<String>,
    /// Frequency and damping charts.
    pub frequency_damping: bool,
    /// The tilt x speed map of the least-damped mode's damping.
    pub map: bool,
    /// Trim controls against the axes.
    pub trim: bool,
}

/// The `[run]` table: defaults of the run.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct RunSpec {
    /// Worker threads (`None`: one per core). Does not change results.
    pub jobs: Option<usize>,
    /// Integration steps per period of the Floquet integrator (`None`: the model's default).
    pub integrator_steps: Option<usize>,
}

/// Everything a point's evaluation needs, formed by the sweep specification.
#[derive(Clone, Debug, PartialEq)]
pub struct PointInputs<A> {
    /// The aircraft with the case's overrides and the point's parameter values.
    pub aircraft: A,
    /// Pylon tilt in degrees.
    pub tilt_deg: f64,
    /// Flight speed.
    pub speed: Speed,
    /// The trim target.
    pub trim: TrimTarget,
    /// Integration steps per period, if the sweep sets them.
    pub integrator_steps: Option<usize>,
}

/// A resolved, validated sweep specification.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSpec {
    /// The sweep file as named in messages.
    pub file: String,
    /// The aircraft file, `None` for an inline aircraft.
    pub aircraft_file: Option<PathBuf>,
    /// The aircraft after the sweep's `[overrides]`.
    pub aircraft: toml::Value,
    /// The sweep's `[overrides]` (already applied to `aircraft`).
    pub overrides: Vec<(String, toml::Value)>,
    /// Cases, at least one (`baseline` when the file has none).
    pub cases: Vec<CaseSpec>,
    /// The grid.
    pub grid: Grid,
    /// The trim target.
    pub trim: TrimSpec,
    /// Charts wanted.
    pub charts: ChartsSpec,
    /// Run defaults.
    pub run: RunSpec,
    hash: String,
}

/// Flattens a table of overrides (dotted keys, quoted or as nested tables) into key paths.
fn flatten(table: &toml::Table, prefix: &str, out: &mut Vec<(String, toml::Value)>) {
    for (key, value) in table {
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        match value {
            toml::Value::Table(t) => flatten(t, &path, out),
            _ => out.push((path, value.clone())),
        }
    }
}

fn show(value: &toml::Value) -> String {
    match value {
        toml::Value::String(s) => format!("{s:?}"),
        other => other.to_string(),
    }
}

/// The element of an array of tables that a path segment names: a numeric index, or the
/// element whose `name` key equals the segment (`wing.modes.q2.stiffness`).
fn array_element_index(items: &[toml::Value], segment: &str) -> Option<usize> {
    segment
        .parse::<usize>()
        .ok()
        .filter(|&i| i < items.len())
        .or_else(|| {
            items
                .iter()
                .position(|item| item.get("name").and_then(toml::Value::as_str) == Some(segment))
        })
}

/// Sets the existing leaf at dotted `path` in `root` to `value`, creating nothing. Returns the
/// reason on failure. Integers are accepted for floats; a segment into an array of tables is an
/// index or the `name` of an element.
pub fn set_by_path(root: &mut toml::Value, path: &str, value: &toml::Value) -> Result<(), String> {
    let mut node = root;
    let segments: Vec<&str> = path.split('.').collect();
    for (depth, segment) in segments.iter().enumerate() {
        let here = segments[..depth].join(".");
        node = match node {
            toml::Value::Table(table) => {
                if !table.contains_key(*segment) {
                    let mut known: Vec<&str> = table.keys().map(String::as_str).collect();
                    known.sort_unstable();
                    let place = if here.is_empty() {
                        "at the top level".to_string()
                    } else {
                        format!("in `{here}`")
                    };
                    return Err(format!(
                        "no key `{segment}` {place} of the aircraft (it has: {})",
                        known.join(", ")
                    ));
                }
                table
                    .get_mut(*segment)
                    .ok_or_else(|| format!("no key `{segment}`"))?
            }
            toml::Value::Array(items) => {
                let len = items.len();
                let index = array_element_index(items, segment).ok_or_else(|| {
                    format!(
                        "`{here}` is an array of {len}; `{segment}` is neither an index into it \
                         nor the name of an element"
                    )
                })?;
                &mut items[index]
            }
            _ => {
                return Err(format!(
                    "`{here}` is a value, not a table: it has no `{segment}`"
                ));
            }
        };
    }
    let new = match (&*node, value) {
        (toml::Value::Table(_), _) => {
            return Err(format!("`{path}` is a table; override the keys inside it"));
        }
        (toml::Value::Float(_), toml::Value::Integer(i)) => toml::Value::Float(*i as f64),
        (toml::Value::Integer(_), toml::Value::Float(f)) => {
            if f.fract() == 0.0 && f.abs() < 9.0e15 {
                toml::Value::Integer(*f as i64)
            } else {
                return Err(format!("`{path}` is an integer in the aircraft"));
            }
        }
        (old, new) if old.same_type(new) => new.clone(),
        (old, new) => {
            return Err(format!(
                "`{path}` is a {} in the aircraft, not a {}",
                old.type_str(),
                new.type_str()
            ));
        }
    };
    *node = new;
    Ok(())
}

fn axis_values(
    v: &mut Validator,
    key: &str,
    start: Option<f64>,
    stop: Option<f64>,
    step: Option<f64>,
    values: Option<Vec<f64>>,
) -> Vec<f64> {
    match (start, stop, step, values) {
        (None, None, None, Some(values)) => {
            if values.is_empty() {
                v.issue(&format!("{key}.values"), "[]", "needs at least one value");
            }
            for (i, x) in values.iter().enumerate() {
                v.finite(&format!("{key}.values[{i}]"), *x);
            }
            let increasing = values.windows(2).all(|w| w[1] > w[0]);
            let decreasing = values.windows(2).all(|w| w[1] < w[0]);
            if !(increasing || decreasing) {
                v.issue(
                    &format!("{key}.values"),
                    format!("{values:?}"),
                    "values must be strictly increasing or strictly decreasing",
                );
            }
            if values.len() > MAX_AXIS_VALUES {
                v.issue(
                    &format!("{key}.values"),
                    values.len(),
                    format!("at most {MAX_AXIS_VALUES} values per axis"),
                );
            }
            values
        }
        (Some(start), Some(stop), Some(step), None) => {
            let mut bad = false;
            for (name, x) in [("start", start), ("stop", stop)] {
                if !x.is_finite() {
                    v.issue(&format!("{key}.{name}"), x, "must be a finite number");
                    bad = true;
                }
            }
            if !(step.is_finite() && step > 0.0) {
                v.issue(&format!("{key}.step"), step, "step must be > 0");
                bad = true;
            }
            if stop < start {
                v.issue(
                    &format!("{key}.stop"),
                    stop,
                    format!("stop must be >= start ({start})"),
                );
                bad = true;
            }
            if bad {
                return Vec::new();
            }
            // Values start + i step; stop is included when within 1e-9 steps of the grid.
            let span = (stop - start) / step;
            let steps = (span + 1e-9).floor();
            if steps + 1.0 > MAX_AXIS_VALUES as f64 {
                v.issue(
                    &format!("{key}.step"),
                    step,
                    format!("gives {} values, more than {MAX_AXIS_VALUES}", steps + 1.0),
                );
                return Vec::new();
            }
            let n = steps as usize + 1;
            (0..n)
                .map(|i| {
                    let x = start + i as f64 * step;
                    if (x - stop).abs() <= 1e-9 * step {
                        stop
                    } else {
                        x
                    }
                })
                .collect()
        }
        _ => {
            v.issue(
                key,
                "",
                "give either { start, stop, step } or { values = [...] }",
            );
            Vec::new()
        }
    }
}

fn parse_target(v: &mut Validator, key: &str, value: &toml::Value) -> Option<TrimSchedule> {
    let number = |x: &toml::Value| x.as_float().or_else(|| x.as_integer().map(|i| i as f64));
    if let Some(x) = number(value) {
        v.positive(key, x);
        return Some(TrimSchedule::Fixed(x));
    }
    let Some(table) = value.as_table() else {
        v.issue(
            key,
            show(value),
            "must be a number or { tilt_deg = [...], values = [...] }",
        );
        return None;
    };
    for k in table.keys() {
        if k != "tilt_deg" && k != "values" {
            v.issue(
                &format!("{key}.{k}"),
                show(&table[k]),
                "unknown key; expected tilt_deg or values",
            );
        }
    }
    let list = |name: &str, v: &mut Validator| -> Vec<f64> {
        let Some(items) = table.get(name).and_then(toml::Value::as_array) else {
            v.issue(&format!("{key}.{name}"), "", "missing: an array of numbers");
            return Vec::new();
        };
        items
            .iter()
            .enumerate()
            .filter_map(|(i, x)| {
                let n = number(x);
                if n.is_none() {
                    v.issue(&format!("{key}.{name}[{i}]"), show(x), "must be a number");
                }
                n
            })
            .collect()
    };
    let tilt_deg = list("tilt_deg", v);
    let values = list("values", v);
    if tilt_deg.len() != values.len() {
        v.issue(
            &format!("{key}.values"),
            format!("{values:?}"),
            format!("needs one value per tilt ({} tilts)", tilt_deg.len()),
        );
        return None;
    }
    if tilt_deg.len() < 2 {
        v.issue(
            &format!("{key}.tilt_deg"),
            format!("{tilt_deg:?}"),
            "a schedule needs at least two points; give a number for a fixed target",
        );
        return None;
    }
    if !tilt_deg.windows(2).all(|w| w[1] > w[0]) {
        v.issue(
            &format!("{key}.tilt_deg"),
            format!("{tilt_deg:?}"),
            "must be strictly increasing",
        );
    }
    for (i, x) in values.iter().enumerate() {
        v.positive(&format!("{key}.values[{i}]"), *x);
    }
    Some(TrimSchedule::Tilt { tilt_deg, values })
}

/// FNV-1a, 128 bits: a stable (platform- and version-independent) hash of canonical bytes.
fn fnv1a_128(bytes: &[u8]) -> u128 {
    const OFFSET: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    const PRIME: u128 = 0x0000_0000_0100_0000_0000_0000_0000_013b;
    let mut hash = OFFSET;
    for &b in bytes {
        hash ^= u128::from(b);
        hash = hash.wrapping_mul(PRIME);
    }
    hash
}

/// Canonical text of a TOML value: tables with sorted keys, floats in shortest round-trip form.
fn canonical(value: &toml::Value, out: &mut String) {
    match value {
        toml::Value::String(s) => {
            let _ = write!(out, "s{}:{s}", s.len());
        }
        toml::Value::Integer(i) => {
            let _ = write!(out, "i{i}");
        }
        toml::Value::Float(f) => {
            let _ = write!(out, "f{f:?}");
        }
        toml::Value::Boolean(b) => {
            let _ = write!(out, "b{b}");
        }
        toml::Value::Datetime(d) => {
            let _ = write!(out, "d{d}");
        }
        toml::Value::Array(items) => {
            let _ = write!(out, "[{}", items.len());
            for item in items {
                out.push(',');
                canonical(item, out);
            }
            out.push(']');
        }
        toml::Value::Table(table) => {
            let mut keys: Vec<&String> = table.keys().collect();
            keys.sort();
            let _ = write!(out, "{{{}", keys.len());
            for key in keys {
                let _ = write!(out, ",k{}:{key}=", key.len());
                canonical(&table[key], out);
            }
            out.push('}');
        }
    }
}

fn floats(out: &mut String, name: &str, xs: &[f64]) {
    let _ = write!(out, "{name}[{}", xs.len());
    for x in xs {
        let _ = write!(out, ",{x:?}");
    }
    out.push(']');
}

impl SweepSpec {
    /// Reads and validates a sweep file.
    pub fn from_file(path: &Path) -> Result<Self, InputError> {
        let file = path.display().to_string();
        let text = crate::model::input::read_input_file(path, "sweep")?;
        let base = path.parent().unwrap_or_else(|| Path::new("."));
        Self::parse(&text, &file, base)
    }

    /// Parses and validates sweep text; `file` names it in messages and `base_dir` resolves a
    /// relative aircraft path.
    pub fn parse(text: &str, file: &str, base_dir: &Path) -> Result<Self, InputError> {
        let raw: RawSweep = toml::from_str(text).map_err(|e| from_toml_error(file, text, &e))?;
        let mut v = Validator::new(file);

        // Aircraft, then the sweep's overrides.
        let (mut aircraft, aircraft_file) = match &raw.aircraft {
            toml::Value::String(rel) => {
                let path = base_dir.join(rel);
                let shown = path.display().to_string();
                let text = std::fs::read_to_string(&path).map_err(|e| {
                    InputError::single(InputIssue::new(
                        file,
                        "aircraft",
                        format!("{rel:?}"),
                        format!("cannot read {shown}: {e}"),
                    ))
                })?;
                let table: toml::Table =
                    toml::from_str(&text).map_err(|e| from_toml_error(&shown, &text, &e))?;
                (toml::Value::Table(table), Some(path))
            }
            toml::Value::Table(t) => (toml::Value::Table(t.clone()), None),
            other => {
                return Err(InputError::single(InputIssue::new(
                    file,
                    "aircraft",
                    show(other),
                    "must be a file path (relative to the sweep file) or an [aircraft] table",
                )));
            }
        };
        let aircraft_name = aircraft_file
            .as_ref()
            .map_or_else(|| format!("{file} [aircraft]"), |p| p.display().to_string());
        let mut overrides = Vec::new();
        flatten(&raw.overrides, "", &mut overrides);
        for (path, value) in &overrides {
            if let Err(reason) = set_by_path(&mut aircraft, path, value) {
                v.issue(
                    &format!("overrides.{path}"),
                    show(value),
                    format!("{reason} ({aircraft_name})"),
                );
            }
        }

        // Cases.
        let mut cases = Vec::new();
        if raw.cases.is_empty() {
            cases.push(CaseSpec {
                name: "baseline".into(),
                overrides: Vec::new(),
            });
        }
        for (i, case) in raw.cases.iter().enumerate() {
            if case.name.trim().is_empty() {
                v.issue(&format!("case[{i}].name"), "\"\"", "must not be empty");
            }
            if cases.iter().any(|c: &CaseSpec| c.name == case.name) {
                v.issue(
                    &format!("case[{i}].name"),
                    format!("{:?}", case.name),
                    "case names must be unique",
                );
            }
            let mut list = Vec::new();
            flatten(&case.overrides, "", &mut list);
            let mut probe = aircraft.clone();
            for (path, value) in &list {
                if let Err(reason) = set_by_path(&mut probe, path, value) {
                    v.issue(
                        &format!("case[{i}].overrides.{path}"),
                        show(value),
                        format!("{reason} ({aircraft_name})"),
                    );
                }
            }
            cases.push(CaseSpec {
                name: case.name.clone(),
                overrides: list,
            });
        }

        // Grid.
        let g = &raw.grid;
        let tilt = axis_values(
            &mut v,
            "grid.tilt_deg",
            g.tilt_deg.start,
            g.tilt_deg.stop,
            g.tilt_deg.step,
            g.tilt_deg.values.clone(),
        );
        for (i, t) in tilt.iter().enumerate() {
            if t.abs() > 180.0 {
                v.issue(
                    &format!("grid.tilt_deg[{i}]"),
                    t,
                    "tilt must lie in [-180, 180] deg",
                );
            }
        }
        let speeds: Vec<(SpeedUnit, &RawAxis)> = [
            (SpeedUnit::AdvanceRatio, &g.advance_ratio),
            (SpeedUnit::MetresPerSecond, &g.speed_m_s),
            (SpeedUnit::Knots, &g.speed_knots),
        ]
        .into_iter()
        .filter_map(|(u, a)| a.as_ref().map(|a| (u, a)))
        .collect();
        let (speed_unit, speed_values) = if let [(unit, axis)] = speeds.as_slice() {
            let key = format!("grid.{}", unit.axis_name());
            let values = axis_values(
                &mut v,
                &key,
                axis.start,
                axis.stop,
                axis.step,
                axis.values.clone(),
            );
            for (i, x) in values.iter().enumerate() {
                v.non_negative(&format!("{key}[{i}]"), *x);
            }
            (*unit, values)
        } else {
            let found: Vec<&str> = speeds.iter().map(|(u, _)| u.axis_name()).collect();
            v.issue(
                "grid",
                format!("[{}]", found.join(", ")),
                "give exactly one speed axis: advance_ratio, speed_m_s or speed_knots",
            );
            (SpeedUnit::AdvanceRatio, Vec::new())
        };
        let mut axes = vec![
            Axis {
                name: "tilt_deg".into(),
                values: tilt,
            },
            Axis {
                name: speed_unit.axis_name().into(),
                values: speed_values,
            },
        ];
        let reserved = ["tilt_deg", "advance_ratio", "speed_m_s", "speed_knots"];
        for (i, p) in g.parameter.iter().enumerate() {
            let key = format!("grid.parameter[{i}]");
            let values = axis_values(&mut v, &key, p.start, p.stop, p.step, p.values.clone());
            if reserved.contains(&p.key.as_str()) || axes.iter().any(|a| a.name == p.key) {
                v.issue(
                    &format!("{key}.key"),
                    format!("{:?}", p.key),
                    "names an axis that already exists",
                );
            }
            if overrides.iter().any(|(k, _)| *k == p.key)
                || cases
                    .iter()
                    .any(|c| c.overrides.iter().any(|(k, _)| *k == p.key))
            {
                v.issue(
                    &format!("{key}.key"),
                    format!("{:?}", p.key),
                    "is also overridden; an axis and an override of one key are ambiguous",
                );
            }
            if let Some(first) = values.first() {
                let mut probe = aircraft.clone();
                let as_value = toml::Value::Float(*first);
                if let Err(reason) = set_by_path(&mut probe, &p.key, &as_value) {
                    v.issue(
                        &format!("{key}.key"),
                        format!("{:?}", p.key),
                        format!("{reason} ({aircraft_name})"),
                    );
                } else if values
                    .iter()
                    .any(|x| probe_int(&aircraft, &p.key) && x.fract() != 0.0)
                {
                    v.issue(
                        &format!("{key}.values"),
                        format!("{values:?}"),
                        format!("`{}` is an integer in the aircraft", p.key),
                    );
                }
            }
            axes.push(Axis {
                name: p.key.clone(),
                values,
            });
        }
        let grid = Grid {
            cases: cases.iter().map(|c| c.name.clone()).collect(),
            speed_unit,
            axes,
        };
        let total = grid
            .axes
            .iter()
            .map(|a| a.values.len() as f64)
            .product::<f64>()
            * grid.cases.len() as f64;
        if total > MAX_GRID_POINTS as f64 {
            v.issue(
                "grid",
                total,
                format!("points (cases x axes); at most {MAX_GRID_POINTS}"),
            );
        }

        // Trim.
        let axis_names_for_trim: Vec<String> = grid.axes.iter().map(|a| a.name.clone()).collect();
        let physical = match (&raw.trim.thrust_n, &raw.trim.level_flight) {
            (None, None) => None,
            (Some(x), None) => super::thrust_schedule::parse_thrust_n(
                &mut v,
                "trim.thrust_n",
                x,
                &axis_names_for_trim,
            ),
            (None, Some(x)) => {
                super::thrust_schedule::parse_level_flight(&mut v, "trim.level_flight", x)
            }
            (Some(_), Some(_)) => {
                v.issue("trim", "", "give thrust_n or level_flight, not both");
                None
            }
        };
        if physical.is_some()
            && (raw.trim.thrust_coefficient.is_some() || raw.trim.thrust_over_solidity.is_some())
        {
            v.issue(
                "trim",
                "",
                "give one target: thrust_coefficient, thrust_over_solidity, thrust_n or level_flight",
            );
        }
        let trim = match (&raw.trim.thrust_coefficient, &raw.trim.thrust_over_solidity) {
            (None, None) if physical.is_some() => Some((
                ThrustQuantity::ThrustCoefficient,
                TrimSchedule::Fixed(f64::NAN),
                "trim.thrust_n",
            )),
            (Some(x), None) => parse_target(&mut v, "trim.thrust_coefficient", x).map(|s| {
                (
                    ThrustQuantity::ThrustCoefficient,
                    s,
                    "trim.thrust_coefficient",
                )
            }),
            (None, Some(x)) => parse_target(&mut v, "trim.thrust_over_solidity", x).map(|s| {
                (
                    ThrustQuantity::ThrustOverSolidity,
                    s,
                    "trim.thrust_over_solidity",
                )
            }),
            _ => {
                v.issue(
                    "trim",
                    "",
                    "give exactly one of thrust_coefficient, thrust_over_solidity, thrust_n or level_flight",
                );
                None
            }
        };
        let trim = trim.map(|(quantity, schedule, key)| {
            if let TrimSchedule::Tilt { tilt_deg, .. } = &schedule
                && let (Some(lo), Some(hi)) = (tilt_deg.first(), tilt_deg.last())
            {
                for t in &grid.axes[0].values {
                    if t < lo || t > hi {
                        v.issue(
                            &format!("{key}.tilt_deg"),
                            format!("{tilt_deg:?}"),
                            format!(
                                "the grid's tilt {t} deg lies outside the schedule [{lo}, {hi}]"
                            ),
                        );
                        break;
                    }
                }
            }
            TrimSpec {
                quantity,
                schedule,
                thrust: physical.clone(),
            }
        });

        // Charts.
        let axis_names: Vec<&str> = grid.axes.iter().map(|a| a.name.as_str()).collect();
        let varied: Vec<String> = grid
            .axes
            .iter()
            .filter(|a| a.values.len() > 1)
            .map(|a| a.name.clone())
            .collect();
        let vs = raw.charts.vs.clone().unwrap_or_else(|| varied.clone());
        for (i, name) in vs.iter().enumerate() {
            if !axis_names.contains(&name.as_str()) {
                v.issue(
                    &format!("charts.vs[{i}]"),
                    format!("{name:?}"),
                    format!("not an axis of the grid ({})", axis_names.join(", ")),
                );
            }
        }
        let map_possible = grid.axes[0].values.len() > 1 && grid.axes[1].values.len() > 1;
        let map = raw.charts.map.unwrap_or(map_possible);
        if map && !map_possible {
            v.issue(
                "charts.map",
                "true",
                "a tilt x speed map needs more than one tilt and more than one speed",
            );
        }
        let charts = ChartsSpec {
            vs,
            frequency_damping: raw.charts.frequency_damping.unwrap_or(true),
            map,
            trim: raw.charts.trim.unwrap_or(true),
        };

        // Run.
        let positive_count = |v: &mut Validator, key: &str, x: Option<i64>| -> Option<usize> {
            let x = x?;
            if x < 1 {
                v.issue(key, x, "must be an integer >= 1");
                return None;
            }
            usize::try_from(x).ok()
        };
        let run = RunSpec {
            jobs: positive_count(&mut v, "run.jobs", raw.run.jobs),
            integrator_steps: positive_count(
                &mut v,
                "run.integrator_steps",
                raw.run.integrator_steps,
            ),
        };

        v.finish()?;
        let Some(trim) = trim else {
            return Err(InputError::single(InputIssue::new(
                file,
                "trim",
                "",
                "no trim target",
            )));
        };
        let mut spec = Self {
            file: file.to_string(),
            aircraft_file,
            aircraft,
            overrides,
            cases,
            grid,
            trim,
            charts,
            run,
            hash: String::new(),
        };
        spec.hash = spec.compute_hash();
        Ok(spec)
    }

    /// Canonical text of everything that determines the results (not charts or thread count).
    fn canonical_text(&self) -> String {
        let mut out = String::from("tiltsweep-sweep-v1;aircraft=");
        canonical(&self.aircraft, &mut out);
        let _ = write!(out, ";cases[{}", self.cases.len());
        for case in &self.cases {
            let _ = write!(out, ",n{}:{}(", case.name.len(), case.name);
            for (k, value) in &case.overrides {
                let _ = write!(out, "k{}:{k}=", k.len());
                canonical(value, &mut out);
                out.push(';');
            }
            out.push(')');
        }
        let _ = write!(out, "];speed={}", self.grid.speed_unit.axis_name());
        for axis in &self.grid.axes {
            let _ = write!(out, ";axis{}:{}", axis.name.len(), axis.name);
            floats(&mut out, "", &axis.values);
        }
        let _ = write!(out, ";trim={:?}", self.trim.quantity);
        match &self.trim.schedule {
            TrimSchedule::Fixed(x) => {
                let _ = write!(out, "fixed{x:?}");
            }
            TrimSchedule::Tilt { tilt_deg, values } => {
                floats(&mut out, "tilt", tilt_deg);
                floats(&mut out, "values", values);
            }
        }
        let _ = write!(out, ";steps={:?}", self.run.integrator_steps);
        out
    }

    fn compute_hash(&self) -> String {
        format!("{:032x}", fnv1a_128(self.canonical_text().as_bytes()))
    }

    /// The stable hash of the resolved specification: equal for files that differ only in
    /// layout, comments, key order, inline versus file aircraft, charts or thread count.
    #[must_use]
    pub fn hash(&self) -> &str {
        &self.hash
    }

    /// The aircraft value of a point: the sweep's aircraft, the case's overrides, the point's
    /// parameter values.
    pub fn point_aircraft_value(&self, point: &GridPoint) -> Result<toml::Value, InputError> {
        let mut aircraft = self.aircraft.clone();
        let case = self.cases.get(point.case).ok_or_else(|| {
            InputError::single(InputIssue::new(
                &self.file,
                "case",
                point.case,
                "no such case",
            ))
        })?;
        let mut issues = Vec::new();
        for (path, value) in &case.overrides {
            if let Err(reason) = set_by_path(&mut aircraft, path, value) {
                issues.push(InputIssue::new(
                    &self.file,
                    format!("case[{}].overrides.{path}", point.case),
                    show(value),
                    reason,
                ));
            }
        }
        for (k, (path, x)) in point.parameters.iter().enumerate() {
            if let Err(reason) = set_by_path(&mut aircraft, path, &toml::Value::Float(*x)) {
                issues.push(InputIssue::new(
                    &self.file,
                    format!("grid.parameter[{k}].key"),
                    format!("{path:?}"),
                    reason,
                ));
            }
        }
        if issues.is_empty() {
            Ok(aircraft)
        } else {
            Err(InputError { issues })
        }
    }

    /// Everything a point's evaluation needs: the aircraft (through the model's `deserialize`),
    /// the flight condition and the trim target. Issues from `deserialize` that name no file
    /// are attributed to the aircraft with the case and sweep file.
    pub fn point_inputs<A>(
        &self,
        point: &GridPoint,
        deserialize: impl Fn(&toml::Value) -> Result<A, InputError>,
    ) -> Result<PointInputs<A>, InputError> {
        let value = self.point_aircraft_value(point)?;
        let aircraft = deserialize(&value).map_err(|mut e| {
            let origin = format!(
                "{} (case {:?} of {})",
                self.aircraft_file
                    .as_ref()
                    .map_or_else(|| "[aircraft]".to_string(), |p| p.display().to_string()),
                point.case_name,
                self.file
            );
            for issue in &mut e.issues {
                if issue.file.is_empty() || issue.file == "<inline>" {
                    issue.file.clone_from(&origin);
                }
            }
            e
        })?;
        Ok(PointInputs {
            aircraft,
            tilt_deg: point.tilt_deg,
            speed: point.speed,
            trim: self.trim.target_at(point.tilt_deg),
            integrator_steps: self.run.integrator_steps,
        })
    }

    /// Checks before a run that every case's aircraft deserializes with every value of every
    /// parameter axis (one axis at a time, the others at their first value).
    pub fn check_aircraft<A>(
        &self,
        deserialize: impl Fn(&toml::Value) -> Result<A, InputError>,
    ) -> Result<(), InputError> {
        let mut issues = Vec::new();
        for case in 0..self.cases.len() {
            let mut index = vec![0; self.grid.axes.len()];
            let mut probes = vec![index.clone()];
            for axis in 2..self.grid.axes.len() {
                for k in 1..self.grid.axes[axis].values.len() {
                    index[axis] = k;
                    probes.push(index.clone());
                }
                index[axis] = 0;
            }
            for probe in probes {
                let Some(id) = self.grid.id_of(case, &probe) else {
                    continue;
                };
                if let Err(e) = self.point_inputs(&self.grid.point(id), &deserialize) {
                    for issue in e.issues {
                        if !issues.contains(&issue) {
                            issues.push(issue);
                        }
                    }
                }
            }
        }
        if issues.is_empty() {
            Ok(())
        } else {
            Err(InputError { issues })
        }
    }

    /// The resolved specification as JSON (for `sweep.json` and `summary.json`).
    #[must_use]
    pub fn inputs_json(&self) -> serde_json::Value {
        let to_json = |v: &toml::Value| serde_json::to_value(v).unwrap_or(serde_json::Value::Null);
        let overrides = |list: &[(String, toml::Value)]| -> serde_json::Value {
            let map: BTreeMap<String, serde_json::Value> =
                list.iter().map(|(k, v)| (k.clone(), to_json(v))).collect();
            serde_json::to_value(map).unwrap_or(serde_json::Value::Null)
        };
        serde_json::json!({
            "sweep_file": self.file,
            "aircraft_file": self.aircraft_file.as_ref().map(|p| p.display().to_string()),
            "aircraft": to_json(&self.aircraft),
            "overrides": overrides(&self.overrides),
            "cases": self.cases.iter().map(|c| serde_json::json!({
                "name": c.name, "overrides": overrides(&c.overrides)
            })).collect::<Vec<_>>(),
            "grid": serde_json::to_value(&self.grid).unwrap_or(serde_json::Value::Null),
            "trim": serde_json::to_value(&self.trim).unwrap_or(serde_json::Value::Null),
            "charts": serde_json::to_value(&self.charts).unwrap_or(serde_json::Value::Null),
            "run": serde_json::to_value(&self.run).unwrap_or(serde_json::Value::Null),
        })
    }

    /// The identity of this sweep's results directory (or of one shard's).
    #[must_use]
    pub fn identity(&self, shard: Option<Shard>) -> StoreIdentity {
        StoreIdentity::new(
            self.hash.clone(),
            shard,
            self.grid.clone(),
            self.inputs_json(),
        )
    }
}

fn probe_int(aircraft: &toml::Value, path: &str) -> bool {
    let mut node = aircraft;
    for segment in path.split('.') {
        node = match node {
            toml::Value::Table(t) => match t.get(segment) {
                Some(n) => n,
                None => return false,
            },
            toml::Value::Array(a) => match array_element_index(a, segment) {
                Some(i) => &a[i],
                None => return false,
            },
            _ => return false,
        };
    }
    node.is_integer()
}
