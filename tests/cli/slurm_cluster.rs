//! A real single-node Slurm cluster on localhost (`sweeps/slurm/local-cluster.sh`: Debian's
//! slurmctld, slurmd and munge started by hand, config from `slurmd -C`) runs a small sweep as a
//! 4-task job array plus the dependent merge job (`sweeps/slurm/submit.sh`). Checks that
//! - the merged result equals a single-machine run point for point, and array task K ran
//!   shard K/4 (`--shard slurm`);
//! - a failing array task makes the merge job be cancelled (`DependencyNeverSatisfied`), not
//!   wait forever; `tiltsweep merge` of the surviving shards names the shard to rerun; rerunning
//!   that one shard as a one-task array (`TILTSWEEP_SHARDS=4`) and merging again completes the
//!   same result.
//!
//! The daemons are stopped by their pid files when the test ends (also when it fails). Skipped,
//! with the reason printed, where Slurm is not installed (`.ci/run` installs it) or the test does
//! not run as root.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::{BINARY, PointKey as Key, points_by_key, write_sweep};
use std::collections::BTreeMap;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// Slurm's tools the test needs.
const TOOLS: [&str; 8] = [
    "munged",
    "mungekey",
    "slurmctld",
    "slurmd",
    "sbatch",
    "scontrol",
    "sinfo",
    "realpath",
];

/// How long a job may take to reach a final state: the jobs run in well under a second each,
/// and slurmctld evaluates dependencies every few seconds.
const JOB_TIMEOUT: Duration = Duration::from_secs(120);

fn skip_reason() -> Option<String> {
    let missing: Vec<&str> = TOOLS
        .iter()
        .copied()
        .filter(|tool| {
            // The daemons live in /usr/sbin, which a non-login PATH may lack;
            // local-cluster.sh adds it too.
            !Command::new("sh")
                .args([
                    "-c",
                    &format!("PATH=\"$PATH:/usr/sbin:/sbin\" command -v {tool}"),
                ])
                .output()
                .is_ok_and(|o| o.status.success())
        })
        .collect();
    if !missing.is_empty() {
        return Some(format!(
            "not installed: {} (apt-get install slurmctld slurmd slurm-client munge)",
            missing.join(", ")
        ));
    }
    let uid = Command::new("id").arg("-u").output().ok()?;
    if String::from_utf8_lossy(&uid.stdout).trim() != "0" {
        return Some("the single-node cluster's daemons need root".into());
    }
    None
}

/// Two distinct free TCP ports on this machine (held together while chosen, then released).
fn free_ports() -> (u16, u16) {
    let bind = || std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let (a, b) = (bind(), bind());
    (
        a.local_addr().unwrap().port(),
        b.local_addr().unwrap().port(),
    )
}

/// The running cluster; stops its daemons by their pid files when dropped.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
}

impl Cluster {
    fn start(dir: &Path) -> Self {
        let cluster = Self {
            dir: dir.to_path_buf(),
            conf: dir.join("slurm.conf"),
        };
        let (slurmctld_port, slurmd_port) = free_ports();
        let out = Command::new("bash")
            .arg("sweeps/slurm/local-cluster.sh")
            .arg("start")
            .arg(dir)
            .env("TILTSWEEP_SLURMCTLD_PORT", slurmctld_port.to_string())
            .env("TILTSWEEP_SLURMD_PORT", slurmd_port.to_string())
            .output()
            .unwrap();
        assert!(out.status.success(), "cluster start: {}", text(&out));
        cluster
    }

    /// A Slurm client command pointed at this cluster.
    fn client(&self, program: &str) -> Command {
        let mut command = Command::new(program);
        command.env("SLURM_CONF", &self.conf);
        command
    }

    /// `scontrol show job ID -o`: one line per job (per task for an array).
    fn show_job(&self, id: &str) -> String {
        let out = self
            .client("scontrol")
            .args(["show", "job", "-o", id])
            .output()
            .unwrap();
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// Waits for job `id` to reach a final state; returns its `scontrol` line.
    fn wait_final(&self, id: &str) -> String {
        let start = Instant::now();
        loop {
            let line = self.show_job(id);
            let state = field(&line, "JobState").unwrap_or_default();
            if !state.is_empty()
                && !matches!(
                    state.as_str(),
                    "PENDING" | "RUNNING" | "CONFIGURING" | "COMPLETING"
                )
            {
                return line;
            }
            assert!(
                start.elapsed() < JOB_TIMEOUT,
                "job {id} still {state} after {JOB_TIMEOUT:?}: {line}\n{}",
                self.logs()
            );
            std::thread::sleep(Duration::from_millis(200));
        }
    }

    fn logs(&self) -> String {
        let mut all = String::new();
        for name in ["slurmctld.log", "slurmd.log"] {
            let log = std::fs::read_to_string(self.dir.join("log").join(name)).unwrap_or_default();
            let tail: Vec<&str> = log.lines().rev().take(15).collect();
            all += "--- ";
            all += name;
            all.push('\n');
            for line in tail.iter().rev() {
                all += line;
                all.push('\n');
            }
        }
        all
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let stopped = Command::new("bash")
            .arg("sweeps/slurm/local-cluster.sh")
            .arg("stop")
            .arg(&self.dir)
            .status();
        if !stopped.is_ok_and(|s| s.success()) {
            eprintln!("could not stop the test cluster in {}", self.dir.display());
        }
    }
}

fn text(out: &Output) -> String {
    format!(
        "{}\nstdout: {}\nstderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// `KEY=value` from a `scontrol -o` line (the first occurrence).
fn field(line: &str, key: &str) -> Option<String> {
    line.split_whitespace()
        .find_map(|kv| kv.strip_prefix(&format!("{key}=")).map(str::to_string))
}

fn sweep_file(dir: &Path) -> PathBuf {
    // 7 tilts x 2 speeds x 2 cases = 28 points on 4 lines of 7: one line per shard.
    write_sweep(
        dir,
        "cluster.toml",
        r#"[grid]
tilt_deg = { start = 0, stop = 90, step = 15 }
speed_ratio = { values = [0.2, 0.4] }
[[case]]
name = "momentum"
overrides = { "inflow.model" = "momentum" }
[[case]]
name = "uniform"
overrides = { "inflow.model" = "uniform" }
[trim]
thrust_over_solidity = 0.08
"#,
    )
}

fn points(dir: &Path) -> BTreeMap<Key, serde_json::Value> {
    points_by_key(&dir.join("points.jsonl"))
}

fn number(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap()
}

/// Point for point: same points, outcomes, coordinates, trim and modes. A shard's first point on
/// a line starts cold where the single run may have warm started it from the previous line, so
/// Newton's path (iteration count, last digits) may differ; both converge far below the trim
/// tolerance (1e-9), which moves trim and modes by much less than the 1e-6 allowed here.
fn assert_same_points(
    merged: &BTreeMap<Key, serde_json::Value>,
    single: &BTreeMap<Key, serde_json::Value>,
) {
    assert_eq!(
        merged.keys().collect::<Vec<_>>(),
        single.keys().collect::<Vec<_>>()
    );
    for (key, m) in merged {
        let s = &single[key];
        assert_eq!(m["sweep_hash"], s["sweep_hash"], "{key:?}");
        assert_eq!(m["coords"], s["coords"], "{key:?}");
        let (mo, so) = (&m["outcome"], &s["outcome"]);
        assert_eq!(mo["status"], so["status"], "{key:?}");
        if mo["status"] != "ok" {
            assert_eq!(mo["stage"], so["stage"], "{key:?}");
            continue;
        }
        for name in [
            "collective_deg",
            "cyclic_cos_deg",
            "cyclic_sin_deg",
            "thrust_coefficient",
            "coning_deg",
            "inflow_mean",
        ] {
            let (a, b) = (number(&mo["trim"][name]), number(&so["trim"][name]));
            assert!((a - b).abs() < 1e-6, "{key:?} trim {name}: {a} vs {b}");
        }
        let (ma, sa) = (
            mo["modes"].as_array().unwrap(),
            so["modes"].as_array().unwrap(),
        );
        assert_eq!(ma.len(), sa.len(), "{key:?}");
        for (x, y) in ma.iter().zip(sa) {
            assert_eq!(x["label"], y["label"], "{key:?}");
            for name in ["frequency_hz", "damping_per_s"] {
                let (a, b) = (number(&x[name]), number(&y[name]));
                assert!((a - b).abs() < 1e-6, "{key:?} {name}: {x} vs {y}");
            }
        }
    }
}

/// Runs `submit.sh SWEEP RESULTS 4`; returns the array and merge job ids.
fn submit(cluster: &Cluster, bin: &Path, sweep: &Path, results: &Path) -> (String, String) {
    let out = cluster
        .client("bash")
        .arg("sweeps/slurm/submit.sh")
        .arg(sweep)
        .arg(results)
        .arg("4")
        .env("TILTSWEEP", bin)
        .output()
        .unwrap();
    assert!(out.status.success(), "submit: {}", text(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let words: Vec<&str> = stdout.split_whitespace().collect();
    match words.as_slice() {
        ["array", array, "merge", merge] => ((*array).to_string(), (*merge).to_string()),
        _ => panic!("unexpected submit output: {stdout}"),
    }
}

#[test]
fn slurm_array_and_merge_equal_a_single_machine_run() {
    if let Some(reason) = skip_reason() {
        // Where CI installed Slurm (it sets TILTSWEEP_REQUIRE_SLURM), a skip is a failure.
        assert!(
            std::env::var_os("TILTSWEEP_REQUIRE_SLURM").is_none(),
            "Slurm was installed but its test would be skipped: {reason}"
        );
        // Written to the process's standard error, not through `eprintln!`, which the test
        // harness captures: `cargo test` shows this line, and `.ci/run` counts it.
        let _ = std::io::Write::write_fmt(
            &mut std::io::stderr(),
            format_args!("SKIPPED slurm_array_and_merge_equal_a_single_machine_run: {reason}\n"),
        );
        return;
    }
    let bin = PathBuf::from(BINARY);
    let tmp = tempfile::Builder::new()
        .prefix("tiltsweep-slurm-")
        .tempdir()
        .unwrap();
    // The jobs run as root, but munged wants its socket's directories open to everyone.
    std::fs::set_permissions(tmp.path(), std::fs::Permissions::from_mode(0o755)).unwrap();
    let sweep = sweep_file(tmp.path());

    let single = tmp.path().join("single");
    let out = Command::new(&bin)
        .arg("run")
        .arg(&sweep)
        .arg("--out")
        .arg(&single)
        .args(["--jobs", "1"])
        .output()
        .unwrap();
    assert!(out.status.success(), "single run: {}", text(&out));
    let single_points = points(&single);
    assert_eq!(single_points.len(), 28);

    let cluster = Cluster::start(&tmp.path().join("cluster"));

    // 0. submit.sh refuses more array tasks than the cluster's MaxArraySize (Slurm's default
    //    1001 here: indices 0..=1000) before submitting anything.
    let out = cluster
        .client("bash")
        .arg("sweeps/slurm/submit.sh")
        .arg(&sweep)
        .arg(tmp.path().join("too-many"))
        .arg("1002")
        .env("TILTSWEEP", &bin)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("exceed this cluster's MaxArraySize = 1001"),
        "{}",
        text(&out)
    );

    // 1. The whole array, then the merge.
    let results = tmp.path().join("results");
    let (array, merge) = submit(&cluster, &bin, &sweep, &results);
    let merge_line = cluster.wait_final(&merge);
    assert_eq!(
        field(&merge_line, "JobState").as_deref(),
        Some("COMPLETED"),
        "merge job: {merge_line}\n{}",
        std::fs::read_to_string(results.join("logs/merge.out")).unwrap_or_default()
    );
    let tasks = cluster.show_job(&array);
    assert_eq!(
        tasks.matches("JobState=COMPLETED").count(),
        4,
        "array: {tasks}"
    );
    for k in 0..4 {
        let identity: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(results.join(format!("task-{k}/sweep.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(
            identity["shard"],
            serde_json::json!({ "index": k, "count": 4 }),
            "array task {k}"
        );
        assert_eq!(points(&results.join(format!("task-{k}"))).len(), 7);
    }
    assert_same_points(&points(&results.join("merged")), &single_points);

    // 2. Task 2 fails (its directory holds the unsharded run's identity, which `run` refuses):
    //    the merge job is cancelled because its dependency can never be satisfied.
    let failing = tmp.path().join("failing");
    std::fs::create_dir_all(failing.join("task-2")).unwrap();
    std::fs::copy(single.join("sweep.json"), failing.join("task-2/sweep.json")).unwrap();
    let (array, merge) = submit(&cluster, &bin, &sweep, &failing);
    let merge_line = cluster.wait_final(&merge);
    assert_eq!(
        field(&merge_line, "JobState").as_deref(),
        Some("CANCELLED"),
        "{merge_line}"
    );
    assert_eq!(
        field(&merge_line, "Reason").as_deref(),
        Some("DependencyNeverSatisfied"),
        "{merge_line}"
    );
    assert!(!failing.join("merged").exists());
    let tasks = cluster.show_job(&array);
    let task2 = tasks
        .lines()
        .find(|l| field(l, "ArrayTaskId").as_deref() == Some("2"))
        .unwrap_or_else(|| panic!("no task 2 in {tasks}"));
    assert_eq!(
        field(task2, "JobState").as_deref(),
        Some("FAILED"),
        "{task2}"
    );
    let log = std::fs::read_to_string(failing.join("logs/task-2.out")).unwrap();
    assert!(log.contains("holds shard all, not 2/4"), "{log}");

    // The surviving shards merged by hand: incomplete, and shard 2 is the one to rerun.
    let out = Command::new(&bin)
        .arg("merge")
        .arg(failing.join("task-0"))
        .arg(failing.join("task-1"))
        .arg(failing.join("task-3"))
        .arg("--out")
        .arg(tmp.path().join("partial"))
        .output()
        .unwrap();
    assert!(!out.status.success(), "{}", text(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("7 points missing") && stderr.contains("rerun --shard 2/4"),
        "{stderr}"
    );

    // 3. Rerun shard 2 alone (a one-task array told the shard count) and merge again.
    std::fs::remove_dir_all(failing.join("task-2")).unwrap();
    let out = cluster
        .client("sbatch")
        .args(["--parsable", "--array=2", "--export=ALL"])
        .arg(format!(
            "--output={}",
            failing.join("logs/rerun-%a.out").display()
        ))
        .arg("sweeps/slurm/array.sbatch")
        .arg(&sweep)
        .arg(&failing)
        .env("TILTSWEEP", &bin)
        .env("TILTSWEEP_SHARDS", "4")
        .output()
        .unwrap();
    assert!(out.status.success(), "rerun: {}", text(&out));
    let rerun = String::from_utf8_lossy(&out.stdout).trim().to_string();
    let out = cluster
        .client("sbatch")
        .args(["--parsable", "--export=ALL", "--kill-on-invalid-dep=yes"])
        .arg(format!("--dependency=afterok:{rerun}"))
        .arg(format!(
            "--output={}",
            failing.join("logs/merge-again.out").display()
        ))
        .arg("sweeps/slurm/merge.sbatch")
        .arg(&failing)
        .env("TILTSWEEP", &bin)
        .output()
        .unwrap();
    assert!(out.status.success(), "merge again: {}", text(&out));
    let merge = String::from_utf8_lossy(&out.stdout).trim().to_string();
    let merge_line = cluster.wait_final(&merge);
    assert_eq!(
        field(&merge_line, "JobState").as_deref(),
        Some("COMPLETED"),
        "{merge_line}\n{}",
        std::fs::read_to_string(failing.join("logs/merge-again.out")).unwrap_or_default()
    );
    assert_same_points(&points(&failing.join("merged")), &single_points);
    drop(cluster);
}
