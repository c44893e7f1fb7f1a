//! `tiltsweep` or `tiltsweep tui [SWEEP]`: the terminal workstation.

use super::error::CliError;
use std::path::PathBuf;

/// Arguments of `tui`.
#[derive(Debug, Default, clap::Args)]
pub struct TuiArgs {
    /// The sweep file (TOML, docs/sweeps.md).
    pub sweep: Option<PathBuf>,
    /// Override an aircraft key (repeatable), written into the study's `[overrides]`:
    /// `--set wing.modes.q1.mass=5000`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Runs the workstation on the sweep file, or on the built-in default study.
pub fn exec(args: &TuiArgs) -> Result<(), CliError> {
    let overrides = args
        .set
        .iter()
        .map(|item| super::overrides::parse_set(item))
        .collect::<Result<Vec<_>, _>>()?;
    crate::tui::run(args.sweep.as_deref(), &overrides).map_err(|e| match e {
        crate::tui::TuiError::Input(e) => CliError::Input(e),
        crate::tui::TuiError::Terminal(e) => CliError::Output {
            path: "<terminal>".into(),
            message: e.to_string(),
        },
    })
}
