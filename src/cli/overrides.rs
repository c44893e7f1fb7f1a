//! `--set KEY=VALUE` on the commands that read an aircraft file: the sweep's override key
//! paths ([`crate::sweep::input::keypath`]: existing keys only, array elements by index or `name`)
//! and the aircraft's own validation.

use super::error::CliError;
use crate::model::aircraft::AircraftSpec;
use crate::sweep::input::keypath;
use std::path::{Path, PathBuf};

/// A `KEY=VALUE` override's value: TOML (`5.7e5`, `true`, `"peters_he"`), or a bare word as a
/// string (`peters_he`).
fn parse_value(text: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_string()))
}

/// One `--set KEY=VALUE` item as a key path and a TOML value.
pub fn parse_set(item: &str) -> Result<(String, toml::Value), CliError> {
    let Some((key, raw)) = item.split_once('=') else {
        return Err(CliError::usage(
            "--set",
            item,
            "must be KEY=VALUE with a dotted aircraft key, e.g. wing.modes.q1.mass=5000",
        ));
    };
    Ok((key.trim().to_string(), parse_value(raw.trim())))
}

/// Applies `--set` overrides to an aircraft document (the sweep's key paths: existing keys
/// only, the key's type); `file` names the aircraft in messages.
pub fn apply_sets(
    value: &mut toml::Value,
    overrides: &[String],
    file: &str,
) -> Result<(), CliError> {
    for item in overrides {
        let (key, new) = parse_set(item)?;
        keypath::set_existing(value, &key, &new).map_err(|reason| {
            CliError::usage(
                &format!("--set {key}"),
                keypath::show(&new),
                format!("{reason} ({file})"),
            )
        })?;
    }
    Ok(())
}

/// Applies `--set` overrides to a sweep's aircraft, after its own `[overrides]` (and before
/// its cases' overrides and parameter axes, which set their keys per point): they become part
/// of the sweep's overrides and so of its identity (`sweep.json`).
pub fn apply_sets_to_sweep(
    spec: &mut crate::sweep::input::spec::SweepSpec,
    overrides: &[String],
) -> Result<(), CliError> {
    let file = spec.aircraft_file.as_ref().map_or_else(
        || format!("{} [aircraft]", spec.file),
        |p| p.display().to_string(),
    );
    apply_sets(&mut spec.aircraft, overrides, &file)?;
    for item in overrides {
        let (key, value) = parse_set(item)?;
        spec.overrides.retain(|(k, _)| *k != key);
        spec.overrides.push((key, value));
    }
    Ok(())
}

/// Reads the aircraft file `path`, applies the `KEY=VALUE` overrides in order and validates the
/// result (issues name the file; a bad override names `--set`, the key and the value). Returns
/// the specification and the directory relative paths in it are read from.
pub fn load_aircraft(
    path: &Path,
    overrides: &[String],
) -> Result<(AircraftSpec, PathBuf), CliError> {
    if overrides.is_empty() {
        return Ok(AircraftSpec::load(path)?);
    }
    let file = path.display().to_string();
    let text = crate::model::input::read_input_file(path, "aircraft")?;
    // Validate the file as written first, so its own problems are reported as its own.
    AircraftSpec::parse(&text, &file)?;
    let mut value: toml::Value =
        toml::from_str(&text).map_err(|e| CliError::usage("--aircraft", &file, e.to_string()))?;
    apply_sets(&mut value, overrides, &file)?;
    let label = format!("{file} with --set {}", overrides.join(" --set "));
    let spec = AircraftSpec::from_value(&value, &label)?;
    let base = path.parent().map_or_else(PathBuf::new, Path::to_path_buf);
    Ok((spec, base))
}

/// The model of an aircraft file with `--set` overrides: the wing modes given by target are
/// resolved ([`crate::analysis::calibration`]) and the plausibility warnings printed. Returns
/// the model and what the calibration found.
pub fn load_model(
    path: &Path,
    overrides: &[String],
) -> Result<
    (
        crate::model::system::Model,
        Option<crate::analysis::calibration::Calibration>,
    ),
    CliError,
> {
    let (spec, base) = load_aircraft(path, overrides)?;
    model_of(&spec, &base, path)
}

/// The model of a loaded aircraft (targets resolved, plausibility warnings printed); `path`
/// names the file in messages.
pub fn model_of(
    spec: &AircraftSpec,
    base: &Path,
    path: &Path,
) -> Result<
    (
        crate::model::system::Model,
        Option<crate::analysis::calibration::Calibration>,
    ),
    CliError,
> {
    let (model, calibration) = crate::analysis::calibration::build_model(spec, base)
        .map_err(|e| CliError::in_aircraft_file(e, path))?;
    crate::model::plausibility::warn(&model, &model.spec, path);
    Ok((model, calibration))
}
