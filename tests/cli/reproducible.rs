//! Reproducible runs: `points.jsonl` holds the same records bit for bit (timings aside) for
//! `--jobs 1`, `2` and `4`, for a run killed with SIGKILL and resumed, and for four shards
//! merged against a single run, on a grid (the real model) that contains failed points.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use crate::support::{self, PointKey};

/// 19 tilts x 3 speeds: lines run along tilt (19 points, three continuation segments) and the
/// thrust target spikes near 60 deg, where the trim fails, in the middle of a segment.
fn sweep_file(dir: &Path) -> PathBuf {
    support::write_sweep(
        dir,
        "repro.toml",
        r#"[grid]
tilt_deg = { start = 0, stop = 90, step = 5 }
speed_ratio = { values = [0.2, 0.35, 0.5] }
[[case]]
name = "momentum"
overrides = { "inflow.model" = "momentum" }
[trim]
thrust_over_solidity = { tilt_deg = [0, 50, 60, 70, 90], values = [0.08, 0.08, 3.0, 0.08, 0.08] }
"#,
    )
}

const POINTS: usize = 57;

fn bin() -> PathBuf {
    PathBuf::from(support::BINARY)
}

fn run(sweep: &Path, out: &Path, extra: &[&str]) {
    let status = Command::new(bin())
        .arg("run")
        .arg(sweep)
        .arg("--out")
        .arg(out)
        .args(extra)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(status.success(), "run {extra:?}");
}

/// The records of a results directory by (case, index), each re-serialized without its
/// timings (the only part of a record that may differ between runs).
fn records(dir: &Path) -> BTreeMap<PointKey, String> {
    support::points_by_key(&dir.join("points.jsonl"))
        .into_iter()
        .map(|(key, mut v)| {
            if let Some(o) = v["outcome"].as_object_mut() {
                o.remove("timings_s");
            }
            (key, serde_json::to_string(&v).unwrap())
        })
        .collect()
}

fn failed(records: &BTreeMap<PointKey, String>) -> usize {
    records
        .values()
        .filter(|r| r.contains("\"reason\""))
        .count()
}

/// Number of points whose records differ.
/// What is derived from the records and must follow them bit for bit: `modes.csv` (branch
/// names, round-off flags) and the tracking and boundaries of `summary.json`.
fn derived(dir: &Path) -> (String, String) {
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    (
        std::fs::read_to_string(dir.join("modes.csv")).unwrap(),
        serde_json::to_string(&(&summary["tracking"], &summary["boundaries"])).unwrap(),
    )
}

fn differing(a: &BTreeMap<PointKey, String>, b: &BTreeMap<PointKey, String>) -> usize {
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "same points"
    );
    a.iter().filter(|(k, v)| b[*k] != **v).count()
}

#[test]
fn thread_count_kill_resume_and_shards_leave_every_record_bit_identical() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = sweep_file(dir.path());

    let reference_dir = dir.path().join("jobs1");
    run(&sweep, &reference_dir, &["--jobs", "1"]);
    let reference = records(&reference_dir);
    assert_eq!(reference.len(), POINTS);
    let failures = failed(&reference);
    assert!(
        failures > 0 && failures < POINTS / 2,
        "the grid must hold some failed points: {failures}"
    );

    for jobs in ["2", "4"] {
        let out = dir.path().join(format!("jobs{jobs}"));
        run(&sweep, &out, &["--jobs", jobs]);
        assert_eq!(
            differing(&reference, &records(&out)),
            0,
            "--jobs {jobs} vs --jobs 1"
        );
        assert!(
            derived(&out) == derived(&reference_dir),
            "names or boundaries: --jobs {jobs} vs --jobs 1"
        );
    }

    // Four shards, two threads each, merged.
    let mut shard_dirs = Vec::new();
    for k in 0..4 {
        let out = dir.path().join(format!("shard{k}"));
        run(&sweep, &out, &["--jobs", "2", "--shard", &format!("{k}/4")]);
        shard_dirs.push(out);
    }
    let merged = dir.path().join("merged");
    let status = Command::new(bin())
        .arg("merge")
        .arg("--out")
        .arg(&merged)
        .args(&shard_dirs)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    assert_eq!(
        differing(&reference, &records(&merged)),
        0,
        "4 shards merged"
    );
    assert!(
        derived(&merged) == derived(&reference_dir),
        "names or boundaries: 4 shards merged"
    );

    // Killed (SIGKILL) part-way through a segment, then resumed with another thread count.
    let killed = dir.path().join("killed");
    let points = killed.join("points.jsonl");
    let complete_lines = || {
        std::fs::read_to_string(&points)
            .unwrap_or_default()
            .lines()
            .filter(|l| serde_json::from_str::<serde_json::Value>(l).is_ok())
            .count()
    };
    support::kill_when(
        &[&"run", &sweep, &"--out", &killed, &"--jobs", &"1"],
        || complete_lines() >= 4,
        Duration::from_secs(120),
    );
    let stored = complete_lines();
    assert!(
        (4..POINTS).contains(&stored),
        "killed after {stored} points"
    );
    run(&sweep, &killed, &["--jobs", "2", "--resume"]);
    assert_eq!(
        differing(&reference, &records(&killed)),
        0,
        "killed and resumed"
    );
    assert!(
        derived(&killed) == derived(&reference_dir),
        "names or boundaries: killed and resumed"
    );
}
