//! The coupled rotor / pylon / wing / inflow system and its residual `G(x, x', psi) = 0`.
//!
//! This is the single source of truth for the equations of motion: time simulation, trim and
//! linearization all call [`Model::residual`].
//!
//! ## Frames (all right-handed)
//! - Wing-root (inertial) frame: x aft (the free stream blows along +x), y along the right
//!   wing's span, z up.
//! - Wing tip: at `(0, span, 0)` plus the tip translations, rotated by the tip rotations
//!   `theta_x`, `theta_y`, `theta_z` (in that order).
//! - Pylon/shaft: the tip frame rotated by `-alpha_p` about y, so the shaft (z) is vertical in
//!   helicopter mode (`alpha_p = 0`) and points forward (-x) in airplane mode (90 deg). The hub
//!   is at `h` along the shaft. The shaft x axis is the downstream direction of the disk:
//!   blade azimuth `psi = 0` points there.
//! - Blade `i` at `psi_i = psi + 2 pi i / N_b`, rotating counterclockwise about the shaft; flap
//!   hinge at `e_beta R`, flap `beta` up about the hinge (rotation `-beta` about y), lag hinge at
//!   `e_xi R`, lag `xi` opposite to the rotation (rotation `-xi` about z).
//!
//! ## Equations
//! Virtual work (paper eq. 1-4, 9-10, 18): the inertial loads `-m a` (exact accelerations from
//! the kinematic chain) and the blade-element aerodynamic loads are integrated over each blade
//! and projected on the virtual displacement of every generalized coordinate: flap and lag
//! hinges, the six wing-tip motions (then onto the wing coordinates by the tip mode shapes,
//! paper eq. 29), with hinge springs and the lag damper. The pylon is a rigid body whose
//! inertial loads are projected likewise; the tilt `alpha_p(t)` is prescribed. Blade
//! equations are written in multi-blade coordinates (paper eq. 6-7) by projecting each blade's
//! equation on the Coleman basis.
//!
//! Scaling: time is the azimuth `psi = Omega t`; all second-order rows are virtual-work
//! generalized forces conjugate to the model coordinates divided by `I_b Omega^2`, so the mass
//! matrix is symmetric.

use super::aircraft::{AircraftSpec, InflowModelKind};
use super::airfoil::Airfoil;
use super::inflow::{FlowConditions, InflowError, InflowScratch, PetersHe, WakeBending};
use super::input::InputError;
use super::kinematics::{Frame, Motion, Vec3};
use super::layout::{Coordinate, CoordinateKind, StateLayout};
use super::quadrature::gauss_legendre;
use super::scalar::Real;
use super::wing::{WingMotion, WingStructure};
use std::f64::consts::PI;
use std::path::Path;

/// Errors of the model's evaluation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A load or state became NaN or infinite.
    #[error("non-finite {quantity} at {location}")]
    NonFinite {
        /// What was not finite.
        quantity: &'static str,
        /// Where (blade, station, azimuth).
        location: String,
    },
    /// The inflow model failed (mean-inflow iteration, singular gain matrix).
    #[error("inflow model: {0}")]
    Inflow(#[from] InflowError),
    /// Slice lengths do not match the state layout.
    #[error("state vector has length {got}, layout needs {expected}")]
    Dimension {
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
}

/// The flight condition of one point: pylon tilt (with its rates) and flight speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightCondition {
    /// Pylon tilt alpha_p (rad): 0 helicopter mode, pi/2 airplane mode.
    pub tilt_rad: f64,
    /// Tilt rate d(alpha_p)/dt (rad/s).
    pub tilt_rate_rad_s: f64,
    /// Tilt acceleration (rad/s^2).
    pub tilt_accel_rad_s2: f64,
    /// Flight speed ratio V / (Omega R) (the paper's "forward speed").
    pub speed_ratio: f64,
    /// Uniform inflow ratio (positive down through the disk) for the `uniform` model.
    pub uniform_inflow: f64,
}

impl FlightCondition {
    /// A steady condition (no tilting) at `tilt_deg` and `speed_ratio`.
    #[must_use]
    pub fn steady(tilt_deg: f64, speed_ratio: f64) -> Self {
        Self {
            tilt_rad: tilt_deg.to_radians(),
            tilt_rate_rad_s: 0.0,
            tilt_accel_rad_s2: 0.0,
            speed_ratio,
            uniform_inflow: 0.0,
        }
    }
    /// In-plane advance ratio mu = V cos(alpha_p) / (Omega R).
    #[must_use]
    pub fn advance_ratio(&self) -> f64 {
        self.speed_ratio * self.tilt_rad.cos()
    }
    /// Axial free-stream ratio through the disk (climb positive) V sin(alpha_p) / (Omega R).
    #[must_use]
    pub fn axial_ratio(&self) -> f64 {
        self.speed_ratio * self.tilt_rad.sin()
    }
}

/// Blade pitch controls (rad): `theta = theta_0 + theta_1c cos psi + theta_1s sin psi + ...`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Controls<T> {
    /// Collective theta_0 at the reference station (rad).
    pub collective: T,
    /// Cosine cyclic theta_1c (rad) (the paper's longitudinal theta_c).
    pub cyclic_cos: T,
    /// Sine cyclic theta_1s (rad) (the paper's lateral theta_s).
    pub cyclic_sin: T,
}

impl Controls<f64> {
    /// Lifts the controls to another scalar type (as constants).
    #[must_use]
    pub fn lift<T: Real>(&self) -> Controls<T> {
        Controls {
            collective: T::cst(self.collective),
            cyclic_cos: T::cst(self.cyclic_cos),
            cyclic_sin: T::cst(self.cyclic_sin),
        }
    }
}

/// Rotor loads and other outputs of one residual evaluation (instantaneous, shaft axes).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RotorOutputs<T> {
    /// Aerodynamic thrust coefficient C_T = T / (rho pi R^2 (Omega R)^2) along the shaft.
    pub thrust_coefficient: T,
    /// In-plane aerodynamic force coefficient along shaft x (the H force, aft in helicopter mode).
    pub h_force_coefficient: T,
    /// In-plane aerodynamic force coefficient along shaft y (side force).
    pub y_force_coefficient: T,
    /// Aerodynamic torque coefficient C_Q (opposing rotation positive).
    pub torque_coefficient: T,
    /// Aerodynamic hub roll moment coefficient (about shaft x).
    pub roll_moment_coefficient: T,
    /// Aerodynamic hub pitch moment coefficient (about shaft y).
    pub pitch_moment_coefficient: T,
    /// Mean inflow ratio used (uniform part), positive down.
    pub inflow_mean: T,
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
    /// Pitch-flap coupling K_p.
    pub pitch_flap: f64,
    /// Pitch-lag coupling.
    pub pitch_lag: f64,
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

/// The wing as the residual consumes it: SI matrices and the tip map.
#[derive(Clone, Debug)]
pub struct WingDynamics {
    /// Span (m): the tip is at (0, span, 0).
    pub span_m: f64,
    /// Coordinates (names, SI per model unit).
    pub coordinates: Vec<Coordinate>,
    /// Mass matrix (SI), row-major n x n.
    pub mass: Vec<f64>,
    /// Damping matrix (SI).
    pub damping: Vec<f64>,
    /// Stiffness matrix (SI).
    pub stiffness: Vec<f64>,
    /// Tip motion per SI coordinate: 6 rows (u_x, u_y, u_z, theta_x, theta_y, theta_z), n columns.
    pub tip_map: Vec<[f64; 6]>,
    /// The structure (for strip aerodynamics), when the wing is elastic.
    pub structure: Option<WingStructure>,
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
}

/// Multi-blade coordinate basis for `N_b` blades: `beta_i = sum_c b_c B_c(psi_i)`.
#[derive(Clone, Debug)]
pub struct ColemanBasis {
    /// Number of blades.
    pub blades: usize,
    /// Coordinate suffixes: `0`, `1c`, `1s`, ..., `d`.
    pub suffixes: Vec<String>,
    /// For each coordinate: harmonic n and kind (0 collective, 1 cos, 2 sin, 3 differential).
    kinds: Vec<(u32, u8)>,
}

impl ColemanBasis {
    /// The basis for `blades` blades; coordinate names and order are those of
    /// [`crate::stability::mbc::coordinate_names`].
    #[must_use]
    pub fn new(blades: usize) -> Self {
        let suffixes = crate::stability::mbc::coordinate_names(blades);
        let kinds = suffixes
            .iter()
            .map(|s| match s.as_str() {
                "0" => (0, 0),
                "d" => (0, 3),
                other => {
                    let (n, kind) = other.split_at(other.len() - 1);
                    (n.parse().unwrap_or(0), if kind == "c" { 1 } else { 2 })
                }
            })
            .collect();
        Self {
            blades,
            suffixes,
            kinds,
        }
    }

    /// Number of coordinates (= number of blades).
    #[must_use]
    pub fn len(&self) -> usize {
        self.kinds.len()
    }

    /// Never empty (N_b >= 2).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.kinds.is_empty()
    }

    /// Basis value and its first two psi-derivatives of coordinate `c` for blade `i` at `psi`.
    #[must_use]
    pub fn value(&self, c: usize, blade: usize, psi: f64) -> (f64, f64, f64) {
        let psi_i = psi + 2.0 * PI * blade as f64 / self.blades as f64;
        let (n, kind) = self.kinds[c];
        let nf = f64::from(n);
        match kind {
            0 => (1.0, 0.0, 0.0),
            1 => {
                let (s, co) = (nf * psi_i).sin_cos();
                (co, -nf * s, -nf * nf * co)
            }
            2 => {
                let (s, co) = (nf * psi_i).sin_cos();
                (s, nf * co, -nf * nf * s)
            }
            _ => (if blade % 2 == 0 { 1.0 } else { -1.0 }, 0.0, 0.0),
        }
    }

    /// Weight of the projection of blade equations on coordinate `c`: 1/N_b for the collective
    /// and differential, 2/N_b for cyclic coordinates.
    #[must_use]
    pub fn row_weight(&self, c: usize) -> f64 {
        let nb = self.blades as f64;
        match self.kinds[c].1 {
            1 | 2 => 2.0 / nb,
            _ => 1.0 / nb,
        }
    }
}

/// The whole model, built once per aircraft and shared (read-only) by every worker.
#[derive(Clone, Debug)]
pub struct Model {
    /// The input it was built from.
    pub spec: AircraftSpec,
    /// The state layout.
    pub layout: StateLayout,
    /// Multi-blade basis.
    pub basis: ColemanBasis,
    /// Rotor.
    pub rotor: RotorModel,
    /// Pylon.
    pub pylon: PylonModel,
    /// Wing (possibly empty: rigid support).
    pub wing: WingDynamics,
    /// Air density (kg/m^3).
    pub density: f64,
    /// Speed of sound (m/s).
    pub speed_of_sound: f64,
    /// Inflow model.
    pub inflow: InflowModelKind,
    /// The Peters-He model (shape functions at the rotor stations), when `inflow` is
    /// [`InflowModelKind::PetersHe`].
    pub peters_he: Option<PetersHe>,
    /// Wake bending of the Peters-He model (paper eq. 25-27).
    pub wake_bending: WakeBending,
}

/// Caller-owned scratch memory of [`Model::residual_with`] for one scalar type: the Peters-He
/// gain matrices, load projections and state rates (empty for the other inflow models), so the
/// residual does not allocate.
#[derive(Clone, Debug)]
pub struct ResidualScratch<T> {
    inflow: Option<InflowScratch<T>>,
    load_projections: Vec<T>,
    inflow_rates: Vec<T>,
}

/// Pitt-Peters apparent mass of the uniform inflow state, 8 / (3 pi).
pub const UNIFORM_INFLOW_APPARENT_MASS: f64 = 8.0 / (3.0 * PI);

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
        let mass_per_length = match (r.mass_per_length_kg_m, r.flap_inertia_kg_m2) {
            (Some(m), _) => m,
            (None, Some(i)) => 3.0 * i / ((blade_length + hinge_gap).powi(3) - hinge_gap.powi(3)),
            (None, None) => 0.0,
        };
        let s0 = mass_per_length * blade_length;
        let s1 = mass_per_length * blade_length.powi(2) / 2.0;
        let s2 = mass_per_length * blade_length.powi(3) / 3.0;
        let flap_inertia = s2 + 2.0 * hinge_gap * s1 + hinge_gap * hinge_gap * s0;
        let airfoil = r.airfoil.load(base_dir)?;
        let lift_slope = small_angle_lift_slope(&airfoil);
        let (stations, weights) =
            gauss_legendre(r.quadrature_points, r.root_cutout, 1.0).map_err(|e| {
                InputError::single(super::input::InputIssue::new(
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
            flap_spring: r.flap_spring_n_m_per_rad,
            lag_spring: r.lag_spring_n_m_per_rad,
            lag_damper: r.lag_damper_n_m_s_per_rad,
            precone_rad: r.precone_deg.to_radians(),
            pitch_flap: r.pitch_flap_coupling,
            pitch_lag: r.pitch_lag_coupling,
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
        let basis = ColemanBasis::new(r.blades);
        let peters_he = match spec.inflow.model {
            InflowModelKind::PetersHe => Some(
                PetersHe::new(
                    spec.inflow.harmonics,
                    spec.inflow.shape_functions,
                    &rotor.stations,
                )
                .map_err(|e| {
                    InputError::single(super::input::InputIssue::new(
                        "<aircraft>",
                        "inflow",
                        format!(
                            "harmonics = {}, shape_functions = {}",
                            spec.inflow.harmonics, spec.inflow.shape_functions
                        ),
                        e.to_string(),
                    ))
                })?,
            ),
            _ => None,
        };
        let inflow_coord = |name: String| Coordinate {
            name,
            kind: CoordinateKind::Inflow,
            si_per_unit: 1.0,
            si_unit: "-".into(),
        };
        let inflow_coords = match (spec.inflow.model, &peters_he) {
            (InflowModelKind::Momentum, _) => vec![inflow_coord("inflow.lambda_0".into())],
            (_, Some(ph)) => ph.state_names().into_iter().map(inflow_coord).collect(),
            _ => vec![],
        };
        let layout = StateLayout::new(
            &basis.suffixes,
            spec.dofs.flap,
            spec.dofs.lag,
            wing.coordinates.clone(),
            inflow_coords,
        );
        Ok(Self {
            spec: spec.clone(),
            layout,
            basis,
            rotor,
            pylon,
            wing,
            density,
            speed_of_sound: spec.atmosphere.speed_of_sound_m_s,
            inflow: spec.inflow.model,
            peters_he,
            wake_bending: spec.inflow.wake_bending_model(),
        })
    }

    /// Writes the inflow states of a steady rotor with thrust `thrust_coefficient` and the
    /// momentum-theory mean induced inflow `mean_induced_inflow` into `x` (the layout's
    /// inflow part): the momentum value itself for `momentum`, and for Peters-He the steady
    /// states `a = L V^-1 tau / 2` of the mean load alone (`tau_1^0 = sqrt(3) C_T / 2`, paper
    /// eq. 21), whose mean inflow is `C_T / (2 V_T)`, the momentum value. Nothing for `uniform`.
    /// Trim and time simulation start from this.
    pub fn set_momentum_inflow_states(
        &self,
        cond: &FlightCondition,
        thrust_coefficient: f64,
        mean_induced_inflow: f64,
        x: &mut [f64],
    ) -> Result<(), ModelError> {
        let start = self.layout.inflow_index(0);
        match (&self.peters_he, self.inflow) {
            (Some(ph), _) => {
                let mut tau = vec![0.0; ph.len()];
                tau[0] = 3f64.sqrt() * thrust_coefficient / 2.0;
                let flow = FlowConditions::new(cond.advance_ratio(), cond.axial_ratio())
                    .flow_at(mean_induced_inflow);
                let mut scratch = ph.scratch::<f64>();
                ph.steady_states(&tau, &flow, &mut scratch, &mut x[start..start + ph.len()])?;
            }
            (None, InflowModelKind::Momentum) => x[start] = mean_induced_inflow,
            (None, _) => {}
        }
        Ok(())
    }

    /// Whether `scratch` was sized for this model's inflow (reusable by [`Self::residual_with`]).
    #[must_use]
    pub fn scratch_fits<T>(&self, scratch: &ResidualScratch<T>) -> bool {
        let n = self.peters_he.as_ref().map_or(0, PetersHe::len);
        scratch.load_projections.len() == n && scratch.inflow.is_some() == self.peters_he.is_some()
    }

    /// Scratch memory for [`Self::residual_with`] (allocates only for the Peters-He model).
    #[must_use]
    pub fn residual_scratch<T: Real>(&self) -> ResidualScratch<T> {
        let n = self.peters_he.as_ref().map_or(0, PetersHe::len);
        ResidualScratch {
            inflow: self.peters_he.as_ref().map(PetersHe::scratch),
            load_projections: vec![T::zero(); n],
            inflow_rates: vec![T::zero(); n],
        }
    }

    /// Number of first-order states.
    #[must_use]
    pub fn n_states(&self) -> usize {
        self.layout.n_states()
    }

    /// Period of the multi-blade system in psi ([`crate::stability::mbc::mbc_period`]).
    #[must_use]
    pub fn period(&self) -> f64 {
        crate::stability::mbc::mbc_period(self.rotor.blades)
    }

    /// The residual `G(x, x', psi) = 0` of the first-order system `x = [q, q', lambda]`
    /// (derivatives with respect to psi), with blade pitch `controls`, at flight condition
    /// `cond`. Writes `out` (length `n_states`) and returns the rotor loads.
    ///
    /// Allocates a fresh [`ResidualScratch`] for the Peters-He model; hot loops call
    /// [`Self::residual_with`] with their own.
    pub fn residual<T: Real>(
        &self,
        cond: &FlightCondition,
        controls: &Controls<T>,
        psi: f64,
        x: &[T],
        xdot: &[T],
        out: &mut [T],
    ) -> Result<RotorOutputs<T>, ModelError> {
        let mut scratch = self.residual_scratch();
        self.residual_with(cond, controls, psi, x, xdot, out, &mut scratch)
    }

    /// [`Self::residual`] with caller-owned scratch memory (from [`Self::residual_scratch`]).
    ///
    /// Peters-He inflow (paper eq. 19-27): the induced velocity at every blade station is
    /// `lambda_w(r, psi_q) Omega R` against the shaft axis; the load projections `tau` come from
    /// the section forces along the shaft axis per unit span over `rho Omega^2 R^3`; the inflow
    /// rows are `M (a' - a'_model)` with `a'_model = M^-1 (tau / 2 - V L'^-1 a)` (paper eq. 25);
    /// wake bending takes the shaft pitch and roll rates (pylon tilting plus wing-tip rotation,
    /// the hub frame's angular velocity resolved in shaft axes, per rev) and the rates
    /// `beta_1c'`, `beta_1s'` (paper eq. 27), with signs such that `q_h - beta_1c'` and
    /// `p_h - beta_1s'` are the tip-path plane's rotation rates in space: `q_h` nose up (the
    /// aft, `psi = 0` edge going down; the forward pylon tilt is nose down), `p_h` raising the
    /// `psi = 270 deg` edge.
    pub fn residual_with<T: Real>(
        &self,
        cond: &FlightCondition,
        controls: &Controls<T>,
        psi: f64,
        x: &[T],
        xdot: &[T],
        out: &mut [T],
        scratch: &mut ResidualScratch<T>,
    ) -> Result<RotorOutputs<T>, ModelError> {
        let layout = &self.layout;
        let n2 = layout.n_second();
        let n = layout.n_states();
        for len in [x.len(), xdot.len(), out.len()] {
            if len != n {
                return Err(ModelError::Dimension {
                    expected: n,
                    got: len,
                });
            }
        }
        let omega = self.rotor.omega_rad_s;
        let q = &x[..n2];
        let v = &x[n2..2 * n2];
        let acc = &xdot[n2..2 * n2];
        // Kinematic rows: q' - v = 0.
        for i in 0..n2 {
            out[i] = xdot[i] - v[i];
        }
        // Generalized forces conjugate to the model coordinates (SI virtual work), accumulated.
        let mut gen_force = [T::zero(); 64];
        let gen_force = &mut gen_force[..n2.min(64)];
        if n2 > 64 {
            return Err(ModelError::Dimension {
                expected: 64,
                got: n2,
            });
        }

        // --- wing tip and hub frames ---
        let (wstart, wcount) = layout.wing;
        let mut tip = [Motion::<T>::default(); 6];
        for (k, coord) in self.wing.coordinates.iter().enumerate() {
            let s = coord.si_per_unit;
            let qv = q[wstart + k] * s;
            let qd = v[wstart + k] * (s * omega);
            let qa = acc[wstart + k] * (s * omega * omega);
            for (j, t) in tip.iter_mut().enumerate() {
                let m = self.wing.tip_map[k][j];
                if m != 0.0 {
                    t.value += qv * m;
                    t.rate += qd * m;
                    t.accel += qa * m;
                }
            }
        }
        let tip_base = Frame::<T>::inertial().offset(Vec3::cst(0.0, self.wing.span_m, 0.0));
        let tip_frame = tip_base
            .slide(0, tip[0])
            .slide(1, tip[1])
            .slide(2, tip[2])
            .rotate(0, tip[3])
            .rotate(1, tip[4])
            .rotate(2, tip[5]);
        let tilt = Motion::new(
            T::cst(-cond.tilt_rad),
            T::cst(-cond.tilt_rate_rad_s),
            T::cst(-cond.tilt_accel_rad_s2),
        );
        let pylon_frame = tip_frame.rotate(1, tilt);
        let hub = pylon_frame.offset(Vec3::cst(0.0, 0.0, self.pylon.length_m));
        let shaft_z = hub.orientation.col(2);
        let shaft_x = hub.orientation.col(0);
        let shaft_y = hub.orientation.col(1);

        // --- inflow ---
        let peters_he = match (&self.peters_he, scratch.inflow.as_mut()) {
            (Some(ph), Some(inflow_scratch)) => {
                let start = layout.inflow_index(0);
                let states = &x[start..start + ph.len()];
                // Paper eq. 27 needs q_h - beta_1c' and p_h - beta_1s' to be the tip-path
                // plane's rates in space. beta_1c > 0 raises the aft (psi = 0, shaft x) edge,
                // a rotation about -shaft_y, and beta_1s > 0 the psi = 90 deg (shaft y) edge,
                // a rotation about +shaft_x, so the disk's rates in space are -(q_h - beta_1c')
                // and -(p_h - beta_1s') in those senses with q_h = w . shaft_y (nose up: the
                // aft edge down) and p_h = -w . shaft_x, per rev.
                let shaft_rate = hub.angular_velocity;
                let pitch_rate = shaft_rate.dot(shaft_y) / omega;
                let roll_rate = -(shaft_rate.dot(shaft_x) / omega);
                let rate_of = |name: &str| {
                    layout
                        .find(name)
                        .map_or(T::zero(), |i| x[layout.rate_index(i)])
                };
                let conditions =
                    FlowConditions::new(T::cst(cond.advance_ratio()), T::cst(cond.axial_ratio()))
                        .with_wake_bending(
                            self.wake_bending,
                            pitch_rate,
                            roll_rate,
                            rate_of("beta_1c"),
                            rate_of("beta_1s"),
                        );
                let flow = ph.flow_from_states(states, &conditions, inflow_scratch)?;
                scratch.load_projections.fill(T::zero());
                Some((ph, states, flow))
            }
            _ => None,
        };
        let inflow_mean = match (&peters_he, self.inflow) {
            (Some((_, _, flow)), _) => flow.mean_induced_inflow,
            (None, InflowModelKind::Momentum) => x[layout.inflow_index(0)],
            (None, _) => T::cst(cond.uniform_inflow),
        };
        let load_scale = 1.0 / (self.density * omega * omega * self.rotor.radius_m.powi(3));
        let omega_r = omega * self.rotor.radius_m;
        let free_stream = Vec3::cst(cond.speed_ratio * omega_r, 0.0, 0.0);
        let induced = shaft_z.scale(-(inflow_mean * omega_r));

        // --- blades ---
        let rot = &self.rotor;
        let nb = rot.blades;
        let (fstart, fcount) = layout.flap;
        let (lstart, lcount) = layout.lag;
        let mut hub_force = Vec3::<T>::zero();
        let mut hub_moment = Vec3::<T>::zero();
        let mut aero_force = Vec3::<T>::zero();
        let mut aero_moment = Vec3::<T>::zero();
        let rho = self.density;
        let chord = rot.chord_m;
        let [s0, s1, s2] = rot.mass_moments;
        let theta_station = rot.collective_station;
        for blade in 0..nb {
            let psi_i = psi + 2.0 * PI * blade as f64 / nb as f64;
            let (sin_psi, cos_psi) = psi_i.sin_cos();
            // Blade angles and their psi-derivatives from the multi-blade coordinates.
            let mut beta = [T::zero(); 3];
            let mut xi = [T::zero(); 3];
            for c in 0..fcount {
                let (b, db, ddb) = self.basis.value(c, blade, psi);
                let k = fstart + c;
                beta[0] += q[k] * b;
                beta[1] += v[k] * b + q[k] * db;
                beta[2] += acc[k] * b + v[k] * (2.0 * db) + q[k] * ddb;
            }
            for c in 0..lcount {
                let (b, db, ddb) = self.basis.value(c, blade, psi);
                let k = lstart + c;
                xi[0] += q[k] * b;
                xi[1] += v[k] * b + q[k] * db;
                xi[2] += acc[k] * b + v[k] * (2.0 * db) + q[k] * ddb;
            }
            let flap = Motion::new(-beta[0], -beta[1] * omega, -beta[2] * (omega * omega));
            let lag = Motion::new(-xi[0], -xi[1] * omega, -xi[2] * (omega * omega));
            let azimuth = Motion::new(T::cst(psi_i), T::cst(omega), T::zero());
            let az_frame = hub.rotate(2, azimuth);
            let flap_origin = az_frame.offset(Vec3::cst(rot.flap_hinge_m, 0.0, 0.0));
            let flap_frame = flap_origin.rotate(1, flap);
            let lag_origin =
                flap_frame.offset(Vec3::cst(rot.lag_hinge_m - rot.flap_hinge_m, 0.0, 0.0));
            let blade_frame = lag_origin.rotate(2, lag);
            let e_span = blade_frame.orientation.col(0);
            let e_lead = blade_frame.orientation.col(1);
            let e_norm = blade_frame.orientation.col(2);
            let w = blade_frame.angular_velocity;
            let b_acc = blade_frame.angular_acceleration.cross(e_span) + w.cross(w.cross(e_span));
            // Inertial loads of the rigid blade (exact: acceleration is linear along the span).
            let a0 = blade_frame.acceleration;
            let mut force = -(a0.scale_f(s0) + b_acc.scale_f(s1));
            let mut moment_lag = -(e_span.cross(a0).scale_f(s1) + e_span.cross(b_acc).scale_f(s2));
            // Pitch (rad) and its time rate (rad/s).
            let theta_controls =
                controls.collective + controls.cyclic_cos * cos_psi + controls.cyclic_sin * sin_psi;
            let theta_rate_controls =
                (controls.cyclic_sin * cos_psi - controls.cyclic_cos * sin_psi) * omega;
            let theta_couplings = -(beta[0] * rot.pitch_flap) - xi[0] * rot.pitch_lag;
            let theta_rate_couplings =
                -(beta[1] * (rot.pitch_flap * omega)) - xi[1] * (rot.pitch_lag * omega);
            let mut blade_aero_force = Vec3::<T>::zero();
            let mut blade_aero_moment = Vec3::<T>::zero();
            for (k, (&r, &wgt)) in rot.stations.iter().zip(&rot.weights).enumerate() {
                let s = r * rot.radius_m - rot.lag_hinge_m;
                let ds = wgt * rot.radius_m;
                let arm = e_span.scale_f(s);
                let vel = blade_frame.velocity + w.cross(arm);
                let air = match &peters_he {
                    Some((ph, states, _)) => {
                        free_stream
                            + shaft_z.scale(-(ph.inflow_at(states, k, T::cst(psi_i)) * omega_r))
                    }
                    None => free_stream + induced,
                };
                let rel = air - vel;
                let u_t = -rel.dot(e_lead);
                let u_p = -rel.dot(e_norm);
                let theta = theta_controls + theta_couplings + rot.twist_rad * (r - theta_station);
                let theta_rate = theta_rate_controls + theta_rate_couplings;
                let u_sq = u_t * u_t + u_p * u_p;
                let u = u_sq.sqrt();
                let u_p_eff = if rot.unsteady {
                    u_p - theta_rate * (0.5 * chord)
                } else {
                    u_p
                };
                let phi = u_p_eff.atan2(u_t);
                let alpha = wrap_angle(theta - phi);
                let mach = u / self.speed_of_sound;
                let c = rot.airfoil.coefficients(alpha, mach);
                let (cl, cd, cm) = (c.lift, c.drag, c.moment);
                let q_dyn = u_sq * (0.5 * rho * chord);
                // Lift perpendicular to the section-plane relative wind, drag along the full
                // relative wind (paper eq. 13, 15).
                let lift_dir = (e_norm.scale(u_t) - e_lead.scale(u_p)).scale(T::one() / u);
                let mut f =
                    lift_dir.scale(q_dyn * cl) + rel.scale(rel.norm() * cd * (0.5 * rho * chord));
                if rot.unsteady {
                    // Apparent mass (paper eq. 14): (rho pi c^2 / 4) (U_T theta' - a_n).
                    let (_, _, a_sec) =
                        blade_frame.point(Vec3::new(T::cst(s), T::zero(), T::zero()));
                    let a_n = a_sec.dot(e_norm);
                    let l_nc = (u_t * theta_rate - a_n) * (rho * PI * chord * chord / 4.0);
                    f = f + e_norm.scale(l_nc);
                }
                let m_pitch = e_span.scale(q_dyn * cm * chord);
                if !(f.is_finite() && m_pitch.is_finite()) {
                    return Err(ModelError::NonFinite {
                        quantity: "blade section load",
                        location: format!(
                            "blade {blade}, r/R = {r:.3}, psi = {:.1} deg",
                            psi_i.to_degrees()
                        ),
                    });
                }
                if let Some((ph, _, _)) = &peters_he {
                    ph.accumulate_load(
                        &mut scratch.load_projections,
                        k,
                        T::cst(psi_i),
                        wgt,
                        f.dot(shaft_z) * load_scale,
                    );
                }
                blade_aero_force = blade_aero_force + f.scale_f(ds);
                blade_aero_moment = blade_aero_moment + (arm.cross(f) + m_pitch).scale_f(ds);
            }
            force = force + blade_aero_force;
            moment_lag = moment_lag + blade_aero_moment;
            // Hinge generalized forces.
            let q_lag = -(lag_origin.orientation.col(2).dot(moment_lag))
                - (xi[0] * rot.lag_spring + xi[1] * (rot.lag_damper * omega));
            let moment_flap =
                moment_lag + (lag_origin.position - flap_origin.position).cross(force);
            let q_flap = -(flap_origin.orientation.col(1).dot(moment_flap))
                - (beta[0] - rot.precone_rad) * rot.flap_spring;
            for c in 0..fcount {
                let (b, _, _) = self.basis.value(c, blade, psi);
                gen_force[fstart + c] += q_flap * (b * self.basis.row_weight(c));
            }
            for c in 0..lcount {
                let (b, _, _) = self.basis.value(c, blade, psi);
                gen_force[lstart + c] += q_lag * (b * self.basis.row_weight(c));
            }
            let to_hub = flap_origin.position - hub.position;
            hub_force = hub_force + force;
            hub_moment = hub_moment + moment_flap + to_hub.cross(force);
            aero_force = aero_force + blade_aero_force;
            let lag_to_hub = lag_origin.position - hub.position;
            aero_moment = aero_moment + blade_aero_moment + lag_to_hub.cross(blade_aero_force);
        }

        // --- pylon rigid body ---
        if self.pylon.mass_kg > 0.0 || self.pylon.inertia.iter().any(|i| *i > 0.0) {
            let cg = pylon_frame.offset(Vec3::cst(0.0, 0.0, self.pylon.cg_m));
            let force = -cg.acceleration.scale_f(self.pylon.mass_kg);
            let rot_m = &cg.orientation;
            let w_b = rot_m.apply_t(cg.angular_velocity);
            let a_b = rot_m.apply_t(cg.angular_acceleration);
            let [ix, iy, iz] = self.pylon.inertia;
            let iw = Vec3::new(w_b.x * ix, w_b.y * iy, w_b.z * iz);
            let ia = Vec3::new(a_b.x * ix, a_b.y * iy, a_b.z * iz);
            let moment = -rot_m.apply(ia + w_b.cross(iw));
            hub_force = hub_force + force;
            hub_moment = hub_moment + moment + (cg.position - hub.position).cross(force);
        }

        // --- wing rows: loads at the tip projected on the tip joints, then on the wing DOFs ---
        if wcount > 0 {
            let m_tip = hub_moment + (hub.position - tip_frame.position).cross(hub_force);
            // Joint axes of the tip chain: slides along the root axes, then x, y', z''.
            let f0 = tip_base;
            let rx = f0.rotate(0, tip[3]);
            let ry = rx.rotate(1, tip[4]);
            let axes = [
                (true, Vec3::unit(0)),
                (true, Vec3::unit(1)),
                (true, Vec3::unit(2)),
                (false, f0.orientation.col(0)),
                (false, rx.orientation.col(1)),
                (false, ry.orientation.col(2)),
            ];
            let mut q_tip = [T::zero(); 6];
            for (j, (is_slide, axis)) in axes.iter().enumerate() {
                q_tip[j] = if *is_slide {
                    axis.dot(hub_force)
                } else {
                    axis.dot(m_tip)
                };
            }
            // Quasi-steady strip aerodynamics of the wing (airplane mode matters).
            let mut wing_aero = [T::zero(); 64];
            if let Some(structure) = self
                .wing
                .structure
                .as_ref()
                .filter(|s| s.has_aerodynamics())
            {
                let mut q_si = [T::zero(); 64];
                let mut qd_si = [T::zero(); 64];
                for k in 0..wcount {
                    let s = self.wing.coordinates[k].si_per_unit;
                    q_si[k] = q[wstart + k] * s;
                    qd_si[k] = v[wstart + k] * (s * omega);
                }
                structure.aero_generalized_forces(
                    &q_si[..wcount],
                    &qd_si[..wcount],
                    T::cst(cond.speed_ratio * omega_r),
                    rho,
                    &mut wing_aero[..wcount],
                );
            }
            for k in 0..wcount {
                let mut qk = wing_aero[k];
                for (j, qt) in q_tip.iter().enumerate() {
                    let m = self.wing.tip_map[k][j];
                    if m != 0.0 {
                        qk += *qt * m;
                    }
                }
                // Structural terms (SI).
                let mut structural = T::zero();
                for l in 0..wcount {
                    let sl = self.wing.coordinates[l].si_per_unit;
                    let idx = k * wcount + l;
                    let (mm, cc, kk) = (
                        self.wing.mass[idx],
                        self.wing.damping[idx],
                        self.wing.stiffness[idx],
                    );
                    if mm != 0.0 {
                        structural += acc[wstart + l] * (mm * sl * omega * omega);
                    }
                    if cc != 0.0 {
                        structural += v[wstart + l] * (cc * sl * omega);
                    }
                    if kk != 0.0 {
                        structural += q[wstart + l] * (kk * sl);
                    }
                }
                gen_force[wstart + k] = (qk - structural) * self.wing.coordinates[k].si_per_unit;
            }
        }

        // --- second-order rows ---
        let scale = 1.0 / (rot.flap_inertia * omega * omega);
        for i in 0..n2 {
            out[n2 + i] = -(gen_force[i] * scale);
        }
        // Blade rows: the inertial terms above already contain the blade's own inertia; no
        // extra mass term is needed.

        // --- rotor coefficients ---
        let force_ref = rho * PI * rot.radius_m.powi(2) * omega_r * omega_r;
        let moment_ref = force_ref * rot.radius_m;
        let outputs = RotorOutputs {
            thrust_coefficient: aero_force.dot(shaft_z) / force_ref,
            h_force_coefficient: aero_force.dot(shaft_x) / force_ref,
            y_force_coefficient: aero_force.dot(shaft_y) / force_ref,
            torque_coefficient: aero_moment.dot(shaft_z) / moment_ref,
            roll_moment_coefficient: aero_moment.dot(shaft_x) / moment_ref,
            pitch_moment_coefficient: aero_moment.dot(shaft_y) / moment_ref,
            inflow_mean,
        };

        // --- inflow rows ---
        if let InflowModelKind::Momentum = self.inflow {
            let j = layout.inflow_index(0);
            let mu = cond.advance_ratio();
            let lam_total = inflow_mean + cond.axial_ratio();
            let v_t = (lam_total * lam_total + mu * mu).sqrt();
            out[j] = xdot[j] * UNIFORM_INFLOW_APPARENT_MASS + v_t * inflow_mean * 2.0
                - outputs.thrust_coefficient;
        }
        if let Some((ph, states, flow)) = &peters_he {
            let start = layout.inflow_index(0);
            if let Some(inflow_scratch) = scratch.inflow.as_mut() {
                ph.state_derivative(
                    states,
                    &scratch.load_projections,
                    flow,
                    inflow_scratch,
                    &mut scratch.inflow_rates,
                )?;
            }
            for (i, (&rate, &mass)) in scratch
                .inflow_rates
                .iter()
                .zip(ph.mass_diagonal())
                .enumerate()
            {
                out[start + i] = (xdot[start + i] - rate) * mass;
            }
        }
        for (i, o) in out.iter().enumerate() {
            if !o.is_finite() {
                return Err(ModelError::NonFinite {
                    quantity: "residual",
                    location: format!(
                        "row {} ({}) at psi = {:.1} deg",
                        i,
                        layout.state_names()[i],
                        psi.to_degrees()
                    ),
                });
            }
        }
        Ok(outputs)
    }
}

/// Wraps an angle into [-pi, pi).
fn wrap_angle<T: Real>(a: T) -> T {
    let v = a.re();
    if (-PI..PI).contains(&v) {
        a
    } else {
        let k = ((v + PI) / (2.0 * PI)).floor();
        a - k * 2.0 * PI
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
        mass: vec![],
        damping: vec![],
        stiffness: vec![],
        tip_map: vec![],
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
    let mut mass = vec![0.0; n * n];
    let mut damping = vec![0.0; n * n];
    let mut stiffness = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            mass[i * n + j] = structure.mass[(i, j)];
            damping[i * n + j] = structure.damping[(i, j)];
            stiffness[i * n + j] = structure.stiffness[(i, j)];
        }
    }
    let coordinates = (0..n)
        .map(|k| {
            let name = &structure.dof_names[k];
            // Rotations (slopes, twist, torsion modes) are in rad; translations are scaled by R.
            let rotation = name.ends_with('\'')
                || name.rsplit('.').next() == Some("phi")
                || matches!(structure.dof_motion[k], WingMotion::Torsion);
            Coordinate {
                name: name.clone(),
                kind: CoordinateKind::Wing,
                si_per_unit: if rotation { 1.0 } else { radius },
                si_unit: if rotation { "rad".into() } else { "m".into() },
            }
        })
        .collect();
    let tip_map = (0..n)
        .map(|k| {
            let mut col = [0.0; 6];
            for (j, c) in col.iter_mut().enumerate() {
                *c = structure.tip_motion_matrix[(j, k)];
            }
            col
        })
        .collect();
    Ok(WingDynamics {
        span_m: structure.span_m,
        coordinates,
        mass,
        damping,
        stiffness,
        tip_map,
        structure: Some(structure),
    })
}

#[cfg(test)]
mod tests {
    use super::ColemanBasis;
    use crate::stability::mbc::MultiBlade;

    /// The residual's allocation-free basis equals the stability layer's Coleman transform:
    /// values against T(psi), derivatives against T D, projection weights against T^-1.
    #[test]
    fn coleman_basis_matches_the_mbc_transform() {
        for blades in 2..=7 {
            let basis = ColemanBasis::new(blades);
            let mbc = MultiBlade::new(blades).expect("valid blade count");
            let mut t = faer::Mat::<f64>::zeros(blades, blades);
            let mut t_inv = faer::Mat::<f64>::zeros(blades, blades);
            let mut d = faer::Mat::<f64>::zeros(blades, blades);
            let psi = 0.37;
            mbc.rotating_from_fixed_matrix(psi, t.as_mut());
            mbc.fixed_from_rotating_matrix(psi, t_inv.as_mut());
            mbc.derivative_matrix(d.as_mut());
            let td = &t * &d;
            for i in 0..blades {
                for c in 0..blades {
                    let (b, db, _) = basis.value(c, i, psi);
                    assert!(
                        (b - t[(i, c)]).abs() < 1e-14,
                        "N={blades} blade {i} coord {c}"
                    );
                    assert!((db - td[(i, c)]).abs() < 1e-13);
                    assert!((b * basis.row_weight(c) - t_inv[(c, i)]).abs() < 1e-14);
                }
            }
        }
    }
}
