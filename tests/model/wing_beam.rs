//! Finite-element beam wing against closed forms: cantilever bending and torsion frequencies
//! (with and without tip mass), static tip stiffness, convergence orders, matrix properties,
//! modal reduction and damping.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use crate::support::beam::UniformBeam;
use crate::support::linear::nalgebra_of;
use nalgebra::DMatrix;
use tiltsweep::model::wing::{
    BeamDampingSpec, BeamSectionSpec, BeamStationSpec, BeamWingSpec, WingMotion, WingSpec,
    WingStructure,
};

const SPAN_M: f64 = 5.0;
const MASS_KG_M: f64 = 120.0;
const EI_VERTICAL: f64 = 2.0e6;
const EI_CHORDWISE: f64 = 8.0e6;
const GJ: f64 = 4.0e5;
const TORSIONAL_INERTIA: f64 = 6.0;
/// Large enough to push extension modes far above the ones tested.
const EA: f64 = 1.0e11;

const BEAM: UniformBeam = UniformBeam {
    span_m: SPAN_M,
    mass_kg_m: MASS_KG_M,
    ei_vertical: EI_VERTICAL,
    ei_chordwise: EI_CHORDWISE,
    gj: GJ,
    ea: EA,
    torsional_inertia: TORSIONAL_INERTIA,
    cg_aft_m: 0.0,
};

fn section(cg_aft: f64) -> BeamSectionSpec {
    UniformBeam {
        cg_aft_m: cg_aft,
        ..BEAM
    }
    .section()
}

fn beam_spec(elements: usize, tip_mass_kg: f64) -> BeamWingSpec {
    BEAM.spec(elements, tip_mass_kg, [0.0; 3])
}

fn build(spec: BeamWingSpec) -> WingStructure {
    WingSpec::Beam(spec).build().unwrap()
}

/// Bisection for a sign change of `f` in `[lo, hi]`, to round-off.
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    assert!(f(lo) * f(hi) <= 0.0, "no sign change in [{lo}, {hi}]");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(lo) * f(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The first `count` roots of the cantilever-with-tip-mass frequency equation
/// `1 + cos x cosh x + r x (cos x sinh x - sin x cosh x) = 0`, `r = M_tip / (m L)`,
/// found by scanning for sign changes (of the equation divided by cosh x, which keeps it
/// bounded) and bisecting.
fn beta_l_roots(mass_ratio: f64, count: usize) -> Vec<f64> {
    let f = |x: f64| {
        (1.0 + x.cos() * x.cosh() + mass_ratio * x * (x.cos() * x.sinh() - x.sin() * x.cosh()))
            / x.cosh()
    };
    let mut roots = Vec::new();
    let step = 1e-3;
    let mut x = step;
    while roots.len() < count {
        if f(x) * f(x + step) <= 0.0 {
            roots.push(bisect(f, x, x + step));
        }
        x += step;
    }
    roots
}

/// Frequencies (rad/s) of the modes whose dominant motion is `motion`, in order.
fn frequencies_of(wing: &WingStructure, motion: WingMotion) -> Vec<f64> {
    let modes = wing.natural_modes().unwrap();
    modes
        .frequencies_rad_s
        .iter()
        .zip(&modes.motion)
        .filter(|(_, m)| **m == motion)
        .map(|(w, _)| *w)
        .collect()
}

fn bending_closed_form(beta_l: f64, ei: f64) -> f64 {
    beta_l * beta_l * (ei / (MASS_KG_M * SPAN_M.powi(4))).sqrt()
}

/// Leading-order relative frequency error of Hermite-cubic, consistent-mass bending elements
/// (dispersion analysis of the element on a uniform mesh): `(beta h)^4 / 1440`, an upper
/// bound by Rayleigh-Ritz; higher-order terms only lower it.
fn hermite_error(beta_l: f64, elements: usize) -> f64 {
    (beta_l / elements as f64).powi(4) / 1440.0
}

/// Round-off floor of a computed relative frequency (Cholesky + symmetric eigensolver on a
/// matrix with condition ~ (omega_max / omega_1)^2): measured ~1e-9 at 40 elements.
const EIGEN_FLOOR: f64 = 2e-8;

fn check_against_dispersion(relative_error: f64, predicted: f64, what: &str) {
    // Between 0.8 and 1.05 of the leading term: the (beta h)^6 term lowers the error by at most
    // 15% at beta h = 1.57 (mode 3 on 5 elements), plus round-off.
    assert!(
        relative_error >= 0.8 * predicted - EIGEN_FLOOR
            && relative_error <= 1.05 * predicted + EIGEN_FLOOR,
        "{what}: relative error {relative_error:.3e}, predicted {predicted:.3e}"
    );
}

#[test]
fn cantilever_bending_frequencies_in_both_planes() {
    let roots = beta_l_roots(0.0, 3);
    // The classical values 1.875, 4.694, 7.855.
    for (root, classical) in roots.iter().zip([1.875_104_07, 4.694_091_13, 7.854_757_44]) {
        assert!((root - classical).abs() < 1e-8);
    }
    for elements in [5, 10, 20] {
        let wing = build(beam_spec(elements, 0.0));
        for (motion, ei) in [
            (WingMotion::Vertical, EI_VERTICAL),
            (WingMotion::Chordwise, EI_CHORDWISE),
        ] {
            let computed = frequencies_of(&wing, motion);
            for (k, root) in roots.iter().enumerate() {
                let exact = bending_closed_form(*root, ei);
                check_against_dispersion(
                    computed[k] / exact - 1.0,
                    hermite_error(*root, elements),
                    &format!("{motion:?} mode {} on {elements} elements", k + 1),
                );
            }
        }
    }
}

#[test]
fn bending_frequencies_converge_as_h_to_the_fourth() {
    let roots = beta_l_roots(0.0, 3);
    let coarse = frequencies_of(&build(beam_spec(10, 0.0)), WingMotion::Vertical);
    let fine = frequencies_of(&build(beam_spec(20, 0.0)), WingMotion::Vertical);
    // Modes 2 and 3 (mode 1 on 20 elements is within a decade of round-off).
    for k in 1..3 {
        let exact = bending_closed_form(roots[k], EI_VERTICAL);
        let order = ((coarse[k] - exact) / (fine[k] - exact)).log2();
        assert!(
            (order - 4.0).abs() < 0.1,
            "mode {}: observed order {order}",
            k + 1
        );
    }
}

#[test]
fn torsion_frequencies_and_second_order_convergence() {
    let exact = |k: usize| {
        std::f64::consts::FRAC_PI_2
            * (2 * k + 1) as f64
            * (GJ / (TORSIONAL_INERTIA * SPAN_M * SPAN_M)).sqrt()
    };
    let mut errors = Vec::new();
    for elements in [10, 20] {
        let computed = frequencies_of(&build(beam_spec(elements, 0.0)), WingMotion::Torsion);
        let mut e = Vec::new();
        for (k, computed_k) in computed.iter().enumerate().take(3) {
            // Linear elements, consistent mass: omega_h^2 = omega^2 (1 + (kh)^2/12 + ...), so the
            // relative frequency error is (kh)^2/24 to leading order.
            let wavenumber = std::f64::consts::FRAC_PI_2 * (2 * k + 1) as f64 / SPAN_M;
            let predicted = (wavenumber * SPAN_M / elements as f64).powi(2) / 24.0;
            let relative = computed_k / exact(k) - 1.0;
            assert!(
                relative > 0.95 * predicted && relative < 1.02 * predicted,
                "torsion mode {} on {elements} elements: {relative:.3e} vs {predicted:.3e}",
                k + 1
            );
            e.push(relative);
        }
        errors.push(e);
    }
    for (k, (coarse, fine)) in errors[0].iter().zip(&errors[1]).enumerate() {
        let order = (coarse / fine).log2();
        assert!(
            (order - 2.0).abs() < 0.02,
            "torsion mode {}: order {order}",
            k + 1
        );
    }
}

#[test]
fn cantilever_with_tip_mass_frequency_equation() {
    let elements = 20;
    for mass_ratio in [0.25, 1.0, 4.0] {
        let tip_mass = mass_ratio * MASS_KG_M * SPAN_M;
        let wing = build(beam_spec(elements, tip_mass));
        let roots = beta_l_roots(mass_ratio, 3);
        for (motion, ei) in [
            (WingMotion::Vertical, EI_VERTICAL),
            (WingMotion::Chordwise, EI_CHORDWISE),
        ] {
            let computed = frequencies_of(&wing, motion);
            for (k, root) in roots.iter().enumerate() {
                let relative = computed[k] / bending_closed_form(*root, ei) - 1.0;
                // Rayleigh-Ritz: an upper bound; the interior dispersion error bounds it from above
                // (the tip mass is represented exactly by the nodal mass).
                assert!(
                    relative > -EIGEN_FLOOR
                        && relative < 1.05 * hermite_error(*root, elements) + EIGEN_FLOOR,
                    "tip mass ratio {mass_ratio}, {motion:?} mode {}: {relative:.3e} vs {:.3e}",
                    k + 1,
                    hermite_error(*root, elements)
                );
            }
        }
    }
}

/// Tip compliance `T K^-1 T^T` (6 x 6): tip motion per unit tip load.
fn tip_compliance(wing: &WingStructure) -> DMatrix<f64> {
    let k_inv = nalgebra_of(wing.stiffness()).cholesky().unwrap().inverse();
    &nalgebra_of(wing.tip_motion_matrix())
        * k_inv
        * nalgebra_of(wing.tip_motion_matrix()).transpose()
}

#[test]
fn static_tip_stiffness_is_exact() {
    let l = SPAN_M;
    for elements in [1, 3, 5] {
        let c = tip_compliance(&build(beam_spec(elements, 0.0)));
        // Cubic deflection and linear twist/extension are in the element spaces: exact.
        let expected = [
            ((2, 2), l.powi(3) / (3.0 * EI_VERTICAL)),
            ((0, 0), l.powi(3) / (3.0 * EI_CHORDWISE)),
            ((3, 3), l / EI_VERTICAL),
            ((5, 5), l / EI_CHORDWISE),
            ((2, 3), l * l / (2.0 * EI_VERTICAL)),
            // theta_z = -v': a force along +x turns the tip about -z.
            ((0, 5), -l * l / (2.0 * EI_CHORDWISE)),
            ((4, 4), l / GJ),
            ((1, 1), l / EA),
            ((2, 0), 0.0),
            ((2, 4), 0.0),
        ];
        for ((i, j), value) in expected {
            let scale = c[(i, i)].abs().max(c[(j, j)].abs());
            assert!(
                (c[(i, j)] - value).abs() < 1e-12 * scale,
                "{elements} elements, compliance ({i},{j}) = {} vs {value}",
                c[(i, j)]
            );
        }
        assert!(((1.0 / c[(2, 2)]) / (3.0 * EI_VERTICAL / l.powi(3)) - 1.0).abs() < 1e-12);
    }
}

fn tapered_spec() -> BeamWingSpec {
    let station = |y: f64, scale: f64, cg: f64| BeamStationSpec {
        station_m: y,
        section: BeamSectionSpec {
            mass_per_length_kg_m: MASS_KG_M * scale,
            ei_vertical_n_m2: EI_VERTICAL * scale * scale,
            ei_chordwise_n_m2: EI_CHORDWISE * scale * scale,
            gj_n_m2: GJ * scale,
            ea_n: 1e9 * scale,
            torsional_inertia_kg_m: TORSIONAL_INERTIA * scale,
            cg_aft_of_elastic_axis_m: cg,
        },
    };
    BeamWingSpec {
        properties: None,
        property_table: Some(vec![
            station(0.0, 1.5, 0.1),
            station(2.0, 1.0, 0.05),
            station(SPAN_M, 0.6, -0.08),
        ]),
        tip_inertia_kg_m2: [30.0, 80.0, 50.0],
        ..beam_spec(5, 200.0)
    }
}

#[test]
fn mass_and_stiffness_are_symmetric_positive_definite() {
    for spec in [beam_spec(5, 0.0), tapered_spec()] {
        let wing = build(spec);
        for m in [&nalgebra_of(wing.mass()), &nalgebra_of(wing.stiffness())] {
            let asym = (m - m.transpose()).amax();
            assert!(asym <= 1e-14 * m.amax(), "asymmetry {asym}");
            assert!(m.clone().cholesky().is_some(), "not positive definite");
        }
        assert_eq!(wing.n_dofs(), 30);
        assert_eq!(wing.dof_names()[12], "wing.n3.w");
        assert_eq!(wing.dof_names()[13], "wing.n3.w'");
        assert_eq!(wing.dof_names()[16], "wing.n3.phi");
    }
}

#[test]
fn cg_offset_couples_heave_and_torsion_with_the_right_sign() {
    // w = L s^3 (s = y/L, zero slope at the clamped root: exact in Hermite cubics) and
    // phi = s (exact in linear elements). The CG, x_cg aft of the elastic axis, moves by
    // z_cg = w - x_cg phi, so
    // q^T M q = integral [m (w - x_cg phi)^2 + I_cg phi^2] dy
    //         = m L^3 (1/7 - 2 c/5 + c^2/3) + I_cg L / 3, with c = x_cg / L.
    let l = SPAN_M;
    for cg in [0.3, -0.3] {
        let wing = build(BeamWingSpec {
            properties: Some(section(cg)),
            ..beam_spec(4, 0.0)
        });
        let mut q = nalgebra::DVector::zeros(wing.n_dofs());
        for node in 1..=4 {
            let s = node as f64 / 4.0;
            let base = 6 * (node - 1);
            q[base] = l * s.powi(3); // w
            q[base + 1] = 3.0 * s * s; // w' = dw/dy
            q[base + 4] = s; // phi
        }
        let energy = (q.transpose() * &nalgebra_of(wing.mass()) * &q)[(0, 0)];
        let c = cg / l;
        let expected = MASS_KG_M * l.powi(3) * (1.0 / 7.0 - 2.0 * c / 5.0 + c * c / 3.0)
            + TORSIONAL_INERTIA * l / 3.0;
        assert!(
            (energy / expected - 1.0).abs() < 1e-13,
            "x_cg {cg}: {energy} vs {expected}"
        );
    }
}

#[test]
fn modal_reduction_keeps_the_first_modes() {
    let full = build(tapered_spec());
    let full_modes = full.natural_modes().unwrap();
    let reduced = build(BeamWingSpec {
        reduce_to_modes: Some(6),
        damping: Some(BeamDampingSpec::Modal { ratio: 0.02 }),
        ..tapered_spec()
    });
    assert_eq!(reduced.n_dofs(), 6);
    let identity = DMatrix::<f64>::identity(6, 6);
    assert!((&nalgebra_of(reduced.mass()) - &identity).amax() < 1e-12);
    // Round-off of the eigensolver is relative to the largest eigenvalue of the 30-DOF model
    // (~ n eps omega_max^2); the damping inherits the M-orthonormality error times 2 zeta omega_max.
    let omega_max = *full_modes.frequencies_rad_s.last().unwrap();
    let stiffness_tol = 30.0 * f64::EPSILON * omega_max * omega_max;
    let damping_tol = 30.0 * f64::EPSILON * 2.0 * 0.02 * omega_max;
    for j in 0..6 {
        let w = full_modes.frequencies_rad_s[j];
        for i in 0..6 {
            let (k_expected, c_expected) = if i == j {
                (w * w, 2.0 * 0.02 * w)
            } else {
                (0.0, 0.0)
            };
            let dk = (reduced.stiffness()[(i, j)] - k_expected).abs();
            let dc = (reduced.damping()[(i, j)] - c_expected).abs();
            assert!(
                dk < stiffness_tol,
                "K[{i},{j}] off by {dk:.3e} (tol {stiffness_tol:.3e})"
            );
            assert!(
                dc < damping_tol,
                "C[{i},{j}] off by {dc:.3e} (tol {damping_tol:.3e})"
            );
        }
        // Names follow the dominant motion and are numbered per motion.
        let name = &reduced.dof_names()[j];
        assert_eq!(name, &format!("wing.{}", full_modes.names[j]));
        assert!(name.starts_with(&format!("wing.{}_", reduced.dof_motion()[j].name())));
    }
    // Frequencies are ascending and the reduced model reproduces them.
    let reduced_modes = reduced.natural_modes().unwrap();
    for j in 0..6 {
        assert!(
            (reduced_modes.frequencies_rad_s[j] / full_modes.frequencies_rad_s[j] - 1.0).abs()
                < 1e-10
        );
    }
    assert_eq!(reduced.dof_names()[0], "wing.vertical_1");
    // The tip map of a mode is the full tip map times its shape.
    let tip_full =
        &nalgebra_of(full.tip_motion_matrix()) * nalgebra_of(full_modes.shapes()).columns(0, 6);
    assert!(
        (&nalgebra_of(reduced.tip_motion_matrix()) - tip_full).amax()
            < 1e-12 * nalgebra_of(reduced.tip_motion_matrix()).amax()
    );
}

#[test]
fn rayleigh_damping_is_a_combination_of_mass_and_stiffness() {
    let wing = build(BeamWingSpec {
        damping: Some(BeamDampingSpec::Rayleigh {
            mass_coefficient_per_s: 0.5,
            stiffness_coefficient_s: 1e-4,
        }),
        ..tapered_spec()
    });
    let expected = &nalgebra_of(wing.mass()) * 0.5 + &nalgebra_of(wing.stiffness()) * 1e-4;
    assert!(
        (&nalgebra_of(wing.damping()) - expected).amax()
            <= 1e-15 * nalgebra_of(wing.damping()).amax()
    );
}

#[test]
fn section_motion_interpolates_the_nodes() {
    let wing = build(beam_spec(5, 0.0));
    let mut q = vec![0.0; wing.n_dofs()];
    // A cubic heave field w = (y/L)^3 is exact in the Hermite space.
    for node in 1..=5 {
        let s = node as f64 / 5.0;
        q[6 * (node - 1)] = s.powi(3);
        q[6 * (node - 1) + 1] = 3.0 * s * s / SPAN_M;
        q[6 * (node - 1) + 4] = 2.0 * s; // linear twist, exact in linear elements
    }
    for y in [0.0, 0.37, 1.0, 2.5, 4.99, 5.0] {
        let m = wing.section_motion(y, &q);
        let s = y / SPAN_M;
        assert!((m.heave_m - s.powi(3)).abs() < 1e-14);
        assert!((m.torsion_rad - 2.0 * s).abs() < 1e-14);
        assert!(m.chordwise_m.abs() < 1e-15 && m.extension_m.abs() < 1e-15);
    }
}
