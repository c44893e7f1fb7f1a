//! `tiltsweep run` killed with SIGKILL and resumed loses no finished point and duplicates none;
//! the resumed results equal an uninterrupted run point for point.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::{BINARY, kill_when, point_key, points_by_key, write_sweep};
use std::path::Path;
use std::process::Command;
use std::time::Duration;

fn sweep_file(dir: &Path) -> std::path::PathBuf {
    write_sweep(
        dir,
        "kill.toml",
        r#"[grid]
tilt_deg = { start = 0, stop = 90, step = 5 }
speed_ratio = { values = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6] }
[[case]]
name = "momentum"
overrides = { "inflow.model" = "momentum" }
[trim]
thrust_over_solidity = 0.08
"#,
    )
}

fn lines(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .map(str::to_string)
        .collect()
}

fn key(line: &str) -> (String, Vec<u64>) {
    point_key(&serde_json::from_str(line).unwrap())
}

#[test]
fn sigkill_then_resume_loses_and_duplicates_nothing() {
    let bin = BINARY;
    let dir = tempfile::tempdir().unwrap();
    let sweep = sweep_file(dir.path());
    let out = dir.path().join("killed");
    let points = out.join("points.jsonl");
    // Kill once some, but not all, of the 114 points are stored.
    kill_when(
        &[&"run", &sweep, &"--out", &out, &"--jobs", &"1"],
        || lines(&points).len() >= 10,
        Duration::from_secs(120),
    );
    let before: Vec<String> = lines(&points)
        .into_iter()
        .filter(|l| serde_json::from_str::<serde_json::Value>(l).is_ok())
        .collect();
    assert!(
        !before.is_empty() && before.len() < 114,
        "killed after {} points",
        before.len()
    );

    let status = Command::new(bin)
        .arg("run")
        .arg(&sweep)
        .arg("--out")
        .arg(&out)
        .arg("--resume")
        .stderr(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    let after = lines(&points);
    assert_eq!(after.len(), 114, "one line per point");
    let mut keys: Vec<_> = after.iter().map(|l| key(l)).collect();
    keys.sort();
    keys.dedup();
    assert_eq!(keys.len(), 114, "no duplicates");
    // Every point finished before the kill is kept byte for byte.
    for line in &before {
        assert!(after.contains(line), "lost a finished point");
    }

    // The same sweep uninterrupted gives the same modes at every point (warm starts may differ
    // in Newton's path, so compare the converged numbers, not the bytes): trim tolerance 1e-9
    // moves the modes by far less than 1e-6.
    let clean = dir.path().join("clean");
    let status = Command::new(bin)
        .arg("run")
        .arg(&sweep)
        .arg("--out")
        .arg(&clean)
        .stderr(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    let a = points_by_key(&points);
    let b = points_by_key(&clean.join("points.jsonl"));
    assert_eq!(a.len(), b.len());
    for (k, va) in &a {
        let ma = va["outcome"]["modes"].as_array().unwrap();
        let mb = b[k]["outcome"]["modes"].as_array().unwrap();
        assert_eq!(ma.len(), mb.len(), "{k:?}");
        for (x, y) in ma.iter().zip(mb) {
            let d =
                (x["damping_per_s"].as_f64().unwrap() - y["damping_per_s"].as_f64().unwrap()).abs();
            let f =
                (x["frequency_hz"].as_f64().unwrap() - y["frequency_hz"].as_f64().unwrap()).abs();
            assert!(d < 1e-6 && f < 1e-6, "{k:?}: {x} vs {y}");
        }
    }
}
