//! Modal wing: named shapes against the cantilever's closed forms and the beam, and a modal
//! wing built from a beam's first modes against the beam itself.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use crate::support::beam::UniformBeam;
use crate::support::linear::nalgebra_of;
use nalgebra::DMatrix;
use tiltsweep::model::wing::{
    BeamWingSpec, ModalWingSpec, WingModeSpec, WingMotion, WingShapeKind, WingSpec, WingStructure,
    cantilever_first_mode, cantilever_first_root,
};

/// The uniform beam of these tests; the modal wings take its span.
const BEAM: UniformBeam = UniformBeam {
    span_m: 5.09,
    mass_kg_m: 150.0,
    ei_vertical: 3.0e6,
    ei_chordwise: 1.2e7,
    gj: 9.0e5,
    ea: 1e10,
    torsional_inertia: 8.0,
    cg_aft_m: 0.0,
};
const SPAN_M: f64 = BEAM.span_m;
const MASS_KG_M: f64 = BEAM.mass_kg_m;
const EI_VERTICAL: f64 = BEAM.ei_vertical;
const EI_CHORDWISE: f64 = BEAM.ei_chordwise;
const TORSIONAL_INERTIA: f64 = BEAM.torsional_inertia;

fn beam_spec(elements: usize, tip_mass_kg: f64) -> BeamWingSpec {
    BEAM.spec(elements, tip_mass_kg, [40.0, 120.0, 60.0])
}

fn mode(name: &str, mass: f64, stiffness: f64, shape: WingShapeKind) -> WingModeSpec {
    WingModeSpec {
        name: name.into(),
        mass: Some(mass),
        stiffness,
        damping: Some(0.0),
        shape: Some(shape),
        tip_shape: None,
        ..WingModeSpec::default()
    }
}

fn modal(modes: Vec<WingModeSpec>) -> WingStructure {
    WingSpec::Modal(ModalWingSpec {
        span_m: SPAN_M,
        modes,
        aerodynamics: false,
        aero: None,
        calibration_tilt_deg: None,
    })
    .build()
    .unwrap()
}

/// Tip receptance `T (K - omega^2 M)^-1 T^T` (6 x 6), by a direct solve.
fn tip_receptance(wing: &WingStructure, omega: f64) -> DMatrix<f64> {
    let dynamic = &nalgebra_of(wing.stiffness()) - &nalgebra_of(wing.mass()) * (omega * omega);
    let solved = dynamic
        .lu()
        .solve(&nalgebra_of(wing.tip_motion_matrix()).transpose())
        .unwrap();
    &nalgebra_of(wing.tip_motion_matrix()) * solved
}

#[test]
fn modal_wing_from_beam_modes_reproduces_frequencies_and_tip_response() {
    let beam = WingSpec::Beam(beam_spec(5, 300.0)).build().unwrap();
    let modes = beam.natural_modes().unwrap();
    let kept = 4;
    let modal_modes: Vec<WingModeSpec> = (0..kept)
        .map(|j| {
            let tip =
                &nalgebra_of(beam.tip_motion_matrix()) * nalgebra_of(modes.shapes()).column(j);
            WingModeSpec {
                name: modes.names[j].clone(),
                mass: Some(1.0),
                stiffness: modes.frequencies_rad_s[j].powi(2),
                damping: Some(0.0),
                shape: None,
                tip_shape: Some([tip[0], tip[1], tip[2], tip[3], tip[4], tip[5]]),
                ..WingModeSpec::default()
            }
        })
        .collect();
    let wing = modal(modal_modes);
    let modal_modes = wing.natural_modes().unwrap();
    for j in 0..kept {
        let relative = modal_modes.frequencies_rad_s[j] / modes.frequencies_rad_s[j] - 1.0;
        assert!(relative.abs() < 1e-14, "mode {j}: {relative}");
        assert_eq!(modal_modes.motion[j], modes.motion[j]);
    }
    // Tip response: the beam's receptance (direct solve of the 30-DOF model) minus the modal
    // wing's equals the truncated modes' sum  sum_{k >= kept} t_k t_k^T / (omega_k^2 - omega^2)
    // (mass-normalized modes, undamped), to round-off.
    // Round-off of the direct solve grows with the condition number ~ (omega_max / omega_1)^2.
    let condition =
        (modes.frequencies_rad_s[beam.n_dofs() - 1] / modes.frequencies_rad_s[0]).powi(2);
    let round_off = 10.0 * f64::EPSILON * condition;
    for factor in [0.0, 0.5, 0.9, 1.1] {
        let omega = factor * modes.frequencies_rad_s[0];
        let full = tip_receptance(&beam, omega);
        let reduced = tip_receptance(&wing, omega);
        let mut truncated = DMatrix::<f64>::zeros(6, 6);
        for k in kept..beam.n_dofs() {
            let t = &nalgebra_of(beam.tip_motion_matrix()) * nalgebra_of(modes.shapes()).column(k);
            truncated += &t * t.transpose() / (modes.frequencies_rad_s[k].powi(2) - omega * omega);
        }
        for i in 0..6 {
            for j in 0..6 {
                // Entries differ in units (m/N ... rad/(N m)): scale by the diagonal.
                let scale = (full[(i, i)] * full[(j, j)]).abs().sqrt();
                let mismatch = (full[(i, j)] - reduced[(i, j)] - truncated[(i, j)]).abs();
                assert!(
                    mismatch < round_off * scale,
                    "omega {omega}, ({i},{j}): {mismatch:.3e} vs {scale:.3e}"
                );
            }
        }
        // Vertical tip response near the first (vertical) mode is carried by the kept modes.
        if factor > 0.0 {
            let share = (reduced[(2, 2)] / full[(2, 2)] - 1.0).abs();
            assert!(
                share < 0.05,
                "omega {omega}: modal truncation error {share}"
            );
        }
    }
    // The same modal wing results from reducing the beam to its first four modes.
    let reduced_beam = WingSpec::Beam(BeamWingSpec {
        reduce_to_modes: Some(kept),
        ..beam_spec(5, 300.0)
    })
    .build()
    .unwrap();
    assert!(
        (&nalgebra_of(reduced_beam.tip_motion_matrix()) - &nalgebra_of(wing.tip_motion_matrix()))
            .amax()
            < 1e-12
    );
    let scale = nalgebra_of(wing.stiffness()).amax();
    assert!(
        (&nalgebra_of(reduced_beam.stiffness()) - &nalgebra_of(wing.stiffness())).amax()
            < 1e-10 * scale
    );
}

#[test]
fn named_shapes_match_the_uniform_beams_first_modes() {
    let elements = 20;
    let beam = WingSpec::Beam(BeamWingSpec {
        tip_inertia_kg_m2: [0.0; 3],
        ..beam_spec(elements, 0.0)
    })
    .build()
    .unwrap();
    let modes = beam.natural_modes().unwrap();
    let first = |motion| modes.motion.iter().position(|m| *m == motion).unwrap();
    let b = cantilever_first_root();
    let h_over_l = 1.0 / elements as f64;
    // Generalized mass per unit tip motion of the cantilever modes: m L / 4 (bending; the
    // clamped-free identity  integral phi^2 = L phi(L)^2 / 4) and I L / 2 (torsion).
    let vertical_mass = MASS_KG_M * SPAN_M / 4.0;
    let torsion_inertia = TORSIONAL_INERTIA * SPAN_M / 2.0;
    let cases = [
        (
            WingMotion::Vertical,
            2,
            vertical_mass,
            EI_VERTICAL,
            WingShapeKind::VerticalBending,
        ),
        (
            WingMotion::Chordwise,
            0,
            vertical_mass,
            EI_CHORDWISE,
            WingShapeKind::ChordwiseBending,
        ),
    ];
    for (motion, tip_index, mass, ei, kind) in cases {
        let j = first(motion);
        let tip = &nalgebra_of(beam.tip_motion_matrix()) * nalgebra_of(modes.shapes()).column(j);
        // Unit tip motion: the mass-normalized mode scaled by 1 / tip.
        let generalized_mass = 1.0 / (tip[tip_index] * tip[tip_index]);
        // Shape errors of Hermite elements are O(h^4): bound (b h / L)^4.
        let tol = (b * h_over_l).powi(4);
        assert!(
            (generalized_mass / mass - 1.0).abs() < tol,
            "{motion:?}: {generalized_mass} vs {mass}"
        );
        // A modal wing with the cantilever's generalized mass and stiffness (m L / 4) omega_1^2.
        let omega_exact = b * b * (ei / (MASS_KG_M * SPAN_M.powi(4))).sqrt();
        let wing = modal(vec![mode(
            "m",
            mass,
            mass * omega_exact * omega_exact,
            kind,
        )]);
        let omega_modal = wing.natural_modes().unwrap().frequencies_rad_s[0];
        assert!(
            (omega_modal / omega_exact - 1.0).abs() < 1e-13,
            "{omega_modal} vs {omega_exact}"
        );
        // Tip rotation per unit tip motion agrees with the beam's mode.
        let modal_tip = wing.tip_motion_matrix();
        let slope_index = if motion == WingMotion::Vertical { 3 } else { 5 };
        let beam_ratio = tip[slope_index] / tip[tip_index];
        assert!((modal_tip[(slope_index, 0)] / beam_ratio - 1.0).abs() < tol);
        // Along the span the named shape is the beam's mode.
        let mut q_beam = vec![0.0; beam.n_dofs()];
        for (i, qi) in q_beam.iter_mut().enumerate() {
            *qi = modes.shapes()[(i, j)] / tip[tip_index];
        }
        for s in [0.1, 0.3, 0.55, 0.8, 1.0] {
            let y = s * SPAN_M;
            let mb = beam.section_motion(y, &q_beam);
            let mm = wing.section_motion(y, &[1.0]);
            let (vb, vm) = if motion == WingMotion::Vertical {
                (mb.heave_m, mm.heave_m)
            } else {
                (mb.chordwise_m, mm.chordwise_m)
            };
            assert!(
                (vb - vm).abs() < tol,
                "{motion:?} at s={s}: beam {vb} modal {vm}"
            );
            assert!((vm - cantilever_first_mode(s).0).abs() < 1e-15);
        }
    }
    // Torsion: linear elements, shape error O(h^2): bound (pi h / 2L)^2.
    let j = first(WingMotion::Torsion);
    let tip = &nalgebra_of(beam.tip_motion_matrix()) * nalgebra_of(modes.shapes()).column(j);
    let generalized_inertia = 1.0 / (tip[4] * tip[4]);
    let tol = (std::f64::consts::FRAC_PI_2 * h_over_l).powi(2);
    assert!(
        (generalized_inertia / torsion_inertia - 1.0).abs() < tol,
        "{generalized_inertia} vs {torsion_inertia}"
    );
}

#[test]
fn modal_matrices_names_and_tip_map_follow_the_spec() {
    let wing = WingSpec::Modal(ModalWingSpec {
        span_m: SPAN_M,
        modes: vec![
            WingModeSpec {
                damping: Some(9030.0),
                ..mode("q1", 1200.0, 9.2e6, WingShapeKind::VerticalBending)
            },
            WingModeSpec {
                damping: Some(27300.0),
                ..mode("q2", 2100.0, 2.5e7, WingShapeKind::ChordwiseBending)
            },
            WingModeSpec {
                damping: Some(955.0),
                ..mode("p", 60.0, 1.8e6, WingShapeKind::Torsion)
            },
            mode("flap", 10.0, 1.0, WingShapeKind::RigidFlap),
            mode("lag", 10.0, 1.0, WingShapeKind::RigidLag),
            mode("pitch", 10.0, 1.0, WingShapeKind::RigidPitch),
        ],
        aerodynamics: false,
        aero: None,
        calibration_tilt_deg: None,
    })
    .build()
    .unwrap();
    assert_eq!(
        wing.dof_names(),
        [
            "wing.q1",
            "wing.q2",
            "wing.p",
            "wing.flap",
            "wing.lag",
            "wing.pitch"
        ]
    );
    assert_eq!(wing.mass()[(1, 1)], 2100.0);
    assert_eq!(wing.stiffness()[(2, 2)], 1.8e6);
    assert_eq!(wing.damping()[(0, 0)], 9030.0);
    assert_eq!(wing.mass()[(0, 1)], 0.0);
    let slope = cantilever_first_mode(1.0).1 / SPAN_M;
    let expected: [[f64; 6]; 6] = [
        [0.0, 0.0, 1.0, slope, 0.0, 0.0],
        [1.0, 0.0, 0.0, 0.0, 0.0, -slope],
        [0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0, 1.0 / SPAN_M, 0.0, 0.0],
        [1.0, 0.0, 0.0, 0.0, 0.0, -1.0 / SPAN_M],
        [0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
    ];
    for (j, column) in expected.iter().enumerate() {
        for (i, value) in column.iter().enumerate() {
            assert!(
                (wing.tip_motion_matrix()[(i, j)] - value).abs() < 1e-15,
                "T[{i},{j}]"
            );
        }
    }
    // The rigid flap shape is a rotation about the root: its tip slope is consistent with
    // the section heave along the span, d(heave)/dy = theta_x.
    let m = wing.section_motion(0.5 * SPAN_M, &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
    assert!((m.heave_m - 0.5).abs() < 1e-15);
    assert_eq!(
        wing.dof_motion(),
        [
            WingMotion::Vertical,
            WingMotion::Chordwise,
            WingMotion::Torsion,
            WingMotion::Vertical,
            WingMotion::Chordwise,
            WingMotion::Torsion
        ]
    );
}
