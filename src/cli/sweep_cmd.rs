//! `run`, `plot` and `merge`: the headless sweep commands.

use super::commands::CliError;
use crate::model::input::{InputError, InputIssue};
use crate::stability::tracking::TrackingOptions;
use crate::sweep::charts::render_sweep_charts;
use crate::sweep::engine::{EngineOptions, Progress, run_sweep};
use crate::sweep::evaluator::ModelEvaluator;
use crate::sweep::grid::Shard;
use crate::sweep::record::PointRecord;
use crate::sweep::refine::refine_boundaries;
use crate::sweep::spec::SweepSpec;
use crate::sweep::store::{
    Durability, ResultsStore, RunInfo, SUMMARY_FILE, finalize, load_results, merge_shards,
    write_atomic,
};
use crate::sweep::tracked::track_sweep;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

fn usage(key: &str, value: impl std::fmt::Display, message: impl Into<String>) -> CliError {
    CliError::Input(InputError::single(InputIssue::new(
        "<command line>",
        key,
        value,
        message,
    )))
}

fn store_error(e: impl std::fmt::Display) -> CliError {
    CliError::Analysis(e.to_string())
}

/// Parses `--shard`: `K/N` (0 <= K < N) or `slurm` (from `SLURM_ARRAY_TASK_ID` minus
/// `SLURM_ARRAY_TASK_MIN`, and `SLURM_ARRAY_TASK_COUNT`, which counts the tasks).
pub fn parse_shard(text: &str) -> Result<Shard, CliError> {
    if text == "slurm" {
        let var = |name: &str| -> Result<usize, CliError> {
            let v = std::env::var(name)
                .map_err(|_| usage("--shard", "slurm", format!("{name} is not set")))?;
            v.trim()
                .parse()
                .map_err(|_| usage(name, v, "must be a non-negative integer"))
        };
        let id = var("SLURM_ARRAY_TASK_ID")?;
        let min = if std::env::var("SLURM_ARRAY_TASK_MIN").is_ok() {
            var("SLURM_ARRAY_TASK_MIN")?
        } else {
            0
        };
        let count = var("SLURM_ARRAY_TASK_COUNT")?;
        let k = id.checked_sub(min).ok_or_else(|| {
            usage(
                "SLURM_ARRAY_TASK_ID",
                id,
                format!("is below SLURM_ARRAY_TASK_MIN = {min}"),
            )
        })?;
        return Shard::new(k, count).map_err(|e| usage("--shard", "slurm", e.to_string()));
    }
    Shard::parse(text).map_err(|e| usage("--shard", text, e.to_string()))
}

/// `tiltsweep run SWEEP [--out DIR] [--jobs N] [--shard K/N|slurm] [--resume]`.
pub fn run(
    sweep: &Path,
    out: Option<&Path>,
    jobs: Option<usize>,
    shard: Option<&str>,
    resume: bool,
    refine: bool,
) -> Result<(), CliError> {
    let spec = SweepSpec::from_file(sweep)?;
    spec.check_aircraft(ModelEvaluator::deserialize)?;
    let shard = shard.map(parse_shard).transpose()?;
    let out_dir = out.map_or_else(
        || {
            let stem = sweep
                .file_stem()
                .map_or_else(|| "sweep".into(), |s| s.to_string_lossy().to_string());
            match shard {
                Some(s) => PathBuf::from("results")
                    .join(stem)
                    .join(format!("shard-{}-of-{}", s.index, s.count)),
                None => PathBuf::from("results").join(stem),
            }
        },
        Path::to_path_buf,
    );
    if jobs == Some(0) {
        return Err(usage("--jobs", 0, "must be at least 1"));
    }
    let identity = spec.identity(shard);
    let (store, prior) =
        ResultsStore::open(&out_dir, identity.clone(), resume, Durability::default())
            .map_err(store_error)?;
    let base_dir = sweep.parent().map_or_else(PathBuf::new, Path::to_path_buf);
    let evaluator = ModelEvaluator::new(&spec, &base_dir);
    let options = EngineOptions {
        threads: jobs.or(spec.run.jobs).unwrap_or(0),
        shard,
        sweep_hash: spec.hash().to_string(),
        keep_records: true,
    };
    let total = spec.grid.shard_points(shard).len();
    eprintln!(
        "tiltsweep run {}: {total} points ({} cases) into {}{}",
        sweep.display(),
        spec.grid.cases.len(),
        out_dir.display(),
        if prior.records.is_empty() {
            String::new()
        } else {
            format!(", {} already done", prior.records.len())
        }
    );
    let bar = if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(total as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} points  {per_sec}  ETA {eta}  {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(bar)
    } else {
        None
    };
    let last_line = Mutex::new(Instant::now());
    let progress = |p: &Progress| {
        if let Some(bar) = &bar {
            bar.set_position(p.done as u64);
            bar.set_message(format!("{} failed", p.failures));
        } else if let Ok(mut last) = last_line.lock()
            && (last.elapsed().as_secs_f64() > 2.0 || p.done == p.total)
        {
            *last = Instant::now();
            eprintln!(
                "{}/{} points, {} failed, {:.1} points/s, {:.0} s",
                p.done, p.total, p.failures, p.rate_per_s, p.elapsed_s
            );
        }
    };
    let sink = |r: &PointRecord| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        store
            .append(r)
            .map_err(|e| Box::new(e) as Box<dyn std::error::Error + Send + Sync>)
    };
    let cancel = AtomicBool::new(false);
    let result = run_sweep(
        &evaluator,
        &spec.grid,
        &options,
        &prior.records,
        &cancel,
        &sink,
        &progress,
    )
    .map_err(store_error)?;
    if let Some(bar) = &bar {
        bar.finish();
    }
    let mut summary = finalize(
        &out_dir,
        &identity,
        &result.records,
        Some(RunInfo::from_run(&result)),
        &TrackingOptions::default(),
    )
    .map_err(store_error)?;
    let tracked = track_sweep(&spec.grid, &result.records, &TrackingOptions::default())
        .map_err(store_error)?;
    if refine && !summary.boundaries.is_empty() {
        let n = refine_boundaries(
            &evaluator,
            &spec.grid,
            &result.records,
            &tracked,
            &mut summary.boundaries,
            &TrackingOptions::default(),
        );
        let text = serde_json::to_vec_pretty(&summary).map_err(store_error)?;
        write_atomic(&out_dir.join(SUMMARY_FILE), &text).map_err(store_error)?;
        eprintln!(
            "refined {n} of {} boundaries by bisection",
            summary.boundaries.len()
        );
    }
    let charts = render_sweep_charts(
        &out_dir.join("charts"),
        &spec.grid,
        &result.records,
        &tracked,
    )
    .map_err(store_error)?;
    eprintln!(
        "done: {} evaluated, {} failed, {} resumed in {:.1} s on {} threads; {} stability boundaries; {} charts in {}",
        result.evaluated,
        result.failed,
        result.resumed,
        result.wall_s,
        result.threads,
        summary.boundaries.len(),
        charts.len(),
        out_dir.join("charts").display()
    );
    if result.evaluated > 0 && result.failed == result.evaluated {
        return Err(CliError::Analysis(format!(
            "every evaluated point failed; reasons in {}",
            out_dir.join("summary.json").display()
        )));
    }
    Ok(())
}

/// `tiltsweep plot DIR [--to DIR]`: redraws the charts from stored results.
pub fn plot(dir: &Path, to: Option<&Path>) -> Result<(), CliError> {
    let (identity, records) = load_results(dir).map_err(store_error)?;
    let tracked =
        track_sweep(&identity.grid, &records, &TrackingOptions::default()).map_err(store_error)?;
    let out = to.map_or_else(|| dir.join("charts"), Path::to_path_buf);
    let charts =
        render_sweep_charts(&out, &identity.grid, &records, &tracked).map_err(store_error)?;
    println!("{} charts in {}", charts.len(), out.display());
    Ok(())
}

/// `tiltsweep merge DIR... --out DIR`: joins shard outputs; exit 1 with the shards to rerun when
/// points are missing.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<(), CliError> {
    if dirs.is_empty() {
        return Err(usage("DIR", "", "give at least one shard directory"));
    }
    let (report, records, identity) = merge_shards(dirs, out).map_err(store_error)?;
    finalize(out, &identity, &records, None, &TrackingOptions::default()).map_err(store_error)?;
    let tracked =
        track_sweep(&identity.grid, &records, &TrackingOptions::default()).map_err(store_error)?;
    render_sweep_charts(&out.join("charts"), &identity.grid, &records, &tracked)
        .map_err(store_error)?;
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
