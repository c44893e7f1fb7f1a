//! Level curves of a scalar sampled on a rectilinear grid, by marching squares with linear
//! interpolation along the cell edges.

use super::PlotError;

/// One connected piece of a level curve.
#[derive(Clone, Debug, PartialEq)]
pub struct ContourLine {
    /// Vertices `(x, y)` in grid coordinates; for a closed curve the last equals the first.
    pub points: Vec<(f64, f64)>,
    /// Whether the curve closes on itself (otherwise it ends on the grid boundary or at a
    /// missing value).
    pub closed: bool,
}

/// Marching squares: the curves where the field equals `level`.
///
/// `x` (length `nx`) and `y` (length `ny`) are the strictly increasing node coordinates and
/// `values[iy * nx + ix]` is the field at `(x[ix], y[iy])`; `None` or a non-finite value is a
/// missing node, and no curve enters a cell with a missing corner. A node counts as above the
/// level when `value >= level`. Each crossing lies on a cell edge where the field changes side,
/// at the root of the linear interpolant along that edge, so a field that is linear along the
/// grid lines (any `a x + b y + c x y + d`) gives crossings on the exact level set. Saddle cells
/// (opposite corners on the same side) are resolved by the mean of the four corners. Segments
/// are joined through shared edges into polylines; their order follows the cells in row-major
/// order, so the output is deterministic.
pub fn contour_lines(
    x: &[f64],
    y: &[f64],
    values: &[Option<f64>],
    level: f64,
) -> Result<Vec<ContourLine>, PlotError> {
    check_axis("x", x)?;
    check_axis("y", y)?;
    let (nx, ny) = (x.len(), y.len());
    if values.len() != nx * ny {
        return Err(PlotError::InvalidData(format!(
            "contour grid has {nx} x {ny} nodes but {} values",
            values.len()
        )));
    }
    if !level.is_finite() {
        return Err(PlotError::InvalidData(format!(
            "contour level {level} is not finite"
        )));
    }
    if nx < 2 || ny < 2 {
        return Ok(Vec::new());
    }
    let grid = Grid {
        x,
        y,
        values,
        nx,
        ny,
        level,
    };
    let segments = grid.segments();
    Ok(grid.chain(&segments))
}

fn check_axis(name: &str, axis: &[f64]) -> Result<(), PlotError> {
    if axis.is_empty() {
        return Err(PlotError::InvalidData(format!("{name} axis has no nodes")));
    }
    if let Some(bad) = axis.iter().find(|v| !v.is_finite()) {
        return Err(PlotError::InvalidData(format!(
            "{name} axis node {bad} is not finite"
        )));
    }
    if let Some(i) = axis.windows(2).position(|w| w[1] <= w[0]) {
        return Err(PlotError::InvalidData(format!(
            "{name} axis is not strictly increasing: {} then {}",
            axis[i],
            axis[i + 1]
        )));
    }
    Ok(())
}

struct Grid<'a> {
    x: &'a [f64],
    y: &'a [f64],
    values: &'a [Option<f64>],
    nx: usize,
    ny: usize,
    level: f64,
}

/// Index of a cell edge: horizontal edges first, then vertical ones.
type EdgeId = usize;

impl Grid<'_> {
    fn value(&self, ix: usize, iy: usize) -> Option<f64> {
        self.values[iy * self.nx + ix].filter(|v| v.is_finite())
    }

    fn horizontal_edge(&self, ix: usize, iy: usize) -> EdgeId {
        iy * (self.nx - 1) + ix
    }

    fn vertical_edge(&self, ix: usize, iy: usize) -> EdgeId {
        (self.nx - 1) * self.ny + iy * self.nx + ix
    }

    fn edge_count(&self) -> usize {
        (self.nx - 1) * self.ny + self.nx * (self.ny - 1)
    }

    /// The two nodes an edge joins.
    fn edge_nodes(&self, edge: EdgeId) -> ((usize, usize), (usize, usize)) {
        let horizontal = (self.nx - 1) * self.ny;
        if edge < horizontal {
            let (iy, ix) = (edge / (self.nx - 1), edge % (self.nx - 1));
            ((ix, iy), (ix + 1, iy))
        } else {
            let rest = edge - horizontal;
            let (iy, ix) = (rest / self.nx, rest % self.nx);
            ((ix, iy), (ix, iy + 1))
        }
    }

    /// Where the level crosses an edge, by linear interpolation between its end values.
    fn crossing(&self, edge: EdgeId) -> (f64, f64) {
        let ((ax, ay), (bx, by)) = self.edge_nodes(edge);
        // Both ends exist: only edges of complete cells carry segments.
        let va = self.value(ax, ay).unwrap_or(self.level);
        let vb = self.value(bx, by).unwrap_or(self.level);
        let t = if vb == va {
            0.5
        } else {
            ((self.level - va) / (vb - va)).clamp(0.0, 1.0)
        };
        (
            self.x[ax] + t * (self.x[bx] - self.x[ax]),
            self.y[ay] + t * (self.y[by] - self.y[ay]),
        )
    }

    /// Marching squares over all complete cells: pairs of crossed edges.
    fn segments(&self) -> Vec<(EdgeId, EdgeId)> {
        let mut segments = Vec::new();
        for iy in 0..self.ny - 1 {
            for ix in 0..self.nx - 1 {
                let corners = [
                    self.value(ix, iy),
                    self.value(ix + 1, iy),
                    self.value(ix + 1, iy + 1),
                    self.value(ix, iy + 1),
                ];
                let [Some(v0), Some(v1), Some(v2), Some(v3)] = corners else {
                    continue;
                };
                let above = [v0, v1, v2, v3].map(|v| v >= self.level);
                // Edges in order bottom (0-1), right (1-2), top (2-3), left (3-0).
                let edges = [
                    self.horizontal_edge(ix, iy),
                    self.vertical_edge(ix + 1, iy),
                    self.horizontal_edge(ix, iy + 1),
                    self.vertical_edge(ix, iy),
                ];
                let crossed: Vec<usize> =
                    (0..4).filter(|&k| above[k] != above[(k + 1) % 4]).collect();
                match crossed.as_slice() {
                    [a, b] => segments.push((edges[*a], edges[*b])),
                    [_, _, _, _] => {
                        let centre_above = (v0 + v1 + v2 + v3) / 4.0 >= self.level;
                        if centre_above == above[0] {
                            // Corner 0's side joins through the centre: cut off corners 1, 3.
                            segments.push((edges[0], edges[1]));
                            segments.push((edges[2], edges[3]));
                        } else {
                            // Cut off corners 0 and 2.
                            segments.push((edges[3], edges[0]));
                            segments.push((edges[1], edges[2]));
                        }
                    }
                    _ => {}
                }
            }
        }
        segments
    }

    /// Join segments that share an edge into polylines.
    fn chain(&self, segments: &[(EdgeId, EdgeId)]) -> Vec<ContourLine> {
        const NONE: usize = usize::MAX;
        // Each edge borders at most two cells, so it carries at most two segments.
        let mut at_edge = vec![[NONE, NONE]; self.edge_count()];
        for (s, &(a, b)) in segments.iter().enumerate() {
            for e in [a, b] {
                let slot = &mut at_edge[e];
                if slot[0] == NONE {
                    slot[0] = s;
                } else {
                    slot[1] = s;
                }
            }
        }
        let degree = |e: EdgeId| at_edge[e].iter().filter(|&&s| s != NONE).count();
        let mut visited = vec![false; segments.len()];
        let mut lines = Vec::new();
        let mut walk = |start_seg: usize, start_edge: EdgeId, visited: &mut Vec<bool>| {
            let mut points = vec![self.crossing(start_edge)];
            let (mut seg, mut edge) = (start_seg, start_edge);
            loop {
                visited[seg] = true;
                let (a, b) = segments[seg];
                let next_edge = if a == edge { b } else { a };
                points.push(self.crossing(next_edge));
                let next_seg = at_edge[next_edge]
                    .iter()
                    .copied()
                    .find(|&s| s != NONE && s != seg && !visited[s]);
                edge = next_edge;
                match next_seg {
                    Some(s) => seg = s,
                    None => break,
                }
            }
            let closed = edge == start_edge && points.len() > 2;
            lines.push(ContourLine { points, closed });
        };
        // Open curves first, each from its free end, then the closed loops.
        for s in 0..segments.len() {
            if visited[s] {
                continue;
            }
            let (a, b) = segments[s];
            if degree(a) == 1 {
                walk(s, a, &mut visited);
            } else if degree(b) == 1 {
                walk(s, b, &mut visited);
            }
        }
        for s in 0..segments.len() {
            if !visited[s] {
                walk(s, segments[s].0, &mut visited);
            }
        }
        lines
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect()
    }

    fn sample(x: &[f64], y: &[f64], f: impl Fn(f64, f64) -> f64) -> Vec<Option<f64>> {
        y.iter()
            .flat_map(|&yv| x.iter().map(move |&xv| (xv, yv)))
            .map(|(xv, yv)| Some(f(xv, yv)))
            .collect()
    }

    #[test]
    fn straight_line_is_exact() {
        // 0.3 x + 0.7 y - 0.123 = 0 crosses the square [-1, 1]^2 from edge to edge.
        let x = linspace(-1.0, 1.0, 21);
        let y = linspace(-1.0, 1.0, 17);
        let f = |x: f64, y: f64| 0.3 * x + 0.7 * y - 0.123;
        let lines = contour_lines(&x, &y, &sample(&x, &y, f), 0.0).expect("valid grid");
        assert_eq!(lines.len(), 1);
        let line = &lines[0];
        assert!(!line.closed);
        for &(px, py) in &line.points {
            assert!(f(px, py).abs() < 1e-14, "({px}, {py}) off the line");
        }
        // Ends on the boundary x = -1 and x = 1 (the line's y there is inside [-1, 1]).
        let xs: Vec<f64> = [line.points[0].0, line.points[line.points.len() - 1].0].to_vec();
        assert!(xs.iter().any(|v| (v + 1.0).abs() < 1e-14));
        assert!(xs.iter().any(|v| (v - 1.0).abs() < 1e-14));
        // Strictly monotone along the line: no doubling back.
        let dx: Vec<f64> = line.points.windows(2).map(|w| w[1].0 - w[0].0).collect();
        assert!(dx.iter().all(|d| *d > 0.0) || dx.iter().all(|d| *d < 0.0));
    }

    #[test]
    fn circle_within_interpolation_error() {
        // f = x^2 + y^2 - r^2. Along a grid edge f'' = 2, so the linear interpolant errs by at
        // most h^2/4, and |f| = |rho - r|(rho + r) >= r |rho - r|: vertices lie within
        // h^2/(4 r) of the circle; chords sag by at most (h sqrt 2)^2/(8 r) more.
        let r = 0.73;
        let n = 41;
        let x = linspace(-1.0, 1.0, n);
        let y = linspace(-1.0, 1.0, n);
        let h = 2.0 / (n - 1) as f64;
        let lines = contour_lines(&x, &y, &sample(&x, &y, |x, y| x * x + y * y - r * r), 0.0)
            .expect("valid grid");
        assert_eq!(lines.len(), 1);
        let line = &lines[0];
        assert!(line.closed);
        assert_eq!(line.points.first(), line.points.last());
        let vertex_tol = h * h / (4.0 * r) + 1e-12;
        let mut worst = 0.0_f64;
        for &(px, py) in &line.points {
            worst = worst.max((px.hypot(py) - r).abs());
        }
        assert!(worst <= vertex_tol, "worst {worst} > {vertex_tol}");
        for w in line.points.windows(2) {
            let mid = (w[0].0.midpoint(w[1].0), w[0].1.midpoint(w[1].1));
            let err = (mid.0.hypot(mid.1) - r).abs();
            assert!(
                err <= vertex_tol + h * h / (4.0 * r),
                "chord midpoint {err}"
            );
        }
        // Perimeter of the inscribed polygon approaches 2 pi r from below.
        let perimeter: f64 = line
            .points
            .windows(2)
            .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
            .sum();
        let exact = 2.0 * std::f64::consts::PI * r;
        assert!(
            (perimeter - exact).abs() < 0.01 * exact,
            "perimeter {perimeter}"
        );
    }

    #[test]
    fn hyperbola_branches_and_saddle() {
        // x y = level is exact on grid edges (f is linear along each grid line). The cell
        // around the origin is a saddle; its centre value decides that the two branches of
        // x y = 0.01 stay apart (quadrants I and III).
        let x = linspace(-1.0, 1.0, 6); // nodes at +-0.2: the origin is a cell centre
        let y = x.clone();
        let level = 0.01;
        let lines =
            contour_lines(&x, &y, &sample(&x, &y, |x, y| x * y), level).expect("valid grid");
        assert_eq!(lines.len(), 2);
        for line in &lines {
            assert!(!line.closed);
            let sign = line.points[0].0.signum();
            for &(px, py) in &line.points {
                assert!((px * py - level).abs() < 1e-15);
                assert_eq!(px.signum(), sign, "branch crosses to the other quadrant");
            }
        }
    }

    #[test]
    fn missing_node_breaks_the_curve() {
        let x = linspace(0.0, 10.0, 11);
        let y = linspace(0.0, 4.0, 5);
        // Zero set: y = 2.5, crossing every column between rows 2 and 3.
        let mut values = sample(&x, &y, |_, y| y - 2.5);
        values[2 * 11 + 5] = None; // node (5, 2): cells (4..6) x (1..3) are skipped
        let lines = contour_lines(&x, &y, &values, 0.0).expect("valid grid");
        assert_eq!(lines.len(), 2);
        for line in &lines {
            for &(px, py) in &line.points {
                assert!((py - 2.5).abs() < 1e-15);
                assert!(
                    px <= 4.0 || px >= 6.0,
                    "curve enters a cell with a missing corner"
                );
            }
        }
    }

    #[test]
    fn rejects_bad_grids() {
        let ok = [Some(0.0); 4];
        assert!(contour_lines(&[0.0, 1.0], &[0.0, 1.0], &ok[..3], 0.0).is_err());
        assert!(contour_lines(&[1.0, 0.0], &[0.0, 1.0], &ok, 0.0).is_err());
        assert!(contour_lines(&[0.0, f64::NAN], &[0.0, 1.0], &ok, 0.0).is_err());
        assert!(contour_lines(&[0.0, 1.0], &[0.0, 1.0], &ok, f64::INFINITY).is_err());
        assert!(
            contour_lines(&[0.0], &[0.0, 1.0], &ok[..2], 0.0)
                .expect("one column is valid")
                .is_empty()
        );
    }
}
