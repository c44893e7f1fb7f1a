//! The inflow parts of the residual: the induced flow the blades see, and the inflow rows.
//!
//! Peters-He inflow (paper eq. 19-27): the induced velocity at every blade station is
//! `lambda_w(r, psi_q) Omega R` against the shaft axis; the load projections `tau` come from
//! the section forces along the shaft axis per unit span over `rho Omega^2 R^3`; the inflow
//! rows are `M (a' - a'_model)` with `a'_model = M^-1 (tau / 2 - V L'^-1 a)` (paper eq. 25).

use super::frames::Frames;
use super::{ResidualScratch, UNIFORM_INFLOW_APPARENT_MASS};
use crate::model::inflow::{FlowConditions, FlowParams, InflowModel, PetersHe};
use crate::model::layout::StateLayout;
use crate::model::scalar::Real;
use crate::model::system::{FlightCondition, Model, ModelError};
use crate::stability::mbc::MbcHarmonic;

/// The Peters-He wake of one evaluation: the model, its states (a slice of `x`) and the flow
/// parameters found from them.
pub(super) struct DynamicWake<'a, T> {
    /// The model.
    pub model: &'a PetersHe,
    /// Its states.
    pub states: &'a [T],
    /// Mass flow, skew and mean induced inflow.
    pub flow: FlowParams<T>,
}

/// The induced flow of one evaluation.
pub(super) struct InducedFlow<'a, T> {
    /// The Peters-He wake, when the model has one (the induced velocity then varies over the
    /// disk).
    pub wake: Option<DynamicWake<'a, T>>,
    /// Mean induced inflow ratio (positive down through the disk).
    pub mean: T,
}

/// The induced flow from the inflow states of `x` (Peters-He also clears the load
/// projections the blades accumulate into).
///
/// Wake bending takes the shaft pitch and roll rates (pylon tilting plus wing-tip rotation,
/// the hub frame's angular velocity resolved in shaft axes, per rev) and the rates
/// `beta_1c'`, `beta_1s'` (paper eq. 27), with signs such that `q_h - beta_1c'` and
/// `p_h - beta_1s'` are the tip-path plane's rotation rates in space: `q_h` nose up (the
/// aft, `psi = 0` edge going down; the forward pylon tilt is nose down), `p_h` raising the
/// `psi = 270 deg` edge.
#[inline(always)]
pub(super) fn induced_flow<'a, T: Real>(
    model: &'a Model,
    cond: &FlightCondition,
    x: &'a [T],
    frames: &Frames<T>,
    scratch: &mut ResidualScratch<T>,
) -> Result<InducedFlow<'a, T>, ModelError> {
    let layout = &model.layout;
    let omega = model.rotor.omega_rad_s;
    // Every variant is named (no wildcard): a new inflow model must say here what its wake
    // and mean inflow are.
    let wake = match (&model.inflow, scratch.inflow.as_mut()) {
        (
            InflowModel::PetersHe {
                model: ph,
                wake_bending,
            },
            Some(inflow_scratch),
        ) => {
            let start = layout.inflow_index(0);
            let states = &x[start..start + ph.len()];
            // Paper eq. 27 needs q_h - beta_1c' and p_h - beta_1s' to be the tip-path
            // plane's rates in space. beta_1c > 0 raises the aft (psi = 0, shaft x) edge,
            // a rotation about -shaft_y, and beta_1s > 0 the psi = 90 deg (shaft y) edge,
            // a rotation about +shaft_x, so the disk's rates in space are -(q_h - beta_1c')
            // and -(p_h - beta_1s') in those senses with q_h = w . shaft_y (nose up: the
            // aft edge down) and p_h = -w . shaft_x, per rev.
            let shaft_rate = frames.hub.angular_velocity;
            let pitch_rate = shaft_rate.dot(frames.shaft_y) / omega;
            let roll_rate = -(shaft_rate.dot(frames.shaft_x) / omega);
            let rate_of = |harmonic: MbcHarmonic| {
                layout
                    .flap_index(harmonic)
                    .map_or(T::zero(), |i| x[layout.rate_index(i)])
            };
            let (mut tilt_rate_cos, mut tilt_rate_sin) =
                (rate_of(MbcHarmonic::Cos(1)), rate_of(MbcHarmonic::Sin(1)));
            if let Some(i) = layout.rotor_azimuth_index() {
                // On the drive train the multi-blade coordinates keep the nominal azimuths,
                // so the tip-path plane's tilt in space is theirs turned by the rotor's
                // azimuth `psi_s`: `B_c = b_c cos psi_s - b_s sin psi_s`,
                // `B_s = b_c sin psi_s + b_s cos psi_s`, whose psi-rates eq. 27 takes.
                let angle_of =
                    |harmonic: MbcHarmonic| layout.flap_index(harmonic).map_or(T::zero(), |k| x[k]);
                let (b_c, b_s) = (angle_of(MbcHarmonic::Cos(1)), angle_of(MbcHarmonic::Sin(1)));
                let (sin, cos) = x[i].sin_cos();
                let azimuth_rate = x[layout.rate_index(i)];
                let (rate_c, rate_s) = (tilt_rate_cos, tilt_rate_sin);
                tilt_rate_cos =
                    rate_c * cos - rate_s * sin - azimuth_rate * (b_c * sin + b_s * cos);
                tilt_rate_sin =
                    rate_c * sin + rate_s * cos + azimuth_rate * (b_c * cos - b_s * sin);
            }
            let conditions =
                FlowConditions::new(T::cst(cond.advance_ratio()), T::cst(cond.axial_ratio()))
                    .with_wake_bending(
                        *wake_bending,
                        pitch_rate,
                        roll_rate,
                        tilt_rate_cos,
                        tilt_rate_sin,
                    );
            let flow = ph.flow_from_states(states, &conditions, inflow_scratch)?;
            scratch.load_projections.fill(T::zero());
            Some(DynamicWake {
                model: ph,
                states,
                flow,
            })
        }
        // A scratch sized for another model has no Peters-He buffers (`Model::scratch_fits`
        // tells): no wake to evaluate.
        (InflowModel::PetersHe { .. }, None)
        | (InflowModel::Uniform | InflowModel::Momentum, _) => None,
    };
    let mean = match (&wake, &model.inflow) {
        (Some(w), _) => w.flow.mean_induced_inflow,
        (None, InflowModel::Momentum) => x[layout.inflow_index(0)],
        (None, InflowModel::Uniform | InflowModel::PetersHe { .. }) => T::cst(cond.uniform_inflow),
    };
    Ok(InducedFlow { wake, mean })
}

/// Writes the inflow rows of `out`: the momentum state's Pitt-Peters equation, or the
/// Peters-He rows `M (a' - a'_model)`.
#[inline(always)]
pub(super) fn inflow_rows<T: Real>(
    model: &Model,
    cond: &FlightCondition,
    xdot: &[T],
    flow: &InducedFlow<'_, T>,
    thrust_coefficient: T,
    scratch: &mut ResidualScratch<T>,
    out: &mut [T],
) -> Result<(), ModelError> {
    let layout: &StateLayout = &model.layout;
    let momentum_state = match model.inflow {
        InflowModel::Momentum => true,
        // Uniform inflow has no state; the Peters-He rows follow from the wake below.
        InflowModel::Uniform | InflowModel::PetersHe { .. } => false,
    };
    if momentum_state {
        let j = layout.inflow_index(0);
        let mu = cond.advance_ratio();
        let lam_total = flow.mean + cond.axial_ratio();
        let v_t = (lam_total * lam_total + mu * mu).sqrt();
        out[j] =
            xdot[j] * UNIFORM_INFLOW_APPARENT_MASS + v_t * flow.mean * 2.0 - thrust_coefficient;
    }
    if let Some(wake) = &flow.wake {
        let ph = wake.model;
        let start = layout.inflow_index(0);
        if let Some(inflow_scratch) = scratch.inflow.as_mut() {
            ph.state_derivative(
                wake.states,
                &scratch.load_projections,
                &wake.flow,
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
    Ok(())
}
