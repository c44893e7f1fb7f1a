//! The grid's axes: pylon tilt, one speed axis, and aircraft parameters by key path.

use super::CaseSpec;
use super::raw::{AxisRange, RawAxis, RawGrid};
use crate::model::input::{Validator, ranges};
use crate::sweep::input::grid::{Axis, Grid, SpeedUnit};
use crate::sweep::input::keypath;

/// Largest number of values one axis may have.
pub const MAX_AXIS_VALUES: usize = 100_000;
/// Largest number of points a sweep may have (cases x axes).
pub const MAX_GRID_POINTS: usize = 10_000_000;

/// Names no parameter axis may take: the tilt and speed axes, and the speed axis's former name.
const RESERVED_AXIS_NAMES: [&str; 5] = [
    "tilt_deg",
    "speed_ratio",
    "speed_m_s",
    "speed_knots",
    "advance_ratio",
];

/// The values of one axis: `{ start, stop, step }` (stop included when on the grid) or
/// `{ values = [...] }` (strictly monotonic); issues go to `v` under `key`.
fn axis_values(v: &mut Validator, key: &str, range: AxisRange) -> Vec<f64> {
    let AxisRange {
        start,
        stop,
        step,
        values,
    } = range;
    match (start, stop, step, values) {
        (None, None, None, Some(values)) => {
            if values.is_empty() {
                v.issue(&format!("{key}.values"), "[]", "needs at least one value");
            }
            for (i, x) in values.iter().enumerate() {
                v.finite(&format!("{key}.values[{i}]"), *x);
            }
            let increasing = values.windows(2).all(|w| w[1] > w[0]);
            let decreasing = values.windows(2).all(|w| w[1] < w[0]);
            if !(increasing || decreasing) {
                v.issue(
                    &format!("{key}.values"),
                    format!("{values:?}"),
                    "values must be strictly increasing or strictly decreasing",
                );
            }
            if values.len() > MAX_AXIS_VALUES {
                v.issue(
                    &format!("{key}.values"),
                    values.len(),
                    format!("at most {MAX_AXIS_VALUES} values per axis"),
                );
            }
            values
        }
        (Some(start), Some(stop), Some(step), None) => {
            let mut bad = false;
            for (name, x) in [("start", start), ("stop", stop)] {
                if !x.is_finite() {
                    v.issue(&format!("{key}.{name}"), x, "must be a finite number");
                    bad = true;
                }
            }
            if !(step.is_finite() && step > 0.0) {
                v.issue(&format!("{key}.step"), step, "step must be > 0");
                bad = true;
            }
            if stop < start {
                v.issue(
                    &format!("{key}.stop"),
                    stop,
                    format!("stop must be >= start ({start})"),
                );
                bad = true;
            }
            if bad {
                return Vec::new();
            }
            // Values start + i step; stop is included when within 1e-9 steps of the grid.
            let span = (stop - start) / step;
            let steps = (span + 1e-9).floor();
            if steps + 1.0 > MAX_AXIS_VALUES as f64 {
                v.issue(
                    &format!("{key}.step"),
                    step,
                    format!("gives {} values, more than {MAX_AXIS_VALUES}", steps + 1.0),
                );
                return Vec::new();
            }
            let n = steps as usize + 1;
            (0..n)
                .map(|i| {
                    let x = start + i as f64 * step;
                    if (x - stop).abs() <= 1e-9 * step {
                        stop
                    } else {
                        x
                    }
                })
                .collect()
        }
        _ => {
            v.issue(
                key,
                "",
                "give either { start, stop, step } or { values = [...] }",
            );
            Vec::new()
        }
    }
}

/// A speed axis in m/s or knots, checked as V/(Omega R) against [`ranges::SPEED_RATIO`] with
/// each case's rotor speed and radius (the aircraft with the case's overrides), so that a speed
/// is accepted in any unit exactly when `point --speed` accepts it as a speed ratio. A rotor
/// speed or radius varied by a parameter axis is checked point by point when the sweep runs.
pub(super) fn check_speed_ratio(
    v: &mut Validator,
    grid: &Grid,
    aircraft: &toml::Value,
    cases: &[CaseSpec],
) {
    if grid.speed_unit == SpeedUnit::SpeedRatio {
        return;
    }
    let key = format!("grid.{}", grid.speed_unit.axis_name());
    let mut reported = vec![false; grid.axes[1].values.len()];
    for case in cases {
        let mut probe = aircraft.clone();
        for (path, value) in &case.overrides {
            let _ = keypath::set_existing(&mut probe, path, value);
        }
        let omega = keypath::number_at(&probe, "rotor.rotor_speed_rad_s");
        let radius = keypath::number_at(&probe, "rotor.radius_m");
        let (Some(omega), Some(radius)) = (omega, radius) else {
            continue;
        };
        if !(omega.is_finite() && omega > 0.0 && radius.is_finite() && radius > 0.0) {
            continue;
        }
        for (i, x) in grid.axes[1].values.iter().enumerate() {
            let ratio = crate::sweep::input::grid::Speed {
                unit: grid.speed_unit,
                value: *x,
            }
            .speed_ratio(omega, radius);
            if !reported[i]
                && let Some(m) = ranges::outside(ratio, ranges::SPEED_RATIO, "")
            {
                reported[i] = true;
                v.issue(
                    &format!("{key}[{i}]"),
                    x,
                    format!(
                        "is V/(Omega R) = {ratio:.4} with the tip speed Omega R = {:.1} m/s of \
                         case {:?} (rotor.rotor_speed_rad_s = {omega}, rotor.radius_m = {radius}); \
                         V/(Omega R) {m}",
                        omega * radius,
                        case.name
                    ),
                );
            }
        }
    }
}

/// The `[grid]` table, validated: a parameter axis must name an existing aircraft key (in
/// `aircraft`, called `aircraft_name` in messages) that no override sets.
pub(super) fn parse_grid(
    v: &mut Validator,
    g: &RawGrid,
    aircraft: &toml::Value,
    aircraft_name: &str,
    overrides: &[(String, toml::Value)],
    cases: &[CaseSpec],
) -> Grid {
    let tilt = axis_values(v, "grid.tilt_deg", g.tilt_deg.range());
    for (i, t) in tilt.iter().enumerate() {
        if let Some(m) = ranges::outside(*t, ranges::TILT_DEG, " deg") {
            v.issue(&format!("grid.tilt_deg[{i}]"), t, format!("tilt {m}"));
        }
    }
    if let Some(old) = &g.advance_ratio {
        v.issue(
            "grid.advance_ratio",
            keypath::show(old),
            "the flight speed axis V/(Omega R) is now called `grid.speed_ratio`: write \
             `speed_ratio = ...` instead (advance_ratio now means only mu = V cos(alpha_p)/(Omega R), \
             which is not a sweep axis)",
        );
    }
    let speeds: Vec<(SpeedUnit, &RawAxis)> = [
        (SpeedUnit::SpeedRatio, &g.speed_ratio),
        (SpeedUnit::MetresPerSecond, &g.speed_m_s),
        (SpeedUnit::Knots, &g.speed_knots),
    ]
    .into_iter()
    .filter_map(|(u, a)| a.as_ref().map(|a| (u, a)))
    .collect();
    let (speed_unit, speed_values) = if let [(unit, axis)] = speeds.as_slice() {
        let key = format!("grid.{}", unit.axis_name());
        let values = axis_values(v, &key, axis.range());
        for (i, x) in values.iter().enumerate() {
            let (range, unit_text, what) = match unit {
                SpeedUnit::SpeedRatio => (ranges::SPEED_RATIO, "", "V/(Omega R) "),
                SpeedUnit::MetresPerSecond => (ranges::SPEED_M_S, " m/s", "speed "),
                SpeedUnit::Knots => (ranges::SPEED_KNOTS, " kt", "speed "),
            };
            if let Some(m) = ranges::outside(*x, range, unit_text) {
                v.issue(&format!("{key}[{i}]"), x, format!("{what}{m}"));
            }
        }
        (*unit, values)
    } else {
        if !(speeds.is_empty() && g.advance_ratio.is_some()) {
            let found: Vec<&str> = speeds.iter().map(|(u, _)| u.axis_name()).collect();
            v.issue(
                "grid",
                format!("[{}]", found.join(", ")),
                "give exactly one speed axis: speed_ratio (V/(Omega R)), speed_m_s or speed_knots",
            );
        }
        (SpeedUnit::SpeedRatio, Vec::new())
    };
    let mut axes = vec![
        Axis {
            name: "tilt_deg".into(),
            values: tilt,
        },
        Axis {
            name: speed_unit.axis_name().into(),
            values: speed_values,
        },
    ];
    for (i, p) in g.parameter.iter().enumerate() {
        let key = format!("grid.parameter[{i}]");
        let values = axis_values(v, &key, p.range());
        if RESERVED_AXIS_NAMES.contains(&p.key.as_str()) || axes.iter().any(|a| a.name == p.key) {
            v.issue(
                &format!("{key}.key"),
                format!("{:?}", p.key),
                "names an axis that already exists",
            );
        }
        if overrides.iter().any(|(k, _)| *k == p.key)
            || cases
                .iter()
                .any(|c| c.overrides.iter().any(|(k, _)| *k == p.key))
        {
            v.issue(
                &format!("{key}.key"),
                format!("{:?}", p.key),
                "is also overridden; an axis and an override of one key are ambiguous",
            );
        }
        if let Some(first) = values.first() {
            let mut probe = aircraft.clone();
            let as_value = toml::Value::Float(*first);
            if let Err(reason) = keypath::set_existing(&mut probe, &p.key, &as_value) {
                v.issue(
                    &format!("{key}.key"),
                    format!("{:?}", p.key),
                    format!("{reason} ({aircraft_name})"),
                );
            } else if keypath::is_integer_at(aircraft, &p.key)
                && values.iter().any(|x| x.fract() != 0.0)
            {
                v.issue(
                    &format!("{key}.values"),
                    format!("{values:?}"),
                    format!("`{}` is an integer in the aircraft", p.key),
                );
            }
        }
        axes.push(Axis {
            name: p.key.clone(),
            values,
        });
    }
    let grid = Grid {
        cases: cases.iter().map(|c| c.name.clone()).collect(),
        speed_unit,
        axes,
    };
    let total = grid
        .axes
        .iter()
        .map(|a| a.values.len() as f64)
        .product::<f64>()
        * grid.cases.len() as f64;
    if total > MAX_GRID_POINTS as f64 {
        v.issue(
            "grid",
            total,
            format!("points (cases x axes); at most {MAX_GRID_POINTS}"),
        );
    }
    grid
}
