//! Reduce long polylines to pixel resolution and clip them to the plot window.

/// Append to `out` a copy of `run` reduced to what a plot `columns` pixels wide can show.
///
/// Consecutive points that fall in the same pixel column (x mapped linearly from
/// `[x_min, x_max]`) are replaced by at most four: the first, the lowest, the highest and the
/// last, in their original order. The drawn envelope is then the same as the full run's to
/// within one pixel, and the output holds at most four points per column visited.
pub(crate) fn decimate_run(
    run: &[(f64, f64)],
    x_min: f64,
    x_max: f64,
    columns: usize,
    out: &mut Vec<(f64, f64)>,
) {
    let span = x_max - x_min;
    if columns == 0 || span.is_nan() || span <= 0.0 || run.len() <= 4 {
        out.extend_from_slice(run);
        return;
    }
    let column_of = |x: f64| ((x - x_min) / span * columns as f64).floor() as i64;
    let mut start = 0;
    while start < run.len() {
        let column = column_of(run[start].0);
        let mut end = start + 1;
        while end < run.len() && column_of(run[end].0) == column {
            end += 1;
        }
        let group = &run[start..end];
        if group.len() <= 4 {
            out.extend_from_slice(group);
        } else {
            let (mut low, mut high) = (0, 0);
            for (i, p) in group.iter().enumerate() {
                if p.1 < group[low].1 {
                    low = i;
                }
                if p.1 > group[high].1 {
                    high = i;
                }
            }
            let mut keep = [0, low, high, group.len() - 1];
            keep.sort_unstable();
            let mut previous = usize::MAX;
            for k in keep {
                if k != previous {
                    out.push(group[k]);
                    previous = k;
                }
            }
        }
        start = end;
    }
}

/// The parts of a polyline inside the window `[x0, x1] x [y0, y1]` (Liang-Barsky clipping of
/// each segment); a polyline leaving and re-entering the window gives several parts. A run of
/// a single point inside the window is kept as a one-point part.
pub(crate) fn clip_polyline(
    run: &[(f64, f64)],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: (f64, f64)| p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1;
    let mut parts: Vec<Vec<(f64, f64)>> = Vec::new();
    if run.len() == 1 {
        if inside(run[0]) {
            parts.push(vec![run[0]]);
        }
        return parts;
    }
    let mut current: Vec<(f64, f64)> = Vec::new();
    for w in run.windows(2) {
        let (a, b) = (w[0], w[1]);
        if let Some((ca, cb)) = clip_segment(a, b, (x0, x1), (y0, y1)) {
            if current.last() != Some(&ca) {
                if current.len() > 1 {
                    parts.push(std::mem::take(&mut current));
                }
                current.clear();
                current.push(ca);
            }
            current.push(cb);
        } else {
            if current.len() > 1 {
                parts.push(std::mem::take(&mut current));
            }
            current.clear();
        }
    }
    if current.len() > 1 {
        parts.push(current);
    }
    parts
}

/// Liang-Barsky: the part of segment a-b inside the window, if any.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| {
        if t == 0.0 {
            a
        } else if t == 1.0 {
            b
        } else {
            (a.0 + t * dx, a.1 + t * dy)
        }
    };
    Some((at(t0), at(t1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_the_envelope_of_every_column() {
        let n = 10_000;
        let run: Vec<(f64, f64)> = (0..n)
            .map(|i| {
                let t = i as f64 / (n - 1) as f64;
                (t, (40.0 * t).sin() + 0.3 * (913.0 * t).sin())
            })
            .collect();
        let columns = 500;
        let mut out = Vec::new();
        decimate_run(&run, 0.0, 1.0, columns, &mut out);
        assert!(out.len() <= 4 * (columns + 1), "{} points", out.len());
        assert_eq!(out.first(), run.first());
        assert_eq!(out.last(), run.last());
        let column = |x: f64| ((x * columns as f64).floor() as usize).min(columns);
        let mut full = vec![(f64::INFINITY, f64::NEG_INFINITY); columns + 1];
        let mut kept = full.clone();
        for (table, points) in [(&mut full, &run), (&mut kept, &out)] {
            for &(x, y) in points {
                let c = column(x);
                table[c] = (table[c].0.min(y), table[c].1.max(y));
            }
        }
        assert_eq!(full, kept);
        // Order preserved: x never decreases.
        assert!(out.windows(2).all(|w| w[1].0 >= w[0].0));
    }

    #[test]
    fn short_runs_are_untouched() {
        let run = vec![(0.0, 1.0), (0.5, 2.0), (1.0, 0.0)];
        let mut out = Vec::new();
        decimate_run(&run, 0.0, 1.0, 800, &mut out);
        assert_eq!(out, run);
    }

    #[test]
    fn clipping_splits_at_the_window() {
        // A zig-zag leaving through y = 1 and coming back.
        let run = vec![(0.0, 0.0), (1.0, 2.0), (2.0, 0.0)];
        let parts = clip_polyline(&run, (0.0, 2.0), (0.0, 1.0));
        assert_eq!(
            parts,
            vec![vec![(0.0, 0.0), (0.5, 1.0)], vec![(1.5, 1.0), (2.0, 0.0)]]
        );
        // Entirely inside: unchanged.
        assert_eq!(
            clip_polyline(&run, (0.0, 2.0), (0.0, 2.0)),
            vec![run.clone()]
        );
        // Entirely outside.
        assert!(clip_polyline(&run, (5.0, 6.0), (0.0, 2.0)).is_empty());
        assert_eq!(
            clip_polyline(&[(1.0, 1.0)], (0.0, 2.0), (0.0, 2.0)),
            vec![vec![(1.0, 1.0)]]
        );
    }
}
