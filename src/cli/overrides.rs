//! `--set KEY=VALUE` on the commands that read an aircraft file: the sweep's override key
//! paths ([`crate::sweep::keypath`]: existing keys only, array elements by index or `name`)
//! and the aircraft's own validation.

use super::error::CliError;
use crate::model::aircraft::AircraftSpec;
use crate::sweep::keypath;
use std::path::{Path, PathBuf};

/// A `KEY=VALUE` override's value: TOML (`5.7e5`, `true`, `"peters_he"`), or a bare word as a
/// string (`peters_he`).
fn parse_value(text: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_string()))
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
    for item in overrides {
        let Some((key, raw)) = item.split_once('=') else {
            return Err(CliError::usage(
                "--set",
                item,
                "must be KEY=VALUE with a dotted aircraft key, e.g. wing.modes.q1.mass=5000",
            ));
        };
        let key = key.trim();
        let new = parse_value(raw.trim());
        keypath::set_existing(&mut value, key, &new).map_err(|reason| {
            CliError::usage(
                &format!("--set {key}"),
                keypath::show(&new),
                format!("{reason} ({file})"),
            )
        })?;
    }
    let label = format!("{file} with --set {}", overrides.join(" --set "));
    let spec = AircraftSpec::from_value(&value, &label)?;
    let base = path.parent().map_or_else(PathBuf::new, Path::to_path_buf);
    Ok((spec, base))
}
