//! Wing modes given by target (`frequency_per_rev`, `damping_ratio`): the calibration against
//! closed forms and against an independent vacuum mode analysis of the resolved aircraft.
//!
//! - One wing mode that nothing couples to (a tip translation along the shaft, blades rigid in
//!   flap: they move with the hub) is the oscillator `M_t q'' + C q' + K q = 0` with `M_t` the
//!   wing's own mass plus the pylon's and the blades' masses: a damped frequency `f` and damping
//!   ratio `zeta` need `omega_n = f Omega / sqrt(1 - zeta^2)`, `M_t = K / omega_n^2` and
//!   `C = 2 zeta sqrt(K M_t)`, so the own mass is `M_t` minus the additions, exactly.
//! - A rotation about the shaft with the lag locked (flap only, no flap coupling to a spin-axis
//!   rotation in vacuum) adds the pylon's shaft-axis inertia and the rotor's polar inertia
//!   `N_b m' (R^3 - e^3) / 3` (uniform blades outboard of the lag hinge at `e`): the rigid tip
//!   body's inertia reaches the mode through its tip shape.
//! - On the coupled baseline, every target is met to 1e-8 at the calibration tilt by the
//!   resolved aircraft's own vacuum modes (a separate computation from a fresh model).
//! - The same aircraft gives bit-identical masses on any thread.
//! - A target out of reach is an input error naming the key, the target and the range; the
//!   range's end is what the structure gives with no mass (or damping) of its own.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use std::path::Path;
use tiltsweep::analysis::calibration::{Calibration, resolve};
use tiltsweep::analysis::vacuum_modes::vacuum_modes;
use tiltsweep::model::aircraft::AircraftSpec;
use tiltsweep::model::wing::WingSpec;

use crate::support::vacuum::{
    BLADES, MASS_PER_LENGTH_KG_M as MASS_PER_LENGTH, RADIUS_M as RADIUS,
    ROTOR_SPEED_RAD_S as OMEGA, aircraft, pylon_of_mass,
};

fn parse(text: &str) -> AircraftSpec {
    AircraftSpec::parse(text, "test.toml").unwrap()
}

fn calibrate(text: &str) -> (AircraftSpec, Calibration) {
    let (spec, calibration) = resolve(&parse(text), Path::new(".")).unwrap();
    (spec, calibration.unwrap())
}

/// The resolved (mass, damping) of wing mode `k`.
fn resolved(spec: &AircraftSpec, k: usize) -> (f64, f64) {
    let Some(WingSpec::Modal(w)) = &spec.wing else {
        panic!("not a modal wing");
    };
    let m = &w.modes[k];
    assert!(m.frequency_per_rev.is_none() && m.damping_ratio.is_none());
    (m.mass.unwrap(), m.damping.unwrap())
}

/// The own mass and damping that give the damped frequency `f` (per rev) and damping ratio
/// `zeta` to an oscillator of stiffness `k` whose other masses sum to `added`.
fn closed_form(f: f64, zeta: f64, k: f64, added: f64) -> (f64, f64) {
    let omega_n = f * OMEGA / (1.0 - zeta * zeta).sqrt();
    let total = k / (omega_n * omega_n);
    (total - added, 2.0 * zeta * (k * total).sqrt())
}

#[test]
fn one_wing_mode_alone_gets_the_closed_form_mass_and_damping() {
    let (stiffness, pylon_mass, f, zeta) = (3.7e6, 640.0, 0.61, 0.023);
    let text = aircraft(
        "flap = false\nlag = true\nwing = true",
        &pylon_of_mass(pylon_mass),
        &format!(
            "[[wing.modes]]\nname = \"q\"\nfrequency_per_rev = {f}\nstiffness = {stiffness}\n\
             damping_ratio = {zeta}\ntip_shape = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]"
        ),
    );
    // Airplane mode (the default calibration tilt): u_x is along the shaft.
    let (spec, calibration) = calibrate(&text);
    assert_eq!(calibration.tilt_deg, 90.0);
    let (mass, damping) = resolved(&spec, 0);
    let added = pylon_mass + BLADES * MASS_PER_LENGTH * RADIUS;
    let (mass_cf, damping_cf) = closed_form(f, zeta, stiffness, added);
    println!(
        "mass {mass:.12} (closed form {mass_cf:.12}), damping {damping:.12} (closed form \
         {damping_cf:.12}), {} iterations",
        calibration.iterations
    );
    assert!(
        (mass - mass_cf).abs() <= 1e-10 * mass_cf,
        "{mass} vs {mass_cf}"
    );
    assert!(
        (damping - damping_cf).abs() <= 1e-10 * damping_cf,
        "{damping} vs {damping_cf}"
    );
    // And the resolved oscillator has sqrt(K/M) and C / (2 sqrt(K M)) (closed form forward).
    let total = mass + added;
    let omega_n = (stiffness / total).sqrt();
    let zeta_of = damping / (2.0 * (stiffness * total).sqrt());
    assert!((zeta_of - zeta).abs() <= 1e-10 * zeta);
    assert!((omega_n * (1.0 - zeta_of * zeta_of).sqrt() / OMEGA - f).abs() <= 1e-10 * f);
}

#[test]
fn a_rigid_tip_body_adds_its_inertia_through_the_tip_shape_to_the_calibrated_mass() {
    // A rotation about the shaft (root x in airplane mode) with the lag locked: the pylon adds
    // its shaft-axis (yaw) inertia and the rotor its polar inertia; the tip shape scales both
    // by the square of its rotation.
    let (stiffness, yaw_inertia, f, zeta, theta) = (2.4e6, 420.0, 0.83, 0.015, 0.8);
    let lag_offset: f64 = 0.05;
    let text = aircraft(
        "flap = true\nlag = false\nwing = true",
        &format!(
            "mass_kg = 700.0\ncg_from_pivot_m = 0.5\npitch_inertia_kg_m2 = 1600.0\n\
             roll_inertia_kg_m2 = 900.0\nyaw_inertia_kg_m2 = {yaw_inertia}"
        ),
        &format!(
            "[[wing.modes]]\nname = \"t\"\nfrequency_per_rev = {f}\nstiffness = {stiffness}\n\
             damping_ratio = {zeta}\ntip_shape = [0.0, 0.0, 0.0, {theta}, 0.0, 0.0]"
        ),
    )
    .replace(
        "mass_per_length_kg_m",
        &format!("lag_hinge_offset = {lag_offset}\nroot_cutout = 0.15\nmass_per_length_kg_m"),
    );
    let (spec, calibration) = calibrate(&text);
    let (mass, damping) = resolved(&spec, 0);
    let e = lag_offset * RADIUS;
    let polar = BLADES * MASS_PER_LENGTH * (RADIUS.powi(3) - e.powi(3)) / 3.0;
    let added = theta * theta * (yaw_inertia + polar);
    let (mass_cf, damping_cf) = closed_form(f, zeta, stiffness, added);
    println!(
        "mass {mass:.12} (closed form {mass_cf:.12}; added {added:.9}), damping {damping:.12} \
         (closed form {damping_cf:.12}), {} iterations",
        calibration.iterations
    );
    assert!(
        (mass - mass_cf).abs() <= 1e-10 * mass_cf,
        "{mass} vs {mass_cf}"
    );
    assert!(
        (damping - damping_cf).abs() <= 1e-10 * damping_cf,
        "{damping} vs {damping_cf}"
    );
}

/// The baseline with its wing modes given by target (q1 and q2 by frequency and damping ratio,
/// p by frequency), the pylon inertias of the equal-damping variant.
fn baseline_targets(tilt: Option<f64>) -> String {
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/aircraft/baseline.toml"),
    )
    .unwrap();
    let mut text = base
        .replace("mass = 4750.0", "frequency_per_rev = 0.425")
        .replace("damping = 9030.0", "damping_ratio = 0.01")
        .replace("mass = 17800.0", "frequency_per_rev = 0.382")
        .replace("damping = 27300.0", "damping_ratio = 0.012")
        .replace("mass = 200.0 ", "frequency_per_rev = 0.79 #")
        .replace(
            "pitch_inertia_kg_m2 = 16205.0",
            "pitch_inertia_kg_m2 = 741.0",
        )
        .replace("roll_inertia_kg_m2 = 16205.0", "roll_inertia_kg_m2 = 741.0");
    if let Some(t) = tilt {
        text = text.replace(
            "span_m = 5.09",
            &format!("span_m = 5.09\ncalibration_tilt_deg = {t}"),
        );
    }
    text
}

/// The vacuum mode of `wing.NAME` (the largest share of that coordinate).
fn mode_of(spec: &AircraftSpec, tilt: f64, name: &str) -> (f64, f64) {
    let result = vacuum_modes(spec, Path::new(env!("CARGO_MANIFEST_DIR")), tilt).unwrap();
    let coordinate = format!("wing.{name}");
    let m = result
        .modes
        .iter()
        .filter(|m| m.damping_ratio.is_some())
        .max_by(|a, b| {
            let share = |m: &tiltsweep::analysis::vacuum_modes::VacuumMode| {
                m.leading
                    .iter()
                    .find(|(n, _)| *n == coordinate)
                    .map_or(0.0, |(_, s)| *s)
            };
            share(a).total_cmp(&share(b))
        })
        .unwrap();
    (m.frequency_per_rev, m.damping_ratio.unwrap())
}

#[test]
fn coupled_targets_are_met_at_the_calibration_tilt_by_the_resolved_aircraft() {
    let base_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    for tilt in [None, Some(0.0), Some(37.5)] {
        let spec = parse(&baseline_targets(tilt));
        let (resolved_spec, calibration) = resolve(&spec, base_dir).unwrap();
        let calibration = calibration.unwrap();
        let at = tilt.unwrap_or(90.0);
        assert_eq!(calibration.tilt_deg, at);
        for (name, f, zeta) in [
            ("q1", 0.425, Some(0.01)),
            ("q2", 0.382, Some(0.012)),
            ("p", 0.79, None),
        ] {
            let (got_f, got_zeta) = mode_of(&resolved_spec, at, name);
            println!(
                "tilt {at}: {name}: {got_f:.12} /rev (target {f}), damping ratio {got_zeta:.12}"
            );
            assert!((got_f - f).abs() <= 1e-8 * f, "{name}: {got_f} vs {f}");
            if let Some(z) = zeta {
                assert!((got_zeta - z).abs() <= 1e-8, "{name}: {got_zeta} vs {z}");
            }
        }
        // p's damping was given (955 N m s/rad) and is kept.
        assert_eq!(resolved(&resolved_spec, 2).1, 955.0);
    }
}

#[test]
fn the_calibration_is_bit_identical_on_any_thread() {
    let base_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let spec = parse(&baseline_targets(None));
    let reference = resolve(&spec, base_dir).unwrap().0;
    let on_threads: Vec<AircraftSpec> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..3)
            .map(|_| scope.spawn(|| resolve(&spec, base_dir).unwrap().0))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for other in &on_threads {
        for k in 0..3 {
            let (a, b) = (resolved(&reference, k), resolved(other, k));
            assert_eq!(a.0.to_bits(), b.0.to_bits());
            assert_eq!(a.1.to_bits(), b.1.to_bits());
        }
    }
}

#[test]
fn a_frequency_out_of_reach_names_the_key_the_target_and_the_range() {
    let base_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text =
        baseline_targets(None).replace("frequency_per_rev = 0.79", "frequency_per_rev = 0.95");
    let err = resolve(&parse(&text), base_dir).unwrap_err().to_string();
    println!("{err}");
    assert!(
        err.contains("wing.modes.p.frequency_per_rev = 0.95"),
        "{err}"
    );
    assert!(err.contains("reachable range is (0, "), "{err}");
    // The range's end is p's frequency with (almost) no torsional inertia of its own, q1 and q2
    // at the masses that meet their targets.
    let upper: f64 = err
        .split("reachable range is (0, ")
        .nth(1)
        .and_then(|s| s.split(')').next())
        .unwrap()
        .parse()
        .unwrap();
    let feasible = baseline_targets(None).replace("frequency_per_rev = 0.79", "mass = 1e-6 #");
    let (spec, _) = resolve(&parse(&feasible), base_dir).unwrap();
    let (f_limit, _) = mode_of(&spec, 90.0, "p");
    println!("limit {upper} vs p with 1e-6 kg m^2 of its own: {f_limit:.9}");
    assert!((upper - f_limit).abs() <= 2e-6, "{upper} vs {f_limit}");
    assert!(0.79 < upper && upper < 0.95);
}

#[test]
fn a_damping_ratio_below_what_the_structure_gives_names_the_range() {
    let base_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    // The lag damper reaches p through the rotor: p has some damping with none of its own.
    let text = baseline_targets(None).replace("damping = 955.0", "damping_ratio = 0.0001");
    let err = resolve(&parse(&text), base_dir).unwrap_err().to_string();
    println!("{err}");
    assert!(err.contains("wing.modes.p.damping_ratio = 0.0001"), "{err}");
    let floor: f64 = err
        .split("reachable range is [")
        .nth(1)
        .and_then(|s| s.split(',').next())
        .unwrap()
        .parse()
        .unwrap();
    let zero = baseline_targets(None).replace("damping = 955.0", "damping = 0.0");
    let (spec, _) = resolve(&parse(&zero), base_dir).unwrap();
    let (_, zeta_floor) = mode_of(&spec, 90.0, "p");
    println!("floor {floor} vs p without damping of its own: {zeta_floor:.9}");
    assert!(
        floor > 0.0001 && (floor - zeta_floor).abs() <= 1e-6,
        "{floor} vs {zeta_floor}"
    );
}

#[test]
fn a_mass_and_a_frequency_together_are_refused_naming_the_key() {
    let text = baseline_targets(None).replace(
        "frequency_per_rev = 0.425",
        "mass = 4750.0\nfrequency_per_rev = 0.425",
    );
    let err = AircraftSpec::parse(&text, "test.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("test.toml"), "{err}");
    assert!(
        err.contains("wing.modes[0].frequency_per_rev = 0.425"),
        "{err}"
    );
    assert!(err.contains("not both"), "{err}");
    let both = baseline_targets(None).replace(
        "damping_ratio = 0.01",
        "damping = 1.0\ndamping_ratio = 0.01",
    );
    let err = AircraftSpec::parse(&both, "test.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("wing.modes[0].damping_ratio = 0.01"), "{err}");
    // A calibration tilt without any target would be ignored: refused.
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/aircraft/baseline.toml"),
    )
    .unwrap()
    .replace(
        "span_m = 5.09",
        "span_m = 5.09\ncalibration_tilt_deg = 45.0",
    );
    let err = AircraftSpec::parse(&base, "test.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("wing.calibration_tilt_deg = 45"), "{err}");
}

#[test]
fn the_pylon_pitch_inertia_and_the_torsion_mode_inertia_are_interchangeable() {
    // The torsion mode p (tip shape theta_y only) is the only coordinate the pylon's pitch
    // inertia reaches: moving inertia from the pylon to p's target changes p's resolved inertia
    // by exactly the amount moved, and nothing else.
    let base_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (a, _) = resolve(&parse(&baseline_targets(None)), base_dir).unwrap();
    let lighter = baseline_targets(None)
        .replace("pitch_inertia_kg_m2 = 741.0", "pitch_inertia_kg_m2 = 541.0");
    let (b, _) = resolve(&parse(&lighter), base_dir).unwrap();
    let (p_a, p_b) = (resolved(&a, 2).0, resolved(&b, 2).0);
    println!("p: {p_a:.12} with 741 kg m^2 on the pylon, {p_b:.12} with 541");
    assert!(((p_b - p_a) - 200.0).abs() <= 1e-9 * p_b, "{p_a} {p_b}");
    for k in 0..2 {
        let (x, y) = (resolved(&a, k), resolved(&b, k));
        assert!((x.0 - y.0).abs() <= 1e-9 * x.0 && (x.1 - y.1).abs() <= 1e-9 * x.1);
    }
}
