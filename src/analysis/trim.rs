//! Wind-tunnel trim (paper section 6.1) by Fourier collocation on the periodic orbit.
//!
//! Unknowns: the state at `N` equally spaced azimuths over one period of the multi-blade
//! system and the three pitch controls. Equations: the residual at every collocation point with
//! `x'` from the Fourier differentiation matrix, plus the trim targets: the period-mean thrust
//! coefficient equals its target and the period-mean first-harmonic flapping `beta_1c`,
//! `beta_1s` is zero. Newton's method with the exact (dual-number) Jacobian and a backtracking
//! line search, warm-started from a neighbouring solution. The time-domain auto-pilot of the
//! paper (eq. 31) is in [`crate::analysis::simulate`]; the two agree (tested).
//!
//! Matrices here are faer's [`Mat`], the crate's matrix type at module boundaries: the orbit
//! ([`TrimSolution::states`], one column per collocation azimuth, so that each state is a
//! contiguous slice for the residual), the differentiation matrix and the collocation Jacobian.

use super::linearize::{JacobianScratch, derivatives};
use crate::model::system::{Controls, FlightCondition, Model, ModelError, RotorOutputs};
use crate::stability::mbc::MbcHarmonic;
use faer::Mat;
use faer::linalg::solvers::Solve;
use std::f64::consts::PI;

/// Why a trim failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrimError {
    /// Newton did not reach the tolerance within the iteration cap.
    #[error(
        "trim did not converge: residual {residual_norm:.3e} after {iterations} iterations (tolerance {tolerance:.1e})"
    )]
    NotConverged {
        /// Final scaled residual norm (max norm).
        residual_norm: f64,
        /// Iterations taken.
        iterations: usize,
        /// Tolerance asked for.
        tolerance: f64,
    },
    /// The line search found no decrease of the residual.
    #[error(
        "trim stalled: no decrease of the residual {residual_norm:.3e} at iteration {iterations}"
    )]
    Stalled {
        /// Residual norm where it stalled.
        residual_norm: f64,
        /// Iteration.
        iterations: usize,
    },
    /// The model failed (non-finite loads).
    #[error("model evaluation failed during trim: {0}")]
    Model(#[from] ModelError),
    /// Momentum inflow had no solution.
    #[error(
        "momentum inflow did not converge for C_T = {thrust_coefficient}, mu = {mu}, mu_z = {mu_z}"
    )]
    Inflow {
        /// Thrust coefficient.
        thrust_coefficient: f64,
        /// Advance ratio.
        mu: f64,
        /// Axial ratio.
        mu_z: f64,
    },
}

/// Settings of the periodic trim solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrimSettings {
    /// Collocation points over one period (odd).
    pub points: usize,
    /// Newton iteration cap.
    pub max_iterations: usize,
    /// Tolerance on the max norm of the scaled residual.
    pub tolerance: f64,
}

impl TrimSettings {
    /// The settings of an aircraft file's `[trim]` table.
    #[must_use]
    pub fn from_model(model: &Model) -> Self {
        Self {
            points: model.spec.trim.collocation_points,
            max_iterations: model.spec.trim.max_iterations,
            tolerance: model.spec.trim.tolerance,
        }
    }
}

/// A trimmed periodic orbit.
#[derive(Clone, Debug, PartialEq)]
pub struct TrimSolution {
    /// Flight condition it was computed for, as the caller gave it.
    pub condition: FlightCondition,
    /// Momentum-theory uniform inflow ratio at the target thrust (positive down), solved by
    /// the trim: the `uniform` model's inflow and the start of the inflow states.
    pub uniform_inflow: f64,
    /// Trimmed controls (rad).
    pub controls: Controls<f64>,
    /// Period of the orbit in psi.
    pub period: f64,
    /// State at the collocation azimuths `psi_k = k period / N` (n x N: column `k` is the
    /// state at `psi_k`, [`Mat::col_as_slice`]).
    pub states: Mat<f64>,
    /// Rotor outputs at the collocation azimuths.
    pub outputs: Vec<RotorOutputs<f64>>,
    /// Newton (and chord) iterations used.
    pub iterations: usize,
    /// Jacobians assembled and factored (the expensive part of an iteration).
    pub jacobian_evaluations: usize,
    /// Final scaled residual norm.
    pub residual_norm: f64,
    /// Target thrust coefficient.
    pub target_thrust_coefficient: f64,
}

impl TrimSolution {
    /// The condition the orbit satisfies the residual at: [`Self::condition`] with the
    /// solved [`Self::uniform_inflow`]. Linearization and simulation about the orbit use it.
    #[must_use]
    pub fn residual_condition(&self) -> FlightCondition {
        self.condition.with_uniform_inflow(self.uniform_inflow)
    }
    /// Period-mean thrust coefficient.
    #[must_use]
    pub fn mean_thrust_coefficient(&self) -> f64 {
        self.outputs
            .iter()
            .map(|o| o.thrust_coefficient)
            .sum::<f64>()
            / self.outputs.len() as f64
    }
    /// Period-mean of state `i`.
    #[must_use]
    pub fn mean_state(&self, i: usize) -> f64 {
        collocation_mean(&self.states, i)
    }
    /// Period-mean inflow ratio.
    #[must_use]
    pub fn mean_inflow(&self) -> f64 {
        self.outputs.iter().map(|o| o.inflow_mean).sum::<f64>() / self.outputs.len() as f64
    }
    /// The state and its psi-derivative at any azimuth by trigonometric interpolation.
    #[must_use]
    pub fn state_at(&self, psi: f64) -> (Vec<f64>, Vec<f64>) {
        trig_interpolate(&self.states, self.period, psi)
    }
    /// The state at the first collocation azimuth `psi = 0` (None for an empty orbit).
    #[must_use]
    pub fn initial_state(&self) -> Option<&[f64]> {
        (self.states.ncols() > 0).then(|| self.states.col_as_slice(0))
    }
}

/// Mean over the collocation azimuths (the columns of `states`) of state `i`.
fn collocation_mean(states: &Mat<f64>, i: usize) -> f64 {
    (0..states.ncols()).map(|k| states[(i, k)]).sum::<f64>() / states.ncols() as f64
}

/// Fourier differentiation matrix for `n` (odd) equally spaced points over `period`: row `k`
/// gives `x'(psi_k)` from the samples.
#[must_use]
pub fn fourier_differentiation(n: usize, period: f64) -> Mat<f64> {
    Mat::from_fn(n, n, |k, j| {
        if k == j {
            return 0.0;
        }
        let diff = k as f64 - j as f64;
        let sign = if (k + j) % 2 == 0 { 1.0 } else { -1.0 };
        PI / period * sign / (PI * diff / n as f64).sin()
    })
}

/// `x'` at collocation point `k`: row `k` of the Fourier differentiation matrix `diff` applied
/// to the orbit `states` (one column per azimuth), written into `xdot`.
///
/// Zero entries of `diff` are skipped (they are its diagonal: [`fourier_differentiation`] of an
/// odd count has no other). For finite states this is bit-identical to adding their products:
/// `xdot` starts at +0, a round-to-nearest sum that starts at +0 is never -0, and adding a
/// signed zero to a value other than -0 leaves it unchanged. (The trim's states stay finite:
/// a Newton step with a non-finite entry is refused.)
fn collocation_rate(diff: &Mat<f64>, states: &Mat<f64>, k: usize, xdot: &mut [f64]) {
    xdot.fill(0.0);
    for j in 0..states.ncols() {
        let d = diff[(k, j)];
        if d != 0.0 {
            for (rate, &x) in xdot.iter_mut().zip(states.col_as_slice(j)) {
                *rate += d * x;
            }
        }
    }
}

/// Trigonometric interpolation of equally spaced periodic samples (odd count, one sample per
/// column of `samples`): value and derivative at `psi`.
#[must_use]
pub fn trig_interpolate(samples: &Mat<f64>, period: f64, psi: f64) -> (Vec<f64>, Vec<f64>) {
    let n = samples.ncols();
    let dim = samples.nrows();
    let w = 2.0 * PI / period;
    let mut value = vec![0.0; dim];
    let mut deriv = vec![0.0; dim];
    let harmonics = (n - 1) / 2;
    for j in 0..n {
        let sample = samples.col_as_slice(j);
        let t = psi - period * j as f64 / n as f64;
        // Dirichlet kernel: (1 + 2 sum cos(m w t)) / n, and its derivative.
        let mut kernel = 1.0;
        let mut dkernel = 0.0;
        for m in 1..=harmonics {
            let mf = m as f64;
            let (s, c) = (mf * w * t).sin_cos();
            kernel += 2.0 * c;
            dkernel -= 2.0 * mf * w * s;
        }
        kernel /= n as f64;
        dkernel /= n as f64;
        for i in 0..dim {
            value[i] += sample[i] * kernel;
            deriv[i] += sample[i] * dkernel;
        }
    }
    (value, deriv)
}

/// Momentum-theory uniform inflow `lambda_i = C_T / (2 sqrt(mu^2 + (mu_z + lambda_i)^2))`
/// ([`crate::model::inflow::momentum::momentum_inflow`]), as a trim error when it has no
/// solution.
pub fn momentum_inflow(thrust_coefficient: f64, mu: f64, mu_z: f64) -> Result<f64, TrimError> {
    crate::model::inflow::momentum::momentum_inflow(thrust_coefficient, mu, mu_z)
        .map(|s| s.induced_inflow)
        .map_err(|_| TrimError::Inflow {
            thrust_coefficient,
            mu,
            mu_z,
        })
}

/// Chord steps are kept while they shrink the residual by at least this factor.
const CHORD_CONTRACTION: f64 = 0.25;

/// Which trim targets apply: thrust always; first-harmonic flapping if the layout has it.
fn cyclic_indices(model: &Model) -> Option<(usize, usize)> {
    let c = model.layout.flap_index(MbcHarmonic::Cos(1))?;
    let s = model.layout.flap_index(MbcHarmonic::Sin(1))?;
    Some((c, s))
}

/// Trims the model at `cond` to `target_ct` (period-mean C_T) and zero mean first-harmonic
/// flapping. `warm` is a neighbouring solution (same model and settings) to start from.
pub fn trim(
    model: &Model,
    cond: &FlightCondition,
    target_ct: f64,
    settings: &TrimSettings,
    warm: Option<&TrimSolution>,
) -> Result<TrimSolution, TrimError> {
    trim_with_cache(
        model,
        cond,
        target_ct,
        settings,
        warm,
        &mut TrimCache::default(),
    )
}

/// What a worker keeps from one trim to the next along a grid line: the factored collocation
/// Jacobian of the last point (the chord iteration of a warm-started neighbour starts from it,
/// so a warm start usually needs no new Jacobian) and the dual-number buffers.
#[derive(Default)]
pub struct TrimCache {
    factor: Option<(usize, faer::linalg::solvers::PartialPivLu<f64>)>,
    scratch: JacobianScratch,
}

/// [`trim`] with a per-worker [`TrimCache`]. With a warm start, the cached Jacobian (if it has
/// the right size) is used for chord steps and refreshed only when they stop contracting; the
/// converged solution is the same to the trim tolerance.
pub fn trim_with_cache(
    model: &Model,
    cond: &FlightCondition,
    target_ct: f64,
    settings: &TrimSettings,
    warm: Option<&TrimSolution>,
    cache: &mut TrimCache,
) -> Result<TrimSolution, TrimError> {
    let n = model.n_states();
    let n_pts = settings.points;
    let period = model.period();
    let mu = cond.advance_ratio();
    let mu_z = cond.axial_ratio();
    let lam_i = momentum_inflow(target_ct, mu, mu_z)?;
    let input_condition = *cond;
    // The residual of the orbit sees the solved uniform inflow (returned, not written back).
    let cond = cond.with_uniform_inflow(lam_i);
    let cyclic = cyclic_indices(model);
    let n_controls = if cyclic.is_some() { 3 } else { 1 };
    // With the rotor-speed degree of freedom: the engine torque is one more unknown, and the
    // period mean of the rotor's azimuth perturbation is zero (the shaft's wind-up under the
    // mean torque is not a state: `psi_s` is measured from it).
    let drive = model.drive_torque_row();
    let n_unknowns = n * n_pts + n_controls + usize::from(drive.is_some());
    let psi: Vec<f64> = (0..n_pts)
        .map(|k| period * k as f64 / n_pts as f64)
        .collect();
    let diff = fourier_differentiation(n_pts, period);
    let sigma = model.spec.solidity();

    // Initial guess.
    let mut states = Mat::<f64>::zeros(n, n_pts);
    let mut controls;
    match warm {
        Some(w) if w.states.ncols() == n_pts && w.states.nrows() == n => {
            states.clone_from(&w.states);
            controls = w.controls;
        }
        _ => {
            let a = model.rotor.lift_slope;
            let lam_total = lam_i + mu_z;
            let station = model.rotor.collective_station;
            controls = Controls {
                collective: (lam_total / station).atan()
                    + 6.0 * target_ct / (sigma * a) / (1.0 + 1.5 * mu * mu),
                cyclic_cos: 0.0,
                cyclic_sin: 0.0,
                drive_torque_n_m: 0.0,
            };
            for k in 0..n_pts {
                model.set_momentum_inflow_states(
                    &cond,
                    target_ct,
                    lam_i,
                    states.col_as_slice_mut(k),
                )?;
            }
        }
    }

    let scratch = &mut cache.scratch;
    let mut residual = vec![0.0; n_unknowns];
    let mut residual_scratch = model.residual_scratch::<f64>();
    let mut eval = |states: &Mat<f64>,
                    controls: &Controls<f64>,
                    residual: &mut [f64]|
     -> Result<Vec<RotorOutputs<f64>>, ModelError> {
        let mut outputs = Vec::with_capacity(n_pts);
        let mut xdot = vec![0.0; n];
        for k in 0..n_pts {
            collocation_rate(&diff, states, k, &mut xdot);
            let o = model.residual_with(
                &cond,
                controls,
                psi[k],
                states.col_as_slice(k),
                &xdot,
                &mut residual[k * n..(k + 1) * n],
                &mut residual_scratch,
            )?;
            outputs.push(o);
        }
        let base = n * n_pts;
        let mean_ct = outputs.iter().map(|o| o.thrust_coefficient).sum::<f64>() / n_pts as f64;
        residual[base] = (mean_ct - target_ct) / sigma;
        if let Some((ic, is)) = cyclic {
            residual[base + 1] = collocation_mean(states, ic);
            residual[base + 2] = collocation_mean(states, is);
        }
        if let Some(row) = drive {
            residual[base + n_controls] = collocation_mean(states, row.coordinate);
        }
        Ok(outputs)
    };
    let norm = |r: &[f64]| r.iter().fold(0.0_f64, |m, v| m.max(v.abs()));

    let mut outputs = eval(&states, &controls, &mut residual)?;
    let mut res_norm = norm(&residual);
    let base = n * n_pts;
    // The exact Jacobian of the collocation equations at the current iterate.
    let assemble = |states: &Mat<f64>,
                    controls: &Controls<f64>,
                    scratch: &mut JacobianScratch|
     -> Result<Mat<f64>, ModelError> {
        let mut jac = Mat::<f64>::zeros(n_unknowns, n_unknowns);
        let base = n * n_pts;
        let mut xdot = vec![0.0; n];
        for k in 0..n_pts {
            collocation_rate(&diff, states, k, &mut xdot);
            let pj = derivatives(
                model,
                &cond,
                controls,
                psi[k],
                states.col_as_slice(k),
                &xdot,
                true,
                scratch,
            )?;
            for j in 0..n_pts {
                let drow = diff[(k, j)];
                for c in 0..n {
                    for r in 0..n {
                        let mut v = pj.d_rate[(r, c)] * drow;
                        if j == k {
                            v += pj.d_state[(r, c)];
                        }
                        if v != 0.0 {
                            jac[(k * n + r, j * n + c)] = v;
                        }
                    }
                    // Thrust target row.
                    let mut t = pj.thrust_d_rate[c] * drow;
                    if j == k {
                        t += pj.thrust_d_state[c];
                    }
                    jac[(base, j * n + c)] += t / (sigma * n_pts as f64);
                }
            }
            for u in 0..n_controls {
                for r in 0..n {
                    jac[(k * n + r, base + u)] = pj.d_controls[(r, u)];
                }
                jac[(base, base + u)] += pj.thrust_d_controls[u] / (sigma * n_pts as f64);
            }
            if let Some((ic, is)) = cyclic {
                jac[(base + 1, k * n + ic)] = 1.0 / n_pts as f64;
                jac[(base + 2, k * n + is)] = 1.0 / n_pts as f64;
            }
            if let Some(row) = drive {
                // The engine torque enters only its row, linearly (`Model::drive_torque_row`).
                jac[(k * n + row.residual_row, base + n_controls)] = row.coefficient;
                jac[(base + n_controls, k * n + row.coordinate)] = 1.0 / n_pts as f64;
            }
        }
        Ok(jac)
    };
    // Chord-Newton: the factored Jacobian is kept while full steps contract the residual by at
    // least `CHORD_CONTRACTION`; otherwise it is refreshed at the current iterate, and a fresh
    // Jacobian's step is safeguarded by a backtracking line search. A warm start close to the
    // solution then needs one Jacobian and a few cheap residual evaluations.
    let mut iterations = 0;
    let mut jacobian_evaluations = 0;
    let cached = cache.factor.take();
    let mut lu: Option<faer::linalg::solvers::PartialPivLu<f64>> = match cached {
        Some((size, f)) if warm.is_some() && size == n_unknowns => Some(f),
        _ => None,
    };
    let mut trial_res = vec![0.0; n_unknowns];
    while res_norm > settings.tolerance {
        if iterations >= settings.max_iterations {
            return Err(TrimError::NotConverged {
                residual_norm: res_norm,
                iterations,
                tolerance: settings.tolerance,
            });
        }
        iterations += 1;
        let fresh = lu.is_none();
        let factor = if let Some(f) = lu.take() {
            f
        } else {
            jacobian_evaluations += 1;
            assemble(&states, &controls, scratch)?.partial_piv_lu()
        };
        let mut step = Mat::<f64>::zeros(n_unknowns, 1);
        for i in 0..n_unknowns {
            step[(i, 0)] = -residual[i];
        }
        factor.solve_in_place(&mut step);
        if (0..n_unknowns).any(|i| !step[(i, 0)].is_finite()) {
            return Err(TrimError::Stalled {
                residual_norm: res_norm,
                iterations,
            });
        }
        let apply = |alpha: f64| {
            let mut trial_states = states.clone();
            for k in 0..n_pts {
                let s = trial_states.col_as_slice_mut(k);
                for i in 0..n {
                    s[i] += alpha * step[(k * n + i, 0)];
                }
            }
            let mut trial_controls = controls;
            trial_controls.collective += alpha * step[(base, 0)];
            if n_controls == 3 {
                trial_controls.cyclic_cos += alpha * step[(base + 1, 0)];
                trial_controls.cyclic_sin += alpha * step[(base + 2, 0)];
            }
            if drive.is_some() {
                trial_controls.drive_torque_n_m += alpha * step[(base + n_controls, 0)];
            }
            (trial_states, trial_controls)
        };
        if !fresh {
            // Chord step with the kept factorization: accept only a clear contraction.
            let (trial_states, trial_controls) = apply(1.0);
            if let Ok(o) = eval(&trial_states, &trial_controls, &mut trial_res) {
                let r = norm(&trial_res);
                if r <= CHORD_CONTRACTION * res_norm || r <= settings.tolerance {
                    states = trial_states;
                    controls = trial_controls;
                    outputs = o;
                    residual.clone_from(&trial_res);
                    res_norm = r;
                    lu = Some(factor);
                    continue;
                }
            }
            // Not contracting: refresh the Jacobian at the current iterate.
            continue;
        }
        // Backtracking line search on the max norm.
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..12 {
            let (trial_states, trial_controls) = apply(alpha);
            if let Ok(o) = eval(&trial_states, &trial_controls, &mut trial_res) {
                let r = norm(&trial_res);
                if r < res_norm * (1.0 - 1e-4 * alpha) || r <= settings.tolerance {
                    let contracted = r <= CHORD_CONTRACTION * res_norm;
                    states = trial_states;
                    controls = trial_controls;
                    outputs = o;
                    residual.clone_from(&trial_res);
                    res_norm = r;
                    accepted = true;
                    // Keep the factorization only where a full step contracted well.
                    if alpha == 1.0 && contracted {
                        lu = Some(factor);
                    }
                    break;
                }
            }
            alpha *= 0.5;
        }
        if !accepted {
            return Err(TrimError::Stalled {
                residual_norm: res_norm,
                iterations,
            });
        }
    }
    cache.factor = lu.map(|f| (n_unknowns, f));
    Ok(TrimSolution {
        condition: input_condition,
        uniform_inflow: lam_i,
        controls,
        period,
        states,
        outputs,
        iterations,
        jacobian_evaluations,
        residual_norm: res_norm,
        target_thrust_coefficient: target_ct,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The differentiation matrix is exact for trigonometric polynomials it can represent.
    #[test]
    fn fourier_differentiation_is_exact_for_resolved_harmonics() {
        let (n, period) = (9, 2.0 * PI / 3.0);
        let d = fourier_differentiation(n, period);
        let w = 2.0 * PI / period;
        for m in 1..=4 {
            let mf = m as f64;
            let x: Vec<f64> = (0..n)
                .map(|k| (mf * w * period * k as f64 / n as f64 + 0.3).sin())
                .collect();
            for k in 0..n {
                let dx: f64 = (0..n).map(|j| d[(k, j)] * x[j]).sum();
                let exact = mf * w * (mf * w * period * k as f64 / n as f64 + 0.3).cos();
                assert!(
                    (dx - exact).abs() < 1e-12 * mf * w,
                    "m={m} k={k}: {dx} vs {exact}"
                );
            }
            let samples = Mat::from_fn(1, n, |_, j| x[j]);
            let (v, dv) = trig_interpolate(&samples, period, 0.123);
            assert!((v[0] - (mf * w * 0.123 + 0.3).sin()).abs() < 1e-12);
            assert!((dv[0] - mf * w * (mf * w * 0.123 + 0.3).cos()).abs() < 1e-11 * mf * w);
        }
    }
}
