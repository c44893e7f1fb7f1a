//! The `[wing]` table: parsing of both models, unknown keys, and validation errors that name
//! file, key and value.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use serde::Deserialize;
use tiltsweep::model::input::{InputError, Validator, from_toml_error};
use tiltsweep::model::wing::{BeamDampingSpec, WingShapeKind, WingSpec};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Document {
    wing: WingSpec,
}

const FILE: &str = "assets/aircraft/test.toml";

fn parse(source: &str) -> Result<WingSpec, InputError> {
    toml::from_str::<Document>(source)
        .map(|d| d.wing)
        .map_err(|e| from_toml_error(FILE, source, &e))
}

fn validate(spec: &WingSpec) -> Result<(), InputError> {
    let mut v = Validator::new(FILE);
    spec.validate(&mut v, "wing");
    v.finish()
}

const MODAL: &str = r#"
[wing]
model = "modal"
span_m = 5.09
aerodynamics = true

[[wing.modes]]
name = "q1"
mass = 1200.0
stiffness = 9.2e6
damping = 9030.0
shape = "vertical_bending"

[[wing.modes]]
name = "q2"
mass = 2100
stiffness = 2.5e7
damping = 27300
tip_shape = [1.0, 0.0, 0.0, 0.0, 0.0, -0.27]

[[wing.modes]]
name = "p"
mass = 60.0
stiffness = 1.8e6
damping = 955.0
shape = "torsion"

[wing.aero]
chord_m = 1.6
lift_slope_per_rad = 5.7
incidence_deg = 1.0
elastic_axis_aft_of_quarter_chord_m = 0.1
"#;

const BEAM: &str = r#"
[wing]
model = "beam"
span_m = 5.09
elements = 5
tip_mass_kg = 400.0
tip_inertia_kg_m2 = [100.0, 16380.0, 200.0]
reduce_to_modes = 4
damping = { kind = "modal", ratio = 0.02 }

[[wing.property_table]]
station_m = 0.0
mass_per_length_kg_m = 150.0
ei_vertical_n_m2 = 3.0e6
ei_chordwise_n_m2 = 1.2e7
gj_n_m2 = 9.0e5
ea_n = 1.0e9
torsional_inertia_kg_m = 8.0

[[wing.property_table]]
station_m = 5.09
mass_per_length_kg_m = 100.0
ei_vertical_n_m2 = 2.0e6
ei_chordwise_n_m2 = 0.8e7
gj_n_m2 = 6.0e5
ea_n = 0.7e9
torsional_inertia_kg_m = 5.0
cg_aft_of_elastic_axis_m = 0.05
"#;

#[test]
fn modal_wing_parses_and_builds() {
    let spec = parse(MODAL).unwrap();
    validate(&spec).unwrap();
    let WingSpec::Modal(modal) = &spec else {
        panic!("not modal")
    };
    assert_eq!(modal.modes.len(), 3);
    assert_eq!(modal.modes[0].shape, Some(WingShapeKind::VerticalBending));
    assert_eq!(modal.modes[1].mass, Some(2100.0));
    assert!(
        modal.aero.as_ref().unwrap().pitch_rate_term,
        "defaults to true"
    );
    let wing = spec.build().unwrap();
    assert_eq!(wing.dof_names(), ["wing.q1", "wing.q2", "wing.p"]);
    assert!(wing.has_aerodynamics());
    assert_eq!(wing.tip_motion_matrix()[(5, 1)], -0.27);
    // Round trip through TOML.
    let text = toml::to_string(&Document2 { wing: spec.clone() }).unwrap();
    assert_eq!(parse(&text).unwrap(), spec);
}

#[derive(serde::Serialize)]
struct Document2 {
    wing: WingSpec,
}

#[test]
fn beam_wing_parses_and_builds() {
    let spec = parse(BEAM).unwrap();
    validate(&spec).unwrap();
    let WingSpec::Beam(beam) = &spec else {
        panic!("not beam")
    };
    assert_eq!(beam.damping, Some(BeamDampingSpec::Modal { ratio: 0.02 }));
    assert_eq!(
        beam.property_table.as_ref().unwrap()[1]
            .section
            .cg_aft_of_elastic_axis_m,
        0.05
    );
    let wing = spec.build().unwrap();
    assert_eq!(wing.n_dofs(), 4);
    assert!(!wing.has_aerodynamics());
    let text = toml::to_string(&Document2 { wing: spec.clone() }).unwrap();
    assert_eq!(parse(&text).unwrap(), spec);
}

#[test]
fn unknown_keys_are_errors_that_name_the_key() {
    let source = MODAL.replace("shape = \"torsion\"", "shape = \"torsion\"\nstifness = 3.0");
    let err = parse(&source).unwrap_err();
    let text = err.to_string();
    // The message names the file, the table, the unknown key and the sub-table it sits in.
    assert!(
        text.contains(FILE)
            && text.contains("[wing]")
            && text.contains("stifness")
            && text.contains("in `modes`"),
        "{text}"
    );
    let source = BEAM.replace("elements = 5", "elements = 5\nnodes = 6");
    let text = parse(&source).unwrap_err().to_string();
    assert!(text.contains("nodes"), "{text}");
    let source = MODAL.replace("model = \"modal\"", "model = \"plate\"");
    let text = parse(&source).unwrap_err().to_string();
    assert!(text.contains("plate"), "{text}");
    let source = MODAL.replace("shape = \"torsion\"", "shape = \"twist\"");
    let text = parse(&source).unwrap_err().to_string();
    assert!(text.contains("twist"), "{text}");
}

fn issues(spec: &WingSpec) -> Vec<(String, String, String)> {
    validate(spec)
        .unwrap_err()
        .issues
        .into_iter()
        .map(|i| {
            assert_eq!(i.file, FILE);
            (i.key, i.value, i.message)
        })
        .collect()
}

fn has(issues: &[(String, String, String)], key: &str, value: &str) -> bool {
    issues.iter().any(|(k, v, _)| k == key && v == value)
}

#[test]
fn unphysical_modal_values_name_file_key_and_value() {
    let source = MODAL
        .replace("stiffness = 2.5e7", "stiffness = -2.5e7")
        .replace("name = \"p\"", "name = \"q1\"")
        .replace("damping = 955.0\nshape = \"torsion\"", "damping = -1.0")
        .replace("chord_m = 1.6", "chord_m = 0.0")
        .replace("span_m = 5.09", "span_m = inf");
    let found = issues(&parse(&source).unwrap());
    assert!(
        has(&found, "wing.modes[1].stiffness", "-25000000"),
        "{found:?}"
    );
    assert!(has(&found, "wing.modes[2].name", "\"q1\""), "{found:?}");
    assert!(has(&found, "wing.modes[2].damping", "-1"), "{found:?}");
    assert!(
        found
            .iter()
            .any(|(k, _, m)| k == "wing.modes[2].shape" && m.contains("missing"))
    );
    assert!(has(&found, "wing.aero.chord_m", "0"), "{found:?}");
    assert!(has(&found, "wing.span_m", "inf"), "{found:?}");
    // Aerodynamics switched on without a section.
    let source = MODAL.split("[wing.aero]").next().unwrap().to_string();
    let found = issues(&parse(&source).unwrap());
    assert!(has(&found, "wing.aerodynamics", "true"), "{found:?}");
    // Both shape forms at once.
    let source = MODAL.replace(
        "shape = \"vertical_bending\"",
        "shape = \"vertical_bending\"\ntip_shape = [0, 0, 1, 0, 0, 0]",
    );
    let found = issues(&parse(&source).unwrap());
    assert!(
        found.iter().any(|(k, _, _)| k == "wing.modes[0].tip_shape"),
        "{found:?}"
    );
}

#[test]
fn unphysical_beam_values_name_file_key_and_value() {
    let source = BEAM
        .replace("elements = 5", "elements = 0")
        .replace("reduce_to_modes = 4", "reduce_to_modes = 40")
        .replace("ratio = 0.02", "ratio = 1.5")
        .replace("station_m = 5.09", "station_m = 4.0")
        .replace("gj_n_m2 = 6.0e5", "gj_n_m2 = 0.0")
        .replace("tip_mass_kg = 400.0", "tip_mass_kg = -400.0");
    let found = issues(&parse(&source).unwrap());
    assert!(has(&found, "wing.elements", "0"), "{found:?}");
    assert!(has(&found, "wing.reduce_to_modes", "40"), "{found:?}");
    assert!(has(&found, "wing.damping.ratio", "1.5"), "{found:?}");
    assert!(
        has(&found, "wing.property_table[1].station_m", "4"),
        "{found:?}"
    );
    assert!(
        has(&found, "wing.property_table[1].gj_n_m2", "0"),
        "{found:?}"
    );
    assert!(has(&found, "wing.tip_mass_kg", "-400"), "{found:?}");
    // build_in reports the same issues with the caller's file and prefix.
    let spec = parse(&source).unwrap();
    let err = spec.build_in("other.toml", "aircraft.wing").unwrap_err();
    assert!(
        err.issues
            .iter()
            .all(|i| i.file == "other.toml" && i.key.starts_with("aircraft.wing."))
    );
    // Neither uniform properties nor a table.
    let source = BEAM
        .split("[[wing.property_table]]")
        .next()
        .unwrap()
        .to_string();
    let found = issues(&parse(&source).unwrap());
    assert!(
        found
            .iter()
            .any(|(k, _, m)| k == "wing.properties" && m.contains("missing")),
        "{found:?}"
    );
}
