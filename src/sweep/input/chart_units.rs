//! What a sweep file's `[charts]` table chooses besides its charts: the damping and frequency
//! units ([`DampingUnit`], [`FrequencyUnit`]) and the frequency window ([`FrequencyWindow`]),
//! which `results::chart_data` resolves against a study's branches.

use serde::{Deserialize, Serialize};

use crate::analysis::modes::ModeReport;

/// How damping is shown (`[charts] damping`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingUnit {
    /// Damping `-Re(eta)` in 1/s (`"per_s"`, the default).
    #[default]
    PerS,
    /// Damping ratio in percent (`"ratio_percent"`).
    RatioPercent,
}

impl DampingUnit {
    /// The value of a mode in this unit.
    #[must_use]
    pub fn value(self, mode: &ModeReport) -> f64 {
        match self {
            Self::PerS => mode.damping_per_s,
            // An unresolved mode has no ratio: NaN, a gap in the line.
            Self::RatioPercent => mode.damping_ratio.map_or(f64::NAN, |z| 100.0 * z),
        }
    }

    /// The unit as axis labels write it: `1/s` or `%`.
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Self::PerS => "1/s",
            Self::RatioPercent => "%",
        }
    }

    /// The axis label: `damping (1/s)` or `damping ratio (%)`.
    #[must_use]
    pub fn axis_label(self) -> &'static str {
        match self {
            Self::PerS => "damping (1/s)",
            Self::RatioPercent => "damping ratio (%)",
        }
    }

    /// The value written in a sweep file.
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Self::PerS => "per_s",
            Self::RatioPercent => "ratio_percent",
        }
    }

    /// The unit a sweep file names, if it is one.
    #[must_use]
    pub fn from_key(key: &str) -> Option<Self> {
        [Self::PerS, Self::RatioPercent]
            .into_iter()
            .find(|u| u.key() == key)
    }
}

/// How frequency is shown (`[charts] frequency`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrequencyUnit {
    /// Hz (`"hz"`, the default).
    #[default]
    Hz,
    /// Per rotor revolution (`"per_rev"`).
    PerRev,
}

impl FrequencyUnit {
    /// The value of a mode in this unit.
    #[must_use]
    pub fn value(self, mode: &ModeReport) -> f64 {
        match self {
            Self::Hz => mode.frequency_hz,
            Self::PerRev => mode.frequency_per_rev,
        }
    }

    /// The unit as axis labels write it: `Hz` or `/rev`.
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Self::Hz => "Hz",
            Self::PerRev => "/rev",
        }
    }

    /// The axis label: `frequency (Hz)` or `frequency (per rev)`.
    #[must_use]
    pub fn axis_label(self) -> &'static str {
        match self {
            Self::Hz => "frequency (Hz)",
            Self::PerRev => "frequency (per rev)",
        }
    }

    /// The value written in a sweep file.
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Self::Hz => "hz",
            Self::PerRev => "per_rev",
        }
    }

    /// The unit a sweep file names, if it is one.
    #[must_use]
    pub fn from_key(key: &str) -> Option<Self> {
        [Self::Hz, Self::PerRev]
            .into_iter()
            .find(|u| u.key() == key)
    }
}

/// Which branches the frequency, damping, per-rev and locus charts (and the workstation's
/// charts) draw (`[charts] max_frequency_per_rev` or `max_frequency_hz`): a branch is drawn when
/// its lowest charted frequency lies at or below the window's top, so a beam's structural modes
/// far above the rotor's range do not squash the rotor's. Branches outside are listed (chart
/// legends count them, the report names them) and stay in every data file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum FrequencyWindow {
    /// [`AUTO_WINDOW_FACTOR`] times the highest mean frequency per rev of a rotor (flap or
    /// lag) branch; every branch when there is none (the default).
    #[default]
    Auto,
    /// Up to `max` per rotor revolution.
    PerRev {
        /// The top of the window, per rev (> 0).
        max: f64,
    },
    /// Up to `max` Hz.
    Hz {
        /// The top of the window, Hz (> 0).
        max: f64,
    },
    /// Every branch (a top of `inf`).
    All,
}

/// The automatic window ([`FrequencyWindow::Auto`]) reaches this factor times the highest
/// mean frequency per rev of the rotor's branches: the rotor's modes and the wing modes they
/// couple with, not a beam's higher structural modes.
pub const AUTO_WINDOW_FACTOR: f64 = 1.5;
