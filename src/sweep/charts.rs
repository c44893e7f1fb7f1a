//! The charts of a sweep, drawn from its records and tracked labels (no recomputation):
//! frequency and damping against tilt or speed along every grid line (all cases on one chart,
//! modes coloured by tracked label, cases by line style, zero crossings marked), the tilt x
//! speed map of the least-damped mode's damping with its zero contour, and the trim controls.

use super::boundaries::crossings_along;
use super::grid::{Grid, SpeedUnit};
use super::record::PointRecord;
use super::tracked::TrackedSweep;
use crate::analysis::modes::ModeFamily;
use crate::plot::{
    ColourTracker, Crossing, HeatMap, LineChart, LineStyle, PlotError, RenderOptions, Series,
    StackedChart, render_heat_map, render_stacked, write_svg,
};
use std::path::{Path, PathBuf};

/// Picks one control (deg) from a trim record.
type TrimPick = fn(&super::record::TrimRecord) -> f64;

/// Line styles of the cases, in case order.
const CASE_STYLES: [LineStyle; 3] = [LineStyle::Solid, LineStyle::Dashed, LineStyle::Dotted];

/// Which damping panel a mode label belongs to (the paper's Fig. 12/13 split: flap modes,
/// then lag and wing modes), or none for inflow modes.
fn panel_of(label: &str) -> Option<usize> {
    match ModeFamily::of_label(label) {
        ModeFamily::Inflow => None,
        ModeFamily::Flap => Some(0),
        ModeFamily::Lag | ModeFamily::Wing => Some(1),
    }
}

/// Axis label with unit for grid axis `axis`.
fn axis_label(grid: &Grid, axis: usize) -> String {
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

/// One fixed coordinate as a title shows it: `alpha_p = 30 deg`, `V/(Omega R) = 0.3`,
/// `V = 50 m/s`, `V = 100 kt`, or `key = value` for a parameter axis.
fn coordinate_title(grid: &Grid, axis: usize, value: f64) -> String {
    match axis {
        0 => format!("alpha_p = {value} deg"),
        1 => match grid.speed_unit {
            SpeedUnit::SpeedRatio => format!("V/(Omega R) = {value}"),
            SpeedUnit::MetresPerSecond => format!("V = {value} m/s"),
            SpeedUnit::Knots => format!("V = {value} kt"),
        },
        k => format!("{} = {value}", grid.axes[k].name),
    }
}

/// The fixed coordinates of a line (all axes but `along`, those in `skip` left out), each as
/// `describe(axis, value)` gives it, joined by commas.
fn line_name(
    grid: &Grid,
    index: &[usize],
    along: usize,
    skip: &[usize],
    describe: impl Fn(usize, f64) -> String,
) -> String {
    grid.axes
        .iter()
        .enumerate()
        .filter(|(k, _)| *k != along && !skip.contains(k))
        .map(|(k, a)| describe(k, a.values[index[k]]))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A line's fixed coordinates for chart titles (`alpha_p = 30 deg, V/(Omega R) = 0.3`).
fn line_title(grid: &Grid, index: &[usize], along: usize, skip: &[usize]) -> String {
    line_name(grid, index, along, skip, |k, v| {
        coordinate_title(grid, k, v)
    })
}

/// A line's fixed coordinates for file names, by axis key (`speed_ratio = 0.3`).
fn line_key(grid: &Grid, index: &[usize], along: usize, skip: &[usize]) -> String {
    line_name(grid, index, along, skip, |k, v| {
        format!("{} = {v}", grid.axes[k].name)
    })
}

fn file_part(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect::<String>()
        .replace("__", "_")
}

/// Renders every chart of a sweep into `out_dir` and returns the files written.
pub fn render_sweep_charts(
    out_dir: &Path,
    grid: &Grid,
    records: &[Option<PointRecord>],
    tracked: &TrackedSweep,
) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(out_dir).map_err(|e| PlotError::Io {
        path: out_dir.to_path_buf(),
        source: e,
    })?;
    let mut colours = ColourTracker::new();
    let mut written = Vec::new();
    let shape = grid.shape();
    let options = RenderOptions::new(1000, 1100);
    for along in 0..2.min(shape.len()) {
        if shape[along] < 2 {
            continue;
        }
        let xs = &grid.axes[along].values;
        for line in lines_along(&shape, along) {
            let name = line_title(grid, &line, along, &[]);
            let x_label = axis_label(grid, along);
            let mut freq =
                LineChart::new(format!("Frequencies, {name}"), &x_label, "frequency (Hz)");
            let mut damp = [
                LineChart::damping(
                    format!("Damping of flap modes, {name}"),
                    &x_label,
                    "damping (1/s)",
                ),
                LineChart::damping(
                    format!("Damping of lag and wing modes, {name}"),
                    &x_label,
                    "damping (1/s)",
                ),
            ];
            let mut trim =
                LineChart::new(format!("Trim controls, {name}"), &x_label, "pitch (deg)");
            for (case, case_name) in grid.cases.iter().enumerate() {
                let style = CASE_STYLES[case % CASE_STYLES.len()];
                let ids: Vec<Option<usize>> = (0..xs.len())
                    .map(|i| {
                        let mut idx = line.clone();
                        idx[along] = i;
                        grid.id_of(case, &idx)
                    })
                    .collect();
                // Labels seen on this line, in order of first appearance.
                let mut labels: Vec<String> = Vec::new();
                for id in ids.iter().flatten() {
                    if let Some(rec) = &records[*id] {
                        for k in 0..rec.modes().len() {
                            if let Some(l) = tracked.label(*id, k)
                                && !labels.iter().any(|x| x == l)
                            {
                                labels.push(l.to_string());
                            }
                        }
                    }
                }
                for label in &labels {
                    // The panel follows what the mode is at its points (their own labels):
                    // inflow-dominated modes are left out, as in the paper's figures.
                    let panels: Vec<Option<usize>> = ids
                        .iter()
                        .flatten()
                        .filter_map(|&id| {
                            let rec = records[id].as_ref()?;
                            let k = (0..rec.modes().len())
                                .find(|&k| tracked.label(id, k) == Some(label.as_str()))?;
                            Some(panel_of(&rec.modes()[k].label))
                        })
                        .collect();
                    if panels.iter().any(Option::is_none) {
                        continue;
                    }
                    let Some(panel) = panels.first().copied().flatten() else {
                        continue;
                    };
                    let value =
                        |f: &dyn Fn(&super::record::ModeReport) -> f64| -> Vec<Option<f64>> {
                            ids.iter()
                                .map(|id| {
                                    let id = (*id)?;
                                    let rec = records[id].as_ref()?;
                                    let k = (0..rec.modes().len())
                                        .find(|&k| tracked.label(id, k) == Some(label.as_str()))?;
                                    Some(f(&rec.modes()[k]))
                                })
                                .collect()
                        };
                    let series_name = if grid.cases.len() > 1 {
                        format!("{label} ({case_name})")
                    } else {
                        label.clone()
                    };
                    let colour = colours.key(label);
                    let f = value(&|m| m.frequency_hz);
                    let d = value(&|m| m.damping_per_s);
                    for c in crossings_along(xs, &d) {
                        damp[panel].crossings.push(Crossing {
                            x: c.coordinate,
                            label: format!("{label} {:.3}", c.coordinate),
                            colour,
                        });
                    }
                    let pts = |v: Vec<Option<f64>>| xs.iter().copied().zip(v).collect::<Vec<_>>();
                    freq.series.push(
                        Series::new(&series_name, colour, pts(f))
                            .with_line(style)
                            .with_markers(),
                    );
                    damp[panel].series.push(
                        Series::new(&series_name, colour, pts(d))
                            .with_line(style)
                            .with_markers(),
                    );
                }
                let controls: [(&str, TrimPick); 3] = [
                    ("theta_0", |t| t.collective_deg),
                    ("theta_1c", |t| t.cyclic_cos_deg),
                    ("theta_1s", |t| t.cyclic_sin_deg),
                ];
                for (control, pick) in controls {
                    let v: Vec<(f64, Option<f64>)> = xs
                        .iter()
                        .zip(&ids)
                        .map(|(&x, id)| {
                            (x, id.and_then(|id| records[id].as_ref()?.trim().map(pick)))
                        })
                        .collect();
                    let series_name = if grid.cases.len() > 1 {
                        format!("{control} ({case_name})")
                    } else {
                        control.to_string()
                    };
                    trim.series.push(
                        Series::new(series_name, colours.key(control), v)
                            .with_line(style)
                            .with_markers(),
                    );
                }
            }
            let stem = format!(
                "vs_{}_{}",
                grid.axes[along].name,
                file_part(&line_key(grid, &line, along, &[]))
            );
            let [d0, d1] = damp;
            let chart = StackedChart {
                title: format!("Frequency and damping, {name}"),
                panels: vec![freq, d0, d1],
            };
            let path = out_dir.join(format!("{stem}.svg"));
            write_svg(&path, &render_stacked(&chart, &options)?)?;
            written.push(path);
            let path = out_dir.join(format!("trim_{stem}.svg"));
            let trim_chart = StackedChart {
                title: format!("Trim, {name}"),
                panels: vec![trim],
            };
            write_svg(
                &path,
                &render_stacked(&trim_chart, &RenderOptions::new(1000, 500))?,
            )?;
            written.push(path);
        }
    }
    // Maps of the least-damped mode over tilt x speed, per case and parameter slice.
    if shape.len() >= 2 && shape[0] >= 2 && shape[1] >= 2 {
        let mut slice_shape = shape.clone();
        slice_shape[0] = 1;
        slice_shape[1] = 1;
        for slice in lines_along(&slice_shape, usize::MAX) {
            for (case, case_name) in grid.cases.iter().enumerate() {
                let mut values = Vec::with_capacity(shape[0] * shape[1]);
                for iy in 0..shape[1] {
                    for ix in 0..shape[0] {
                        let mut idx = slice.clone();
                        idx[0] = ix;
                        idx[1] = iy;
                        let v = grid.id_of(case, &idx).and_then(|id| {
                            let rec = records[id].as_ref()?;
                            rec.modes()
                                .iter()
                                .map(|m| m.damping_per_s)
                                .min_by(f64::total_cmp)
                        });
                        values.push(v);
                    }
                }
                let extra = line_title(grid, &slice, usize::MAX, &[0, 1]);
                let extra_key = line_key(grid, &slice, usize::MAX, &[0, 1]);
                let title = if extra.is_empty() {
                    format!("Least damping over the grid, case {case_name}")
                } else {
                    format!("Least damping over the grid, case {case_name}, {extra}")
                };
                let map = HeatMap::new(
                    title,
                    axis_label(grid, 0),
                    axis_label(grid, 1),
                    "least damping (1/s)",
                    grid.axes[0].values.clone(),
                    grid.axes[1].values.clone(),
                    values,
                );
                let path = out_dir.join(format!(
                    "map_{}{}.svg",
                    file_part(case_name),
                    if extra_key.is_empty() {
                        String::new()
                    } else {
                        format!("_{}", file_part(&extra_key))
                    }
                ));
                write_svg(
                    &path,
                    &render_heat_map(&map, &RenderOptions::new(1000, 700))?,
                )?;
                written.push(path);
            }
        }
    }
    Ok(written)
}
