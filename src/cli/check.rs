//! `tiltsweep check`: validates an aircraft, a sweep, a fit or a C81 airfoil file.

use super::error::CliError;
use crate::model::aircraft::AircraftSpec;
use crate::model::input::{InputError, InputIssue};
use crate::sweep::input::spec::SweepSpec;
use std::path::{Path, PathBuf};

/// Arguments of `check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The file to check: an aircraft, sweep or fit `.toml` (a sweep has a `[grid]`, a fit
    /// `[[vary]]` or `[[target]]`), or a `.c81`.
    pub file: PathBuf,
}

/// Runs `check`: validates an aircraft or C81 airfoil file and explains every problem.
pub fn exec(args: &CheckArgs) -> Result<(), CliError> {
    let file = args.file.as_path();
    let name = file.display().to_string();
    let is_toml = file.extension().is_some_and(|e| e == "toml");
    if is_toml {
        // What the file is follows from its tables: one that cannot be read, or holds nothing,
        // is none of the three.
        let what =
            "an aircraft, sweep or fit file (a sweep has a [grid], a fit [[vary]] or [[target]])";
        let text = std::fs::read_to_string(file).map_err(|e| {
            CliError::Input(InputError::single(InputIssue::new(
                &name,
                "<file>",
                "",
                format!("cannot read it ({e}), so it cannot be checked as {what}"),
            )))
        })?;
        if text.trim().is_empty() {
            return Err(CliError::Input(InputError::single(InputIssue::new(
                &name,
                "<document>",
                "",
                format!("the file is empty: nothing to check; give {what}"),
            ))));
        }
    }
    if is_toml && has_top_level(file, &["grid"]) {
        return check_sweep(file);
    }
    if is_toml && has_top_level(file, &crate::fit::spec::FIT_FILE_KEYS) {
        return check_fit(file);
    }
    if is_toml {
        let (spec, base) = AircraftSpec::load(file)?;
        let (_, calibration) = super::overrides::model_of(&spec, &base, file)?;
        if let Some(c) = calibration {
            crate::out!("{}", c.describe());
        }
        crate::outln!(
            "{name}: aircraft OK ({} blades, solidity {:.4}, target C_T {:.5})",
            spec.rotor.blades,
            spec.solidity(),
            spec.target_thrust_coefficient()
        );
        return Ok(());
    }
    let is_c81 = file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("c81"));
    if is_c81 {
        // Reads, parses and validates (alpha over -180..180 deg, increasing grids, finite
        // values); every problem names the file, the table entry and its value.
        let table = crate::model::airfoil::C81Table::read(file)?;
        let data = table.to_data();
        let describe = |grid: &crate::model::airfoil::CoefficientGrid| {
            format!(
                "{} alpha x {} Mach, Mach {}..{}",
                grid.alpha_deg.len(),
                grid.mach.len(),
                grid.mach.first().copied().unwrap_or(f64::NAN),
                grid.mach.last().copied().unwrap_or(f64::NAN)
            )
        };
        crate::outln!(
            "{name}: C81 airfoil '{}' OK (lift {}; drag {}; moment {})",
            table.name().trim(),
            describe(&data.lift),
            describe(&data.drag),
            describe(&data.moment)
        );
        return Ok(());
    }
    Err(CliError::usage(
        "FILE",
        name,
        "unknown file type: expected an aircraft, sweep or fit .toml or a C81 airfoil table .c81",
    ))
}

/// Whether a TOML file has one of the top-level `keys` (a sweep's `grid`, a fit's `vary` or
/// `target`); unreadable or unparsable files have none, and get the aircraft reader's message.
fn has_top_level(file: &Path, keys: &[&str]) -> bool {
    std::fs::read_to_string(file)
        .ok()
        .and_then(|t| t.parse::<toml::Table>().ok())
        .is_some_and(|t| keys.iter().any(|k| t.contains_key(*k)))
}

/// Validates a fit file: the file itself, and every target's aircraft built into a model at
/// the start values and with each fitted key at each of its bounds.
fn check_fit(file: &Path) -> Result<(), CliError> {
    let spec = crate::fit::FitSpec::from_file(file)?;
    super::fit::check_models(&spec)?;
    crate::outln!(
        "{}: fit OK ({} keys: {}; {} targets; {} starts)",
        file.display(),
        spec.keys.len(),
        spec.keys
            .iter()
            .map(|k| format!("{} in [{}, {}]", k.key, k.min, k.max))
            .collect::<Vec<_>>()
            .join(", "),
        spec.targets.len(),
        spec.options.starts
    );
    Ok(())
}

/// Validates a sweep file: the file itself, and every case's aircraft built into a model with
/// every value of every parameter axis.
fn check_sweep(file: &Path) -> Result<(), CliError> {
    let spec = SweepSpec::from_file(file)?;
    let base = file.parent().map_or_else(PathBuf::new, Path::to_path_buf);
    crate::sweep::study::validate_sweep(&spec, &base)?;
    crate::outln!(
        "{}: sweep OK ({} points: {} cases, axes {})",
        file.display(),
        spec.grid.len(),
        spec.cases.len(),
        spec.grid
            .axes
            .iter()
            .map(|a| format!("{} x{}", a.name, a.values.len()))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}
