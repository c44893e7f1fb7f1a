//! Time simulation of the full nonlinear model with the paper's auto-pilot trim law (eq. 31-32).
//!
//! The residual is linear in `x'`: `G(x, x') = E(x) x' + g(x)`, so `x' = -E^-1 g` with `E`
//! from dual-number derivatives. The controls follow eq. 31,
//! `tau theta'' + theta' = K B (targets - current)`, integrated with the state by classical
//! RK4 in azimuth. With a prescribed tilt schedule this gives the conversion time histories
//! (paper Fig. 4-10).

use crate::analysis::linearize::{JacobianScratch, rate_jacobian};
use crate::analysis::trim::TrimError;
use crate::analysis::trim::momentum_inflow;
use crate::model::system::{Controls, FlightCondition, Model, ModelError, ResidualScratch};
use crate::stability::mbc::MbcHarmonic;
use faer::Mat;
use faer::linalg::solvers::Solve;

/// Gains of the auto-pilot (paper eq. 31), in seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AutopilotGains {
    /// Time constant of the collective loop tau_0 (s).
    pub collective_time_constant_s: f64,
    /// Time constant of the cyclic loops tau_1 (s).
    pub cyclic_time_constant_s: f64,
    /// Gain of the collective loop K_0 (1/s).
    pub collective_gain_per_s: f64,
    /// Gain of the cyclic loops K_1 (1/s).
    pub cyclic_gain_per_s: f64,
}

impl Default for AutopilotGains {
    fn default() -> Self {
        Self {
            collective_time_constant_s: 0.05,
            cyclic_time_constant_s: 0.05,
            collective_gain_per_s: 2.0,
            cyclic_gain_per_s: 2.0,
        }
    }
}

/// A pylon tilt schedule alpha_p(t).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TiltSchedule {
    /// Tilt before the conversion starts (deg).
    pub start_deg: f64,
    /// Tilt after it ends (deg).
    pub end_deg: f64,
    /// Time the conversion starts (s).
    pub start_time_s: f64,
    /// Tilt rate during the conversion (deg/s, positive).
    pub rate_deg_s: f64,
}

impl TiltSchedule {
    /// The paper's schedule: hold 2 s in helicopter mode, 18 deg/s to 90 deg (at 7 s).
    #[must_use]
    pub fn paper() -> Self {
        Self {
            start_deg: 0.0,
            end_deg: 90.0,
            start_time_s: 2.0,
            rate_deg_s: 18.0,
        }
    }
    /// A constant tilt.
    #[must_use]
    pub fn constant(tilt_deg: f64) -> Self {
        Self {
            start_deg: tilt_deg,
            end_deg: tilt_deg,
            start_time_s: 0.0,
            rate_deg_s: 1.0,
        }
    }
    /// Time the conversion ends (s).
    #[must_use]
    pub fn end_time_s(&self) -> f64 {
        self.start_time_s + (self.end_deg - self.start_deg).abs() / self.rate_deg_s
    }
    /// Tilt (rad), rate (rad/s) and acceleration at time `t` (s).
    #[must_use]
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        let sign = if self.end_deg >= self.start_deg {
            1.0
        } else {
            -1.0
        };
        if t <= self.start_time_s {
            (self.start_deg.to_radians(), 0.0, 0.0)
        } else if t >= self.end_time_s() {
            (self.end_deg.to_radians(), 0.0, 0.0)
        } else {
            let deg = self.start_deg + sign * self.rate_deg_s * (t - self.start_time_s);
            (deg.to_radians(), (sign * self.rate_deg_s).to_radians(), 0.0)
        }
    }
}

/// Settings of a time simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimulationSettings {
    /// Flight speed ratio V / (Omega R).
    pub speed_ratio: f64,
    /// Tilt schedule.
    pub schedule: TiltSchedule,
    /// Target thrust coefficient.
    pub target_thrust_coefficient: f64,
    /// Auto-pilot gains.
    pub gains: AutopilotGains,
    /// RK4 steps per rotor revolution.
    pub steps_per_rev: usize,
    /// Duration (s).
    pub duration_s: f64,
    /// Record every this many steps.
    pub record_every: usize,
}

/// One recorded instant.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Sample {
    /// Time (s).
    pub time_s: f64,
    /// Pylon tilt (deg).
    pub tilt_deg: f64,
    /// Collective (deg).
    pub collective_deg: f64,
    /// Cosine (lateral) cyclic theta_1c (deg).
    pub cyclic_cos_deg: f64,
    /// Sine (longitudinal) cyclic theta_1s (deg).
    pub cyclic_sin_deg: f64,
    /// Thrust coefficient.
    pub thrust_coefficient: f64,
    /// Flap coning beta_0 (deg), or 0 without flap.
    pub coning_deg: f64,
    /// beta_1c (deg).
    pub flap_cos_deg: f64,
    /// beta_1s (deg).
    pub flap_sin_deg: f64,
    /// Mean inflow ratio.
    pub inflow_mean: f64,
}

/// Errors of a simulation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    /// The model failed.
    #[error("model evaluation failed at t = {time_s:.3} s: {source}")]
    Model {
        /// Time.
        time_s: f64,
        /// Cause.
        source: ModelError,
    },
    /// Inflow initialisation failed.
    #[error(transparent)]
    Inflow(#[from] TrimError),
    /// The state diverged.
    #[error("the simulation diverged at t = {time_s:.3} s")]
    Diverged {
        /// Time.
        time_s: f64,
    },
}

/// The right-hand side `x' = f(x)` of the nonlinear model (derivatives in psi), with reusable
/// buffers.
///
/// `E = dG/dx'` is [`crate::analysis::linearize::rate_jacobian`], the exact Jacobian of the
/// linearization (one implementation of the dual-number seeding), at `x' = 0` (the residual is
/// linear in `x'`).
pub struct Dynamics<'a> {
    model: &'a Model,
    e: Mat<f64>,
    rhs: Mat<f64>,
    g: Vec<f64>,
    zero: Vec<f64>,
    scratch: ResidualScratch<f64>,
    jacobian: JacobianScratch,
}

impl<'a> Dynamics<'a> {
    /// Buffers for `model`.
    #[must_use]
    pub fn new(model: &'a Model) -> Self {
        let n = model.n_states();
        Self {
            model,
            e: Mat::zeros(n, n),
            rhs: Mat::zeros(n, 1),
            g: vec![0.0; n],
            zero: vec![0.0; n],
            scratch: model.residual_scratch(),
            jacobian: JacobianScratch::default(),
        }
    }

    /// `E = dG/dx'` at `x` (into `self.e`).
    fn rate_jacobian(
        &mut self,
        cond: &FlightCondition,
        controls: &Controls<f64>,
        psi: f64,
        x: &[f64],
    ) -> Result<(), ModelError> {
        rate_jacobian(
            self.model,
            cond,
            controls,
            psi,
            x,
            &self.zero,
            &mut self.jacobian,
            &mut self.e,
        )
    }

    /// `E = dG/dx'` by one single-direction dual evaluation per state (the independent
    /// reference for the multi-direction seeding of [`Self::rate`]).
    #[doc(hidden)]
    pub fn full_rate_jacobian(
        &mut self,
        cond: &FlightCondition,
        controls: &Controls<f64>,
        psi: f64,
        x: &[f64],
    ) -> Result<Mat<f64>, ModelError> {
        use crate::model::multidual::Dual;
        let n = x.len();
        let u = controls.lift::<Dual>();
        let xs: Vec<Dual> = x.iter().map(|&xi| Dual::new(xi, 0.0)).collect();
        let mut xd = vec![Dual::default(); n];
        let mut out = vec![Dual::default(); n];
        let mut scratch = self.model.residual_scratch::<Dual>();
        let mut e = Mat::zeros(n, n);
        for j in 0..n {
            for (i, v) in xd.iter_mut().enumerate() {
                *v = Dual::new(0.0, if i == j { 1.0 } else { 0.0 });
            }
            self.model
                .residual_with(cond, &u, psi, &xs, &xd, &mut out, &mut scratch)?;
            for i in 0..n {
                e[(i, j)] = out[i].derivative();
            }
        }
        Ok(e)
    }

    /// `E = dG/dx'` as [`Self::rate`] assembles it.
    #[doc(hidden)]
    pub fn compressed_rate_jacobian(
        &mut self,
        cond: &FlightCondition,
        controls: &Controls<f64>,
        psi: f64,
        x: &[f64],
    ) -> Result<Mat<f64>, ModelError> {
        self.rate_jacobian(cond, controls, psi, x)?;
        Ok(self.e.clone())
    }

    /// Writes `x'` into `rate`, returns the thrust coefficient and the mean inflow.
    pub fn rate(
        &mut self,
        cond: &FlightCondition,
        controls: &Controls<f64>,
        psi: f64,
        x: &[f64],
        rate: &mut [f64],
    ) -> Result<(f64, f64), ModelError> {
        let n = x.len();
        let o = self.model.residual_with(
            cond,
            controls,
            psi,
            x,
            &self.zero,
            &mut self.g,
            &mut self.scratch,
        )?;
        self.rate_jacobian(cond, controls, psi, x)?;
        for (i, g) in self.g.iter().enumerate() {
            self.rhs[(i, 0)] = -g;
        }
        self.e.partial_piv_lu().solve_in_place(&mut self.rhs);
        for (i, r) in rate.iter_mut().enumerate().take(n) {
            *r = self.rhs[(i, 0)];
        }
        Ok((o.thrust_coefficient, o.inflow_mean))
    }
}

/// One recorded instant of a free response: azimuth and full state.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSample {
    /// Azimuth psi (rad) from the start of the response.
    pub psi: f64,
    /// The state `x = [q, q', lambda]` at `psi`.
    pub state: Vec<f64>,
}

/// Integrates the nonlinear model with the controls held fixed (auto-pilot off) at a steady
/// flight condition `cond` (with the trim's uniform inflow, [`crate::analysis::trim::TrimSolution::residual_condition`]), from `initial_state` at
/// azimuth `psi_start`, by classical RK4 in azimuth with `steps_per_rev` steps per revolution,
/// for `steps` steps. Records the state every `record_every` steps (and the first and last).
/// This is the free response about a trim orbit used to check the linearization: a small
/// disturbance of the orbit grows or decays at the rate of the least damped Floquet mode.
pub fn simulate_fixed_controls(
    model: &Model,
    cond: &FlightCondition,
    controls: &Controls<f64>,
    initial_state: &[f64],
    psi_start: f64,
    steps_per_rev: usize,
    steps: usize,
    record_every: usize,
) -> Result<Vec<StateSample>, SimulationError> {
    let n = model.n_states();
    if initial_state.len() != n {
        return Err(SimulationError::Model {
            time_s: 0.0,
            source: ModelError::Dimension {
                expected: n,
                got: initial_state.len(),
            },
        });
    }
    let omega = model.rotor.omega_rad_s;
    let h = 2.0 * std::f64::consts::PI / steps_per_rev.max(1) as f64;
    let mut dyn_rhs = Dynamics::new(model);
    let mut y = initial_state.to_vec();
    let mut k1 = vec![0.0; n];
    let mut k2 = vec![0.0; n];
    let mut k3 = vec![0.0; n];
    let mut k4 = vec![0.0; n];
    let mut tmp = vec![0.0; n];
    let mut history = vec![StateSample {
        psi: 0.0,
        state: y.clone(),
    }];
    let fail = |step: usize, source: ModelError| SimulationError::Model {
        time_s: step as f64 * h / omega,
        source,
    };
    for step in 0..steps {
        let psi = psi_start + step as f64 * h;
        dyn_rhs
            .rate(cond, controls, psi, &y, &mut k1)
            .map_err(|e| fail(step, e))?;
        for i in 0..n {
            tmp[i] = y[i] + 0.5 * h * k1[i];
        }
        dyn_rhs
            .rate(cond, controls, psi + 0.5 * h, &tmp, &mut k2)
            .map_err(|e| fail(step, e))?;
        for i in 0..n {
            tmp[i] = y[i] + 0.5 * h * k2[i];
        }
        dyn_rhs
            .rate(cond, controls, psi + 0.5 * h, &tmp, &mut k3)
            .map_err(|e| fail(step, e))?;
        for i in 0..n {
            tmp[i] = y[i] + h * k3[i];
        }
        dyn_rhs
            .rate(cond, controls, psi + h, &tmp, &mut k4)
            .map_err(|e| fail(step, e))?;
        for i in 0..n {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        if y.iter().any(|v| !v.is_finite() || v.abs() > 1e6) {
            return Err(SimulationError::Diverged {
                time_s: (step + 1) as f64 * h / omega,
            });
        }
        if (step + 1) % record_every.max(1) == 0 || step + 1 == steps {
            history.push(StateSample {
                psi: (step + 1) as f64 * h,
                state: y.clone(),
            });
        }
    }
    Ok(history)
}

/// Integrates the model with the auto-pilot from rest (zero state, momentum inflow, controls
/// from a blade-element estimate) and returns the recorded history.
pub fn simulate(
    model: &Model,
    settings: &SimulationSettings,
) -> Result<Vec<Sample>, SimulationError> {
    simulate_from(model, settings, None)
}

/// [`simulate`] from a given start: the state `x` at `t = 0`, `psi = 0` and the controls (e.g.
/// a trimmed orbit's first collocation point, so the conversion starts in trim instead of from
/// rest); `None` starts from rest.
pub fn simulate_from(
    model: &Model,
    settings: &SimulationSettings,
    start: Option<(&[f64], Controls<f64>)>,
) -> Result<Vec<Sample>, SimulationError> {
    let n = model.n_states();
    let omega = model.rotor.omega_rad_s;
    let h = 2.0 * std::f64::consts::PI / settings.steps_per_rev as f64;
    let dt = h / omega;
    let steps = (settings.duration_s / dt).ceil() as usize;
    let sigma = model.spec.solidity();
    let a = model.rotor.lift_slope;
    let gamma = model.rotor.lock_number;
    let nu2 = 1.0 + model.rotor.flap_spring / (model.rotor.flap_inertia * omega * omega);
    let coupling = 8.0 * (nu2 - 1.0) / gamma;
    let flap_c = model.layout.flap_index(MbcHarmonic::Cos(1));
    let flap_s = model.layout.flap_index(MbcHarmonic::Sin(1));
    let flap_0 = model.layout.flap_index(MbcHarmonic::Collective);
    let target = settings.target_thrust_coefficient;
    let g = settings.gains;

    let cond_at = |t: f64, lam: f64| {
        let (tilt, rate, acc) = settings.schedule.at(t);
        FlightCondition {
            tilt_rad: tilt,
            tilt_rate_rad_s: rate,
            tilt_accel_rad_s2: acc,
            speed_ratio: settings.speed_ratio,
            uniform_inflow: lam,
        }
    };
    let uniform_at = |t: f64| -> Result<f64, TrimError> {
        let c = cond_at(t, 0.0);
        momentum_inflow(target, c.advance_ratio(), c.axial_ratio())
    };
    // Full state: x, then controls (3), then control rates (3) per second.
    let mut y = vec![0.0; n + 6];
    let lam0 = uniform_at(0.0)?;
    let c0 = cond_at(0.0, lam0);
    model
        .set_momentum_inflow_states(&c0, target, lam0, &mut y[..n])
        .map_err(|source| SimulationError::Model {
            time_s: 0.0,
            source,
        })?;
    y[n] = ((lam0 + c0.axial_ratio()) / model.rotor.collective_station).atan()
        + 6.0 * target / (sigma * a);
    if let Some((x0, controls)) = start {
        if x0.len() != n {
            return Err(SimulationError::Model {
                time_s: 0.0,
                source: ModelError::Dimension {
                    expected: n,
                    got: x0.len(),
                },
            });
        }
        y[..n].copy_from_slice(x0);
        y[n] = controls.collective;
        y[n + 1] = controls.cyclic_cos;
        y[n + 2] = controls.cyclic_sin;
    }
    // A drive train's engine torque stays at the starting controls' (zero without them).
    let drive_torque_n_m = start.map_or(0.0, |(_, controls)| controls.drive_torque_n_m);
    let mut dyn_rhs = Dynamics::new(model);
    let mut history = Vec::new();
    let rhs = |t: f64,
               psi: f64,
               y: &[f64],
               dy: &mut [f64],
               dyn_rhs: &mut Dynamics|
     -> Result<(f64, f64), SimulationError> {
        let lam = uniform_at(t)?;
        let cond = cond_at(t, lam);
        let controls = Controls {
            collective: y[n],
            cyclic_cos: y[n + 1],
            cyclic_sin: y[n + 2],
            drive_torque_n_m,
        };
        let (ct, lam_mean) = dyn_rhs
            .rate(&cond, &controls, psi, &y[..n], &mut dy[..n])
            .map_err(|source| SimulationError::Model { time_s: t, source })?;
        let beta_c = flap_c.map_or(0.0, |i| y[i]);
        let beta_s = flap_s.map_or(0.0, |i| y[i]);
        // Paper eq. 31 (per second), converted to d/dpsi by 1/Omega.
        let e_ct = (target - ct) / sigma;
        let e_s = -beta_s;
        let e_c = -beta_c;
        let drive = [
            g.collective_gain_per_s * (6.0 / a) * e_ct,
            g.cyclic_gain_per_s * (coupling * e_s - e_c),
            g.cyclic_gain_per_s * (e_s + coupling * e_c),
        ];
        // Order of our controls: collective, cyclic_cos (theta_c), cyclic_sin (theta_s).
        let drives = [drive[0], drive[2], drive[1]];
        let taus = [
            g.collective_time_constant_s,
            g.cyclic_time_constant_s,
            g.cyclic_time_constant_s,
        ];
        for k in 0..3 {
            let rate = y[n + 3 + k];
            dy[n + k] = rate / omega;
            dy[n + 3 + k] = (drives[k] - rate) / taus[k] / omega;
        }
        Ok((ct, lam_mean))
    };
    let mut k1 = vec![0.0; n + 6];
    let mut k2 = vec![0.0; n + 6];
    let mut k3 = vec![0.0; n + 6];
    let mut k4 = vec![0.0; n + 6];
    let mut tmp = vec![0.0; n + 6];
    for step in 0..=steps {
        let t = step as f64 * dt;
        let psi = step as f64 * h;
        let (ct, lam_mean) = rhs(t, psi, &y, &mut k1, &mut dyn_rhs)?;
        if step % settings.record_every.max(1) == 0 || step == steps {
            history.push(Sample {
                time_s: t,
                tilt_deg: settings.schedule.at(t).0.to_degrees(),
                collective_deg: y[n].to_degrees(),
                cyclic_cos_deg: y[n + 1].to_degrees(),
                cyclic_sin_deg: y[n + 2].to_degrees(),
                thrust_coefficient: ct,
                coning_deg: flap_0.map_or(0.0, |i| y[i].to_degrees()),
                flap_cos_deg: flap_c.map_or(0.0, |i| y[i].to_degrees()),
                flap_sin_deg: flap_s.map_or(0.0, |i| y[i].to_degrees()),
                inflow_mean: lam_mean,
            });
        }
        if step == steps {
            break;
        }
        for i in 0..n + 6 {
            tmp[i] = y[i] + 0.5 * h * k1[i];
        }
        rhs(t + 0.5 * dt, psi + 0.5 * h, &tmp, &mut k2, &mut dyn_rhs)?;
        for i in 0..n + 6 {
            tmp[i] = y[i] + 0.5 * h * k2[i];
        }
        rhs(t + 0.5 * dt, psi + 0.5 * h, &tmp, &mut k3, &mut dyn_rhs)?;
        for i in 0..n + 6 {
            tmp[i] = y[i] + h * k3[i];
        }
        rhs(t + dt, psi + h, &tmp, &mut k4, &mut dyn_rhs)?;
        for i in 0..n + 6 {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        if y.iter().any(|v| !v.is_finite() || v.abs() > 1e6) {
            return Err(SimulationError::Diverged { time_s: t });
        }
    }
    Ok(history)
}
