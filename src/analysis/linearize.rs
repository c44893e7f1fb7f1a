//! Exact Jacobians of the residual (forward-mode dual numbers) and the periodic linear system
//! `x' = A(psi) x` about a trim orbit (paper eq. 33-36).

use crate::model::scalar::Dual;
use crate::model::system::{Controls, FlightCondition, Model, ModelError, RotorOutputs};
use faer::Mat;
use faer::linalg::solvers::Solve;

/// Jacobians of the residual at one azimuth: `G`, `dG/dx`, `dG/dx'`, `dG/du` (controls), and
/// the same derivatives of the thrust coefficient.
#[derive(Clone, Debug)]
pub struct PointJacobians {
    /// Residual value.
    pub residual: Vec<f64>,
    /// dG/dx (n x n).
    pub d_state: Mat<f64>,
    /// dG/dx' (n x n).
    pub d_rate: Mat<f64>,
    /// dG/du (n x 3): collective, cosine cyclic, sine cyclic.
    pub d_controls: Mat<f64>,
    /// Rotor outputs (values).
    pub outputs: RotorOutputs<f64>,
    /// dC_T/dx.
    pub thrust_d_state: Vec<f64>,
    /// dC_T/dx'.
    pub thrust_d_rate: Vec<f64>,
    /// dC_T/du.
    pub thrust_d_controls: [f64; 3],
}

/// Reusable buffers of dual numbers for Jacobian evaluation (one per worker).
#[derive(Clone, Debug, Default)]
pub struct JacobianScratch {
    x: Vec<Dual>,
    xdot: Vec<Dual>,
    out: Vec<Dual>,
}

/// Which variable a derivative is taken with respect to.
#[derive(Clone, Copy)]
enum Seed {
    State(usize),
    Rate(usize),
    Control(usize),
}

/// Exact Jacobians of the residual at `(x, x', psi)` by forward-mode AD: one dual evaluation per
/// state, per rate of a velocity or inflow state (the position rates' columns are the identity
/// of the kinematic rows) and (if `with_controls`) per control.
pub fn jacobians(
    model: &Model,
    cond: &FlightCondition,
    controls: &Controls<f64>,
    psi: f64,
    x: &[f64],
    xdot: &[f64],
    with_controls: bool,
    scratch: &mut JacobianScratch,
) -> Result<PointJacobians, ModelError> {
    let n = model.n_states();
    let mut residual = vec![0.0; n];
    let outputs = model.residual(cond, controls, psi, x, xdot, &mut residual)?;
    let mut d_state = Mat::<f64>::zeros(n, n);
    let mut d_rate = Mat::<f64>::zeros(n, n);
    let mut d_controls = Mat::<f64>::zeros(n, 3);
    let mut thrust_d_state = vec![0.0; n];
    let mut thrust_d_rate = vec![0.0; n];
    let mut thrust_d_controls = [0.0; 3];
    scratch.x.resize(n, Dual::default());
    scratch.xdot.resize(n, Dual::default());
    scratch.out.resize(n, Dual::default());
    let n_controls = if with_controls { 3 } else { 0 };
    // The position rates x'[..n2] enter only the kinematic rows `q' - v = 0` (see
    // `Model::residual`): their columns of dG/dx' are the unit vectors and dC_T/dx' is zero
    // there, so they are written directly instead of costing n2 dual evaluations.
    let n2 = model.layout.n_second();
    for j in 0..n2 {
        d_rate[(j, j)] = 1.0;
    }
    let seeds = (0..n)
        .map(Seed::State)
        .chain((n2..n).map(Seed::Rate))
        .chain((0..n_controls).map(Seed::Control));
    for seed in seeds {
        for i in 0..n {
            scratch.x[i] = Dual::new(x[i], 0.0);
            scratch.xdot[i] = Dual::new(xdot[i], 0.0);
        }
        let mut u: Controls<Dual> = controls.lift();
        match seed {
            Seed::State(j) => scratch.x[j].eps = 1.0,
            Seed::Rate(j) => scratch.xdot[j].eps = 1.0,
            Seed::Control(0) => u.collective.eps = 1.0,
            Seed::Control(1) => u.cyclic_cos.eps = 1.0,
            Seed::Control(_) => u.cyclic_sin.eps = 1.0,
        }
        let o = model.residual(cond, &u, psi, &scratch.x, &scratch.xdot, &mut scratch.out)?;
        let ct = o.thrust_coefficient.eps;
        match seed {
            Seed::State(j) => {
                for i in 0..n {
                    d_state[(i, j)] = scratch.out[i].eps;
                }
                thrust_d_state[j] = ct;
            }
            Seed::Rate(j) => {
                for i in 0..n {
                    d_rate[(i, j)] = scratch.out[i].eps;
                }
                thrust_d_rate[j] = ct;
            }
            Seed::Control(j) => {
                for i in 0..n {
                    d_controls[(i, j)] = scratch.out[i].eps;
                }
                thrust_d_controls[j] = ct;
            }
        }
    }
    Ok(PointJacobians {
        residual,
        d_state,
        d_rate,
        d_controls,
        outputs,
        thrust_d_state,
        thrust_d_rate,
        thrust_d_controls,
    })
}

/// Central-difference Jacobians `dG/dx` and `dG/dx'` of the `f64` residual, the independent
/// check of [`jacobians`]. Step `h (1 + |x_j|)` per column.
pub fn central_difference_jacobians(
    model: &Model,
    cond: &FlightCondition,
    controls: &Controls<f64>,
    psi: f64,
    x: &[f64],
    xdot: &[f64],
    step: f64,
) -> Result<(Mat<f64>, Mat<f64>), ModelError> {
    let n = model.n_states();
    let mut d_state = Mat::<f64>::zeros(n, n);
    let mut d_rate = Mat::<f64>::zeros(n, n);
    let mut plus = vec![0.0; n];
    let mut minus = vec![0.0; n];
    let mut xp = x.to_vec();
    let mut xdp = xdot.to_vec();
    for j in 0..n {
        let h = step * (1.0 + x[j].abs());
        xp[j] = x[j] + h;
        model.residual(cond, controls, psi, &xp, xdot, &mut plus)?;
        xp[j] = x[j] - h;
        model.residual(cond, controls, psi, &xp, xdot, &mut minus)?;
        xp[j] = x[j];
        for i in 0..n {
            d_state[(i, j)] = (plus[i] - minus[i]) / (2.0 * h);
        }
        let h = step * (1.0 + xdot[j].abs());
        xdp[j] = xdot[j] + h;
        model.residual(cond, controls, psi, x, &xdp, &mut plus)?;
        xdp[j] = xdot[j] - h;
        model.residual(cond, controls, psi, x, &xdp, &mut minus)?;
        xdp[j] = xdot[j];
        for i in 0..n {
            d_rate[(i, j)] = (plus[i] - minus[i]) / (2.0 * h);
        }
    }
    Ok((d_state, d_rate))
}

/// The first-order state matrix `A = -(dG/dx')^-1 dG/dx` at one azimuth (paper eq. 36).
pub fn state_matrix(jac: &PointJacobians) -> Result<Mat<f64>, ModelError> {
    let lu = jac.d_rate.partial_piv_lu();
    let mut a = -&jac.d_state;
    lu.solve_in_place(&mut a);
    let n = a.nrows();
    for j in 0..n {
        for i in 0..n {
            if !a[(i, j)].is_finite() {
                return Err(ModelError::NonFinite {
                    quantity: "state matrix (singular mass matrix?)",
                    location: format!("entry ({i}, {j})"),
                });
            }
        }
    }
    Ok(a)
}

/// Sample values of a real number type, used by tests of the Jacobians.
#[must_use]
pub fn max_abs_difference(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    let mut m: f64 = 0.0;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            m = m.max((a[(i, j)] - b[(i, j)]).abs());
        }
    }
    m
}

/// The largest absolute entry of a matrix.
#[must_use]
pub fn max_abs(a: &Mat<f64>) -> f64 {
    let mut m: f64 = 0.0;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            m = m.max(a[(i, j)].abs());
        }
    }
    m
}
