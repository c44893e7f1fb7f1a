//! The library's module structure, read from the `use` declarations and `crate::`/`super::`
//! paths of src/: top-level modules import only downward (the table [`LAYERS`], which
//! src/lib.rs documents), and no files form an import cycle, between top-level modules or
//! between sibling files inside one.
//!
//! A path is followed through `pub use` re-exports to the file that defines the item, so a
//! child using `super::Item` depends on the sibling that defines `Item`, not on the parent
//! module's file. A module root (`mod.rs`) re-exporting its children (`pub use child::Item`) is
//! the module's face, not a dependency, and does not count toward cycles.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod scan;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use scan::{Graph, analyze};

/// Top-level modules, lowest first, and the modules each imports (exactly: an unused entry is
/// an error too). `stability` and `plot` are leaves; `model` takes the multi-blade coordinates
/// from `stability::mbc`; `tui` runs and draws through `sweep::study` and reaches `analysis` only
/// through `sweep`.
#[rustfmt::skip]
const LAYERS: &[(&str, &[&str])] = &[
    ("stability", &[]),
    ("plot",      &[]),
    ("model",     &["stability"]),
    ("analysis",  &["model", "stability"]),
    ("sweep",     &["model", "analysis", "stability", "plot"]),
    ("fit",       &["model", "sweep", "plot"]),
    ("tui",       &["model", "stability", "sweep"]),
    ("cli",       &["model", "analysis", "sweep", "fit", "plot", "tui"]),
];

fn src_graph() -> Graph {
    analyze(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"))
}

/// Every import between two top-level modules, as "from -> to: file (path)" lines, that the
/// table does not allow.
fn upward_imports(graph: &Graph, layers: &[(&str, &[&str])]) -> Vec<String> {
    let allowed: BTreeMap<&str, &[&str]> = layers.iter().copied().collect();
    let mut bad = Vec::new();
    for edge in &graph.edges {
        let (Some(from), Some(to)) = (edge.from.first(), edge.to.first()) else {
            continue;
        };
        if from == to {
            continue;
        }
        match allowed.get(from.as_str()) {
            Some(may) if may.contains(&to.as_str()) => {}
            Some(_) => bad.push(format!(
                "{from} -> {to}: {} uses {}",
                edge.file, edge.written
            )),
            None => bad.push(format!("{from} is not in the table ({})", edge.file)),
        }
    }
    bad
}

#[test]
fn the_table_lists_every_top_level_module_once_and_is_ordered() {
    let graph = src_graph();
    let in_src: BTreeSet<&str> = graph
        .modules
        .iter()
        .filter_map(|m| m.first().map(String::as_str))
        .collect();
    let in_table: BTreeSet<&str> = LAYERS.iter().map(|(m, _)| *m).collect();
    assert_eq!(in_src, in_table, "top-level modules of src/ vs LAYERS");
    assert_eq!(in_table.len(), LAYERS.len(), "a module listed twice");
    // Each module may import only modules listed before it: the table is a layering.
    for (i, (module, may)) in LAYERS.iter().enumerate() {
        for m in *may {
            let j = LAYERS.iter().position(|(x, _)| x == m);
            assert!(
                j.is_some_and(|j| j < i),
                "{module} may import {m}, which is not below it"
            );
        }
    }
}

#[test]
fn top_level_modules_import_only_downward() {
    let graph = src_graph();
    assert!(
        graph.edges.len() > 100,
        "only {} imports found: the scanner is broken",
        graph.edges.len()
    );
    let bad = upward_imports(&graph, LAYERS);
    assert!(
        bad.is_empty(),
        "imports against LAYERS:\n{}",
        bad.join("\n")
    );
    // The table is tight: every allowed import is used (a stale entry would hide a change).
    let used: BTreeSet<(&str, &str)> = graph
        .edges
        .iter()
        .filter_map(|e| Some((e.from.first()?.as_str(), e.to.first()?.as_str())))
        .filter(|(a, b)| a != b)
        .collect();
    for (module, may) in LAYERS {
        for m in *may {
            assert!(
                used.contains(&(*module, *m)),
                "{module} may import {m} but does not: remove it from LAYERS (imports used: \
                 {used:?})"
            );
        }
    }
}

/// Cycles that exist and are owed a fix, each as the start of its line in the report: the test
/// fails on any other cycle, and on a listed one that is gone (remove it here then). None today.
const KNOWN_CYCLES: &[&str] = &[];

#[test]
fn no_module_cycle_between_files() {
    let cycles = src_graph().cycles();
    let unknown: Vec<&String> = cycles
        .iter()
        .filter(|c| !KNOWN_CYCLES.iter().any(|k| c.starts_with(k)))
        .collect();
    assert!(
        unknown.is_empty(),
        "import cycles between files of src/:\n{}",
        unknown
            .iter()
            .map(|c| c.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
    for known in KNOWN_CYCLES {
        assert!(
            cycles.iter().any(|c| c.starts_with(known)),
            "the cycle {known:?} is gone: remove it from KNOWN_CYCLES"
        );
    }
}

/// The checks find what they should on a tree made for the purpose.
#[test]
fn cycles_and_upward_imports_in_a_made_up_tree_are_found() {
    let dir = tempfile::tempdir().unwrap();
    let write = |path: &str, text: &str| {
        let path = dir.path().join(path);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
    };
    write("lib.rs", "//! root\npub mod low;\npub mod high;\n");
    write(
        "low/mod.rs",
        "mod a;\nmod b;\nmod c;\npub use a::Alpha;\npub use c::{Gamma as G, self};\n\
         /// a doc comment: use crate::high::Nothing;\npub struct Root;\n",
    );
    // a -> b -> a is a cycle; c uses the root's own item and a re-exported one (-> a).
    write(
        "low/a.rs",
        "use super::b::{Beta, deep::{self, Deeper}};\npub struct Alpha;\n",
    );
    write(
        "low/b.rs",
        "pub struct Beta;\nfn f() -> super::Alpha { let s = \"use crate::high::X;\"; \
         super::Alpha }\nfn g<'a>(x: &'a str) -> char { let _ = r#\"crate::high::Up\"#; '\\'' }\n\
         /* crate::high::Up /* nested */ crate::high::Up */\n#[cfg(test)]\nmod tests {\n    use super::*;\n}\n",
    );
    write(
        "low/c.rs",
        "use super::{Root, Alpha};\nuse crate::high::Up;\npub struct Gamma;\n",
    );
    write("high.rs", "use crate::low::G;\npub struct Up;\n");
    let graph = analyze(dir.path());
    let edges: BTreeSet<String> = graph
        .edges
        .iter()
        .map(|e| format!("{} -> {}", e.from.join("::"), e.to.join("::")))
        .collect();
    let expected: BTreeSet<String> = [
        "low::a -> low::b",
        "low::b -> low::a",
        "low::c -> low",
        "low::c -> low::a",
        "low::c -> high",
        "high -> low::c",
    ]
    .iter()
    .map(|s| (*s).to_string())
    .collect();
    assert_eq!(edges, expected);
    let cycles = graph.cycles();
    assert_eq!(cycles.len(), 2, "{cycles:?}");
    assert!(
        cycles
            .iter()
            .any(|c| c.starts_with("in the crate: high <-> low: ")
                && c.contains("high.rs uses crate::low::G")
                && c.contains("low/c.rs uses crate::high::Up")),
        "{cycles:?}"
    );
    assert!(
        cycles
            .iter()
            .any(|c| c.starts_with("in module low: a <-> b: ")),
        "{cycles:?}"
    );
    let bad = upward_imports(&graph, &[("low", &[]), ("high", &["low"])]);
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(bad[0].starts_with("low -> high: low/c.rs uses crate::high::Up"));
}

/// The module map in src/lib.rs (what `cargo doc` shows) is [`LAYERS`]: the same modules in
/// the same order, each with the same imports.
#[test]
fn the_module_map_in_lib_rs_is_the_table() {
    let lib =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs")).unwrap();
    let mut rows: Vec<(String, BTreeSet<String>)> = Vec::new();
    for line in lib.lines() {
        let Some(row) = line.strip_prefix("//! | [`") else {
            continue;
        };
        let module = row.split('`').next().unwrap().to_string();
        let imports = row
            .trim_end()
            .trim_end_matches('|')
            .rsplit('|')
            .next()
            .unwrap();
        let imports: BTreeSet<String> = if imports.contains("all of the above") {
            rows.iter().map(|(m, _)| m.clone()).collect()
        } else {
            // The backticked names before any parenthesis: `model`, `stability` (...).
            imports
                .split('(')
                .next()
                .unwrap()
                .split('`')
                .skip(1)
                .step_by(2)
                .map(str::to_string)
                .collect()
        };
        rows.push((module, imports));
    }
    let table: Vec<(String, BTreeSet<String>)> = LAYERS
        .iter()
        .map(|(m, may)| {
            (
                (*m).to_string(),
                may.iter().map(|s| (*s).to_string()).collect(),
            )
        })
        .collect();
    assert_eq!(rows, table, "src/lib.rs's module map vs LAYERS");
}

/// The modules of the results pipeline that only the study layer (`sweep::study`) may call from
/// the command line and the workstation: the store, the engine, the charts, the report and the
/// refinement.
const PIPELINE: &[&str] = &["store", "engine", "charts", "report", "refine"];

/// Whether the last segment of a path as written names a function (or a module used as a
/// path to one), not a type or a constant: types and constants cross the layer freely, calls
/// do not.
fn names_a_call(written: &str) -> bool {
    written
        .rsplit("::")
        .next()
        .and_then(|last| last.chars().next())
        .is_some_and(|c| c.is_ascii_lowercase())
}

/// Calls from `cli` and `tui` into the pipeline's modules other than through the study layer.
fn pipeline_calls_around_the_study(graph: &Graph) -> Vec<String> {
    graph
        .edges
        .iter()
        .filter(|e| matches!(e.from.first().map(String::as_str), Some("cli" | "tui")))
        .filter(|e| {
            // `sweep::running::engine`, `sweep::results::store`, ...: the pipeline's modules
            // sit in a room of `sweep`.
            e.to.first().is_some_and(|m| m == "sweep")
                && e.to.get(2).is_some_and(|m| PIPELINE.contains(&m.as_str()))
        })
        .filter(|e| names_a_call(&e.written))
        .map(|e| format!("{} calls {}", e.file, e.written))
        .collect()
}

#[test]
fn the_study_layer_is_the_only_caller_of_the_pipeline_from_the_cli_and_the_workstation() {
    let graph = src_graph();
    assert!(
        graph
            .modules
            .contains(&vec!["sweep".to_string(), "study".to_string()]),
        "src/sweep/study.rs is missing"
    );
    let bad = pipeline_calls_around_the_study(&graph);
    assert!(
        bad.is_empty(),
        "the command line and the workstation call the store, engine, charts, report or \
         refinement only through sweep::study:\n{}",
        bad.join("\n")
    );
}

/// Lines of code of a command file that are not argument definitions: comments, blank lines,
/// the clap `Args` struct (its fields and their doc comments) and the unit tests left out.
fn logic_lines(source: &str) -> usize {
    let code = scan::strip(source);
    let mut count = 0;
    let mut depth = 0_i32;
    let mut skipping: Option<i32> = None;
    let mut pending_skip = false;
    for line in code.lines() {
        let trimmed = line.trim();
        if skipping.is_none()
            && (trimmed.starts_with("#[derive(") && trimmed.contains("clap::Args")
                || trimmed.starts_with("#[cfg(test)]"))
        {
            pending_skip = true;
        }
        let opens = i32::try_from(line.matches('{').count()).unwrap();
        let closes = i32::try_from(line.matches('}').count()).unwrap();
        if pending_skip && opens > 0 {
            skipping = Some(depth);
            pending_skip = false;
        }
        depth += opens - closes;
        let in_skip = skipping.is_some() || pending_skip;
        if let Some(start) = skipping
            && depth <= start
        {
            skipping = None;
        }
        if !in_skip && !trimmed.is_empty() && !trimmed.starts_with("#[") {
            count += 1;
        }
    }
    count
}

/// The most lines of logic a command file may hold beyond its argument definitions (about 80:
/// read the arguments, call the library, print what it returned).
const COMMAND_LOGIC_LINES: usize = 80;

/// Command files over the limit, each with the most lines it may have until its logic moves
/// into the library (a ratchet: a file may shrink, never grow; remove it here once it is
/// under the limit). The reason is in the issue note: each is owed a library entry.
const COMMANDS_OVER_THE_LIMIT: &[(&str, usize)] = &[
    // Checks and describes each kind of file; owed: the descriptions beside the readers.
    ("check.rs", 120),
    // Runs the conversion per inflow model and writes its files; owed: a conversion study
    // in `analysis` (the simulation loop) and its writer.
    ("convert.rs", 291),
    // The fit's stdout table, outputs and model checks; owed: `fit::outputs`.
    ("fit.rs", 245),
    // Writes the state matrices (JSON, .npy); owed: the export in the library.
    ("linearize.rs", 123),
    // The vacuum-mode table; owed: its formatting beside `analysis::vacuum_modes`.
    ("modes.rs", 116),
];

#[test]
fn command_files_hold_little_logic_beyond_their_arguments() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/cli");
    let mut report = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        // The dispatch, the error type, the shared argument readers (`--set`, `--shard`) and
        // the progress display are not commands.
        if matches!(
            name.as_str(),
            "mod.rs" | "error.rs" | "overrides.rs" | "shard.rs" | "progress.rs"
        ) {
            continue;
        }
        let lines = logic_lines(&std::fs::read_to_string(&path).unwrap());
        let allowed = COMMANDS_OVER_THE_LIMIT
            .iter()
            .find(|(f, _)| *f == name)
            .map_or(COMMAND_LOGIC_LINES, |(_, n)| *n);
        if lines > allowed {
            report.push(format!(
                "src/cli/{name}: {lines} lines of logic (at most {allowed})"
            ));
        }
        if allowed > COMMAND_LOGIC_LINES && lines <= COMMAND_LOGIC_LINES {
            report.push(format!(
                "src/cli/{name}: {lines} lines, under the limit: remove it from COMMANDS_OVER_THE_LIMIT"
            ));
        }
    }
    assert!(report.is_empty(), "{}", report.join("\n"));
}

/// The line counter leaves out what it should on a made-up command file.
#[test]
fn logic_lines_leave_out_arguments_comments_and_tests() {
    let text = "//! doc\nuse x;\n\n/// The arguments.\n#[derive(Debug, clap::Args)]\npub struct A {\n    /// one\n    #[arg(long)]\n    pub a: f64,\n}\n\npub fn exec() {\n    let s = \"{ not a brace }\";\n    call(s);\n}\n#[cfg(test)]\nmod tests {\n    #[test]\n    fn t() {}\n}\n";
    // `use x;`, `pub fn exec() {`, `let s = ...;`, `call(s);`, `}`.
    assert_eq!(logic_lines(text), 5);
}
