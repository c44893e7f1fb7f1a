//! One flight point of the baseline end to end (alpha_p = 30 deg, V/(Omega R) = 0.4), for the
//! modal wing (`assets/aircraft/baseline.toml`, 19 states) and the 6-node beam wing
//! (`assets/aircraft/baseline_beam.toml`, 30 wing coordinates: 73 states), and the modal wing
//! with Peters-He inflow (33 states, the default study's first case): trim cold and warm
//! (from the neighbouring speed 0.39, as a sweep would), linearization (the A(psi) samples and
//! their interpolant), monodromy alone, Floquet (monodromy plus eigen-analysis and frequency
//! resolution) and the whole warm-started point (`analyze_point`). The goal: the whole point,
//! warm-started, within 3x of the monodromy alone. The XV-15 (thick wing, antisymmetric hub
//! modes, gimballed rotor with cyclic blade bending) in airplane mode at V/(Omega R) = 0.85
//! (about 300 kt) with rigid pitch and with the blade's feathering (`[dofs] pitch = true`:
//! three more coordinates, six more states) gives the cost of the feathering. Times are the
//! benchmark thread's CPU time (`support/thread_cpu.rs`), so that ratios taken in one run hold
//! on a loaded machine.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};

#[path = "support/thread_cpu.rs"]
mod thread_cpu;
use thread_cpu::ThreadCpuTime;
use tiltsweep::analysis::linearize::JacobianScratch;
use tiltsweep::analysis::modes::{
    PointSettings, PointWorkspace, analyze_point, sample_state_matrices,
};
use tiltsweep::analysis::trim::{TrimCache, trim, trim_with_cache};
use tiltsweep::model::aircraft::{AircraftSpec, InflowModelKind};
use tiltsweep::model::system::{FlightCondition, Model};
use tiltsweep::stability::floquet::{FloquetOptions, FloquetWorkspace, analyze};
use tiltsweep::stability::{
    MonodromyOptions, MonodromyWorkspace, SampledPeriodicSystem, monodromy,
};

fn bench_point(c: &mut Criterion<ThreadCpuTime>) {
    let mut group = c.benchmark_group("point");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    let (baseline, beam) = (
        "assets/aircraft/baseline.toml",
        "assets/aircraft/baseline_beam.toml",
    );
    let xv15 = "assets/aircraft/xv15_thick_antisymmetric.toml";
    // (name, aircraft, Peters-He inflow, feathering, tilt (deg), speed, neighbouring speed)
    for (name, file, peters_he, pitch, tilt, speed, neighbour_speed) in [
        ("modal", baseline, false, false, 30.0, 0.4, 0.39),
        ("modal_peters_he", baseline, true, false, 30.0, 0.4, 0.39),
        ("beam6", beam, false, false, 30.0, 0.4, 0.39),
        ("xv15_rigid_pitch", xv15, false, false, 90.0, 0.85, 0.84),
        ("xv15_pitch", xv15, false, true, 90.0, 0.85, 0.84),
    ] {
        let (mut spec, base) = AircraftSpec::load(Path::new(file)).expect("aircraft");
        if peters_he {
            spec.inflow.model = InflowModelKind::PetersHe;
        }
        spec.dofs.pitch = pitch;
        let model = Model::new(&spec, &base).expect("model");
        let ct = spec.target_thrust_coefficient();
        let settings = PointSettings::for_model(&model);
        let cond = FlightCondition::steady(tilt, speed);
        let neighbour = trim(
            &model,
            &FlightCondition::steady(tilt, neighbour_speed),
            ct,
            &settings.trim,
            None,
        )
        .expect("neighbour trim");
        let sol = trim(&model, &cond, ct, &settings.trim, None).expect("trim");
        let mut scratch = JacobianScratch::default();
        let samples = sample_state_matrices(&model, &sol, settings.azimuth_samples, &mut scratch)
            .expect("samples");
        let system = SampledPeriodicSystem::from_samples(sol.period, &samples).expect("system");
        let n = model.n_states();
        let mono_opts = MonodromyOptions {
            integrator: settings.integrator,
            steps: settings.step_control(model.rotor.omega_rad_s),
            record_trajectory: true,
            parallelism: faer::Par::Seq,
        };
        let floquet_opts = FloquetOptions::azimuth(model.rotor.omega_rad_s);
        let mut mono = MonodromyWorkspace::new(n);
        let mut fws = FloquetWorkspace::new(n);
        let mut ws = PointWorkspace::new(&model);
        let warm_iterations = trim(&model, &cond, ct, &settings.trim, Some(&neighbour))
            .expect("warm trim")
            .iterations;
        println!(
            "point {name}: {n} states, trim iterations cold {} warm {warm_iterations}",
            sol.iterations
        );

        group.bench_function(format!("{name}/trim_cold"), |b| {
            b.iter(|| trim(&model, black_box(&cond), ct, &settings.trim, None).expect("trim"));
        });
        group.bench_function(format!("{name}/trim_warm"), |b| {
            b.iter(|| {
                trim(
                    &model,
                    black_box(&cond),
                    ct,
                    &settings.trim,
                    Some(&neighbour),
                )
                .expect("trim")
            });
        });
        // The sweep's case: a worker that has just trimmed the neighbour keeps its factored
        // Jacobian (`TrimCache`); the cache is restored to that state before every run.
        group.bench_function(format!("{name}/trim_warm_cached"), |b| {
            b.iter_batched(
                || {
                    let mut cache = TrimCache::default();
                    trim_with_cache(
                        &model,
                        &neighbour.condition,
                        ct,
                        &settings.trim,
                        None,
                        &mut cache,
                    )
                    .expect("neighbour");
                    cache
                },
                |mut cache| {
                    trim_with_cache(
                        &model,
                        black_box(&cond),
                        ct,
                        &settings.trim,
                        Some(&neighbour),
                        &mut cache,
                    )
                    .expect("trim")
                },
                criterion::BatchSize::LargeInput,
            );
        });
        group.bench_function(format!("{name}/linearize"), |b| {
            b.iter(|| {
                let a = sample_state_matrices(
                    &model,
                    black_box(&sol),
                    settings.azimuth_samples,
                    &mut scratch,
                )
                .expect("samples");
                SampledPeriodicSystem::from_samples(sol.period, &a).expect("system")
            });
        });
        group.bench_function(format!("{name}/monodromy"), |b| {
            b.iter(|| monodromy(black_box(&system), &mono_opts, &mut mono).expect("monodromy"));
        });
        group.bench_function(format!("{name}/floquet"), |b| {
            b.iter(|| {
                analyze(
                    black_box(&system),
                    &mono_opts,
                    &floquet_opts,
                    &mut mono,
                    &mut fws,
                )
                .expect("floquet")
            });
        });
        group.bench_function(format!("{name}/point_warm"), |b| {
            b.iter(|| {
                analyze_point(
                    &model,
                    black_box(&cond),
                    ct,
                    &settings,
                    Some(&neighbour),
                    &mut ws,
                )
                .expect("point")
            });
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    // The benchmark thread's CPU time: the machine is shared, and time spent waiting for a core
    // would make the stages' ratios depend on the load.
    config = Criterion::default().with_measurement(ThreadCpuTime);
    targets = bench_point
}
criterion_main!(benches);
