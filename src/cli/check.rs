//! `tiltsweep check`: validates an aircraft or a C81 airfoil file.

use super::error::CliError;
use crate::model::aircraft::AircraftSpec;
use crate::model::system::Model;
use std::path::PathBuf;

/// Arguments of `check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The file to check.
    pub file: PathBuf,
}

/// Runs `check`: validates an aircraft or C81 airfoil file and explains every problem.
pub fn exec(args: &CheckArgs) -> Result<(), CliError> {
    let file = args.file.as_path();
    let name = file.display().to_string();
    let is_toml = file.extension().is_some_and(|e| e == "toml");
    if is_toml {
        let (spec, base) = AircraftSpec::load(file)?;
        Model::new(&spec, &base).map_err(|e| CliError::in_aircraft_file(e, file))?;
        println!(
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
        println!(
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
        "unknown file type: expected an aircraft .toml or a C81 airfoil table .c81",
    ))
}
