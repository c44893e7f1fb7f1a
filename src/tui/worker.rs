//! The worker bridge: runs a study on the sweep engine's rayon pool, on a thread of its own,
//! and sends every result back over a channel tagged with the study's generation.
//!
//! Points whose inputs did not change since an earlier run are not evaluated again: every point
//! has an input key (its aircraft after the case's overrides and parameter values, its flight
//! condition, trim target and integrator steps), and records already computed under the same
//! key are handed to the engine as prior records, so it skips them.

use crate::sweep::input::hash::hex_fingerprint;
use crate::sweep::input::spec::SweepSpec;
use crate::sweep::running::engine::Progress;
use crate::sweep::running::record::PointRecord;
use crate::sweep::study::{self, sweep_hash};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;

/// A value tagged with the generation of the study it belongs to: a result of an older
/// generation is recognisably stale.
#[derive(Clone, Debug, PartialEq)]
pub struct Generational<T> {
    /// The study's generation when the work was started.
    pub generation: u64,
    /// The value.
    pub value: T,
}

/// What the worker reports.
#[derive(Clone, Debug, PartialEq)]
pub enum WorkerEvent {
    /// The run started: points in all, and how many were reused from earlier runs.
    Started {
        /// Points of the study.
        total: usize,
        /// Points whose inputs were unchanged and whose records are reused.
        reused: usize,
    },
    /// A finished point (evaluated now, or reused).
    Point {
        /// Flat point id.
        id: usize,
        /// The point's input key.
        key: String,
        /// The record.
        record: Box<PointRecord>,
    },
    /// Progress of the engine.
    Progress(Progress),
    /// The run ended.
    Finished {
        /// Points evaluated.
        evaluated: usize,
        /// Of those, failed.
        failed: usize,
        /// Wall-clock seconds.
        wall_s: f64,
        /// True when it was cancelled.
        cancelled: bool,
    },
    /// The run could not go on.
    Error(String),
}

/// What a run needs.
#[derive(Clone, Debug)]
pub struct RunRequest {
    /// The study's generation.
    pub generation: u64,
    /// The validated study.
    pub spec: Arc<SweepSpec>,
    /// Directory relative aircraft files resolve against.
    pub base_dir: PathBuf,
    /// Records of earlier runs by input key.
    pub cache: Arc<HashMap<String, PointRecord>>,
}

/// A running study: its cancel flag and thread.
pub struct RunHandle {
    cancel: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl RunHandle {
    /// Asks the run to stop between points.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// True when the worker thread has ended.
    #[must_use]
    pub fn is_finished(&self) -> bool {
        self.thread
            .as_ref()
            .is_none_or(std::thread::JoinHandle::is_finished)
    }
}

impl Drop for RunHandle {
    fn drop(&mut self) {
        self.cancel();
    }
}

/// The input key of every point of `spec`: a fingerprint of the aircraft value (after case
/// overrides and parameter values), tilt, speed, trim target and integrator steps. Points with
/// equal keys have equal inputs.
#[must_use]
pub fn point_keys(spec: &SweepSpec) -> Vec<String> {
    let grid = &spec.grid;
    let mut aircraft_text: HashMap<(usize, Vec<usize>), String> = HashMap::new();
    (0..grid.len())
        .map(|id| {
            let point = grid.point(id);
            let model_key = (point.case, point.index.get(2..).unwrap_or(&[]).to_vec());
            let aircraft = aircraft_text.entry(model_key).or_insert_with(|| {
                let text = match spec.point_aircraft_value(&point) {
                    Ok(v) => v.to_string(),
                    Err(e) => format!("error: {e}"),
                };
                hex_fingerprint(text.as_bytes())
            });
            let target = spec.trim.target_at(point.tilt_deg);
            let mut key = String::with_capacity(aircraft.len() + 96);
            key.push_str(aircraft);
            let _ = write!(
                key,
                "|tilt={:e}|speed={:?}:{:e}|trim={:?}:{:e}|steps={:?}",
                point.tilt_deg,
                point.speed.unit,
                point.speed.value,
                target.quantity,
                target.value,
                spec.run.integrator_steps
            );
            key
        })
        .collect()
}

/// Starts `request` on a thread of its own; events go to `events` wrapped by `wrap` (so the
/// caller's event enum can carry them).
pub fn start<M: Send + 'static>(
    request: RunRequest,
    events: Sender<M>,
    wrap: fn(Generational<WorkerEvent>) -> M,
) -> std::io::Result<RunHandle> {
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&cancel);
    let thread = std::thread::Builder::new()
        .name("tiltsweep-study".into())
        .spawn(move || {
            let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                run(&request, &flag, &events, wrap);
            }));
            if let Err(payload) = outcome {
                let reason = study::panic_reason(payload.as_ref());
                let _ = events.send(wrap(Generational {
                    generation: request.generation,
                    value: WorkerEvent::Error(format!("the study thread panicked: {reason}")),
                }));
            }
        })?;
    Ok(RunHandle {
        cancel,
        thread: Some(thread),
    })
}

fn run<M: Send>(
    request: &RunRequest,
    cancel: &AtomicBool,
    events: &Sender<M>,
    wrap: fn(Generational<WorkerEvent>) -> M,
) {
    let generation = request.generation;
    let send = |value: WorkerEvent| {
        events
            .send(wrap(Generational { generation, value }))
            .is_ok()
    };
    let spec = &*request.spec;
    let keys = point_keys(spec);
    let mut prior = Vec::new();
    for (id, key) in keys.iter().enumerate() {
        if let Some(old) = request.cache.get(key) {
            let (_, index) = spec.grid.case_and_index(id);
            let point = spec.grid.point(id);
            let record = PointRecord {
                sweep_hash: sweep_hash(spec),
                case: point.case_name.clone(),
                index,
                coords: point.coords(),
                outcome: old.outcome.clone(),
            };
            prior.push((id, record));
        }
    }
    if !send(WorkerEvent::Started {
        total: spec.grid.len(),
        reused: prior.len(),
    }) {
        return;
    }
    for (id, record) in &prior {
        send(WorkerEvent::Point {
            id: *id,
            key: keys[*id].clone(),
            record: Box::new(record.clone()),
        });
    }
    let prior: Vec<PointRecord> = prior.into_iter().map(|(_, r)| r).collect();
    let sink = |record: &PointRecord| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        let id = spec
            .grid
            .id_of_named(&record.case, &record.index)
            .ok_or("record outside the grid")?;
        let event = WorkerEvent::Point {
            id,
            key: keys[id].clone(),
            record: Box::new(record.clone()),
        };
        if send(event) {
            Ok(())
        } else {
            // The workstation is gone: stop.
            cancel.store(true, Ordering::Relaxed);
            Ok(())
        }
    };
    let progress = |p: &Progress| {
        send(WorkerEvent::Progress(*p));
    };
    match study::run_in_memory(spec, &request.base_dir, &prior, cancel, &sink, &progress) {
        Ok(result) => {
            send(WorkerEvent::Finished {
                evaluated: result.evaluated,
                failed: result.failed,
                wall_s: result.wall_s,
                cancelled: result.cancelled,
            });
        }
        Err(e) => {
            send(WorkerEvent::Error(e.describe()));
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::sweep::running::record::PointOutcome;
    use crate::tui::setup::{Field, Setup};
    use std::time::Duration;

    #[test]
    fn keys_follow_the_inputs() {
        let mut setup = Setup::default_study().unwrap();
        setup.set(Field::Tilt, "0:90:30").unwrap();
        let before = point_keys(setup.spec());
        let grid = &setup.spec().grid;
        // Every point's inputs differ from every other's (tilt, speed or case).
        let distinct: std::collections::HashSet<&String> = before.iter().collect();
        assert_eq!(distinct.len(), grid.len());
        // A coarser tilt axis keeps the keys of the tilts it still has (0 and 90 deg).
        setup.set(Field::Tilt, "0, 90").unwrap();
        let after = point_keys(setup.spec());
        let old: std::collections::HashSet<&String> = before.iter().collect();
        assert_eq!(
            after.iter().filter(|k| old.contains(k)).count(),
            after.len()
        );
        // Another rotor speed changes every key.
        setup.set(Field::RotorSpeed, "45").unwrap();
        let changed = point_keys(setup.spec());
        assert!(changed.iter().all(|k| !old.contains(k)));
    }

    #[test]
    fn unchanged_points_are_reused_without_evaluation() {
        let mut setup = Setup::default_study().unwrap();
        setup.set(Field::Tilt, "0, 90").unwrap();
        setup.set(Field::Speed, "0.2").unwrap();
        let spec = setup.spec().clone();
        let keys = point_keys(&spec);
        let cache: HashMap<String, PointRecord> = keys
            .iter()
            .map(|k| {
                let record = PointRecord {
                    sweep_hash: "an earlier study".into(),
                    case: "old".into(),
                    index: vec![9, 9],
                    coords: std::collections::BTreeMap::new(),
                    outcome: PointOutcome::Failed {
                        stage: "trim".into(),
                        reason: k.len().to_string(),
                    },
                };
                (k.clone(), record)
            })
            .collect();
        let (tx, rx) = std::sync::mpsc::channel();
        let request = RunRequest {
            generation: 7,
            spec: Arc::new(spec.clone()),
            base_dir: PathBuf::from("."),
            cache: Arc::new(cache),
        };
        let _handle = start(request, tx, |e| e).unwrap();
        let mut events = Vec::new();
        loop {
            let event = rx.recv_timeout(Duration::from_secs(60)).unwrap();
            assert_eq!(event.generation, 7);
            let last = matches!(
                event.value,
                WorkerEvent::Finished { .. } | WorkerEvent::Error(_)
            );
            events.push(event.value);
            if last {
                break;
            }
        }
        assert_eq!(
            events[0],
            WorkerEvent::Started {
                total: 4,
                reused: 4
            }
        );
        let points: Vec<_> = events
            .iter()
            .filter_map(|e| match e {
                WorkerEvent::Point { id, record, .. } => Some((*id, record)),
                _ => None,
            })
            .collect();
        assert_eq!(points.len(), 4);
        for (id, record) in points {
            // Reused records are re-addressed to the new grid.
            let point = spec.grid.point(id);
            assert_eq!(record.case, point.case_name);
            assert_eq!(record.index, point.index);
            assert_eq!(record.sweep_hash, sweep_hash(&spec));
        }
        assert!(matches!(
            events.last(),
            Some(WorkerEvent::Finished {
                evaluated: 0,
                cancelled: false,
                ..
            })
        ));
    }
}
