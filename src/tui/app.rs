//! The workstation's state, its messages and `update` (The Elm Architecture): `update` changes
//! the model and returns the [`Effect`]s the runtime must carry out (start or cancel a run,
//! export, save, quit); it never blocks and never touches the terminal.

use super::setup::{Field, Setup, format_number};
use super::worker::{Generational, RunRequest, WorkerEvent};
use crate::stability::row_major::multi_index;
use crate::stability::tracking::TrackingOptions;
use crate::sweep::results::chart_data::ModeStyles;
use crate::sweep::results::tracked::{TrackedSweep, track_sweep};
use crate::sweep::running::engine::Progress;
use crate::sweep::running::record::PointRecord;
use crate::sweep::study::sweep_hash;
use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

/// The panes, in Tab order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pane {
    /// Study setup.
    Setup,
    /// Frequency and damping charts.
    Charts,
    /// The least-damping map.
    Map,
    /// The mode table of the cursor's point.
    Modes,
}

impl Pane {
    fn next(self) -> Self {
        match self {
            Pane::Setup => Pane::Charts,
            Pane::Charts => Pane::Map,
            Pane::Map => Pane::Modes,
            Pane::Modes => Pane::Setup,
        }
    }
    fn previous(self) -> Self {
        match self {
            Pane::Setup => Pane::Modes,
            Pane::Charts => Pane::Setup,
            Pane::Map => Pane::Charts,
            Pane::Modes => Pane::Map,
        }
    }
}

/// The axis the charts run along.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChartAxis {
    /// Pylon tilt (grid axis 0).
    Tilt,
    /// Flight speed (grid axis 1).
    Speed,
}

impl ChartAxis {
    /// The grid axis index.
    #[must_use]
    pub fn index(self) -> usize {
        match self {
            ChartAxis::Tilt => 0,
            ChartAxis::Speed => 1,
        }
    }

    /// The other axis.
    #[must_use]
    pub fn other(self) -> Self {
        match self {
            ChartAxis::Tilt => ChartAxis::Speed,
            ChartAxis::Speed => ChartAxis::Tilt,
        }
    }

    /// Values of this axis on `grid` (0 when the grid has no such axis).
    fn values_on(self, grid: &crate::sweep::input::grid::Grid) -> usize {
        grid.axes.get(self.index()).map_or(0, |a| a.values.len())
    }

    /// `self`, or the other axis where `self` has a single value on `grid` and the other has
    /// several (a chart along one value is one point: an airplane-mode study at tilt 90 deg
    /// only is read along speed).
    #[must_use]
    pub fn usable_on(self, grid: &crate::sweep::input::grid::Grid) -> Self {
        if self.values_on(grid) <= 1 && self.other().values_on(grid) > 1 {
            self.other()
        } else {
            self
        }
    }
}

/// A point of the grid: case, tilt index, speed index and the values of the parameter axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Cursor {
    /// Case index.
    pub case: usize,
    /// Tilt index.
    pub tilt: usize,
    /// Speed index.
    pub speed: usize,
    /// Combination of the parameter axes' values (axes 2.., the last one fastest), 0 when the
    /// sweep has none.
    pub parameters: usize,
}

/// What a text prompt is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PromptKind {
    /// Editing a setup field.
    Edit(Field),
    /// The directory to export SVG charts to.
    Export,
    /// The file to save the study to.
    Save,
    /// The file to save to exists: `y` overwrites it, anything else keeps it.
    ConfirmOverwrite,
}

/// A line of text being typed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Prompt {
    /// What it is for.
    pub kind: PromptKind,
    /// The text so far.
    pub buffer: String,
}

/// The state of the run.
#[derive(Clone, Debug, PartialEq)]
pub enum RunState {
    /// Nothing run for this generation yet.
    Idle,
    /// Running.
    Running {
        /// Points in all.
        total: usize,
        /// Points reused from earlier runs.
        reused: usize,
        /// The engine's latest progress.
        progress: Option<Progress>,
    },
    /// The run ended.
    Finished {
        /// Points evaluated.
        evaluated: usize,
        /// Failed points (evaluated or reused).
        failed: usize,
        /// Points reused.
        reused: usize,
        /// Wall-clock seconds.
        wall_s: f64,
        /// True when cancelled.
        cancelled: bool,
    },
}

/// A message to the user in the status line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Notice {
    /// Information.
    Info(String),
    /// An error.
    Error(String),
}

/// What the runtime must do after an update.
#[derive(Clone, Debug)]
pub enum Effect {
    /// Start a run (cancelling any running one).
    Run(RunRequest),
    /// Cancel the running run.
    Cancel,
    /// Export the SVG charts into a directory.
    Export(PathBuf),
    /// Write the study to a sweep file.
    Save {
        /// The file.
        path: PathBuf,
        /// The sweep text.
        text: String,
        /// True when the user confirmed that an existing file is replaced; otherwise the
        /// file must not exist.
        overwrite: bool,
    },
    /// Leave the workstation.
    Quit,
}

/// Everything that can happen to the workstation.
#[derive(Clone, Debug)]
pub enum Message {
    /// A key was pressed.
    Key(KeyEvent),
    /// The worker reported.
    Worker(Generational<WorkerEvent>),
    /// An export finished: the files written, or why not.
    Exported(Result<Vec<PathBuf>, String>),
    /// An export is under way: the charts written so far and the seconds since it began.
    ExportProgress {
        /// SVG files in the export directory so far.
        written: usize,
        /// Seconds since the export began.
        elapsed_s: f64,
    },
    /// A save finished: the file, or why not.
    Saved(Result<PathBuf, String>),
    /// The terminal was resized: only draw again.
    Redraw,
}

/// The order of the mode table's rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModeSort {
    /// The point's own order (by frequency, as the record lists its modes).
    Record,
    /// Least damped first (unstable modes at the top), round-off modes last.
    LeastDampedFirst,
}

/// Rows moved by PageUp and PageDown in the mode table.
pub const MODE_PAGE: usize = 10;

/// The workstation's state.
#[derive(Debug)]
pub struct App {
    /// The study.
    pub setup: Setup,
    /// Generation of the study: bumped by every edit that changes it.
    pub generation: u64,
    /// Records of the current generation by flat point id.
    pub records: Vec<Option<PointRecord>>,
    /// Records of every run so far by input key (for reuse).
    pub cache: HashMap<String, PointRecord>,
    /// Modes tracked across the grid (after a run finished).
    pub tracked: Option<TrackedSweep>,
    /// The run.
    pub run: RunState,
    /// The grid cursor.
    pub cursor: Cursor,
    /// The charts' axis.
    pub axis: ChartAxis,
    /// The focused pane.
    pub focus: Pane,
    /// The selected setup field.
    pub field: usize,
    /// The selected row of the mode table (a position in [`App::mode_order`]).
    pub mode_row: usize,
    /// The order of the mode table's rows.
    pub mode_sort: ModeSort,
    /// Whether the charts' legend is shown (on a small terminal it takes the chart's place).
    pub legend: bool,
    /// In the compact layout (below 120 x 32), whether the one chart shown is the frequency
    /// chart (else damping).
    pub compact_frequency: bool,
    /// The export under way: its directory, charts written so far and seconds since it began.
    pub exporting: Option<(PathBuf, usize, f64)>,
    /// An open prompt.
    pub prompt: Option<Prompt>,
    /// Whether the key help is shown.
    pub help: bool,
    /// The latest notice.
    pub notice: Option<Notice>,
    /// The branches seen and how each is drawn (the same assignment as the SVG charts once the
    /// run is tracked).
    pub styles: ModeStyles,
    /// Default export directory.
    pub export_dir: String,
    /// The existing file a save waits to be allowed to overwrite.
    pub pending_overwrite: Option<PathBuf>,
}

impl App {
    /// A workstation on `setup`.
    #[must_use]
    pub fn new(setup: Setup) -> Self {
        let n = setup.spec().grid.len();
        let axis = ChartAxis::Tilt.usable_on(&setup.spec().grid);
        Self {
            setup,
            generation: 0,
            records: vec![None; n],
            cache: HashMap::new(),
            tracked: None,
            run: RunState::Idle,
            cursor: Cursor::default(),
            axis,
            focus: Pane::Setup,
            field: 0,
            mode_row: 0,
            mode_sort: ModeSort::Record,
            legend: true,
            compact_frequency: false,
            exporting: None,
            prompt: None,
            help: false,
            notice: None,
            styles: ModeStyles::new(),
            export_dir: "tiltsweep-charts".into(),
            pending_overwrite: None,
        }
    }

    /// True while a run of the current generation is going.
    #[must_use]
    pub fn is_running(&self) -> bool {
        matches!(self.run, RunState::Running { .. })
    }

    /// The grid index of the cursor's point (over all axes).
    #[must_use]
    pub fn cursor_index(&self) -> Vec<usize> {
        let grid = &self.setup.spec().grid;
        let mut index = vec![0; grid.axes.len()];
        index[0] = self.cursor.tilt;
        if index.len() > 1 {
            index[1] = self.cursor.speed;
        }
        if index.len() > 2 {
            let parameter_shape: Vec<usize> = grid.shape()[2..].to_vec();
            index[2..].copy_from_slice(&multi_index(self.cursor.parameters, &parameter_shape));
        }
        index
    }

    /// Number of combinations of the parameter axes' values (1 when there are none).
    #[must_use]
    pub fn parameter_combinations(&self) -> usize {
        self.setup
            .spec()
            .grid
            .axes
            .iter()
            .skip(2)
            .map(|a| a.values.len())
            .product()
    }

    /// The flat id of the cursor's point.
    #[must_use]
    pub fn cursor_id(&self) -> Option<usize> {
        self.setup
            .spec()
            .grid
            .id_of(self.cursor.case, &self.cursor_index())
    }

    /// The label of mode `mode` of point `id`: tracked across the grid when available, else
    /// the point's own.
    #[must_use]
    pub fn mode_label(&self, id: usize, mode: usize) -> Option<&str> {
        if let Some(label) = self.tracked.as_ref().and_then(|t| t.label(id, mode)) {
            return Some(label);
        }
        self.records
            .get(id)?
            .as_ref()?
            .modes()
            .get(mode)
            .map(|m| m.label.as_str())
    }

    /// Points done of the current generation, and how many of them failed.
    #[must_use]
    pub fn done_and_failed(&self) -> (usize, usize) {
        let done = self.records.iter().flatten().count();
        let failed = self.records.iter().flatten().filter(|r| !r.is_ok()).count();
        (done, failed)
    }

    fn clamp_cursor(&mut self) {
        let grid = &self.setup.spec().grid;
        self.axis = self.axis.usable_on(grid);
        let shape = grid.shape();
        self.cursor.case = self.cursor.case.min(grid.cases.len().saturating_sub(1));
        self.cursor.tilt = self.cursor.tilt.min(shape[0].saturating_sub(1));
        self.cursor.speed = self
            .cursor
            .speed
            .min(shape.get(1).map_or(0, |n| n.saturating_sub(1)));
        self.cursor.parameters = self
            .cursor
            .parameters
            .min(self.parameter_combinations().saturating_sub(1));
    }

    /// Adds a point's modes to the branches (point-local names until the run is tracked).
    fn assign_colours(&mut self, id: usize) {
        let Some(record) = self.records.get(id).and_then(Option::as_ref) else {
            return;
        };
        let mut styles = std::mem::take(&mut self.styles);
        styles.add_point(id, record, &|id, k| {
            self.mode_label(id, k).map(str::to_owned)
        });
        styles.assign();
        self.styles = styles;
    }

    fn retrack(&mut self) {
        self.tracked = track_sweep(
            &self.setup.spec().grid,
            &self.records,
            &TrackingOptions::default(),
        )
        .ok();
        self.styles = ModeStyles::of_records(&self.records, &|id, k| {
            self.mode_label(id, k).map(str::to_owned)
        });
    }

    /// The record's mode indices of point `id` in the mode table's order ([`ModeSort`]).
    #[must_use]
    pub fn mode_order(&self, id: usize) -> Vec<usize> {
        let Some(record) = self.records.get(id).and_then(Option::as_ref) else {
            return Vec::new();
        };
        let modes = record.modes();
        let mut order: Vec<usize> = (0..modes.len()).collect();
        if self.mode_sort == ModeSort::LeastDampedFirst {
            let roundoff = |k: usize| {
                self.tracked
                    .as_ref()
                    .map_or(modes[k].multiplier_at_roundoff, |t| t.is_roundoff(id, k))
            };
            order.sort_by(|&a, &b| {
                roundoff(a)
                    .cmp(&roundoff(b))
                    .then(modes[a].damping_per_s.total_cmp(&modes[b].damping_per_s))
            });
        }
        order
    }

    /// The record's index of the mode selected in the mode table, at the cursor's point.
    #[must_use]
    pub fn selected_mode(&self) -> Option<usize> {
        let id = self.cursor_id()?;
        self.mode_order(id).get(self.mode_row).copied()
    }

    /// The branch of the mode selected in the mode table, at the cursor's point.
    #[must_use]
    pub fn selected_branch(&self) -> Option<&str> {
        let id = self.cursor_id()?;
        self.mode_label(id, self.selected_mode()?)
    }

    /// Starts a new generation after the study changed: results in flight become stale.
    fn new_generation(&mut self, effects: &mut Vec<Effect>) {
        if self.is_running() {
            effects.push(Effect::Cancel);
        }
        self.generation += 1;
        self.records = vec![None; self.setup.spec().grid.len()];
        self.tracked = None;
        self.run = RunState::Idle;
        self.clamp_cursor();
    }

    fn run_request(&self) -> RunRequest {
        RunRequest {
            generation: self.generation,
            spec: Arc::new(self.setup.spec().clone()),
            base_dir: self.setup.base_dir.clone(),
            cache: Arc::new(self.cache.clone()),
        }
    }

    /// Applies a message; returns what the runtime must do.
    pub fn update(&mut self, message: Message) -> Vec<Effect> {
        let mut effects = Vec::new();
        match message {
            Message::Key(key) => self.key(key, &mut effects),
            Message::Worker(event) => self.worker(event),
            Message::ExportProgress { written, elapsed_s } => {
                if let Some(job) = self.exporting.as_mut() {
                    job.1 = written;
                    job.2 = elapsed_s;
                }
            }
            Message::Exported(Ok(files)) => {
                self.exporting = None;
                let dir = files
                    .first()
                    .and_then(|f| f.parent())
                    .map_or_else(String::new, |d| d.display().to_string());
                self.notice = Some(Notice::Info(format!(
                    "exported {} SVG charts to {dir}",
                    files.len()
                )));
            }
            Message::Saved(Ok(path)) => {
                self.notice = Some(Notice::Info(format!(
                    "saved the study to {}",
                    path.display()
                )));
            }
            Message::Exported(Err(e)) | Message::Saved(Err(e)) => {
                self.exporting = None;
                self.notice = Some(Notice::Error(e));
            }
            Message::Redraw => {}
        }
        effects
    }

    fn worker(&mut self, event: Generational<WorkerEvent>) {
        if event.generation != self.generation {
            // Stale: the study changed since this run started, and nothing of it is shown. A
            // finished point is still a correct result for its input key, so it is kept for
            // reuse (a later run with the same inputs for that point takes it).
            if let WorkerEvent::Point { key, record, .. } = event.value {
                self.cache.insert(key, *record);
            }
            return;
        }
        match event.value {
            WorkerEvent::Started { total, reused } => {
                self.run = RunState::Running {
                    total,
                    reused,
                    progress: None,
                };
            }
            WorkerEvent::Point { id, key, record } => {
                if let Some(slot) = self.records.get_mut(id) {
                    self.cache.insert(key, (*record).clone());
                    *slot = Some(*record);
                    self.assign_colours(id);
                }
            }
            WorkerEvent::Progress(p) => {
                if let RunState::Running { progress, .. } = &mut self.run {
                    *progress = Some(p);
                }
            }
            WorkerEvent::Finished {
                evaluated,
                failed: _,
                wall_s,
                cancelled,
            } => {
                let reused = match self.run {
                    RunState::Running { reused, .. } => reused,
                    _ => 0,
                };
                let (_, failed) = self.done_and_failed();
                self.run = RunState::Finished {
                    evaluated,
                    failed,
                    reused,
                    wall_s,
                    cancelled,
                };
                self.retrack();
            }
            WorkerEvent::Error(e) => {
                self.notice = Some(Notice::Error(format!("run stopped: {e}")));
                self.run = RunState::Idle;
            }
        }
    }

    fn key(&mut self, key: KeyEvent, effects: &mut Vec<Effect>) {
        if key.kind == KeyEventKind::Release {
            return;
        }
        if key.modifiers.contains(KeyModifiers::CONTROL) && key.code == KeyCode::Char('c') {
            effects.push(Effect::Quit);
            return;
        }
        if self.prompt.is_some() {
            self.prompt_key(key, effects);
            return;
        }
        if self.help {
            // Any key closes the help; q still quits.
            self.help = false;
            if key.code == KeyCode::Char('q') {
                effects.push(Effect::Quit);
            }
            return;
        }
        match key.code {
            KeyCode::Char('q') => effects.push(Effect::Quit),
            KeyCode::Char('?') => self.help = true,
            KeyCode::Tab => self.focus = self.focus.next(),
            KeyCode::BackTab => self.focus = self.focus.previous(),
            KeyCode::Char('r') => {
                self.notice = None;
                // A rerun is a new generation (results of a run still going become stale);
                // records already computed come back from the cache as reused.
                self.generation += 1;
                self.records = vec![None; self.setup.spec().grid.len()];
                self.tracked = None;
                effects.push(Effect::Run(self.run_request()));
                self.run = RunState::Running {
                    total: self.records.len(),
                    reused: 0,
                    progress: None,
                };
            }
            KeyCode::Esc => {
                if self.is_running() {
                    effects.push(Effect::Cancel);
                    self.notice = Some(Notice::Info("cancelling the run".into()));
                } else {
                    self.notice = None;
                }
            }
            KeyCode::Char('a') => {
                let grid = &self.setup.spec().grid;
                let other = self.axis.other();
                if other.usable_on(grid) == other {
                    self.axis = other;
                } else if let (Some(one), Some(along)) = (
                    grid.axes.get(other.index()),
                    grid.axes.get(self.axis.index()),
                ) {
                    self.notice = Some(Notice::Info(format!(
                        "{} has one value ({}): the charts stay along {}",
                        one.name,
                        one.values
                            .first()
                            .map_or_else(String::new, |v| format_number(*v)),
                        along.name
                    )));
                }
            }
            KeyCode::Char(']') => {
                let n = self.parameter_combinations();
                self.cursor.parameters = (self.cursor.parameters + 1) % n.max(1);
            }
            KeyCode::Char('[') => {
                let n = self.parameter_combinations().max(1);
                self.cursor.parameters = (self.cursor.parameters + n - 1) % n;
            }
            KeyCode::Char('o') => {
                // Keep the selected mode selected in the new order.
                let selected = self.selected_mode();
                self.mode_sort = match self.mode_sort {
                    ModeSort::Record => ModeSort::LeastDampedFirst,
                    ModeSort::LeastDampedFirst => ModeSort::Record,
                };
                if let (Some(id), Some(mode)) = (self.cursor_id(), selected) {
                    self.mode_row = self
                        .mode_order(id)
                        .iter()
                        .position(|&k| k == mode)
                        .unwrap_or(0);
                }
            }
            KeyCode::Char('g') => self.legend = !self.legend,
            KeyCode::Char('f') => self.compact_frequency = !self.compact_frequency,
            KeyCode::Char('c') => {
                let cases = self.setup.spec().grid.cases.len().max(1);
                self.cursor.case = (self.cursor.case + 1) % cases;
            }
            KeyCode::Char('e') => {
                self.prompt = Some(Prompt {
                    kind: PromptKind::Export,
                    buffer: self.export_dir.clone(),
                });
            }
            KeyCode::Char('s') => {
                // A new file by default (the opened one is never the default): the opened
                // file's stem with `-edited`, numbered until the name is free.
                let default = new_study_name(&self.setup.file);
                self.prompt = Some(Prompt {
                    kind: PromptKind::Save,
                    buffer: default,
                });
            }
            KeyCode::Enter if self.focus == Pane::Setup => {
                let field = Field::ALL[self.field];
                self.prompt = Some(Prompt {
                    kind: PromptKind::Edit(field),
                    buffer: self.setup.text(field).to_string(),
                });
            }
            code => self.navigate(code),
        }
    }

    fn navigate(&mut self, code: KeyCode) {
        let page = MODE_PAGE as isize;
        let (dx, dy): (isize, isize) = match code {
            KeyCode::Left | KeyCode::Char('h') => (-1, 0),
            KeyCode::Right | KeyCode::Char('l') => (1, 0),
            KeyCode::Up | KeyCode::Char('k') => (0, -1),
            KeyCode::Down | KeyCode::Char('j') => (0, 1),
            KeyCode::PageUp => (0, -page),
            KeyCode::PageDown => (0, page),
            KeyCode::Home => (0, isize::MIN / 2),
            KeyCode::End => (0, isize::MAX / 2),
            _ => return,
        };
        if dy.abs() > 1 && self.focus != Pane::Modes && self.focus != Pane::Setup {
            // Paging moves the table's selection (and the setup's), not the grid cursor.
            return;
        }
        let step = |i: usize, d: isize, n: usize| -> usize {
            i.saturating_add_signed(d).min(n.saturating_sub(1))
        };
        match self.focus {
            Pane::Setup => self.field = step(self.field, dy, Field::ALL.len()),
            Pane::Modes => {
                let n = self
                    .cursor_id()
                    .and_then(|id| self.records[id].as_ref())
                    .map_or(0, |r| r.modes().len());
                self.mode_row = step(self.mode_row, dy, n);
            }
            Pane::Charts | Pane::Map => {
                let shape = self.setup.spec().grid.shape();
                self.cursor.tilt = step(self.cursor.tilt, dx, shape[0]);
                // The map draws speed upwards: Up raises the speed.
                self.cursor.speed =
                    step(self.cursor.speed, -dy, shape.get(1).copied().unwrap_or(1));
            }
        }
    }

    fn prompt_key(&mut self, key: KeyEvent, effects: &mut Vec<Effect>) {
        let Some(prompt) = self.prompt.as_mut() else {
            return;
        };
        match key.code {
            KeyCode::Esc => {
                if self.prompt.as_ref().map(|p| p.kind) == Some(PromptKind::ConfirmOverwrite) {
                    self.cancel_overwrite();
                }
                self.prompt = None;
            }
            KeyCode::Backspace => {
                prompt.buffer.pop();
            }
            KeyCode::Char(c) => prompt.buffer.push(c),
            KeyCode::Enter => {
                let Some(prompt) = self.prompt.take() else {
                    return;
                };
                match prompt.kind {
                    PromptKind::Edit(field) => {
                        let before = sweep_hash(self.setup.spec());
                        match self.setup.set(field, &prompt.buffer) {
                            Ok(()) => {
                                self.notice = None;
                                if sweep_hash(self.setup.spec()) != before
                                    || self.records.len() != self.setup.spec().grid.len()
                                {
                                    self.new_generation(effects);
                                }
                            }
                            Err(e) => {
                                self.notice = Some(Notice::Error(e.to_string()));
                                self.prompt = Some(prompt);
                            }
                        }
                    }
                    PromptKind::Export => {
                        self.export_dir.clone_from(&prompt.buffer);
                        if self.exporting.is_some() {
                            self.notice = Some(Notice::Info("an export is still under way".into()));
                        } else {
                            let dir = PathBuf::from(prompt.buffer);
                            self.exporting = Some((dir.clone(), 0, 0.0));
                            effects.push(Effect::Export(dir));
                        }
                    }
                    PromptKind::Save => {
                        let path = PathBuf::from(prompt.buffer.trim());
                        if path.exists() {
                            // Never overwritten without asking.
                            self.pending_overwrite = Some(path);
                            self.notice = None;
                            self.prompt = Some(Prompt {
                                kind: PromptKind::ConfirmOverwrite,
                                buffer: String::new(),
                            });
                        } else {
                            self.save(path, false, effects);
                        }
                    }
                    PromptKind::ConfirmOverwrite => {
                        let yes = matches!(
                            prompt.buffer.trim().to_ascii_lowercase().as_str(),
                            "y" | "yes"
                        );
                        match self.pending_overwrite.take() {
                            Some(path) if yes => self.save(path, true, effects),
                            other => {
                                self.pending_overwrite = other;
                                self.cancel_overwrite();
                            }
                        }
                    }
                }
            }
            _ => {}
        }
    }

    /// The study's text for `path`, as a save effect (or the error in the status line).
    fn save(&mut self, path: PathBuf, overwrite: bool, effects: &mut Vec<Effect>) {
        match self.setup.to_sweep_text_at(&path) {
            Ok(text) => effects.push(Effect::Save {
                path,
                text,
                overwrite,
            }),
            Err(e) => self.notice = Some(Notice::Error(e.to_string())),
        }
    }

    /// A declined overwrite: nothing is written, and the status line says so.
    fn cancel_overwrite(&mut self) {
        if let Some(path) = self.pending_overwrite.take() {
            self.notice = Some(Notice::Info(format!(
                "not saved: {} kept as it was (press s for another name)",
                path.display()
            )));
        }
    }

    /// Writes the SVG charts of the current results into `dir` (the headless charts), on
    /// the calling thread.
    pub fn export(&self, dir: &std::path::Path) -> Result<Vec<PathBuf>, String> {
        self.export_job().run(dir)
    }

    /// What an export needs, owned, so that the runtime can write the charts on another
    /// thread while the workstation goes on drawing.
    #[must_use]
    pub fn export_job(&self) -> ExportJob {
        ExportJob {
            spec: self.setup.spec().clone(),
            records: self.records.clone(),
            tracked: self.tracked.clone(),
        }
    }
}

/// The charts of a study's current results, to be written by [`ExportJob::run`].
#[derive(Clone, Debug)]
pub struct ExportJob {
    spec: crate::sweep::input::spec::SweepSpec,
    records: Vec<Option<PointRecord>>,
    tracked: Option<TrackedSweep>,
}

impl ExportJob {
    /// Tracks (unless the run did), finds the boundaries and writes the SVG charts into
    /// `dir`: the library calls `tiltsweep plot` makes.
    pub fn run(&self, dir: &std::path::Path) -> Result<Vec<PathBuf>, String> {
        if self.records.iter().all(Option::is_none) {
            return Err("nothing to export yet: press r to run the study".into());
        }
        crate::sweep::study::export_charts(dir, &self.spec, &self.records, self.tracked.as_ref())
            .map_err(|e| e.describe())
    }
}

/// A file name for saving the study opened from `file` that names no existing file:
/// `study.toml` for the built-in study, else `STEM-edited.toml`, `STEM-edited-2.toml`, ...
/// next to the opened file.
#[must_use]
pub fn new_study_name(file: &str) -> String {
    let path = std::path::Path::new(file);
    let is_toml = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    let (dir, stem) = if is_toml {
        (
            path.parent()
                .map(std::path::Path::to_path_buf)
                .unwrap_or_default(),
            format!(
                "{}-edited",
                path.file_stem()
                    .map_or_else(String::new, |s| s.to_string_lossy().to_string())
            ),
        )
    } else {
        (PathBuf::new(), "study".to_owned())
    };
    (1..=10_000_u32)
        .map(|k| {
            let name = if k == 1 {
                format!("{stem}.toml")
            } else {
                format!("{stem}-{k}.toml")
            };
            dir.join(name)
        })
        .find(|p| !p.exists())
        .map_or_else(|| format!("{stem}.toml"), |p| p.display().to_string())
}
