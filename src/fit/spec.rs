//! The fit file: the aircraft, the keys to vary with their bounds, the targets and the search
//! options, validated; every problem names the file, the key and the value.
//!
//! Each target carries the small sweep that measures it ([`Target::sweep`]): a sweep
//! specification formed from the fit file's aircraft, `[overrides]`, `[trim]` and the target's
//! own flight condition and overrides, parsed by [`SweepSpec::parse`], so a target is evaluated
//! exactly as `tiltsweep run` would evaluate that sweep.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::model::input::{InputError, InputIssue, Validator, from_toml_error, read_input_file};
use crate::sweep::input::hash::{canonical_toml, hex_fingerprint};
use crate::sweep::input::keypath;
use crate::sweep::input::spec::{SweepSpec, apply_overrides};
use crate::sweep::results::boundaries::CrossingDirection;

/// How a key's bounds are searched: evenly in the value or in its logarithm.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// `x = min + u (max - min)`.
    Linear,
    /// `x = min (max / min)^u` (both bounds > 0).
    Log,
}

/// One aircraft key the fit varies.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FittedKey {
    /// Dotted key path into the aircraft (as in sweep overrides).
    pub key: String,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
    /// Search scale.
    pub scale: Scale,
    /// The value the first start begins from (`start`, or the aircraft's value).
    pub start: f64,
    /// The aircraft's own value (after the fit file's `[overrides]`).
    pub aircraft_value: f64,
}

impl FittedKey {
    /// The value at unit coordinate `u` (clamped to `[0, 1]`); the unit coordinate of the
    /// start gives the start exactly.
    #[must_use]
    pub fn value_at(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        if u == self.unit_of(self.start) {
            return self.start;
        }
        match self.scale {
            Scale::Linear => self.min + u * (self.max - self.min),
            Scale::Log => self.min * (self.max / self.min).powf(u),
        }
    }

    /// The unit coordinate of value `x` (inside the bounds).
    #[must_use]
    pub fn unit_of(&self, x: f64) -> f64 {
        let u = match self.scale {
            Scale::Linear => (x - self.min) / (self.max - self.min),
            Scale::Log => (x / self.min).ln() / (self.max / self.min).ln(),
        };
        u.clamp(0.0, 1.0)
    }
}

/// A quantity of a named mode at one flight condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeQuantity {
    /// Damping (decay rate) in 1/s; positive is stable.
    DampingPerS,
    /// Damping ratio (-).
    DampingRatio,
    /// Frequency in Hz.
    FrequencyHz,
    /// Frequency per rotor revolution.
    FrequencyPerRev,
}

impl ModeQuantity {
    /// The key the fit file writes.
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Self::DampingPerS => "damping_per_s",
            Self::DampingRatio => "damping_ratio",
            Self::FrequencyHz => "frequency_hz",
            Self::FrequencyPerRev => "frequency_per_rev",
        }
    }

    fn from_key(key: &str) -> Option<Self> {
        [
            Self::DampingPerS,
            Self::DampingRatio,
            Self::FrequencyHz,
            Self::FrequencyPerRev,
        ]
        .into_iter()
        .find(|q| q.key() == key)
    }
}

/// What a target measures.
#[derive(Clone, Debug, PartialEq)]
pub enum TargetKind {
    /// Where the named mode's damping crosses zero along the target's line.
    Crossing {
        /// Tracked branch name (`wing.q2`).
        mode: String,
        /// The axis of the line (`tilt_deg`, `speed_ratio`, ...).
        axis: String,
        /// Only crossings in this direction (along increasing coordinate) count.
        direction: Option<CrossingDirection>,
        /// Wanted coordinate.
        value: f64,
        /// Whether a coupled branch whose name has `mode` as one of its `+`-joined components
        /// (`wing.q1+wing.p`) counts too (`mode_match = "component"`), or only the branch of
        /// exactly that name (`"exact"`, the default).
        component_match: bool,
    },
    /// A quantity of the named mode at the target's one flight condition.
    Mode {
        /// Tracked branch name.
        mode: String,
        /// The quantity.
        quantity: ModeQuantity,
        /// Wanted value.
        value: f64,
    },
    /// The named modes' frequencies increase in the order given.
    FrequencyOrder {
        /// Branch names, lowest frequency first.
        modes: Vec<String>,
    },
    /// The sign of how the named mode's damping changes along the target's line: its
    /// least-squares slope (1/s per unit of the axis) must have the wanted sign. A soft target
    /// for statements such as "speed lowers p's damping" or "wake bending raises p's damping".
    DampingTrend {
        /// Tracked branch name.
        mode: String,
        /// The axis of the line (`tilt_deg`, the speed key or a parameter's key path).
        axis: String,
        /// Whether the damping must rise (true) or fall (false) along increasing coordinate.
        rises: bool,
    },
}

impl TargetKind {
    /// The `kind` key of the fit file.
    #[must_use]
    pub fn key(&self) -> &'static str {
        match self {
            Self::Crossing { .. } => "crossing",
            Self::Mode { quantity, .. } => quantity.key(),
            Self::FrequencyOrder { .. } => "frequency_order",
            Self::DampingTrend { .. } => "damping_trend",
        }
    }

    /// The wanted value (0 for an ordering: no violation; 0 for a trend: the slope's sign
    /// is wanted, and only a slope of the wrong sign is a residual).
    #[must_use]
    pub fn wanted(&self) -> f64 {
        match self {
            Self::Crossing { value, .. } | Self::Mode { value, .. } => *value,
            Self::FrequencyOrder { .. } | Self::DampingTrend { .. } => 0.0,
        }
    }

    /// Whether a target with this residual is met: within one tolerance, or for a trend,
    /// the slope of the wanted sign (no residual at all).
    #[must_use]
    pub fn is_met(&self, residual: Option<f64>) -> bool {
        match self {
            Self::DampingTrend { .. } => residual == Some(0.0),
            _ => residual.is_some_and(|r| r.abs() <= 1.0),
        }
    }

    /// The residual of a measured value, in tolerances: (value - wanted) / tolerance, except
    /// for a trend, whose residual is the slope's part of the wrong sign over the tolerance
    /// (0 when the sign is right).
    #[must_use]
    pub fn residual(&self, measured: f64, tolerance: f64) -> f64 {
        match self {
            Self::DampingTrend { rises, .. } => {
                let wrong = if *rises { -measured } else { measured };
                wrong.max(0.0) / tolerance
            }
            _ => (measured - self.wanted()) / tolerance,
        }
    }
}

/// One target of the fit.
#[derive(Clone, Debug)]
pub struct Target {
    /// Name in tables and charts.
    pub name: String,
    /// What it measures.
    pub kind: TargetKind,
    /// The residual's scale: a residual of one tolerance counts 1 (times the weight).
    pub tolerance: f64,
    /// Weight of the squared residual in the objective.
    pub weight: f64,
    /// The sweep that measures it (with the aircraft's own values of the fitted keys).
    pub sweep: SweepSpec,
    /// That sweep as a TOML table (without its `aircraft` key), to be written out with the
    /// fitted aircraft.
    pub sweep_table: toml::Table,
    /// A sweep file of the figure the target comes from, redrawn with the fitted aircraft.
    pub figure: Option<PathBuf>,
}

/// Options of the search (`[fit]`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FitOptions {
    /// Independent Nelder-Mead starts.
    pub starts: usize,
    /// Nelder-Mead iterations per start, at most.
    pub max_iterations: u64,
    /// A start has converged when the standard deviation of the objective over its simplex
    /// falls below this.
    pub objective_tolerance: f64,
    /// Edge of the initial simplex in unit coordinates (the bounds map to 0..1).
    pub initial_step: f64,
    /// What a target that cannot be measured (no trim, no such mode, no crossing) adds to the
    /// objective, times its weight.
    pub failure_penalty: f64,
}

/// A validated fit file.
#[derive(Clone, Debug)]
pub struct FitSpec {
    /// The fit file as named in messages.
    pub file: String,
    /// The aircraft file (resolved against the fit file's directory).
    pub aircraft_file: PathBuf,
    /// The aircraft file's text (the fitted file is this with the fitted keys changed).
    pub aircraft_text: String,
    /// The fit's fixed `[overrides]` (applied before the fitted keys).
    pub overrides: Vec<(String, toml::Value)>,
    /// The keys varied.
    pub keys: Vec<FittedKey>,
    /// The targets.
    pub targets: Vec<Target>,
    /// Search options.
    pub options: FitOptions,
    /// Hash of everything that decides the evaluations (fit file and aircraft text):
    /// `--resume` refuses an evaluation log of another fit.
    pub fit_hash: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFit {
    aircraft: String,
    #[serde(default)]
    overrides: toml::Table,
    trim: Option<toml::Table>,
    #[serde(default)]
    fit: RawOptions,
    #[serde(default)]
    vary: Vec<RawVary>,
    #[serde(default, rename = "target")]
    targets: Vec<RawTarget>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOptions {
    starts: Option<i64>,
    max_iterations: Option<i64>,
    objective_tolerance: Option<f64>,
    initial_step: Option<f64>,
    failure_penalty: Option<f64>,
    integrator_steps: Option<i64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVary {
    key: String,
    min: f64,
    max: f64,
    scale: Option<String>,
    start: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTarget {
    name: Option<String>,
    kind: String,
    mode: Option<String>,
    modes: Option<Vec<String>>,
    value: Option<f64>,
    tolerance: f64,
    weight: Option<f64>,
    direction: Option<String>,
    trend: Option<String>,
    mode_match: Option<String>,
    parameter: Option<RawTargetParameter>,
    tilt_deg: Option<toml::Value>,
    speed_ratio: Option<toml::Value>,
    speed_m_s: Option<toml::Value>,
    speed_knots: Option<toml::Value>,
    #[serde(default)]
    overrides: toml::Table,
    figure: Option<String>,
}

/// A target's line over an aircraft key (`parameter = { key = "inflow.wake_bending",
/// values = [0.0, 1.0] }`), a `[[grid.parameter]]` axis of the target's sweep.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTargetParameter {
    key: String,
    values: Vec<f64>,
}

/// Largest number of starts.
pub const MAX_STARTS: i64 = 64;

/// The fit file's keys a TOML table must have one of to be a fit file (`check` tells fit files
/// from aircraft and sweep files by them).
pub const FIT_FILE_KEYS: [&str; 2] = ["vary", "target"];

impl FitSpec {
    /// Reads and validates a fit file.
    pub fn from_file(path: &Path) -> Result<Self, InputError> {
        let file = path.display().to_string();
        let text = read_input_file(path, "fit")?;
        let base = path.parent().unwrap_or_else(|| Path::new("."));
        Self::parse(&text, &file, base)
    }

    /// Parses and validates fit text; `file` names it in messages, `base_dir` resolves the
    /// aircraft and figure paths.
    pub fn parse(text: &str, file: &str, base_dir: &Path) -> Result<Self, InputError> {
        let raw: RawFit = toml::from_str(text).map_err(|e| from_toml_error(file, text, &e))?;
        let mut v = Validator::new(file);
        let aircraft_file = base_dir.join(&raw.aircraft);
        let aircraft_text = std::fs::read_to_string(&aircraft_file).map_err(|e| {
            InputError::single(InputIssue::new(
                file,
                "aircraft",
                format!("{:?}", raw.aircraft),
                format!(
                    "cannot read {}: {e} (a relative path is resolved against the fit file's directory)",
                    aircraft_file.display()
                ),
            ))
        })?;
        let shown = aircraft_file.display().to_string();
        let mut aircraft: toml::Value = toml::from_str(&aircraft_text)
            .map_err(|e| from_toml_error(&shown, &aircraft_text, &e))?;
        let overrides = apply_overrides(&mut v, &mut aircraft, &raw.overrides, &shown);
        let options = parse_options(&mut v, &raw.fit);
        let keys = parse_keys(&mut v, &raw.vary, &aircraft, &shown);
        if raw.targets.is_empty() {
            v.issue(
                "target",
                "",
                "no [[target]]: a fit needs at least one target (docs/fit.md)",
            );
        }
        let Some(trim) = raw.trim.clone() else {
            v.issue(
                "trim",
                "",
                "missing [trim] table: the targets' points are trimmed to it, as in a sweep file \
                 (e.g. `thrust_over_solidity = 0.08`)",
            );
            return Err(v.finish().err().unwrap_or_else(|| no_trim(file)));
        };
        let integrator_steps = raw.fit.integrator_steps;
        let mut targets = Vec::new();
        for (i, t) in raw.targets.iter().enumerate() {
            if let Some(target) = parse_target(
                &mut v,
                i,
                t,
                &TargetContext {
                    file,
                    base_dir,
                    aircraft_file: &aircraft_file,
                    fit_overrides: &overrides,
                    keys: &keys,
                    trim: &trim,
                    integrator_steps,
                },
            ) {
                targets.push(target);
            }
        }
        v.finish()?;
        let mut canonical = String::new();
        canonical_toml(
            &toml::from_str::<toml::Value>(text).unwrap_or(toml::Value::Boolean(false)),
            &mut canonical,
        );
        canonical.push('\u{1f}');
        canonical_toml(&aircraft, &mut canonical);
        Ok(Self {
            file: file.to_string(),
            aircraft_file,
            aircraft_text,
            overrides,
            keys,
            targets,
            options,
            fit_hash: hex_fingerprint(canonical.as_bytes()),
        })
    }

    /// The unit coordinates of the first start (the keys' `start` values).
    #[must_use]
    pub fn first_start_unit(&self) -> Vec<f64> {
        self.keys.iter().map(|k| k.unit_of(k.start)).collect()
    }
}

fn no_trim(file: &str) -> InputError {
    InputError::single(InputIssue::new(file, "trim", "", "missing [trim] table"))
}

fn parse_options(v: &mut Validator, raw: &RawOptions) -> FitOptions {
    let mut count = |key: &str, x: Option<i64>, lo: i64, hi: i64, default: i64| -> i64 {
        match x {
            None => default,
            Some(x) if (lo..=hi).contains(&x) => x,
            Some(x) => {
                v.issue(key, x, format!("must be an integer in [{lo}, {hi}]"));
                default
            }
        }
    };
    let starts = count("fit.starts", raw.starts, 1, MAX_STARTS, 3);
    let max_iterations = count("fit.max_iterations", raw.max_iterations, 1, 1_000_000, 300);
    if let Some(n) = raw.integrator_steps {
        count("fit.integrator_steps", Some(n), 1, i64::MAX, 1);
    }
    let mut positive = |key: &str, x: Option<f64>, default: f64, max: f64| -> f64 {
        match x {
            None => default,
            Some(x) if x.is_finite() && x > 0.0 && x <= max => x,
            Some(x) => {
                v.issue(key, x, format!("must be a number > 0 and <= {max}"));
                default
            }
        }
    };
    FitOptions {
        starts: starts as usize,
        max_iterations: max_iterations as u64,
        objective_tolerance: positive(
            "fit.objective_tolerance",
            raw.objective_tolerance,
            1e-10,
            1e300,
        ),
        initial_step: positive("fit.initial_step", raw.initial_step, 0.15, 1.0),
        failure_penalty: positive("fit.failure_penalty", raw.failure_penalty, 1e4, 1e300),
    }
}

fn parse_keys(
    v: &mut Validator,
    raw: &[RawVary],
    aircraft: &toml::Value,
    aircraft_name: &str,
) -> Vec<FittedKey> {
    if raw.is_empty() {
        v.issue(
            "vary",
            "",
            "no [[vary]]: a fit needs at least one key to vary, e.g. \
             `[[vary]] key = \"wing.modes.q1.mass\", min = 1000, max = 30000`",
        );
    }
    let mut keys = Vec::new();
    for (i, r) in raw.iter().enumerate() {
        let at = format!("vary[{i}]");
        if raw[..i].iter().any(|o| o.key == r.key) {
            v.issue(
                &format!("{at}.key"),
                format!("{:?}", r.key),
                "is varied twice",
            );
            continue;
        }
        let aircraft_value = match keypath::get(aircraft, &r.key) {
            Some(toml::Value::Float(x)) => *x,
            Some(toml::Value::Integer(_)) => {
                v.issue(
                    &format!("{at}.key"),
                    format!("{:?}", r.key),
                    format!(
                        "is an integer in the aircraft ({aircraft_name}): only real-valued keys \
                         can be fitted (write it with a decimal point if it is a real quantity)"
                    ),
                );
                continue;
            }
            Some(other) => {
                v.issue(
                    &format!("{at}.key"),
                    format!("{:?}", r.key),
                    format!(
                        "is a {} in the aircraft ({aircraft_name}), not a number",
                        other.type_str()
                    ),
                );
                continue;
            }
            None => {
                let mut probe = aircraft.clone();
                let reason = keypath::set_existing(&mut probe, &r.key, &toml::Value::Float(0.0))
                    .err()
                    .unwrap_or_else(|| "no such key".to_string());
                v.issue(
                    &format!("{at}.key"),
                    format!("{:?}", r.key),
                    format!("{reason} ({aircraft_name})"),
                );
                continue;
            }
        };
        let scale = match r.scale.as_deref() {
            None | Some("linear") => Scale::Linear,
            Some("log") => Scale::Log,
            Some(other) => {
                v.issue(
                    &format!("{at}.scale"),
                    format!("{other:?}"),
                    "must be \"linear\" or \"log\"",
                );
                Scale::Linear
            }
        };
        let mut ok = true;
        for (name, x) in [("min", r.min), ("max", r.max)] {
            if !x.is_finite() {
                v.issue(&format!("{at}.{name}"), x, "must be a finite number");
                ok = false;
            }
        }
        if ok && r.max <= r.min {
            v.issue(
                &format!("{at}.max"),
                r.max,
                format!("must be greater than min ({})", r.min),
            );
            ok = false;
        }
        if ok && scale == Scale::Log && r.min <= 0.0 {
            v.issue(
                &format!("{at}.min"),
                r.min,
                "must be > 0 on a log scale (or give scale = \"linear\")",
            );
            ok = false;
        }
        let start = r.start.unwrap_or(aircraft_value);
        if ok && !(start.is_finite() && start >= r.min && start <= r.max) {
            let (key, what) = if r.start.is_some() {
                (format!("{at}.start"), "the start")
            } else {
                (format!("{at}.key"), "the aircraft's value")
            };
            v.issue(
                &key,
                start,
                format!(
                    "{what} of {} lies outside the bounds [{}, {}]{}",
                    r.key,
                    r.min,
                    r.max,
                    if r.start.is_some() {
                        ""
                    } else {
                        ": widen them or give `start`"
                    }
                ),
            );
            ok = false;
        }
        if ok {
            keys.push(FittedKey {
                key: r.key.clone(),
                min: r.min,
                max: r.max,
                scale,
                start,
                aircraft_value,
            });
        }
    }
    keys
}

/// What every target's sweep is formed from.
struct TargetContext<'a> {
    file: &'a str,
    base_dir: &'a Path,
    aircraft_file: &'a Path,
    fit_overrides: &'a [(String, toml::Value)],
    keys: &'a [FittedKey],
    trim: &'a toml::Table,
    integrator_steps: Option<i64>,
}

/// The grid-axis keys a target may give, in the sweep grid's order.
const AXIS_KEYS: [&str; 4] = ["tilt_deg", "speed_ratio", "speed_m_s", "speed_knots"];

fn parse_target(
    v: &mut Validator,
    i: usize,
    t: &RawTarget,
    ctx: &TargetContext<'_>,
) -> Option<Target> {
    let at = format!("target[{i}]");
    let issues_before = v_count(v);
    let name = t.name.clone().unwrap_or_else(|| format!("target {i}"));
    if !(t.tolerance.is_finite() && t.tolerance > 0.0) {
        v.issue(
            &format!("{at}.tolerance"),
            t.tolerance,
            "must be a number > 0",
        );
    }
    let weight = t.weight.unwrap_or(1.0);
    if !(weight.is_finite() && weight >= 0.0) {
        v.issue(&format!("{at}.weight"), weight, "must be a number >= 0");
    }
    let (axes, lines) = target_condition(v, &at, t, ctx);
    let kind = target_kind(v, &at, t, &lines);
    misplaced_keys(v, &at, t);
    // The target's overrides may not touch a fitted key.
    let target_overrides = keypath::flatten(&t.overrides);
    for (path, _) in &target_overrides {
        if ctx.keys.iter().any(|k| &k.key == path) {
            v.issue(
                &format!("{at}.overrides.{path}"),
                "",
                "is a fitted key ([[vary]]): a target cannot fix it",
            );
        }
    }
    let figure = t.figure.as_ref().map(|f| ctx.base_dir.join(f));
    if let (Some(path), Some(raw)) = (&figure, &t.figure)
        && !path.is_file()
    {
        v.issue(
            &format!("{at}.figure"),
            format!("{raw:?}"),
            format!(
                "no such sweep file {} (resolved against the fit file's directory)",
                path.display()
            ),
        );
    }
    if v_count(v) > issues_before || axes.is_empty() {
        return None;
    }
    let kind = kind?;
    let table = target_sweep_table(t, ctx, &axes, &target_overrides, &kind);
    let sweep = target_sweep(v, &at, ctx, &table, &kind)?;
    Some(Target {
        name,
        kind,
        tolerance: t.tolerance,
        weight,
        sweep,
        sweep_table: table,
        figure,
    })
}

/// A target's grid axes as written (tilt and one speed, each a number or a line) and the keys
/// that are lines (with its `parameter`, which is one).
fn target_condition<'t>(
    v: &mut Validator,
    at: &str,
    t: &'t RawTarget,
    ctx: &TargetContext<'_>,
) -> (Vec<(&'static str, &'t toml::Value)>, Vec<&'t str>) {
    // The flight condition: tilt and one speed, each a number or a line.
    let axes: Vec<(&'static str, &toml::Value)> = AXIS_KEYS
        .iter()
        .zip([&t.tilt_deg, &t.speed_ratio, &t.speed_m_s, &t.speed_knots])
        .filter_map(|(k, x)| x.as_ref().map(|x| (*k, x)))
        .collect();
    if t.tilt_deg.is_none() {
        v.issue(
            &format!("{at}.tilt_deg"),
            "",
            "missing: the pylon tilt (deg) of the target, a number or a line such as \
             { start = 0, stop = 40, step = 2.5 }",
        );
    }
    let speeds: Vec<&str> = axes
        .iter()
        .map(|(k, _)| *k)
        .filter(|k| *k != "tilt_deg")
        .collect();
    if speeds.len() != 1 {
        v.issue(
            at,
            speeds.join(", "),
            "give exactly one speed: speed_ratio (V/(Omega R)), speed_m_s or speed_knots",
        );
    }
    let mut lines: Vec<&str> = axes
        .iter()
        .filter(|(_, x)| !is_number(x))
        .map(|(k, _)| *k)
        .collect();
    if let Some(p) = &t.parameter {
        lines.push(p.key.as_str());
        if p.values.len() < 2 || p.values.iter().any(|x| !x.is_finite()) {
            v.issue(
                &format!("{at}.parameter.values"),
                format!("{:?}", p.values),
                "a target's parameter is a line: give at least two finite values",
            );
        }
        if ctx.keys.iter().any(|k| k.key == p.key) {
            v.issue(
                &format!("{at}.parameter.key"),
                format!("{:?}", p.key),
                "is a fitted key ([[vary]]): a target's line cannot run over it",
            );
        }
    }
    (axes, lines)
}

/// The single mode a target names (`mode`), an issue when it is missing or `modes` is given.
fn single_mode(v: &mut Validator, at: &str, t: &RawTarget) -> Option<String> {
    let kind_key = t.kind.as_str();
    if t.modes.is_some() {
        v.issue(
            &format!("{at}.modes"),
            "",
            format!("belongs to kind = \"frequency_order\"; a {kind_key} target names one `mode`"),
        );
    }
    match &t.mode {
        Some(m) if !m.trim().is_empty() => Some(m.clone()),
        _ => {
            v.issue(
                &format!("{at}.mode"),
                "",
                "missing: the tracked mode's name as `run` reports it (e.g. \"wing.q2\")",
            );
            None
        }
    }
}

/// The wanted value of a target (`value`), an issue when it is missing or not finite.
fn wanted(v: &mut Validator, at: &str, t: &RawTarget) -> Option<f64> {
    match t.value {
        Some(x) if x.is_finite() => Some(x),
        Some(x) => {
            v.issue(&format!("{at}.value"), x, "must be a finite number");
            None
        }
        None => {
            v.issue(&format!("{at}.value"), "", "missing: the wanted value");
            None
        }
    }
}

/// What a target measures, from its `kind` and the keys that kind needs; `lines` are the
/// condition's keys that are lines.
fn target_kind(v: &mut Validator, at: &str, t: &RawTarget, lines: &[&str]) -> Option<TargetKind> {
    let kind_key = t.kind.as_str();
    let component_match = match t.mode_match.as_deref() {
        None | Some("exact") => false,
        Some("component") => true,
        Some(other) => {
            v.issue(
                &format!("{at}.mode_match"),
                format!("{other:?}"),
                "must be \"exact\" (the branch of that name) or \"component\" (also a coupled \
                 branch with the mode as one of its `+`-joined components)",
            );
            false
        }
    };
    if t.mode_match.is_some() && t.kind != "crossing" {
        v.issue(
            &format!("{at}.mode_match"),
            "",
            "only a crossing target matches by component: a point quantity needs one mode",
        );
    }
    match kind_key {
        "crossing" => crossing_kind(v, at, t, lines, component_match),
        "damping_trend" => damping_trend_kind(v, at, t, lines),
        "frequency_order" => frequency_order_kind(v, at, t, lines),
        other => {
            if let Some(quantity) = ModeQuantity::from_key(other) {
                let mode = single_mode(v, at, t);
                let value = wanted(v, at, t);
                point_only(v, at, lines, kind_key);
                match (mode, value) {
                    (Some(mode), Some(value)) => Some(TargetKind::Mode {
                        mode,
                        quantity,
                        value,
                    }),
                    _ => None,
                }
            } else {
                v.issue(
                    &format!("{at}.kind"),
                    format!("{other:?}"),
                    "must be one of \"crossing\", \"damping_per_s\", \"damping_ratio\", \
                     \"frequency_hz\", \"frequency_per_rev\", \"frequency_order\", \
                     \"damping_trend\"",
                );
                None
            }
        }
    }
}

/// A `crossing` target: one mode, the wanted crossing coordinate along its one line.
fn crossing_kind(
    v: &mut Validator,
    at: &str,
    t: &RawTarget,
    lines: &[&str],
    component_match: bool,
) -> Option<TargetKind> {
    let mode = single_mode(v, at, t);
    let value = wanted(v, at, t);
    if lines.len() != 1 {
        v.issue(
            at,
            lines.join(", "),
            "a crossing target runs along one line: give exactly one of tilt_deg and \
             the speed as a line ({ start, stop, step } or an array) and the other as a \
             number",
        );
    }
    let direction = match t.direction.as_deref() {
        None | Some("any") => None,
        Some("stable_to_unstable") => Some(CrossingDirection::StableToUnstable),
        Some("unstable_to_stable") => Some(CrossingDirection::UnstableToStable),
        Some(other) => {
            v.issue(
                &format!("{at}.direction"),
                format!("{other:?}"),
                "must be \"stable_to_unstable\", \"unstable_to_stable\" or \"any\" \
                 (along increasing coordinate)",
            );
            None
        }
    };
    match (mode, value, lines.first()) {
        (Some(mode), Some(value), Some(axis)) => Some(TargetKind::Crossing {
            mode,
            axis: (*axis).to_string(),
            direction,
            value,
            component_match,
        }),
        _ => None,
    }
}

/// A `damping_trend` target: one mode whose damping rises or falls along its one line.
fn damping_trend_kind(
    v: &mut Validator,
    at: &str,
    t: &RawTarget,
    lines: &[&str],
) -> Option<TargetKind> {
    let mode = single_mode(v, at, t);
    if t.value.is_some() {
        v.issue(
            &format!("{at}.value"),
            "",
            "a damping_trend target has no value: give `trend = \"rises\"` or \
             `\"falls\"`",
        );
    }
    if lines.len() != 1 {
        v.issue(
            at,
            lines.join(", "),
            "a damping_trend target runs along one line: give exactly one of tilt_deg, \
             the speed and `parameter` as a line and the others as numbers",
        );
    }
    let rises = match t.trend.as_deref() {
        Some("rises") => Some(true),
        Some("falls") => Some(false),
        other => {
            v.issue(
                &format!("{at}.trend"),
                other.map(|o| format!("{o:?}")).unwrap_or_default(),
                "must be \"rises\" or \"falls\": how the damping must change along \
                 increasing coordinate",
            );
            None
        }
    };
    match (mode, rises, lines.first()) {
        (Some(mode), Some(rises), Some(axis)) => Some(TargetKind::DampingTrend {
            mode,
            axis: (*axis).to_string(),
            rises,
        }),
        _ => None,
    }
}

/// A `frequency_order` target: its modes' frequencies increase in the order given, at a point.
fn frequency_order_kind(
    v: &mut Validator,
    at: &str,
    t: &RawTarget,
    lines: &[&str],
) -> Option<TargetKind> {
    let kind_key = t.kind.as_str();
    if t.mode.is_some() {
        v.issue(
            &format!("{at}.mode"),
            "",
            "a frequency_order target names its modes in `modes`, lowest frequency first",
        );
    }
    if t.value.is_some() {
        v.issue(
            &format!("{at}.value"),
            "",
            "a frequency_order target has no value: its modes' frequencies must \
             increase in the order given",
        );
    }
    point_only(v, at, lines, kind_key);
    match &t.modes {
        Some(m) if m.len() >= 2 => Some(TargetKind::FrequencyOrder { modes: m.clone() }),
        other => {
            v.issue(
                &format!("{at}.modes"),
                format!("{other:?}"),
                "needs at least two mode names, lowest frequency first",
            );
            None
        }
    }
}

/// Keys that belong to another kind of target.
fn misplaced_keys(v: &mut Validator, at: &str, t: &RawTarget) {
    let kind_key = t.kind.as_str();
    if kind_key != "damping_trend" && t.trend.is_some() {
        v.issue(
            &format!("{at}.trend"),
            "",
            "only a damping_trend target has a trend",
        );
    }
    if !matches!(kind_key, "crossing" | "damping_trend") && t.parameter.is_some() {
        v.issue(
            &format!("{at}.parameter"),
            "",
            "only a crossing or damping_trend target runs along a parameter line",
        );
    }
    if kind_key != "crossing" && t.direction.is_some() {
        v.issue(
            &format!("{at}.direction"),
            "",
            "only a crossing target has a direction",
        );
    }
}

/// The sweep table that measures a target (without its aircraft): the fit's and the target's
/// overrides, the grid of its condition and parameter, the fit's trim, the chart's axis.
fn target_sweep_table(
    t: &RawTarget,
    ctx: &TargetContext<'_>,
    axes: &[(&str, &toml::Value)],
    target_overrides: &[(String, toml::Value)],
    kind: &TargetKind,
) -> toml::Table {
    // The sweep that measures the target.
    let mut table = toml::Table::new();
    let mut overrides = toml::Table::new();
    for (path, value) in ctx.fit_overrides.iter().chain(target_overrides) {
        overrides.insert(path.clone(), value.clone());
    }
    table.insert("overrides".into(), toml::Value::Table(overrides));
    let mut grid = toml::Table::new();
    for (key, value) in axes {
        let axis = match value {
            toml::Value::Array(items) => {
                let mut t = toml::Table::new();
                t.insert("values".into(), toml::Value::Array(items.clone()));
                toml::Value::Table(t)
            }
            toml::Value::Table(_) => (*value).clone(),
            number => {
                let mut t = toml::Table::new();
                t.insert("values".into(), toml::Value::Array(vec![(*number).clone()]));
                toml::Value::Table(t)
            }
        };
        grid.insert((*key).to_string(), axis);
    }
    if let Some(p) = &t.parameter {
        let mut axis = toml::Table::new();
        axis.insert("key".into(), toml::Value::String(p.key.clone()));
        axis.insert(
            "values".into(),
            toml::Value::Array(p.values.iter().map(|x| toml::Value::Float(*x)).collect()),
        );
        grid.insert(
            "parameter".into(),
            toml::Value::Array(vec![toml::Value::Table(axis)]),
        );
    }
    table.insert("grid".into(), toml::Value::Table(grid));
    table.insert("trim".into(), toml::Value::Table(ctx.trim.clone()));
    if let TargetKind::Crossing { axis, .. } | TargetKind::DampingTrend { axis, .. } = kind {
        let mut charts = toml::Table::new();
        charts.insert(
            "vs".into(),
            toml::Value::Array(vec![toml::Value::String(axis.clone())]),
        );
        table.insert("charts".into(), toml::Value::Table(charts));
    }
    if let Some(n) = ctx.integrator_steps {
        let mut run = toml::Table::new();
        run.insert("integrator_steps".into(), toml::Value::Integer(n));
        table.insert("run".into(), toml::Value::Table(run));
    }
    table
}

/// The target's sweep parsed as a sweep file is (its issues renamed to the target's keys).
fn target_sweep(
    v: &mut Validator,
    at: &str,
    ctx: &TargetContext<'_>,
    table: &toml::Table,
    kind: &TargetKind,
) -> Option<SweepSpec> {
    let mut full = table.clone();
    full.insert(
        "aircraft".into(),
        toml::Value::String(
            std::path::absolute(ctx.aircraft_file)
                .unwrap_or_else(|_| ctx.aircraft_file.to_path_buf())
                .display()
                .to_string(),
        ),
    );
    let text = toml::to_string(&full).unwrap_or_default();
    let sweep = match SweepSpec::parse(&text, ctx.file, Path::new("")) {
        Ok(sweep) => sweep,
        Err(e) => {
            for issue in e.issues {
                let key = issue
                    .key
                    .strip_prefix("grid.")
                    .map_or_else(|| issue.key.clone(), |rest| format!("{at}.{rest}"));
                let key = key
                    .strip_prefix("overrides.")
                    .map_or(key.clone(), |rest| format!("{at}.overrides.{rest}"));
                v.issue(&key, &issue.value, issue.message);
            }
            return None;
        }
    };
    if let TargetKind::Crossing { axis, .. } | TargetKind::DampingTrend { axis, .. } = kind
        && sweep
            .grid
            .axes
            .iter()
            .any(|a| &a.name == axis && a.values.len() < 2)
    {
        v.issue(
            &format!("{at}.{axis}"),
            "",
            "a crossing or damping_trend target's line needs at least two values",
        );
        return None;
    }
    Some(sweep)
}

/// A point target's flight condition must be one point.
fn point_only(v: &mut Validator, at: &str, lines: &[&str], kind: &str) {
    for axis in lines {
        v.issue(
            &format!("{at}.{axis}"),
            "",
            format!("a {kind} target is measured at one flight condition: give a number"),
        );
    }
}

fn is_number(x: &toml::Value) -> bool {
    matches!(x, toml::Value::Float(_) | toml::Value::Integer(_))
}

/// Issues recorded so far (to tell whether a target added any).
fn v_count(v: &Validator) -> usize {
    v.issue_count()
}
