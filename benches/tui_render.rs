//! One full render of the workstation's main screen (TestBackend, 200 x 50): the built-in
//! default study (19 tilts x 6 speeds x 2 cases) with every point finished, eleven modes per
//! point (synthetic, the count of the baseline aircraft), the charts along a tilt line, the
//! map and the mode table. The budget is 5 ms per render.
//!
//! Needs `[[bench]] name = "tui_render" harness = false` in Cargo.toml.

use std::collections::BTreeMap;
use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use tiltsweep::sweep::results::store::sweep_hash;
use tiltsweep::sweep::running::record::{ModeReport, PointOutcome, PointRecord, TrimRecord};
use tiltsweep::tui::app::{App, Message};
use tiltsweep::tui::setup::Setup;
use tiltsweep::tui::view::view;
use tiltsweep::tui::worker::{Generational, WorkerEvent, point_keys};

const LABELS: [&str; 11] = [
    "inflow.lambda_0",
    "beta_1reg",
    "wing.p",
    "xi_1reg",
    "wing.q2",
    "wing.q1",
    "beta_0",
    "xi_0",
    "beta_1prog",
    "xi_1prog",
    "wing.q3",
];

fn record(app: &App, id: usize) -> PointRecord {
    let point = app.setup.spec().grid.point(id);
    let (tilt, mu) = (point.tilt_deg, point.speed.value);
    let modes = LABELS
        .iter()
        .enumerate()
        .map(|(k, label)| {
            let frequency_hz = 1.0 + 2.0 * k as f64 + tilt / 90.0 - mu;
            let damping_per_s = 3.0 - tilt / 30.0 * mu + k as f64 * 0.1;
            ModeReport {
                label: (*label).into(),
                frequency_hz,
                frequency_per_rev: frequency_hz * 2.0 * std::f64::consts::PI / 48.0,
                damping_per_s,
                damping_ratio: Some(damping_per_s / (2.0 * std::f64::consts::PI * frequency_hz)),
                dominant_states: vec![((*label).into(), 0.8), ("beta_0".into(), 0.2)],
                label_share: 0.8,
                shape: vec![[1.0, 0.0]],
                frequency_resolution: tiltsweep::stability::FrequencyResolution::HarmonicContent,
                multiplier_at_roundoff: false,
                split_complex_pair: false,
                participation_groups: Vec::new(),
                family: None,
            }
        })
        .collect();
    PointRecord {
        sweep_hash: sweep_hash(app.setup.spec()),
        case: point.case_name.clone(),
        index: point.index.clone(),
        coords: point.coords(),
        outcome: PointOutcome::Ok {
            trim: TrimRecord {
                collective_deg: 10.0,
                cyclic_cos_deg: 0.0,
                cyclic_sin_deg: 0.0,
                thrust_coefficient: 0.007,
                coning_deg: 2.0,
                inflow_mean: 0.05,
                iterations: 4,
                residual_norm: 1e-10,
                extras: BTreeMap::new(),
            },
            modes,
            timings_s: BTreeMap::new(),
            warm_start: Vec::new(),
            floquet: None,
        },
    }
}

fn finished_app() -> App {
    let mut app = App::new(Setup::default_study().expect("built-in study"));
    let keys = point_keys(app.setup.spec());
    for (id, key) in keys.into_iter().enumerate() {
        let value = WorkerEvent::Point {
            id,
            key,
            record: Box::new(record(&app, id)),
        };
        let generation = app.generation;
        app.update(Message::Worker(Generational { generation, value }));
    }
    app.cursor.tilt = 9;
    app.cursor.speed = 3;
    app
}

fn bench_render(c: &mut Criterion) {
    let app = finished_app();
    let mut terminal = Terminal::new(TestBackend::new(200, 50)).expect("test backend");
    let mut group = c.benchmark_group("tui");
    group
        .sample_size(50)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_secs(1));
    group.bench_function("render_main_200x50", |b| {
        b.iter(|| {
            terminal
                .draw(|frame| view(black_box(&app), frame))
                .expect("draw");
        });
    });
    group.finish();
}

criterion_group!(benches, bench_render);
criterion_main!(benches);
