//! The study being set up: the sweep document and the fields the workstation edits in place.
//!
//! The sweep file stays the one source of truth for how a grid point's inputs are formed: each
//! edited field is written into the sweep document, and the document is parsed and validated
//! by [`SweepSpec::parse`] exactly as a file on disk would be. The document is kept as
//! `toml_edit` holds it, with the file's comments, key order and layout: an edit changes only
//! the value it sets (keeping that line's comment), so a saved study reads like the file it was
//! opened from, and saving an unedited study writes the file back as it was.

use crate::model::aircraft::InflowModelKind;
use crate::model::input::{InputError, InputIssue};
use crate::sweep::input::keypath;
use crate::sweep::input::spec::SweepSpec;
use clap::ValueEnum;
use std::path::{Path, PathBuf};
use toml_edit::{DocumentMut, Item, TableLike};

/// The built-in default study (`sweeps/default.toml`).
pub const DEFAULT_STUDY: &str = include_str!("../../sweeps/default.toml");
/// The aircraft of the built-in default study, inlined so the study runs from any directory.
pub const DEFAULT_AIRCRAFT: &str = include_str!("../../assets/aircraft/paper_fit.toml");
/// The file [`DEFAULT_AIRCRAFT`] is a copy of, as messages name it.
pub const DEFAULT_AIRCRAFT_FILE: &str = "assets/aircraft/paper_fit.toml";
/// How messages name the built-in study.
const BUILT_IN_STUDY: &str = "sweeps/default.toml (built in)";

/// Override key of the rotor speed.
const ROTOR_SPEED_KEY: &str = "rotor.rotor_speed_rad_s";
/// Override key of the first wing mode's (vertical bending) stiffness.
const WING_BENDING_KEY: &str = "wing.modes.0.stiffness";
/// Override key of the third wing mode's (torsion) stiffness.
const WING_TORSION_KEY: &str = "wing.modes.2.stiffness";
/// Override key of the inflow model in a case.
const INFLOW_MODEL_KEY: &str = "inflow.model";
/// The inflow model a case name names (the case then sets `inflow.model`): the model's file and
/// command-line name (`uniform`, `momentum`, `peters_he`).
fn inflow_model_named(name: &str) -> Option<InflowModelKind> {
    InflowModelKind::from_str(name, false).ok()
}

/// The names of the inflow models, comma separated, for messages.
fn inflow_model_names() -> String {
    InflowModelKind::value_variants()
        .iter()
        .filter_map(ValueEnum::to_possible_value)
        .map(|value| value.get_name().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}
/// The wake-bending coefficient key in a case's overrides.
const WAKE_BENDING_KEY: &str = "inflow.wake_bending";

/// An editable field of the setup pane.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Field {
    /// The aircraft file (relative to the sweep's directory).
    Aircraft,
    /// Rotor speed (rad/s).
    RotorSpeed,
    /// The fixed trim thrust target (C_T/sigma or C_T, as the sweep names it).
    ThrustTarget,
    /// The cases by name; a name that is an inflow model makes a case with that model.
    Cases,
    /// The wake-bending coefficient K_R of every Peters-He case.
    WakeBending,
    /// Wing vertical bending stiffness (N/m), modal wing mode 0.
    WingBendingStiffness,
    /// Wing torsion stiffness (N m/rad), modal wing mode 2.
    WingTorsionStiffness,
    /// The tilt axis (deg): `start:stop:step` or a comma list.
    Tilt,
    /// The speed axis in the sweep's unit: `start:stop:step` or a comma list.
    Speed,
    /// Worker threads, or `auto` for one per core.
    Threads,
}

impl Field {
    /// All fields, in display order.
    pub const ALL: [Field; 10] = [
        Field::Aircraft,
        Field::RotorSpeed,
        Field::ThrustTarget,
        Field::Cases,
        Field::WingBendingStiffness,
        Field::WingTorsionStiffness,
        Field::Tilt,
        Field::Speed,
        Field::Threads,
        Field::WakeBending,
    ];

    /// The sweep-file key the field writes (used in messages).
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Field::Aircraft => "aircraft",
            Field::RotorSpeed => "overrides.rotor.rotor_speed_rad_s",
            Field::ThrustTarget => "trim",
            Field::Cases => "case",
            Field::WakeBending => "case.overrides.inflow.wake_bending",
            Field::WingBendingStiffness => "overrides.wing.modes.0.stiffness",
            Field::WingTorsionStiffness => "overrides.wing.modes.2.stiffness",
            Field::Tilt => "grid.tilt_deg",
            Field::Speed => "grid.<speed axis>",
            Field::Threads => "run.jobs",
        }
    }
}

/// The value at flattened key path `path` of a case's `overrides` (keys joined by `.`, as
/// [`keypath::flatten`] names them, so `"inflow.model" = ...` and `inflow.model = ...` agree;
/// of two that agree, the later, as the sweep applies them).
fn case_override(case: &toml::Value, path: &str) -> Option<toml::Value> {
    let overrides = case.get("overrides")?.as_table()?;
    keypath::flatten(overrides)
        .into_iter()
        .rev()
        .find(|(p, _)| p == path)
        .map(|(_, value)| value)
}

/// The cases of a sweep document whose overrides select the Peters-He inflow.
fn peters_he_cases(document: &toml::Table) -> Vec<&toml::Value> {
    match document.get("case") {
        Some(toml::Value::Array(cases)) => cases
            .iter()
            .filter(|c| {
                case_override(c, INFLOW_MODEL_KEY)
                    .and_then(|v| v.as_str().and_then(inflow_model_named))
                    == Some(InflowModelKind::PetersHe)
            })
            .collect(),
        _ => Vec::new(),
    }
}

/// The table `key` of the document's root, made a `[key]` table when missing; an error naming
/// `field_key` when the document has `key` as something other than a table.
fn root_table<'a>(
    document: &'a mut DocumentMut,
    key: &str,
    file: &str,
    field_key: &str,
) -> Result<&'a mut dyn TableLike, InputError> {
    let item = document
        .as_table_mut()
        .entry(key)
        .or_insert_with(toml_edit::table);
    item.as_table_like_mut().ok_or_else(|| {
        issue(
            file,
            field_key,
            "",
            &format!("the study's `{key}` is not a table; edit the file"),
        )
    })
}

/// A number for an axis: an integer when it is one (so `0:90:5` writes `start = 0`).
fn axis_number(x: f64) -> toml_edit::Value {
    if x.fract() == 0.0 && x.abs() < 1e15 {
        toml_edit::Value::from(x as i64)
    } else {
        toml_edit::Value::from(x)
    }
}

/// Places `table` and its tables at positions `next`, `next + 1`, ... (in their order), so that
/// tables moved in from another file are written after the document's own.
fn place_after(table: &mut toml_edit::Table, next: &mut isize) {
    table.set_position(Some(*next));
    *next += 1;
    for (_, item) in table.iter_mut() {
        match item {
            Item::Table(t) => place_after(t, next),
            Item::ArrayOfTables(tables) => tables.iter_mut().for_each(|t| place_after(t, next)),
            _ => {}
        }
    }
}

/// The study: the sweep document, its validated specification and the field texts.
#[derive(Clone, Debug)]
pub struct Setup {
    /// The sweep file as named in messages (and the default path for `s`).
    pub file: String,
    /// Directory relative aircraft paths resolve against.
    pub base_dir: PathBuf,
    /// The current sweep document as written (comments and layout kept).
    edit: DocumentMut,
    /// The current sweep document as values (read by the fields).
    document: toml::Table,
    /// Field texts as shown and edited.
    texts: Vec<String>,
    /// The validated specification of the current document.
    spec: SweepSpec,
}

fn issue(file: &str, key: &str, value: impl std::fmt::Display, message: &str) -> InputError {
    InputError::single(InputIssue::new(file, key, value, message))
}

/// A sweep's thrust demand in newtons as the setup pane shows it.
fn thrust_text(thrust: &crate::sweep::input::thrust_schedule::ThrustSchedule) -> String {
    use crate::sweep::input::thrust_schedule::ThrustSchedule;
    match thrust {
        ThrustSchedule::LevelFlight {
            torque_limit_n_m,
            torque_limit_speed_m_s,
        } => format!(
            "level flight, torque limit {} N m from {:.0} kt",
            format_number(*torque_limit_n_m),
            torque_limit_speed_m_s / crate::sweep::input::grid::METRES_PER_SECOND_PER_KNOT
        ),
        ThrustSchedule::DragLaw {
            reference_thrust_n,
            reference_speed_m_s,
        } => format!(
            "drag law, {} N at {:.0} kt",
            format_number(*reference_thrust_n),
            reference_speed_m_s / crate::sweep::input::grid::METRES_PER_SECOND_PER_KNOT
        ),
        ThrustSchedule::Table {
            axis,
            points,
            thrust_n,
        } => {
            let (lo, hi) = thrust_n
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
                    (a.min(*t), b.max(*t))
                });
            format!(
                "{} to {} N along {axis} ({} values)",
                format_number(lo),
                format_number(hi),
                points.len()
            )
        }
    }
}

/// A number with at most ten significant digits, without trailing zeros.
#[must_use]
pub fn format_number(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let magnitude = x.abs().log10().floor() as i32;
    if !(-4..=9).contains(&magnitude) {
        return format!("{x:e}");
    }
    let decimals = (9 - magnitude).clamp(0, 12) as usize;
    let text = format!("{x:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// An axis as text: `start:stop:step` when evenly spaced with three or more values, else a
/// comma list.
#[must_use]
pub fn format_axis(values: &[f64]) -> String {
    if values.len() >= 3 {
        let step = values[1] - values[0];
        let even = step > 0.0
            && values
                .windows(2)
                .all(|w| ((w[1] - w[0]) - step).abs() <= 1e-9 * step.abs().max(1.0));
        if even {
            return format!(
                "{}:{}:{}",
                format_number(values[0]),
                format_number(values[values.len() - 1]),
                format_number(step)
            );
        }
    }
    values
        .iter()
        .map(|v| format_number(*v))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Parses axis text (`start:stop:step` or a comma list) into a sweep-file axis
/// (`{ start, stop, step }` or `{ values = [...] }`).
fn parse_axis(file: &str, key: &str, text: &str) -> Result<toml_edit::InlineTable, InputError> {
    let number = |s: &str| -> Result<f64, InputError> {
        s.trim()
            .parse::<f64>()
            .map_err(|_| issue(file, key, format!("{text:?}"), "not a number list"))
    };
    let mut table = toml_edit::InlineTable::new();
    if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        let [start, stop, step] = parts.as_slice() else {
            return Err(issue(
                file,
                key,
                format!("{text:?}"),
                "a range is start:stop:step",
            ));
        };
        table.insert("start", axis_number(number(start)?));
        table.insert("stop", axis_number(number(stop)?));
        table.insert("step", axis_number(number(step)?));
    } else {
        let values = text
            .split(',')
            .filter(|s| !s.trim().is_empty())
            .map(|s| number(s).map(axis_number))
            .collect::<Result<toml_edit::Array, _>>()?;
        table.insert("values", toml_edit::Value::Array(values));
    }
    Ok(table)
}

impl Setup {
    /// The built-in default study with its aircraft inlined.
    pub fn default_study() -> Result<Self, InputError> {
        let file = BUILT_IN_STUDY;
        let mut edit: DocumentMut = DEFAULT_STUDY
            .parse()
            .map_err(|e| issue(file, "", "", &format!("built-in study: {e}")))?;
        let aircraft: DocumentMut = DEFAULT_AIRCRAFT
            .parse()
            .map_err(|e| issue(file, "aircraft", "", &format!("built-in aircraft: {e}")))?;
        let mut aircraft = aircraft.as_table().clone();
        place_after(&mut aircraft, &mut 1_000_000);
        aircraft.set_implicit(false);
        // The study's header comment stood above `aircraft = "..."`: it moves above [grid].
        let header = edit
            .key("aircraft")
            .and_then(|k| k.leaf_decor().prefix())
            .and_then(|p| p.as_str())
            .unwrap_or("")
            .to_string();
        if let Some(Item::Table(grid)) = edit.get_mut("grid") {
            let own = grid
                .decor()
                .prefix()
                .and_then(|p| p.as_str())
                .unwrap_or("")
                .to_string();
            grid.decor_mut().set_prefix(format!("{header}{own}"));
        }
        aircraft.decor_mut().set_prefix(
            "\n# The built-in aircraft (assets/aircraft/paper_fit.toml), inlined so that the study \
             runs from any directory.\n",
        );
        edit.insert("aircraft", Item::Table(aircraft));
        Self::from_edit(edit, file, Path::new("."))
    }

    /// A study from a sweep file.
    pub fn from_file(path: &Path) -> Result<Self, InputError> {
        let file = path.display().to_string();
        let text = crate::model::input::read_input_file(path, "sweep")?;
        let base = path.parent().unwrap_or_else(|| Path::new("."));
        Self::from_text(&text, &file, base)
    }

    /// A study from sweep text named `file`, relative paths resolving against `base_dir`.
    pub fn from_text(text: &str, file: &str, base_dir: &Path) -> Result<Self, InputError> {
        // The schema's messages (with line numbers) first, then the layout-keeping document.
        toml::from_str::<toml::Table>(text)
            .map_err(|e| crate::model::input::from_toml_error(file, text, &e))?;
        let edit: DocumentMut = text
            .parse()
            .map_err(|e| issue(file, "<document>", "", &format!("{e}")))?;
        Self::from_edit(edit, file, base_dir)
    }

    fn from_edit(edit: DocumentMut, file: &str, base_dir: &Path) -> Result<Self, InputError> {
        let (spec, document) = Self::validate(&edit, file, base_dir)?;
        let mut setup = Self {
            file: file.to_string(),
            base_dir: base_dir.to_path_buf(),
            edit,
            document,
            texts: Vec::new(),
            spec,
        };
        setup.texts = Field::ALL.iter().map(|f| setup.current_text(*f)).collect();
        Ok(setup)
    }

    /// The study with aircraft overrides added to its `[overrides]` (`tui --set KEY=VALUE`):
    /// each key path is written into the document (replacing the study's own value of that
    /// key), so the study runs with it and `s` saves it; the whole study is validated again.
    pub fn with_overrides(self, overrides: &[(String, toml::Value)]) -> Result<Self, InputError> {
        if overrides.is_empty() {
            return Ok(self);
        }
        // Each key must exist in the study's aircraft, as `run --set` requires: a bad key names
        // `--set`, the key and the aircraft file it was applied to.
        let aircraft_file = match &self.spec.aircraft_file {
            Some(p) => p.display().to_string(),
            None if self.file == BUILT_IN_STUDY => {
                format!("{DEFAULT_AIRCRAFT_FILE} (built into {BUILT_IN_STUDY})")
            }
            None => format!("{} [aircraft]", self.file),
        };
        let mut aircraft = self.spec.aircraft.clone();
        for (key, value) in overrides {
            keypath::set_existing(&mut aircraft, key, value).map_err(|reason| {
                issue(
                    &aircraft_file,
                    &format!("--set {key}"),
                    keypath::show(value),
                    &format!("{reason} (the aircraft of the study {})", self.file),
                )
            })?;
        }
        let mut edit = self.edit.clone();
        for (key, value) in overrides {
            let shown = format!("overrides.{key}");
            let parsed: toml_edit::Value = value
                .to_string()
                .parse()
                .map_err(|e| issue(&self.file, &shown, value, &format!("not a TOML value: {e}")))?;
            keypath::edit_set(
                root_table(&mut edit, "overrides", &self.file, &shown)?,
                key,
                parsed,
            );
        }
        Self::from_edit(edit, &self.file, &self.base_dir)
    }

    /// The document's specification (validated as a file on disk is) and its values.
    fn validate(
        edit: &DocumentMut,
        file: &str,
        base_dir: &Path,
    ) -> Result<(SweepSpec, toml::Table), InputError> {
        let text = edit.to_string();
        let document: toml::Table = toml::from_str(&text)
            .map_err(|e| crate::model::input::from_toml_error(file, &text, &e))?;
        let spec = SweepSpec::parse(&text, file, base_dir)?;
        {
            use crate::sweep::running::evaluator::ModelEvaluator;
            let probe = ModelEvaluator::new(&spec, base_dir);
            spec.check_aircraft(|v| ModelEvaluator::deserialize_resolved(v, probe.base_dir()))?;
        }
        Ok((spec, document))
    }

    /// The validated specification of the study.
    #[must_use]
    pub fn spec(&self) -> &SweepSpec {
        &self.spec
    }

    /// The text of a field.
    #[must_use]
    pub fn text(&self, field: Field) -> &str {
        Field::ALL
            .iter()
            .position(|f| *f == field)
            .and_then(|i| self.texts.get(i))
            .map_or("", String::as_str)
    }

    /// The field's label with its unit.
    #[must_use]
    pub fn label(&self, field: Field) -> String {
        match field {
            Field::Aircraft => "aircraft".into(),
            Field::RotorSpeed => "rotor speed (rad/s)".into(),
            Field::ThrustTarget if self.spec.trim.thrust.is_some() => "thrust (N)".into(),
            Field::ThrustTarget => match self.spec.trim.quantity {
                crate::sweep::input::spec::ThrustQuantity::ThrustCoefficient => "thrust C_T".into(),
                crate::sweep::input::spec::ThrustQuantity::ThrustOverSolidity => {
                    "thrust C_T/sigma".into()
                }
            },
            Field::Cases => "cases".into(),
            Field::WakeBending => "wake bending K_R".into(),
            Field::WingBendingStiffness => "wing bending K (N/m)".into(),
            Field::WingTorsionStiffness => "wing torsion K (N m/rad)".into(),
            Field::Tilt => "tilt (deg)".into(),
            Field::Speed => format!("speed ({})", self.spec.grid.speed_unit.unit_text()),
            Field::Threads => "threads".into(),
        }
    }

    /// The field's text as the current specification gives it.
    fn current_text(&self, field: Field) -> String {
        let spec = &self.spec;
        let na = || "n/a".to_string();
        match field {
            Field::Aircraft => match self.document.get("aircraft") {
                Some(toml::Value::String(s)) => s.clone(),
                _ => "(inline)".into(),
            },
            Field::RotorSpeed => {
                keypath::number_at(&spec.aircraft, ROTOR_SPEED_KEY).map_or_else(na, format_number)
            }
            Field::ThrustTarget => match (&spec.trim.thrust, &spec.trim.schedule) {
                // A thrust in newtons: what the sweep's [trim] asks for, in its own words (a
                // number typed here replaces it by a fixed coefficient, as for a schedule).
                (Some(thrust), _) => thrust_text(thrust),
                (None, crate::sweep::input::spec::TrimSchedule::Fixed(v)) => format_number(*v),
                (None, crate::sweep::input::spec::TrimSchedule::Tilt { .. }) => "scheduled".into(),
            },
            Field::Cases => spec
                .cases
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            Field::WakeBending => peters_he_cases(&self.document)
                .iter()
                .find_map(|case| {
                    case_override(case, WAKE_BENDING_KEY)
                        .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
                })
                .map_or_else(na, format_number),
            Field::WingBendingStiffness => {
                keypath::number_at(&spec.aircraft, WING_BENDING_KEY).map_or_else(na, format_number)
            }
            Field::WingTorsionStiffness => {
                keypath::number_at(&spec.aircraft, WING_TORSION_KEY).map_or_else(na, format_number)
            }
            Field::Tilt => format_axis(&spec.grid.axes[0].values),
            Field::Speed => format_axis(&spec.grid.axes[1].values),
            Field::Threads => spec
                .run
                .jobs
                .map_or_else(|| "auto".into(), |j| j.to_string()),
        }
    }

    /// Sets a field to `text`: writes it into the sweep document (where the file has the key,
    /// keeping its comment; otherwise as a new key) and validates the whole study. On error
    /// nothing changes and the error names the file, the key and the value.
    pub fn set(&mut self, field: Field, text: &str) -> Result<(), InputError> {
        let text = text.trim();
        let file = self.file.clone();
        let mut edit = self.edit.clone();
        let key = field.key();
        let number = |s: &str| -> Result<f64, InputError> {
            s.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| issue(&file, key, format!("{s:?}"), "not a number"))
        };
        match field {
            Field::Aircraft => {
                if text.is_empty() {
                    return Err(issue(&file, key, "\"\"", "give an aircraft file"));
                }
                let item = edit.as_table_mut().entry("aircraft").or_insert(Item::None);
                keypath::set_keeping_decor(item, text);
            }
            Field::RotorSpeed | Field::WingBendingStiffness | Field::WingTorsionStiffness => {
                let path = match field {
                    Field::RotorSpeed => ROTOR_SPEED_KEY,
                    Field::WingBendingStiffness => WING_BENDING_KEY,
                    _ => WING_TORSION_KEY,
                };
                let value = number(text)?;
                keypath::edit_set(root_table(&mut edit, "overrides", &file, key)?, path, value);
            }
            Field::WakeBending => {
                let value = number(text)?;
                let mut applied = 0;
                let mut apply = |case: &mut dyn TableLike| {
                    let Some(overrides) =
                        case.get_mut("overrides").and_then(Item::as_table_like_mut)
                    else {
                        return;
                    };
                    let model = keypath::edit_leaf_mut(overrides, INFLOW_MODEL_KEY)
                        .and_then(|item| item.as_str().and_then(inflow_model_named));
                    if model == Some(InflowModelKind::PetersHe) {
                        keypath::edit_set(overrides, WAKE_BENDING_KEY, value);
                        applied += 1;
                    }
                };
                match edit.get_mut("case") {
                    Some(Item::ArrayOfTables(cases)) => {
                        cases.iter_mut().for_each(|c| apply(c));
                    }
                    Some(Item::Value(toml_edit::Value::Array(cases))) => cases
                        .iter_mut()
                        .filter_map(toml_edit::Value::as_inline_table_mut)
                        .for_each(|c| apply(c)),
                    _ => return Err(issue(&file, key, text, "the study has no cases")),
                }
                if applied == 0 {
                    return Err(issue(
                        &file,
                        key,
                        text,
                        "no case uses the Peters-He inflow (add a case named peters_he)",
                    ));
                }
            }
            Field::ThrustTarget => {
                let value = number(text)?;
                let quantity = match self.spec.trim.quantity {
                    crate::sweep::input::spec::ThrustQuantity::ThrustCoefficient => {
                        "thrust_coefficient"
                    }
                    crate::sweep::input::spec::ThrustQuantity::ThrustOverSolidity => {
                        "thrust_over_solidity"
                    }
                };
                // A fixed target: the other trim keys (a schedule, a thrust demand) go.
                let trim = root_table(&mut edit, "trim", &file, key)?;
                let others: Vec<String> = trim
                    .iter()
                    .map(|(k, _)| k.to_string())
                    .filter(|k| k != quantity)
                    .collect();
                for other in &others {
                    trim.remove(other);
                }
                match trim.get_mut(quantity) {
                    Some(item) => keypath::set_keeping_decor(item, value),
                    None => {
                        trim.insert(quantity, toml_edit::value(value));
                    }
                }
            }
            Field::Cases => self.set_cases(&mut edit, text)?,
            Field::Tilt | Field::Speed => {
                let axis_key = if field == Field::Tilt {
                    "tilt_deg"
                } else {
                    self.spec.grid.speed_unit.axis_name()
                };
                let full_key = format!("grid.{axis_key}");
                let axis = parse_axis(&file, &full_key, text)?;
                let grid = root_table(&mut edit, "grid", &file, &full_key)?;
                match grid.get_mut(axis_key) {
                    Some(Item::Table(table)) => {
                        // Written as a `[grid.tilt_deg]` table: its keys are replaced.
                        table.clear();
                        for (k, v) in &axis {
                            table.insert(k, Item::Value(v.clone()));
                        }
                    }
                    Some(item) => keypath::set_keeping_decor(item, axis),
                    None => {
                        grid.insert(axis_key, Item::Value(axis.into()));
                    }
                }
            }
            Field::Threads => {
                let jobs = if text == "auto" {
                    None
                } else {
                    Some(
                        text.parse::<i64>()
                            .ok()
                            .filter(|j| *j >= 1)
                            .ok_or_else(|| {
                                issue(&file, key, format!("{text:?}"), "an integer >= 1 or `auto`")
                            })?,
                    )
                };
                match jobs {
                    None => {
                        if let Some(run) = edit.get_mut("run").and_then(Item::as_table_like_mut) {
                            run.remove("jobs");
                        }
                    }
                    Some(jobs) => {
                        let run = root_table(&mut edit, "run", &file, key)?;
                        match run.get_mut("jobs") {
                            Some(item) => keypath::set_keeping_decor(item, jobs),
                            None => {
                                run.insert("jobs", toml_edit::value(jobs));
                            }
                        }
                    }
                }
            }
        }
        let (spec, document) = Self::validate(&edit, &self.file, &self.base_dir)?;
        self.edit = edit;
        self.document = document;
        self.spec = spec;
        self.texts = Field::ALL.iter().map(|f| self.current_text(*f)).collect();
        Ok(())
    }

    /// The cases by name: a case of the study is kept as written, a name that is an inflow
    /// model adds a case with that model.
    fn set_cases(&self, edit: &mut DocumentMut, text: &str) -> Result<(), InputError> {
        let file = &self.file;
        let key = Field::Cases.key();
        let names: Vec<&str> = text
            .split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .collect();
        if names.is_empty() {
            return Err(issue(file, key, "\"\"", "give at least one case"));
        }
        for name in &names {
            let known = self.spec.cases.iter().any(|c| c.name == *name)
                && self.document.contains_key("case");
            if !known && inflow_model_named(name).is_none() {
                return Err(issue(
                    file,
                    key,
                    format!("{name:?}"),
                    &format!(
                        "not a case of the study nor an inflow model ({})",
                        inflow_model_names()
                    ),
                ));
            }
        }
        let new_case = |name: &str| {
            let mut overrides = toml_edit::InlineTable::new();
            overrides.insert(INFLOW_MODEL_KEY, name.into());
            let mut case = toml_edit::InlineTable::new();
            case.insert("name", name.into());
            case.insert("overrides", toml_edit::Value::InlineTable(overrides));
            case
        };
        let name_of =
            |case: &dyn TableLike| case.get("name").and_then(Item::as_str).map(str::to_string);
        match edit.get("case") {
            Some(Item::Value(toml_edit::Value::Array(existing))) => {
                // Written as `case = [{ ... }, ...]`: kept in that form.
                let mut cases = toml_edit::Array::new();
                for name in &names {
                    let known = existing.iter().find(|c| {
                        c.as_inline_table()
                            .and_then(|t| name_of(t))
                            .is_some_and(|n| n == *name)
                    });
                    cases.push_formatted(
                        known
                            .cloned()
                            .unwrap_or_else(|| toml_edit::Value::InlineTable(new_case(name))),
                    );
                }
                if let Some(item) = edit.get_mut("case") {
                    keypath::set_keeping_decor(item, cases);
                }
            }
            existing => {
                let existing = existing.and_then(Item::as_array_of_tables);
                let mut cases = toml_edit::ArrayOfTables::new();
                for name in &names {
                    let known = existing.and_then(|a| {
                        a.iter()
                            .find(|c| name_of(*c).is_some_and(|n| n == *name))
                            .cloned()
                    });
                    let mut case = known.unwrap_or_else(|| new_case(name).into_table());
                    // Written in the order given, where the first case stood.
                    case.set_position(None);
                    cases.push(case);
                }
                edit.insert("case", Item::ArrayOfTables(cases));
            }
        }
        Ok(())
    }

    /// The study as sweep-file text (what `s` saves): the opened file with the edits, its
    /// comments and layout kept.
    pub fn to_sweep_text(&self) -> Result<String, InputError> {
        Ok(self.edit.to_string())
    }

    /// The study as sweep-file text to be written at `path`: a relative aircraft path is
    /// rewritten when the file goes to another directory, so that it still names the same
    /// aircraft file.
    pub fn to_sweep_text_at(&self, path: &Path) -> Result<String, InputError> {
        let target_dir = path.parent().unwrap_or_else(|| Path::new(""));
        let same_dir = |a: &Path, b: &Path| {
            let canon = |p: &Path| {
                let p = if p.as_os_str().is_empty() {
                    Path::new(".")
                } else {
                    p
                };
                p.canonicalize().unwrap_or_else(|_| p.to_path_buf())
            };
            canon(a) == canon(b)
        };
        match self.document.get("aircraft") {
            Some(toml::Value::String(rel))
                if Path::new(rel).is_relative() && !same_dir(target_dir, &self.base_dir) =>
            {
                let joined = self.base_dir.join(rel);
                let absolute = joined.canonicalize().unwrap_or(joined);
                let mut edit = self.edit.clone();
                if let Some(item) = edit.get_mut("aircraft") {
                    keypath::set_keeping_decor(item, absolute.display().to_string());
                }
                Ok(edit.to_string())
            }
            _ => self.to_sweep_text(),
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::sweep::study::sweep_hash;

    #[test]
    fn default_study_fields() {
        let setup = Setup::default_study().unwrap();
        assert_eq!(setup.text(Field::Tilt), "0:90:5");
        assert_eq!(setup.text(Field::Speed), "0.1:0.6:0.1");
        assert_eq!(setup.text(Field::RotorSpeed), "48");
        assert_eq!(setup.text(Field::ThrustTarget), "0.08");
        assert_eq!(setup.text(Field::Cases), "wake bending, uniform");
        assert_eq!(setup.text(Field::WakeBending), "1");
        assert_eq!(setup.text(Field::WingBendingStiffness), "9200000");
        assert_eq!(setup.text(Field::Threads), "auto");
        assert_eq!(setup.spec().grid.len(), 19 * 6 * 2);
    }

    #[test]
    fn edits_reach_the_specification_and_survive_a_save() {
        let mut setup = Setup::default_study().unwrap();
        setup.set(Field::Tilt, "0, 45, 90").unwrap();
        setup.set(Field::Speed, "0.2:0.4:0.1").unwrap();
        setup.set(Field::RotorSpeed, "40").unwrap();
        setup.set(Field::Cases, "uniform").unwrap();
        setup.set(Field::Threads, "2").unwrap();
        let spec = setup.spec();
        assert_eq!(spec.grid.axes[0].values, vec![0.0, 45.0, 90.0]);
        assert_eq!(spec.grid.axes[1].values.len(), 3);
        assert_eq!(spec.cases.len(), 1);
        assert_eq!(
            keypath::number_at(&spec.aircraft, ROTOR_SPEED_KEY),
            Some(40.0)
        );
        assert_eq!(spec.run.jobs, Some(2));
        // The saved text parses back to the same specification.
        let text = setup.to_sweep_text().unwrap();
        let again = SweepSpec::parse(&text, "saved.toml", Path::new(".")).unwrap();
        assert_eq!(sweep_hash(&again), sweep_hash(spec));
    }

    #[test]
    fn bad_edits_name_the_key_and_change_nothing() {
        let mut setup = Setup::default_study().unwrap();
        let before = sweep_hash(setup.spec());
        let e = setup.set(Field::Tilt, "0:90:0").unwrap_err();
        assert!(e.to_string().contains("grid.tilt_deg"), "{e}");
        let e = setup.set(Field::RotorSpeed, "fast").unwrap_err();
        assert!(e.to_string().contains("rotor_speed_rad_s"), "{e}");
        let e = setup.set(Field::Cases, "vortex").unwrap_err();
        assert!(e.to_string().contains("\"vortex\""), "{e}");
        assert_eq!(sweep_hash(setup.spec()), before);
        assert_eq!(setup.text(Field::Tilt), "0:90:5");
    }

    #[test]
    fn saving_elsewhere_keeps_the_aircraft_file() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let setup = Setup::from_file(&root.join("sweeps/default.toml")).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("copy.toml");
        std::fs::write(&path, setup.to_sweep_text_at(&path).unwrap()).unwrap();
        let copy = SweepSpec::from_file(&path).unwrap();
        assert_eq!(copy.aircraft, setup.spec().aircraft);
        assert_eq!(sweep_hash(&copy), sweep_hash(setup.spec()));
    }

    #[test]
    fn axis_text_round_trips() {
        assert_eq!(format_axis(&[0.0, 30.0, 60.0, 90.0]), "0:90:30");
        assert_eq!(format_axis(&[0.1, 0.3]), "0.1, 0.3");
        assert_eq!(format_axis(&[0.0, 10.0, 30.0]), "0, 10, 30");
        assert_eq!(format_number(0.1 + 0.2), "0.3");
        assert_eq!(format_number(2.5e7), "25000000");
    }

    #[test]
    fn wake_bending_edits_every_peters_he_case_and_needs_one() {
        let mut setup = Setup::default_study().unwrap();
        setup.set(Field::WakeBending, "1.5").unwrap();
        assert_eq!(setup.text(Field::WakeBending), "1.5");
        setup.set(Field::Cases, "uniform").unwrap();
        let err = setup.set(Field::WakeBending, "2").unwrap_err();
        assert!(
            err.to_string()
                .contains("case.overrides.inflow.wake_bending"),
            "{err}"
        );
        assert_eq!(setup.text(Field::WakeBending), "n/a");
    }

    #[test]
    fn wing_modes_are_addressed_by_name_as_in_sweep_files() {
        // The workstation reads aircraft keys through the sweep's key paths, so a mode is
        // found by its name (`wing.modes.q2`) as well as by its index.
        let mut setup = Setup::default_study().unwrap();
        setup.set(Field::WingBendingStiffness, "123456").unwrap();
        setup.set(Field::WingTorsionStiffness, "654321").unwrap();
        let aircraft = &setup.spec().aircraft;
        assert_eq!(
            keypath::number_at(aircraft, "wing.modes.q1.stiffness"),
            Some(123_456.0)
        );
        assert_eq!(
            keypath::number_at(aircraft, "wing.modes.p.stiffness"),
            Some(654_321.0)
        );
        let q2 = keypath::number_at(aircraft, "wing.modes.q2.stiffness");
        assert!(q2.is_some_and(|k| k > 0.0), "{q2:?}");
        assert_eq!(q2, keypath::number_at(aircraft, "wing.modes.1.stiffness"));
    }
}
