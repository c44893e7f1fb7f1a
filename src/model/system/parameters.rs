//! The model's parameters: the rotor, pylon and wing as the residual consumes them (SI),
//! derived once from the aircraft specification by [`Model::new`].

use super::Model;
use crate::model::aircraft::PitchDynamicsSpec;
use crate::model::aircraft::{AircraftSpec, InflowModelKind};
use crate::model::airfoil::Airfoil;
use crate::model::blade::{BladeDistribution, EquivalentHinges, PitchedSprings};
use crate::model::gimbal::{HubFlapProperties, HubKind};
use crate::model::inflow::{InflowModel, PetersHe};
use crate::model::input::{InputError, InputIssue};
use crate::model::layout::{Coordinate, CoordinateId, RotorCoordinates, StateLayout};
use crate::model::quadrature::gauss_legendre;
use crate::model::scalar::Real;
use crate::model::wing::WingStructure;
use crate::stability::mbc::MultiBlade;
use std::path::Path;

/// The rotor-speed degree of freedom as the residual consumes it (docs/MODEL.md, "Rotor speed
/// and drive train"): the drive train's inertia about the shaft beyond the blades and the
/// torsional spring and damper on the rotor's azimuth perturbation `psi_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveTrain {
    /// What holds the rotor speed.
    pub engine: crate::model::aircraft::EngineKind,
    /// Inertia of the hub and drive train referred to rotor speed (kg m^2).
    pub inertia_kg_m2: f64,
    /// Torsional stiffness on `psi_s` (N m/rad): the shaft's, or the governor's `K_g / tau`.
    pub stiffness_n_m_per_rad: f64,
    /// Torsional damping on `psi_s` (N m s/rad): the shaft's, or the governor's gain.
    pub damping_n_m_s_per_rad: f64,
}

impl DriveTrain {
    /// Whether the rotor's azimuth is neutral (engine torque constant, nothing holds the
    /// azimuth): the periodic orbit of an autonomous system, one Floquet multiplier exactly 1.
    #[must_use]
    pub fn azimuth_is_neutral(&self) -> bool {
        self.engine == crate::model::aircraft::EngineKind::Free
    }
}

/// The rotor's derived parameters (SI).
#[derive(Clone, Debug)]
pub struct RotorModel {
    /// Number of blades.
    pub blades: usize,
    /// Radius (m).
    pub radius_m: f64,
    /// Chord (m).
    pub chord_m: f64,
    /// Rotor speed (rad/s).
    pub omega_rad_s: f64,
    /// Linear twist over the radius (rad per unit r/R).
    pub twist_rad: f64,
    /// Collective reference station (r/R).
    pub collective_station: f64,
    /// Flap hinge offset (m).
    pub flap_hinge_m: f64,
    /// Lag hinge offset (m).
    pub lag_hinge_m: f64,
    /// Flap spring (N m/rad).
    pub flap_spring: f64,
    /// Lag spring (N m/rad).
    pub lag_spring: f64,
    /// Lag damper (N m s/rad).
    pub lag_damper: f64,
    /// Precone (rad).
    pub precone_rad: f64,
    /// Pitch-flap coupling K_p (of an articulated hub; a gimballed hub's per coordinate is in
    /// `hub`).
    pub pitch_flap: f64,
    /// Per multi-blade coordinate: the per-blade flap spring and pitch-flap coupling (a
    /// gimballed hub's cyclic coordinates differ from coning; `model::gimbal`).
    pub hub: HubFlapProperties,
    /// The blade table's rotating modes and equivalent hinge springs, when the blade is given
    /// as tables (`model::blade`).
    pub blade_hinges: Option<EquivalentHinges>,
    /// Pitch-dependent or coupled flap-lag hinge springs (elastic coupling), when asked for:
    /// they then replace the flap bending and lag springs above in the residual.
    pub elastic: Option<ElasticSprings>,
    /// Pitch-lag coupling.
    pub pitch_lag: f64,
    /// The blade's feathering degree of freedom (`None`: rigid pitch, no feathering states).
    pub pitch: Option<PitchDynamics>,
    /// The pitch-horn geometry whose couplings replace `pitch_flap`, `hub`'s couplings and
    /// `pitch_lag` (then all zero) at each blade's commanded pitch.
    pub pitch_horn: Option<crate::model::pitch_horn::PitchHorn>,
    /// The rotor-speed degree of freedom (`None`: the rotor turns at exactly `omega_rad_s`).
    pub drive: Option<DriveTrain>,
    /// Blade mass moments about the lag hinge: int m ds, int m s ds, int m s^2 ds.
    pub mass_moments: [f64; 3],
    /// Flap inertia about the flap hinge (kg m^2): the scale of all rows.
    pub flap_inertia: f64,
    /// Aerodynamic stations (r/R) and weights (in r/R) over the aerodynamic blade.
    pub stations: Vec<f64>,
    /// Gauss weights of the stations.
    pub weights: Vec<f64>,
    /// Airfoil of the blade.
    pub airfoil: Airfoil,
    /// Small-angle lift-curve slope (1/rad) for the Lock number and trim gains.
    pub lift_slope: f64,
    /// Include paper eq. 13-14 unsteady terms.
    pub unsteady: bool,
    /// Lock number gamma = rho a c R^4 / I_b.
    pub lock_number: f64,
}

/// Flap-lag hinge springs that depend on the blade pitch (docs/MODEL.md, "Elastic flap-lag
/// coupling"). Flap `beta` up, lag `xi` back, pitch `theta` nose up; the matrix
/// `[K_bb, K_bx, K_xx]` acts on the blade's bending flap (all flap coordinates but a gimbal's
/// cyclic ones) and its lag.
#[derive(Clone, Debug)]
pub enum ElasticSprings {
    /// Explicit principal springs `K_f`, `K_l`, the fraction `R` of their flexibility
    /// outboard of the pitch bearing turned by the pitch (Ormiston and Hodges): compliance
    /// `(1 - R) diag(1/K_f, 1/K_l) + R T(theta) diag(1/K_f, 1/K_l) T(theta)`,
    /// `T = [[cos, sin], [sin, -cos]]`, stiffness its inverse.
    Rotated {
        /// `R`, in (0, 1].
        outboard_fraction: f64,
        /// Principal flap (flapwise) spring `K_f` (N m/rad).
        flap: f64,
        /// Principal lag (chordwise) spring `K_l` (N m/rad).
        lag: f64,
    },
    /// The blade table's springs as a function of the collective.
    Table {
        /// Tabulated springs.
        springs: PitchedSprings,
        /// The full matrix (true) or the diagonal frequency-only springs (false).
        coupled: bool,
        /// A fixed collective (rad) instead of the blade's commanded pitch.
        fixed_collective_rad: Option<f64>,
    },
}

impl ElasticSprings {
    /// The spring matrix `[K_bb, K_bx, K_xx]` (N m/rad) at the commanded pitch `theta`
    /// (rad, at the collective reference station).
    pub fn matrix<T: Real>(&self, theta: T) -> [T; 3] {
        match self {
            Self::Rotated {
                outboard_fraction: r,
                flap,
                lag,
            } => {
                let (s, c) = theta.sin_cos();
                let (ss, cc, sc) = (s * s, c * c, s * c);
                if *r >= 1.0 {
                    [
                        cc * *flap + ss * *lag,
                        sc * (*flap - *lag),
                        ss * *flap + cc * *lag,
                    ]
                } else {
                    let (cf, cl) = (1.0 / flap, 1.0 / lag);
                    let c11 = (cc * cf + ss * cl) * *r + (1.0 - r) * cf;
                    let c12 = sc * ((cf - cl) * r);
                    let c22 = (ss * cf + cc * cl) * *r + (1.0 - r) * cl;
                    let det = c11 * c22 - c12 * c12;
                    [c22 / det, -(c12 / det), c11 / det]
                }
            }
            Self::Table {
                springs,
                coupled,
                fixed_collective_rad,
            } => match fixed_collective_rad {
                Some(v) => springs.at(T::cst(*v), *coupled),
                None => springs.at(theta, *coupled),
            },
        }
    }
}

/// The blade's feathering dynamics about the pitch axis (docs/MODEL.md, "Blade pitch
/// dynamics"), as the residual consumes them. The blade outboard of the lag hinge is a rigid
/// body: the line mass of the flap-lag model plus chordwise offsets. In the frame pitched by
/// the reference station's pitch (span `e_s`, chord toward the leading edge `e_c`, normal
/// `e_n`), a section at distance `s` from the lag hinge has its c.g. at
/// `s e_s - x_I (cos tau e_c + sin tau e_n)`, `tau = twist (r - r_ref)`; its torsional inertia
/// lies along its own chord. Integrals over the mass (kg, m):
#[derive(Clone, Debug)]
pub struct PitchDynamics {
    /// Control-system stiffness `K_theta` (N m/rad).
    pub control_stiffness: f64,
    /// Control-system damping `C_theta` (N m s/rad).
    pub control_damping: f64,
    /// Torsional inertia `I_theta` about the feathering axis (kg m^2).
    pub torsional_inertia: f64,
    /// `x_I int m cos tau ds`, `x_I int m sin tau ds` (kg m): the chordwise first moment.
    pub cg_first_moment: [f64; 2],
    /// `x_I int m s cos tau ds`, `x_I int m s sin tau ds` (kg m^2): the span-chord products.
    pub cg_product: [f64; 2],
    /// `(I_theta / M) int m [cos^2 tau, sin tau cos tau, sin^2 tau] ds` (kg m^2): the chordwise
    /// second moments in the pitched frame (their sum is `I_theta`).
    pub chord_inertia: [f64; 3],
    /// Aerodynamic-centre offset `x_A` behind the feathering axis (m).
    pub ac_offset_m: f64,
}

impl PitchDynamics {
    /// The feathering parameters of `spec` for a blade of mass distribution `blade` outboard
    /// of the lag hinge at `lag_hinge_m`, with linear twist `twist_rad` (per unit r/R) about
    /// the reference station `reference_station` (r/R) of a rotor of radius `radius_m`.
    #[must_use]
    pub fn new(
        spec: &PitchDynamicsSpec,
        blade: &BladeDistribution,
        lag_hinge_m: f64,
        radius_m: f64,
        twist_rad: f64,
        reference_station: f64,
    ) -> Self {
        let tau = |x: f64| twist_rad * (x / radius_m - reference_station);
        let integral = |f: &dyn Fn(f64) -> f64| blade.mass_integral(lag_hinge_m, f);
        let mass = integral(&|_| 1.0);
        let x_i = spec.cg_offset_m;
        let per_mass = spec.torsional_inertia_kg_m2 / mass;
        Self {
            control_stiffness: spec.control_stiffness_n_m_per_rad,
            control_damping: spec.control_damping_n_m_s_per_rad,
            torsional_inertia: spec.torsional_inertia_kg_m2,
            cg_first_moment: [
                x_i * integral(&|x| tau(x).cos()),
                x_i * integral(&|x| tau(x).sin()),
            ],
            cg_product: [
                x_i * integral(&|x| (x - lag_hinge_m) * tau(x).cos()),
                x_i * integral(&|x| (x - lag_hinge_m) * tau(x).sin()),
            ],
            chord_inertia: [
                per_mass * integral(&|x| tau(x).cos().powi(2)),
                per_mass * integral(&|x| tau(x).sin() * tau(x).cos()),
                per_mass * integral(&|x| tau(x).sin().powi(2)),
            ],
            ac_offset_m: spec.ac_offset_m,
        }
    }
}

/// The rigid pylon's derived parameters.
#[derive(Clone, Debug)]
pub struct PylonModel {
    /// Pivot-to-hub distance (m).
    pub length_m: f64,
    /// Mass (kg).
    pub mass_kg: f64,
    /// CG distance from the pivot along the shaft (m).
    pub cg_m: f64,
    /// Principal inertias about the CG in shaft axes (x roll, y pitch, z shaft) (kg m^2).
    pub inertia: [f64; 3],
}

/// The wing as the residual consumes it: its coordinates and its structure.
///
/// The structure's SI matrices (mass, damping, stiffness, tip motion) are held once, in the
/// [`WingStructure`]: the residual reads their entries inside `model`, and outside `model` they
/// are read through [`WingDynamics::structure`], whose methods return faer views, the crate's
/// one matrix type at module boundaries (conversion edge: `model::wing::faer_view`).
#[derive(Clone, Debug)]
pub struct WingDynamics {
    /// Span (m): the tip is at (0, span, 0).
    pub span_m: f64,
    /// Coordinates (names, SI per model unit).
    pub coordinates: Vec<Coordinate>,
    /// The structure, when the wing is elastic (`None` on a rigid support, which has no wing
    /// coordinates).
    pub(in crate::model) structure: Option<WingStructure>,
}

impl WingDynamics {
    /// Number of wing coordinates.
    #[must_use]
    pub fn len(&self) -> usize {
        self.coordinates.len()
    }
    /// No wing coordinates (rigid support)?
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.coordinates.is_empty()
    }

    /// The elastic wing's structure (`None` on a rigid support, with no wing coordinates).
    #[must_use]
    pub fn structure(&self) -> Option<&WingStructure> {
        self.structure.as_ref()
    }

    /// The structure of a wing with coordinate `k`.
    fn structure_with(&self, k: usize) -> &WingStructure {
        match &self.structure {
            Some(s) if k < self.len() => s,
            _ => panic!("wing coordinate {k} of {}", self.len()),
        }
    }

    /// The wing's own generalized mass of coordinate `k` (SI: kg or kg m^2), the diagonal of
    /// its mass matrix.
    ///
    /// # Panics
    /// If the wing has no coordinate `k` (a caller's bug).
    #[must_use]
    pub fn own_mass(&self, k: usize) -> f64 {
        self.structure_with(k).mass[(k, k)]
    }

    /// The wing's own damping of coordinate `k` (SI: N s/m or N m s/rad), the diagonal of its
    /// damping matrix.
    ///
    /// # Panics
    /// If the wing has no coordinate `k` (a caller's bug).
    #[must_use]
    pub fn own_damping(&self, k: usize) -> f64 {
        self.structure_with(k).damping[(k, k)]
    }

    /// Sets the own mass and damping of coordinate `k` (the calibration's unknowns) in the
    /// structure, which the residual and strip aerodynamics read.
    ///
    /// # Panics
    /// If the wing has no coordinate `k` (a caller's bug).
    pub fn set_own_mass_and_damping(&mut self, k: usize, mass: f64, damping: f64) {
        let n = self.len();
        match self.structure.as_mut() {
            Some(s) if k < n => {
                s.mass[(k, k)] = mass;
                s.damping[(k, k)] = damping;
            }
            _ => panic!("wing coordinate {k} of {n}"),
        }
    }
}

/// Largest number of second-order coordinates (the residual's stack buffers).
pub(crate) const MAX_SECOND_ORDER: usize = 64;

impl Model {
    /// Builds the model from a validated aircraft specification; `base_dir` resolves relative
    /// file names (airfoil tables).
    pub fn new(spec: &AircraftSpec, base_dir: &Path) -> Result<Self, InputError> {
        spec.validate("<aircraft>")?;
        let r = &spec.rotor;
        let radius = r.radius_m;
        let chord = spec.chord_m();
        let lag_hinge_m = r.lag_hinge_offset * radius;
        let flap_hinge_m = r.flap_hinge_offset * radius;
        let blade_length = radius - lag_hinge_m;
        let hinge_gap = lag_hinge_m - flap_hinge_m;
        let (mass_moments, flap_inertia, blade_hinges, table_elastic, distribution) =
            if let Some(table) = &r.blade_table {
                // Mass moments about the lag hinge by quadrature of the table; the flap inertia
                // adds the hinge gap; the springs from the rotating beam's coupled modes.
                let blade = table.to_distribution(radius);
                let m = blade.mass_moments_about(lag_hinge_m);
                let i = m[2] + 2.0 * hinge_gap * m[1] + hinge_gap * hinge_gap * m[0];
                let hinges = table
                    .equivalent_hinges(
                        radius,
                        r.rotor_speed_rad_s,
                        r.twist_deg,
                        r.collective_reference_station,
                        flap_hinge_m,
                        lag_hinge_m,
                    )
                    .map_err(|e| blade_table_error("rotating modes", &e))?;
                let elastic = if table.uses_pitched_springs() {
                    let springs = table
                        .pitched_springs(
                            radius,
                            r.rotor_speed_rad_s,
                            r.twist_deg,
                            r.collective_reference_station,
                            flap_hinge_m,
                            lag_hinge_m,
                        )
                        .map_err(|e| blade_table_error("pitched springs", &e))?;
                    Some(ElasticSprings::Table {
                        springs,
                        coupled: table.flap_lag_coupling,
                        fixed_collective_rad: (!table.springs_at_blade_pitch)
                            .then(|| table.structural_collective_deg.to_radians()),
                    })
                } else {
                    None
                };
                (m, i, Some(hinges), elastic, blade)
            } else {
                let mass_per_length = match (r.mass_per_length_kg_m, r.flap_inertia_kg_m2) {
                    (Some(m), _) => m,
                    (None, Some(i)) => {
                        3.0 * i / ((blade_length + hinge_gap).powi(3) - hinge_gap.powi(3))
                    }
                    (None, None) => 0.0,
                };
                let s0 = mass_per_length * blade_length;
                let s1 = mass_per_length * blade_length.powi(2) / 2.0;
                let s2 = mass_per_length * blade_length.powi(3) / 3.0;
                let i = s2 + 2.0 * hinge_gap * s1 + hinge_gap * hinge_gap * s0;
                let uniform =
                    BladeDistribution::uniform(lag_hinge_m, radius, mass_per_length, 0.0, 0.0, 1);
                ([s0, s1, s2], i, None, None, uniform)
            };
        let [s0, s1, s2] = mass_moments;
        // Explicit springs win; otherwise the blade table's equivalent springs; otherwise 0.
        let flap_spring = r
            .flap_spring_n_m_per_rad
            .or(blade_hinges.map(|h| h.flap_spring_n_m_per_rad))
            .unwrap_or(0.0);
        let lag_spring = r
            .lag_spring_n_m_per_rad
            .or(blade_hinges.map(|h| h.lag_spring_n_m_per_rad))
            .unwrap_or(0.0);
        let elastic = match r.elastic_coupling {
            Some(fraction) if fraction > 0.0 => Some(ElasticSprings::Rotated {
                outboard_fraction: fraction,
                flap: flap_spring,
                lag: lag_spring,
            }),
            _ => table_elastic,
        };
        let hub = match r.hub {
            HubKind::Articulated => {
                HubFlapProperties::articulated(r.blades, flap_spring, r.pitch_flap_coupling)
            }
            HubKind::Gimballed => HubFlapProperties {
                blades: r.blades,
                bending_spring_n_m_per_rad: flap_spring,
                gimbal_spring_n_m_per_rad: r.gimbal_spring_n_m_per_rad,
                bending_pitch_flap: r
                    .coning_pitch_flap_coupling
                    .unwrap_or(r.pitch_flap_coupling),
                gimbal_pitch_flap: r.pitch_flap_coupling,
                cyclic_blade_bending: r.cyclic_blade_bending,
            },
        };
        let airfoil = r.airfoil.load(base_dir)?;
        let lift_slope = small_angle_lift_slope(&airfoil);
        let (stations, weights) =
            gauss_legendre(r.quadrature_points, r.root_cutout, 1.0).map_err(|e| {
                InputError::single(InputIssue::new(
                    "<aircraft>",
                    "rotor.quadrature_points",
                    r.quadrature_points,
                    e.to_string(),
                ))
            })?;
        let density = spec.atmosphere.density_kg_m3;
        let lock_number = density * lift_slope * chord * radius.powi(4) / flap_inertia;
        let rotor = RotorModel {
            blades: r.blades,
            radius_m: radius,
            chord_m: chord,
            omega_rad_s: r.rotor_speed_rad_s,
            twist_rad: r.twist_deg.to_radians(),
            collective_station: r.collective_reference_station,
            flap_hinge_m,
            lag_hinge_m,
            flap_spring,
            lag_spring,
            lag_damper: r.lag_damper_n_m_s_per_rad,
            precone_rad: r.precone_deg.to_radians(),
            pitch_flap: r.pitch_flap_coupling,
            hub,
            blade_hinges,
            elastic,
            pitch_lag: r.pitch_lag_coupling,
            pitch: r
                .pitch_dynamics
                .as_ref()
                .filter(|_| spec.dofs.pitch)
                .map(|p| {
                    PitchDynamics::new(
                        p,
                        &distribution,
                        lag_hinge_m,
                        radius,
                        r.twist_deg.to_radians(),
                        r.collective_reference_station,
                    )
                }),
            pitch_horn: r
                .pitch_horn
                .as_ref()
                .map(crate::model::aircraft::PitchHornSpec::geometry),
            drive: r
                .drive_train
                .as_ref()
                .filter(|_| spec.dofs.rotor_speed)
                .map(|d| {
                    let (stiffness, damping) = d.stiffness_and_damping();
                    DriveTrain {
                        engine: d.engine,
                        inertia_kg_m2: d.inertia_kg_m2,
                        stiffness_n_m_per_rad: stiffness,
                        damping_n_m_s_per_rad: damping,
                    }
                }),
            mass_moments: [s0, s1, s2],
            flap_inertia,
            stations,
            weights,
            airfoil,
            lift_slope,
            unsteady: r.unsteady_terms,
            lock_number,
        };
        let p = &spec.pylon;
        let pylon = PylonModel {
            length_m: p.length_m,
            mass_kg: p.mass_kg,
            cg_m: p.cg_from_pivot_m,
            inertia: [
                p.roll_inertia_kg_m2,
                p.pitch_inertia_kg_m2,
                p.yaw_inertia_kg_m2,
            ],
        };
        let wing = build_wing(spec, radius)?;
        let basis = MultiBlade::new(r.blades).map_err(|e| {
            InputError::single(InputIssue::new(
                "<aircraft>",
                "rotor.blades",
                r.blades,
                e.to_string(),
            ))
        })?;
        let inflow = match spec.inflow.model {
            InflowModelKind::Uniform => InflowModel::Uniform,
            InflowModelKind::Momentum => InflowModel::Momentum,
            InflowModelKind::PetersHe => InflowModel::PetersHe {
                model: PetersHe::new(
                    spec.inflow.harmonics,
                    spec.inflow.shape_functions,
                    &rotor.stations,
                )
                .map_err(|e| {
                    InputError::single(InputIssue::new(
                        "<aircraft>",
                        "inflow",
                        format!(
                            "harmonics = {}, shape_functions = {}",
                            spec.inflow.harmonics, spec.inflow.shape_functions
                        ),
                        e.to_string(),
                    ))
                })?,
                wake_bending: spec.inflow.wake_bending_model(),
            },
        };
        let inflow_coords = match &inflow {
            InflowModel::Uniform => vec![],
            InflowModel::Momentum => vec![Coordinate::inflow_mean()],
            InflowModel::PetersHe { model, .. } => model
                .states()
                .iter()
                .copied()
                .map(Coordinate::peters_he)
                .collect(),
        };
        let mbc_coordinates: Vec<_> = (0..basis.n_blades()).map(|k| basis.coordinate(k)).collect();
        let layout = StateLayout::with_rotor(
            &mbc_coordinates,
            RotorCoordinates {
                flap: spec.dofs.flap,
                lag: spec.dofs.lag,
                pitch: rotor.pitch.is_some(),
                rotor_speed: rotor.drive.is_some(),
            },
            wing.coordinates.clone(),
            inflow_coords,
        );
        if layout.n_second() > MAX_SECOND_ORDER {
            let wing_coords = wing.coordinates.len();
            return Err(InputError::single(InputIssue::new(
                "<aircraft>",
                "wing.elements",
                spec.wing.as_ref().map_or_else(String::new, |w| match w {
                    crate::model::wing::WingSpec::Beam(b) => b.elements.to_string(),
                    crate::model::wing::WingSpec::Modal(_)
                    | crate::model::wing::WingSpec::HubModes(_) => String::new(),
                }),
                format!(
                    "the model would have {} second-order coordinates ({wing_coords} of the wing), \
                     more than the {} the residual accepts: use fewer beam elements \
                     (each has up to 6 coordinates; 5 elements give the paper's 30) or fewer \
                     wing `modes`",
                    layout.n_second(),
                    MAX_SECOND_ORDER
                ),
            )));
        }
        Ok(Self {
            spec: spec.clone(),
            layout,
            basis,
            rotor,
            pylon,
            wing,
            density,
            speed_of_sound: spec.atmosphere.speed_of_sound_m_s,
            inflow,
        })
    }
}

/// The small-angle lift-curve slope of an airfoil (1/rad): exact for the analytic airfoil, the
/// central difference of C_l over +-1 deg at Mach 0.3 for a table.
fn small_angle_lift_slope(airfoil: &Airfoil) -> f64 {
    if let Airfoil::Analytic {
        lift_slope_per_rad, ..
    } = airfoil
    {
        return *lift_slope_per_rad;
    }
    let h = 1f64.to_radians();
    let up = airfoil.coefficients(h, 0.3).lift;
    let down = airfoil.coefficients(-h, 0.3).lift;
    (up - down) / (2.0 * h)
}

fn build_wing(spec: &AircraftSpec, radius: f64) -> Result<WingDynamics, InputError> {
    let empty = |span_m: f64| WingDynamics {
        span_m,
        coordinates: vec![],
        structure: None,
    };
    let Some(wing) = &spec.wing else {
        return Ok(empty(0.0));
    };
    if !spec.dofs.wing {
        return Ok(empty(wing.span_m()));
    }
    let structure = wing.build_in("<aircraft>", "wing")?;
    let n = structure.n_dofs();
    let coordinates = (0..n)
        .map(|k| {
            // Rotations (slopes, twist, torsion modes) are in rad; translations are scaled by R.
            let rotation = structure.dof_is_rotation()[k];
            Coordinate {
                name: structure.dof_names()[k].clone(),
                id: CoordinateId::Wing {
                    index: k,
                    motion: structure.dof_motion()[k],
                    beam_node: structure.dofs_are_beam_nodes(),
                },
                si_per_unit: if rotation { 1.0 } else { radius },
                si_unit: if rotation { "rad".into() } else { "m".into() },
            }
        })
        .collect();
    Ok(WingDynamics {
        span_m: structure.span_m(),
        coordinates,
        structure: Some(structure),
    })
}

/// The input error of a blade table whose rotating-beam analysis (`what`: rotating modes,
/// pitched springs) failed.
fn blade_table_error(what: &str, e: &crate::model::blade::BladeError) -> InputError {
    InputError::single(InputIssue::new(
        "<aircraft>",
        "rotor.blade_table",
        "",
        format!("cannot compute the blade's {what}: {e}"),
    ))
}
