//! The chart-data layer shared by the SVG charts ([`super::charts`]) and the terminal
//! workstation (`crate::tui`): which modes are charted, each tracked branch's family, group,
//! name and style (colour and marker), the chart units chosen in `[charts]`, and the series of
//! a branch along a grid line. One branch has one name and one style everywhere it is drawn.

use std::collections::{BTreeMap, BTreeSet};

use serde::Serialize;

use super::tracked::{mode_at_roundoff, revolution_hz};
use crate::analysis::modes::ModeFamily;
use crate::plot::{Marker, SeriesStyle};
use crate::sweep::input::chart_units::{
    AUTO_WINDOW_FACTOR, DampingUnit, FrequencyUnit, FrequencyWindow,
};
use crate::sweep::input::grid::Grid;
use crate::sweep::running::record::{ModeReport, PointRecord};

/// Whether a mode is drawn at all: not when it is at round-off by the tracker's own test
/// ([`mode_at_roundoff`]: multiplier at round-off, damping not finite, or decaying by more than
/// `exp(-20)` per revolution), since such a mode is not a physical mode (its damping is only a
/// lower bound, its frequency noise). `revolution_hz` is the point's
/// ([`revolution_hz`] of its modes). This is the one place the chart filter is applied, and it
/// agrees with the `roundoff` column of `modes.csv` and the boundaries.
#[must_use]
pub fn charted(mode: &ModeReport, revolution_hz: Option<f64>) -> bool {
    !mode_at_roundoff(mode, revolution_hz)
}

/// The legend group of a branch: rotor (flap and lag), wing, inflow.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ModeGroup {
    /// Blade flap and lag modes.
    Rotor,
    /// Wing (and pylon) modes.
    Wing,
    /// Inflow modes.
    Inflow,
}

impl ModeGroup {
    /// The group of a mode family.
    #[must_use]
    pub fn of_family(family: ModeFamily) -> Self {
        match family {
            ModeFamily::Flap | ModeFamily::Lag | ModeFamily::Pitch | ModeFamily::Drive => {
                Self::Rotor
            }
            ModeFamily::Wing => Self::Wing,
            ModeFamily::Inflow => Self::Inflow,
        }
    }

    /// The group's heading in legends: `rotor`, `wing`, `inflow`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Rotor => "rotor",
            Self::Wing => "wing",
            Self::Inflow => "inflow",
        }
    }
}

/// The frequency window of a study resolved against its branches ([`ModeStyles::window`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChartWindow {
    /// The top of the window in its unit, `None` when every branch is drawn.
    pub top: Option<f64>,
    /// The unit of `top`.
    pub unit: FrequencyUnit,
    /// How the top was chosen, in words (`1.5 x the highest rotor branch, xi_1prog at
    /// 2.42/rev`, or `[charts] max_frequency_hz`).
    pub rule: String,
    /// The rotor and wing branches whose every charted frequency lies above the top, by
    /// name: not drawn in the charts, kept in `modes.csv` and `points.jsonl`.
    pub above: Vec<String>,
}

impl ChartWindow {
    /// True when branch `label` is drawn (it is not above the window).
    #[must_use]
    pub fn contains(&self, label: &str) -> bool {
        !self.above.iter().any(|a| a == label)
    }

    /// The top as charts print it: `3.63/rev`, `25 Hz` (`None` without a window).
    #[must_use]
    pub fn top_text(&self) -> Option<String> {
        let top = self.top?;
        let text = short_number(top);
        Some(match self.unit {
            FrequencyUnit::PerRev => format!("{text}/rev"),
            FrequencyUnit::Hz => format!("{text} Hz"),
        })
    }

    /// Legend lines for a chart that leaves branches out: `not drawn: 27 branches` and
    /// `above 3.63/rev (report.html)`; empty when every branch is drawn.
    #[must_use]
    pub fn legend_note(&self) -> Vec<String> {
        match (self.top_text(), self.above.len()) {
            (Some(top), n) if n > 0 => vec![
                format!("not drawn: {n} branch{}", if n == 1 { "" } else { "es" }),
                format!("above {top} (report.html)"),
            ],
            _ => Vec::new(),
        }
    }
}

/// `value` to three significant digits without trailing zeros: `3.48`, `9.5`, `25`.
#[must_use]
pub fn short_number(value: f64) -> String {
    let text = crate::plot::numbers::format_significant(value, 3);
    if text.contains('.') && !text.contains('e') {
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        text
    }
}

/// The frequencies a branch reaches over its charted points.
#[derive(Clone, Copy, Debug, PartialEq)]
struct FrequencySpan {
    lowest_per_rev: f64,
    lowest_hz: f64,
    per_rev_sum: f64,
    points: usize,
}

impl Default for FrequencySpan {
    fn default() -> Self {
        Self {
            lowest_per_rev: f64::INFINITY,
            lowest_hz: f64::INFINITY,
            per_rev_sum: 0.0,
            points: 0,
        }
    }
}

/// What every drawing of a branch shares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BranchInfo {
    /// The family of the branch from the evaluator's classification of its charted points
    /// (inflow if any point is an inflow mode, else the most frequent family): decides the
    /// damping panel and the legend group.
    pub family: ModeFamily,
    /// Colour and marker.
    pub style: SeriesStyle,
    /// Position in the study's order of branches (the style's index).
    pub order: usize,
}

impl BranchInfo {
    /// The branch's colour as sRGB channels (the SVG palette colour, for other renderers).
    #[must_use]
    pub fn rgb(&self) -> (u8, u8, u8) {
        let c = self.style.colour.colour();
        (c.0, c.1, c.2)
    }

    /// The legend group.
    #[must_use]
    pub fn group(&self) -> ModeGroup {
        ModeGroup::of_family(self.family)
    }
}

/// The families in the order branches are sorted by (feathering last, so that the order of
/// the others does not depend on whether a model has it).
const FAMILIES: [ModeFamily; 6] = [
    ModeFamily::Flap,
    ModeFamily::Lag,
    ModeFamily::Wing,
    ModeFamily::Inflow,
    ModeFamily::Pitch,
    ModeFamily::Drive,
];

/// The marker of a mode family in every chart: flap circle, lag square, wing triangle,
/// inflow diamond, blade pitch cross, drive train plus (the colour tells the branches apart, the marker the family, the dash the
/// case).
#[must_use]
pub fn family_marker(family: ModeFamily) -> Marker {
    match family {
        ModeFamily::Flap => Marker::Circle,
        ModeFamily::Lag => Marker::Square,
        ModeFamily::Wing => Marker::Triangle,
        ModeFamily::Inflow => Marker::Diamond,
        ModeFamily::Pitch => Marker::Cross,
        ModeFamily::Drive => Marker::Plus,
    }
}

fn family_index(family: ModeFamily) -> usize {
    FAMILIES.iter().position(|f| *f == family).unwrap_or(0)
}

/// The branches of a study and how each is drawn. Styles are handed out in the order of
/// (group, family, name), so the same set of branches gets the same styles in every chart,
/// in the report and in the workstation, independent of the order points were computed in:
/// in that order each branch takes the first of the fifteen palette colours that no branch
/// sharing a grid line with it (a chart) has taken, and its family's marker
/// ([`family_marker`], [`SeriesStyle::of_index_with_marker`]): branches drawn together differ
/// in colour as long as a line has at most fifteen of them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModeStyles {
    shares: BTreeMap<String, [f64; FAMILIES.len()]>,
    /// For each grid line (an axis and the indices of the others), the branches charted on
    /// it: branches on one line share a chart.
    lines: BTreeMap<(usize, Vec<usize>), std::collections::BTreeSet<String>>,
    spans: BTreeMap<String, FrequencySpan>,
    branches: BTreeMap<String, BranchInfo>,
}

impl ModeStyles {
    /// No branches yet.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// The branches of `records` (by flat id), each mode named by `label_of(id, mode)`.
    #[must_use]
    pub fn of_records(
        records: &[Option<PointRecord>],
        label_of: &dyn Fn(usize, usize) -> Option<String>,
    ) -> Self {
        let mut styles = Self::new();
        for (id, record) in records.iter().enumerate() {
            if let Some(record) = record {
                styles.add_point(id, record, label_of);
            }
        }
        styles.assign();
        styles
    }

    /// Adds a point's charted modes to the branches' participation (call
    /// [`ModeStyles::assign`] afterwards).
    pub fn add_point(
        &mut self,
        id: usize,
        record: &PointRecord,
        label_of: &dyn Fn(usize, usize) -> Option<String>,
    ) {
        let rev_hz = revolution_hz(record.modes());
        for (k, mode) in record.modes().iter().enumerate() {
            if !charted(mode, rev_hz) {
                continue;
            }
            let Some(label) = label_of(id, k) else {
                continue;
            };
            // The evaluator's own classification of the mode at this point (from the
            // participation of every state, inflow states summed), counted per point.
            if mode.frequency_hz.is_finite() && mode.frequency_per_rev.is_finite() {
                let span = self.spans.entry(label.clone()).or_default();
                span.lowest_per_rev = span.lowest_per_rev.min(mode.frequency_per_rev);
                span.lowest_hz = span.lowest_hz.min(mode.frequency_hz);
                span.per_rev_sum += mode.frequency_per_rev;
                span.points += 1;
            }
            for axis in 0..record.index.len() {
                let mut rest = record.index.clone();
                rest.remove(axis);
                self.lines
                    .entry((axis, rest))
                    .or_default()
                    .insert(label.clone());
            }
            let shares = self.shares.entry(label).or_insert([0.0; FAMILIES.len()]);
            shares[family_index(mode.family())] += 1.0;
        }
    }

    /// Decides every branch's family and hands out the styles.
    pub fn assign(&mut self) {
        let mut order: Vec<(ModeGroup, usize, &String, ModeFamily)> = self
            .shares
            .iter()
            .map(|(label, shares)| {
                // A branch that is an inflow mode anywhere is an inflow branch (its damping is
                // of another order); otherwise the family it is classified as most often.
                let inflow = family_index(ModeFamily::Inflow);
                let best = if shares[inflow] > 0.0 {
                    inflow
                } else {
                    (0..FAMILIES.len()).fold(0, |b, k| if shares[k] > shares[b] { k } else { b })
                };
                let family = FAMILIES[best];
                (ModeGroup::of_family(family), best, label, family)
            })
            .collect();
        order.sort_by(|a, b| (a.0, a.1, a.2).cmp(&(b.0, b.1, b.2)));
        // Colours: in this order, each branch takes the first palette colour that no branch
        // already coloured shares a grid line (a chart) with, so branches drawn together differ
        // in colour while each keeps one colour in the whole study.
        // Two branches are neighbours when they share a grid line (a chart); close neighbours
        // when that line has at most as many branches as the palette has colours, so that its
        // chart can and must show each in a colour of its own.
        // Inflow branches are not drawn on the line charts (their damping is of another
        // order): they are neighbours (a colour of their own where one is free, for the mode
        // table) but never close ones, and a line's count of drawn branches leaves them out.
        let palette = crate::plot::PALETTE.len();
        let inflow: BTreeSet<&String> = order
            .iter()
            .filter(|(_, _, _, family)| *family == ModeFamily::Inflow)
            .map(|(_, _, label, _)| *label)
            .collect();
        let mut neighbours: BTreeMap<&String, BTreeSet<&String>> = BTreeMap::new();
        let mut close: BTreeMap<&String, BTreeSet<&String>> = BTreeMap::new();
        for members in self.lines.values() {
            let drawn: Vec<&String> = members.iter().filter(|m| !inflow.contains(m)).collect();
            for a in members {
                for b in members {
                    if a != b {
                        neighbours.entry(a).or_default().insert(b);
                    }
                }
            }
            if drawn.len() <= palette {
                for &a in &drawn {
                    for &b in &drawn {
                        if a != b {
                            close.entry(a).or_default().insert(b);
                        }
                    }
                }
            }
        }
        // The branches are coloured most-constrained first (DSatur: the branch whose coloured
        // close neighbours already hold the most distinct colours, then the one with the most
        // neighbours, then the (group, family, name) order). Each takes the first palette
        // colour no neighbour has; failing that, the first no close neighbour has (a crowded
        // chart repeats a colour, a chart of at most fifteen branches never); failing that, a
        // colour of the second round (a cross marker).
        let mut colour_of: BTreeMap<&String, usize> = BTreeMap::new();
        let family_of: BTreeMap<&String, ModeFamily> = order
            .iter()
            .map(|(_, _, label, family)| (*label, *family))
            .collect();
        let degree = |label: &String| neighbours.get(label).map_or(0, BTreeSet::len);
        let colours_of = |set: Option<&BTreeSet<&String>>, colour_of: &BTreeMap<&String, usize>| {
            set.into_iter()
                .flatten()
                .filter_map(|n| colour_of.get(n).map(|c| c % palette))
                .collect::<BTreeSet<usize>>()
        };
        while colour_of.len() < order.len() {
            let mut best: Option<(usize, usize, usize)> = None;
            for (k, (_, _, label, _)) in order.iter().enumerate() {
                if colour_of.contains_key(label) {
                    continue;
                }
                let saturation = colours_of(close.get(label), &colour_of).len();
                let key = (saturation, degree(label));
                if best.is_none_or(|(s, d, _)| key > (s, d)) {
                    best = Some((key.0, key.1, k));
                }
            }
            let Some((_, _, k)) = best else { break };
            let label = order[k].2;
            let hard = colours_of(close.get(label), &colour_of);
            let soft = colours_of(neighbours.get(label), &colour_of);
            // The styles (colour index, family) of the coloured neighbours: a colour may be
            // shared on a crowded chart, a colour and marker never.
            let family = family_index(order[k].3);
            let styles: BTreeSet<(usize, usize)> = neighbours
                .get(label)
                .into_iter()
                .flatten()
                .filter_map(|n| Some((*colour_of.get(n)?, family_index(*family_of.get(n)?))))
                .collect();
            let colour = (0..palette)
                .find(|c| !hard.contains(c) && !soft.contains(c))
                .or_else(|| {
                    (0..palette).find(|c| !hard.contains(c) && !styles.contains(&(*c, family)))
                })
                .unwrap_or_else(|| {
                    // The second round (cross markers): a colour no neighbour has in it.
                    (palette..=palette + styles.len())
                        .find(|c| !styles.iter().any(|(n, _)| n == c))
                        .unwrap_or(palette)
                });
            colour_of.insert(label, colour);
        }
        self.branches = order
            .iter()
            .enumerate()
            .map(|(k, (_, _, label, family))| {
                let colour = colour_of.get(label).copied().unwrap_or(k);
                (
                    (*label).clone(),
                    BranchInfo {
                        family: *family,
                        style: SeriesStyle::of_index_with_marker(colour, family_marker(*family)),
                        order: k,
                    },
                )
            })
            .collect();
    }

    /// How branch `label` is drawn, if it has charted points.
    #[must_use]
    pub fn get(&self, label: &str) -> Option<&BranchInfo> {
        self.branches.get(label)
    }

    /// Every branch, by name.
    pub fn iter(&self) -> impl Iterator<Item = (&String, &BranchInfo)> {
        self.branches.iter()
    }

    /// The frequency window `window` resolved against these branches: its top and the rotor
    /// and wing branches above it ([`FrequencyWindow`]). Inflow branches are not counted: the
    /// charts leave them out for their own reason.
    #[must_use]
    pub fn window(&self, window: FrequencyWindow) -> ChartWindow {
        let (top, unit, rule) = match window {
            FrequencyWindow::All => (None, FrequencyUnit::PerRev, "every branch".to_owned()),
            FrequencyWindow::PerRev { max } => (
                Some(max),
                FrequencyUnit::PerRev,
                "[charts] max_frequency_per_rev".to_owned(),
            ),
            FrequencyWindow::Hz { max } => (
                Some(max),
                FrequencyUnit::Hz,
                "[charts] max_frequency_hz".to_owned(),
            ),
            FrequencyWindow::Auto => {
                // The rotor branch of highest mean frequency per rev (ties: by name).
                let highest = self
                    .branches
                    .iter()
                    .filter(|(_, info)| info.group() == ModeGroup::Rotor)
                    .filter_map(|(label, _)| {
                        let span = self.spans.get(label)?;
                        (span.points > 0).then(|| (label, span.per_rev_sum / span.points as f64))
                    })
                    .fold(None::<(&String, f64)>, |best, (label, mean)| match best {
                        Some((_, b)) if b >= mean => best,
                        _ => Some((label, mean)),
                    });
                match highest {
                    Some((label, mean)) if mean > 0.0 => (
                        Some(AUTO_WINDOW_FACTOR * mean),
                        FrequencyUnit::PerRev,
                        format!(
                            "automatic: {AUTO_WINDOW_FACTOR} x the highest rotor branch, {label} \
                             at {}/rev",
                            short_number(mean)
                        ),
                    ),
                    _ => (
                        None,
                        FrequencyUnit::PerRev,
                        "automatic: no rotor branch, every branch".to_owned(),
                    ),
                }
            }
        };
        let above = match top {
            None => Vec::new(),
            Some(top) => self
                .branches
                .iter()
                .filter(|(_, info)| info.group() != ModeGroup::Inflow)
                .filter(|(label, _)| {
                    self.spans.get(*label).is_some_and(|span| {
                        let lowest = match unit {
                            FrequencyUnit::PerRev => span.lowest_per_rev,
                            FrequencyUnit::Hz => span.lowest_hz,
                        };
                        lowest > top
                    })
                })
                .map(|(label, _)| label.clone())
                .collect(),
        };
        ChartWindow {
            top,
            unit,
            rule,
            above,
        }
    }

    /// Number of branches.
    #[must_use]
    pub fn len(&self) -> usize {
        self.branches.len()
    }

    /// True when there is no branch.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.branches.is_empty()
    }
}

/// One branch along a grid line: its name, how it is drawn, and its charted mode at each point
/// of the line (`None` where the point failed, is missing, the branch is absent or the mode is
/// at round-off).
#[derive(Clone, Debug, PartialEq)]
pub struct Branch<'a> {
    /// The branch's name.
    pub label: String,
    /// Family and style.
    pub info: BranchInfo,
    /// The mode at each point of the line.
    pub modes: Vec<Option<&'a ModeReport>>,
}

impl Branch<'_> {
    /// `(x, value)` pairs for a chart, `x` from `xs` (the line's coordinates).
    #[must_use]
    pub fn points(
        &self,
        xs: &[f64],
        value: impl Fn(&ModeReport) -> f64,
    ) -> Vec<(f64, Option<f64>)> {
        xs.iter()
            .zip(&self.modes)
            .map(|(&x, m)| (x, m.map(&value).filter(|v| v.is_finite())))
            .collect()
    }
}

/// The flat ids of the points of a grid line of `case`: all indices equal to `line` except
/// along `along` (`None` where the grid has no such point).
#[must_use]
pub fn line_ids(grid: &Grid, case: usize, line: &[usize], along: usize) -> Vec<Option<usize>> {
    let n = grid.axes.get(along).map_or(0, |a| a.values.len());
    (0..n)
        .map(|i| {
            let mut index = line.to_vec();
            index[along] = i;
            grid.id_of(case, &index)
        })
        .collect()
}

/// The branches present along a line (points `ids`), in style order, each with its charted
/// mode per point. Modes are named by `label_of(id, mode)`; branches unknown to `styles` are
/// left out.
#[must_use]
pub fn branches_along<'a>(
    records: &'a [Option<PointRecord>],
    ids: &[Option<usize>],
    styles: &ModeStyles,
    label_of: &dyn Fn(usize, usize) -> Option<String>,
) -> Vec<Branch<'a>> {
    let mut branches: Vec<Branch<'a>> = Vec::new();
    for (position, id) in ids.iter().enumerate() {
        let Some(id) = *id else { continue };
        let Some(record) = records.get(id).and_then(Option::as_ref) else {
            continue;
        };
        let rev_hz = revolution_hz(record.modes());
        for (k, mode) in record.modes().iter().enumerate() {
            if !charted(mode, rev_hz) {
                continue;
            }
            let Some(label) = label_of(id, k) else {
                continue;
            };
            let Some(info) = styles.get(&label) else {
                continue;
            };
            let i = if let Some(i) = branches.iter().position(|b| b.label == label) {
                i
            } else {
                branches.push(Branch {
                    label,
                    info: *info,
                    modes: vec![None; ids.len()],
                });
                branches.len() - 1
            };
            if branches[i].modes[position].is_none() {
                branches[i].modes[position] = Some(mode);
            }
        }
    }
    branches.sort_by_key(|b| b.info.order);
    branches
}

/// The least-damped charted mode of a point, in `unit`, with its index: what the maps show.
#[must_use]
pub fn least_damped(record: &PointRecord, unit: DampingUnit) -> Option<(usize, f64)> {
    let rev_hz = revolution_hz(record.modes());
    record
        .modes()
        .iter()
        .enumerate()
        .filter(|(_, m)| charted(m, rev_hz))
        .map(|(k, m)| (k, unit.value(m)))
        .filter(|(_, d)| d.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// The extent of the bulk of `values` (outliers left out), as the SVG charts scale their axes:
/// for other renderers of the same data.
#[must_use]
pub fn bulk_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    crate::plot::numbers::robust_range(values)
}

/// The extent of a damping axis as the SVG charts scale it
/// ([`crate::plot::numbers::stable_side_range`]: every unstable value on scale, only stable
/// outliers left beyond the top): for other renderers of the same data.
#[must_use]
pub fn damping_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    crate::plot::numbers::stable_side_range(values)
}
