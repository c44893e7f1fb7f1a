//! [`Model::residual_with`]: the one residual `G(x, x', psi) = 0`, written as a sequence of
//! well-named parts (frames, inflow, blades, pylon, wing, rows). The floating-point operations
//! and their order are those of the equations in the parent module's documentation; each part
//! only reads the model and the state and adds into the accumulators it is given.

mod blade;
mod frames;
mod inflow;
mod pylon;
mod wing;

use super::{Controls, FlightCondition, Model, ModelError, RotorOutputs};
use crate::model::inflow::{InflowModel, InflowScratch, PetersHe};
use crate::model::kinematics::Vec3;
use crate::model::scalar::Real;
use std::f64::consts::PI;

/// Pitt-Peters apparent mass of the uniform inflow state, 8 / (3 pi).
pub const UNIFORM_INFLOW_APPARENT_MASS: f64 = 8.0 / (3.0 * PI);

/// Caller-owned scratch memory of [`Model::residual_with`] for one scalar type: the Peters-He
/// gain matrices, load projections and state rates (empty for the other inflow models), so the
/// residual does not allocate.
#[derive(Clone, Debug)]
pub struct ResidualScratch<T> {
    inflow: Option<InflowScratch<T>>,
    load_projections: Vec<T>,
    inflow_rates: Vec<T>,
    /// The library calls of every blade section of the last evaluation (blade-major).
    section_calls: Vec<blade::SectionCalls>,
}

/// Loads accumulated at the hub over the blades and the pylon (inertial components): all
/// loads (for the wing rows) and the aerodynamic ones alone (for the rotor coefficients).
pub(super) struct HubLoads<T> {
    /// Force on the hub (N).
    force: Vec3<T>,
    /// Moment about the hub (N m).
    moment: Vec3<T>,
    /// Aerodynamic force of the blades (N).
    aero_force: Vec3<T>,
    /// Aerodynamic moment of the blades about the hub (N m).
    aero_moment: Vec3<T>,
}

use super::parameters::MAX_SECOND_ORDER;

impl Model {
    /// Whether `scratch` was sized for this model's inflow (reusable by [`Self::residual_with`]).
    #[must_use]
    pub fn scratch_fits<T>(&self, scratch: &ResidualScratch<T>) -> bool {
        let peters_he = self.inflow.peters_he();
        let n = peters_he.map_or(0, PetersHe::len);
        scratch.load_projections.len() == n && scratch.inflow.is_some() == peters_he.is_some()
    }

    /// The coefficients `c_j` of the inflow states' rates in the residual: the rate of inflow
    /// state `j` enters only its own row `inflow_index(j)`, and linearly, as `x'_j c_j` (the
    /// Pitt-Peters apparent mass [`UNIFORM_INFLOW_APPARENT_MASS`] of the momentum state, the
    /// Peters-He mass diagonal `2 H_j^m / pi`; see `inflow_rows`), so column `inflow_index(j)`
    /// of `dG/dx'` is `c_j` times a unit vector and `dC_T/dx'_j = 0`. A dual seed of that rate
    /// gives exactly `c_j` there (`(1 - 0) c_j`) and zeros elsewhere, which lets the Jacobian
    /// write these columns instead of evaluating them. Empty for uniform inflow.
    #[must_use]
    pub fn inflow_rate_coefficients(&self) -> Vec<f64> {
        match &self.inflow {
            InflowModel::Uniform => Vec::new(),
            InflowModel::Momentum => vec![UNIFORM_INFLOW_APPARENT_MASS],
            InflowModel::PetersHe { model, .. } => model.mass_diagonal().to_vec(),
        }
    }

    /// Lets the evaluations of one Jacobian that follow share the Peters-He inflow's `f64`
    /// mean-inflow solve ([`InflowScratch::share_solves`]): `scratch` then serves this model
    /// and one condition until the next call.
    pub fn share_inflow_solves<T>(&self, scratch: &mut ResidualScratch<T>) {
        if let Some(inflow) = scratch.inflow.as_mut() {
            inflow.share_solves();
        }
    }

    /// Scratch memory for [`Self::residual_with`] (allocates only for the Peters-He model).
    #[must_use]
    pub fn residual_scratch<T: Real>(&self) -> ResidualScratch<T> {
        let peters_he = self.inflow.peters_he();
        let n = peters_he.map_or(0, PetersHe::len);
        ResidualScratch {
            inflow: peters_he.map(PetersHe::scratch),
            load_projections: vec![T::zero(); n],
            inflow_rates: vec![T::zero(); n],
            section_calls: Vec::new(),
        }
    }

    /// [`Self::residual`] with caller-owned scratch memory (from [`Self::residual_scratch`]).
    ///
    /// The parts, in order: the kinematic rows `q' - v`; the wing-tip, pylon and hub frames
    /// (`frames`); the induced flow (`inflow`, paper eq. 19-27); each blade's inertial and
    /// aerodynamic loads projected on the multi-blade coordinates (`blade`); the pylon's
    /// inertial loads (`pylon`); the wing rows (`wing`); the second-order rows scaled by
    /// `I_b Omega^2`; the rotor coefficients; the inflow rows.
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
        self.residual_inlined(cond, controls, psi, x, xdot, out, scratch)
    }

    /// [`Self::residual_with`], its whole body inlined into the caller: the exact Jacobian
    /// calls it inside a function compiled for the processor's vector instructions
    /// (`analysis::linearize`), so that the dual numbers' derivative loops are vectorized
    /// for them. The operations are the same; only the instructions differ.
    #[inline(always)]
    pub(crate) fn residual_inlined<T: Real>(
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
        let mut gen_force = [T::zero(); MAX_SECOND_ORDER];
        let gen_force = &mut gen_force[..n2.min(MAX_SECOND_ORDER)];
        if n2 > MAX_SECOND_ORDER {
            return Err(ModelError::Dimension {
                expected: MAX_SECOND_ORDER,
                got: n2,
            });
        }

        let frames = frames::frames(self, cond, q, v, acc);
        let flow = inflow::induced_flow(self, cond, x, &frames, scratch)?;
        let omega_r = omega * self.rotor.radius_m;
        let mut blade_inputs = blade::BladeInputs {
            psi,
            q,
            v,
            acc,
            controls,
            frames: &frames,
            flow: &flow,
            free_stream: Vec3::cst(cond.speed_ratio * omega_r, 0.0, 0.0),
            induced: frames.shaft_z.scale(-(flow.mean * omega_r)),
            load_scale: 1.0 / (self.density * omega * omega * self.rotor.radius_m.powi(3)),
            gimbal: None,
            rotor_azimuth: layout.rotor_azimuth_index().map(|i| [q[i], v[i], acc[i]]),
        };
        if let Some(gimbal_spring) = self.rotor.hub.gimbal_in_series() {
            blade_inputs.gimbal = Some(blade::gimbal_tilt(self, &blade_inputs, gimbal_spring)?);
        }
        let mut hub = HubLoads {
            force: Vec3::<T>::zero(),
            moment: Vec3::<T>::zero(),
            aero_force: Vec3::<T>::zero(),
            aero_moment: Vec3::<T>::zero(),
        };
        let stations = self.rotor.stations.len();
        scratch
            .section_calls
            .resize(self.rotor.blades * stations, blade::SectionCalls::default());
        for blade in 0..self.rotor.blades {
            blade::add_blade_loads(
                self,
                &blade_inputs,
                blade,
                gen_force,
                &mut hub,
                &mut scratch.load_projections,
                &mut scratch.section_calls[blade * stations..(blade + 1) * stations],
            )?;
        }
        if let (Some(drive), Some(i)) = (&self.rotor.drive, layout.rotor_azimuth_index()) {
            // The rotor's azimuth `psi_s`: the blades' moment about the shaft (inertial and
            // aerodynamic, from their loads at the hub), the drive inertia, the shaft's or
            // governor's spring and damper, and the engine torque. The nacelle takes the drive
            // train's reaction: the blades' torque less the drive inertia's.
            let axis = frames.hub.orientation.col(2);
            let drive_inertia_torque = acc[i] * (drive.inertia_kg_m2 * omega * omega);
            gen_force[i] += hub.moment.dot(axis)
                - drive_inertia_torque
                - v[i] * (drive.damping_n_m_s_per_rad * omega)
                - q[i] * drive.stiffness_n_m_per_rad
                + controls.drive_torque_n_m;
            hub.moment = hub.moment - axis.scale(drive_inertia_torque);
        }
        pylon::add_pylon_loads(&self.pylon, &frames, &mut hub);
        if layout.wing.1 > 0 {
            wing::wing_forces(self, cond, q, v, acc, &frames, &hub, gen_force);
        }

        // --- second-order rows ---
        let rot = &self.rotor;
        let scale = 1.0 / (rot.flap_inertia * omega * omega);
        for i in 0..n2 {
            out[n2 + i] = -(gen_force[i] * scale);
        }
        // Blade rows: the inertial terms above already contain the blade's own inertia; no
        // extra mass term is needed.

        // --- rotor coefficients ---
        let rho = self.density;
        // In vacuum (zero density, `analysis::vacuum_modes`) there are no air loads and the
        // coefficients are zero, not 0 / 0.
        let force_ref = if rho > 0.0 {
            rho * PI * rot.radius_m.powi(2) * omega_r * omega_r
        } else {
            f64::INFINITY
        };
        let moment_ref = force_ref * rot.radius_m;
        let (shaft_x, shaft_y, shaft_z) = (frames.shaft_x, frames.shaft_y, frames.shaft_z);
        let outputs = RotorOutputs {
            thrust_coefficient: hub.aero_force.dot(shaft_z) / force_ref,
            h_force_coefficient: hub.aero_force.dot(shaft_x) / force_ref,
            y_force_coefficient: hub.aero_force.dot(shaft_y) / force_ref,
            torque_coefficient: hub.aero_moment.dot(shaft_z) / moment_ref,
            roll_moment_coefficient: hub.aero_moment.dot(shaft_x) / moment_ref,
            pitch_moment_coefficient: hub.aero_moment.dot(shaft_y) / moment_ref,
            inflow_mean: flow.mean,
        };

        inflow::inflow_rows(
            self,
            cond,
            xdot,
            &flow,
            outputs.thrust_coefficient,
            scratch,
            out,
        )?;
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
