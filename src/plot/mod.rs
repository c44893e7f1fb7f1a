//! SVG charts drawn with plotters' SVG backend (no system fonts: text is emitted as SVG
//! `<text>` in a generic `sans-serif` family and laid out with approximate extents).
//!
//! The charts are drawn from plain data structures defined here; the sweep and conversion
//! code fill them. Nothing in this module depends on model, analysis or sweep types.
//!
//! | chart | data | renderer |
//! |---|---|---|
//! | frequency, damping, trim controls or a time history against one axis | [`LineChart`] | [`render_line_chart`] |
//! | several time histories of one quantity compared, with a zero line | plain `(label, points)` | [`render_history_comparison`] |
//! | several such charts stacked with a shared x axis (frequency above damping) | [`StackedChart`] | [`render_stacked`] |
//! | a scalar over tilt x speed with its zero contour | [`HeatMap`] | [`render_heat_map`] |
//!
//! Conventions: on damping charts a positive damping is stable, so the region below zero is
//! shaded as unstable; a heat map's diverging colour scale is centred at zero (blue stable,
//! orange unstable). Series take their colour from a [`ColourKey`] (an index into a fixed,
//! colour-blind-safe [`PALETTE`]), so a tracked mode keeps its colour in every chart; the line
//! style ([`LineStyle`]) tells cases apart. Output is deterministic: the same data gives
//! byte-identical SVG.
//!
//! ```
//! use tiltsweep::plot::{
//!     ColourTracker, Crossing, LineChart, LineStyle, RenderOptions, Series, render_line_chart,
//! };
//!
//! let mut colours = ColourTracker::new();
//! let q2 = colours.key("q2");
//! let mut chart = LineChart::damping(
//!     "Damping at V/(ΩR) = 0.5",
//!     "pylon tilt (deg)",
//!     "damping ratio (-)",
//! );
//! // Wake-bending inflow, solid; uniform inflow, dashed, with a failed point at 15 deg.
//! let wake_bending = vec![(0.0, Some(0.02)), (15.0, Some(0.01)), (30.0, Some(-0.004))];
//! let uniform = vec![(0.0, Some(0.025)), (15.0, None), (30.0, Some(0.002))];
//! chart.series.push(Series::new("q2, wake bending", q2, wake_bending));
//! chart
//!     .series
//!     .push(Series::new("q2, uniform", q2, uniform).with_line(LineStyle::Dashed));
//! chart.crossings.push(Crossing { x: 25.7, label: "q2 25.7°".into(), colour: q2 });
//! let svg = render_line_chart(&chart, &RenderOptions::default())?;
//! assert!(svg.contains("pylon tilt (deg)"));
//! # Ok::<(), tiltsweep::plot::PlotError>(())
//! ```

mod contour;
mod decimate;
mod heatmap;
mod layout;
mod line;
pub mod numbers;
mod style;

use std::path::{Path, PathBuf};

pub use contour::{ContourLine, contour_lines};
pub use heatmap::{HeatMap, render_heat_map};
pub use line::{
    Crossing, LineChart, Series, StackedChart, render_history_comparison, render_line_chart,
    render_stacked,
};
pub use style::{
    ColourKey, ColourTracker, DivergingScale, LineStyle, Marker, PALETTE, RenderOptions, Rgb,
    SeriesStyle, Theme, contrast_ratio, relative_luminance,
};

/// Why a chart could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The chart's data are inconsistent (lengths, ordering, non-finite coordinates).
    #[error("invalid chart data: {0}")]
    InvalidData(String),
    /// The drawing size is too small to lay the chart out.
    #[error(
        "chart size {width_px} x {height_px} px is too small (need at least {min_px} x {min_px})"
    )]
    TooSmall {
        /// Requested width.
        width_px: u32,
        /// Requested height.
        height_px: u32,
        /// Minimum side length.
        min_px: u32,
    },
    /// plotters reported an error while drawing.
    #[error("drawing failed: {0}")]
    Drawing(String),
    /// The SVG file could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file being written.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
}

/// Write rendered SVG text to `path` (created or truncated), naming the path on error.
pub fn write_svg(path: &Path, svg: &str) -> Result<(), PlotError> {
    std::fs::write(path, svg).map_err(|source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    })
}
