//! The isolated test rotor of the analysis tests, as aircraft TOML: three blades, radius
//! 3.82 m, chord 0.356 m, 48 rad/s, flap inertia 142 kg m^2 (the baseline's rotor), an
//! analytic airfoil (lift slope 5.7, no drag), quasi-steady aerodynamics, uniform inflow and
//! trim to zero thrust; flap only, on a massless pylon of zero length unless told otherwise.

use tiltsweep::model::aircraft::AircraftSpec;
use tiltsweep::model::system::Model;

/// Rotor speed Omega (rad/s).
pub const ROTOR_SPEED_RAD_S: f64 = 48.0;
/// Rotor radius R (m).
pub const RADIUS_M: f64 = 3.82;
/// Blade flap inertia about the flap hinge (kg m^2).
pub const FLAP_INERTIA_KG_M2: f64 = 142.0;

/// A massless pylon of zero length: the hub on a rigid support.
pub const MASSLESS_PYLON: &str = "[pylon]\nlength_m = 0.0\nmass_kg = 0.0";

/// The `[trim]` table of the isolated-rotor tests: zero thrust, converged to 1e-11.
pub const HOVER_TRIM: &str = "[trim]\nthrust_coefficient = 0.0\ncollocation_points = 9\nmax_iterations = 20\ntolerance = 1e-11";

/// What a test changes on the isolated rotor.
#[derive(Clone, Copy, Debug)]
pub struct TestRotor<'a> {
    /// More `[rotor]` lines (hinge offsets, springs, cut-out, quadrature...).
    pub rotor: &'a str,
    /// The `[pylon]` table and any further tables (`[wing]`...).
    pub pylon: &'a str,
    /// Air density (kg/m^3).
    pub density_kg_m3: f64,
    /// Speed of sound (m/s); 1e9 removes compressibility.
    pub speed_of_sound_m_s: f64,
    /// Lag degrees of freedom.
    pub lag: bool,
    /// Wing degrees of freedom.
    pub wing: bool,
}

impl Default for TestRotor<'_> {
    fn default() -> Self {
        Self {
            rotor: "",
            pylon: MASSLESS_PYLON,
            density_kg_m3: 1.2586,
            speed_of_sound_m_s: 340.0,
            lag: false,
            wing: false,
        }
    }
}

impl TestRotor<'_> {
    /// The aircraft TOML.
    pub fn toml(&self) -> String {
        let Self {
            rotor,
            pylon,
            density_kg_m3,
            speed_of_sound_m_s,
            lag,
            wing,
        } = self;
        format!(
            r#"
[rotor]
blades = 3
radius_m = {RADIUS_M}
chord_m = 0.356
rotor_speed_rad_s = {ROTOR_SPEED_RAD_S}
flap_inertia_kg_m2 = {FLAP_INERTIA_KG_M2}
airfoil = {{ model = "analytic", lift_slope_per_rad = 5.7, drag_coefficient = 0.0 }}
unsteady_terms = false
{rotor}
{pylon}
{}"#,
            after_pylon(*density_kg_m3, *speed_of_sound_m_s, *lag, *wing)
        )
    }

    /// The parsed aircraft.
    pub fn spec(&self) -> AircraftSpec {
        AircraftSpec::parse(&self.toml(), "<test>").expect("valid test aircraft")
    }

    /// The model (the aircraft has no files to find).
    pub fn model(&self) -> Model {
        model_of(&self.toml())
    }
}

/// The tables of a test aircraft after `[rotor]` and `[pylon]`: the atmosphere, uniform
/// inflow, flap (and `lag`, `wing`) degrees of freedom, and trim to zero thrust.
pub fn after_pylon(density_kg_m3: f64, speed_of_sound_m_s: f64, lag: bool, wing: bool) -> String {
    format!(
        r#"[atmosphere]
density_kg_m3 = {density_kg_m3}
speed_of_sound_m_s = {speed_of_sound_m_s}
[inflow]
model = "uniform"
[dofs]
flap = true
lag = {lag}
wing = {wing}
{HOVER_TRIM}
"#
    )
}

/// The model of a test aircraft's TOML (no files to find).
pub fn model_of(text: &str) -> Model {
    let spec = AircraftSpec::parse(text, "<test>").expect("valid test aircraft");
    Model::new(&spec, std::path::Path::new(".")).expect("model")
}

/// The gimballed-hub tests' rotor (the XV-15's): rotor speed Omega (rad/s).
pub const XV15_ROTOR_SPEED_RAD_S: f64 = 47.962;
/// The gimballed-hub tests' rotor radius R (m).
pub const XV15_RADIUS_M: f64 = 3.81;
/// The gimballed-hub tests' blade flap inertia (kg m^2).
pub const XV15_FLAP_INERTIA_KG_M2: f64 = 139.0;

/// The head of the gimballed-hub tests' `[rotor]` table: `blades` blades of the XV-15's radius,
/// chord, rotor speed and flap inertia; the test adds the hub, springs and airfoil lines.
pub fn xv15_rotor_head(blades: usize) -> String {
    format!(
        "[rotor]\nblades = {blades}\nradius_m = {XV15_RADIUS_M}\nchord_m = 0.3556\n\
         rotor_speed_rad_s = {XV15_ROTOR_SPEED_RAD_S}\nflap_inertia_kg_m2 = {XV15_FLAP_INERTIA_KG_M2}\n"
    )
}

/// The uniform blade of the feathering and apparent-mass closed forms: hinges at the shaft,
/// 12 kg/m over 5 m, chord 0.4 m, 40 rad/s, aerodynamic from 0.2 R, the analytic airfoil
/// (5.7 per rad, c_d 0.012), no twist, uniform inflow, air of 1.2 kg/m^3 without
/// compressibility, zero thrust target.
pub mod uniform_blade {
    /// Rotor speed (rad/s).
    pub const OMEGA: f64 = 40.0;
    /// Radius (m).
    pub const RADIUS: f64 = 5.0;
    /// Chord (m).
    pub const CHORD: f64 = 0.4;
    /// Mass per length (kg/m).
    pub const MASS_PER_LENGTH: f64 = 12.0;
    /// Root cut-out (r/R).
    pub const ROOT_CUTOUT: f64 = 0.2;
    /// Lift slope (1/rad).
    pub const LIFT_SLOPE: f64 = 5.7;
    /// Drag coefficient.
    pub const DRAG: f64 = 0.012;
    /// Air density (kg/m^3).
    pub const DENSITY: f64 = 1.2;

    /// The aircraft text: `blades` blades, flap on the spring `flap_spring` (N m/rad; `None`:
    /// flap locked), lag locked, `unsteady_terms = unsteady`, and `rotor_tables` (sub-tables
    /// of `[rotor]` such as `[rotor.pitch_dynamics]`, or empty).
    #[must_use]
    pub fn text(
        blades: usize,
        unsteady: bool,
        flap_spring: Option<f64>,
        rotor_tables: &str,
    ) -> String {
        let flap = flap_spring.is_some();
        let spring = flap_spring.unwrap_or(0.0);
        let (pylon, trim) = (super::MASSLESS_PYLON, super::HOVER_TRIM);
        format!(
            r#"
[rotor]
blades = {blades}
radius_m = {RADIUS}
chord_m = {CHORD}
rotor_speed_rad_s = {OMEGA}
mass_per_length_kg_m = {MASS_PER_LENGTH}
root_cutout = {ROOT_CUTOUT}
flap_spring_n_m_per_rad = {spring}
airfoil = {{ model = "analytic", lift_slope_per_rad = {LIFT_SLOPE}, drag_coefficient = {DRAG} }}
unsteady_terms = {unsteady}
{rotor_tables}
{pylon}
[atmosphere]
density_kg_m3 = {DENSITY}
speed_of_sound_m_s = 1e9
[inflow]
model = "uniform"
[dofs]
flap = {flap}
lag = false
wing = false
{trim}
"#
        )
    }
}
