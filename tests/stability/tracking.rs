//! Mode tracking on systems whose answer is known: two (or three) oscillators whose
//! frequencies cross without coupling or veer with it, on 1-D and 2-D grids.
//!
//! The system is `M = I`, `K = [[k1, c], [c, k2]]`; its modes are the eigenpairs of `K`, known in
//! closed form. The evaluator-like order of the modes is ascending frequency (as a solver gives
//! them), and every shape is multiplied by an arbitrary complex factor, so neither the order
//! nor the phase can carry the identity: only the shapes can.
#![allow(
    clippy::unwrap_used,
    clippy::missing_panics_doc,
    clippy::needless_range_loop
)]

use std::f64::consts::PI;

use tiltsweep::stability::tracking::{ModeSample, Tracked, TrackingOptions, mac, track_grid};

/// One mode: frequency in Hz and a complex shape.
#[derive(Clone, Debug)]
struct Mode {
    frequency_hz: f64,
    shape: Vec<[f64; 2]>,
    label: String,
    dominance: f64,
}

/// Rotate a real vector by a complex factor of unit modulus and angle `phase`, scaled by `scale`.
fn complexify(real: &[f64], phase: f64, scale: f64) -> Vec<[f64; 2]> {
    real.iter()
        .map(|x| [scale * x * phase.cos(), scale * x * phase.sin()])
        .collect()
}

fn participation_label(real: &[f64]) -> (String, f64) {
    let total: f64 = real.iter().map(|x| x * x).sum();
    let (k, big) = real
        .iter()
        .enumerate()
        .map(|(k, x)| (k, x * x))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    (format!("x{}", k + 1), big / total)
}

/// Modes of the symmetric 2x2 stiffness [[a, c], [c, b]] (M = I), ascending in frequency.
fn two_modes(a: f64, b: f64, c: f64, point: usize) -> Vec<Mode> {
    let mean = 0.5 * (a + b);
    let radius = (0.25 * (a - b) * (a - b) + c * c).sqrt();
    let theta = 0.5 * (2.0 * c).atan2(a - b);
    let upper = [theta.cos(), theta.sin()];
    let lower = [-theta.sin(), theta.cos()];
    [(mean - radius, lower), (mean + radius, upper)]
        .iter()
        .enumerate()
        .map(|(k, (lambda, v))| {
            let (label, dominance) = participation_label(v);
            Mode {
                frequency_hz: lambda.sqrt() / (2.0 * PI),
                // Arbitrary but reproducible phase and scale per point and mode.
                shape: complexify(v, 0.7 * point as f64 + 2.1 * k as f64, 1.0 + 0.1 * k as f64),
                label,
                dominance,
            }
        })
        .collect()
}

fn samples(modes: &[Mode]) -> Vec<ModeSample<'_>> {
    modes
        .iter()
        .map(|m| ModeSample {
            frequency_hz: m.frequency_hz,
            damping_per_s: 0.0,
            shape: &m.shape,
            candidate_label: Some(&m.label),
            join_class: Some(&m.label),
            dominance: m.dominance,
        })
        .collect()
}

fn track(shape: &[usize], line_axis: usize, grid: &[Vec<Mode>]) -> Tracked {
    let points: Vec<_> = grid.iter().map(|m| Some(samples(m))).collect();
    track_grid(shape, line_axis, &points, &TrackingOptions::default()).unwrap()
}

fn label_of(tracked: &Tracked, point: usize, mode: usize) -> &str {
    &tracked.labels[point].as_ref().unwrap()[mode]
}

fn mode_with_label<'a>(
    tracked: &Tracked,
    grid: &'a [Vec<Mode>],
    point: usize,
    label: &str,
) -> &'a Mode {
    let k = tracked.labels[point]
        .as_ref()
        .unwrap()
        .iter()
        .position(|l| l == label)
        .unwrap_or_else(|| panic!("no {label} at point {point}"));
    &grid[point][k]
}

const E1: [[f64; 2]; 2] = [[1.0, 0.0], [0.0, 0.0]];
const E2: [[f64; 2]; 2] = [[0.0, 0.0], [1.0, 0.0]];

fn s_values(n: usize) -> Vec<f64> {
    (0..n).map(|i| i as f64 / (n - 1) as f64).collect()
}

#[test]
fn uncoupled_crossing_labels_follow_the_shapes() {
    // k1 = 1 + s rises through k2 = 2 - s at s = 0.5 (not a grid point: step 1/19).
    let s = s_values(20);
    let grid: Vec<Vec<Mode>> = s
        .iter()
        .enumerate()
        .map(|(i, &s)| two_modes(1.0 + s, 2.0 - s, 0.0, i))
        .collect();
    let tracked = track(&[s.len()], 0, &grid);
    assert!(tracked.disagreements.is_empty());
    assert!(
        tracked.weak_matches.is_empty(),
        "{:?}",
        tracked.weak_matches
    );
    for (i, &s) in s.iter().enumerate() {
        let x1 = mode_with_label(&tracked, &grid, i, "x1");
        let x2 = mode_with_label(&tracked, &grid, i, "x2");
        // Exact shapes and the closed-form frequencies of the uncoupled oscillators.
        assert!((mac(&x1.shape, &E1) - 1.0).abs() < 1e-12);
        assert!((mac(&x2.shape, &E2) - 1.0).abs() < 1e-12);
        assert!((x1.frequency_hz - (1.0 + s).sqrt() / (2.0 * PI)).abs() < 1e-12);
        assert!((x2.frequency_hz - (2.0 - s).sqrt() / (2.0 * PI)).abs() < 1e-12);
        // And the labels did swap places in frequency order at the crossing.
        let lower = label_of(&tracked, i, 0);
        assert_eq!(lower, if s < 0.5 { "x1" } else { "x2" });
    }
}

#[test]
fn resolved_veering_labels_stay_on_their_branches_and_exchange_shapes() {
    // Coupling c = 0.1: the frequencies veer (gap >= 2c) and the shapes rotate by 90 degrees,
    // at most 1/(2c) = 5 rad per unit s; with step 1/40 that is <= 0.125 rad between points,
    // so the rotation is resolved and each label must stay on its frequency branch.
    let s = s_values(41);
    let grid: Vec<Vec<Mode>> = s
        .iter()
        .enumerate()
        .map(|(i, &s)| two_modes(1.0 + s, 2.0 - s, 0.1, i))
        .collect();
    let tracked = track(&[s.len()], 0, &grid);
    assert!(
        tracked.weak_matches.is_empty(),
        "{:?}",
        tracked.weak_matches
    );
    let lower = label_of(&tracked, 0, 0).to_string();
    let upper = label_of(&tracked, 0, 1).to_string();
    assert_ne!(lower, upper);
    for i in 0..s.len() {
        assert_eq!(
            label_of(&tracked, i, 0),
            lower,
            "lower branch at s = {}",
            s[i]
        );
        assert_eq!(
            label_of(&tracked, i, 1),
            upper,
            "upper branch at s = {}",
            s[i]
        );
    }
    // End to end, the lower branch went from x1-like to x2-like: the modes exchanged shapes.
    let last = s.len() - 1;
    let (first_mode, last_mode) = (&grid[0][0], &grid[last][0]);
    assert!(mac(&first_mode.shape, &E1) > 0.99);
    assert!(mac(&last_mode.shape, &E2) > 0.99);
}

#[test]
fn unresolved_veering_labels_follow_the_shapes_across_the_gap() {
    // c = 0.002: the 90-degree rotation happens within |2s - 1| ~ few c, inside one grid step
    // (1/19), so neighbouring points differ by nearly 90 degrees of rotation; the label follows
    // the shape (as for a crossing), jumping from one frequency branch to the other.
    let s = s_values(20);
    let grid: Vec<Vec<Mode>> = s
        .iter()
        .enumerate()
        .map(|(i, &s)| two_modes(1.0 + s, 2.0 - s, 0.002, i))
        .collect();
    let tracked = track(&[s.len()], 0, &grid);
    for i in 1..s.len() {
        for label in ["x1", "x2"] {
            let before = mode_with_label(&tracked, &grid, i - 1, label);
            let after = mode_with_label(&tracked, &grid, i, label);
            assert!(
                mac(&before.shape, &after.shape) > 0.99,
                "{label} at s = {}",
                s[i]
            );
        }
    }
    assert_eq!(label_of(&tracked, 0, 0), "x1");
    assert_eq!(label_of(&tracked, s.len() - 1, 1), "x1");
}

/// Three uncoupled oscillators on a 2-D grid (s, t): k1 = 1 + s + t/2 crosses k2 = 2.2 - s
/// along the line 2s + t/2 = 1.2 (no grid point on it); k3 = 4 + t never crosses.
#[test]
fn two_dimensional_grid_with_a_crossing_curve() {
    let (ns, nt) = (15, 9);
    let mut grid = Vec::new();
    for i in 0..ns {
        for j in 0..nt {
            let (s, t) = (i as f64 / (ns - 1) as f64, j as f64 / (nt - 1) as f64);
            let k = [1.0 + s + 0.5 * t, 2.2 - s, 4.0 + t];
            let mut modes: Vec<Mode> = (0..3)
                .map(|m| {
                    let mut v = [0.0; 3];
                    v[m] = 1.0;
                    Mode {
                        frequency_hz: k[m].sqrt() / (2.0 * PI),
                        shape: complexify(&v, 1.3 * (i * nt + j) as f64 + m as f64, 1.0),
                        label: format!("x{}", m + 1),
                        dominance: 1.0,
                    }
                })
                .collect();
            modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
            grid.push(modes);
        }
    }
    let tracked = track(&[ns, nt], 0, &grid);
    assert!(
        tracked.disagreements.is_empty(),
        "{:?}",
        tracked.disagreements
    );
    assert!(tracked.weak_matches.is_empty());
    let mut swapped = 0;
    for (p, modes) in grid.iter().enumerate() {
        for (k, mode) in modes.iter().enumerate() {
            assert_eq!(label_of(&tracked, p, k), mode.label, "point {p}");
        }
        swapped += usize::from(modes[0].label == "x2");
    }
    assert!(
        swapped > 0 && swapped < grid.len(),
        "the crossing lies inside the grid"
    );
}

/// A conical intersection: K = [[1 + s, c], [c, 2 - s]] over s x c with c >= 0 has a
/// degeneracy at (s, c) = (0.5, 0). Along c = 0 the labels follow the shapes through the
/// crossing; along well-coupled lines they stay on their branches. No labelling can be
/// consistent around the degeneracy, so the cross-line check must report disagreements, and
/// only beyond it (s > 0.5), where the lines' stories differ.
#[test]
fn disagreements_are_reported_around_a_degeneracy() {
    let s = s_values(20);
    let couplings = [0.0, 0.01, 0.03, 0.1, 0.2, 0.3];
    let mut grid = Vec::new();
    for (i, &s) in s.iter().enumerate() {
        for (j, &c) in couplings.iter().enumerate() {
            grid.push(two_modes(1.0 + s, 2.0 - s, c, i * couplings.len() + j));
        }
    }
    let tracked = track(&[s.len(), couplings.len()], 0, &grid);
    assert_eq!(
        tracked.seed,
        Some(vec![0, 0]),
        "cleanest point: s = 0, c = 0"
    );
    assert!(!tracked.disagreements.is_empty());
    for d in &tracked.disagreements {
        assert!(s[d.point_a[0]] > 0.5 && s[d.point_b[0]] > 0.5, "{d:?}");
    }
    // The uncoupled line crossed; the most coupled line veered.
    let last = (s.len() - 1) * couplings.len();
    assert_eq!(
        label_of(&tracked, last, 1),
        "x1",
        "c = 0: x1 is the upper mode at s = 1"
    );
    let coupled = last + couplings.len() - 1;
    assert_eq!(
        label_of(&tracked, coupled, 0),
        "x1",
        "c = 0.3: x1 stays the lower mode"
    );
}

#[test]
fn failed_points_are_skipped_and_new_modes_get_labels() {
    let s = s_values(6);
    let mut grid: Vec<Vec<Mode>> = s
        .iter()
        .enumerate()
        .map(|(i, &s)| two_modes(1.0 + s, 2.0 - s, 0.0, i))
        .collect();
    // At the last point a third, non-dominant mode appears.
    grid[5].push(Mode {
        frequency_hz: 1.0,
        shape: vec![[0.6, 0.0], [0.8, 0.0]],
        label: "x2".into(),
        dominance: 0.64,
    });
    let mut points: Vec<_> = grid.iter().map(|m| Some(samples(m))).collect();
    points[2] = None;
    let options = TrackingOptions {
        seed_dominance: 0.9,
        ..TrackingOptions::default()
    };
    let tracked = track_grid(&[6], 0, &points, &options).unwrap();
    assert!(tracked.labels[2].is_none());
    for i in [0, 1, 3, 4, 5] {
        assert_eq!(
            mode_with_label(&tracked, &grid, i, "x1").shape,
            grid[i].iter().find(|m| m.label == "x1").unwrap().shape
        );
    }
    assert_eq!(tracked.labels[5].as_ref().unwrap()[2], "mode 1");
}

/// A 3 x 4 grid (lines along axis 0, the seed at the corner (0, 0)) with two modes everywhere
/// and a third, `x3`, only at the far end of lines 0, 2 and 3 (line 1 lacks it), at frequency
/// `2 + 0.01 j` on line `j` unless `far` moves line 3's to 4 Hz. Each line's tree covering
/// meets `x3` without a partner and starts a branch of its own.
fn fragment_grid(far: bool) -> Vec<Vec<Mode>> {
    let e = |k: usize| {
        let mut v = vec![[0.0, 0.0]; 3];
        v[k] = [1.0, 0.0];
        v
    };
    let mut grid = Vec::new();
    for i in 0..3 {
        for j in 0..4 {
            let mut modes = vec![
                Mode {
                    frequency_hz: 1.0 + 0.01 * i as f64,
                    shape: e(0),
                    label: "x1".into(),
                    dominance: 1.0,
                },
                Mode {
                    frequency_hz: 1.5 + 0.01 * j as f64,
                    shape: e(1),
                    label: "x2".into(),
                    dominance: 1.0,
                },
            ];
            if i == 2 && j != 1 {
                modes.push(Mode {
                    frequency_hz: if far && j == 3 {
                        4.0
                    } else {
                        2.0 + 0.01 * j as f64
                    },
                    // Arbitrary phase: only the shape's direction identifies it.
                    shape: complexify(&[0.0, 0.0, 1.0], 0.3 * j as f64, 1.0 + 0.1 * j as f64),
                    label: "x3".into(),
                    // Below the seed dominance: the tracker gives it generic labels.
                    dominance: 0.4,
                });
            }
            grid.push(modes);
        }
    }
    grid
}

/// Labels of mode `x3` at the points that have it, by line.
fn fragment_labels(tracked: &Tracked, grid: &[Vec<Mode>]) -> Vec<String> {
    (0..4)
        .filter(|&j| j != 1)
        .map(|j| {
            let flat = 2 * 4 + j;
            let k = grid[flat].iter().position(|m| m.label == "x3").unwrap();
            label_of(tracked, flat, k).to_string()
        })
        .collect()
}

#[test]
fn fragments_of_one_mode_are_joined_across_lines_and_gaps() {
    let grid = fragment_grid(false);
    let tracked = track(&[3, 4], 0, &grid);
    let labels = fragment_labels(&tracked, &grid);
    // Lines 0 and 2 join across line 1 (which has no x3), lines 2 and 3 as neighbours.
    assert!(labels.iter().all(|l| *l == labels[0]), "{labels:?}");
    assert_eq!(tracked.quality[&labels[0]].joins, 2);
    // The base modes keep their labels everywhere.
    for flat in 0..12 {
        for name in ["x1", "x2"] {
            assert_eq!(mode_with_label(&tracked, &grid, flat, name).label, name);
        }
    }
    assert!(
        tracked.disagreements.is_empty(),
        "{:?}",
        tracked.disagreements
    );
}

#[test]
fn fragments_whose_eigenvalues_jump_are_not_joined() {
    // Line 3's x3 has the same shape but twice the frequency: no continuity, no join.
    let grid = fragment_grid(true);
    let tracked = track(&[3, 4], 0, &grid);
    let labels = fragment_labels(&tracked, &grid);
    assert_eq!(labels[0], labels[1], "{labels:?}");
    assert_ne!(labels[1], labels[2], "{labels:?}");
    assert_eq!(tracked.quality[&labels[0]].joins, 1);
    assert_eq!(tracked.quality[&labels[2]].joins, 0);
}

/// A 2 x 2 grid (lines along axis 0, seed (0, 0)) where the tree carries `x1` to the mode
/// `S` at (1, 1) by its shape, while the cross-line check from (1, 0) matches `x1` there to
/// the other mode `R` (same frequency). With `S` nearly as similar as `R` (MAC 0.61 each,
/// eigenvalues 0.08 Hz apart), the two modes cannot be told apart from (1, 0): a close
/// approach, named as such and not a disagreement. With `S` clearly different (MAC 0.08), the
/// same contradiction is a disagreement.
#[test]
fn a_close_approach_is_named_and_not_a_disagreement() {
    let mode = |frequency_hz: f64, shape: [f64; 3], label: &str, dominance: f64| Mode {
        frequency_hz,
        shape: shape.iter().map(|x| [*x, 0.0]).collect(),
        label: label.to_owned(),
        dominance,
    };
    let grid_with = |s_shape: [f64; 3]| {
        vec![
            // (0, 0), the seed, and (1, 0) below it in flat order [1, 0] = 2.
            vec![
                mode(1.0, [1.0, 0.0, 0.0], "x1", 1.0),
                mode(1.1, [0.0, 1.0, 0.0], "x2", 1.0),
            ],
            // (0, 1)
            vec![
                mode(1.1, [1.0, 0.0, -1.0], "x1", 0.5),
                mode(1.1, [0.0, 1.0, 0.0], "x2", 0.5),
            ],
            // (1, 0)
            vec![
                mode(1.0, [1.0, 0.0, 0.0], "x1", 0.5),
                mode(1.1, [0.0, 1.0, 0.0], "x2", 0.5),
            ],
            // (1, 1): R, then S.
            vec![
                mode(1.0, [1.0, 0.1, 0.8], "x1", 0.5),
                mode(1.08, s_shape, "x1", 0.5),
            ],
        ]
    };
    let close = grid_with([1.0, -0.1, -0.8]);
    let tracked = track(&[2, 2], 0, &close);
    assert_eq!(label_of(&tracked, 3, 1), "x1", "the tree follows S's shape");
    assert!(
        tracked.disagreements.is_empty(),
        "{:?}",
        tracked.disagreements
    );
    assert_eq!(
        tracked.close_approaches.len(),
        1,
        "{:?}",
        tracked.close_approaches
    );
    let c = &tracked.close_approaches[0];
    assert_eq!(
        (c.point_a.as_slice(), c.point_b.as_slice()),
        (&[1, 0][..], &[1, 1][..])
    );
    assert_eq!((c.label_a.as_str(), c.label_b.as_str()), ("x1", "x2"));
    // MAC 1/1.65 each; the own label's eigenvalue 0.08 Hz off on a scale of 0.216 Hz.
    let closeness = (-0.5 * (0.08_f64 / 0.216).powi(2)).exp();
    assert!((c.similarity - 1.0 / 1.65).abs() < 1e-12, "{c:?}");
    assert!(
        (c.own_label_similarity - closeness / 1.65).abs() < 1e-12,
        "{c:?}"
    );
    assert_eq!(tracked.quality["x1"].reassignments, 0);

    let distinct = grid_with([0.3, -0.1, -1.0]);
    let tracked = track(&[2, 2], 0, &distinct);
    assert_eq!(label_of(&tracked, 3, 1), "x1");
    assert!(tracked.close_approaches.is_empty());
    assert_eq!(
        tracked.disagreements.len(),
        1,
        "{:?}",
        tracked.disagreements
    );
    assert_eq!(tracked.disagreements[0].label_a, "x1");
    assert_eq!(tracked.disagreements[0].label_b, "x2");
}
