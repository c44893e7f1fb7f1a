//! `tiltsweep point`: one flight condition, trimmed, with its Floquet mode table.

use super::error::CliError;
use crate::analysis::modes::{PointSettings, PointWorkspace, analyze_point};
use crate::model::aircraft::InflowModelKind;
use crate::model::input::ranges;
use crate::model::system::{FlightCondition, Model};

use crate::sweep::running::record::TrimRecord;
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `point`.
#[derive(Debug, clap::Args)]
pub struct PointArgs {
    /// Aircraft file (TOML).
    #[arg(long, default_value = "assets/aircraft/baseline.toml")]
    pub aircraft: PathBuf,
    /// Pylon tilt (deg): 0 helicopter mode, 90 airplane mode.
    #[arg(long, allow_negative_numbers = true)]
    pub tilt: f64,
    /// Flight speed V/(Omega R).
    #[arg(long, allow_negative_numbers = true)]
    pub speed: f64,
    /// Inflow model, overriding the aircraft file (the aircraft's `[inflow]` harmonics, shape
    /// functions and wake bending apply).
    #[arg(long, value_enum)]
    pub inflow: Option<InflowModelKind>,
    /// Peters-He wake-bending coefficient K_R (paper eq. 25-27), overriding
    /// `inflow.wake_bending`; needs the `peters_he` inflow model (file or `--inflow`).
    #[arg(long, allow_negative_numbers = true, value_name = "K_R")]
    pub wake_bending: Option<f64>,
    /// Override an aircraft key (repeatable), as a sweep's overrides do:
    /// `--set wing.modes.q1.mass=5000`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Print JSON (schema `tiltsweep.point.v1`, docs/cli.md) instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Loads the aircraft and the flight condition of `point`-like arguments: the model, the
/// condition and the trim target C_T.
pub(super) fn load_point(args: &PointArgs) -> Result<(Model, FlightCondition, f64), CliError> {
    if let Some(m) = ranges::outside(args.tilt, ranges::TILT_DEG, " deg") {
        return Err(CliError::usage("--tilt", args.tilt, m));
    }
    if let Some(m) = ranges::outside_speed_ratio(args.speed) {
        return Err(CliError::usage("--speed", args.speed, m));
    }
    let (mut spec, base) = super::overrides::load_aircraft(&args.aircraft, &args.set)?;
    if let Some(inflow) = args.inflow {
        spec.inflow.model = inflow;
    }
    if let Some(k_r) = args.wake_bending {
        spec.inflow.wake_bending = k_r;
    }
    if args.inflow.is_some() || args.wake_bending.is_some() {
        // The flags obey the file's rules (K_R in [-10, 10], only with peters_he).
        spec.validate("<command line: --inflow, --wake-bending>")?;
    }
    let (model, _) = super::overrides::model_of(&spec, &base, &args.aircraft)?;
    let ct = spec.target_thrust_coefficient();
    Ok((model, FlightCondition::steady(args.tilt, args.speed), ct))
}

/// Runs `point`: trim and the Floquet mode table of one flight condition, as a table or JSON.
pub fn exec(args: &PointArgs) -> Result<(), CliError> {
    let (model, cond, ct) = load_point(args)?;
    let settings = PointSettings::for_model(&model);
    let mut ws = PointWorkspace::new(&model);
    let result = analyze_point(&model, &cond, ct, &settings, None, &mut ws).map_err(|e| {
        CliError::analysis_in(
            format!("tilt {} deg, V/(Omega R) {}", args.tilt, args.speed),
            e,
        )
    })?;
    let t = &result.trim;
    let trim = TrimRecord::of_solution(&model, t);
    if args.json {
        let doc = json!({
            "schema": "tiltsweep.point.v1",
            "aircraft": args.aircraft.display().to_string(),
            "condition": {
                "tilt_deg": args.tilt,
                "speed_ratio": args.speed,
                "advance_ratio": cond.advance_ratio(),
                "axial_ratio": cond.axial_ratio(),
                "inflow_model": model.inflow.kind(),
            },
            "trim": trim,
            "floquet": result.floquet,
            "modes": result.modes,
            "timings_s": result.timings,
        });
        crate::outln!("{}", serde_json::to_string_pretty(&doc).unwrap_or_default());
        return Ok(());
    }
    let mut out = std::io::stdout().lock();
    crate::sweep::running::record::write_point_table(
        &mut out,
        (args.tilt, args.speed),
        &cond,
        model.inflow.kind(),
        &trim,
        &result,
    )
    .map_err(|e| super::error::stdout_error(&e))
}
