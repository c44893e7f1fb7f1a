//! Wing checks at system level (MODEL.md section 6, wing). Cantilever frequencies with and
//! without tip mass against the closed forms are `tests/model/wing_beam.rs`
//! (`cantilever_bending_frequencies_in_both_planes`, `torsion_frequencies_and_second_order_convergence`,
//! `cantilever_with_tip_mass_frequency_equation`) and the modal shapes `tests/model/wing_modal.rs`.
//! Here: `assets/aircraft/baseline_beam.toml` has the modal baseline's tip stiffnesses, and a
//! beam wing reduced to its first modes and a modal wing built from those modes give the same
//! coupled Floquet modes of the whole aircraft.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::linear::nalgebra_of;
use crate::support::{BASELINE, BASELINE_BEAM, load_aircraft as load};
use nalgebra::DMatrix;
use tiltsweep::analysis::modes::{PointAnalysis, PointSettings, PointWorkspace, analyze_point};
use tiltsweep::model::aircraft::AircraftSpec;
use tiltsweep::model::system::{FlightCondition, Model};
use tiltsweep::model::wing::{ModalWingSpec, WingModeSpec, WingSpec};

/// The 6-node beam's static tip stiffnesses equal Table 1's K_q1, K_q2, K_p (the modal
/// baseline's stiffnesses): 1 / (T K^-1 T^T)_ii for a tip force along z, x and a tip moment about
/// y. Hermite/linear elements represent the static cantilever solutions exactly: round-off.
#[test]
fn beam_baseline_has_the_modal_baseline_tip_stiffnesses() {
    let (beam, _) = load(BASELINE_BEAM);
    let (modal, _) = load(BASELINE);
    let structure = beam.wing.as_ref().unwrap().build().unwrap();
    assert_eq!(
        structure.n_dofs(),
        30,
        "6 nodes, root clamped: 5 x 6 coordinates"
    );
    let k_inv = nalgebra_of(structure.stiffness())
        .cholesky()
        .unwrap()
        .inverse();
    let c: DMatrix<f64> = &nalgebra_of(structure.tip_motion_matrix())
        * k_inv
        * nalgebra_of(structure.tip_motion_matrix()).transpose();
    let Some(WingSpec::Modal(m)) = modal.wing.as_ref() else {
        panic!("modal baseline")
    };
    for (index, mode) in [(2, "q1"), (0, "q2"), (4, "p")] {
        let k_modal = m.modes.iter().find(|x| x.name == mode).unwrap().stiffness;
        let k_beam = 1.0 / c[(index, index)];
        assert!(
            (k_beam / k_modal - 1.0).abs() < 1e-10,
            "{mode}: beam {k_beam} vs modal {k_modal}"
        );
    }
}

fn analyze(spec: &AircraftSpec, base: &std::path::Path, cond: &FlightCondition) -> PointAnalysis {
    let model = Model::new(spec, base).unwrap();
    let settings = PointSettings::for_model(&model);
    let mut ws = PointWorkspace::new(&model);
    analyze_point(
        &model,
        cond,
        spec.target_thrust_coefficient(),
        &settings,
        None,
        &mut ws,
    )
    .unwrap()
}

/// The baseline with the 6-node beam wing reduced to its first 5 modes, against a modal wing
/// whose modes are those 5 (generalized mass 1, stiffness omega^2, damping 2 zeta omega, tip
/// shape the columns of T Phi): the residual sees the same wing matrices and tip map, so trim and
/// every coupled Floquet mode must agree to the trim tolerance (1e-9 residual) and round-off.
/// Wing strip aerodynamics is off in both: a modal wing distributes its sections along the
/// cantilever's first mode, not along the beam's modes, so only the structure is compared.
#[test]
fn reduced_beam_wing_and_its_modal_equivalent_give_the_same_coupled_modes() {
    let (mut beam, base) = load(BASELINE_BEAM);
    let Some(WingSpec::Beam(b)) = beam.wing.as_mut() else {
        panic!("beam baseline")
    };
    b.reduce_to_modes = Some(5);
    b.aerodynamics = false;
    let structure = beam.wing.as_ref().unwrap().build().unwrap();
    let n = structure.n_dofs();
    let modes: Vec<WingModeSpec> = (0..n)
        .map(|k| {
            let mut tip = [0.0; 6];
            for (j, t) in tip.iter_mut().enumerate() {
                *t = structure.tip_motion_matrix()[(j, k)];
            }
            for l in 0..n {
                if l != k {
                    assert!(structure.mass()[(k, l)].abs() < 1e-12);
                    assert!(structure.stiffness()[(k, l)].abs() < 1e-6);
                    assert!(structure.damping()[(k, l)].abs() < 1e-9);
                }
            }
            WingModeSpec {
                name: structure.dof_names()[k]
                    .trim_start_matches("wing.")
                    .to_string(),
                mass: Some(structure.mass()[(k, k)]),
                stiffness: structure.stiffness()[(k, k)],
                damping: Some(structure.damping()[(k, k)]),
                shape: None,
                tip_shape: Some(tip),
                ..WingModeSpec::default()
            }
        })
        .collect();
    let mut modal = beam.clone();
    modal.wing = Some(WingSpec::Modal(ModalWingSpec {
        span_m: structure.span_m(),
        modes,
        aerodynamics: false,
        aero: None,
        calibration_tilt_deg: None,
    }));
    let cond = FlightCondition::steady(30.0, 0.4);
    let a = analyze(&beam, &base, &cond);
    let b = analyze(&modal, &base, &cond);
    assert_eq!(a.modes.len(), b.modes.len());
    assert!((a.trim.controls.collective - b.trim.controls.collective).abs() < 1e-9);
    for (x, y) in a.modes.iter().zip(&b.modes) {
        assert!(
            (x.frequency_hz - y.frequency_hz).abs() < 1e-7
                && (x.damping_per_s - y.damping_per_s).abs() < 1e-7,
            "beam {} {:.6} Hz {:.6}/s vs modal {} {:.6} Hz {:.6}/s",
            x.label,
            x.frequency_hz,
            x.damping_per_s,
            y.label,
            y.frequency_hz,
            y.damping_per_s
        );
    }
}

/// Every mode of a baseline point stores the family of the coordinate group its label names,
/// set from the coordinates' identities; it agrees with the label's text, and a record written
/// before the family was stored is read back with the family of its label.
#[test]
fn baseline_modes_store_the_family_of_their_label_group() {
    use tiltsweep::analysis::modes::ModeFamily;
    let (spec, base) = load(BASELINE);
    let point = analyze(&spec, &base, &FlightCondition::steady(30.0, 0.4));
    let mut families = Vec::new();
    for mode in &point.modes {
        let family = mode.family.expect("a new mode stores its family");
        assert_eq!(
            family,
            ModeFamily::of_legacy_label(&mode.label),
            "{}",
            mode.label
        );
        assert_eq!(mode.family(), family);
        if !families.contains(&family) {
            families.push(family);
        }
    }
    for family in [ModeFamily::Flap, ModeFamily::Lag, ModeFamily::Wing] {
        assert!(
            families.contains(&family),
            "{family:?} missing: {families:?}"
        );
    }
    let mut old = serde_json::to_value(&point.modes[0]).unwrap();
    assert!(old.get("family").is_some());
    old.as_object_mut().unwrap().remove("family");
    let old: tiltsweep::analysis::modes::ModeReport = serde_json::from_value(old).unwrap();
    assert_eq!(old.family, None);
    assert_eq!(old.family(), point.modes[0].family.unwrap());
}

/// Every participation group of a point stores its kind, set from the coordinates'
/// identities: on the modal baseline and on the beam baseline (whose node DOFs are grouped by
/// motion) it is the kind the group's name is written for. A record is stored with
/// `[name, share, kind]`, and one written before the kind was stored (`[name, share]`) is read
/// back with the kind of its name.
#[test]
fn participation_groups_store_their_kind() {
    use tiltsweep::analysis::modes::{GroupKind, ModeReport};
    for (aircraft, condition) in [
        (BASELINE, FlightCondition::steady(30.0, 0.4)),
        (BASELINE_BEAM, FlightCondition::steady(60.0, 0.3)),
    ] {
        let (spec, base) = load(aircraft);
        let point = analyze(&spec, &base, &condition);
        let mut kinds = Vec::new();
        for mode in &point.modes {
            assert!(!mode.participation_groups.is_empty(), "{aircraft}");
            for group in &mode.participation_groups {
                assert_eq!(
                    group.kind,
                    GroupKind::of_legacy_name(&group.name),
                    "{aircraft}: {}",
                    group.name
                );
                if !kinds.contains(&group.kind) {
                    kinds.push(group.kind);
                }
            }
            let mut stored = serde_json::to_value(mode).unwrap();
            let entries = stored["participation_groups"].as_array_mut().unwrap();
            for entry in entries.iter_mut() {
                let entry = entry.as_array_mut().unwrap();
                assert_eq!(entry.len(), 3, "{entry:?}");
                entry.pop();
            }
            let old: ModeReport = serde_json::from_value(stored).unwrap();
            assert_eq!(&old, mode, "{aircraft}: an old record reads back the same");
        }
        let expected: &[GroupKind] = if aircraft == BASELINE {
            &[GroupKind::Flap, GroupKind::Lag, GroupKind::Wing]
        } else {
            &[GroupKind::Flap, GroupKind::Lag, GroupKind::BeamMotion]
        };
        for kind in expected {
            assert!(
                kinds.contains(kind),
                "{aircraft}: {kind:?} missing: {kinds:?}"
            );
        }
    }
}
