//! The aircraft input file (TOML, SI units): rotor, pylon, wing, atmosphere, inflow, active DOFs.
//!
//! Unknown keys are errors; every value is validated and a problem names the file, the key path
//! and the value. `docs/aircraft.md` documents every key.

use super::airfoil::AirfoilSpec;
use super::blade::BladeTableSpec;
use super::gimbal::HubKind;
use super::input::{InputError, InputIssue, Validator, from_toml_error};
use super::wing::WingSpec;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The tables every aircraft file must have. The others have documented meanings when absent:
/// no `[wing]` is a rigid hub support, `[dofs]` defaults to every degree of freedom, `[trim]` to
/// C_T/sigma = 0.08 with the default solver settings.
pub const REQUIRED_TABLES: [&str; 4] = ["rotor", "pylon", "atmosphere", "inflow"];

/// The whole aircraft file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AircraftSpec {
    /// Free-text name.
    #[serde(default)]
    pub name: String,
    /// The rotor.
    pub rotor: RotorSpec,
    /// The rigid pylon between wing tip and hub.
    pub pylon: PylonSpec,
    /// The elastic wing; absent = rigid support (an isolated rotor on a fixed hub).
    #[serde(default)]
    pub wing: Option<WingSpec>,
    /// The air (required: the density sets every aerodynamic load).
    pub atmosphere: AtmosphereSpec,
    /// The inflow model (required: it changes the state vector and the damping).
    pub inflow: InflowSpec,
    /// Which degrees of freedom are active.
    #[serde(default)]
    pub dofs: DofSpec,
    /// Trim targets and solver settings.
    #[serde(default)]
    pub trim: TrimSpec,
}

/// Rotor parameters (paper Table 1, rotor half).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorSpec {
    /// Number of blades N_b (>= 2).
    pub blades: usize,
    /// Rotor radius R (m).
    pub radius_m: f64,
    /// Blade chord c (m); give `chord_m` or `solidity`, not both.
    #[serde(default)]
    pub chord_m: Option<f64>,
    /// Solidity sigma = N_b c / (pi R).
    #[serde(default)]
    pub solidity: Option<f64>,
    /// Rotor speed Omega (rad/s).
    pub rotor_speed_rad_s: f64,
    /// Linear twist from root to tip (deg, negative = washout).
    #[serde(default)]
    pub twist_deg: f64,
    /// Root cut-out: start of the aerodynamic blade as a fraction of R.
    #[serde(default)]
    pub root_cutout: f64,
    /// Flap hinge offset as a fraction of R.
    #[serde(default)]
    pub flap_hinge_offset: f64,
    /// Lag hinge offset as a fraction of R (>= flap hinge offset).
    #[serde(default)]
    pub lag_hinge_offset: f64,
    /// Flap hinge spring (N m/rad); a gimballed hub's coning (blade bending) spring. Default:
    /// the blade table's equivalent spring, or 0 without a table.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flap_spring_n_m_per_rad: Option<f64>,
    /// Lag hinge spring (N m/rad). Default: the blade table's equivalent spring, or 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lag_spring_n_m_per_rad: Option<f64>,
    /// Elastic flap-lag coupling of explicit hinge springs (Ormiston and Hodges' `R`, 0 to 1):
    /// the fraction of the flap and lag springs' flexibility outboard of the pitch bearing,
    /// whose principal axes turn with the blade pitch (docs/MODEL.md). Default: none (0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elastic_coupling: Option<f64>,
    /// Lag damper (N m s/rad).
    #[serde(default)]
    pub lag_damper_n_m_s_per_rad: f64,
    /// Blade flap moment of inertia about the flap hinge I_b (kg m^2). The blade mass is
    /// taken as uniform along the blade outboard of the lag hinge with this inertia, unless
    /// `mass_per_length_kg_m` is given.
    #[serde(default)]
    pub flap_inertia_kg_m2: Option<f64>,
    /// Uniform blade mass per unit length (kg/m) outboard of the lag hinge.
    #[serde(default)]
    pub mass_per_length_kg_m: Option<f64>,
    /// Precone (deg): the flap angle where the flap spring is relaxed.
    #[serde(default)]
    pub precone_deg: f64,
    /// Pitch-flap coupling K_p = tan(delta_3): pitch change -K_p beta.
    #[serde(default)]
    pub pitch_flap_coupling: f64,
    /// Pitch-lag coupling: pitch change -K_xi xi.
    #[serde(default)]
    pub pitch_lag_coupling: f64,
    /// How the blades attach to the shaft: `"articulated"` (default: every blade on its own
    /// hinges and springs) or `"gimballed"` (cyclic flap about the gimbal with
    /// `gimbal_spring_n_m_per_rad` and the coupling `pitch_flap_coupling`; coning and the other
    /// flap coordinates with the flap spring and `coning_pitch_flap_coupling`; `gimbal.rs`).
    #[serde(default)]
    pub hub: HubKind,
    /// Gimbal spring (N m per rad of rotor tilt); required with `hub = "gimballed"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gimbal_spring_n_m_per_rad: Option<f64>,
    /// Gimballed hub: pitch-flap coupling of coning (and the other bending coordinates);
    /// default `pitch_flap_coupling`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coning_pitch_flap_coupling: Option<f64>,
    /// Gimballed hub: the blades also bend relative to the gimbal in the cyclic modes, so the
    /// gimbal spring and the blade's flexure (with its flap-lag coupling) act in series on the
    /// cyclic flap (a massless gimbal; `gimbal.rs`). Default false: the cyclic flap is the
    /// gimbal's rigid tilt and the flexure bends only in coning.
    #[serde(default, skip_serializing_if = "is_false")]
    pub cyclic_blade_bending: bool,
    /// The blade as tables over r/R (mass, flap and lag stiffness): inertia by quadrature,
    /// hinge springs from the rotating beam's first modes (`blade.rs`); exclusive with
    /// `flap_inertia_kg_m2` and `mass_per_length_kg_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub blade_table: Option<BladeTableSpec>,
    /// The blade's feathering degree of freedom (`[rotor.pitch_dynamics]`): the control system
    /// as a spring and damper about the feathering axis, the blade's torsional inertia and its
    /// chordwise c.g. and aerodynamic-centre offsets. Absent: rigid pitch (the commanded pitch
    /// plus the kinematic couplings, no state).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_dynamics: Option<PitchDynamicsSpec>,
    /// The pitch-horn and pitch-link geometry (`[rotor.pitch_horn]`): the pitch-flap and
    /// pitch-lag couplings follow from it at each blade's commanded pitch, in place of the
    /// constants `pitch_flap_coupling`, `coning_pitch_flap_coupling` and `pitch_lag_coupling`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_horn: Option<PitchHornSpec>,
    /// The rotor-speed degree of freedom (`[rotor.drive_train]`): the rotor's azimuth
    /// perturbation `psi_s` on the drive train's inertia, held by a shaft spring (engine
    /// locked), a governor, or nothing (engine torque constant). Absent: the rotor turns at
    /// exactly `rotor_speed_rad_s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drive_train: Option<DriveTrainSpec>,
    /// Radial station where the collective is defined, as a fraction of R.
    #[serde(default = "default_collective_station")]
    pub collective_reference_station: f64,
    /// Airfoil of the blade.
    pub airfoil: AirfoilSpec,
    /// Gauss-Legendre points along the blade for the aerodynamic loads.
    #[serde(default = "default_quadrature")]
    pub quadrature_points: usize,
    /// Include the unsteady terms of paper eq. 13-14 (3/4-chord pitch rate, apparent mass).
    #[serde(default = "default_true")]
    pub unsteady_terms: bool,
}

/// The blade's rigid feathering about the pitch axis on a flexible control system
/// (docs/MODEL.md, "Blade pitch dynamics"): one feathering coordinate per blade, in multi-blade
/// coordinates, measured from the commanded pitch (the control system's deflection).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PitchDynamicsSpec {
    /// Control-system stiffness about the feathering axis (N m/rad): pitch link, swashplate and
    /// actuator in series, as seen at the blade.
    pub control_stiffness_n_m_per_rad: f64,
    /// Control-system damping about the feathering axis (N m s/rad).
    #[serde(default)]
    pub control_damping_n_m_s_per_rad: f64,
    /// Torsional (polar) inertia of the blade outboard of the lag hinge about the feathering
    /// axis (kg m^2), distributed along the span like the mass.
    pub torsional_inertia_kg_m2: f64,
    /// Chordwise offset of the section centre of gravity behind the feathering axis (m,
    /// positive aft), the same at every section.
    #[serde(default)]
    pub cg_offset_m: f64,
    /// Chordwise offset of the section aerodynamic centre (where lift and drag act and C_m is
    /// taken) behind the feathering axis (m, positive aft), the same at every section.
    #[serde(default)]
    pub ac_offset_m: f64,
}

/// What holds the rotor's speed (`[rotor.drive_train] engine`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EngineKind {
    /// The engine side is held at the nominal speed: the rotor and drive inertia twist the
    /// shaft (and interconnect) spring `shaft_stiffness_n_m_per_rad` (with its damper).
    Locked,
    /// A proportional-integral governor on the rotor speed: the engine torque changes by
    /// `-K_g (dOmega + psi_s / tau)` (gain `governor_gain_n_m_s_per_rad`, integral time
    /// constant `governor_time_constant_s`).
    Governed,
    /// The engine torque stays at its trimmed value whatever the speed: the rotor speed is
    /// held by the rotor's aerodynamic torque alone, and the rotor's azimuth is neutral (its
    /// Floquet multiplier 1 is removed from the modes).
    Free,
}

impl EngineKind {
    /// The value as written in the aircraft file.
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Self::Locked => "locked",
            Self::Governed => "governed",
            Self::Free => "free",
        }
    }
}

/// The rotor-speed degree of freedom (docs/MODEL.md, "Rotor speed and drive train"): the
/// rotor's azimuth perturbation `psi_s` (rad) from `Omega t`, one coordinate shared by all
/// blades, on the inertia of the hub and drive train referred to rotor speed. The blades'
/// own inertia about the shaft comes from their mass; the engine's trimmed torque balances
/// the rotor's mean torque.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveTrainSpec {
    /// What holds the rotor speed.
    pub engine: EngineKind,
    /// Inertia about the shaft of everything that turns with the rotor apart from the blades
    /// (hub, rotor shaft, gearbox, engine), referred to rotor speed (kg m^2).
    pub inertia_kg_m2: f64,
    /// `engine = "locked"`: torsional stiffness of the shaft and interconnect between the
    /// rotor and the held engine side, referred to rotor speed (N m/rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shaft_stiffness_n_m_per_rad: Option<f64>,
    /// `engine = "locked"`: the shaft's torsional damping (N m s/rad); default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shaft_damping_n_m_s_per_rad: Option<f64>,
    /// `engine = "governed"`: the governor's torque per rotor-speed error (N m s/rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub governor_gain_n_m_s_per_rad: Option<f64>,
    /// `engine = "governed"`: the governor's integral time constant (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub governor_time_constant_s: Option<f64>,
}

impl DriveTrainSpec {
    /// The torsional stiffness (N m/rad) and damping (N m s/rad) that act on the rotor's
    /// azimuth perturbation: the shaft's (locked), the governor's `K_g / tau` and `K_g`
    /// (governed), none (free). Valid after [`AircraftSpec::validate`].
    #[must_use]
    pub fn stiffness_and_damping(&self) -> (f64, f64) {
        match self.engine {
            EngineKind::Locked => (
                self.shaft_stiffness_n_m_per_rad.unwrap_or(0.0),
                self.shaft_damping_n_m_s_per_rad.unwrap_or(0.0),
            ),
            EngineKind::Governed => {
                let gain = self.governor_gain_n_m_s_per_rad.unwrap_or(0.0);
                (
                    gain / self.governor_time_constant_s.unwrap_or(f64::INFINITY),
                    gain,
                )
            }
            EngineKind::Free => (0.0, 0.0),
        }
    }

    fn validate(&self, v: &mut Validator) {
        v.non_negative("rotor.drive_train.inertia_kg_m2", self.inertia_kg_m2);
        let keys = [
            (
                "rotor.drive_train.shaft_stiffness_n_m_per_rad",
                self.shaft_stiffness_n_m_per_rad,
                EngineKind::Locked,
                true,
            ),
            (
                "rotor.drive_train.shaft_damping_n_m_s_per_rad",
                self.shaft_damping_n_m_s_per_rad,
                EngineKind::Locked,
                false,
            ),
            (
                "rotor.drive_train.governor_gain_n_m_s_per_rad",
                self.governor_gain_n_m_s_per_rad,
                EngineKind::Governed,
                true,
            ),
            (
                "rotor.drive_train.governor_time_constant_s",
                self.governor_time_constant_s,
                EngineKind::Governed,
                true,
            ),
        ];
        let engine_name = self.engine.key();
        for (key, value, applies_to, required) in keys {
            match value {
                Some(x) if self.engine != applies_to => v.issue(
                    key,
                    x,
                    format!(
                        "applies only with engine = \"{}\" (this drive train has engine = \"{engine_name}\")",
                        applies_to.key()
                    ),
                ),
                Some(x) if required => v.positive(key, x),
                Some(x) => v.non_negative(key, x),
                None if required && self.engine == applies_to => v.issue(
                    key,
                    "(missing)",
                    format!("required with engine = \"{engine_name}\""),
                ),
                None => {}
            }
        }
    }
}

/// The pitch horn and link (docs/MODEL.md, "Pitch-horn geometry"; `model::pitch_horn`), in the
/// blade frame at zero pitch before flap and lag: x outboard from the rotation axis, y toward
/// the leading edge, z up along the shaft.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PitchHornSpec {
    /// Radius of the pitch link's attachment on the horn from the rotation axis (m).
    pub radial_m: f64,
    /// Its distance ahead of the feathering axis at zero pitch (m; negative: a trailing horn).
    pub chordwise_m: f64,
    /// Its height above the feathering axis at zero pitch (m).
    #[serde(default)]
    pub normal_m: f64,
    /// The pitch link's lean from the shaft direction toward the leading edge (deg).
    #[serde(default)]
    pub link_lead_deg: f64,
    /// The pitch link's lean from the shaft direction outboard (deg).
    #[serde(default)]
    pub link_outboard_deg: f64,
}

impl PitchHornSpec {
    /// The geometry as the model uses it.
    #[must_use]
    pub fn geometry(&self) -> crate::model::pitch_horn::PitchHorn {
        crate::model::pitch_horn::PitchHorn::new(
            self.radial_m,
            self.chordwise_m,
            self.normal_m,
            self.link_lead_deg,
            self.link_outboard_deg,
        )
    }

    /// Checks the values against the rotor they belong to.
    fn validate(&self, v: &mut Validator, rotor: &RotorSpec) {
        v.in_range(
            "rotor.pitch_horn.radial_m",
            self.radial_m,
            0.0,
            rotor.radius_m,
        );
        let limit = 0.5 * rotor.radius_m;
        v.in_range(
            "rotor.pitch_horn.chordwise_m",
            self.chordwise_m,
            -limit,
            limit,
        );
        v.in_range("rotor.pitch_horn.normal_m", self.normal_m, -limit, limit);
        v.in_range(
            "rotor.pitch_horn.link_lead_deg",
            self.link_lead_deg,
            -60.0,
            60.0,
        );
        v.in_range(
            "rotor.pitch_horn.link_outboard_deg",
            self.link_outboard_deg,
            -60.0,
            60.0,
        );
        // The horn must have an arm about the feathering axis across the collectives a rotor
        // sees (-20 to 75 deg): the link's pull then turns the blade.
        let horn = self.geometry();
        let flap_hinge = rotor.flap_hinge_offset * rotor.radius_m;
        let lag_hinge = rotor.lag_hinge_offset * rotor.radius_m;
        let arm = self.chordwise_m.hypot(self.normal_m);
        let singular = (-20..=75).find(|&deg| {
            let c = horn.couplings(f64::from(deg).to_radians(), flap_hinge, lag_hinge);
            !(c.pitch_flap.is_finite() && c.pitch_flap.abs() < 20.0 && arm > 0.0)
        });
        if let Some(deg) = singular {
            v.issue(
                "rotor.pitch_horn.chordwise_m",
                self.chordwise_m,
                format!(
                    "the pitch link has no arm about the feathering axis at a collective of                      {deg} deg (|K_p| above 20): move the horn's end off the axis or lean the                      link less"
                ),
            );
        }
        for (key, value) in [
            ("rotor.pitch_flap_coupling", rotor.pitch_flap_coupling),
            ("rotor.pitch_lag_coupling", rotor.pitch_lag_coupling),
            (
                "rotor.coning_pitch_flap_coupling",
                rotor.coning_pitch_flap_coupling.unwrap_or(0.0),
            ),
        ] {
            if value != 0.0 {
                v.issue(
                    key,
                    value,
                    "with [rotor.pitch_horn] the couplings follow from the geometry: leave the \
                     constant out (or 0), or remove the pitch horn",
                );
            }
        }
    }
}

fn default_collective_station() -> f64 {
    0.75
}
fn default_quadrature() -> usize {
    12
}
fn default_true() -> bool {
    true
}

/// The rigid pylon (paper Fig. 1): pivot at the wing tip, hub at `length_m` along the shaft.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PylonSpec {
    /// Pivot-to-hub distance h along the shaft (m).
    pub length_m: f64,
    /// Mass of pylon, nacelle and hub (kg), blades excluded.
    pub mass_kg: f64,
    /// Distance of the pylon CG from the pivot along the shaft (m).
    #[serde(default)]
    pub cg_from_pivot_m: f64,
    /// Moments of inertia about the CG in shaft axes (kg m^2): about the pitch (tilt) axis.
    #[serde(default)]
    pub pitch_inertia_kg_m2: f64,
    /// About the roll axis (shaft x, in-plane, aft in helicopter mode).
    #[serde(default)]
    pub roll_inertia_kg_m2: f64,
    /// About the shaft axis.
    #[serde(default)]
    pub yaw_inertia_kg_m2: f64,
}

/// The atmosphere.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AtmosphereSpec {
    /// Air density (kg/m^3).
    pub density_kg_m3: f64,
    /// Speed of sound (m/s).
    pub speed_of_sound_m_s: f64,
}

impl Default for AtmosphereSpec {
    fn default() -> Self {
        Self {
            density_kg_m3: 1.225,
            speed_of_sound_m_s: 340.3,
        }
    }
}

/// The inflow model choice lives with the inflow models; re-exported here beside
/// [`InflowSpec`], which names it.
pub use super::inflow::InflowModelKind;

/// The inflow settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InflowSpec {
    /// Which model.
    pub model: InflowModelKind,
    /// Peters-He: largest harmonic `M_max` (the paper: 2). Ignored by the other models.
    #[serde(default = "default_harmonics")]
    pub harmonics: usize,
    /// Peters-He: radial shape functions per harmonic `S` (the paper: 3, so
    /// `S (2 M_max + 1) = 15` states). Ignored by the other models.
    #[serde(default = "default_shape_functions")]
    pub shape_functions: usize,
    /// Peters-He: wake-bending coefficient `K_R` (paper eq. 26-27, Keller's normalization:
    /// first-harmonic inflow per unit shaft rate per rev in hover); 0 switches it off.
    #[serde(default)]
    pub wake_bending: f64,
    /// Peters-He wake bending: the velocity the curvature divides by (`"resultant"`, the
    /// default, or `"axial"`, paper eq. 27 as printed; docs/MODEL.md). Not written when it is
    /// the default, so files and records without it are unchanged.
    #[serde(default, skip_serializing_if = "is_resultant_transport")]
    pub wake_bending_transport: crate::model::inflow::WakeTransport,
}

#[allow(clippy::trivially_copy_pass_by_ref)] // serde's skip_serializing_if passes a reference
fn is_resultant_transport(t: &crate::model::inflow::WakeTransport) -> bool {
    *t == crate::model::inflow::WakeTransport::Resultant
}

fn default_harmonics() -> usize {
    2
}

fn default_shape_functions() -> usize {
    3
}

/// Largest Peters-He truncation (harmonics and shape functions) the coupled model accepts.
pub const MAX_COUPLED_TRUNCATION: usize = 8;

impl Default for InflowSpec {
    fn default() -> Self {
        Self {
            model: InflowModelKind::Momentum,
            harmonics: default_harmonics(),
            shape_functions: default_shape_functions(),
            wake_bending: 0.0,
            wake_bending_transport: crate::model::inflow::WakeTransport::Resultant,
        }
    }
}

impl InflowSpec {
    /// The wake-bending setting of the Peters-He model (off when `wake_bending` is 0).
    #[must_use]
    pub fn wake_bending_model(&self) -> crate::model::inflow::WakeBending {
        if self.wake_bending == 0.0 {
            crate::model::inflow::WakeBending::OFF
        } else {
            crate::model::inflow::WakeBending::with_coefficient(self.wake_bending)
                .with_transport(self.wake_bending_transport)
        }
    }
}

/// A derived quantity checked for overflow: what it is, its value, the inputs it is formed from.
type Quantity<'a> = (&'a str, f64, Vec<(&'a str, f64)>);

/// Which degrees of freedom are active.
#[allow(clippy::struct_excessive_bools)] // one switch per degree-of-freedom family, as in the file
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DofSpec {
    /// Blade flap.
    pub flap: bool,
    /// Blade lag.
    pub lag: bool,
    /// Wing coordinates (false: rigid wing).
    pub wing: bool,
    /// Blade feathering, when the rotor has `[rotor.pitch_dynamics]` (false: rigid pitch, as
    /// without the table). Default true.
    #[serde(default = "default_true", skip_serializing_if = "is_true")]
    pub pitch: bool,
    /// The rotor's speed, when the rotor has `[rotor.drive_train]` (false: fixed rotor speed,
    /// as without the table). Default true.
    #[serde(default = "default_true", skip_serializing_if = "is_true")]
    pub rotor_speed: bool,
}

impl Default for DofSpec {
    fn default() -> Self {
        Self {
            flap: true,
            lag: true,
            wing: true,
            pitch: true,
            rotor_speed: true,
        }
    }
}

/// The aircraft's `[trim]`: its trim solver settings, used everywhere, and its thrust target,
/// used by the single-point commands (`point`, `linearize`, `convert`) only: a sweep's points
/// take their target from the sweep's own `[trim]` (`sweep::input::spec::SweepTrim`), never from here.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrimSpec {
    /// Target thrust coefficient C_T (give this or `thrust_over_solidity`).
    #[serde(default)]
    pub thrust_coefficient: Option<f64>,
    /// Target C_T / sigma.
    #[serde(default)]
    pub thrust_over_solidity: Option<f64>,
    /// Collocation points over one period of the trim orbit (odd).
    pub collocation_points: usize,
    /// Newton iteration cap.
    pub max_iterations: usize,
    /// Convergence tolerance on the scaled residual norm.
    pub tolerance: f64,
}

impl Default for TrimSpec {
    fn default() -> Self {
        Self {
            thrust_coefficient: None,
            thrust_over_solidity: Some(0.08),
            collocation_points: 9,
            max_iterations: 30,
            tolerance: 1e-9,
        }
    }
}

impl AircraftSpec {
    /// Reads and validates an aircraft file.
    pub fn load(path: &Path) -> Result<(Self, PathBuf), InputError> {
        let file = path.display().to_string();
        let text = crate::model::input::read_input_file(path, "aircraft")?;
        let spec = Self::parse(&text, &file)?;
        let base = path.parent().map_or_else(PathBuf::new, Path::to_path_buf);
        Ok((spec, base))
    }

    /// Parses and validates aircraft TOML text; `file` names it in messages.
    pub fn parse(text: &str, file: &str) -> Result<Self, InputError> {
        let spec: Self = toml::from_str(text).map_err(|e| {
            let mut error = from_toml_error(file, text, &e);
            if let Some(table) = REQUIRED_TABLES
                .iter()
                .find(|t| e.message().contains(&format!("missing field `{t}`")))
            {
                for issue in &mut error.issues {
                    let _ = write!(
                        issue.message,
                        "; an aircraft file needs the tables {} (docs/aircraft.md): [{table}] is missing (a file cut short?)",
                        REQUIRED_TABLES.map(|t| format!("[{t}]")).join(", ")
                    );
                }
            }
            error
        })?;
        spec.validate(file)?;
        Ok(spec)
    }

    /// Parses and validates an aircraft given as a TOML value (sweeps apply overrides to it).
    pub fn from_value(value: &toml::Value, file: &str) -> Result<Self, InputError> {
        let text = toml::to_string(value).map_err(|e| {
            InputError::single(InputIssue::new(file, "<document>", "", e.to_string()))
        })?;
        Self::parse(&text, file)
    }

    /// Checks every value; all problems are reported together.
    pub fn validate(&self, file: &str) -> Result<(), InputError> {
        let mut v = Validator::new(file);
        let r = &self.rotor;
        if r.blades < 2 || r.blades > 12 {
            v.issue("rotor.blades", r.blades, "must be between 2 and 12");
        }
        v.positive("rotor.radius_m", r.radius_m);
        v.positive("rotor.rotor_speed_rad_s", r.rotor_speed_rad_s);
        match (r.chord_m, r.solidity) {
            (Some(c), None) => v.positive("rotor.chord_m", c),
            (None, Some(s)) => v.in_range("rotor.solidity", s, 1e-4, 0.5),
            (Some(c), Some(s)) => v.issue(
                "rotor.chord_m",
                c,
                format!("give chord_m or solidity, not both (solidity = {s})"),
            ),
            (None, None) => v.issue("rotor", "", "one of chord_m or solidity is required"),
        }
        v.in_range("rotor.twist_deg", r.twist_deg, -80.0, 80.0);
        v.in_range("rotor.root_cutout", r.root_cutout, 0.0, 0.9);
        v.in_range("rotor.flap_hinge_offset", r.flap_hinge_offset, 0.0, 0.5);
        v.in_range("rotor.lag_hinge_offset", r.lag_hinge_offset, 0.0, 0.5);
        if r.lag_hinge_offset < r.flap_hinge_offset {
            v.issue(
                "rotor.lag_hinge_offset",
                r.lag_hinge_offset,
                format!(
                    "must be >= rotor.flap_hinge_offset = {} (flap hinge inboard)",
                    r.flap_hinge_offset
                ),
            );
        }
        if r.root_cutout < r.lag_hinge_offset {
            v.issue(
                "rotor.root_cutout",
                r.root_cutout,
                format!("must be >= rotor.lag_hinge_offset = {}", r.lag_hinge_offset),
            );
        }
        if let Some(k) = r.flap_spring_n_m_per_rad {
            v.non_negative("rotor.flap_spring_n_m_per_rad", k);
        }
        if let Some(k) = r.lag_spring_n_m_per_rad {
            v.non_negative("rotor.lag_spring_n_m_per_rad", k);
        }
        v.non_negative("rotor.lag_damper_n_m_s_per_rad", r.lag_damper_n_m_s_per_rad);
        if let Some(coupling) = r.elastic_coupling {
            v.in_range("rotor.elastic_coupling", coupling, 0.0, 1.0);
            if coupling > 0.0 {
                if r.blade_table.is_some() {
                    v.issue(
                        "rotor.elastic_coupling",
                        coupling,
                        "a blade table has its own coupling: use rotor.blade_table.flap_lag_coupling",
                    );
                }
                for (key, spring) in [
                    ("rotor.flap_spring_n_m_per_rad", r.flap_spring_n_m_per_rad),
                    ("rotor.lag_spring_n_m_per_rad", r.lag_spring_n_m_per_rad),
                ] {
                    if coupling < 1.0 && !spring.is_some_and(|k| k > 0.0) {
                        v.issue(
                            key,
                            spring.map_or("missing".to_string(), |k| k.to_string()),
                            format!(
                                "rotor.elastic_coupling = {coupling} (below 1) puts springs in \
                                 series: both hinge springs must be given and positive"
                            ),
                        );
                    }
                }
            }
        }
        if let Some(table) = &r.blade_table {
            if table.uses_pitched_springs() {
                for (key, spring) in [
                    ("rotor.flap_spring_n_m_per_rad", r.flap_spring_n_m_per_rad),
                    ("rotor.lag_spring_n_m_per_rad", r.lag_spring_n_m_per_rad),
                ] {
                    if let Some(k) = spring {
                        v.issue(
                            key,
                            k,
                            "an explicit spring overrides the blade table's, which \
                             rotor.blade_table.springs_at_blade_pitch / flap_lag_coupling need",
                        );
                    }
                }
            }
        }
        match (r.flap_inertia_kg_m2, r.mass_per_length_kg_m, &r.blade_table) {
            (Some(i), None, None) => v.positive("rotor.flap_inertia_kg_m2", i),
            (None, Some(m), None) => v.positive("rotor.mass_per_length_kg_m", m),
            (None, None, Some(table)) => table.validate(&mut v, "rotor.blade_table"),
            (Some(i), _, _) if r.mass_per_length_kg_m.is_some() || r.blade_table.is_some() => v
                .issue(
                    "rotor.flap_inertia_kg_m2",
                    i,
                    "give one of flap_inertia_kg_m2, mass_per_length_kg_m or [rotor.blade_table]",
                ),
            (None, Some(m), Some(_)) => v.issue(
                "rotor.mass_per_length_kg_m",
                m,
                "give mass_per_length_kg_m or [rotor.blade_table], not both",
            ),
            _ => v.issue(
                "rotor",
                "",
                "one of flap_inertia_kg_m2, mass_per_length_kg_m or [rotor.blade_table] is required",
            ),
        }
        match (r.hub, r.gimbal_spring_n_m_per_rad) {
            (HubKind::Gimballed, Some(k)) => v.non_negative("rotor.gimbal_spring_n_m_per_rad", k),
            (HubKind::Gimballed, None) => v.issue(
                "rotor.hub",
                "\"gimballed\"",
                "a gimballed hub needs rotor.gimbal_spring_n_m_per_rad",
            ),
            (HubKind::Articulated, Some(k)) => v.issue(
                "rotor.gimbal_spring_n_m_per_rad",
                k,
                "only for hub = \"gimballed\"",
            ),
            (HubKind::Articulated, None) => {}
        }
        if r.hub == HubKind::Gimballed {
            if r.blades < 3 {
                v.issue(
                    "rotor.blades",
                    r.blades,
                    "a gimballed hub needs at least 3 blades (2 blades are a teetering rotor)",
                );
            }
            if r.flap_hinge_offset != 0.0 {
                v.issue(
                    "rotor.flap_hinge_offset",
                    r.flap_hinge_offset,
                    "a gimballed hub flaps about the shaft: the offset must be 0",
                );
            }
        }
        if r.cyclic_blade_bending && r.hub != HubKind::Gimballed {
            v.issue(
                "rotor.cyclic_blade_bending",
                true,
                "only for hub = \"gimballed\" (an articulated blade's flap is all bending)",
            );
        }
        match (r.hub, r.coning_pitch_flap_coupling) {
            (HubKind::Gimballed, Some(k)) => {
                v.in_range("rotor.coning_pitch_flap_coupling", k, -3.0, 3.0);
            }
            (HubKind::Articulated, Some(k)) => v.issue(
                "rotor.coning_pitch_flap_coupling",
                k,
                "only for hub = \"gimballed\" (an articulated hub has one pitch_flap_coupling)",
            ),
            (_, None) => {}
        }
        if let Some(d) = &r.drive_train {
            d.validate(&mut v);
        }
        if let Some(p) = &r.pitch_dynamics {
            p.validate(&mut v, r, self.chord_m(), self.dofs.pitch);
        }
        if let Some(horn) = &r.pitch_horn {
            horn.validate(&mut v, r);
        }
        v.in_range("rotor.precone_deg", r.precone_deg, -15.0, 15.0);
        v.in_range(
            "rotor.pitch_flap_coupling",
            r.pitch_flap_coupling,
            -3.0,
            3.0,
        );
        v.in_range("rotor.pitch_lag_coupling", r.pitch_lag_coupling, -3.0, 3.0);
        v.in_range(
            "rotor.collective_reference_station",
            r.collective_reference_station,
            0.0,
            1.0,
        );
        if !(2..=64).contains(&r.quadrature_points) {
            v.issue(
                "rotor.quadrature_points",
                r.quadrature_points,
                "must be between 2 and 64",
            );
        }
        r.airfoil.check("rotor.airfoil", &mut v);
        let p = &self.pylon;
        v.non_negative("pylon.length_m", p.length_m);
        v.non_negative("pylon.mass_kg", p.mass_kg);
        v.finite("pylon.cg_from_pivot_m", p.cg_from_pivot_m);
        v.non_negative("pylon.pitch_inertia_kg_m2", p.pitch_inertia_kg_m2);
        v.non_negative("pylon.roll_inertia_kg_m2", p.roll_inertia_kg_m2);
        v.non_negative("pylon.yaw_inertia_kg_m2", p.yaw_inertia_kg_m2);
        if let Some(w) = &self.wing {
            w.validate(&mut v, "wing");
        }
        v.positive("atmosphere.density_kg_m3", self.atmosphere.density_kg_m3);
        v.positive(
            "atmosphere.speed_of_sound_m_s",
            self.atmosphere.speed_of_sound_m_s,
        );
        let feathering = self.dofs.pitch && self.rotor.pitch_dynamics.is_some();
        let rotor_speed = self.dofs.rotor_speed && self.rotor.drive_train.is_some();
        if !(self.dofs.flap || self.dofs.lag || feathering || rotor_speed) {
            v.issue(
                "dofs",
                "flap = false, lag = false",
                "at least one rotor DOF must be active (flap, lag, pitch with \
                 [rotor.pitch_dynamics], or rotor_speed with [rotor.drive_train])",
            );
        }
        let inflow = &self.inflow;
        if inflow.harmonics > MAX_COUPLED_TRUNCATION {
            v.issue(
                "inflow.harmonics",
                inflow.harmonics,
                format!("must be between 0 and {MAX_COUPLED_TRUNCATION}"),
            );
        }
        if inflow.shape_functions == 0 || inflow.shape_functions > MAX_COUPLED_TRUNCATION {
            v.issue(
                "inflow.shape_functions",
                inflow.shape_functions,
                format!("must be between 1 and {MAX_COUPLED_TRUNCATION}"),
            );
        }
        v.in_range("inflow.wake_bending", inflow.wake_bending, -10.0, 10.0);
        if inflow.wake_bending != 0.0 && inflow.model != InflowModelKind::PetersHe {
            v.issue(
                "inflow.wake_bending",
                inflow.wake_bending,
                "wake bending needs model = \"peters_he\"",
            );
        }
        let t = &self.trim;
        match (t.thrust_coefficient, t.thrust_over_solidity) {
            (Some(c), None) => v.in_range("trim.thrust_coefficient", c, -0.05, 0.05),
            (None, Some(c)) => v.in_range("trim.thrust_over_solidity", c, -0.3, 0.3),
            (Some(c), Some(_)) => v.issue(
                "trim.thrust_coefficient",
                c,
                "give thrust_coefficient or thrust_over_solidity, not both",
            ),
            (None, None) => v.issue(
                "trim",
                "",
                "one of thrust_coefficient or thrust_over_solidity is required",
            ),
        }
        if t.collocation_points < 3 || t.collocation_points % 2 == 0 || t.collocation_points > 101 {
            v.issue(
                "trim.collocation_points",
                t.collocation_points,
                "must be odd and between 3 and 101",
            );
        }
        if t.max_iterations == 0 || t.max_iterations > 1000 {
            v.issue(
                "trim.max_iterations",
                t.max_iterations,
                "must be between 1 and 1000",
            );
        }
        v.in_range("trim.tolerance", t.tolerance, 1e-15, 1e-2);
        if v.issue_count() == 0 {
            self.check_magnitudes(&mut v);
        }
        v.finish()
    }

    /// Values each finite and in its range that together overflow double precision (a radius
    /// of 1e300 makes the disk's dynamic pressure infinite): the model's normalizations and
    /// inertias are formed here from the inputs, and a non-finite one is an issue naming the
    /// input of the largest magnitude among those it is formed from.
    fn check_magnitudes(&self, v: &mut Validator) {
        let r = &self.rotor;
        let (radius, omega) = (r.radius_m, r.rotor_speed_rad_s);
        let rho = self.atmosphere.density_kg_m3;
        let chord = self.chord_m();
        let blade_inertia = r
            .flap_inertia_kg_m2
            .or_else(|| r.mass_per_length_kg_m.map(|m| m * radius.powi(3) / 3.0))
            .unwrap_or(1.0);
        let inertia_key = if r.flap_inertia_kg_m2.is_some() {
            ("rotor.flap_inertia_kg_m2", blade_inertia)
        } else {
            (
                "rotor.mass_per_length_kg_m",
                r.mass_per_length_kg_m.unwrap_or(1.0),
            )
        };
        let tip_speed = omega * radius;
        let p = &self.pylon;
        let quantities: [Quantity<'_>; 5] = [
            (
                "the torque normalization rho pi R^3 (Omega R)^2",
                rho * std::f64::consts::PI * radius.powi(3) * tip_speed * tip_speed,
                vec![
                    ("atmosphere.density_kg_m3", rho),
                    ("rotor.radius_m", radius),
                    ("rotor.rotor_speed_rad_s", omega),
                ],
            ),
            (
                "the Lock number rho c R^4 / I_b (per unit lift slope)",
                rho * chord * radius.powi(4) / blade_inertia,
                vec![
                    ("atmosphere.density_kg_m3", rho),
                    ("rotor.radius_m", radius),
                    ("rotor.chord_m/solidity", chord),
                    inertia_key,
                ],
            ),
            (
                "the blade's centrifugal stiffness I_b Omega^2",
                blade_inertia * omega * omega,
                vec![("rotor.rotor_speed_rad_s", omega), inertia_key],
            ),
            (
                "the pylon's inertia about the pivot m (h^2 + cg^2) + I",
                p.mass_kg * (p.length_m.powi(2) + p.cg_from_pivot_m.powi(2))
                    + p.pitch_inertia_kg_m2
                    + p.roll_inertia_kg_m2
                    + p.yaw_inertia_kg_m2,
                vec![
                    ("pylon.mass_kg", p.mass_kg),
                    ("pylon.length_m", p.length_m),
                    ("pylon.cg_from_pivot_m", p.cg_from_pivot_m),
                    ("pylon.pitch_inertia_kg_m2", p.pitch_inertia_kg_m2),
                    ("pylon.roll_inertia_kg_m2", p.roll_inertia_kg_m2),
                    ("pylon.yaw_inertia_kg_m2", p.yaw_inertia_kg_m2),
                ],
            ),
            (
                "the blade's pitch-rate load rho c^2 R^3 Omega",
                rho * chord * chord * radius.powi(3) * omega,
                vec![
                    ("atmosphere.density_kg_m3", rho),
                    ("rotor.radius_m", radius),
                    ("rotor.chord_m/solidity", chord),
                    ("rotor.rotor_speed_rad_s", omega),
                ],
            ),
        ];
        let mut blamed: Vec<&str> = Vec::new();
        for (name, value, inputs) in quantities {
            if value.is_finite() {
                continue;
            }
            let magnitude = |x: f64| if x == 0.0 { 0.0 } else { x.abs().log10().abs() };
            let Some(&(key, culprit)) = inputs
                .iter()
                .max_by(|a, b| magnitude(a.1).total_cmp(&magnitude(b.1)))
            else {
                continue;
            };
            // One issue per input: the first quantity it overflows.
            if blamed.contains(&key) {
                continue;
            }
            blamed.push(key);
            let formed: Vec<String> = inputs.iter().map(|(k, x)| format!("{k} = {x:e}")).collect();
            v.issue(
                key,
                format!("{culprit:e}"),
                format!(
                    "makes {name} = {value}, beyond double precision (formed from {}): give a value of physical size",
                    formed.join(", ")
                ),
            );
        }
    }

    /// Blade chord (m).
    #[must_use]
    pub fn chord_m(&self) -> f64 {
        let r = &self.rotor;
        r.chord_m.unwrap_or_else(|| {
            r.solidity.unwrap_or(0.0) * std::f64::consts::PI * r.radius_m / r.blades as f64
        })
    }

    /// Solidity sigma = N_b c / (pi R).
    #[must_use]
    pub fn solidity(&self) -> f64 {
        self.rotor.blades as f64 * self.chord_m() / (std::f64::consts::PI * self.rotor.radius_m)
    }

    /// Target thrust coefficient.
    #[must_use]
    pub fn target_thrust_coefficient(&self) -> f64 {
        self.trim
            .thrust_coefficient
            .unwrap_or_else(|| self.trim.thrust_over_solidity.unwrap_or(0.0) * self.solidity())
    }
}

#[allow(clippy::trivially_copy_pass_by_ref)]
impl PitchDynamicsSpec {
    /// Checks the values against the rotor they belong to (`chord_m`: the blade chord;
    /// `feathering`: whether `[dofs] pitch` turns the feathering on).
    fn validate(&self, v: &mut Validator, rotor: &RotorSpec, chord_m: f64, feathering: bool) {
        v.positive(
            "rotor.pitch_dynamics.control_stiffness_n_m_per_rad",
            self.control_stiffness_n_m_per_rad,
        );
        v.non_negative(
            "rotor.pitch_dynamics.control_damping_n_m_s_per_rad",
            self.control_damping_n_m_s_per_rad,
        );
        v.positive(
            "rotor.pitch_dynamics.torsional_inertia_kg_m2",
            self.torsional_inertia_kg_m2,
        );
        for (key, offset) in [
            ("rotor.pitch_dynamics.cg_offset_m", self.cg_offset_m),
            ("rotor.pitch_dynamics.ac_offset_m", self.ac_offset_m),
        ] {
            if chord_m.is_finite() && chord_m > 0.0 {
                v.in_range(key, offset, -chord_m, chord_m);
            }
        }
        // Only where the feathering is on: with `[dofs] pitch = false` the table is inert.
        if feathering
            && rotor.hub == HubKind::Gimballed
            && rotor.cyclic_blade_bending
            && rotor
                .coning_pitch_flap_coupling
                .is_some_and(|k| k != rotor.pitch_flap_coupling)
        {
            v.issue(
                "rotor.coning_pitch_flap_coupling",
                rotor.coning_pitch_flap_coupling.unwrap_or_default(),
                format!(
                    "with rotor.pitch_dynamics and cyclic_blade_bending the pitch-flap coupling \
                     of the flexure must equal the gimbal's (pitch_flap_coupling = {}): the \
                     feathering inertia needs the pitch's acceleration, and a different \
                     coupling would make it depend on the gimbal tilt's",
                    rotor.pitch_flap_coupling
                ),
            );
        }
    }
}

#[allow(clippy::trivially_copy_pass_by_ref)] // serde's `skip_serializing_if` passes a reference
fn is_true(b: &bool) -> bool {
    *b
}

#[allow(clippy::trivially_copy_pass_by_ref)] // serde's `skip_serializing_if` passes a reference
fn is_false(b: &bool) -> bool {
    !*b
}
