//! The torque-limited trim: the thrust whose trimmed period-mean shaft torque meets a target,
//! by the secant method on trims (a propeller's torque grows with its thrust). A sweep's
//! level-flight schedule above its torque limit uses it (`sweep::input::thrust_schedule`), and any
//! command that trims one condition can.

use super::trim::{TrimCache, TrimSettings, TrimSolution, trim_with_cache};
use crate::model::system::{FlightCondition, Model};

/// Thrust coefficient of a thrust: `C_T = T / (rho pi R^2 (Omega R)^2)`.
#[must_use]
pub fn thrust_coefficient(thrust_n: f64, density: f64, radius_m: f64, omega_rad_s: f64) -> f64 {
    let tip = omega_rad_s * radius_m;
    thrust_n / (density * std::f64::consts::PI * radius_m * radius_m * tip * tip)
}

/// Torque coefficient of a torque: `C_Q = Q / (rho pi R^2 (Omega R)^2 R)`.
#[must_use]
pub fn torque_coefficient(torque_n_m: f64, density: f64, radius_m: f64, omega_rad_s: f64) -> f64 {
    thrust_coefficient(torque_n_m, density, radius_m, omega_rad_s) / radius_m
}

/// Failure of the torque iteration.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TorqueSolveError<E> {
    /// A trim inside the iteration failed.
    #[error("{0}")]
    Trim(E),
    /// The secant iteration did not reach the tolerance.
    #[error(
        "no thrust meets the torque target {target:.6e} (C_Q) after {iterations} trims: last C_T {thrust:.6e} gives C_Q {torque:.6e}"
    )]
    NotConverged {
        /// Target torque coefficient.
        target: f64,
        /// Last thrust coefficient tried.
        thrust: f64,
        /// Its torque coefficient.
        torque: f64,
        /// Trims done.
        iterations: usize,
    },
}

/// The thrust coefficient `C_T` whose trimmed torque coefficient is `target_cq`, by the secant
/// method from `first_guess` (relative tolerance `rel_tol` on the torque). `torque_of` trims at
/// a thrust and returns the period-mean torque coefficient (it may keep its last solution to
/// warm-start the next). At most `max_trims` trims.
pub fn solve_for_torque<E>(
    target_cq: f64,
    first_guess: f64,
    rel_tol: f64,
    max_trims: usize,
    mut torque_of: impl FnMut(f64) -> Result<f64, E>,
) -> Result<f64, TorqueSolveError<E>> {
    let tol = rel_tol * target_cq.abs().max(f64::MIN_POSITIVE);
    let mut t0 = first_guess;
    let mut q0 = torque_of(t0).map_err(TorqueSolveError::Trim)?;
    if (q0 - target_cq).abs() <= tol {
        return Ok(t0);
    }
    // Second point: the torque of a propeller grows with thrust; a 10% step (or a small
    // absolute one from zero) starts the secant.
    let mut t1 = if t0 == 0.0 { 1e-4 } else { 1.1 * t0 };
    let mut q1 = torque_of(t1).map_err(TorqueSolveError::Trim)?;
    let mut trims = 2;
    while (q1 - target_cq).abs() > tol {
        if trims >= max_trims || q1 == q0 {
            return Err(TorqueSolveError::NotConverged {
                target: target_cq,
                thrust: t1,
                torque: q1,
                iterations: trims,
            });
        }
        let t2 = t1 + (target_cq - q1) * (t1 - t0) / (q1 - q0);
        (t0, q0) = (t1, q1);
        t1 = t2;
        q1 = torque_of(t1).map_err(TorqueSolveError::Trim)?;
        trims += 1;
    }
    Ok(t1)
}

/// Period-mean shaft torque coefficient of a trim solution: the torque the shaft supplies,
/// positive when the rotor absorbs power. The residual's `torque_coefficient` is the
/// aerodynamic moment about the shaft axis along the rotation, negative for a propeller
/// (tested), so this is its negative.
#[must_use]
pub fn mean_torque_coefficient(sol: &TrimSolution) -> f64 {
    -sol.outputs
        .iter()
        .map(|o| o.torque_coefficient)
        .sum::<f64>()
        / sol.outputs.len() as f64
}

/// The trim at `cond` whose period-mean shaft torque is `torque_n_m` (N m), with its thrust
/// coefficient: [`solve_for_torque`] on trims (relative tolerance 1e-7, at most 12 trims),
/// started from the propeller estimate `T = 0.8 Q Omega / V` and warm-started from `warm`,
/// then from each trim of the search.
pub fn trim_at_torque(
    model: &Model,
    cond: &FlightCondition,
    torque_n_m: f64,
    settings: &TrimSettings,
    warm: Option<&TrimSolution>,
) -> Result<(f64, TrimSolution), String> {
    let (rho, radius, omega) = (model.density, model.rotor.radius_m, model.rotor.omega_rad_s);
    let tip_speed = omega * radius;
    let target_cq = torque_coefficient(torque_n_m, rho, radius, omega);
    let speed = (cond.speed_ratio * tip_speed).max(1.0);
    let guess = thrust_coefficient(0.8 * torque_n_m * omega / speed, rho, radius, omega);
    let mut last = warm.cloned();
    let mut cache = TrimCache::default();
    let ct = solve_for_torque(target_cq, guess, 1e-7, 12, |ct| {
        let sol = trim_with_cache(model, cond, ct, settings, last.as_ref(), &mut cache)
            .map_err(|e| e.to_string())?;
        let cq = mean_torque_coefficient(&sol);
        last = Some(sol);
        Ok::<f64, String>(cq)
    })
    .map_err(|e| format!("torque target {torque_n_m:.1} N m: {e}"))?;
    let sol = last.ok_or_else(|| "torque search made no trim".to_string())?;
    Ok((ct, sol))
}
