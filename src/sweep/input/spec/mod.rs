//! The sweep file: what to compute, and the one place where a grid point's inputs are formed.
//!
//! A sweep names an aircraft (a file relative to the sweep file, or an inline `[aircraft]`
//! table) with `[overrides]`, a `[grid]` of pylon tilt x speed x any aircraft parameters,
//! `[[case]]`s compared side by side (each with its own overrides), the `[trim]` target (fixed
//! or scheduled with tilt), `[charts]` and `[run]` defaults. Every key is documented in
//! `docs/sweeps.md`.
//!
//! The parts: `raw` is the document as serde reads it, `axes` the grid's axes, `trim`
//! the trim target; this module resolves the aircraft, overrides, cases, charts and run
//! defaults, and forms each point's inputs. Overrides and parameter values are applied to the
//! aircraft parsed as a `toml::Value` by dotted key path ([`crate::sweep::input::keypath`]), creating
//! nothing: a path that does not exist in the aircraft is an error naming the sweep file, the
//! key and the value. The resulting value is handed to a deserialize callback the model
//! supplies, so this module needs to know nothing of the model's types. The results' identity
//! (the sweep hash) is the store's: [`crate::sweep::results::store::sweep_hash`].

mod axes;
mod raw;
mod trim;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::grid::{Grid, GridPoint, Speed};
use super::keypath;
use crate::model::input::{InputError, InputIssue, Validator, from_toml_error, ranges};
use crate::sweep::input::chart_units::{DampingUnit, FrequencyUnit, FrequencyWindow};
pub use axes::{MAX_AXIS_VALUES, MAX_GRID_POINTS};
use raw::{RawCase, RawSweep};
pub use trim::{SweepTrim, ThrustQuantity, TrimSchedule, TrimTarget};

/// One case: a name and the aircraft overrides that make it.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseSpec {
    /// Case name (unique).
    pub name: String,
    /// (dotted aircraft key path, value), applied after the sweep's `[overrides]`.
    pub overrides: Vec<(String, toml::Value)>,
}

/// The `[charts]` table: which charts to draw, and in which units.
#[allow(clippy::struct_excessive_bools)] // one switch per chart option, as in the file
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ChartsSpec {
    /// Axes to draw frequency, damping (and trim) against.
    pub vs: Vec<String>,
    /// Frequency and damping charts.
    pub frequency_damping: bool,
    /// The tilt x speed map of the least-damped mode's damping.
    pub map: bool,
    /// Trim controls against the axes.
    pub trim: bool,
    /// Damping in 1/s or as a damping ratio in percent.
    #[serde(default)]
    pub damping: DampingUnit,
    /// Frequency in Hz or per rotor revolution.
    #[serde(default)]
    pub frequency: FrequencyUnit,
    /// Which branches the frequency, damping, per-rev and locus charts draw.
    #[serde(default)]
    pub frequency_window: FrequencyWindow,
    /// `report.html` carries its charts inline (one file to copy on its own) instead of
    /// linking the SVG files beside it (`[charts] inline_report`, default false). Stored only
    /// when set.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub inline_report: bool,
    /// The aircraft's `name`, which every chart title begins with: read from the aircraft,
    /// not stored with the `[charts]` choices (the store's copy of the aircraft has it).
    #[serde(skip)]
    pub aircraft_name: Option<String>,
}

impl ChartsSpec {
    /// The same choices with the aircraft's `name` (its `name` key) for the chart titles.
    #[must_use]
    pub fn with_aircraft(mut self, aircraft: &toml::Value) -> Self {
        self.aircraft_name = aircraft
            .get("name")
            .and_then(toml::Value::as_str)
            .map(str::to_owned);
        self
    }
}

impl ChartsSpec {
    /// The defaults for a grid: against every varied axis, all charts, the map when tilt and
    /// speed both vary, damping in 1/s and frequency in Hz.
    #[must_use]
    pub fn for_grid(grid: &Grid) -> Self {
        Self {
            vs: grid
                .axes
                .iter()
                .filter(|a| a.values.len() > 1)
                .map(|a| a.name.clone())
                .collect(),
            frequency_damping: true,
            map: grid.axes.len() > 1
                && grid.axes[0].values.len() > 1
                && grid.axes[1].values.len() > 1,
            trim: true,
            damping: DampingUnit::default(),
            frequency: FrequencyUnit::default(),
            frequency_window: FrequencyWindow::default(),
            inline_report: false,
            aircraft_name: None,
        }
    }
}

/// The `[run]` table: defaults of the run.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct RunSpec {
    /// Worker threads (`None`: one per core). Does not change results.
    pub jobs: Option<usize>,
    /// Integration steps per period of the Floquet integrator (`None`: the model's default).
    pub integrator_steps: Option<usize>,
    /// A fixed count of azimuth samples of A(psi) (`None`: chosen by accuracy from 24).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub azimuth_samples: Option<usize>,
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
    pub trim: SweepTrim,
    /// Charts wanted.
    pub charts: ChartsSpec,
    /// Run defaults.
    pub run: RunSpec,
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
    /// relative aircraft path. Every problem is reported, each naming the file, key and value.
    pub fn parse(text: &str, file: &str, base_dir: &Path) -> Result<Self, InputError> {
        let raw: RawSweep = toml::from_str(text).map_err(|e| from_toml_error(file, text, &e))?;
        let mut v = Validator::new(file);
        let (mut aircraft, aircraft_file) = load_aircraft(&raw.aircraft, file, base_dir)?;
        let aircraft_name = aircraft_file
            .as_ref()
            .map_or_else(|| format!("{file} [aircraft]"), |p| p.display().to_string());
        let overrides = apply_overrides(&mut v, &mut aircraft, &raw.overrides, &aircraft_name);
        let cases = parse_cases(&mut v, &raw.cases, &aircraft, &aircraft_name);
        let grid = axes::parse_grid(
            &mut v,
            &raw.grid,
            &aircraft,
            &aircraft_name,
            &overrides,
            &cases,
        );
        axes::check_speed_ratio(&mut v, &grid, &aircraft, &cases);
        let axis_names: Vec<String> = grid.axes.iter().map(|a| a.name.clone()).collect();
        let trim = if let Some(t) = &raw.trim {
            trim::parse_trim(&mut v, t, &grid.axes[0].values, &axis_names)
        } else {
            v.issue(
                "trim",
                "",
                "missing [trim] table: every sweep needs a trim target, e.g. `[trim]` with \
                 `thrust_over_solidity = 0.08` or `thrust_coefficient = 0.0074` (docs/sweeps.md)",
            );
            None
        };
        let charts = parse_charts(&mut v, &raw.charts, &grid).with_aircraft(&aircraft);
        let run = parse_run(&mut v, &raw.run);
        v.finish()?;
        let Some(trim) = trim else {
            return Err(InputError::single(InputIssue::new(
                file,
                "trim",
                "",
                "no trim target",
            )));
        };
        Ok(Self {
            file: file.to_string(),
            aircraft_file,
            aircraft,
            overrides,
            cases,
            grid,
            trim,
            charts,
            run,
        })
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
            if let Err(reason) = keypath::set_existing(&mut aircraft, path, value) {
                issues.push(InputIssue::new(
                    &self.file,
                    format!("case[{}].overrides.{path}", point.case),
                    keypath::show(value),
                    reason,
                ));
            }
        }
        for (k, (path, x)) in point.parameters.iter().enumerate() {
            if let Err(reason) = keypath::set_existing(&mut aircraft, path, &toml::Value::Float(*x))
            {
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
}

/// The sweep's aircraft: a file relative to the sweep file (read and parsed here) or an inline
/// table. Returns the aircraft value and its file.
/// Applies a file's `[overrides]` table to its `aircraft` TOML (named `aircraft_name` in
/// messages): each dotted key path must name a key the aircraft has; one that does not is an
/// issue at `overrides.PATH`. Returns the flattened overrides, in key order. The sweep and fit
/// files share it.
pub(crate) fn apply_overrides(
    v: &mut Validator,
    aircraft: &mut toml::Value,
    overrides: &toml::Table,
    aircraft_name: &str,
) -> Vec<(String, toml::Value)> {
    let overrides = keypath::flatten(overrides);
    for (path, value) in &overrides {
        if let Err(reason) = keypath::set_existing(aircraft, path, value) {
            v.issue(
                &format!("overrides.{path}"),
                keypath::show(value),
                format!("{reason} ({aircraft_name})"),
            );
        }
    }
    overrides
}

fn load_aircraft(
    aircraft: &toml::Value,
    file: &str,
    base_dir: &Path,
) -> Result<(toml::Value, Option<PathBuf>), InputError> {
    match aircraft {
        toml::Value::String(rel) => {
            let path = base_dir.join(rel);
            let resolved = std::path::absolute(&path).unwrap_or_else(|_| path.clone());
            let shown = path.display().to_string();
            let text = std::fs::read_to_string(&path).map_err(|e| {
                let relative = if Path::new(rel).is_absolute() {
                    String::new()
                } else {
                    format!(
                        " (a relative aircraft path is resolved against the sweep file's directory {})",
                        std::path::absolute(if base_dir.as_os_str().is_empty() {
                            Path::new(".")
                        } else {
                            base_dir
                        })
                        .unwrap_or_else(|_| base_dir.to_path_buf())
                        .display()
                    )
                };
                InputError::single(InputIssue::new(
                    file,
                    "aircraft",
                    format!("{rel:?}"),
                    format!("cannot read {}: {e}{relative}", resolved.display()),
                ))
            })?;
            let table: toml::Table =
                toml::from_str(&text).map_err(|e| from_toml_error(&shown, &text, &e))?;
            Ok((toml::Value::Table(table), Some(path)))
        }
        toml::Value::Table(t) => Ok((toml::Value::Table(t.clone()), None)),
        other => Err(InputError::single(InputIssue::new(
            file,
            "aircraft",
            keypath::show(other),
            "must be a file path (relative to the sweep file) or an [aircraft] table",
        ))),
    }
}

/// The `[[case]]`s (`baseline` when there are none), each override checked against `aircraft`.
fn parse_cases(
    v: &mut Validator,
    raw: &[RawCase],
    aircraft: &toml::Value,
    aircraft_name: &str,
) -> Vec<CaseSpec> {
    let mut cases = Vec::new();
    if raw.is_empty() {
        cases.push(CaseSpec {
            name: "baseline".into(),
            overrides: Vec::new(),
        });
    }
    for (i, case) in raw.iter().enumerate() {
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
        let list = keypath::flatten(&case.overrides);
        let mut probe = aircraft.clone();
        for (path, value) in &list {
            if let Err(reason) = keypath::set_existing(&mut probe, path, value) {
                v.issue(
                    &format!("case[{i}].overrides.{path}"),
                    keypath::show(value),
                    format!("{reason} ({aircraft_name})"),
                );
            }
        }
        cases.push(CaseSpec {
            name: case.name.clone(),
            overrides: list,
        });
    }
    cases
}

/// The `[charts]` table: `vs` must name axes of the grid; a map needs two varied axes.
fn parse_charts(v: &mut Validator, raw: &raw::RawCharts, grid: &Grid) -> ChartsSpec {
    let axis_names: Vec<&str> = grid.axes.iter().map(|a| a.name.as_str()).collect();
    let varied: Vec<String> = grid
        .axes
        .iter()
        .filter(|a| a.values.len() > 1)
        .map(|a| a.name.clone())
        .collect();
    let vs = raw.vs.clone().unwrap_or(varied);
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
    let map = raw.map.unwrap_or(map_possible);
    if map && !map_possible {
        v.issue(
            "charts.map",
            "true",
            "a tilt x speed map needs more than one tilt and more than one speed",
        );
    }
    let damping = match raw.damping.as_deref() {
        None => DampingUnit::default(),
        Some(key) => DampingUnit::from_key(key).unwrap_or_else(|| {
            v.issue(
                "charts.damping",
                format!("{key:?}"),
                "must be \"per_s\" (damping in 1/s) or \"ratio_percent\" (damping ratio in %)",
            );
            DampingUnit::default()
        }),
    };
    let frequency = match raw.frequency.as_deref() {
        None => FrequencyUnit::default(),
        Some(key) => FrequencyUnit::from_key(key).unwrap_or_else(|| {
            v.issue(
                "charts.frequency",
                format!("{key:?}"),
                "must be \"hz\" (frequency in Hz) or \"per_rev\" (per rotor revolution)",
            );
            FrequencyUnit::default()
        }),
    };
    let frequency_window = parse_frequency_window(v, raw);
    ChartsSpec {
        vs,
        frequency_damping: raw.frequency_damping.unwrap_or(true),
        map,
        trim: raw.trim.unwrap_or(true),
        damping,
        frequency,
        frequency_window,
        inline_report: raw.inline_report.unwrap_or(false),
        aircraft_name: None,
    }
}

/// `max_frequency_per_rev` or `max_frequency_hz` (at most one, each > 0; `inf` draws every
/// branch); neither: the automatic window.
fn parse_frequency_window(v: &mut Validator, raw: &raw::RawCharts) -> FrequencyWindow {
    let mut top = |key: &str, value: Option<f64>| -> Option<f64> {
        let x = value?;
        if x > 0.0 {
            Some(x)
        } else {
            v.issue(
                &format!("charts.{key}"),
                x,
                "must be a number > 0 (inf draws every branch)",
            );
            None
        }
    };
    let per_rev = top("max_frequency_per_rev", raw.max_frequency_per_rev);
    let hz = top("max_frequency_hz", raw.max_frequency_hz);
    match (per_rev, hz) {
        (Some(_), Some(x)) => {
            v.issue(
                "charts.max_frequency_hz",
                x,
                "give max_frequency_per_rev or max_frequency_hz, not both",
            );
            FrequencyWindow::Auto
        }
        (Some(x), None) | (None, Some(x)) if x.is_infinite() => FrequencyWindow::All,
        (Some(max), None) => FrequencyWindow::PerRev { max },
        (None, Some(max)) => FrequencyWindow::Hz { max },
        (None, None) => FrequencyWindow::Auto,
    }
}

/// The `[run]` table: counts are integers >= 1.
fn parse_run(v: &mut Validator, raw: &raw::RawRun) -> RunSpec {
    let mut positive_count = |key: &str, x: Option<i64>, max: i64| -> Option<usize> {
        let x = x?;
        if !(1..=max).contains(&x) {
            v.issue(key, x, format!("must be an integer in [1, {max}]"));
            return None;
        }
        usize::try_from(x).ok()
    };
    let max_threads = i64::try_from(ranges::MAX_THREADS).unwrap_or(i64::MAX);
    RunSpec {
        jobs: positive_count("run.jobs", raw.jobs, max_threads),
        integrator_steps: positive_count("run.integrator_steps", raw.integrator_steps, i64::MAX),
        azimuth_samples: match raw.azimuth_samples {
            Some(n) if !(3..=720).contains(&n) => {
                v.issue("run.azimuth_samples", n, "must be an integer in [3, 720]");
                None
            }
            n => n.and_then(|n| usize::try_from(n).ok()),
        },
    }
}
