//! The records a sweep writes: one per grid point, serialized as one JSON line each.
//!
//! Field names are stable: scripts read `points.jsonl` directly (its vectors of doubles in the
//! points format the directory's `sweep.json` names, `sweep::results::store`'s compact form). A failed
//! point is recorded as a failure with its stage and reason, never as numbers.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::analysis::modes::FloquetSummary;
use crate::analysis::trim::TrimSolution;
use crate::model::system::Model;
use crate::stability::mbc::MbcHarmonic;

pub use crate::analysis::modes::ModeReport;

/// The trim solution at one grid point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrimRecord {
    /// Collective pitch theta_0 in degrees.
    pub collective_deg: f64,
    /// Lateral (cosine) cyclic pitch theta_1c in degrees (psi = 0 aft, Johnson's convention).
    pub cyclic_cos_deg: f64,
    /// Longitudinal (sine) cyclic pitch theta_1s in degrees.
    pub cyclic_sin_deg: f64,
    /// Thrust coefficient C_T reached.
    pub thrust_coefficient: f64,
    /// Coning: the mean flap angle beta_0 in degrees.
    pub coning_deg: f64,
    /// Mean induced inflow ratio lambda_0.
    pub inflow_mean: f64,
    /// Iterations the trim solver used.
    pub iterations: u32,
    /// Norm of the trim residual at the solution.
    pub residual_norm: f64,
    /// Further trim quantities the model reports (name -> value).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub extras: BTreeMap<String, f64>,
}

impl TrimRecord {
    /// The record of a trim solution of `model` (degrees, period means), without extras.
    #[must_use]
    pub fn of_solution(model: &Model, t: &TrimSolution) -> Self {
        let coning_deg = model
            .layout
            .flap_index(MbcHarmonic::Collective)
            .map_or(0.0, |i| t.mean_state(i).to_degrees());
        Self {
            collective_deg: t.controls.collective.to_degrees(),
            cyclic_cos_deg: t.controls.cyclic_cos.to_degrees(),
            cyclic_sin_deg: t.controls.cyclic_sin.to_degrees(),
            thrust_coefficient: t.mean_thrust_coefficient(),
            coning_deg,
            inflow_mean: t.mean_inflow(),
            iterations: u32::try_from(t.iterations).unwrap_or(u32::MAX),
            residual_norm: t.residual_norm,
            extras: BTreeMap::new(),
        }
    }
}

/// What became of a grid point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum PointOutcome {
    /// The point was trimmed and analysed.
    Ok {
        /// The trim solution.
        trim: TrimRecord,
        /// The modes, in the evaluator's order.
        modes: Vec<ModeReport>,
        /// Wall-clock seconds by stage (`trim`, `linearization`, `floquet`, ..., and `total`).
        timings_s: BTreeMap<String, f64>,
        /// The opaque warm-start vector of the trim, so that a resumed run continues from it.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        warm_start: Vec<f64>,
        /// What the Floquet stage did: Magnus steps per period of the accepted monodromy, the
        /// last change of the least-damped exponents [1/s] under the accuracy-driven step
        /// control, and the integrations run. Absent for evaluators without a Floquet stage.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        floquet: Option<FloquetSummary>,
    },
    /// The point failed; the sweep went on.
    Failed {
        /// The stage that failed (`input`, `trim`, `linearization`, `floquet`, `panic`, ...).
        stage: String,
        /// Why, in words.
        reason: String,
    },
}

/// One line of `points.jsonl`: a grid point and its outcome.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointRecord {
    /// Hash of the resolved sweep specification this point belongs to.
    pub sweep_hash: String,
    /// Case name.
    pub case: String,
    /// Grid index over all axes (tilt, speed, then the parameter axes, in that order).
    pub index: Vec<usize>,
    /// Coordinates by axis name (`tilt_deg`, `speed_ratio` (V/(Omega R)) | `speed_m_s` | `speed_knots`, and
    /// each parameter's key path).
    pub coords: BTreeMap<String, f64>,
    /// The result.
    pub outcome: PointOutcome,
}

impl PointRecord {
    /// True when the point was analysed successfully.
    #[must_use]
    pub fn is_ok(&self) -> bool {
        matches!(self.outcome, PointOutcome::Ok { .. })
    }

    /// The modes, empty for a failed point.
    #[must_use]
    pub fn modes(&self) -> &[ModeReport] {
        match &self.outcome {
            PointOutcome::Ok { modes, .. } => modes,
            PointOutcome::Failed { .. } => &[],
        }
    }

    /// The trim solution, `None` for a failed point.
    #[must_use]
    pub fn trim(&self) -> Option<&TrimRecord> {
        match &self.outcome {
            PointOutcome::Ok { trim, .. } => Some(trim),
            PointOutcome::Failed { .. } => None,
        }
    }
}

/// Writes `point`'s table of one analysed condition to `out`: the condition, the trim, what
/// the Floquet stage did (steps, samples) and one row per mode, each with a name of its own
/// ([`crate::analysis::modes::distinct_labels`]).
pub fn write_point_table(
    out: &mut impl std::io::Write,
    (tilt_deg, speed_ratio): (f64, f64),
    cond: &crate::model::system::FlightCondition,
    inflow: crate::model::aircraft::InflowModelKind,
    trim: &TrimRecord,
    result: &crate::analysis::modes::PointAnalysis,
) -> std::io::Result<()> {
    writeln!(
        out,
        "tilt {:.1} deg, V/(Omega R) = {:.3} (mu = {:.3}, mu_z = {:.3}), inflow {:?}",
        tilt_deg,
        speed_ratio,
        cond.advance_ratio(),
        cond.axial_ratio(),
        inflow
    )?;
    writeln!(
        out,
        "trim: theta_0 = {:.3} deg, theta_1c = {:.3} deg, theta_1s = {:.3} deg, C_T = {:.5}, beta_0 = {:.3} deg, lambda = {:.4} ({} iterations, residual {:.1e})",
        trim.collective_deg,
        trim.cyclic_cos_deg,
        trim.cyclic_sin_deg,
        trim.thrust_coefficient,
        trim.coning_deg,
        trim.inflow_mean,
        trim.iterations,
        trim.residual_norm
    )?;
    let f = &result.floquet;
    match f.exponent_change_per_s {
        Some(change) => writeln!(
            out,
            "floquet: {} Magnus steps per period, chosen by accuracy ({} integrations; least-damped exponents changed by {change:.1e} 1/s at the last doubling)",
            f.steps, f.integrations
        )?,
        None => writeln!(
            out,
            "floquet: {} Magnus steps per period (fixed count)",
            f.steps
        )?,
    }
    if let Some(samples) = f.azimuth_samples {
        match f.sample_change_per_s {
            Some(change) if f.samples_at_cap => writeln!(
                out,
                "samples: {samples} azimuths of A(psi), the doubling's cap: least-damped exponents still changed by {change:.1e} 1/s against {} (above the 1e-6 1/s tolerance; reversed flow makes A(psi) non-smooth)",
                samples / 2
            )?,
            Some(change) => writeln!(
                out,
                "samples: {samples} azimuths of A(psi), chosen by accuracy (least-damped exponents changed by {change:.1e} 1/s against {})",
                2 * samples
            )?,
            None => writeln!(out, "samples: {samples} azimuths of A(psi) (fixed count)")?,
        }
    }
    if let Some(distance) = f.neutral_multiplier_distance {
        writeln!(
            out,
            "rotor azimuth: free drive train, its neutral multiplier (|Lambda - 1| = {distance:.1e}) left out of the modes"
        )?;
    }
    writeln!(
        out,
        "{:<16} {:>9} {:>8} {:>11} {:>9}  dominant states",
        "mode", "freq Hz", "/rev", "damp 1/s", "ratio"
    )?;
    // One name per row: a second mode of one label is named by what else it is.
    let names = crate::analysis::modes::distinct_labels(
        &result
            .modes
            .iter()
            .map(|m| {
                (
                    m.label.as_str(),
                    m.label_share,
                    m.participation_groups.as_slice(),
                    m.frequency_per_rev,
                )
            })
            .collect::<Vec<_>>(),
    );
    for (m, name) in result.modes.iter().zip(&names) {
        let dom: Vec<String> = m
            .dominant_states
            .iter()
            .map(|(n, p)| format!("{n} {:.0}%", 100.0 * p))
            .collect();
        let flag = if m.damping_per_s < 0.0 {
            "  UNSTABLE"
        } else {
            ""
        };
        writeln!(
            out,
            "{:<16} {:>9.3} {:>8.4} {:>11.4} {:>9}  {}{}",
            name,
            m.frequency_hz,
            m.frequency_per_rev,
            m.damping_per_s,
            m.damping_ratio
                .map_or_else(|| "-".to_string(), |z| format!("{z:.4}")),
            dom.join(", "),
            flag
        )?;
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn failed_point_round_trips_without_numbers() {
        let record = PointRecord {
            sweep_hash: "abc".into(),
            case: "uniform".into(),
            index: vec![1, 2],
            coords: BTreeMap::from([("tilt_deg".into(), 30.0), ("speed_ratio".into(), 0.4)]),
            outcome: PointOutcome::Failed {
                stage: "trim".into(),
                reason: "no convergence in 50 iterations".into(),
            },
        };
        let line = serde_json::to_string(&record).unwrap();
        assert!(line.contains(r#""status":"failed""#), "{line}");
        assert!(!line.contains("modes"), "{line}");
        let back: PointRecord = serde_json::from_str(&line).unwrap();
        assert_eq!(back, record);
    }

    #[test]
    fn ok_point_round_trips() {
        let record = PointRecord {
            sweep_hash: "abc".into(),
            case: "c".into(),
            index: vec![0],
            coords: BTreeMap::new(),
            outcome: PointOutcome::Ok {
                trim: TrimRecord {
                    collective_deg: 10.5,
                    cyclic_cos_deg: -0.25,
                    cyclic_sin_deg: 1.0 / 3.0,
                    thrust_coefficient: 0.0104,
                    coning_deg: 2.0,
                    inflow_mean: 0.05,
                    iterations: 4,
                    residual_norm: 1e-12,
                    extras: BTreeMap::new(),
                },
                modes: vec![ModeReport {
                    label: "wing.q1".into(),
                    frequency_hz: 3.1,
                    frequency_per_rev: 0.4,
                    damping_per_s: -0.1,
                    damping_ratio: Some(-0.005),
                    dominant_states: vec![("wing.q1".into(), 0.9)],
                    label_share: 0.9,
                    shape: vec![[1.0, 0.0], [0.0, 0.1]],
                    frequency_resolution: crate::stability::FrequencyResolution::HarmonicContent,
                    multiplier_at_roundoff: false,
                    split_complex_pair: false,
                    participation_groups: Vec::new(),
                    family: Some(crate::analysis::modes::ModeFamily::Wing),
                }],
                timings_s: BTreeMap::from([("total".into(), 0.01)]),
                warm_start: vec![0.1, 0.2],
                floquet: Some(FloquetSummary {
                    steps: 96,
                    exponent_change_per_s: Some(3.5e-8),
                    integrations: 3,
                    ..FloquetSummary::default()
                }),
            },
        };
        let line = serde_json::to_string(&record).unwrap();
        let back: PointRecord = serde_json::from_str(&line).unwrap();
        assert_eq!(back, record, "floats must round-trip exactly through JSON");
    }
}
