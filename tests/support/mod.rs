//! Helpers shared by the test binaries: tests/<layer>/main.rs includes this module with
//! `#[path = "../support/mod.rs"] mod support;`, and each binary uses only a part of it.
//!
//! - here: the built binary, the shipped aircraft files, sweep files on the baseline aircraft
//!   and the keys of stored points;
//! - [`linear`]: eigenvalues of state matrices, fixed-step monodromy matrices and the model's
//!   linearization at rest;
//! - [`rotor`]: the isolated test rotor (three blades on a rigid hub) as aircraft TOML;
//! - [`vacuum`]: the aircraft of the wing-mode tests in vacuum (a modal wing, no air loads);
//! - [`beam`]: a uniform cantilever beam wing;
//! - [`inflow`]: the steady Peters-He inflow of given loads;
//! - [`synthetic`]: a point evaluator with closed-form answers for the sweep engine and store;
//! - [`fuzz`]: mutations of input files and a hang watchdog for the proptest fuzz properties.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

pub mod beam;
pub mod fuzz;
pub mod inflow;
pub mod linear;
pub mod rotor;
pub mod synthetic;
pub mod vacuum;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Output;

use tiltsweep::model::aircraft::AircraftSpec;

/// The `tiltsweep` binary cargo built for these tests.
pub const BINARY: &str = env!("CARGO_BIN_EXE_tiltsweep");

/// The shipped baseline aircraft (modal wing), by absolute path.
pub const BASELINE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/aircraft/baseline.toml");

/// The shipped baseline aircraft with the finite-element beam wing, by absolute path.
pub const BASELINE_BEAM: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/aircraft/baseline_beam.toml"
);

/// The coordinate groups that name the baseline aircraft's rotor and wing modes: collective
/// and whirling cyclic flap and lag, and the three wing modes.
pub const BASELINE_MODE_GROUPS: [&str; 9] = [
    "beta_0",
    "beta_1reg",
    "beta_1prog",
    "xi_0",
    "xi_1reg",
    "xi_1prog",
    "wing.q1",
    "wing.q2",
    "wing.p",
];

/// The repository's `assets/` directory.
pub fn assets_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets")
}

/// The built binary as an `assert_cmd` command.
pub fn tiltsweep() -> assert_cmd::Command {
    assert_cmd::Command::new(BINARY)
}

/// Starts `tiltsweep ARGS` (its output thrown away), waits until `ready()` holds or `limit`
/// has passed, then kills it (SIGKILL on Unix: no handler runs) and reaps it: a run cut off
/// part-way, as a crash or a scheduler's kill would.
pub fn kill_when(
    args: &[&dyn AsRef<std::ffi::OsStr>],
    ready: impl Fn() -> bool,
    limit: std::time::Duration,
) {
    let mut child = std::process::Command::new(BINARY)
        .args(args.iter().map(AsRef::<std::ffi::OsStr>::as_ref))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("start tiltsweep");
    let start = std::time::Instant::now();
    while !ready() && start.elapsed() < limit {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().expect("kill tiltsweep");
    child.wait().expect("reap tiltsweep");
}

/// Asserts that a command succeeded, showing its standard error if not.
pub fn assert_success(out: &Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// An aircraft file and the directory its relative paths start from.
pub fn load_aircraft(path: &str) -> (AircraftSpec, PathBuf) {
    AircraftSpec::load(Path::new(path)).unwrap()
}

/// The baseline aircraft and its directory.
pub fn load_baseline() -> (AircraftSpec, PathBuf) {
    load_aircraft(BASELINE)
}

/// The baseline aircraft's TOML text.
pub fn baseline_text() -> String {
    std::fs::read_to_string(BASELINE).unwrap()
}

/// Writes the baseline aircraft with `from` replaced by `to` (which must occur) to
/// `dir/file_name`.
pub fn write_baseline_with(dir: &Path, file_name: &str, from: &str, to: &str) -> PathBuf {
    let text = baseline_text();
    assert!(text.contains(from), "the baseline has no {from:?}");
    let path = dir.join(file_name);
    std::fs::write(&path, text.replace(from, to)).unwrap();
    path
}

/// A sweep file's text: `aircraft = <the baseline>` followed by `body` (grid, cases, trim...).
pub fn sweep_on_baseline(body: &str) -> String {
    format!("aircraft = {BASELINE:?}\n{body}")
}

/// Writes [`sweep_on_baseline`] to `dir/file_name`.
pub fn write_sweep(dir: &Path, file_name: &str, body: &str) -> PathBuf {
    let path = dir.join(file_name);
    std::fs::write(&path, sweep_on_baseline(body)).unwrap();
    path
}

/// A stored point's identity: its case and grid index.
pub type PointKey = (String, Vec<u64>);

/// The case and grid index of one `points.jsonl` record.
pub fn point_key(record: &serde_json::Value) -> PointKey {
    let index = record["index"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i.as_u64().unwrap())
        .collect();
    (record["case"].as_str().unwrap().to_string(), index)
}

/// The records of a `points.jsonl` file by their keys; each key must occur once.
pub fn points_by_key(path: &Path) -> BTreeMap<PointKey, serde_json::Value> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut by_key = BTreeMap::new();
    for line in text.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        let key = point_key(&v);
        assert!(by_key.insert(key.clone(), v).is_none(), "{key:?} twice");
    }
    by_key
}
