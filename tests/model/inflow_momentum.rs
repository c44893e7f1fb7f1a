//! Momentum inflow against closed forms: hover, climb, level forward flight, windmill brake,
//! the vortex-ring refusal, and the one-state dynamic inflow against its exact hover solution.

use tiltsweep::model::inflow::{
    InflowError, MomentumState, momentum_inflow, momentum_inflow_rate, momentum_residual,
    momentum_time_constant,
};
use tiltsweep::model::multidual::Dual;

const CT: f64 = 0.0065;

fn c(x: f64) -> Dual {
    Dual::new(x, 0.0)
}

fn solve(ct: f64, mu: f64, mu_z: f64) -> (f64, MomentumState) {
    let s = momentum_inflow(ct, mu, mu_z).expect("momentum theory holds here");
    (s.induced_inflow, s.state)
}

/// Tolerance of a safeguarded Newton converged to round-off of `C_T`: a few ulps of lambda.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-14 * b.abs().max(1e-12)
}

#[test]
fn hover_inflow_is_root_of_half_ct() {
    let (lambda, state) = solve(CT, 0.0, 0.0);
    assert!(close(lambda, (CT / 2.0).sqrt()), "{lambda}");
    assert_eq!(state, MomentumState::NormalWorking);
}

#[test]
fn axial_climb_matches_quadratic_root() {
    for mu_z in [0.01, 0.05, 0.2, 0.8] {
        let (lambda, _) = solve(CT, 0.0, mu_z);
        let exact = -mu_z / 2.0 + (mu_z * mu_z / 4.0 + CT / 2.0).sqrt();
        assert!(close(lambda, exact), "mu_z {mu_z}: {lambda} vs {exact}");
    }
}

#[test]
fn level_forward_flight_matches_quartic_root_and_high_speed_limit() {
    for mu in [0.02, 0.1, 0.3, 0.6, 1.2] {
        let (lambda, _) = solve(CT, mu, 0.0);
        // lambda^2 (mu^2 + lambda^2) = C_T^2 / 4, root in the form without cancellation.
        let exact = (CT * CT / 2.0 / (mu * mu + (mu.powi(4) + CT * CT).sqrt())).sqrt();
        assert!(
            (lambda - exact).abs() <= 1e-12 * exact,
            "mu {mu}: {lambda} vs {exact}"
        );
        // High speed: lambda = C_T / (2 mu) (1 - (lambda/mu)^2 / 2 + ...).
        if mu >= 0.3 {
            let limit = CT / (2.0 * mu);
            assert!((lambda / limit - 1.0).abs() <= (limit / mu).powi(2));
        }
    }
}

#[test]
fn forward_flight_with_climb_satisfies_glauert() {
    let (mu, mu_z) = (0.25, 0.04);
    let (lambda, _) = solve(CT, mu, mu_z);
    let v_t = (mu * mu + (mu_z + lambda).powi(2)).sqrt();
    assert!((lambda - CT / (2.0 * v_t)).abs() <= 1e-15);
}

#[test]
fn fast_axial_descent_is_windmill_brake_state() {
    let hover = (CT / 2.0).sqrt();
    let mu_z = -3.0 * hover;
    let (lambda, state) = solve(CT, 0.0, mu_z);
    let exact = (-mu_z - (mu_z * mu_z - 2.0 * CT).sqrt()) / 2.0;
    assert_eq!(state, MomentumState::WindmillBrake);
    assert!(close(lambda, exact), "{lambda} vs {exact}");
    assert!(mu_z + 2.0 * lambda < 0.0);
}

#[test]
fn slow_axial_descent_is_refused_as_vortex_ring_state() {
    let hover = (CT / 2.0).sqrt();
    for ratio in [-0.2, -1.0, -1.9] {
        let err = momentum_inflow(CT, 0.0, ratio * hover).expect_err("vortex ring state");
        assert!(
            matches!(err, InflowError::OutsideMomentumTheory { .. }),
            "{err}"
        );
    }
    // Slow descent in fast forward flight: the wake is swept clear, Glauert holds.
    let (lambda, state) = solve(CT, 0.3, -0.01);
    assert_eq!(state, MomentumState::NormalWorking);
    let v_t = (0.09 + (lambda - 0.01) * (lambda - 0.01)).sqrt();
    assert!((lambda - CT / (2.0 * v_t)).abs() <= 1e-15);
}

#[test]
fn negative_thrust_mirrors_positive() {
    let (up, _) = solve(CT, 0.1, 0.03);
    let (down, _) = solve(-CT, 0.1, -0.03);
    assert_eq!(up, -down);
    assert_eq!(solve(0.0, 0.2, 0.1).1, MomentumState::Unloaded);
}

#[test]
fn residual_vanishes_at_solution_and_has_exact_derivative() {
    let (mu, mu_z) = (0.15, 0.02);
    let (lambda, _) = solve(CT, mu, mu_z);
    // Round-off of 2 lambda V_T - C_T is a few ulps of C_T.
    assert!(momentum_residual(lambda, CT, mu, mu_z).abs() <= 8.0 * f64::EPSILON * CT);
    let d = momentum_residual(Dual::var(lambda), Dual::new(CT, 0.0), c(mu), c(mu_z));
    let h = 1e-6;
    let fd = (momentum_residual(lambda + h, CT, mu, mu_z)
        - momentum_residual(lambda - h, CT, mu, mu_z))
        / (2.0 * h);
    // Central difference truncation ~ h^2 F''' ~ 1e-12.
    assert!(
        (d.derivative() - fd).abs() <= 1e-9 * fd.abs(),
        "{} vs {fd}",
        d.derivative()
    );
}

#[test]
fn one_state_dynamic_inflow_has_pitt_peters_time_constant() {
    let hover = (CT / 2.0).sqrt();
    // Linearization by dual numbers about the hover solution: d(rate)/d lambda = -1/tau.
    let rate = momentum_inflow_rate(Dual::var(hover), c(CT), c(0.0), c(0.0));
    let tau = -1.0 / rate.derivative();
    let expected = 8.0 / (3.0 * std::f64::consts::PI) / (4.0 * hover);
    assert!(
        (tau - expected).abs() <= 1e-10 * expected,
        "{tau} vs {expected}"
    );
    assert!((momentum_time_constant(hover, 0.0, 0.0) - expected).abs() <= 1e-12 * expected);
    assert!((expected * 2.0 * hover - 0.4244).abs() < 1e-4);
}

/// `(8/3pi) lambda' = C_T - 2 lambda^2` from rest has the solution
/// `lambda = lambda_h tanh(2 lambda_h psi / (8/3pi))`.
#[test]
fn one_state_hover_start_matches_tanh_solution_with_rk4_order() {
    let hover = (CT / 2.0).sqrt();
    let mass = 8.0 / (3.0 * std::f64::consts::PI);
    let end = 40.0;
    let exact = hover * (2.0 * hover * end / mass).tanh();
    let integrate = |steps: usize| {
        let h = end / steps as f64;
        let f = |l: f64| momentum_inflow_rate(l, CT, 0.0, 0.0);
        let mut l = 0.0;
        for _ in 0..steps {
            let k1 = f(l);
            let k2 = f(l + 0.5 * h * k1);
            let k3 = f(l + 0.5 * h * k2);
            let k4 = f(l + h * k3);
            l += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        (l - exact).abs()
    };
    let coarse = integrate(20);
    let fine = integrate(40);
    // Fourth order: halving the step divides the error by about 16.
    let ratio = coarse / fine;
    assert!(
        (12.0..20.0).contains(&ratio),
        "error ratio {ratio} ({coarse:e}, {fine:e})"
    );
    assert!(fine < 1e-6 * hover);
}
