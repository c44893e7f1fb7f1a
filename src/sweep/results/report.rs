//! `report.html`: one page per results directory, for a reviewer. Its first screen holds the
//! study (aircraft, sweep, points), the stability boundaries and the least-damping map; below
//! come the inputs, the point counts, failures with their reasons, a short summary of what
//! tracking reports (its tables folded), the timings with the run that computed the points,
//! every chart, and links to the data files. The charts are the SVG files beside the page
//! (relative links into `charts/`), so the page stays small; `[charts] inline_report = true`
//! embeds them as `data:` images instead, for one file to copy on its own. The page loads
//! nothing from the network and runs no script.
//!
//! The page is written from `summary.json`'s value, so fields the summary gains later (per-branch
//! tracking quality, say) appear without a change here: tracking entries are shown field by
//! field.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde_json::Value;

use super::store::{IDENTITY_FILE, MODES_FILE, POINTS_FILE, SUMMARY_FILE, write_atomic};

/// The report's file name inside a results directory.
pub const REPORT_FILE: &str = "report.html";

/// Most failures listed one by one (the rest are counted).
const MAX_FAILURE_ROWS: usize = 500;

/// Text with `&`, `<`, `>`, `"` and `'` escaped for HTML.
#[must_use]
pub fn escape_html(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Standard base64 (RFC 4648, with padding) of `bytes`: the inlined charts' encoding, the
/// same engine as the compact points store's vectors.
#[must_use]
pub fn base64(bytes: &[u8]) -> String {
    use base64::Engine as _;
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// A JSON scalar as a table cell shows it (numbers with up to 4 significant digits: shares,
/// MACs and dampings mean no more).
fn cell(value: &Value) -> String {
    match value {
        Value::Null => "-".to_owned(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => n.as_f64().map_or_else(|| n.to_string(), short_number),
        Value::String(s) => s.clone(),
        Value::Array(items) if items.iter().all(|v| !v.is_object() && !v.is_array()) => {
            items.iter().map(cell).collect::<Vec<_>>().join(", ")
        }
        // Pairs such as a branch's `components` ([name, share], ...): one `name share` each.
        Value::Array(items)
            if items.iter().all(|v| {
                v.as_array()
                    .is_some_and(|a| a.iter().all(|x| !x.is_object() && !x.is_array()))
            }) =>
        {
            items
                .iter()
                .map(|v| {
                    v.as_array()
                        .map(|a| a.iter().map(cell).collect::<Vec<_>>().join(" "))
                        .unwrap_or_default()
                })
                .collect::<Vec<_>>()
                .join("; ")
        }
        Value::Array(items) => format!("{} entries", items.len()),
        Value::Object(map) => map
            .iter()
            .map(|(k, v)| format!("{k} = {}", cell(v)))
            .collect::<Vec<_>>()
            .join(", "),
    }
}

fn short_number(x: f64) -> String {
    if x.fract() == 0.0 && x.abs() < 1e15 {
        return format!("{x:.0}");
    }
    let text = crate::plot::numbers::format_significant(x, 4);
    if text.contains('.') && !text.contains('e') {
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        text
    }
}

fn table(out: &mut String, header: &[&str], rows: &[Vec<String>]) {
    out.push_str("<table><thead><tr>");
    for h in header {
        let _ = write!(out, "<th>{}</th>", escape_html(h));
    }
    out.push_str("</tr></thead><tbody>");
    for row in rows {
        out.push_str("<tr>");
        for c in row {
            let _ = write!(out, "<td>{}</td>", escape_html(c));
        }
        out.push_str("</tr>");
    }
    out.push_str("</tbody></table>\n");
}

/// Most rows a list of records shows; the rest are counted.
const MAX_RECORD_ROWS: usize = 60;

/// A list of JSON records as a table under a caption: one column per field (`name` first),
/// at most [`MAX_RECORD_ROWS`] rows.
fn record_table(out: &mut String, caption: &str, items: &[Value]) {
    let mut columns: Vec<&str> = Vec::new();
    for item in items {
        if let Some(map) = item.as_object() {
            for key in map.keys() {
                if !columns.contains(&key.as_str()) {
                    columns.push(key);
                }
            }
        }
    }
    // The record's name leads (JSON objects come back with their keys sorted).
    if let Some(i) = columns.iter().position(|c| *c == "name") {
        let name = columns.remove(i);
        columns.insert(0, name);
    }
    let _ = writeln!(out, "<h4>{} ({})</h4>", escape_html(caption), items.len());
    let rows: Vec<Vec<String>> = items
        .iter()
        .take(MAX_RECORD_ROWS)
        .map(|item| columns.iter().map(|c| cell(&item[*c])).collect())
        .collect();
    let header: Vec<String> = columns.iter().map(|c| c.replace('_', " ")).collect();
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    table(out, &header, &rows);
    if items.len() > MAX_RECORD_ROWS {
        let _ = writeln!(
            out,
            "<p>and {} more (summary.json holds them all)</p>",
            items.len() - MAX_RECORD_ROWS
        );
    }
}

/// The charts' frequency window (`chart_window`, [`crate::sweep::results::chart_data::ChartWindow`]):
/// its top, how it was chosen, and the branches above it by name. Nothing when absent.
fn chart_window_section(out: &mut String, window: &Value) {
    let Some(rule) = window["rule"].as_str() else {
        return;
    };
    let above: Vec<&str> = window["above"]
        .as_array()
        .map(|a| a.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    let top = window["top"].as_f64().map(|t| {
        let unit = if window["unit"].as_str() == Some("hz") {
            " Hz"
        } else {
            "/rev"
        };
        format!(
            "{}{unit}",
            crate::sweep::results::chart_data::short_number(t)
        )
    });
    match top {
        None => {
            let _ = writeln!(
                out,
                "<p>The charts draw every rotor and wing branch ({}).</p>",
                escape_html(rule)
            );
        }
        Some(top) => {
            let left_out = if above.is_empty() {
                "Every rotor and wing branch reaches into it; none is left out.".to_owned()
            } else {
                format!(
                    "{} {} not drawn (every frequency above the window); they stay in \
                     <code>modes.csv</code> and <code>points.jsonl</code>: {}.",
                    above.len(),
                    if above.len() == 1 {
                        "branch is"
                    } else {
                        "branches are"
                    },
                    above
                        .iter()
                        .map(|a| format!("<code>{}</code>", escape_html(a)))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            };
            let _ = writeln!(
                out,
                "<p id=\"chart-window\">The frequency, damping, per-rev and root-locus charts draw \
                 the rotor and wing branches that reach {} or less ({}; <code>[charts] \
                 max_frequency_per_rev</code> or <code>max_frequency_hz</code> sets it). \
                 {left_out}</p>",
                escape_html(&top),
                escape_html(rule),
            );
        }
    }
}

/// A link target for `path` from `dir`: relative when inside it, else the absolute path.
fn link_from(dir: &Path, path: &Path) -> String {
    path.strip_prefix(dir)
        .map_or_else(|_| path.display().to_string(), |p| p.display().to_string())
}

/// Writes `report.html` into `dir` from the summary's JSON and the chart files, and returns
/// its path.
pub fn write_report(
    dir: &Path,
    summary: &Value,
    charts: &[PathBuf],
) -> Result<PathBuf, super::store::StoreError> {
    let html = render_report(dir, summary, charts);
    let path = dir.join(REPORT_FILE);
    write_atomic(&path, html.as_bytes())?;
    Ok(path)
}

/// The report page's HTML (see the module documentation).
#[must_use]
pub fn render_report(dir: &Path, summary: &Value, charts: &[PathBuf]) -> String {
    let inputs = &summary["inputs"];
    let sweep_file = inputs["sweep_file"].as_str().unwrap_or("sweep");
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <title>tiltsweep report: {}</title><style>{STYLE}</style></head><body>\n",
        escape_html(sweep_file)
    );
    let aircraft = inputs["aircraft"]["name"].as_str().unwrap_or("");
    let counts = &summary["counts"];
    let _ = writeln!(
        out,
        "<h1>Stability study <code>{}</code></h1><p class=\"study\">{}{} points ({} ok, {} \
         failed, {} missing), cases {}; sweep hash <code>{}</code>, written by tiltsweep {} \
         (results started by {})</p>",
        escape_html(sweep_file),
        if aircraft.is_empty() {
            String::new()
        } else {
            format!("<b>{}</b>: ", escape_html(aircraft))
        },
        cell(&counts["points"]),
        cell(&counts["ok"]),
        cell(&counts["failed"]),
        cell(&counts["missing"]),
        escape_html(
            &inputs["cases"]
                .as_array()
                .map(|c| c
                    .iter()
                    .map(|c| cell(&c["name"]))
                    .collect::<Vec<_>>()
                    .join(", "))
                .unwrap_or_default()
        ),
        escape_html(summary["sweep_hash"].as_str().unwrap_or("?")),
        escape_html(summary["crate_version"].as_str().unwrap_or("?")),
        escape_html(summary["results_version"].as_str().unwrap_or("?")),
    );
    let inline = inputs["charts"]["inline_report"].as_bool() == Some(true);
    // The first screen: the boundaries beside the least-damping map(s).
    out.push_str("<div class=\"first\"><div>\n");
    boundaries_section(&mut out, summary);
    out.push_str("</div><div>\n");
    for chart in charts.iter().filter(|c| is_map(c)) {
        chart_figure(&mut out, dir, chart, inline, "map");
    }
    out.push_str("</div></div>\n");
    out.push_str(
        "<nav><a href=\"#boundaries\">boundaries</a> · <a href=\"#inputs\">inputs</a> · \
         <a href=\"#counts\">counts</a> · <a href=\"#failures\">failures</a> · \
         <a href=\"#tracking\">tracking</a> · <a href=\"#timings\">timings</a> · \
         <a href=\"#charts\">charts</a> · <a href=\"#files\">data files</a></nav>\n",
    );

    // Inputs.
    out.push_str("<h2 id=\"inputs\">Inputs</h2>\n");
    let mut rows = vec![
        vec!["sweep file".to_owned(), sweep_file.to_owned()],
        vec!["aircraft".to_owned(), {
            let a = cell(&inputs["aircraft_file"]);
            if a == "-" {
                "inline [aircraft]".to_owned()
            } else {
                a
            }
        }],
    ];
    if let Some(map) = inputs["overrides"].as_object() {
        for (k, v) in map {
            rows.push(vec![format!("override {k}"), cell(v)]);
        }
    }
    if let Some(axes) = inputs["grid"]["axes"].as_array() {
        for axis in axes {
            let values = axis["values"].as_array().map_or(0, Vec::len);
            rows.push(vec![
                format!("axis {}", cell(&axis["name"])),
                format!("{values} values: {}", cell(&axis["values"])),
            ]);
        }
    }
    if let Some(cases) = inputs["cases"].as_array() {
        for case in cases {
            rows.push(vec![
                format!("case {}", cell(&case["name"])),
                match cell(&case["overrides"]) {
                    s if s.is_empty() => "no overrides".to_owned(),
                    s => s,
                },
            ]);
        }
    }
    rows.push(vec!["trim".to_owned(), cell(&inputs["trim"])]);
    rows.push(vec!["charts".to_owned(), cell(&inputs["charts"])]);
    rows.push(vec!["run".to_owned(), cell(&inputs["run"])]);
    table(&mut out, &["input", "value"], &rows);

    // Counts.
    out.push_str("<h2 id=\"counts\">Points</h2>\n");
    table(
        &mut out,
        &["points", "ok", "failed", "missing"],
        &[["points", "ok", "failed", "missing"]
            .iter()
            .map(|k| cell(&counts[*k]))
            .collect()],
    );

    // Failures.
    out.push_str("<h2 id=\"failures\">Failures</h2>\n");
    let failures = summary["failures"].as_array().cloned().unwrap_or_default();
    if failures.is_empty() {
        out.push_str("<p>No point failed.</p>\n");
    } else {
        let rows: Vec<Vec<String>> = failures
            .iter()
            .take(MAX_FAILURE_ROWS)
            .map(|f| {
                vec![
                    cell(&f["case"]),
                    cell(&f["coords"]),
                    cell(&f["stage"]),
                    cell(&f["reason"]),
                ]
            })
            .collect();
        table(&mut out, &["case", "point", "stage", "reason"], &rows);
        if failures.len() > MAX_FAILURE_ROWS {
            let _ = writeln!(
                out,
                "<p>... and {} more (all in summary.json).</p>",
                failures.len() - MAX_FAILURE_ROWS
            );
        }
    }

    // Tracking: a few lines per case, the tables folded.
    out.push_str("<h2 id=\"tracking\">Mode tracking</h2>\n");
    match summary["tracking"].as_array() {
        Some(cases) if !cases.is_empty() => {
            for case in cases {
                tracking_case(&mut out, case);
            }
        }
        _ => out.push_str("<p>The summary has no tracking report.</p>\n"),
    }

    // Timings.
    out.push_str("<h2 id=\"timings\">Timings</h2>\n");
    if let Some(map) = summary["timings"].as_object() {
        let rows: Vec<Vec<String>> = map
            .iter()
            .map(|(stage, t)| {
                vec![
                    stage.clone(),
                    cell(&t["total_s"]),
                    cell(&t["mean_s"]),
                    cell(&t["points"]),
                ]
            })
            .collect();
        table(
            &mut out,
            &["stage", "total (s)", "mean per point (s)", "points"],
            &rows,
        );
    }
    // The run that computed the points; a later run that computed none is shown after it.
    let run_rows = |run: &serde_json::Map<String, Value>| -> Vec<Vec<String>> {
        run.iter()
            .filter(|(k, _)| k.as_str() != "worker_busy_s")
            .map(|(k, v)| vec![k.replace('_', " "), cell(v)])
            .collect()
    };
    if let Some(run) = summary["computing_run"].as_object() {
        out.push_str("<h3>Last run that computed points</h3>\n");
        table(&mut out, &["quantity", "value"], &run_rows(run));
        if let Some(last) = summary["run"].as_object() {
            let _ = writeln!(
                out,
                "<p>The last run since computed nothing ({} evaluated, {} resumed, {} s).</p>",
                cell(&last["evaluated"]),
                cell(&last["resumed"]),
                cell(&last["wall_s"])
            );
        }
    } else if let Some(run) = summary["run"].as_object() {
        out.push_str("<h3>Last run</h3>\n");
        table(&mut out, &["quantity", "value"], &run_rows(run));
    }

    // Charts.
    let _ = writeln!(out, "<h2 id=\"charts\">Charts ({})</h2>", charts.len());
    chart_window_section(&mut out, &summary["chart_window"]);
    if !inline {
        out.push_str(
            "<p>The charts are the SVG files in <code>charts/</code> beside this page (<code>[charts] \
             inline_report = true</code> embeds them, for a page to copy on its own).</p>\n",
        );
    }
    for chart in charts {
        chart_figure(&mut out, dir, chart, inline, "chart");
    }

    // Data files.
    out.push_str("<h2 id=\"files\">Data files</h2>\n<ul>\n");
    for (file, what) in [
        (
            POINTS_FILE,
            "one record per point (inputs, trim, modes, timings)",
        ),
        (MODES_FILE, "one row per point and mode, tracked names"),
        (
            SUMMARY_FILE,
            "counts, failures, boundaries, tracking, timings",
        ),
        (IDENTITY_FILE, "the sweep's identity and resolved inputs"),
    ] {
        let _ = writeln!(
            out,
            "<li><a href=\"{file}\">{file}</a>: {}</li>",
            escape_html(what)
        );
    }
    out.push_str("</ul>\n</body></html>\n");
    out
}

/// True for a least-damping map's file (`map_*.svg`).
fn is_map(chart: &Path) -> bool {
    chart
        .file_name()
        .is_some_and(|n| n.to_string_lossy().starts_with("map_"))
}

/// One chart as a figure: a relative link to the SVG file, or its bytes inline.
fn chart_figure(out: &mut String, dir: &Path, chart: &Path, inline: bool, class: &str) {
    let name = chart
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().to_string());
    let href = escape_html(&link_from(dir, chart));
    let src = if inline {
        let Ok(bytes) = std::fs::read(chart) else {
            let _ = writeln!(
                out,
                "<p class=\"missing\">{} could not be read.</p>",
                escape_html(&name)
            );
            return;
        };
        format!("data:image/svg+xml;base64,{}", base64(&bytes))
    } else {
        href.clone()
    };
    let _ = writeln!(
        out,
        "<figure class=\"{class}\"><img alt=\"{alt}\" src=\"{src}\">\
         <figcaption><a href=\"{href}\">{alt}</a></figcaption></figure>",
        alt = escape_html(&name),
    );
}

/// The decimals a coordinate along grid axis `axis` means: the grid's, three more when
/// refined by bisection (a thousandth of the spacing), one more when interpolated.
fn coordinate_text(summary: &Value, axis: &str, value: f64, refined: bool) -> String {
    let values: Vec<f64> = summary["inputs"]["grid"]["axes"]
        .as_array()
        .and_then(|axes| axes.iter().find(|a| a["name"].as_str() == Some(axis)))
        .and_then(|a| a["values"].as_array())
        .map(|v| v.iter().filter_map(Value::as_f64).collect())
        .unwrap_or_default();
    let decimals = crate::plot::numbers::grid_decimals(&values);
    if refined {
        crate::plot::numbers::format_decimals(value, decimals + 3)
    } else {
        format!(
            "~{}",
            crate::plot::numbers::format_decimals(value, decimals + 1)
        )
    }
}

/// Most crossings the first screen's boundary table lists one by one; a study with more (a
/// study of many cases) shows each case and line's first instability there and folds the
/// full list below it.
const FIRST_SCREEN_BOUNDARIES: usize = 8;

/// The stability boundaries: one row per crossing, coordinates to what they resolve. With more
/// than [`FIRST_SCREEN_BOUNDARIES`] crossings, the table shows the first stable-to-unstable
/// crossing of each case and grid line (the least coordinate along the line) and every
/// crossing is in a folded table after it.
fn boundaries_section(out: &mut String, summary: &Value) {
    out.push_str("<h2 id=\"boundaries\">Stability boundaries</h2>\n");
    let boundaries = summary["boundaries"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    if boundaries.is_empty() {
        out.push_str("<p>No damping crosses zero on the grid.</p>\n");
        return;
    }
    let header = [
        "case",
        "mode",
        "line",
        "zero damping at (~ interpolated)",
        "",
        "damping at the bracket (1/s)",
    ];
    let rows: Vec<Vec<String>> = boundaries
        .iter()
        .map(|b| boundary_row(summary, b))
        .collect();
    if rows.len() <= FIRST_SCREEN_BOUNDARIES {
        table(out, &header, &rows);
        return;
    }
    let firsts = first_instabilities(&boundaries);
    let _ = writeln!(
        out,
        "<p>{} crossings of zero damping; below, the first instability of each case and line \
         ({} rows), then every crossing.</p>",
        rows.len(),
        firsts.len()
    );
    let first_rows: Vec<Vec<String>> = firsts.iter().map(|&k| rows[k].clone()).collect();
    table(out, &header, &first_rows);
    let _ = writeln!(
        out,
        "<details><summary>all {} crossings</summary>",
        rows.len()
    );
    table(out, &header, &rows);
    out.push_str("</details>\n");
}

/// Indices into `boundaries` of each (case, line)'s first stable-to-unstable crossing: the one
/// of least coordinate along the line, in the order the cases and lines first appear.
fn first_instabilities(boundaries: &[Value]) -> Vec<usize> {
    let mut firsts: Vec<(String, usize)> = Vec::new();
    for (k, b) in boundaries.iter().enumerate() {
        if b["direction"].as_str() != Some("stable_to_unstable") {
            continue;
        }
        let Some(x) = b["coordinate"].as_f64() else {
            continue;
        };
        let key = format!("{}|{}", b["case"], b["line"]);
        match firsts.iter_mut().find(|(name, _)| *name == key) {
            Some((_, best)) => {
                if boundaries[*best]["coordinate"]
                    .as_f64()
                    .is_some_and(|old| x < old)
                {
                    *best = k;
                }
            }
            None => firsts.push((key, k)),
        }
    }
    firsts.into_iter().map(|(_, k)| k).collect()
}

/// One crossing as a row of the boundary table.
fn boundary_row(summary: &Value, b: &Value) -> Vec<String> {
    let refined = b["refined"].as_bool() == Some(true);
    let axis = b["axis"].as_str().unwrap_or("");
    vec![
        cell(&b["case"]),
        cell(&b["mode"]),
        cell(&b["line"]),
        format!(
            "{axis} {}",
            b["coordinate"].as_f64().map_or_else(
                || "-".to_owned(),
                |v| coordinate_text(summary, axis, v, refined)
            )
        ),
        match b["direction"].as_str() {
            Some("unstable_to_stable") => "restabilizes".to_owned(),
            Some("stable_to_unstable") => "goes unstable".to_owned(),
            _ => cell(&b["direction"]).replace('_', " "),
        },
        b["damping_per_s"].as_array().map_or_else(
            || cell(&b["damping_per_s"]),
            |pair| {
                pair.iter()
                    .filter_map(Value::as_f64)
                    .map(|d| crate::plot::numbers::format_significant(d, 3))
                    .collect::<Vec<_>>()
                    .join(" to ")
            },
        ),
    ]
}

/// One case's tracking in a few lines (branches, round-off branches in one line, the
/// lowest MAC, joins and the checks' findings), its tables folded below.
fn tracking_case(out: &mut String, case: &Value) {
    let _ = writeln!(out, "<h3>{}</h3>", escape_html(&cell(&case["case"])));
    let branches = case["branches"].as_array().cloned().unwrap_or_default();
    let roundoff: Vec<&Value> = branches
        .iter()
        .filter(|b| b["roundoff"].as_bool() == Some(true))
        .collect();
    let physical: Vec<&Value> = branches
        .iter()
        .filter(|b| b["roundoff"].as_bool() != Some(true))
        .collect();
    let lowest = physical
        .iter()
        .filter_map(|b| Some((b["lowest_mac"].as_f64()?, b["name"].as_str().unwrap_or(""))))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    let joins: u64 = physical.iter().filter_map(|b| b["joins"].as_u64()).sum();
    let count = |key: &str| case[key].as_array().map_or(0, Vec::len);
    let _ = writeln!(
        out,
        "<ul class=\"tracking\"><li>{} physical branches{}</li>\
         <li>{}</li><li>{} fragments joined; {} disagreements between grid lines, {} close \
         approaches (veerings), {} weak matches</li></ul>",
        physical.len(),
        lowest.map_or_else(String::new, |(mac, name)| format!(
            "; the lowest MAC of a match is {} (<code>{}</code>)",
            crate::plot::numbers::format_significant(mac, 2),
            escape_html(name)
        )),
        if roundoff.is_empty() {
            "no round-off branch".to_owned()
        } else {
            format!(
                "{} round-off branches (multipliers at round-off or decaying more than \
                 exp(-20) per rev: not physical, left out of the charts and boundaries)",
                roundoff.len()
            )
        },
        joins,
        count("disagreements"),
        count("close_approaches"),
        count("weak_matches"),
    );
    out.push_str("<details><summary>tracking detail</summary>\n");
    let mut rows = Vec::new();
    let mut lists: Vec<(String, Vec<Value>)> = Vec::new();
    if let Some(map) = case.as_object() {
        for (key, value) in map {
            if key == "case" {
                continue;
            }
            match value {
                Value::Array(items) if items.iter().any(Value::is_object) => {
                    let items = if key == "branches" {
                        physical.iter().map(|b| (*b).clone()).collect()
                    } else {
                        items.clone()
                    };
                    rows.push(vec![key.replace('_', " "), items.len().to_string()]);
                    lists.push((key.clone(), items));
                }
                other => rows.push(vec![key.replace('_', " "), cell(other)]),
            }
        }
    }
    table(out, &["quantity", "value"], &rows);
    for (key, items) in &lists {
        record_table(out, &key.replace('_', " "), items);
    }
    out.push_str("</details>\n");
}

const STYLE: &str = "body{font-family:sans-serif;margin:1.5em auto;max-width:1100px;\
padding:0 1em;color:#1a1a1a;background:#fff}h1{font-size:1.5em}h2{border-bottom:1px solid #ccc;\
margin-top:1.6em}table{border-collapse:collapse;margin:0.5em 0;font-size:0.9em}\
th,td{border:1px solid #ccc;padding:0.25em 0.6em;text-align:left;vertical-align:top}\
th{background:#f2f2f2}figure{margin:1em 0}figure img{max-width:100%;height:auto;\
border:1px solid #ddd}code{background:#f4f4f4;padding:0 0.2em}nav{margin:0.5em 0}\
.missing{color:#b00}.first{display:flex;flex-wrap:wrap;gap:1em;align-items:flex-start}\
.first>div{flex:1 1 480px;min-width:0}.first figure.map img{max-height:62vh;width:auto}\
.first h2{margin-top:0.4em}.study{margin:0.2em 0}details{margin:0.4em 0}";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        for (plain, encoded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), encoded);
        }
    }

    #[test]
    fn many_crossings_show_each_lines_first_instability_and_fold_the_rest() {
        let crossing = |case: &str, x: f64, direction: &str| {
            serde_json::json!({
                "case": case, "mode": "wing.beam", "line": "tilt_deg = 90", "axis": "speed_knots",
                "coordinate": x, "direction": direction, "damping_per_s": [0.1, -0.1],
            })
        };
        let few: Vec<Value> = (0..FIRST_SCREEN_BOUNDARIES)
            .map(|k| crossing(&format!("c{k}"), 300.0, "stable_to_unstable"))
            .collect();
        let mut out = String::new();
        boundaries_section(&mut out, &serde_json::json!({ "boundaries": few }));
        assert!(!out.contains("<details>"), "{out}");
        assert_eq!(out.matches("<tr>").count(), FIRST_SCREEN_BOUNDARIES + 1);
        // Two cases with five crossings each, one restabilizing: the first screen has the
        // least "goes unstable" coordinate of each case.
        let mut many = Vec::new();
        for case in ["a", "b"] {
            for x in [420.0, 310.0, 360.0, 500.0] {
                many.push(crossing(case, x, "stable_to_unstable"));
            }
            many.push(crossing(case, 200.0, "unstable_to_stable"));
        }
        assert_eq!(first_instabilities(&many), vec![1, 6]);
        let mut out = String::new();
        boundaries_section(&mut out, &serde_json::json!({ "boundaries": many }));
        let (first_screen, folded) = out
            .split_once("<details>")
            .expect("the full list is folded");
        assert!(first_screen.contains("10 crossings"), "{first_screen}");
        assert_eq!(first_screen.matches("<tr>").count(), 3, "{first_screen}");
        assert!(first_screen.contains("310") && !first_screen.contains("420"));
        assert_eq!(folded.matches("<tr>").count(), 11, "{folded}");
    }

    #[test]
    fn html_is_escaped() {
        assert_eq!(escape_html("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }

    #[test]
    fn tracked_branches_are_a_table_with_their_quality() {
        let branches: Vec<Value> = (0..MAX_RECORD_ROWS + 2)
            .map(|k| {
                serde_json::json!({
                    "name": format!("wing.q{k}"),
                    "components": [["wing.q1", 0.75], ["xi_1reg", 0.25]],
                    "lowest_mac": 0.91,
                    "reassignments": k,
                })
            })
            .collect();
        let mut out = String::new();
        record_table(&mut out, "branches", &branches);
        assert!(
            out.contains(
                "<th>name</th><th>components</th><th>lowest mac</th><th>reassignments</th>"
            ),
            "{out}"
        );
        assert!(out.contains("<td>wing.q1 0.75; xi_1reg 0.25</td>"), "{out}");
        assert!(out.contains("<td>wing.q3</td>"), "{out}");
        assert!(!out.contains(&format!("wing.q{MAX_RECORD_ROWS}<")), "{out}");
        assert!(out.contains("and 2 more"), "{out}");
    }
}
