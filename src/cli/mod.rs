//! The `tiltsweep` command line: argument parsing (clap) and one thin function per command that
//! calls the library.

pub mod commands;
pub mod convert;
pub mod sweep_cmd;

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// Aeroelastic stability of tiltrotor aircraft in conversion flight.
#[derive(Debug, Parser)]
#[command(name = "tiltsweep", version, about)]
pub struct Cli {
    /// The command; none opens the workstation on the built-in default study.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// The terminal workstation on a sweep file (default: the built-in default study).
    Tui {
        /// The sweep file (TOML, docs/sweeps.md).
        sweep: Option<PathBuf>,
    },
    /// Run a sweep headless: progress bar on a terminal, plain lines otherwise; writes
    /// points.jsonl, modes.csv, summary.json and charts/*.svg.
    Run {
        /// The sweep file (TOML, docs/sweeps.md).
        sweep: PathBuf,
        /// Results directory (default results/SWEEP_NAME, and results/SWEEP_NAME/shard-K-of-N for a
        /// shard).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: the sweep file's `run.jobs`, else one per core).
        #[arg(long)]
        jobs: Option<usize>,
        /// Evaluate shard K of N (`K/N`, 0 <= K < N), or `slurm` to take it from the job array:
        /// K = (SLURM_ARRAY_TASK_ID - MIN) / STEP, N = SLURM_ARRAY_TASK_COUNT (docs/cluster.md).
        #[arg(long)]
        shard: Option<String>,
        /// Continue an interrupted run in the same directory: finished points are kept.
        #[arg(long)]
        resume: bool,
        /// Refine every zero-damping crossing along tilt or speed by bisection (new points
        /// evaluated, mode followed by its shape) to 1/1000 of the grid spacing.
        #[arg(long)]
        refine: bool,
    },
    /// Draw the charts again from stored results (no recomputation).
    Plot {
        /// Results directory.
        dir: PathBuf,
        /// Where to write the charts (default DIR/charts).
        #[arg(long)]
        to: Option<PathBuf>,
    },
    /// Join shard results into one result set; reports missing or duplicated points.
    Merge {
        /// Shard result directories.
        dirs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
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
    /// Inflow model, overriding the aircraft file: uniform, momentum or peters_he (the
    /// aircraft's `[inflow]` harmonics, shape functions and wake bending apply).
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

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn command_line_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn no_arguments_mean_the_workstation() {
        assert!(
            Cli::try_parse_from(["tiltsweep"])
                .unwrap()
                .command
                .is_none()
        );
        let cli = Cli::try_parse_from(["tiltsweep", "tui", "sweeps/default.toml"]).unwrap();
        assert!(matches!(
            cli.command,
            Some(Command::Tui { sweep: Some(p) }) if p == std::path::Path::new("sweeps/default.toml")
        ));
        let cli = Cli::try_parse_from(["tiltsweep", "tui"]).unwrap();
        assert!(matches!(cli.command, Some(Command::Tui { sweep: None })));
    }
}
