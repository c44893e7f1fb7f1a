//! Blades from distributions (`src/model/blade.rs`) against closed forms: quadrature of the
//! mass moments, the uniform cantilever's non-rotating and rotating frequencies (literature
//! values checked by our own mesh refinement), the in-plane relation
//! `omega_lag^2 = omega_flap^2 - Omega^2`, the hinged rigid blade's 1/rev, the equivalent hinge
//! springs, and the XV-15 tables of NASA/TP-2004-212262.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use tiltsweep::model::blade::{
    BendingPlane, BladeDistribution, BladeRoot, BladeTableSpec, equivalent_flap_spring,
    equivalent_lag_spring, rigid_flap_frequency_per_rev,
};
use tiltsweep::model::input::Validator;
use tiltsweep::model::units::DeckUnits;

/// First root of `1 + cos x cosh x = 0` (Blevins, Formulas for Natural Frequency and Mode
/// Shape, table 8-1): the non-rotating cantilever's `omega sqrt(m L^4 / EI) = 1.8751^2`.
const CANTILEVER_ROOT_1: f64 = 1.875_104_068_711_961;

/// Non-dimensional first flap frequency `omega sqrt(m L^4 / EI)` at `lambda = Omega
/// sqrt(m L^4 / EI)` of a uniform rotating cantilever without hub radius, as tabulated by
/// Wright, Smith, Thresher and Wang (J. Appl. Mech. 1982) and Hodges and Rutkowski (AIAA J.
/// 1981). Each is checked against our converged computation below.
const ROTATING_FIRST_MODE: [(f64, f64); 6] = [
    (2.0, 4.1373),
    (4.0, 5.5850),
    (6.0, 7.3604),
    (8.0, 9.2568),
    (10.0, 11.2023),
    (12.0, 13.1702),
];

fn unit_blade(elements: usize) -> BladeDistribution {
    BladeDistribution::uniform(0.0, 1.0, 1.0, 1.0, 1.0, elements)
}

fn first(blade: &BladeDistribution, omega: f64, plane: BendingPlane, root: BladeRoot) -> f64 {
    blade.rotating_frequencies(omega, plane, root, 1).unwrap()[0]
}

#[test]
fn non_rotating_cantilever_matches_the_classical_root() {
    let exact = CANTILEVER_ROOT_1 * CANTILEVER_ROOT_1; // 3.5160
    let mut errors = vec![];
    for n in [2, 4, 8, 16] {
        let w = first(&unit_blade(n), 0.0, BendingPlane::Flap, BladeRoot::Clamped);
        errors.push((w - exact) / exact);
    }
    println!("relative errors of omega_1 on 2, 4, 8, 16 elements: {errors:?}");
    // Hermite consistent mass: upper bound, error (beta h)^4 / 1440 to leading order.
    for (k, e) in errors.iter().enumerate() {
        let h = 1.0 / f64::from(2u32 << k);
        let predicted = (CANTILEVER_ROOT_1 * h).powi(4) / 1440.0;
        assert!(*e >= 0.0, "Rayleigh-Ritz bound violated: {e}");
        assert!(
            (e - predicted).abs() < 0.2 * predicted + 1e-12,
            "n={}: error {e}, predicted {predicted}",
            2u32 << k
        );
    }
    assert!(errors[3] < 2e-7);
}

#[test]
fn rotating_uniform_cantilever_converges_to_the_literature_values() {
    for (lambda, quoted) in ROTATING_FIRST_MODE {
        let coarse = first(
            &unit_blade(20),
            lambda,
            BendingPlane::Flap,
            BladeRoot::Clamped,
        );
        let fine = first(
            &unit_blade(40),
            lambda,
            BendingPlane::Flap,
            BladeRoot::Clamped,
        );
        let finer = first(
            &unit_blade(80),
            lambda,
            BendingPlane::Flap,
            BladeRoot::Clamped,
        );
        // h^4 convergence: successive differences fall by about 16.
        let ratio = (coarse - fine) / (fine - finer);
        println!(
            "lambda {lambda}: {coarse:.8} {fine:.8} {finer:.8}, ratio {ratio:.1}, quoted {quoted}"
        );
        // Converged: the last refinement changes the value by under 1/8 of the one before
        // (h^4 predicts 1/16), or by round-off.
        assert!(
            ratio > 8.0 || (fine - finer).abs() < 1e-9 * finer,
            "not converged at lambda {lambda}"
        );
        assert!(
            (finer - quoted).abs() < 6e-5,
            "lambda {lambda}: converged {finer:.6} vs quoted {quoted}"
        );
    }
}

#[test]
fn uniform_blade_lag_frequency_is_flap_softened_by_one_per_rev_squared() {
    let blade = unit_blade(12);
    for omega in [0.5, 3.0, 8.0] {
        let flap = blade
            .rotating_eigenvalues(omega, BendingPlane::Flap, BladeRoot::Clamped, 3)
            .unwrap();
        let lag = blade
            .rotating_eigenvalues(omega, BendingPlane::Lag, BladeRoot::Clamped, 3)
            .unwrap();
        for (f, l) in flap.iter().zip(&lag) {
            assert!(
                (l - (f - omega * omega)).abs() < 1e-9 * f,
                "omega {omega}: lag^2 {l} vs flap^2 - Omega^2 {}",
                f - omega * omega
            );
        }
    }
}

#[test]
fn hinged_blade_flaps_at_one_per_rev_for_any_stiffness_and_mass() {
    // w = x is an exact eigenfunction of the hinged rotating beam with omega = Omega: the
    // centrifugal tension's work equals the flap inertia times Omega^2. Tapered mass and
    // stiffness, several meshes.
    let blade = BladeDistribution {
        stations_m: vec![0.0, 1.0, 2.5, 4.0],
        mass_per_length_kg_m: vec![30.0, 12.0, 8.0, 6.0],
        flap_stiffness_n_m2: vec![4e5, 1e5, 3e4, 1e4],
        lag_stiffness_n_m2: vec![4e6, 1e6, 3e5, 1e5],
        elements_per_segment: 3,
    };
    let omega = 48.0;
    let w = first(
        &blade,
        omega,
        BendingPlane::Flap,
        BladeRoot::Hinged {
            spring_n_m_per_rad: 0.0,
        },
    );
    assert!((w / omega - 1.0).abs() < 1e-10, "{}", w / omega);
    // In lag, a free hinge at the axis has zero frequency (rigid rotation about the shaft).
    let l = blade
        .rotating_eigenvalues(
            omega,
            BendingPlane::Lag,
            BladeRoot::Hinged {
                spring_n_m_per_rad: 0.0,
            },
            1,
        )
        .unwrap()[0];
    assert!(l.abs() < 1e-8 * omega * omega, "{l}");
}

#[test]
fn stiff_hinged_blade_with_root_spring_tends_to_the_rigid_blade() {
    // A blade on a sprung hinge at the axis tends to the rigid blade,
    // nu^2 = 1 + K / (I Omega^2), as its bending stiffness grows; the bending flexibility
    // moves the frequency by O(1 / EI), so each tenfold stiffer blade is ten times closer.
    let (m, l, omega) = (10.0_f64, 4.0_f64, 50.0_f64);
    let inertia = m * l.powi(3) / 3.0;
    let spring = 0.3 * inertia * omega * omega;
    let rigid = rigid_flap_frequency_per_rev(spring, inertia, m * l * l / 2.0, 0.0, omega);
    assert!((rigid - 1.3_f64.sqrt()).abs() < 1e-14);
    let errors: Vec<f64> = [1e8, 1e9, 1e10]
        .iter()
        .map(|ei| {
            let blade = BladeDistribution::uniform(0.0, l, m, *ei, *ei, 8);
            let root = BladeRoot::Hinged {
                spring_n_m_per_rad: spring,
            };
            first(&blade, omega, BendingPlane::Flap, root) / omega - rigid
        })
        .collect();
    println!("nu - nu_rigid at EI = 1e8, 1e9, 1e10: {errors:?}");
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!((8.0..12.0).contains(&ratio), "{errors:?}");
    }
    assert!(errors[2].abs() < 1e-5);
}

#[test]
fn mass_moments_are_exact_for_piecewise_linear_tables() {
    // m(s) = a + b s sampled at uneven stations: linear, so the table is exact.
    let (a, b, r) = (20.0, -3.0, 5.0);
    let stations = [0.0, 0.4, 1.7, 3.0, 5.0];
    let blade = BladeDistribution {
        stations_m: stations.to_vec(),
        mass_per_length_kg_m: stations.iter().map(|s| a + b * s).collect(),
        flap_stiffness_n_m2: vec![1.0; 5],
        lag_stiffness_n_m2: vec![1.0; 5],
        elements_per_segment: 1,
    };
    // About a hinge at e: int_e^R (a + b s)(s - e)^k ds.
    let e = 0.25;
    let exact = |k: i32| {
        // substitute u = s - e: (a + b e + b u) u^k over [0, R - e].
        let (c0, c1, len) = (a + b * e, b, r - e);
        c0 * len.powi(k + 1) / f64::from(k + 1) + c1 * len.powi(k + 2) / f64::from(k + 2)
    };
    let got = blade.mass_moments_about(e);
    for (k, g) in (0..3).zip(got) {
        let ex = exact(k);
        assert!((g - ex).abs() < 1e-12 * ex.abs(), "k={k}: {g} vs {ex}");
    }
    assert!((blade.flap_inertia(0.0) - (a * r.powi(3) / 3.0 + b * r.powi(4) / 4.0)).abs() < 1e-10);
    assert!((blade.first_moment(0.0) - (a * r * r / 2.0 + b * r.powi(3) / 3.0)).abs() < 1e-11);
    // A uniform blade: I = m R^3 / 3.
    let uniform = BladeDistribution::uniform(0.0, 3.82, 9.0, 1.0, 1.0, 1);
    assert!((uniform.flap_inertia(0.0) - 9.0 * 3.82_f64.powi(3) / 3.0).abs() < 1e-11);
}

#[test]
fn equivalent_springs_reproduce_the_frequencies_they_came_from() {
    let (i, s, e, omega) = (140.0, 55.0, 0.2, 48.0);
    for nu in [1.02, 1.4, 2.7] {
        let k = equivalent_flap_spring(nu, i, s, e, omega);
        let back = rigid_flap_frequency_per_rev(k, i, s, e, omega);
        assert!((back - nu).abs() < 1e-14);
        // Lag: nu^2 = e S / I + K / (I Omega^2).
        let k = equivalent_lag_spring(nu, i, s, e, omega);
        let back = (e * s / i + k / (i * omega * omega)).sqrt();
        assert!((back - nu).abs() < 1e-14);
    }
}

/// The XV-15 blade of NASA/TP-2004-212262 Appendix A (transcribed; see assets/aircraft).
fn xv15_table() -> BladeTableSpec {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/aircraft/xv15_thick_antisymmetric.toml"
    ))
    .unwrap();
    let value: toml::Value = toml::from_str(&text).unwrap();
    value["rotor"]["blade_table"].clone().try_into().unwrap()
}

#[test]
fn xv15_tables_give_the_published_flap_inertia() {
    let table = xv15_table();
    assert_eq!(table.units, DeckUnits::FtSlugLb);
    let mut v = Validator::new("<xv15>");
    table.validate(&mut v, "rotor.blade_table");
    v.finish().unwrap();
    let radius = 12.5 * 0.3048;
    let blade = table.to_distribution(radius);
    let i_b = blade.flap_inertia(0.0);
    let mass = blade.mass_moment(0, 0.0, 0.0);
    println!("XV-15: I_b = {i_b:.2} kg m^2, blade mass {mass:.2} kg");
    // The data page: "about 139 kg m^2" from the same table (the paper's Table 1: 142).
    assert!((i_b - 139.0).abs() < 1.5, "{i_b}");
    let omega = 458.0 * std::f64::consts::PI / 30.0;
    let hinges = blade
        .equivalent_hinges(omega, 0.0, 0.0, 0.0, |_| 0.0)
        .unwrap();
    println!("XV-15 at 458 rpm: {hinges:?}");
    // A stiff-in-plane rotor: first lag bending above 1/rev, flap bending above 1/rev.
    assert!(hinges.lag_frequency_per_rev > 1.0);
    assert!(hinges.flap_frequency_per_rev > 1.0);
    // Diagnostic: coupled modes with the airplane-mode collective outboard of the yoke
    // (pitch bearing ASSUMED at r/R = 0.06, linear twist -41 deg).
    for collective_deg in [0.0_f64, 30.0, 45.0, 50.0, 55.0] {
        let pitch = |x: f64| (collective_deg - 41.0 * (x / radius - 0.75)).to_radians();
        let modes = blade.coupled_modes(omega, 0.06 * radius, pitch, 3).unwrap();
        let per_rev: Vec<(f64, f64)> = modes.iter().map(|(w, s)| (w / omega, *s)).collect();
        println!("theta_0.75 = {collective_deg} deg: (per rev, out-of-plane share) {per_rev:.3?}");
    }
}

#[test]
fn table_errors_name_the_key_and_value() {
    let mut table = xv15_table();
    table.r_over_r[3] = table.r_over_r[2];
    table.flap_stiffness[7] = -1.0;
    table.lag_stiffness.pop();
    let mut v = Validator::new("x.toml");
    table.validate(&mut v, "rotor.blade_table");
    let text = v.finish().unwrap_err().to_string();
    assert!(
        text.contains("x.toml: rotor.blade_table.r_over_r[3] = 0.04"),
        "{text}"
    );
    assert!(
        text.contains("rotor.blade_table.flap_stiffness[7] = -1"),
        "{text}"
    );
    assert!(
        text.contains("rotor.blade_table.lag_stiffness = 50 values"),
        "{text}"
    );
}

#[test]
fn unpitched_coupled_blade_separates_into_flap_and_lag() {
    let blade = BladeDistribution::uniform(0.0, 1.0, 1.0, 1.0, 30.0, 10);
    let omega = 3.0;
    let coupled = blade.coupled_modes(omega, 0.0, |_| 0.0, 3).unwrap();
    let flap = first(&blade, omega, BendingPlane::Flap, BladeRoot::Clamped);
    let lag = first(&blade, omega, BendingPlane::Lag, BladeRoot::Clamped);
    assert!((coupled[0].0 - flap).abs() < 1e-9 * flap && coupled[0].1 > 1.0 - 1e-12);
    // Pitched by 90 deg everywhere, flap and lag stiffness trade places: the out-of-plane mode
    // takes the lag stiffness (w: EI_l, tension) and the in-plane the flap stiffness.
    let pitched = blade
        .coupled_modes(omega, 0.0, |_| std::f64::consts::FRAC_PI_2, 4)
        .unwrap();
    let swapped = BladeDistribution::uniform(0.0, 1.0, 1.0, 30.0, 1.0, 10);
    let w = first(&swapped, omega, BendingPlane::Flap, BladeRoot::Clamped);
    let v = first(&swapped, omega, BendingPlane::Lag, BladeRoot::Clamped);
    assert!((pitched[0].0 - v).abs() < 1e-8 * v && pitched[0].1 < 1e-12);
    assert!(
        pitched
            .iter()
            .any(|(f, share)| (f - w).abs() < 1e-8 * w && *share > 1.0 - 1e-12)
    );
    let _ = lag;
}

/// A uniform untwisted blade pitched by `theta` everywhere (bearing at the root) has, nearly
/// non-rotating, the principal cantilever modes turned by the pitch: the equivalent spring
/// matrix is then Ormiston and Hodges' fully outboard (`R = 1`) matrix
/// `[K_f c^2 + K_l s^2, (K_f - K_l) s c, K_f s^2 + K_l c^2]` (flap up, lag back, pitch nose up),
/// with `K = I omega^2` from the unpitched frequencies. Checks the section rotation of the beam
/// model and the rigid blade's flap-lag signs against each other.
#[test]
fn pitched_uniform_blade_springs_are_the_rotated_principal_springs() {
    let (length, ef, el) = (5.0, 1.0e5, 6.0e5);
    let blade = BladeDistribution::uniform(0.0, length, 10.0, ef, el, 12);
    let omega = 1e-3;
    let springs = blade
        .pitched_springs(omega, 0.0, 0.0, 0.0, |_| 0.0)
        .unwrap();
    let i_b = blade.flap_inertia(0.0);
    let root = tiltsweep::model::blade::BladeRoot::Clamped;
    let w_f = blade
        .rotating_frequencies(omega, tiltsweep::model::blade::BendingPlane::Flap, root, 1)
        .unwrap()[0];
    let w_l = blade
        .rotating_frequencies(omega, tiltsweep::model::blade::BendingPlane::Lag, root, 1)
        .unwrap()[0];
    let (k_f, k_l) = (i_b * w_f * w_f, i_b * w_l * w_l);
    for deg in [0usize, 20, 35, 60, 90, 135] {
        let (s, c) = (deg as f64).to_radians().sin_cos();
        let expected = [
            k_f * c * c + k_l * s * s,
            (k_f - k_l) * s * c,
            k_f * s * s + k_l * c * c,
        ];
        let got = springs.grid[deg].coupled;
        println!("theta = {deg} deg: {got:?} vs {expected:?}");
        for e in 0..3 {
            // Round-off of the eigen-solutions relative to the largest spring.
            assert!(
                (got[e] - expected[e]).abs() < 1e-7 * k_l,
                "theta {deg}, entry {e}: {} vs {}",
                got[e],
                expected[e]
            );
        }
        // Interpolated at a grid point it is the grid value.
        let at = springs.at(f64::to_radians(deg as f64), true);
        assert!((at[1] - got[1]).abs() < 1e-9 * k_l);
    }
}

/// The Ritz reduction of the pitched-springs table against the full beam model at collectives
/// between its basis pitches (0, 60, 120 deg): Rayleigh-Ritz, so never below up to round-off,
/// and here within 1e-6 (relative) of the full model's first two frequencies. The round-off:
/// the reduced model's stiffness `A + B cos 2 theta + C sin 2 theta` and the directly
/// assembled one differ by roundings of entries of order `EI / h^3` that cancel over the
/// smooth modes, so a relative `epsilon` on every entry moves `omega^2` by up to
/// `epsilon kappa omega^2` and the frequency by `epsilon kappa / 2`, with the modes'
/// componentwise condition number `kappa` (`coupled_mode_conditioning`; 1e8 to 9e8 here, so
/// 1e-8 to 1e-7). Measured: the reduced frequency lies at most 9.7e-10 below the full one.
#[test]
fn pitched_springs_reduction_matches_the_full_cantilever() {
    let table = xv15_table();
    let radius = 12.5 * 0.3048;
    let omega = 458.0 * std::f64::consts::PI / 30.0;
    let blade = table.to_distribution(radius);
    let bearing = 0.06 * radius;
    let twist = |x: f64| f64::to_radians(-41.0 * (x / radius - 0.75));
    let springs = blade
        .pitched_springs(omega, 0.0, 0.0, bearing, twist)
        .unwrap();
    for deg in [10usize, 31, 45, 50, 60, 85] {
        let theta0 = (deg as f64).to_radians();
        let full = blade
            .coupled_modes(omega, bearing, |x| theta0 + twist(x), 2)
            .unwrap();
        let kappa = blade
            .coupled_mode_conditioning(omega, bearing, |x| theta0 + twist(x), 2)
            .unwrap();
        let h = springs.grid[deg].hinges;
        let mut reduced = [h.flap_frequency_per_rev, h.lag_frequency_per_rev];
        reduced.sort_by(f64::total_cmp);
        println!(
            "{deg} deg: full {:.7} {:.7}, reduced {:.7} {:.7} /rev, reduced/full - 1 = {:.3e} {:.3e}",
            full[0].0 / omega,
            full[1].0 / omega,
            reduced[0],
            reduced[1],
            reduced[0] / (full[0].0 / omega) - 1.0,
            reduced[1] / (full[1].0 / omega) - 1.0,
        );
        println!(
            "    conditioning kappa {:.3e} {:.3e}: round-off bound epsilon kappa / 2 = {:.3e} {:.3e}",
            kappa[0],
            kappa[1],
            0.5 * f64::EPSILON * kappa[0],
            0.5 * f64::EPSILON * kappa[1]
        );
        for k in 0..2 {
            let f = full[k].0 / omega;
            // Upper bound up to the round-off of the stiffness entries (see above).
            let roundoff = 0.5 * f64::EPSILON * kappa[k];
            assert!(
                reduced[k] >= f * (1.0 - roundoff),
                "{deg} deg mode {k}: {} vs {f} (round-off bound {roundoff:.2e})",
                reduced[k]
            );
            assert!(
                (reduced[k] - f) / f < 1e-6,
                "{deg} deg mode {k}: {} vs {f}",
                reduced[k]
            );
        }
    }
}
