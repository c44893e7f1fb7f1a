//! Wing modes given by target through the binary: `check` and `modes` print the resolved
//! values, an infeasible target exits 2 naming the file, the key, the target and the reachable
//! range, `modes --rotor locked` gives the non-rotating set, and `run --set` (over a sweep whose
//! parameter axis is a target key) is part of the run's identity.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use crate::support::{assert_success, baseline_text, tiltsweep};
use std::path::Path;

/// The baseline with q1 and q2 given by frequency and damping ratio at 90 deg.
fn targets_text() -> String {
    baseline_text()
        .replace("mass = 4750.0", "frequency_per_rev = 0.425")
        .replace("damping = 9030.0", "damping_ratio = 0.01")
        .replace("mass = 17800.0", "frequency_per_rev = 0.382")
        .replace("damping = 27300.0", "damping_ratio = 0.01")
        .replace(
            "pitch_inertia_kg_m2 = 16205.0",
            "pitch_inertia_kg_m2 = 741.0",
        )
        .replace("roll_inertia_kg_m2 = 16205.0", "roll_inertia_kg_m2 = 741.0")
}

fn write_targets(dir: &Path) -> String {
    let path = dir.join("targets.toml");
    // Relative airfoil files (none in the baseline) would resolve against this directory.
    std::fs::write(&path, targets_text()).unwrap();
    path.display().to_string()
}

fn text_of(out: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

#[test]
fn check_and_modes_print_the_resolved_masses_and_meet_the_targets() {
    let tmp = tempfile::tempdir().unwrap();
    let file = write_targets(tmp.path());
    let out = tiltsweep().args(["check", &file]).output().unwrap();
    assert_success(&out);
    let text = text_of(&out);
    assert!(
        text.contains("frequency_per_rev = 0.425 -> mass = "),
        "{text}"
    );
    assert!(
        text.contains("damping_ratio = 0.01 -> damping = "),
        "{text}"
    );
    assert!(text.contains("aircraft OK"), "{text}");
    let out = tiltsweep()
        .args(["modes", "--json", "--aircraft", &file])
        .output()
        .unwrap();
    assert_success(&out);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cal = &doc["calibration"];
    assert_eq!(cal["tilt_deg"], 90.0);
    let q1 = &cal["modes"][0];
    assert_eq!(q1["name"], "q1");
    // The resolved mass is the wing's own generalized mass in the mode table.
    assert_eq!(q1["mass"], doc["wing_generalized_masses"][0]["own"]);
    let mode = doc["modes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["label"] == "wing.q1")
        .unwrap();
    let f = mode["frequency_per_rev"].as_f64().unwrap();
    let zeta = mode["damping_ratio"].as_f64().unwrap();
    println!("q1: {f:.12} /rev, damping ratio {zeta:.12}");
    assert!((f - 0.425).abs() <= 1e-8 * 0.425, "{f}");
    assert!((zeta - 0.01).abs() <= 1e-8, "{zeta}");
    // A --set on a target key moves the resolved mass; a mass on such a mode does not exist.
    let out = tiltsweep()
        .args([
            "modes",
            "--json",
            "--aircraft",
            &file,
            "--set",
            "wing.modes.q1.frequency_per_rev=0.5",
        ])
        .output()
        .unwrap();
    assert_success(&out);
    let other: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(
        other["calibration"]["modes"][0]["mass"].as_f64().unwrap() < q1["mass"].as_f64().unwrap()
    );
    let out = tiltsweep()
        .args([
            "modes",
            "--aircraft",
            &file,
            "--set",
            "wing.modes.q1.mass=5000",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", text_of(&out));
    assert!(text_of(&out).contains("frequency_per_rev"));
}

#[test]
fn an_infeasible_target_exits_2_with_the_reachable_range() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("too_high.toml");
    std::fs::write(
        &path,
        targets_text().replace("mass = 200.0 ", "frequency_per_rev = 0.9 #"),
    )
    .unwrap();
    let file = path.display().to_string();
    for args in [
        vec!["modes", "--aircraft", &file],
        vec!["check", &file],
        vec![
            "point",
            "--aircraft",
            &file,
            "--tilt",
            "90",
            "--speed",
            "0.3",
        ],
    ] {
        let out = tiltsweep().args(&args).output().unwrap();
        let text = text_of(&out);
        println!("{text}");
        assert_eq!(out.status.code(), Some(2), "{args:?}: {text}");
        for fragment in [
            file.as_str(),
            "wing.modes.p.frequency_per_rev = 0.9",
            "reachable range is (0, 0.86",
        ] {
            assert!(
                text.contains(fragment),
                "{args:?}: no {fragment:?} in {text}"
            );
        }
        assert!(!text.contains("panicked"));
    }
}

#[test]
fn a_locked_rotor_has_the_non_rotating_lag_frequency() {
    // Locked, a blade's lag is a spring on its hinge: sqrt(K / I_lag) with the uniform blade's
    // inertia about the lag hinge; the hub's modes couple to it only weakly at 0 deg (lag in
    // the plane of q1 and q2 there), so the collective lag is within 1% of it.
    let out = tiltsweep()
        .args(["modes", "--json", "--rotor", "locked", "--tilt", "0"])
        .output()
        .unwrap();
    assert_success(&out);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["rotor"], "locked");
    let spinning = tiltsweep()
        .args(["modes", "--json", "--tilt", "0"])
        .output()
        .unwrap();
    let spinning: serde_json::Value = serde_json::from_slice(&spinning.stdout).unwrap();
    assert_eq!(spinning["rotor"], "spinning");
    // The wing's generalized masses do not depend on the rotor speed (to round-off: the model
    // units differ by the square of the speed).
    for (a, b) in doc["wing_generalized_masses"]
        .as_array()
        .unwrap()
        .iter()
        .zip(spinning["wing_generalized_masses"].as_array().unwrap())
    {
        for key in ["own", "pylon", "rotor", "total"] {
            let (x, y) = (a[key].as_f64().unwrap(), b[key].as_f64().unwrap());
            assert!(
                (x - y).abs() <= 1e-9 * y.abs().max(1.0),
                "{key}: {x} vs {y}"
            );
        }
    }
    // Baseline: I_b = 142 kg m^2 about the flap hinge at 0, uniform blade outboard of the lag
    // hinge at e = 0.05 R: I_lag = I_b (1 - e)^3 / (1 - e^3) ... from m' = 3 I_b / R^3:
    let (radius, e, i_b, k_lag, omega): (f64, f64, f64, f64, f64) =
        (3.82, 0.05, 142.0, 5.7e5, 48.0);
    let m_per_length = 3.0 * i_b / radius.powi(3);
    let i_lag = m_per_length * (radius * (1.0 - e)).powi(3) / 3.0;
    let nu = (k_lag / i_lag).sqrt() / omega;
    let xi0 = doc["modes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["label"] == "xi_0")
        .unwrap();
    let f = xi0["frequency_per_rev"].as_f64().unwrap();
    println!("locked xi_0 {f:.6} /rev, lag spring alone {nu:.6} /rev");
    assert!((f - nu).abs() <= 0.01 * nu, "{f} vs {nu}");
    // Spinning, the centrifugal stiffening adds (3e / (2 (1 - e))) Omega^2 and the rotor's
    // dynamics moves it: not the locked value.
    let xi0_spinning = spinning["modes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["label"] == "xi_0")
        .unwrap()["frequency_per_rev"]
        .as_f64()
        .unwrap();
    assert!((xi0_spinning - f).abs() > 1e-3, "{xi0_spinning} vs {f}");
}

#[test]
fn run_set_is_part_of_the_identity_and_a_target_key_can_be_a_parameter_axis() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write_targets(dir);
    let sweep = dir.join("sweep.toml");
    std::fs::write(
        &sweep,
        "aircraft = \"targets.toml\"\n[grid]\ntilt_deg = { values = [90] }\n\
         speed_ratio = { values = [0.3] }\n\
         [[grid.parameter]]\nkey = \"wing.modes.q1.frequency_per_rev\"\nvalues = [0.425, 0.5]\n\
         [trim]\nthrust_over_solidity = 0.08\n",
    )
    .unwrap();
    let sweep = sweep.display().to_string();
    let out_dir = dir.join("out").display().to_string();
    let out = tiltsweep().args(["check", &sweep]).output().unwrap();
    assert_success(&out);
    let run = |extra: &[&str]| {
        let mut args = vec![
            "run",
            sweep.as_str(),
            "--out",
            out_dir.as_str(),
            "--jobs",
            "1",
        ];
        args.extend_from_slice(extra);
        tiltsweep().args(&args).output().unwrap()
    };
    let out = run(&["--set", "wing.modes.q2.damping_ratio=0.02"]);
    assert_success(&out);
    let points = std::fs::read_to_string(dir.join("out/points.jsonl")).unwrap();
    assert_eq!(points.lines().count(), 2, "{points}");
    assert!(!points.contains("\"failed\""), "{points}");
    let identity = std::fs::read_to_string(dir.join("out/sweep.json")).unwrap();
    assert!(
        identity.contains("wing.modes.q2.damping_ratio"),
        "{identity}"
    );
    // Resuming with other overrides (or none) is another sweep: refused.
    for other in [
        vec!["--resume", "--set", "wing.modes.q2.damping_ratio=0.03"],
        vec!["--resume"],
    ] {
        let out = run(&other);
        assert_eq!(out.status.code(), Some(2), "{other:?}: {}", text_of(&out));
    }
    // The same overrides: nothing to compute.
    let out = run(&["--set", "wing.modes.q2.damping_ratio=0.02"]);
    assert_success(&out);
    assert!(
        text_of(&out).contains("nothing to compute"),
        "{}",
        text_of(&out)
    );
    // An axis value out of reach is refused before the run, naming the key and the range.
    let out = run(&["--set", "wing.modes.q1.stiffness=1e5"]);
    let text = text_of(&out);
    assert_eq!(out.status.code(), Some(2), "{text}");
    assert!(text.contains("wing.modes.q1.frequency_per_rev"), "{text}");
    assert!(text.contains("reachable range"), "{text}");
}
