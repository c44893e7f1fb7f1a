//! Peters-He inflow costs: one inflow evaluation (the model alone: mean-inflow solve, gain
//! factorization and state rates; and the whole coupled residual with the inflow at every
//! blade station), and one rotor revolution of the time simulation (36 RK4 steps with the
//! auto-pilot), for the paper's 2 x 3 (15 states) and a 4 x 4 (36 states) truncation, with wake
//! bending (K_R = 1.5), on the baseline aircraft (modal wing).

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use tiltsweep::analysis::simulate::{
    AutopilotGains, SimulationSettings, TiltSchedule, simulate_from,
};
use tiltsweep::analysis::trim::{TrimSettings, trim};
use tiltsweep::model::aircraft::{AircraftSpec, InflowModelKind};
use tiltsweep::model::inflow::{FlowConditions, WakeBending};
use tiltsweep::model::system::{FlightCondition, Model};

fn model(harmonics: usize, shapes: usize) -> Model {
    let (mut spec, base) =
        AircraftSpec::load(std::path::Path::new("assets/aircraft/baseline.toml"))
            .expect("baseline aircraft");
    spec.inflow.model = InflowModelKind::PetersHe;
    spec.inflow.harmonics = harmonics;
    spec.inflow.shape_functions = shapes;
    spec.inflow.wake_bending = 1.5;
    Model::new(&spec, &base).expect("model")
}

fn bench_inflow(c: &mut Criterion) {
    let mut group = c.benchmark_group("inflow");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for (harmonics, shapes) in [(2_usize, 3_usize), (4, 4)] {
        let m = model(harmonics, shapes);
        let states = m.layout.n_first();
        let cond = FlightCondition {
            tilt_rad: 30f64.to_radians(),
            tilt_rate_rad_s: 18f64.to_radians(),
            tilt_accel_rad_s2: 0.0,
            speed_ratio: 0.3,
            uniform_inflow: 0.0,
        };
        let ct = m.spec.target_thrust_coefficient();
        let steady = FlightCondition::steady(30.0, 0.3);
        let sol = trim(&m, &steady, ct, &TrimSettings::from_model(&m), None).expect("trim");
        let x = sol.states.col_as_slice(0).to_vec();
        let xdot = vec![0.0; x.len()];

        // The inflow model alone at the trimmed inflow states.
        let ph = m.inflow.peters_he().expect("Peters-He model");
        let start = m.layout.inflow_index(0);
        let a = &x[start..start + ph.len()];
        let mut scratch = ph.scratch::<f64>();
        let tau: Vec<f64> = (0..ph.len()).map(|i| 1e-3 / (1.0 + i as f64)).collect();
        let mut rates = vec![0.0; ph.len()];
        let conditions = FlowConditions::new(cond.advance_ratio(), cond.axial_ratio())
            .with_wake_bending(WakeBending::with_coefficient(1.5), 0.006, 0.0, 0.0, 0.0);
        group.bench_function(
            format!("peters_he_{harmonics}x{shapes}_{states}_states"),
            |b| {
                b.iter(|| {
                    let flow = ph
                        .flow_from_states(black_box(a), &conditions, &mut scratch)
                        .expect("flow");
                    ph.state_derivative(a, &tau, &flow, &mut scratch, &mut rates)
                        .expect("rates");
                    black_box(&rates);
                });
            },
        );

        // The coupled residual (blade loop with the inflow at every station).
        let mut residual_scratch = m.residual_scratch::<f64>();
        let mut out = vec![0.0; x.len()];
        group.bench_function(
            format!("residual_{harmonics}x{shapes}_{states}_states"),
            |b| {
                b.iter(|| {
                    m.residual_with(
                        &cond,
                        &sol.controls,
                        0.3,
                        black_box(&x),
                        &xdot,
                        &mut out,
                        &mut residual_scratch,
                    )
                    .expect("residual");
                    black_box(&out);
                });
            },
        );

        // One revolution of time simulation from the trimmed state.
        let settings = SimulationSettings {
            speed_ratio: 0.3,
            schedule: TiltSchedule::constant(30.0),
            target_thrust_coefficient: ct,
            gains: AutopilotGains::default(),
            steps_per_rev: 36,
            duration_s: 2.0 * std::f64::consts::PI / m.rotor.omega_rad_s * (35.5 / 36.0),
            record_every: 36,
        };
        group.bench_function(
            format!("simulate_1rev_{harmonics}x{shapes}_{states}_states"),
            |b| {
                b.iter(|| {
                    black_box(
                        simulate_from(&m, &settings, Some((&x, sol.controls))).expect("simulate"),
                    );
                });
            },
        );
    }
    group.finish();
}

criterion_group!(benches, bench_inflow);
criterion_main!(benches);
