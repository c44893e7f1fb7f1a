//! Uniform momentum inflow (Glauert): the steady solution, its quasi-steady residual and the
//! first-order dynamic (Pitt-Peters one-state) form.
//!
//! The induced inflow `lambda_i` of a rotor with thrust coefficient `C_T` satisfies
//!
//! ```text
//! lambda_i = C_T / (2 V_T),   V_T = sqrt(mu^2 + (mu_z + lambda_i)^2)
//! ```
//!
//! (Glauert's formula; in axial flow it is the actuator-disk momentum balance). It is solved
//! for `lambda_i` by a Newton iteration safeguarded by bisection inside a bracket that contains
//! exactly one root, with an iteration cap.
//!
//! **Where momentum theory holds.** For `C_T > 0`:
//! - hover and climb (`mu_z >= 0`): the normal working state, a unique root with
//!   `mu_z + lambda_i > 0`;
//! - descent (`mu_z < 0`), if a root exists with the flow up through the disk everywhere,
//!   `mu_z + 2 lambda_i <= 0` (the far wake moves up as well): the windmill-brake state. This
//!   is the axial `|mu_z| >= 2 sqrt(C_T / 2)` region, and in forward flight the fast descents
//!   where the in-plane flow carries the wake away;
//! - otherwise, in descent, the normal-working-state root is used when the in-plane flow
//!   sweeps the wake clear of the disk, `mu >= lambda_h = sqrt(C_T / 2)`;
//! - the remaining descents (`mu < lambda_h`, the wake not convected away, inflow and free
//!   stream opposed) are the vortex-ring and turbulent-wake states: no momentum-theory solution
//!   exists there and [`momentum_inflow`] returns [`InflowError::OutsideMomentumTheory`] rather
//!   than a number. The `mu >= lambda_h` criterion is our choice (a simple stand-in for the
//!   empirical vortex-ring boundaries in Johnson, *Rotorcraft Aeromechanics*, ch. 4).
//!
//! Negative thrust is handled by the symmetry `lambda_i(-C_T, mu, mu_z) = -lambda_i(C_T, mu,
//! -mu_z)`.

use super::{InflowError, MIN_MASS_FLOW};
use crate::model::scalar::Real;
use std::f64::consts::PI;

/// Which momentum-theory flow state a solution belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MomentumState {
    /// Zero thrust: no induced flow.
    Unloaded,
    /// Flow down through the disk (hover, climb, forward flight, slow descent in fast flight).
    NormalWorking,
    /// Flow up through the disk everywhere, far wake included (fast descent).
    WindmillBrake,
}

/// A converged momentum-theory inflow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MomentumSolution {
    /// Induced inflow `lambda_i` (positive down through the disk), per `Omega R`.
    pub induced_inflow: f64,
    /// The flow state of the solution.
    pub state: MomentumState,
    /// Newton/bisection iterations used.
    pub iterations: usize,
}

/// Iteration cap of the momentum Newton solve (bisection alone would need about 60).
const MAX_ITERATIONS: usize = 100;

/// Glauert's momentum equation in product form, `F = 2 lambda_i V_T - C_T`, and `dF/dlambda_i`.
fn glauert(lambda_i: f64, ct: f64, mu: f64, mu_z: f64) -> (f64, f64) {
    let total = mu_z + lambda_i;
    let v_t = (mu * mu + total * total).sqrt();
    let f = 2.0 * lambda_i * v_t - ct;
    // dF/dl = 2 V_T + 2 l (mu_z + l) / V_T = 2 (mu^2 + (mu_z + l)(mu_z + 2 l)) / V_T.
    let df = if v_t > 0.0 {
        2.0 * (mu * mu + total * (total + lambda_i)) / v_t
    } else {
        0.0
    };
    (f, df)
}

/// Root of `F` in `[lo, hi]` with `F(lo) < 0 <= F(hi)`, `F` increasing there: Newton steps kept
/// inside the bracket, bisection when a step would leave it or fails to halve the residual.
fn bracketed_root(
    mut lo: f64,
    mut hi: f64,
    ct: f64,
    mu: f64,
    mu_z: f64,
) -> Result<(f64, usize), InflowError> {
    let mut x = 0.5 * (lo + hi);
    let mut last_abs = f64::INFINITY;
    for iteration in 1..=MAX_ITERATIONS {
        let (f, df) = glauert(x, ct, mu, mu_z);
        if f < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        // Converged when the residual is at round-off of C_T or the bracket has collapsed.
        if f.abs() <= 8.0 * f64::EPSILON * ct || hi - lo <= 4.0 * f64::EPSILON * x.abs() {
            return Ok((x, iteration));
        }
        let newton = if df > 0.0 { x - f / df } else { f64::NAN };
        x = if newton > lo && newton < hi && f.abs() < 0.5 * last_abs {
            newton
        } else {
            0.5 * (lo + hi)
        };
        last_abs = f.abs();
    }
    let (f, _) = glauert(x, ct, mu, mu_z);
    Err(InflowError::NotConverged {
        what: "momentum inflow",
        iterations: MAX_ITERATIONS,
        residual: f,
    })
}

/// Steady uniform momentum inflow `lambda_i = C_T / (2 sqrt(mu^2 + (mu_z + lambda_i)^2))`
/// (Glauert), with the flow state it belongs to; see the module documentation for where
/// momentum theory is accepted and where an error is returned instead.
pub fn momentum_inflow(
    thrust_coefficient: f64,
    advance_ratio: f64,
    axial_ratio: f64,
) -> Result<MomentumSolution, InflowError> {
    for (name, value) in [
        ("thrust_coefficient", thrust_coefficient),
        ("advance_ratio", advance_ratio),
        ("axial_ratio", axial_ratio),
    ] {
        if !value.is_finite() {
            return Err(InflowError::InvalidInput {
                name,
                value: value.to_string(),
                reason: "must be finite",
            });
        }
    }
    if thrust_coefficient == 0.0 {
        return Ok(MomentumSolution {
            induced_inflow: 0.0,
            state: MomentumState::Unloaded,
            iterations: 0,
        });
    }
    if thrust_coefficient < 0.0 {
        let mirrored = momentum_inflow(-thrust_coefficient, advance_ratio, -axial_ratio)?;
        return Ok(MomentumSolution {
            induced_inflow: -mirrored.induced_inflow,
            ..mirrored
        });
    }
    let ct = thrust_coefficient;
    let mu = advance_ratio.abs();
    let mu_z = axial_ratio;
    let hover_inflow = (0.5 * ct).sqrt();

    if mu_z < 0.0 {
        // Windmill brake: F increases on (0, -mu_z / 2] (dF has the sign of
        // mu^2 + (mu_z + l)(mu_z + 2 l) >= 0 there) and F(0) = -C_T < 0.
        let top = -0.5 * mu_z;
        let (f_top, _) = glauert(top, ct, mu, mu_z);
        if f_top >= 0.0 {
            let (root, iterations) = bracketed_root(0.0, top, ct, mu, mu_z)?;
            return Ok(MomentumSolution {
                induced_inflow: root,
                state: MomentumState::WindmillBrake,
                iterations,
            });
        }
        if mu < hover_inflow {
            return Err(InflowError::OutsideMomentumTheory {
                thrust_coefficient,
                advance_ratio,
                axial_ratio,
                reason: "vortex-ring / turbulent-wake state (descent with mu < sqrt(C_T/2) and \
                         no windmill-brake solution)",
            });
        }
    }
    // Normal working state: l >= max(0, -mu_z), where dF > 0; F(hi) >= 0 at
    // hi = lo + sqrt(C_T / 2) because there both l and V_T exceed sqrt(C_T / 2).
    let lo = (-mu_z).max(0.0);
    let (f_lo, _) = glauert(lo, ct, mu, mu_z);
    if f_lo >= 0.0 {
        return Err(InflowError::OutsideMomentumTheory {
            thrust_coefficient,
            advance_ratio,
            axial_ratio,
            reason: "no normal-working-state root with flow down through the disk",
        });
    }
    let (root, iterations) = bracketed_root(lo, lo + hover_inflow, ct, mu, mu_z)?;
    Ok(MomentumSolution {
        induced_inflow: root,
        state: MomentumState::NormalWorking,
        iterations,
    })
}

/// Wake mass flow `V_T = sqrt(mu^2 + (mu_z + lambda_i)^2)`, floored by [`MIN_MASS_FLOW`].
fn wake_velocity<T: Real>(induced_inflow: T, advance_ratio: T, axial_ratio: T) -> T {
    (advance_ratio.sq() + (axial_ratio + induced_inflow).sq() + MIN_MASS_FLOW * MIN_MASS_FLOW)
        .sqrt()
}

/// Quasi-steady momentum inflow as a residual, `2 lambda_i V_T - C_T` (zero at the solution of
/// [`momentum_inflow`]); the product form has no division and stays smooth at zero thrust.
/// Generic over [`Real`] so a coupled Newton solve gets its exact derivatives.
pub fn momentum_residual<T: Real>(
    induced_inflow: T,
    thrust_coefficient: T,
    advance_ratio: T,
    axial_ratio: T,
) -> T {
    induced_inflow * wake_velocity(induced_inflow, advance_ratio, axial_ratio) * 2.0
        - thrust_coefficient
}

/// Apparent-mass coefficient of the one-state (uniform) dynamic inflow, `8 / (3 pi)`
/// (Pitt-Peters: the potential-flow apparent mass of an impermeable disk, `(8/3) rho R^3`,
/// divided by `rho pi R^3`).
pub const UNIFORM_APPARENT_MASS: f64 = 8.0 / (3.0 * PI);

/// First-order dynamic uniform inflow (Pitt-Peters one-state): the rate `d lambda_i / d psi`
/// from `(8 / (3 pi)) lambda_i' + 2 V_T lambda_i = C_T`.
pub fn momentum_inflow_rate<T: Real>(
    induced_inflow: T,
    thrust_coefficient: T,
    advance_ratio: T,
    axial_ratio: T,
) -> T {
    -momentum_residual(
        induced_inflow,
        thrust_coefficient,
        advance_ratio,
        axial_ratio,
    ) / UNIFORM_APPARENT_MASS
}

/// Time constant (in revolutions' azimuth, i.e. divide by `Omega` for seconds) of small
/// perturbations of the one-state dynamic inflow about `lambda_i`:
/// `tau = (8 / (3 pi)) / (2 V)` with the perturbation mass flow
/// `V = d(V_T lambda_i)/d lambda_i = (mu^2 + lambda (lambda + lambda_i)) / V_T`,
/// `lambda = mu_z + lambda_i`. In hover `V = 2 lambda_h`, so `tau = 0.4244 / (2 lambda_h)`.
#[must_use]
pub fn momentum_time_constant(induced_inflow: f64, advance_ratio: f64, axial_ratio: f64) -> f64 {
    let total = axial_ratio + induced_inflow;
    let v_t = wake_velocity(induced_inflow, advance_ratio, axial_ratio);
    let mass_flow = (advance_ratio * advance_ratio + total * (total + induced_inflow)) / v_t;
    UNIFORM_APPARENT_MASS / (2.0 * mass_flow)
}
