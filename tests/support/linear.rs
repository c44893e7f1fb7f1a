//! Linear algebra of the stability tests: eigenvalues of state matrices, fixed-step monodromy
//! matrices, and the model's linearization about the state at rest.

use faer::{Mat, c64};
use tiltsweep::analysis::linearize::{JacobianScratch, PointJacobians, jacobians, state_matrix};
use tiltsweep::analysis::modes::{PointSettings, sample_state_matrices};
use tiltsweep::analysis::trim::trim;
use tiltsweep::model::system::{Controls, FlightCondition, Model};
use tiltsweep::stability::{
    Integrator, MonodromyOptions, MonodromyWorkspace, PeriodicSystem, SampledPeriodicSystem,
    StepControl, monodromy,
};

/// The periodic system `x' = A(psi) x` about the trim of `model` at `(tilt_deg, speed_ratio)`
/// to the aircraft's own thrust target, sampled as a sweep point samples it
/// ([`PointSettings::for_model`]).
pub fn trimmed_periodic_system(
    model: &Model,
    tilt_deg: f64,
    speed_ratio: f64,
) -> SampledPeriodicSystem {
    let settings = PointSettings::for_model(model);
    let cond = FlightCondition::steady(tilt_deg, speed_ratio);
    let target = model.spec.target_thrust_coefficient();
    let sol = trim(model, &cond, target, &settings.trim, None).unwrap();
    let mut scratch = JacobianScratch::default();
    let samples =
        sample_state_matrices(model, &sol, settings.azimuth_samples, &mut scratch).unwrap();
    SampledPeriodicSystem::from_samples(sol.period, &samples).unwrap()
}

/// The eigenvalues of a square matrix.
pub fn eigenvalues(a: &Mat<f64>) -> Vec<c64> {
    a.eigenvalues().unwrap()
}

/// The eigenvalues as (real, imaginary) pairs, in faer's order.
pub fn eigenvalue_pairs(a: &Mat<f64>) -> Vec<(f64, f64)> {
    eigenvalues(a).iter().map(|z| (z.re, z.im)).collect()
}

/// The eigenvalues times `scale` as (real, imaginary) pairs, sorted by imaginary then real part.
pub fn sorted_eigenvalue_pairs(a: &Mat<f64>, scale: f64) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = eigenvalues(a)
        .iter()
        .map(|z| (z.re * scale, z.im * scale))
        .collect();
    v.sort_by(|x, y| x.1.total_cmp(&y.1).then(x.0.total_cmp(&y.0)));
    v
}

/// Monodromy options with `steps` fixed steps of `integrator`.
pub fn fixed_steps(
    integrator: Integrator,
    steps: usize,
    record_trajectory: bool,
) -> MonodromyOptions {
    MonodromyOptions {
        integrator,
        steps: StepControl::Fixed(steps),
        record_trajectory,
        ..MonodromyOptions::default()
    }
}

/// The monodromy matrix of `system` by `steps` fixed steps of `integrator`.
pub fn monodromy_matrix<S: PeriodicSystem>(
    system: &S,
    integrator: Integrator,
    steps: usize,
) -> Mat<f64> {
    let mut ws = MonodromyWorkspace::new(system.dim());
    monodromy(system, &fixed_steps(integrator, steps, false), &mut ws).unwrap();
    ws.monodromy().to_owned()
}

/// The model's Jacobians at azimuth `psi` about x = x' = 0.
pub fn jacobians_at_rest(
    model: &Model,
    cond: &FlightCondition,
    controls: &Controls<f64>,
    psi: f64,
    with_controls: bool,
) -> PointJacobians {
    let x = vec![0.0; model.n_states()];
    let mut scratch = JacobianScratch::default();
    jacobians(
        model,
        cond,
        controls,
        psi,
        &x,
        &x,
        with_controls,
        &mut scratch,
    )
    .unwrap()
}

/// The model's state matrix A(psi) about x = x' = 0.
pub fn state_matrix_at_rest(
    model: &Model,
    cond: &FlightCondition,
    controls: &Controls<f64>,
    psi: f64,
) -> Mat<f64> {
    state_matrix(&jacobians_at_rest(model, cond, controls, psi, false)).unwrap()
}

/// The crate's faer view of a matrix (wing mass, stiffness, tip map, mode shapes) as an
/// nalgebra matrix: the tests check the crate's matrices with nalgebra's independent
/// factorizations and products.
#[must_use]
pub fn nalgebra_of(m: faer::MatRef<'_, f64>) -> nalgebra::DMatrix<f64> {
    nalgebra::DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}
