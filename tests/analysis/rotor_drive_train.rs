//! The rotor-speed degree of freedom (`[rotor.drive_train]`) against closed forms.
//!
//! The rotor's azimuth perturbation `psi_s` turns every blade rigidly about the shaft. With
//! the blades of [`uniform_blade`] (mass `m` per length from the lag hinge at `e` to `R`,
//! `S_0 = m (R - e)`, `S_1 = m (R - e)^2 / 2`, `S_2 = m (R - e)^3 / 3` about the hinge) and the
//! drive inertia `I_d`, the rotor's inertia about the shaft is
//! `I_t = I_d + N_b (e^2 S_0 + 2 e S_1 + S_2)`.
//!
//! 1. Blades locked, engine held by a shaft spring `K`, in vacuum: `omega^2 = K / I_t`.
//! 2. Lag free on a spring `K_xi`, engine held: the kinetic energy of one blade,
//!    `(1/2) [e^2 S_0 th'^2 + S_2 (th' - xi')^2 + 2 e S_1 th' (th' - xi') cos xi]` with
//!    `th = Omega t + psi_s`, gives about `xi = 0` the collective pair
//!    `S_2 xi'' - (S_2 + e S_1) psi_s'' + (K_xi + e S_1 Omega^2) xi = 0` and
//!    `I_t psi_s'' - N_b (S_2 + e S_1) xi'' + K psi_s = 0`, whose frequencies solve
//!    `(I_t S_2 - N_b c^2) w^2 - (K S_2 + K_xi' I_t) w + K K_xi' = 0`, `w = omega^2`,
//!    `c = S_2 + e S_1`, `K_xi' = K_xi + e S_1 Omega^2` (the cyclic lag does not feel it).
//! 3. Blades locked, a proportional-integral governor (gain `K_g`, time constant `tau`):
//!    `I_t s^2 + K_g s + K_g / tau = 0`.
//! 4. Blades locked, engine free, in hover at zero pitch and inflow (every section at zero
//!    angle of attack, the drag `(rho/2) c c_d (Omega r)^2` along the rotation): the torque's
//!    change with the speed gives `I_t s = -N_b rho c c_d Omega (R^4 - r_0^4) / 4` beside the
//!    azimuth's neutral root `s = 0`; the trim's engine torque is the drag torque
//!    `N_b rho c c_d Omega^2 (R^4 - r_0^4) / 8`, and the point analysis removes the neutral
//!    multiplier and keeps the speed mode.
//! 5. A free drive train in edgewise flight with the Peters-He wake and wake bending: the
//!    system is autonomous (nothing is tied to the clock `Omega t` once the blades' azimuths,
//!    the swashplate's pitch, the wake's harmonics and the tip-path plane's tilt that wake
//!    bending reads all follow `psi_i + psi_s`), so the neutral multiplier 1 appears to the
//!    monodromy's accuracy. A model that left any of them at the nominal azimuth misses it
//!    (the tilt left in the multi-blade axes put it 3e-4 from 1 at tilt 0, V/(Omega R) 0.1).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::linear::{eigenvalue_pairs, state_matrix_at_rest};
use crate::support::rotor::model_of;
use crate::support::rotor::uniform_blade::{
    self, CHORD, DENSITY, DRAG, MASS_PER_LENGTH, OMEGA, RADIUS, ROOT_CUTOUT,
};
use tiltsweep::analysis::modes::{PointSettings, PointWorkspace, analyze_point};
use tiltsweep::analysis::trim::trim;
use tiltsweep::model::aircraft::AircraftSpec;
use tiltsweep::model::layout::CoordinateId;
use tiltsweep::model::system::{Controls, FlightCondition, Model};
use tiltsweep::stability::periodic::DEFAULT_EXPONENT_TOLERANCE_PER_S;

const DRIVE_INERTIA: f64 = 350.0;

/// The `[rotor.drive_train]` table of an engine kind with its keys.
fn drive_table(engine: &str, keys: &str) -> String {
    format!("[rotor.drive_train]\nengine = \"{engine}\"\ninertia_kg_m2 = {DRIVE_INERTIA}\n{keys}")
}

/// `blades` blades of [`uniform_blade`], flap locked, the drive train `drive`; with
/// `lag = Some((spring, hinge))` the lag is free on that spring at that hinge offset (r/R,
/// the flap hinge with it).
fn rotor(blades: usize, drive: &str, lag: Option<(f64, f64)>) -> Model {
    let rotor_keys = match lag {
        Some((spring, hinge)) => format!(
            "lag_spring_n_m_per_rad = {spring}\nlag_hinge_offset = {hinge}\n\
             flap_hinge_offset = {hinge}\n"
        ),
        None => String::new(),
    };
    let text = uniform_blade::text(blades, false, None, &format!("{rotor_keys}{drive}"));
    let text = if lag.is_some() {
        text.replace("lag = false", "lag = true")
    } else {
        text
    };
    model_of(&text)
}

/// The rotor's inertia about the shaft, blades and drive (kg m^2), with the lag hinge at `e`
/// (m), and the blade's mass moments `[S_0, S_1, S_2]` about the hinge.
fn shaft_inertia(blades: usize, e: f64) -> (f64, [f64; 3]) {
    let l = RADIUS - e;
    let s = [
        MASS_PER_LENGTH * l,
        MASS_PER_LENGTH * l * l / 2.0,
        MASS_PER_LENGTH * l.powi(3) / 3.0,
    ];
    let per_blade = e * e * s[0] + 2.0 * e * s[1] + s[2];
    (DRIVE_INERTIA + blades as f64 * per_blade, s)
}

fn zero_pitch() -> Controls<f64> {
    Controls::default()
}

/// The eigenvalues (per rev) of the state matrix at rest in vacuum.
fn vacuum_roots(model: &mut Model) -> Vec<(f64, f64)> {
    model.density = 0.0;
    let cond = FlightCondition::steady(0.0, 0.0);
    eigenvalue_pairs(&state_matrix_at_rest(model, &cond, &zero_pitch(), 0.4))
}

/// The largest distance of each expected root from the nearest computed one, relative to the
/// expected root's size.
fn worst_miss(got: &[(f64, f64)], expected: &[(f64, f64)]) -> f64 {
    expected
        .iter()
        .map(|&(re, im)| {
            let nearest = got
                .iter()
                .map(|g| (g.0 - re).hypot(g.1 - im))
                .fold(f64::INFINITY, f64::min);
            nearest / re.hypot(im).max(1e-300)
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_rotor_azimuth_is_one_coordinate_after_the_blades() {
    let model = rotor(
        3,
        &drive_table("locked", "shaft_stiffness_n_m_per_rad = 1e6"),
        None,
    );
    let layout = &model.layout;
    assert_eq!(layout.drive, (0, 1), "{:?}", layout.state_names());
    assert_eq!(layout.index_of(CoordinateId::RotorAzimuth), Some(0));
    assert_eq!(layout.second_order[0].name, "psi_s");
    let model = rotor(
        4,
        &drive_table("locked", "shaft_stiffness_n_m_per_rad = 1e6"),
        Some((1e5, 0.05)),
    );
    assert_eq!(model.layout.lag, (0, 4));
    assert_eq!(model.layout.drive, (4, 1));
    let row = model.drive_torque_row().unwrap();
    assert_eq!(row.coordinate, 4);
    assert_eq!(row.residual_row, model.layout.rate_index(4));
}

#[test]
fn a_rigid_rotor_on_a_shaft_spring_turns_at_the_torsional_frequency() {
    let mut worst: f64 = 0.0;
    for blades in [2, 3, 4] {
        for stiffness in [2.0e5, 3.0e6] {
            let mut model = rotor(
                blades,
                &drive_table(
                    "locked",
                    &format!("shaft_stiffness_n_m_per_rad = {stiffness}"),
                ),
                None,
            );
            let (inertia, _) = shaft_inertia(blades, 0.0);
            let nu = (stiffness / inertia).sqrt() / OMEGA;
            let got = vacuum_roots(&mut model);
            assert_eq!(got.len(), 2);
            worst = worst.max(worst_miss(&got, &[(0.0, nu), (0.0, -nu)]));
        }
    }
    println!("shaft torsion: worst relative error {worst:.2e}");
    assert!(worst < 1e-10, "{worst}");
}

#[test]
fn the_collective_lag_couples_with_the_shaft_torsion_and_the_cyclic_lag_does_not() {
    let mut worst: f64 = 0.0;
    for (blades, hinge) in [(3, 0.05), (4, 0.1), (3, 0.0)] {
        let (lag_spring, shaft) = (4.0e5, 1.5e6);
        let mut model = rotor(
            blades,
            &drive_table("locked", &format!("shaft_stiffness_n_m_per_rad = {shaft}")),
            Some((lag_spring, hinge)),
        );
        let e = hinge * RADIUS;
        let (inertia, [_, s1, s2]) = shaft_inertia(blades, e);
        let nb = blades as f64;
        let c = s2 + e * s1;
        let k_lag = lag_spring + e * s1 * OMEGA * OMEGA;
        let (a, b, k) = (
            inertia * s2 - nb * c * c,
            -(shaft * s2 + k_lag * inertia),
            shaft * k_lag,
        );
        let disc = (b * b - 4.0 * a * k).sqrt();
        let coupled =
            [(-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)].map(|w: f64| w.sqrt() / OMEGA);
        // The cyclic lag in the rotating frame, seen at nu +- 1 in the fixed frame.
        let cyclic = (k_lag / s2).sqrt() / OMEGA;
        let mut expected: Vec<(f64, f64)> = coupled.iter().map(|&nu| (0.0, nu)).collect();
        expected.extend([(0.0, cyclic + 1.0), (0.0, (cyclic - 1.0).abs())]);
        let got = vacuum_roots(&mut model);
        assert_eq!(got.len(), 2 * (blades + 1));
        let miss = worst_miss(&got, &expected);
        println!(
            "{blades} blades, e = {hinge} R: coupled {:.6} / {:.6} per rev, error {miss:.2e}",
            coupled[0], coupled[1]
        );
        worst = worst.max(miss);
    }
    assert!(worst < 1e-10, "{worst}");
}

#[test]
fn a_governed_rotor_has_the_governor_roots() {
    let mut worst: f64 = 0.0;
    for (gain, tau) in [(2.0e4, 0.5), (1.0e5, 2.0), (4.0e5, 0.1)] {
        let mut model = rotor(
            3,
            &drive_table(
                "governed",
                &format!("governor_gain_n_m_s_per_rad = {gain}\ngovernor_time_constant_s = {tau}"),
            ),
            None,
        );
        let (inertia, _) = shaft_inertia(3, 0.0);
        // I s^2 + K_g s + K_g / tau = 0, per rev.
        let (b, k) = (gain / inertia, gain / (tau * inertia));
        let disc = b * b - 4.0 * k;
        let expected: Vec<(f64, f64)> = if disc >= 0.0 {
            let half_root = disc.sqrt() / 2.0;
            vec![
                ((-b / 2.0 - half_root) / OMEGA, 0.0),
                ((-b / 2.0 + half_root) / OMEGA, 0.0),
            ]
        } else {
            let im = (-disc).sqrt() / 2.0 / OMEGA;
            vec![(-b / 2.0 / OMEGA, im), (-b / 2.0 / OMEGA, -im)]
        };
        let got = vacuum_roots(&mut model);
        worst = worst.max(worst_miss(&got, &expected));
    }
    println!("governor: worst relative error {worst:.2e}");
    assert!(worst < 1e-10, "{worst}");
}

/// The free drive train's speed root per rev in hover at zero pitch: the drag torque's
/// change with the rotor speed over the rotor's inertia.
fn free_speed_root(blades: usize) -> f64 {
    let (inertia, _) = shaft_inertia(blades, 0.0);
    let r0 = ROOT_CUTOUT * RADIUS;
    -(blades as f64) * DENSITY * CHORD * DRAG * (RADIUS.powi(4) - r0.powi(4)) / (4.0 * inertia)
}

#[test]
fn a_free_rotor_in_hover_is_damped_by_its_drag_torque_and_its_azimuth_is_neutral() {
    let mut worst: f64 = 0.0;
    for blades in [3, 4] {
        let model = rotor(blades, &drive_table("free", ""), None);
        let cond = FlightCondition::steady(0.0, 0.0);
        let got = eigenvalue_pairs(&state_matrix_at_rest(&model, &cond, &zero_pitch(), 0.7));
        let speed = free_speed_root(blades);
        assert_eq!(got.len(), 2);
        let zero = got
            .iter()
            .map(|g| g.0.hypot(g.1))
            .fold(f64::INFINITY, f64::min);
        assert!(zero < 1e-14, "neutral root {zero:e} in {got:?}");
        worst = worst.max(worst_miss(&got, &[(speed, 0.0)]));
    }
    println!("free rotor speed root: worst relative error {worst:.2e}");
    assert!(worst < 1e-10, "{worst}");
}

#[test]
fn the_trim_balances_the_drag_torque_with_the_engine_and_the_point_keeps_the_speed_mode() {
    let blades = 3;
    let model = rotor(blades, &drive_table("free", ""), None);
    let cond = FlightCondition::steady(0.0, 0.0);
    let settings = PointSettings::for_model(&model);
    let sol = trim(&model, &cond, 0.0, &settings.trim, None).unwrap();
    let r0 = ROOT_CUTOUT * RADIUS;
    let drag_torque =
        blades as f64 * DENSITY * CHORD * DRAG * OMEGA * OMEGA * (RADIUS.powi(4) - r0.powi(4))
            / 8.0;
    let torque = sol.controls.drive_torque_n_m;
    println!("engine torque {torque:.9} N m, drag torque {drag_torque:.9} N m");
    assert!(
        ((torque - drag_torque) / drag_torque).abs() < 1e-10,
        "{torque} vs {drag_torque}"
    );
    let azimuth = model.layout.rotor_azimuth_index().unwrap();
    for k in 0..sol.states.ncols() {
        assert!(
            sol.states[(azimuth, k)].abs() < 1e-12,
            "{}",
            sol.states[(azimuth, k)]
        );
    }

    let mut ws = PointWorkspace::new(&model);
    let point = analyze_point(&model, &cond, 0.0, &settings, None, &mut ws).unwrap();
    let distance = point.floquet.neutral_multiplier_distance.unwrap();
    println!("neutral multiplier removed at |Lambda - 1| = {distance:.2e}");
    assert!(distance < 1e-12, "{distance}");
    assert_eq!(point.modes.len(), 1, "{:?}", point.modes);
    let speed_mode = &point.modes[0];
    assert_eq!(speed_mode.label, "psi_s");
    let expected = -free_speed_root(blades) * OMEGA;
    let error = (speed_mode.damping_per_s - expected).abs() / expected;
    println!(
        "speed mode damping {:.9} 1/s, closed form {expected:.9} 1/s",
        speed_mode.damping_per_s
    );
    assert!(error < 1e-8, "{error}");
}

#[test]
fn a_free_rotor_in_edgewise_flight_keeps_its_neutral_multiplier() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/aircraft");
    let text = std::fs::read_to_string(dir.join("baseline.toml")).unwrap();
    // The dynamic wake with wake bending, whose harmonics and tip-path-plane rates must follow
    // the perturbed azimuth.
    let text = text
        .replacen("model = \"momentum\"", "model = \"peters_he\"", 1)
        .replacen("wake_bending = 0.0", "wake_bending = 1.0", 1);
    let text = format!("{text}\n[rotor.drive_train]\nengine = \"free\"\ninertia_kg_m2 = 60.0\n");
    let spec = AircraftSpec::parse(&text, "baseline.toml + drive train").unwrap();
    let model = Model::new(&spec, &dir).unwrap();
    assert!(
        model.inflow.peters_he().is_some(),
        "the test needs the dynamic wake"
    );
    let settings = PointSettings::for_model(&model);
    let target = model.spec.target_thrust_coefficient();
    // Where A(psi) is smooth (no reversed flow on the blade: tilt 0 up to V/(Omega R) 0.15 with
    // the cut-out at 0.15 R, and the tilted rotor) the step and sample controls hold the
    // least-damped exponents to DEFAULT_EXPONENT_TOLERANCE_PER_S, so the neutral multiplier
    // lies within that times the period of 1.
    let period_s = model.period() / model.rotor.omega_rad_s;
    let bound = DEFAULT_EXPONENT_TOLERANCE_PER_S * period_s;
    for (tilt, speed) in [(0.0, 0.1), (30.0, 0.5), (60.0, 0.5), (90.0, 0.6)] {
        let cond = FlightCondition::steady(tilt, speed);
        let mut ws = PointWorkspace::new(&model);
        let point = analyze_point(&model, &cond, target, &settings, None, &mut ws).unwrap();
        let distance = point.floquet.neutral_multiplier_distance.unwrap();
        println!(
            "tilt {tilt}, V/(Omega R) {speed}: |Lambda - 1| = {distance:.2e} (bound {bound:.1e}), \
             engine torque {:.1} N m",
            point.trim.controls.drive_torque_n_m
        );
        assert!(distance < bound, "{distance}");
        // Exactly one neutral multiplier: none of the modes kept is another.
        for m in &point.modes {
            assert!(
                m.damping_per_s.abs() > 1e-6 || m.frequency_hz > 1e-6,
                "a second neutral mode: {m:?}"
            );
        }
    }
}

#[test]
fn drive_train_keys_are_checked_against_the_engine() {
    let cases = [
        (
            drive_table("locked", ""),
            "rotor.drive_train.shaft_stiffness_n_m_per_rad",
        ),
        (
            drive_table("free", "shaft_stiffness_n_m_per_rad = 1e5"),
            "rotor.drive_train.shaft_stiffness_n_m_per_rad",
        ),
        (
            drive_table("governed", "governor_gain_n_m_s_per_rad = 1e4"),
            "rotor.drive_train.governor_time_constant_s",
        ),
        (
            drive_table("locked", "shaft_stiffness_n_m_per_rad = -3.0"),
            "rotor.drive_train.shaft_stiffness_n_m_per_rad",
        ),
    ];
    for (table, key) in cases {
        let text = uniform_blade::text(3, false, Some(1000.0), &table);
        let err = AircraftSpec::parse(&text, "drive.toml")
            .and_then(|s| s.validate("drive.toml").map(|()| s))
            .expect_err(&table);
        let message = err.to_string();
        assert!(message.contains(key), "{table}: {message}");
        assert!(message.contains("drive.toml"), "{message}");
    }
    // `[dofs] rotor_speed = false` makes the table inert: no azimuth coordinate.
    let text = uniform_blade::text(3, false, Some(1000.0), &drive_table("free", ""))
        .replace("wing = false", "wing = false\nrotor_speed = false");
    let model = model_of(&text);
    assert_eq!(model.layout.drive, (3, 0));
    assert!(model.drive_torque_row().is_none());
    let text = uniform_blade::text(3, false, Some(1000.0), &drive_table("free", ""));
    assert_eq!(model_of(&text).layout.drive, (3, 1));
}
