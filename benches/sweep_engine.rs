//! Parallel efficiency of the sweep engine on a 19 x 13 tilt x speed grid, 1 and 2 threads,
//! with a CPU-bound synthetic evaluator (no model): per point, a damped oscillator integrated
//! by RK4 over a number of steps that grows with speed, so that costs vary over the grid as the
//! real trim and Floquet costs do, and warm-started points take half the steps.
//!
//! Needs `[[bench]] name = "sweep_engine" harness = false` in Cargo.toml.
//! Efficiency on 2 cores = time(1 thread) / (2 x time(2 threads)).

use std::collections::BTreeMap;
use std::hint::black_box;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use tiltsweep::sweep::input::grid::{Axis, Grid, GridPoint, SpeedUnit};
use tiltsweep::sweep::running::engine::{
    EngineOptions, PointEvaluator, PointFailure, PointSolution, WarmStart, run_sweep,
};
use tiltsweep::sweep::running::record::TrimRecord;

struct Oscillator;

impl PointEvaluator for Oscillator {
    type Scratch = [f64; 2];
    fn new_scratch(&self) -> [f64; 2] {
        [0.0; 2]
    }
    fn evaluate(
        &self,
        point: &GridPoint,
        warm_start: Option<&WarmStart>,
        state: &mut [f64; 2],
    ) -> Result<PointSolution, PointFailure> {
        let base = 20_000.0 * (1.0 + 2.0 * point.speed.value);
        let steps = if warm_start.is_some() {
            base * 0.5
        } else {
            base
        } as usize;
        let (omega, zeta, h) = (1.0 + point.tilt_deg / 90.0, 0.05, 1e-3);
        *state = [1.0, 0.0];
        let f = |s: [f64; 2]| [s[1], -2.0 * zeta * omega * s[1] - omega * omega * s[0]];
        for _ in 0..steps {
            let s = *state;
            let k1 = f(s);
            let k2 = f([s[0] + 0.5 * h * k1[0], s[1] + 0.5 * h * k1[1]]);
            let k3 = f([s[0] + 0.5 * h * k2[0], s[1] + 0.5 * h * k2[1]]);
            let k4 = f([s[0] + h * k3[0], s[1] + h * k3[1]]);
            for i in 0..2 {
                state[i] = s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        Ok(PointSolution {
            trim: TrimRecord {
                collective_deg: state[0],
                cyclic_cos_deg: 0.0,
                cyclic_sin_deg: 0.0,
                thrust_coefficient: 0.0,
                coning_deg: 0.0,
                inflow_mean: 0.0,
                iterations: steps as u32,
                residual_norm: 0.0,
                extras: BTreeMap::new(),
            },
            modes: Vec::new(),
            warm: WarmStart(vec![state[0]]),
            timings_s: BTreeMap::new(),
            floquet: None,
        })
    }
}

fn grid() -> Grid {
    Grid {
        cases: vec!["baseline".into()],
        speed_unit: SpeedUnit::SpeedRatio,
        axes: vec![
            Axis {
                name: "tilt_deg".into(),
                values: (0..19).map(|i| 5.0 * f64::from(i)).collect(),
            },
            Axis {
                name: "speed_ratio".into(),
                values: (0..13).map(|i| 0.05 * f64::from(i)).collect(),
            },
        ],
    }
}

fn bench(c: &mut Criterion) {
    let g = grid();
    let mut group = c.benchmark_group("sweep_19x13");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    for threads in [1, 2] {
        group.bench_function(format!("{threads}_threads"), |b| {
            b.iter(|| {
                let options = EngineOptions {
                    threads,
                    keep_records: false,
                    ..EngineOptions::default()
                };
                let run = run_sweep(
                    &Oscillator,
                    &g,
                    &options,
                    &[],
                    &AtomicBool::new(false),
                    &|r| {
                        black_box(r);
                        Ok(())
                    },
                    &|_| {},
                );
                black_box(run.map_or(0, |r| r.evaluated))
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
