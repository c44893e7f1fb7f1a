//! Fuzzing of the sweep layer's readers (proptest, a bounded number of cases): sweep TOML (the
//! default study; the XV-15 sweeps with their knots speed axis and `trim.level_flight`; a
//! `trim.thrust_n` schedule along knots) and a results directory's `points.jsonl` (and
//! `sweep.json`) as `plot` and `merge` read them. Whatever the mutation, the reader answers
//! within the watchdog's time, never panics, and an error names the file it is about.
#![allow(clippy::unwrap_used)]

use crate::support::fuzz::{apply, config, located, mutations, within};
use crate::support::synthetic::{Synthetic, grid};
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::sync::atomic::AtomicBool;
use tiltsweep::fit::FitSpec;
use tiltsweep::sweep::input::spec::SweepSpec;
use tiltsweep::sweep::results::store::{
    Durability, IDENTITY_FILE, POINTS_FILE, ResultsStore, StoreError, StoreIdentity,
    load_results_counted, merge_shards, read_identity,
};
use tiltsweep::sweep::running::engine::{EngineOptions, run_sweep};
use tiltsweep::sweep::running::evaluator::ModelEvaluator;

/// The identity a resume of `dir` would ask for: the one stored there, or the seed's when it
/// does not read.
fn identity_of(dir: &Path) -> StoreIdentity {
    read_identity(dir)
        .ok()
        .flatten()
        .unwrap_or_else(|| StoreIdentity::new("h1", None, grid(2, 3, 2), serde_json::json!({})))
}

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A thrust schedule in newtons along the knots axis of an XV-15 sweep.
const THRUST_N_SWEEP: &str = "\
aircraft = \"../../assets/aircraft/xv15_thin_symmetric.toml\"
[grid]
tilt_deg = { values = [90] }
speed_knots = { start = 150, stop = 300, step = 50 }
[trim]
thrust_n = { speed_knots = [150, 300], values = [3000.0, 9000.0] }
[run]
integrator_steps = 96
";

/// Reads mutated sweep text as `tiltsweep check` does: parse and validate (the aircraft file
/// relative to `base`), then every case's aircraft.
fn read_sweep(text: String, base: PathBuf) -> Result<(), String> {
    const FILE: &str = "fuzzed-sweep.toml";
    within(move || {
        let named = |e: &tiltsweep::model::input::InputError| {
            located(e)?;
            let ok = !e.issues.is_empty()
                && e.issues
                    .iter()
                    .all(|i| i.file.contains(FILE) || i.file.contains("assets/aircraft"));
            if ok {
                Ok(())
            } else {
                Err(format!("an issue names no input file: {e}"))
            }
        };
        match SweepSpec::parse(&text, FILE, &base) {
            Err(e) => named(&e),
            Ok(spec) => match spec.check_aircraft(ModelEvaluator::deserialize) {
                Ok(()) => Ok(()),
                Err(e) => named(&e),
            },
        }
    })?
}

/// Reads mutated fit text as `tiltsweep fit` and `check` do: parse and validate (the aircraft
/// and figure files relative to `base`); an error names the fit file or the aircraft file.
fn read_fit(text: String, base: PathBuf) -> Result<(), String> {
    const FILE: &str = "fuzzed-fit.toml";
    within(move || match FitSpec::parse(&text, FILE, &base) {
        Ok(_) => Ok(()),
        Err(e) if located(&e).is_err() => located(&e),
        Err(e)
            if !e.issues.is_empty()
                && e.issues
                    .iter()
                    .all(|i| i.file.contains(FILE) || i.file.contains("assets/aircraft")) =>
        {
            Ok(())
        }
        Err(e) => Err(format!("an issue names no input file: {e}")),
    })?
}

fn seed(path: &str) -> String {
    std::fs::read_to_string(repo().join(path)).unwrap()
}

#[test]
fn the_sweep_seeds_are_valid() {
    for (text, base) in [
        (seed("sweeps/default.toml"), repo().join("sweeps")),
        (
            seed("sweeps/xv15/thin_symmetric_speed.toml"),
            repo().join("sweeps/xv15"),
        ),
        (
            seed("sweeps/xv15/thick_buildup.toml"),
            repo().join("sweeps/xv15"),
        ),
        (THRUST_N_SWEEP.to_string(), repo().join("sweeps/xv15")),
    ] {
        let spec = SweepSpec::parse(&text, "seed.toml", &base).unwrap();
        spec.check_aircraft(ModelEvaluator::deserialize).unwrap();
    }
    FitSpec::parse(
        &seed("sweeps/fit/paper_targets.toml"),
        "seed.toml",
        &repo().join("sweeps/fit"),
    )
    .unwrap();
}

/// A results directory of a synthetic sweep (2 cases, 3 x 2 points): its `sweep.json` and
/// `points.jsonl`, made once.
fn results_seed() -> &'static (String, String) {
    static SEED: OnceLock<(String, String)> = OnceLock::new();
    SEED.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let g = grid(2, 3, 2);
        let identity = StoreIdentity::new("h1", None, g.clone(), serde_json::json!({}));
        let (store, loaded) =
            ResultsStore::open(dir.path(), identity, false, Durability::Flush).unwrap();
        let options = EngineOptions {
            threads: 1,
            shard: None,
            sweep_hash: "h1".into(),
            keep_records: false,
        };
        let evaluator = Synthetic::default();
        run_sweep(
            &evaluator,
            &g,
            &options,
            &loaded.records,
            &AtomicBool::new(false),
            &|r| store.append(r).map_err(Into::into),
            &|_| {},
        )
        .unwrap();
        drop(store);
        let read = |f: &str| std::fs::read_to_string(dir.path().join(f)).unwrap();
        (read(IDENTITY_FILE), read(POINTS_FILE))
    })
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn default_study(m in mutations()) {
        let text = apply(&seed("sweeps/default.toml"), &m);
        prop_assert_eq!(read_sweep(text, repo().join("sweeps")), Ok(()));
    }

    /// The XV-15 sweeps: a knots speed axis, `trim.level_flight` with its torque-limit speed in
    /// knots, damping-kind cases; and a `trim.thrust_n` schedule along knots.
    #[test]
    fn xv15_sweeps_with_knots_and_thrust_schedules(m in mutations(), which in 0..3_usize) {
        let seed = match which {
            0 => seed("sweeps/xv15/thin_symmetric_speed.toml"),
            1 => seed("sweeps/xv15/thick_buildup.toml"),
            _ => THRUST_N_SWEEP.to_string(),
        };
        let text = apply(&seed, &m);
        prop_assert_eq!(read_sweep(text, repo().join("sweeps/xv15")), Ok(()));
    }

    /// The shipped fit file: crossings along tilt and speed, a damping target, figures.
    #[test]
    fn fit_file(m in mutations()) {
        let text = apply(&seed("sweeps/fit/paper_targets.toml"), &m);
        prop_assert_eq!(read_fit(text, repo().join("sweeps/fit")), Ok(()));
    }

    /// `points.jsonl` (and now and then `sweep.json`) mutated, read as `plot` and `merge` read
    /// them: an error names the directory's file; counts add up.
    #[test]
    fn results_directory(m in mutations(), identity_too in proptest::bool::weighted(0.2)) {
        let (identity, points) = results_seed();
        let dir = tempfile::tempdir().unwrap();
        let results = dir.path().join("results");
        std::fs::create_dir(&results).unwrap();
        let identity = if identity_too { apply(identity, &m) } else { identity.clone() };
        std::fs::write(results.join(IDENTITY_FILE), identity).unwrap();
        std::fs::write(results.join(POINTS_FILE), apply(points, &m)).unwrap();
        let out = dir.path().join("merged");
        let shown = results.display().to_string();
        let result = within(move || -> Result<(), String> {
            match load_results_counted(&results) {
                Ok((_, records, counts)) => {
                    let held = records.iter().filter(|r| r.is_some()).count();
                    if counts.read != held || counts.read + counts.missing != counts.total {
                        return Err(format!("counts do not add up: {counts:?}, {held} held"));
                    }
                }
                Err(StoreError::Corrupt { line: 0, .. }) => {
                    return Err("plot: a corrupt record without its line".into());
                }
                Err(e) if e.to_string().contains(&shown) => {}
                Err(e) => return Err(format!("plot: the error names no file: {e}")),
            }
            match merge_shards(std::slice::from_ref(&results), &out) {
                Ok((report, _, _)) => {
                    if report.found + report.missing.len() != report.total {
                        return Err(format!("merge counts do not add up: {report:?}"));
                    }
                }
                Err(e) if e.to_string().contains(&shown) => {}
                Err(e) => return Err(format!("merge: the error names no file: {e}")),
            }
            // `run --resume` opens the same directory through the store (last: it drops a torn
            // tail): the same rule.
            match ResultsStore::open(&results, identity_of(&results), true, Durability::Flush) {
                Ok(_) | Err(StoreError::DifferentSweep { .. } | StoreError::DifferentShard { .. }) => {}
                Err(StoreError::Corrupt { line: 0, .. }) => {
                    return Err("resume: a corrupt record without its line".into());
                }
                Err(e) if e.to_string().contains(&shown) => {}
                Err(e) => return Err(format!("resume: the error names no file: {e}")),
            }
            Ok(())
        });
        prop_assert_eq!(result, Ok(Ok(())));
    }
}
