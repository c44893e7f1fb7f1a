//! `tiltsweep plot`: the charts of a results directory drawn again, without recomputation.

use super::error::CliError;
use crate::stability::tracking::TrackingOptions;
use crate::sweep::charts::render_sweep_charts;
use crate::sweep::store::load_results;
use crate::sweep::tracked::track_sweep;
use std::path::{Path, PathBuf};

/// Arguments of `plot`.
#[derive(Debug, clap::Args)]
pub struct PlotArgs {
    /// Results directory.
    pub dir: PathBuf,
    /// Where to write the charts (default DIR/charts).
    #[arg(long)]
    pub to: Option<PathBuf>,
}

/// Runs `plot`: `tiltsweep plot DIR [--to DIR]` redraws the charts from stored results.
pub fn exec(args: &PlotArgs) -> Result<(), CliError> {
    let (dir, to) = (args.dir.as_path(), args.to.as_deref());
    let (identity, records) = load_results(dir).map_err(CliError::analysis)?;
    let tracked = track_sweep(&identity.grid, &records, &TrackingOptions::default())
        .map_err(CliError::analysis)?;
    let out = to.map_or_else(|| dir.join("charts"), Path::to_path_buf);
    let charts = render_sweep_charts(&out, &identity.grid, &records, &tracked)
        .map_err(CliError::analysis)?;
    println!("{} charts in {}", charts.len(), out.display());
    Ok(())
}
