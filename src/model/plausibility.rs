//! Plausibility of an aircraft that passed validation: values each inside its range that make
//! no physical sense together. These are warnings, never errors: a study may explore odd
//! rotors on purpose, but a Lock number of 10^9 is usually a typo in `flap_inertia_kg_m2` or
//! `density_kg_m3`, and the trim then stalls with no hint why.

use crate::model::aircraft::AircraftSpec;
use crate::model::system::Model;
use std::path::Path;

/// Lock number gamma = rho a c R^4 / I_b: conventional rotors lie near 3 to 10.
pub const LOCK_NUMBER: (f64, f64) = (1.0, 15.0);
/// Rotating flap frequency (per rev) of a uniform hinged blade: 1 (articulated) to about 1.5
/// (very stiff hingeless).
pub const FLAP_FREQUENCY_PER_REV: (f64, f64) = (1.0, 1.5);
/// Rotating lag frequency (per rev): soft in-plane rotors lie below 1, stiff ones above; more
/// than 3/rev is a rigid blade in all but name.
pub const LAG_FREQUENCY_PER_REV: (f64, f64) = (0.05, 3.0);
/// Disk loading T / (pi R^2) (N/m^2) at the trim target: helicopters near 100 to 500,
/// tiltrotors near 500 to 1200.
pub const DISK_LOADING_N_M2: (f64, f64) = (50.0, 2000.0);

/// The warnings for a model built from `spec`: each names the quantity, its value, how it was
/// formed and the usual range.
#[must_use]
pub fn warnings(model: &Model, spec: &AircraftSpec) -> Vec<String> {
    let r = &model.rotor;
    let mut out = Vec::new();
    let mut check = |name: &str, value: f64, (lo, hi): (f64, f64), how: &str| {
        if !(value.is_finite() && value >= lo && value <= hi) {
            out.push(format!(
                "{name} = {value:.4e} lies outside the usual [{lo}, {hi}] ({how}); check the inputs it is formed from"
            ));
        }
    };
    check(
        "Lock number",
        r.lock_number,
        LOCK_NUMBER,
        "rho a c R^4 / I_b from atmosphere.density_kg_m3, rotor.airfoil, rotor.chord_m/solidity, rotor.radius_m, rotor.flap_inertia_kg_m2",
    );
    let inertia_omega2 = r.flap_inertia * r.omega_rad_s * r.omega_rad_s;
    let offset = |hinge_m: f64| {
        let e = hinge_m / r.radius_m;
        1.5 * e / (1.0 - e)
    };
    if spec.dofs.flap {
        let nu2 = 1.0 + offset(r.flap_hinge_m) + r.flap_spring / inertia_omega2;
        check(
            "flap frequency (/rev, uniform-blade estimate)",
            nu2.sqrt(),
            FLAP_FREQUENCY_PER_REV,
            "sqrt(1 + 3e/(2(1-e)) + K_beta/(I_b Omega^2)) from rotor.flap_hinge_offset, rotor.flap_spring_n_m_per_rad",
        );
    }
    if spec.dofs.lag {
        let nu2 = offset(r.lag_hinge_m) + r.lag_spring / inertia_omega2;
        check(
            "lag frequency (/rev, uniform-blade estimate)",
            nu2.sqrt(),
            LAG_FREQUENCY_PER_REV,
            "sqrt(3e/(2(1-e)) + K_zeta/(I_b Omega^2)) from rotor.lag_hinge_offset, rotor.lag_spring_n_m_per_rad",
        );
    }
    let tip_speed = r.omega_rad_s * r.radius_m;
    let disk_loading =
        spec.target_thrust_coefficient() * spec.atmosphere.density_kg_m3 * tip_speed * tip_speed;
    if spec.target_thrust_coefficient() > 0.0 {
        check(
            "disk loading (N/m^2)",
            disk_loading,
            DISK_LOADING_N_M2,
            "C_T rho (Omega R)^2 from the trim target, atmosphere.density_kg_m3, rotor.rotor_speed_rad_s, rotor.radius_m",
        );
    }
    out
}

/// Prints the warnings for the aircraft file `file` on standard error, one line each.
pub fn warn(model: &Model, spec: &AircraftSpec, file: &Path) {
    for w in warnings(model, spec) {
        eprintln!("warning: {}: {w}", file.display());
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn baseline() -> (AircraftSpec, std::path::PathBuf) {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/aircraft/baseline.toml");
        AircraftSpec::load(&path).unwrap()
    }

    #[test]
    fn the_baseline_is_plausible_and_a_tiny_blade_inertia_is_not() {
        let (spec, base) = baseline();
        let model = Model::new(&spec, &base).unwrap();
        // Table 1 of the paper: Lock number 3.83.
        assert!(
            (model.rotor.lock_number - 3.83).abs() < 0.05,
            "{}",
            model.rotor.lock_number
        );
        assert!(
            warnings(&model, &spec).is_empty(),
            "{:?}",
            warnings(&model, &spec)
        );
        let mut odd = spec.clone();
        odd.rotor.flap_inertia_kg_m2 = Some(1e-6);
        odd.rotor.mass_per_length_kg_m = None;
        let model = Model::new(&odd, &base).unwrap();
        let w = warnings(&model, &odd);
        assert!(w.iter().any(|m| m.starts_with("Lock number")), "{w:?}");
        let mut dense = spec;
        dense.atmosphere.density_kg_m3 = 1e6;
        let model = Model::new(&dense, &base).unwrap();
        let w = warnings(&model, &dense);
        assert!(w.iter().any(|m| m.starts_with("Lock number")), "{w:?}");
        assert!(w.iter().any(|m| m.starts_with("disk loading")), "{w:?}");
    }
}
