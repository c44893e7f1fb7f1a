//! The commands: each parses its validated inputs and calls the library.

use super::{Cli, Command, LinearizeArgs, PointArgs};
use crate::analysis::linearize::JacobianScratch;
use crate::analysis::modes::{PointSettings, PointWorkspace, analyze_point, sample_state_matrices};
use crate::analysis::trim::trim;
use crate::model::aircraft::{AircraftSpec, InflowModelKind};
use crate::model::input::{InputError, InputIssue};
use crate::model::system::{FlightCondition, Model};
use serde_json::json;
use std::io::Write;
use std::path::Path;

/// A command's failure, with its exit code.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input (exit code 2).
    #[error("{0}")]
    Input(#[from] InputError),
    /// The analysis failed (exit code 1).
    #[error("{0}")]
    Analysis(String),
    /// Output could not be written (exit code 1).
    #[error("{path}: {message}")]
    Output {
        /// File.
        path: String,
        /// Cause.
        message: String,
    },
}

impl CliError {
    /// 2 for bad input, 1 for a failed analysis or output.
    #[must_use]
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Input(_) => 2,
            _ => 1,
        }
    }
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        None => tui(None),
        Some(command) => run_command(command),
    }
}

/// `tiltsweep` or `tiltsweep tui [SWEEP]`: the workstation.
fn tui(sweep: Option<&Path>) -> Result<(), CliError> {
    crate::tui::run(sweep).map_err(|e| match e {
        crate::tui::TuiError::Input(e) => CliError::Input(e),
        crate::tui::TuiError::Terminal(e) => CliError::Output {
            path: "<terminal>".into(),
            message: e.to_string(),
        },
    })
}

fn run_command(command: Command) -> Result<(), CliError> {
    match command {
        Command::Tui { sweep } => tui(sweep.as_deref()),
        Command::Point(args) => point(&args),
        Command::Linearize(args) => linearize(&args),
        Command::Check { file } => check(&file),
        Command::Run {
            sweep,
            out,
            jobs,
            shard,
            resume,
            refine,
        } => super::sweep_cmd::run(
            &sweep,
            out.as_deref(),
            jobs,
            shard.as_deref(),
            resume,
            refine,
        ),
        Command::Plot { dir, to } => super::sweep_cmd::plot(&dir, to.as_deref()),
        Command::Merge { dirs, out } => super::sweep_cmd::merge(&dirs, &out),
        Command::Convert(args) => super::convert::convert(&args),
    }
}

fn command_line_issue(key: &str, value: impl std::fmt::Display, message: &str) -> CliError {
    CliError::Input(InputError::single(InputIssue::new(
        "<command line>",
        key,
        value,
        message,
    )))
}

/// Loads the aircraft and the flight condition of `point`-like arguments.
fn load_point(args: &PointArgs) -> Result<(Model, FlightCondition, f64), CliError> {
    if !(args.tilt.is_finite() && (-10.0..=100.0).contains(&args.tilt)) {
        return Err(command_line_issue(
            "--tilt",
            args.tilt,
            "must lie in [-10, 100] deg",
        ));
    }
    if !(args.speed.is_finite() && (0.0..=2.0).contains(&args.speed)) {
        return Err(command_line_issue(
            "--speed",
            args.speed,
            "V/(Omega R) must lie in [0, 2]",
        ));
    }
    let (mut spec, base) = AircraftSpec::load(&args.aircraft)?;
    if let Some(inflow) = &args.inflow {
        spec.inflow.model = match inflow.as_str() {
            "uniform" => InflowModelKind::Uniform,
            "momentum" => InflowModelKind::Momentum,
            "peters_he" => InflowModelKind::PetersHe,
            other => {
                return Err(command_line_issue(
                    "--inflow",
                    other,
                    "must be one of: uniform, momentum, peters_he",
                ));
            }
        };
    }
    let file = args.aircraft.display().to_string();
    let model = Model::new(&spec, &base).map_err(|mut e| {
        for issue in &mut e.issues {
            issue.file.clone_from(&file);
        }
        CliError::Input(e)
    })?;
    let ct = spec.target_thrust_coefficient();
    Ok((model, FlightCondition::steady(args.tilt, args.speed), ct))
}

fn point(args: &PointArgs) -> Result<(), CliError> {
    let (model, cond, ct) = load_point(args)?;
    let settings = PointSettings::for_model(&model);
    let mut ws = PointWorkspace::new(&model);
    let result = analyze_point(&model, &cond, ct, &settings, None, &mut ws).map_err(|e| {
        CliError::Analysis(format!(
            "tilt {} deg, V/(Omega R) {}: {e}",
            args.tilt, args.speed
        ))
    })?;
    let t = &result.trim;
    let coning = model
        .layout
        .find("beta_0")
        .map_or(0.0, |i| t.mean_state(i).to_degrees());
    if args.json {
        let doc = json!({
            "schema": "tiltsweep.point.v1",
            "aircraft": args.aircraft.display().to_string(),
            "condition": {
                "tilt_deg": args.tilt,
                "speed_ratio": args.speed,
                "advance_ratio": cond.advance_ratio(),
                "axial_ratio": cond.axial_ratio(),
                "inflow_model": format!("{:?}", model.inflow.kind()).to_lowercase(),
            },
            "trim": {
                "collective_deg": t.controls.collective.to_degrees(),
                "cyclic_cos_deg": t.controls.cyclic_cos.to_degrees(),
                "cyclic_sin_deg": t.controls.cyclic_sin.to_degrees(),
                "thrust_coefficient": t.mean_thrust_coefficient(),
                "coning_deg": coning,
                "inflow_mean": t.mean_inflow(),
                "iterations": t.iterations,
                "residual_norm": t.residual_norm,
            },
            "modes": result.modes,
            "timings_s": result.timings,
        });
        println!("{}", serde_json::to_string_pretty(&doc).unwrap_or_default());
        return Ok(());
    }
    let mut out = std::io::stdout().lock();
    let _ = writeln!(
        out,
        "tilt {:.1} deg, V/(Omega R) = {:.3} (mu = {:.3}, mu_z = {:.3}), inflow {:?}",
        args.tilt,
        args.speed,
        cond.advance_ratio(),
        cond.axial_ratio(),
        model.inflow.kind()
    );
    let _ = writeln!(
        out,
        "trim: theta_0 = {:.3} deg, theta_1c = {:.3} deg, theta_1s = {:.3} deg, C_T = {:.5}, beta_0 = {:.3} deg, lambda = {:.4} ({} iterations, residual {:.1e})",
        t.controls.collective.to_degrees(),
        t.controls.cyclic_cos.to_degrees(),
        t.controls.cyclic_sin.to_degrees(),
        t.mean_thrust_coefficient(),
        coning,
        t.mean_inflow(),
        t.iterations,
        t.residual_norm
    );
    let _ = writeln!(
        out,
        "{:<16} {:>9} {:>8} {:>11} {:>9}  dominant states",
        "mode", "freq Hz", "/rev", "damp 1/s", "ratio"
    );
    for m in &result.modes {
        let dom: Vec<String> = m
            .dominant_states
            .iter()
            .map(|(n, p)| format!("{n} {:.0}%", 100.0 * p))
            .collect();
        let flag = if m.damping_per_s < 0.0 {
            "  UNSTABLE"
        } else {
            ""
        };
        let _ = writeln!(
            out,
            "{:<16} {:>9.3} {:>8.4} {:>11.4} {:>9.4}  {}{}",
            m.label,
            m.frequency_hz,
            m.frequency_per_rev,
            m.damping_per_s,
            m.damping_ratio,
            dom.join(", "),
            flag
        );
    }
    Ok(())
}

fn linearize(args: &LinearizeArgs) -> Result<(), CliError> {
    if args.samples < 3 || args.samples > 720 {
        return Err(command_line_issue(
            "--samples",
            args.samples,
            "must lie in [3, 720]",
        ));
    }
    let (model, cond, ct) = load_point(&args.point)?;
    let settings = PointSettings::for_model(&model);
    let sol = trim(&model, &cond, ct, &settings.trim, None)
        .map_err(|e| CliError::Analysis(format!("trim: {e}")))?;
    let mut scratch = JacobianScratch::default();
    let samples = sample_state_matrices(&model, &sol, args.samples, &mut scratch)
        .map_err(|e| CliError::Analysis(format!("linearization: {e}")))?;
    let n = model.n_states();
    let psi: Vec<f64> = (0..args.samples)
        .map(|k| sol.period * k as f64 / args.samples as f64)
        .collect();
    let matrices: Vec<Vec<Vec<f64>>> = samples
        .iter()
        .map(|a| {
            (0..n)
                .map(|i| (0..n).map(|j| a[(i, j)]).collect())
                .collect()
        })
        .collect();
    let json_path = args.export.with_extension("json");
    let npy_path = args.export.with_extension("npy");
    let doc = json!({
        "schema": "tiltsweep.linear.v1",
        "aircraft": args.point.aircraft.display().to_string(),
        "condition": {"tilt_deg": args.point.tilt, "speed_ratio": args.point.speed},
        "time": "psi = Omega t (rad); x' = dx/dpsi = A(psi) x",
        "rotor_speed_rad_s": model.rotor.omega_rad_s,
        "period_psi": sol.period,
        "state_names": model.layout.state_names(),
        "psi": psi,
        "A": matrices,
        "npy": npy_path.file_name().map(|f| f.to_string_lossy().to_string()),
    });
    write_file(
        &json_path,
        serde_json::to_string(&doc).unwrap_or_default().as_bytes(),
    )?;
    let mut flat = Vec::with_capacity(args.samples * n * n);
    for a in &samples {
        for i in 0..n {
            for j in 0..n {
                flat.push(a[(i, j)]);
            }
        }
    }
    write_file(&npy_path, &npy_bytes(&flat, &[args.samples, n, n]))?;
    println!(
        "wrote {} and {} ({} samples of a {n} x {n} A(psi))",
        json_path.display(),
        npy_path.display(),
        args.samples
    );
    Ok(())
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    std::fs::write(path, bytes).map_err(|e| CliError::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// A NumPy `.npy` (format 1.0) file of little-endian f64 in C order.
#[must_use]
pub fn npy_bytes(data: &[f64], shape: &[usize]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(ToString::to_string).collect();
    let shape_text = if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    };
    let mut header = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': {shape_text}, }}");
    // Magic (6) + version (2) + header length (2) + header, padded to a multiple of 64 with a
    // final newline.
    let total = 10 + header.len() + 1;
    let pad = (64 - total % 64) % 64;
    header.push_str(&" ".repeat(pad));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + 8 * data.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for v in data {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

fn check(file: &Path) -> Result<(), CliError> {
    let name = file.display().to_string();
    let is_toml = file.extension().is_some_and(|e| e == "toml");
    if is_toml {
        let (spec, base) = AircraftSpec::load(file)?;
        Model::new(&spec, &base).map_err(|mut e| {
            for issue in &mut e.issues {
                issue.file.clone_from(&name);
            }
            CliError::Input(e)
        })?;
        println!(
            "{name}: aircraft OK ({} blades, solidity {:.4}, target C_T {:.5})",
            spec.rotor.blades,
            spec.solidity(),
            spec.target_thrust_coefficient()
        );
        return Ok(());
    }
    let is_c81 = file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("c81"));
    if is_c81 {
        // Reads, parses and validates (alpha over -180..180 deg, increasing grids, finite
        // values); every problem names the file, the table entry and its value.
        let table = crate::model::airfoil::C81Table::read(file)?;
        let data = table.to_data();
        let describe = |grid: &crate::model::airfoil::CoefficientGrid| {
            format!(
                "{} alpha x {} Mach, Mach {}..{}",
                grid.alpha_deg.len(),
                grid.mach.len(),
                grid.mach.first().copied().unwrap_or(f64::NAN),
                grid.mach.last().copied().unwrap_or(f64::NAN)
            )
        };
        println!(
            "{name}: C81 airfoil '{}' OK (lift {}; drag {}; moment {})",
            table.name().trim(),
            describe(&data.lift),
            describe(&data.drag),
            describe(&data.moment)
        );
        return Ok(());
    }
    Err(command_line_issue(
        "FILE",
        name,
        "unknown file type: expected an aircraft .toml or a C81 airfoil table .c81",
    ))
}
