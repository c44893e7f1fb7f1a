//! Mode tracking across a grid: which mode at one point is which mode at its neighbour.
//!
//! Two modes at neighbouring points are compared by the modal assurance criterion (MAC) of their
//! complex shapes, weighted by how close their frequencies are; the modes of the two points are
//! matched one to one by the Hungarian algorithm (maximum total similarity; the two points may
//! have different numbers of modes). Labels are seeded at the grid point where the modes are
//! cleanest (the caller's labels from participation, accepted where that participation is
//! dominant), carried along the grid line through the seed on every other axis (the *spine*),
//! then along every line from the spine. Every other neighbouring pair (across lines) is
//! matched as a check and each pair of matched modes whose labels differ is reported.
//!
//! What "right" means: a label follows a mode's shape from one point to the next. For modes
//! whose frequencies cross without coupling, the shapes do not change, so the labels swap
//! places in frequency order with the physics. For a veering (coupled modes), the shapes rotate
//! continuously into each other along each frequency branch; where the grid resolves that
//! rotation the label stays on its branch and ends with the other mode's shape. Where it does
//! not (coupling so weak that neighbouring points differ by more than 45 degrees of rotation),
//! the label follows the shape across the gap as for a crossing.

use std::collections::{BTreeMap, BTreeSet};

use super::row_major::{flat_index, multi_index};

/// Similarity of modes and the options of the tracker.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackingOptions {
    /// Relative frequency scale: the weight is `exp(-(df/s)^2 / 2)` with
    /// `s = max(frequency_scale_hz, frequency_scale_relative * max(f_a, f_b))`.
    pub frequency_scale_relative: f64,
    /// Absolute floor of the frequency scale in Hz.
    pub frequency_scale_hz: f64,
    /// Participation share at or above which a caller's label is accepted at the seed point
    /// (and for a mode that appears later).
    pub seed_dominance: f64,
    /// Matches with a similarity below this are reported as weak, and a cross-line match
    /// below it is not confident enough to report a disagreement.
    pub weak_similarity: f64,
    /// Two branches that never share a point are joined into one where the end of one and
    /// the start of the other, at neighbouring points or across one point where neither has
    /// a mode, score at least this ([`join_score`]: MAC times the continuity of the
    /// eigenvalue, predicted by extrapolation along the branch).
    pub join_similarity: f64,
    /// A cross-line match that contradicts the labels is a close approach, not a
    /// disagreement, when the mode carrying its own label at the other point scores at least
    /// `1 - close_approach_margin` of the match ([`CloseApproach`]).
    pub close_approach_margin: f64,
}

impl Default for TrackingOptions {
    fn default() -> Self {
        Self {
            frequency_scale_relative: 0.2,
            frequency_scale_hz: 0.05,
            seed_dominance: 0.6,
            weak_similarity: 0.5,
            join_similarity: 0.8,
            close_approach_margin: 0.1,
        }
    }
}

/// One mode at one point, as the tracker sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeSample<'a> {
    /// Frequency in Hz.
    pub frequency_hz: f64,
    /// Damping in 1/s (positive when the mode decays). With the frequency it places the
    /// eigenvalue, so two non-oscillating modes (both at 0 Hz) are told apart by their decay.
    pub damping_per_s: f64,
    /// Complex shape `[re, im]` over a fixed list of states (the same at every point).
    pub shape: &'a [[f64; 2]],
    /// The caller's label from participation, if any.
    pub candidate_label: Option<&'a str>,
    /// The caller's class of the mode: two fragments are joined only when their classes are
    /// equal (`None` only with `None`). The sweep gives a mode's label, or one class for all
    /// inflow modes, whose label (their largest inflow state) moves between states.
    pub join_class: Option<&'a str>,
    /// The participation share behind `candidate_label` (0 to 1).
    pub dominance: f64,
}

/// Errors of the tracker (caller bugs or unusable numbers, never a hang).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrackingError {
    /// The points do not fill the grid shape.
    #[error("tracking grid of shape {shape:?} needs {expected} points, got {got}")]
    GridSize {
        /// Grid shape.
        shape: Vec<usize>,
        /// Product of the shape.
        expected: usize,
        /// Points given.
        got: usize,
    },
    /// The line axis does not exist.
    #[error("line axis {axis} out of range for a grid of {dims} axes")]
    LineAxis {
        /// Axis given.
        axis: usize,
        /// Number of axes.
        dims: usize,
    },
    /// Shapes of different lengths cannot be compared.
    #[error("mode shapes have {found} states at point {point:?}, {expected} elsewhere")]
    ShapeLength {
        /// Grid index of the offending point.
        point: Vec<usize>,
        /// Length found first.
        expected: usize,
        /// Length found here.
        found: usize,
    },
    /// A cost was not a finite number.
    #[error("assignment cost [{row}, {col}] is not finite")]
    NonFiniteCost {
        /// Row.
        row: usize,
        /// Column.
        col: usize,
    },
    /// The assignment did not terminate within its bound (impossible for finite costs).
    #[error("assignment did not terminate within {cap} augmenting steps")]
    NoConvergence {
        /// The bound.
        cap: usize,
    },
}

/// Modal assurance criterion of two complex shapes: `|a^H b|^2 / ((a^H a)(b^H b))`, in [0, 1],
/// invariant to complex scaling of either shape; 0 if either shape is zero.
#[must_use]
pub fn mac(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    let (mut re, mut im, mut aa, mut bb) = (0.0, 0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        // conj(x) * y
        re += x[0] * y[0] + x[1] * y[1];
        im += x[0] * y[1] - x[1] * y[0];
        aa += x[0] * x[0] + x[1] * x[1];
        bb += y[0] * y[0] + y[1] * y[1];
    }
    if aa == 0.0 || bb == 0.0 {
        return 0.0;
    }
    ((re * re + im * im) / (aa * bb)).min(1.0)
}

/// A mode's eigenvalue in Hz: `[-damping / (2 pi), frequency]` (real and imaginary parts of
/// `s / (2 pi)`).
fn eigenvalue_hz(mode: &ModeSample<'_>) -> [f64; 2] {
    [
        -mode.damping_per_s / (2.0 * std::f64::consts::PI),
        mode.frequency_hz,
    ]
}

/// The closeness weight `exp(-(d/s)^2 / 2)` of two eigenvalues (in Hz, [`eigenvalue_hz`])
/// at distance `d`, with `s = max(frequency_scale_hz, frequency_scale_relative * max|s_a|,
/// |s_b|)`.
fn closeness(a: [f64; 2], b: [f64; 2], options: &TrackingOptions) -> f64 {
    let size = a[0].hypot(a[1]).max(b[0].hypot(b[1]));
    let scale = options
        .frequency_scale_hz
        .max(options.frequency_scale_relative * size);
    let d = (a[0] - b[0]).hypot(a[1] - b[1]) / scale;
    (-0.5 * d * d).exp()
}

/// Similarity of two modes: MAC times the eigenvalue-closeness weight `exp(-(d/s)^2/2)`, `d`
/// the distance of the eigenvalues `s / (2 pi)` (frequency and damping, in Hz) and
/// `s = max(frequency_scale_hz, frequency_scale_relative * max(|s_a|, |s_b|))`. For lightly
/// damped modes `d` is the frequency difference.
#[must_use]
pub fn similarity(a: &ModeSample<'_>, b: &ModeSample<'_>, options: &TrackingOptions) -> f64 {
    mac(a.shape, b.shape) * closeness(eigenvalue_hz(a), eigenvalue_hz(b), options)
}

/// How well `end` (a branch's last mode, with `before` its mode one grid step further from
/// `start`, if any) continues into `start` (another branch's first mode, `after` likewise)
/// `steps` grid steps away: MAC of the two shapes times the closeness of the eigenvalues,
/// each side's eigenvalue extrapolated linearly over the gap where its branch has a
/// previous point, the better of the two predictions counting.
#[must_use]
pub fn join_score(
    end: &ModeSample<'_>,
    before: Option<&ModeSample<'_>>,
    start: &ModeSample<'_>,
    after: Option<&ModeSample<'_>>,
    steps: usize,
    options: &TrackingOptions,
) -> f64 {
    let predict = |last: &ModeSample<'_>, previous: Option<&ModeSample<'_>>| {
        let s = eigenvalue_hz(last);
        previous.map_or(s, |p| {
            let q = eigenvalue_hz(p);
            let k = steps as f64;
            [s[0] + k * (s[0] - q[0]), s[1] + k * (s[1] - q[1])]
        })
    };
    let forward = closeness(predict(end, before), eigenvalue_hz(start), options);
    let backward = closeness(predict(start, after), eigenvalue_hz(end), options);
    mac(end.shape, start.shape) * forward.max(backward)
}

/// Minimum-cost one-to-one assignment (Hungarian algorithm with potentials, O(n^2 m)).
///
/// `cost` is row-major `rows x cols`; any shape is allowed. Returns, for each row, its column,
/// or `None` for rows left over when there are more rows than columns.
pub fn hungarian(
    cost: &[f64],
    rows: usize,
    cols: usize,
) -> Result<Vec<Option<usize>>, TrackingError> {
    assert_eq!(cost.len(), rows * cols, "cost matrix size");
    if let Some(k) = cost.iter().position(|c| !c.is_finite()) {
        return Err(TrackingError::NonFiniteCost {
            row: k / cols,
            col: k % cols,
        });
    }
    if rows == 0 || cols == 0 {
        return Ok(vec![None; rows]);
    }
    if rows > cols {
        // Solve the transpose and invert it.
        let mut transposed = vec![0.0; rows * cols];
        for i in 0..rows {
            for j in 0..cols {
                transposed[j * rows + i] = cost[i * cols + j];
            }
        }
        let by_col = hungarian(&transposed, cols, rows)?;
        let mut by_row = vec![None; rows];
        for (j, i) in by_col.iter().enumerate() {
            if let Some(i) = *i {
                by_row[i] = Some(j);
            }
        }
        return Ok(by_row);
    }
    // rows <= cols: 1-based potentials u (rows), v (cols); col_row[j] = row matched to column j.
    let (n, m) = (rows, cols);
    let at = |i: usize, j: usize| cost[(i - 1) * m + (j - 1)];
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; m + 1];
    let mut col_row = vec![0_usize; m + 1];
    let mut way = vec![0_usize; m + 1];
    let mut min_slack = vec![0.0; m + 1];
    let mut used = vec![false; m + 1];
    for i in 1..=n {
        col_row[0] = i;
        let mut j0 = 0;
        min_slack.fill(f64::INFINITY);
        used.fill(false);
        // Each step marks one more column used, so m + 1 steps always suffice.
        let mut steps = 0;
        loop {
            steps += 1;
            if steps > m + 1 {
                return Err(TrackingError::NoConvergence { cap: m + 1 });
            }
            used[j0] = true;
            let i0 = col_row[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=m {
                if !used[j] {
                    let slack = at(i0, j) - u[i0] - v[j];
                    if slack < min_slack[j] {
                        min_slack[j] = slack;
                        way[j] = j0;
                    }
                    if min_slack[j] < delta {
                        delta = min_slack[j];
                        j1 = j;
                    }
                }
            }
            if j1 == 0 {
                return Err(TrackingError::NoConvergence { cap: m + 1 });
            }
            for j in 0..=m {
                if used[j] {
                    u[col_row[j]] += delta;
                    v[j] -= delta;
                } else {
                    min_slack[j] -= delta;
                }
            }
            j0 = j1;
            if col_row[j0] == 0 {
                break;
            }
        }
        // Augment along the alternating path (at most m columns long).
        for _ in 0..=m {
            let j1 = way[j0];
            col_row[j0] = col_row[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut by_row = vec![None; n];
    for j in 1..=m {
        if col_row[j] != 0 {
            by_row[col_row[j] - 1] = Some(j - 1);
        }
    }
    Ok(by_row)
}

/// Matches the modes of point `a` to those of point `b` by maximum total similarity. Returns
/// `(mode in a, mode in b, similarity)` for each matched pair.
pub fn match_modes(
    a: &[ModeSample<'_>],
    b: &[ModeSample<'_>],
    options: &TrackingOptions,
) -> Result<Vec<(usize, usize, f64)>, TrackingError> {
    let mut sim = vec![0.0; a.len() * b.len()];
    for (i, ma) in a.iter().enumerate() {
        for (j, mb) in b.iter().enumerate() {
            sim[i * b.len() + j] = similarity(ma, mb, options);
        }
    }
    let cost: Vec<f64> = sim.iter().map(|s| 1.0 - s).collect();
    let assignment = hungarian(&cost, a.len(), b.len())?;
    Ok(assignment
        .iter()
        .enumerate()
        .filter_map(|(i, j)| j.map(|j| (i, j, sim[i * b.len() + j])))
        .collect())
}

/// Two neighbouring points whose matched modes carry different labels.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Disagreement {
    /// Grid index of the first point.
    pub point_a: Vec<usize>,
    /// Grid index of the second point.
    pub point_b: Vec<usize>,
    /// Label at the first point.
    pub label_a: String,
    /// Label at the second point.
    pub label_b: String,
    /// Similarity of the matched pair.
    pub similarity: f64,
}

/// Two neighbouring points where two modes come so close (a veering or a near-coalescence:
/// near-equal eigenvalues and near-parallel shapes) that the cross-line check cannot tell
/// them apart: the mode of `label_a` at `point_a` matches the mode of `label_b` at `point_b`
/// best, but the mode of its own label there scores within
/// [`TrackingOptions::close_approach_margin`] of it. Following the shapes across such a place
/// is ambiguous, so it is named here rather than reported as a disagreement.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CloseApproach {
    /// Grid index of the first point.
    pub point_a: Vec<usize>,
    /// Grid index of the second point.
    pub point_b: Vec<usize>,
    /// Label at the first point.
    pub label_a: String,
    /// Label of the mode it matched best at the second point.
    pub label_b: String,
    /// Similarity of that match.
    pub similarity: f64,
    /// Similarity to the mode carrying `label_a` at the second point.
    pub own_label_similarity: f64,
}

/// A match along the tracking tree whose similarity is below the weak threshold.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WeakMatch {
    /// Grid index of the point the label came from.
    pub from: Vec<usize>,
    /// Grid index of the point it went to.
    pub to: Vec<usize>,
    /// The label.
    pub label: String,
    /// Its similarity.
    pub similarity: f64,
}

/// How well one label (one tracked branch) was followed.
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct BranchQuality {
    /// The lowest MAC (shape alone, without the frequency weight) of the matches along the
    /// tracking tree that carried the label; `None` for a label on one point only.
    pub lowest_mac: Option<f64>,
    /// Matches along the tracking tree that carried the label.
    pub tree_matches: usize,
    /// Cross-line checks in which the label's mode was matched to a mode with another label:
    /// places where following the grid along another path would have reassigned it.
    pub reassignments: usize,
    /// Branches the tracker started separately and joined into this one (a fragment that
    /// begins where this branch ends, [`TrackingOptions::join_similarity`]).
    #[serde(default)]
    pub joins: usize,
}

/// Labels over the grid and what the checks found.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Tracked {
    /// Per point (flat, row-major over the shape): the label of each of its modes, in the
    /// point's own mode order; `None` where the point has no modes.
    pub labels: Vec<Option<Vec<String>>>,
    /// Grid index of the seed point, if any point had modes.
    pub seed: Option<Vec<usize>>,
    /// Cross-line pairs whose labels disagree.
    pub disagreements: Vec<Disagreement>,
    /// Cross-line pairs whose labels disagree where two modes come too close to tell apart.
    pub close_approaches: Vec<CloseApproach>,
    /// Weak matches along the tracking tree.
    pub weak_matches: Vec<WeakMatch>,
    /// Per label (each label is one tracked branch: a label is never given twice), how well
    /// it was followed.
    pub quality: BTreeMap<String, BranchQuality>,
}

/// The tracking tree's parent of `index`: one step toward the seed along the line axis, or, on
/// the seed's line position, one step toward the seed on the first other axis that differs.
fn parent(index: &[usize], seed: &[usize], line_axis: usize) -> Option<Vec<usize>> {
    let step = |axis: usize| {
        let mut p = index.to_vec();
        if p[axis] > seed[axis] {
            p[axis] -= 1;
        } else {
            p[axis] += 1;
        }
        p
    };
    if index[line_axis] != seed[line_axis] {
        return Some(step(line_axis));
    }
    (0..index.len())
        .find(|&a| a != line_axis && index[a] != seed[a])
        .map(step)
}

/// Joins branches the tree covering started separately: where one branch ends and another
/// starts at a neighbouring point (or two points on, across a point where neither has a
/// mode), the two never share a point, their modes there are of the same caller's class
/// ([`ModeSample::join_class`]), and [`join_score`] is at least [`TrackingOptions::join_similarity`], the
/// later branch takes the earlier one's label. Such fragments appear where the number of modes
/// changes from point to point (a complex pair splitting into two real modes, a mode at
/// round-off appearing): the tree covering starts a new label on each line where a mode has
/// no partner, and the joins gather them. Candidate joins are taken best score first (ties by
/// labels and points), each only if the two branches, with what they were joined to already,
/// still share no point: the result depends on the modes alone, not on an order of
/// evaluation. The label kept is the one on more points (ties: the first in label order).
fn join_fragments(
    shape: &[usize],
    points: &[Option<Vec<ModeSample<'_>>>],
    options: &TrackingOptions,
    tracked: &mut Tracked,
) {
    /// A possible join: its score, the two labels (in order), the two points and the MAC.
    struct Candidate {
        score: f64,
        labels: (String, String),
        points: (usize, usize),
        mac: f64,
    }
    // Where each label is: point -> mode index.
    let mut members: BTreeMap<String, BTreeMap<usize, usize>> = BTreeMap::new();
    for (flat, labels) in tracked.labels.iter().enumerate() {
        for (k, label) in labels.iter().flatten().enumerate() {
            members.entry(label.clone()).or_default().insert(flat, k);
        }
    }
    let sample = |flat: usize, k: usize| points[flat].as_ref().map(|m| &m[k]);
    // One grid step from `index` along `axis` in direction `sign`, if inside the grid.
    let step = |index: &[usize], axis: usize, forward: bool, by: usize| -> Option<usize> {
        let mut next = index.to_vec();
        if forward {
            next[axis] += by;
            if next[axis] >= shape[axis] {
                return None;
            }
        } else {
            next[axis] = next[axis].checked_sub(by)?;
        }
        Some(flat_index(&next, shape))
    };
    let mut candidates: Vec<Candidate> = Vec::new();
    for (flat, labels) in tracked.labels.iter().enumerate() {
        let Some(labels) = labels else { continue };
        let index = multi_index(flat, shape);
        for axis in 0..shape.len() {
            for gap in 1..=2 {
                let Some(other) = step(&index, axis, true, gap) else {
                    continue;
                };
                let Some(other_labels) = &tracked.labels[other] else {
                    continue;
                };
                let middle = (gap == 2).then(|| step(&index, axis, true, 1)).flatten();
                for (i, la) in labels.iter().enumerate() {
                    let here = &members[la];
                    if here.contains_key(&other) {
                        continue;
                    }
                    for (j, lb) in other_labels.iter().enumerate() {
                        if la == lb {
                            continue;
                        }
                        let there = &members[lb];
                        // The end of one and the start of the other: neither has a mode
                        // between them, nor where the other one is.
                        if there.contains_key(&flat)
                            || middle
                                .is_some_and(|m| here.contains_key(&m) || there.contains_key(&m))
                        {
                            continue;
                        }
                        let (Some(a), Some(b)) = (sample(flat, i), sample(other, j)) else {
                            continue;
                        };
                        if a.join_class != b.join_class {
                            continue;
                        }
                        // Each side's previous point along the axis, for the extrapolation.
                        let before = step(&index, axis, false, 1)
                            .and_then(|p| here.get(&p).and_then(|&k| sample(p, k)));
                        let after = step(&multi_index(other, shape), axis, true, 1)
                            .and_then(|p| there.get(&p).and_then(|&k| sample(p, k)));
                        let score = join_score(a, before, b, after, gap, options);
                        if score >= options.join_similarity {
                            let (x, y) = if la < lb { (la, lb) } else { (lb, la) };
                            candidates.push(Candidate {
                                score,
                                labels: (x.clone(), y.clone()),
                                points: (flat, other),
                                mac: mac(a.shape, b.shape),
                            });
                        }
                    }
                }
            }
        }
    }
    if candidates.is_empty() {
        return;
    }
    candidates.sort_by(|a, b| {
        b.score
            .total_cmp(&a.score)
            .then_with(|| a.labels.cmp(&b.labels))
            .then_with(|| a.points.cmp(&b.points))
    });
    // Union of labels: each label's current root, each root's points.
    let mut root: BTreeMap<String, String> =
        members.keys().map(|l| (l.clone(), l.clone())).collect();
    let mut at: BTreeMap<String, BTreeSet<usize>> = members
        .iter()
        .map(|(l, m)| (l.clone(), m.keys().copied().collect()))
        .collect();
    let find = |root: &BTreeMap<String, String>, label: &str| -> String {
        let mut l = label.to_string();
        // Roots are updated for every member on each join, so one step suffices; the loop
        // is bounded by the number of labels.
        for _ in 0..=root.len() {
            let r = &root[&l];
            if *r == l {
                break;
            }
            l = r.clone();
        }
        l
    };
    for c in candidates {
        let (ra, rb) = (find(&root, &c.labels.0), find(&root, &c.labels.1));
        if ra == rb || !at[&ra].is_disjoint(&at[&rb]) {
            continue;
        }
        let (keep, drop) = if (at[&rb].len(), &ra) > (at[&ra].len(), &rb) {
            (rb, ra)
        } else {
            (ra, rb)
        };
        let moved = at.remove(&drop).unwrap_or_default();
        at.entry(keep.clone()).or_default().extend(moved);
        for r in root.values_mut() {
            if *r == drop {
                r.clone_from(&keep);
            }
        }
        let dropped = tracked.quality.remove(&drop).unwrap_or_default();
        let q = tracked.quality.entry(keep).or_default();
        q.tree_matches += dropped.tree_matches + 1;
        q.joins += dropped.joins + 1;
        q.lowest_mac = [q.lowest_mac, dropped.lowest_mac, Some(c.mac)]
            .into_iter()
            .flatten()
            .reduce(f64::min);
    }
    for labels in tracked.labels.iter_mut().flatten() {
        for label in labels.iter_mut() {
            let r = &root[label.as_str()];
            if r != label {
                label.clone_from(r);
            }
        }
    }
    for w in &mut tracked.weak_matches {
        w.label.clone_from(&root[&w.label]);
    }
}

/// Labels the modes over a grid of `shape` (flat row-major `points`, `None` where a point has
/// no modes), covering it line by line along `line_axis` and checking across lines.
pub fn track_grid(
    shape: &[usize],
    line_axis: usize,
    points: &[Option<Vec<ModeSample<'_>>>],
    options: &TrackingOptions,
) -> Result<Tracked, TrackingError> {
    let expected: usize = shape.iter().product();
    if points.len() != expected {
        return Err(TrackingError::GridSize {
            shape: shape.to_vec(),
            expected,
            got: points.len(),
        });
    }
    if line_axis >= shape.len() {
        return Err(TrackingError::LineAxis {
            axis: line_axis,
            dims: shape.len(),
        });
    }
    let mut state_count = None;
    for (flat, modes) in points.iter().enumerate() {
        for mode in modes.iter().flatten() {
            match state_count {
                None => state_count = Some(mode.shape.len()),
                Some(n) if n != mode.shape.len() => {
                    return Err(TrackingError::ShapeLength {
                        point: multi_index(flat, shape),
                        expected: n,
                        found: mode.shape.len(),
                    });
                }
                Some(_) => {}
            }
        }
    }
    let mut tracked = Tracked {
        labels: vec![None; points.len()],
        ..Tracked::default()
    };
    // Seed: the point with the most dominant candidate labels, then the largest dominance sum.
    let clean = |modes: &[ModeSample<'_>]| {
        let dominant: Vec<f64> = modes
            .iter()
            .filter(|m| m.candidate_label.is_some() && m.dominance >= options.seed_dominance)
            .map(|m| m.dominance)
            .collect();
        (dominant.len(), dominant.iter().sum::<f64>())
    };
    let mut seed: Option<(usize, (usize, f64))> = None;
    for (flat, modes) in points.iter().enumerate() {
        if let Some(modes) = modes {
            let score = clean(modes);
            let better = match seed {
                None => true,
                Some((_, best)) => score.0 > best.0 || (score.0 == best.0 && score.1 > best.1),
            };
            if better {
                seed = Some((flat, score));
            }
        }
    }
    let Some((seed_flat, _)) = seed else {
        return Ok(tracked);
    };
    let seed_index = multi_index(seed_flat, shape);
    tracked.seed = Some(seed_index.clone());

    let mut used_labels: BTreeSet<String> = BTreeSet::new();
    let mut generic = 0_usize;
    let mut fresh_label = |mode: &ModeSample<'_>, used: &mut BTreeSet<String>| -> String {
        if let Some(label) = mode.candidate_label
            && mode.dominance >= options.seed_dominance
            && !used.contains(label)
        {
            used.insert(label.to_string());
            return label.to_string();
        }
        // Terminates: at most `used.len()` generic labels can be taken.
        loop {
            generic += 1;
            let label = format!("mode {generic}");
            if used.insert(label.clone()) {
                return label;
            }
        }
    };

    // Seed labels: the most dominant candidates first.
    if let Some(modes) = &points[seed_flat] {
        let mut order: Vec<usize> = (0..modes.len()).collect();
        order.sort_by(|&a, &b| modes[b].dominance.total_cmp(&modes[a].dominance));
        let mut labels = vec![String::new(); modes.len()];
        for k in order {
            labels[k] = fresh_label(&modes[k], &mut used_labels);
        }
        tracked.labels[seed_flat] = Some(labels);
    }

    // Cover the tree in order of distance from the seed (a parent is one step closer).
    let mut order: Vec<usize> = (0..points.len()).collect();
    let distance = |flat: usize| -> usize {
        multi_index(flat, shape)
            .iter()
            .zip(&seed_index)
            .map(|(a, b)| a.abs_diff(*b))
            .sum()
    };
    order.sort_by_key(|&flat| (distance(flat), flat));
    let mut tree_parent: Vec<Option<usize>> = vec![None; points.len()];
    for &flat in &order {
        let index = multi_index(flat, shape);
        let direct = parent(&index, &seed_index, line_axis).map(|p| flat_index(&p, shape));
        tree_parent[flat] = direct;
        if flat == seed_flat {
            continue;
        }
        let Some(modes) = &points[flat] else { continue };
        // The nearest ancestor that has labels (skipping failed points).
        let mut ancestor = direct;
        while let Some(a) = ancestor {
            if tracked.labels[a].is_some() {
                break;
            }
            ancestor = parent(&multi_index(a, shape), &seed_index, line_axis)
                .map(|p| flat_index(&p, shape));
        }
        let mut labels: Vec<Option<String>> = vec![None; modes.len()];
        if let Some(a) = ancestor
            && let (Some(from_modes), Some(from_labels)) = (&points[a], &tracked.labels[a])
        {
            for (i, j, s) in match_modes(from_modes, modes, options)? {
                labels[j] = Some(from_labels[i].clone());
                let shape_mac = mac(from_modes[i].shape, modes[j].shape);
                let q = tracked.quality.entry(from_labels[i].clone()).or_default();
                q.tree_matches += 1;
                q.lowest_mac = Some(q.lowest_mac.map_or(shape_mac, |m| m.min(shape_mac)));
                if s < options.weak_similarity {
                    tracked.weak_matches.push(WeakMatch {
                        from: multi_index(a, shape),
                        to: index.clone(),
                        label: from_labels[i].clone(),
                        similarity: s,
                    });
                }
            }
        }
        let labels = labels
            .into_iter()
            .zip(modes)
            .map(|(l, m)| l.unwrap_or_else(|| fresh_label(m, &mut used_labels)))
            .collect();
        tracked.labels[flat] = Some(labels);
    }

    join_fragments(shape, points, options, &mut tracked);

    for label in tracked.labels.iter().flatten().flatten() {
        tracked.quality.entry(label.clone()).or_default();
    }

    // Check every neighbouring pair that is not a tree edge.
    for flat in 0..points.len() {
        let index = multi_index(flat, shape);
        for axis in 0..shape.len() {
            if index[axis] + 1 >= shape[axis] {
                continue;
            }
            let mut next = index.clone();
            next[axis] += 1;
            let other = flat_index(&next, shape);
            if tree_parent[other] == Some(flat) || tree_parent[flat] == Some(other) {
                continue;
            }
            let (Some(ma), Some(mb)) = (&points[flat], &points[other]) else {
                continue;
            };
            let (Some(la), Some(lb)) = (&tracked.labels[flat], &tracked.labels[other]) else {
                continue;
            };
            for (i, j, s) in match_modes(ma, mb, options)? {
                // A match below the weak threshold identifies nothing: the two modes were
                // only paired because each point's modes must be paired.
                if la[i] != lb[j] && s >= options.weak_similarity {
                    // The mode of the same label at the other point nearly as similar: two
                    // modes too close to tell apart, not a contradiction.
                    let own = lb
                        .iter()
                        .position(|l| *l == la[i])
                        .map(|k| similarity(&ma[i], &mb[k], options));
                    if let Some(own) = own
                        && own >= (1.0 - options.close_approach_margin) * s
                    {
                        tracked.close_approaches.push(CloseApproach {
                            point_a: index.clone(),
                            point_b: next.clone(),
                            label_a: la[i].clone(),
                            label_b: lb[j].clone(),
                            similarity: s,
                            own_label_similarity: own,
                        });
                        continue;
                    }
                    for label in [&la[i], &lb[j]] {
                        tracked
                            .quality
                            .entry(label.clone())
                            .or_default()
                            .reassignments += 1;
                    }
                    tracked.disagreements.push(Disagreement {
                        point_a: index.clone(),
                        point_b: next.clone(),
                        label_a: la[i].clone(),
                        label_b: lb[j].clone(),
                        similarity: s,
                    });
                }
            }
        }
    }
    Ok(tracked)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// Small deterministic generator for test matrices (xorshift64*).
    struct Rng(u64);
    impl Rng {
        fn next_f64(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1_u64 << 53) as f64
        }
    }

    /// Minimum total cost over all injective maps of the smaller side into the larger.
    fn brute_force(cost: &[f64], rows: usize, cols: usize) -> f64 {
        fn go(cost: &[f64], rows: usize, cols: usize, row: usize, used: &mut Vec<bool>) -> f64 {
            if row == rows {
                return 0.0;
            }
            let mut best = f64::INFINITY;
            for j in 0..cols {
                if !used[j] {
                    used[j] = true;
                    best = best.min(cost[row * cols + j] + go(cost, rows, cols, row + 1, used));
                    used[j] = false;
                }
            }
            best
        }
        if rows <= cols {
            go(cost, rows, cols, 0, &mut vec![false; cols])
        } else {
            let mut t = vec![0.0; rows * cols];
            for i in 0..rows {
                for j in 0..cols {
                    t[j * rows + i] = cost[i * cols + j];
                }
            }
            go(&t, cols, rows, 0, &mut vec![false; rows])
        }
    }

    #[test]
    fn hungarian_matches_brute_force_on_random_matrices() {
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        for trial in 0..400 {
            let rows = 1 + trial % 6;
            let cols = 1 + (trial / 6) % 7;
            // Integer-valued costs in half the trials force many ties.
            let cost: Vec<f64> = (0..rows * cols)
                .map(|_| {
                    let x = rng.next_f64() * 10.0 - 3.0;
                    if trial % 2 == 0 { x.round() } else { x }
                })
                .collect();
            let assignment = hungarian(&cost, rows, cols).unwrap();
            let mut seen = vec![false; cols];
            let mut total = 0.0;
            let mut matched = 0;
            for (i, j) in assignment.iter().enumerate() {
                if let Some(j) = *j {
                    assert!(!seen[j], "column {j} assigned twice");
                    seen[j] = true;
                    total += cost[i * cols + j];
                    matched += 1;
                }
            }
            assert_eq!(matched, rows.min(cols));
            let best = brute_force(&cost, rows, cols);
            // Sums of at most 6 terms of size ~10: round-off far below 1e-12.
            assert!(
                (total - best).abs() < 1e-12,
                "{rows}x{cols}: {total} vs {best}"
            );
        }
    }

    #[test]
    fn hungarian_rejects_nan() {
        let err = hungarian(&[0.0, f64::NAN, 1.0, 2.0], 2, 2).unwrap_err();
        assert_eq!(err, TrackingError::NonFiniteCost { row: 0, col: 1 });
    }

    #[test]
    fn mac_is_scale_invariant() {
        let a = [[1.0, 0.5], [0.0, -2.0], [0.3, 0.0]];
        // b = (0.6 - 0.8 i) * a
        let b: Vec<[f64; 2]> = a
            .iter()
            .map(|z| [0.6 * z[0] + 0.8 * z[1], 0.6 * z[1] - 0.8 * z[0]])
            .collect();
        assert!((mac(&a, &b) - 1.0).abs() < 1e-15);
        assert_eq!(
            mac(&[[1.0, 0.0], [0.0, 0.0]], &[[0.0, 0.0], [0.0, 3.0]]),
            0.0
        );
    }
}
