//! Colours, line styles, themes and the diverging colour scale.

use std::collections::BTreeMap;

/// An sRGB colour, 8 bits per channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// The colour as an SVG hex string, `#RRGGBB` (upper case, as plotters writes it).
    #[must_use]
    pub fn hex(self) -> String {
        format!("#{:02X}{:02X}{:02X}", self.0, self.1, self.2)
    }

    /// The same colour with red and blue channels exchanged (the mirror used by
    /// [`DivergingScale`]).
    #[must_use]
    pub fn swap_red_blue(self) -> Self {
        Self(self.2, self.1, self.0)
    }

    pub(crate) fn plotters(self) -> plotters::style::RGBColor {
        plotters::style::RGBColor(self.0, self.1, self.2)
    }
}

/// WCAG 2 relative luminance of an sRGB colour, in [0, 1].
#[must_use]
pub fn relative_luminance(colour: Rgb) -> f64 {
    fn linear(channel: u8) -> f64 {
        let c = f64::from(channel) / 255.0;
        if c <= 0.040_45 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    }
    0.2126 * linear(colour.0) + 0.7152 * linear(colour.1) + 0.0722 * linear(colour.2)
}

/// WCAG 2 contrast ratio between two colours, in [1, 21].
#[must_use]
pub fn contrast_ratio(a: Rgb, b: Rgb) -> f64 {
    let la = relative_luminance(a);
    let lb = relative_luminance(b);
    (la.max(lb) + 0.05) / (la.min(lb) + 0.05)
}

/// Series colours: fifteen colours of middle luminance (a contrast ratio of at least 3
/// against both the light and the dark [`Theme`] backgrounds, so the same palette serves both
/// themes and a series keeps its colour), chosen in this order so that each new colour is as
/// far as possible (CIELAB distance) from those before it for normal vision and under the
/// three dichromacies (protanopia, deuteranopia, tritanopia; Machado et al. 2009 at full
/// severity): every pair is at least 11 units apart in all four views. The first three are
/// Okabe-Ito's blue, vermillion and bluish green.
pub const PALETTE: [Rgb; 15] = [
    Rgb(0x00, 0x72, 0xB2), // blue
    Rgb(0xD5, 0x5E, 0x00), // vermillion
    Rgb(0x00, 0x9E, 0x73), // bluish green
    Rgb(0x99, 0x00, 0xFF), // violet
    Rgb(0x99, 0x77, 0xFF), // lavender
    Rgb(0xDD, 0x00, 0x44), // crimson
    Rgb(0x88, 0x66, 0x88), // mauve grey
    Rgb(0xDD, 0x00, 0xBB), // magenta
    Rgb(0x55, 0x77, 0x44), // moss
    Rgb(0xFF, 0x44, 0x77), // rose
    Rgb(0xAA, 0x77, 0xDD), // orchid
    Rgb(0x66, 0x55, 0xDD), // indigo
    Rgb(0xBB, 0x88, 0x44), // ochre
    Rgb(0xEE, 0x55, 0xAA), // pink
    Rgb(0x11, 0x77, 0x55), // pine
];

/// A stable colour identity for a series: an index into [`PALETTE`] (taken modulo its
/// length). The sweep gives each tracked mode one key, so the mode has the same colour in
/// every chart.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ColourKey(pub usize);

impl ColourKey {
    /// The palette colour of this key.
    #[must_use]
    pub fn colour(self) -> Rgb {
        PALETTE[self.0 % PALETTE.len()]
    }
}

/// Hands out [`ColourKey`]s to labels in order of first appearance and returns the same key
/// whenever a label comes again, so one tracker shared by all charts of a study keeps each
/// mode's colour.
#[derive(Clone, Debug, Default)]
pub struct ColourTracker {
    keys: BTreeMap<String, ColourKey>,
}

impl ColourTracker {
    /// An empty tracker.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// The key of `label`, assigning the next free one on first use.
    pub fn key(&mut self, label: &str) -> ColourKey {
        let next = ColourKey(self.keys.len());
        *self.keys.entry(label.to_owned()).or_insert(next)
    }

    /// The key already assigned to `label`, if any.
    #[must_use]
    pub fn get(&self, label: &str) -> Option<ColourKey> {
        self.keys.get(label).copied()
    }
}

/// The shape drawn at a series' points. The sweep charts give each mode family its own marker
/// (flap, lag, wing, inflow); with the colour it tells branches apart past the fifteen palette
/// colours ([`SeriesStyle::of_index`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub enum Marker {
    /// A filled disc.
    #[default]
    Circle,
    /// A filled square.
    Square,
    /// A filled triangle pointing up.
    Triangle,
    /// A filled diamond.
    Diamond,
    /// A diagonal cross.
    Cross,
    /// An upright cross (`+`): the drive train's family marker, outside [`Marker::ALL`].
    Plus,
}

impl Marker {
    /// Every marker, in the order [`SeriesStyle::of_index`] uses them.
    pub const ALL: [Marker; 5] = [
        Marker::Circle,
        Marker::Square,
        Marker::Triangle,
        Marker::Diamond,
        Marker::Cross,
    ];

    /// The marker's name as SVG class text and in tests (`circle`, `square`, ...).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Circle => "circle",
            Self::Square => "square",
            Self::Triangle => "triangle",
            Self::Diamond => "diamond",
            Self::Cross => "cross",
            Self::Plus => "plus",
        }
    }
}

/// How one branch (a tracked mode) is drawn wherever it appears: colour and marker. Cases are
/// told apart by the line's dash ([`LineStyle`]) on top of this.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SeriesStyle {
    /// The colour.
    pub colour: ColourKey,
    /// The marker shape.
    pub marker: Marker,
}

impl SeriesStyle {
    /// Number of distinct styles: every colour with every marker.
    pub const DISTINCT: usize = PALETTE.len() * Marker::ALL.len();

    /// The `index`-th style: colours cycle fastest, then markers, so the first fifteen styles
    /// differ in colour and the first [`SeriesStyle::DISTINCT`] are all distinct.
    #[must_use]
    pub fn of_index(index: usize) -> Self {
        Self {
            colour: ColourKey(index % PALETTE.len()),
            marker: Marker::ALL[(index / PALETTE.len()) % Marker::ALL.len()],
        }
    }

    /// The `index`-th branch of a study drawn with `marker` (its family's): the colour is the
    /// `index`-th palette colour, so the first fifteen branches differ in colour whatever
    /// their markers; from the sixteenth on, colours repeat and every other round of colours
    /// draws the cross instead, so a repeated colour does not repeat its marker in the next
    /// fifteen.
    #[must_use]
    pub fn of_index_with_marker(index: usize, marker: Marker) -> Self {
        let round = index / PALETTE.len();
        Self {
            colour: ColourKey(index % PALETTE.len()),
            marker: if round % 2 == 1 {
                Marker::Cross
            } else {
                marker
            },
        }
    }
}

/// How a series' line is drawn; cases compared on one chart use different styles (e.g. solid
/// for wake-bending inflow, dashed for uniform inflow).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum LineStyle {
    /// A continuous line.
    #[default]
    Solid,
    /// Long dashes.
    Dashed,
    /// Short dots.
    Dotted,
    /// Long dashes with short gaps.
    LongDashed,
    /// Short dashes.
    ShortDashed,
    /// Dots far apart.
    SparseDotted,
}

impl LineStyle {
    /// Every style, in the order cases (and compared histories) take them: the first three
    /// are the ones told apart best.
    pub const ALL: [Self; 6] = [
        Self::Solid,
        Self::Dashed,
        Self::Dotted,
        Self::LongDashed,
        Self::ShortDashed,
        Self::SparseDotted,
    ];

    /// The style of the `k`-th case (0-based), repeating after [`Self::ALL`].
    #[must_use]
    pub fn of_case(k: usize) -> Self {
        Self::ALL[k % Self::ALL.len()]
    }

    /// Dash length and gap in pixels, or `None` for a solid line.
    pub(crate) fn dash_px(self) -> Option<(f64, f64)> {
        match self {
            Self::Solid => None,
            Self::Dashed => Some((9.0, 5.0)),
            Self::Dotted => Some((2.5, 3.5)),
            Self::LongDashed => Some((18.0, 4.0)),
            Self::ShortDashed => Some((4.5, 3.0)),
            Self::SparseDotted => Some((2.5, 8.0)),
        }
    }
}

/// Background and ink colours. Series colours come from [`PALETTE`] in both themes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Theme {
    /// Dark ink on white: for print and papers.
    #[default]
    Light,
    /// Light ink on near-black: for slides and dark viewers.
    Dark,
}

impl Theme {
    /// Page background.
    #[must_use]
    pub fn background(self) -> Rgb {
        match self {
            Self::Light => Rgb(0xFF, 0xFF, 0xFF),
            Self::Dark => Rgb(0x1B, 0x1B, 0x1B),
        }
    }

    /// Text, axes and frame.
    #[must_use]
    pub fn foreground(self) -> Rgb {
        match self {
            Self::Light => Rgb(0x1A, 0x1A, 0x1A),
            Self::Dark => Rgb(0xE8, 0xE8, 0xE8),
        }
    }

    /// Major grid lines.
    #[must_use]
    pub fn grid_major(self) -> Rgb {
        match self {
            Self::Light => Rgb(0xD4, 0xD4, 0xD4),
            Self::Dark => Rgb(0x44, 0x44, 0x44),
        }
    }

    /// Minor grid lines.
    #[must_use]
    pub fn grid_minor(self) -> Rgb {
        match self {
            Self::Light => Rgb(0xEE, 0xEE, 0xEE),
            Self::Dark => Rgb(0x2C, 0x2C, 0x2C),
        }
    }

    /// Tint of the shaded unstable region (drawn with [`Theme::unstable_opacity`]).
    #[must_use]
    pub fn unstable_tint(self) -> Rgb {
        Rgb(0xD5, 0x5E, 0x00)
    }

    /// Opacity of the unstable-region tint.
    #[must_use]
    pub fn unstable_opacity(self) -> f64 {
        match self {
            Self::Light => 0.10,
            Self::Dark => 0.16,
        }
    }

    /// Fill of a heat-map cell whose point failed (under the hatching).
    #[must_use]
    pub fn missing_fill(self) -> Rgb {
        Rgb(0xA0, 0xA0, 0xA0)
    }

    /// Hatching of a failed heat-map cell.
    #[must_use]
    pub fn missing_hatch(self) -> Rgb {
        Rgb(0x50, 0x50, 0x50)
    }
}

/// Size, theme and base font size of a rendered chart.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Width of the SVG in pixels (user units).
    pub width_px: u32,
    /// Height of the SVG in pixels.
    pub height_px: u32,
    /// Colours of background and ink.
    pub theme: Theme,
    /// Font size of axis labels and legend in pixels; the title is 1.3 times, tick labels
    /// 0.85 times this.
    pub font_px: f64,
}

impl RenderOptions {
    /// A light-themed chart of the given size with 15 px labels.
    #[must_use]
    pub fn new(width_px: u32, height_px: u32) -> Self {
        Self {
            width_px,
            height_px,
            theme: Theme::Light,
            font_px: 15.0,
        }
    }

    /// The same options with another theme.
    #[must_use]
    pub fn with_theme(mut self, theme: Theme) -> Self {
        self.theme = theme;
        self
    }
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self::new(900, 560)
    }
}

/// A diverging colour scale centred at zero: `-unstable_limit` and `+stable_limit` map to the
/// two extremes, zero to a light neutral grey. Positive values (stable damping) are blue,
/// negative values (unstable) orange; each side darkens monotonically with the magnitude so the
/// map also reads in greyscale print. The orange side is the blue side with red and blue
/// channels exchanged: on a symmetric scale `colour(-v) == colour(v).swap_red_blue()`. The two
/// sides may have different limits ([`DivergingScale::covering_unstable`]), so the least
/// damping of a map is never saturated while the stable side keeps its contrast.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DivergingScale {
    /// Half-width on the stable (positive) side.
    limit: f64,
    /// Half-width on the unstable (negative) side.
    unstable_limit: f64,
    /// Colour position is `(|v| / limit)^exponent`: 1 is linear; below 1 small values take
    /// visibly more colour ([`DivergingScale::compressed`]).
    exponent: f64,
}

/// Anchors of the positive (blue) half, from zero to the limit, equally spaced in |v|/limit.
const BLUE_HALF: [Rgb; 4] = [
    Rgb(0xF2, 0xF2, 0xF2),
    Rgb(0xA9, 0xC8, 0xE6),
    Rgb(0x4F, 0x8C, 0xC9),
    Rgb(0x1B, 0x4F, 0x96),
];

fn positive_or_one(limit: f64) -> f64 {
    if limit.is_finite() && limit > 0.0 {
        limit
    } else {
        1.0
    }
}

impl DivergingScale {
    /// A scale spanning `[-limit, limit]`; a non-positive or non-finite limit becomes 1.
    #[must_use]
    pub fn new(limit: f64) -> Self {
        let limit = positive_or_one(limit);
        Self {
            limit,
            unstable_limit: limit,
            exponent: 1.0,
        }
    }

    /// A scale spanning `[-unstable_limit, stable_limit]` (each non-positive or non-finite
    /// limit becomes 1).
    #[must_use]
    pub fn asymmetric(unstable_limit: f64, stable_limit: f64) -> Self {
        Self {
            limit: positive_or_one(stable_limit),
            unstable_limit: positive_or_one(unstable_limit),
            exponent: 1.0,
        }
    }

    /// The same scale with colour growing as the square root of |value| / limit, so that a
    /// damping of 0.06 1/s on a +-2 1/s map is a clear tint, not near white. Still
    /// monotonic on each side of zero.
    #[must_use]
    pub fn compressed(mut self) -> Self {
        self.exponent = 0.5;
        self
    }

    /// The symmetric scale covering all finite `values`: limit = max |v| (1 if none is
    /// non-zero).
    #[must_use]
    pub fn covering(values: impl IntoIterator<Item = f64>) -> Self {
        let limit = values
            .into_iter()
            .filter(|v| v.is_finite())
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        Self::new(limit)
    }

    /// The scale whose stable side reaches `stable_limit` (the bulk of a map, say) and whose
    /// unstable side reaches the most negative of `values`, so no unstable value saturates:
    /// symmetric (`stable_limit` on both sides) when no value is below `-stable_limit`.
    #[must_use]
    pub fn covering_unstable(stable_limit: f64, values: impl IntoIterator<Item = f64>) -> Self {
        let stable = positive_or_one(stable_limit);
        let least = values
            .into_iter()
            .filter(|v| v.is_finite())
            .fold(0.0_f64, f64::min);
        Self::asymmetric(stable.max(-least), stable)
    }

    /// Half-width of the stable side: the scale reaches `+limit`.
    #[must_use]
    pub fn limit(&self) -> f64 {
        self.limit
    }

    /// Half-width of the unstable side: the scale reaches `-unstable_limit`.
    #[must_use]
    pub fn unstable_limit(&self) -> f64 {
        self.unstable_limit
    }

    /// Position of `value` along the scale in [0, 1]: 0 at `-unstable_limit`, 1/2 at zero, 1
    /// at `+limit` (clamped outside).
    #[must_use]
    pub fn position(&self, value: f64) -> f64 {
        let half = if value < 0.0 {
            self.unstable_limit
        } else {
            self.limit
        };
        (0.5 + 0.5 * value / half).clamp(0.0, 1.0)
    }

    /// The colour of `value` (clamped to the scale's range).
    #[must_use]
    pub fn colour(&self, value: f64) -> Rgb {
        let half = if value < 0.0 {
            self.unstable_limit
        } else {
            self.limit
        };
        let magnitude = (value.abs() / half).clamp(0.0, 1.0).powf(self.exponent);
        let segments = (BLUE_HALF.len() - 1) as f64;
        let s = magnitude * segments;
        let i = (s.floor() as usize).min(BLUE_HALF.len() - 2);
        let t = s - i as f64;
        let (a, b) = (BLUE_HALF[i], BLUE_HALF[i + 1]);
        let mix = |p: u8, q: u8| (f64::from(p) + (f64::from(q) - f64::from(p)) * t).round() as u8;
        let blue = Rgb(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2));
        if value < 0.0 {
            blue.swap_red_blue()
        } else {
            blue
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn luminance_of_black_and_white() {
        assert_eq!(relative_luminance(Rgb(0, 0, 0)), 0.0);
        assert!((relative_luminance(Rgb(255, 255, 255)) - 1.0).abs() < 1e-12);
        assert!((contrast_ratio(Rgb(0, 0, 0), Rgb(255, 255, 255)) - 21.0).abs() < 1e-9);
    }

    #[test]
    fn palette_reads_on_both_themes() {
        for colour in PALETTE {
            for theme in [Theme::Light, Theme::Dark] {
                let ratio = contrast_ratio(colour, theme.background());
                assert!(ratio >= 3.0, "{} on {theme:?}: {ratio}", colour.hex());
            }
        }
        for theme in [Theme::Light, Theme::Dark] {
            assert!(contrast_ratio(theme.foreground(), theme.background()) >= 7.0);
        }
    }

    /// sRGB channel to linear light.
    fn linear(channel: f64) -> f64 {
        let c = channel / 255.0;
        if c <= 0.040_45 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    }

    /// CIELAB (D65) of linear-light RGB.
    fn lab(rgb: [f64; 3]) -> [f64; 3] {
        let [r, g, b] = rgb.map(|c| c.clamp(0.0, 1.0));
        let x = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.950_47;
        let y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
        let z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.088_83;
        let f = |t: f64| {
            if t > 0.008_856 {
                t.cbrt()
            } else {
                7.787 * t + 16.0 / 116.0
            }
        };
        [
            116.0 * f(y) - 16.0,
            500.0 * (f(x) - f(y)),
            200.0 * (f(y) - f(z)),
        ]
    }

    #[test]
    fn palette_is_distinguishable_under_colour_blindness() {
        // Machado, Oliveira and Fernandes (2009) at severity 1, on linear RGB.
        let simulations: [[[f64; 3]; 3]; 4] = [
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            [
                [0.152_286, 1.052_583, -0.204_868],
                [0.114_503, 0.786_281, 0.099_216],
                [-0.003_882, -0.048_116, 1.051_998],
            ],
            [
                [0.367_322, 0.860_646, -0.227_968],
                [0.280_085, 0.672_501, 0.047_413],
                [-0.011_820, 0.042_940, 0.968_881],
            ],
            [
                [1.255_528, -0.076_749, -0.178_779],
                [-0.078_411, 0.930_809, 0.147_602],
                [0.004_733, 0.691_367, 0.303_900],
            ],
        ];
        for m in simulations {
            let seen: Vec<[f64; 3]> = PALETTE
                .iter()
                .map(|c| {
                    let v = [c.0, c.1, c.2].map(|x| linear(f64::from(x)));
                    lab([0, 1, 2].map(|i| (0..3).map(|j| m[i][j] * v[j]).sum()))
                })
                .collect();
            for (i, a) in seen.iter().enumerate() {
                for (j, b) in seen.iter().enumerate().skip(i + 1) {
                    let d = (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt();
                    assert!(
                        d >= 11.0,
                        "{} and {}: {d:.1}",
                        PALETTE[i].hex(),
                        PALETTE[j].hex()
                    );
                }
            }
        }
        let first: std::collections::BTreeSet<ColourKey> = (0..PALETTE.len())
            .map(|k| SeriesStyle::of_index_with_marker(k, Marker::Circle).colour)
            .collect();
        assert_eq!(first.len(), 15);
    }

    #[test]
    fn tracker_keeps_keys() {
        let mut tracker = ColourTracker::new();
        let q1 = tracker.key("q1");
        let q2 = tracker.key("q2");
        assert_ne!(q1, q2);
        assert_eq!(tracker.key("q1"), q1);
        assert_eq!(tracker.get("q2"), Some(q2));
        assert_eq!(tracker.get("q3"), None);
    }

    #[test]
    fn diverging_scale_is_symmetric_about_zero() {
        let scale = DivergingScale::covering([-0.2, 0.05, f64::NAN, 0.1]);
        assert_eq!(scale.limit(), 0.2);
        assert_eq!(scale.position(0.0), 0.5);
        assert_eq!(scale.colour(0.0), BLUE_HALF[0]);
        assert_eq!(scale.colour(0.2), BLUE_HALF[3]);
        assert_eq!(scale.colour(-0.2), BLUE_HALF[3].swap_red_blue());
        let mut previous_luminance = relative_luminance(scale.colour(0.0));
        let mut previous_negative = previous_luminance;
        for k in 1..=40 {
            let v = 0.2 * f64::from(k) / 40.0;
            assert!((scale.position(v) + scale.position(-v) - 1.0).abs() < 1e-15);
            let (pos, neg) = (scale.colour(v), scale.colour(-v));
            assert_eq!(neg, pos.swap_red_blue());
            assert!(pos.2 > pos.0, "stable side is blue: {pos:?}");
            assert!(neg.0 > neg.2, "unstable side is orange: {neg:?}");
            let l = relative_luminance(pos);
            assert!(l < previous_luminance, "darker with |v| at {v}");
            assert!(
                relative_luminance(neg) < previous_negative,
                "darker with |v| at -{v}"
            );
            previous_luminance = l;
            previous_negative = relative_luminance(neg);
        }
        // Clamped beyond the limit.
        assert_eq!(scale.colour(5.0), scale.colour(0.2));
        assert_eq!(DivergingScale::covering([]).limit(), 1.0);
    }

    #[test]
    fn unstable_side_reaches_the_least_value() {
        let scale = DivergingScale::covering_unstable(0.7, [0.3, -2.08, 0.5]);
        assert_eq!(scale.limit(), 0.7);
        assert_eq!(scale.unstable_limit(), 2.08);
        // The least value takes the darkest orange; -0.7 is not yet saturated.
        assert_eq!(scale.colour(-2.08), BLUE_HALF[3].swap_red_blue());
        assert_ne!(scale.colour(-0.7), scale.colour(-2.08));
        assert_eq!(scale.position(-2.08), 0.0);
        // Nothing below -0.7: symmetric.
        let symmetric = DivergingScale::covering_unstable(0.7, [0.3, -0.2]);
        assert_eq!(symmetric.unstable_limit(), 0.7);
    }
}
