//! The charts and the report of a real study, read as a user reads them (issue 26): a study
//! with a strongly unstable point (uniform inflow on a wing with a soft, lightly damped torsion
//! mode, unstable in airplane mode at high speed, whatever the wake-bending model does) beside
//! the default study's wake-bending case.
//!
//! What must hold: every damping chart has every negative damping of its branches on scale
//! (no off-scale mark below the axis, the axis reaching the least damping); the map's colour
//! scale reaches the case's least damping; no legend entry carries `#`; within the first
//! fifteen branches no two of one chart share colour and marker; the root locus has its
//! direction arrows and end values; every title names the aircraft; the report is small,
//! links its charts and shows the boundaries first.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::process::Command;

use crate::support;

/// The study: the default study's aircraft and wake bending, and the soft-torsion case.
fn study(dir: &Path) -> std::path::PathBuf {
    let aircraft = support::assets_dir().join("aircraft/paper_fit.toml");
    let sweep = dir.join("unstable.toml");
    std::fs::write(
        &sweep,
        format!(
            "aircraft = \"{}\"\n[grid]\ntilt_deg = {{ values = [0, 45, 90] }}\n\
             speed_ratio = {{ values = [0.4, 0.5, 0.6] }}\n\
             [[case]]\nname = \"wake bending\"\n\
             overrides = {{ \"inflow.model\" = \"peters_he\", \"inflow.wake_bending\" = 1.0 }}\n\
             [[case]]\nname = \"soft torsion\"\n\
             overrides = {{ \"inflow.model\" = \"uniform\", \"wing.modes.p.stiffness\" = 3.0e5, \
             \"wing.modes.p.damping\" = 300.0 }}\n\
             [trim]\nthrust_over_solidity = 0.08\n",
            aircraft.display()
        ),
    )
    .unwrap();
    let out = dir.join("results");
    run(&sweep, &out);
    out
}

/// `tiltsweep run SWEEP --out OUT --jobs 2`, which must succeed.
fn run(sweep: &Path, out: &Path) {
    let output = Command::new(support::BINARY)
        .arg("run")
        .arg(sweep)
        .arg("--out")
        .arg(out)
        .args(["--jobs", "2"])
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "run failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// The text of every `<text>` element, with its x and y attributes.
fn texts(svg: &str) -> Vec<(f64, f64, String)> {
    let attribute = |tag: &str, name: &str| -> f64 {
        tag.split(&format!(" {name}=\""))
            .nth(1)
            .and_then(|r| r.split('"').next())
            .and_then(|v| v.parse().ok())
            .unwrap_or(f64::NAN)
    };
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(start) = rest.find("<text") {
        let open_end = start + rest[start..].find('>').unwrap();
        let close = open_end + rest[open_end..].find("</text>").unwrap();
        let tag = &rest[start..open_end];
        out.push((
            attribute(tag, "x"),
            attribute(tag, "y"),
            rest[open_end + 1..close].trim().to_owned(),
        ));
        rest = &rest[close..];
    }
    out
}

/// `modes.csv` rows: (case, tilt, speed, mode, damping, roundoff).
fn modes(out: &Path) -> Vec<(String, String, String, String, f64, bool)> {
    let text = std::fs::read_to_string(out.join("modes.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (c, t, s, m, d, r) = (
        col("case"),
        col("tilt_deg"),
        col("speed_ratio"),
        col("mode"),
        col("damping_per_s"),
        col("roundoff"),
    );
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[c].to_owned(),
                f[t].to_owned(),
                f[s].to_owned(),
                f[m].to_owned(),
                f[d].parse().unwrap(),
                f[r] == "true",
            )
        })
        .collect()
}

#[test]
fn charts_keep_the_instability_on_scale_and_read_at_a_glance() {
    let tmp = tempfile::tempdir().unwrap();
    let out = study(tmp.path());
    let rows = modes(&out);
    let physical: Vec<_> = rows.iter().filter(|r| !r.5).collect();
    let least = |case: &str| {
        physical
            .iter()
            .filter(|r| r.0 == case)
            .map(|r| r.4)
            .fold(f64::INFINITY, f64::min)
    };
    let soft = least("soft torsion");
    assert!(
        soft < -0.5,
        "the soft-torsion case is strongly unstable: {soft}"
    );
    for row in &rows {
        assert!(!row.3.contains('#'), "a branch named {}", row.3);
    }

    let charts = out.join("charts");
    // The frequency-and-damping chart through the least-damped point of the soft case.
    let worst = physical
        .iter()
        .filter(|r| r.0 == "soft torsion")
        .min_by(|a, b| a.4.total_cmp(&b.4))
        .unwrap();
    let chart = charts.join(format!("vs_tilt_deg_at_speed_ratio_{}.svg", worst.2));
    let svg = std::fs::read_to_string(&chart).unwrap();
    let text = texts(&svg);
    assert!(
        !text.iter().any(|t| t.2.starts_with("down to")),
        "{}: a damping drawn below the axis",
        chart.display()
    );
    // The damping axes' tick labels (left of the plots, below the frequency panel) reach
    // the least damping to within one tick step.
    let ticks: Vec<f64> = text
        .iter()
        .filter(|t| t.0 < 120.0)
        .filter_map(|t| t.2.parse::<f64>().ok())
        .collect();
    let lowest_tick = ticks.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        lowest_tick <= 0.5 * worst.4,
        "lowest tick {lowest_tick} against the least damping {}",
        worst.4
    );
    // Titles name the aircraft; legends carry no `#`.
    assert!(
        text.iter()
            .any(|t| t.2.starts_with("Paper Table 1 tiltrotor, plausible fit:")),
        "no title names the aircraft"
    );
    for entry in std::fs::read_dir(&charts).unwrap() {
        let path = entry.unwrap().path();
        let svg = std::fs::read_to_string(&path).unwrap();
        for (_, _, t) in texts(&svg) {
            assert!(!t.contains('#'), "{}: legend text {t:?}", path.display());
        }
    }

    // The map's colour scale reaches the least damping of its case.
    for (case, file) in [
        ("soft torsion", "map_soft_torsion.svg"),
        ("wake bending", "map_wake_bending.svg"),
    ] {
        let svg = std::fs::read_to_string(charts.join(file)).unwrap();
        let least = least(case);
        if least < 0.0 {
            let want = format!(
                "least {}",
                tiltsweep::plot::numbers::format_significant(least, 3)
            );
            assert!(
                texts(&svg).iter().any(|t| t.2 == want),
                "{file}: the colour bar does not reach {want}"
            );
        }
    }

    // The root locus: arrows and the end values, and the axis in words.
    let locus =
        std::fs::read_to_string(charts.join("locus_vs_speed_ratio_at_tilt_deg_90.svg")).unwrap();
    let text = texts(&locus);
    assert!(
        text.iter().any(|t| t.2 == "path from 0.4 to 0.6 (arrow)"),
        "the locus legend explains its arrows"
    );
    let ends = text.iter().filter(|t| t.2 == "0.6").count();
    assert!(ends >= 3, "end values beside the arrows: {ends}");
    assert!(
        text.iter().any(|t| t
            .2
            .contains("Root locus along flight speed V/(Omega R) 0.4 to 0.6")),
        "the locus title in the axis's words"
    );
    assert!(!text.iter().any(|t| t.2.contains("along speed_ratio")));
}

/// Checks every chart line of the results in `out` (tilt lines, one per speed, and speed
/// lines, one per tilt, every case on each): of the branches a chart draws (not the inflow
/// branches, which the frequency and damping charts leave out, nor those above the frequency
/// window), no two share colour and marker, and on a chart of at most 15 of them no two share
/// a colour. Returns the number of charts checked.
fn assert_chart_styles_distinct(out: &Path) -> usize {
    use tiltsweep::analysis::modes::ModeFamily;
    use tiltsweep::sweep::results::chart_data::{branches_along, line_ids};
    let (identity, records) = tiltsweep::sweep::results::store::load_results(out).unwrap();
    let grid = &identity.grid;
    let tracked = tiltsweep::sweep::results::tracked::track_sweep(
        grid,
        &records,
        &tiltsweep::stability::tracking::TrackingOptions::default(),
    )
    .unwrap();
    let styles = tiltsweep::sweep::results::charts::mode_styles(&records, &tracked);
    let window = styles.window(identity.charts_spec().frequency_window);
    let label_of = |id: usize, k: usize| tracked.label(id, k).map(str::to_owned);
    let mut checked = 0;
    for (along, fixed_axis) in [(0, 1), (1, 0)] {
        for fixed in 0..grid.axes[fixed_axis].values.len() {
            let mut line = vec![0; grid.axes.len()];
            line[fixed_axis] = fixed;
            let mut on_chart: BTreeMap<String, tiltsweep::plot::SeriesStyle> = BTreeMap::new();
            for case in 0..grid.cases.len() {
                let ids = line_ids(grid, case, &line, along);
                for b in branches_along(&records, &ids, &styles, &label_of) {
                    if b.info.family != ModeFamily::Inflow && window.contains(&b.label) {
                        on_chart.insert(b.label.clone(), b.info.style);
                    }
                }
            }
            let styles_drawn: BTreeSet<_> = on_chart.values().copied().collect();
            assert_eq!(
                styles_drawn.len(),
                on_chart.len(),
                "{}: {on_chart:?}",
                out.display()
            );
            if on_chart.len() <= 15 {
                let colours: BTreeSet<_> = on_chart.values().map(|s| s.colour).collect();
                assert_eq!(
                    colours.len(),
                    on_chart.len(),
                    "{}: colours repeat: {on_chart:?}",
                    out.display()
                );
            }
            checked += 1;
        }
    }
    checked
}

#[test]
fn the_first_fifteen_branches_of_a_chart_differ_in_colour_and_marker() {
    let tmp = tempfile::tempdir().unwrap();
    let out = study(tmp.path());
    assert!(assert_chart_styles_distinct(&out) > 0);
}

/// The same check on finished studies: `TILTSWEEP_PALETTE_STUDIES` lists results directories
/// (separated by `:`), e.g. those `docs/figures/make.sh` leaves under its `RESULTS` folder.
/// Without it the test says SKIPPED.
#[test]
fn the_palette_holds_on_the_studies_named_in_the_environment() {
    let Ok(list) = std::env::var("TILTSWEEP_PALETTE_STUDIES") else {
        println!("SKIPPED: set TILTSWEEP_PALETTE_STUDIES to results directories to check");
        return;
    };
    let mut charts = 0;
    let mut studies = 0;
    for dir in list.split(':').filter(|d| !d.is_empty()) {
        charts += assert_chart_styles_distinct(Path::new(dir));
        studies += 1;
    }
    println!("palette: {charts} chart lines of {studies} studies, no repeats");
    assert!(studies > 0, "TILTSWEEP_PALETTE_STUDIES names no directory");
}

#[test]
fn the_default_study_report_is_small_and_opens_on_its_boundaries() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("default");
    let sweep = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/default.toml");
    run(&sweep, &out);
    let size = std::fs::metadata(out.join("report.html")).unwrap().len();
    assert!(size < 1_000_000, "report.html has {size} bytes");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let first_screen = &html[..html.find("<h2 id=\"inputs\"").unwrap()];
    assert!(first_screen.contains("<h2 id=\"boundaries\">Stability boundaries</h2>"));
    assert!(first_screen.contains("src=\"charts/map_wake_bending.svg\""));
    // Tracking in a few lines, the tables folded; round-off branches in one line.
    assert!(html.contains("<details><summary>tracking detail</summary>"));
    assert!(
        !html.contains("<td>roundoff"),
        "round-off branches listed one by one"
    );
}
