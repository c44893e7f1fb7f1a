//! The study being set up: the sweep document and the fields the workstation edits in place.
//!
//! The sweep file stays the one source of truth for how a grid point's inputs are formed: each
//! edited field is written into the sweep document (a `toml::Table`), and the document is
//! parsed and validated by [`SweepSpec::parse`] exactly as a file on disk would be. Fields the
//! user did not touch leave the document as it was loaded, so saving an unedited study keeps
//! its meaning.

use crate::model::aircraft::InflowModelKind;
use crate::model::input::{InputError, InputIssue};
use crate::sweep::keypath;
use crate::sweep::spec::SweepSpec;
use clap::ValueEnum;
use std::path::{Path, PathBuf};

/// The built-in default study (`sweeps/default.toml`).
pub const DEFAULT_STUDY: &str = include_str!("../../sweeps/default.toml");
/// The aircraft of the built-in default study, inlined so the study runs from any directory.
pub const DEFAULT_AIRCRAFT: &str = include_str!("../../assets/aircraft/baseline.toml");

/// Override key of the rotor speed.
const ROTOR_SPEED_KEY: &str = "rotor.rotor_speed_rad_s";
/// Override key of the first wing mode's (vertical bending) stiffness.
const WING_BENDING_KEY: &str = "wing.modes.0.stiffness";
/// Override key of the third wing mode's (torsion) stiffness.
const WING_TORSION_KEY: &str = "wing.modes.2.stiffness";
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

/// The cases of a sweep document whose overrides select the Peters-He inflow.
fn peters_he_cases(document: &toml::Table) -> Vec<&toml::Value> {
    match document.get("case") {
        Some(toml::Value::Array(cases)) => cases
            .iter()
            .filter(|c| {
                c.get("overrides")
                    .and_then(|o| o.get("inflow.model"))
                    .and_then(toml::Value::as_str)
                    .and_then(inflow_model_named)
                    == Some(InflowModelKind::PetersHe)
            })
            .collect(),
        _ => Vec::new(),
    }
}

/// The study: the sweep document, its validated specification and the field texts.
#[derive(Clone, Debug)]
pub struct Setup {
    /// The sweep file as named in messages (and the default path for `s`).
    pub file: String,
    /// Directory relative aircraft paths resolve against.
    pub base_dir: PathBuf,
    /// The current sweep document.
    document: toml::Table,
    /// Field texts as shown and edited.
    texts: Vec<String>,
    /// The validated specification of the current document.
    spec: SweepSpec,
}

fn issue(file: &str, key: &str, value: impl std::fmt::Display, message: &str) -> InputError {
    InputError::single(InputIssue::new(file, key, value, message))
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

/// Parses axis text (`start:stop:step` or a comma list) into a sweep-file axis table.
fn parse_axis(file: &str, key: &str, text: &str) -> Result<toml::Table, InputError> {
    let number = |s: &str| -> Result<f64, InputError> {
        s.trim()
            .parse::<f64>()
            .map_err(|_| issue(file, key, format!("{text:?}"), "not a number list"))
    };
    let mut table = toml::Table::new();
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
        table.insert("start".into(), toml::Value::Float(number(start)?));
        table.insert("stop".into(), toml::Value::Float(number(stop)?));
        table.insert("step".into(), toml::Value::Float(number(step)?));
    } else {
        let values = text
            .split(',')
            .filter(|s| !s.trim().is_empty())
            .map(|s| number(s).map(toml::Value::Float))
            .collect::<Result<Vec<_>, _>>()?;
        table.insert("values".into(), toml::Value::Array(values));
    }
    Ok(table)
}

impl Setup {
    /// The built-in default study with its aircraft inlined.
    pub fn default_study() -> Result<Self, InputError> {
        let file = "sweeps/default.toml (built in)";
        let mut document: toml::Table = toml::from_str(DEFAULT_STUDY)
            .map_err(|e| issue(file, "", "", &format!("built-in study: {e}")))?;
        let aircraft: toml::Table = toml::from_str(DEFAULT_AIRCRAFT)
            .map_err(|e| issue(file, "aircraft", "", &format!("built-in aircraft: {e}")))?;
        document.insert("aircraft".into(), toml::Value::Table(aircraft));
        Self::from_document(document, file, Path::new("."))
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
        let document: toml::Table = toml::from_str(text)
            .map_err(|e| crate::model::input::from_toml_error(file, text, &e))?;
        Self::from_document(document, file, base_dir)
    }

    fn from_document(
        document: toml::Table,
        file: &str,
        base_dir: &Path,
    ) -> Result<Self, InputError> {
        let spec = Self::validate(&document, file, base_dir)?;
        let mut setup = Self {
            file: file.to_string(),
            base_dir: base_dir.to_path_buf(),
            document,
            texts: Vec::new(),
            spec,
        };
        setup.texts = Field::ALL.iter().map(|f| setup.current_text(*f)).collect();
        Ok(setup)
    }

    fn validate(
        document: &toml::Table,
        file: &str,
        base_dir: &Path,
    ) -> Result<SweepSpec, InputError> {
        let text = toml::to_string(document)
            .map_err(|e| issue(file, "", "", &format!("cannot write the study: {e}")))?;
        let spec = SweepSpec::parse(&text, file, base_dir)?;
        spec.check_aircraft(crate::sweep::evaluator::ModelEvaluator::deserialize)?;
        Ok(spec)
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
            Field::ThrustTarget => match self.spec.trim.quantity {
                crate::sweep::spec::ThrustQuantity::ThrustCoefficient => "thrust C_T".into(),
                crate::sweep::spec::ThrustQuantity::ThrustOverSolidity => "thrust C_T/sigma".into(),
            },
            Field::Cases => "cases".into(),
            Field::WakeBending => "wake bending K_R".into(),
            Field::WingBendingStiffness => "wing bending K (N/m)".into(),
            Field::WingTorsionStiffness => "wing torsion K (N m/rad)".into(),
            Field::Tilt => "tilt (deg)".into(),
            Field::Speed => format!("speed ({})", self.spec.grid.speed_unit.axis_name()),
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
            Field::ThrustTarget => match &spec.trim.schedule {
                crate::sweep::spec::TrimSchedule::Fixed(v) => format_number(*v),
                crate::sweep::spec::TrimSchedule::Tilt { .. } => "scheduled".into(),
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
                    case.get("overrides")?
                        .get(WAKE_BENDING_KEY)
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

    /// Sets a field to `text`: writes it into the sweep document and validates the whole study.
    /// On error nothing changes and the error names the file, the key and the value.
    pub fn set(&mut self, field: Field, text: &str) -> Result<(), InputError> {
        let text = text.trim();
        let file = self.file.clone();
        let mut document = self.document.clone();
        let key = field.key();
        let number = |s: &str| -> Result<f64, InputError> {
            s.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| issue(&file, key, format!("{s:?}"), "not a number"))
        };
        let set_override = |document: &mut toml::Table, path: &str, value: f64| {
            let mut flat: toml::Table = match document.get("overrides") {
                Some(toml::Value::Table(t)) => keypath::flatten(t).into_iter().collect(),
                _ => toml::Table::new(),
            };
            flat.insert(path.into(), toml::Value::Float(value));
            document.insert("overrides".into(), toml::Value::Table(flat));
        };
        match field {
            Field::Aircraft => {
                if text.is_empty() {
                    return Err(issue(&file, key, "\"\"", "give an aircraft file"));
                }
                document.insert("aircraft".into(), toml::Value::String(text.into()));
            }
            Field::RotorSpeed => set_override(&mut document, ROTOR_SPEED_KEY, number(text)?),
            Field::WakeBending => {
                let value = number(text)?;
                let Some(toml::Value::Array(cases)) = document.get_mut("case") else {
                    return Err(issue(&file, key, text, "the study has no cases"));
                };
                let mut applied = 0;
                for case in cases.iter_mut() {
                    let Some(table) = case.as_table_mut() else {
                        continue;
                    };
                    let overrides = table
                        .entry("overrides")
                        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                    let Some(overrides) = overrides.as_table_mut() else {
                        continue;
                    };
                    if overrides
                        .get("inflow.model")
                        .and_then(toml::Value::as_str)
                        .and_then(inflow_model_named)
                        == Some(InflowModelKind::PetersHe)
                    {
                        overrides.insert(WAKE_BENDING_KEY.into(), toml::Value::Float(value));
                        applied += 1;
                    }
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
            Field::WingBendingStiffness => {
                set_override(&mut document, WING_BENDING_KEY, number(text)?);
            }
            Field::WingTorsionStiffness => {
                set_override(&mut document, WING_TORSION_KEY, number(text)?);
            }
            Field::ThrustTarget => {
                let value = number(text)?;
                let quantity = match self.spec.trim.quantity {
                    crate::sweep::spec::ThrustQuantity::ThrustCoefficient => "thrust_coefficient",
                    crate::sweep::spec::ThrustQuantity::ThrustOverSolidity => {
                        "thrust_over_solidity"
                    }
                };
                let mut trim = toml::Table::new();
                trim.insert(quantity.into(), toml::Value::Float(value));
                document.insert("trim".into(), toml::Value::Table(trim));
            }
            Field::Cases => {
                let existing: Vec<toml::Value> = match document.get("case") {
                    Some(toml::Value::Array(a)) => a.clone(),
                    _ => Vec::new(),
                };
                let mut cases = Vec::new();
                for name in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
                    let known = existing
                        .iter()
                        .find(|c| c.get("name").and_then(toml::Value::as_str) == Some(name));
                    if let Some(case) = known {
                        cases.push(case.clone());
                    } else if inflow_model_named(name).is_some() {
                        let mut overrides = toml::Table::new();
                        overrides.insert("inflow.model".into(), toml::Value::String(name.into()));
                        let mut case = toml::Table::new();
                        case.insert("name".into(), toml::Value::String(name.into()));
                        case.insert("overrides".into(), toml::Value::Table(overrides));
                        cases.push(toml::Value::Table(case));
                    } else {
                        return Err(issue(
                            &file,
                            key,
                            format!("{name:?}"),
                            &format!(
                                "not a case of the study nor an inflow model ({})",
                                inflow_model_names()
                            ),
                        ));
                    }
                }
                if cases.is_empty() {
                    return Err(issue(&file, key, "\"\"", "give at least one case"));
                }
                document.insert("case".into(), toml::Value::Array(cases));
            }
            Field::Tilt | Field::Speed => {
                let axis_key = if field == Field::Tilt {
                    "tilt_deg"
                } else {
                    self.spec.grid.speed_unit.axis_name()
                };
                let full_key = format!("grid.{axis_key}");
                let axis = parse_axis(&file, &full_key, text)?;
                let mut grid = match document.get("grid") {
                    Some(toml::Value::Table(t)) => t.clone(),
                    _ => toml::Table::new(),
                };
                grid.insert(axis_key.into(), toml::Value::Table(axis));
                document.insert("grid".into(), toml::Value::Table(grid));
            }
            Field::Threads => {
                let mut run = match document.get("run") {
                    Some(toml::Value::Table(t)) => t.clone(),
                    _ => toml::Table::new(),
                };
                if text == "auto" {
                    run.remove("jobs");
                } else {
                    let jobs = text
                        .parse::<i64>()
                        .ok()
                        .filter(|j| *j >= 1)
                        .ok_or_else(|| {
                            issue(&file, key, format!("{text:?}"), "an integer >= 1 or `auto`")
                        })?;
                    run.insert("jobs".into(), toml::Value::Integer(jobs));
                }
                document.insert("run".into(), toml::Value::Table(run));
            }
        }
        let spec = Self::validate(&document, &self.file, &self.base_dir)?;
        self.document = document;
        self.spec = spec;
        self.texts = Field::ALL.iter().map(|f| self.current_text(*f)).collect();
        Ok(())
    }

    /// The study as sweep-file text (what `s` saves).
    pub fn to_sweep_text(&self) -> Result<String, InputError> {
        toml::to_string(&self.document)
            .map_err(|e| issue(&self.file, "", "", &format!("cannot write the study: {e}")))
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
                let mut document = self.document.clone();
                document.insert(
                    "aircraft".into(),
                    toml::Value::String(absolute.display().to_string()),
                );
                toml::to_string(&document)
                    .map_err(|e| issue(&self.file, "", "", &format!("cannot write the study: {e}")))
            }
            _ => self.to_sweep_text(),
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::sweep::store::sweep_hash;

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
