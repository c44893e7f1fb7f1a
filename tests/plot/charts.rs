//! Rendered charts: well-formed SVG with title, axis labels and legend; failed points break
//! lines; long histories are decimated; output is deterministic.
//!
//! Set `TILTSWEEP_PLOT_DUMP=DIR` to also write the rendered charts to DIR for inspection.

use tiltsweep::plot::{
    ColourKey, ColourTracker, Crossing, HeatMap, LineChart, LineStyle, PALETTE, RenderOptions,
    Series, StackedChart, Theme, render_heat_map, render_line_chart, render_stacked, write_svg,
};

/// A minimal XML well-formedness check: balanced, properly nested elements, quoted
/// attributes without raw `<` or `&`, only the five predefined entities (or numeric ones) in
/// text, one root element. Returns the element names in document order.
fn check_well_formed(xml: &str) -> Result<Vec<String>, String> {
    fn check_entities(text: &str) -> Result<(), String> {
        let mut rest = text;
        while let Some(i) = rest.find('&') {
            let after = &rest[i + 1..];
            let end = after
                .find(';')
                .ok_or_else(|| format!("unterminated entity in {text:?}"))?;
            let name = &after[..end];
            let ok = matches!(name, "lt" | "gt" | "amp" | "quot" | "apos")
                || (name.starts_with('#') && name.len() > 1);
            if !ok {
                return Err(format!("unknown entity &{name};"));
            }
            rest = &after[end + 1..];
        }
        Ok(())
    }
    let bytes = xml.as_bytes();
    let mut stack: Vec<String> = Vec::new();
    let mut names = Vec::new();
    let mut roots = 0;
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] != b'<' {
            let end = xml[i..].find('<').map_or(xml.len(), |k| i + k);
            let text = &xml[i..end];
            if stack.is_empty() && !text.trim().is_empty() {
                return Err(format!("text outside the root: {text:?}"));
            }
            if text.contains('>') {
                // Allowed by XML but plotters never writes it; treat as a sign of breakage.
                return Err(format!("raw '>' in text {text:?}"));
            }
            check_entities(text)?;
            i = end;
            continue;
        }
        let rest = &xml[i..];
        if let Some(body) = rest.strip_prefix("<?") {
            let end = body
                .find("?>")
                .ok_or("unterminated processing instruction")?;
            i += 2 + end + 2;
            continue;
        }
        if let Some(body) = rest.strip_prefix("<!--") {
            let end = body.find("-->").ok_or("unterminated comment")?;
            i += 4 + end + 3;
            continue;
        }
        // A tag: find its end outside quoted attribute values.
        let mut j = i + 1;
        let mut quote: Option<u8> = None;
        while j < bytes.len() {
            match (quote, bytes[j]) {
                (None, b'"' | b'\'') => quote = Some(bytes[j]),
                (Some(q), c) if c == q => quote = None,
                (Some(_), b'<') => return Err("raw '<' in an attribute value".into()),
                (None, b'>') => break,
                _ => {}
            }
            j += 1;
        }
        if j == bytes.len() {
            return Err("unterminated tag".into());
        }
        let tag = &xml[i + 1..j];
        i = j + 1;
        if let Some(name) = tag.strip_prefix('/') {
            let name = name.trim();
            match stack.pop() {
                Some(open) if open == name => {}
                other => return Err(format!("</{name}> closes {other:?}")),
            }
            continue;
        }
        let self_closing = tag.ends_with('/');
        let tag = tag.trim_end_matches('/');
        let name_end = tag.find(|c: char| c.is_whitespace()).unwrap_or(tag.len());
        let name = &tag[..name_end];
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == ':')
        {
            return Err(format!("bad element name {name:?}"));
        }
        // Attributes: name="value" pairs, each name once.
        let mut attrs = tag[name_end..].trim();
        let mut seen = Vec::new();
        while !attrs.is_empty() {
            let eq = attrs
                .find('=')
                .ok_or_else(|| format!("attribute without value in <{name}>"))?;
            let key = attrs[..eq].trim();
            if key.is_empty() || seen.contains(&key) {
                return Err(format!("bad or repeated attribute {key:?} in <{name}>"));
            }
            seen.push(key);
            let after = attrs[eq + 1..].trim_start();
            let q = after.chars().next().ok_or("missing attribute value")?;
            if q != '"' && q != '\'' {
                return Err(format!("unquoted attribute {key} in <{name}>"));
            }
            let close = after[1..].find(q).ok_or("unterminated attribute value")?;
            check_entities(&after[1..=close])?;
            attrs = after[close + 2..].trim_start();
        }
        if stack.is_empty() {
            roots += 1;
        }
        names.push(name.to_owned());
        if !self_closing {
            stack.push(name.to_owned());
        }
    }
    if !stack.is_empty() {
        return Err(format!("unclosed elements {stack:?}"));
    }
    if roots != 1 {
        return Err(format!("{roots} root elements"));
    }
    Ok(names)
}

/// The text content of every `<text>` element.
fn texts(svg: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(start) = rest.find("<text") {
        let open_end = start + rest[start..].find('>').expect("tag ends");
        let close = open_end + rest[open_end..].find("</text>").expect("text closes");
        out.push(
            rest[open_end + 1..close]
                .trim()
                .replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&quot;", "\"")
                .replace("&apos;", "'")
                .replace("&amp;", "&"),
        );
        rest = &rest[close..];
    }
    out
}

/// Number of `<polyline>` elements stroked in `colour` (a `#RRGGBB` string).
fn polylines_in(svg: &str, colour: &str) -> usize {
    svg.lines()
        .filter(|l| l.starts_with("<polyline") && l.contains(&format!("stroke=\"{colour}\"")))
        .count()
}

/// Point counts of the `<polyline>` elements stroked in `colour`.
fn polyline_lengths(svg: &str, colour: &str) -> Vec<usize> {
    svg.lines()
        .filter(|l| l.starts_with("<polyline") && l.contains(&format!("stroke=\"{colour}\"")))
        .map(|l| {
            let start = l.find("points=\"").expect("points") + 8;
            let end = start + l[start..].find('"').expect("closing quote");
            l[start..end].split_whitespace().count()
        })
        .collect()
}

fn dump(name: &str, svg: &str) {
    if let Some(dir) = std::env::var_os("TILTSWEEP_PLOT_DUMP") {
        let path = std::path::Path::new(&dir).join(name);
        write_svg(&path, svg).expect("dump directory is writable");
    }
}

/// Frequency and damping of three modes against tilt for two inflow cases, the shape of the
/// paper's Fig. 11-24 (synthetic numbers; the chart does not care).
fn tilt_charts() -> (LineChart, LineChart) {
    let mut tracker = ColourTracker::new();
    let tilts: Vec<f64> = (0..=18).map(|k| 5.0 * f64::from(k)).collect();
    let mut frequency = LineChart::new("Frequency", "pylon tilt (deg)", "frequency (Hz)");
    let mut damping = LineChart::damping("Damping", "pylon tilt (deg)", "damping ratio (-)");
    for (mode, base_hz, zeta0, slope) in [
        ("q1 wing bending", 3.1, 0.02, -0.0001),
        ("q2 wing torsion", 5.4, 0.03, -0.0014),
        ("q3 chord", 7.9, 0.05, -0.0003),
    ] {
        let key = tracker.key(mode);
        for (case, style, shift) in [
            ("wake bending", LineStyle::Solid, 0.0),
            ("uniform", LineStyle::Dashed, 0.004),
        ] {
            let f: Vec<(f64, Option<f64>)> = tilts
                .iter()
                .map(|&t| (t, Some(base_hz - 0.004 * t + shift * 10.0)))
                .collect();
            let mut z: Vec<(f64, Option<f64>)> = tilts
                .iter()
                .map(|&t| (t, Some(zeta0 + slope * t + shift)))
                .collect();
            if mode.starts_with("q3") && case == "uniform" {
                z[7].1 = None; // a failed point
            }
            let name = format!("{mode}, {case}");
            frequency.series.push(
                Series::new(name.clone(), key, f)
                    .with_line(style)
                    .with_markers(),
            );
            damping
                .series
                .push(Series::new(name, key, z).with_line(style).with_markers());
            if slope < 0.0 && zeta0 + slope * 90.0 + shift < 0.0 {
                let x = -(zeta0 + shift) / slope;
                damping.crossings.push(Crossing {
                    x,
                    label: format!("{} {x:.1}°", &mode[..2]),
                    colour: key,
                });
            }
        }
    }
    (frequency, damping)
}

#[test]
fn line_chart_is_well_formed_and_labelled() {
    let (_, damping) = tilt_charts();
    let mut chart = damping;
    chart.title = "Damping at V/(ΩR) = 0.5 <wake & uniform>".to_owned();
    let svg = render_line_chart(&chart, &RenderOptions::default()).expect("renders");
    dump("line.svg", &svg);
    let names = check_well_formed(&svg).expect("well-formed SVG");
    assert_eq!(names[0], "svg");
    let texts = texts(&svg);
    for wanted in [
        "Damping at V/(ΩR) = 0.5 <wake & uniform>",
        "pylon tilt (deg)",
        "damping ratio (-)",
        "q1 wing bending, wake bending",
        "q2 wing torsion, uniform",
        "unstable (damping < 0)",
        "damping crosses zero",
    ] {
        assert!(texts.iter().any(|t| t == wanted), "missing text {wanted:?}");
    }
    // Crossing labels appear.
    assert!(texts.iter().any(|t| t.starts_with("q2 ")), "{texts:?}");
    // No font files or external references: text is plain SVG <text>.
    assert!(svg.contains("font-family=\"sans-serif\""));
    assert!(!svg.contains("@font-face") && !svg.contains("xlink:href"));
}

#[test]
fn failed_points_break_lines() {
    let key = ColourKey(2);
    let colour = key.colour().hex();
    let points = vec![
        (0.0, Some(1.0)),
        (1.0, Some(2.0)),
        (2.0, None),
        (3.0, Some(1.5)),
        (4.0, Some(1.0)),
        (5.0, Some(f64::NAN)),
        (6.0, Some(0.5)),
        (7.0, Some(0.7)),
        (8.0, Some(0.2)),
    ];
    let mut chart = LineChart::new("breaks", "x (m)", "y (m)");
    chart.series.push(Series::new("broken", key, points));
    let svg = render_line_chart(&chart, &RenderOptions::default()).expect("renders");
    check_well_formed(&svg).expect("well-formed");
    // Three runs of the series plus one legend sample.
    let lengths = polyline_lengths(&svg, &colour);
    assert_eq!(lengths.len(), 3 + 1, "{lengths:?}");
    let mut data_lengths = lengths[..3].to_vec();
    data_lengths.sort_unstable();
    assert_eq!(data_lengths, vec![2, 2, 3]);
    assert_eq!(lengths[3], 2, "legend sample is one short line");

    // An isolated point between two failures is a dot, not a line.
    let mut chart = LineChart::new("isolated", "x (m)", "y (m)");
    chart.series.push(Series::new(
        "dot",
        key,
        vec![
            (0.0, None),
            (1.0, Some(1.0)),
            (2.0, None),
            (3.0, Some(2.0)),
            (4.0, Some(3.0)),
        ],
    ));
    let svg = render_line_chart(&chart, &RenderOptions::default()).expect("renders");
    assert_eq!(polylines_in(&svg, &colour), 1 + 1);
    assert_eq!(
        svg.lines()
            .filter(|l| l.starts_with("<circle") && l.contains(&format!("fill=\"{colour}\"")))
            .count(),
        1
    );
}

#[test]
fn dashed_and_solid_cases_differ() {
    let key = ColourKey(0);
    let colour = key.colour().hex();
    let points: Vec<(f64, Option<f64>)> = (0..=90)
        .map(|t| (f64::from(t), Some(f64::from(t).sin())))
        .collect();
    let mut solid = LineChart::new("s", "tilt (deg)", "y (-)");
    solid.series.push(Series::new("solid", key, points.clone()));
    let mut dashed = LineChart::new("s", "tilt (deg)", "y (-)");
    dashed
        .series
        .push(Series::new("dashed", key, points).with_line(LineStyle::Dashed));
    let solid_svg = render_line_chart(&solid, &RenderOptions::default()).expect("renders");
    let dashed_svg = render_line_chart(&dashed, &RenderOptions::default()).expect("renders");
    // Solid: one data polyline + one legend sample; dashed: one polyline per dash.
    assert_eq!(polylines_in(&solid_svg, &colour), 2);
    assert!(polylines_in(&dashed_svg, &colour) > 20);
}

#[test]
fn stacked_frequency_and_damping() {
    let (frequency, damping) = tilt_charts();
    let stacked = StackedChart::frequency_damping(
        "Wing modes at V/(ΩR) = 0.5: wake bending (solid) vs uniform inflow (dashed)",
        frequency,
        damping,
    );
    let svg = render_stacked(&stacked, &RenderOptions::new(900, 800)).expect("renders");
    dump("stacked.svg", &svg);
    check_well_formed(&svg).expect("well-formed");
    let texts = texts(&svg);
    for wanted in [
        "frequency (Hz)",
        "damping ratio (-)",
        "pylon tilt (deg)",
        "Frequency",
        "Damping",
        "q3 chord, uniform",
    ] {
        assert!(texts.iter().any(|t| t == wanted), "missing {wanted:?}");
    }
    // The shared x label appears once (bottom panel only); each series once in the legend.
    assert_eq!(texts.iter().filter(|t| *t == "pylon tilt (deg)").count(), 1);
    assert_eq!(
        texts.iter().filter(|t| *t == "q3 chord, uniform").count(),
        1
    );

    let dark = render_stacked(
        &stacked,
        &RenderOptions::new(900, 800).with_theme(Theme::Dark),
    )
    .expect("renders");
    dump("stacked_dark.svg", &dark);
    check_well_formed(&dark).expect("well-formed");
    assert!(dark.contains(&format!("fill=\"{}\"", Theme::Dark.background().hex())));
    assert!(dark.contains(&format!("fill=\"{}\"", Theme::Dark.foreground().hex())));
}

#[test]
fn long_time_history_is_decimated() {
    // Conversion history: 10^4 samples of two inflow models over 10 s.
    let n = 10_000;
    let mut chart = LineChart::new(
        "Lateral cyclic during conversion, V/(ΩR) = 0.3",
        "time (s)",
        "θ1s (deg)",
    );
    for (name, key, style, amplitude) in [
        ("wake bending", ColourKey(0), LineStyle::Solid, 1.0),
        ("uniform", ColourKey(1), LineStyle::Dashed, 0.6),
    ] {
        let points = (0..n)
            .map(|i| {
                let t = 10.0 * f64::from(i) / f64::from(n - 1);
                let ramp = ((t - 2.0) / 5.0).clamp(0.0, 1.0);
                (
                    t,
                    Some(amplitude * (1.0 - ramp) * (2.0 + 0.2 * (60.0 * t).sin())),
                )
            })
            .collect();
        chart
            .series
            .push(Series::new(name, key, points).with_line(style));
    }
    let options = RenderOptions::new(800, 450);
    let svg = render_line_chart(&chart, &options).expect("renders");
    dump("history.svg", &svg);
    check_well_formed(&svg).expect("well-formed");
    let solid = ColourKey(0).colour().hex();
    let lengths = polyline_lengths(&svg, &solid);
    // One data polyline of at most 4 points per pixel column, plus the legend sample.
    assert_eq!(lengths.len(), 2);
    assert!(
        lengths[0] <= 4 * options.width_px as usize,
        "{} points",
        lengths[0]
    );
    assert!(lengths[0] >= 100);
    assert!(svg.len() < 400_000, "{} bytes", svg.len());

    // The conversion figure: controls stacked over time, both inflow models in each panel.
    let panels = ["θ0 (deg)", "θ1s (deg)", "θ1c (deg)"]
        .iter()
        .enumerate()
        .map(|(k, label)| {
            let mut panel = chart.clone();
            panel.title = String::new();
            panel.y_label = (*label).to_owned();
            for series in &mut panel.series {
                for p in &mut series.points {
                    p.1 = p.1.map(|y| y * (1.0 + k as f64));
                }
            }
            panel
        })
        .collect();
    let stacked = StackedChart {
        title: "Conversion at V/(ΩR) = 0.3: wake bending (solid) vs uniform inflow (dashed)"
            .to_owned(),
        panels,
    };
    let svg = render_stacked(&stacked, &RenderOptions::new(900, 900)).expect("renders");
    dump("history_stacked.svg", &svg);
    check_well_formed(&svg).expect("well-formed");
    assert_eq!(texts(&svg).iter().filter(|t| *t == "time (s)").count(), 1);
    assert_eq!(
        texts(&svg).iter().filter(|t| *t == "wake bending").count(),
        1
    );
}

#[test]
fn heat_map_with_failures_and_contour() {
    // Least damping over tilt x speed: zero where 0.02 - 0.00004 (t - 20)^2 ... a smooth
    // synthetic field with a closed unstable pocket and a few failed points.
    let tilts: Vec<f64> = (0..=18).map(|k| 5.0 * f64::from(k)).collect();
    let speeds: Vec<f64> = (0..=12).map(|k| 0.05 * f64::from(k)).collect();
    let mut values = Vec::new();
    for &v in &speeds {
        for &t in &tilts {
            let d = ((t - 30.0) / 25.0).powi(2) + ((v - 0.45) / 0.12).powi(2);
            values.push(Some(0.03 * (d - 1.0).tanh()));
        }
    }
    values[3 * 19 + 17] = None;
    values[8 * 19 + 2] = None;
    let map = HeatMap::new(
        "Least-damped mode, wake-bending inflow",
        "pylon tilt (deg)",
        "advance ratio V/(ΩR) (-)",
        "damping ratio (-)",
        tilts,
        speeds,
        values,
    );
    let dark = render_heat_map(&map, &RenderOptions::new(900, 600).with_theme(Theme::Dark))
        .expect("renders");
    dump("heatmap_dark.svg", &dark);
    check_well_formed(&dark).expect("well-formed");
    let svg = render_heat_map(&map, &RenderOptions::new(900, 600)).expect("renders");
    dump("heatmap.svg", &svg);
    check_well_formed(&svg).expect("well-formed");
    let texts = texts(&svg);
    for wanted in [
        "Least-damped mode, wake-bending inflow",
        "pylon tilt (deg)",
        "advance ratio V/(ΩR) (-)",
        "damping ratio (-)",
        "zero damping",
        "failed point",
        "stable",
        "unstable",
    ] {
        assert!(texts.iter().any(|t| t == wanted), "missing {wanted:?}");
    }
    // The contour is drawn in black over a white halo, as are the bar's zero mark and the
    // legend sample.
    assert!(polylines_in(&svg, "#000000") >= 3);
    assert_eq!(polylines_in(&svg, "#000000"), polylines_in(&svg, "#FFFFFF"));
    // Every failed cell is grey.
    let grey = format!("fill=\"{}\"", Theme::Light.missing_fill().hex());
    assert!(
        svg.lines()
            .filter(|l| l.starts_with("<rect") && l.contains(&grey))
            .count()
            >= 2
    );
}

#[test]
fn heat_map_colours_are_symmetric_about_zero() {
    // Values +-0.01 and +-0.04 on a scale of half-width 0.04: mirrored colours, neutral zero.
    let map = HeatMap::new(
        "symmetry",
        "pylon tilt (deg)",
        "speed (m/s)",
        "damping ratio (-)",
        vec![0.0, 10.0, 20.0],
        vec![50.0, 60.0],
        vec![
            Some(-0.04),
            Some(-0.01),
            Some(0.0),
            Some(0.01),
            Some(0.04),
            Some(0.02),
        ],
    );
    let scale = map.scale();
    assert_eq!(scale.limit(), 0.04);
    let svg = render_heat_map(&map, &RenderOptions::default()).expect("renders");
    check_well_formed(&svg).expect("well-formed");
    for v in [0.0, 0.01, 0.04] {
        let (pos, neg) = (scale.colour(v), scale.colour(-v));
        assert_eq!(neg, pos.swap_red_blue());
        for colour in [pos, neg] {
            assert!(
                svg.contains(&format!("fill=\"{}\"", colour.hex())),
                "cell colour {} missing",
                colour.hex()
            );
        }
    }
    let neutral = scale.colour(0.0);
    assert_eq!(neutral.0, neutral.2, "zero is a neutral grey");
}

#[test]
fn output_is_deterministic() {
    let (frequency, damping) = tilt_charts();
    let stacked = StackedChart::frequency_damping("t", frequency.clone(), damping);
    let options = RenderOptions::default();
    let a = render_stacked(&stacked, &options).expect("renders");
    let b = render_stacked(&stacked.clone(), &options).expect("renders");
    assert_eq!(a, b);
    let c = render_line_chart(&frequency, &options).expect("renders");
    let d = render_line_chart(&frequency, &options).expect("renders");
    assert_eq!(c, d);
    let map = HeatMap::new(
        "m",
        "x (deg)",
        "y (-)",
        "v (-)",
        vec![0.0, 1.0, 2.0],
        vec![0.0, 1.0],
        vec![
            Some(-1.0),
            Some(0.5),
            None,
            Some(1.0),
            Some(-0.2),
            Some(0.3),
        ],
    );
    assert_eq!(
        render_heat_map(&map, &options).expect("renders"),
        render_heat_map(&map, &options).expect("renders")
    );
}

#[test]
fn invalid_inputs_are_errors() {
    let mut chart = LineChart::new("bad", "x", "y");
    chart.series.push(Series::new(
        "nan x",
        ColourKey(0),
        vec![(f64::NAN, Some(1.0))],
    ));
    assert!(render_line_chart(&chart, &RenderOptions::default()).is_err());
    let mut chart = LineChart::new("bad range", "x", "y");
    chart.x_range = Some((1.0, 1.0));
    assert!(render_line_chart(&chart, &RenderOptions::default()).is_err());
    assert!(
        render_line_chart(&LineChart::new("t", "x", "y"), &RenderOptions::new(50, 50)).is_err()
    );
    let map = HeatMap::new(
        "m",
        "x",
        "y",
        "v",
        vec![0.0, 1.0],
        vec![0.0],
        vec![Some(1.0)],
    );
    assert!(render_heat_map(&map, &RenderOptions::default()).is_err());
    // A single sweep line (one speed) is a one-row map without contour cells.
    let row = HeatMap::new(
        "one speed",
        "pylon tilt (deg)",
        "V/(ΩR) (-)",
        "damping ratio (-)",
        vec![0.0, 30.0, 60.0, 90.0],
        vec![0.5],
        vec![Some(0.02), Some(-0.01), None, Some(0.01)],
    );
    let svg = render_heat_map(&row, &RenderOptions::default()).expect("renders");
    check_well_formed(&svg).expect("well-formed");
    // An all-failed chart still renders (the sweep may have failed everywhere).
    let mut empty = LineChart::damping("all failed", "tilt (deg)", "damping (-)");
    empty.series.push(Series::new(
        "q1",
        ColourKey(0),
        vec![(0.0, None), (90.0, None)],
    ));
    let svg = render_line_chart(&empty, &RenderOptions::default()).expect("renders");
    check_well_formed(&svg).expect("well-formed");
}

#[test]
fn well_formedness_check_rejects_broken_xml() {
    assert!(check_well_formed("<svg><g></svg>").is_err());
    assert!(check_well_formed("<svg a=\"1\" a=\"2\"/>").is_err());
    assert!(check_well_formed("<svg><text>a & b</text></svg>").is_err());
    assert!(check_well_formed("<svg/><svg/>").is_err());
    assert!(check_well_formed("<svg x=1/>").is_err());
    assert!(check_well_formed("<?xml version=\"1.0\"?><svg><text>&lt;ok&gt;</text></svg>").is_ok());
    assert_eq!(PALETTE.len(), 15);
}

#[test]
fn write_svg_names_the_path() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("chart.svg");
    write_svg(&path, "<svg/>").expect("writes");
    assert_eq!(std::fs::read_to_string(&path).expect("reads"), "<svg/>");
    let missing = dir.path().join("no/such/dir/chart.svg");
    let error = write_svg(&missing, "<svg/>").expect_err("directory missing");
    assert!(error.to_string().contains("no/such/dir/chart.svg"));
}

/// A damping chart of one branch over tilt 0-90 deg: a stable rise to `top` with one point at
/// `least` (negative).
fn one_dip_damping(top: f64, least: f64) -> LineChart {
    let mut tracker = ColourTracker::new();
    let key = tracker.key("wing beam");
    let mut chart = LineChart::damping("Damping", "pylon tilt (deg)", "damping (1/s)");
    let points: Vec<(f64, Option<f64>)> = (0..=18)
        .map(|k| {
            let t = 5.0 * f64::from(k);
            let y = if k == 9 { least } else { top * t / 90.0 };
            (t, Some(y))
        })
        .collect();
    chart.series.push(Series::new("wing beam", key, points));
    chart
}

/// The numbers among a chart's texts.
fn tick_numbers(texts: &[String]) -> Vec<f64> {
    texts.iter().filter_map(|t| t.parse::<f64>().ok()).collect()
}

#[test]
fn a_small_unstable_value_is_labelled_without_stretching_the_panel() {
    // -0.4 1/s on a panel ticked every 5 1/s: snapping the lower end to -5 would give the
    // unstable side a tenth of the panel and more; the window keeps its padded end and the
    // least value is labelled (two significant digits).
    let svg = render_line_chart(&one_dip_damping(40.0, -0.4), &RenderOptions::default())
        .expect("renders");
    dump("small_unstable.svg", &svg);
    let drawn = texts(&svg);
    let ticks = tick_numbers(&drawn);
    assert!(
        ticks.iter().all(|&t| t >= 0.0),
        "no tick below zero expected: {ticks:?}"
    );
    assert!(drawn.iter().any(|t| t == "least -0.40"), "{drawn:?}");
    // A value large against the step: the lower end snaps to the tick below it, which is
    // labelled, and no extra label is drawn.
    let svg = render_line_chart(&one_dip_damping(40.0, -8.0), &RenderOptions::default())
        .expect("renders");
    dump("large_unstable.svg", &svg);
    let drawn = texts(&svg);
    let lowest = tick_numbers(&drawn)
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    assert!(lowest <= -8.0, "lowest tick {lowest}: {drawn:?}");
    assert!(!drawn.iter().any(|t| t.starts_with("least")), "{drawn:?}");
}
