//! `tiltsweep` or `tiltsweep tui [SWEEP]`: the terminal workstation.

use super::error::CliError;
use std::path::PathBuf;

/// Arguments of `tui`.
#[derive(Debug, Default, clap::Args)]
pub struct TuiArgs {
    /// The sweep file (TOML, docs/sweeps.md).
    pub sweep: Option<PathBuf>,
}

/// Runs the workstation on the sweep file, or on the built-in default study.
pub fn exec(args: &TuiArgs) -> Result<(), CliError> {
    crate::tui::run(args.sweep.as_deref()).map_err(|e| match e {
        crate::tui::TuiError::Input(e) => CliError::Input(e),
        crate::tui::TuiError::Terminal(e) => CliError::Output {
            path: "<terminal>".into(),
            message: e.to_string(),
        },
    })
}
