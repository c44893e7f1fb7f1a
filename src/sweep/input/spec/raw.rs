//! The sweep file as written: serde structures that only check the shape of the document
//! (unknown keys are refused); every value is validated by the other parts of [`super`].

use serde::Deserialize;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSweep {
    pub(super) aircraft: toml::Value,
    #[serde(default)]
    pub(super) overrides: toml::Table,
    pub(super) grid: RawGrid,
    #[serde(default, rename = "case")]
    pub(super) cases: Vec<RawCase>,
    /// Required; optional here so that a missing `[trim]` is reported after the aircraft is
    /// found, with a message saying what to write.
    pub(super) trim: Option<RawTrim>,
    #[serde(default)]
    pub(super) charts: RawCharts,
    #[serde(default)]
    pub(super) run: RawRun,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawGrid {
    pub(super) tilt_deg: RawAxis,
    pub(super) speed_ratio: Option<RawAxis>,
    /// The speed axis's former name, refused with a message saying what to write (see [`super::axes`]).
    pub(super) advance_ratio: Option<toml::Value>,
    pub(super) speed_m_s: Option<RawAxis>,
    pub(super) speed_knots: Option<RawAxis>,
    #[serde(default)]
    pub(super) parameter: Vec<RawParameter>,
}

/// The range of one grid axis as written: `{ start, stop, step }` or `{ values = [...] }`.
#[derive(Debug)]
pub(super) struct AxisRange {
    pub(super) start: Option<f64>,
    pub(super) stop: Option<f64>,
    pub(super) step: Option<f64>,
    pub(super) values: Option<Vec<f64>>,
}

/// Declares a raw grid axis: its own leading fields, then the range every axis has
/// (`start`, `stop`, `step`, or `values`), and the method that hands the range out. A macro
/// rather than a shared range struct under `#[serde(flatten)]`, which would lose
/// `deny_unknown_fields`: the derived serde code, its field order and its error messages stay
/// those of a plain struct.
macro_rules! raw_axis {
    ($(#[$meta:meta])* $name:ident { $($field:ident: $ty:ty,)* }) => {
        $(#[$meta])*
        #[derive(Debug, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub(super) struct $name {
            $(pub(super) $field: $ty,)*
            pub(super) start: Option<f64>,
            pub(super) stop: Option<f64>,
            pub(super) step: Option<f64>,
            pub(super) values: Option<Vec<f64>>,
        }

        impl $name {
            /// The range as written (validated by `axes`).
            pub(super) fn range(&self) -> AxisRange {
                AxisRange {
                    start: self.start,
                    stop: self.stop,
                    step: self.step,
                    values: self.values.clone(),
                }
            }
        }
    };
}

raw_axis!(
    /// `grid.tilt_deg` and the speed axes.
    RawAxis {}
);

raw_axis!(
    /// One `[[grid.parameter]]`: an aircraft key path and its values.
    RawParameter { key: String, }
);

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCase {
    pub(super) name: String,
    #[serde(default)]
    pub(super) overrides: toml::Table,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawTrim {
    pub(super) thrust_coefficient: Option<toml::Value>,
    pub(super) thrust_over_solidity: Option<toml::Value>,
    pub(super) thrust_n: Option<toml::Value>,
    pub(super) level_flight: Option<toml::Value>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCharts {
    pub(super) vs: Option<Vec<String>>,
    pub(super) frequency_damping: Option<bool>,
    pub(super) map: Option<bool>,
    pub(super) trim: Option<bool>,
    pub(super) damping: Option<String>,
    pub(super) frequency: Option<String>,
    pub(super) max_frequency_per_rev: Option<f64>,
    pub(super) max_frequency_hz: Option<f64>,
    pub(super) inline_report: Option<bool>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRun {
    pub(super) jobs: Option<i64>,
    pub(super) integrator_steps: Option<i64>,
    pub(super) azimuth_samples: Option<i64>,
}
