//! Mode tracking applied to a sweep's records: one tracking per case over the grid's axes, then
//! one name per tracked branch.
//!
//! The tracker ([`track_grid`]) follows each mode's shape from point to point and gives every
//! branch it finds a provisional key. A branch is then named from its participation summed over
//! all its points ([`ModeReport::participation_groups`]), never point by point: by its leading
//! coordinate group (`wing.q2`, `beta_1reg`, `inflow^1`) when that group dominates, by its two
//! leading groups (`wing.q2+xi_1reg`) when neither does. The inflow harmonics count as one
//! group against the others (a dynamic-wake mode spreads over several), and an inflow branch
//! is named by its leading harmonic. Names are unique within a case, so two modes of one point
//! never carry the same name: of the branches a name would fit, the one it fits best (largest
//! share of that group summed along the branch) keeps it; of the others, in order of fit, each
//! is named by what it is, taking the first of these no branch has: its two leading groups when
//! the second holds at least [`COUPLED_FRACTION`] of the first's share (`xi_1prog+beta_1prog`);
//! `NAME.real` when its every point has a real multiplier (a complex pair split into two real
//! modes); `NAME.short` when it lives on few points (a fragment where the number of modes
//! changes); its two leading groups however weakly coupled; `NAME@1.47/rev`, its mean frequency
//! per rev (three digits if two digits are taken); `NAME.2`, `NAME.3`, ... as a last resort.
//! Round-off branches after the first are `roundoff_2`, `roundoff_3`, ... (in the tracker's
//! order). No name carries `#`.
//!
//! A cyclic pair's group (`beta_1reg`, `beta_1prog`) is summed along a branch by its harmonic,
//! whatever the whirl at each point, and named with the whirl its frequencies say: `reg` when
//! every point of the branch is below 1/rev, `prog` when every point is at or above, the plain
//! harmonic (`beta_1`) when the branch crosses 1/rev. A beam wing's branches named by one
//! motion alone (a group of kind [`GroupKind::BeamMotion`]) are numbered by ascending mean
//! frequency instead (`wing.torsion_1` is the lowest torsion mode). Groups are told apart by
//! their stored kind ([`ParticipationGroup::kind`]), never by their names.
//!
//! Modes at round-off ([`mode_at_roundoff`]: a multiplier at round-off, or damping beyond any
//! physical range) carry no physical information: they do not count toward a branch's name, a
//! branch made of them only is named `roundoff` (`roundoff#2`, ...), and they are flagged for
//! the boundaries and the charts to leave out.

use std::collections::{BTreeMap, BTreeSet};

use serde::{Deserialize, Serialize};

use crate::analysis::modes::{GroupKind, ModeFamily, ParticipationGroup, cyclic_stem, whirl_name};
use crate::stability::tracking::{
    CloseApproach, Disagreement, ModeSample, TrackingError, TrackingOptions, WeakMatch, track_grid,
};
use crate::sweep::input::grid::Grid;
use crate::sweep::running::record::{ModeReport, PointRecord};

/// A mode whose multiplier over one rotor revolution is below `exp(-ROUNDOFF_DECAY_PER_REV)`
/// (its damping times the rotor period at least this) is outside the physical range: at
/// 48 rad/s that is damping above 153 1/s, against a few 1/s for the rotor and wing modes.
/// Such a mode decays by more than a factor 10^8 in one revolution; its damping is poorly
/// resolved and plays no part in stability.
pub const ROUNDOFF_DECAY_PER_REV: f64 = 20.0;

/// A group holding at least this mean share of a branch's participation names it alone.
pub const DOMINANT_SHARE: f64 = 0.5;

/// Below [`DOMINANT_SHARE`], a second group with at least this fraction of the first's share
/// makes the branch a coupled mode named by both (`wing.q2+xi_1reg`).
pub const COUPLED_FRACTION: f64 = 0.5;

/// Name of branches whose every point is at round-off.
pub const ROUNDOFF_NAME: &str = "roundoff";

/// The rotor's revolution frequency in Hz at a point, read from its modes (`frequency_hz /
/// frequency_per_rev` of the first mode with a nonzero frequency); `None` if there is none.
#[must_use]
pub fn revolution_hz(modes: &[ModeReport]) -> Option<f64> {
    modes
        .iter()
        .find(|m| m.frequency_per_rev > 1e-9 && m.frequency_hz.is_finite())
        .map(|m| m.frequency_hz / m.frequency_per_rev)
        .filter(|f| f.is_finite() && *f > 0.0)
}

/// True when `mode` carries no physical information: its Floquet multiplier is at round-off,
/// its damping is not finite, or it decays by more than `exp(-ROUNDOFF_DECAY_PER_REV)` per
/// revolution of a rotor turning at `revolution_hz`.
#[must_use]
pub fn mode_at_roundoff(mode: &ModeReport, revolution_hz: Option<f64>) -> bool {
    mode.multiplier_at_roundoff
        || !mode.damping_per_s.is_finite()
        || revolution_hz.is_some_and(|f| mode.damping_per_s / f >= ROUNDOFF_DECAY_PER_REV)
}

/// One tracked branch of a case: its name, what it is made of, and how well it was tracked.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BranchSummary {
    /// The branch's name (unique in the case), as in `modes.csv` and the boundaries.
    pub name: String,
    /// Points the branch has a mode at.
    pub points: usize,
    /// Of those, points where its mode is at round-off.
    pub roundoff_points: usize,
    /// Every point of the branch is at round-off: not a physical mode. Charts and boundaries
    /// leave such a branch out.
    pub roundoff: bool,
    /// The leading participation groups: mean share over the branch's points that are not at
    /// round-off (at most three, largest first).
    pub components: Vec<(String, f64)>,
    /// Least and largest damping (1/s) over the points not at round-off (`None` for a
    /// round-off branch).
    pub damping_range_per_s: Option<[f64; 2]>,
    /// The lowest MAC of the matches that carried the branch from point to point (`None` on
    /// one point only).
    pub lowest_mac: Option<f64>,
    /// Cross-line checks that matched the branch's mode to another branch's: the number of
    /// places where following another path through the grid would have reassigned it.
    pub reassignments: usize,
    /// Fragments the tracker started separately and joined into this branch (where the number
    /// of modes changes between points; [`crate::stability::tracking::TrackingOptions::join_similarity`]).
    #[serde(default)]
    pub joins: usize,
}

/// What tracking found in one case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseTracking {
    /// Case name.
    pub case: String,
    /// Grid index of the point where labels were seeded.
    pub seed: Option<Vec<usize>>,
    /// The case's branches, by name.
    pub branches: Vec<BranchSummary>,
    /// Neighbouring points across lines whose matched modes belong to different branches.
    pub disagreements: Vec<Disagreement>,
    /// Neighbouring points across lines where two branches come too close to tell apart
    /// (a veering or near-coalescence): the match contradicts the names, but the mode of the
    /// same name scores nearly as well. Not counted as disagreements or reassignments.
    #[serde(default)]
    pub close_approaches: Vec<CloseApproach>,
    /// Weak matches along the tracking tree.
    pub weak_matches: Vec<WeakMatch>,
}

/// Tracked names for a whole sweep.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct TrackedSweep {
    /// By flat point id: the branch name of each mode of the record (in record order).
    pub labels: Vec<Option<Vec<String>>>,
    /// By flat point id: whether each mode of the record is at round-off ([`mode_at_roundoff`]).
    pub roundoff: Vec<Option<Vec<bool>>>,
    /// Per case, what the tracking found.
    pub cases: Vec<CaseTracking>,
}

impl TrackedSweep {
    /// The branch name of mode `mode` of point `id`.
    #[must_use]
    pub fn label(&self, id: usize, mode: usize) -> Option<&str> {
        self.labels.get(id)?.as_ref()?.get(mode).map(String::as_str)
    }

    /// True when mode `mode` of point `id` is at round-off ([`mode_at_roundoff`]): leave it out
    /// of charts and boundaries. False for a mode that is not tracked.
    #[must_use]
    pub fn is_roundoff(&self, id: usize, mode: usize) -> bool {
        self.roundoff
            .get(id)
            .and_then(Option::as_ref)
            .and_then(|r| r.get(mode))
            .copied()
            .unwrap_or(false)
    }
}

/// The participation groups of a mode: [`ModeReport::participation_groups`], or for a record
/// written before they existed, its point-local label with its share and the kind of its
/// family.
fn groups_of(mode: &ModeReport) -> Vec<ParticipationGroup> {
    if mode.participation_groups.is_empty() {
        let kind = match mode.family() {
            ModeFamily::Flap => GroupKind::Flap,
            ModeFamily::Lag => GroupKind::Lag,
            ModeFamily::Pitch => GroupKind::Pitch,
            ModeFamily::Drive => GroupKind::Drive,
            ModeFamily::Wing => GroupKind::Wing,
            ModeFamily::Inflow => GroupKind::Inflow,
        };
        vec![ParticipationGroup {
            name: mode.label.clone(),
            share: mode.label_share,
            kind,
        }]
    } else {
        mode.participation_groups.clone()
    }
}

/// The groups a branch is named by, largest first: `components` with the inflow harmonics
/// (groups of kind [`GroupKind::Inflow`]) gathered into one entry named by the largest of them.
fn naming_groups(components: &[ParticipationGroup]) -> Vec<ParticipationGroup> {
    let mut out: Vec<ParticipationGroup> = Vec::new();
    let mut inflow: Option<ParticipationGroup> = None;
    for group in components {
        if group.kind == GroupKind::Inflow {
            // `components` is sorted, so the first inflow group is the largest.
            match &mut inflow {
                Some(entry) => entry.share += group.share,
                None => inflow = Some(group.clone()),
            }
        } else {
            out.push(group.clone());
        }
    }
    out.extend(inflow);
    out.sort_by(|a, b| b.share.total_cmp(&a.share));
    out
}

/// The name a branch's mean participation `components` (largest first) gives it before
/// disambiguation: the leading group, or the two leading groups joined by `+` when the first
/// holds less than [`DOMINANT_SHARE`] and the second at least [`COUPLED_FRACTION`] of it.
#[must_use]
pub fn branch_base_name(components: &[ParticipationGroup]) -> Option<String> {
    let groups = naming_groups(components);
    let first = groups.first()?;
    match groups.get(1) {
        Some(second)
            if first.share < DOMINANT_SHARE && second.share >= COUPLED_FRACTION * first.share =>
        {
            Some(format!("{}+{}", first.name, second.name))
        }
        _ => Some(first.name.clone()),
    }
}

/// A branch while its case is being named.
struct Branch {
    /// Sum of the participation shares over its physical points, by group name (a cyclic
    /// pair's by its harmonic, [`cyclic_stem`]), with the group's kind and whether it is such
    /// a cyclic pair.
    share_sums: BTreeMap<String, (GroupKind, f64, bool)>,
    /// Lowest and highest frequency per rev over its physical points.
    per_rev_range: Option<[f64; 2]>,
    /// Sum of the frequency per rev over its physical points.
    per_rev_sum: f64,
    /// Physical points whose multiplier is real (frequency 0 or 1/2 per rev).
    real_points: usize,
    points: usize,
    roundoff_points: usize,
    damping: Option<[f64; 2]>,
    damping_sum: f64,
    /// Sum of the frequency (Hz) over its physical points.
    frequency_sum: f64,
}

impl Branch {
    fn physical_points(&self) -> usize {
        self.points - self.roundoff_points
    }

    /// Mean frequency per rev over its physical points.
    fn mean_per_rev(&self) -> f64 {
        self.per_rev_sum / self.physical_points().max(1) as f64
    }

    /// Mean shares, largest first (ties by group name); a cyclic pair named with the whirl
    /// of the branch's frequency range ([`whirl_name`]).
    fn components(&self) -> Vec<ParticipationGroup> {
        let n = self.physical_points().max(1) as f64;
        let [lowest, highest] = self.per_rev_range.unwrap_or([0.0, 0.0]);
        let mut c: Vec<ParticipationGroup> = self
            .share_sums
            .iter()
            .map(|(name, &(kind, s, cyclic))| ParticipationGroup {
                name: if cyclic {
                    whirl_name(name, lowest, highest)
                } else {
                    name.clone()
                },
                share: s / n,
                kind,
            })
            .collect();
        c.sort_by(|a, b| {
            b.share
                .total_cmp(&a.share)
                .then_with(|| a.name.cmp(&b.name))
        });
        c
    }
}

/// Names the branches (tracker keys `keys`, in first-seen order) of one case: returns the name
/// of each key, unique. See the module documentation for the rules.
fn name_branches(keys: &[String], branches: &BTreeMap<String, Branch>) -> BTreeMap<String, String> {
    struct Candidate<'a> {
        key: &'a String,
        base: String,
        /// The two-group name of a single-named branch whose second group holds at least
        /// [`COUPLED_FRACTION`] of the first's share.
        coupled: Option<String>,
        /// The leading group's share summed over the branch's physical points.
        lead_share: f64,
        /// Named by a beam wing's motion group alone ([`GroupKind::BeamMotion`]): a beam has
        /// several modes of each motion, so these are numbered in ascending mean frequency
        /// (`wing.torsion_1`, `wing.torsion_2`, ...), as the reduced beam's coordinates are
        /// (docs/wing.md).
        beam_motion: bool,
        mean_damping: f64,
        order: usize,
        /// The names a runner-up tries after `coupled`, in order (module documentation).
        alternatives: Vec<String>,
    }
    // A branch on fewer points than a quarter of the longest of its case (or on two) is
    // short: a fragment where the number of modes changes.
    let longest = branches
        .values()
        .map(Branch::physical_points)
        .max()
        .unwrap_or(0);
    let mut candidates: Vec<Candidate<'_>> = Vec::new();
    for (order, key) in keys.iter().enumerate() {
        let b = &branches[key];
        if b.physical_points() == 0 {
            candidates.push(Candidate {
                key,
                base: ROUNDOFF_NAME.to_string(),
                coupled: None,
                lead_share: 0.0,
                beam_motion: false,
                mean_damping: f64::INFINITY,
                order,
                alternatives: Vec::new(),
            });
            continue;
        }
        let components = b.components();
        let groups = naming_groups(&components);
        let base = branch_base_name(&components).unwrap_or_else(|| ROUNDOFF_NAME.to_string());
        let alone = groups.first().filter(|g1| base == g1.name);
        let coupled = match (alone, groups.get(1)) {
            (Some(g1), Some(g2)) if g2.share >= COUPLED_FRACTION * g1.share => {
                Some(format!("{}+{}", g1.name, g2.name))
            }
            _ => None,
        };
        let mut alternatives = Vec::new();
        if b.real_points == b.physical_points() {
            alternatives.push(format!("{base}.real"));
        }
        if b.physical_points() <= 2 || 4 * b.physical_points() < longest {
            alternatives.push(format!("{base}.short"));
        }
        if let (Some(g1), Some(g2)) = (alone, groups.get(1)) {
            alternatives.push(format!("{}+{}", g1.name, g2.name));
        }
        let per_rev = b.mean_per_rev();
        alternatives.push(format!("{base}@{per_rev:.2}/rev"));
        alternatives.push(format!("{base}@{per_rev:.3}/rev"));
        candidates.push(Candidate {
            key,
            base,
            coupled,
            alternatives,
            // Summed along the branch: a fragment on a few points does not outweigh a branch
            // across the grid.
            lead_share: groups.first().map_or(0.0, |g| g.share) * b.physical_points() as f64,
            beam_motion: alone.is_some_and(|g1| g1.kind == GroupKind::BeamMotion),
            mean_damping: b.damping_sum / b.physical_points() as f64,
            order,
        });
    }
    // A beam's modes of one motion: numbered by ascending mean frequency (ties: first seen).
    let beam_groups: BTreeSet<String> = candidates
        .iter()
        .filter(|c| c.beam_motion)
        .map(|c| c.base.clone())
        .collect();
    for group in beam_groups {
        let mut members: Vec<(f64, usize)> = candidates
            .iter()
            .enumerate()
            .filter(|(_, c)| c.beam_motion && c.base == group)
            .map(|(k, c)| {
                let b = &branches[c.key];
                (b.frequency_sum / b.physical_points() as f64, k)
            })
            .collect();
        members.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (n, (_, k)) in members.into_iter().enumerate() {
            candidates[k].base = format!("{group}_{}", n + 1);
            candidates[k].coupled = None;
        }
    }
    // Best fit first: largest leading share summed along the branch, then least damped, then
    // first seen.
    candidates.sort_by(|a, b| {
        a.base
            .cmp(&b.base)
            .then(b.lead_share.total_cmp(&a.lead_share))
            .then(a.mean_damping.total_cmp(&b.mean_damping))
            .then(a.order.cmp(&b.order))
    });
    let mut taken: BTreeSet<String> = candidates.iter().map(|c| c.base.clone()).collect();
    let mut names = BTreeMap::new();
    let mut previous: Option<&str> = None;
    let mut runners_up = Vec::new();
    for c in &candidates {
        if previous == Some(c.base.as_str()) {
            runners_up.push(c);
        } else {
            previous = Some(c.base.as_str());
            names.insert(c.key.clone(), c.base.clone());
        }
    }
    // Runners-up in order of fit: a strongly coupled one by its two groups when no branch has
    // that name; then each by the first free name of what it is (module documentation); of
    // `taken.len() + 1` numbered names one is free.
    let mut described = Vec::new();
    for c in runners_up {
        match &c.coupled {
            Some(name) if !taken.contains(name) => {
                taken.insert(name.clone());
                names.insert(c.key.clone(), name.clone());
            }
            _ => described.push(c),
        }
    }
    for c in described {
        let numbered = |k: usize| {
            if c.base == ROUNDOFF_NAME {
                format!("{ROUNDOFF_NAME}_{k}")
            } else {
                format!("{}.{k}", c.base)
            }
        };
        let name = c
            .alternatives
            .iter()
            .find(|n| !taken.contains(*n))
            .cloned()
            .or_else(|| {
                (2..taken.len() + 3)
                    .map(numbered)
                    .find(|n| !taken.contains(n))
            })
            .unwrap_or_default();
        taken.insert(name.clone());
        names.insert(c.key.clone(), name);
    }
    names
}

/// Tracks the modes of `records` (by flat id; `None` or failed points have no modes) over the
/// grid, case by case, along the grid's line axis, and names the branches. The evaluator's
/// `label` of a mode and its share seed the tracker; the names come from the branches'
/// participation ([`BranchSummary`]).
pub fn track_sweep(
    grid: &Grid,
    records: &[Option<PointRecord>],
    options: &TrackingOptions,
) -> Result<TrackedSweep, TrackingError> {
    let per_case = grid.points_per_case();
    let shape = grid.shape();
    let mut out = TrackedSweep {
        labels: vec![None; grid.len()],
        roundoff: vec![None; grid.len()],
        cases: Vec::with_capacity(grid.cases.len()),
    };
    for (case, name) in grid.cases.iter().enumerate() {
        let offset = case * per_case;
        let ok_record = |k: usize| {
            records
                .get(offset + k)
                .and_then(Option::as_ref)
                .filter(|r| r.is_ok())
        };
        let points: Vec<Option<Vec<ModeSample<'_>>>> = (0..per_case)
            .map(|k| {
                Some(
                    ok_record(k)?
                        .modes()
                        .iter()
                        .map(|m| ModeSample {
                            frequency_hz: m.frequency_hz,
                            damping_per_s: m.damping_per_s,
                            shape: &m.shape,
                            candidate_label: Some(m.label.as_str()),
                            // The inflow modes are one class (a branch's largest inflow
                            // state changes along it); every other label its own.
                            join_class: Some(if m.family() == ModeFamily::Inflow {
                                "inflow"
                            } else {
                                m.label.as_str()
                            }),
                            dominance: m.label_share,
                        })
                        .collect(),
                )
            })
            .collect();
        let tracked = track_grid(&shape, grid.line_axis(), &points, options)?;

        // Gather each branch over the case, in first-seen order of the tracker's keys.
        let mut keys: Vec<String> = Vec::new();
        let mut branches: BTreeMap<String, Branch> = BTreeMap::new();
        let mut flags: Vec<Option<Vec<bool>>> = vec![None; per_case];
        for (k, labels) in tracked.labels.iter().enumerate() {
            let (Some(labels), Some(record)) = (labels, ok_record(k)) else {
                continue;
            };
            let rev_hz = revolution_hz(record.modes());
            let mut point_flags = Vec::with_capacity(labels.len());
            for (key, mode) in labels.iter().zip(record.modes()) {
                let roundoff = mode_at_roundoff(mode, rev_hz);
                point_flags.push(roundoff);
                let b = branches.entry(key.clone()).or_insert_with(|| {
                    keys.push(key.clone());
                    Branch {
                        share_sums: BTreeMap::new(),
                        per_rev_range: None,
                        per_rev_sum: 0.0,
                        real_points: 0,
                        points: 0,
                        roundoff_points: 0,
                        damping: None,
                        damping_sum: 0.0,
                        frequency_sum: 0.0,
                    }
                });
                b.points += 1;
                if roundoff {
                    b.roundoff_points += 1;
                    continue;
                }
                for group in groups_of(mode) {
                    let stem = cyclic_stem(&group).map(str::to_owned);
                    let cyclic = stem.is_some();
                    b.share_sums
                        .entry(stem.unwrap_or(group.name))
                        .or_insert((group.kind, 0.0, cyclic))
                        .1 += group.share;
                }
                let f = mode.frequency_per_rev;
                if f.is_finite() {
                    b.per_rev_sum += f;
                    b.per_rev_range = Some(
                        b.per_rev_range
                            .map_or([f, f], |[lo, hi]| [lo.min(f), hi.max(f)]),
                    );
                    // A real multiplier: positive (0/rev) or negative (1/2 rev).
                    if f.abs() < 1e-9 || (f - 0.5).abs() < 1e-9 {
                        b.real_points += 1;
                    }
                }
                let d = mode.damping_per_s;
                b.damping_sum += d;
                b.frequency_sum += mode.frequency_hz;
                b.damping = Some(b.damping.map_or([d, d], |[lo, hi]| [lo.min(d), hi.max(d)]));
            }
            flags[k] = Some(point_flags);
        }
        let names = name_branches(&keys, &branches);
        let rename = |key: &String| names.get(key).cloned().unwrap_or_else(|| key.clone());

        // The checks leave out modes at round-off: their shapes carry no physical
        // information, so a weak or contradicting match of one says nothing about tracking.
        let flat_of = |index: &[usize]| crate::stability::row_major::flat_index(index, &shape);
        let physical = |index: &[usize], key: &str| {
            let k = flat_of(index);
            let position = tracked.labels[k]
                .as_ref()
                .and_then(|l| l.iter().position(|x| x == key));
            match (position, &flags[k]) {
                (Some(m), Some(f)) => !f[m],
                _ => false,
            }
        };
        let disagreements: Vec<Disagreement> = tracked
            .disagreements
            .iter()
            .filter(|d| physical(&d.point_a, &d.label_a) && physical(&d.point_b, &d.label_b))
            .cloned()
            .collect();
        let close_approaches: Vec<CloseApproach> = tracked
            .close_approaches
            .iter()
            .filter(|d| physical(&d.point_a, &d.label_a) && physical(&d.point_b, &d.label_b))
            .map(|d| CloseApproach {
                label_a: rename(&d.label_a),
                label_b: rename(&d.label_b),
                ..d.clone()
            })
            .collect();
        let weak_matches: Vec<WeakMatch> = tracked
            .weak_matches
            .iter()
            .filter(|w| physical(&w.from, &w.label) && physical(&w.to, &w.label))
            .cloned()
            .collect();
        let mut reassignments: BTreeMap<&str, usize> = BTreeMap::new();
        for d in &disagreements {
            for key in [&d.label_a, &d.label_b] {
                *reassignments.entry(key.as_str()).or_default() += 1;
            }
        }

        for (k, labels) in tracked.labels.into_iter().enumerate() {
            out.labels[offset + k] = labels.map(|l| l.iter().map(rename).collect());
        }
        for (k, f) in flags.into_iter().enumerate() {
            out.roundoff[offset + k] = f;
        }
        let mut summaries: Vec<BranchSummary> = keys
            .iter()
            .map(|key| {
                let b = &branches[key];
                let quality = tracked.quality.get(key).copied().unwrap_or_default();
                BranchSummary {
                    name: rename(key),
                    points: b.points,
                    roundoff_points: b.roundoff_points,
                    roundoff: b.physical_points() == 0,
                    components: b
                        .components()
                        .into_iter()
                        .take(3)
                        .map(|g| (g.name, g.share))
                        .collect(),
                    damping_range_per_s: b.damping,
                    lowest_mac: quality.lowest_mac,
                    reassignments: reassignments.get(key.as_str()).copied().unwrap_or(0),
                    joins: quality.joins,
                }
            })
            .collect();
        summaries.sort_by(|a, b| a.name.cmp(&b.name));
        out.cases.push(CaseTracking {
            case: name.clone(),
            seed: tracked.seed,
            branches: summaries,
            disagreements: disagreements
                .into_iter()
                .map(|d| Disagreement {
                    label_a: rename(&d.label_a),
                    label_b: rename(&d.label_b),
                    ..d
                })
                .collect(),
            close_approaches,
            weak_matches: weak_matches
                .into_iter()
                .map(|w| WeakMatch {
                    label: rename(&w.label),
                    ..w
                })
                .collect(),
        });
    }
    Ok(out)
}

/// What the workstation's mode-table row says after the numbers: the share of the group its branch is named
/// by at this point (`beta_0 0.30`), then the point's leading states other than that group.
/// Where the naming group is not among the mode's groups here, `here:` and the point's own
/// label say what the mode is at this point.
#[must_use]
pub fn leading_text(mode: &ModeReport, name: &str) -> String {
    // The leading group of the name: before a `+`, an `@frequency` or a `.real`/`.short`
    // qualifier.
    let naming = name.split(['+', '@']).next().unwrap_or(name);
    let naming = naming
        .strip_suffix(".real")
        .or_else(|| naming.strip_suffix(".short"))
        .unwrap_or(naming);
    let mut parts: Vec<String> = Vec::new();
    match mode.participation_groups.iter().find(|g| g.name == naming) {
        Some(group) => parts.push(format!("{} {:.2}", group.name, group.share)),
        None if mode.label != naming => parts.push(format!("here: {}", mode.label)),
        None => {}
    }
    parts.extend(
        mode.dominant_states
            .iter()
            .filter(|(state, _)| state != naming)
            .take(3)
            .map(|(state, share)| format!("{state} {share:.2}")),
    );
    parts.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Groups of the kinds their names say (the names these tests use follow the format
    /// [`participation_groups`](crate::analysis::modes::participation_groups) writes).
    fn c(list: &[(&str, f64)]) -> Vec<ParticipationGroup> {
        list.iter()
            .map(|(n, s)| ParticipationGroup {
                name: (*n).to_string(),
                share: *s,
                kind: GroupKind::of_legacy_name(n),
            })
            .collect()
    }

    #[test]
    fn dominant_group_names_alone_and_coupled_modes_by_two() {
        assert_eq!(
            branch_base_name(&c(&[("wing.q2", 0.7), ("xi_1reg", 0.2)])).as_deref(),
            Some("wing.q2")
        );
        assert_eq!(
            branch_base_name(&c(&[("wing.q2", 0.45), ("xi_1reg", 0.4), ("wing.p", 0.1)]))
                .as_deref(),
            Some("wing.q2+xi_1reg")
        );
        // Below half, but the second is much smaller: still one name.
        assert_eq!(
            branch_base_name(&c(&[("beta_0", 0.45), ("wing.q1", 0.2), ("xi_0", 0.2)])).as_deref(),
            Some("beta_0")
        );
    }

    #[test]
    fn inflow_harmonics_count_as_one_group() {
        // 0.3 + 0.15 of inflow outweighs the flap's 0.42, and neither dominates: both
        // name it, the inflow by its leading harmonic.
        assert_eq!(
            branch_base_name(&c(&[
                ("beta_1reg", 0.42),
                ("inflow^1", 0.3),
                ("inflow^0", 0.15)
            ]))
            .as_deref(),
            Some("inflow^1+beta_1reg")
        );
        assert_eq!(
            branch_base_name(&c(&[("inflow^2", 0.5), ("inflow^0", 0.3), ("beta_0", 0.2)]))
                .as_deref(),
            Some("inflow^2")
        );
    }

    fn branch(groups: &[(&str, f64)], damping: f64, roundoff: bool) -> Branch {
        Branch {
            share_sums: c(groups)
                .into_iter()
                .map(|g| match cyclic_stem(&g) {
                    Some(stem) => (stem.to_owned(), (g.kind, g.share, true)),
                    None => (g.name, (g.kind, g.share, false)),
                })
                .collect(),
            per_rev_range: Some([0.4, 0.4]),
            per_rev_sum: 0.4,
            real_points: 0,
            points: 1,
            roundoff_points: usize::from(roundoff),
            damping: Some([damping, damping]),
            damping_sum: damping,
            frequency_sum: 1.0,
        }
    }

    #[test]
    fn names_are_unique_and_go_to_the_best_fit() {
        let keys: Vec<String> = ["a", "b", "c", "d", "e", "f"].map(String::from).to_vec();
        let branches = BTreeMap::from([
            (
                "a".to_string(),
                branch(&[("beta_1reg", 0.6), ("inflow^0", 0.4)], 30.0, false),
            ),
            (
                "b".to_string(),
                branch(&[("beta_1reg", 0.95), ("wing.q2", 0.05)], 4.0, false),
            ),
            (
                "c".to_string(),
                branch(&[("beta_1reg", 0.7), ("inflow^0", 0.1)], 60.0, false),
            ),
            ("d".to_string(), branch(&[("wing.q1", 1.0)], 1.0, false)),
            ("e".to_string(), branch(&[], 900.0, true)),
            ("f".to_string(), branch(&[], 800.0, true)),
        ]);
        let names = name_branches(&keys, &branches);
        assert_eq!(names["b"], "beta_1reg");
        // c fits less well than b (share 0.7) and is barely coupled: numbered. a fits least
        // (0.6) and its inflow holds more than half as much: a coupled name.
        // c fits less well than b (share 0.7), is barely coupled and lives on one point: a
        // short branch. a fits least (0.6) and its inflow holds more than half as much: a
        // coupled name.
        assert_eq!(names["c"], "beta_1reg.short");
        assert_eq!(names["a"], "beta_1reg+inflow^0");
        assert_eq!(names["d"], "wing.q1");
        assert_eq!(names["e"], "roundoff");
        assert_eq!(names["f"], "roundoff_2");
        assert!(names.values().all(|n| !n.contains('#')));
        let unique: BTreeSet<&String> = names.values().collect();
        assert_eq!(unique.len(), keys.len());
    }

    #[test]
    fn whirl_words_follow_the_branch_frequency() {
        let at = |range: [f64; 2]| Branch {
            per_rev_range: Some(range),
            per_rev_sum: 0.5 * (range[0] + range[1]),
            ..branch(&[("beta_1reg", 0.9)], 1.0, false)
        };
        let keys: Vec<String> = ["a"].map(String::from).to_vec();
        for (range, name) in [
            ([0.3, 0.8], "beta_1reg"),
            ([1.2, 1.6], "beta_1prog"),
            ([0.8, 1.47], "beta_1"),
        ] {
            let names = name_branches(&keys, &BTreeMap::from([("a".to_string(), at(range))]));
            assert_eq!(names["a"], name, "{range:?}");
        }
    }

    #[test]
    fn runners_up_are_named_by_what_they_are() {
        let long = |groups: &[(&str, f64)], per_rev: f64| Branch {
            points: 10,
            per_rev_range: Some([per_rev, per_rev]),
            per_rev_sum: 10.0 * per_rev,
            share_sums: branch(groups, 1.0, false)
                .share_sums
                .into_iter()
                .map(|(k, (kind, s, cyclic))| (k, (kind, 10.0 * s, cyclic)))
                .collect(),
            ..branch(&[], 1.0, false)
        };
        let keys: Vec<String> = ["a", "b", "c", "d"].map(String::from).to_vec();
        let real = Branch {
            real_points: 10,
            ..long(&[("wing.q1", 0.8), ("beta_0", 0.1)], 0.0)
        };
        let branches = BTreeMap::from([
            (
                "a".to_string(),
                long(&[("wing.q1", 0.9), ("beta_0", 0.1)], 0.2),
            ),
            ("b".to_string(), real),
            (
                "c".to_string(),
                long(&[("wing.q1", 0.7), ("xi_0", 0.1)], 0.3),
            ),
            (
                "d".to_string(),
                long(&[("wing.q1", 0.6), ("xi_0", 0.1)], 0.35),
            ),
        ]);
        let names = name_branches(&keys, &branches);
        assert_eq!(names["a"], "wing.q1");
        assert_eq!(names["b"], "wing.q1.real");
        assert_eq!(names["c"], "wing.q1+xi_0");
        assert_eq!(names["d"], "wing.q1@0.35/rev");
    }

    #[test]
    fn beam_motion_branches_are_numbered_by_frequency() {
        let keys: Vec<String> = ["a", "b", "c"].map(String::from).to_vec();
        let at = |frequency_hz: f64, share: f64| Branch {
            frequency_sum: frequency_hz,
            ..branch(&[("wing.torsion", share)], 1.0, false)
        };
        // b fits best but is the higher mode: the numbers follow the frequency.
        let branches = BTreeMap::from([
            ("a".to_string(), at(9.0, 0.7)),
            ("b".to_string(), at(4.0, 0.99)),
            ("c".to_string(), at(1.6, 0.8)),
        ]);
        let names = name_branches(&keys, &branches);
        assert_eq!(names["c"], "wing.torsion_1");
        assert_eq!(names["b"], "wing.torsion_2");
        assert_eq!(names["a"], "wing.torsion_3");
    }

    #[test]
    fn groups_are_told_apart_by_their_kind_not_their_name() {
        // A modal wing coordinate whose name is a beam motion's (a hub-mode wing may name a
        // mode `torsion`) is a mode already: not numbered.
        let keys: Vec<String> = ["a"].map(String::from).to_vec();
        let modal = Branch {
            share_sums: BTreeMap::from([(
                "wing.torsion".to_string(),
                (GroupKind::Wing, 0.9, false),
            )]),
            ..branch(&[], 1.0, false)
        };
        let names = name_branches(&keys, &BTreeMap::from([("a".to_string(), modal)]));
        assert_eq!(names["a"], "wing.torsion");
        // Inflow harmonics are gathered by kind, whatever they are called.
        let groups = |kind| {
            vec![
                ParticipationGroup {
                    name: "beta_1reg".to_string(),
                    share: 0.42,
                    kind: GroupKind::Flap,
                },
                ParticipationGroup {
                    name: "h1".to_string(),
                    share: 0.3,
                    kind,
                },
                ParticipationGroup {
                    name: "h0".to_string(),
                    share: 0.15,
                    kind,
                },
            ]
        };
        assert_eq!(
            branch_base_name(&groups(GroupKind::Inflow)).as_deref(),
            Some("h1+beta_1reg")
        );
        // As wing coordinates they stay apart: 0.42 leads, 0.3 is coupled to it.
        assert_eq!(
            branch_base_name(&groups(GroupKind::Wing)).as_deref(),
            Some("beta_1reg+h1")
        );
    }
}
