//! `tiltsweep modes` and `point` with `--set KEY=VALUE` overrides and `--wake-bending`: the
//! overrides reach the model, bad ones exit 2 naming the key and the value.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use crate::support::tiltsweep;

#[test]
fn modes_command_applies_overrides_and_refuses_unknown_keys() {
    let run = |args: &[&str]| tiltsweep().args(args).output().unwrap();
    let base = run(&["modes", "--json", "--tilt", "90"]);
    assert!(
        base.status.success(),
        "{}",
        String::from_utf8_lossy(&base.stderr)
    );
    let set = run(&[
        "modes",
        "--json",
        "--set",
        "wing.modes.q1.mass=2500",
        "--set",
        "pylon.mass_kg=500",
    ]);
    assert!(
        set.status.success(),
        "{}",
        String::from_utf8_lossy(&set.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&set.stdout).unwrap();
    assert_eq!(doc["schema"], "tiltsweep.modes.v1");
    let q1 = &doc["wing_generalized_masses"][0];
    assert_eq!(q1["name"], "wing.q1");
    assert_eq!(q1["own"], 2500.0);
    let base_doc: serde_json::Value = serde_json::from_slice(&base.stdout).unwrap();
    let base_pylon = base_doc["wing_generalized_masses"][0]["pylon"]
        .as_f64()
        .unwrap();
    assert!(q1["pylon"].as_f64().unwrap() < base_pylon);
    let bad = run(&["modes", "--set", "wing.modes.q1.mas=3"]);
    assert_eq!(bad.status.code(), Some(2));
    let text = String::from_utf8_lossy(&bad.stderr);
    assert!(
        text.contains("wing.modes.q1.mas") && text.contains("mass"),
        "{text}"
    );
    let bad = run(&["modes", "--set", "pylon.mass_kg=-1"]);
    assert_eq!(bad.status.code(), Some(2));
    let text = String::from_utf8_lossy(&bad.stderr);
    assert!(
        text.contains("pylon.mass_kg") && text.contains("-1"),
        "{text}"
    );
    let bad = run(&["modes", "--set", "pylon.mass_kg"]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn point_takes_overrides_and_a_wake_bending_coefficient() {
    let run = |args: &[&str]| tiltsweep().args(args).output().unwrap();
    let point = [
        "point",
        "--tilt",
        "0",
        "--speed",
        "0.3",
        "--inflow",
        "peters_he",
        "--json",
    ];
    let plain = run(&point);
    assert!(
        plain.status.success(),
        "{}",
        String::from_utf8_lossy(&plain.stderr)
    );
    // Setting a key to the file's own value changes nothing; another value changes the modes.
    let same = run(&[&point[..], &["--set", "rotor.lag_spring_n_m_per_rad=5.7e5"]].concat());
    let modes = |out: &std::process::Output| -> serde_json::Value {
        let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        serde_json::json!([doc["modes"], doc["trim"]])
    };
    assert_eq!(
        modes(&same),
        modes(&plain),
        "--set to the file's value changed the result"
    );
    let stiffer = run(&[&point[..], &["--set", "rotor.lag_spring_n_m_per_rad=9e5"]].concat());
    assert!(stiffer.status.success());
    assert_ne!(modes(&stiffer), modes(&plain));
    let bent = run(&[&point[..], &["--wake-bending", "1.5"]].concat());
    assert!(
        bent.status.success(),
        "{}",
        String::from_utf8_lossy(&bent.stderr)
    );
    assert_ne!(modes(&bent), modes(&plain));
    let bad = run(&[
        "point",
        "--tilt",
        "0",
        "--speed",
        "0.3",
        "--wake-bending",
        "1.5",
    ]);
    assert_eq!(bad.status.code(), Some(2));
    let text = String::from_utf8_lossy(&bad.stderr);
    assert!(
        text.contains("inflow.wake_bending") && text.contains("peters_he"),
        "{text}"
    );
    let bad = run(&[&point[..], &["--wake-bending", "20"]].concat());
    assert_eq!(bad.status.code(), Some(2));
}
