//! The chart-data layer shared by the SVG charts ([`super::charts`]) and the terminal
//! workstation (`crate::tui`): which modes are charted, each tracked branch's family, group,
//! name and style (colour and marker), the chart units chosen in `[charts]`, and the series of
//! a branch along a grid line. One branch has one name and one style everywhere it is drawn.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::grid::Grid;
use super::record::{ModeReport, PointRecord};
use super::tracked::{mode_at_roundoff, revolution_hz};
use crate::analysis::modes::ModeFamily;
use crate::plot::SeriesStyle;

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
            ModeFamily::Flap | ModeFamily::Lag => Self::Rotor,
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

/// How damping is shown (`[charts] damping`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingUnit {
    /// Damping `-Re(eta)` in 1/s (`"per_s"`, the default).
    #[default]
    PerS,
    /// Damping ratio in percent (`"ratio_percent"`).
    RatioPercent,
}

impl DampingUnit {
    /// The value of a mode in this unit.
    #[must_use]
    pub fn value(self, mode: &ModeReport) -> f64 {
        match self {
            Self::PerS => mode.damping_per_s,
            Self::RatioPercent => 100.0 * mode.damping_ratio,
        }
    }

    /// The unit as axis labels write it: `1/s` or `%`.
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Self::PerS => "1/s",
            Self::RatioPercent => "%",
        }
    }

    /// The axis label: `damping (1/s)` or `damping ratio (%)`.
    #[must_use]
    pub fn axis_label(self) -> &'static str {
        match self {
            Self::PerS => "damping (1/s)",
            Self::RatioPercent => "damping ratio (%)",
        }
    }

    /// The value written in a sweep file.
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Self::PerS => "per_s",
            Self::RatioPercent => "ratio_percent",
        }
    }

    /// The unit a sweep file names, if it is one.
    #[must_use]
    pub fn from_key(key: &str) -> Option<Self> {
        [Self::PerS, Self::RatioPercent]
            .into_iter()
            .find(|u| u.key() == key)
    }
}

/// How frequency is shown (`[charts] frequency`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrequencyUnit {
    /// Hz (`"hz"`, the default).
    #[default]
    Hz,
    /// Per rotor revolution (`"per_rev"`).
    PerRev,
}

impl FrequencyUnit {
    /// The value of a mode in this unit.
    #[must_use]
    pub fn value(self, mode: &ModeReport) -> f64 {
        match self {
            Self::Hz => mode.frequency_hz,
            Self::PerRev => mode.frequency_per_rev,
        }
    }

    /// The unit as axis labels write it: `Hz` or `/rev`.
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Self::Hz => "Hz",
            Self::PerRev => "/rev",
        }
    }

    /// The axis label: `frequency (Hz)` or `frequency (per rev)`.
    #[must_use]
    pub fn axis_label(self) -> &'static str {
        match self {
            Self::Hz => "frequency (Hz)",
            Self::PerRev => "frequency (per rev)",
        }
    }

    /// The value written in a sweep file.
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Self::Hz => "hz",
            Self::PerRev => "per_rev",
        }
    }

    /// The unit a sweep file names, if it is one.
    #[must_use]
    pub fn from_key(key: &str) -> Option<Self> {
        [Self::Hz, Self::PerRev]
            .into_iter()
            .find(|u| u.key() == key)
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

const FAMILIES: [ModeFamily; 4] = [
    ModeFamily::Flap,
    ModeFamily::Lag,
    ModeFamily::Wing,
    ModeFamily::Inflow,
];

fn family_index(family: ModeFamily) -> usize {
    FAMILIES.iter().position(|f| *f == family).unwrap_or(0)
}

/// The branches of a study and how each is drawn. Styles are handed out in the order of
/// (group, family, name), so the same set of branches gets the same styles in every chart,
/// in the report and in the workstation, independent of the order points were computed in.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModeStyles {
    shares: BTreeMap<String, [f64; 4]>,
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
            let shares = self.shares.entry(label).or_insert([0.0; 4]);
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
                    (0..4).fold(0, |b, k| if shares[k] > shares[b] { k } else { b })
                };
                let family = FAMILIES[best];
                (ModeGroup::of_family(family), best, label, family)
            })
            .collect();
        order.sort_by(|a, b| (a.0, a.1, a.2).cmp(&(b.0, b.1, b.2)));
        self.branches = order
            .into_iter()
            .enumerate()
            .map(|(k, (_, _, label, family))| {
                (
                    label.clone(),
                    BranchInfo {
                        family,
                        style: SeriesStyle::of_index(k),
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
