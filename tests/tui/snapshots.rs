//! Snapshot tests of the workstation: the app is driven with synthetic key events and synthetic
//! worker results, and the screen (ratatui's TestBackend) is compared with reviewed snapshots.
#![allow(clippy::unwrap_used)]

use crate::support::sweep_on_baseline;
use crate::support::synthetic::mode_report;
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use std::collections::BTreeMap;
use tiltsweep::sweep::results::store::sweep_hash;
use tiltsweep::sweep::running::engine::Progress;
use tiltsweep::sweep::running::record::{ModeReport, PointOutcome, PointRecord, TrimRecord};
use tiltsweep::tui::app::{App, ChartAxis, Effect, Message, Notice, RunState};
use tiltsweep::tui::setup::Setup;
use tiltsweep::tui::view::view;
use tiltsweep::tui::worker::{Generational, WorkerEvent, point_keys};

fn key(code: KeyCode) -> Message {
    Message::Key(KeyEvent::new(code, KeyModifiers::NONE))
}

fn type_text(app: &mut App, text: &str) {
    for c in text.chars() {
        app.update(key(KeyCode::Char(c)));
    }
}

/// Replaces the selected field's text by `text` (Enter, clear, type, Enter).
fn edit_field(app: &mut App, text: &str) -> Vec<Effect> {
    app.update(key(KeyCode::Enter));
    let len = app.prompt.as_ref().unwrap().buffer.len();
    for _ in 0..len {
        app.update(key(KeyCode::Backspace));
    }
    type_text(app, text);
    app.update(key(KeyCode::Enter))
}

/// The default study cut down to 4 tilts x 2 speeds x 2 cases by editing its setup fields.
fn small_app() -> App {
    let mut app = App::new(Setup::default_study().unwrap());
    for _ in 0..6 {
        app.update(key(KeyCode::Down)); // to "tilt (deg)"
    }
    edit_field(&mut app, "0:90:30");
    app.update(key(KeyCode::Down)); // to "speed"
    edit_field(&mut app, "0.2, 0.4");
    app
}

fn draw(app: &App) -> Terminal<TestBackend> {
    let mut terminal = Terminal::new(TestBackend::new(120, 36)).unwrap();
    terminal.draw(|frame| view(app, frame)).unwrap();
    terminal
}

/// A synthetic mode.
fn mode(label: &str, frequency_hz: f64, damping_per_s: f64, share: f64) -> ModeReport {
    let omega = 2.0 * std::f64::consts::PI * frequency_hz;
    ModeReport {
        dominant_states: vec![(label.into(), share), ("beta_0".into(), 1.0 - share)],
        label_share: share,
        ..mode_report(
            label,
            frequency_hz,
            omega / 48.0,
            damping_per_s,
            damping_per_s / damping_per_s.hypot(omega),
        )
    }
}

/// A synthetic record of point `id`: wing bending loses damping with tilt and speed and goes
/// unstable at the highest tilt and speed.
fn record(app: &App, id: usize) -> PointRecord {
    let grid = &app.setup.spec().grid;
    let point = grid.point(id);
    let tilt = point.tilt_deg;
    let mu = point.speed.value;
    PointRecord {
        sweep_hash: sweep_hash(app.setup.spec()),
        case: point.case_name.clone(),
        index: point.index.clone(),
        coords: point.coords(),
        outcome: PointOutcome::Ok {
            trim: TrimRecord {
                collective_deg: 10.0 + tilt / 10.0,
                cyclic_cos_deg: 0.0,
                cyclic_sin_deg: 0.0,
                thrust_coefficient: 0.00712,
                coning_deg: 2.0,
                inflow_mean: 0.05,
                iterations: 4,
                residual_norm: 1e-10,
                extras: BTreeMap::new(),
            },
            modes: vec![
                mode(
                    "wing.q1",
                    2.0 + tilt / 90.0,
                    1.0 - tilt / 60.0 * mu * 2.0,
                    0.8,
                ),
                mode("beta_1c", 6.0 - 2.0 * mu, 4.0 + tilt / 30.0, 0.9),
            ],
            timings_s: BTreeMap::new(),
            warm_start: Vec::new(),
            floquet: None,
        },
    }
}

fn worker(app: &App, value: WorkerEvent) -> Message {
    Message::Worker(Generational {
        generation: app.generation,
        value,
    })
}

fn start_run(app: &mut App) {
    let effects = app.update(key(KeyCode::Char('r')));
    assert!(
        matches!(effects.as_slice(), [Effect::Run(_)]),
        "{effects:?} {:?}",
        app.notice
    );
    let total = app.records.len();
    app.update(worker(app, WorkerEvent::Started { total, reused: 0 }));
}

fn deliver(app: &mut App, ids: impl Iterator<Item = usize>) {
    let keys = point_keys(app.setup.spec());
    for id in ids {
        let message = worker(
            app,
            WorkerEvent::Point {
                id,
                key: keys[id].clone(),
                record: Box::new(record(app, id)),
            },
        );
        app.update(message);
    }
}

#[test]
fn setup_screen() {
    let app = small_app();
    assert_eq!(app.setup.spec().grid.len(), 16);
    insta::assert_snapshot!("setup", draw(&app).backend());
}

#[test]
fn running_screen() {
    let mut app = small_app();
    start_run(&mut app);
    deliver(&mut app, 0..6);
    let message = worker(
        &app,
        WorkerEvent::Progress(Progress {
            done: 6,
            total: 16,
            failures: 0,
            elapsed_s: 3.0,
            rate_per_s: 2.0,
        }),
    );
    app.update(message);
    insta::assert_snapshot!("running", draw(&app).backend());
}

/// The worker's `Finished` for the 16-point sweep: every point evaluated, none failed.
fn finish_run(app: &mut App) {
    let message = worker(
        app,
        WorkerEvent::Finished {
            evaluated: 16,
            failed: 0,
            wall_s: 8.0,
            cancelled: false,
        },
    );
    app.update(message);
}

/// The small sweep run to its end: every point delivered, then the worker's `Finished`.
fn finished_app() -> App {
    let mut app = small_app();
    start_run(&mut app);
    deliver(&mut app, 0..16);
    finish_run(&mut app);
    app
}

#[test]
fn finished_and_cursor_moved() {
    let mut app = finished_app();
    assert!(matches!(app.run, RunState::Finished { .. }));
    insta::assert_snapshot!("finished", draw(&app).backend());

    // Tab to the charts, move the cursor to the highest tilt and speed: the unstable point.
    app.update(key(KeyCode::Tab));
    for _ in 0..3 {
        app.update(key(KeyCode::Char('l')));
    }
    app.update(key(KeyCode::Char('k')));
    assert_eq!((app.cursor.tilt, app.cursor.speed), (3, 1));
    app.update(key(KeyCode::Char('a')));
    insta::assert_snapshot!("cursor_moved", draw(&app).backend());
}

#[test]
fn help_screen() {
    let mut app = small_app();
    app.update(key(KeyCode::Char('?')));
    assert!(app.help);
    insta::assert_snapshot!("help", draw(&app).backend());
    app.update(key(KeyCode::Char('x')));
    assert!(!app.help);
}

#[test]
fn error_screen() {
    let mut app = small_app();
    app.update(key(KeyCode::Up)); // back to "tilt (deg)"
    // Step 0 is refused with the file, key and value; the prompt stays open.
    let effects = edit_field(&mut app, "0:90:0");
    assert!(effects.is_empty());
    assert!(app.prompt.is_some());
    insta::assert_snapshot!("error", draw(&app).backend());
}

#[test]
fn terminal_too_small() {
    let app = small_app();
    let mut terminal = Terminal::new(TestBackend::new(60, 20)).unwrap();
    terminal.draw(|frame| view(&app, frame)).unwrap();
    insta::assert_snapshot!("too_small", terminal.backend());
}

#[test]
fn stale_results_are_dropped_after_an_edit() {
    let mut app = small_app();
    start_run(&mut app);
    let old_generation = app.generation;
    deliver(&mut app, 0..2);
    // Edit the rotor speed while running: the run is cancelled, a new generation begins.
    app.update(key(KeyCode::Up));
    app.update(key(KeyCode::Up));
    app.update(key(KeyCode::Up));
    app.update(key(KeyCode::Up));
    app.update(key(KeyCode::Up));
    app.update(key(KeyCode::Up)); // rotor speed
    let effects = edit_field(&mut app, "45");
    assert!(
        matches!(effects.as_slice(), [Effect::Cancel]),
        "{effects:?}"
    );
    assert_eq!(app.generation, old_generation + 1);
    assert!(app.records.iter().all(Option::is_none));
    // A result of the old generation arrives late and is dropped.
    let late = record(&app, 3);
    app.update(Message::Worker(Generational {
        generation: old_generation,
        value: WorkerEvent::Point {
            id: 3,
            key: "old".into(),
            record: Box::new(late),
        },
    }));
    assert!(app.records.iter().all(Option::is_none));
    // ...but kept for reuse under its input key.
    assert!(app.cache.contains_key("old"));
}

#[test]
fn prompts_produce_export_and_save_effects() {
    let mut app = small_app();
    app.update(key(KeyCode::Char('e')));
    let effects = app.update(key(KeyCode::Enter));
    assert!(
        matches!(effects.as_slice(), [Effect::Export(dir)] if dir.as_os_str() == "tiltsweep-charts")
    );
    app.update(key(KeyCode::Char('s')));
    let effects = app.update(key(KeyCode::Enter));
    let [
        Effect::Save {
            path,
            text,
            overwrite: false,
        },
    ] = effects.as_slice()
    else {
        panic!("{effects:?}");
    };
    assert_eq!(path.as_os_str(), "study.toml");
    let saved = tiltsweep::sweep::input::spec::SweepSpec::parse(
        text,
        "study.toml",
        std::path::Path::new("."),
    )
    .unwrap();
    assert_eq!(sweep_hash(&saved), sweep_hash(app.setup.spec()));
    assert!(matches!(
        app.update(key(KeyCode::Char('q'))).as_slice(),
        [Effect::Quit]
    ));
}

#[test]
fn a_one_value_tilt_axis_is_charted_along_speed() {
    let study = |tilts: &str| {
        sweep_on_baseline(&format!(
            "[grid]\ntilt_deg = {{ values = [{tilts}] }}\nspeed_ratio = {{ values = [0.2, 0.4] }}\n\
             [trim]\nthrust_over_solidity = 0.08\n"
        ))
    };
    // Airplane mode only: the charts run along speed, and `a` says why it stays there.
    let mut app = App::new(
        Setup::from_text(&study("90"), "airplane.toml", std::path::Path::new(".")).unwrap(),
    );
    assert_eq!(app.axis, ChartAxis::Speed);
    app.update(key(KeyCode::Char('a')));
    assert_eq!(app.axis, ChartAxis::Speed);
    match &app.notice {
        Some(Notice::Info(text)) => assert_eq!(
            text,
            "tilt_deg has one value (90): the charts stay along speed_ratio"
        ),
        other => panic!("no notice: {other:?}"),
    }
    // Two tilts: along tilt first, and `a` turns to speed and back.
    let mut app = App::new(
        Setup::from_text(
            &study("0, 90"),
            "conversion.toml",
            std::path::Path::new("."),
        )
        .unwrap(),
    );
    assert_eq!(app.axis, ChartAxis::Tilt);
    app.update(key(KeyCode::Char('a')));
    assert_eq!(app.axis, ChartAxis::Speed);
    app.update(key(KeyCode::Char('a')));
    assert_eq!(app.axis, ChartAxis::Tilt);
}

#[test]
fn parameter_axes_are_reached_with_brackets() {
    let text = sweep_on_baseline(
        "[grid]\ntilt_deg = { values = [0, 90] }\nspeed_ratio = { values = [0.2] }\n\
         [[grid.parameter]]\nkey = \"rotor.rotor_speed_rad_s\"\nvalues = [44.0, 48.0, 52.0]\n\
         [trim]\nthrust_over_solidity = 0.08\n",
    );
    let mut app =
        App::new(Setup::from_text(&text, "param.toml", std::path::Path::new(".")).unwrap());
    assert_eq!(app.parameter_combinations(), 3);
    assert_eq!(app.cursor_index(), vec![0, 0, 0]);
    app.update(key(KeyCode::Char(']')));
    app.update(key(KeyCode::Char(']')));
    assert_eq!(app.cursor_index(), vec![0, 0, 2]);
    app.update(key(KeyCode::Char(']')));
    assert_eq!(app.cursor_index(), vec![0, 0, 0]);
    app.update(key(KeyCode::Char('[')));
    let id = app.cursor_id().unwrap();
    let point = app.setup.spec().grid.point(id);
    assert_eq!(
        point.parameters,
        vec![("rotor.rotor_speed_rad_s".to_string(), 52.0)]
    );
}

/// The screen as plain text, one line per row.
fn screen_text(terminal: &Terminal<TestBackend>) -> String {
    let buffer = terminal.backend().buffer();
    let width = buffer.area.width as usize;
    buffer
        .content
        .chunks(width)
        .map(|row| {
            row.iter()
                .map(ratatui::buffer::Cell::symbol)
                .collect::<String>()
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn legend_marks_the_mode_selected_in_the_table_in_its_chart_colour() {
    let mut app = finished_app();
    // Before the mode table has the focus nothing is marked.
    assert!(!screen_text(&draw(&app)).contains("> ──"));
    for _ in 0..3 {
        app.update(key(KeyCode::Tab));
    }
    app.update(key(KeyCode::Char('j')));
    let selected = app.selected_branch().unwrap().to_owned();
    let terminal = draw(&app);
    let text = screen_text(&terminal);
    assert!(text.contains(&format!("> ── {selected}")), "{text}");
    // The legend's colour is the SVG palette colour of the branch's style.
    let style = app.styles.get(&selected).unwrap().style;
    let rgb = style.colour.colour();
    let buffer = terminal.backend().buffer();
    let width = buffer.area.width as usize;
    let row = text
        .lines()
        .position(|l| l.contains(&format!("> ── {selected}")))
        .unwrap();
    let column = text
        .lines()
        .nth(row)
        .unwrap()
        .chars()
        .position(|c| c == '>')
        .unwrap();
    let cell = &buffer.content[row * width + column];
    assert_eq!(cell.fg, ratatui::style::Color::Rgb(rgb.0, rgb.1, rgb.2));
}

/// The names of the twenty synthetic modes of [`many_modes_record`]: the sixteenth
/// (`wing.torsion_mode`, index 15) is the one unstable mode.
const MANY: [&str; 20] = [
    "beta_0",
    "beta_1reg",
    "beta_1prog",
    "xi_0",
    "xi_1reg",
    "xi_1prog",
    "wing.q1",
    "wing.q2",
    "wing.q3",
    "wing.q4",
    "wing.q5",
    "wing.q6",
    "wing.q7",
    "wing.q8",
    "wing.q9",
    "wing.torsion_mode",
    "wing.q11",
    "wing.q12",
    "wing.q13",
    "wing.q14",
];

/// A record of point `id` with twenty modes in ascending frequency, the sixteenth unstable.
fn many_modes_record(app: &App, id: usize) -> PointRecord {
    let mut record = record(app, id);
    if let PointOutcome::Ok { modes, .. } = &mut record.outcome {
        *modes = MANY
            .iter()
            .enumerate()
            .map(|(k, label)| {
                let damping = if k == 15 { -2.0 } else { 0.5 + 0.1 * k as f64 };
                mode(label, 1.0 + k as f64, damping, 0.8)
            })
            .collect();
    }
    record
}

/// The small study run to its end with twenty modes at every point, the mode table focused.
fn many_modes_app() -> App {
    let mut app = small_app();
    start_run(&mut app);
    let keys = point_keys(app.setup.spec());
    for (id, key) in keys.iter().enumerate().take(16) {
        let message = worker(
            &app,
            WorkerEvent::Point {
                id,
                key: key.clone(),
                record: Box::new(many_modes_record(&app, id)),
            },
        );
        app.update(message);
    }
    finish_run(&mut app);
    for _ in 0..3 {
        app.update(key(KeyCode::Tab));
    }
    app
}

fn draw_at(app: &App, width: u16, height: u16) -> Terminal<TestBackend> {
    let mut terminal = Terminal::new(TestBackend::new(width, height)).unwrap();
    terminal.draw(|frame| view(app, frame)).unwrap();
    terminal
}

#[test]
fn the_mode_table_scrolls_to_its_sixteenth_row() {
    let mut app = many_modes_app();
    for _ in 0..15 {
        app.update(key(KeyCode::Down));
    }
    assert_eq!(app.mode_row, 15);
    assert_eq!(app.selected_branch(), Some("wing.torsion_mode"));
    for (width, height, name) in [
        (80, 24, "modes_row16_80x24"),
        (120, 35, "modes_row16_120x35"),
    ] {
        let terminal = draw_at(&app, width, height);
        let text = screen_text(&terminal);
        let row = text
            .lines()
            .find(|l| l.contains("wing.torsion_mode") && l.contains("-2.000"))
            .unwrap_or_else(|| panic!("{width}x{height}: the selected row is not shown\n{text}"));
        assert!(
            row.contains("wing.torsion_mode"),
            "the name is not cut: {row}"
        );
        assert!(text.contains("row 16 of 20"), "{text}");
        insta::assert_snapshot!(name, terminal.backend());
    }
    // Paging: PageUp goes back ten rows, Home to the first, End to the last.
    app.update(key(KeyCode::PageUp));
    assert_eq!(app.mode_row, 5);
    app.update(key(KeyCode::End));
    assert_eq!(app.mode_row, 19);
    app.update(key(KeyCode::Home));
    assert_eq!(app.mode_row, 0);
    app.update(key(KeyCode::PageDown));
    assert_eq!(app.mode_row, 10);
}

#[test]
fn the_mode_table_sorts_least_damped_first_and_keeps_the_selection() {
    let mut app = many_modes_app();
    for _ in 0..15 {
        app.update(key(KeyCode::Down));
    }
    app.update(key(KeyCode::Char('o')));
    // The unstable mode leads and stays selected.
    assert_eq!(app.mode_row, 0);
    assert_eq!(app.selected_branch(), Some("wing.torsion_mode"));
    let id = app.cursor_id().unwrap();
    let order = app.mode_order(id);
    assert_eq!(order[0], 15);
    let record = app.records[id].as_ref().unwrap();
    let dampings: Vec<f64> = order
        .iter()
        .map(|&k| record.modes()[k].damping_per_s)
        .collect();
    assert!(dampings.windows(2).all(|w| w[0] <= w[1]), "{dampings:?}");
    let text = screen_text(&draw_at(&app, 80, 24));
    assert!(text.contains("least damped first"), "{text}");
    app.update(key(KeyCode::Char('o')));
    assert_eq!(app.mode_row, 15);
}

#[test]
fn the_compact_layout_shows_map_chart_and_table() {
    let app = many_modes_app();
    let text = screen_text(&draw_at(&app, 80, 24));
    assert!(text.contains("Least damping"), "the map\n{text}");
    assert!(text.contains("damping (1/s) (f)"), "one chart\n{text}");
    assert!(text.contains("Modes at tilt"), "the table\n{text}");
    // The legend below the chart names the branches in full (the longest name too).
    assert!(text.contains("─ beta_1reg@0.39/rev"), "{text}");
}
