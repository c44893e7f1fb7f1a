//! The full Floquet step of one point (period average and its modes, Magnus-6 monodromy with
//! the recorded trajectory, eigen-analysis of Phi(T), frequency resolution) on the A(psi)
//! samples of the baseline aircraft: modal (19 states), modal + Peters-He (33), beam (73) and
//! beam + Peters-He (87), at alpha_p = 30 deg, V/(Omega R) = 0.4.
//!
//! Two modes:
//! - `cargo bench --bench floquet_step`: criterion, the step at the count the default accuracy
//!   control chooses, and the monodromy alone at that count (with the achieved GFLOP/s).
//! - `cargo bench --bench floquet_step -- --export FILE.json [--steps N] [--repeats R]`: the
//!   timing mode of `benches/scipy_floquet.py`. Reads A(psi) from a `tiltsweep linearize
//!   --export` file, runs the same step R times with N fixed steps (default: the count the
//!   accuracy control chooses) and prints one JSON line: states, steps, mean and best seconds
//!   per step (wall clock, and the thread's CPU time), and the characteristic exponents (principal, per rev) of every multiplier.

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group};
use faer::{Mat, Par};
use tiltsweep::analysis::linearize::JacobianScratch;
use tiltsweep::analysis::modes::{PointSettings, sample_state_matrices};
use tiltsweep::analysis::trim::trim;
use tiltsweep::model::aircraft::{AircraftSpec, InflowModelKind};
use tiltsweep::model::system::{FlightCondition, Model};
use tiltsweep::stability::{
    FloquetOptions, FloquetWorkspace, Integrator, MonodromyOptions, MonodromyWorkspace,
    SampledPeriodicSystem, StepControl, analyze, monodromy,
};

/// The A(psi) samples of one aircraft at the benchmark condition.
fn system_of(file: &str, peters_he: bool) -> (SampledPeriodicSystem, f64) {
    let (mut spec, base) = AircraftSpec::load(Path::new(file)).expect("aircraft");
    if peters_he {
        spec.inflow.model = InflowModelKind::PetersHe;
    }
    let model = Model::new(&spec, &base).expect("model");
    let settings = PointSettings::for_model(&model);
    let cond = FlightCondition::steady(30.0, 0.4);
    let sol = trim(
        &model,
        &cond,
        spec.target_thrust_coefficient(),
        &settings.trim,
        None,
    )
    .expect("trim");
    let mut scratch = JacobianScratch::default();
    let samples = sample_state_matrices(&model, &sol, settings.azimuth_samples, &mut scratch)
        .expect("samples");
    (
        SampledPeriodicSystem::from_samples(sol.period, &samples).expect("system"),
        model.rotor.omega_rad_s,
    )
}

fn options(steps: StepControl) -> MonodromyOptions {
    MonodromyOptions {
        integrator: Integrator::Magnus6,
        steps,
        record_trajectory: true,
        parallelism: Par::Seq,
    }
}

/// The step count the default accuracy control chooses for `system`.
fn accurate_steps(system: &SampledPeriodicSystem, omega: f64) -> usize {
    let n = system.average().nrows();
    analyze(
        system,
        &options(StepControl::default_accuracy(omega)),
        &FloquetOptions::azimuth(omega),
        &mut MonodromyWorkspace::new(n),
        &mut FloquetWorkspace::new(n),
    )
    .expect("floquet")
    .monodromy
    .steps
}

/// faer's n x n matrix product rate (GFLOP/s, 2 n^3 flops per product), single thread: the
/// reference the monodromy's rate is held against (issue target: at least 60% for n >= 33).
fn matmul_gflops(n: usize) -> f64 {
    let a = Mat::<f64>::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 11) as f64 / 11.0 - 0.5);
    let b = Mat::<f64>::from_fn(n, n, |i, j| ((i * 5 + j * 13) % 17) as f64 / 17.0 - 0.5);
    let mut out = Mat::<f64>::zeros(n, n);
    let mut product = || {
        faer::linalg::matmul::matmul(
            out.as_mut(),
            faer::Accum::Replace,
            a.as_ref(),
            b.as_ref(),
            1.0,
            Par::Seq,
        );
        black_box(&out);
    };
    for _ in 0..100 {
        product();
    }
    // Enough products for ~0.2 s at 20 GFLOP/s, best of five batches.
    let per_batch = ((2e9 / (2.0 * (n as f64).powi(3))) as usize).max(10);
    (0..5)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..per_batch {
                product();
            }
            2.0 * (n as f64).powi(3) * per_batch as f64 / start.elapsed().as_secs_f64() * 1e-9
        })
        .fold(0.0, f64::max)
}

fn bench_floquet_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("floquet_step");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for (name, file, peters_he) in [
        ("modal", "assets/aircraft/baseline.toml", false),
        ("modal_peters_he", "assets/aircraft/baseline.toml", true),
        ("beam", "assets/aircraft/baseline_beam.toml", false),
        ("beam_peters_he", "assets/aircraft/baseline_beam.toml", true),
    ] {
        let (system, omega) = system_of(file, peters_he);
        let n = system.average().nrows();
        let steps = accurate_steps(&system, omega);
        let fixed = options(StepControl::Fixed(steps));
        let bare = MonodromyOptions {
            record_trajectory: false,
            ..fixed
        };
        let accuracy = options(StepControl::default_accuracy(omega));
        let floquet = FloquetOptions::azimuth(omega);
        let mut mono = MonodromyWorkspace::new(n);
        let mut ws = FloquetWorkspace::new(n);
        let report = monodromy(&system, &bare, &mut mono).expect("monodromy");
        let reps = 5;
        let start = Instant::now();
        for _ in 0..reps {
            monodromy(&system, &bare, &mut mono).expect("monodromy");
        }
        let secs = start.elapsed().as_secs_f64() / f64::from(reps);
        let rate = (report.flops + report.state_matrix_flops) / secs * 1e-9;
        let steps_rate = report.flops / secs * 1e-9;
        let reference = matmul_gflops(n);
        println!(
            "floquet_step {name}: n = {n}, {steps} steps, monodromy {:.3} ms, {rate:.1} GFLOP/s \
             = {:.0}% of faer's {n} x {n} matmul ({reference:.1} GFLOP/s); the steps alone \
             (without the interpolation of A) {steps_rate:.1} GFLOP/s = {:.0}% \
             (Padé degree <= {}, squarings <= {})",
            secs * 1e3,
            100.0 * rate / reference,
            100.0 * steps_rate / reference,
            report.max_pade_degree,
            report.max_squarings
        );
        group.bench_function(format!("{name}/monodromy_{steps}"), |b| {
            b.iter(|| monodromy(black_box(&system), &bare, &mut mono).expect("monodromy"));
        });
        group.bench_function(format!("{name}/floquet_fixed_{steps}"), |b| {
            b.iter(|| {
                analyze(black_box(&system), &fixed, &floquet, &mut mono, &mut ws).expect("floquet")
            });
        });
        group.bench_function(format!("{name}/floquet_accuracy_control"), |b| {
            b.iter(|| {
                analyze(black_box(&system), &accuracy, &floquet, &mut mono, &mut ws)
                    .expect("floquet")
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench_floquet_step);

/// A(psi) samples and the rotor speed from a `tiltsweep linearize --export` JSON file.
fn read_export(path: &str) -> (SampledPeriodicSystem, f64) {
    let text = std::fs::read_to_string(path).expect("export file");
    let json: serde_json::Value = serde_json::from_str(&text).expect("export JSON");
    let period = json["period_psi"].as_f64().expect("period_psi");
    let omega = json["rotor_speed_rad_s"]
        .as_f64()
        .expect("rotor_speed_rad_s");
    let samples: Vec<Mat<f64>> = json["A"]
        .as_array()
        .expect("A")
        .iter()
        .map(|rows| {
            let rows = rows.as_array().expect("rows");
            let n = rows.len();
            Mat::from_fn(n, n, |i, j| rows[i][j].as_f64().expect("entry"))
        })
        .collect();
    (
        SampledPeriodicSystem::from_samples(period, &samples).expect("system"),
        omega,
    )
}

/// CPU time of this thread (s) from /proc/thread-self/schedstat (Linux; None elsewhere): on a
/// machine shared with other jobs it is the fairer measure of the work done.
fn thread_cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let nanos: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(nanos * 1e-9)
}

fn timing_mode(args: &[String]) {
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let path = value("--export").expect("--export FILE.json");
    let (system, omega) = read_export(&path);
    let n = system.average().nrows();
    let steps = value("--steps").map_or_else(
        || accurate_steps(&system, omega),
        |s| s.parse().expect("--steps N"),
    );
    let repeats: usize = value("--repeats").map_or(20, |s| s.parse().expect("--repeats R"));
    let fixed = options(StepControl::Fixed(steps));
    let floquet = FloquetOptions::azimuth(omega);
    let mut mono = MonodromyWorkspace::new(n);
    let mut ws = FloquetWorkspace::new(n);
    let result = analyze(&system, &fixed, &floquet, &mut mono, &mut ws).expect("floquet");
    let mut times = Vec::with_capacity(repeats);
    let mut cpu_times = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        let cpu = thread_cpu_seconds();
        let start = Instant::now();
        black_box(analyze(&system, &fixed, &floquet, &mut mono, &mut ws).expect("floquet"));
        times.push(start.elapsed().as_secs_f64());
        if let (Some(a), Some(b)) = (cpu, thread_cpu_seconds()) {
            cpu_times.push(b - a);
        }
    }
    let mean = times.iter().sum::<f64>() / times.len() as f64;
    let best = times.iter().copied().fold(f64::INFINITY, f64::min);
    let best_cpu = cpu_times.iter().copied().fold(f64::INFINITY, f64::min);
    // Exponents per rev of every multiplier (principal logarithm over the period in psi).
    ws.eigen(mono.monodromy()).expect("eigen");
    let period = tiltsweep::stability::PeriodicSystem::period(&system);
    let exponents: Vec<[f64; 2]> = ws
        .eigenvalues()
        .iter()
        .map(|z| [z.norm().ln() / period, z.im.atan2(z.re) / period])
        .collect();
    let out = serde_json::json!({
        "states": n,
        "steps": result.monodromy.steps,
        "mean_s": mean,
        "best_s": best,
        "best_cpu_s": if best_cpu.is_finite() { Some(best_cpu) } else { None },
        "repeats": repeats,
        "exponents_per_rev": exponents,
    });
    println!("{out}");
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.iter().any(|a| a == "--export") {
        timing_mode(&args);
    } else {
        benches();
        Criterion::default().configure_from_args().final_summary();
    }
}
