//! The charts of a sweep drawn from synthetic records: one style per branch, round-off modes
//! left out, outliers marked without widening the axes, the summary's refined crossings drawn
//! with their values, paper-like titles and file names at the grid's precision.
#![allow(clippy::unwrap_used, clippy::missing_panics_doc)]

use crate::support::synthetic::mode_report;
use std::collections::{BTreeMap, BTreeSet};

use crate::support;

use tiltsweep::analysis::modes::{GroupKind, ParticipationGroup};
use tiltsweep::plot::SeriesStyle;
use tiltsweep::sweep::input::grid::{Axis, Grid, SpeedUnit};
use tiltsweep::sweep::input::spec::ChartsSpec;
use tiltsweep::sweep::results::boundaries::{Crossing, CrossingDirection};
use tiltsweep::sweep::results::chart_data::{ModeStyles, charted};
use tiltsweep::sweep::results::charts::{ChartInputs, mode_styles, render_sweep_charts};
use tiltsweep::sweep::results::tracked::{TrackedSweep, mode_at_roundoff, revolution_hz};
use tiltsweep::sweep::running::record::{ModeReport, PointOutcome, PointRecord, TrimRecord};

/// Labels of the synthetic modes: the baseline's nine rotor and wing groups, three more wing
/// modes and one inflow branch.
fn mode_labels() -> Vec<&'static str> {
    let more = ["wing.q3", "wing.q4", "wing.q5", "inflow.lambda_0"];
    support::BASELINE_MODE_GROUPS
        .into_iter()
        .chain(more)
        .collect()
}
fn mode(label: &str, frequency_hz: f64, damping_per_s: f64, roundoff: bool) -> ModeReport {
    ModeReport {
        dominant_states: vec![(label.to_owned(), 0.9)],
        label_share: 0.9,
        frequency_resolution: tiltsweep::stability::FrequencyResolution::default(),
        multiplier_at_roundoff: roundoff,
        // The group of a record written before groups carried their kind: read back from
        // the name, as such old records are.
        participation_groups: vec![ParticipationGroup {
            name: label.to_owned(),
            share: 0.9,
            kind: GroupKind::of_legacy_name(label),
        }],
        ..mode_report(
            label,
            frequency_hz,
            frequency_hz / 7.0,
            damping_per_s,
            damping_per_s / (2.0 * std::f64::consts::PI * frequency_hz).hypot(damping_per_s),
        )
    }
}

/// A 10 x 2 grid, speeds written with round-off (7 x 0.05 = 0.35000000000000003), one case. The wing.q1
/// damping crosses zero at 50 deg; beta_0 has one wild value (98 1/s) at 40 deg; every point
/// has a mode at round-off (`roundoff.mode`, 900 1/s).
/// The sweep charts of a study (grid, records, tracked branches) into `dir`.
fn render(
    dir: &std::path::Path,
    (grid, records, tracked): (&Grid, &[Option<PointRecord>], &TrackedSweep),
    boundaries: &[Crossing],
    charts: &ChartsSpec,
) -> Vec<std::path::PathBuf> {
    render_sweep_charts(
        dir,
        &ChartInputs {
            grid,
            records,
            tracked,
            boundaries,
            charts,
        },
    )
    .unwrap()
}

fn study() -> (Grid, Vec<Option<PointRecord>>, TrackedSweep) {
    let tilts: Vec<f64> = (0..10).map(|k| 10.0 * f64::from(k)).collect();
    let grid = Grid {
        cases: vec!["baseline".to_owned()],
        speed_unit: SpeedUnit::SpeedRatio,
        axes: vec![
            Axis {
                name: "tilt_deg".into(),
                values: tilts.clone(),
            },
            Axis {
                name: "speed_ratio".into(),
                values: vec![0.3, (7.0 * 0.05)],
            },
        ],
    };
    let mut records = vec![None; grid.len()];
    let mut labels = vec![None; grid.len()];
    for id in 0..grid.len() {
        let (_, index) = grid.case_and_index(id);
        let tilt = tilts[index[0]];
        let mut modes: Vec<ModeReport> = mode_labels()
            .iter()
            .enumerate()
            .map(|(k, l)| mode(l, 1.0 + k as f64, 0.5 + 0.1 * k as f64, false))
            .collect();
        modes[6].damping_per_s = 0.05 - 0.001 * tilt;
        if index[0] == 4 {
            modes[0].damping_per_s = 98.0;
        }
        modes.push(mode("roundoff.mode", 3.3, 900.0, true));
        let mut point_labels: Vec<String> = mode_labels().iter().map(|l| (*l).to_owned()).collect();
        point_labels.push("roundoff.mode".to_owned());
        labels[id] = Some(point_labels);
        records[id] = Some(PointRecord {
            sweep_hash: "test".into(),
            case: "baseline".into(),
            index: index.clone(),
            coords: BTreeMap::new(),
            outcome: PointOutcome::Ok {
                trim: TrimRecord {
                    collective_deg: 10.0 + tilt / 10.0,
                    cyclic_cos_deg: 0.1,
                    cyclic_sin_deg: -0.2,
                    thrust_coefficient: 0.01,
                    coning_deg: 1.0,
                    inflow_mean: 0.05,
                    iterations: 3,
                    residual_norm: 1e-12,
                    extras: BTreeMap::new(),
                },
                modes,
                timings_s: BTreeMap::new(),
                warm_start: Vec::new(),
                floquet: None,
            },
        });
    }
    let roundoff = records
        .iter()
        .map(|r| {
            r.as_ref().map(|r| {
                let rev_hz = revolution_hz(r.modes());
                r.modes()
                    .iter()
                    .map(|m| mode_at_roundoff(m, rev_hz))
                    .collect()
            })
        })
        .collect();
    let tracked = TrackedSweep {
        labels,
        roundoff,
        cases: Vec::new(),
    };
    (grid, records, tracked)
}

fn refined_crossing(speed: f64) -> Crossing {
    Crossing {
        case: "baseline".into(),
        mode: "wing.q1".into(),
        axis: "tilt_deg".into(),
        line: BTreeMap::from([("speed_ratio".to_owned(), speed)]),
        index_before: vec![4, 1],
        coordinate: 49.812_34,
        damping_per_s: [0.01, -0.01],
        direction: CrossingDirection::StableToUnstable,
        refined: true,
    }
}

/// The text content of every `<text>` element.
fn texts(svg: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(start) = rest.find("<text") {
        let open_end = start + rest[start..].find('>').unwrap();
        let close = open_end + rest[open_end..].find("</text>").unwrap();
        out.push(rest[open_end + 1..close].trim().to_owned());
        rest = &rest[close..];
    }
    out
}

#[test]
fn every_branch_has_its_own_style_and_round_off_modes_are_left_out() {
    let (_, records, tracked) = study();
    let styles = mode_styles(&records, &tracked);
    assert_eq!(
        styles.len(),
        mode_labels().len(),
        "the round-off mode is no branch"
    );
    assert!(styles.get("roundoff.mode").is_none());
    let distinct: BTreeSet<SeriesStyle> = styles.iter().map(|(_, b)| b.style).collect();
    assert_eq!(distinct.len(), styles.len(), "one style per branch");
    // Past fifteen branches colours repeat but (colour, marker) does not, up to 75 branches.
    let all: BTreeSet<SeriesStyle> = (0..SeriesStyle::DISTINCT)
        .map(SeriesStyle::of_index)
        .collect();
    assert_eq!(all.len(), SeriesStyle::DISTINCT);
    let first: BTreeSet<_> = (0..15).map(|k| SeriesStyle::of_index(k).colour).collect();
    assert_eq!(first.len(), 15, "the first fifteen differ in colour");
    // The study's branches: the first fifteen differ in colour, each marker is its family's.
    let colours: BTreeSet<_> = styles
        .iter()
        .filter(|(_, b)| b.order < 15)
        .map(|(_, b)| b.style.colour)
        .collect();
    assert_eq!(colours.len(), styles.len().min(15));
    for (_, b) in styles.iter() {
        assert_eq!(
            b.style.marker,
            tiltsweep::sweep::results::chart_data::family_marker(b.family)
        );
    }
    // Styles follow (group, name), not the order points came in.
    let reversed: Vec<Option<PointRecord>> = records.iter().rev().cloned().collect();
    let reversed_labels = TrackedSweep {
        labels: tracked.labels.iter().rev().cloned().collect(),
        roundoff: tracked.roundoff.iter().rev().cloned().collect(),
        cases: Vec::new(),
    };
    assert_eq!(mode_styles(&reversed, &reversed_labels), styles);
    // Groups: rotor before wing before inflow.
    let order: Vec<&str> = {
        let mut v: Vec<(usize, &str)> = styles
            .iter()
            .map(|(_, b)| (b.order, b.group().name()))
            .collect();
        v.sort_unstable();
        v.into_iter().map(|(_, g)| g).collect()
    };
    let mut sorted = order.clone();
    sorted.sort_by_key(|g| ["rotor", "wing", "inflow"].iter().position(|x| x == g));
    assert_eq!(order, sorted);
    let modes = records[0].as_ref().unwrap().modes();
    assert!(!charted(&modes[13], revolution_hz(modes)));
    let _ = ModeStyles::new();
}

#[test]
fn charts_have_paper_titles_precise_names_refined_crossings_and_robust_axes() {
    let (grid, records, tracked) = study();
    let dir = tempfile::tempdir().unwrap();
    let boundaries = vec![refined_crossing(7.0 * 0.05)];
    let spec = ChartsSpec::for_grid(&grid);
    let files = render(dir.path(), (&grid, &records, &tracked), &boundaries, &spec);
    let names: BTreeSet<String> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().to_string())
        .collect();
    for expected in [
        "vs_tilt_deg_at_speed_ratio_0.35.svg",
        "vs_tilt_deg_at_speed_ratio_0.30.svg",
        "locus_vs_tilt_deg_at_speed_ratio_0.35.svg",
        "per_rev_vs_tilt_deg_at_speed_ratio_0.35.svg",
        "trim_vs_tilt_deg_at_speed_ratio_0.35.svg",
        "vs_speed_ratio_at_tilt_deg_40.svg",
        "map_baseline.svg",
    ] {
        assert!(names.contains(expected), "{expected} not in {names:?}");
    }
    assert!(names.iter().all(|n| !n.contains("0000")), "{names:?}");
    let read = |name: &str| std::fs::read_to_string(dir.path().join(name)).unwrap();
    let chart = read("vs_tilt_deg_at_speed_ratio_0.35.svg");
    let text = texts(&chart);
    assert!(
        text.iter()
            .any(|t| t == "Frequency and damping, V/(Omega R) = 0.35; baseline"),
        "{text:?}"
    );
    assert!(
        texts(&read("vs_speed_ratio_at_tilt_deg_40.svg"))
            .iter()
            .any(|t| t == "Frequency and damping, alpha_p = 40 deg; baseline")
    );
    // The refined crossing with its value; none on the other line (not in the summary).
    assert!(text.iter().any(|t| t == "wing.q1 49.812 deg"), "{text:?}");
    assert!(
        !texts(&read("vs_tilt_deg_at_speed_ratio_0.30.svg"))
            .iter()
            .any(|t| t.starts_with("wing.q1 4"))
    );
    // The round-off mode is in no chart.
    for name in &names {
        assert!(!read(name).contains("roundoff.mode"), "{name}");
    }
    // Legend grouped: the rotor heading comes before the wing heading; inflow is not in the
    // frequency and damping chart.
    let rotor = text.iter().position(|t| t == "rotor").unwrap();
    let wing = text.iter().position(|t| t == "wing").unwrap();
    assert!(rotor < wing);
    assert!(!text.iter().any(|t| t == "inflow.lambda_0"));
    // The 98 1/s outlier leaves the flap damping axis to the physical values (0.5-0.8 1/s):
    // no tick label reaches 2, and the off-scale mark is explained.
    let numbers: Vec<f64> = text.iter().filter_map(|t| t.parse::<f64>().ok()).collect();
    assert!(
        !numbers
            .iter()
            .any(|v| (*v - 100.0).abs() < 1e-9 || (*v - 98.0).abs() < 1e-9)
    );
    assert!(text.iter().any(|t| t.starts_with("off scale")), "{text:?}");
    // The map names the least-damped branch: wing.q1 everywhere.
    let map = texts(&read("map_baseline.svg"));
    assert!(map.iter().any(|t| t == "wing.q1"), "{map:?}");
}

#[test]
fn damping_ratio_and_per_rev_units_are_drawn() {
    let (grid, records, tracked) = study();
    let dir = tempfile::tempdir().unwrap();
    let mut spec = ChartsSpec::for_grid(&grid);
    spec.damping = tiltsweep::sweep::input::chart_units::DampingUnit::RatioPercent;
    spec.frequency = tiltsweep::sweep::input::chart_units::FrequencyUnit::PerRev;
    spec.vs = vec!["tilt_deg".into()];
    spec.map = false;
    let files = render(dir.path(), (&grid, &records, &tracked), &[], &spec);
    assert!(files.iter().all(|f| {
        let n = f.file_name().unwrap().to_string_lossy().to_string();
        n.contains("vs_tilt_deg")
    }));
    let svg =
        std::fs::read_to_string(dir.path().join("vs_tilt_deg_at_speed_ratio_0.35.svg")).unwrap();
    let text = texts(&svg);
    assert!(text.iter().any(|t| t == "damping ratio (%)"), "{text:?}");
    assert!(text.iter().any(|t| t == "frequency (per rev)"), "{text:?}");
}

#[test]
fn the_frequency_window_leaves_high_branches_out_of_the_charts_and_counts_them() {
    use tiltsweep::sweep::input::chart_units::{AUTO_WINDOW_FACTOR, FrequencyWindow};
    let (grid, records, tracked) = study();
    let styles = mode_styles(&records, &tracked);
    // Automatic: the rotor branches are at 1 to 6 Hz (1/7 to 6/7 per rev), so the window
    // reaches 1.5 x 6/7 per rev = 9 Hz; the wing modes at 10, 11 and 12 Hz are above it.
    // The inflow branch is left out of these charts for its own reason and not counted.
    let auto = styles.window(FrequencyWindow::Auto);
    let top = auto.top.unwrap();
    assert!(
        (top - AUTO_WINDOW_FACTOR * 6.0 / 7.0).abs() < 1e-12,
        "{top}"
    );
    assert!(auto.rule.contains("xi_1prog"), "{}", auto.rule);
    assert_eq!(auto.above, ["wing.q3", "wing.q4", "wing.q5"]);
    assert!(auto.contains("wing.p") && !auto.contains("wing.q4"));
    assert!(styles.window(FrequencyWindow::All).above.is_empty());
    assert_eq!(
        styles.window(FrequencyWindow::Hz { max: 10.5 }).above,
        ["wing.q4", "wing.q5"]
    );
    // A branch reaching into the window anywhere is drawn whole.
    assert_eq!(
        styles
            .window(FrequencyWindow::PerRev { max: 11.5 / 7.0 })
            .above,
        ["wing.q5"]
    );

    let dir = tempfile::tempdir().unwrap();
    let mut spec = ChartsSpec::for_grid(&grid);
    spec.vs = vec!["tilt_deg".into()];
    spec.map = false;
    spec.frequency_window = FrequencyWindow::Hz { max: 9.5 };
    render(dir.path(), (&grid, &records, &tracked), &[], &spec);
    for stem in ["", "per_rev_", "locus_"] {
        let file = format!("{stem}vs_tilt_deg_at_speed_ratio_0.35.svg");
        let text = texts(&std::fs::read_to_string(dir.path().join(&file)).unwrap());
        assert!(text.iter().any(|t| t == "wing.p"), "{file}: {text:?}");
        for high in ["wing.q3", "wing.q4", "wing.q5"] {
            assert!(!text.iter().any(|t| t == high), "{file}: {high} drawn");
        }
        assert!(
            text.iter().any(|t| t == "not drawn: 3 branches"),
            "{file}: {text:?}"
        );
        assert!(
            text.iter().any(|t| t == "above 9.5 Hz (report.html)"),
            "{file}: {text:?}"
        );
    }
    // Every branch: no note, the highest wing mode drawn.
    spec.frequency_window = FrequencyWindow::All;
    render(dir.path(), (&grid, &records, &tracked), &[], &spec);
    let text = texts(
        &std::fs::read_to_string(dir.path().join("vs_tilt_deg_at_speed_ratio_0.35.svg")).unwrap(),
    );
    assert!(text.iter().any(|t| t == "wing.q5"), "{text:?}");
    assert!(!text.iter().any(|t| t.starts_with("not drawn")), "{text:?}");

    // The report names what the charts leave out.
    let summary = serde_json::json!({
        "inputs": {},
        "chart_window": styles.window(FrequencyWindow::Hz { max: 9.5 }),
    });
    let html = tiltsweep::sweep::results::report::render_report(dir.path(), &summary, &[]);
    let start = html.find("id=\"chart-window\"").expect("window paragraph");
    let paragraph = &html[start..start + html[start..].find("</p>").unwrap()];
    assert!(paragraph.contains("9.5 Hz or less"), "{paragraph}");
    assert!(
        paragraph.contains("3 branches are not drawn")
            && paragraph
                .contains("<code>wing.q3</code>, <code>wing.q4</code>, <code>wing.q5</code>"),
        "{paragraph}"
    );
}
