//! Wing from hub modes (`src/model/wing/hub_modes.rs`): a unit-coordinate hub mode gives
//! `sqrt(K / M)` and the right tip motion; units and damping kinds convert as documented; the
//! deck's axis order follows from the XV-15 modes' dominant components and maps to ours
//! consistently with our bending-slope signs; bad input names file, key and value.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use tiltsweep::model::units::{KG_PER_SLUG, M_PER_FT};
use tiltsweep::model::wing::WingSpec;
use tiltsweep::model::wing::hub_modes::{DeckAxes, HubModeWingSpec, dominant_component};

fn wing(units: &str, damping_kind: &str, axes: &str, modes: &str) -> WingSpec {
    let text = format!(
        r#"
model = "hub_modes"
units = "{units}"
damping_kind = "{damping_kind}"
deck_axes = "{axes}"
span_m = 4.0
{modes}
"#
    );
    toml::from_str(&text).unwrap()
}

const ONE_MODE: &str = r#"
[[modes]]
name = "m1"
frequency_hz = 5.0
mass = 200.0
damping = 0.04
displacement = [0.0, 0.0, 1.0]
rotation = [0.0, 0.0, 0.0]
"#;

#[test]
fn unit_hub_mode_gives_its_frequency_and_tip_motion() {
    let w = wing("si", "ratio", "x_aft_y_right_z_up", ONE_MODE);
    let s = w.build().unwrap();
    let modes = s.natural_modes().unwrap();
    let f = modes.frequencies_rad_s[0] / (2.0 * std::f64::consts::PI);
    assert!((f - 5.0).abs() < 1e-12, "{f}");
    assert!((s.mass()[(0, 0)] - 200.0).abs() < 1e-12);
    let omega = 2.0 * std::f64::consts::PI * 5.0;
    assert!((s.stiffness()[(0, 0)] - 200.0 * omega * omega).abs() < 1e-6);
    // zeta = 0.04: C = 2 zeta M omega.
    assert!((s.damping()[(0, 0)] - 2.0 * 0.04 * 200.0 * omega).abs() < 1e-9);
    let tip: Vec<f64> = (0..6).map(|i| s.tip_motion_matrix()[(i, 0)]).collect();
    assert_eq!(tip, vec![0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    // Structural damping g = 0.04 is zeta = 0.02.
    let g = wing("si", "structural", "x_aft_y_right_z_up", ONE_MODE)
        .build()
        .unwrap();
    assert!((g.damping()[(0, 0)] - 0.04 * 200.0 * omega).abs() < 1e-9);
}

#[test]
fn english_units_scale_mass_and_rotation_but_not_displacement() {
    let modes = r#"
[[modes]]
name = "m1"
frequency_hz = 6.0
mass = 100.0
damping = 0.0
displacement = [0.3, -0.2, 1.0]
rotation = [0.1, 0.2, -0.05]
"#;
    let s = wing("ft_slug_lb", "ratio", "x_aft_y_right_z_up", modes)
        .build()
        .unwrap();
    assert!((s.mass()[(0, 0)] - 100.0 * KG_PER_SLUG).abs() < 1e-9);
    let tip: Vec<f64> = (0..6).map(|i| s.tip_motion_matrix()[(i, 0)]).collect();
    let expected = [
        0.3,
        -0.2,
        1.0,
        0.1 / M_PER_FT,
        0.2 / M_PER_FT,
        -0.05 / M_PER_FT,
    ];
    for (a, b) in tip.iter().zip(expected) {
        assert!((a - b).abs() < 1e-12, "{tip:?}");
    }
    // The frequency does not depend on units.
    let f = s.natural_modes().unwrap().frequencies_rad_s[0] / (2.0 * std::f64::consts::PI);
    assert!((f - 6.0).abs() < 1e-12);
}

#[test]
fn body_axes_and_mirrored_left_wing_map_as_documented() {
    let modes = r#"
[[modes]]
name = "m1"
frequency_hz = 6.0
mass = 1.0
displacement = [1.0, 2.0, 3.0]
rotation = [4.0, 5.0, 6.0]
"#;
    let tip = |axes: &str| {
        let s = wing("si", "ratio", axes, modes).build().unwrap();
        (0..6)
            .map(|i| s.tip_motion_matrix()[(i, 0)])
            .collect::<Vec<f64>>()
    };
    assert_eq!(
        tip("x_forward_y_right_z_down"),
        vec![-1.0, 2.0, -3.0, -4.0, 5.0, -6.0]
    );
    assert_eq!(
        tip("x_forward_y_left_z_up"),
        vec![-1.0, 2.0, 3.0, 4.0, -5.0, -6.0]
    );
    // A proper rotation keeps the rotation of a rigid offset: d = theta x r is preserved when
    // both d and theta map with the same proper rotation (det = +1); under the mirror the
    // pseudo-vector's extra sign keeps it too. Check d = theta x r for a rigid offset r.
    for axes in [DeckAxes::XForwardYRightZDown, DeckAxes::XForwardYLeftZUp] {
        let (ds, rs) = (axes.displacement_signs(), axes.rotation_signs());
        let theta = [0.1, -0.3, 0.2];
        let r = [1.5, 0.2, -0.7];
        let cross = |a: [f64; 3], b: [f64; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        let d = cross(theta, r);
        let map = |s: [f64; 3], v: [f64; 3]| [s[0] * v[0], s[1] * v[1], s[2] * v[2]];
        let d_ours = cross(map(rs, theta), map(ds, r));
        let expected = map(ds, d);
        for k in 0..3 {
            assert!((d_ours[k] - expected[k]).abs() < 1e-15, "{axes:?}");
        }
    }
}

fn xv15(file: &str) -> HubModeWingSpec {
    let text = std::fs::read_to_string(format!(
        "{}/assets/aircraft/{file}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let value: toml::Value = toml::from_str(&text).unwrap();
    match value["wing"].clone().try_into::<WingSpec>().unwrap() {
        WingSpec::HubModes(h) => h,
        other => panic!("not a hub-mode wing: {other:?}"),
    }
}

/// The deck's component order: the beam modes move the hub mostly along component 3 (vertical),
/// the symmetric chord mode along component 1 (fore-aft), the torsion modes rotate it mostly
/// about component 2 (the span): so (1, 2, 3) = (fore-aft, span, vertical). In our axes a beam
/// mode has theta_x with the sign of u_z (theta_x = +dw/dy) and a chord mode theta_z against
/// u_x (theta_z = -dv/dy): the mapping keeps both.
#[test]
fn xv15_deck_axes_follow_from_the_dominant_components() {
    for file in [
        "xv15_thick_symmetric.toml",
        "xv15_thick_antisymmetric.toml",
        "xv15_thin_symmetric.toml",
        "xv15_thin_antisymmetric.toml",
    ] {
        let w = xv15(file);
        let modal = w.to_modal();
        for (deck, ours) in w.modes.iter().zip(&modal.modes) {
            let tip = ours.tip_shape.unwrap();
            let (d, r) = (deck.displacement, deck.rotation);
            if deck.name.ends_with("beam") {
                assert_eq!(dominant_component(d), 2, "{file} {}", deck.name);
                if deck.name.starts_with("sym") {
                    assert_eq!(dominant_component(r), 0, "{file} {}", deck.name);
                }
                assert!(
                    tip[3] * tip[2] > 0.0,
                    "{file} {}: theta_x vs u_z",
                    deck.name
                );
            }
            if deck.name.ends_with("torsion") && deck.frequency_hz != 7.075 {
                assert_eq!(dominant_component(r), 1, "{file} {}", deck.name);
            }
            if deck.name == "sym_chord" || deck.name == "antisym_chord" && file.contains("thin") {
                assert_eq!(dominant_component(d), 0, "{file} {}", deck.name);
                assert!(
                    tip[5] * tip[0] < 0.0,
                    "{file} {}: theta_z vs u_x",
                    deck.name
                );
            }
        }
    }
    // The thick wing's antisymmetric modes at 7.075 Hz ("torsion" in the transcription) and
    // 8.703 Hz ("chord") look swapped: 7.075 Hz moves the hub fore and aft like a chord mode,
    // with the chord mode's sign of yaw, and 8.703 Hz rotates it in pitch like a torsion mode.
    let thick = xv15("xv15_thick_antisymmetric.toml");
    let m7 = thick
        .modes
        .iter()
        .find(|m| m.frequency_hz == 7.075)
        .unwrap();
    let m8 = thick
        .modes
        .iter()
        .find(|m| m.frequency_hz == 8.703)
        .unwrap();
    assert_eq!(dominant_component(m7.displacement), 0);
    assert!(m7.displacement[0] * m7.rotation[2] < 0.0);
    assert_eq!(dominant_component(m8.rotation), 1);
}

#[test]
fn bad_hub_modes_name_the_key_and_value() {
    let modes = r#"
[[modes]]
name = "m1"
frequency_hz = -2.0
mass = 100.0
damping = 3.0
displacement = [0.0, 0.0, 0.0]
rotation = [0.0, 0.0, 0.0]
"#;
    let w = wing(
        "ft_slug_lb",
        "structural",
        "x_forward_y_right_z_down",
        modes,
    );
    let err = w.build_in("xv.toml", "wing").unwrap_err().to_string();
    assert!(
        err.contains("xv.toml: wing.modes[0].frequency_hz = -2"),
        "{err}"
    );
    assert!(
        err.contains("wing.modes[0].damping = 3: must lie in [0, 2]"),
        "{err}"
    );
    assert!(err.contains("wing.modes[0].displacement"), "{err}");
    let bad: Result<WingSpec, _> = toml::from_str(
        "model = \"hub_modes\"\nunits = \"furlongs\"\ndamping_kind = \"ratio\"\ndeck_axes = \"x_aft_y_right_z_up\"\nspan_m = 1.0\nmodes = []",
    );
    let text = bad.unwrap_err().to_string();
    assert!(text.contains("furlongs"), "{text}");
}
