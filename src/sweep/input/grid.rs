//! The grid of a sweep: cases times axes (tilt, speed, parameters), flat point ids, grid lines
//! and the shard partition.
//!
//! A point is identified by its case and its index over all axes; its flat id is case-major,
//! then row-major over the axes (the last axis varies fastest). Lines run along the *line axis*
//! (the longest axis, the first of equal ones): the engine continues the trim along a line, and
//! lines are cut into fixed continuation *segments* (a function of the grid alone) that the engine
//! never splits and shards are dealt whole.

use std::collections::BTreeMap;
use std::fmt;

use serde::{Deserialize, Serialize};

use crate::stability::row_major::{flat_index, multi_index};

/// Most points in a continuation segment: the trim of a segment's first point starts cold
/// (about three times the cost of a warm start), so one cold start in eight points.
pub const SEGMENT_MAX_POINTS: usize = 8;

/// Knots to metres per second (exact by definition of the nautical mile).
pub const METRES_PER_SECOND_PER_KNOT: f64 = 1852.0 / 3600.0;

/// How the speed axis is given.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeedUnit {
    /// Speed ratio V / (Omega R) (not the advance ratio mu = V cos(alpha_p) / (Omega R)).
    SpeedRatio,
    /// Flight speed in m/s.
    MetresPerSecond,
    /// Flight speed in knots.
    Knots,
}

impl SpeedUnit {
    /// The axis name used in files and coordinates.
    #[must_use]
    pub fn axis_name(self) -> &'static str {
        match self {
            Self::SpeedRatio => "speed_ratio",
            Self::MetresPerSecond => "speed_m_s",
            Self::Knots => "speed_knots",
        }
    }

    /// The unit as a reader writes it beside a value: `V/(Omega R)`, `m/s` or `kt`.
    #[must_use]
    pub fn unit_text(self) -> &'static str {
        match self {
            Self::SpeedRatio => "V/(Omega R)",
            Self::MetresPerSecond => "m/s",
            Self::Knots => "kt",
        }
    }
}

/// A flight speed as the sweep gives it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Speed {
    /// Unit of `value`.
    pub unit: SpeedUnit,
    /// The value in that unit.
    pub value: f64,
}

impl Speed {
    /// Flight speed V in m/s for a rotor of speed `rotor_speed_rad_s` and radius `radius_m`.
    #[must_use]
    pub fn to_m_s(self, rotor_speed_rad_s: f64, radius_m: f64) -> f64 {
        match self.unit {
            SpeedUnit::SpeedRatio => self.value * rotor_speed_rad_s * radius_m,
            SpeedUnit::MetresPerSecond => self.value,
            SpeedUnit::Knots => self.value * METRES_PER_SECOND_PER_KNOT,
        }
    }

    /// Speed ratio V / (Omega R) (not the advance ratio mu = V cos(alpha_p) / (Omega R)).for a rotor of speed `rotor_speed_rad_s` and radius `radius_m`.
    #[must_use]
    pub fn speed_ratio(self, rotor_speed_rad_s: f64, radius_m: f64) -> f64 {
        match self.unit {
            SpeedUnit::SpeedRatio => self.value,
            _ => self.to_m_s(rotor_speed_rad_s, radius_m) / (rotor_speed_rad_s * radius_m),
        }
    }
}

/// One axis of the grid: a name and its values in grid order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// `tilt_deg`, the speed axis name, or a parameter's aircraft key path.
    pub name: String,
    /// The values, strictly monotonic.
    pub values: Vec<f64>,
}

/// The full grid: cases times axes. Axis 0 is the pylon tilt in degrees, axis 1 the speed, the
/// rest are aircraft parameters named by key path.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// Case names, in file order.
    pub cases: Vec<String>,
    /// The unit of axis 1.
    pub speed_unit: SpeedUnit,
    /// The axes: tilt, speed, parameters.
    pub axes: Vec<Axis>,
}

/// A flat point id: case-major, then row-major over the axes.
pub type PointId = usize;

/// One point of the grid, as handed to an evaluator.
#[derive(Clone, Debug, PartialEq)]
pub struct GridPoint {
    /// Flat id.
    pub id: PointId,
    /// Case number (index into [`Grid::cases`]).
    pub case: usize,
    /// Case name.
    pub case_name: String,
    /// Index over all axes.
    pub index: Vec<usize>,
    /// Pylon tilt in degrees.
    pub tilt_deg: f64,
    /// Flight speed.
    pub speed: Speed,
    /// Parameter axes: (aircraft key path, value).
    pub parameters: Vec<(String, f64)>,
}

impl GridPoint {
    /// Coordinates by axis name.
    #[must_use]
    pub fn coords(&self) -> BTreeMap<String, f64> {
        let mut coords = BTreeMap::new();
        coords.insert("tilt_deg".to_string(), self.tilt_deg);
        coords.insert(self.speed.unit.axis_name().to_string(), self.speed.value);
        for (key, value) in &self.parameters {
            coords.insert(key.clone(), *value);
        }
        coords
    }
}

/// A shard `k` of `n`: the `k`-th of `n` disjoint, interleaved subsets of the grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, `0 <= index < count`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

/// A shard specification that is not `K/N` with `0 <= K < N`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("--shard {text}: {reason}")]
pub struct ShardError {
    /// What was given.
    pub text: String,
    /// What is wrong.
    pub reason: String,
}

impl Shard {
    /// A validated shard.
    pub fn new(index: usize, count: usize) -> Result<Self, ShardError> {
        if count == 0 || index >= count {
            return Err(ShardError {
                text: format!("{index}/{count}"),
                reason: "must be K/N with 0 <= K < N".into(),
            });
        }
        Ok(Self { index, count })
    }

    /// Parses `K/N`.
    pub fn parse(text: &str) -> Result<Self, ShardError> {
        let err = |reason: &str| ShardError {
            text: text.to_string(),
            reason: reason.to_string(),
        };
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| err("expected K/N, e.g. 0/4"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| err("K must be a non-negative integer"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| err("N must be a positive integer"))?;
        Self::new(k, n).map_err(|e| err(&e.reason))
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Grid {
    /// Number of points per case (product of the axis lengths).
    #[must_use]
    pub fn points_per_case(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// Number of points over all cases.
    #[must_use]
    pub fn len(&self) -> usize {
        self.cases.len() * self.points_per_case()
    }

    /// True when the grid has no point.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The axis lengths.
    #[must_use]
    pub fn shape(&self) -> Vec<usize> {
        self.axes.iter().map(|a| a.values.len()).collect()
    }

    /// Flat id of `(case, index)`, `None` when out of range.
    #[must_use]
    pub fn id_of(&self, case: usize, index: &[usize]) -> Option<PointId> {
        let shape = self.shape();
        if case >= self.cases.len()
            || index.len() != shape.len()
            || index.iter().zip(&shape).any(|(i, n)| i >= n)
        {
            return None;
        }
        Some(case * self.points_per_case() + flat_index(index, &shape))
    }

    /// Flat id of a point named by case name and index.
    #[must_use]
    pub fn id_of_named(&self, case: &str, index: &[usize]) -> Option<PointId> {
        let case = self.cases.iter().position(|c| c == case)?;
        self.id_of(case, index)
    }

    /// `(case, index)` of a flat id (which must be `< len()`).
    #[must_use]
    pub fn case_and_index(&self, id: PointId) -> (usize, Vec<usize>) {
        let per_case = self.points_per_case().max(1);
        (id / per_case, multi_index(id % per_case, &self.shape()))
    }

    /// The point of a flat id (which must be `< len()`).
    #[must_use]
    pub fn point(&self, id: PointId) -> GridPoint {
        let (case, index) = self.case_and_index(id);
        let value = |axis: usize| self.axes[axis].values[index[axis]];
        GridPoint {
            id,
            case,
            case_name: self.cases[case].clone(),
            tilt_deg: value(0),
            speed: Speed {
                unit: self.speed_unit,
                value: value(1),
            },
            parameters: (2..self.axes.len())
                .map(|a| (self.axes[a].name.clone(), value(a)))
                .collect(),
            index,
        }
    }

    /// The axis lines run along: the longest axis, the first of equally long ones.
    #[must_use]
    pub fn line_axis(&self) -> usize {
        let mut best = 0;
        for (a, axis) in self.axes.iter().enumerate() {
            if axis.values.len() > self.axes[best].values.len() {
                best = a;
            }
        }
        best
    }

    /// Length of a line (the line axis's length).
    #[must_use]
    pub fn line_len(&self) -> usize {
        self.axes
            .get(self.line_axis())
            .map_or(0, |a| a.values.len())
    }

    /// Number of lines over all cases.
    #[must_use]
    pub fn line_count(&self) -> usize {
        match self.line_len() {
            0 => 0,
            n => self.len() / n,
        }
    }

    /// `(line, position along it)` of a flat id. Lines are numbered case-major, then row-major
    /// over the other axes, so consecutive lines are neighbours on the last other axis.
    #[must_use]
    pub fn line_of(&self, id: PointId) -> (usize, usize) {
        let (case, index) = self.case_and_index(id);
        let line_axis = self.line_axis();
        let mut across = vec![case];
        across.extend(
            index
                .iter()
                .enumerate()
                .filter(|(a, _)| *a != line_axis)
                .map(|(_, &i)| i),
        );
        (
            flat_index(&across, &self.across_lines_shape()),
            index[line_axis],
        )
    }

    /// The shape lines are numbered over: the cases, then every axis but the line axis.
    fn across_lines_shape(&self) -> Vec<usize> {
        let line_axis = self.line_axis();
        let mut shape = vec![self.cases.len()];
        shape.extend(
            self.axes
                .iter()
                .enumerate()
                .filter(|(a, _)| *a != line_axis)
                .map(|(_, axis)| axis.values.len()),
        );
        shape
    }

    /// Flat id of position `position` on line `line`.
    #[must_use]
    pub fn on_line(&self, line: usize, position: usize) -> PointId {
        let line_axis = self.line_axis();
        let across = multi_index(line, &self.across_lines_shape());
        let mut index = across[1..].to_vec();
        index.insert(line_axis, position);
        across[0] * self.points_per_case() + flat_index(&index, &self.shape())
    }

    /// Neighbours of a point in the same case (one step along each axis), those along the line
    /// axis first.
    #[must_use]
    pub fn neighbours(&self, id: PointId) -> Vec<PointId> {
        let (case, index) = self.case_and_index(id);
        let line_axis = self.line_axis();
        let mut order: Vec<usize> = vec![line_axis];
        order.extend((0..self.axes.len()).filter(|&a| a != line_axis));
        let mut out = Vec::with_capacity(2 * self.axes.len());
        for a in order {
            for step in [-1_i64, 1] {
                let i = index[a] as i64 + step;
                if i >= 0 && (i as usize) < self.axes[a].values.len() {
                    let mut next = index.clone();
                    next[a] = i as usize;
                    if let Some(n) = self.id_of(case, &next) {
                        out.push(n);
                    }
                }
            }
        }
        out
    }

    /// Number of continuation segments each line is cut into: the fewest segments of at most
    /// [`SEGMENT_MAX_POINTS`] points. A function of the grid alone.
    #[must_use]
    pub fn segments_per_line(&self) -> usize {
        self.line_len().div_ceil(SEGMENT_MAX_POINTS).max(1)
    }

    /// `(segment, position in it)` of a flat id. Segments are near-equal runs of a line
    /// (position `x` of a line of `L` points lies in segment `floor(x s / L)` of `s`), numbered
    /// line by line. The engine evaluates a segment in order on one worker, the first point
    /// cold and every later one warm-started from its predecessor, so a point's result depends
    /// only on the grid, never on threads, scheduling, resume or shards.
    #[must_use]
    pub fn segment_of(&self, id: PointId) -> (usize, usize) {
        let (line, position) = self.line_of(id);
        let s = self.segments_per_line();
        let len = self.line_len().max(1);
        let segment = position * s / len;
        // First position of the segment: the smallest x with floor(x s / L) = segment.
        let first = (segment * len).div_ceil(s);
        (line * s + segment, position - first)
    }

    /// The points of segment `segment` in order along the line.
    #[must_use]
    pub fn segment_points(&self, segment: usize) -> Vec<PointId> {
        let s = self.segments_per_line();
        let len = self.line_len();
        let (line, k) = (segment / s, segment % s);
        let first = (k * len).div_ceil(s);
        let end = ((k + 1) * len).div_ceil(s);
        (first..end).map(|x| self.on_line(line, x)).collect()
    }

    /// Number of segments over all cases.
    #[must_use]
    pub fn segment_count(&self) -> usize {
        if self.line_len() == 0 {
            0
        } else {
            self.line_count() * self.segments_per_line()
        }
    }

    /// The shard (of `count`) a point belongs to. Pure in the grid's shape and `count`, so
    /// independent of thread count and machine: whole continuation segments
    /// ([`Grid::segment_of`]) are dealt round-robin, first segments of all lines first, so a shard never splits a segment (a
    /// sharded run reproduces a single run bit for bit) and neighbouring segments, and with
    /// them any expensive region of the grid, spread over all shards. A grid with fewer
    /// segments than shards leaves some shards empty.
    #[must_use]
    pub fn shard_of(&self, id: PointId, count: usize) -> usize {
        if count <= 1 {
            return 0;
        }
        // Dealt round robin in the order (position along the line, line): first the first
        // segment of every line, then the second ones, ..., so that segments of one length go
        // out together and neighbouring lines land on different shards.
        let s = self.segments_per_line();
        let (segment, _) = self.segment_of(id);
        let (line, k) = (segment / s, segment % s);
        (k * self.line_count() + line) % count
    }

    /// The points of a shard in flat order (all points when `shard` is `None`).
    #[must_use]
    pub fn shard_points(&self, shard: Option<Shard>) -> Vec<PointId> {
        match shard {
            None => (0..self.len()).collect(),
            Some(s) => (0..self.len())
                .filter(|&id| self.shard_of(id, s.count) == s.index)
                .collect(),
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn grid(shape: &[usize], cases: usize) -> Grid {
        let names = [
            "tilt_deg",
            "speed_ratio",
            "rotor.rotor_speed_rad_s",
            "wing.k",
        ];
        Grid {
            cases: (0..cases).map(|c| format!("case{c}")).collect(),
            speed_unit: SpeedUnit::SpeedRatio,
            axes: shape
                .iter()
                .enumerate()
                .map(|(a, &n)| Axis {
                    name: names[a].to_string(),
                    values: (0..n).map(|i| i as f64 * 10.0 + a as f64).collect(),
                })
                .collect(),
        }
    }

    #[test]
    fn flat_ids_round_trip() {
        let g = grid(&[4, 3, 2], 2);
        assert_eq!(g.len(), 48);
        for id in 0..g.len() {
            let (case, index) = g.case_and_index(id);
            assert_eq!(g.id_of(case, &index), Some(id));
            let p = g.point(id);
            assert_eq!(p.tilt_deg, index[0] as f64 * 10.0);
            assert_eq!(p.speed.value, index[1] as f64 * 10.0 + 1.0);
            assert_eq!(p.parameters[0].1, index[2] as f64 * 10.0 + 2.0);
        }
        assert_eq!(g.id_of(0, &[4, 0, 0]), None);
        assert_eq!(g.id_of(2, &[0, 0, 0]), None);
    }

    #[test]
    fn lines_cover_the_grid_once() {
        for (shape, cases) in [(vec![19, 13], 2), (vec![3, 7, 2], 1), (vec![1, 1], 3)] {
            let g = grid(&shape, cases);
            let line_axis = g.line_axis();
            assert_eq!(
                g.line_len(),
                *shape.iter().max().unwrap(),
                "line axis {line_axis}"
            );
            let mut seen = vec![0; g.len()];
            for line in 0..g.line_count() {
                for pos in 0..g.line_len() {
                    let id = g.on_line(line, pos);
                    assert_eq!(g.line_of(id), (line, pos));
                    seen[id] += 1;
                    // Along a line only the line axis changes.
                    if pos > 0 {
                        let (c0, i0) = g.case_and_index(g.on_line(line, pos - 1));
                        let (c1, i1) = g.case_and_index(id);
                        assert_eq!(c0, c1);
                        for a in 0..shape.len() {
                            let d = i1[a] as i64 - i0[a] as i64;
                            assert_eq!(d, i64::from(a == line_axis));
                        }
                    }
                }
            }
            assert!(seen.iter().all(|&n| n == 1));
        }
    }

    #[test]
    fn neighbours_differ_by_one_step() {
        let g = grid(&[4, 3, 2], 2);
        for id in 0..g.len() {
            let (c, i) = g.case_and_index(id);
            let expected: usize = i
                .iter()
                .zip(g.shape())
                .map(|(&k, n)| usize::from(k > 0) + usize::from(k + 1 < n))
                .sum();
            let ns = g.neighbours(id);
            assert_eq!(ns.len(), expected);
            for n in ns {
                let (cn, j) = g.case_and_index(n);
                assert_eq!(cn, c);
                let dist: usize = i.iter().zip(&j).map(|(a, b)| a.abs_diff(*b)).sum();
                assert_eq!(dist, 1);
            }
        }
    }

    #[test]
    fn shards_partition_and_balance() {
        for (shape, cases, n) in [
            (vec![19, 13], 1, 4),
            (vec![19, 13], 2, 3),
            (vec![19, 1], 1, 4),
            (vec![5, 2], 1, 7),
            (vec![7, 2], 1, 4),
            (vec![7, 1], 2, 4),
            (vec![3, 3, 3], 2, 1),
        ] {
            let g = grid(&shape, cases);
            let mut owner = vec![usize::MAX; g.len()];
            for k in 0..n {
                for id in g.shard_points(Some(Shard::new(k, n).unwrap())) {
                    assert_eq!(owner[id], usize::MAX, "point {id} in two shards");
                    owner[id] = k;
                }
            }
            assert!(owner.iter().all(|&k| k < n), "every point in a shard");
            // Balance: shard sizes differ by at most one segment.
            let piece = g.line_len().div_ceil(g.segments_per_line());
            let sizes: Vec<usize> = (0..n)
                .map(|k| owner.iter().filter(|&&o| o == k).count())
                .collect();
            let (lo, hi) = (sizes.iter().min().unwrap(), sizes.iter().max().unwrap());
            assert!(hi - lo <= piece, "{shape:?} x{cases} / {n}: {sizes:?}");
        }
    }

    #[test]
    fn segments_partition_lines_into_runs() {
        for (shape, cases) in [
            (vec![19, 13], 2),
            (vec![5, 2], 1),
            (vec![23, 46], 1),
            (vec![8], 1),
            (vec![17], 1),
        ] {
            let g = grid(&shape, cases);
            let mut seen = vec![false; g.len()];
            for seg in 0..g.segment_count() {
                let pts = g.segment_points(seg);
                assert!(
                    !pts.is_empty() && pts.len() <= SEGMENT_MAX_POINTS,
                    "{pts:?}"
                );
                let (line, p0) = g.line_of(pts[0]);
                for (k, &id) in pts.iter().enumerate() {
                    assert_eq!(g.line_of(id), (line, p0 + k));
                    assert_eq!(g.segment_of(id), (seg, k));
                    assert!(!seen[id]);
                    seen[id] = true;
                }
            }
            assert!(seen.iter().all(|&s| s), "{shape:?}");
        }
    }

    #[test]
    fn neighbouring_lines_go_to_different_shards() {
        let g = grid(&[19, 13], 1);
        for line in 1..g.line_count() {
            let a = g.shard_of(g.on_line(line - 1, 0), 4);
            let b = g.shard_of(g.on_line(line, 0), 4);
            assert_ne!(a, b);
        }
    }

    #[test]
    fn shard_text_is_validated() {
        assert_eq!(Shard::parse("2/4").unwrap(), Shard { index: 2, count: 4 });
        for bad in ["4/4", "0/0", "-1/3", "a/3", "3", "1/x"] {
            let err = Shard::parse(bad).unwrap_err();
            assert!(err.to_string().contains(bad), "{err}");
        }
    }

    #[test]
    fn speed_conversions() {
        let mu = Speed {
            unit: SpeedUnit::SpeedRatio,
            value: 0.5,
        };
        assert!((mu.to_m_s(40.0, 3.8) - 76.0).abs() < 1e-12);
        let kt = Speed {
            unit: SpeedUnit::Knots,
            value: 100.0,
        };
        assert!((kt.to_m_s(40.0, 3.8) - 51.444_444_444_444_44).abs() < 1e-9);
        assert!((kt.speed_ratio(40.0, 3.8) - 51.444_444_444_444_44 / 152.0).abs() < 1e-12);
    }
}
