//! One name per tracked branch, through `tiltsweep run` on the real model: the issue's re-tuned
//! wings C and D (where point-by-point labels lost the wing names and boundaries were reported
//! as `mode 6`), and the airplane-mode speed sweep with 515 kg m^2 pylon inertias (where a
//! branch at 220-992 1/s carried the name `wing.q2`).
//!
//! What must hold: every branch has a physical name (never `mode N`), every rotor and wing
//! coordinate names a branch, two modes of one point never share a name, round-off modes are
//! flagged and stay out of the boundaries, and every boundary names a physical branch.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::support;

/// The issue's variant C (pylon inertias and wing generalized masses).
const VARIANT_C: &str = r#""pylon.pitch_inertia_kg_m2" = 741.0, "pylon.roll_inertia_kg_m2" = 741.0, "wing.modes.q1.mass" = 4640.0, "wing.modes.q2.mass" = 17730.0"#;

/// The issue's variant D (as C with other masses, and a stiffer, more damped lag).
const VARIANT_D: &str = r#""pylon.pitch_inertia_kg_m2" = 741.0, "pylon.roll_inertia_kg_m2" = 741.0, "wing.modes.q1.mass" = 21250.0, "wing.modes.q2.mass" = 73600.0, "rotor.lag_spring_n_m_per_rad" = 7.9e4, "rotor.lag_damper_n_m_s_per_rad" = 140.0"#;

fn run(sweep: &Path, out: &Path) {
    let output = Command::new(support::BINARY)
        .arg("run")
        .arg(sweep)
        .arg("--out")
        .arg(out)
        .args(["--jobs", "2"])
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "run failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// `case` -> branches of `summary.json`.
fn branches(summary: &serde_json::Value) -> BTreeMap<String, Vec<serde_json::Value>> {
    summary["tracking"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["case"].as_str().unwrap().to_string(),
                c["branches"].as_array().unwrap().clone(),
            )
        })
        .collect()
}

/// A row of `modes.csv`: the point (case and coordinates), the name, damping and the flag.
struct Row {
    point: String,
    case: String,
    mode: String,
    damping_per_s: f64,
    roundoff: bool,
}

fn rows(dir: &Path) -> Vec<Row> {
    let mut reader = csv::Reader::from_path(dir.join("modes.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (mode, damping, roundoff) = (col("mode"), col("damping_per_s"), col("roundoff"));
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            Row {
                point: format!("{},{},{}", &r[0], &r[1], &r[2]),
                case: r[0].to_string(),
                mode: r[mode].to_string(),
                damping_per_s: r[damping].parse().unwrap(),
                roundoff: r[roundoff].parse().unwrap(),
            }
        })
        .collect()
}

fn is_generic(name: &str) -> bool {
    name.strip_prefix("mode ")
        .is_some_and(|n| n.chars().all(|c| c.is_ascii_digit()))
}

/// The coordinate groups a branch name is made of (`wing.q2+xi_1reg#2` -> wing.q2, xi_1reg).
fn name_groups(name: &str) -> Vec<&str> {
    // Qualifiers (`@0.39/rev`, `.short`, `.real`, `.2`) say which branch of a name it is, not
    // which groups name it.
    let base = name.split(['#', '@']).next().unwrap();
    base.split('+')
        .map(|g| {
            g.strip_suffix(".short")
                .or_else(|| g.strip_suffix(".real"))
                .or_else(|| {
                    g.rsplit_once('.')
                        .filter(|(_, n)| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
                        .map(|(head, _)| head)
                })
                .unwrap_or(g)
        })
        .collect()
}

/// Whether the groups naming a study's branches include `required`: a cyclic pair's whirl
/// group (`xi_1reg`) is also present as its plain harmonic (`xi_1`), the name of a branch
/// whose frequency crosses 1/rev.
fn names_group(groups: &BTreeSet<String>, required: &str) -> bool {
    groups.contains(required)
        || required
            .strip_suffix("reg")
            .or_else(|| required.strip_suffix("prog"))
            .is_some_and(|harmonic| groups.contains(harmonic))
}

/// The coordinate groups of the beam aircraft's rotor and wing (its node DOFs are grouped by
/// motion, its modes of one motion numbered by frequency): each must name a branch.
const BEAM_GROUPS: [&str; 9] = [
    "beta_0",
    "beta_1reg",
    "beta_1prog",
    "xi_0",
    "xi_1reg",
    "xi_1prog",
    "wing.vertical_1",
    "wing.chordwise_1",
    "wing.torsion_1",
];

/// Checks everything the names must satisfy in a results directory, with `required` the
/// groups that must each name a branch; returns the summary.
fn check_names(dir: &Path, required: &[&str]) -> serde_json::Value {
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let by_case = branches(&summary);
    assert!(!by_case.is_empty());
    let mut physical: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (case, list) in &by_case {
        let names: Vec<&str> = list.iter().map(|b| b["name"].as_str().unwrap()).collect();
        let unique: BTreeSet<&str> = names.iter().copied().collect();
        assert_eq!(unique.len(), names.len(), "{case}: names repeat: {names:?}");
        let mut groups = BTreeSet::new();
        for b in list {
            let name = b["name"].as_str().unwrap();
            assert!(
                !name.is_empty() && !is_generic(name),
                "{case}: branch {name:?}"
            );
            // Tracking quality is reported per branch.
            if let Some(mac) = b["lowest_mac"].as_f64() {
                assert!((0.0..=1.0).contains(&mac), "{case} {name}: MAC {mac}");
            }
            assert!(b["reassignments"].as_u64().is_some(), "{case} {name}");
            if b["roundoff"].as_bool().unwrap() {
                assert!(
                    name.starts_with("roundoff"),
                    "{case}: round-off branch {name}"
                );
            } else {
                assert!(
                    !name.starts_with("roundoff"),
                    "{case}: physical branch {name}"
                );
                physical
                    .entry(case.clone())
                    .or_default()
                    .insert(name.to_string());
                groups.extend(name_groups(name).into_iter().map(String::from));
            }
        }
        for &g in required {
            assert!(
                names_group(&groups, g),
                "{case}: no branch named by {g}: {names:?}"
            );
        }
    }

    // Every mode of every point carries its branch's name, no two modes of a point the same;
    // round-off modes are flagged (and only those beyond 20 nepers per revolution or with a
    // multiplier at round-off: none below 100 1/s at 48 rad/s).
    let rows = rows(dir);
    assert!(!rows.is_empty());
    let mut at_point: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
    for row in &rows {
        assert!(
            at_point
                .entry(&row.point)
                .or_default()
                .insert(row.mode.as_str()),
            "{} carries {} twice",
            row.point,
            row.mode
        );
        let known = by_case[&row.case]
            .iter()
            .any(|b| b["name"].as_str() == Some(row.mode.as_str()));
        assert!(known, "{}: {} is not a branch", row.point, row.mode);
        let limit = 20.0 * 48.0 / (2.0 * std::f64::consts::PI);
        if row.damping_per_s >= limit * (1.0 + 1e-9) {
            assert!(
                row.roundoff,
                "{}: {} at {}",
                row.point, row.mode, row.damping_per_s
            );
        }
        if row.roundoff {
            assert!(row.damping_per_s > 100.0, "{}: {}", row.point, row.mode);
        }
    }

    // Every boundary names a physical branch of its case, at points where it is not at
    // round-off.
    for b in summary["boundaries"].as_array().unwrap() {
        let case = b["case"].as_str().unwrap();
        let mode = b["mode"].as_str().unwrap();
        assert!(
            physical.get(case).is_some_and(|p| p.contains(mode)),
            "boundary of {case} names {mode:?}"
        );
        let damping = b["damping_per_s"].as_array().unwrap();
        assert!(
            damping.iter().all(|d| d.as_f64().unwrap().abs() < 100.0),
            "{b}"
        );
    }
    summary
}

fn sweep(dir: &Path, name: &str, body: &str) -> PathBuf {
    support::write_sweep(dir, name, body)
}

#[test]
fn variants_c_and_d_name_every_branch_and_every_boundary() {
    let dir = tempfile::tempdir().unwrap();
    // Both variants as cases, each with dynamic (Peters-He, wake bending) and uniform inflow,
    // over the conversion corridor: 4 tilts x 12 speeds x 4 cases.
    let mut body = String::from(
        "[grid]\ntilt_deg = { values = [0, 30, 60, 90] }\n\
         speed_ratio = { start = 0.1, stop = 1.2, step = 0.1 }\n",
    );
    for (variant, overrides) in [("C", VARIANT_C), ("D", VARIANT_D)] {
        write!(
            body,
            "[[case]]\nname = \"{variant} wake bending\"\noverrides = {{ {overrides}, \
             \"inflow.model\" = \"peters_he\", \"inflow.wake_bending\" = 1.0 }}\n\
             [[case]]\nname = \"{variant} uniform\"\noverrides = {{ {overrides}, \
             \"inflow.model\" = \"uniform\" }}\n"
        )
        .unwrap();
    }
    body.push_str(
        "[trim]\nthrust_over_solidity = 0.08\n\
         [charts]\nfrequency_damping = false\nmap = false\ntrim = false\n",
    );
    let file = sweep(dir.path(), "cd.toml", &body);
    let out = dir.path().join("out");
    run(&file, &out);
    let summary = check_names(&out, &support::BASELINE_MODE_GROUPS);
    // D goes unstable in this corridor (its wing pitch mode among others): the boundaries
    // checked above are not vacuous.
    let boundaries = summary["boundaries"].as_array().unwrap();
    assert!(
        boundaries
            .iter()
            .any(|b| b["case"].as_str().unwrap().starts_with('D')),
        "no boundary in D"
    );
}

#[test]
fn roundoff_modes_do_not_carry_the_wing_names_in_airplane_mode() {
    let dir = tempfile::tempdir().unwrap();
    // The paper's Fig. 23-24 sweep with the pylon inertias at 515 kg m^2.
    let file = sweep(
        dir.path(),
        "fig23.toml",
        r#"[overrides]
"pylon.pitch_inertia_kg_m2" = 515.0
"pylon.roll_inertia_kg_m2" = 515.0
[grid]
tilt_deg = { values = [90] }
speed_ratio = { start = 0.1, stop = 1.5, step = 0.05 }
[[case]]
name = "wake bending"
overrides = { "inflow.model" = "peters_he", "inflow.wake_bending" = 1.0 }
[[case]]
name = "uniform"
overrides = { "inflow.model" = "uniform" }
[trim]
thrust_over_solidity = 0.08
[charts]
frequency_damping = false
trim = false
"#,
    );
    let out = dir.path().join("out");
    run(&file, &out);
    let summary = check_names(&out, &support::BASELINE_MODE_GROUPS);
    // The wake-bending case has modes at round-off, on branches of their own.
    let wake = &branches(&summary)["wake bending"];
    assert!(wake.iter().any(|b| b["roundoff"].as_bool().unwrap()));
    // A branch named by a wing coordinate is a wing mode: lightly damped (the wing's
    // structural damping plus aerodynamic damping of a few 1/s at most), at every point.
    for row in rows(&out) {
        if name_groups(&row.mode)
            .iter()
            .any(|g| g.starts_with("wing."))
        {
            assert!(!row.roundoff, "{}: {}", row.point, row.mode);
            assert!(
                row.damping_per_s.abs() < 10.0,
                "{}: {} at {} 1/s",
                row.point,
                row.mode,
                row.damping_per_s
            );
        }
    }
}

#[test]
fn beam_wing_branches_are_named_by_motion_and_boundaries_by_their_mode() {
    let dir = tempfile::tempdir().unwrap();
    // The paper's Fig. 11-13 sweep (V/(Omega R) = 0.3 along the tilt) on three tilts, with the
    // 5-element beam wing: its first wing torsion mode (the pylon pitch mode) crosses zero
    // damping between 0 and 45 deg in both cases.
    let file = dir.path().join("beam.toml");
    std::fs::write(
        &file,
        format!(
            r#"aircraft = {:?}
[grid]
tilt_deg = {{ values = [0, 45, 90] }}
speed_ratio = {{ values = [0.3] }}
[[case]]
name = "wake bending"
overrides = {{ "inflow.model" = "peters_he", "inflow.wake_bending" = 1.0 }}
[[case]]
name = "uniform"
overrides = {{ "inflow.model" = "uniform" }}
[trim]
thrust_over_solidity = 0.08
[charts]
frequency_damping = false
map = false
trim = false
"#,
            support::BASELINE_BEAM
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    run(&file, &out);
    let summary = check_names(&out, &BEAM_GROUPS);
    // No branch is named by a single node's DOF: the nodes are grouped by motion.
    for list in branches(&summary).values() {
        for b in list {
            let name = b["name"].as_str().unwrap();
            assert!(
                !name_groups(name).iter().any(|g| g.starts_with("wing.n")),
                "{name}"
            );
        }
    }
    let boundaries = summary["boundaries"].as_array().unwrap();
    assert!(!boundaries.is_empty(), "no boundary on the beam");
    assert!(
        boundaries
            .iter()
            .all(|b| b["mode"].as_str() == Some("wing.torsion_1")),
        "{boundaries:?}"
    );
}

#[test]
fn variant_d_veering_labels_follow_the_shapes_without_a_disagreement() {
    let dir = tempfile::tempdir().unwrap();
    // Variant D with uniform inflow: between V/(Omega R) 0.4 and 0.5, at tilts of 60 deg and
    // more, the progressive lag and flap modes veer (closest near 0.48 at 65 deg: 0.12 Hz
    // apart, 1.6 1/s in damping). The labels carried from the clean seed (tilt 0) along the
    // tilt lines follow the shapes across the veering, so `xi_1prog` is the lower of the
    // pair at 0.4 and the upper at 0.5, with no disagreement between the lines. Where the
    // cross-line check matches a mode to the other's label with its own nearly as similar,
    // the pair is named a close approach (with the blade-frame apparent mass this grid has
    // none; tests/stability/tracking.rs builds one).
    let file = sweep(
        dir.path(),
        "veering.toml",
        &format!(
            "[grid]\ntilt_deg = {{ values = [0, 30, 60, 65, 70] }}\n\
             speed_ratio = {{ values = [0.4, 0.5] }}\n\
             [[case]]\nname = \"D uniform\"\noverrides = {{ {VARIANT_D}, \
             \"inflow.model\" = \"uniform\" }}\n\
             [trim]\nthrust_over_solidity = 0.08\n\
             [charts]\nfrequency_damping = false\nmap = false\ntrim = false\n"
        ),
    );
    let out = dir.path().join("out");
    run(&file, &out);
    let summary = check_names(&out, &support::BASELINE_MODE_GROUPS);
    let case = &summary["tracking"][0];
    assert_eq!(
        case["disagreements"].as_array().unwrap().len(),
        0,
        "{}",
        case["disagreements"]
    );
    // The veering is in the grid, and the labels cross it with their shapes: at 65 deg the
    // two progressive modes between 10 and 16 Hz exchange their order.
    let table = std::fs::read_to_string(out.join("modes.csv")).unwrap();
    let header = table.lines().next().unwrap().split(',');
    let column = |name: &str| header.clone().position(|h| h == name).unwrap();
    let (tilt, speed, mode, hz) = (
        column("tilt_deg"),
        column("speed_ratio"),
        column("mode"),
        column("frequency_hz"),
    );
    for (v, xi_is_lower) in [("0.4", true), ("0.5", false)] {
        let pair: Vec<(String, f64)> = table
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|c| c[tilt] == "65" && c[speed] == v)
            .map(|c| (c[mode].to_string(), c[hz].parse::<f64>().unwrap()))
            .filter(|(_, f)| (10.0..16.0).contains(f))
            .collect();
        assert_eq!(pair.len(), 2, "{v}: {pair:?}");
        let xi = pair
            .iter()
            .find(|(m, _)| m == "xi_1prog")
            .expect("xi_1prog");
        let other = pair.iter().find(|(m, _)| m != "xi_1prog").unwrap();
        assert_eq!(xi.1 < other.1, xi_is_lower, "{v}: {pair:?}");
    }
    let close = case["close_approaches"].as_array().unwrap();
    for c in close {
        let labels: BTreeSet<&str> = [&c["label_a"], &c["label_b"]]
            .iter()
            .map(|l| l.as_str().unwrap())
            .collect();
        assert_eq!(labels, BTreeSet::from(["beta_1prog", "xi_1prog"]), "{c}");
        // Across the two speeds at one tilt of 60 deg or more.
        let (a, b) = (&c["point_a"], &c["point_b"]);
        assert_eq!((a[1].as_u64(), b[1].as_u64()), (Some(0), Some(1)), "{c}");
        assert_eq!(a[0], b[0], "{c}");
        assert!(a[0].as_u64().unwrap() >= 2, "{c}");
        let (s, own) = (
            c["similarity"].as_f64().unwrap(),
            c["own_label_similarity"].as_f64().unwrap(),
        );
        assert!(own >= 0.9 * s && own <= s, "{c}");
    }
    // Neither branch counts a reassignment for it.
    for b in &branches(&summary)["D uniform"] {
        assert_eq!(b["reassignments"].as_u64(), Some(0), "{b}");
    }
}
