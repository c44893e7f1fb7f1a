//! The fit's pieces: the unit-cube mapping of the bounds and the Halton starts; targets measured
//! as `run` measures them (a crossing against the damping of its two bracketing points computed
//! one by one, an ordering against the frequencies); the fitted aircraft written with its
//! comments kept and the fitted keys marked, wherever the key is written.
#![allow(clippy::unwrap_used)]

use std::path::Path;
use tiltsweep::fit::FitSpec;
use tiltsweep::fit::outputs::fitted_aircraft_text;
use tiltsweep::fit::search::halton;
use tiltsweep::fit::target::{TargetOutcome, evaluate_target};

fn baseline() -> String {
    format!(
        "{}/assets/aircraft/baseline.toml",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// A fit on the baseline with `vary` tables and `targets` (uniform inflow).
fn spec(vary: &str, targets: &str) -> FitSpec {
    let text = format!(
        "aircraft = {:?}\noverrides = {{ \"inflow.model\" = \"uniform\" }}\n[trim]\nthrust_over_solidity = 0.08\n{vary}\n{targets}\n",
        baseline()
    );
    FitSpec::parse(&text, "test-fit.toml", Path::new("")).unwrap()
}

/// Every target of `s` measured at `x` (penalty 1e4), each required to be measured.
fn measured(s: &FitSpec, x: &[f64]) -> Vec<TargetOutcome> {
    s.targets
        .iter()
        .map(|t| {
            let o = evaluate_target(t, &s.keys, x, 1e4);
            assert!(o.failure.is_none(), "{}: {:?}", t.name, o.failure);
            o
        })
        .collect()
}

const VARY_Q1: &str =
    "[[vary]]\nkey = \"wing.modes.q1.mass\"\nmin = 1000.0\nmax = 20000.0\nscale = \"log\"\n";

#[test]
fn bounds_map_onto_the_unit_cube_and_starts_spread_by_halton() {
    let s = spec(
        &format!(
            "{VARY_Q1}[[vary]]\nkey = \"pylon.pitch_inertia_kg_m2\"\nmin = 8000.0\nmax = 30000.0\n"
        ),
        "[[target]]\nkind = \"frequency_hz\"\nmode = \"wing.q1\"\ntilt_deg = 90\nspeed_ratio = 0.3\nvalue = 1.0\ntolerance = 0.1\n",
    );
    let (log, linear) = (&s.keys[0], &s.keys[1]);
    assert_eq!(log.value_at(0.0), 1000.0);
    assert!((log.value_at(1.0) - 20000.0).abs() < 1e-9);
    // Halfway in the logarithm is the geometric mean; linear is the arithmetic one.
    assert!((log.value_at(0.5) - (1000.0_f64 * 20000.0).sqrt()).abs() < 1e-9);
    assert!((linear.value_at(0.5) - 19000.0).abs() < 1e-9);
    // Outside the cube is clamped onto the bounds.
    assert_eq!(linear.value_at(-0.3), 8000.0);
    assert_eq!(linear.value_at(1.7), 30000.0);
    // The start is the aircraft's value, returned exactly.
    assert_eq!(log.value_at(log.unit_of(log.start)), 4750.0);
    for u in [0.1, 0.37, 0.9] {
        assert!((log.unit_of(log.value_at(u)) - u).abs() < 1e-12);
    }
    // Radical inverses in bases 2 and 3.
    assert_eq!(halton(1, 2), vec![0.5, 1.0 / 3.0]);
    assert_eq!(halton(2, 2), vec![0.25, 2.0 / 3.0]);
    assert_eq!(halton(3, 2), vec![0.75, 1.0 / 9.0]);
}

#[test]
fn a_crossing_is_the_interpolated_zero_of_its_bracketing_points_dampings() {
    // The baseline's wing.p goes unstable along speed in airplane mode between 0.2 and 0.3.
    let line = "[[target]]\nkind = \"crossing\"\nmode = \"wing.p\"\ntilt_deg = 90\nspeed_ratio = { values = [0.1, 0.2, 0.3, 0.4] }\nvalue = 0.25\ntolerance = 0.01\n";
    let point = |v: f64| {
        format!(
            "[[target]]\nkind = \"damping_per_s\"\nmode = \"wing.p\"\ntilt_deg = 90\nspeed_ratio = {v}\nvalue = 0.0\ntolerance = 0.01\n"
        )
    };
    let s = spec(VARY_Q1, &format!("{line}{}{}", point(0.2), point(0.3)));
    let x = [4750.0];
    let measured: Vec<f64> = measured(&s, &x).iter().map(|o| o.value.unwrap()).collect();
    let (crossing, d0, d1) = (measured[0], measured[1], measured[2]);
    assert!(d0 > 0.0 && d1 < 0.0, "not bracketed: {d0}, {d1}");
    // Linear interpolation of the damping between the two points, each trimmed on its own
    // (cold) rather than continued along the line: the trims agree to their 1e-9 tolerance.
    let expected = 0.2 + 0.1 * d0 / (d0 - d1);
    assert!(
        (crossing - expected).abs() < 1e-6,
        "crossing {crossing}, from the points {expected}"
    );
    // The residual is (value - wanted) / tolerance.
    let o = evaluate_target(&s.targets[0], &s.keys, &x, 1e4);
    assert!((o.residual.unwrap() - (crossing - 0.25) / 0.01).abs() < 1e-12);
    assert!((o.contribution - o.residual.unwrap().powi(2)).abs() < 1e-9);
}

#[test]
fn a_damping_trend_is_the_least_squares_slope_of_its_points_dampings_and_only_the_wrong_sign_counts()
 {
    // wing.p loses damping with speed in airplane mode on the baseline (it crosses near 0.25).
    let speeds = [0.1, 0.2, 0.3];
    let trend = |t: &str| {
        format!(
            "[[target]]\nkind = \"damping_trend\"\ntrend = \"{t}\"\nmode = \"wing.p\"\ntilt_deg = 90\nspeed_ratio = {{ values = [0.1, 0.2, 0.3] }}\ntolerance = 0.5\n"
        )
    };
    let point = |v: f64| {
        format!(
            "[[target]]\nkind = \"damping_per_s\"\nmode = \"wing.p\"\ntilt_deg = 90\nspeed_ratio = {v}\nvalue = 0.0\ntolerance = 0.01\n"
        )
    };
    let mut text = format!("{}{}", trend("falls"), trend("rises"));
    for v in speeds {
        text.push_str(&point(v));
    }
    let s = spec(VARY_Q1, &text);
    let x = [4750.0];
    let o = measured(&s, &x);
    // The slope by hand from the three points, each trimmed on its own.
    let d: Vec<f64> = o[2..].iter().map(|o| o.value.unwrap()).collect();
    let by_hand = (d[2] - d[0]) / (speeds[2] - speeds[0]); // equal spacing: the end points' slope
    let slope = o[0].value.unwrap();
    assert!(
        slope < 0.0,
        "wing.p should lose damping with speed: {slope}"
    );
    assert!(
        (slope - by_hand).abs() < 1e-6,
        "slope {slope}, by hand {by_hand}"
    );
    assert_eq!(o[1].value, o[0].value);
    // Right sign: no residual; wrong sign: the slope over the tolerance.
    assert_eq!(o[0].residual, Some(0.0));
    assert_eq!(o[0].contribution, 0.0);
    assert!((o[1].residual.unwrap() - (-slope / 0.5)).abs() < 1e-12);
    assert!((o[1].contribution - (slope / 0.5).powi(2)).abs() < 1e-12);
    // Met means the right sign, however small the wrong slope is against the tolerance.
    assert!(s.targets[0].kind.is_met(o[0].residual));
    assert!(!s.targets[1].kind.is_met(o[1].residual));
}

#[test]
fn a_damping_trend_runs_along_a_parameter_line() {
    // Along wing.modes.q2.damping (N s/m), q2's own damping must rise with its damper: the
    // slope is positive, and equals the slope of the two points run one by one.
    let trend = "[[target]]\nkind = \"damping_trend\"\ntrend = \"rises\"\nmode = \"wing.q2\"\ntilt_deg = 90\nspeed_ratio = 0.3\nparameter = { key = \"wing.modes.q2.damping\", values = [20000.0, 40000.0] }\ntolerance = 1e-6\n";
    let point = |c: f64| {
        format!(
            "[[target]]\nkind = \"damping_per_s\"\nmode = \"wing.q2\"\ntilt_deg = 90\nspeed_ratio = 0.3\nvalue = 0.0\ntolerance = 0.01\noverrides = {{ \"wing.modes.q2.damping\" = {c:?} }}\n"
        )
    };
    let s = spec(
        VARY_Q1,
        &format!("{trend}{}{}", point(20000.0), point(40000.0)),
    );
    let x = [4750.0];
    let o: Vec<f64> = measured(&s, &x).iter().map(|o| o.value.unwrap()).collect();
    let by_hand = (o[2] - o[1]) / 20000.0;
    assert!(o[0] > 0.0, "{o:?}");
    assert!(
        (o[0] - by_hand).abs() < 1e-9 * by_hand.abs().max(1e-12) + 1e-15,
        "{o:?}"
    );
}

#[test]
fn a_component_match_finds_the_crossing_of_a_coupled_branch_that_an_exact_name_misses() {
    // Table 1 with a heavy q1 beside p (docs/VALIDATION.md, "what comes closest": q1 10.3 t,
    // q2 3.8 t, pylon pitch 1512 and roll 7386 kg m^2, lag 3.87e5 N m/rad): the airplane-mode
    // instability is a coupled `wing.q1+wing.p` branch.
    let text = |matching: &str| {
        format!(
            "aircraft = \"{}/assets/aircraft/paper_fit.toml\"\noverrides = {{ \"inflow.model\" = \"uniform\", \"pylon.pitch_inertia_kg_m2\" = 1512.38, \"pylon.roll_inertia_kg_m2\" = 7386.45, \"rotor.lag_spring_n_m_per_rad\" = 387033.48, \"wing.modes.q2.mass\" = 3800.0 }}\n[trim]\nthrust_over_solidity = 0.08\n{VARY_Q1}\n[[target]]\nkind = \"crossing\"\nmode = \"wing.q1\"\n{matching}tilt_deg = 90\nspeed_ratio = {{ values = [1.0, 1.1, 1.2] }}\nvalue = 1.12\ntolerance = 0.02\n",
            env!("CARGO_MANIFEST_DIR")
        )
    };
    let x = [10314.21];
    let exact = FitSpec::parse(&text(""), "exact.toml", Path::new("")).unwrap();
    let o = evaluate_target(&exact.targets[0], &exact.keys, &x, 1e4);
    assert_eq!(o.value, None, "{o:?}");
    let component = FitSpec::parse(
        &text("mode_match = \"component\"\n"),
        "part.toml",
        Path::new(""),
    )
    .unwrap();
    let o = evaluate_target(&component.targets[0], &component.keys, &x, 1e4);
    let crossing = o.value.unwrap_or_else(|| panic!("{:?}", o.failure));
    assert!((1.0..1.2).contains(&crossing), "{crossing}");
}

#[test]
fn a_trend_or_match_given_where_it_does_not_belong_names_the_key() {
    let bad = |target: &str| {
        let text = format!(
            "aircraft = {:?}\n[trim]\nthrust_over_solidity = 0.08\n{VARY_Q1}\n[[target]]\n{target}\n",
            baseline()
        );
        let e = FitSpec::parse(&text, "bad-fit.toml", Path::new("")).unwrap_err();
        e.to_string()
    };
    let e = bad(
        "kind = \"damping_trend\"\nmode = \"wing.p\"\ntilt_deg = 90\nspeed_ratio = { values = [0.1, 0.2] }\ntolerance = 1.0\ntrend = \"up\"",
    );
    assert!(e.contains("target[0].trend") && e.contains("\"up\""), "{e}");
    let e = bad(
        "kind = \"damping_per_s\"\nmode = \"wing.p\"\ntilt_deg = 90\nspeed_ratio = 0.2\nvalue = 0.0\ntolerance = 1.0\nmode_match = \"component\"",
    );
    assert!(e.contains("target[0].mode_match"), "{e}");
    let e = bad(
        "kind = \"damping_trend\"\ntrend = \"rises\"\nmode = \"wing.p\"\ntilt_deg = 90\nspeed_ratio = 0.2\nparameter = { key = \"wing.modes.q1.mass\", values = [1000.0, 2000.0] }\ntolerance = 1.0",
    );
    assert!(e.contains("target[0].parameter.key"), "{e}");
}

#[test]
fn a_frequency_order_measures_its_inversions_in_hz_and_a_lost_mode_is_a_penalty() {
    let target = |kind: &str, what: &str| {
        format!(
            "[[target]]\nkind = \"{kind}\"\n{what}\ntilt_deg = 90\nspeed_ratio = 0.3\ntolerance = 0.01\n"
        )
    };
    let s = spec(
        VARY_Q1,
        &[
            target(
                "frequency_order",
                "modes = [\"wing.p\", \"wing.q2\", \"wing.q1\"]",
            ),
            target("frequency_order", "modes = [\"wing.q1\", \"wing.q2\"]"),
            target("frequency_hz", "mode = \"wing.q1\"\nvalue = 0.0"),
            target("frequency_hz", "mode = \"wing.q2\"\nvalue = 0.0"),
            target("damping_ratio", "mode = \"wing.q9\"\nvalue = 0.0"),
        ]
        .concat(),
    );
    let x = [4750.0];
    let o: Vec<_> = s
        .targets
        .iter()
        .map(|t| evaluate_target(t, &s.keys, &x, 1e4))
        .collect();
    // p < q2 < q1 holds on the baseline in airplane mode.
    assert_eq!(o[0].value, Some(0.0));
    assert_eq!(o[0].contribution, 0.0);
    let (f_q1, f_q2) = (o[2].value.unwrap(), o[3].value.unwrap());
    assert!(f_q1 > f_q2);
    assert!((o[1].value.unwrap() - (f_q1 - f_q2)).abs() < 1e-12);
    // No mode of that name: a recorded failure that adds the penalty, never an abort.
    assert_eq!(o[4].value, None);
    assert_eq!(o[4].contribution, 1e4);
    let reason = o[4].failure.as_deref().unwrap();
    assert!(
        reason.contains("wing.q9") && reason.contains("wing.q1"),
        "{reason}"
    );
}

#[test]
fn the_fitted_aircraft_keeps_every_other_line_and_marks_the_fitted_ones() {
    let s = spec(
        &format!(
            "{VARY_Q1}[[vary]]\nkey = \"rotor.airfoil.lift_slope_per_rad\"\nmin = 5.0\nmax = 6.5\n[[vary]]\nkey = \"rotor.lag_spring_n_m_per_rad\"\nmin = 1e5\nmax = 1e6\nscale = \"log\"\n"
        ),
        "[[target]]\nkind = \"frequency_hz\"\nmode = \"wing.q1\"\ntilt_deg = 90\nspeed_ratio = 0.3\nvalue = 1.0\ntolerance = 0.1\n",
    );
    let values = [5_123.456_789_012_345, 6.1, 4.4e5];
    let text = fitted_aircraft_text(&s, &values, Path::new("out/fit.json")).unwrap();
    let parsed: toml::Value = toml::from_str(&text).unwrap();
    assert_eq!(
        parsed["wing"]["modes"][0]["mass"].as_float(),
        Some(values[0])
    );
    assert_eq!(
        parsed["rotor"]["airfoil"]["lift_slope_per_rad"].as_float(),
        Some(values[1])
    );
    assert_eq!(
        parsed["rotor"]["lag_spring_n_m_per_rad"].as_float(),
        Some(values[2])
    );
    assert_eq!(parsed["inflow"]["model"].as_str(), Some("uniform"));
    // The line of a fitted key keeps its comment behind the mark.
    assert!(
        text.contains("lag_spring_n_m_per_rad = 440000.0 "),
        "{text}"
    );
    assert!(
        text.contains(
            "# FITTED (bound 100000..1000000, log scale); was 5.7e5: ASSUMED: stiff in-plane rotor, nu_xi = 1.35/rev"
        ),
        "{text}"
    );
    // Every line of the input that holds none of the changed keys is there unchanged.
    let original = std::fs::read_to_string(baseline()).unwrap();
    for line in original.lines() {
        let changed = [
            "mass = 4750.0",
            "airfoil = {",
            "lag_spring_n_m_per_rad",
            "model = \"momentum\"",
        ]
        .iter()
        .any(|k| line.starts_with(k));
        if !changed {
            assert!(text.contains(line), "lost the line {line:?}");
        }
    }
    // The header lists each change with its bound and the old value.
    assert!(text.starts_with("# Fitted by `tiltsweep fit test-fit.toml`"));
    assert!(
        text.contains("#   rotor.airfoil.lift_slope_per_rad = 6.1 FITTED (bound 5..6.5; was 5.7)")
    );
}
