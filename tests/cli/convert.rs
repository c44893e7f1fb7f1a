//! `tiltsweep convert`: outputs, their content, and input errors.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::tiltsweep;

/// A short conversion (hold 0.2 s, the paper's 18 deg/s to 27 deg, hold to 2 s) writes JSON,
/// one CSV per inflow model and the charts; the tilt follows the schedule.
#[test]
fn convert_writes_histories_and_charts() {
    let dir = tempfile::tempdir().unwrap();
    tiltsweep()
        .args([
            "convert",
            "--speed",
            "0.3",
            "--start-time",
            "0.2",
            "--rate",
            "18",
            "--end-deg",
            "27",
            "--duration",
            "2.0",
        ])
        .arg("--out")
        .arg(dir.path())
        .assert()
        .success();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("convert.json")).unwrap())
            .unwrap();
    assert_eq!(json["schema"], "tiltsweep.convert.v1");
    let cases = json["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    for case in cases {
        let samples = case["samples"].as_array().unwrap();
        let last = samples.last().unwrap();
        assert!((last["tilt_deg"].as_f64().unwrap() - 27.0).abs() < 1e-9);
        assert_eq!(samples[0]["tilt_deg"].as_f64().unwrap(), 0.0);
        // 0.3 s after reaching 27 deg at t = 1.7 s.
        assert!((last["time_s"].as_f64().unwrap() - 2.0).abs() < 0.01);
        let mid = samples
            .iter()
            .find(|s| s["time_s"].as_f64().unwrap() >= 0.95)
            .unwrap();
        let expected = 18.0 * (mid["time_s"].as_f64().unwrap() - 0.2);
        assert!((mid["tilt_deg"].as_f64().unwrap() - expected).abs() < 1e-9);
    }
    for stem in [
        "collective",
        "theta_1s",
        "theta_1c",
        "beta_1c",
        "beta_1s",
        "inflow",
    ] {
        let svg = std::fs::read_to_string(dir.path().join(format!("convert_{stem}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") || svg.contains("<svg"));
    }
    let csv_count = std::fs::read_dir(dir.path())
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "csv")
        })
        .count();
    assert_eq!(csv_count, 2);
}

/// An unknown inflow model is an input error (exit code 2) naming the option and value.
#[test]
fn convert_rejects_an_unknown_inflow_model() {
    let out = tiltsweep()
        .args(["convert", "--speed", "0.3", "--inflow", "uniform,vortex"])
        .assert()
        .code(2);
    let stderr = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(
        stderr.contains("--inflow") && stderr.contains("vortex"),
        "{stderr}"
    );
}
