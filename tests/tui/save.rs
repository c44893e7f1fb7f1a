//! Saving a study from the workstation: the sweep file's comments and layout survive an edit,
//! an unedited study is written back byte for byte, and an existing file is never replaced
//! without a `y`.
#![allow(clippy::unwrap_used)]

use crate::support::sweep_on_baseline;
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use std::path::Path;
use tiltsweep::sweep::input::spec::SweepSpec;
use tiltsweep::sweep::results::store::sweep_hash;
use tiltsweep::tui::app::{App, Effect, Message, Notice, PromptKind};
use tiltsweep::tui::setup::{Field, Setup};

/// A sweep file with comments everywhere a user puts them: above tables, after values, in
/// inline tables' cases, and a key order of its own.
const COMMENTED: &str = "\
# A study of my own: header comment.
# Second line of it.

[grid]
# the tilt axis, every 30 deg
tilt_deg = { start = 0, stop = 90, step = 30 }   # trailing tilt comment
speed_ratio = { values = [0.2, 0.4] } # speed comment

# Two cases.
[[case]]
name = \"wake bending\" # the paper's
overrides = { \"inflow.model\" = \"peters_he\", \"inflow.wake_bending\" = 1.0 }

[[case]]
name = \"uniform\"
overrides = { \"inflow.model\" = \"uniform\" }

[overrides]
\"rotor.rotor_speed_rad_s\" = 48.0 # rotor speed comment

[trim]
thrust_over_solidity = 0.08 # trim comment

[run]
jobs = 2 # threads comment
";

fn commented() -> (String, Setup) {
    let text = sweep_on_baseline(COMMENTED);
    let setup = Setup::from_text(&text, "mine.toml", Path::new(".")).unwrap();
    (text, setup)
}

fn saved_spec(text: &str) -> SweepSpec {
    SweepSpec::parse(text, "saved.toml", Path::new(".")).unwrap()
}

#[test]
fn an_unedited_study_is_saved_byte_for_byte() {
    let (text, setup) = commented();
    assert_eq!(setup.to_sweep_text().unwrap(), text);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = root.join("sweeps/default.toml");
    let setup = Setup::from_file(&path).unwrap();
    assert_eq!(
        setup.to_sweep_text().unwrap(),
        std::fs::read_to_string(&path).unwrap()
    );
}

#[test]
fn edits_keep_every_comment_and_the_key_order() {
    let (original, mut setup) = commented();
    setup.set(Field::Tilt, "0:90:45").unwrap();
    setup.set(Field::Speed, "0.25").unwrap();
    setup.set(Field::RotorSpeed, "44").unwrap();
    setup.set(Field::WakeBending, "1.5").unwrap();
    setup.set(Field::ThrustTarget, "0.07").unwrap();
    setup.set(Field::Threads, "1").unwrap();
    setup.set(Field::WingTorsionStiffness, "500000").unwrap();
    let text = setup.to_sweep_text().unwrap();
    // Every comment of the file is still there, in the same order.
    let comments = |t: &str| -> Vec<String> {
        t.lines()
            .filter_map(|l| l.find('#').map(|i| l[i..].trim().to_string()))
            .collect()
    };
    assert_eq!(comments(&text), comments(&original), "{text}");
    // The edited values sit where the file had them, with their trailing comments.
    for line in [
        "tilt_deg = { start = 0, stop = 90, step = 45 }   # trailing tilt comment",
        "speed_ratio = { values = [0.25] } # speed comment",
        "\"rotor.rotor_speed_rad_s\" = 44.0 # rotor speed comment",
        "thrust_over_solidity = 0.07 # trim comment",
        "jobs = 1 # threads comment",
        "\"inflow.wake_bending\" = 1.5",
    ] {
        assert!(text.contains(line), "{line:?} not in\n{text}");
    }
    // A key the file did not have is added to its table, once.
    assert_eq!(text.matches("wing.modes.2.stiffness").count(), 1, "{text}");
    // The tables keep their order.
    let order: Vec<usize> = ["[grid]", "[[case]]", "[overrides]", "[trim]", "[run]"]
        .iter()
        .map(|h| text.find(h).unwrap())
        .collect();
    assert!(order.windows(2).all(|w| w[0] < w[1]), "{text}");
    // And the saved file means what the workstation shows.
    assert_eq!(sweep_hash(&saved_spec(&text)), sweep_hash(setup.spec()));
}

#[test]
fn cases_are_kept_as_written_and_new_ones_added() {
    let (_, mut setup) = commented();
    setup
        .set(Field::Cases, "uniform, momentum, wake bending")
        .unwrap();
    let text = setup.to_sweep_text().unwrap();
    assert!(
        text.contains("name = \"wake bending\" # the paper's"),
        "{text}"
    );
    let uniform = text.find("name = \"uniform\"").unwrap();
    let momentum = text.find("name = \"momentum\"").unwrap();
    let wake = text.find("name = \"wake bending\"").unwrap();
    assert!(uniform < momentum && momentum < wake, "{text}");
    let spec = saved_spec(&text);
    assert_eq!(spec.cases.len(), 3);
    assert_eq!(sweep_hash(&spec), sweep_hash(setup.spec()));
    // Cases written inline stay inline.
    let inline = sweep_on_baseline(
        "case = [{ name = \"u\", overrides = { \"inflow.model\" = \"uniform\" } }] # inline\n\
         [grid]\ntilt_deg = { values = [0] }\nspeed_ratio = { values = [0.2] }\n\
         [trim]\nthrust_over_solidity = 0.08\n",
    );
    let mut setup = Setup::from_text(&inline, "inline.toml", Path::new(".")).unwrap();
    setup.set(Field::Cases, "u, peters_he").unwrap();
    let text = setup.to_sweep_text().unwrap();
    assert!(text.contains("case = [{ name = \"u\""), "{text}");
    assert!(text.contains("# inline"), "{text}");
    assert_eq!(saved_spec(&text).cases.len(), 2);
}

#[test]
fn the_built_in_study_saves_with_its_comments_and_aircraft() {
    let mut setup = Setup::default_study().unwrap();
    setup.set(Field::Tilt, "0:90:45").unwrap();
    let text = setup.to_sweep_text().unwrap();
    assert!(text.starts_with("# The default study"), "{text}");
    assert!(text.contains("[aircraft.rotor]"), "{text}");
    assert!(
        text.contains("tilt_deg = { start = 0, stop = 90, step = 45 }"),
        "{text}"
    );
    assert_eq!(sweep_hash(&saved_spec(&text)), sweep_hash(setup.spec()));
}

fn key(code: KeyCode) -> Message {
    Message::Key(KeyEvent::new(code, KeyModifiers::NONE))
}

/// Presses `s`, replaces the proposed file name by `name` and presses Enter.
fn save_as(app: &mut App, name: &str) -> Vec<Effect> {
    app.update(key(KeyCode::Char('s')));
    let len = app.prompt.as_ref().unwrap().buffer.len();
    for _ in 0..len {
        app.update(key(KeyCode::Backspace));
    }
    for c in name.chars() {
        app.update(key(KeyCode::Char(c)));
    }
    app.update(key(KeyCode::Enter))
}

#[test]
fn an_existing_file_is_replaced_only_after_a_yes() {
    let dir = tempfile::tempdir().unwrap();
    let opened = dir.path().join("mine.toml");
    std::fs::write(&opened, sweep_on_baseline(COMMENTED)).unwrap();
    let mut app = App::new(Setup::from_file(&opened).unwrap());
    // The proposal is a new file beside the opened one.
    app.update(key(KeyCode::Char('s')));
    assert_eq!(
        app.prompt.as_ref().unwrap().buffer,
        dir.path().join("mine-edited.toml").display().to_string()
    );
    app.update(key(KeyCode::Esc));
    // The opened file's own name: a question, no effect.
    let name = opened.display().to_string();
    assert!(save_as(&mut app, &name).is_empty());
    assert_eq!(
        app.prompt.as_ref().map(|p| p.kind),
        Some(PromptKind::ConfirmOverwrite)
    );
    // Anything but y keeps the file, and says so.
    app.update(key(KeyCode::Char('n')));
    assert!(app.update(key(KeyCode::Enter)).is_empty());
    assert!(app.prompt.is_none());
    assert!(
        matches!(&app.notice, Some(Notice::Info(t)) if t.contains("not saved") && t.contains("mine.toml")),
        "{:?}",
        app.notice
    );
    // Esc keeps it too.
    assert!(save_as(&mut app, &name).is_empty());
    assert!(app.update(key(KeyCode::Esc)).is_empty());
    assert!(app.pending_overwrite.is_none());
    // y overwrites.
    assert!(save_as(&mut app, &name).is_empty());
    app.update(key(KeyCode::Char('y')));
    let effects = app.update(key(KeyCode::Enter));
    assert!(
        matches!(effects.as_slice(), [Effect::Save { path, overwrite: true, .. }] if *path == opened),
        "{effects:?}"
    );
    // A new name needs no question.
    let fresh = dir.path().join("fresh.toml").display().to_string();
    let effects = save_as(&mut app, &fresh);
    assert!(
        matches!(effects.as_slice(), [Effect::Save { overwrite: false, text, .. }] if text.contains("# trailing tilt comment")),
        "{effects:?}"
    );
}

/// The workstation's fields are validated as a sweep file: the speed field takes the ranges of
/// the sweep's speed axis in its unit (the ranges `point` and `convert` share).
#[test]
fn the_speed_and_tilt_fields_share_the_command_line_ranges() {
    let knots = sweep_on_baseline(
        "[grid]\ntilt_deg = { values = [90] }\nspeed_knots = { values = [100, 200] }\n\
         [trim]\nthrust_over_solidity = 0.08\n",
    );
    let mut setup = Setup::from_text(&knots, "knots.toml", Path::new(".")).unwrap();
    let err = setup.set(Field::Speed, "100, 700").unwrap_err().to_string();
    assert!(
        err.contains("knots.toml: grid.speed_knots[1] = 700") && err.contains("[0, 660] kt"),
        "{err}"
    );
    setup.set(Field::Speed, "150, 250").unwrap();
    // 250 kt with a slow rotor is beyond V/(Omega R) = 3.
    let err = setup.set(Field::RotorSpeed, "10").unwrap_err().to_string();
    assert!(
        err.contains("V/(Omega R) = ") && err.contains("[0, 3]"),
        "{err}"
    );
    let (_, mut setup) = commented();
    let err = setup.set(Field::Speed, "0.2, 3.5").unwrap_err().to_string();
    assert!(
        err.contains("grid.speed_ratio[1] = 3.5") && err.contains("[0, 3]"),
        "{err}"
    );
    let err = setup.set(Field::Tilt, "0, 150").unwrap_err().to_string();
    assert!(
        err.contains("grid.tilt_deg[1] = 150") && err.contains("[-10, 100] deg"),
        "{err}"
    );
    let err = setup.set(Field::Threads, "100000").unwrap_err().to_string();
    assert!(
        err.contains("run.jobs = 100000") && err.contains("[1, 256]"),
        "{err}"
    );
}
