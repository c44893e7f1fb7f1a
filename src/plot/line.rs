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
use super::numbers::{format_significant, robust_range, stable_side_range};
use super::style::{ColourKey, LineStyle, Marker, RenderOptions, Rgb, SeriesStyle, Theme};

/// One curve of a line chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend entry, e.g. `"q2 wake bending"`.
    pub name: String,
    /// Colour identity (a tracked mode keeps its key in every chart).
    pub colour: ColourKey,
    /// Line style; tells cases apart on one chart.
    pub line: LineStyle,
    /// Draw a marker at every point (useful on coarse sweep grids).
    pub markers: bool,
    /// The marker's shape (with the colour, what tells branches apart past eight colours).
    pub marker: Marker,
    /// Legend group the series is listed under (`rotor`, `wing`, `inflow`); series without
    /// one are listed first, without a heading.
    pub group: Option<String>,
    /// Whether the series has a legend row (a branch drawn once per case is listed once, the
    /// cases' dashes in [`LineChart::dash_legend`]).
    pub in_legend: bool,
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
            marker: Marker::Circle,
            group: None,
            in_legend: true,
            points,
        }
    }

    /// A series drawn in a branch's style (its colour and marker, markers shown).
    #[must_use]
    pub fn styled(
        name: impl Into<String>,
        style: SeriesStyle,
        points: Vec<(f64, Option<f64>)>,
    ) -> Self {
        let mut series = Self::new(name, style.colour, points);
        series.marker = style.marker;
        series.markers = true;
        series
    }

    /// The same series without a legend row.
    #[must_use]
    pub fn without_legend(mut self) -> Self {
        self.in_legend = false;
        self
    }

    /// The same series listed under a legend group.
    #[must_use]
    pub fn in_group(mut self, group: impl Into<String>) -> Self {
        self.group = Some(group.into());
        self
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
    /// Scale the y axis to the bulk of the values ([`crate::plot::numbers::robust_range`]):
    /// outliers do not widen it and are marked by a triangle at the edge they lie beyond, the
    /// farthest with its value. On a damping chart ([`LineChart::damping`]) only the stable
    /// side is compressed ([`crate::plot::numbers::stable_side_range`]): every negative damping
    /// is on scale.
    pub robust_y: bool,
    /// Horizontal reference lines `(y, label)`, e.g. the integer per-rev frequencies.
    pub reference_y: Vec<(f64, String)>,
    /// Root-locus convention: a vertical zero line and the region x > 0 shaded as unstable
    /// (with this legend label), instead of the region below y = 0.
    pub unstable_right: Option<String>,
    /// Legend rows under the heading `cases` explaining the dashes: `(case name, dash)`.
    pub dash_legend: Vec<(String, LineStyle)>,
    /// Text lines at the end of the legend (what the chart leaves out, say).
    pub legend_notes: Vec<String>,
    /// A path chart (the root locus): each series runs in the order of its points, from the
    /// first label `(start, end)` to the second. Each series gets an arrowhead at its last
    /// point, pointing along its last step, and the two labels at its ends; points beyond
    /// the x range are marked at the left or right edge, as y outliers are.
    pub path_ends: Option<(String, String)>,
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
            robust_y: false,
            reference_y: Vec::new(),
            unstable_right: None,
            dash_legend: Vec::new(),
            legend_notes: Vec::new(),
            path_ends: None,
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
        chart.robust_y = true;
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

    /// The finite y values of every series at x within `x_range`.
    fn values_within(&self, x_range: (f64, f64)) -> impl Iterator<Item = f64> + '_ {
        self.series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(move |p| p.0 >= x_range.0 && p.0 <= x_range.1)
            .filter_map(|p| p.1)
            .filter(|y| y.is_finite())
    }

    /// The least of [`Self::values_within`] (infinity when there is none).
    fn least_within(&self, x_range: (f64, f64)) -> f64 {
        self.values_within(x_range).fold(f64::INFINITY, f64::min)
    }

    fn data_y_range(&self, x_range: (f64, f64)) -> (f64, f64) {
        if let Some(range) = self.y_range {
            return range;
        }
        let include_zero = self.zero_line || self.unstable_region.is_some();
        let ys = self.values_within(x_range);
        let range = if self.robust_y {
            // A damping chart compresses only its stable side: every unstable value is drawn.
            let bulk = if self.unstable_region.is_some() {
                stable_side_range(ys)
            } else {
                robust_range(ys)
            };
            let ends = bulk.into_iter().flat_map(|(lo, hi)| [lo, hi]);
            padded_range(ends.chain(include_zero.then_some(0.0)), true).unwrap_or((0.0, 1.0))
        } else {
            padded_range(ys.chain(include_zero.then_some(0.0)), true).unwrap_or((0.0, 1.0))
        };
        // Only where a drawn value is negative: a window that reaches below zero by its
        // padding alone keeps its ends.
        if self.unstable_region.is_some() && self.least_within(x_range) < 0.0 {
            labelled_unstable_side(range)
        } else {
            range
        }
    }

    /// Legend rows of this chart: series in order without repeats, those of a group listed
    /// together under the group's heading (groups in order of first appearance).
    fn legend(&self) -> Vec<(Option<String>, LegendEntry)> {
        let mut entries: Vec<(Option<String>, LegendEntry)> = Vec::new();
        for s in self.series.iter().filter(|s| s.in_legend) {
            let entry = LegendEntry {
                label: s.name.clone(),
                sample: LegendSample::Line {
                    colour: s.colour.colour(),
                    style: s.line,
                    marker: s.markers.then_some(s.marker),
                },
            };
            let row = (s.group.clone(), entry);
            if !entries.contains(&row) {
                entries.push(row);
            }
        }
        entries
    }

    fn dash_rows(&self, theme: Theme) -> Vec<(Option<String>, LegendEntry)> {
        self.dash_legend
            .iter()
            .map(|(name, dash)| {
                (
                    Some("cases".to_owned()),
                    LegendEntry {
                        label: name.clone(),
                        sample: LegendSample::Line {
                            colour: theme.foreground(),
                            style: *dash,
                            marker: None,
                        },
                    },
                )
            })
            .collect()
    }

    /// Whether a point lies beyond the y window (drawn as an off-scale mark), or on a path
    /// chart beyond the x window.
    fn has_outliers(&self, x_range: (f64, f64), y_range: (f64, f64)) -> bool {
        self.series.iter().flat_map(|s| s.points.iter()).any(|p| {
            let x_inside = p.0 >= x_range.0 && p.0 <= x_range.1;
            p.1.is_some_and(|y| {
                y.is_finite()
                    && ((x_inside && (y < y_range.0 || y > y_range.1))
                        || (!x_inside && self.path_ends.is_some()))
            })
        })
    }

    fn region_legend(&self, theme: Theme) -> Vec<LegendEntry> {
        let mut entries = Vec::new();
        if let Some(label) = self
            .unstable_region
            .as_ref()
            .or(self.unstable_right.as_ref())
        {
            entries.push(LegendEntry {
                label: label.clone(),
                sample: LegendSample::Swatch {
                    colour: theme.unstable_tint(),
                    opacity: theme.unstable_opacity() * 2.0,
                },
            });
        }
        if let Some((start, end)) = &self.path_ends {
            entries.push(LegendEntry {
                label: format!("path from {start} to {end} (arrow)"),
                sample: LegendSample::Note,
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
/// apart by line style ([`LineStyle::ALL`] in order, then again), rendered at the default size.
pub fn render_history_comparison(
    title: &str,
    x_label: &str,
    y_label: &str,
    histories: &[(&str, Vec<(f64, f64)>)],
) -> Result<String, PlotError> {
    let mut chart = LineChart::new(title, x_label, y_label);
    chart.zero_line = true;
    for (k, (label, points)) in histories.iter().enumerate() {
        let points = points.iter().map(|&(x, y)| (x, Some(y))).collect();
        chart
            .series
            .push(Series::new(*label, ColourKey(k), points).with_line(LineStyle::of_case(k)));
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
    let x_range = stacked.panels[0].x_range.unwrap_or_else(|| {
        let ranges: Vec<(f64, f64)> = stacked
            .panels
            .iter()
            .filter_map(LineChart::data_x_range)
            .collect();
        padded_range(ranges.iter().flat_map(|r| [r.0, r.1]), false).unwrap_or((0.0, 1.0))
    });

    let mut rows: Vec<(Option<String>, LegendEntry)> = Vec::new();
    for panel in &stacked.panels {
        for row in panel.legend() {
            if !rows.contains(&row) {
                rows.push(row);
            }
        }
    }
    for panel in &stacked.panels {
        for row in panel.dash_rows(theme) {
            if !rows.contains(&row) {
                rows.push(row);
            }
        }
    }
    let mut legend = grouped_legend(&rows);
    let y_ranges: Vec<(f64, f64)> = stacked
        .panels
        .iter()
        .map(|p| p.data_y_range(x_range))
        .collect();
    for panel in &stacked.panels {
        for entry in panel.region_legend(theme) {
            if !legend.contains(&entry) {
                legend.push(entry);
            }
        }
    }
    if stacked
        .panels
        .iter()
        .zip(&y_ranges)
        .any(|(p, r)| p.has_outliers(x_range, *r))
    {
        legend.push(LegendEntry {
            label: "off scale (farthest value written)".to_owned(),
            sample: LegendSample::OffScale {
                colour: theme.foreground(),
            },
        });
    }

    for panel in &stacked.panels {
        for note in &panel.legend_notes {
            let entry = LegendEntry {
                label: note.clone(),
                sample: LegendSample::Note,
            };
            if !legend.contains(&entry) {
                legend.push(entry);
            }
        }
    }

    // A legend longer than the chart is tall (many branches, cases and listed crossings)
    // makes the chart taller instead of cramming it: a second rendering at the height the
    // first one's legend needed (taller panels fit more labels, so it needs no more).
    let (svg, legend_needed_px) = draw_stacked(
        stacked,
        options,
        &legend,
        &y_ranges,
        x_range,
        options.height_px,
    )?;
    if legend_needed_px > options.height_px {
        return Ok(draw_stacked(
            stacked,
            options,
            &legend,
            &y_ranges,
            x_range,
            legend_needed_px,
        )?
        .0);
    }
    Ok(svg)
}

/// [`render_stacked`]'s drawing at `height_px`, with the legend `legend` (to which the
/// crossings without room for their text are added): the SVG and the height its legend needs.
fn draw_stacked(
    stacked: &StackedChart,
    options: &RenderOptions,
    legend: &[LegendEntry],
    y_ranges: &[(f64, f64)],
    x_range: (f64, f64),
    height_px: u32,
) -> Result<(String, u32), PlotError> {
    let (theme, font_px) = (options.theme, options.font_px);
    let mut legend = legend.to_vec();
    let title_height_px = if stacked.title.is_empty() {
        0.0
    } else {
        2.0 * super::layout::title_px(&stacked.title, font_px, options.width_px)
    };
    let mut svg = String::new();
    {
        let root =
            SVGBackend::with_string(&mut svg, (options.width_px, height_px)).into_drawing_area();
        root.fill(&theme.background().plotters()).map_err(drawing)?;
        let body = if stacked.title.is_empty() {
            root.clone()
        } else {
            root.titled(
                &stacked.title,
                font(
                    super::layout::title_px(&stacked.title, font_px, options.width_px),
                    theme.foreground(),
                ),
            )
            .map_err(drawing)?
        };
        let legend_px = legend_width_px(&legend, font_px, options.width_px);
        let (plots, legend_area) = body.split_horizontally(options.width_px - legend_px);
        let y_label_px = y_label_area_px(y_ranges, font_px);
        let panel_areas = plots.split_evenly((stacked.panels.len(), 1));
        let last = stacked.panels.len() - 1;
        let mut untold: Vec<String> = Vec::new();
        for (i, (panel, area)) in stacked.panels.iter().zip(&panel_areas).enumerate() {
            let overflow = draw_panel(
                panel,
                area,
                PanelLayout {
                    x_range,
                    y_range: y_ranges[i],
                    y_label_px,
                    show_x_axis: i == last,
                    theme,
                    font_px,
                    first_tag: untold.len() + 1,
                },
            )?;
            untold.extend(overflow);
        }
        if !untold.is_empty() {
            // The crossings that had no room for their text, by tag, wrapped to the legend.
            legend.push(LegendEntry {
                label: "crossings".to_owned(),
                sample: LegendSample::Heading,
            });
            let chars = super::layout::legend_note_chars(legend_px, font_px);
            for (k, text) in untold.iter().enumerate() {
                for line in super::layout::wrap_words(&format!("{} {text}", k + 1), chars) {
                    legend.push(LegendEntry {
                        label: line,
                        sample: LegendSample::Note,
                    });
                }
            }
        }
        draw_legend(&legend_area, &legend, theme, font_px, 12)?;
        root.present().map_err(drawing)?;
    }
    let legend_px = title_height_px + 12.0 + legend.len() as f64 * (font_px * 1.6).round() + 8.0;
    Ok((svg, legend_px.ceil() as u32))
}

/// Legend rows with each group's entries gathered under a heading row, groups in order of
/// first appearance; ungrouped entries first.
fn grouped_legend(rows: &[(Option<String>, LegendEntry)]) -> Vec<LegendEntry> {
    let mut groups: Vec<Option<&String>> = Vec::new();
    for (group, _) in rows {
        if !groups.contains(&group.as_ref()) {
            groups.push(group.as_ref());
        }
    }
    groups.sort_by_key(Option::is_some);
    let mut out = Vec::new();
    for group in groups {
        if let Some(name) = group {
            out.push(LegendEntry {
                label: name.clone(),
                sample: LegendSample::Heading,
            });
        }
        out.extend(
            rows.iter()
                .filter(|(g, _)| g.as_ref() == group)
                .map(|(_, e)| e.clone()),
        );
    }
    out
}

/// Width of the y label area: the widest tick label plus the rotated axis label.
/// A damping window whose unstable side carries a number: with a negative value drawn, the
/// lower end moves down to the next multiple of the tick step (the step of the widened
/// window, so the label lands on a tick), so the reader sees how unstable the drawn values
/// are, not only that they lie below the zero line. Where that would cost more than
/// [`UNSTABLE_SNAP_SHARE`] of the panel (a small negative value against a large tick step:
/// -0.4 1/s on a panel ticked every 5 1/s would take a quarter of it), the window keeps its
/// padded end and [`draw_panel`] labels the least value instead ([`least_value_label`]).
fn labelled_unstable_side((lo, hi): (f64, f64)) -> (f64, f64) {
    if !(lo < 0.0 && hi > lo && lo.is_finite() && hi.is_finite()) {
        return (lo, hi);
    }
    let mut low = lo;
    for _ in 0..4 {
        let step = TickFormat::new(hi - low, Y_LABELS).step;
        let snapped = (lo / step).floor() * step;
        if snapped >= low {
            break;
        }
        low = snapped;
    }
    if lo - low > UNSTABLE_SNAP_SHARE * (hi - low) {
        (lo, hi)
    } else {
        (low, hi)
    }
}

/// The largest share of a damping panel that moving its lower end to a tick may add
/// ([`labelled_unstable_side`]).
const UNSTABLE_SNAP_SHARE: f64 = 0.1;

/// The label of a panel's least drawn value when no tick label lies below zero in its window
/// `(lo, hi)` (the snap of [`labelled_unstable_side`] was declined): the value to two
/// significant digits, drawn at its height beside the axis. `None` when a tick below zero is
/// labelled or nothing negative is drawn.
fn least_value_label((lo, hi): (f64, f64), least_drawn: f64) -> Option<String> {
    if !(least_drawn < 0.0 && least_drawn >= lo && lo < 0.0) {
        return None;
    }
    let step = TickFormat::new(hi - lo, Y_LABELS).step;
    // The ticks plotters labels are the multiples of the step inside the window.
    let first_tick_below_zero = -step;
    if first_tick_below_zero >= lo {
        return None;
    }
    Some(format!("least {}", format_significant(least_drawn, 2)))
}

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
    /// The number of this panel's first crossing tag ([`draw_panel`]).
    first_tag: usize,
}

/// Draws one panel. Returns the labels of the crossings whose text did not fit above the zero
/// line: those are marked by a number tag (`first_tag`, `first_tag + 1`, ...) and the caller
/// lists the texts in the legend.
fn draw_panel(
    chart: &LineChart,
    area: &Area<'_>,
    layout: PanelLayout,
) -> Result<Vec<String>, PlotError> {
    let PanelLayout {
        x_range,
        y_range,
        y_label_px,
        show_x_axis,
        theme,
        font_px,
        first_tag,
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

    if chart.unstable_right.is_some() && x_range.1 > 0.0 {
        ctx.draw_series(std::iter::once(Rectangle::new(
            [(x_range.0.max(0.0), y_range.0), (x_range.1, y_range.1)],
            theme
                .unstable_tint()
                .plotters()
                .mix(theme.unstable_opacity())
                .filled(),
        )))
        .map_err(drawing)?;
    }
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
    if chart.unstable_right.is_some() && window_x.0 < 0.0 && window_x.1 > 0.0 {
        ctx.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, window_y.0), (0.0, window_y.1)],
            fg.plotters().stroke_width(1),
        )))
        .map_err(drawing)?;
    }
    for (y, label) in &chart.reference_y {
        if *y <= window_y.0 || *y >= window_y.1 {
            continue;
        }
        ctx.draw_series(std::iter::once(DashedPathElement::new(
            vec![(window_x.0, *y), (window_x.1, *y)],
            6.0,
            4.0,
            theme.grid_major().plotters().mix(1.0).stroke_width(1),
        )))
        .map_err(drawing)?;
        ctx.draw_series(std::iter::once(
            EmptyElement::at((window_x.1, *y))
                + Text::new(
                    label.clone(),
                    (-4, -3),
                    font(font_px * 0.8, fg).pos(Pos::new(HPos::Right, VPos::Bottom)),
                ),
        ))
        .map_err(drawing)?;
    }

    if chart.unstable_region.is_some() {
        let least_drawn = chart.least_within(window_x);
        if let Some(label) = least_value_label(window_y, least_drawn) {
            // A short mark on the axis at the least value, and its number beside it.
            let mark = (window_x.1 - window_x.0) * 0.015;
            ctx.draw_series(std::iter::once(PathElement::new(
                vec![(window_x.0, least_drawn), (window_x.0 + mark, least_drawn)],
                fg.plotters().stroke_width(1),
            )))
            .map_err(drawing)?;
            ctx.draw_series(std::iter::once(
                EmptyElement::at((window_x.0, least_drawn))
                    + Text::new(
                        label,
                        (6, 0),
                        font(font_px * 0.8, fg).pos(Pos::new(HPos::Left, VPos::Center)),
                    ),
            ))
            .map_err(drawing)?;
        }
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
                let inside: Vec<(f64, f64)> = run
                    .iter()
                    .copied()
                    .filter(|p| {
                        p.0 >= window_x.0
                            && p.0 <= window_x.1
                            && p.1 >= window_y.0
                            && p.1 <= window_y.1
                    })
                    .collect();
                draw_markers(&mut ctx, series.marker, &inside, colour)?;
            }
            // Points beyond the y window: a triangle at the edge, pointing outwards.
            let (above, below): (Vec<f64>, Vec<f64>) = (
                run.iter()
                    .filter(|p| p.0 >= window_x.0 && p.0 <= window_x.1 && p.1 > window_y.1)
                    .map(|p| p.0)
                    .collect(),
                run.iter()
                    .filter(|p| p.0 >= window_x.0 && p.0 <= window_x.1 && p.1 < window_y.0)
                    .map(|p| p.0)
                    .collect(),
            );
            for (xs, edge, dir) in [(above, window_y.1, -1), (below, window_y.0, 1)] {
                ctx.draw_series(xs.into_iter().map(|x| {
                    EmptyElement::at((x, edge))
                        + Polygon::new(
                            vec![(0, -dir * 2), (-6, dir * 9), (6, dir * 9)],
                            colour.plotters().filled(),
                        )
                }))
                .map_err(drawing)?;
            }
        }
    }

    draw_off_scale_values(&mut ctx, chart, window_x, window_y, theme, font_px)?;
    if let Some(ends) = &chart.path_ends {
        draw_path_ends(&mut ctx, chart, ends, window_x, window_y, font_px)?;
    }

    let mut visible: Vec<&Crossing> = chart
        .crossings
        .iter()
        .filter(|c| c.x >= window_x.0 && c.x <= window_x.1)
        .collect();
    visible.sort_by(|a, b| a.x.total_cmp(&b.x));
    // Labels go in the lowest row above the zero line where they do not overlap a label
    // already placed (pixel extents estimated from the text length), in the rows that fit
    // below the panel's top. A label with no room left is replaced by a number tag, placed the
    // same way, and its text is listed in the legend.
    let labelled = chart.zero_line && window_y.0 < 0.0 && window_y.1 > 0.0;
    let label_px = font_px * 0.85;
    let rows_fitting = if labelled {
        let zero_px = f64::from(ctx.backend_coord(&(window_x.0, 0.0)).1);
        let top_px = f64::from(ctx.backend_coord(&(window_x.0, window_y.1)).1);
        let room = zero_px - top_px - 6.0 - label_px;
        if room < 0.0 {
            0
        } else {
            (room / (label_px * 1.3)).floor() as usize + 1
        }
    } else {
        0
    };
    // Row placement of texts at pixel lefts: the row of each, or None where the rows that fit
    // are full or the text would run past the plot's right edge.
    let right_edge = f64::from(ctx.backend_coord(&(window_x.1, 0.0)).0);
    // A text that would run past the right edge goes to the left of its mark instead.
    let left_edge = f64::from(ctx.backend_coord(&(window_x.0, 0.0)).0);
    let place_all = |texts: &[(f64, &str)]| -> Vec<LabelPlace> {
        let mut rows: Vec<Vec<(f64, f64)>> = Vec::new();
        texts
            .iter()
            .map(|&(left, text)| {
                let width = text_width_px(text, label_px);
                let (span, on_left) = if left + width <= right_edge {
                    ((left, left + width), false)
                } else {
                    let end = left - 2.0 * LABEL_OFFSET_PX;
                    if end - width < left_edge {
                        return None;
                    }
                    ((end - width, end), true)
                };
                let free = |row: &Vec<(f64, f64)>| {
                    row.iter()
                        .all(|&(a, b)| span.0 >= b + 4.0 || span.1 + 4.0 <= a)
                };
                let row = match rows.iter().position(free) {
                    Some(row) => row,
                    None if rows.len() < rows_fitting => {
                        rows.push(Vec::new());
                        rows.len() - 1
                    }
                    None => return None,
                };
                rows[row].push(span);
                Some((row, on_left))
            })
            .collect()
    };
    let lefts: Vec<f64> = visible
        .iter()
        .map(|c| f64::from(ctx.backend_coord(&(c.x, 0.0)).0) + LABEL_OFFSET_PX)
        .collect();
    let full: Vec<(f64, &str)> = lefts
        .iter()
        .zip(&visible)
        .map(|(&left, c)| (left, c.label.as_str()))
        .collect();
    let full_rows = place_all(&full);
    // Every label fits: they are written. Otherwise every crossing of the panel gets a number
    // tag (one scheme per panel) and the caller lists the texts.
    let (texts, rows, overflow): (Vec<String>, Vec<LabelPlace>, Vec<String>) = if !labelled {
        // No labels, so nothing to list either: the marks alone.
        (
            vec![String::new(); visible.len()],
            vec![None; visible.len()],
            Vec::new(),
        )
    } else if full_rows.iter().all(Option::is_some) {
        (
            visible.iter().map(|c| c.label.clone()).collect(),
            full_rows,
            Vec::new(),
        )
    } else {
        let tags: Vec<String> = (0..visible.len())
            .map(|k| (first_tag + k).to_string())
            .collect();
        let tagged: Vec<(f64, &str)> = lefts
            .iter()
            .zip(&tags)
            .map(|(&left, t)| (left, t.as_str()))
            .collect();
        let rows = place_all(&tagged);
        (
            tags,
            rows,
            visible.iter().map(|c| c.label.clone()).collect(),
        )
    };
    for ((crossing, text), row) in visible.iter().zip(texts).zip(rows) {
        draw_crossing(
            &mut ctx,
            crossing,
            CrossingLayout {
                window_y,
                on_zero_line: chart.zero_line,
                label: row.map(|(r, on_left)| (text, r, on_left)),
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
    Ok(overflow)
}

/// The farthest value beyond each edge of the y window, written beside its off-scale
/// triangle: what the scale compresses is marked with how far it goes.
fn draw_off_scale_values(
    ctx: &mut Ctx<'_, '_>,
    chart: &LineChart,
    window_x: (f64, f64),
    window_y: (f64, f64),
    theme: Theme,
    font_px: f64,
) -> Result<(), PlotError> {
    let beyond = |above: bool| {
        chart
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| p.0 >= window_x.0 && p.0 <= window_x.1)
            .filter_map(|p| Some((p.0, p.1.filter(|y| y.is_finite())?)))
            .filter(|p| {
                if above {
                    p.1 > window_y.1
                } else {
                    p.1 < window_y.0
                }
            })
            .max_by(|a, b| {
                if above {
                    a.1.total_cmp(&b.1)
                } else {
                    b.1.total_cmp(&a.1)
                }
            })
    };
    for (above, edge) in [(true, window_y.1), (false, window_y.0)] {
        let Some((x, value)) = beyond(above) else {
            continue;
        };
        let h = if x > 0.5 * (window_x.0 + window_x.1) {
            HPos::Right
        } else {
            HPos::Left
        };
        let (dx, v, dy) = match (h, above) {
            (HPos::Right, true) => (-9, VPos::Top, 3),
            (HPos::Right, false) => (-9, VPos::Bottom, -3),
            (_, true) => (9, VPos::Top, 3),
            (_, false) => (9, VPos::Bottom, -3),
        };
        let text = format!(
            "{} {}",
            if above { "to" } else { "down to" },
            format_significant(value, 3)
        );
        ctx.draw_series(std::iter::once(
            EmptyElement::at((x, edge))
                + Text::new(
                    text,
                    (dx, dy),
                    font(font_px * 0.8, theme.foreground()).pos(Pos::new(h, v)),
                ),
        ))
        .map_err(drawing)?;
    }
    Ok(())
}

/// A path chart's direction: per series an arrowhead at its last point along its last step
/// and the end labels at its first and last points (inside the window); points beyond the x
/// window as triangles at the left or right edge, pointing outwards.
fn draw_path_ends(
    ctx: &mut Ctx<'_, '_>,
    chart: &LineChart,
    (start, end): &(String, String),
    window_x: (f64, f64),
    window_y: (f64, f64),
    font_px: f64,
) -> Result<(), PlotError> {
    let inside = |p: &(f64, f64)| {
        p.0 >= window_x.0 && p.0 <= window_x.1 && p.1 >= window_y.0 && p.1 <= window_y.1
    };
    for series in &chart.series {
        let colour = series.colour.colour();
        let points: Vec<(f64, f64)> = series
            .points
            .iter()
            .filter_map(|&(x, y)| Some((x, y.filter(|v| v.is_finite())?)))
            .collect();
        // Beyond the x window: a triangle at the edge, at the point's height (clamped).
        for &(x, y) in points
            .iter()
            .filter(|p| p.0 < window_x.0 || p.0 > window_x.1)
        {
            let (edge, dir) = if x < window_x.0 {
                (window_x.0, 1)
            } else {
                (window_x.1, -1)
            };
            ctx.draw_series(std::iter::once(
                EmptyElement::at((edge, y.clamp(window_y.0, window_y.1)))
                    + Polygon::new(
                        vec![(-dir * 2, 0), (dir * 9, -6), (dir * 9, 6)],
                        colour.plotters().filled(),
                    ),
            ))
            .map_err(drawing)?;
        }
        let label_font = font(font_px * 0.75, colour);
        if let Some(first) = points.first().filter(|p| inside(p)) {
            ctx.draw_series(std::iter::once(
                EmptyElement::at(*first)
                    + Circle::new((0, 0), 5, colour.plotters().stroke_width(1))
                    + Text::new(
                        start.clone(),
                        (-6, -4),
                        label_font.clone().pos(Pos::new(HPos::Right, VPos::Bottom)),
                    ),
            ))
            .map_err(drawing)?;
        }
        let n = points.len();
        if n >= 2 && inside(&points[n - 1]) {
            let tip = ctx.backend_coord(&points[n - 1]);
            let from = ctx.backend_coord(&points[n - 2]);
            let (dx, dy) = (f64::from(tip.0 - from.0), f64::from(tip.1 - from.1));
            let length = dx.hypot(dy);
            let (ux, uy) = if length > 0.5 {
                (dx / length, dy / length)
            } else {
                (1.0, 0.0)
            };
            let at = |along: f64, across: f64| {
                (
                    (along * ux - across * uy).round() as i32,
                    (along * uy + across * ux).round() as i32,
                )
            };
            ctx.draw_series(std::iter::once(
                EmptyElement::at(points[n - 1])
                    + Polygon::new(
                        vec![at(0.0, 0.0), at(-11.0, 5.0), at(-11.0, -5.0)],
                        colour.plotters().filled(),
                    )
                    + Text::new(
                        end.clone(),
                        (6, 4),
                        label_font.pos(Pos::new(HPos::Left, VPos::Top)),
                    ),
            ))
            .map_err(drawing)?;
        }
    }
    Ok(())
}

/// Markers of one shape at data points.
fn draw_markers(
    ctx: &mut Ctx<'_, '_>,
    marker: Marker,
    points: &[(f64, f64)],
    colour: Rgb,
) -> Result<(), PlotError> {
    let fill = colour.plotters().filled();
    let stroke = colour.plotters().stroke_width(2);
    let at = points.iter().copied();
    match marker {
        Marker::Circle => ctx.draw_series(at.map(|p| Circle::new(p, 3, fill))),
        Marker::Square => ctx.draw_series(
            at.map(|p| EmptyElement::at(p) + Rectangle::new([(-3, -3), (3, 3)], fill)),
        ),
        Marker::Triangle => ctx.draw_series(
            at.map(|p| EmptyElement::at(p) + Polygon::new(vec![(0, -4), (-4, 3), (4, 3)], fill)),
        ),
        Marker::Diamond => ctx.draw_series(at.map(|p| {
            EmptyElement::at(p) + Polygon::new(vec![(0, -4), (4, 0), (0, 4), (-4, 0)], fill)
        })),
        Marker::Cross => ctx.draw_series(at.map(|p| {
            EmptyElement::at(p)
                + PathElement::new(vec![(-3, -3), (3, 3)], stroke)
                + PathElement::new(vec![(-3, 3), (3, -3)], stroke)
        })),
        Marker::Plus => ctx.draw_series(at.map(|p| {
            EmptyElement::at(p)
                + PathElement::new(vec![(-4, 0), (4, 0)], stroke)
                + PathElement::new(vec![(0, -4), (0, 4)], stroke)
        })),
    }
    .map(|_| ())
    .map_err(drawing)
}

type Ctx<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Where a crossing's text went: its row above the zero line and whether it stands to the
/// left of the mark, or nowhere.
type LabelPlace = Option<(usize, bool)>;

/// Horizontal distance of a crossing label from its mark.
const LABEL_OFFSET_PX: f64 = 6.0;

#[derive(Clone)]
struct CrossingLayout {
    window_y: (f64, f64),
    on_zero_line: bool,
    /// The text beside the mark (the crossing's label or its number tag), its row above the
    /// zero line and whether it stands to the left of the mark; none when it found no room.
    label: Option<(String, usize, bool)>,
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
        label,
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
        if let Some((text, label_row, on_left)) = label {
            let label_px = font_px * 0.85;
            let (anchor, dx) = if on_left {
                (HPos::Right, -(LABEL_OFFSET_PX as i32))
            } else {
                (HPos::Left, LABEL_OFFSET_PX as i32)
            };
            let style = font(label_px, colour).pos(Pos::new(anchor, VPos::Bottom));
            let rise = 6 + (label_row as f64 * label_px * 1.3).round() as i32;
            ctx.draw_series(std::iter::once(
                EmptyElement::at((crossing.x, 0.0)) + Text::new(text, (dx, -rise), style),
            ))
            .map_err(drawing)?;
        }
    }
    Ok(())
}
