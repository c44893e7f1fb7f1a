//! `tiltsweep fit`: a fit recovers a known answer (targets generated from an aircraft with
//! known wing q1 and q2 generalized masses and pylon pitch inertia, started elsewhere within
//! the bounds); a SIGKILLed fit resumes and ends with the result of an uninterrupted one, for
//! any `--jobs`; the fitted aircraft keeps the input file's comments and marks the fitted keys.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::{BASELINE, BINARY, kill_when};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;
use tiltsweep::fit::FitSpec;
use tiltsweep::fit::target::evaluate_target;

/// The known answer: generalized masses of q1 and q2 (kg) and the pylon's pitch inertia about
/// the pivot (kg m^2), away from the baseline's 4750, 17800 and 16205 where the fits start.
const TRUTH: [f64; 3] = [6200.0, 21000.0, 13000.0];

/// The fit file's text with the three targets' wanted values: the frequencies of wing.q1 and
/// wing.q2 (per rev) and the damping of wing.p (1/s), airplane mode at V/(Omega R) = 0.3,
/// uniform inflow.
fn fit_text(values: [f64; 3], starts: usize, max_iterations: usize) -> String {
    format!(
        r#"aircraft = {BASELINE:?}
overrides = {{ "inflow.model" = "uniform" }}

[trim]
thrust_over_solidity = 0.08

[fit]
starts = {starts}
max_iterations = {max_iterations}
objective_tolerance = 1e-12

[[vary]]
key = "wing.modes.q1.mass"
min = 2000.0
max = 12000.0
scale = "log"

[[vary]]
key = "wing.modes.q2.mass"
min = 8000.0
max = 40000.0
scale = "log"

[[vary]]
key = "pylon.pitch_inertia_kg_m2"
min = 8000.0
max = 30000.0

[[target]]
name = "q1 frequency"
kind = "frequency_per_rev"
mode = "wing.q1"
tilt_deg = 90
speed_ratio = 0.3
value = {:?}
tolerance = 1e-3

[[target]]
name = "q2 frequency"
kind = "frequency_per_rev"
mode = "wing.q2"
tilt_deg = 90
speed_ratio = 0.3
value = {:?}
tolerance = 1e-3

[[target]]
name = "p damping"
kind = "damping_per_s"
mode = "wing.p"
tilt_deg = 90
speed_ratio = 0.3
value = {:?}
tolerance = 1e-2
"#,
        values[0], values[1], values[2]
    )
}

/// The targets' values measured on the aircraft with the fitted keys at `truth`, through the
/// same evaluation the fit uses.
fn measured_at(truth: [f64; 3]) -> [f64; 3] {
    let spec = FitSpec::parse(&fit_text([0.0; 3], 1, 1), "probe.toml", Path::new("")).unwrap();
    let values: Vec<f64> = spec
        .targets
        .iter()
        .map(|t| {
            let o = evaluate_target(t, &spec.keys, &truth, 1e4);
            assert!(o.failure.is_none(), "{}: {:?}", t.name, o.failure);
            o.value.unwrap()
        })
        .collect();
    [values[0], values[1], values[2]]
}

fn run_fit(fit: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(BINARY)
        .arg("fit")
        .arg(fit)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn fitted_values(fit_json: &serde_json::Value) -> Vec<f64> {
    fit_json["keys"]
        .as_array()
        .unwrap()
        .iter()
        .map(|k| k["fitted"].as_f64().unwrap())
        .collect()
}

#[test]
fn a_fit_recovers_known_masses_and_pylon_inertia() {
    let dir = tempfile::tempdir().unwrap();
    let wanted = measured_at(TRUTH);
    let fit = dir.path().join("known.toml");
    std::fs::write(&fit, fit_text(wanted, 1, 400)).unwrap();
    let out = dir.path().join("out");
    let result = run_fit(&fit, &out, &["--jobs", "2"]);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let json = read_json(&out.join("fit.json"));
    for (x, truth) in fitted_values(&json).iter().zip(TRUTH) {
        let relative = (x - truth).abs() / truth;
        assert!(relative < 1e-3, "fitted {x}, truth {truth}: {json}");
    }
    // Every target met, the table on stdout says so.
    let stdout = String::from_utf8_lossy(&result.stdout);
    for t in json["targets"].as_array().unwrap() {
        assert_eq!(t["met"], serde_json::Value::Bool(true), "{t}");
    }
    assert!(
        stdout.contains("q1 frequency") && stdout.contains("yes"),
        "{stdout}"
    );

    // The fitted aircraft: the baseline's comments kept, each fitted key marked with its bound,
    // and it reads back with the fitted values exactly.
    let fitted_text = std::fs::read_to_string(out.join("aircraft_fitted.toml")).unwrap();
    assert!(
        fitted_text.contains("# Table 1 (I_b); uniform blade mass outboard of the lag hinge"),
        "{fitted_text}"
    );
    assert!(
        fitted_text.contains("# FITTED (bound 2000..12000, log scale); was 4750.0"),
        "{fitted_text}"
    );
    assert!(
        fitted_text.contains("# FITTED (bound 8000..30000); was 16205.0"),
        "{fitted_text}"
    );
    let fitted: toml::Value = toml::from_str(&fitted_text).unwrap();
    let back = [
        fitted["wing"]["modes"][0]["mass"].as_float().unwrap(),
        fitted["wing"]["modes"][1]["mass"].as_float().unwrap(),
        fitted["pylon"]["pitch_inertia_kg_m2"].as_float().unwrap(),
    ];
    assert_eq!(back.to_vec(), fitted_values(&json));
    assert_eq!(fitted["inflow"]["model"].as_str(), Some("uniform"));
    // The convergence chart and one sweep file per target, which `check` accepts.
    assert!(
        std::fs::read_to_string(out.join("convergence.svg"))
            .unwrap()
            .contains("<svg")
    );
    for i in 0..3 {
        let sweep = out.join("sweeps").join(format!("target-{i}.toml"));
        let check = Command::new(BINARY)
            .arg("check")
            .arg(&sweep)
            .output()
            .unwrap();
        assert!(
            check.status.success(),
            "{}: {}",
            sweep.display(),
            String::from_utf8_lossy(&check.stderr)
        );
    }
}

fn log_lines(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .map(str::to_string)
        .collect()
}

/// The logged evaluations as (start, evaluation, value bits), sorted.
fn evaluation_keys(path: &Path) -> Vec<(u64, u64, Vec<u64>)> {
    let mut keys: Vec<_> = log_lines(path)
        .iter()
        .skip(1)
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            (
                v["start"].as_u64().unwrap(),
                v["evaluation"].as_u64().unwrap(),
                v["values"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap().to_bits())
                    .collect(),
            )
        })
        .collect();
    keys.sort();
    keys
}

#[test]
fn a_killed_fit_resumes_to_the_uninterrupted_result_for_any_jobs() {
    let dir = tempfile::tempdir().unwrap();
    let wanted = measured_at(TRUTH);
    let fit = dir.path().join("kill.toml");
    std::fs::write(&fit, fit_text(wanted, 2, 40)).unwrap();

    let clean = dir.path().join("clean");
    let result = run_fit(&fit, &clean, &["--jobs", "2"]);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );

    let killed: PathBuf = dir.path().join("killed");
    let log = killed.join("evaluations.jsonl");
    kill_when(
        &[&"fit", &fit, &"--out", &killed, &"--jobs", &"1"],
        || log_lines(&log).len() >= 15,
        Duration::from_secs(300),
    );
    let before = log_lines(&log).len();
    let total = log_lines(&clean.join("evaluations.jsonl")).len();
    assert!(
        before >= 15 && before < total,
        "killed after {before} of {total} log lines"
    );
    assert!(!killed.join("fit.json").exists(), "killed before the end");
    // A record cut short by the kill (made certain here): dropped on resume.
    let mut text = std::fs::read_to_string(&log).unwrap();
    if !text.ends_with('\n') {
        text.push('\n');
    }
    text.push_str("{\"start\":1,\"evaluation\":999,\"values\":[12");
    std::fs::write(&log, text).unwrap();

    // Without --resume the directory is refused; with it the fit continues.
    let refused = run_fit(&fit, &killed, &[]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--resume"));
    let resumed = run_fit(&fit, &killed, &["--resume", "--jobs", "2"]);
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    assert!(
        String::from_utf8_lossy(&resumed.stderr).contains("replayed"),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    // The same result, number for number, and the same evaluations, each logged once.
    assert_eq!(
        read_json(&killed.join("fit.json")),
        read_json(&clean.join("fit.json"))
    );
    assert_eq!(
        evaluation_keys(&log),
        evaluation_keys(&clean.join("evaluations.jsonl"))
    );

    // Resuming a finished fit replays everything and computes nothing.
    let again = run_fit(&fit, &killed, &["--resume"]);
    assert!(again.status.success());
    assert!(
        String::from_utf8_lossy(&again.stderr).contains("(0 computed"),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    // A changed fit file does not resume another fit's log.
    std::fs::write(&fit, fit_text(wanted, 2, 41)).unwrap();
    let other = run_fit(&fit, &killed, &["--resume"]);
    assert_eq!(other.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&other.stderr).contains("belongs to another fit"),
        "{}",
        String::from_utf8_lossy(&other.stderr)
    );
}
