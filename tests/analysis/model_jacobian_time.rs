//! Jacobian check against a time simulation of small perturbations (MODEL.md section 6): the
//! nonlinear model, controls fixed at trim and auto-pilot off, started from the trim orbit plus a
//! small disturbance, must let the disturbance grow or decay at the least damped Floquet mode's
//! rate. (Dual-number against central-difference Jacobians: `tests/analysis/rotor_hover.rs`.)
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::linear::monodromy_matrix;
use crate::support::{BASELINE, BASELINE_BEAM, load_aircraft, load_baseline};
use faer::c64;
use tiltsweep::analysis::linearize::JacobianScratch;
use tiltsweep::analysis::modes::sample_state_matrices;
use tiltsweep::analysis::simulate::simulate_fixed_controls;
use tiltsweep::analysis::trim::{TrimSettings, trim};
use tiltsweep::model::system::{FlightCondition, Model};
use tiltsweep::stability::{FloquetWorkspace, Integrator, SampledPeriodicSystem};

/// Least damped Floquet multiplier and its left/right eigenvectors from `samples` A(psi) samples
/// over the period and `steps` Magnus-6 steps.
fn least_damped(
    model: &Model,
    sol: &tiltsweep::analysis::trim::TrimSolution,
    samples: usize,
    steps: usize,
) -> (c64, Vec<c64>, Vec<c64>) {
    let mut scratch = JacobianScratch::default();
    let a = sample_state_matrices(model, sol, samples, &mut scratch).unwrap();
    let system = SampledPeriodicSystem::from_samples(sol.period, &a).unwrap();
    let n = model.n_states();
    let phi = monodromy_matrix(&system, Integrator::Magnus6, steps);
    let mut ws = FloquetWorkspace::new(n);
    ws.eigen(phi.as_ref()).unwrap();
    let values = ws.eigenvalues();
    let j = (0..n)
        .filter(|&j| values[j].im >= 0.0)
        .max_by(|&a, &b| values[a].norm().total_cmp(&values[b].norm()))
        .unwrap();
    let left = ws.left_eigenvectors().col(j).iter().copied().collect();
    let right = ws.right_eigenvectors().col(j).iter().copied().collect();
    (values[j], left, right)
}

/// Baseline (modal wing, momentum inflow, full coupling) at tilt 75 deg, V/(Omega R) = 0.5:
/// mu = 0.13 < root cut-out 0.15, so no reversed flow reaches the aerodynamic blade and A(psi)
/// and the orbit are analytic in psi (trigonometric interpolation converges spectrally).
///
/// Method: two simulations from x_trim(0) +- eps Re(v) (v the least damped mode's right
/// eigenvector of the monodromy), K = 40 periods of 2 pi / 3. The half difference removes the
/// trim orbit's own collocation error and all even-order nonlinear terms; its projection on the
/// left eigenvector w (w^H v = 1) isolates the mode: p_k = w^H d(k T) = mu^k p_0 for the linear
/// system. The measured rate ln|p_K / p_0| / (K T) (1/s) and phase arg(p_K / p_0) / K must equal
/// ln|mu| / T and arg(mu).
///
/// Tolerance, from the errors of both sides: (a) cubic nonlinearity, relative eps^2 = 1e-10 per
/// period; (b) RK4 with 72 steps/rev: a global relative error O(h^4) on the slow mode, measured
/// by halving the step (difference between 72 and 144 steps/rev, times 16/15 by Richardson);
/// (c) the Floquet side: 48 samples and 96 Magnus steps, measured against 24 samples and 48
/// steps (spectral convergence: the coarser result bounds the error of the finer one). The
/// assertion is |rate_sim - rate_floquet| < 2 ((b) + (c)) + 1e-6 1/s.
#[test]
fn disturbance_grows_at_the_least_damped_floquet_rate() {
    let (spec, base) = load_baseline();
    let model = Model::new(&spec, &base).unwrap();
    let cond = FlightCondition::steady(75.0, 0.5);
    let mut settings = TrimSettings::from_model(&model);
    settings.points = 15;
    let sol = trim(
        &model,
        &cond,
        spec.target_thrust_coefficient(),
        &settings,
        None,
    )
    .unwrap();
    let period_s = sol.period / model.rotor.omega_rad_s;
    let (mu, w, v) = least_damped(&model, &sol, 48, 96);
    let (mu_coarse, _, _) = least_damped(&model, &sol, 24, 48);
    let rate_floquet = mu.norm().ln() / period_s;
    let floquet_error = (mu_coarse.norm().ln() / period_s - rate_floquet).abs();

    let n = model.n_states();
    let (x0, _) = sol.state_at(0.0);
    let scale = v.iter().fold(0.0_f64, |m, z| m.max(z.norm()));
    let eps = 1e-5 / scale;
    let periods = 40;
    let measure = |steps_per_rev: usize| -> (f64, f64) {
        let per_period = steps_per_rev / 3;
        let run = |sign: f64| {
            let start: Vec<f64> = (0..n).map(|i| x0[i] + sign * eps * v[i].re).collect();
            simulate_fixed_controls(
                &model,
                &sol.residual_condition(),
                &sol.controls,
                &start,
                0.0,
                steps_per_rev,
                per_period * periods,
                per_period * periods,
            )
            .unwrap()
        };
        let (plus, minus) = (run(1.0), run(-1.0));
        let project = |k: usize| -> c64 {
            (0..n)
                .map(|i| w[i].conj() * (0.5 * (plus[k].state[i] - minus[k].state[i])))
                .sum()
        };
        let (p0, p1) = (project(0), project(plus.len() - 1));
        let ratio = p1 / p0;
        let rate = ratio.norm().ln() / (periods as f64 * period_s);
        (rate, ratio.arg())
    };
    let (rate_72, phase_72) = measure(72);
    let (rate_144, _) = measure(144);
    let rk4_error = (rate_72 - rate_144).abs() * 16.0 / 15.0;
    let tol = 2.0 * (rk4_error + floquet_error) + 1e-6;
    eprintln!(
        "least damped multiplier {mu:?}: Floquet rate {rate_floquet:.6e} 1/s (coarse differs by \
         {floquet_error:.2e}); simulated {rate_72:.6e} (72/rev), {rate_144:.6e} (144/rev); tol {tol:.2e}"
    );
    assert!(
        (rate_72 - rate_floquet).abs() < tol,
        "simulated rate {rate_72} vs Floquet {rate_floquet} (tol {tol:e})"
    );
    // The phase advance over K periods is K arg(mu), modulo 2 pi.
    let expected_phase = (periods as f64 * mu.arg()).rem_euclid(std::f64::consts::TAU);
    let diff = (phase_72.rem_euclid(std::f64::consts::TAU) - expected_phase).abs();
    let diff = diff.min(std::f64::consts::TAU - diff);
    assert!(
        diff < tol * periods as f64 * period_s + 1e-6,
        "phase {phase_72} vs {expected_phase}"
    );
}

/// The multi-direction Jacobian (8 directions per residual evaluation) equals exactly the
/// columns of single-direction dual evaluations of the residual, for the baseline (modal wing,
/// momentum inflow), the baseline with Peters-He inflow and the 6-node beam wing at an
/// arbitrary state off the orbit, controls included. The columns the Jacobian writes without
/// evaluating them (position rates, inflow rates) are checked against evaluations here.
#[test]
fn multi_direction_jacobian_equals_single_direction_duals_exactly() {
    use tiltsweep::analysis::linearize::jacobians;
    use tiltsweep::model::inflow::InflowModelKind;
    use tiltsweep::model::multidual::Dual;
    use tiltsweep::model::system::Controls;
    for (file, peters_he) in [(BASELINE, false), (BASELINE, true), (BASELINE_BEAM, false)] {
        let (mut spec, base) = load_aircraft(file);
        if peters_he {
            spec.inflow.model = InflowModelKind::PetersHe;
        }
        let model = Model::new(&spec, &base).unwrap();
        if peters_he {
            assert!(model.layout.n_first() > 1, "Peters-He has inflow states");
        }
        let n = model.n_states();
        let cond = FlightCondition {
            uniform_inflow: 0.03,
            ..FlightCondition::steady(30.0, 0.4)
        };
        let x: Vec<f64> = (0..n).map(|i| 0.01 * ((i as f64) * 1.7).sin()).collect();
        let xd: Vec<f64> = (0..n).map(|i| 0.02 * ((i as f64) * 0.9).cos()).collect();
        let u = Controls {
            collective: 0.2,
            cyclic_cos: 0.01,
            cyclic_sin: -0.02,
            ..Default::default()
        };
        let mut scratch = JacobianScratch::default();
        let jac = jacobians(&model, &cond, &u, 0.7, &x, &xd, true, &mut scratch).unwrap();
        let mut out = vec![Dual::default(); n];
        for j in 0..2 * n + 3 {
            let mut xs: Vec<Dual> = x.iter().map(|&v| Dual::new(v, 0.0)).collect();
            let mut xds: Vec<Dual> = xd.iter().map(|&v| Dual::new(v, 0.0)).collect();
            let mut ud: Controls<Dual> = u.lift();
            match j {
                j if j < n => xs[j].eps = [1.0],
                j if j < 2 * n => xds[j - n].eps = [1.0],
                j if j == 2 * n => ud.collective.eps = [1.0],
                j if j == 2 * n + 1 => ud.cyclic_cos.eps = [1.0],
                _ => ud.cyclic_sin.eps = [1.0],
            }
            let o = model
                .residual(&cond, &ud, 0.7, &xs, &xds, &mut out)
                .unwrap();
            for (i, o_i) in out.iter().enumerate() {
                let got = match j {
                    j if j < n => jac.d_state[(i, j)],
                    j if j < 2 * n => jac.d_rate[(i, j - n)],
                    j => jac.d_controls[(i, j - 2 * n)],
                };
                // Exact equality (0.0 == -0.0: the identity columns are written, not computed).
                assert_eq!(got, o_i.derivative(), "{file}: ({i}, {j})");
            }
            let ct = match j {
                j if j < n => jac.thrust_d_state[j],
                j if j < 2 * n => jac.thrust_d_rate[j - n],
                j => jac.thrust_d_controls[j - 2 * n],
            };
            assert_eq!(ct, o.thrust_coefficient.derivative());
        }
    }
}
