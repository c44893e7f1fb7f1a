//! `tiltsweep merge`: shard results joined into one result set.

use super::error::CliError;
use crate::stability::tracking::TrackingOptions;
use crate::sweep::charts::render_sweep_charts;
use crate::sweep::store::{finalize, merge_shards};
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
    let (report, records, identity) = merge_shards(dirs, out).map_err(CliError::analysis)?;
    finalize(out, &identity, &records, None, &TrackingOptions::default())
        .map_err(CliError::analysis)?;
    let tracked = track_sweep(&identity.grid, &records, &TrackingOptions::default())
        .map_err(CliError::analysis)?;
    render_sweep_charts(&out.join("charts"), &identity.grid, &records, &tracked)
        .map_err(CliError::analysis)?;
    println!(
        "merged {} of {} points into {} ({} missing, {} duplicated)",
        report.found,
        report.total,
        out.display(),
        report.missing.len(),
        report.duplicates.len()
    );
    if !report.is_complete() {
        return Err(CliError::Analysis(format!(
            "incomplete merge: {} points missing, {} duplicated; rerun shards {:?}",
            report.missing.len(),
            report.duplicates.len(),
            report.shards_to_rerun
        )));
    }
    Ok(())
}
