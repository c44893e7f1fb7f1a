//! Thrust demanded along a sweep in physical units: airplane-mode level flight (drag ~ V^2 up
//! to a torque limit, constant power above it), or a table of thrust against any grid axis.
//!
//! In level flight the rotor's thrust balances the aircraft's drag, `T = D ~ V^2` at constant
//! drag coefficient. An engine with a torque limit `Q_lim` (at constant rotor speed, a power
//! limit `P = Q_lim Omega`) reaches it at some speed `V_lim`; above that speed the rotor runs at
//! the limit torque, so the trim targets the torque, not a thrust. NASA/TP-2004-212262 gives
//! the XV-15's: 130,000 in lb, reached at 275 kt. The thrust at the limit, `T_lim`, is the one
//! that makes the trimmed torque equal `Q_lim` at `V_lim`; below `V_lim` the demand is
//! `T = T_lim (V / V_lim)^2`. The evaluator finds thrusts that meet a torque by the secant
//! method ([`crate::analysis::torque_trim::solve_for_torque`]) on the trim's period-mean
//! torque.

use crate::model::piecewise;
use serde::Serialize;

use crate::analysis::torque_trim::{thrust_coefficient, trim_at_torque};
use crate::sweep::input::keypath::as_number as number;

/// What the trim must meet at one point besides zero first-harmonic flapping.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ThrustDemand {
    /// A thrust (N).
    Thrust(f64),
    /// The thrust that makes the period-mean rotor torque this value (N m).
    Torque(f64),
    /// `(V / V_lim)^2` times the thrust that makes the torque `Q_lim` at `V_lim`:
    /// `(factor, torque N m, speed m/s)`.
    ScaledThrustAtTorque {
        /// `(V / V_lim)^2`.
        factor: f64,
        /// `Q_lim` (N m).
        torque_n_m: f64,
        /// `V_lim` (m/s).
        speed_m_s: f64,
    },
}

/// A thrust schedule over the grid.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum ThrustSchedule {
    /// Level flight with a torque limit (module documentation).
    LevelFlight {
        /// Torque limit `Q_lim` (N m).
        torque_limit_n_m: f64,
        /// Speed `V_lim` at which level flight reaches it (m/s).
        torque_limit_speed_m_s: f64,
    },
    /// Level flight with a given drag law `T = T_ref (V / V_ref)^2`, optionally capped by a
    /// torque limit above the speed where the thrust's torque would exceed it (found at each
    /// point by trimming).
    DragLaw {
        /// `T_ref` (N).
        reference_thrust_n: f64,
        /// `V_ref` (m/s).
        reference_speed_m_s: f64,
    },
    /// Linear interpolation of thrust (N) along one grid axis (clamped at the ends).
    Table {
        /// The grid axis it runs along (`speed_knots`, `tilt_deg`, a parameter key).
        axis: String,
        /// Axis values, strictly increasing.
        points: Vec<f64>,
        /// Thrust at those values (N).
        thrust_n: Vec<f64>,
    },
}

impl ThrustSchedule {
    /// The demand at flight speed `speed_m_s`; `axis_value` is the point's value of the
    /// table's axis (ignored by the level-flight kinds).
    #[must_use]
    pub fn demand(&self, speed_m_s: f64, axis_value: f64) -> ThrustDemand {
        match self {
            Self::LevelFlight {
                torque_limit_n_m,
                torque_limit_speed_m_s,
            } => {
                if speed_m_s >= *torque_limit_speed_m_s {
                    ThrustDemand::Torque(*torque_limit_n_m)
                } else {
                    ThrustDemand::ScaledThrustAtTorque {
                        factor: (speed_m_s / torque_limit_speed_m_s).powi(2),
                        torque_n_m: *torque_limit_n_m,
                        speed_m_s: *torque_limit_speed_m_s,
                    }
                }
            }
            Self::DragLaw {
                reference_thrust_n,
                reference_speed_m_s,
            } => {
                ThrustDemand::Thrust(reference_thrust_n * (speed_m_s / reference_speed_m_s).powi(2))
            }
            Self::Table {
                points, thrust_n, ..
            } => ThrustDemand::Thrust(interpolate(points, thrust_n, axis_value)),
        }
    }
}

/// Piecewise-linear interpolation, clamped outside `[xs[0], xs[last]]`.
#[must_use]
pub fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    match xs.len() {
        0 => f64::NAN,
        1 => ys[0],
        n => {
            if x <= xs[0] {
                return ys[0];
            }
            if x >= xs[n - 1] {
                return ys[n - 1];
            }
            let k = piecewise::segment(xs, x);
            piecewise::lerp(ys[k], ys[k + 1], piecewise::fraction(xs[k], xs[k + 1], x))
        }
    }
}

/// The trim's period-mean C_T that meets `demand` at `cond`, and the last trim solution of the
/// search (a warm start for the point's own trim), if a search was needed.
///
/// A thrust is converted to `C_T` with the model's density, radius and rotor speed. A torque
/// is met by [`crate::analysis::torque_trim::trim_at_torque`] on trims at `cond`. A thrust
/// scaled from a torque limit first meets the torque at the limit speed (same tilt), then
/// scales its `C_T`.
pub fn resolve_thrust_coefficient(
    model: &crate::model::system::Model,
    cond: &crate::model::system::FlightCondition,
    demand: ThrustDemand,
    settings: &crate::analysis::trim::TrimSettings,
    warm: Option<&crate::analysis::trim::TrimSolution>,
) -> Result<(f64, Option<crate::analysis::trim::TrimSolution>), String> {
    let (rho, radius, omega) = (model.density, model.rotor.radius_m, model.rotor.omega_rad_s);
    let tip_speed = omega * radius;
    match demand {
        ThrustDemand::Thrust(t) => Ok((thrust_coefficient(t, rho, radius, omega), None)),
        ThrustDemand::Torque(q) => {
            let (ct, sol) = trim_at_torque(model, cond, q, settings, warm)?;
            Ok((ct, Some(sol)))
        }
        ThrustDemand::ScaledThrustAtTorque {
            factor,
            torque_n_m,
            speed_m_s,
        } => {
            let mut at_limit = *cond;
            at_limit.speed_ratio = speed_m_s / tip_speed;
            let (ct, _) = trim_at_torque(model, &at_limit, torque_n_m, settings, None)?;
            Ok((factor * ct, None))
        }
    }
}

fn show(x: &toml::Value) -> String {
    x.to_string()
}

/// Knots to m/s (1 kt = 1852 / 3600 m/s).
pub const M_S_PER_KNOT: f64 = 1852.0 / 3600.0;

/// Parses `trim.thrust_n`: a number (N, everywhere) or `{ <axis> = [...], values = [...] }`
/// along one of the grid's `axes`.
pub fn parse_thrust_n(
    v: &mut crate::model::input::Validator,
    key: &str,
    value: &toml::Value,
    axes: &[String],
) -> Option<ThrustSchedule> {
    if let Some(x) = number(value) {
        v.positive(key, x);
        return Some(ThrustSchedule::Table {
            axis: axes.first().cloned().unwrap_or_default(),
            points: vec![0.0],
            thrust_n: vec![x],
        });
    }
    let Some(table) = value.as_table() else {
        v.issue(
            key,
            show(value),
            "must be a number (N) or { <grid axis> = [...], values = [...] }",
        );
        return None;
    };
    let axis: Vec<&String> = table.keys().filter(|k| k.as_str() != "values").collect();
    let [axis] = axis.as_slice() else {
        v.issue(
            key,
            show(value),
            format!(
                "needs `values` and exactly one grid axis ({})",
                axes.join(", ")
            ),
        );
        return None;
    };
    if !axes.iter().any(|a| a == *axis) {
        v.issue(
            &format!("{key}.{axis}"),
            show(&table[axis.as_str()]),
            format!("not an axis of the grid ({})", axes.join(", ")),
        );
        return None;
    }
    let list = |name: &str, v: &mut crate::model::input::Validator| {
        crate::sweep::input::keypath::number_list(v, key, table, name, show)
    };
    let points = list(axis, v);
    let thrust_n = list("values", v);
    if points.len() != thrust_n.len() || points.is_empty() {
        v.issue(
            &format!("{key}.values"),
            format!("{thrust_n:?}"),
            format!(
                "needs one value per point of {axis} ({} points)",
                points.len()
            ),
        );
        return None;
    }
    if !points.windows(2).all(|w| w[1] > w[0]) {
        v.issue(
            &format!("{key}.{axis}"),
            format!("{points:?}"),
            "must increase strictly",
        );
        return None;
    }
    for (i, t) in thrust_n.iter().enumerate() {
        v.finite(&format!("{key}.values[{i}]"), *t);
    }
    Some(ThrustSchedule::Table {
        axis: (*axis).clone(),
        points,
        thrust_n,
    })
}

/// A torque-limit speed: > 0 and within the speeds a sweep's axis accepts in its unit.
fn speed_in_range(v: &mut crate::model::input::Validator, key: &str, speed: f64, knots: bool) {
    use crate::model::input::ranges;
    let (range, unit) = if knots {
        (ranges::SPEED_KNOTS, " kt")
    } else {
        (ranges::SPEED_M_S, " m/s")
    };
    if !(speed.is_finite() && speed > 0.0) {
        v.issue(
            key,
            speed,
            format!("must be > 0 and lie in {}{unit}", show_range(range)),
        );
    } else if let Some(m) = ranges::outside(speed, range, unit) {
        v.issue(key, speed, m);
    }
}

fn show_range((lo, hi): (f64, f64)) -> String {
    format!("[{lo}, {hi}]")
}

/// Parses `trim.level_flight = { torque_limit_n_m = Q, torque_limit_speed_knots = V }` (or
/// `torque_limit_speed_m_s`).
pub fn parse_level_flight(
    v: &mut crate::model::input::Validator,
    key: &str,
    value: &toml::Value,
) -> Option<ThrustSchedule> {
    let Some(table) = value.as_table() else {
        v.issue(
            key,
            show(value),
            "must be { torque_limit_n_m = ..., torque_limit_speed_knots = ... }",
        );
        return None;
    };
    for k in table.keys() {
        if ![
            "torque_limit_n_m",
            "torque_limit_speed_knots",
            "torque_limit_speed_m_s",
        ]
        .contains(&k.as_str())
        {
            v.issue(
                &format!("{key}.{k}"),
                show(&table[k]),
                "unknown key; expected torque_limit_n_m and torque_limit_speed_knots or torque_limit_speed_m_s",
            );
        }
    }
    let get = |k: &str| table.get(k).map(|x| (number(x), show(x)));
    let torque = match get("torque_limit_n_m") {
        Some((Some(q), _)) => {
            v.positive(&format!("{key}.torque_limit_n_m"), q);
            q
        }
        Some((None, text)) => {
            v.issue(&format!("{key}.torque_limit_n_m"), text, "must be a number");
            return None;
        }
        None => {
            v.issue(&format!("{key}.torque_limit_n_m"), "", "missing");
            return None;
        }
    };
    let speed = match (
        get("torque_limit_speed_knots"),
        get("torque_limit_speed_m_s"),
    ) {
        (Some((Some(s), _)), None) => {
            speed_in_range(v, &format!("{key}.torque_limit_speed_knots"), s, true);
            s * M_S_PER_KNOT
        }
        (None, Some((Some(s), _))) => {
            speed_in_range(v, &format!("{key}.torque_limit_speed_m_s"), s, false);
            s
        }
        _ => {
            v.issue(
                key,
                show(value),
                "give one number: torque_limit_speed_knots or torque_limit_speed_m_s",
            );
            return None;
        }
    };
    Some(ThrustSchedule::LevelFlight {
        torque_limit_n_m: torque,
        torque_limit_speed_m_s: speed,
    })
}
