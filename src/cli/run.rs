//! `tiltsweep run`: a sweep headless (progress bar on a terminal, plain lines otherwise), with
//! shards for clusters; writes points.jsonl, modes.csv, summary.json and charts/*.svg.

use super::error::CliError;
use super::progress::Ticker;
use crate::sweep::input::spec::SweepSpec;
use crate::sweep::running::engine::Progress;
use crate::sweep::study::{self, Observer, RunJob};
use std::path::PathBuf;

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
/// [--refine]` through [`study::run`].
pub fn exec(args: &RunArgs) -> Result<(), CliError> {
    let mut spec = SweepSpec::from_file(&args.sweep)?;
    super::overrides::apply_sets_to_sweep(&mut spec, &args.set)?;
    let shard = args
        .shard
        .as_deref()
        .map(super::shard::parse_shard)
        .transpose()?;
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| study::default_results_dir(&args.sweep, shard));
    let job = RunJob {
        spec: &spec,
        sweep_file: &args.sweep,
        out_dir,
        shard,
        jobs: args.jobs,
        resume: args.resume,
        refine: args.refine,
    };
    let observer = Terminal {
        sweep: args.sweep.display().to_string(),
        ticker: Ticker::new(
            Some(spec.grid.shard_points(shard).len() as u64),
            "{bar:40} {pos}/{len} points  {per_sec}  ETA {eta}  {msg}",
            2.0,
        ),
    };
    let done = study::run(&job, &observer)?;
    observer.ticker.finish(false);
    let o = &done.outputs;
    eprintln!("report: {}", o.report.display());
    eprintln!("done: {}", done.describe());
    if done.all_failed() {
        return Err(CliError::analysis(format!(
            "every evaluated point failed; reasons in {}",
            o.dir.join("summary.json").display()
        )));
    }
    Ok(())
}

/// The run's lines on standard error: a progress bar on a terminal, a line every 2 s otherwise.
struct Terminal {
    sweep: String,
    ticker: Ticker,
}

impl Observer for Terminal {
    fn notice(&self, line: &str) {
        eprintln!("{line}");
    }

    fn started(&self, line: &str) {
        eprintln!("tiltsweep run {}: {line}", self.sweep);
    }

    fn progress(&self, p: &Progress) {
        self.ticker.update(
            p.done as u64,
            || format!("{} failed", p.failures),
            || {
                format!(
                    "{}/{} points, {} failed, {:.1} points/s, {:.0} s",
                    p.done, p.total, p.failures, p.rate_per_s, p.elapsed_s
                )
            },
            p.done == p.total,
        );
    }
}
