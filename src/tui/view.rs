//! The pure view: draws an [`App`] into a frame and changes nothing.
//!
//! Layout: from 120 x 32 on, setup (left) and the frequency and damping charts with their
//! legend (right) on top; the least-damping map (left) and the cursor's mode table (right)
//! below. On a smaller terminal (down to 80 x 24) the compact layout: the map and one chart
//! (damping, or frequency after `f`) with its legend below it on top, or the setup form while
//! it has the focus; the mode table across the whole width below. A status line with progress
//! and key hints at the bottom. `?` lays the key help over it; a prompt appears above the
//! status line. The mode table scrolls with its selection.

use super::app::{App, ChartAxis, ModeSort, Notice, Pane, PromptKind, RunState};
use super::setup::{Field, format_number};
use crate::sweep::results::chart_data::{
    ModeGroup, branches_along, bulk_range, damping_range, least_damped, line_ids,
};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{
    Axis, Block, Borders, Cell, Chart, Clear, Dataset, GraphType, Paragraph, Row, Table,
    TableState, Wrap,
};
use std::fmt::Write as _;

/// The smallest terminal the workstation draws in.
pub const MIN_WIDTH: u16 = 80;
/// The smallest terminal height.
pub const MIN_HEIGHT: u16 = 24;
/// From this width (and [`WIDE_HEIGHT`]) on, the wide layout: setup, both charts and the
/// legend beside them; below, the compact one.
pub const WIDE_WIDTH: u16 = 120;
/// The height the wide layout needs.
pub const WIDE_HEIGHT: u16 = 32;

/// The terminal colour of a branch: the SVG charts' palette colour of its style, so one mode
/// has one colour in the terminal and in the exported charts.
fn branch_colour(app: &App, label: &str) -> Color {
    app.styles.get(label).map_or(Color::Gray, |b| {
        let (r, g, b) = b.rgb();
        Color::Rgb(r, g, b)
    })
}

/// The key help.
pub const KEYS: [(&str, &str); 22] = [
    ("Tab / Shift-Tab", "next / previous pane"),
    (
        "arrows, h j k l",
        "move: setup field, grid cursor, mode row",
    ),
    (
        "Enter",
        "edit the selected setup field (Enter applies, Esc cancels)",
    ),
    ("r", "run the study (rerun reuses unchanged points)"),
    ("Esc", "cancel the run, a prompt or a message"),
    ("a", "switch the chart axis: tilt or speed"),
    ("c", "next case"),
    ("[ ]", "previous / next value of the parameter axes"),
    (
        "PgUp PgDn Home End",
        "page / first / last row of the mode table",
    ),
    ("o", "mode table order: the point's, or least damped first"),
    ("g", "show or hide the charts' legend"),
    ("f", "small terminal: frequency or damping chart"),
    (
        "e",
        "export the SVG charts to a directory (in the background)",
    ),
    ("s", "save the study as a sweep file"),
    ("?", "this help (any key closes it)"),
    ("q, Ctrl-C", "quit"),
    ("axes", "tilt 0 = helicopter, 90 = airplane mode"),
    ("ranges", "start:stop:step or a comma list"),
    ("cases", "names; an inflow model name makes a case"),
    ("map", "least damping: green █ stable, red ▒ unstable"),
    ("map marks", "[] cursor, . pending, x failed"),
    ("threads", "a number or auto (one per core)"),
];

fn focused_block(title: String, focused: bool) -> Block<'static> {
    let style = if focused {
        Style::default().fg(Color::Yellow)
    } else {
        Style::default()
    };
    Block::default()
        .borders(Borders::ALL)
        .border_style(style)
        .title(title)
}

/// Draws the workstation.
pub fn view(app: &App, frame: &mut Frame<'_>) {
    let area = frame.area();
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        let text = format!(
            "The terminal is {}x{}; tiltsweep needs at least {MIN_WIDTH}x{MIN_HEIGHT}. \
             Enlarge the window, or press q to quit.",
            area.width, area.height
        );
        frame.render_widget(Paragraph::new(text).wrap(Wrap { trim: true }), area);
        return;
    }
    let [main, prompt_area, status] = Layout::vertical([
        Constraint::Min(10),
        Constraint::Length(u16::from(app.prompt.is_some())),
        Constraint::Length(2),
    ])
    .areas(area);
    if area.width >= WIDE_WIDTH && area.height >= WIDE_HEIGHT {
        let [top, bottom] =
            Layout::vertical([Constraint::Percentage(55), Constraint::Percentage(45)]).areas(main);
        let [setup_area, charts_area] =
            Layout::horizontal([Constraint::Length(48), Constraint::Min(30)]).areas(top);
        let [map_area, modes_area] =
            Layout::horizontal([Constraint::Percentage(40), Constraint::Percentage(60)])
                .areas(bottom);
        setup_pane(app, frame, setup_area);
        charts_pane(app, frame, charts_area);
        map_pane(app, frame, map_area);
        modes_pane(app, frame, modes_area);
    } else {
        // Compact: the map and one chart (or the setup while it has the focus) above the
        // mode table across the whole width.
        let [top, bottom] =
            Layout::vertical([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(main);
        if app.focus == Pane::Setup {
            setup_pane(app, frame, top);
        } else {
            let [map_area, chart_area] =
                Layout::horizontal([Constraint::Length(34), Constraint::Min(30)]).areas(top);
            map_pane(app, frame, map_area);
            compact_chart_pane(app, frame, chart_area);
        }
        modes_pane(app, frame, bottom);
    }
    if app.prompt.is_some() {
        prompt_line(app, frame, prompt_area);
    }
    status_line(app, frame, status);
    if app.help {
        help_popup(frame, area);
    }
}

/// Columns of the setup pane's labels.
const SETUP_LABEL_WIDTH: u16 = 25;

/// `text` cut to `width` characters from the front, its first one an ellipsis where it was
/// cut: `…craft/paper_fit.toml`.
fn fit_text_keeping_end(text: &str, width: usize) -> String {
    let count = text.chars().count();
    if count <= width {
        return text.to_string();
    }
    let keep = width.saturating_sub(1);
    let mut out = String::from('…');
    out.extend(text.chars().skip(count - keep));
    out
}

/// `text` cut to `width` characters, its last one an ellipsis where it was cut.
fn fit_text(text: &str, width: usize) -> String {
    if text.chars().count() <= width {
        return text.to_string();
    }
    let mut out: String = text.chars().take(width.saturating_sub(1)).collect();
    out.push('…');
    out
}

fn setup_pane(app: &App, frame: &mut Frame<'_>, area: Rect) {
    let focused = app.focus == Pane::Setup;
    let spec = app.setup.spec();
    // The value column: the pane less its borders, the label column and the column gap.
    let value_width = usize::from(area.width.saturating_sub(2 + SETUP_LABEL_WIDTH + 1));
    let rows: Vec<Row> = Field::ALL
        .iter()
        .enumerate()
        .map(|(i, field)| {
            let style = if focused && i == app.field {
                Style::default().add_modifier(Modifier::REVERSED)
            } else {
                Style::default()
            };
            let text = app.setup.text(*field);
            let too_long = text.chars().count() > value_width;
            let shown = match field {
                // A list that does not fit: how many, then as many names as fit.
                Field::Cases if too_long => {
                    fit_text(&format!("{}: {text}", spec.cases.len()), value_width)
                }
                // A path that does not fit keeps its end: the file's name.
                Field::Aircraft if too_long => fit_text_keeping_end(text, value_width),
                _ => fit_text(text, value_width),
            };
            Row::new(vec![Cell::from(app.setup.label(*field)), Cell::from(shown)]).style(style)
        })
        .collect();
    let shape = spec.grid.shape();
    let title = format!(
        " Setup: {} points ({} x {} x {} cases) ",
        spec.grid.len(),
        shape[0],
        shape.get(1).copied().unwrap_or(1),
        spec.grid.cases.len()
    );
    let table = Table::new(
        rows,
        [Constraint::Length(SETUP_LABEL_WIDTH), Constraint::Min(10)],
    )
    .block(focused_block(title, focused));
    frame.render_widget(table, area);
}

/// One chart's series: (label, colour, points).
type Series = (String, Color, Vec<(f64, f64)>);

/// Frequency and damping series along the cursor's grid line, from the chart-data layer the
/// SVG charts use (the same branches, names, round-off filter and units); the branch selected
/// in the mode table comes last, so it is drawn on top.
fn line_series(app: &App) -> (Vec<Series>, Vec<Series>) {
    let spec = app.setup.spec();
    let grid = &spec.grid;
    let along = app.axis.index();
    let Some(axis) = grid.axes.get(along) else {
        return (Vec::new(), Vec::new());
    };
    let ids = line_ids(grid, app.cursor.case, &app.cursor_index(), along);
    let label_of = |id: usize, k: usize| app.mode_label(id, k).map(str::to_owned);
    let mut frequency: Vec<Series> = Vec::new();
    let mut damping: Vec<Series> = Vec::new();
    let mut branches = branches_along(&app.records, &ids, &app.styles, &label_of);
    // Inflow branches (damping of tens to hundreds per second) are left out, as in the SVG
    // charts; they stay in the mode table.
    branches.retain(|b| b.info.group() != ModeGroup::Inflow);
    // Branches above the frequency window are left out, as in the SVG charts.
    let window = app.styles.window(spec.charts.frequency_window);
    branches.retain(|b| window.contains(&b.label));
    let selected = app.selected_branch();
    branches.sort_by_key(|b| Some(b.label.as_str()) == selected);
    for branch in &branches {
        let colour = branch_colour(app, &branch.label);
        let units = &spec.charts;
        let pick = |frequency_wanted: bool| -> Vec<(f64, f64)> {
            branch
                .points(&axis.values, |m| {
                    if frequency_wanted {
                        units.frequency.value(m)
                    } else {
                        units.damping.value(m)
                    }
                })
                .into_iter()
                .filter_map(|(x, y)| Some((x, y?)))
                .collect()
        };
        frequency.push((branch.label.clone(), colour, pick(true)));
        damping.push((branch.label.clone(), colour, pick(false)));
    }
    (frequency, damping)
}

/// The y bounds of a chart: the bulk of the values (outliers beyond the edge, as in the SVG
/// charts); for a damping chart (`damping`) every unstable value and zero, only the stable
/// side compressed.
fn bounds(series: &[Series], damping: bool) -> [f64; 2] {
    let values = series
        .iter()
        .flat_map(|(_, _, points)| points.iter().map(|p| p.1));
    let range = if damping {
        damping_range(values)
    } else {
        bulk_range(values)
    };
    let include_zero = damping;
    let (mut lo, mut hi) = range.unwrap_or((f64::INFINITY, f64::NEG_INFINITY));
    if include_zero {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    if !lo.is_finite() || !hi.is_finite() {
        return [0.0, 1.0];
    }
    let pad = ((hi - lo) * 0.05).max(1e-6);
    [lo - pad, hi + pad]
}

fn line_chart<'a>(
    title: String,
    y_title: &'a str,
    series: &'a [Series],
    zero_line: &'a [(f64, f64)],
    x_bounds: [f64; 2],
    x_title: &'a str,
    focused: bool,
    highlight: Option<&str>,
) -> Chart<'a> {
    let y_bounds = bounds(series, !zero_line.is_empty());
    let highlight = highlight.filter(|h| series.iter().any(|s| s.0 == *h));
    let mut datasets: Vec<Dataset<'a>> = Vec::new();
    if !zero_line.is_empty() {
        datasets.push(
            Dataset::default()
                .marker(Marker::Braille)
                .graph_type(GraphType::Line)
                .style(Style::default().fg(Color::DarkGray))
                .data(zero_line),
        );
    }
    for (label, colour, points) in series {
        // The selected branch stands out: bold, named first in the legend with a marker;
        // the others are dimmed while one is selected.
        let style = match highlight {
            Some(h) if h == label => Style::default().fg(*colour).add_modifier(Modifier::BOLD),
            Some(_) => Style::default().fg(*colour).add_modifier(Modifier::DIM),
            None => Style::default().fg(*colour),
        };
        let name = if highlight == Some(label.as_str()) {
            format!("> {label}")
        } else {
            label.clone()
        };
        datasets.push(
            Dataset::default()
                .name(name)
                .marker(Marker::Braille)
                .graph_type(GraphType::Line)
                .style(style)
                .data(points),
        );
    }
    let label = |x: f64| Span::raw(format_number((x * 100.0).round() / 100.0));
    Chart::new(datasets)
        .block(focused_block(title, focused))
        .x_axis(
            Axis::default()
                .title(x_title)
                .bounds(x_bounds)
                .labels([label(x_bounds[0]), label(x_bounds[1])]),
        )
        .y_axis(
            Axis::default()
                .title(y_title)
                .bounds(y_bounds)
                .labels([label(y_bounds[0]), label(y_bounds[1])]),
        )
        .legend_position(None)
}

/// The charts' abscissa: grid axis `along` (the last axis when there are fewer) and its range,
/// widened by one unit either side when the axis has a single value.
fn chart_axis(
    grid: &crate::sweep::input::grid::Grid,
    along: usize,
) -> (&crate::sweep::input::grid::Axis, [f64; 2]) {
    let axis = &grid.axes[along.min(grid.axes.len() - 1)];
    let (lo, hi) = axis
        .values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(*x), b.max(*x))
        });
    let bounds = if hi > lo {
        [lo, hi]
    } else {
        [lo - 1.0, lo + 1.0]
    };
    (axis, bounds)
}

fn charts_pane(app: &App, frame: &mut Frame<'_>, area: Rect) {
    let focused = app.focus == Pane::Charts;
    let spec = app.setup.spec();
    let grid = &spec.grid;
    let (axis, x_bounds) = chart_axis(grid, app.axis.index());
    let (frequency, damping) = line_series(app);
    let fixed = match app.axis {
        ChartAxis::Tilt => format!(
            "{} = {}",
            grid.axes.get(1).map_or("speed", |a| a.name.as_str()),
            grid.axes
                .get(1)
                .and_then(|a| a.values.get(app.cursor.speed))
                .map_or_else(String::new, |v| format_number(*v))
        ),
        ChartAxis::Speed => format!(
            "tilt = {} deg",
            grid.axes[0]
                .values
                .get(app.cursor.tilt)
                .map_or_else(String::new, |v| format_number(*v))
        ),
    };
    let case = grid.cases.get(app.cursor.case).map_or("", String::as_str);
    let zero = [(x_bounds[0], 0.0), (x_bounds[1], 0.0)];
    // The legend as wide as its longest name (up to 30 columns), or none after `g`.
    let legend_width = if app.legend {
        damping
            .iter()
            .map(|s| s.0.chars().count() as u16 + 7)
            .max()
            .unwrap_or(12)
            .clamp(12, 30)
    } else {
        0
    };
    let [plots_area, legend_area] =
        Layout::horizontal([Constraint::Min(30), Constraint::Length(legend_width)]).areas(area);
    let [f_area, d_area] =
        Layout::vertical([Constraint::Percentage(50), Constraint::Percentage(50)])
            .areas(plots_area);
    let x_title = axis.name.as_str();
    let units = &spec.charts;
    // The mode selected in the mode table is highlighted while that table has the focus.
    let highlight = app.selected_branch().filter(|_| app.focus == Pane::Modes);
    if app.legend {
        legend_pane(app, frame, legend_area, &damping, highlight);
    }
    let selected = highlight.map_or_else(String::new, |h| format!(", selected {h}"));
    frame.render_widget(
        line_chart(
            format!(
                " {} vs {x_title}, {case}, {fixed}{selected} ",
                units.frequency.axis_label()
            ),
            units.frequency.unit(),
            &frequency,
            &[],
            x_bounds,
            x_title,
            focused,
            highlight,
        ),
        f_area,
    );
    frame.render_widget(
        line_chart(
            format!(" {} vs {x_title} ", units.damping.axis_label()),
            units.damping.unit(),
            &damping,
            &zero,
            x_bounds,
            x_title,
            focused,
            highlight,
        ),
        d_area,
    );
}

/// The compact layout's one chart (damping, or frequency after `f`) with the legend below it:
/// the branches' names in their colours, wrapped, the selected one reversed (`g` hides it).
fn compact_chart_pane(app: &App, frame: &mut Frame<'_>, area: Rect) {
    let focused = app.focus == Pane::Charts;
    let spec = app.setup.spec();
    let grid = &spec.grid;
    let (axis, x_bounds) = chart_axis(grid, app.axis.index());
    let (frequency, damping) = line_series(app);
    let highlight = app.selected_branch().filter(|_| app.focus == Pane::Modes);
    // The legend's names laid out in rows as wide as the pane.
    let mut legend: Vec<Line> = Vec::new();
    if app.legend {
        let mut members: Vec<&Series> = damping.iter().collect();
        members.sort_by_key(|s| app.styles.get(&s.0).map_or(usize::MAX, |b| b.order));
        let mut row: Vec<Span> = Vec::new();
        let mut used = 0_usize;
        for (label, colour, _) in members {
            let mut style = Style::default().fg(*colour);
            if highlight == Some(label.as_str()) {
                style = style.add_modifier(Modifier::REVERSED | Modifier::BOLD);
            }
            let text = format!("─ {label}");
            let width = text.chars().count() + 2;
            if used > 0 && used + width > usize::from(area.width) {
                legend.push(Line::from(std::mem::take(&mut row)));
                used = 0;
            }
            row.push(Span::styled(text, style));
            row.push(Span::raw("  "));
            used += width;
        }
        if !row.is_empty() {
            legend.push(Line::from(row));
        }
    }
    let legend_rows = legend.len().min(usize::from(area.height / 3)) as u16;
    let legend_text = Paragraph::new(legend);
    let [chart_area, legend_area] =
        Layout::vertical([Constraint::Min(5), Constraint::Length(legend_rows)]).areas(area);
    let case = grid.cases.get(app.cursor.case).map_or("", String::as_str);
    let units = &spec.charts;
    let zero = [(x_bounds[0], 0.0), (x_bounds[1], 0.0)];
    let x_title = axis.name.as_str();
    let selected = highlight.map_or_else(String::new, |h| format!(", {h}"));
    let (title, unit, series, zero_line): (String, &str, &[Series], &[(f64, f64)]) =
        if app.compact_frequency {
            (
                format!(" {} (f), {case}{selected} ", units.frequency.axis_label()),
                units.frequency.unit(),
                &frequency,
                &[],
            )
        } else {
            (
                format!(" {} (f), {case}{selected} ", units.damping.axis_label()),
                units.damping.unit(),
                &damping,
                &zero,
            )
        };
    frame.render_widget(
        line_chart(
            title, unit, series, zero_line, x_bounds, x_title, focused, highlight,
        ),
        chart_area,
    );
    if legend_rows > 0 {
        frame.render_widget(legend_text, legend_area);
    }
}

/// The charts' legend: each branch in its colour, grouped as rotor and wing; the selected one
/// reversed and marked.
fn legend_pane(
    app: &App,
    frame: &mut Frame<'_>,
    area: Rect,
    series: &[Series],
    highlight: Option<&str>,
) {
    let mut lines: Vec<Line> = Vec::new();
    for group in [ModeGroup::Rotor, ModeGroup::Wing] {
        let mut members: Vec<&Series> = series
            .iter()
            .filter(|s| app.styles.get(&s.0).is_some_and(|b| b.group() == group))
            .collect();
        members.sort_by_key(|s| app.styles.get(&s.0).map_or(usize::MAX, |b| b.order));
        if members.is_empty() {
            continue;
        }
        lines.push(Line::from(Span::styled(
            group.name(),
            Style::default().add_modifier(Modifier::BOLD),
        )));
        for (label, colour, _) in members {
            let selected = highlight == Some(label.as_str());
            let mut style = Style::default().fg(*colour);
            if selected {
                style = style.add_modifier(Modifier::REVERSED | Modifier::BOLD);
            }
            lines.push(Line::from(vec![
                Span::styled(if selected { "> " } else { "  " }, style),
                Span::styled(format!("── {label}"), style),
            ]));
        }
    }
    frame.render_widget(
        Paragraph::new(lines).block(Block::default().borders(Borders::ALL).title(" Modes ")),
        area,
    );
}

/// The least damping of a point's charted modes, in the charts' unit.
fn least_damping(app: &App, id: usize) -> Option<f64> {
    let record = app.records.get(id)?.as_ref()?;
    least_damped(record, app.setup.spec().charts.damping).map(|(_, d)| d)
}

fn damping_colour(d: f64, scale: f64) -> Color {
    let t = (d.abs() / scale).clamp(0.0, 1.0);
    let level = (80.0 + 175.0 * t) as u8;
    if d < 0.0 {
        Color::Rgb(level, 30, 30)
    } else {
        Color::Rgb(30, level, 60)
    }
}

fn map_pane(app: &App, frame: &mut Frame<'_>, area: Rect) {
    let focused = app.focus == Pane::Map;
    let grid = &app.setup.spec().grid;
    let shape = grid.shape();
    let (n_tilt, n_speed) = (shape[0], shape.get(1).copied().unwrap_or(1));
    let case = grid.cases.get(app.cursor.case).map_or("", String::as_str);
    let block = focused_block(
        format!(
            " Least damping ({}), {case}: █ stable ▒ unstable ",
            app.setup.spec().charts.damping.unit()
        ),
        focused,
    );
    let inner = block.inner(area);
    frame.render_widget(block, area);
    if inner.width < 4 || inner.height < 3 || n_tilt == 0 || n_speed == 0 {
        return;
    }
    let mut index = app.cursor_index();
    let mut values = vec![None; n_tilt * n_speed];
    let mut scale = 0.0_f64;
    let mut failed = vec![false; n_tilt * n_speed];
    for s in 0..n_speed {
        for t in 0..n_tilt {
            index[0] = t;
            if index.len() > 1 {
                index[1] = s;
            }
            if let Some(id) = grid.id_of(app.cursor.case, &index) {
                let d = least_damping(app, id);
                if let Some(d) = d {
                    scale = scale.max(d.abs());
                }
                values[s * n_tilt + t] = d;
                failed[s * n_tilt + t] = app
                    .records
                    .get(id)
                    .and_then(Option::as_ref)
                    .is_some_and(|r| !r.is_ok());
            }
        }
    }
    let label_width: u16 = 6;
    let rows_available = inner.height.saturating_sub(2).max(1) as usize;
    let cols_available = inner.width.saturating_sub(label_width) as usize;
    let cell_width = (cols_available / n_tilt).clamp(1, 4);
    let shown_cols = n_tilt.min(cols_available / cell_width).max(1);
    let shown_rows = n_speed.min(rows_available);
    let row_height = (rows_available / shown_rows).clamp(1, 2);
    let mut lines: Vec<Line> = Vec::new();
    for row in 0..shown_rows * row_height {
        let repeat = row % row_height;
        let row = row / row_height;
        // Highest speed at the top.
        let s = n_speed - 1 - row * n_speed / shown_rows;
        let speed = grid
            .axes
            .get(1)
            .and_then(|a| a.values.get(s))
            .copied()
            .unwrap_or(0.0);
        let mut spans = vec![if repeat == 0 {
            Span::raw(format!("{:>5} ", format_number(speed)))
        } else {
            Span::raw(" ".repeat(6))
        }];
        for col in 0..shown_cols {
            let t = col * n_tilt / shown_cols;
            let at_cursor = t == app.cursor.tilt && s == app.cursor.speed;
            let k = s * n_tilt + t;
            let (text, style) = match values[k] {
                // Stable and unstable differ in glyph as well as colour.
                Some(d) if d < 0.0 => {
                    ("▒", Style::default().fg(damping_colour(d, scale.max(1e-9))))
                }
                Some(d) => ("█", Style::default().fg(damping_colour(d, scale.max(1e-9)))),
                None if failed[k] => ("x", Style::default().fg(Color::Magenta)),
                None => ("·", Style::default().fg(Color::DarkGray)),
            };
            let cell = if at_cursor {
                let body = if cell_width >= 2 {
                    format!("[{}]", text.repeat(cell_width.saturating_sub(2)))
                } else {
                    "+".into()
                };
                Span::styled(
                    body,
                    style.add_modifier(Modifier::REVERSED | Modifier::BOLD),
                )
            } else {
                Span::styled(text.repeat(cell_width), style)
            };
            spans.push(cell);
        }
        lines.push(Line::from(spans));
    }
    let tilt = &grid.axes[0].values;
    lines.push(Line::from(format!(
        "{:>6}tilt {}..{} deg",
        "",
        tilt.first().map_or_else(String::new, |v| format_number(*v)),
        tilt.last().map_or_else(String::new, |v| format_number(*v)),
    )));
    let cursor_text = app.cursor_id().map_or_else(String::new, |id| {
        let tilt = tilt.get(app.cursor.tilt).copied().unwrap_or(0.0);
        match least_damping(app, id) {
            Some(d) => format!(
                "cursor: tilt {} deg, least damping {:.3} {}",
                format_number(tilt),
                d,
                app.setup.spec().charts.damping.unit()
            ),
            None => format!("cursor: tilt {} deg, not computed", format_number(tilt)),
        }
    });
    lines.push(Line::from(cursor_text));
    frame.render_widget(Paragraph::new(lines), inner);
}

fn modes_pane(app: &App, frame: &mut Frame<'_>, area: Rect) {
    let focused = app.focus == Pane::Modes;
    let grid = &app.setup.spec().grid;
    let id = app.cursor_id();
    let point = id.map(|id| grid.point(id));
    let title = point.as_ref().map_or_else(
        || " Modes ".to_string(),
        |p| {
            let mut parameters = String::new();
            for (key, value) in &p.parameters {
                let _ = write!(parameters, ", {key} {}", format_number(*value));
            }
            format!(
                " Modes at tilt {} deg, {} {}{parameters}, {} ",
                format_number(p.tilt_deg),
                grid.speed_unit.axis_name(),
                format_number(p.speed.value),
                p.case_name
            )
        },
    );
    let block = focused_block(title, focused);
    let record = id.and_then(|id| app.records.get(id).and_then(Option::as_ref));
    let Some(record) = record else {
        let text = if app.is_running() {
            "waiting for this point"
        } else {
            "not computed: press r to run the study"
        };
        frame.render_widget(Paragraph::new(text).block(block), area);
        return;
    };
    if let crate::sweep::running::record::PointOutcome::Failed { stage, reason } = &record.outcome {
        frame.render_widget(
            Paragraph::new(format!("failed at {stage}: {reason}"))
                .wrap(Wrap { trim: true })
                .style(Style::default().fg(Color::Magenta))
                .block(block),
            area,
        );
        return;
    }
    let id = id.unwrap_or(0);
    let order = app.mode_order(id);
    let modes = record.modes();
    let label_of = |m: usize| app.mode_label(id, m).unwrap_or(&modes[m].label).to_string();
    // The label column as wide as the longest name, within what the other columns leave.
    let longest = order
        .iter()
        .map(|&m| label_of(m).chars().count())
        .max()
        .unwrap_or(5);
    let room = area.width.saturating_sub(2 + 32 + 5 + 14);
    let label_width = (longest as u16).clamp(5, room.max(5));
    let sort = match app.mode_sort {
        ModeSort::Record => "o: least damped first",
        ModeSort::LeastDampedFirst => "least damped first, o: by frequency",
    };
    let header = Row::new([
        "mode",
        "Hz",
        "/rev",
        "damp 1/s",
        "ratio",
        "named by, then leading states",
    ])
    .style(Style::default().add_modifier(Modifier::BOLD));
    let rows: Vec<Row> = order
        .iter()
        .map(|&m| {
            let mode = &modes[m];
            let label = label_of(m);
            let colour = branch_colour(app, &label);
            let dominant = crate::sweep::results::tracked::leading_text(mode, &label);
            let style = if mode.damping_per_s < 0.0 {
                Style::default().fg(Color::Red)
            } else {
                Style::default()
            };
            Row::new(vec![
                Cell::from(Span::styled(label, Style::default().fg(colour))),
                Cell::from(format!("{:.3}", mode.frequency_hz)),
                Cell::from(format!("{:.3}", mode.frequency_per_rev)),
                Cell::from(format!("{:.3}", mode.damping_per_s)),
                Cell::from(
                    mode.damping_ratio
                        .map_or_else(|| "-".to_string(), |z| format!("{z:.4}")),
                ),
                Cell::from(dominant),
            ])
            .style(style)
        })
        .collect();
    let n = rows.len();
    let block = block.title_bottom(Line::from(format!(
        " row {} of {n}; {sort} ",
        (app.mode_row + 1).min(n)
    )));
    let table = Table::new(
        rows,
        [
            Constraint::Length(label_width),
            Constraint::Length(8),
            Constraint::Length(7),
            Constraint::Length(9),
            Constraint::Length(8),
            Constraint::Min(10),
        ],
    )
    .header(header)
    .row_highlight_style(if focused {
        Style::default().add_modifier(Modifier::REVERSED)
    } else {
        Style::default().add_modifier(Modifier::UNDERLINED)
    })
    .block(block);
    // The table scrolls so that the selected row is always in view.
    let mut state =
        TableState::default().with_selected(Some(app.mode_row.min(n.saturating_sub(1))));
    frame.render_stateful_widget(table, area, &mut state);
}

fn prompt_line(app: &App, frame: &mut Frame<'_>, area: Rect) {
    let Some(prompt) = &app.prompt else {
        return;
    };
    let what = match prompt.kind {
        PromptKind::Edit(field) => format!("{}: ", app.setup.label(field)),
        PromptKind::Export => "export SVG charts to directory: ".into(),
        PromptKind::Save => "save the study to: ".into(),
        PromptKind::ConfirmOverwrite => format!(
            "{} exists: overwrite it? y + Enter overwrites, Enter or Esc keeps it: ",
            app.pending_overwrite
                .as_ref()
                .map_or_else(String::new, |p| p.display().to_string())
        ),
    };
    let line = Line::from(vec![
        Span::styled(what, Style::default().fg(Color::Yellow)),
        Span::raw(prompt.buffer.clone()),
        Span::styled("_", Style::default().add_modifier(Modifier::SLOW_BLINK)),
        Span::styled(
            "  (Enter apply, Esc cancel)",
            Style::default().fg(Color::DarkGray),
        ),
    ]);
    frame.render_widget(Paragraph::new(line), area);
}

fn format_duration(seconds: f64) -> String {
    if !seconds.is_finite() {
        return "?".into();
    }
    let s = seconds.round() as u64;
    if s >= 3600 {
        format!("{}h{:02}m", s / 3600, (s % 3600) / 60)
    } else if s >= 60 {
        format!("{}m{:02}s", s / 60, s % 60)
    } else {
        format!("{s}s")
    }
}

fn status_line(app: &App, frame: &mut Frame<'_>, area: Rect) {
    let (done, failed) = app.done_and_failed();
    let state = match &app.run {
        RunState::Idle => Span::raw(format!("ready: {} points; r runs", app.records.len())),
        RunState::Running {
            total,
            reused,
            progress,
        } => {
            let (rate, eta) = match progress {
                Some(p) if p.rate_per_s > 0.0 => (
                    format!("{:.1} pt/s", p.rate_per_s),
                    format_duration(p.total.saturating_sub(p.done) as f64 / p.rate_per_s),
                ),
                _ => ("- pt/s".into(), "?".into()),
            };
            Span::styled(
                format!(
                    "running {done}/{total}  {rate}  ETA {eta}  {failed} failed  {reused} reused"
                ),
                Style::default().fg(Color::Cyan),
            )
        }
        RunState::Finished {
            evaluated,
            failed,
            reused,
            wall_s,
            cancelled,
        } => Span::styled(
            format!(
                "{} {done}/{}: {evaluated} evaluated, {reused} reused, {failed} failed in {}",
                if *cancelled { "cancelled" } else { "finished" },
                app.records.len(),
                format_duration(*wall_s)
            ),
            Style::default().fg(if *cancelled {
                Color::Yellow
            } else {
                Color::Green
            }),
        ),
    };
    let exporting = app.exporting.as_ref().map(|(dir, written, elapsed)| {
        Span::styled(
            format!(
                "  exporting to {}: {written} charts written, {}",
                dir.display(),
                format_duration(*elapsed)
            ),
            Style::default().fg(Color::Cyan),
        )
    });
    let notice = match &app.notice {
        Some(Notice::Info(text)) => Span::raw(text.clone()),
        // Several problems (one per line in the message) are separated, not run together.
        Some(Notice::Error(text)) => Span::styled(
            text.lines().collect::<Vec<_>>().join("  |  "),
            Style::default().fg(Color::Red),
        ),
        None => Span::raw(""),
    };
    let hints = Span::styled(
        "Tab pane  hjkl PgUp/Dn move  Enter edit  r run  Esc cancel  o sort  g legend  f chart  a axis  c case  [] param  e export  s save  ? help  q quit",
        Style::default().fg(Color::DarkGray),
    );
    let [first, second] =
        Layout::vertical([Constraint::Length(1), Constraint::Length(1)]).areas(area);
    frame.render_widget(
        Paragraph::new(Line::from(
            [state]
                .into_iter()
                .chain(exporting)
                .chain([Span::raw("  "), notice])
                .collect::<Vec<_>>(),
        )),
        first,
    );
    frame.render_widget(Paragraph::new(Line::from(hints)), second);
}

fn help_popup(frame: &mut Frame<'_>, area: Rect) {
    let width = 80.min(area.width);
    let height = (KEYS.len() as u16 + 2).min(area.height);
    let popup = Rect {
        x: area.x + (area.width - width) / 2,
        y: area.y + (area.height - height) / 2,
        width,
        height,
    };
    let rows: Vec<Row> = KEYS
        .iter()
        .map(|(key, what)| Row::new([Cell::from(*key), Cell::from(*what)]))
        .collect();
    frame.render_widget(Clear, popup);
    frame.render_widget(
        Table::new(rows, [Constraint::Length(17), Constraint::Min(20)])
            .block(Block::default().borders(Borders::ALL).title(" Keys ")),
        popup,
    );
}

#[cfg(test)]
mod tests {
    use super::{fit_text, fit_text_keeping_end};

    #[test]
    fn cut_values_end_or_start_in_an_ellipsis_and_keep_their_width() {
        let path = "../assets/aircraft/paper_fit.toml";
        assert_eq!(fit_text(path, 40), path);
        assert_eq!(fit_text_keeping_end(path, 40), path);
        assert_eq!(fit_text(path, 12), "../assets/a…");
        assert_eq!(fit_text_keeping_end(path, 16), "…/paper_fit.toml");
        for width in 1..path.len() {
            assert_eq!(fit_text(path, width).chars().count(), width);
            assert_eq!(fit_text_keeping_end(path, width).chars().count(), width);
        }
    }
}
