//! The identity of a results directory (`sweep.json`): the sweep hash of the resolved
//! specification, the shard, the grid and the inputs. A resumed or merged run must match it.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use crate::sweep::input::grid::{Grid, Shard};
use crate::sweep::input::hash::{canonical_toml, hex_fingerprint};
use crate::sweep::input::spec::{SweepSpec, TrimSchedule};

/// What identifies the results in a directory (`sweep.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StoreIdentity {
    /// Hash of the resolved sweep specification.
    pub sweep_hash: String,
    /// Version of tiltsweep that wrote it.
    pub crate_version: String,
    /// The shard this directory holds (`None`: the whole grid).
    pub shard: Option<Shard>,
    /// The grid, so that merging and redrawing need no model.
    pub grid: Grid,
    /// The resolved inputs (for the summary and for people).
    pub inputs: serde_json::Value,
    /// How `points.jsonl` writes a record's vectors of doubles ([`super::encode_line`]): 2 as
    /// base64 text, 1 (directories written before the field existed) as number arrays.
    #[serde(default = "legacy_points_format")]
    pub points_format: u32,
}

/// The points format of a `sweep.json` that does not name one.
fn legacy_points_format() -> u32 {
    super::compact::LEGACY_POINTS_FORMAT
}

impl StoreIdentity {
    /// An identity for this crate version.
    #[must_use]
    pub fn new(
        sweep_hash: impl Into<String>,
        shard: Option<Shard>,
        grid: Grid,
        inputs: serde_json::Value,
    ) -> Self {
        Self {
            sweep_hash: sweep_hash.into(),
            crate_version: env!("CARGO_PKG_VERSION").to_string(),
            shard,
            grid,
            inputs,
            points_format: super::compact::POINTS_FORMAT,
        }
    }
}

impl StoreIdentity {
    /// The `[charts]` choices stored with the inputs; the grid's defaults for results written
    /// before they were stored. The chart titles' aircraft name comes from the stored aircraft.
    #[must_use]
    pub fn charts_spec(&self) -> crate::sweep::input::spec::ChartsSpec {
        let spec = self
            .inputs
            .get("charts")
            .and_then(|c| serde_json::from_value(c.clone()).ok())
            .unwrap_or_else(|| crate::sweep::input::spec::ChartsSpec::for_grid(&self.grid));
        match self.inputs.get("aircraft").and_then(|a| a.get("name")) {
            Some(serde_json::Value::String(name)) => crate::sweep::input::spec::ChartsSpec {
                aircraft_name: Some(name.clone()),
                ..spec
            },
            _ => spec,
        }
    }

    /// The identity of the results of `spec` (or of one shard's).
    #[must_use]
    pub fn of_sweep(spec: &SweepSpec, shard: Option<Shard>) -> Self {
        Self::new(
            sweep_hash(spec),
            shard,
            spec.grid.clone(),
            spec.inputs_json(),
        )
    }
}

/// The stable hash of a resolved sweep specification: equal for files that differ only in
/// layout, comments, key order, inline versus file aircraft, charts or thread count.
#[must_use]
pub fn sweep_hash(spec: &SweepSpec) -> String {
    hex_fingerprint(canonical_text(spec).as_bytes())
}

/// Canonical text of everything that determines the results (not charts or thread count).
fn canonical_text(spec: &SweepSpec) -> String {
    let mut out = String::from("tiltsweep-sweep-v1;aircraft=");
    canonical_toml(&spec.aircraft, &mut out);
    let _ = write!(out, ";cases[{}", spec.cases.len());
    for case in &spec.cases {
        let _ = write!(out, ",n{}:{}(", case.name.len(), case.name);
        for (k, value) in &case.overrides {
            let _ = write!(out, "k{}:{k}=", k.len());
            canonical_toml(value, &mut out);
            out.push(';');
        }
        out.push(')');
    }
    let _ = write!(out, "];speed={}", spec.grid.speed_unit.axis_name());
    for axis in &spec.grid.axes {
        let _ = write!(out, ";axis{}:{}", axis.name.len(), axis.name);
        floats(&mut out, "", &axis.values);
    }
    let _ = write!(out, ";trim={:?}", spec.trim.quantity);
    match &spec.trim.schedule {
        TrimSchedule::Fixed(x) => {
            let _ = write!(out, "fixed{x:?}");
        }
        TrimSchedule::Tilt { tilt_deg, values } => {
            floats(&mut out, "tilt", tilt_deg);
            floats(&mut out, "values", values);
        }
    }
    let _ = write!(out, ";steps={:?}", spec.run.integrator_steps);
    // Written only when set, so the identities of sweeps without it are unchanged.
    if let Some(n) = spec.run.azimuth_samples {
        let _ = write!(out, ";samples={n}");
    }
    out
}

fn floats(out: &mut String, name: &str, xs: &[f64]) {
    let _ = write!(out, "{name}[{}", xs.len());
    for x in xs {
        let _ = write!(out, ",{x:?}");
    }
    out.push(']');
}
