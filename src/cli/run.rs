//! `tiltsweep run`: a sweep headless (progress bar on a terminal, plain lines otherwise), with
//! shards for clusters; writes points.jsonl, modes.csv, summary.json and charts/*.svg.

use super::error::CliError;
use crate::model::input::ranges;
use crate::stability::tracking::TrackingOptions;
use crate::sweep::charts::{ChartInputs, chart_window, render_sweep_charts};
use crate::sweep::engine::{EngineOptions, Progress, run_sweep};
use crate::sweep::evaluator::ModelEvaluator;
use crate::sweep::grid::Shard;
use crate::sweep::record::PointRecord;
use crate::sweep::refine::refine_boundaries;
use crate::sweep::report::write_report;
use crate::sweep::spec::SweepSpec;
use crate::sweep::store::{
    Durability, POINTS_FILE, ResultsStore, RunInfo, SUMMARY_FILE, StoreError, StoreIdentity,
    finalize, read_identity, read_points, write_atomic,
};
use crate::sweep::tracked::track_sweep;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// Arguments of `run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The sweep file (TOML, docs/sweeps.md).
    pub sweep: PathBuf,
    /// Results directory (default results/SWEEP_NAME, and results/SWEEP_NAME/shard-K-of-N for a
    /// shard).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads, 1 to 256 (default: the sweep file's `run.jobs`, else one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Evaluate shard K of N (`K/N`, 0 <= K < N), or `slurm` to take it from the job array:
    /// K = (SLURM_ARRAY_TASK_ID - MIN) / STEP, N = SLURM_ARRAY_TASK_COUNT (docs/cluster.md).
    #[arg(long)]
    pub shard: Option<String>,
    /// Continue an interrupted run in the same directory: finished points are kept.
    #[arg(long)]
    pub resume: bool,
    /// Refine every zero-damping crossing along tilt or speed by bisection (new points
    /// evaluated, mode followed by its shape) to 1/1000 of the grid spacing.
    #[arg(long)]
    pub refine: bool,
    /// Override an aircraft key (repeatable), after the sweep's `[overrides]`:
    /// `--set wing.modes.q1.mass=5000`. Part of the run's identity: a resume with other
    /// overrides is refused.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Runs `run`: `tiltsweep run SWEEP [--out DIR] [--jobs N] [--shard K/N|slurm] [--resume]
/// [--refine]`.
pub fn exec(args: &RunArgs) -> Result<(), CliError> {
    let sweep = args.sweep.as_path();
    let (out, jobs, resume, refine) = (args.out.as_deref(), args.jobs, args.resume, args.refine);
    let shard = args.shard.as_deref();
    let mut spec = SweepSpec::from_file(sweep)?;
    super::overrides::apply_sets_to_sweep(&mut spec, &args.set)?;
    let base_dir = sweep.parent().map_or_else(PathBuf::new, Path::to_path_buf);
    {
        let probe = ModelEvaluator::new(&spec, &base_dir);
        spec.check_aircraft(|v| ModelEvaluator::deserialize_resolved(v, probe.base_dir()))?;
    }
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
    if let Some(n) = jobs
        && !(1..=ranges::MAX_THREADS).contains(&n)
    {
        return Err(CliError::usage(
            "--jobs",
            n,
            format!(
                "must be an integer in [1, {}] (this machine has {} cores)",
                ranges::MAX_THREADS,
                std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
            ),
        ));
    }
    if out_dir.exists() && !out_dir.is_dir() {
        return Err(CliError::usage(
            "--out",
            out_dir.display(),
            "is an existing file: give a results directory (created when missing)",
        ));
    }
    let identity = StoreIdentity::of_sweep(&spec, shard);
    let total = spec.grid.shard_points(shard).len();
    // A finished study rerun with the same inputs: nothing to compute, the charts are redrawn.
    let finished = !resume && is_finished(&out_dir, &identity, total);
    if finished {
        eprintln!(
            "{} already holds all {total} points of this sweep with the same inputs: nothing to compute; redrawing the charts",
            out_dir.display()
        );
    }
    let (store, prior) = ResultsStore::open(
        &out_dir,
        identity.clone(),
        resume || finished,
        Durability::default(),
    )
    .map_err(|e| match e {
        StoreError::DifferentSweep { .. }
        | StoreError::DifferentShard { .. }
        | StoreError::ExistingResults { .. } => {
            CliError::usage("--out", out_dir.display(), e.to_string())
        }
        other => CliError::analysis(other),
    })?;
    let evaluator = ModelEvaluator::new(&spec, &base_dir);
    // Never more threads than points left to evaluate.
    let left = total.saturating_sub(prior.records.len()).max(1);
    let options = EngineOptions {
        threads: jobs.or(spec.run.jobs).map_or(0, |n| n.min(left)),
        shard,
        sweep_hash: identity.sweep_hash.clone(),
        keep_records: true,
    };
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
    .map_err(CliError::analysis)?;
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
    .map_err(CliError::analysis)?;
    let tracked = track_sweep(&spec.grid, &result.records, &TrackingOptions::default())
        .map_err(CliError::analysis)?;
    if refine && !summary.boundaries.is_empty() {
        let n = refine_boundaries(
            &evaluator,
            &spec.grid,
            &result.records,
            &tracked,
            &mut summary.boundaries,
            &TrackingOptions::default(),
        );
        let text = serde_json::to_vec_pretty(&summary).map_err(CliError::analysis)?;
        write_atomic(&out_dir.join(SUMMARY_FILE), &text).map_err(CliError::analysis)?;
        eprintln!(
            "refined {n} of {} boundaries by bisection",
            summary.boundaries.len()
        );
    }
    let charts = render_sweep_charts(
        &out_dir.join("charts"),
        &ChartInputs {
            grid: &spec.grid,
            records: &result.records,
            tracked: &tracked,
            boundaries: &summary.boundaries,
            charts: &spec.charts,
        },
    )
    .map_err(CliError::analysis)?;
    let mut summary_json = serde_json::to_value(&summary).map_err(CliError::analysis)?;
    // What the charts leave out, for the report (not part of summary.json).
    summary_json["chart_window"] =
        serde_json::to_value(chart_window(&result.records, &tracked, &spec.charts))
            .map_err(CliError::analysis)?;
    let report = write_report(&out_dir, &summary_json, &charts).map_err(CliError::analysis)?;
    eprintln!("report: {}", report.display());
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

/// Whether `dir` already holds every one of the `total` points of the sweep `identity`.
fn is_finished(dir: &Path, identity: &StoreIdentity, total: usize) -> bool {
    let Ok(Some(existing)) = read_identity(dir) else {
        return false;
    };
    if existing.sweep_hash != identity.sweep_hash || existing.shard != identity.shard {
        return false;
    }
    read_points(&dir.join(POINTS_FILE)).is_ok_and(|p| p.records.len() >= total)
}

/// Parses `--shard`: `K/N` (0 <= K < N) or `slurm`, which reads the job array's variables from
/// the environment (see [`shard_from_slurm`]).
pub fn parse_shard(text: &str) -> Result<Shard, CliError> {
    if text == "slurm" {
        return shard_from_slurm(|name| std::env::var(name).ok());
    }
    Shard::parse(text).map_err(|e| CliError::usage("--shard", text, e.to_string()))
}

/// The shard of a Slurm array task, from the variables Slurm sets (`var` looks one up).
///
/// `SLURM_ARRAY_TASK_COUNT` is the number of tasks (not the highest index + 1), so the shard
/// is K = (`SLURM_ARRAY_TASK_ID` - `SLURM_ARRAY_TASK_MIN`) / `SLURM_ARRAY_TASK_STEP` of
/// N = `SLURM_ARRAY_TASK_COUNT`: `--array=0-3`, `--array=1-4` and `--array=0-6:2` all give the
/// shards 0/4 to 3/4. An array that is not one evenly stepped range (`--array=1,3,7`, where
/// Slurm reports step 1 but MAX - MIN + 1 is not the count) cannot be mapped onto K/N and is
/// refused; rerun single shards with an explicit `--shard K/N`.
pub fn shard_from_slurm(var: impl Fn(&str) -> Option<String>) -> Result<Shard, CliError> {
    let read = |name: &str| -> Result<Option<usize>, CliError> {
        var(name)
            .map(|v| {
                v.trim()
                    .parse::<usize>()
                    .map_err(|_| CliError::usage(name, &v, "must be a non-negative integer"))
            })
            .transpose()
    };
    let required = |name: &str| -> Result<usize, CliError> {
        read(name)?.ok_or_else(|| {
            CliError::usage(
                "--shard",
                "slurm",
                format!("{name} is not set (not inside a Slurm job array task?)"),
            )
        })
    };
    let id = required("SLURM_ARRAY_TASK_ID")?;
    let count = required("SLURM_ARRAY_TASK_COUNT")?;
    let min = read("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
    let step = read("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1);
    if step == 0 {
        return Err(CliError::usage(
            "SLURM_ARRAY_TASK_STEP",
            0,
            "must be at least 1",
        ));
    }
    let offset = id.checked_sub(min).ok_or_else(|| {
        CliError::usage(
            "SLURM_ARRAY_TASK_ID",
            id,
            format!("is below SLURM_ARRAY_TASK_MIN = {min}"),
        )
    })?;
    if offset % step != 0 {
        return Err(CliError::usage(
            "SLURM_ARRAY_TASK_ID",
            id,
            format!(
                "is not SLURM_ARRAY_TASK_MIN = {min} plus a multiple of SLURM_ARRAY_TASK_STEP = {step}"
            ),
        ));
    }
    if let Some(max) = read("SLURM_ARRAY_TASK_MAX")?
        && (max < min || (max - min) / step + 1 != count)
    {
        return Err(CliError::usage(
            "--shard",
            "slurm",
            format!(
                "the array ({min} to {max} step {step}) is not one range of SLURM_ARRAY_TASK_COUNT = {count} tasks; \
                 submit --array=0-{} or give --shard K/N",
                count.saturating_sub(1)
            ),
        ));
    }
    Shard::new(offset / step, count).map_err(|e| CliError::usage("--shard", "slurm", e.to_string()))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    /// The shard for the array task `id` of an array Slurm describes by `min`, `max`, `step`
    /// and `count` (as it sets them for `--array=min-max:step`).
    fn slurm(
        id: usize,
        min: usize,
        max: usize,
        step: usize,
        count: usize,
    ) -> Result<Shard, CliError> {
        let vars = BTreeMap::from([
            ("SLURM_ARRAY_TASK_ID", id.to_string()),
            ("SLURM_ARRAY_TASK_MIN", min.to_string()),
            ("SLURM_ARRAY_TASK_MAX", max.to_string()),
            ("SLURM_ARRAY_TASK_STEP", step.to_string()),
            ("SLURM_ARRAY_TASK_COUNT", count.to_string()),
        ]);
        shard_from_slurm(|name| vars.get(name).cloned())
    }

    #[test]
    fn slurm_arrays_map_onto_shards_by_position() {
        // --array=0-3, --array=1-4 and --array=0-6:2: four tasks, shards 0/4..3/4 in order.
        for (first, step) in [(0, 1), (1, 1), (0, 2), (5, 3)] {
            let max = first + 3 * step;
            let shards: Vec<Shard> = (0..4)
                .map(|k| slurm(first + k * step, first, max, step, 4).unwrap())
                .collect();
            let expected: Vec<Shard> = (0..4).map(|k| Shard::new(k, 4).unwrap()).collect();
            assert_eq!(shards, expected, "--array={first}-{max}:{step}");
        }
        // The largest array Slurm's default MaxArraySize (1001) allows: indices 0..=1000.
        assert_eq!(
            slurm(1000, 0, 1000, 1, 1001).unwrap(),
            Shard::new(1000, 1001).unwrap()
        );
    }

    #[test]
    fn slurm_variables_that_are_not_one_range_are_refused() {
        // --array=1,3,7: Slurm reports step 1, min 1, max 7, count 3.
        let err = slurm(3, 1, 7, 1, 3).unwrap_err().to_string();
        assert!(err.contains("not one range"), "{err}");
        // A task id off the step, or below the minimum.
        assert!(slurm(3, 0, 6, 2, 4).is_err());
        assert!(slurm(0, 1, 4, 1, 4).is_err());
        // Not inside an array task at all.
        let err = shard_from_slurm(|_| None).unwrap_err().to_string();
        assert!(err.contains("SLURM_ARRAY_TASK_ID is not set"), "{err}");
        // Garbage in a variable names the variable and the value.
        let err = shard_from_slurm(|name| {
            Some(
                if name == "SLURM_ARRAY_TASK_COUNT" {
                    "four"
                } else {
                    "0"
                }
                .to_string(),
            )
        })
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("SLURM_ARRAY_TASK_COUNT") && err.contains("four"),
            "{err}"
        );
        // Without MIN/MAX/STEP (older Slurm), the id is the shard.
        let vars = BTreeMap::from([
            ("SLURM_ARRAY_TASK_ID", "2".to_string()),
            ("SLURM_ARRAY_TASK_COUNT", "3".to_string()),
        ]);
        assert_eq!(
            shard_from_slurm(|n| vars.get(n).cloned()).unwrap(),
            Shard::new(2, 3).unwrap()
        );
    }

    #[test]
    fn explicit_shards_are_validated() {
        assert_eq!(parse_shard("1/4").unwrap(), Shard::new(1, 4).unwrap());
        for bad in ["4/4", "-1/4", "1/0", "1", "a/b"] {
            let err = parse_shard(bad).unwrap_err().to_string();
            assert!(err.contains("--shard") && err.contains(bad), "{bad}: {err}");
        }
    }
}
