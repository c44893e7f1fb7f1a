//! The search: several Nelder-Mead starts (argmin) in the unit cube of the fitted keys' bounds,
//! run in parallel on a rayon pool, every evaluation appended to the evaluation log.
//!
//! Reproducibility: an evaluation is a pure function of the candidate (its targets' sweeps
//! depend on their inputs only), a start's path is a pure function of its evaluations, and the
//! starts are independent, so the set of evaluations and the result are the same for any
//! number of threads. `--resume` replays the log: an evaluation found there (by the bits of
//! its parameter values) is taken from it instead of being computed, so a killed fit continues
//! along the same path and ends with the same result.

use std::collections::HashMap;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use argmin::core::{CostFunction, Error as ArgminError, Executor, State};
use argmin::solver::neldermead::NelderMead;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::spec::FitSpec;
use super::target::{TargetOutcome, evaluate_target};

/// The evaluation log's file name in the output directory.
pub const EVALUATIONS_FILE: &str = crate::sweep::results::store::FIT_LOG_FILE;

/// One evaluation of the objective, as one line of `evaluations.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvaluationRecord {
    /// The start that asked for it.
    pub start: usize,
    /// Its number within the start (from 0).
    pub evaluation: usize,
    /// The fitted keys' values, in `[[vary]]` order.
    pub values: Vec<f64>,
    /// The objective without the out-of-bounds penalty: the sum of the targets' contributions.
    pub targets_objective: f64,
    /// Per target, in the fit file's order.
    pub targets: Vec<TargetOutcome>,
}

/// The log's first line: which fit it belongs to.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct LogHeader {
    fit_hash: String,
    keys: Vec<String>,
    targets: Vec<String>,
}

/// Why the evaluation log could not be used.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The directory holds an evaluation log and `--resume` was not given.
    #[error(
        "{path} already holds an evaluation log: give --resume to continue that fit, or another --out"
    )]
    Existing {
        /// The log.
        path: PathBuf,
    },
    /// The log belongs to another fit (other inputs).
    #[error(
        "{path} belongs to another fit (fit hash {found}, this fit {expected}): the fit file or the aircraft changed; give another --out"
    )]
    OtherFit {
        /// The log.
        path: PathBuf,
        /// Hash in the log.
        found: String,
        /// This fit's hash.
        expected: String,
    },
    /// The directory holds a sweep's results (`sweep.json`), not a fit's output.
    #[error(
        "{}: holds a sweep's results ({}), not a fit's output; give another --out",
        path.display(),
        crate::sweep::results::store::IDENTITY_FILE
    )]
    OtherJob {
        /// The directory.
        path: PathBuf,
    },
    /// Reading or writing failed.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What happened.
        message: String,
    },
}

/// The evaluation log: an append-only JSON-lines file (each line synced to disk), and the
/// evaluations of an earlier run of the same fit to replay.
pub struct EvaluationLog {
    path: PathBuf,
    file: Mutex<File>,
    prior: HashMap<Vec<u64>, EvaluationRecord>,
}

fn io_error(path: &Path, e: impl std::fmt::Display) -> LogError {
    LogError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

impl EvaluationLog {
    /// Opens the log in `dir` (created when missing). Without `resume` an existing non-empty
    /// log is refused; with it, the log must belong to `spec` and its evaluations are
    /// replayed. A last line cut short by a kill is dropped.
    pub fn open(dir: &Path, spec: &FitSpec, resume: bool) -> Result<Self, LogError> {
        if dir
            .join(crate::sweep::results::store::IDENTITY_FILE)
            .exists()
        {
            return Err(LogError::OtherJob {
                path: dir.to_path_buf(),
            });
        }
        std::fs::create_dir_all(dir).map_err(|e| io_error(dir, e))?;
        let path = dir.join(EVALUATIONS_FILE);
        let header = LogHeader {
            fit_hash: spec.fit_hash.clone(),
            keys: spec.keys.iter().map(|k| k.key.clone()).collect(),
            targets: spec.targets.iter().map(|t| t.name.clone()).collect(),
        };
        let exists = path.metadata().is_ok_and(|m| m.len() > 0);
        let mut prior = HashMap::new();
        let mut valid_len = 0u64;
        if exists {
            if !resume {
                return Err(LogError::Existing { path });
            }
            let reader = BufReader::new(File::open(&path).map_err(|e| io_error(&path, e))?);
            let mut first = true;
            for line in reader.split(b'\n') {
                let line = line.map_err(|e| io_error(&path, e))?;
                let complete_len = line.len() as u64 + 1;
                if first {
                    let found: LogHeader = serde_json::from_slice(&line)
                        .map_err(|e| io_error(&path, format!("first line: {e}")))?;
                    if found.fit_hash != header.fit_hash {
                        return Err(LogError::OtherFit {
                            path,
                            found: found.fit_hash,
                            expected: header.fit_hash,
                        });
                    }
                    first = false;
                    valid_len += complete_len;
                    continue;
                }
                // A line cut short by a kill does not parse: it and what follows are dropped.
                let Ok(record) = serde_json::from_slice::<EvaluationRecord>(&line) else {
                    break;
                };
                valid_len += complete_len;
                prior.insert(value_key(&record.values), record);
            }
        }
        let mut file = OpenOptions::new()
            .create(true)
            .read(true)
            .write(true)
            .truncate(false)
            .open(&path)
            .map_err(|e| io_error(&path, e))?;
        if exists {
            // Drop a torn last line (and a missing final newline) before appending.
            let len = file.metadata().map_err(|e| io_error(&path, e))?.len();
            file.set_len(valid_len.min(len))
                .map_err(|e| io_error(&path, e))?;
            if valid_len > len {
                // The last record is whole but its newline was not written.
                file.seek(std::io::SeekFrom::End(0))
                    .map_err(|e| io_error(&path, e))?;
                file.write_all(b"\n").map_err(|e| io_error(&path, e))?;
            }
        } else {
            let mut line = serde_json::to_vec(&header).map_err(|e| io_error(&path, e))?;
            line.push(b'\n');
            file.write_all(&line).map_err(|e| io_error(&path, e))?;
            file.sync_data().map_err(|e| io_error(&path, e))?;
        }
        file.seek(std::io::SeekFrom::End(0))
            .map_err(|e| io_error(&path, e))?;
        Ok(Self {
            path,
            file: Mutex::new(file),
            prior,
        })
    }

    /// Evaluations of the earlier run available for replay.
    #[must_use]
    pub fn prior_count(&self) -> usize {
        self.prior.len()
    }

    /// The earlier run's evaluation at exactly these values, if any.
    fn replay(&self, values: &[f64]) -> Option<&EvaluationRecord> {
        self.prior.get(&value_key(values))
    }

    /// Appends one evaluation and syncs it to disk.
    fn append(&self, record: &EvaluationRecord) -> Result<(), LogError> {
        let mut line = serde_json::to_vec(record).map_err(|e| io_error(&self.path, e))?;
        line.push(b'\n');
        let mut file = self
            .file
            .lock()
            .map_err(|_| io_error(&self.path, "log lock poisoned"))?;
        file.write_all(&line).map_err(|e| io_error(&self.path, e))?;
        file.sync_data().map_err(|e| io_error(&self.path, e))
    }
}

/// The replay key of a candidate: the bits of its values.
fn value_key(values: &[f64]) -> Vec<u64> {
    values.iter().map(|x| x.to_bits()).collect()
}

/// Progress of a running fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitProgress {
    /// Evaluations so far (computed and replayed).
    pub evaluations: usize,
    /// Of those, replayed from the log.
    pub replayed: usize,
    /// Starts finished.
    pub starts_done: usize,
    /// Starts in all.
    pub starts: usize,
    /// Least objective so far.
    pub best_objective: f64,
}

/// One start's result.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StartResult {
    /// Start number.
    pub start: usize,
    /// Where it began (values of the fitted keys).
    pub initial: Vec<f64>,
    /// Its best values.
    pub values: Vec<f64>,
    /// Its best objective.
    pub objective: f64,
    /// The targets at its best values.
    pub targets: Vec<TargetOutcome>,
    /// Evaluations it asked for.
    pub evaluations: usize,
    /// Nelder-Mead iterations.
    pub iterations: u64,
    /// Why it stopped.
    pub termination: String,
    /// The objective of each of its evaluations, in order.
    #[serde(skip)]
    pub trace: Vec<f64>,
}

/// The result of a fit.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FitResult {
    /// Every start, in order.
    pub starts: Vec<StartResult>,
    /// The start with the least objective (the first of equal ones).
    pub best: usize,
    /// Evaluations computed by this run.
    pub computed: usize,
    /// Evaluations replayed from the log.
    pub replayed: usize,
}

impl FitResult {
    /// The best start.
    #[must_use]
    pub fn best_start(&self) -> &StartResult {
        &self.starts[self.best]
    }
}

/// Why a fit stopped.
#[derive(Debug, thiserror::Error)]
pub enum SearchError {
    /// The log could not be written.
    #[error(transparent)]
    Log(#[from] LogError),
    /// The thread pool could not be built, or the optimizer failed.
    #[error("{0}")]
    Search(String),
}

/// The n-th point (from 1) of the Halton sequence in `dims` dimensions (bases 2, 3, 5, ...):
/// the deterministic, evenly spread starts after the first.
#[must_use]
pub fn halton(index: usize, dims: usize) -> Vec<f64> {
    const PRIMES: [usize; 16] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53];
    (0..dims)
        .map(|d| {
            let base = PRIMES[d % PRIMES.len()];
            let (mut f, mut r, mut i) = (1.0, 0.0, index);
            while i > 0 {
                f /= base as f64;
                r += f * (i % base) as f64;
                i /= base;
            }
            r
        })
        .collect()
}

/// The starting unit coordinates of start `s`: the keys' `start` values for the first, Halton
/// points for the others.
#[must_use]
pub fn start_unit(spec: &FitSpec, s: usize) -> Vec<f64> {
    if s == 0 {
        spec.first_start_unit()
    } else {
        halton(s, spec.keys.len())
    }
}

/// One evaluation as a start saw it: objective, values, targets.
type TracedEvaluation = (f64, Vec<f64>, Vec<TargetOutcome>);

/// The objective seen by one start: clamps the unit coordinates into the bounds, evaluates (or
/// replays) the targets and adds `failure_penalty x (distance outside the unit cube)^2`.
struct StartObjective<'a> {
    spec: &'a FitSpec,
    log: &'a EvaluationLog,
    start: usize,
    trace: Mutex<Vec<TracedEvaluation>>,
    error: Mutex<Option<LogError>>,
    counters: &'a Counters<'a>,
}

struct Counters<'a> {
    evaluations: AtomicUsize,
    replayed: AtomicUsize,
    starts_done: AtomicUsize,
    starts: usize,
    best: Mutex<f64>,
    progress: &'a (dyn Fn(&FitProgress) + Sync),
}

impl Counters<'_> {
    fn report(&self, objective: f64, replayed: bool) {
        let evaluations = self.evaluations.fetch_add(1, Ordering::Relaxed) + 1;
        let replayed_count = self
            .replayed
            .fetch_add(usize::from(replayed), Ordering::Relaxed)
            + usize::from(replayed);
        let best = self.best.lock().map_or(f64::INFINITY, |mut b| {
            if objective < *b {
                *b = objective;
            }
            *b
        });
        (self.progress)(&FitProgress {
            evaluations,
            replayed: replayed_count,
            starts_done: self.starts_done.load(Ordering::Relaxed),
            starts: self.starts,
            best_objective: best,
        });
    }
}

impl CostFunction for &StartObjective<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, unit: &Self::Param) -> Result<f64, ArgminError> {
        let spec = self.spec;
        let values: Vec<f64> = spec
            .keys
            .iter()
            .zip(unit)
            .map(|(k, u)| k.value_at(*u))
            .collect();
        let outside: f64 = unit
            .iter()
            .map(|u| {
                let e = (u - u.clamp(0.0, 1.0)).abs();
                e * e
            })
            .sum();
        let number = self.trace.lock().map_or(0, |t| t.len());
        let (targets, replayed) = if let Some(prior) = self.log.replay(&values) {
            (prior.targets.clone(), true)
        } else {
            let targets: Vec<TargetOutcome> = spec
                .targets
                .par_iter()
                .map(|t| evaluate_target(t, &spec.keys, &values, spec.options.failure_penalty))
                .collect();
            let record = EvaluationRecord {
                start: self.start,
                evaluation: number,
                values: values.clone(),
                targets_objective: targets.iter().map(|t| t.contribution).sum(),
                targets: targets.clone(),
            };
            if let Err(e) = self.log.append(&record)
                && let Ok(mut slot) = self.error.lock()
            {
                slot.get_or_insert(e);
            }
            (targets, false)
        };
        let objective = targets.iter().map(|t| t.contribution).sum::<f64>()
            + spec.options.failure_penalty * outside;
        if let Ok(mut t) = self.trace.lock() {
            t.push((objective, values, targets));
        }
        self.counters.report(objective, replayed);
        Ok(objective)
    }
}

/// Runs the fit: `spec.options.starts` Nelder-Mead starts on `threads` workers (0: one per
/// core), every evaluation logged to `log`; `progress` is called after every evaluation.
pub fn run_fit(
    spec: &FitSpec,
    log: &EvaluationLog,
    threads: usize,
    progress: &(dyn Fn(&FitProgress) + Sync),
) -> Result<FitResult, SearchError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("tiltsweep-fit-{i}"))
        .build()
        .map_err(|e| SearchError::Search(format!("could not start the worker threads: {e}")))?;
    let counters = Counters {
        evaluations: AtomicUsize::new(0),
        replayed: AtomicUsize::new(0),
        starts_done: AtomicUsize::new(0),
        starts: spec.options.starts,
        best: Mutex::new(f64::INFINITY),
        progress,
    };
    let starts: Vec<Result<StartResult, SearchError>> = pool.install(|| {
        (0..spec.options.starts)
            .into_par_iter()
            .map(|s| {
                let result = run_start(spec, log, s, &counters);
                counters.starts_done.fetch_add(1, Ordering::Relaxed);
                result
            })
            .collect()
    });
    let starts: Vec<StartResult> = starts.into_iter().collect::<Result<_, _>>()?;
    let best = starts
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.objective.total_cmp(&b.1.objective))
        .map_or(0, |(i, _)| i);
    let replayed = counters.replayed.load(Ordering::Relaxed);
    let total = counters.evaluations.load(Ordering::Relaxed);
    Ok(FitResult {
        starts,
        best,
        computed: total - replayed,
        replayed,
    })
}

/// One Nelder-Mead start from [`start_unit`], the initial simplex stepping
/// `options.initial_step` along each axis (inward at an upper bound).
fn run_start(
    spec: &FitSpec,
    log: &EvaluationLog,
    start: usize,
    counters: &Counters<'_>,
) -> Result<StartResult, SearchError> {
    let u0 = start_unit(spec, start);
    let step = spec.options.initial_step;
    let mut simplex = vec![u0.clone()];
    for i in 0..u0.len() {
        let mut p = u0.clone();
        p[i] = if p[i] + step <= 1.0 {
            p[i] + step
        } else {
            p[i] - step
        };
        simplex.push(p);
    }
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(spec.options.objective_tolerance)
        .map_err(|e| SearchError::Search(e.to_string()))?;
    let objective = StartObjective {
        spec,
        log,
        start,
        trace: Mutex::new(Vec::new()),
        error: Mutex::new(None),
        counters,
    };
    let result = Executor::new(&objective, solver)
        .configure(|state| state.max_iters(spec.options.max_iterations))
        .run()
        .map_err(|e| SearchError::Search(format!("start {start}: {e}")))?;
    if let Some(e) = objective.error.lock().ok().and_then(|mut e| e.take()) {
        return Err(e.into());
    }
    let state = result.state();
    let iterations = state.get_iter();
    let termination = state
        .get_termination_reason()
        .map_or_else(|| "not terminated".to_string(), |r| r.text().to_string());
    let trace = objective.trace.into_inner().unwrap_or_default();
    // The best evaluation of the start (the first of equal ones): the optimizer's best point.
    let (objective_best, values, targets) = trace
        .iter()
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .cloned()
        .unwrap_or((f64::INFINITY, Vec::new(), Vec::new()));
    let initial = spec
        .keys
        .iter()
        .zip(&u0)
        .map(|(k, u)| k.value_at(*u))
        .collect();
    Ok(StartResult {
        start,
        initial,
        values,
        objective: objective_best,
        targets,
        evaluations: trace.len(),
        iterations,
        termination,
        trace: trace.iter().map(|t| t.0).collect(),
    })
}
