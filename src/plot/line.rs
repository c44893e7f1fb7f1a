//! Line charts: frequency, damping, trim controls or time histories against one axis, and
//! several of them stacked on a shared x axis.

use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::PlotError;
use super::decimate::{clip_polyline, decimate_run};
use super::layout::{
    Area, LegendEntry, LegendSample, TickFormat, X_LABELS, Y_LABELS, check_size, draw_legend,
    drawing, font, legend_width_px, padded_range, text_width_px,
};
use super::style::{ColourKey, LineStyle, RenderOptions, Rgb, Theme};

/// One curve of a line chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend entry, e.g. `"q2 wake bending"`.
    pub name: String,
    /// Colour identity (a tracked mode keeps its key in every chart).
    pub colour: ColourKey,
    /// Line style; tells cases apart on one chart.
    pub line: LineStyle,
    /// Draw a dot at every point (useful on coarse sweep grids).
    pub markers: bool,
    /// Points `(x, y)`; `None` (or a non-finite y) is a failed point and breaks the line.
    /// An isolated point between two breaks is drawn as a dot.
    pub points: Vec<(f64, Option<f64>)>,
}

impl Series {
    /// A solid series without markers.
    #[must_use]
    pub fn new(
        name: impl Into<String>,
        colour: ColourKey,
        points: Vec<(f64, Option<f64>)>,
    ) -> Self {
        Self {
            name: name.into(),
            colour,
            line: LineStyle::Solid,
            markers: false,
            points,
        }
    }

    /// The same series with another line style.
    #[must_use]
    pub fn with_line(mut self, line: LineStyle) -> Self {
        self.line = line;
        self
    }

    /// The same series with markers at its points.
    #[must_use]
    pub fn with_markers(mut self) -> Self {
        self.markers = true;
        self
    }

    /// The maximal runs of consecutive valid points: the pieces of the drawn line.
    #[must_use]
    pub fn runs(&self) -> Vec<Vec<(f64, f64)>> {
        let mut runs = Vec::new();
        let mut current = Vec::new();
        for &(x, y) in &self.points {
            match y.filter(|v| v.is_finite()) {
                Some(y) => current.push((x, y)),
                None => {
                    if !current.is_empty() {
                        runs.push(std::mem::take(&mut current));
                    }
                }
            }
        }
        if !current.is_empty() {
            runs.push(current);
        }
        runs
    }
}

/// An instability crossing: where a series' damping passes through zero.
#[derive(Clone, Debug, PartialEq)]
pub struct Crossing {
    /// Abscissa of the crossing (e.g. tilt in deg).
    pub x: f64,
    /// Text drawn beside the mark, e.g. `"q2 23.4°"`.
    pub label: String,
    /// Colour of the mode that crosses.
    pub colour: ColourKey,
}

/// A chart of one or more series against a common x axis.
#[derive(Clone, Debug, PartialEq)]
pub struct LineChart {
    /// Title above the chart (a panel caption inside a [`StackedChart`]; may be empty).
    pub title: String,
    /// x-axis label with unit, e.g. `"pylon tilt (deg)"`.
    pub x_label: String,
    /// y-axis label with unit, e.g. `"damping ratio (-)"`.
    pub y_label: String,
    /// The curves, drawn in order.
    pub series: Vec<Series>,
    /// Crossings drawn as vertical marks in the crossing mode's colour, with a ring on the
    /// zero line and the label beside it.
    pub crossings: Vec<Crossing>,
    /// Draw a horizontal line at y = 0.
    pub zero_line: bool,
    /// Shade y < 0 (the unstable region of a damping chart) with this legend label.
    pub unstable_region: Option<String>,
    /// Fixed x range; by default the data's extent.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; by default the data's extent padded by 5 % (including 0 when the zero
    /// line or the unstable region is drawn).
    pub y_range: Option<(f64, f64)>,
}

impl LineChart {
    /// An empty chart with a title and axis labels.
    #[must_use]
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            crossings: Vec::new(),
            zero_line: false,
            unstable_region: None,
            x_range: None,
            y_range: None,
        }
    }

    /// An empty damping chart: zero line and the region below zero shaded as unstable.
    #[must_use]
    pub fn damping(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        let mut chart = Self::new(title, x_label, y_label);
        chart.zero_line = true;
        chart.unstable_region = Some("unstable (damping < 0)".to_owned());
        chart
    }

    fn check(&self) -> Result<(), PlotError> {
        for series in &self.series {
            if let Some(&(x, _)) = series.points.iter().find(|p| !p.0.is_finite()) {
                return Err(PlotError::InvalidData(format!(
                    "series {:?} has a non-finite x = {x}",
                    series.name
                )));
            }
        }
        if let Some(c) = self.crossings.iter().find(|c| !c.x.is_finite()) {
            return Err(PlotError::InvalidData(format!(
                "crossing {:?} has a non-finite x = {}",
                c.label, c.x
            )));
        }
        for (name, range) in [("x_range", self.x_range), ("y_range", self.y_range)] {
            if let Some((lo, hi)) = range {
                if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                    return Err(PlotError::InvalidData(format!(
                        "chart {:?}: {name} = ({lo}, {hi}) must be finite and increasing",
                        self.title
                    )));
                }
            }
        }
        Ok(())
    }

    fn data_x_range(&self) -> Option<(f64, f64)> {
        self.x_range.or_else(|| {
            padded_range(
                self.series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| p.0))
                    .chain(self.crossings.iter().map(|c| c.x)),
                false,
            )
        })
    }

    fn data_y_range(&self, x_range: (f64, f64)) -> (f64, f64) {
        if let Some(range) = self.y_range {
            return range;
        }
        let include_zero = self.zero_line || self.unstable_region.is_some();
        let ys = self
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| p.0 >= x_range.0 && p.0 <= x_range.1)
            .filter_map(|p| p.1)
            .chain(include_zero.then_some(0.0));
        padded_range(ys, true).unwrap_or((0.0, 1.0))
    }

    /// Legend rows of this chart (series in order, without repeats, then region and marks).
    fn legend(&self) -> Vec<LegendEntry> {
        let mut entries: Vec<LegendEntry> = Vec::new();
        for s in &self.series {
            let entry = LegendEntry {
                label: s.name.clone(),
                sample: LegendSample::Line {
                    colour: s.colour.colour(),
                    style: s.line,
                    marker: s.markers,
                },
            };
            if !entries.contains(&entry) {
                entries.push(entry);
            }
        }
        entries
    }

    fn region_legend(&self, theme: Theme) -> Vec<LegendEntry> {
        let mut entries = Vec::new();
        if let Some(label) = &self.unstable_region {
            entries.push(LegendEntry {
                label: label.clone(),
                sample: LegendSample::Swatch {
                    colour: theme.unstable_tint(),
                    opacity: theme.unstable_opacity() * 2.0,
                },
            });
        }
        if !self.crossings.is_empty() {
            entries.push(LegendEntry {
                label: "damping crosses zero".to_owned(),
                sample: LegendSample::Ring {
                    colour: theme.foreground(),
                },
            });
        }
        entries
    }
}

/// Several line charts stacked top to bottom on a shared x axis (e.g. frequency above
/// damping), with one title and one legend.
#[derive(Clone, Debug, PartialEq)]
pub struct StackedChart {
    /// Title above all panels.
    pub title: String,
    /// Panels from top to bottom; the x label of the last one is shown.
    pub panels: Vec<LineChart>,
}

impl StackedChart {
    /// Frequency above damping, sharing the x axis: the usual stability chart.
    #[must_use]
    pub fn frequency_damping(
        title: impl Into<String>,
        frequency: LineChart,
        damping: LineChart,
    ) -> Self {
        Self {
            title: title.into(),
            panels: vec![frequency, damping],
        }
    }
}

/// Several histories of one quantity on one chart with a zero line (the conversion's
/// comparison of inflow models): one series per `(label, points)`, coloured in order and told
/// apart by line style (solid, dashed, dotted, again), rendered at the default size.
pub fn render_history_comparison(
    title: &str,
    x_label: &str,
    y_label: &str,
    histories: &[(&str, Vec<(f64, f64)>)],
) -> Result<String, PlotError> {
    const STYLES: [LineStyle; 3] = [LineStyle::Solid, LineStyle::Dashed, LineStyle::Dotted];
    let mut chart = LineChart::new(title, x_label, y_label);
    chart.zero_line = true;
    for (k, (label, points)) in histories.iter().enumerate() {
        let points = points.iter().map(|&(x, y)| (x, Some(y))).collect();
        chart
            .series
            .push(Series::new(*label, ColourKey(k), points).with_line(STYLES[k % STYLES.len()]));
    }
    render_line_chart(&chart, &RenderOptions::default())
}

/// Render one line chart as SVG text: title, framed plot with grid, axis labels, the series
/// (decimated to the plot's pixel columns, so 10^4-point histories stay small), the zero
/// line, the shaded unstable region, crossing marks, and a legend column on the right that
/// never covers data.
pub fn render_line_chart(chart: &LineChart, options: &RenderOptions) -> Result<String, PlotError> {
    let stacked = StackedChart {
        title: chart.title.clone(),
        panels: vec![LineChart {
            title: String::new(),
            ..chart.clone()
        }],
    };
    render_stacked(&stacked, options)
}

/// Render stacked panels sharing one x range (the union of the panels' ranges unless the
/// first panel fixes one) as SVG text. Crossings are marked in every panel, with their
/// labels only in panels that draw a zero line.
pub fn render_stacked(
    stacked: &StackedChart,
    options: &RenderOptions,
) -> Result<String, PlotError> {
    check_size(options)?;
    if stacked.panels.is_empty() {
        return Err(PlotError::InvalidData(format!(
            "stacked chart {:?} has no panels",
            stacked.title
        )));
    }
    for panel in &stacked.panels {
        panel.check()?;
    }
    let theme = options.theme;
    let font_px = options.font_px;
    let x_range = stacked.panels[0].x_range.unwrap_or_else(|| {
        let ranges: Vec<(f64, f64)> = stacked
            .panels
            .iter()
            .filter_map(LineChart::data_x_range)
            .collect();
        padded_range(ranges.iter().flat_map(|r| [r.0, r.1]), false).unwrap_or((0.0, 1.0))
    });

    let mut legend: Vec<LegendEntry> = Vec::new();
    for panel in &stacked.panels {
        for entry in panel.legend() {
            if !legend.contains(&entry) {
                legend.push(entry);
            }
        }
    }
    for panel in &stacked.panels {
        for entry in panel.region_legend(theme) {
            if !legend.contains(&entry) {
                legend.push(entry);
            }
        }
    }

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (options.width_px, options.height_px))
            .into_drawing_area();
        root.fill(&theme.background().plotters()).map_err(drawing)?;
        let body = if stacked.title.is_empty() {
            root.clone()
        } else {
            root.titled(&stacked.title, font(font_px * 1.3, theme.foreground()))
                .map_err(drawing)?
        };
        let legend_px = legend_width_px(&legend, font_px, options.width_px);
        let (plots, legend_area) = body.split_horizontally(options.width_px - legend_px);
        let y_ranges: Vec<(f64, f64)> = stacked
            .panels
            .iter()
            .map(|p| p.data_y_range(x_range))
            .collect();
        let y_label_px = y_label_area_px(&y_ranges, font_px);
        let panel_areas = plots.split_evenly((stacked.panels.len(), 1));
        let last = stacked.panels.len() - 1;
        for (i, (panel, area)) in stacked.panels.iter().zip(&panel_areas).enumerate() {
            draw_panel(
                panel,
                area,
                PanelLayout {
                    x_range,
                    y_range: y_ranges[i],
                    y_label_px,
                    show_x_axis: i == last,
                    theme,
                    font_px,
                },
            )?;
        }
        draw_legend(&legend_area, &legend, theme, font_px, 12)?;
        root.present().map_err(drawing)?;
    }
    Ok(svg)
}

/// Width of the y label area: the widest tick label plus the rotated axis label.
fn y_label_area_px(y_ranges: &[(f64, f64)], font_px: f64) -> u32 {
    let tick_px = font_px * 0.85;
    let widest = y_ranges
        .iter()
        .flat_map(|&(lo, hi)| {
            let ticks = TickFormat::new(hi - lo, Y_LABELS);
            [ticks.format(lo), ticks.format(hi)]
        })
        .map(|t| text_width_px(&t, tick_px))
        .fold(0.0, f64::max);
    (widest + font_px * 1.6 + 14.0).ceil() as u32
}

#[derive(Clone, Copy)]
struct PanelLayout {
    x_range: (f64, f64),
    y_range: (f64, f64),
    y_label_px: u32,
    show_x_axis: bool,
    theme: Theme,
    font_px: f64,
}

fn draw_panel(chart: &LineChart, area: &Area<'_>, layout: PanelLayout) -> Result<(), PlotError> {
    let PanelLayout {
        x_range,
        y_range,
        y_label_px,
        show_x_axis,
        theme,
        font_px,
    } = layout;
    let fg = theme.foreground();
    let tick_font = font(font_px * 0.85, fg);
    let x_label_px = if show_x_axis {
        (font_px * 3.2).ceil() as u32
    } else {
        (font_px * 0.6).ceil() as u32
    };
    let mut builder = ChartBuilder::on(area);
    builder
        .margin_top(8)
        .margin_right(12)
        .margin_left(6)
        .margin_bottom(4)
        .x_label_area_size(x_label_px)
        .y_label_area_size(y_label_px);
    if !chart.title.is_empty() {
        builder.caption(&chart.title, font(font_px, fg));
    }
    let mut ctx = builder
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
        .map_err(drawing)?;

    if let Some(_label) = &chart.unstable_region {
        if y_range.0 < 0.0 {
            ctx.draw_series(std::iter::once(Rectangle::new(
                [(x_range.0, y_range.0), (x_range.1, y_range.1.min(0.0))],
                theme
                    .unstable_tint()
                    .plotters()
                    .mix(theme.unstable_opacity())
                    .filled(),
            )))
            .map_err(drawing)?;
        }
    }

    let x_ticks = TickFormat::new(x_range.1 - x_range.0, X_LABELS);
    let y_ticks = TickFormat::new(y_range.1 - y_range.0, Y_LABELS);
    let x_format = move |v: &f64| {
        if show_x_axis {
            x_ticks.format(*v)
        } else {
            String::new()
        }
    };
    let y_format = move |v: &f64| y_ticks.format(*v);
    let mut mesh = ctx.configure_mesh();
    mesh.bold_line_style(theme.grid_major().plotters().stroke_width(1))
        .light_line_style(theme.grid_minor().plotters().stroke_width(1))
        .axis_style(fg.plotters().stroke_width(1))
        .label_style(tick_font)
        .axis_desc_style(font(font_px, fg))
        .x_labels(X_LABELS)
        .y_labels(Y_LABELS)
        .max_light_lines(1)
        .x_label_formatter(&x_format)
        .y_label_formatter(&y_format)
        .y_desc(chart.y_label.as_str());
    if show_x_axis {
        mesh.x_desc(chart.x_label.as_str());
    }
    mesh.draw().map_err(drawing)?;

    let window_x = x_range;
    let window_y = y_range;
    if chart.zero_line && window_y.0 < 0.0 && window_y.1 > 0.0 {
        ctx.draw_series(std::iter::once(PathElement::new(
            vec![(window_x.0, 0.0), (window_x.1, 0.0)],
            fg.plotters().stroke_width(1),
        )))
        .map_err(drawing)?;
    }

    let columns = ctx.plotting_area().dim_in_pixel().0 as usize;
    let mut reduced = Vec::new();
    for series in &chart.series {
        let colour = series.colour.colour();
        let stroke = colour.plotters().stroke_width(2);
        for run in series.runs() {
            reduced.clear();
            decimate_run(&run, window_x.0, window_x.1, columns, &mut reduced);
            for part in clip_polyline(&reduced, window_x, window_y) {
                if part.len() == 1 {
                    ctx.draw_series(std::iter::once(Circle::new(part[0], 3, stroke.filled())))
                        .map_err(drawing)?;
                    continue;
                }
                match series.line.dash_px() {
                    None => ctx.draw_series(std::iter::once(PathElement::new(part, stroke))),
                    Some((dash, gap)) => ctx.draw_series(std::iter::once(DashedPathElement::new(
                        part, dash, gap, stroke,
                    ))),
                }
                .map_err(drawing)?;
            }
            if series.markers {
                let inside = run.iter().copied().filter(|p| {
                    p.0 >= window_x.0 && p.0 <= window_x.1 && p.1 >= window_y.0 && p.1 <= window_y.1
                });
                ctx.draw_series(inside.map(|p| Circle::new(p, 3, stroke.filled())))
                    .map_err(drawing)?;
            }
        }
    }

    let mut visible: Vec<&Crossing> = chart
        .crossings
        .iter()
        .filter(|c| c.x >= window_x.0 && c.x <= window_x.1)
        .collect();
    visible.sort_by(|a, b| a.x.total_cmp(&b.x));
    // Labels go in the lowest row above the zero line where they do not overlap a label
    // already placed (pixel extents estimated from the text length).
    let mut row_ends: Vec<f64> = Vec::new();
    for crossing in visible {
        let left = f64::from(ctx.backend_coord(&(crossing.x, 0.0)).0) + LABEL_OFFSET_PX;
        let right = left + text_width_px(&crossing.label, font_px * 0.85);
        let row = if let Some(row) = row_ends.iter().position(|&end| end + 4.0 <= left) {
            row
        } else {
            row_ends.push(f64::NEG_INFINITY);
            row_ends.len() - 1
        };
        row_ends[row] = right;
        draw_crossing(
            &mut ctx,
            crossing,
            CrossingLayout {
                window_y,
                on_zero_line: chart.zero_line,
                label_row: row,
                theme,
                font_px,
            },
        )?;
    }

    // Frame around the plotting area.
    ctx.draw_series(std::iter::once(Rectangle::new(
        [(window_x.0, window_y.0), (window_x.1, window_y.1)],
        fg.plotters().stroke_width(1),
    )))
    .map_err(drawing)?;
    Ok(())
}

type Ctx<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Horizontal distance of a crossing label from its mark.
const LABEL_OFFSET_PX: f64 = 6.0;

#[derive(Clone, Copy)]
struct CrossingLayout {
    window_y: (f64, f64),
    on_zero_line: bool,
    label_row: usize,
    theme: Theme,
    font_px: f64,
}

fn draw_crossing(
    ctx: &mut Ctx<'_, '_>,
    crossing: &Crossing,
    layout: CrossingLayout,
) -> Result<(), PlotError> {
    let CrossingLayout {
        window_y,
        on_zero_line,
        label_row,
        theme,
        font_px,
    } = layout;
    let colour: Rgb = crossing.colour.colour();
    ctx.draw_series(std::iter::once(DashedPathElement::new(
        vec![(crossing.x, window_y.0), (crossing.x, window_y.1)],
        4.0,
        4.0,
        colour.plotters().stroke_width(1),
    )))
    .map_err(drawing)?;
    if on_zero_line && window_y.0 < 0.0 && window_y.1 > 0.0 {
        ctx.draw_series(std::iter::once(Circle::new(
            (crossing.x, 0.0),
            5,
            theme.foreground().plotters().stroke_width(2),
        )))
        .map_err(drawing)?;
        let label_px = font_px * 0.85;
        let style = font(label_px, colour).pos(Pos::new(HPos::Left, VPos::Bottom));
        let rise = 6 + (label_row as f64 * label_px * 1.3).round() as i32;
        ctx.draw_series(std::iter::once(
            EmptyElement::at((crossing.x, 0.0))
                + Text::new(
                    crossing.label.clone(),
                    (LABEL_OFFSET_PX as i32, -rise),
                    style,
                ),
        ))
        .map_err(drawing)?;
    }
    Ok(())
}
