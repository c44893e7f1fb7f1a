//! `tiltsweep modes`: the structure's coupled modes in vacuum against closed forms.
//!
//! - One wing mode that nothing couples to (a tip translation along the shaft with the flap
//!   locked: the blades move with the hub as rigid masses, the lag hinges' axes are parallel to
//!   the motion) has `omega = sqrt(K / M)` and `zeta = C / (2 sqrt(K M))` with `M` the wing's
//!   mass plus the pylon's and the blades' masses, exactly.
//! - A rigid tip body (the pylon, CG offset along the tilted shaft, principal inertias in shaft
//!   axes) adds `t^T M_b t` to a wing mode of tip shape `t`, `M_b` its 6 x 6 mass matrix about
//!   the pivot in root axes: `m |u + theta x r|^2 + theta^T R I R^T theta`.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use std::path::Path;
use tiltsweep::analysis::vacuum_modes::{VacuumModes, vacuum_modes};
use tiltsweep::model::aircraft::AircraftSpec;

use crate::support::vacuum::{
    BLADES, MASS_PER_LENGTH_KG_M as MASS_PER_LENGTH, RADIUS_M as RADIUS,
    ROTOR_SPEED_RAD_S as OMEGA, aircraft, pylon_of_mass,
};

fn modes_of(text: &str, tilt_deg: f64) -> VacuumModes {
    let spec = AircraftSpec::parse(text, "test.toml").unwrap();
    vacuum_modes(&spec, Path::new("."), tilt_deg).unwrap()
}

#[test]
fn one_wing_mode_alone_has_the_closed_form_frequency_and_damping_ratio() {
    let (mass, stiffness, damping, pylon_mass) = (1234.5, 3.7e6, 2900.0, 640.0);
    let text = aircraft(
        "flap = false\nlag = true\nwing = true",
        &pylon_of_mass(pylon_mass),
        &format!(
            "[[wing.modes]]\nname = \"q\"\nmass = {mass}\nstiffness = {stiffness}\n\
             damping = {damping}\ntip_shape = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]"
        ),
    );
    // Airplane mode: the shaft points forward (-x), so u_x is along the shaft.
    let result = modes_of(&text, 90.0);
    let blade_mass = MASS_PER_LENGTH * RADIUS;
    let total = mass + pylon_mass + BLADES * blade_mass;
    let w = &result.wing_masses[0];
    assert_eq!(w.name, "wing.q");
    assert!((w.pylon - pylon_mass).abs() <= 1e-10 * total, "{w:?}");
    assert!(
        (w.rotor - BLADES * blade_mass).abs() <= 1e-10 * total,
        "{w:?}"
    );
    assert!((w.total - total).abs() <= 1e-10 * total, "{w:?}");
    let mode = result
        .modes
        .iter()
        .find(|m| m.label == "wing.q")
        .unwrap_or_else(|| panic!("no wing.q mode in {:?}", result.modes));
    let omega_n = (stiffness / total).sqrt();
    let zeta = damping / (2.0 * (stiffness * total).sqrt());
    // The damped frequency omega_n sqrt(1 - zeta^2), per rev.
    let damped_per_rev = omega_n * (1.0 - zeta * zeta).sqrt() / OMEGA;
    let got_zeta = mode.damping_ratio.unwrap();
    println!(
        "frequency {:.15} per rev (closed form {damped_per_rev:.15}), damping ratio {got_zeta:.15} \
         (closed form {zeta:.15})",
        mode.frequency_per_rev
    );
    assert!(
        (mode.frequency_per_rev - damped_per_rev).abs() <= 1e-10 * damped_per_rev,
        "{} vs {damped_per_rev}",
        mode.frequency_per_rev
    );
    assert!(
        (got_zeta - zeta).abs() <= 1e-10 * zeta,
        "{got_zeta} vs {zeta}"
    );
    let hz = omega_n * (1.0 - zeta * zeta).sqrt() / (2.0 * std::f64::consts::PI);
    assert!((mode.frequency_hz - hz).abs() <= 1e-10 * hz);
}

/// `t^T M_b t` for a rigid body of mass `m`, CG at `cg` along the shaft, principal inertias
/// `[roll, pitch, yaw]` about shaft x, y, z, on a pylon tilted by `tilt_deg`.
fn rigid_body_generalized_mass(
    t: [f64; 6],
    m: f64,
    cg: f64,
    inertia: [f64; 3],
    tilt_deg: f64,
) -> f64 {
    let (s, c) = tilt_deg.to_radians().sin_cos();
    // Shaft axes in root axes: the tip frame rotated by -tilt about y.
    let axes = [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]];
    let r = [cg * axes[2][0], cg * axes[2][1], cg * axes[2][2]];
    let (u, th) = ([t[0], t[1], t[2]], [t[3], t[4], t[5]]);
    let cross = [
        th[1] * r[2] - th[2] * r[1],
        th[2] * r[0] - th[0] * r[2],
        th[0] * r[1] - th[1] * r[0],
    ];
    let v: f64 = (0..3).map(|i| (u[i] + cross[i]).powi(2)).sum();
    let rot: f64 = (0..3)
        .map(|k| {
            let along: f64 = (0..3).map(|i| th[i] * axes[k][i]).sum();
            inertia[k] * along * along
        })
        .sum();
    m * v + rot
}

#[test]
fn a_rigid_tip_body_adds_its_mass_and_inertia_through_the_tip_shapes() {
    let (m, cg, inertia) = (700.0, 0.5, [900.0, 1600.0, 500.0]);
    let shapes = [
        [0.3, -0.2, 1.0, 0.25, 0.4, -0.15],
        [1.0, 0.1, -0.3, -0.05, 0.2, -0.27],
        [0.0, 0.0, 0.0, 0.1, 1.0, 0.3],
    ];
    let modes: Vec<String> = shapes
        .iter()
        .enumerate()
        .map(|(k, t)| {
            format!(
                "[[wing.modes]]\nname = \"m{k}\"\nmass = {}\nstiffness = {}\ndamping = 100.0\n\
                 tip_shape = [{}]\n",
                1000.0 * (k + 1) as f64,
                4.0e6 * (k + 1) as f64,
                t.map(|x| x.to_string()).join(", ")
            )
        })
        .collect();
    let modes = modes.concat();
    let pylon = format!(
        "mass_kg = {m}\ncg_from_pivot_m = {cg}\nroll_inertia_kg_m2 = {}\n\
         pitch_inertia_kg_m2 = {}\nyaw_inertia_kg_m2 = {}",
        inertia[0], inertia[1], inertia[2]
    );
    for tilt in [0.0, 37.0, 90.0] {
        let result = modes_of(
            &aircraft("flap = true\nlag = true\nwing = true", &pylon, &modes),
            tilt,
        );
        for (k, t) in shapes.iter().enumerate() {
            let expected = rigid_body_generalized_mass(*t, m, cg, inertia, tilt);
            let got = result.wing_masses[k].pylon;
            println!("tilt {tilt}: mode m{k}: pylon adds {got:.12} (closed form {expected:.12})");
            assert!(
                (got - expected).abs() <= 1e-10 * expected.abs().max(1.0),
                "tilt {tilt}, mode {k}: {got} vs {expected}"
            );
            let w = &result.wing_masses[k];
            assert!((w.total - (w.own + w.pylon + w.rotor)).abs() <= 1e-9 * w.total);
        }
    }
}
