//! A criterion measurement of the benchmark thread's CPU time (Linux:
//! `/proc/thread-self/schedstat`), for machines shared with other jobs: time spent waiting for
//! a core is not counted, so ratios taken in one run stay meaningful under load. Where the file
//! is missing it falls back to wall-clock time.

use std::time::Instant;

use criterion::Throughput;
use criterion::measurement::{Measurement, ValueFormatter};

/// CPU time of this thread (ns), or wall time since the first call where schedstat is absent.
fn thread_cpu_nanos() -> f64 {
    static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|text| text.split_whitespace().next()?.parse::<f64>().ok())
        .unwrap_or_else(|| START.get_or_init(Instant::now).elapsed().as_secs_f64() * 1e9)
}

/// The thread's CPU time, in nanoseconds.
pub struct ThreadCpuTime;

impl Measurement for ThreadCpuTime {
    type Intermediate = f64;
    type Value = f64;
    fn start(&self) -> f64 {
        thread_cpu_nanos()
    }
    fn end(&self, start: f64) -> f64 {
        thread_cpu_nanos() - start
    }
    fn add(&self, a: &f64, b: &f64) -> f64 {
        a + b
    }
    fn zero(&self) -> f64 {
        0.0
    }
    fn to_f64(&self, value: &f64) -> f64 {
        *value
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &CpuFormatter
    }
}

/// Formats nanoseconds of CPU time as `ms cpu` (or `us cpu`).
struct CpuFormatter;

impl ValueFormatter for CpuFormatter {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        let (factor, unit) = if typical >= 1e6 {
            (1e-6, "ms cpu")
        } else {
            (1e-3, "us cpu")
        };
        for v in values.iter_mut() {
            *v *= factor;
        }
        unit
    }
    fn scale_throughputs(
        &self,
        _typical: f64,
        throughput: &Throughput,
        values: &mut [f64],
    ) -> &'static str {
        let per = if let Throughput::Elements(n) = *throughput {
            n as f64
        } else {
            1.0
        };
        for v in values.iter_mut() {
            *v = per / (*v * 1e-9);
        }
        "per cpu s"
    }
    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns cpu"
    }
}
