//! The parallel engine with a synthetic evaluator whose answers are known: placement by grid
//! index, thread-count independence, warm starts from neighbours, failures and panics,
//! cancellation, shards, resume, sink errors and progress.
#![allow(clippy::unwrap_used, clippy::missing_panics_doc)]

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::support::synthetic::{Synthetic, check_record, comparable, grid};
use tiltsweep::sweep::input::grid::{Grid, SEGMENT_MAX_POINTS, Shard};
use tiltsweep::sweep::running::engine::{
    EngineError, EngineOptions, Progress, SweepRun, run_sweep, work_units,
};
use tiltsweep::sweep::running::record::{PointOutcome, PointRecord};

fn run(
    evaluator: &Synthetic,
    g: &Grid,
    threads: usize,
    shard: Option<Shard>,
    prior: &[PointRecord],
) -> (SweepRun, Vec<PointRecord>, Vec<Progress>) {
    let sunk = Mutex::new(Vec::new());
    let progress = Mutex::new(Vec::new());
    let options = EngineOptions {
        threads,
        shard,
        sweep_hash: "h".into(),
        keep_records: true,
    };
    let run = run_sweep(
        evaluator,
        g,
        &options,
        prior,
        &evaluator.cancel,
        &|r| {
            sunk.lock().unwrap().push(r.clone());
            Ok(())
        },
        &|p| progress.lock().unwrap().push(*p),
    )
    .unwrap();
    (
        run,
        sunk.into_inner().unwrap(),
        progress.into_inner().unwrap(),
    )
}

#[test]
fn results_are_placed_by_grid_index_whatever_the_thread_count() {
    let g = grid(2, 19, 13);
    let mut reference: Option<Vec<PointRecord>> = None;
    for threads in [1, 2, 3] {
        let evaluator = Synthetic::default();
        let (run, sunk, progress) = run(&evaluator, &g, threads, None, &[]);
        assert_eq!(run.threads, threads);
        assert_eq!(run.evaluated, g.len());
        assert_eq!(sunk.len(), g.len());
        assert!(!run.cancelled);
        let records: Vec<PointRecord> = run.records.iter().map(|r| r.clone().unwrap()).collect();
        for (id, record) in records.iter().enumerate() {
            let (case, index) = g.case_and_index(id);
            assert_eq!(record.case, g.cases[case]);
            assert_eq!(record.index, index);
            check_record(&g, record);
        }
        // One scratch per segment (no cache crosses segments), whatever the thread count.
        assert_eq!(
            evaluator.scratches.load(Ordering::SeqCst),
            g.segment_count()
        );
        assert_eq!(progress.len(), g.len());
        assert_eq!(progress.iter().map(|p| p.done).max(), Some(g.len()));
        assert!(
            progress
                .iter()
                .all(|p| p.total == g.len() && p.failures == 0)
        );
        let comparable: Vec<PointRecord> = records.iter().map(comparable).collect();
        match &reference {
            None => reference = Some(comparable),
            Some(r) => assert_eq!(r, &comparable, "{threads} threads"),
        }
    }
}

#[test]
fn warm_starts_come_from_finished_neighbours() {
    let g = grid(2, 19, 13);
    for threads in [1, 2] {
        let evaluator = Synthetic::default();
        let (run, _, _) = run(&evaluator, &g, threads, None, &[]);
        assert!(evaluator.bad_warm.lock().unwrap().is_empty());
        let cold = g.len() - run.warm_started;
        // Within a segment each point follows its predecessor, so exactly the first point of
        // each segment starts cold, whatever the thread count.
        let units = work_units(&g, &g.shard_points(None)).len();
        assert_eq!(units, g.segment_count());
        assert_eq!(
            cold, units,
            "{threads} threads: {cold} cold starts, {units} units"
        );
        // And warm starts are cheaper: compare Newton iterations warm vs cold.
        let records: Vec<PointRecord> = run.records.into_iter().map(Option::unwrap).collect();
        let warm_iterations: u32 = records.iter().map(|r| r.trim().unwrap().iterations).sum();
        let cold_iterations: u32 = records
            .iter()
            .map(|r| {
                let c = r.trim().unwrap().thrust_coefficient;
                crate::support::synthetic::solve(c, 0.0).1
            })
            .sum();
        assert!(
            warm_iterations < cold_iterations,
            "{warm_iterations} vs {cold_iterations}"
        );
    }
}

#[test]
fn failures_and_panics_are_recorded_and_never_abort_the_sweep() {
    let g = grid(1, 10, 5);
    let evaluator = Synthetic {
        fail_at: vec![3, 17],
        panic_at: vec![8, 30],
        ..Synthetic::default()
    };
    let (run, sunk, progress) = run(&evaluator, &g, 2, None, &[]);
    assert_eq!(run.evaluated, g.len());
    assert_eq!(run.failed, 4);
    assert_eq!(sunk.len(), g.len());
    assert_eq!(progress.iter().map(|p| p.failures).max(), Some(4));
    for (id, record) in run.records.iter().enumerate() {
        let record = record.as_ref().unwrap();
        match &record.outcome {
            PointOutcome::Failed { stage, reason } if [3, 17].contains(&id) => {
                assert_eq!(stage, "trim");
                assert_eq!(reason, &format!("synthetic failure at {id}"));
            }
            PointOutcome::Failed { stage, reason } if [8, 30].contains(&id) => {
                assert_eq!(stage, "panic");
                assert_eq!(reason, &format!("synthetic panic at point {id}"));
            }
            PointOutcome::Ok { .. } => {
                assert!(![3, 17, 8, 30].contains(&id));
                check_record(&g, record);
            }
            other @ PointOutcome::Failed { .. } => panic!("point {id}: {other:?}"),
        }
    }
    // One scratch per segment, and a panic replaces the worker's scratch.
    assert_eq!(
        evaluator.scratches.load(Ordering::SeqCst),
        g.segment_count() + 2
    );
}

#[test]
fn cancellation_stops_between_points_and_resume_completes_without_repeats() {
    let g = grid(2, 12, 7);
    let evaluator = Synthetic {
        cancel_after: Some(40),
        ..Synthetic::default()
    };
    let (first, sunk, _) = run(&evaluator, &g, 2, None, &[]);
    assert!(first.cancelled);
    // Each worker may finish the point it was evaluating when the flag went up.
    assert!(
        first.evaluated >= 40 && first.evaluated <= 41,
        "{}",
        first.evaluated
    );
    assert_eq!(sunk.len(), first.evaluated);
    assert_eq!(first.records.iter().flatten().count(), first.evaluated);

    let again = Synthetic::default();
    let (second, sunk2, progress) = run(&again, &g, 2, None, &sunk);
    assert!(!second.cancelled);
    assert_eq!(second.resumed, sunk.len());
    assert_eq!(second.evaluated + sunk.len(), g.len());
    assert_eq!(progress.iter().map(|p| p.done).max(), Some(g.len()));
    // Points of unfinished segments are replayed (evaluated again, not stored): at most one
    // unfinished segment per worker, each replayed up to its first missing point.
    let again_ids = again.evaluated.lock().unwrap().clone();
    assert_eq!(again_ids.len(), second.evaluated + second.replayed);
    assert!(
        second.replayed < 2 * SEGMENT_MAX_POINTS,
        "{}",
        second.replayed
    );
    let mut ids: Vec<usize> = evaluator.evaluated.lock().unwrap().clone();
    ids.extend(again_ids);
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(
        ids,
        (0..g.len()).collect::<Vec<_>>(),
        "every point evaluated"
    );
    assert_eq!(second.records.iter().flatten().count(), g.len());
    assert_eq!(
        sunk2.len(),
        second.evaluated,
        "prior records are not sunk again"
    );
    // Warm starts come from the predecessor on the line, resumed or not.
    assert!(again.bad_warm.lock().unwrap().is_empty());
    // And the resumed records equal an uninterrupted run's.
    let clean = Synthetic::default();
    let (whole, _, _) = run(&clean, &g, 1, None, &[]);
    for (a, b) in second.records.iter().zip(&whole.records) {
        assert_eq!(a.as_ref().map(comparable), b.as_ref().map(comparable));
    }
}

#[test]
fn shards_partition_the_grid_whatever_the_thread_count() {
    let g = grid(2, 19, 13);
    let n = 4;
    let mut owner = vec![None; g.len()];
    for k in 0..n {
        let shard = Shard::new(k, n).unwrap();
        let mut sets = Vec::new();
        for threads in [1, 2] {
            let evaluator = Synthetic::default();
            let (run, _, _) = run(&evaluator, &g, threads, Some(shard), &[]);
            let mut ids = evaluator.evaluated.into_inner().unwrap();
            ids.sort_unstable();
            assert_eq!(ids, g.shard_points(Some(shard)));
            assert_eq!(run.shard_points, ids.len());
            sets.push(ids);
        }
        assert_eq!(sets[0], sets[1]);
        for id in &sets[0] {
            assert_eq!(owner[*id], None);
            owner[*id] = Some(k);
        }
    }
    assert!(owner.iter().all(Option::is_some));
}

#[test]
fn a_failing_sink_stops_the_run_with_an_error() {
    let g = grid(1, 10, 10);
    let evaluator = Synthetic::default();
    let count = Mutex::new(0);
    let options = EngineOptions {
        threads: 2,
        ..EngineOptions::default()
    };
    let result = run_sweep(
        &evaluator,
        &g,
        &options,
        &[],
        &AtomicBool::new(false),
        &|_| {
            let mut n = count.lock().unwrap();
            *n += 1;
            if *n == 5 {
                Err("disk full".into())
            } else {
                Ok(())
            }
        },
        &|_| {},
    );
    match result {
        Err(EngineError::Sink { source, .. }) => assert_eq!(source.to_string(), "disk full"),
        other => panic!("expected a sink error, got {other:?}"),
    }
    // Both workers stop at once: at most one more point each after the failure.
    assert!(evaluator.calls.load(Ordering::SeqCst) <= 7);
}
