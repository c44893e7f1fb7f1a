//! The parallel sweep engine: evaluates the points of a grid (or of one shard of it) on a rayon
//! pool of its own, continuing the trim along grid lines, and hands every finished point to a
//! sink at once.
//!
//! Reproducibility: a point's record depends on its inputs only, never on the thread count,
//! the schedule, a resume or a shard. Each grid line is cut into fixed continuation segments
//! ([`Grid::segment_of`], a function of the grid alone). A segment is one unit of work: one
//! worker evaluates it in order with a fresh scratch (so no cache crosses from another
//! segment), its first point starting cold and every later point warm-started from its
//! predecessor when that succeeded (cold otherwise). Shards deal whole segments. A resumed run
//! re-evaluates an unfinished segment from its first point, handing only the missing points to
//! the sink, so the warm start and the trim cache of every point are those of an uninterrupted
//! run. Workers take the next segment from a shared counter, longest segments first, so they
//! finish together up to one short segment.

use std::any::Any;
use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};
use std::time::Instant;

use crate::analysis::modes::FloquetSummary;
use crate::sweep::input::grid::{Grid, GridPoint, PointId, Shard};
use crate::sweep::running::record::{ModeReport, PointOutcome, PointRecord, TrimRecord};

/// Opaque warm-start data of a trim (e.g. the previous point's periodic orbit coefficients).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WarmStart(pub Vec<f64>);

/// What an evaluator returns for a point that worked.
#[derive(Clone, Debug, PartialEq)]
pub struct PointSolution {
    /// The trim solution.
    pub trim: TrimRecord,
    /// The modes.
    pub modes: Vec<ModeReport>,
    /// Warm-start data for neighbouring points.
    pub warm: WarmStart,
    /// Seconds spent by stage (`trim`, `linearization`, `floquet`, ...).
    pub timings_s: BTreeMap<String, f64>,
    /// What the Floquet stage did (step count, convergence), when the evaluator runs one.
    pub floquet: Option<FloquetSummary>,
}

/// Why a point failed: the stage and a reason in words.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{stage}: {reason}")]
pub struct PointFailure {
    /// `input`, `trim`, `linearization`, `floquet`, ...
    pub stage: String,
    /// What went wrong.
    pub reason: String,
}

impl PointFailure {
    /// A failure at `stage`.
    pub fn new(stage: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            stage: stage.into(),
            reason: reason.into(),
        }
    }
}

/// The model side of a sweep: evaluates one grid point.
pub trait PointEvaluator: Sync {
    /// Per-worker buffers (Floquet workspace, ...), created once per worker.
    type Scratch: Send;
    /// A fresh scratch.
    fn new_scratch(&self) -> Self::Scratch;
    /// Trims and analyses `point`, starting the trim from `warm_start` when given.
    fn evaluate(
        &self,
        point: &GridPoint,
        warm_start: Option<&WarmStart>,
        scratch: &mut Self::Scratch,
    ) -> Result<PointSolution, PointFailure>;
}

/// Progress of a running sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Points finished (including those finished by an earlier run that is being resumed).
    pub done: usize,
    /// Points in this run's shard.
    pub total: usize,
    /// Points that failed (of `done`).
    pub failures: usize,
    /// Seconds since this run started.
    pub elapsed_s: f64,
    /// Points per second evaluated by this run.
    pub rate_per_s: f64,
}

/// Options of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct EngineOptions {
    /// Worker threads; 0 means one per available core.
    pub threads: usize,
    /// Evaluate only this shard.
    pub shard: Option<Shard>,
    /// The sweep hash written into every record.
    pub sweep_hash: String,
    /// Keep every record in the returned [`SweepRun`] (turn off for very large shards whose
    /// records only need to reach the sink).
    pub keep_records: bool,
}

impl Default for EngineOptions {
    fn default() -> Self {
        Self {
            threads: 0,
            shard: None,
            sweep_hash: String::new(),
            keep_records: true,
        }
    }
}

/// Errors that stop a run (a failing point never does).
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// The thread pool could not be built.
    #[error("could not start {threads} worker threads: {reason}")]
    ThreadPool {
        /// Threads asked for.
        threads: usize,
        /// Why not.
        reason: String,
    },
    /// The sink refused a record (e.g. the results file could not be written); the run stopped.
    #[error("could not store point {case} {index:?}: {source}")]
    Sink {
        /// Case of the point.
        case: String,
        /// Grid index of the point.
        index: Vec<usize>,
        /// The sink's error.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

/// The result of a run.
#[derive(Clone, Debug, Default)]
pub struct SweepRun {
    /// By flat point id: the record (prior or new), `None` for points outside the shard, not
    /// reached before cancellation, or not kept.
    pub records: Vec<Option<PointRecord>>,
    /// Points evaluated by this run.
    pub evaluated: usize,
    /// Of those, failed.
    pub failed: usize,
    /// Points of the shard skipped because an earlier run had finished them.
    pub resumed: usize,
    /// Points of the shard in all.
    pub shard_points: usize,
    /// True when the run stopped because it was cancelled.
    pub cancelled: bool,
    /// Wall-clock seconds of the run.
    pub wall_s: f64,
    /// Worker threads used.
    pub threads: usize,
    /// Seconds each worker spent evaluating points (load balance: compare with `wall_s`).
    pub worker_busy_s: Vec<f64>,
    /// Points that started from their predecessor's warm start.
    pub warm_started: usize,
    /// Points finished by an earlier run and evaluated again (not stored) to continue an
    /// unfinished segment of a resumed run.
    pub replayed: usize,
}

/// The sink every finished record is handed to, from the worker that finished it.
pub type RecordSink<'a> =
    dyn Fn(&PointRecord) -> Result<(), Box<dyn std::error::Error + Send + Sync>> + Sync + 'a;

/// The progress callback.
pub type ProgressSink<'a> = dyn Fn(&Progress) + Sync + 'a;

/// Work units: the continuation segments ([`Grid::segment_of`]) holding at least one of
/// `points`, each whole and in order along its line, in segment order.
#[must_use]
pub fn work_units(grid: &Grid, points: &[PointId]) -> Vec<Vec<PointId>> {
    let mut segments: Vec<usize> = points.iter().map(|&id| grid.segment_of(id).0).collect();
    segments.sort_unstable();
    segments.dedup();
    segments
        .into_iter()
        .map(|segment| grid.segment_points(segment))
        .collect()
}

/// The message of a caught panic's payload (`panic!` with a literal or a formatted string).
#[must_use]
pub fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic with a non-string payload".to_string()
    }
}

/// Runs a sweep over `grid` (or `options.shard` of it), skipping the points in `prior` (records
/// of an earlier run of the same sweep, whose warm starts are reused). Every finished point is
/// passed to `sink` before it counts as done, and `progress` is called after each point.
/// Setting `cancel` stops the run between points.
pub fn run_sweep<E: PointEvaluator>(
    evaluator: &E,
    grid: &Grid,
    options: &EngineOptions,
    prior: &[PointRecord],
    cancel: &AtomicBool,
    sink: &RecordSink<'_>,
    progress: &ProgressSink<'_>,
) -> Result<SweepRun, EngineError> {
    let start = Instant::now();
    let threads = if options.threads == 0 {
        std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
    } else {
        options.threads
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("tiltsweep-worker-{i}"))
        .build()
        .map_err(|e| EngineError::ThreadPool {
            threads,
            reason: e.to_string(),
        })?;

    let n = grid.len();
    let results: Vec<OnceLock<PointRecord>> = (0..n).map(|_| OnceLock::new()).collect();
    let shard_points = grid.shard_points(options.shard);
    let in_shard: Vec<bool> = {
        let mut v = vec![false; n];
        for &id in &shard_points {
            v[id] = true;
        }
        v
    };
    let mut prior_failures = 0;
    let mut resumed = 0;
    for record in prior {
        let Some(id) = grid.id_of_named(&record.case, &record.index) else {
            continue;
        };
        if in_shard[id] && results[id].set(record.clone()).is_ok() {
            resumed += 1;
            prior_failures += usize::from(!record.is_ok());
        }
    }
    let todo: Vec<PointId> = shard_points
        .iter()
        .copied()
        .filter(|&id| results[id].get().is_none())
        .collect();
    let is_todo: Vec<bool> = {
        let mut v = vec![false; n];
        for &id in &todo {
            v[id] = true;
        }
        v
    };
    // Each unit runs up to its last missing point; earlier finished points are replayed.
    let mut units: Vec<Vec<PointId>> = work_units(grid, &todo)
        .into_iter()
        .map(|mut unit| {
            let last = unit
                .iter()
                .rposition(|&id| is_todo[id])
                .map_or(0, |k| k + 1);
            unit.truncate(last);
            unit
        })
        .collect();
    // Longest units first (stable: segment order among equals), so that the workers end on
    // the short ones and wait for each other at most one short unit. Only the order in which
    // units are taken changes: a point's record depends on its segment alone.
    units.sort_by_key(|unit| std::cmp::Reverse(unit.len()));

    let next_unit = AtomicUsize::new(0);
    let done = AtomicUsize::new(resumed);
    let evaluated = AtomicUsize::new(0);
    let replayed = AtomicUsize::new(0);
    let failed = AtomicUsize::new(0);
    let warm_started = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let sink_error: Mutex<Option<EngineError>> = Mutex::new(None);
    let busy: Vec<Mutex<f64>> = (0..threads).map(|_| Mutex::new(0.0)).collect();
    let total = shard_points.len();

    let worker = |worker_index: usize| {
        let mut busy_s = 0.0;
        'units: loop {
            let u = next_unit.fetch_add(1, Ordering::Relaxed);
            let Some(unit) = units.get(u) else { break };
            // A fresh scratch per segment: no cache reaches a point from another segment.
            let mut scratch = evaluator.new_scratch();
            let mut predecessor: Option<WarmStart> = None;
            for &id in unit {
                if cancel.load(Ordering::Relaxed) || stop.load(Ordering::Relaxed) {
                    break 'units;
                }
                let point = grid.point(id);
                let warm_start = predecessor.take();
                let t0 = Instant::now();
                let outcome = catch_unwind(AssertUnwindSafe(|| {
                    evaluator.evaluate(&point, warm_start.as_ref(), &mut scratch)
                }));
                let elapsed = t0.elapsed().as_secs_f64();
                busy_s += elapsed;
                let outcome = match outcome {
                    Ok(Ok(solution)) => {
                        if !solution.warm.0.is_empty() {
                            predecessor = Some(solution.warm.clone());
                        }
                        let mut timings_s = solution.timings_s;
                        timings_s.insert("total".into(), elapsed);
                        PointOutcome::Ok {
                            trim: solution.trim,
                            modes: solution.modes,
                            timings_s,
                            warm_start: solution.warm.0,
                            floquet: solution.floquet,
                        }
                    }
                    Ok(Err(failure)) => PointOutcome::Failed {
                        stage: failure.stage,
                        reason: failure.reason,
                    },
                    Err(payload) => {
                        // The scratch may be half-written: start the next point afresh.
                        scratch = evaluator.new_scratch();
                        PointOutcome::Failed {
                            stage: "panic".into(),
                            reason: panic_message(payload.as_ref()),
                        }
                    }
                };
                if !is_todo[id] {
                    // Finished by an earlier run: evaluated again only to continue the segment.
                    replayed.fetch_add(1, Ordering::Relaxed);
                    continue;
                }
                let ok = matches!(outcome, PointOutcome::Ok { .. });
                if ok && warm_start.is_some() {
                    warm_started.fetch_add(1, Ordering::Relaxed);
                }
                let record = PointRecord {
                    sweep_hash: options.sweep_hash.clone(),
                    case: point.case_name.clone(),
                    index: point.index.clone(),
                    coords: point.coords(),
                    outcome,
                };
                if let Err(source) = sink(&record) {
                    stop.store(true, Ordering::Relaxed);
                    if let Ok(mut slot) = sink_error.lock() {
                        slot.get_or_insert(EngineError::Sink {
                            case: record.case.clone(),
                            index: record.index.clone(),
                            source,
                        });
                    }
                    break 'units;
                }
                evaluated.fetch_add(1, Ordering::Relaxed);
                let failures = if ok {
                    failed.load(Ordering::Relaxed)
                } else {
                    failed.fetch_add(1, Ordering::Relaxed) + 1
                };
                if options.keep_records {
                    let _ = results[id].set(record);
                }
                let now_done = done.fetch_add(1, Ordering::Relaxed) + 1;
                let elapsed_s = start.elapsed().as_secs_f64();
                progress(&Progress {
                    done: now_done,
                    total,
                    failures: failures + prior_failures,
                    elapsed_s,
                    rate_per_s: evaluated.load(Ordering::Relaxed) as f64 / elapsed_s.max(1e-9),
                });
            }
        }
        if let Some(slot) = busy.get(worker_index)
            && let Ok(mut b) = slot.lock()
        {
            *b += busy_s;
        }
    };
    pool.broadcast(|ctx| worker(ctx.index()));

    if let Some(err) = sink_error.into_inner().ok().flatten() {
        return Err(err);
    }
    let evaluated = evaluated.into_inner();
    Ok(SweepRun {
        records: results.into_iter().map(OnceLock::into_inner).collect(),
        evaluated,
        failed: failed.into_inner(),
        resumed,
        shard_points: total,
        cancelled: resumed + evaluated < total,
        wall_s: start.elapsed().as_secs_f64(),
        threads,
        worker_busy_s: busy
            .into_iter()
            .map(|b| b.into_inner().unwrap_or(0.0))
            .collect(),
        warm_started: warm_started.into_inner(),
        replayed: replayed.into_inner(),
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::sweep::input::grid::{Axis, SpeedUnit};

    fn grid(nt: usize, ns: usize) -> Grid {
        Grid {
            cases: vec!["a".into(), "b".into()],
            speed_unit: SpeedUnit::SpeedRatio,
            axes: vec![
                Axis {
                    name: "tilt_deg".into(),
                    values: (0..nt).map(|i| 5.0 * i as f64).collect(),
                },
                Axis {
                    name: "speed_ratio".into(),
                    values: (0..ns).map(|i| 0.05 * i as f64).collect(),
                },
            ],
        }
    }

    /// Simulated schedule of the engine's work units on `workers` (the shared counter, point by
    /// point, in time order): a segment's first point is cold, the others warm. Cold points
    /// cost `cold`, warm ones 1, scaled by `weight(point)`. Returns the makespan.
    fn simulated_makespan(
        g: &Grid,
        workers: usize,
        cold: f64,
        weight: impl Fn(PointId) -> f64,
    ) -> f64 {
        let units = work_units(g, &g.shard_points(None));
        let mut finish = vec![f64::INFINITY; g.len()];
        let mut next_unit = 0;
        // Per worker: (time, unit, position within unit).
        let mut state: Vec<Option<(f64, usize, usize)>> = vec![None; workers];
        let mut clock = vec![0.0_f64; workers];
        loop {
            // The worker that is free earliest acts next.
            let w = (0..workers)
                .min_by(|&a, &b| clock[a].total_cmp(&clock[b]))
                .unwrap();
            if state[w].is_none() {
                if next_unit == units.len() {
                    clock[w] = f64::INFINITY;
                    if clock.iter().all(|c| c.is_infinite()) {
                        break;
                    }
                    continue;
                }
                state[w] = Some((clock[w], next_unit, 0));
                next_unit += 1;
            }
            let (t, u, k) = state[w].unwrap();
            let id = units[u][k];
            let warm = k > 0;
            let cost = weight(id) * if warm { 1.0 } else { cold };
            finish[id] = t + cost;
            clock[w] = t + cost;
            state[w] = if k + 1 < units[u].len() {
                Some((t + cost, u, k + 1))
            } else {
                None
            };
        }
        finish.iter().copied().fold(0.0, f64::max)
    }

    #[test]
    fn the_schedule_keeps_two_workers_busy_on_a_19_by_13_grid() {
        // Cold trim 3x as costly as warm (the bound), cost rising with speed by 2x
        // across the grid and doubled in a band of "hard" tilts: the efficiency of the schedule
        // itself (no timing), T(1 worker) / (2 T(2 workers)), must stay at or above 0.95.
        let g = grid(19, 13);
        let weight = |id: PointId| {
            let (_, index) = g.case_and_index(id);
            (1.0 + index[1] as f64 / 12.0) * if (6..9).contains(&index[0]) { 2.0 } else { 1.0 }
        };
        let t1 = simulated_makespan(&g, 1, 3.0, weight);
        let t2 = simulated_makespan(&g, 2, 3.0, weight);
        let efficiency = t1 / (2.0 * t2);
        assert!(
            efficiency >= 0.95,
            "efficiency {efficiency}: {t1} vs 2 x {t2}"
        );
    }

    #[test]
    fn work_units_are_whole_segments_in_line_runs() {
        let g = grid(19, 13);
        let points = g.shard_points(None);
        let units = work_units(&g, &points);
        let mut all: Vec<PointId> = units.iter().flatten().copied().collect();
        all.sort_unstable();
        assert_eq!(all, points);
        for unit in &units {
            let (line, p0) = g.line_of(unit[0]);
            for (k, &id) in unit.iter().enumerate() {
                assert_eq!(
                    g.line_of(id),
                    (line, p0 + k),
                    "a unit is a run along a line"
                );
                assert_eq!(g.segment_of(id).1, k, "a unit is a whole segment");
            }
        }
        // A subset (a resume) gets the whole segments that hold its points.
        let some = vec![points[5], points[100]];
        let units = work_units(&g, &some);
        assert_eq!(units.len(), 2);
        assert!(units[0].contains(&points[5]) && units[1].contains(&points[100]));
        assert_eq!(units[0], g.segment_points(g.segment_of(points[5]).0));
    }
}
