//! Monodromy of 33- and 87-state periodic systems (a modal wing; the paper's finite-element
//! wing with 15 inflow states) for each integrator at a realistic step count, with the achieved
//! GFLOP/s.
//!
//! Flop count (reported by `MonodromyReport::flops`): 2 n^3 per n x n x n matrix product, and per
//! matrix exponential 2/3 n^3 for the LU factorization plus 2 n^3 for the triangular solves;
//! element-wise work (A(t) evaluation, axpys) is not counted. RK4: 4 products per step;
//! Magnus 4: 2 (commutator) + exponential + 1; Magnus 6: 6 (three commutators) + exponential + 1.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use tiltsweep::stability::test_systems::RandomPeriodicSystem;
use tiltsweep::stability::{
    Integrator, MonodromyOptions, MonodromyWorkspace, StepControl, monodromy,
};

fn bench_monodromy(c: &mut Criterion) {
    let mut group = c.benchmark_group("monodromy");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for dim in [33_usize, 87] {
        let system = RandomPeriodicSystem::new(dim, 11, 1.0);
        // Realistic step counts (not tuned to an accuracy target here).
        for (integrator, steps) in [
            (Integrator::Rk4, 256),
            (Integrator::Magnus4, 64),
            (Integrator::Magnus6, 32),
        ] {
            let options = MonodromyOptions {
                integrator,
                steps: StepControl::Fixed(steps),
                record_trajectory: false,
                ..MonodromyOptions::default()
            };
            let mut ws = MonodromyWorkspace::new(dim);
            let report = monodromy(&system, &options, &mut ws).expect("monodromy");
            let flops = report.flops;
            // Time one call outside criterion to print GFLOP/s alongside its statistics.
            let reps = 5;
            let start = std::time::Instant::now();
            for _ in 0..reps {
                monodromy(&system, &options, &mut ws).expect("monodromy");
            }
            let secs = start.elapsed().as_secs_f64() / f64::from(reps);
            println!(
                "monodromy n={dim} {integrator:?} steps={steps}: {:.3} ms, {:.1} GFLOP/s \
                 ({} products, Padé degree <= {}, squarings <= {})",
                secs * 1e3,
                flops / secs * 1e-9,
                report.matrix_products,
                report.max_pade_degree,
                report.max_squarings
            );
            group.throughput(Throughput::Elements(flops as u64));
            group.bench_function(format!("n{dim}/{integrator:?}/{steps}"), |b| {
                b.iter(|| monodromy(black_box(&system), &options, &mut ws).expect("monodromy"));
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench_monodromy);
criterion_main!(benches);
