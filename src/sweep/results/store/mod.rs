//! The results directory: `sweep.json` (identity), `points.jsonl` (one record per finished
//! point, appended and flushed one at a time), `modes.csv` and `summary.json` (derived, rewritten
//! when a run finishes).
//!
//! Safety against a kill: a record is one `write` of one line followed by `fdatasync` (or at
//! least a flush to the operating system), and a point counts as finished only once that
//! returned. A kill can therefore leave at most a torn last line, which [`ResultsStore::open`]
//! drops (truncating the file to the last complete record) before appending again. A malformed
//! line anywhere else is corruption and an error, never silently skipped.

use std::collections::BTreeMap;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use crate::sweep::input::grid::{Grid, PointId, Shard};
use crate::sweep::running::record::PointRecord;

mod compact;
mod identity;
pub use compact::{LEGACY_POINTS_FORMAT, POINTS_FORMAT, decode_line, encode_line};
pub use identity::{StoreIdentity, sweep_hash};

/// File names inside a results directory.
pub const IDENTITY_FILE: &str = "sweep.json";
/// The append-only record file.
pub const POINTS_FILE: &str = "points.jsonl";
/// The tidy mode table.
pub const MODES_FILE: &str = "modes.csv";
/// The summary.
pub const SUMMARY_FILE: &str = "summary.json";
/// The evaluation log of `tiltsweep fit`, the file that marks a fit's output directory
/// (`fit::search` writes it).
pub const FIT_LOG_FILE: &str = "evaluations.jsonl";

/// How hard each append pushes the record toward the disk.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Durability {
    /// Write to the operating system (survives a kill of the process, not a power cut).
    Flush,
    /// Also `fdatasync` (survives a power cut once the call returned).
    #[default]
    Sync,
}

/// Errors of the results store.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// An I/O error on a named file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: io::Error,
    },
    /// The directory holds results of another sweep.
    #[error(
        "{path}: holds results of sweep {found}, not of this sweep ({expected}); use another --out directory"
    )]
    DifferentSweep {
        /// The file that told.
        path: PathBuf,
        /// Hash found there.
        found: String,
        /// Hash of this sweep.
        expected: String,
    },
    /// The directory holds another shard of the sweep.
    #[error("{path}: holds shard {found}, not {expected}")]
    DifferentShard {
        /// The identity file.
        path: PathBuf,
        /// Shard found (`all` for none).
        found: String,
        /// Shard asked for.
        expected: String,
    },
    /// The directory already holds results and resuming was not asked for.
    #[error(
        "{path}: already holds {count} results of this sweep; pass --resume to continue, or use another --out directory"
    )]
    ExistingResults {
        /// The points file.
        path: PathBuf,
        /// Records in it.
        count: usize,
    },
    /// A line that is not the last does not parse.
    #[error("{path}:{line}: corrupt record: {reason}")]
    Corrupt {
        /// The points file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// The parse error.
        reason: String,
    },
    /// A JSON or CSV encoding error.
    #[error("{path}: {reason}")]
    Encode {
        /// The file being written.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
    /// Merge inputs that do not fit together.
    #[error("merge: {0}")]
    Merge(String),
    /// A directory with no `sweep.json`: not written by `tiltsweep run` or `merge`.
    #[error(
        "{}: not a results directory (no {IDENTITY_FILE}{}); give a directory written by `tiltsweep run` or `tiltsweep merge`",
        path.display(),
        if path.is_dir() { "" } else { "; the directory does not exist" }
    )]
    NotResults {
        /// The directory.
        path: PathBuf,
    },
    /// Mode tracking failed on the stored records.
    #[error("mode tracking: {0}")]
    Tracking(#[from] crate::stability::tracking::TrackingError),
    /// The directory is the output of another kind of job (a fit's), not a sweep's results.
    #[error(
        "{}: holds the output of `tiltsweep fit` ({FIT_LOG_FILE}), not a sweep's results; use another directory",
        path.display()
    )]
    OtherJob {
        /// The directory.
        path: PathBuf,
    },
}

fn io_err(path: &Path) -> impl FnOnce(io::Error) -> StoreError + '_ {
    move |source| StoreError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Records read from a points file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoadedPoints {
    /// The records, first occurrence of each point, in file order.
    pub records: Vec<PointRecord>,
    /// Records of points already seen, dropped (none if only our writer wrote the file).
    pub duplicates: usize,
    /// Byte length of the complete records; anything after is a torn last line.
    pub valid_len: u64,
    /// True when a torn (incomplete or unparsable) last line was found.
    pub torn_last_line: bool,
    /// The torn last line's number (1-based), when there is one.
    pub torn_line: Option<usize>,
}

/// Reads `points.jsonl`, tolerating a torn last line (a kill in the middle of a write).
pub fn read_points(path: &Path) -> Result<LoadedPoints, StoreError> {
    let bytes = match fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(LoadedPoints::default()),
        Err(e) => return Err(io_err(path)(e)),
    };
    let mut loaded = LoadedPoints::default();
    let mut seen = std::collections::HashSet::new();
    let mut offset = 0_usize;
    let mut line_no = 0;
    while offset < bytes.len() {
        line_no += 1;
        let (line, next, complete) = match bytes[offset..].iter().position(|&b| b == b'\n') {
            Some(k) => (&bytes[offset..offset + k], offset + k + 1, true),
            None => (&bytes[offset..], bytes.len(), false),
        };
        let is_last = next >= bytes.len();
        let text = String::from_utf8_lossy(line);
        if text.trim().is_empty() {
            if complete {
                loaded.valid_len = next as u64;
            }
            offset = next;
            continue;
        }
        match decode_line(&text) {
            Ok(record) if complete => {
                if seen.insert((record.case.clone(), record.index.clone())) {
                    loaded.records.push(record);
                } else {
                    loaded.duplicates += 1;
                }
                loaded.valid_len = next as u64;
            }
            Err(e) if !is_last => {
                return Err(StoreError::Corrupt {
                    path: path.to_path_buf(),
                    line: line_no,
                    reason: e,
                });
            }
            _ => {
                // A last line without its newline, or an unparsable last line: torn by a kill.
                loaded.torn_last_line = true;
                loaded.torn_line = Some(line_no);
            }
        }
        offset = next;
    }
    Ok(loaded)
}

/// Reads a directory's `sweep.json`, `None` when there is none.
pub fn read_identity(dir: &Path) -> Result<Option<StoreIdentity>, StoreError> {
    let path = dir.join(IDENTITY_FILE);
    match fs::read_to_string(&path) {
        Ok(text) => serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| StoreError::Corrupt {
                path,
                line: e.line().max(1),
                reason: e.to_string(),
            }),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(io_err(&path)(e)),
    }
}

/// Writes `contents` to `path` atomically (temporary file, sync, rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), StoreError> {
    let tmp = path.with_extension("tmp");
    {
        let mut file = File::create(&tmp).map_err(io_err(&tmp))?;
        file.write_all(contents).map_err(io_err(&tmp))?;
        file.sync_all().map_err(io_err(&tmp))?;
    }
    fs::rename(&tmp, path).map_err(io_err(path))
}

fn shard_text(shard: Option<Shard>) -> String {
    shard.map_or_else(|| "all".to_string(), |s| s.to_string())
}

/// An open results directory that records are appended to.
#[derive(Debug)]
pub struct ResultsStore {
    dir: PathBuf,
    identity: StoreIdentity,
    points: Mutex<File>,
    durability: Durability,
}

impl ResultsStore {
    /// Opens (creating if needed) `dir` for the sweep `identity`. Refuses a directory holding
    /// another sweep's results or another shard, and one holding results of this sweep unless
    /// `resume`. When resuming, returns the finished records (a torn last line is dropped and
    /// the file truncated to its complete records).
    pub fn open(
        dir: &Path,
        mut identity: StoreIdentity,
        resume: bool,
        durability: Durability,
    ) -> Result<(Self, LoadedPoints), StoreError> {
        if dir.join(FIT_LOG_FILE).exists() {
            return Err(StoreError::OtherJob {
                path: dir.to_path_buf(),
            });
        }
        fs::create_dir_all(dir).map_err(io_err(dir))?;
        let id_path = dir.join(IDENTITY_FILE);
        if let Some(existing) = read_identity(dir)? {
            if existing.sweep_hash != identity.sweep_hash {
                return Err(StoreError::DifferentSweep {
                    path: id_path,
                    found: existing.sweep_hash,
                    expected: identity.sweep_hash,
                });
            }
            if existing.shard != identity.shard {
                return Err(StoreError::DifferentShard {
                    path: id_path,
                    found: shard_text(existing.shard),
                    expected: shard_text(identity.shard),
                });
            }
            // A resumed directory keeps the points format its first run chose.
            identity.points_format = existing.points_format;
        }
        let points_path = dir.join(POINTS_FILE);
        let loaded = read_points(&points_path)?;
        if let Some(other) = loaded
            .records
            .iter()
            .find(|r| r.sweep_hash != identity.sweep_hash)
        {
            return Err(StoreError::DifferentSweep {
                path: points_path,
                found: other.sweep_hash.clone(),
                expected: identity.sweep_hash,
            });
        }
        if !resume && !loaded.records.is_empty() {
            return Err(StoreError::ExistingResults {
                path: points_path,
                count: loaded.records.len(),
            });
        }
        if !id_path.exists() {
            let text = serde_json::to_vec_pretty(&identity).map_err(|e| StoreError::Encode {
                path: id_path.clone(),
                reason: e.to_string(),
            })?;
            write_atomic(&id_path, &text)?;
        }
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&points_path)
            .map_err(io_err(&points_path))?;
        if loaded.torn_last_line || !resume {
            // Drop the torn tail (or, for a fresh run, blank lines) so the next record starts a line.
            file.set_len(loaded.valid_len)
                .map_err(io_err(&points_path))?;
            file.sync_all().map_err(io_err(&points_path))?;
        }
        Ok((
            Self {
                dir: dir.to_path_buf(),
                identity,
                points: Mutex::new(file),
                durability,
            },
            loaded,
        ))
    }

    /// The directory.
    #[must_use]
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The identity written in `sweep.json`.
    #[must_use]
    pub fn identity(&self) -> &StoreIdentity {
        &self.identity
    }

    /// Appends one record as one line, written in one call and flushed (and synced).
    pub fn append(&self, record: &PointRecord) -> Result<(), StoreError> {
        let path = self.dir.join(POINTS_FILE);
        let mut line =
            encode_line(record, self.identity.points_format).map_err(|e| StoreError::Encode {
                path: path.clone(),
                reason: e.to_string(),
            })?;
        line.push('\n');
        let mut file = self.points.lock().map_err(|_| StoreError::Io {
            path: path.clone(),
            source: io::Error::other("a writer panicked while holding the file"),
        })?;
        file.write_all(line.as_bytes()).map_err(io_err(&path))?;
        file.flush().map_err(io_err(&path))?;
        if self.durability == Durability::Sync {
            file.sync_data().map_err(io_err(&path))?;
        }
        Ok(())
    }
}

/// A point the merge expected and did not find, with the shard that should have made it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct MissingPoint {
    /// Case name.
    pub case: String,
    /// Grid index.
    pub index: Vec<usize>,
    /// The shard (of the sweep's shard count) it belongs to.
    pub shard: usize,
}

/// A point found in more than one shard directory.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct DuplicatePoint {
    /// Case name.
    pub case: String,
    /// Grid index.
    pub index: Vec<usize>,
    /// Every directory that holds it (the first one's record was kept).
    pub dirs: Vec<PathBuf>,
    /// True when the copies differ in content (other than timings).
    pub differ: bool,
}

/// What a merge read from one shard directory's `points.jsonl`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardRead {
    /// The points file.
    pub file: PathBuf,
    /// Point records read (one per point).
    pub read: usize,
    /// Lines skipped: a torn (or garbage) last line, repeated records of a point.
    pub skipped: usize,
    /// The torn last line's number, when there is one (not stored in merge reports).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torn_line: Option<usize>,
}

/// What a merge found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MergeReport {
    /// Each input directory's points file, with what was read and skipped, in input order.
    pub reads: Vec<ShardRead>,
    /// Points in the grid.
    pub total: usize,
    /// Points found.
    pub found: usize,
    /// Points missing, each with its shard.
    pub missing: Vec<MissingPoint>,
    /// Points found more than once.
    pub duplicates: Vec<DuplicatePoint>,
    /// Shards to run again (those with missing points), ascending.
    pub shards_to_rerun: Vec<usize>,
    /// Shard count of the inputs (`None` when unsharded results were merged).
    pub shard_count: Option<usize>,
}

impl MergeReport {
    /// True when every point is present exactly once.
    #[must_use]
    pub fn is_complete(&self) -> bool {
        self.missing.is_empty() && self.duplicates.is_empty()
    }

    /// Lines skipped in all the inputs.
    #[must_use]
    pub fn skipped(&self) -> usize {
        self.reads.iter().map(|r| r.skipped).sum()
    }
}

fn without_timings(record: &PointRecord) -> PointRecord {
    let mut r = record.clone();
    if let crate::sweep::running::record::PointOutcome::Ok { timings_s, .. } = &mut r.outcome {
        timings_s.clear();
    }
    r
}

/// Joins shard directories into `out`: checks that they hold one sweep (same hash and grid, one
/// shard count), writes the records in grid order to `out/points.jsonl` with an unsharded
/// `sweep.json`, and reports missing and duplicated points and which shards they belong to.
/// Returns the merged records by flat id with the report.
pub fn merge_shards(
    dirs: &[PathBuf],
    out: &Path,
) -> Result<(MergeReport, Vec<Option<PointRecord>>, StoreIdentity), StoreError> {
    let mut identity: Option<StoreIdentity> = None;
    let mut loaded: Vec<(PathBuf, LoadedPoints)> = Vec::new();
    for dir in dirs {
        let Some(id) = read_identity(dir)? else {
            return Err(StoreError::NotResults { path: dir.clone() });
        };
        if let Some(previous) = loaded.iter().find(|(d, _)| same_dir(d, dir)) {
            return Err(StoreError::Merge(format!(
                "{} is given twice (also as {}): give each shard directory once",
                dir.display(),
                previous.0.display()
            )));
        }
        if let Some(first) = &identity {
            if first.sweep_hash != id.sweep_hash {
                return Err(StoreError::Merge(format!(
                    "{} holds results of sweep {}, but {} holds sweep {}: merge only the shard \
                     directories of one sweep (`tiltsweep run SWEEP --shard K/N` writes them)",
                    dir.display(),
                    id.sweep_hash,
                    loaded
                        .first()
                        .map_or_else(String::new, |(d, _)| d.display().to_string()),
                    first.sweep_hash
                )));
            }
            if first.grid != id.grid {
                return Err(StoreError::Merge(format!(
                    "{}: same sweep hash but a different grid",
                    dir.display()
                )));
            }
            if first.shard.map(|s| s.count) != id.shard.map(|s| s.count) {
                return Err(StoreError::Merge(format!(
                    "{}: shard {} does not match shard count of {}",
                    dir.display(),
                    shard_text(id.shard),
                    shard_text(first.shard)
                )));
            }
        }
        let points = read_points(&dir.join(POINTS_FILE))?;
        if let Some(r) = points
            .records
            .iter()
            .find(|r| r.sweep_hash != id.sweep_hash)
        {
            return Err(StoreError::Merge(format!(
                "{}: a record of sweep {} in the results of sweep {}: the file mixes two sweeps",
                dir.join(POINTS_FILE).display(),
                r.sweep_hash,
                id.sweep_hash
            )));
        }
        identity.get_or_insert(id);
        loaded.push((dir.clone(), points));
    }
    let Some(mut identity) = identity else {
        return Err(StoreError::Merge("no directories to merge".into()));
    };
    let reads: Vec<ShardRead> = loaded
        .iter()
        .map(|(dir, points)| ShardRead {
            file: dir.join(POINTS_FILE),
            read: points.records.len(),
            skipped: points.duplicates + usize::from(points.torn_last_line),
            torn_line: points.torn_line,
        })
        .collect();
    if reads.iter().all(|r| r.read == 0) {
        return Err(StoreError::Merge(format!(
            "no complete point record in {}: read 0 of {} points ({} lines skipped): nothing to \
             merge (run the shards with `tiltsweep run SWEEP --shard K/N`, or --resume them)",
            reads
                .iter()
                .map(|r| r.file.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
            identity.grid.len(),
            reads.iter().map(|r| r.skipped).sum::<usize>()
        )));
    }
    let grid = identity.grid.clone();
    let shard_count = identity.shard.map(|s| s.count);
    let mut merged: Vec<Option<PointRecord>> = vec![None; grid.len()];
    let mut holders: BTreeMap<PointId, Vec<PathBuf>> = BTreeMap::new();
    let mut differ: BTreeMap<PointId, bool> = BTreeMap::new();
    for (dir, points) in &loaded {
        for record in &points.records {
            let Some(id) = grid.id_of_named(&record.case, &record.index) else {
                return Err(StoreError::Merge(format!(
                    "{}: point {} {:?} is not on the grid",
                    dir.display(),
                    record.case,
                    record.index
                )));
            };
            holders.entry(id).or_default().push(dir.clone());
            match &merged[id] {
                None => merged[id] = Some(record.clone()),
                Some(kept) => {
                    if without_timings(kept) != without_timings(record) {
                        differ.insert(id, true);
                    }
                }
            }
        }
    }
    let mut report = MergeReport {
        reads,
        total: grid.len(),
        found: merged.iter().filter(|r| r.is_some()).count(),
        missing: Vec::new(),
        duplicates: Vec::new(),
        shards_to_rerun: Vec::new(),
        shard_count,
    };
    for (id, record) in merged.iter().enumerate() {
        let (case, index) = grid.case_and_index(id);
        if record.is_none() {
            report.missing.push(MissingPoint {
                case: grid.cases[case].clone(),
                index,
                shard: shard_count.map_or(0, |n| grid.shard_of(id, n)),
            });
        } else if let Some(dirs) = holders.get(&id)
            && dirs.len() > 1
        {
            report.duplicates.push(DuplicatePoint {
                case: grid.cases[case].clone(),
                index,
                dirs: dirs.clone(),
                differ: differ.get(&id).copied().unwrap_or(false),
            });
        }
    }
    let mut rerun: Vec<usize> = report.missing.iter().map(|m| m.shard).collect();
    rerun.sort_unstable();
    rerun.dedup();
    report.shards_to_rerun = rerun;

    identity.shard = None;
    identity.points_format = POINTS_FORMAT;
    let (store, existing) = ResultsStore::open(out, identity.clone(), false, Durability::Flush)?;
    debug_assert!(existing.records.is_empty());
    let format = store.identity().points_format;
    let mut text = String::new();
    for record in merged.iter().flatten() {
        let line = encode_line(record, format).map_err(|e| StoreError::Encode {
            path: out.join(POINTS_FILE),
            reason: e.to_string(),
        })?;
        text.push_str(&line);
        text.push('\n');
    }
    drop(store);
    write_atomic(&out.join(POINTS_FILE), text.as_bytes())?;
    Ok((report, merged, identity))
}

/// Facts about the run that produced (or extended) the results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    /// Wall-clock seconds of the run.
    pub wall_s: f64,
    /// Worker threads.
    pub threads: usize,
    /// Points evaluated by the run.
    pub evaluated: usize,
    /// Points skipped because an earlier run had finished them.
    pub resumed: usize,
    /// Points warm-started from a neighbour.
    pub warm_started: usize,
    /// Seconds each worker spent evaluating.
    pub worker_busy_s: Vec<f64>,
    /// Sum of busy time over `threads x wall_s`: how well the workers were kept busy.
    pub parallel_utilization: f64,
    /// True when the run was cancelled before finishing.
    pub cancelled: bool,
}

impl RunInfo {
    /// From an engine run.
    #[must_use]
    pub fn from_run(run: &crate::sweep::running::engine::SweepRun) -> Self {
        let busy: f64 = run.worker_busy_s.iter().sum();
        Self {
            wall_s: run.wall_s,
            threads: run.threads,
            evaluated: run.evaluated,
            resumed: run.resumed,
            warm_started: run.warm_started,
            worker_busy_s: run.worker_busy_s.clone(),
            parallel_utilization: busy / (run.threads as f64 * run.wall_s).max(1e-12),
            cancelled: run.cancelled,
        }
    }
}

/// Counts of points.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counts {
    /// Points in the grid (or shard).
    pub points: usize,
    /// Analysed successfully.
    pub ok: usize,
    /// Failed.
    pub failed: usize,
    /// Not (yet) evaluated.
    pub missing: usize,
}

/// Time spent in one stage over all points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageTiming {
    /// Total seconds.
    pub total_s: f64,
    /// Mean seconds per point that reported the stage.
    pub mean_s: f64,
    /// Points that reported it.
    pub points: usize,
}

/// A failed point in the summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailureEntry {
    /// Case name.
    pub case: String,
    /// Grid index.
    pub index: Vec<usize>,
    /// Coordinates.
    pub coords: BTreeMap<String, f64>,
    /// Failing stage.
    pub stage: String,
    /// Reason.
    pub reason: String,
}

/// `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Sweep hash.
    pub sweep_hash: String,
    /// tiltsweep version that wrote the summary.
    pub crate_version: String,
    /// Version that started the results directory.
    pub results_version: String,
    /// Shard, if the directory holds one.
    pub shard: Option<Shard>,
    /// Resolved inputs.
    pub inputs: serde_json::Value,
    /// Point counts.
    pub counts: Counts,
    /// Per-stage timings over all points (`trim`, `linearization`, `floquet`, `total`, ...),
    /// plus `tracking` for the mode tracking of the whole grid.
    pub timings: BTreeMap<String, StageTiming>,
    /// The last run, when known.
    pub run: Option<RunInfo>,
    /// The last run that computed points, when the last run computed none (a resumed run
    /// that found every point done, or a redraw): kept from the summary before, so the
    /// report still shows what the points cost. Absent when `run` computed points itself.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub computing_run: Option<RunInfo>,
    /// Failed points with reasons.
    pub failures: Vec<FailureEntry>,
    /// Zero-damping crossings found.
    pub boundaries: Vec<super::boundaries::Crossing>,
    /// What mode tracking found, per case: the branches with their names, round-off flags
    /// and tracking quality, and the checks' findings.
    pub tracking: Vec<super::tracked::CaseTracking>,
}

/// Writes the tidy mode table: one row per (point, mode) of the successful points, with the
/// case, every axis coordinate, the tracked branch name, frequency, damping, and `roundoff`
/// (`true` for a mode at round-off, which charts and boundaries leave out).
pub fn write_modes_csv(
    path: &Path,
    grid: &Grid,
    records: &[Option<PointRecord>],
    tracked: &super::tracked::TrackedSweep,
) -> Result<(), StoreError> {
    let encode = |e: csv::Error| StoreError::Encode {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    let mut writer = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["case".to_string()];
    header.extend(grid.axes.iter().map(|a| a.name.clone()));
    header.extend(
        [
            "mode",
            "frequency_hz",
            "frequency_per_rev",
            "damping_per_s",
            "damping_ratio",
            "roundoff",
        ]
        .map(String::from),
    );
    writer.write_record(&header).map_err(encode)?;
    for (id, record) in records.iter().enumerate() {
        let Some(record) = record else { continue };
        let (_, index) = grid.case_and_index(id);
        for (k, mode) in record.modes().iter().enumerate() {
            let mut row = vec![record.case.clone()];
            row.extend(
                grid.axes
                    .iter()
                    .zip(&index)
                    .map(|(axis, &i)| format!("{}", axis.values[i])),
            );
            row.push(tracked.label(id, k).unwrap_or(&mode.label).to_string());
            for value in [
                mode.frequency_hz,
                mode.frequency_per_rev,
                mode.damping_per_s,
            ] {
                row.push(format!("{value}"));
            }
            // An unresolved mode has no damping ratio: an empty field.
            row.push(
                mode.damping_ratio
                    .map_or_else(String::new, |z| format!("{z}")),
            );
            row.push(tracked.is_roundoff(id, k).to_string());
            writer.write_record(&row).map_err(encode)?;
        }
    }
    let bytes = writer.into_inner().map_err(|e| StoreError::Encode {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    write_atomic(path, &bytes)
}

/// Derives everything from the records of a results directory: tracks the modes, finds the
/// stability boundaries, and writes `modes.csv` and `summary.json` into `dir`.
pub fn finalize(
    dir: &Path,
    identity: &StoreIdentity,
    records: &[Option<PointRecord>],
    run: Option<RunInfo>,
    tracking: &crate::stability::tracking::TrackingOptions,
) -> Result<Summary, StoreError> {
    finalize_tracked(dir, identity, records, run, tracking).map(|(summary, _)| summary)
}

/// [`finalize`], also returning the tracked sweep, so that the charts use the one tracking of
/// the grid.
pub fn finalize_tracked(
    dir: &Path,
    identity: &StoreIdentity,
    records: &[Option<PointRecord>],
    run: Option<RunInfo>,
    tracking: &crate::stability::tracking::TrackingOptions,
) -> Result<(Summary, super::tracked::TrackedSweep), StoreError> {
    let grid = &identity.grid;
    let t0 = std::time::Instant::now();
    let tracked = super::tracked::track_sweep(grid, records, tracking)?;
    let tracking_s = t0.elapsed().as_secs_f64();
    let boundaries = super::boundaries::find_boundaries(grid, records, &tracked);
    write_modes_csv(&dir.join(MODES_FILE), grid, records, &tracked)?;

    let in_scope = grid.shard_points(identity.shard);
    let mut counts = Counts {
        points: in_scope.len(),
        ok: 0,
        failed: 0,
        missing: 0,
    };
    let mut failures = Vec::new();
    let mut timings: BTreeMap<String, StageTiming> = BTreeMap::new();
    for &id in &in_scope {
        match records.get(id).and_then(Option::as_ref) {
            None => counts.missing += 1,
            Some(record) => match &record.outcome {
                crate::sweep::running::record::PointOutcome::Ok { timings_s, .. } => {
                    counts.ok += 1;
                    for (stage, &seconds) in timings_s {
                        let t = timings.entry(stage.clone()).or_insert(StageTiming {
                            total_s: 0.0,
                            mean_s: 0.0,
                            points: 0,
                        });
                        t.total_s += seconds;
                        t.points += 1;
                    }
                }
                crate::sweep::running::record::PointOutcome::Failed { stage, reason } => {
                    counts.failed += 1;
                    failures.push(FailureEntry {
                        case: record.case.clone(),
                        index: record.index.clone(),
                        coords: record.coords.clone(),
                        stage: stage.clone(),
                        reason: reason.clone(),
                    });
                }
            },
        }
    }
    for t in timings.values_mut() {
        t.mean_s = t.total_s / t.points.max(1) as f64;
    }
    timings.insert(
        "tracking".into(),
        StageTiming {
            total_s: tracking_s,
            mean_s: tracking_s / counts.ok.max(1) as f64,
            points: counts.ok,
        },
    );
    // A run that computed nothing keeps the figures of the one that did.
    let computing_run = if run.as_ref().is_some_and(|r| r.evaluated > 0) {
        None
    } else {
        read_summary(dir).and_then(|before| {
            before
                .computing_run
                .or(before.run.filter(|r| r.evaluated > 0))
        })
    };
    let summary = Summary {
        sweep_hash: identity.sweep_hash.clone(),
        crate_version: env!("CARGO_PKG_VERSION").to_string(),
        results_version: identity.crate_version.clone(),
        shard: identity.shard,
        inputs: identity.inputs.clone(),
        counts,
        timings,
        run,
        computing_run,
        failures,
        boundaries,
        tracking: tracked.cases.clone(),
    };
    let path = dir.join(SUMMARY_FILE);
    let text = serde_json::to_vec_pretty(&summary).map_err(|e| StoreError::Encode {
        path: path.clone(),
        reason: e.to_string(),
    })?;
    write_atomic(&path, &text)?;
    Ok((summary, tracked))
}

/// Reads a results directory's `summary.json`, `None` when it is missing or unreadable.
#[must_use]
pub fn read_summary(dir: &Path) -> Option<Summary> {
    let text = fs::read_to_string(dir.join(SUMMARY_FILE)).ok()?;
    serde_json::from_str(&text).ok()
}

/// Whether two paths name the same directory (compared after resolving links).
fn same_dir(a: &Path, b: &Path) -> bool {
    match (fs::canonicalize(a), fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

/// How many points a read of a results directory found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct ReadCounts {
    /// Points of the grid in the directory.
    pub total: usize,
    /// Records read (one per point).
    pub read: usize,
    /// Lines skipped: a torn last line, repeated records of a point, points not on the grid.
    pub skipped: usize,
    /// Grid points with no record.
    pub missing: usize,
    /// The torn last line's number, when there is one.
    pub torn_line: Option<usize>,
}

/// Reads a results directory's records by flat id (for redrawing or finalizing after a merge).
pub fn load_results(dir: &Path) -> Result<(StoreIdentity, Vec<Option<PointRecord>>), StoreError> {
    load_results_counted(dir).map(|(identity, records, _)| (identity, records))
}

/// [`load_results`] with the counts of records read, lines skipped and points missing.
pub fn load_results_counted(
    dir: &Path,
) -> Result<(StoreIdentity, Vec<Option<PointRecord>>, ReadCounts), StoreError> {
    let Some(identity) = read_identity(dir)? else {
        return Err(StoreError::NotResults {
            path: dir.to_path_buf(),
        });
    };
    let loaded = read_points(&dir.join(POINTS_FILE))?;
    let mut records = vec![None; identity.grid.len()];
    let mut counts = ReadCounts {
        total: identity.grid.len(),
        skipped: loaded.duplicates + usize::from(loaded.torn_last_line),
        torn_line: loaded.torn_line,
        ..ReadCounts::default()
    };
    for record in loaded.records {
        if record.sweep_hash != identity.sweep_hash {
            return Err(StoreError::DifferentSweep {
                path: dir.join(POINTS_FILE),
                found: record.sweep_hash,
                expected: identity.sweep_hash,
            });
        }
        if let Some(id) = identity.grid.id_of_named(&record.case, &record.index) {
            records[id] = Some(record);
            counts.read += 1;
        } else {
            counts.skipped += 1;
        }
    }
    counts.missing = counts.total - counts.read;
    Ok((identity, records, counts))
}
