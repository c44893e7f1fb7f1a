//! `tiltsweep plot`: the charts of a results directory drawn again, without recomputation.

use super::error::CliError;
use crate::stability::tracking::TrackingOptions;
use crate::sweep::boundaries::find_boundaries;
use crate::sweep::charts::{ChartInputs, chart_window, render_sweep_charts};
use crate::sweep::report::write_report;
use crate::sweep::store::{POINTS_FILE, StoreError, load_results_counted, read_summary};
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
    let (identity, records, counts) = load_results_counted(dir).map_err(|e| match e {
        // Not a results directory, or an unreadable points file: bad input (exit 2).
        StoreError::NotResults { .. } | StoreError::Corrupt { .. } | StoreError::Io { .. } => {
            CliError::usage("DIR", dir.display(), e.to_string())
        }
        other => CliError::analysis(other),
    })?;
    let points_file = dir.join(POINTS_FILE);
    println!(
        "{}: read {} of {} points ({} lines skipped, {} points missing)",
        points_file.display(),
        counts.read,
        counts.total,
        counts.skipped,
        counts.missing
    );
    if counts.read == 0 {
        return Err(CliError::usage(
            "DIR",
            dir.display(),
            format!(
                "{} holds no complete point record: nothing to draw (run the sweep with `tiltsweep run`, or --resume it)",
                points_file.display()
            ),
        ));
    }
    let tracked = track_sweep(&identity.grid, &records, &TrackingOptions::default())
        .map_err(CliError::analysis)?;
    let out = to.map_or_else(|| dir.join("charts"), Path::to_path_buf);
    // The summary's boundaries (refined where the run refined them); found again from the
    // records when the directory has no readable summary.
    let summary = read_summary(dir);
    let boundaries = summary.as_ref().map_or_else(
        || find_boundaries(&identity.grid, &records, &tracked),
        |s| s.boundaries.clone(),
    );
    let spec = identity.charts_spec();
    let charts = render_sweep_charts(
        &out,
        &ChartInputs {
            grid: &identity.grid,
            records: &records,
            tracked: &tracked,
            boundaries: &boundaries,
            charts: &spec,
        },
    )
    .map_err(CliError::analysis)?;
    println!("{} charts in {}", charts.len(), out.display());
    // The report beside the results, from the summary (or, without one, the identity alone).
    let mut summary_json = match &summary {
        Some(s) => serde_json::to_value(s).map_err(CliError::analysis)?,
        None => serde_json::json!({
            "sweep_hash": identity.sweep_hash,
            "crate_version": env!("CARGO_PKG_VERSION"),
            "results_version": identity.crate_version,
            "inputs": identity.inputs,
            "boundaries": boundaries,
        }),
    };
    // What the charts leave out, for the report (not part of summary.json).
    summary_json["chart_window"] = serde_json::to_value(chart_window(&records, &tracked, &spec))
        .map_err(CliError::analysis)?;
    let report = write_report(dir, &summary_json, &charts).map_err(CliError::analysis)?;
    println!("report: {}", report.display());
    Ok(())
}
