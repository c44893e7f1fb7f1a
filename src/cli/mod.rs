//! The `tiltsweep` command line: argument parsing (clap) and one thin function per command that
//! calls the library.

pub mod commands;
pub mod convert;

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// Aeroelastic stability of tiltrotor aircraft in conversion flight.
#[derive(Debug, Parser)]
#[command(name = "tiltsweep", version, about)]
pub struct Cli {
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// One flight condition: trim and the Floquet mode table.
    Point(PointArgs),
    /// Export the periodic linear system A(psi) (JSON and NumPy .npy).
    Linearize(LinearizeArgs),
    /// Conversion time history with the auto-pilot, per inflow model (CSV, JSON, SVG).
    Convert(convert::ConvertArgs),
    /// Validate an aircraft or C81 airfoil file and explain every problem.
    Check {
        /// The file to check.
        file: PathBuf,
    },
}

/// Arguments of `point`.
#[derive(Debug, clap::Args)]
pub struct PointArgs {
    /// Aircraft file (TOML).
    #[arg(long, default_value = "assets/aircraft/baseline.toml")]
    pub aircraft: PathBuf,
    /// Pylon tilt (deg): 0 helicopter mode, 90 airplane mode.
    #[arg(long)]
    pub tilt: f64,
    /// Flight speed V / (Omega R).
    #[arg(long)]
    pub speed: f64,
    /// Inflow model, overriding the aircraft file: uniform or momentum.
    #[arg(long)]
    pub inflow: Option<String>,
    /// Print JSON (schema `tiltsweep.point.v1`, docs/cli.md) instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `linearize`.
#[derive(Debug, clap::Args)]
pub struct LinearizeArgs {
    /// The flight condition.
    #[command(flatten)]
    pub point: PointArgs,
    /// Azimuth samples over one period.
    #[arg(long, default_value_t = 24)]
    pub samples: usize,
    /// Output file: FILE.json gets names and matrices, FILE.npy (same stem) the A(psi) array.
    #[arg(long)]
    pub export: PathBuf,
}
