//! Peters-He generalized dynamic wake against closed forms and independent computations:
//! shape functions against an associated-Legendre recurrence, their orthonormality, the hover
//! gain matrix against direct quadrature of its Legendre integral, the skew dependence of the
//! three-state model against the Pitt-Peters functional forms, the apparent masses, momentum
//! limits for every truncation, the hover time constant, and convergence to the exact
//! axial-flow solution as shape functions are added.

use crate::support::inflow::steady_peters_he as steady;
use std::f64::consts::PI;
use tiltsweep::model::inflow::{FlowConditions, FlowParams, PetersHe, StateKind, momentum_inflow};
use tiltsweep::model::multidual::Dual;

/// Gauss-Legendre nodes and weights on [0, 1] (Newton on P_n, exact for degree 2n-1).
fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = Vec::with_capacity(n);
    let mut weights = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut derivative = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            derivative = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let step = p1 / derivative;
            x -= step;
            if step.abs() < 1e-16 {
                break;
            }
        }
        nodes.push(0.5 * (1.0 - x));
        weights.push(1.0 / ((1.0 - x * x) * derivative * derivative));
    }
    (nodes, weights)
}

/// Associated Legendre function normalized to int_0^1 Pbar^2 dx = 1, without the
/// Condon-Shortley phase, by the standard three-term recurrence in the degree.
fn legendre_normalized(m: usize, n: usize, x: f64) -> f64 {
    let s = (1.0 - x * x).sqrt();
    let mut p_mm = 1.0;
    for k in 0..m {
        p_mm *= (2 * k + 1) as f64 * s;
    }
    let value = if n == m {
        p_mm
    } else {
        let mut p0 = p_mm;
        let mut p1 = x * (2 * m + 1) as f64 * p_mm;
        for k in m + 2..=n {
            let p2 = ((2 * k - 1) as f64 * x * p1 - (k + m - 1) as f64 * p0) / (k - m) as f64;
            p0 = p1;
            p1 = p2;
        }
        p1
    };
    // (n - m)! / (n + m)!
    let mut ratio = 1.0;
    for k in n - m + 1..=n + m {
        ratio /= k as f64;
    }
    value * ((2 * n + 1) as f64 * ratio).sqrt()
}

#[test]
fn shape_functions_are_legendre_functions_over_nu() {
    for m in 0..=4 {
        for k in 0..6 {
            let j = m + 2 * k + 1;
            for r in [0.05_f64, 0.3, 0.55, 0.8, 0.97] {
                let nu: f64 = (1.0 - r * r).sqrt();
                let expected = legendre_normalized(m, j, nu) / nu;
                let phi = PetersHe::shape_function(m, j, r);
                // Both are sums of O(10^3) terms of alternating sign: round-off ~1e-12.
                assert!(
                    (phi - expected).abs() <= 1e-11 * (1.0 + expected.abs()),
                    "phi_{j}^{m}({r}) = {phi} vs {expected}"
                );
            }
        }
    }
}

#[test]
fn shape_functions_are_orthonormal_with_weight_sqrt_one_minus_r2() {
    // int_0^1 phi_j phi_n sqrt(1-r^2) r dr = int_0^1 phi_j(r(nu)) phi_n(r(nu)) nu^2 d nu,
    // a polynomial in nu: Gauss in nu is exact.
    let (nodes, weights) = gauss_legendre(30);
    for m in 0..=3 {
        for a in 0..5 {
            for b in 0..5 {
                let (j, n) = (m + 2 * a + 1, m + 2 * b + 1);
                let integral: f64 = nodes
                    .iter()
                    .zip(&weights)
                    .map(|(&nu, &w)| {
                        let r = (1.0 - nu * nu).sqrt();
                        w * nu
                            * nu
                            * PetersHe::shape_function(m, j, r)
                            * PetersHe::shape_function(m, n, r)
                    })
                    .sum();
                let expected = if j == n { 1.0 } else { 0.0 };
                assert!(
                    (integral - expected).abs() < 1e-12,
                    "({m},{j},{n}): {integral}"
                );
            }
        }
    }
    // Without the weight they are not orthogonal: int phi_1^0 phi_3^0 r dr = -sqrt(21)/8.
    let (nodes, weights) = gauss_legendre(10);
    let plain: f64 = nodes
        .iter()
        .zip(&weights)
        .map(|(&r, &w)| {
            w * r * PetersHe::shape_function(0, 1, r) * PetersHe::shape_function(0, 3, r)
        })
        .sum();
    assert!((plain + 21f64.sqrt() / 8.0).abs() < 1e-14, "{plain}");
}

fn gains(model: &PetersHe, x: f64) -> (Vec<f64>, Vec<f64>) {
    let nc = model.cosine_count();
    let ns = model.len() - nc;
    let mut lc = vec![0.0; nc * nc];
    let mut ls = vec![0.0; ns * ns];
    model
        .gain_matrices(x, &mut lc, &mut ls)
        .expect("sizes match");
    (lc, ls)
}

#[test]
fn hover_gain_diagonal_is_three_quarters_five_eighths_twenty_one_thirty_seconds() {
    let model = PetersHe::new(2, 2, &[]).expect("valid");
    let (lc, ls) = gains(&model, 0.0);
    let nc = model.cosine_count();
    let at = |m: usize, j: usize| {
        let i = model.state_index(m, j, StateKind::Cosine).expect("state");
        lc[i * nc + i]
    };
    assert!((at(0, 1) - 0.75).abs() < 1e-15);
    assert!((at(1, 2) - 0.625).abs() < 1e-15);
    assert!((at(0, 3) - 21.0 / 32.0).abs() < 1e-15);
    // Sine block in hover equals the cosine block of the same harmonics.
    let ns = model.len() - nc;
    let i = model.state_index(1, 2, StateKind::Sine).expect("state") - nc;
    assert!((ls[i * ns + i] - 0.625).abs() < 1e-15);
    // The printed eq. 23 (everything under the root) would give sqrt(3/8) for (0,1).
    let printed = 2.0 * 3.0 / (1.0f64 * 2.0 * 4.0 * 1.0).sqrt();
    assert!((printed - 0.75).abs() > 0.5);
}

#[test]
fn hover_gain_matrix_is_the_legendre_integral_of_nu() {
    // L_jn^mm(X = 0) = int_0^1 Pbar_j^m Pbar_n^m nu d nu (Galerkin projection of
    // w = Delta p / 2V); other harmonic pairs vanish in hover.
    let model = PetersHe::new(4, 6, &[]).expect("valid");
    let (nodes, weights) = gauss_legendre(40);
    let (lc, ls) = gains(&model, 0.0);
    let nc = model.cosine_count();
    let ns = model.len() - nc;
    for (block, size, offset) in [(&lc, nc, 0), (&ls, ns, nc)] {
        for row in 0..size {
            for col in 0..size {
                let a = model.states()[offset + row];
                let b = model.states()[offset + col];
                let expected = if a.harmonic == b.harmonic {
                    nodes
                        .iter()
                        .zip(&weights)
                        .map(|(&nu, &w)| {
                            w * nu
                                * legendre_normalized(a.harmonic, a.index, nu)
                                * legendre_normalized(b.harmonic, b.index, nu)
                        })
                        .sum()
                } else {
                    0.0
                };
                let value = block[row * size + col];
                assert!(
                    (value - expected).abs() < 1e-12,
                    "{} x {}: {value} vs {expected}",
                    a.name(),
                    b.name()
                );
            }
        }
    }
}

#[test]
fn three_state_skew_dependence_has_the_pitt_peters_forms() {
    // Pitt-Peters (1981): L = [[1/2, 0, 15pi/64 X], [0, 4/(1+cos chi), 0],
    // [15pi/64 X, 0, 4 cos chi/(1+cos chi)]] / V_T: mean gain independent of skew, mean-to-
    // gradient coupling proportional to tan(chi/2), and the gradients' own gains in the ratio
    // cos chi. The chi used here comes from atan2, independently of the half-angle X.
    let model = PetersHe::new(1, 1, &[]).expect("valid");
    for (mu, lambda) in [(0.05, 0.06), (0.2, 0.05), (0.4, 0.03), (0.3, -0.02)] {
        let chi = f64::atan2(mu, f64::abs(lambda));
        let x = (chi / 2.0).tan();
        let flow = FlowConditions::new(mu, lambda - 0.01).flow_at(0.01);
        assert!(
            (flow.skew_parameter - x).abs() < 1e-15,
            "X {}",
            flow.skew_parameter
        );
        let (lc, ls) = gains(&model, x);
        let (l00, l01, l10, l11) = (lc[0], lc[1], lc[2], lc[3]);
        assert!((l00 - 0.75).abs() < 1e-15);
        let coupling = PI / 10f64.sqrt();
        assert!((l10 - coupling * x).abs() < 1e-15, "{l10}");
        assert!((l01 + 0.5 * coupling * x).abs() < 1e-15, "{l01}");
        let ratio = l11 / ls[0];
        assert!(
            (ratio - chi.cos()).abs() < 1e-14,
            "{ratio} vs {}",
            chi.cos()
        );
        let sine_ratio = ls[0] / 0.625;
        assert!((sine_ratio - 2.0 / (1.0 + chi.cos())).abs() < 1e-14);
    }
}

/// Blade loads of `blades` blades at azimuth `psi0 + 2 pi q / blades`, per unit span over
/// rho Omega^2 R^3, accumulated into tau; returns (C_T, C_Mc, C_Ms) summed independently:
/// C_T = (1/pi) sum_q int L dr, C_Mc/s = (1/pi) sum_q int L r cos/sin psi dr.
fn loads_into(
    model: &PetersHe,
    weights: &[f64],
    blades: usize,
    load: impl Fn(f64, f64) -> f64,
    tau: &mut [f64],
) -> (f64, f64, f64) {
    tau.fill(0.0);
    let (mut ct, mut cmc, mut cms) = (0.0, 0.0, 0.0);
    for q in 0..blades {
        let psi = 0.3 + 2.0 * PI * q as f64 / blades as f64;
        for (i, (&r, &w)) in model.radii().iter().zip(weights).enumerate() {
            let l = load(r, psi);
            model.accumulate_load(tau, i, psi, w, l);
            ct += w * l / PI;
            cmc += w * l * r * psi.cos() / PI;
            cms += w * l * r * psi.sin() / PI;
        }
    }
    (ct, cmc, cms)
}

#[test]
fn apparent_masses_match_pitt_peters_and_carry_the_half() {
    // With a = 0, a' = M^-1 tau / 2. In Pitt-Peters variables lambda_0 = sqrt3 alpha_1^0 and
    // lambda_1c = sqrt(15/2) alpha_2^1 (the coefficients of 1 and rbar cos psi), Pitt-Peters
    // has (8/3pi) lambda_0' = C_T and (16/45pi) lambda_1c' = C_Mc.
    let (radii, weights) = gauss_legendre(12);
    let model = PetersHe::new(2, 3, &radii).expect("valid");
    let mut tau = vec![0.0; model.len()];
    let (ct, cmc, cms) = loads_into(
        &model,
        &weights,
        5,
        |r, psi| 0.02 * r * (1.0 + 0.4 * psi.cos() - 0.3 * psi.sin()),
        &mut tau,
    );
    let flow = FlowConditions::new(0.1, 0.0).flow_at(0.04);
    let zero = vec![0.0; model.len()];
    let mut rate = vec![0.0; model.len()];
    let mut scratch = model.scratch();
    model
        .state_derivative(&zero, &tau, &flow, &mut scratch, &mut rate)
        .expect("regular");
    let mean_rate = 3f64.sqrt() * rate[0];
    let c = model.state_index(1, 2, StateKind::Cosine).expect("state");
    let s = model.state_index(1, 2, StateKind::Sine).expect("state");
    let gradient_c = (7.5f64).sqrt() * rate[c];
    let gradient_s = (7.5f64).sqrt() * rate[s];
    // Gauss with 12 points integrates the polynomial loads exactly: round-off only.
    assert!(
        (ct / mean_rate - 8.0 / (3.0 * PI)).abs() < 1e-13,
        "{}",
        ct / mean_rate
    );
    assert!((cmc / gradient_c - 16.0 / (45.0 * PI)).abs() < 1e-13);
    assert!((cms / gradient_s - 16.0 / (45.0 * PI)).abs() < 1e-13);
    assert!((model.mass_diagonal()[0] - 2.0 / PI).abs() < 1e-16);
}

#[test]
fn steady_mean_inflow_is_momentum_theory_for_every_truncation() {
    let (radii, weights) = gauss_legendre(16);
    for (harmonics, shapes) in [(0, 1), (1, 1), (2, 3), (4, 4), (3, 6)] {
        let model = PetersHe::new(harmonics, shapes, &radii).expect("valid");
        let mut tau = vec![0.0; model.len()];
        let (ct, _, _) = loads_into(
            &model,
            &weights,
            11,
            |r, psi| 0.03 * r * r * (1.0 + 0.3 * psi.sin() + 0.2 * (2.0 * psi).cos()) + 0.01 * r,
            &mut tau,
        );
        for (mu, mu_z) in [
            (0.0, 0.0),
            (0.0, 0.05),
            (0.15, 0.0),
            (0.35, 0.03),
            (0.3, -0.02),
        ] {
            let conditions = FlowConditions::new(mu, mu_z);
            // Identity: at any lambda_0, mean_inflow(L' V^-1 tau/2) = C_T / (2 V_T).
            let trial = conditions.flow_at(0.037);
            let mut scratch = model.scratch();
            let mut states = vec![0.0; model.len()];
            model
                .steady_states(&tau, &trial, &mut scratch, &mut states)
                .expect("sizes");
            let mean = model
                .mean_inflow(&states, &trial, &mut scratch)
                .expect("regular");
            let identity = ct / (2.0 * trial.mean_mass_flow);
            assert!(
                (mean - identity).abs() < 1e-14,
                "{harmonics}x{shapes}: {mean} vs {identity}"
            );

            let (states, flow) = steady(&model, &tau, &conditions);
            let glauert = momentum_inflow(ct, mu, mu_z)
                .expect("momentum holds")
                .induced_inflow;
            assert!(
                (flow.mean_induced_inflow - glauert).abs() < 1e-13,
                "{harmonics}x{shapes} mu {mu} mu_z {mu_z}: {} vs {glauert}",
                flow.mean_induced_inflow
            );
            // The states' own flow parameters agree, and the states are at rest.
            let from_states = model
                .flow_from_states(&states, &conditions, &mut scratch)
                .expect("converges");
            assert!((from_states.mean_induced_inflow - glauert).abs() < 1e-13);
            let mut rate = vec![0.0; model.len()];
            model
                .state_derivative(&states, &tau, &from_states, &mut scratch, &mut rate)
                .expect("regular");
            let largest = rate.iter().fold(0.0_f64, |a, r| a.max(r.abs()));
            assert!(largest < 1e-12, "{harmonics}x{shapes}: rate {largest:e}");
        }
    }
}

#[test]
fn hover_time_constant_of_one_state_model() {
    // One state in hover: (2/pi) a' + V_T(lambda_0(a)) (4/3) a = tau/2 with
    // lambda_0 = (8 / 3 sqrt3) a. Linearized: (2/pi) da' + V (4/3) da = 0, V = 2 lambda_h,
    // so tau = M / (V L^-1) = (2/pi)(3/4) / (2 lambda_h) = 3 / (4 pi lambda_h): 9/8 of the
    // Pitt-Peters 0.4244 / (2 lambda_h).
    let ct: f64 = 0.008;
    let hover = (ct / 2.0).sqrt();
    let model = PetersHe::new(0, 1, &[]).expect("valid");
    let tau = [3f64.sqrt() * ct / 2.0];
    let (states, _) = steady(&model, &tau, &FlowConditions::new(0.0, 0.0));
    let conditions = FlowConditions::new(Dual::new(0.0, 0.0), Dual::new(0.0, 0.0));
    let dual_states = [Dual::var(states[0])];
    let dual_tau = [Dual::new(tau[0], 0.0)];
    let mut scratch = model.scratch();
    let flow = model
        .flow_from_states(&dual_states, &conditions, &mut scratch)
        .expect("converges");
    let mut rate = [Dual::default()];
    model
        .state_derivative(&dual_states, &dual_tau, &flow, &mut scratch, &mut rate)
        .expect("regular");
    let time_constant = -1.0 / rate[0].derivative();
    let expected = 3.0 / (4.0 * PI * hover);
    assert!(rate[0].re.abs() < 1e-14);
    assert!(
        (time_constant - expected).abs() < 1e-9 * expected,
        "{time_constant} vs {expected}"
    );
    let pitt_peters = 8.0 / (3.0 * PI) / (4.0 * hover);
    assert!((time_constant / pitt_peters - 9.0 / 8.0).abs() < 1e-9);
}

#[test]
fn dual_derivatives_of_the_rates_match_central_differences_in_skewed_flow() {
    let (radii, weights) = gauss_legendre(10);
    let model = PetersHe::new(2, 3, &radii).expect("valid");
    let mut tau = vec![0.0; model.len()];
    loads_into(
        &model,
        &weights,
        4,
        |r, psi| 0.02 * r * (1.0 + 0.5 * psi.cos()),
        &mut tau,
    );
    let conditions = FlowConditions::new(0.25, 0.02);
    let (base, _) = steady(&model, &tau, &conditions);
    let n = model.len();
    let rates = |states: &[f64]| {
        let mut scratch = model.scratch();
        let flow = model
            .flow_from_states(states, &conditions, &mut scratch)
            .expect("flow");
        let mut out = vec![0.0; n];
        model
            .state_derivative(states, &tau, &flow, &mut scratch, &mut out)
            .expect("rate");
        out
    };
    let dual_conditions = FlowConditions::new(Dual::new(0.25, 0.0), Dual::new(0.02, 0.0));
    let dual_tau: Vec<Dual> = tau.iter().map(|&t| Dual::new(t, 0.0)).collect();
    let mut scratch = model.scratch::<Dual>();
    for column in [0, 1, 3, 9] {
        let states: Vec<Dual> = base
            .iter()
            .enumerate()
            .map(|(i, &a)| Dual::new(a, if i == column { 1.0 } else { 0.0 }))
            .collect();
        let flow = model
            .flow_from_states(&states, &dual_conditions, &mut scratch)
            .expect("flow");
        let mut out = vec![Dual::default(); n];
        model
            .state_derivative(&states, &dual_tau, &flow, &mut scratch, &mut out)
            .expect("rate");
        let h = 1e-7;
        let (mut plus, mut minus) = (base.clone(), base.clone());
        plus[column] += h;
        minus[column] -= h;
        let (fp, fm) = (rates(&plus), rates(&minus));
        for i in 0..n {
            let fd = (fp[i] - fm[i]) / (2.0 * h);
            // Central-difference error ~ h^2 f''' plus round-off ~ 1e-16 / h.
            assert!(
                (out[i].derivative() - fd).abs() < 1e-7 * (1.0 + fd.abs()),
                "d rate {i} / d a {column}: {} vs {fd}",
                out[i].derivative()
            );
        }
    }
}

/// Exact axial-flow inflow of the linear actuator disk is w = Delta p / (2 V) pointwise. With
/// quadrature in nu (r dr = nu d nu) the load projections of polynomial-in-nu pressures are
/// exact, so the only error left is the truncation.
fn axial_convergence(pressure: impl Fn(f64) -> f64) -> Vec<f64> {
    let (nus, nu_weights) = gauss_legendre(48);
    let radii: Vec<f64> = nus.iter().map(|nu| (1.0 - nu * nu).sqrt()).collect();
    // dr = nu / r d nu.
    let weights: Vec<f64> = nus
        .iter()
        .zip(&nu_weights)
        .zip(&radii)
        .map(|((nu, w), r)| w * nu / r)
        .collect();
    let mass_flow = 0.1;
    let mut errors = Vec::new();
    for shapes in 1..=8 {
        let model = PetersHe::new(0, shapes, &radii).expect("valid");
        let mut tau = vec![0.0; model.len()];
        for (i, (&r, &w)) in radii.iter().zip(&weights).enumerate() {
            // Axisymmetric: the blades together carry 2 pi r Delta p per unit span.
            model.accumulate_load(&mut tau, i, 0.0, w, 2.0 * PI * r * pressure(nus[i]));
        }
        let flow = FlowParams {
            advance_ratio: 0.0,
            axial_ratio: mass_flow,
            mean_induced_inflow: 0.0,
            mean_mass_flow: mass_flow,
            mass_flow,
            skew_parameter: 0.0,
            curvature_c: 0.0,
            curvature_s: 0.0,
            bending_coupling: 0.0,
        };
        let mut scratch = model.scratch();
        let mut states = vec![0.0; model.len()];
        model
            .steady_states(&tau, &flow, &mut scratch, &mut states)
            .expect("sizes");
        // Error norm of the Galerkin projection: int (lambda - exact)^2 sqrt(1-r^2) r dr.
        let error: f64 = nus
            .iter()
            .zip(&nu_weights)
            .enumerate()
            .map(|(i, (&nu, &w))| {
                let exact = pressure(nu) / (2.0 * mass_flow);
                w * nu * nu * (model.inflow_at(&states, i, 0.0) - exact).powi(2)
            })
            .sum::<f64>()
            .sqrt();
        errors.push(error);
    }
    errors
}

#[test]
fn axial_inflow_converges_monotonically_as_shape_functions_are_added() {
    // Elliptic pressure Delta p = nu: only tau_1^0 is loaded, so every truncation gets the
    // exact Galerkin coefficients and the error is a Bessel tail: strictly decreasing.
    let elliptic = axial_convergence(|nu| nu);
    // Uniform pressure: exact inflow uniform, C_T / (2 V) (momentum theory).
    let uniform = axial_convergence(|_| 1.0);
    for errors in [&elliptic, &uniform] {
        for pair in errors.windows(2) {
            assert!(pair[1] < pair[0], "not decreasing: {errors:?}");
        }
    }
    println!("elliptic {elliptic:?}\nuniform {uniform:?}");
    assert!(elliptic[7] < 0.05 * elliptic[0]);
    assert!(uniform[7] < 0.3 * uniform[0]);
}
