//! The results store: append and read back, torn last lines, refusing other sweeps' results,
//! merging shards (missing and duplicated points with their shards), the derived modes.csv and
//! summary.json, and a real SIGKILL of a child process in the middle of a run, resumed.
#![allow(clippy::unwrap_used, clippy::missing_panics_doc)]

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use crate::support::synthetic::{
    Synthetic, assert_records_close, check_record, comparable, damping_a, grid,
};
use tiltsweep::stability::tracking::TrackingOptions;
use tiltsweep::sweep::input::grid::{Grid, Shard};
use tiltsweep::sweep::results::boundaries::CrossingDirection;
use tiltsweep::sweep::results::store::{
    Durability, POINTS_FILE, ResultsStore, RunInfo, StoreError, StoreIdentity, finalize,
    load_results, merge_shards, read_points,
};
use tiltsweep::sweep::running::engine::{EngineOptions, SweepRun, run_sweep};
use tiltsweep::sweep::running::record::{PointOutcome, PointRecord};

fn identity(g: &Grid, hash: &str, shard: Option<Shard>) -> StoreIdentity {
    StoreIdentity::new(hash, shard, g.clone(), serde_json::json!({ "test": true }))
}

/// Runs (or resumes) the synthetic sweep into `dir`.
fn run_into(
    dir: &Path,
    g: &Grid,
    shard: Option<Shard>,
    threads: usize,
    evaluator: &Synthetic,
) -> SweepRun {
    let (store, loaded) =
        ResultsStore::open(dir, identity(g, "h1", shard), true, Durability::Sync).unwrap();
    let options = EngineOptions {
        threads,
        shard,
        sweep_hash: "h1".into(),
        keep_records: true,
    };
    run_sweep(
        evaluator,
        g,
        &options,
        &loaded.records,
        &evaluator.cancel,
        &|r| store.append(r).map_err(Into::into),
        &|_| {},
    )
    .unwrap()
}

#[test]
fn appended_records_read_back_and_other_sweeps_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let g = grid(1, 5, 4);
    let run = run_into(dir.path(), &g, None, 2, &Synthetic::default());
    let loaded = read_points(&dir.path().join(POINTS_FILE)).unwrap();
    assert_eq!(loaded.records.len(), g.len());
    assert_eq!(loaded.duplicates, 0);
    assert!(!loaded.torn_last_line);
    for record in &loaded.records {
        check_record(&g, record);
        let id = g.id_of_named(&record.case, &record.index).unwrap();
        assert_records_close(record, run.records[id].as_ref().unwrap());
    }
    // Another sweep's hash: refused, naming both hashes.
    let err = ResultsStore::open(
        dir.path(),
        identity(&g, "other", None),
        true,
        Durability::Flush,
    )
    .unwrap_err();
    assert!(matches!(err, StoreError::DifferentSweep { .. }));
    assert!(
        err.to_string()
            .contains("holds results of sweep h1, not of this sweep (other)"),
        "{err}"
    );
    // The same sweep without --resume: refused.
    let err = ResultsStore::open(
        dir.path(),
        identity(&g, "h1", None),
        false,
        Durability::Flush,
    )
    .unwrap_err();
    assert!(err.to_string().contains("pass --resume"), "{err}");
    // Another shard of the same sweep: refused.
    let shard = Some(Shard::new(0, 2).unwrap());
    let err = ResultsStore::open(
        dir.path(),
        identity(&g, "h1", shard),
        true,
        Durability::Flush,
    )
    .unwrap_err();
    assert!(matches!(err, StoreError::DifferentShard { .. }), "{err}");
    // Points written by a different sweep without an identity file are caught too.
    let bare = tempfile::tempdir().unwrap();
    std::fs::copy(dir.path().join(POINTS_FILE), bare.path().join(POINTS_FILE)).unwrap();
    let err = ResultsStore::open(
        bare.path(),
        identity(&g, "h2", None),
        true,
        Durability::Flush,
    )
    .unwrap_err();
    assert!(matches!(err, StoreError::DifferentSweep { .. }), "{err}");
}

#[test]
fn a_torn_last_line_is_dropped_and_a_corrupt_middle_line_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let g = grid(1, 4, 3);
    run_into(dir.path(), &g, None, 1, &Synthetic::default());
    let path = dir.path().join(POINTS_FILE);
    let full = std::fs::read(&path).unwrap();
    // Cut the file in the middle of its last record, as a kill during a write would.
    let last_start = full[..full.len() - 1]
        .iter()
        .rposition(|&b| b == b'\n')
        .unwrap()
        + 1;
    let cut = last_start + (full.len() - last_start) / 2;
    std::fs::write(&path, &full[..cut]).unwrap();
    let loaded = read_points(&path).unwrap();
    assert!(loaded.torn_last_line);
    assert_eq!(loaded.records.len(), g.len() - 1);
    assert_eq!(loaded.valid_len, last_start as u64);
    // Resuming truncates the torn tail and re-evaluates exactly the lost point.
    let evaluator = Synthetic::default();
    let run = run_into(dir.path(), &g, None, 2, &evaluator);
    assert_eq!(run.evaluated, 1);
    assert_eq!(run.resumed, g.len() - 1);
    let loaded = read_points(&path).unwrap();
    assert_eq!(
        (
            loaded.records.len(),
            loaded.duplicates,
            loaded.torn_last_line
        ),
        (g.len(), 0, false)
    );

    // Garbage in a line that is not the last is corruption, reported with its line number.
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.insert_str(0, "{\"not\": \"a record\"}\n");
    std::fs::write(&path, text).unwrap();
    let err = read_points(&path).unwrap_err();
    assert!(
        err.to_string().contains("points.jsonl:1: corrupt record"),
        "{err}"
    );
}

/// Base64 characters of `n` doubles (4 for every 3 bytes, padded).
fn base64_len(doubles: usize) -> usize {
    (8 * doubles).div_ceil(3) * 4
}

#[test]
fn the_compact_points_format_reads_back_bit_for_bit_and_old_files_still_read() {
    let dir = tempfile::tempdir().unwrap();
    let g = grid(1, 3, 2);
    let run = run_into(dir.path(), &g, None, 1, &Synthetic::default());
    let identity_text = std::fs::read_to_string(dir.path().join("sweep.json")).unwrap();
    let identity_json: serde_json::Value = serde_json::from_str(&identity_text).unwrap();
    assert_eq!(identity_json["points_format"], 2, "{identity_text}");
    let path = dir.path().join(POINTS_FILE);
    let text = std::fs::read_to_string(&path).unwrap();
    // Every vector is base64 text of its doubles, 4 characters for 3 bytes.
    for line in text.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        let key = (
            v["case"].as_str().unwrap().to_string(),
            serde_json::from_value::<Vec<usize>>(v["index"].clone()).unwrap(),
        );
        let id = g.id_of_named(&key.0, &key.1).unwrap();
        let PointOutcome::Ok {
            modes, warm_start, ..
        } = &run.records[id].as_ref().unwrap().outcome
        else {
            panic!("synthetic point failed")
        };
        let stored_warm = v["outcome"]["warm_start"].as_str().unwrap();
        assert_eq!(stored_warm.len(), base64_len(warm_start.len()));
        for (k, mode) in modes.iter().enumerate() {
            let stored = v["outcome"]["modes"][k]["shape"].as_str().unwrap();
            assert_eq!(stored.len(), base64_len(2 * mode.shape.len()), "{line}");
        }
    }
    // Read back bit for bit: the array form of every record (shortest round-trip digits of
    // each double) equals that of the record the engine returned.
    let array_form = |r: &PointRecord| serde_json::to_string(r).unwrap();
    let loaded = read_points(&path).unwrap();
    assert_eq!(loaded.records.len(), g.len());
    for record in &loaded.records {
        let id = g.id_of_named(&record.case, &record.index).unwrap();
        assert_eq!(
            array_form(record),
            array_form(run.records[id].as_ref().unwrap())
        );
    }

    // A directory of the earlier format: no `points_format` in sweep.json, arrays in the lines.
    let old = tempfile::tempdir().unwrap();
    let mut old_identity = identity_json.clone();
    old_identity
        .as_object_mut()
        .unwrap()
        .remove("points_format");
    std::fs::write(
        old.path().join("sweep.json"),
        serde_json::to_string_pretty(&old_identity).unwrap(),
    )
    .unwrap();
    let old_lines: Vec<String> = loaded.records.iter().map(array_form).collect();
    let old_path = old.path().join(POINTS_FILE);
    std::fs::write(&old_path, old_lines.join("\n") + "\n").unwrap();
    let old_loaded = read_points(&old_path).unwrap();
    assert_eq!(
        old_loaded
            .records
            .iter()
            .map(array_form)
            .collect::<Vec<_>>(),
        old_lines
    );
    // Resumed with its last point lost, it stays in its own format.
    std::fs::write(
        &old_path,
        old_lines[..old_lines.len() - 1].join("\n") + "\n",
    )
    .unwrap();
    let resumed = run_into(old.path(), &g, None, 1, &Synthetic::default());
    assert_eq!(resumed.evaluated, 1);
    let old_text = std::fs::read_to_string(&old_path).unwrap();
    let appended = old_text.lines().last().unwrap();
    assert!(appended.contains("\"shape\":[["), "{appended}");
    assert!(appended.contains("\"warm_start\":["), "{appended}");
    let identity_after = std::fs::read_to_string(old.path().join("sweep.json")).unwrap();
    assert!(
        !identity_after.contains("points_format"),
        "{identity_after}"
    );

    // A vector that is not base64, or not whole doubles, in a middle line: corruption, named.
    for (bad, why) in [("@@@@", "not base64"), ("AAAAAAAA", "8-byte doubles")] {
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let mut v: serde_json::Value = serde_json::from_str(&lines[0]).unwrap();
        v["outcome"]["modes"][1]["shape"] = serde_json::Value::String(bad.into());
        lines[0] = serde_json::to_string(&v).unwrap();
        std::fs::write(&path, lines.join("\n") + "\n").unwrap();
        let err = read_points(&path).unwrap_err().to_string();
        assert!(
            err.contains("points.jsonl:1: corrupt record: modes[1].shape:") && err.contains(why),
            "{err}"
        );
    }
}

#[test]
fn shards_merge_into_the_single_machine_result() {
    let g = grid(2, 9, 6);
    let root = tempfile::tempdir().unwrap();
    let single = root.path().join("single");
    let single_run = run_into(&single, &g, None, 2, &Synthetic::default());
    let n = 3;
    let shard_dirs: Vec<PathBuf> = (0..n)
        .map(|k| root.path().join(format!("shard{k}")))
        .collect();
    for (k, dir) in shard_dirs.iter().enumerate() {
        run_into(
            dir,
            &g,
            Some(Shard::new(k, n).unwrap()),
            2,
            &Synthetic::default(),
        );
    }
    let (report, merged, merged_identity) =
        merge_shards(&shard_dirs, &root.path().join("merged")).unwrap();
    assert!(report.is_complete(), "{report:?}");
    assert_eq!(
        (report.total, report.found, report.shard_count),
        (g.len(), g.len(), Some(n))
    );
    assert_eq!(merged_identity.shard, None);
    for (a, b) in merged.iter().zip(&single_run.records) {
        assert_records_close(
            &comparable(a.as_ref().unwrap()),
            &comparable(b.as_ref().unwrap()),
        );
    }
    let (_, reloaded) = load_results(&root.path().join("merged")).unwrap();
    assert_eq!(reloaded, merged);

    // Without shard 1 and with a copy of shard 0 in another directory: missing points name
    // shard 1, duplicates name both copies.
    let copy = root.path().join("shard0_copy");
    std::fs::create_dir(&copy).unwrap();
    for entry in std::fs::read_dir(&shard_dirs[0]).unwrap() {
        let path = entry.unwrap().path();
        assert!(
            path.is_file(),
            "a shard directory holds files only: {}",
            path.display()
        );
        std::fs::copy(&path, copy.join(path.file_name().unwrap())).unwrap();
    }
    let partial = vec![shard_dirs[0].clone(), shard_dirs[2].clone(), copy.clone()];
    let (report, _, _) = merge_shards(&partial, &root.path().join("partial")).unwrap();
    let shard1 = g.shard_points(Some(Shard::new(1, n).unwrap()));
    assert_eq!(report.missing.len(), shard1.len());
    assert!(report.missing.iter().all(|m| m.shard == 1));
    assert_eq!(report.shards_to_rerun, [1]);
    assert_eq!(
        report.duplicates.len(),
        g.shard_points(Some(Shard::new(0, n).unwrap())).len()
    );
    assert!(
        report
            .duplicates
            .iter()
            .all(|d| d.dirs == [shard_dirs[0].clone(), copy.clone()] && !d.differ)
    );
    // The same directory given twice is refused, naming it.
    let twice = vec![shard_dirs[0].clone(), shard_dirs[0].clone()];
    let err = merge_shards(&twice, &root.path().join("twice")).unwrap_err();
    assert!(matches!(err, StoreError::Merge(_)), "{err}");
    assert!(
        err.to_string().contains("given twice")
            && err
                .to_string()
                .contains(&shard_dirs[0].display().to_string()),
        "{err}"
    );

    // A shard of another sweep is refused.
    let other = root.path().join("other");
    ResultsStore::open(
        &other,
        identity(&g, "h2", Some(Shard::new(1, n).unwrap())),
        true,
        Durability::Flush,
    )
    .unwrap();
    let err = merge_shards(&[shard_dirs[0].clone(), other], &root.path().join("bad")).unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, StoreError::Merge(_)), "{err}");
    assert!(
        text.contains("merge only the shard directories of one sweep") && !text.contains("--out"),
        "{text}"
    );
}

#[test]
fn finalize_writes_the_mode_table_and_the_summary() {
    let g = grid(1, 10, 7);
    let dir = tempfile::tempdir().unwrap();
    let evaluator = Synthetic {
        fail_at: vec![5],
        ..Synthetic::default()
    };
    let run = run_into(dir.path(), &g, None, 2, &evaluator);
    let id = identity(&g, "h1", None);
    let summary = finalize(
        dir.path(),
        &id,
        &run.records,
        Some(RunInfo::from_run(&run)),
        &TrackingOptions::default(),
    )
    .unwrap();
    assert_eq!(
        (
            summary.counts.points,
            summary.counts.ok,
            summary.counts.failed,
            summary.counts.missing
        ),
        (70, 69, 1, 0)
    );
    assert_eq!(summary.failures[0].reason, "synthetic failure at 5");
    assert!(summary.timings.contains_key("total") && summary.timings.contains_key("tracking"));
    assert!(summary.tracking[0].disagreements.is_empty());

    // Crossings of the flap mode along the speed lines: zero damping on mu = 0.4 - 0.002 tilt,
    // a linear field, so interpolation is exact up to round-off.
    let along_speed: Vec<_> = summary
        .boundaries
        .iter()
        .filter(|c| c.axis == "speed_ratio")
        .collect();
    assert_eq!(
        along_speed.len(),
        9,
        "every tilt line but the failed point's"
    );
    for c in &along_speed {
        assert_eq!(c.mode, "flap");
        assert_eq!(c.direction, CrossingDirection::StableToUnstable);
        let tilt = c.line["tilt_deg"];
        assert!((c.coordinate - (0.4 - 0.002 * tilt)).abs() < 1e-14, "{c:?}");
    }
    let text = std::fs::read_to_string(dir.path().join("modes.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "case,tilt_deg,speed_ratio,mode,frequency_hz,frequency_per_rev,damping_per_s,damping_ratio,roundoff"
    );
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(
        rows.len(),
        69 * 2,
        "two modes per successful point, none for the failed one"
    );
    for row in &rows {
        let (tilt, mu): (f64, f64) = (row[1].parse().unwrap(), row[2].parse().unwrap());
        let damping: f64 = row[6].parse().unwrap();
        assert_eq!(row[8], "false", "no synthetic mode is at round-off");
        match row[3].as_str() {
            "flap" => assert!((damping - damping_a(tilt, mu)).abs() <= 1e-16),
            "wing.q1" => assert_eq!(damping, 1.0),
            other => panic!("label {other}"),
        }
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(json["counts"]["failed"], 1);
    assert_eq!(json["sweep_hash"], "h1");
}

const CHILD_DIR: &str = "TILTSWEEP_STORE_KILL_TEST_DIR";

fn kill_grid() -> Grid {
    grid(2, 15, 10)
}

/// Entry point of the child process of the kill test, not a test of its own: the parent starts
/// this test binary with `--ignored --exact store::kill_test_child_entry` and `CHILD_DIR` set,
/// and the child resumes the sweep in that directory at about 2 ms per point until killed.
/// Started any other way it fails, saying so.
#[test]
#[ignore = "the child process of sigkill_mid_run_then_resume_loses_and_duplicates_nothing, which starts it"]
fn kill_test_child_entry() {
    let dir = std::env::var_os(CHILD_DIR).unwrap_or_else(|| {
        panic!("only sigkill_mid_run_then_resume_loses_and_duplicates_nothing runs this, with {CHILD_DIR} set")
    });
    let evaluator = Synthetic {
        delay: Duration::from_millis(2),
        ..Synthetic::default()
    };
    run_into(Path::new(&dir), &kill_grid(), None, 2, &evaluator);
}

fn line_count(path: &Path) -> usize {
    std::fs::read(path).map_or(0, |b| b.split(|&c| c == b'\n').count() - 1)
}

#[test]
fn sigkill_mid_run_then_resume_loses_and_duplicates_nothing() {
    let g = kill_grid();
    let dir = tempfile::tempdir().unwrap();
    let points = dir.path().join(POINTS_FILE);
    let exe = std::env::current_exe().unwrap();
    let mut finished_before: Vec<PointRecord> = Vec::new();
    for round in 0..3 {
        let start_lines = line_count(&points);
        let mut child = Command::new(&exe)
            .args([
                "--ignored",
                "--exact",
                "store::kill_test_child_entry",
                "--test-threads=1",
                "--nocapture",
            ])
            .env(CHILD_DIR, dir.path())
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        // Let it write a few dozen records, then SIGKILL it (Child::kill sends SIGKILL).
        let deadline = Instant::now() + Duration::from_secs(60);
        while line_count(&points) < start_lines + 25 {
            assert!(Instant::now() < deadline, "child made no progress");
            assert!(
                child.try_wait().unwrap().is_none(),
                "child finished before the kill"
            );
            std::thread::sleep(Duration::from_millis(3));
        }
        child.kill().unwrap();
        let status = child.wait().unwrap();
        assert!(!status.success(), "round {round}: killed, not finished");
        let loaded = read_points(&points).unwrap();
        assert_eq!(loaded.duplicates, 0, "round {round}");
        assert!(
            loaded.records.len() < g.len(),
            "round {round}: killed mid-run"
        );
        // Nothing finished before is lost.
        for record in &finished_before {
            assert!(
                loaded.records.contains(record),
                "round {round}: lost {:?}",
                record.index
            );
        }
        finished_before = loaded.records;
    }
    // Resume to the end in this process.
    let evaluator = Synthetic::default();
    let run = run_into(dir.path(), &g, None, 2, &evaluator);
    assert_eq!(run.resumed, finished_before.len());
    assert_eq!(run.resumed + run.evaluated, g.len());
    // Finished points of unfinished segments are replayed (evaluated again to continue the
    // segment, not stored: the duplicate check below); every other finished point is skipped.
    let evaluated = evaluator.evaluated.into_inner().unwrap();
    assert_eq!(evaluated.len(), run.evaluated + run.replayed);
    let loaded = read_points(&points).unwrap();
    assert_eq!(
        (
            loaded.records.len(),
            loaded.duplicates,
            loaded.torn_last_line
        ),
        (g.len(), 0, false)
    );
    assert_eq!(line_count(&points), g.len(), "one line per point");
    for record in &loaded.records {
        check_record(&g, record);
    }
    let _ = std::io::stderr().flush();
    let _ = AtomicBool::new(false);
}
