//! The sweep file: parsing, validation messages (file, key, value), overrides by key path,
//! grid expansion, trim schedules, the stable hash, and the point inputs handed to the model.
#![allow(clippy::unwrap_used, clippy::missing_panics_doc)]

use std::path::Path;

use serde::Deserialize;
use tiltsweep::model::input::{InputError, InputIssue};
use tiltsweep::sweep::input::grid::SpeedUnit;
use tiltsweep::sweep::input::spec::{SweepSpec, ThrustQuantity};
use tiltsweep::sweep::results::store::sweep_hash;

const AIRCRAFT: &str = r#"
[rotor]
blades = 3
radius_m = 3.81
rotor_speed_rad_s = 48.0

[wing.modes.q2]
stiffness = 2.0e6
damping_ratio = 0.02

[inflow]
model = "peters_he"
wake_bending = 0.0
"#;

/// A stand-in for the model's aircraft type, deserialized from the point's value.
#[derive(Debug, Deserialize, PartialEq)]
struct Aircraft {
    rotor: Rotor,
    wing: toml::Table,
    inflow: Inflow,
}
#[derive(Debug, Deserialize, PartialEq)]
#[allow(clippy::struct_field_names)]
struct Rotor {
    blades: i64,
    radius_m: f64,
    rotor_speed_rad_s: f64,
}
#[derive(Debug, Deserialize, PartialEq)]
struct Inflow {
    model: String,
    wake_bending: f64,
}

fn deserialize(value: &toml::Value) -> Result<Aircraft, InputError> {
    let aircraft: Aircraft = value.clone().try_into().map_err(|e: toml::de::Error| {
        InputError::single(InputIssue::new("", "<aircraft>", "", e.message()))
    })?;
    if aircraft.rotor.rotor_speed_rad_s > 60.0 {
        return Err(InputError::single(InputIssue::new(
            "",
            "rotor.rotor_speed_rad_s",
            aircraft.rotor.rotor_speed_rad_s,
            "tip Mach number above 1",
        )));
    }
    Ok(aircraft)
}

fn with_inline(body: &str) -> String {
    format!(
        "[aircraft]\n{}\n{body}",
        AIRCRAFT.replace("\n[", "\n[aircraft.")
    )
}

const BODY: &str = r#"
[overrides]
"rotor.rotor_speed_rad_s" = 50.0

[grid]
tilt_deg = { start = 0, stop = 90, step = 5 }
speed_ratio = { values = [0.3, 0.5] }

[[grid.parameter]]
key = "wing.modes.q2.stiffness"
values = [1.0e6, 2.0e6, 4.0e6]

[[case]]
name = "uniform"
overrides = { "inflow.model" = "uniform" }

[[case]]
name = "wake bending"
[case.overrides]
inflow.wake_bending = 1

[trim]
thrust_coefficient = 0.0104

[run]
jobs = 2
"#;

fn parse(text: &str) -> Result<SweepSpec, InputError> {
    SweepSpec::parse(text, "sweeps/x.toml", Path::new("."))
}

fn one_error(text: &str) -> String {
    let err = parse(text).unwrap_err();
    assert_eq!(err.issues.len(), 1, "{err}");
    err.to_string()
}

#[test]
fn a_full_sweep_resolves() {
    let spec = parse(&with_inline(BODY)).unwrap();
    let g = &spec.grid;
    assert_eq!(g.cases, ["uniform", "wake bending"]);
    assert_eq!(g.speed_unit, SpeedUnit::SpeedRatio);
    assert_eq!(g.axes[0].values.len(), 19);
    assert_eq!(g.axes[0].values[18], 90.0);
    assert_eq!(g.axes[0].values[3], 15.0);
    assert_eq!(g.axes[2].name, "wing.modes.q2.stiffness");
    assert_eq!(g.len(), 2 * 19 * 2 * 3);
    assert_eq!(spec.run.jobs, Some(2));
    assert_eq!(spec.trim.quantity, ThrustQuantity::ThrustCoefficient);
    // Charts default to every varied axis, and a map because tilt and speed both vary.
    assert_eq!(
        spec.charts.vs,
        ["tilt_deg", "speed_ratio", "wing.modes.q2.stiffness"]
    );
    assert!(spec.charts.map);

    // A point of the second case: base override, case override (integer into float) and the
    // parameter value all reach the model's type.
    let id = g.id_of(1, &[6, 1, 2]).unwrap();
    let point = g.point(id);
    let inputs = spec.point_inputs(&point, deserialize).unwrap();
    assert_eq!(inputs.tilt_deg, 30.0);
    assert_eq!(inputs.speed.value, 0.5);
    assert_eq!(inputs.trim.value, 0.0104);
    assert_eq!(inputs.aircraft.rotor.rotor_speed_rad_s, 50.0);
    assert_eq!(inputs.aircraft.inflow.wake_bending, 1.0);
    assert_eq!(inputs.aircraft.inflow.model, "peters_he");
    assert_eq!(
        inputs.aircraft.wing["modes"]["q2"]["stiffness"].as_float(),
        Some(4.0e6)
    );
    let first_case = spec
        .point_inputs(&g.point(g.id_of(0, &[0, 0, 0]).unwrap()), deserialize)
        .unwrap();
    assert_eq!(first_case.aircraft.inflow.model, "uniform");
    assert_eq!(first_case.aircraft.inflow.wake_bending, 0.0);
    spec.check_aircraft(deserialize).unwrap();
}

#[test]
fn the_design_example_message() {
    let text = with_inline(&BODY.replace("step = 5 }", "step = 0 }"));
    assert_eq!(
        one_error(&text),
        "sweeps/x.toml: grid.tilt_deg.step = 0: step must be > 0"
    );
}

#[test]
fn unknown_keys_are_errors_naming_the_key() {
    let text = with_inline(&BODY.replace("[run]\njobs = 2", "[run]\njobs = 2\nthreds = 4"));
    let msg = one_error(&text);
    assert!(msg.starts_with("sweeps/x.toml: run.threds"), "{msg}");
    assert!(msg.contains("unknown field"), "{msg}");
}

#[test]
fn unknown_override_paths_name_file_key_and_value() {
    let text = with_inline(&BODY.replace(
        "\"rotor.rotor_speed_rad_s\" = 50.0",
        "\"rotor.rotor_speed\" = 50.0",
    ));
    let msg = one_error(&text);
    assert!(
        msg.starts_with(
            "sweeps/x.toml: overrides.rotor.rotor_speed = 50.0: no key `rotor_speed` in `rotor`"
        ),
        "{msg}"
    );
    assert!(
        msg.contains("rotor_speed_rad_s"),
        "lists what exists: {msg}"
    );

    let text = with_inline(&BODY.replace("inflow.wake_bending = 1", "inflow.wake_bend = 1"));
    let msg = one_error(&text);
    assert!(
        msg.starts_with("sweeps/x.toml: case[1].overrides.inflow.wake_bend = 1: no key"),
        "{msg}"
    );

    let text = with_inline(&BODY.replace("\"inflow.model\" = \"uniform\"", "\"inflow.model\" = 3"));
    let msg = one_error(&text);
    assert!(
        msg.contains("case[0].overrides.inflow.model = 3: `inflow.model` is a string"),
        "{msg}"
    );

    let text = with_inline(&BODY.replace(
        "key = \"wing.modes.q2.stiffness\"",
        "key = \"wing.modes.q3.stiffness\"",
    ));
    let msg = one_error(&text);
    assert!(
        msg.contains("grid.parameter[0].key = \"wing.modes.q3.stiffness\": no key `q3`"),
        "{msg}"
    );
}

#[test]
fn exactly_one_speed_axis() {
    let text = with_inline(&BODY.replace(
        "speed_ratio = { values = [0.3, 0.5] }",
        "speed_ratio = { values = [0.3] }\nspeed_knots = { values = [100] }",
    ));
    let msg = one_error(&text);
    assert!(
        msg.contains("grid = [speed_ratio, speed_knots]: give exactly one speed axis"),
        "{msg}"
    );
    let text = with_inline(&BODY.replace(
        "speed_ratio = { values = [0.3, 0.5] }",
        "speed_m_s = { start = 0, stop = 100, step = 25 }",
    ));
    let spec = parse(&text).unwrap();
    assert_eq!(spec.grid.speed_unit, SpeedUnit::MetresPerSecond);
    assert_eq!(spec.grid.axes[1].values, [0.0, 25.0, 50.0, 75.0, 100.0]);
}

#[test]
fn the_former_speed_axis_name_is_refused_with_its_replacement() {
    // `grid.advance_ratio` was V/(Omega R); advance_ratio now means only mu.
    let text = with_inline(&BODY.replace(
        "speed_ratio = { values = [0.3, 0.5] }",
        "advance_ratio = { values = [0.3, 0.5] }",
    ));
    let msg = one_error(&text);
    assert!(msg.contains("sweeps/x.toml"), "{msg}");
    assert!(
        msg.contains("grid.advance_ratio = { values = [0.3, 0.5] }"),
        "{msg}"
    );
    assert!(msg.contains("write `speed_ratio = ...` instead"), "{msg}");
    assert!(msg.contains("mu = V cos(alpha_p)/(Omega R)"), "{msg}");
}

#[test]
fn axis_values_must_be_monotonic_and_ranges_sane() {
    let text = with_inline(&BODY.replace("values = [0.3, 0.5]", "values = [0.3, 0.5, 0.4]"));
    assert!(
        one_error(&text)
            .contains("grid.speed_ratio.values = [0.3, 0.5, 0.4]: values must be strictly")
    );
    let text = with_inline(&BODY.replace("stop = 90", "stop = -10"));
    assert!(one_error(&text).contains("grid.tilt_deg.stop = -10: stop must be >= start (0)"));
    // A stop off the step grid is not included; one within round-off is, exactly.
    let text = with_inline(&BODY.replace(
        "{ start = 0, stop = 90, step = 5 }",
        "{ start = 0, stop = 0.3, step = 0.1 }",
    ));
    assert_eq!(
        parse(&text).unwrap().grid.axes[0].values,
        [0.0, 0.1, 0.2, 0.3]
    );
    let text = with_inline(&BODY.replace(
        "{ start = 0, stop = 90, step = 5 }",
        "{ start = 0, stop = 12, step = 5 }",
    ));
    assert_eq!(parse(&text).unwrap().grid.axes[0].values, [0.0, 5.0, 10.0]);
}

#[test]
fn trim_schedule_interpolates_and_must_cover_the_grid() {
    let text = with_inline(&BODY.replace(
        "thrust_coefficient = 0.0104",
        "thrust_over_solidity = { tilt_deg = [0, 60, 90], values = [0.09, 0.06, 0.05] }",
    ));
    let spec = parse(&text).unwrap();
    assert_eq!(spec.trim.quantity, ThrustQuantity::ThrustOverSolidity);
    for (tilt, expected) in [
        (0.0, 0.09),
        (30.0, 0.075),
        (60.0, 0.06),
        (75.0, 0.055),
        (90.0, 0.05),
    ] {
        let got = spec.trim.target_at(tilt).value;
        assert!((got - expected).abs() < 1e-15, "{tilt}: {got}");
    }
    let text = with_inline(&BODY.replace(
        "thrust_coefficient = 0.0104",
        "thrust_coefficient = { tilt_deg = [0, 60], values = [0.01, 0.009] }",
    ));
    assert!(one_error(&text).contains("the grid's tilt 65 deg lies outside the schedule [0, 60]"));
    let text = with_inline(&BODY.replace(
        "thrust_coefficient = 0.0104",
        "thrust_coefficient = 0.01\nthrust_over_solidity = 0.08",
    ));
    assert!(one_error(&text).contains("trim: give exactly one of"));
}

#[test]
fn charts_are_checked_against_the_grid() {
    let text = with_inline(&format!("{BODY}\n[charts]\nvs = [\"speed\"]\n"));
    assert!(one_error(&text).contains("charts.vs[0] = \"speed\": not an axis of the grid"));
    let text = with_inline(&BODY.replace("values = [0.3, 0.5]", "values = [0.5]"))
        + "\n[charts]\nmap = true\n";
    assert!(one_error(&text).contains("charts.map = true: a tilt x speed map needs"));
    // Units: named values only, the error naming the file, key and value.
    let text = with_inline(&format!("{BODY}\n[charts]\ndamping = \"percent\"\n"));
    let error = one_error(&text);
    assert!(
        error.contains("charts.damping = \"percent\"") && error.contains("ratio_percent"),
        "{error}"
    );
    let text = with_inline(&format!("{BODY}\n[charts]\nfrequency = \"rpm\"\n"));
    assert!(one_error(&text).contains("charts.frequency = \"rpm\""));
    let text = with_inline(&format!(
        "{BODY}\n[charts]\ndamping = \"ratio_percent\"\nfrequency = \"per_rev\"\n"
    ));
    let spec = parse(&text).unwrap();
    assert_eq!(
        spec.charts.damping,
        tiltsweep::sweep::input::chart_units::DampingUnit::RatioPercent
    );
    assert_eq!(
        spec.charts.frequency,
        tiltsweep::sweep::input::chart_units::FrequencyUnit::PerRev
    );
}

#[test]
fn the_frequency_window_is_one_positive_top() {
    use tiltsweep::sweep::input::chart_units::FrequencyWindow;
    let window = |table: &str| parse(&with_inline(&format!("{BODY}\n[charts]\n{table}\n")));
    assert_eq!(
        parse(&with_inline(BODY)).unwrap().charts.frequency_window,
        FrequencyWindow::Auto
    );
    assert_eq!(
        window("max_frequency_per_rev = 3")
            .unwrap()
            .charts
            .frequency_window,
        FrequencyWindow::PerRev { max: 3.0 }
    );
    assert_eq!(
        window("max_frequency_hz = 25.5")
            .unwrap()
            .charts
            .frequency_window,
        FrequencyWindow::Hz { max: 25.5 }
    );
    assert_eq!(
        window("max_frequency_hz = inf")
            .unwrap()
            .charts
            .frequency_window,
        FrequencyWindow::All
    );
    let both = with_inline(&format!(
        "{BODY}\n[charts]\nmax_frequency_per_rev = 3.0\nmax_frequency_hz = 20.0\n"
    ));
    assert!(
        one_error(&both).contains("charts.max_frequency_hz = 20: give max_frequency_per_rev"),
        "{}",
        one_error(&both)
    );
    for bad in ["-1.0", "0.0", "nan"] {
        let text = with_inline(&format!(
            "{BODY}\n[charts]\nmax_frequency_per_rev = {bad}\n"
        ));
        let error = one_error(&text);
        assert!(
            error.contains("charts.max_frequency_per_rev")
                && error.contains("must be a number > 0"),
            "{bad}: {error}"
        );
    }
}

#[test]
fn the_hash_depends_on_the_resolved_specification_only() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("aircraft.toml"), AIRCRAFT).unwrap();
    let from_file = format!("aircraft = \"aircraft.toml\"\n{BODY}");
    std::fs::write(dir.path().join("a.toml"), &from_file).unwrap();
    let a = SweepSpec::from_file(&dir.path().join("a.toml")).unwrap();
    let inline = parse(&with_inline(BODY)).unwrap();
    assert_eq!(
        sweep_hash(&a),
        sweep_hash(&inline),
        "file and inline aircraft resolve alike"
    );
    assert_eq!(sweep_hash(&a).len(), 32);

    // Layout, comments, key order, quoting style, charts and jobs do not change it.
    let reformatted = BODY
        .replace(
            "[run]\njobs = 2",
            "[run]\njobs = 1   # fewer threads\n[charts]\nmap = false",
        )
        .replace(
            "tilt_deg = { start = 0, stop = 90, step = 5 }",
            "tilt_deg = {start=0.0,step=5.0,stop=90.0}",
        )
        .replace(
            "[overrides]\n\"rotor.rotor_speed_rad_s\" = 50.0",
            "[overrides]\nrotor.rotor_speed_rad_s = 50",
        );
    assert_eq!(
        sweep_hash(&parse(&with_inline(&reformatted)).unwrap()),
        sweep_hash(&a)
    );
    // The same grid given as values.
    let as_values = BODY.replace(
        "tilt_deg = { start = 0, stop = 90, step = 5 }",
        &format!(
            "tilt_deg = {{ values = [{}] }}",
            (0..19)
                .map(|i| format!("{}", 5 * i))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    );
    assert_eq!(
        sweep_hash(&parse(&with_inline(&as_values)).unwrap()),
        sweep_hash(&a)
    );

    // Anything that changes the results changes it.
    for changed in [
        BODY.replace("50.0", "50.5"),
        BODY.replace("0.0104", "0.0105"),
        BODY.replace("[0.3, 0.5]", "[0.3, 0.4]"),
        BODY.replace("name = \"uniform\"", "name = \"uniform2\""),
        BODY.replace("inflow.wake_bending = 1", "inflow.wake_bending = 2"),
        BODY.replace("[run]\njobs = 2", "[run]\nintegrator_steps = 720"),
    ] {
        assert_ne!(
            sweep_hash(&parse(&with_inline(&changed)).unwrap()),
            sweep_hash(&a),
            "{changed}"
        );
    }
}

#[test]
fn model_errors_are_attributed_to_the_aircraft_and_case() {
    let text = with_inline(
        &BODY
            .replace("values = [1.0e6, 2.0e6, 4.0e6]", "values = [1.0e6]")
            .replace(
                "\"rotor.rotor_speed_rad_s\" = 50.0",
                "\"rotor.rotor_speed_rad_s\" = 65.0",
            ),
    );
    let spec = parse(&text).unwrap();
    let err = spec.check_aircraft(deserialize).unwrap_err();
    assert_eq!(err.issues.len(), 2, "one per case: {err}");
    let msg = err.to_string();
    assert!(
        msg.contains("[aircraft] (case \"uniform\" of sweeps/x.toml): rotor.rotor_speed_rad_s = 65: tip Mach number above 1"),
        "{msg}"
    );
}

#[test]
fn aircraft_file_errors_name_the_aircraft_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.toml"), "[rotor]\nradius_m = = 3\n").unwrap();
    let sweep = dir.path().join("s.toml");
    std::fs::write(&sweep, format!("aircraft = \"bad.toml\"\n{BODY}")).unwrap();
    let msg = SweepSpec::from_file(&sweep).unwrap_err().to_string();
    assert!(msg.contains("bad.toml: rotor.radius_m"), "{msg}");
    std::fs::write(&sweep, format!("aircraft = \"missing.toml\"\n{BODY}")).unwrap();
    let msg = SweepSpec::from_file(&sweep).unwrap_err().to_string();
    assert!(
        msg.contains("s.toml: aircraft = \"missing.toml\": cannot read"),
        "{msg}"
    );
}

#[test]
fn key_paths_name_array_elements_by_name_or_index() {
    let mut v: toml::Value = toml::from_str(
        "[wing]\n[[wing.modes]]\nname = \"q1\"\nstiffness = 1.0\n[[wing.modes]]\nname = \"q2\"\nstiffness = 2.0\n",
    )
    .unwrap();
    tiltsweep::sweep::input::keypath::set_existing(
        &mut v,
        "wing.modes.q2.stiffness",
        &toml::Value::Float(5.0),
    )
    .unwrap();
    tiltsweep::sweep::input::keypath::set_existing(
        &mut v,
        "wing.modes.0.stiffness",
        &toml::Value::Float(7.0),
    )
    .unwrap();
    assert_eq!(v["wing"]["modes"][1]["stiffness"].as_float(), Some(5.0));
    assert_eq!(v["wing"]["modes"][0]["stiffness"].as_float(), Some(7.0));
    let err = tiltsweep::sweep::input::keypath::set_existing(
        &mut v,
        "wing.modes.p.stiffness",
        &toml::Value::Float(1.0),
    )
    .unwrap_err();
    assert!(err.contains("`p` is neither an index"), "{err}");
}
