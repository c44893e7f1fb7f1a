//! `tiltsweep merge`: shard results joined into one result set.

use super::error::CliError;
use crate::stability::tracking::TrackingOptions;
use crate::sweep::charts::{ChartInputs, chart_window, render_sweep_charts};
use crate::sweep::report::write_report;
use crate::sweep::store::{StoreError, finalize, merge_shards};
use crate::sweep::tracked::track_sweep;
use std::path::PathBuf;

/// Arguments of `merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Shard result directories.
    pub dirs: Vec<PathBuf>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `merge`: `tiltsweep merge DIR... --out DIR` joins shard outputs; exit 1 with the shards
/// to rerun when points are missing.
pub fn exec(args: &MergeArgs) -> Result<(), CliError> {
    let (dirs, out) = (args.dirs.as_slice(), args.out.as_path());
    if dirs.is_empty() {
        return Err(CliError::usage(
            "DIR",
            "",
            "give at least one shard directory",
        ));
    }
    let (report, records, identity) = merge_shards(dirs, out).map_err(|e| match e {
        // Inputs that are not shard results of one sweep: bad input (exit 2).
        StoreError::NotResults { .. }
        | StoreError::Merge(_)
        | StoreError::Corrupt { .. }
        | StoreError::Io { .. } => CliError::usage("DIR", "", e.to_string()),
        other => CliError::analysis(other),
    })?;
    let summary = finalize(out, &identity, &records, None, &TrackingOptions::default())
        .map_err(CliError::analysis)?;
    let tracked = track_sweep(&identity.grid, &records, &TrackingOptions::default())
        .map_err(CliError::analysis)?;
    let charts = identity.charts_spec();
    let chart_files = render_sweep_charts(
        &out.join("charts"),
        &ChartInputs {
            grid: &identity.grid,
            records: &records,
            tracked: &tracked,
            boundaries: &summary.boundaries,
            charts: &charts,
        },
    )
    .map_err(CliError::analysis)?;
    let mut summary_json = serde_json::to_value(&summary).map_err(CliError::analysis)?;
    // What the charts leave out, for the report (not part of summary.json).
    summary_json["chart_window"] = serde_json::to_value(chart_window(&records, &tracked, &charts))
        .map_err(CliError::analysis)?;
    write_report(out, &summary_json, &chart_files).map_err(CliError::analysis)?;
    for read in &report.reads {
        println!(
            "{}: read {} points ({} lines skipped)",
            read.file.display(),
            read.read,
            read.skipped
        );
    }
    println!(
        "merged {} of {} points into {} ({} lines skipped, {} points missing, {} duplicated)",
        report.found,
        report.total,
        out.display(),
        report.skipped(),
        report.missing.len(),
        report.duplicates.len()
    );
    if !report.is_complete() {
        let mut reasons = Vec::new();
        if !report.missing.is_empty() {
            let count = report.shard_count.unwrap_or(1);
            let shards: Vec<String> = report
                .shards_to_rerun
                .iter()
                .map(|k| format!("--shard {k}/{count}"))
                .collect();
            reasons.push(format!(
                "{} points missing: rerun {} (with --resume in the shard's directory)",
                report.missing.len(),
                shards.join(", ")
            ));
        }
        if !report.duplicates.is_empty() {
            let mut holders: Vec<String> = Vec::new();
            for d in &report.duplicates {
                let text = d
                    .dirs
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(" and ");
                if !holders.contains(&text) {
                    holders.push(text);
                }
            }
            let differ = report.duplicates.iter().filter(|d| d.differ).count();
            reasons.push(format!(
                "{} points are in more than one directory ({}; {differ} of them differ): the first \
                 directory's record was kept; merge each shard once",
                report.duplicates.len(),
                holders.join("; ")
            ));
        }
        return Err(CliError::Analysis(format!(
            "incomplete merge into {}: {}",
            out.display(),
            reasons.join("; ")
        )));
    }
    Ok(())
}
