//! `tiltsweep fit FIT.toml --out DIR [--jobs N] [--resume]`: the inverse search
//! ([`crate::fit`]), with a progress line on a terminal, a table of every target on
//! standard output and the fitted aircraft, `fit.json`, the convergence chart and the targets'
//! sweep files in DIR.

use super::error::CliError;
use super::progress::Ticker;
use crate::fit::outputs::{
    CONVERGENCE_FILE, FIT_JSON_FILE, FITTED_AIRCRAFT_FILE, SWEEPS_DIR, convergence_svg, fit_json,
    fitted_aircraft_text, target_sweeps, write_file,
};
use crate::fit::search::LogError;
use crate::fit::spec::TargetKind;
use crate::fit::{EvaluationLog, FitProgress, FitResult, FitSpec, run_fit};
use crate::model::aircraft::AircraftSpec;
use crate::model::input::ranges;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `fit`.
#[derive(Debug, clap::Args)]
pub struct FitArgs {
    /// The fit file (TOML, docs/fit.md).
    pub fit: PathBuf,
    /// Output directory (default results/FIT_NAME).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads, 1 to 256 (default one per core). Does not change the result.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Continue a killed fit in the same directory: its logged evaluations are replayed.
    #[arg(long)]
    pub resume: bool,
}

/// Runs `fit`.
pub fn exec(args: &FitArgs) -> Result<(), CliError> {
    let spec = FitSpec::from_file(&args.fit)?;
    check_models(&spec)?;
    if let Some(n) = args.jobs
        && !(1..=ranges::MAX_THREADS).contains(&n)
    {
        return Err(CliError::usage(
            "--jobs",
            n,
            format!("must be an integer in [1, {}]", ranges::MAX_THREADS),
        ));
    }
    let out = args.out.clone().unwrap_or_else(|| {
        let stem = args
            .fit
            .file_stem()
            .map_or_else(|| "fit".into(), |s| s.to_string_lossy().to_string());
        PathBuf::from("results").join(stem)
    });
    if out.exists() && !out.is_dir() {
        return Err(CliError::usage(
            "--out",
            out.display(),
            "is an existing file: give a directory (created when missing)",
        ));
    }
    let log = EvaluationLog::open(&out, &spec, args.resume).map_err(|e| match e {
        LogError::Existing { .. } | LogError::OtherFit { .. } | LogError::OtherJob { .. } => {
            CliError::usage("--out", out.display(), e.to_string())
        }
        LogError::Io { .. } => CliError::analysis(e),
    })?;
    eprintln!(
        "tiltsweep fit {}: {} keys, {} targets, {} starts into {}{}",
        args.fit.display(),
        spec.keys.len(),
        spec.targets.len(),
        spec.options.starts,
        out.display(),
        if log.prior_count() > 0 {
            format!(", {} evaluations to replay", log.prior_count())
        } else {
            String::new()
        }
    );
    let ticker = Ticker::new(None, "{spinner} {elapsed} {pos} evaluations  {msg}", 5.0);
    let progress = |p: &FitProgress| {
        let text = || {
            format!(
                "best objective {:.4e}, {}/{} starts done, {} replayed",
                p.best_objective, p.starts_done, p.starts, p.replayed
            )
        };
        ticker.update(
            p.evaluations as u64,
            text,
            || format!("{} evaluations, {}", p.evaluations, text()),
            false,
        );
    };
    let t0 = Instant::now();
    let result = run_fit(&spec, &log, args.jobs.unwrap_or(0), &progress).map_err(|e| match e {
        crate::fit::search::SearchError::Log(e) => CliError::analysis(e),
        other @ crate::fit::search::SearchError::Search(_) => CliError::analysis(other),
    })?;
    ticker.finish(true);
    eprintln!(
        "done: {} evaluations ({} computed, {} replayed) in {:.1} s",
        result.computed + result.replayed,
        result.computed,
        result.replayed,
        t0.elapsed().as_secs_f64()
    );
    write_outputs(&spec, &result, &out)?;
    crate::out!("{}", table(&spec, &result));
    if result
        .best_start()
        .targets
        .iter()
        .all(|t| t.failure.is_some())
    {
        return Err(CliError::analysis(format!(
            "no target could be measured at the best candidate; reasons in {}",
            out.join(FIT_JSON_FILE).display()
        )));
    }
    Ok(())
}

/// Builds every target's model at the start values and with every key at each bound (the
/// others at their start), so a bad bound is bad input before the search starts.
pub fn check_models(spec: &FitSpec) -> Result<(), CliError> {
    let starts: Vec<f64> = spec.keys.iter().map(|k| k.start).collect();
    let mut probes = vec![starts.clone()];
    for (i, k) in spec.keys.iter().enumerate() {
        for bound in [k.min, k.max] {
            let mut p = starts.clone();
            p[i] = bound;
            probes.push(p);
        }
    }
    for (t_index, target) in spec.targets.iter().enumerate() {
        let base = target
            .sweep
            .aircraft_file
            .as_ref()
            .and_then(|f| f.parent())
            .map_or_else(PathBuf::new, Path::to_path_buf);
        for probe in &probes {
            let sweep = crate::fit::target::candidate_sweep(target, &spec.keys, probe)
                .map_err(|e| CliError::usage(&format!("target[{t_index}]"), "", e))?;
            let value = &sweep.aircraft;
            let described: Vec<String> = spec
                .keys
                .iter()
                .zip(probe)
                .map(|(k, x)| format!("{} = {x}", k.key))
                .collect();
            let label = format!(
                "{} (target[{t_index}] of {} with {})",
                spec.aircraft_file.display(),
                spec.file,
                described.join(", ")
            );
            let aircraft = AircraftSpec::from_value(value, &label)?;
            crate::analysis::calibration::build_model(&aircraft, &base).map_err(|mut e| {
                for issue in &mut e.issues {
                    if issue.file.is_empty() || issue.file.starts_with('<') {
                        issue.file.clone_from(&label);
                    }
                }
                CliError::Input(e)
            })?;
        }
    }
    Ok(())
}

fn write_outputs(spec: &FitSpec, result: &FitResult, out: &Path) -> Result<(), CliError> {
    let best = result.best_start();
    let fit_json_path = out.join(FIT_JSON_FILE);
    let fitted =
        fitted_aircraft_text(spec, &best.values, &fit_json_path).map_err(CliError::analysis)?;
    let fitted_path = write_file(out, FITTED_AIRCRAFT_FILE, &fitted).map_err(CliError::analysis)?;
    let json = serde_json::to_string_pretty(&fit_json(spec, result)).map_err(CliError::analysis)?;
    write_file(out, FIT_JSON_FILE, &format!("{json}\n")).map_err(CliError::analysis)?;
    let svg = convergence_svg(result).map_err(CliError::analysis)?;
    write_file(out, CONVERGENCE_FILE, &svg).map_err(CliError::analysis)?;
    let sweeps = target_sweeps(spec).map_err(CliError::analysis)?;
    for (name, text) in &sweeps {
        write_file(&out.join(SWEEPS_DIR), name, text).map_err(CliError::analysis)?;
    }
    // The fitted file must read back as an aircraft; relative files it names (airfoil tables)
    // resolve against its new directory.
    if let Err(e) = AircraftSpec::load(&fitted_path)
        .and_then(|(a, base)| crate::analysis::calibration::build_model(&a, &base).map(|_| ()))
    {
        eprintln!(
            "warning: {} does not load from {}: {e}\n  (relative paths in the aircraft resolve against the file's directory: copy it next to {})",
            FITTED_AIRCRAFT_FILE,
            out.display(),
            spec.aircraft_file.display()
        );
    }
    eprintln!(
        "wrote {}, {}, {} and {} sweep files in {}",
        fitted_path.display(),
        fit_json_path.display(),
        out.join(CONVERGENCE_FILE).display(),
        sweeps.len(),
        out.join(SWEEPS_DIR).display()
    );
    Ok(())
}

/// A number for the table: six significant digits.
fn number(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_string(), |x| format!("{x:.6}"))
}

/// The stdout table: the fitted keys, then every target's wanted and fitted value and residual.
#[must_use]
pub fn table(spec: &FitSpec, result: &FitResult) -> String {
    let best = result.best_start();
    let mut out = format!(
        "fit {}: best of {} starts is start {} (objective {:.6e}, {} evaluations)\n\n",
        spec.file,
        result.starts.len(),
        result.best,
        best.objective,
        result.starts.iter().map(|s| s.evaluations).sum::<usize>()
    );
    let _ = writeln!(
        out,
        "{:<32} {:>14} {:>14} {:>14} {:>14}",
        "key", "start", "fitted", "min", "max"
    );
    for (k, x) in spec.keys.iter().zip(&best.values) {
        let _ = writeln!(
            out,
            "{:<32} {:>14.6} {:>14.6} {:>14} {:>14}",
            k.key, k.start, x, k.min, k.max
        );
    }
    out.push('\n');
    let _ = writeln!(
        out,
        "{:<36} {:<30} {:>12} {:>12} {:>12} {:>10} {:>5}",
        "target", "kind", "wanted", "fitted", "difference", "tolerance", "met"
    );
    for (t, o) in spec.targets.iter().zip(&best.targets) {
        let kind = match &t.kind {
            TargetKind::Crossing { axis, .. } => format!("crossing {axis}"),
            TargetKind::DampingTrend { axis, rises, .. } => {
                format!("{} {axis}", if *rises { "rises" } else { "falls" })
            }
            other => other.key().to_string(),
        };
        // A trend wants a sign of the slope, not a value.
        let wanted = match &t.kind {
            TargetKind::DampingTrend { rises, .. } => {
                (if *rises { "> 0" } else { "< 0" }).to_string()
            }
            other => number(Some(other.wanted())),
        };
        let met = t.kind.is_met(o.residual);
        let _ = writeln!(
            out,
            "{:<36} {:<30} {:>12} {:>12} {:>12} {:>10} {:>5}",
            t.name,
            kind,
            wanted,
            number(o.value),
            number(o.value.map(|v| v - t.kind.wanted())),
            t.tolerance,
            if met { "yes" } else { "no" }
        );
        if let Some(reason) = &o.failure {
            let _ = writeln!(out, "    not measured: {reason}");
        }
    }
    out
}
