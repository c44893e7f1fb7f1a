//! The `[trim]` table: the thrust target, fixed or scheduled with tilt, or a thrust in
//! physical units (`thrust_n` along any axis, `level_flight` with a torque limit;
//! [`crate::sweep::input::thrust_schedule`]).

use super::raw::RawTrim;
use crate::model::input::Validator;
use crate::sweep::input::keypath::{as_number, number_list, show};

/// Which thrust quantity the trim targets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ThrustQuantity {
    /// C_T.
    ThrustCoefficient,
    /// C_T / sigma.
    ThrustOverSolidity,
}

/// The trim target over the grid.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TrimSchedule {
    /// The same target everywhere.
    Fixed(f64),
    /// Linear interpolation in tilt between the given (tilt_deg, value) pairs.
    Tilt {
        /// Tilt angles in degrees, strictly increasing.
        tilt_deg: Vec<f64>,
        /// Target values at those angles.
        values: Vec<f64>,
    },
}

/// The sweep's `[trim]` table: the thrust target of every point (required in a sweep file).
///
/// Not the aircraft's `[trim]` ([`crate::model::aircraft::TrimSpec`]): a sweep takes its
/// target from here and never from the aircraft, whose thrust target only the single-point
/// commands (`point`, `linearize`, `convert`, `check`'s summary) use; the aircraft's solver
/// settings (collocation points, iterations, tolerance) apply in both.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SweepTrim {
    /// The quantity targeted.
    pub quantity: ThrustQuantity,
    /// Its value over the grid.
    pub schedule: TrimSchedule,
    /// A thrust in physical units instead (`thrust_n` or `level_flight`): when present it is
    /// the target and `quantity`, `schedule` are unused.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thrust: Option<crate::sweep::input::thrust_schedule::ThrustSchedule>,
}

/// The trim target at one point (besides zero first-harmonic flapping).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrimTarget {
    /// The quantity targeted.
    pub quantity: ThrustQuantity,
    /// Its value.
    pub value: f64,
}

impl SweepTrim {
    /// The target at a pylon tilt (degrees).
    #[must_use]
    pub fn target_at(&self, tilt_deg: f64) -> TrimTarget {
        let value = match &self.schedule {
            TrimSchedule::Fixed(v) => *v,
            TrimSchedule::Tilt {
                tilt_deg: xs,
                values,
            } => {
                let k = xs
                    .windows(2)
                    .position(|w| tilt_deg <= w[1])
                    .unwrap_or(xs.len().saturating_sub(2));
                let (x0, x1) = (xs[k], xs[k + 1]);
                let t = (tilt_deg - x0) / (x1 - x0);
                values[k] + t * (values[k + 1] - values[k])
            }
        };
        TrimTarget {
            quantity: self.quantity,
            value,
        }
    }
}

/// A target value: a number, or `{ tilt_deg = [...], values = [...] }` interpolated in tilt.
fn parse_schedule(v: &mut Validator, key: &str, value: &toml::Value) -> Option<TrimSchedule> {
    if let Some(x) = as_number(value) {
        v.positive(key, x);
        return Some(TrimSchedule::Fixed(x));
    }
    let Some(table) = value.as_table() else {
        v.issue(
            key,
            show(value),
            "must be a number or { tilt_deg = [...], values = [...] }",
        );
        return None;
    };
    for k in table.keys() {
        if k != "tilt_deg" && k != "values" {
            v.issue(
                &format!("{key}.{k}"),
                show(&table[k]),
                "unknown key; expected tilt_deg or values",
            );
        }
    }
    let list = |name: &str, v: &mut Validator| number_list(v, key, table, name, show);
    let tilt_deg = list("tilt_deg", v);
    let values = list("values", v);
    if tilt_deg.len() != values.len() {
        v.issue(
            &format!("{key}.values"),
            format!("{values:?}"),
            format!("needs one value per tilt ({} tilts)", tilt_deg.len()),
        );
        return None;
    }
    if tilt_deg.len() < 2 {
        v.issue(
            &format!("{key}.tilt_deg"),
            format!("{tilt_deg:?}"),
            "a schedule needs at least two points; give a number for a fixed target",
        );
        return None;
    }
    if !tilt_deg.windows(2).all(|w| w[1] > w[0]) {
        v.issue(
            &format!("{key}.tilt_deg"),
            format!("{tilt_deg:?}"),
            "must be strictly increasing",
        );
    }
    for (i, x) in values.iter().enumerate() {
        v.positive(&format!("{key}.values[{i}]"), *x);
    }
    Some(TrimSchedule::Tilt { tilt_deg, values })
}

/// The `[trim]` table, validated; the grid's tilts must lie inside a schedule.
pub(super) fn parse_trim(
    v: &mut Validator,
    raw: &RawTrim,
    grid_tilts: &[f64],
    axis_names: &[String],
) -> Option<SweepTrim> {
    use crate::sweep::input::thrust_schedule::{parse_level_flight, parse_thrust_n};
    let physical = match (&raw.thrust_n, &raw.level_flight) {
        (None, None) => None,
        (Some(x), None) => parse_thrust_n(v, "trim.thrust_n", x, axis_names),
        (None, Some(x)) => parse_level_flight(v, "trim.level_flight", x),
        (Some(_), Some(_)) => {
            v.issue("trim", "", "give thrust_n or level_flight, not both");
            None
        }
    };
    let physical_given = raw.thrust_n.is_some() || raw.level_flight.is_some();
    if physical_given && (raw.thrust_coefficient.is_some() || raw.thrust_over_solidity.is_some()) {
        v.issue(
            "trim",
            "",
            "give one target: thrust_coefficient, thrust_over_solidity, thrust_n or level_flight",
        );
        return None;
    }
    if physical_given {
        return physical.map(|thrust| SweepTrim {
            quantity: ThrustQuantity::ThrustCoefficient,
            schedule: TrimSchedule::Fixed(f64::NAN),
            thrust: Some(thrust),
        });
    }
    let trim = match (&raw.thrust_coefficient, &raw.thrust_over_solidity) {
        (Some(x), None) => parse_schedule(v, "trim.thrust_coefficient", x).map(|s| {
            (
                ThrustQuantity::ThrustCoefficient,
                s,
                "trim.thrust_coefficient",
            )
        }),
        (None, Some(x)) => parse_schedule(v, "trim.thrust_over_solidity", x).map(|s| {
            (
                ThrustQuantity::ThrustOverSolidity,
                s,
                "trim.thrust_over_solidity",
            )
        }),
        _ => {
            v.issue(
                "trim",
                "",
                "give exactly one of thrust_coefficient, thrust_over_solidity, thrust_n or level_flight",
            );
            None
        }
    };
    trim.map(|(quantity, schedule, key)| {
        if let TrimSchedule::Tilt { tilt_deg, .. } = &schedule
            && let (Some(lo), Some(hi)) = (tilt_deg.first(), tilt_deg.last())
        {
            for t in grid_tilts {
                if t < lo || t > hi {
                    v.issue(
                        &format!("{key}.tilt_deg"),
                        format!("{tilt_deg:?}"),
                        format!("the grid's tilt {t} deg lies outside the schedule [{lo}, {hi}]"),
                    );
                    break;
                }
            }
        }
        SweepTrim {
            quantity,
            schedule,
            thrust: None,
        }
    })
}
