//! The study pipeline: one library entry per job on a sweep's results, each doing its steps in
//! one order, once:
//!
//! validate everything first -> results store -> engine -> finalize (tracking, boundaries,
//! `modes.csv`, `summary.json`) -> refine -> charts -> report.
//!
//! | entry | job | steps |
//! |---|---|---|
//! | [`run`] | `tiltsweep run` | all of them |
//! | [`redraw`] | `tiltsweep plot` | store (read) -> tracking -> charts -> report |
//! | [`merge`] | `tiltsweep merge` | store (read shards, write merged) -> finalize -> charts -> report |
//! | [`run_in_memory`] | the workstation's run | engine, records to the caller, no store |
//! | [`export_charts`] | the workstation's export | boundaries -> charts |
//! | [`run_target_sweep`] | a fit target's small sweep | engine -> tracking |
//!
//! The command line and the workstation only translate their arguments into these calls; they
//! never call the store, the engine or the charts themselves (`tests/architecture` checks it).
//!
//! Errors keep their causes ([`StudyError`]). Bad input, including a results directory that
//! cannot be read as one (a corrupt line of `points.jsonl`, a folder of another job), is
//! [`StudyError::Input`], named by file, key and value, before any point is computed.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use crate::model::input::{InputError, InputIssue, ranges};
use crate::stability::tracking::TrackingOptions;
use crate::sweep::input::grid::{Grid, Shard};
use crate::sweep::input::spec::{ChartsSpec, SweepSpec};
use crate::sweep::results::boundaries::{Crossing, find_boundaries};
use crate::sweep::results::charts::{ChartInputs, chart_window, render_sweep_charts};
use crate::sweep::results::refine::refine_boundaries;
use crate::sweep::results::report::write_report;
use crate::sweep::results::store::{
    Durability, MergeReport, POINTS_FILE, ReadCounts, ResultsStore, RunInfo, SUMMARY_FILE,
    StoreError, StoreIdentity, Summary, finalize_tracked, load_results_counted, merge_shards,
    read_identity, read_points, read_summary, write_atomic,
};
use crate::sweep::results::tracked::{TrackedSweep, track_sweep};
use crate::sweep::running::engine::{
    EngineOptions, Progress, RecordSink, SweepRun, panic_message, run_sweep,
};
use crate::sweep::running::evaluator::ModelEvaluator;
use crate::sweep::running::record::PointRecord;

/// A failure with its causes.
pub type Cause = Box<dyn std::error::Error + Send + Sync>;

/// Why a study could not be carried out.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// Bad input (the command line's exit code 2): a file, key or value named.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A step failed; `step` says which, the cause is kept.
    #[error("{step}")]
    Failed {
        /// The step and what it worked on.
        step: String,
        /// The error.
        #[source]
        source: Cause,
    },
}

impl StudyError {
    /// The message with every cause it keeps ([`error_chain`]).
    #[must_use]
    pub fn describe(&self) -> String {
        error_chain(self)
    }

    fn failed(step: impl Into<String>, source: impl Into<Cause>) -> Self {
        Self::Failed {
            step: step.into(),
            source: source.into(),
        }
    }
}

/// The message of `error` followed by each cause it keeps (`source()`), each once: a cause
/// whose text the message already holds is not repeated.
#[must_use]
pub fn error_chain(error: &(dyn std::error::Error + 'static)) -> String {
    let mut text = error.to_string();
    let mut cause = error.source();
    while let Some(c) = cause {
        let part = c.to_string();
        if !text.contains(&part) {
            text.push_str(": ");
            text.push_str(&part);
        }
        cause = c.source();
    }
    text
}

/// Bad input on the command line (the flag `key`, its value and what is wrong).
fn usage(key: &str, value: impl std::fmt::Display, message: impl Into<String>) -> StudyError {
    StudyError::Input(InputError::single(InputIssue::new(
        "<command line>",
        key,
        value,
        message,
    )))
}

/// A results directory that cannot be read as the job's input: the one rule for `run
/// --resume`, `plot` and `merge` (bad input, exit code 2). A corrupt line that is not the last
/// names the file and the line; a torn last line is not an error (it is reported and dropped).
fn unreadable_results(e: StoreError, key: &str, dir: &Path) -> StudyError {
    match e {
        StoreError::Corrupt { path, line, reason } => {
            StudyError::Input(InputError::single(InputIssue::new(
                path.display().to_string(),
                format!("line {line}"),
                "",
                format!(
                    "corrupt record ({reason}); only a torn last line is dropped by a resume: \
                     repair or delete this line, or start again in another directory"
                ),
            )))
        }
        StoreError::NotResults { .. }
        | StoreError::Io { .. }
        | StoreError::Merge(_)
        | StoreError::DifferentSweep { .. }
        | StoreError::DifferentShard { .. }
        | StoreError::ExistingResults { .. }
        | StoreError::OtherJob { .. } => usage(key, dir.display(), e.to_string()),
        other @ (StoreError::Encode { .. } | StoreError::Tracking(_)) => {
            StudyError::failed(format!("results in {}", dir.display()), other)
        }
    }
}

/// What a study reports while it runs (the command line prints it; tests collect it).
pub trait Observer: Sync {
    /// A line for the user.
    fn notice(&self, line: &str);
    /// The line that says what the run starts on (points, cases, directory, points done).
    fn started(&self, line: &str) {
        self.notice(line);
    }
    /// The engine's progress.
    fn progress(&self, _progress: &Progress) {}
}

/// Every model a sweep will build, built once before any point is computed: each case's
/// aircraft with every value of every parameter axis (one axis at a time), wing modes given by
/// target resolved, airfoil tables (C81) read and every derived quantity finite. `check` and
/// `run` share it, so a bad aircraft is the same error in both.
pub fn validate_sweep(spec: &SweepSpec, base_dir: &Path) -> Result<(), InputError> {
    let base = ModelEvaluator::new(spec, base_dir).base_dir().to_path_buf();
    spec.check_aircraft(|value| {
        let aircraft = ModelEvaluator::deserialize(value)?;
        crate::analysis::calibration::build_model(&aircraft, &base).map_err(|mut e| {
            // Placeholders of the model's issues are the case's aircraft, which the sweep
            // names (its file, case and sweep file); files of their own (a C81 table) stay.
            for issue in &mut e.issues {
                if issue.file.starts_with('<') {
                    issue.file = "<inline>".into();
                }
            }
            e
        })?;
        Ok(aircraft)
    })
}

/// Worker threads: `--jobs` (or the sweep's `run.jobs`) within [1, [`ranges::MAX_THREADS`]].
pub fn check_threads(jobs: Option<usize>) -> Result<(), StudyError> {
    match jobs {
        Some(n) if !(1..=ranges::MAX_THREADS).contains(&n) => Err(usage(
            "--jobs",
            n,
            format!(
                "must be an integer in [1, {}] (this machine has {} cores)",
                ranges::MAX_THREADS,
                std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
            ),
        )),
        _ => Ok(()),
    }
}

/// An output directory the job may write into: not an existing file (`--out` named).
fn output_directory(dir: &Path) -> Result<(), StudyError> {
    if dir.exists() && !dir.is_dir() {
        return Err(usage(
            "--out",
            dir.display(),
            "is an existing file: give a results directory (created when missing)",
        ));
    }
    Ok(())
}

/// A sweep run: what `tiltsweep run` was asked.
#[derive(Clone, Debug)]
pub struct RunJob<'a> {
    /// The sweep (with any `--set` applied).
    pub spec: &'a SweepSpec,
    /// The sweep file (an inline aircraft's files resolve against its directory).
    pub sweep_file: &'a Path,
    /// The results directory.
    pub out_dir: PathBuf,
    /// The shard to evaluate (`None`: the whole grid).
    pub shard: Option<Shard>,
    /// Worker threads (`None`: the sweep's `run.jobs`, else one per core).
    pub jobs: Option<usize>,
    /// Continue the results in `out_dir`.
    pub resume: bool,
    /// Refine the zero-damping crossings by bisection.
    pub refine: bool,
}

/// The results directory of a sweep file when none is given: `results/SWEEP_NAME`, and
/// `results/SWEEP_NAME/shard-K-of-N` for a shard.
#[must_use]
pub fn default_results_dir(sweep_file: &Path, shard: Option<Shard>) -> PathBuf {
    let stem = sweep_file
        .file_stem()
        .map_or_else(|| "sweep".into(), |s| s.to_string_lossy().to_string());
    let dir = PathBuf::from("results").join(stem);
    match shard {
        Some(s) => dir.join(format!("shard-{}-of-{}", s.index, s.count)),
        None => dir,
    }
}

/// What a study wrote.
#[derive(Clone, Debug)]
pub struct StudyOutputs {
    /// The results directory.
    pub dir: PathBuf,
    /// The summary written (or read).
    pub boundaries: usize,
    /// The chart files.
    pub charts: Vec<PathBuf>,
    /// The charts' directory.
    pub charts_dir: PathBuf,
    /// `report.html`.
    pub report: PathBuf,
}

/// What a sweep run did.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// Points evaluated now.
    pub evaluated: usize,
    /// Of those, failed.
    pub failed: usize,
    /// Points taken from the directory's earlier records.
    pub resumed: usize,
    /// Wall-clock seconds of the engine.
    pub wall_s: f64,
    /// Worker threads.
    pub threads: usize,
    /// Boundaries refined by bisection (with `refine`).
    pub refined: Option<usize>,
    /// The files written.
    pub outputs: StudyOutputs,
}

impl RunOutcome {
    /// True when points were evaluated and every one failed.
    #[must_use]
    pub fn all_failed(&self) -> bool {
        self.evaluated > 0 && self.failed == self.evaluated
    }

    /// What the run did, in one line: the points evaluated (or that there was nothing to
    /// compute), the boundaries and the charts.
    #[must_use]
    pub fn describe(&self) -> String {
        let work = if self.evaluated == 0 {
            format!("nothing to compute ({} points already done)", self.resumed)
        } else {
            format!(
                "{} evaluated, {} failed, {} resumed in {:.1} s on {} threads",
                self.evaluated, self.failed, self.resumed, self.wall_s, self.threads
            )
        };
        let o = &self.outputs;
        format!(
            "{work}; {} stability boundaries; {} charts in {}",
            o.boundaries,
            o.charts.len(),
            o.charts_dir.display()
        )
    }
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

/// Runs a sweep into its results directory: every model built first (a bad aircraft or
/// airfoil file is bad input before any point), the store opened (refusing another sweep's,
/// another shard's or another job's directory), the engine run, the results finalized once
/// (the one tracking of the grid), the crossings refined, the charts and the report written.
pub fn run(job: &RunJob<'_>, observer: &dyn Observer) -> Result<RunOutcome, StudyError> {
    let spec = job.spec;
    let base_dir = job
        .sweep_file
        .parent()
        .map_or_else(PathBuf::new, Path::to_path_buf);
    validate_sweep(spec, &base_dir)?;
    check_threads(job.jobs)?;
    output_directory(&job.out_dir)?;
    let out_dir = &job.out_dir;
    let identity = StoreIdentity::of_sweep(spec, job.shard);
    let total = spec.grid.shard_points(job.shard).len();
    // A finished study rerun with the same inputs: nothing to compute, the charts are redrawn.
    let finished = !job.resume && is_finished(out_dir, &identity, total);
    if finished {
        observer.notice(&format!(
            "{} already holds all {total} points of this sweep with the same inputs: nothing to compute; redrawing the charts",
            out_dir.display()
        ));
    }
    let (store, prior) = ResultsStore::open(
        out_dir,
        identity.clone(),
        job.resume || finished,
        Durability::default(),
    )
    .map_err(|e| unreadable_results(e, "--out", out_dir))?;
    if let Some(line) = prior.torn_line {
        observer.notice(&format!(
            "{}: line {line} was torn (the last write of a killed run) and is dropped; its point is computed again",
            out_dir.join(POINTS_FILE).display()
        ));
    }
    let evaluator = ModelEvaluator::new(spec, &base_dir);
    // Never more threads than points left to evaluate.
    let left = total.saturating_sub(prior.records.len()).max(1);
    let options = EngineOptions {
        threads: job.jobs.or(spec.run.jobs).map_or(0, |n| n.min(left)),
        shard: job.shard,
        sweep_hash: identity.sweep_hash.clone(),
        keep_records: true,
    };
    observer.started(&format!(
        "{total} points ({} cases) into {}{}",
        spec.grid.cases.len(),
        out_dir.display(),
        if prior.records.is_empty() {
            String::new()
        } else {
            format!(", {} already done", prior.records.len())
        }
    ));
    let sink = |r: &PointRecord| -> Result<(), Cause> { store.append(r).map_err(Cause::from) };
    let cancel = AtomicBool::new(false);
    let result = run_sweep(
        &evaluator,
        &spec.grid,
        &options,
        &prior.records,
        &cancel,
        &sink,
        &|p: &Progress| observer.progress(p),
    )
    .map_err(|e| StudyError::failed(format!("sweep into {}", out_dir.display()), e))?;
    let info = RunInfo::from_run(&result);
    let (mut summary, tracked) =
        finalize_tracked(out_dir, &identity, &result.records, Some(info), &tracking())
            .map_err(|e| StudyError::failed(format!("results in {}", out_dir.display()), e))?;
    let refined = if job.refine && !summary.boundaries.is_empty() {
        let n = refine_boundaries(
            &evaluator,
            &spec.grid,
            &result.records,
            &tracked,
            &mut summary.boundaries,
            &tracking(),
        );
        let path = out_dir.join(SUMMARY_FILE);
        let text = serde_json::to_vec_pretty(&summary)
            .map_err(|e| StudyError::failed(path.display().to_string(), e))?;
        write_atomic(&path, &text).map_err(|e| StudyError::failed("refined summary", e))?;
        observer.notice(&format!(
            "refined {n} of {} boundaries by bisection",
            summary.boundaries.len()
        ));
        Some(n)
    } else {
        None
    };
    let summary_json = summary_value(&summary)?;
    let outputs = charts_and_report(
        &Drawing {
            grid: &spec.grid,
            records: &result.records,
            tracked: &tracked,
            boundaries: &summary.boundaries,
            charts: &spec.charts,
        },
        out_dir,
        &out_dir.join("charts"),
        summary_json,
    )?;
    Ok(RunOutcome {
        evaluated: result.evaluated,
        failed: result.failed,
        resumed: result.resumed,
        wall_s: result.wall_s,
        threads: result.threads,
        refined,
        outputs,
    })
}

fn tracking() -> TrackingOptions {
    TrackingOptions::default()
}

fn summary_value(summary: &Summary) -> Result<serde_json::Value, StudyError> {
    serde_json::to_value(summary).map_err(|e| StudyError::failed("summary", e))
}

/// What the charts and the report are drawn from.
struct Drawing<'a> {
    grid: &'a Grid,
    records: &'a [Option<PointRecord>],
    tracked: &'a TrackedSweep,
    boundaries: &'a [Crossing],
    charts: &'a ChartsSpec,
}

/// The charts into `charts_dir`, then `report.html` in `dir` from the summary (with what the
/// charts leave out, which is not part of `summary.json`).
fn charts_and_report(
    drawing: &Drawing<'_>,
    dir: &Path,
    charts_dir: &Path,
    mut summary_json: serde_json::Value,
) -> Result<StudyOutputs, StudyError> {
    let charts = render_sweep_charts(
        charts_dir,
        &ChartInputs {
            grid: drawing.grid,
            records: drawing.records,
            tracked: drawing.tracked,
            boundaries: drawing.boundaries,
            charts: drawing.charts,
        },
    )
    .map_err(|e| StudyError::failed(format!("charts in {}", charts_dir.display()), e))?;
    summary_json["chart_window"] = serde_json::to_value(chart_window(
        drawing.records,
        drawing.tracked,
        drawing.charts,
    ))
    .map_err(|e| StudyError::failed("chart window", e))?;
    let report = write_report(dir, &summary_json, &charts)
        .map_err(|e| StudyError::failed(format!("report in {}", dir.display()), e))?;
    Ok(StudyOutputs {
        dir: dir.to_path_buf(),
        boundaries: drawing.boundaries.len(),
        charts,
        charts_dir: charts_dir.to_path_buf(),
        report,
    })
}

/// What a read of `points.jsonl` says of its torn last line, to follow its counts: empty
/// when there is none.
#[must_use]
pub fn torn_line_note(line: Option<usize>) -> String {
    line.map_or_else(String::new, |l| {
        format!("; line {l} was torn (the last write of a killed run) and is skipped")
    })
}

/// What a redraw read and wrote.
#[derive(Clone, Debug)]
pub struct RedrawOutcome {
    /// The points file read.
    pub points_file: PathBuf,
    /// Records read, lines skipped, points missing.
    pub counts: ReadCounts,
    /// The files written.
    pub outputs: StudyOutputs,
}

/// Draws the charts and the report of a results directory again, without recomputation: the
/// records read (the same rule for a corrupt line as `run --resume` and `merge`), the modes
/// tracked, the summary's boundaries (found again when it has none), charts into `to`
/// (default `dir/charts`) and the report beside the results.
pub fn redraw(dir: &Path, to: Option<&Path>) -> Result<RedrawOutcome, StudyError> {
    let (identity, records, counts) =
        load_results_counted(dir).map_err(|e| unreadable_results(e, "DIR", dir))?;
    let points_file = dir.join(POINTS_FILE);
    if counts.read == 0 {
        return Err(usage(
            "DIR",
            dir.display(),
            format!(
                "{} holds no complete point record (read 0 of {} points, {} lines skipped): nothing to draw (run the sweep with `tiltsweep run`, or --resume it)",
                points_file.display(),
                counts.total,
                counts.skipped
            ),
        ));
    }
    let tracked = track_sweep(&identity.grid, &records, &tracking())
        .map_err(|e| StudyError::failed(format!("mode tracking of {}", dir.display()), e))?;
    let charts_dir = to.map_or_else(|| dir.join("charts"), Path::to_path_buf);
    // The summary's boundaries (refined where the run refined them); found again from the
    // records when the directory has no readable summary.
    let summary = read_summary(dir);
    let boundaries = summary.as_ref().map_or_else(
        || find_boundaries(&identity.grid, &records, &tracked),
        |s| s.boundaries.clone(),
    );
    let charts = identity.charts_spec();
    // The report from the summary (or, without one, the identity alone).
    let summary_json = match &summary {
        Some(s) => summary_value(s)?,
        None => serde_json::json!({
            "sweep_hash": identity.sweep_hash,
            "crate_version": env!("CARGO_PKG_VERSION"),
            "results_version": identity.crate_version,
            "inputs": identity.inputs,
            "boundaries": boundaries,
        }),
    };
    let outputs = charts_and_report(
        &Drawing {
            grid: &identity.grid,
            records: &records,
            tracked: &tracked,
            boundaries: &boundaries,
            charts: &charts,
        },
        dir,
        &charts_dir,
        summary_json,
    )?;
    Ok(RedrawOutcome {
        points_file,
        counts,
        outputs,
    })
}

/// What a merge found and wrote.
#[derive(Clone, Debug)]
pub struct MergeOutcome {
    /// What each shard gave, what is missing or duplicated.
    pub report: MergeReport,
    /// The files written.
    pub outputs: StudyOutputs,
}

/// Joins shard directories into `out`: the inputs checked first (at least one, `out` not a
/// file and none of them), the shards read (the same rule for a corrupt line as `run
/// --resume` and `plot`) and written merged, finalized once, charts and report.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<MergeOutcome, StudyError> {
    if dirs.is_empty() {
        return Err(usage("DIR", "", "give at least one shard directory"));
    }
    output_directory(out)?;
    if let Some(input) = dirs.iter().find(|d| same_dir(d, out)) {
        return Err(usage(
            "--out",
            out.display(),
            format!(
                "is one of the shard directories being merged ({}): give a new directory for the merged results",
                input.display()
            ),
        ));
    }
    let (report, records, identity) = merge_shards(dirs, out).map_err(|e| {
        // The output directory's own refusals name --out; everything else is about the inputs.
        let about_out = match &e {
            StoreError::DifferentSweep { .. }
            | StoreError::DifferentShard { .. }
            | StoreError::ExistingResults { .. }
            | StoreError::OtherJob { .. } => true,
            StoreError::Io { path, .. } => path.starts_with(out),
            _ => false,
        };
        if about_out {
            unreadable_results(e, "--out", out)
        } else {
            unreadable_results(e, "DIR", Path::new(""))
        }
    })?;
    let (summary, tracked) = finalize_tracked(out, &identity, &records, None, &tracking())
        .map_err(|e| StudyError::failed(format!("results in {}", out.display()), e))?;
    let charts = identity.charts_spec();
    let outputs = charts_and_report(
        &Drawing {
            grid: &identity.grid,
            records: &records,
            tracked: &tracked,
            boundaries: &summary.boundaries,
            charts: &charts,
        },
        out,
        &out.join("charts"),
        summary_value(&summary)?,
    )?;
    Ok(MergeOutcome { report, outputs })
}

/// Whether two paths name the same directory (compared after resolving links; a path that
/// does not exist is the same as no other).
fn same_dir(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// The workstation's run: the engine over `spec`'s grid with `prior` records taken as done,
/// each finished record handed to `sink`, nothing stored.
pub fn run_in_memory(
    spec: &SweepSpec,
    base_dir: &Path,
    prior: &[PointRecord],
    cancel: &AtomicBool,
    sink: &RecordSink<'_>,
    progress: &(dyn Fn(&Progress) + Sync),
) -> Result<SweepRun, StudyError> {
    let evaluator = ModelEvaluator::new(spec, base_dir);
    let options = EngineOptions {
        threads: spec.run.jobs.unwrap_or(0),
        shard: None,
        sweep_hash: sweep_hash(spec),
        keep_records: false,
    };
    run_sweep(
        &evaluator, &spec.grid, &options, prior, cancel, sink, progress,
    )
    .map_err(|e| StudyError::failed("the study's run", e))
}

/// The identity hash of a sweep (its results directory's `sweep.json`), which the
/// workstation's records carry.
#[must_use]
pub fn sweep_hash(spec: &SweepSpec) -> String {
    crate::sweep::results::store::sweep_hash(spec)
}

/// The reason of a panic caught around a study, in the engine's words.
#[must_use]
pub fn panic_reason(payload: &(dyn std::any::Any + Send)) -> String {
    panic_message(payload)
}

/// Writes a text file atomically (a temporary file renamed), as the results store does: the
/// workstation saves its study this way.
pub fn save_text(path: &Path, text: &str) -> Result<(), StudyError> {
    write_atomic(path, text.as_bytes())
        .map_err(|e| StudyError::failed(format!("saving {}", path.display()), e))
}

/// The workstation's export: the SVG charts of its records into `dir`, tracked (when
/// `tracked` is `None`) and with their boundaries found, exactly as the headless charts.
pub fn export_charts(
    dir: &Path,
    spec: &SweepSpec,
    records: &[Option<PointRecord>],
    tracked: Option<&TrackedSweep>,
) -> Result<Vec<PathBuf>, StudyError> {
    let grid = &spec.grid;
    let owned;
    let tracked = if let Some(t) = tracked {
        t
    } else {
        owned = track_sweep(grid, records, &tracking())
            .map_err(|e| StudyError::failed("mode tracking", e))?;
        &owned
    };
    let boundaries = find_boundaries(grid, records, tracked);
    render_sweep_charts(
        dir,
        &ChartInputs {
            grid,
            records,
            tracked,
            boundaries: &boundaries,
            charts: &spec.charts,
        },
    )
    .map_err(|e| StudyError::failed(format!("charts in {}", dir.display()), e))
}

/// A fit target's small sweep on one thread, its modes tracked as `run` tracks them; `None`
/// records are points that failed.
pub fn run_target_sweep(
    sweep: &SweepSpec,
) -> Result<(Vec<Option<PointRecord>>, TrackedSweep), StudyError> {
    let evaluator = ModelEvaluator::new(sweep, Path::new(""));
    let options = EngineOptions {
        threads: 1,
        ..EngineOptions::default()
    };
    let cancel = AtomicBool::new(false);
    let run = run_sweep(
        &evaluator,
        &sweep.grid,
        &options,
        &[],
        &cancel,
        &|_| Ok(()),
        &|_| {},
    )
    .map_err(|e| StudyError::failed("target sweep", e))?;
    let tracked = track_sweep(&sweep.grid, &run.records, &tracking())
        .map_err(|e| StudyError::failed("tracking", e))?;
    Ok((run.records, tracked))
}
