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
//! - With `[rotor.drive_train]` every blade sits at `psi_i + psi_s` (the rotor's azimuth
//!   perturbation, a state) and turns at `Omega (1 + psi_s')`; the multi-blade coordinates keep
//!   the nominal `psi_i` (docs/MODEL.md, "Rotor speed and drive train").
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
//!
//! ## Rooms
//! - [`condition`]: the flight condition, blade pitch controls and rotor outputs.
//! - [`parameters`]: the rotor, pylon and wing as the residual consumes them, built by
//!   [`Model::new`] from the aircraft specification.
//! - `residual`: [`Model::residual_with`], one function that calls its parts in order: frames
//!   (wing tip, pylon, hub), inflow (flow field and inflow rows), blade (inertial and
//!   aerodynamic loads of each blade, projected on the multi-blade coordinates), pylon (rigid
//!   body) and wing (tip loads and structural rows).
//!
//! Imports: the model layer only (aircraft, airfoil, inflow, kinematics, layout, wing, scalar)
//! and [`crate::stability::mbc`] for the multi-blade coordinates (stability is a leaf).

pub mod condition;
pub mod parameters;
mod residual;

pub use condition::{Controls, FlightCondition, RotorOutputs};
pub use parameters::{DriveTrain, PitchDynamics, PylonModel, RotorModel, WingDynamics};
pub use residual::{ResidualScratch, UNIFORM_INFLOW_APPARENT_MASS};

use super::aircraft::AircraftSpec;
use super::inflow::{FlowConditions, InflowError, InflowModel};
use super::layout::StateLayout;
use super::scalar::Real;
use crate::stability::mbc::MultiBlade;

/// Errors of the model's evaluation.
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

/// The whole model, built once per aircraft and shared (read-only) by every worker.
#[derive(Clone, Debug)]
pub struct Model {
    /// The input it was built from.
    pub spec: AircraftSpec,
    /// The state layout.
    pub layout: StateLayout,
    /// Multi-blade coordinates of the rotor (the one implementation, in `stability::mbc`).
    pub basis: MultiBlade,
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
    /// Inflow model, with its data.
    pub inflow: InflowModel,
}

/// Where the engine torque enters the residual ([`Model::drive_torque_row`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveTorqueRow {
    /// Index of the rotor's azimuth perturbation `psi_s` in `q` (and in `x`).
    pub coordinate: usize,
    /// The residual row the torque enters (the second-order row of `psi_s`).
    pub residual_row: usize,
    /// The row's derivative with respect to the torque (per N m).
    pub coefficient: f64,
}

impl Model {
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
        match &self.inflow {
            InflowModel::PetersHe { model: ph, .. } => {
                let mut tau = vec![0.0; ph.len()];
                tau[0] = 3f64.sqrt() * thrust_coefficient / 2.0;
                let flow = FlowConditions::new(cond.advance_ratio(), cond.axial_ratio())
                    .flow_at(mean_induced_inflow);
                let mut scratch = ph.scratch::<f64>();
                ph.steady_states(&tau, &flow, &mut scratch, &mut x[start..start + ph.len()])?;
            }
            InflowModel::Momentum => x[start] = mean_induced_inflow,
            InflowModel::Uniform => {}
        }
        Ok(())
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

    /// Where the engine torque [`Controls::drive_torque_n_m`] enters the residual, with the
    /// rotor-speed degree of freedom: only in the second-order row of the rotor's azimuth
    /// `psi_s`, and linearly, as `coefficient` times the torque (the row is the generalized
    /// force scaled by `-1 / (I_b Omega^2)`), so the trim writes that column of its Jacobian
    /// instead of evaluating it. `None` without the drive train.
    #[must_use]
    pub fn drive_torque_row(&self) -> Option<DriveTorqueRow> {
        let coordinate = self.layout.rotor_azimuth_index()?;
        let omega = self.rotor.omega_rad_s;
        Some(DriveTorqueRow {
            coordinate,
            residual_row: self.layout.rate_index(coordinate),
            coefficient: -(1.0 / (self.rotor.flap_inertia * omega * omega)),
        })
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
}
