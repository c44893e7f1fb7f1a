//! `tiltsweep tui --set KEY=VALUE`: the override goes into the study's `[overrides]` (so the
//! study runs with it and a save keeps it), replaces the study's own value of the key, and a bad
//! one is refused naming the key and the value.
#![allow(clippy::unwrap_used)]

use crate::support::sweep_on_baseline;
use std::path::Path;
use tiltsweep::sweep::input::keypath;
use tiltsweep::tui::setup::Setup;

const STUDY: &str = "[grid]\ntilt_deg = { values = [0, 90] }\nspeed_ratio = { values = [0.2] }\n\
    [overrides]\n\"rotor.rotor_speed_rad_s\" = 46.0\n[trim]\nthrust_over_solidity = 0.08\n";

#[test]
fn overrides_are_written_into_the_study_and_validated() {
    let text = sweep_on_baseline(STUDY);
    let setup = Setup::from_text(&text, "study.toml", Path::new(".")).unwrap();
    let with = setup
        .clone()
        .with_overrides(&[
            ("rotor.rotor_speed_rad_s".into(), toml::Value::Float(50.0)),
            ("wing.modes.q1.mass".into(), toml::Value::Float(5000.0)),
        ])
        .unwrap();
    let spec = with.spec();
    assert_eq!(
        keypath::number_at(&spec.aircraft, "rotor.rotor_speed_rad_s"),
        Some(50.0)
    );
    assert_eq!(
        keypath::number_at(&spec.aircraft, "wing.modes.q1.mass"),
        Some(5000.0)
    );
    assert!(
        spec.overrides
            .iter()
            .any(|(k, v)| k == "wing.modes.q1.mass" && *v == toml::Value::Float(5000.0)),
        "{:?}",
        spec.overrides
    );
    // Without overrides the study is unchanged.
    assert_eq!(
        keypath::number_at(&setup.spec().aircraft, "rotor.rotor_speed_rad_s"),
        Some(46.0)
    );
    let err = setup
        .clone()
        .with_overrides(&[("rotor.radius_m".into(), toml::Value::Float(-1.0))])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("rotor.radius_m") && err.contains("-1"),
        "{err}"
    );
    let err = setup
        .with_overrides(&[("rotor.colour".into(), toml::Value::Float(1.0))])
        .unwrap_err()
        .to_string();
    assert!(err.contains("rotor.colour"), "{err}");
}
