//! The charts of a sweep, drawn from its records, tracked branches and stability boundaries (no
//! recomputation), through the chart-data layer ([`super::chart_data`]):
//!
//! | file | chart |
//! |---|---|
//! | `vs_AXIS[_at_KEY_VALUE...].svg` | frequency above the damping of rotor flap modes and of lag and wing modes, along one grid line; all cases on one chart |
//! | `per_rev_vs_AXIS[...].svg` | frequency per rev along the line, with the integer per-rev lines |
//! | `locus_vs_AXIS[...].svg` | root locus along the line: frequency against the real part `-damping` |
//! | `trim_vs_AXIS[...].svg` | trim controls along the line |
//! | `map_CASE[_KEY_VALUE...].svg` | tilt x speed map of the least damping, regions labelled by the least-damped branch, zero contour |
//!
//! `AXIS` is the axis key the line runs along; the fixed coordinates follow as `KEY_VALUE`,
//! values printed at the grid's precision. Branches keep their style (colour and marker) in every
//! chart; cases are told apart by dash. Zero crossings are the summary's boundaries (refined
//! values where the run refined them), drawn with their values. Branches above the frequency
//! window ([`crate::sweep::input::chart_units::FrequencyWindow`]) are left out of the line charts, which count
//! them in the legend.

use super::boundaries::{Crossing as Boundary, CrossingDirection};
use super::chart_data::{Branch, ChartWindow, ModeStyles, branches_along, least_damped, line_ids};
use super::tracked::TrackedSweep;
use crate::analysis::modes::ModeFamily;
use crate::plot::numbers::{format_decimals, format_grid_value, grid_decimals, stable_side_range};
use crate::plot::{
    ColourKey, Crossing, HeatMap, LineChart, LineStyle, PlotError, RenderOptions, Series,
    StackedChart, render_heat_map, render_stacked, write_svg,
};
use crate::sweep::input::chart_units::DampingUnit;
use crate::sweep::input::grid::{Grid, SpeedUnit};
use crate::sweep::input::spec::ChartsSpec;
use crate::sweep::running::record::PointRecord;
use std::path::{Path, PathBuf};

/// Picks one control (deg) from a trim record.
type TrimPick = fn(&crate::sweep::running::record::TrimRecord) -> f64;

/// The styles of a sweep's tracked branches: the one assignment every chart, the report and
/// the workstation's export use.
#[must_use]
pub fn mode_styles(records: &[Option<PointRecord>], tracked: &TrackedSweep) -> ModeStyles {
    ModeStyles::of_records(records, &|id, k| tracked.label(id, k).map(str::to_owned))
}

/// The study's frequency window (`[charts] max_frequency_per_rev` / `max_frequency_hz`)
/// resolved against its branches: what the charts draw and what they leave out, for the
/// report.
#[must_use]
pub fn chart_window(
    records: &[Option<PointRecord>],
    tracked: &TrackedSweep,
    charts: &ChartsSpec,
) -> ChartWindow {
    mode_styles(records, tracked).window(charts.frequency_window)
}

/// Which damping panel a branch is drawn in (the paper's Fig. 12/13 split: flap modes, then
/// lag and wing modes), or none for inflow branches, which the frequency and damping charts
/// leave out as the paper does.
fn panel_of(family: ModeFamily) -> Option<usize> {
    match family {
        ModeFamily::Inflow => None,
        ModeFamily::Flap => Some(0),
        ModeFamily::Lag | ModeFamily::Pitch | ModeFamily::Drive | ModeFamily::Wing => Some(1),
    }
}

/// Axis label with unit for grid axis `axis`.
#[must_use]
pub fn axis_label(grid: &Grid, axis: usize) -> String {
    match axis {
        0 => "pylon tilt alpha_p (deg)".to_string(),
        1 => match grid.speed_unit {
            SpeedUnit::SpeedRatio => "flight speed V/(Omega R) (-)".to_string(),
            SpeedUnit::MetresPerSecond => "flight speed V (m/s)".to_string(),
            SpeedUnit::Knots => "flight speed V (kt)".to_string(),
        },
        k => grid.axes[k].name.clone(),
    }
}

/// The words of grid axis `axis` without its unit, as titles use them: `pylon tilt alpha_p`,
/// `flight speed V/(Omega R)`, `flight speed V`, or a parameter axis's key path.
#[must_use]
pub fn axis_words(grid: &Grid, axis: usize) -> String {
    match axis {
        0 => "pylon tilt alpha_p".to_string(),
        1 => match grid.speed_unit {
            SpeedUnit::SpeedRatio => "flight speed V/(Omega R)".to_string(),
            SpeedUnit::MetresPerSecond | SpeedUnit::Knots => "flight speed V".to_string(),
        },
        k => grid.axes[k].name.clone(),
    }
}

/// The aircraft as chart titles name it: its `name`, up to a parenthesis that would make a
/// title longer than a chart is wide (`Paper Table 1 tiltrotor, plausible fit`).
#[must_use]
pub fn title_aircraft(name: &str) -> &str {
    const LONGEST: usize = 48;
    match name.find(" (") {
        Some(k) if name.len() > LONGEST => &name[..k],
        _ => name,
    }
}

/// A chart's title: the aircraft, what is drawn, the line's fixed coordinates and the cases
/// (`Paper Table 1 tiltrotor: frequency and damping, V/(Omega R) = 0.6; wake bending,
/// uniform`).
fn chart_title(inputs: &ChartInputs<'_>, what: &str, line: &str, cases: &[String]) -> String {
    let mut title = match &inputs.charts.aircraft_name {
        Some(name) => format!("{}: {what}", title_aircraft(name)),
        None => what.to_owned(),
    };
    if !line.is_empty() {
        title.push_str(", ");
        title.push_str(line);
    }
    if !cases.is_empty() {
        // The cases by name while they read in one line; more, by their count (the legend
        // names them by dash).
        let names = cases.join(", ");
        title.push_str("; ");
        if names.chars().count() <= CASES_IN_TITLE_CHARS {
            title.push_str(&names);
        } else {
            title.push_str(&cases.len().to_string());
            title.push_str(" cases");
        }
    }
    title
}

/// The longest list of case names a title spells out.
const CASES_IN_TITLE_CHARS: usize = 60;

/// The unit of axis `axis` after a value (`deg`, `m/s`, `kt`, or nothing).
fn axis_unit(grid: &Grid, axis: usize) -> &'static str {
    match axis {
        0 => " deg",
        1 => match grid.speed_unit {
            SpeedUnit::SpeedRatio => "",
            SpeedUnit::MetresPerSecond => " m/s",
            SpeedUnit::Knots => " kt",
        },
        _ => "",
    }
}

/// All index combinations of the axes other than `along` (each a grid line).
fn lines_along(shape: &[usize], along: usize) -> Vec<Vec<usize>> {
    let mut lines = vec![vec![0; shape.len()]];
    for (k, &len) in shape.iter().enumerate() {
        if k == along {
            continue;
        }
        lines = lines
            .into_iter()
            .flat_map(|base| {
                (0..len).map(move |i| {
                    let mut b = base.clone();
                    b[k] = i;
                    b
                })
            })
            .collect();
    }
    lines
}

/// One fixed coordinate as a title shows it, at the grid's precision: `alpha_p = 30 deg`,
/// `V/(Omega R) = 0.3`, `V = 50 m/s`, `V = 100 kt`, or `key = value` for a parameter axis.
#[must_use]
pub fn coordinate_title(grid: &Grid, axis: usize, value: f64) -> String {
    let v = format_grid_value(&grid.axes[axis].values, value);
    match axis {
        0 => format!("alpha_p = {v} deg"),
        1 => match grid.speed_unit {
            SpeedUnit::SpeedRatio => format!("V/(Omega R) = {v}"),
            SpeedUnit::MetresPerSecond => format!("V = {v} m/s"),
            SpeedUnit::Knots => format!("V = {v} kt"),
        },
        k => format!("{} = {v}", grid.axes[k].name),
    }
}

/// The axes of a line other than `along` and those in `skip`: the fixed ones a name shows.
fn fixed_axes(grid: &Grid, along: usize, skip: &[usize]) -> Vec<usize> {
    (0..grid.axes.len())
        .filter(|k| *k != along && !skip.contains(k))
        .collect()
}

/// A line's fixed coordinates for chart titles (`alpha_p = 30 deg, V/(Omega R) = 0.3`).
fn line_title(grid: &Grid, index: &[usize], along: usize, skip: &[usize]) -> String {
    fixed_axes(grid, along, skip)
        .into_iter()
        .map(|k| coordinate_title(grid, k, grid.axes[k].values[index[k]]))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A file-name part: ASCII letters, digits, `.`, `-` and `_` kept, anything else `_`.
fn file_part(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// A line's fixed coordinates for file names: `speed_ratio_0.35` per axis, joined by `_`, the
/// values at the grid's precision.
fn line_key(grid: &Grid, index: &[usize], along: usize, skip: &[usize]) -> String {
    fixed_axes(grid, along, skip)
        .into_iter()
        .map(|k| {
            let axis = &grid.axes[k];
            file_part(&format!(
                "{}_{}",
                axis.name,
                format_grid_value(&axis.values, axis.values[index[k]])
            ))
        })
        .collect::<Vec<_>>()
        .join("_")
}

/// The file stem of the charts along `along` through `line`: `vs_tilt_deg_at_speed_ratio_0.3`
/// (no `_at_...` when the grid has no other axis).
#[must_use]
pub fn line_stem(grid: &Grid, line: &[usize], along: usize) -> String {
    let key = line_key(grid, line, along, &[]);
    if key.is_empty() {
        format!("vs_{}", file_part(&grid.axes[along].name))
    } else {
        format!("vs_{}_at_{key}", file_part(&grid.axes[along].name))
    }
}

/// The file name of a case's map on a parameter slice: `map_wake_bending.svg`,
/// `map_uniform_wing.modes.q1.mass_4640.svg`.
#[must_use]
pub fn map_file_name(grid: &Grid, case_name: &str, slice: &[usize]) -> String {
    let extra = line_key(grid, slice, usize::MAX, &[0, 1]);
    if extra.is_empty() {
        format!("map_{}.svg", file_part(case_name))
    } else {
        format!("map_{}_{extra}.svg", file_part(case_name))
    }
}

/// The boundaries of the summary on one line of one case along `along` for branch `mode`.
fn line_boundaries<'b>(
    boundaries: &'b [Boundary],
    grid: &Grid,
    case_name: &str,
    mode: &str,
    line: &[usize],
    along: usize,
) -> impl Iterator<Item = &'b Boundary> {
    let axis = grid.axes[along].name.clone();
    let fixed: Vec<(String, f64)> = (0..grid.axes.len())
        .filter(|k| *k != along)
        .map(|k| (grid.axes[k].name.clone(), grid.axes[k].values[line[k]]))
        .collect();
    let case_name = case_name.to_owned();
    let mode = mode.to_owned();
    boundaries.iter().filter(move |b| {
        b.case == case_name
            && b.mode == mode
            && b.axis == axis
            && fixed.iter().all(|(k, v)| b.line.get(k) == Some(v))
    })
}

/// The label of a crossing mark: branch and coordinate, refined values with the digits the
/// refinement resolved (a thousandth of the grid spacing), interpolated ones with `~` and one
/// digit more than the grid.
fn crossing_label(grid: &Grid, along: usize, boundary: &Boundary, case: Option<&str>) -> String {
    let decimals = grid_decimals(&grid.axes[along].values);
    let value = if boundary.refined {
        format_decimals(boundary.coordinate, decimals + 3)
    } else {
        format!("~{}", format_decimals(boundary.coordinate, decimals + 1))
    };
    let direction = match boundary.direction {
        CrossingDirection::StableToUnstable => "",
        CrossingDirection::UnstableToStable => " (restabilizes)",
    };
    let case = case.map_or_else(String::new, |c| format!(" ({c})"));
    format!(
        "{}{case} {value}{}{direction}",
        boundary.mode,
        axis_unit(grid, along)
    )
}

/// Everything the charts of a study are drawn from.
#[derive(Clone, Copy, Debug)]
pub struct ChartInputs<'a> {
    /// The grid.
    pub grid: &'a Grid,
    /// Records by flat id.
    pub records: &'a [Option<PointRecord>],
    /// Tracked branch names.
    pub tracked: &'a TrackedSweep,
    /// The stability boundaries (the summary's, refined where the run refined them).
    pub boundaries: &'a [Boundary],
    /// Which charts, in which units.
    pub charts: &'a ChartsSpec,
}

/// Renders every chart of a sweep into `out_dir` and returns the files written.
pub fn render_sweep_charts(
    out_dir: &Path,
    inputs: &ChartInputs<'_>,
) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(out_dir).map_err(|e| PlotError::Io {
        path: out_dir.to_path_buf(),
        source: e,
    })?;
    let grid = inputs.grid;
    let styles = mode_styles(inputs.records, inputs.tracked);
    let window = styles.window(inputs.charts.frequency_window);
    let mut written = Vec::new();
    let shape = grid.shape();
    for along in 0..shape.len() {
        if shape[along] < 2 || !inputs.charts.vs.contains(&grid.axes[along].name) {
            continue;
        }
        for line in lines_along(&shape, along) {
            written.extend(render_line(
                out_dir, inputs, &styles, &window, &line, along,
            )?);
        }
    }
    if inputs.charts.map && shape.len() >= 2 && shape[0] >= 2 && shape[1] >= 2 {
        let mut slice_shape = shape.clone();
        slice_shape[0] = 1;
        slice_shape[1] = 1;
        for slice in lines_along(&slice_shape, usize::MAX) {
            for case in 0..grid.cases.len() {
                written.push(render_map(out_dir, inputs, &slice, case)?);
            }
        }
    }
    Ok(written)
}

/// The charts along one grid line.
fn render_line(
    out_dir: &Path,
    inputs: &ChartInputs<'_>,
    styles: &ModeStyles,
    window: &ChartWindow,
    line: &[usize],
    along: usize,
) -> Result<Vec<PathBuf>, PlotError> {
    let grid = inputs.grid;
    let records = inputs.records;
    let (damping_unit, frequency_unit) = (inputs.charts.damping, inputs.charts.frequency);
    let xs = &grid.axes[along].values;
    let name = line_title(grid, line, along, &[]);
    let titled = |what: &str| chart_title(inputs, what, &name, &grid.cases);
    let x_label = axis_label(grid, along);
    let mut freq = LineChart::new("", &x_label, frequency_unit.axis_label());
    freq.robust_y = true;
    let mut damp = [
        LineChart::damping("Rotor flap modes", &x_label, damping_unit.axis_label()),
        LineChart::damping("Lag and wing modes", &x_label, damping_unit.axis_label()),
    ];
    let mut per_rev = LineChart::new("", &x_label, "frequency (per rev)");
    per_rev.robust_y = true;
    per_rev.reference_y = (1..=6)
        .map(|n| (f64::from(n), format!("{n}/rev")))
        .collect();
    let mut locus = LineChart::new("", "real part -damping (1/s)", "frequency (Hz)");
    locus.robust_y = true;
    locus.path_ends = Some((
        format_grid_value(xs, xs[0]),
        format_grid_value(xs, xs[xs.len() - 1]),
    ));
    locus.unstable_right = Some("unstable (real part > 0)".to_owned());
    let mut locus_x: Vec<f64> = Vec::new();
    let mut trim = LineChart::new("", &x_label, "pitch (deg)");
    let several_cases = grid.cases.len() > 1;
    let mut listed: Vec<String> = Vec::new();
    let label_of = |id: usize, k: usize| inputs.tracked.label(id, k).map(str::to_owned);
    for (case, case_name) in grid.cases.iter().enumerate() {
        let dash = LineStyle::of_case(case);
        let ids = line_ids(grid, case, line, along);
        let series_name = |label: &str| {
            if several_cases {
                format!("{label} ({case_name})")
            } else {
                label.to_owned()
            }
        };
        for branch in branches_along(records, &ids, styles, &label_of) {
            // Above the frequency window: counted in the legend, named in the report.
            if !window.contains(&branch.label) {
                continue;
            }
            let group = branch.info.group().name();
            let style = branch.info.style;
            // One legend row per branch; the cases' dashes have their own rows.
            let first = !listed.contains(&branch.label);
            if first {
                listed.push(branch.label.clone());
            }
            let make = |points| {
                let series = Series::styled(&branch.label, style, points)
                    .with_line(dash)
                    .in_group(group);
                if first {
                    series
                } else {
                    series.without_legend()
                }
            };
            // The root locus shows the rotor and wing branches, as the other charts do.
            let locus_points: Vec<(f64, Option<f64>)> = branch
                .modes
                .iter()
                .flatten()
                .map(|m| (-m.damping_per_s, Some(m.frequency_hz)))
                .filter(|p| p.0.is_finite() && p.1.is_some_and(f64::is_finite))
                .collect();
            let Some(panel) = panel_of(branch.info.family) else {
                continue;
            };
            locus_x.extend(locus_points.iter().map(|p| p.0));
            locus.series.push(make(locus_points));
            freq.series
                .push(make(branch.points(xs, |m| frequency_unit.value(m))));
            per_rev
                .series
                .push(make(branch.points(xs, |m| m.frequency_per_rev)));
            damp[panel]
                .series
                .push(make(branch.points(xs, |m| damping_unit.value(m))));
            add_crossings(&mut damp[panel], inputs, &branch, case, line, along);
        }
        let controls: [(&str, TrimPick); 3] = [
            ("theta_0", |t| t.collective_deg),
            ("theta_1c", |t| t.cyclic_cos_deg),
            ("theta_1s", |t| t.cyclic_sin_deg),
        ];
        for (k, (control, pick)) in controls.into_iter().enumerate() {
            let v: Vec<(f64, Option<f64>)> = xs
                .iter()
                .zip(&ids)
                .map(|(&x, id)| (x, id.and_then(|id| records[id].as_ref()?.trim().map(pick))))
                .collect();
            trim.series.push(
                Series::new(series_name(control), ColourKey(k), v)
                    .with_line(dash)
                    .with_markers(),
            );
        }
    }
    if several_cases {
        let dashes: Vec<(String, LineStyle)> = grid
            .cases
            .iter()
            .enumerate()
            .map(|(k, c)| (c.clone(), LineStyle::of_case(k)))
            .collect();
        for chart in [&mut freq, &mut per_rev, &mut locus] {
            chart.dash_legend.clone_from(&dashes);
        }
        damp[1].dash_legend.clone_from(&dashes);
    }
    let note = window.legend_note();
    for chart in [&mut freq, &mut per_rev, &mut locus] {
        chart.legend_notes.clone_from(&note);
    }
    // The real part is minus the damping: the unstable side (right) is never compressed.
    if let Some((least, most)) = stable_side_range(locus_x.iter().map(|x| -x).chain([0.0])) {
        let (lo, hi) = (-most, -least);
        let pad = 0.05 * (hi - lo).max(1e-9);
        locus.x_range = Some((lo - pad, hi + pad));
    }
    let stem = line_stem(grid, line, along);
    let mut written = Vec::new();
    let mut write = |file: String, chart: StackedChart, height: u32| -> Result<(), PlotError> {
        let path = out_dir.join(file);
        write_svg(
            &path,
            &render_stacked(&chart, &RenderOptions::new(1000, height))?,
        )?;
        written.push(path);
        Ok(())
    };
    if inputs.charts.frequency_damping {
        let [d0, d1] = damp;
        write(
            format!("{stem}.svg"),
            StackedChart {
                title: titled("Frequency and damping"),
                panels: vec![freq, d0, d1],
            },
            1100,
        )?;
        let first = format_grid_value(xs, xs[0]);
        let last = format_grid_value(xs, xs[xs.len() - 1]);
        write(
            format!("locus_{stem}.svg"),
            StackedChart {
                title: titled(&format!(
                    "Root locus along {} {first} to {last}{}",
                    axis_words(grid, along),
                    axis_unit(grid, along)
                )),
                panels: vec![locus],
            },
            800,
        )?;
        write(
            format!("per_rev_{stem}.svg"),
            StackedChart {
                title: titled("Frequency per rev"),
                panels: vec![per_rev],
            },
            700,
        )?;
    }
    if inputs.charts.trim {
        write(
            format!("trim_{stem}.svg"),
            StackedChart {
                title: titled("Trim controls"),
                panels: vec![trim],
            },
            500,
        )?;
    }
    Ok(written)
}

/// The summary's crossings of `branch` on this line, drawn in its colour with their values.
fn add_crossings(
    chart: &mut LineChart,
    inputs: &ChartInputs<'_>,
    branch: &Branch<'_>,
    case: usize,
    line: &[usize],
    along: usize,
) {
    let grid = inputs.grid;
    let case_name = &grid.cases[case];
    let shown_case = (grid.cases.len() > 1).then_some(case_name.as_str());
    for boundary in line_boundaries(
        inputs.boundaries,
        grid,
        case_name,
        &branch.label,
        line,
        along,
    ) {
        if !boundary.coordinate.is_finite() {
            continue;
        }
        chart.crossings.push(Crossing {
            x: boundary.coordinate,
            label: crossing_label(grid, along, boundary, shown_case),
            colour: branch.info.style.colour,
        });
    }
}

/// The map of the least damping of one case on one parameter slice.
fn render_map(
    out_dir: &Path,
    inputs: &ChartInputs<'_>,
    slice: &[usize],
    case: usize,
) -> Result<PathBuf, PlotError> {
    let grid = inputs.grid;
    let shape = grid.shape();
    let unit: DampingUnit = inputs.charts.damping;
    let case_name = &grid.cases[case];
    let mut values = Vec::with_capacity(shape[0] * shape[1]);
    let mut regions = Vec::with_capacity(shape[0] * shape[1]);
    for iy in 0..shape[1] {
        for ix in 0..shape[0] {
            let mut idx = slice.to_vec();
            idx[0] = ix;
            idx[1] = iy;
            let least = grid.id_of(case, &idx).and_then(|id| {
                let rec = inputs.records[id].as_ref()?;
                let (k, d) = least_damped(rec, unit)?;
                let label = inputs
                    .tracked
                    .label(id, k)
                    .map_or_else(|| rec.modes()[k].label.clone(), str::to_owned);
                Some((d, label))
            });
            values.push(least.as_ref().map(|l| l.0));
            regions.push(least.map(|l| l.1));
        }
    }
    let extra = line_title(grid, slice, usize::MAX, &[0, 1]);
    let title = chart_title(
        inputs,
        "Least damping and least-damped mode",
        &extra,
        std::slice::from_ref(case_name),
    );
    let mut map = HeatMap::new(
        title,
        axis_label(grid, 0),
        axis_label(grid, 1),
        format!("least damping ({})", unit.unit()),
        grid.axes[0].values.clone(),
        grid.axes[1].values.clone(),
        values,
    );
    map.regions = Some(regions);
    let path = out_dir.join(map_file_name(grid, case_name, slice));
    write_svg(
        &path,
        &render_heat_map(&map, &RenderOptions::new(1000, 700))?,
    )?;
    Ok(path)
}
