//! Peters-He dynamic inflow (with wake bending) coupled into the rotor residual: trim limits
//! against momentum theory, wake bending's switch and normalization seen through the residual,
//! and exact (dual-number) Jacobians against central differences.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::{baseline_text, load_baseline};
use tiltsweep::analysis::linearize::{
    JacobianScratch, central_difference_jacobians, jacobians, max_abs, max_abs_difference,
};
use tiltsweep::analysis::simulate::Dynamics;
use tiltsweep::analysis::trim::{TrimSettings, momentum_inflow, trim};
use tiltsweep::model::aircraft::{AircraftSpec, InflowModelKind};
use tiltsweep::model::system::{Controls, FlightCondition, Model};
use tiltsweep::stability::mbc::MbcHarmonic;

fn spec(harmonics: usize, shapes: usize, wake_bending: f64) -> (AircraftSpec, std::path::PathBuf) {
    let (mut spec, base) = load_baseline();
    spec.dofs.wing = false;
    spec.inflow.model = InflowModelKind::PetersHe;
    spec.inflow.harmonics = harmonics;
    spec.inflow.shape_functions = shapes;
    spec.inflow.wake_bending = wake_bending;
    (spec, base)
}

fn model(harmonics: usize, shapes: usize, wake_bending: f64) -> Model {
    let (spec, base) = spec(harmonics, shapes, wake_bending);
    Model::new(&spec, &base).unwrap()
}

/// The layout carries the module's state names; 2 x 3 gives the paper's 15 states.
#[test]
fn layout_has_the_named_inflow_states() {
    let m = model(2, 3, 0.0);
    assert_eq!(m.layout.n_first(), 15);
    let names = m.layout.state_names();
    let first = m.layout.inflow_index(0);
    assert_eq!(names[first], "inflow.alpha_1^0");
    assert!(names.iter().any(|n| n == "inflow.beta_2^1"));
    assert_eq!(names.len(), m.n_states());
}

/// Trim in hover and in axial flow (isotropic rotor: the multi-blade state is constant, so C_T
/// and lambda_0 are too): the mean inflow is Glauert's `C_T / (2 V_T)` for every truncation.
/// Tolerance: trim tolerance 1e-9 on the inflow rows, divided by `2 V_T ~ 0.1`, plus the
/// collocation's exactness for the constant orbit.
#[test]
fn trimmed_mean_inflow_is_momentum_theory_in_axial_flow() {
    let mut worst: f64 = 0.0;
    for (harmonics, shapes) in [(1, 1), (2, 3)] {
        let m = model(harmonics, shapes, 0.0);
        let ct = m.spec.target_thrust_coefficient();
        for (tilt, speed) in [(0.0, 0.0), (90.0, 0.3)] {
            let cond = FlightCondition::steady(tilt, speed);
            let sol = trim(&m, &cond, ct, &TrimSettings::from_model(&m), None).unwrap();
            for o in &sol.outputs {
                let lam = momentum_inflow(
                    o.thrust_coefficient,
                    cond.advance_ratio(),
                    cond.axial_ratio(),
                )
                .unwrap();
                worst = worst.max((o.inflow_mean - lam).abs());
                assert!(
                    (o.inflow_mean - lam).abs() < 2e-8,
                    "{harmonics}x{shapes} tilt {tilt} speed {speed}: {} vs momentum {lam}",
                    o.inflow_mean
                );
            }
            let mean_ct = sol
                .outputs
                .iter()
                .map(|o| o.thrust_coefficient)
                .sum::<f64>()
                / sol.outputs.len() as f64;
            assert!((mean_ct - ct).abs() < 1e-8 * m.spec.solidity());
        }
    }
    println!("trimmed lambda_0 vs momentum theory: worst {worst:e}");
}

/// Edgewise flight (tilt 0, V/(Omega R) = 0.2): the 1 x 1 model's period-mean `2 V_T lambda_0`
/// equals the period-mean C_T (the (0,1) row averaged over the orbit), the steady momentum
/// balance; the momentum model trims to the momentum value of its own C_T.
#[test]
fn one_by_one_edgewise_trim_satisfies_the_momentum_balance() {
    let m = model(1, 1, 0.0);
    let ct = m.spec.target_thrust_coefficient();
    let cond = FlightCondition::steady(0.0, 0.2);
    let sol = trim(&m, &cond, ct, &TrimSettings::from_model(&m), None).unwrap();
    let mu = cond.advance_ratio();
    let n = sol.outputs.len() as f64;
    let balance = sol
        .outputs
        .iter()
        .map(|o| {
            let lam = o.inflow_mean + cond.axial_ratio();
            2.0 * o.inflow_mean * (mu * mu + lam * lam).sqrt() - o.thrust_coefficient
        })
        .sum::<f64>()
        / n;
    assert!(
        balance.abs() < 1e-9,
        "period-mean momentum balance {balance}"
    );
    let lam_momentum = momentum_inflow(ct, mu, 0.0).unwrap();
    let mean_lam = sol.outputs.iter().map(|o| o.inflow_mean).sum::<f64>() / n;
    // The 3/rev ripple of lambda_0 shifts the mean only at second order in its amplitude.
    assert!(
        ((mean_lam - lam_momentum) / lam_momentum).abs() < 1e-3,
        "{mean_lam} vs {lam_momentum}"
    );
}

fn sample_state(m: &Model, seed: f64) -> (Vec<f64>, Vec<f64>) {
    let n = m.n_states();
    let cond = FlightCondition::steady(30.0, 0.3);
    let ct = m.spec.target_thrust_coefficient();
    let lam = momentum_inflow(ct, cond.advance_ratio(), cond.axial_ratio()).unwrap();
    let mut x = vec![0.0; n];
    m.set_momentum_inflow_states(&cond, ct, lam, &mut x)
        .unwrap();
    let mut xdot = vec![0.0; n];
    for i in 0..n {
        let s = ((i as f64 + 1.0) * seed).sin();
        x[i] += 0.01 * s;
        xdot[i] = 0.003 * ((i as f64 + 2.0) * seed).cos();
    }
    (x, xdot)
}

fn tilting(speed: f64) -> FlightCondition {
    FlightCondition {
        tilt_rad: 30f64.to_radians(),
        tilt_rate_rad_s: 18f64.to_radians(),
        tilt_accel_rad_s2: 0.0,
        speed_ratio: speed,
        uniform_inflow: 0.0,
    }
}

/// Wake bending with zero curvature (no shaft rate, tip-path plane at rest) is bit-for-bit the
/// model without it; with a tilt rate the inflow rows differ.
#[test]
fn wake_bending_off_reproduces_the_no_bending_residual() {
    let off = model(2, 3, 0.0);
    let on = model(2, 3, 1.5);
    let (mut x, xdot) = sample_state(&off, 0.7);
    let controls = Controls {
        collective: 0.2,
        cyclic_cos: 0.01,
        cyclic_sin: -0.02,
        ..Default::default()
    };
    let n = off.n_states();
    let (mut r_off, mut r_on) = (vec![0.0; n], vec![0.0; n]);
    // Curvature zero: no tilt rate, no wing, beta_1c' = beta_1s' = 0.
    for harmonic in [MbcHarmonic::Cos(1), MbcHarmonic::Sin(1)] {
        let i = off.layout.flap_index(harmonic).unwrap();
        x[off.layout.rate_index(i)] = 0.0;
    }
    let still = FlightCondition::steady(30.0, 0.3);
    off.residual(&still, &controls, 0.4, &x, &xdot, &mut r_off)
        .unwrap();
    on.residual(&still, &controls, 0.4, &x, &xdot, &mut r_on)
        .unwrap();
    assert_eq!(r_off, r_on);
    // Tilting: only the inflow rows change.
    let cond = tilting(0.3);
    off.residual(&cond, &controls, 0.4, &x, &xdot, &mut r_off)
        .unwrap();
    on.residual(&cond, &controls, 0.4, &x, &xdot, &mut r_on)
        .unwrap();
    let first = off.layout.inflow_index(0);
    assert_eq!(r_off[..first], r_on[..first]);
    assert!(
        r_off[first..]
            .iter()
            .zip(&r_on[first..])
            .any(|(a, b)| (a - b).abs() > 1e-6)
    );
}

/// Exact Jacobians (dual numbers) of the coupled Peters-He residual with wake bending, skewed
/// flow and a tilt rate, against central differences (step 1e-6: truncation ~1e-12, round-off
/// ~1e-10 relative; the mean-inflow implicit step's own central difference ~1e-9 relative).
#[test]
fn peters_he_jacobian_matches_central_differences() {
    let m = model(2, 3, 1.5);
    let (x, xdot) = sample_state(&m, 1.3);
    let controls = Controls {
        collective: 0.25,
        cyclic_cos: 0.02,
        cyclic_sin: -0.01,
        ..Default::default()
    };
    let cond = tilting(0.3);
    let mut scratch = JacobianScratch::default();
    let exact = jacobians(&m, &cond, &controls, 0.9, &x, &xdot, false, &mut scratch).unwrap();
    let (d_state, d_rate) =
        central_difference_jacobians(&m, &cond, &controls, 0.9, &x, &xdot, 1e-6).unwrap();
    let err_state = max_abs_difference(&exact.d_state, &d_state);
    let err_rate = max_abs_difference(&exact.d_rate, &d_rate);
    println!(
        "dG/dx error {:e} of {:e}, dG/dx' error {:e} of {:e}",
        err_state,
        max_abs(&d_state),
        err_rate,
        max_abs(&d_rate)
    );
    assert!(
        err_state < 1e-6 * max_abs(&d_state),
        "dG/dx: {err_state} vs scale {}",
        max_abs(&d_state)
    );
    assert!(
        err_rate < 1e-6 * max_abs(&d_rate),
        "dG/dx': {err_rate} vs scale {}",
        max_abs(&d_rate)
    );
}

/// The compressed assembly of `E = dG/dx'` in the time simulation equals one dual evaluation
/// per column, exactly, for the Peters-He and the momentum model.
#[test]
fn compressed_rate_jacobian_equals_the_full_one() {
    let (mut momentum_spec, base) = spec(2, 3, 0.0);
    momentum_spec.inflow.model = InflowModelKind::Momentum;
    let models = [model(2, 3, 1.5), Model::new(&momentum_spec, &base).unwrap()];
    for m in &models {
        let (x, _) = sample_state(m, 0.3);
        let controls = Controls {
            collective: 0.25,
            cyclic_cos: 0.02,
            cyclic_sin: -0.01,
            ..Default::default()
        };
        let cond = tilting(0.3);
        let mut d = Dynamics::new(m);
        let full = d.full_rate_jacobian(&cond, &controls, 0.2, &x).unwrap();
        let compressed = d
            .compressed_rate_jacobian(&cond, &controls, 0.2, &x)
            .unwrap();
        assert_eq!(max_abs_difference(&full, &compressed), 0.0);
    }
}

/// Keller's normalization seen through the coupled model: in hover with a steady shaft pitch
/// rate `q` (a frozen pylon tilt rate: tilting forward at `alpha_p'` pitches the shaft nose
/// down, `q = -alpha_p'`), trimmed to the same thrust and to a tip-path plane fixed to the
/// shaft (so `beta_1c' = 0` and `kappa_c = (q/Omega) / lambda_0`), wake bending changes the
/// first-harmonic inflow (the coefficient of `rbar cos psi`, `sqrt(15/2) alpha_2^1`) by
/// `K_R q / Omega`, and the lateral one not at all.
///
/// The trim also moves the cyclic to keep the tip-path plane on the shaft, but the flap
/// equation of the gimballed rotor fixes the first-harmonic flap moment, so the first-harmonic
/// loads barely change (measured: 7e-7 relative). Tolerance 1e-5 relative: the trim tolerance
/// 1e-9 on the inflow rows over their mass flow `2 lambda_0 ~ 0.1` is 1e-8 in `alpha`, 2.5e-6
/// of `K_R q / Omega = 4.2e-3`.
#[test]
fn wake_bending_normalization_in_hover_through_the_residual() {
    let tilt_rate_rad_s = 0.2;
    let mut results = Vec::new();
    for k_r in [0.0, 1.0] {
        let (mut s, base) = spec(1, 1, k_r);
        s.dofs.lag = false;
        let m = Model::new(&s, &base).unwrap();
        let cond = FlightCondition {
            tilt_rad: 0.0,
            tilt_rate_rad_s,
            tilt_accel_rad_s2: 0.0,
            speed_ratio: 0.0,
            uniform_inflow: 0.0,
        };
        let ct = m.spec.target_thrust_coefficient();
        let sol = trim(&m, &cond, ct, &TrimSettings::from_model(&m), None).unwrap();
        let names = m.layout.state_names();
        let cosine = names.iter().position(|n| n == "inflow.alpha_2^1").unwrap();
        let sine = names.iter().position(|n| n == "inflow.beta_2^1").unwrap();
        let mean = |i: usize| sol.mean_state(i);
        results.push((
            mean(cosine) * 7.5f64.sqrt(),
            mean(sine) * 7.5f64.sqrt(),
            m.rotor.omega_rad_s,
        ));
    }
    let q_per_rev = -tilt_rate_rad_s / results[0].2;
    let change_c = results[1].0 - results[0].0;
    let change_s = results[1].1 - results[0].1;
    println!(
        "lambda_1c change {change_c:e}, K_R q/Omega {q_per_rev:e}, lambda_1s change {change_s:e}"
    );
    assert!(
        (change_c - q_per_rev).abs() < 1e-5 * q_per_rev.abs(),
        "lambda_1c change {change_c} vs K_R q/Omega = {q_per_rev}"
    );
    assert!(
        change_s.abs() < 1e-5 * q_per_rev.abs(),
        "lambda_1s change {change_s}"
    );
}

/// Axial flow (tilt 90 deg): the isotropic three-bladed rotor's multi-blade system is time
/// invariant, so `A(psi)` is constant and the Floquet modes (inflow modes included, labelled
/// `inflow.*`) are its eigenvalues: damping `-Re(lambda) Omega` (1/s) for every eigenvalue.
/// Harmonics 0 and 1 only: with three blades the second inflow harmonic meets the first blade
/// harmonic at `1 + 2 = N_b` and makes `A(psi)` 3/rev periodic even in axial flow (the sum
/// `sum_i cos(psi_i) cos(2 psi_i) = (3/2) cos(3 psi)`), so the 2 x 3 system is not constant.
/// Tolerances: `A(psi)` varies only by the trim's collocation residual (1e-9); the Magnus
/// integrator is exact for a constant system, so the exponents agree to round-off in `log`
/// of the multipliers (1e-9 relative to the largest damping).
#[test]
fn axial_flow_floquet_modes_are_the_constant_coefficient_eigenvalues() {
    use tiltsweep::analysis::modes::sample_state_matrices;
    use tiltsweep::analysis::modes::{PointSettings, PointWorkspace, analyze_point};
    use tiltsweep::stability::floquet::FloquetWorkspace;
    // Rigid wing: with the elastic wing A(psi) varies by ~2.5e-5 of its scale even with
    // momentum inflow (a property of the wing coupling, not of the inflow).
    let m = model(1, 3, 1.5);
    let ct = m.spec.target_thrust_coefficient();
    let cond = FlightCondition::steady(90.0, 0.3);
    let settings = PointSettings::for_model(&m);
    let mut ws = PointWorkspace::new(&m);
    let point = analyze_point(&m, &cond, ct, &settings, None, &mut ws).unwrap();
    let samples =
        sample_state_matrices(&m, &point.trim, 6, &mut JacobianScratch::default()).unwrap();
    let scale = max_abs(&samples[0]);
    for a in &samples[1..] {
        assert!(max_abs_difference(a, &samples[0]) < 1e-7 * scale);
    }
    let mut eig = FloquetWorkspace::new(m.n_states());
    eig.eigen(samples[0].as_ref()).unwrap();
    let omega = m.rotor.omega_rad_s;
    let mut expected: Vec<f64> = eig
        .eigenvalues()
        .iter()
        .filter(|l| l.im >= 0.0)
        .map(|l| -l.re * omega)
        .collect();
    let mut got: Vec<f64> = point.modes.iter().map(|mode| mode.damping_per_s).collect();
    expected.sort_by(f64::total_cmp);
    got.sort_by(f64::total_cmp);
    assert_eq!(expected.len(), got.len());
    let largest = expected.iter().fold(0.0_f64, |acc, d| acc.max(d.abs()));
    let worst = expected
        .iter()
        .zip(&got)
        .fold(0.0_f64, |acc, (e, g)| acc.max((e - g).abs()));
    println!("axial Floquet: worst damping difference {worst:e} of {largest:e} 1/s");
    for (e, g) in expected.iter().zip(&got) {
        assert!(
            (e - g).abs() < 1e-9 * largest,
            "damping {g} vs eigenvalue {e}"
        );
    }
    assert!(
        point
            .modes
            .iter()
            .any(|mode| mode.label.starts_with("inflow.")),
        "some modes are labelled as inflow modes"
    );
}

/// `[inflow]` keys are validated with file, key path and value.
#[test]
fn inflow_keys_are_validated() {
    let text = baseline_text();
    // Replace the whole `[inflow]` table of the baseline, whatever keys it has.
    let with = |inflow: &str| {
        let start = text.find("[inflow]").expect("baseline has [inflow]");
        let end = text[start + 1..]
            .find("\n[")
            .map_or(text.len(), |i| start + 1 + i);
        format!("{}{inflow}\n{}", &text[..start], &text[end..])
    };
    let cases = [
        (
            "[inflow]\nmodel = \"peters_he\"\nharmonics = 20",
            "inflow.harmonics",
            "20",
        ),
        (
            "[inflow]\nmodel = \"peters_he\"\nshape_functions = 0",
            "inflow.shape_functions",
            "0",
        ),
        (
            "[inflow]\nmodel = \"momentum\"\nwake_bending = 1.5",
            "inflow.wake_bending",
            "1.5",
        ),
        (
            "[inflow]\nmodel = \"peters_he\"\nwake_bending = 40.0",
            "inflow.wake_bending",
            "40",
        ),
    ];
    for (inflow, key, value) in cases {
        let err = AircraftSpec::parse(&with(inflow), "plane.toml").unwrap_err();
        let issue = err.issues.iter().find(|i| i.key == key).expect(key);
        assert_eq!(issue.file, "plane.toml");
        assert!(issue.value.starts_with(value), "{key}: {}", issue.value);
    }
    let ok = AircraftSpec::parse(
        &with("[inflow]\nmodel = \"peters_he\"\nharmonics = 4\nshape_functions = 4\nwake_bending = 1.5"),
        "plane.toml",
    )
    .unwrap();
    assert_eq!(ok.inflow.model, InflowModelKind::PetersHe);
    assert_eq!(
        ok.inflow.wake_bending_model().coupling(),
        2.0 * 10f64.sqrt() / 15.0 * 1.5
    );
}

/// Tilt 0, V/(Omega R) 0.55, a state with the tip-path plane at rest (`beta_1c' = beta_1s' = 0`,
/// no tilt rate, rigid wing: zero curvature, so both readings have the same flow): the part of
/// the Jacobian's flap-rate columns that wake bending adds (against `K_R = 0`) is, with the
/// resultant transport, exactly `(lambda_0 + mu_z) / V_T` times that of eq. 27 as printed, since
/// the curvature is the rate over `V_T` instead of over `lambda_0 + mu_z` (docs/MODEL.md).
/// At 0.55 that factor is about 0.01: the wake-bending case is the `K_R = 0` case up to a
/// feedback of 1% of the printed form's.
#[test]
fn resultant_transport_scales_the_flap_rate_feedback_by_lambda_over_v_t() {
    use tiltsweep::model::inflow::{FlowConditions, InflowModel, WakeTransport};
    let (resultant_spec, base) = spec(2, 3, 1.0);
    let mut axial_spec = resultant_spec.clone();
    axial_spec.inflow.wake_bending_transport = WakeTransport::Axial;
    let off = model(2, 3, 0.0);
    let resultant = Model::new(&resultant_spec, &base).unwrap();
    let axial = Model::new(&axial_spec, &base).unwrap();
    let (mut x, xdot) = sample_state(&off, 0.7);
    for harmonic in [MbcHarmonic::Cos(1), MbcHarmonic::Sin(1)] {
        let i = off.layout.flap_index(harmonic).unwrap();
        x[off.layout.rate_index(i)] = 0.0;
    }
    let controls = Controls {
        collective: 0.2,
        cyclic_cos: 0.01,
        cyclic_sin: -0.02,
        ..Default::default()
    };
    let cond = FlightCondition::steady(0.0, 0.55);
    assert_eq!(cond.axial_ratio(), 0.0);
    let mut scratch = JacobianScratch::default();
    let mut jac = |m: &Model| {
        jacobians(m, &cond, &controls, 0.4, &x, &xdot, false, &mut scratch)
            .unwrap()
            .derivatives
            .d_state
    };
    let (j_off, j_res, j_ax) = (jac(&off), jac(&resultant), jac(&axial));
    // The flow at this state: lambda_0 from the inflow states (no curvature).
    let InflowModel::PetersHe { model: ph, .. } = &off.inflow else {
        panic!("Peters-He")
    };
    let first = off.layout.inflow_index(0);
    let flow = ph
        .flow_from_states(
            &x[first..first + ph.len()],
            &FlowConditions::new(cond.advance_ratio(), cond.axial_ratio()),
            &mut ph.scratch(),
        )
        .unwrap();
    let lambda = flow.mean_induced_inflow + cond.axial_ratio();
    let factor = lambda / lambda.hypot(cond.advance_ratio());
    assert!(
        lambda > 0.0 && factor < 0.2,
        "lambda {lambda}, factor {factor}"
    );
    for harmonic in [MbcHarmonic::Cos(1), MbcHarmonic::Sin(1)] {
        let j = off
            .layout
            .rate_index(off.layout.flap_index(harmonic).unwrap());
        let scale = (0..off.n_states())
            .map(|i| (j_ax[(i, j)] - j_off[(i, j)]).abs())
            .fold(0.0, f64::max);
        assert!(
            scale > 1e-3,
            "{harmonic:?}: no wake-bending feedback ({scale:e})"
        );
        for i in 0..off.n_states() {
            let printed = j_ax[(i, j)] - j_off[(i, j)];
            let ours = j_res[(i, j)] - j_off[(i, j)];
            // Dual-number derivatives of the same expressions: round-off of the columns.
            assert!(
                (ours - factor * printed).abs() < 1e-10 * scale,
                "{harmonic:?} row {i}: {ours:e} vs {factor} x {printed:e}"
            );
        }
    }
}
