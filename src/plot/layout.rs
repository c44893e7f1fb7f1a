//! Shared pieces of chart layout: fonts, text extents, tick formatting, the legend column.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::PlotError;
use super::style::{LineStyle, Marker, RenderOptions, Rgb, Theme};

/// The drawing area type every renderer uses.
pub(crate) type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// Smallest width or height a chart can be laid out in.
pub(crate) const MIN_SIDE_PX: u32 = 200;

/// Refuse sizes too small for the layout.
pub(crate) fn check_size(options: &RenderOptions) -> Result<(), PlotError> {
    if options.width_px < MIN_SIDE_PX || options.height_px < MIN_SIDE_PX {
        return Err(PlotError::TooSmall {
            width_px: options.width_px,
            height_px: options.height_px,
            min_px: MIN_SIDE_PX,
        });
    }
    if !(options.font_px.is_finite() && options.font_px > 0.0) {
        return Err(PlotError::InvalidData(format!(
            "font size {} px must be positive",
            options.font_px
        )));
    }
    Ok(())
}

/// Turn a plotters error into ours (by value, to fit `map_err`).
#[allow(clippy::needless_pass_by_value)]
pub(crate) fn drawing<E: std::error::Error + Send + Sync>(
    error: DrawingAreaErrorKind<E>,
) -> PlotError {
    PlotError::Drawing(error.to_string())
}

/// A sans-serif text style whose SVG `font-size` is `px` (plotters writes size / 1.24).
pub(crate) fn font(px: f64, colour: Rgb) -> TextStyle<'static> {
    let mut style = TextStyle::from(("sans-serif", px * 1.24).into_font());
    style.color = colour.plotters().to_backend_color();
    style
}

/// Approximate width of `text` in a sans-serif font of `px` pixels (an average glyph is
/// about 0.56 em wide; exact extents are unknowable without the viewer's font).
/// The title's font size: 1.3 times `font_px`, smaller for a title that would not fit in 96 %
/// of `width_px` (never below `font_px`).
pub(crate) fn title_px(title: &str, font_px: f64, width_px: u32) -> f64 {
    let wanted = font_px * 1.3;
    let width = text_width_px(title, wanted);
    let room = 0.96 * f64::from(width_px);
    if width > room {
        (wanted * room / width).max(font_px)
    } else {
        wanted
    }
}

pub(crate) fn text_width_px(text: &str, px: f64) -> f64 {
    text.chars().count() as f64 * 0.56 * px
}

/// Most tick labels on an x axis.
pub(crate) const X_LABELS: usize = 8;
/// Most tick labels on a y axis.
pub(crate) const Y_LABELS: usize = 7;

/// Tick labels for an axis spanning `span` with at most `max_labels` labels.
///
/// plotters places ticks at multiples of 1, 2 or 5 times a power of ten, the finest that
/// gives at most `max_labels` ticks; the label shows the decimals that step needs (so all
/// labels of an axis agree), more only if a value needs them, and never `-0`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TickFormat {
    decimals: usize,
    pub(crate) step: f64,
}

impl TickFormat {
    pub(crate) fn new(span: f64, max_labels: usize) -> Self {
        if !(span > 0.0 && span.is_finite()) || max_labels == 0 {
            return Self {
                decimals: 0,
                step: 1.0,
            };
        }
        let raw = span / max_labels as f64;
        let power = 10_f64.powf(raw.log10().floor());
        let mantissa = raw / power;
        let nice = if mantissa <= 1.0 {
            1.0
        } else if mantissa <= 2.0 {
            2.0
        } else if mantissa <= 5.0 {
            5.0
        } else {
            10.0
        };
        let step = nice * power;
        let decimals = (-step.log10()).ceil().clamp(0.0, 12.0) as usize;
        Self { decimals, step }
    }

    pub(crate) fn format(&self, value: f64) -> String {
        let mut decimals = self.decimals;
        while decimals < self.decimals + 3 {
            let scale = 10_f64.powi(decimals as i32);
            if ((value * scale).round() / scale - value).abs() <= 1e-6 * self.step {
                break;
            }
            decimals += 1;
        }
        super::numbers::format_decimals(value, decimals)
    }
}

/// A range `[lo, hi]` covering `values` with 5 % padding; a degenerate range is widened.
pub(crate) fn padded_range(values: impl IntoIterator<Item = f64>, pad: bool) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return None;
    }
    if hi == lo {
        let half = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return Some((lo - half, hi + half));
    }
    let margin = if pad { 0.05 * (hi - lo) } else { 0.0 };
    Some((lo - margin, hi + margin))
}

/// What a legend entry shows beside its label.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum LegendSample {
    /// A short line in a colour and style, with the series' marker if it has markers.
    Line {
        colour: Rgb,
        style: LineStyle,
        marker: Option<Marker>,
    },
    /// No sample: the label is a group heading (`rotor`, `wing`, `inflow`).
    Heading,
    /// A triangle at an edge: a value beyond the axis.
    OffScale { colour: Rgb },
    /// A filled square (a shaded region).
    Swatch { colour: Rgb, opacity: f64 },
    /// A ring marker (an instability crossing).
    Ring { colour: Rgb },
    /// A grey hatched square (a failed point).
    Hatch,
    /// A heat-map contour: black on a white halo.
    Contour,
    /// No sample: a line of text from the legend's left edge (a note).
    Note,
}

/// One legend row.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LegendEntry {
    pub label: String,
    pub sample: LegendSample,
}

/// Width of the legend column for `entries` (0 if there are none).
pub(crate) fn legend_width_px(entries: &[LegendEntry], font_px: f64, total_width: u32) -> u32 {
    if entries.is_empty() {
        return 0;
    }
    let text = entries
        .iter()
        .map(|e| text_width_px(&e.label, font_px))
        .fold(0.0, f64::max);
    let wanted = SAMPLE_PX + 10.0 + text + 2.0 * LEGEND_PAD_PX;
    (wanted.ceil() as u32).min(total_width * 2 / 5)
}

const SAMPLE_PX: f64 = 30.0;

/// How many characters of a legend note (text without a sample) fit a legend `legend_px`
/// wide at `font_px`.
pub(crate) fn legend_note_chars(legend_px: u32, font_px: f64) -> usize {
    let room = f64::from(legend_px) - 2.0 * LEGEND_PAD_PX;
    ((room / (0.56 * font_px)).floor() as usize).max(12)
}

/// `text` broken at spaces into lines of at most `chars` characters (a longer word stands
/// alone on its line); continuation lines are indented by two spaces.
pub(crate) fn wrap_words(text: &str, chars: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        let width = line.chars().count();
        if width > 0 && width + 1 + word.chars().count() > chars {
            lines.push(std::mem::take(&mut line));
            line.push_str("  ");
        } else if width > 0 {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.trim().is_empty() {
        lines.push(line);
    }
    lines
}

/// Ink of heat-map contours.
pub(crate) const CONTOUR_INK: Rgb = Rgb(0, 0, 0);
/// Halo under heat-map contours.
pub(crate) const CONTOUR_HALO: Rgb = Rgb(0xFF, 0xFF, 0xFF);
const LEGEND_PAD_PX: f64 = 10.0;

/// Draw a straight polyline of pixel points in a line style.
pub(crate) fn draw_pixel_line(
    area: &Area<'_>,
    points: Vec<(i32, i32)>,
    colour: Rgb,
    width: u32,
    style: LineStyle,
) -> Result<(), PlotError> {
    let stroke = colour.plotters().stroke_width(width);
    match style.dash_px() {
        None => area.draw(&PathElement::new(points, stroke)),
        Some((dash, gap)) => area.draw(&DashedPathElement::new(points, dash, gap, stroke)),
    }
    .map_err(drawing)
}

/// Hatching lines of a rectangle `[x0, x1] x [y0, y1]` (any coordinates): segments parallel
/// to its rising diagonal at offsets of a quarter of the side.
pub(crate) fn hatch_lines(x0: f64, x1: f64, y0: f64, y1: f64) -> Vec<[(f64, f64); 2]> {
    let (w, h) = (x1 - x0, y1 - y0);
    [-0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75]
        .iter()
        .map(|&f: &f64| {
            // Points (x0 + u w, y0 + (u + f) h) with u and u + f in [0, 1].
            let (u0, u1) = ((-f).max(0.0), (1.0 - f).min(1.0));
            [
                (x0 + u0 * w, y0 + (u0 + f) * h),
                (x0 + u1 * w, y0 + (u1 + f) * h),
            ]
        })
        .collect()
}

/// Draw the legend rows top-down in `area`.
pub(crate) fn draw_legend(
    area: &Area<'_>,
    entries: &[LegendEntry],
    theme: Theme,
    font_px: f64,
    top_px: i32,
) -> Result<(), PlotError> {
    // Rows that would run past the bottom shrink, down to 0.6 of the font; beyond that the
    // last row says how many entries are left out.
    let room = f64::from(area.dim_in_pixel().1) - f64::from(top_px) - 4.0;
    let wanted = entries.len() as f64 * font_px * 1.6;
    let font_px = if wanted > room && room > 0.0 {
        (font_px * room / wanted).max(0.6 * font_px)
    } else {
        font_px
    };
    let row = (font_px * 1.6).round() as i32;
    let fitting = ((room / f64::from(row.max(1))).floor().max(1.0)) as usize;
    let shortened: Vec<LegendEntry>;
    let entries = if entries.len() > fitting {
        let kept = fitting - 1;
        shortened = entries[..kept]
            .iter()
            .cloned()
            .chain(std::iter::once(LegendEntry {
                label: format!("... {} more entries", entries.len() - kept),
                sample: LegendSample::Note,
            }))
            .collect();
        &shortened[..]
    } else {
        entries
    };
    let left = LEGEND_PAD_PX as i32;
    let sample = SAMPLE_PX as i32;
    let text_style = font(font_px, theme.foreground()).pos(Pos::new(HPos::Left, VPos::Center));
    for (i, entry) in entries.iter().enumerate() {
        let y = top_px + row / 2 + row * i as i32;
        match &entry.sample {
            LegendSample::Line {
                colour,
                style,
                marker,
            } => {
                draw_pixel_line(
                    area,
                    vec![(left, y), (left + sample, y)],
                    *colour,
                    2,
                    *style,
                )?;
                if let Some(marker) = marker {
                    draw_marker_px(area, *marker, (left + sample / 2, y), *colour)?;
                }
            }
            LegendSample::Note => {
                area.draw(&Text::new(
                    entry.label.clone(),
                    (left, y),
                    text_style.clone(),
                ))
                .map_err(drawing)?;
                continue;
            }
            LegendSample::Heading => {
                let mut style = TextStyle::from(
                    ("sans-serif", font_px * 1.24)
                        .into_font()
                        .style(FontStyle::Bold),
                );
                style.color = theme.foreground().plotters().to_backend_color();
                let style = style.pos(Pos::new(HPos::Left, VPos::Center));
                area.draw(&Text::new(entry.label.clone(), (left, y), style))
                    .map_err(drawing)?;
                continue;
            }
            LegendSample::OffScale { colour } => {
                let (cx, top) = (left + sample / 2, y - 5);
                area.draw(&Polygon::new(
                    vec![(cx, top), (cx - 6, top + 9), (cx + 6, top + 9)],
                    colour.plotters().filled(),
                ))
                .map_err(drawing)?;
            }
            LegendSample::Swatch { colour, opacity } => {
                area.draw(&Rectangle::new(
                    [(left, y - row / 3), (left + sample, y + row / 3)],
                    colour.plotters().mix(*opacity).filled(),
                ))
                .map_err(drawing)?;
            }
            LegendSample::Ring { colour } => {
                area.draw(&Circle::new(
                    (left + sample / 2, y),
                    5,
                    colour.plotters().stroke_width(2),
                ))
                .map_err(drawing)?;
            }
            LegendSample::Contour => {
                for (colour, width) in [(CONTOUR_HALO, 4), (CONTOUR_INK, 2)] {
                    draw_pixel_line(
                        area,
                        vec![(left, y), (left + sample, y)],
                        colour,
                        width,
                        LineStyle::Solid,
                    )?;
                }
            }
            LegendSample::Hatch => {
                let (x0, x1) = (left + sample / 4, left + 3 * sample / 4);
                let (y0, y1) = (y - row / 3, y + row / 3);
                draw_hatched_pixels(area, (x0, y0), (x1, y1), theme)?;
            }
        }
        area.draw(&Text::new(
            entry.label.clone(),
            (left + sample + 10, y),
            text_style.clone(),
        ))
        .map_err(drawing)?;
    }
    Ok(())
}

/// One marker of a shape centred at a pixel.
pub(crate) fn draw_marker_px(
    area: &Area<'_>,
    marker: Marker,
    (x, y): (i32, i32),
    colour: Rgb,
) -> Result<(), PlotError> {
    let fill = colour.plotters().filled();
    let stroke = colour.plotters().stroke_width(2);
    match marker {
        Marker::Circle => area.draw(&Circle::new((x, y), 3, fill)),
        Marker::Square => area.draw(&Rectangle::new([(x - 3, y - 3), (x + 3, y + 3)], fill)),
        Marker::Triangle => area.draw(&Polygon::new(
            vec![(x, y - 4), (x - 4, y + 3), (x + 4, y + 3)],
            fill,
        )),
        Marker::Diamond => area.draw(&Polygon::new(
            vec![(x, y - 4), (x + 4, y), (x, y + 4), (x - 4, y)],
            fill,
        )),
        Marker::Cross => area
            .draw(&PathElement::new(
                vec![(x - 3, y - 3), (x + 3, y + 3)],
                stroke,
            ))
            .and_then(|()| {
                area.draw(&PathElement::new(
                    vec![(x - 3, y + 3), (x + 3, y - 3)],
                    stroke,
                ))
            }),
        Marker::Plus => area
            .draw(&PathElement::new(vec![(x - 4, y), (x + 4, y)], stroke))
            .and_then(|()| area.draw(&PathElement::new(vec![(x, y - 4), (x, y + 4)], stroke))),
    }
    .map_err(drawing)
}

/// A grey hatched rectangle between two pixel corners.
pub(crate) fn draw_hatched_pixels(
    area: &Area<'_>,
    (x0, y0): (i32, i32),
    (x1, y1): (i32, i32),
    theme: Theme,
) -> Result<(), PlotError> {
    area.draw(&Rectangle::new(
        [(x0, y0), (x1, y1)],
        theme.missing_fill().plotters().filled(),
    ))
    .map_err(drawing)?;
    for [a, b] in hatch_lines(f64::from(x0), f64::from(x1), f64::from(y1), f64::from(y0)) {
        area.draw(&PathElement::new(
            vec![
                (a.0.round() as i32, a.1.round() as i32),
                (b.0.round() as i32, b.1.round() as i32),
            ],
            theme.missing_hatch().plotters().stroke_width(1),
        ))
        .map_err(drawing)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn legend_notes_wrap_at_spaces() {
        let lines = wrap_words(
            "12 wing.antisym_beam (control stiffness nu 3/rev) 319.528 kt",
            24,
        );
        assert_eq!(
            lines,
            vec![
                "12 wing.antisym_beam",
                "  (control stiffness nu",
                "  3/rev) 319.528 kt"
            ]
        );
        assert!(lines.iter().all(|l| l.chars().count() <= 24));
        // A word longer than the line stands alone.
        assert_eq!(
            wrap_words("a verylongwordindeed b", 6),
            vec!["a", "  verylongwordindeed", "  b"]
        );
        assert!(wrap_words("   ", 10).is_empty());
    }

    #[test]
    fn tick_formatting() {
        // Tilt 0-90 deg, 8 labels: step 20 (11.25 rounds up to 20).
        let tilt = TickFormat::new(90.0, 8);
        assert_eq!(tilt.step, 20.0);
        assert_eq!(tilt.format(40.0), "40");
        // Damping -0.1..0.06 with 7 labels: step 0.05.
        let damping = TickFormat::new(0.16, 7);
        assert!((damping.step - 0.05).abs() < 1e-15);
        assert_eq!(damping.format(-0.05), "-0.05");
        assert_eq!(damping.format(-1e-17), "0.00");
        // A value finer than the step keeps its digits.
        assert_eq!(damping.format(0.025), "0.025");
        assert_eq!(TickFormat::new(5.5, 7).format(3.0), "3");
    }

    #[test]
    fn ranges() {
        assert_eq!(padded_range([0.0, 10.0], true), Some((-0.5, 10.5)));
        assert_eq!(
            padded_range([0.0, 10.0, f64::NAN], false),
            Some((0.0, 10.0))
        );
        assert_eq!(padded_range([2.0], true), Some((1.8, 2.2)));
        assert_eq!(padded_range([], true), None);
    }

    #[test]
    fn hatch_stays_in_its_cell() {
        for [a, b] in hatch_lines(1.0, 3.0, 10.0, 14.0) {
            for p in [a, b] {
                assert!((1.0..=3.0).contains(&p.0) && (10.0..=14.0).contains(&p.1));
            }
            // Parallel to the rising diagonal: slope (14 - 10) / (3 - 1).
            assert!(((b.1 - a.1) - 2.0 * (b.0 - a.0)).abs() < 1e-12);
        }
    }
}
