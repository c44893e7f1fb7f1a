//! The gimballed hub's closed forms (`src/model/gimbal.rs`): gimbal frequency (1.018/rev with
//! the XV-15 data), the per-blade spring of the cyclic coordinates reproducing it through the
//! rigid-blade formula, coning from blade bending, and the coupling per coordinate.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use tiltsweep::model::blade::rigid_flap_frequency_per_rev;
use tiltsweep::model::gimbal::{
    HubFlapProperties, MultiBladeKind, coning_frequency_per_rev, coning_spring_for_frequency,
    gimbal_frequency_per_rev,
};
use tiltsweep::model::units::DeckUnits;

const XV15_OMEGA: f64 = 458.0 * std::f64::consts::PI / 30.0;

#[test]
fn xv15_gimbal_frequency_is_1_018_per_rev() {
    let k_g = 12_587.0 * DeckUnits::FtSlugLb.moment();
    let nu = gimbal_frequency_per_rev(k_g, 3, 139.0, XV15_OMEGA);
    println!("XV-15 gimbal: K_g = {k_g:.1} N m/rad, nu = {nu:.5}/rev");
    assert!((nu - 1.018).abs() < 5e-4, "{nu}");
}

#[test]
fn per_blade_gimbal_spring_reproduces_the_gimbal_frequency() {
    for blades in [3, 4, 5] {
        let (k_g, i_b, k_0) = (2.0e4, 140.0, 1.5e5);
        let hub = HubFlapProperties {
            blades,
            bending_spring_n_m_per_rad: k_0,
            gimbal_spring_n_m_per_rad: Some(k_g),
            bending_pitch_flap: -0.1,
            gimbal_pitch_flap: -0.27,
            cyclic_blade_bending: false,
        };
        let per_blade = hub.per_blade_spring(MultiBladeKind::Cyclic(1));
        assert!((per_blade - 2.0 * k_g / blades as f64).abs() < 1e-9);
        // A blade hinged at the shaft with that spring flaps at the gimbal's frequency.
        let nu_blade = rigid_flap_frequency_per_rev(per_blade, i_b, 0.0, 0.0, XV15_OMEGA);
        let nu_g = gimbal_frequency_per_rev(k_g, blades, i_b, XV15_OMEGA);
        assert!((nu_blade - nu_g).abs() < 1e-14);
        // Coning and the higher cyclic and differential coordinates bend the blades.
        for kind in [
            MultiBladeKind::Collective,
            MultiBladeKind::Cyclic(2),
            MultiBladeKind::Differential,
        ] {
            assert_eq!(hub.per_blade_spring(kind), k_0);
            assert_eq!(hub.pitch_flap(kind), -0.1);
        }
        assert_eq!(hub.pitch_flap(MultiBladeKind::Cyclic(1)), -0.27);
        assert!(hub.is_gimbal(MultiBladeKind::Cyclic(1)));
    }
    // An articulated hub treats every coordinate alike.
    let art = HubFlapProperties::articulated(3, 5.0e4, -0.27);
    assert_eq!(art.per_blade_spring(MultiBladeKind::Cyclic(1)), 5.0e4);
    assert!(!art.is_gimbal(MultiBladeKind::Cyclic(1)));
}

#[test]
fn coning_spring_and_frequency_are_inverse() {
    for nu in [1.0, 1.3, 1.9] {
        let k = coning_spring_for_frequency(nu, 139.0, XV15_OMEGA);
        assert!((coning_frequency_per_rev(k, 139.0, XV15_OMEGA) - nu).abs() < 1e-14);
    }
}

#[test]
fn cyclic_blade_bending_needs_a_gimbal() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/aircraft/baseline.toml");
    let text = std::fs::read_to_string(path).unwrap().replacen(
        "[rotor]\n",
        "[rotor]\ncyclic_blade_bending = true\n",
        1,
    );
    let err = tiltsweep::model::aircraft::AircraftSpec::parse(&text, "baseline-edited.toml")
        .expect_err("an articulated hub has no gimbal to bend on");
    let message = err.to_string();
    assert!(
        message.contains("baseline-edited.toml")
            && message.contains("rotor.cyclic_blade_bending")
            && message.contains("gimballed"),
        "{message}"
    );
}
