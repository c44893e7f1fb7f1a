//! A synthetic point evaluator whose answers are known in closed form, shared by the sweep
//! tests (engine, store, boundaries, kill-and-resume).
#![allow(clippy::missing_panics_doc)]

use std::collections::BTreeMap;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

use tiltsweep::sweep::input::grid::{Axis, Grid, GridPoint, PointId, SpeedUnit};
use tiltsweep::sweep::running::engine::{PointEvaluator, PointFailure, PointSolution, WarmStart};
use tiltsweep::sweep::running::record::{ModeReport, PointRecord, TrimRecord};

/// A grid of `cases` x tilt (0..90 in `nt` steps) x advance ratio (0..0.6 in `ns` steps).
pub fn grid(cases: usize, nt: usize, ns: usize) -> Grid {
    Grid {
        cases: (0..cases).map(|c| format!("case {c}")).collect(),
        speed_unit: SpeedUnit::SpeedRatio,
        axes: vec![
            Axis {
                name: "tilt_deg".into(),
                values: (0..nt)
                    .map(|i| 90.0 * i as f64 / (nt - 1).max(1) as f64)
                    .collect(),
            },
            Axis {
                name: "speed_ratio".into(),
                values: (0..ns)
                    .map(|i| 0.6 * i as f64 / (ns - 1).max(1) as f64)
                    .collect(),
            },
        ],
    }
}

/// A synthetic mode `label` at `frequency_hz` with `damping_per_s`, `frequency_per_rev` and
/// `damping_ratio` as given: a clean mode (its label's coordinate holds all the participation,
/// shape `[1, 0]`, frequency from harmonic content, no participation groups, no stored family).
/// Tests set any other field with `..`.
pub fn mode_report(
    label: &str,
    frequency_hz: f64,
    frequency_per_rev: f64,
    damping_per_s: f64,
    damping_ratio: f64,
) -> ModeReport {
    ModeReport {
        label: label.into(),
        frequency_hz,
        frequency_per_rev,
        damping_per_s,
        damping_ratio: Some(damping_ratio),
        dominant_states: vec![(label.into(), 1.0)],
        label_share: 1.0,
        shape: vec![[1.0, 0.0]],
        frequency_resolution: tiltsweep::stability::FrequencyResolution::HarmonicContent,
        multiplier_at_roundoff: false,
        split_complex_pair: false,
        participation_groups: Vec::new(),
        family: None,
    }
}

/// The "thrust" equation the synthetic trim solves: x^3 + x = c(point).
pub fn thrust_parameter(point: &GridPoint) -> f64 {
    1.0 + point.tilt_deg / 90.0 + 2.0 * point.speed.value + 0.5 * point.case as f64
}

/// Damping (1/s) of the synthetic flap-like mode: zero on mu = 0.4 - 0.002 tilt.
pub fn damping_a(tilt_deg: f64, mu: f64) -> f64 {
    0.4 - mu - 0.002 * tilt_deg
}

/// The synthetic evaluator.
pub struct Synthetic {
    /// Points that fail with an error.
    pub fail_at: Vec<PointId>,
    /// Points that panic.
    pub panic_at: Vec<PointId>,
    /// Set `cancel` after this many evaluations.
    pub cancel_after: Option<usize>,
    /// The flag the test passes to the engine.
    pub cancel: AtomicBool,
    /// Sleep per point (for the kill test).
    pub delay: Duration,
    /// Evaluate calls.
    pub calls: AtomicUsize,
    /// Scratches made.
    pub scratches: AtomicUsize,
    /// Points whose warm start was not from a same-case neighbour one index step away.
    pub bad_warm: Mutex<Vec<PointId>>,
    /// Points evaluated, in call order.
    pub evaluated: Mutex<Vec<PointId>>,
}

impl Default for Synthetic {
    fn default() -> Self {
        Self {
            fail_at: Vec::new(),
            panic_at: Vec::new(),
            cancel_after: None,
            cancel: AtomicBool::new(false),
            delay: Duration::ZERO,
            calls: AtomicUsize::new(0),
            scratches: AtomicUsize::new(0),
            bad_warm: Mutex::new(Vec::new()),
            evaluated: Mutex::new(Vec::new()),
        }
    }
}

/// Newton on x^3 + x - c = 0 from `x0`; returns (root, iterations).
pub fn solve(c: f64, x0: f64) -> (f64, u32) {
    let mut x = x0;
    for k in 1..=100 {
        let step = (x * x * x + x - c) / (3.0 * x * x + 1.0);
        x -= step;
        if step.abs() < 1e-14 * (1.0 + x.abs()) {
            return (x, k);
        }
    }
    panic!("synthetic trim did not converge for c = {c}");
}

fn shape(phase: f64, k: usize) -> Vec<[f64; 2]> {
    (0..2)
        .map(|s| {
            if s == k {
                [phase.cos(), phase.sin()]
            } else {
                [0.0, 0.0]
            }
        })
        .collect()
}

impl PointEvaluator for Synthetic {
    type Scratch = Vec<f64>;

    fn new_scratch(&self) -> Vec<f64> {
        self.scratches.fetch_add(1, Ordering::SeqCst);
        Vec::with_capacity(16)
    }

    fn evaluate(
        &self,
        point: &GridPoint,
        warm_start: Option<&WarmStart>,
        scratch: &mut Vec<f64>,
    ) -> Result<PointSolution, PointFailure> {
        let calls = self.calls.fetch_add(1, Ordering::SeqCst) + 1;
        if let Some(n) = self.cancel_after
            && calls >= n
        {
            self.cancel.store(true, Ordering::SeqCst);
        }
        self.evaluated.lock().unwrap().push(point.id);
        if !self.delay.is_zero() {
            std::thread::sleep(self.delay);
        }
        scratch.clear();
        scratch.push(point.tilt_deg);
        assert!(
            !self.panic_at.contains(&point.id),
            "synthetic panic at point {}",
            point.id
        );
        if self.fail_at.contains(&point.id) {
            return Err(PointFailure::new(
                "trim",
                format!("synthetic failure at {}", point.id),
            ));
        }
        // Warm start layout: [root, case, index...] of the point that produced it.
        let x0 = match warm_start {
            None => 0.0,
            Some(w) => {
                let case = w.0[1] as usize;
                let distance: usize = w.0[2..]
                    .iter()
                    .zip(&point.index)
                    .map(|(a, &b)| (*a as usize).abs_diff(b))
                    .sum();
                if case != point.case || distance != 1 {
                    self.bad_warm.lock().unwrap().push(point.id);
                }
                w.0[0]
            }
        };
        let c = thrust_parameter(point);
        let (root, iterations) = solve(c, x0);
        let mut warm = vec![root, point.case as f64];
        warm.extend(point.index.iter().map(|&i| i as f64));
        let mu = point.speed.value;
        let phase = 0.37 * point.id as f64;
        let modes = vec![
            ModeReport {
                dominant_states: vec![("beta_0".into(), 1.0)],
                shape: shape(phase, 0),
                ..mode_report(
                    "flap",
                    3.0 + 0.01 * point.tilt_deg,
                    (3.0 + 0.01 * point.tilt_deg) / 7.0,
                    damping_a(point.tilt_deg, mu),
                    damping_a(point.tilt_deg, mu) / 20.0,
                )
            },
            ModeReport {
                shape: shape(phase, 1),
                ..mode_report("wing.q1", 5.0, 5.0 / 7.0, 1.0, 0.03)
            },
        ];
        Ok(PointSolution {
            trim: TrimRecord {
                collective_deg: root,
                cyclic_cos_deg: 0.0,
                cyclic_sin_deg: 0.0,
                thrust_coefficient: c,
                coning_deg: 0.0,
                inflow_mean: 0.0,
                iterations,
                residual_norm: (root * root * root + root - c).abs(),
                extras: BTreeMap::new(),
            },
            modes,
            warm: WarmStart(warm),
            timings_s: BTreeMap::from([("trim".to_string(), 0.0)]),
            floquet: None,
        })
    }
}

/// Checks a record against the closed form of its point.
pub fn check_record(grid: &Grid, record: &PointRecord) {
    let id = grid
        .id_of_named(&record.case, &record.index)
        .expect("on the grid");
    let point = grid.point(id);
    let coords = point.coords();
    assert_eq!(record.coords.len(), coords.len());
    for (name, value) in &coords {
        // Exact in memory; within two ulps after a JSON read-back.
        assert!(
            (record.coords[name] - value).abs() <= 4.5e-16 * value.abs(),
            "{name}"
        );
    }
    let trim = record.trim().expect("ok point");
    let c = thrust_parameter(&point);
    let x = trim.collective_deg;
    // Newton stopped at a relative step of 1e-14: residual within a few ulps of c.
    assert!((x * x * x + x - c).abs() < 1e-12 * c, "{record:?}");
    let expected = damping_a(point.tilt_deg, point.speed.value);
    assert!(
        (record.modes()[0].damping_per_s - expected).abs() <= 1e-16,
        "{record:?}"
    );
}

/// A record without the parts that legitimately vary between runs (timings, warm-start
/// vector and iteration counts depend on which neighbour warm-started the point).
pub fn comparable(record: &PointRecord) -> PointRecord {
    let mut r = record.clone();
    if let tiltsweep::sweep::running::record::PointOutcome::Ok {
        timings_s,
        warm_start,
        trim,
        ..
    } = &mut r.outcome
    {
        timings_s.clear();
        warm_start.clear();
        trim.iterations = 0;
        trim.collective_deg = (trim.collective_deg * 1e10).round() / 1e10;
        trim.residual_norm = 0.0;
    }
    r
}

fn close_values(a: &serde_json::Value, b: &serde_json::Value, path: &str) {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            // serde_json without its `float_roundtrip` feature may read a float back one ulp
            // off; allow two ulps of relative difference.
            assert!(
                (x - y).abs() <= 4.5e-16 * x.abs().max(y.abs()),
                "{path}: {x} vs {y}"
            );
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{path}");
            for (k, (p, q)) in x.iter().zip(y).enumerate() {
                close_values(p, q, &format!("{path}[{k}]"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "{path}"
            );
            for (k, p) in x {
                close_values(p, &y[k], &format!("{path}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{path}"),
    }
}

/// Asserts two records are equal up to float read-back round-off (two ulps).
pub fn assert_records_close(a: &PointRecord, b: &PointRecord) {
    close_values(
        &serde_json::to_value(a).unwrap(),
        &serde_json::to_value(b).unwrap(),
        "record",
    );
}
