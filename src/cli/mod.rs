//! The `tiltsweep` command line: argument parsing (clap) and one file per command, each with
//! its arguments and an `exec` that calls the library (cargo's layout).
//!
//! | module | command | calls |
//! |---|---|---|
//! | [`tui`] | `tiltsweep [tui [SWEEP]]` | [`crate::tui::run`] |
//! | `run` | `run SWEEP` | [`crate::sweep::study::run`] |
//! | [`plot`] | `plot DIR` | [`crate::sweep::study::redraw`] |
//! | [`merge`] | `merge DIR...` | [`crate::sweep::study::merge`] |
//! | [`point`] | `point` | [`crate::analysis::modes::analyze_point`] |
//! | [`modes`] | `modes` | [`crate::analysis::vacuum_modes::vacuum_modes`] |
//! | [`linearize`] | `linearize` | [`crate::analysis::modes::sample_state_matrices`] |
//! | [`convert`] | `convert` | [`crate::analysis::simulate`], [`crate::plot::render_history_comparison`] |
//! | [`fit`] | `fit FIT` | [`crate::fit`]: spec, search, outputs |
//! | [`check`] | `check FILE` | [`crate::model`] validation, [`crate::sweep::study::validate_sweep`] |
//!
//! Every command returns a [`CliError`] ([`error`]); commands import only `error` and, for
//! `linearize`, the flight condition of [`point`]: no module cycle.

pub mod check;
pub mod convert;
pub mod error;
pub mod fit;
pub mod linearize;
pub mod merge;
pub mod modes;
pub mod overrides;
pub mod plot;
pub mod point;
pub mod progress;
pub mod run;
pub mod shard;
pub mod tui;

pub use error::CliError;

use clap::{Parser, Subcommand};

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
    Tui(tui::TuiArgs),
    /// Run a sweep headless: progress bar on a terminal, plain lines otherwise; writes
    /// points.jsonl, modes.csv, summary.json and charts/*.svg.
    Run(run::RunArgs),
    /// Draw the charts again from stored results (no recomputation).
    Plot(plot::PlotArgs),
    /// Join shard results into one result set; reports missing or duplicated points.
    Merge(merge::MergeArgs),
    /// One flight condition: trim and the Floquet mode table.
    Point(point::PointArgs),
    /// The structure's coupled modes in vacuum (rotor spinning, no aerodynamics), with the wing
    /// coordinates' generalized masses and what the pylon and the rotor add.
    Modes(modes::ModesArgs),
    /// Export the periodic linear system A(psi) (JSON and NumPy .npy).
    Linearize(linearize::LinearizeArgs),
    /// Conversion time history with the auto-pilot, per inflow model (CSV, JSON, SVG).
    Convert(convert::ConvertArgs),
    /// Fit aircraft keys within bounds to stability targets (crossings, dampings,
    /// frequencies); writes the fitted aircraft, fit.json, a convergence chart and sweep files.
    Fit(fit::FitArgs),
    /// Validate an aircraft, sweep, fit or C81 airfoil file and explain every problem.
    Check(check::CheckArgs),
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        None => tui::exec(&tui::TuiArgs::default()),
        Some(Command::Tui(args)) => tui::exec(&args),
        Some(Command::Run(args)) => run::exec(&args),
        Some(Command::Plot(args)) => plot::exec(&args),
        Some(Command::Merge(args)) => merge::exec(&args),
        Some(Command::Point(args)) => point::exec(&args),
        Some(Command::Modes(args)) => modes::exec(&args),
        Some(Command::Linearize(args)) => linearize::exec(&args),
        Some(Command::Convert(args)) => convert::exec(&args),
        Some(Command::Fit(args)) => fit::exec(&args),
        Some(Command::Check(args)) => check::exec(&args),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::model::aircraft::InflowModelKind;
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
            Some(Command::Tui(tui::TuiArgs { sweep: Some(p), .. })) if p == std::path::Path::new("sweeps/default.toml")
        ));
        let cli = Cli::try_parse_from(["tiltsweep", "tui"]).unwrap();
        assert!(matches!(
            cli.command,
            Some(Command::Tui(tui::TuiArgs { sweep: None, .. }))
        ));
    }

    #[test]
    fn inflow_models_are_parsed_by_clap() {
        let cli = Cli::try_parse_from([
            "tiltsweep",
            "point",
            "--tilt",
            "0",
            "--speed",
            "0.2",
            "--inflow",
            "peters_he",
        ])
        .unwrap();
        assert!(matches!(
            cli.command,
            Some(Command::Point(point::PointArgs {
                inflow: Some(InflowModelKind::PetersHe),
                ..
            }))
        ));
        let cli = Cli::try_parse_from(["tiltsweep", "convert", "--speed", "0.3"]).unwrap();
        let Some(Command::Convert(args)) = cli.command else {
            panic!("not convert");
        };
        assert_eq!(
            args.inflow,
            [InflowModelKind::Uniform, InflowModelKind::PetersHe]
        );
        let cli = Cli::try_parse_from([
            "tiltsweep",
            "convert",
            "--speed",
            "0.3",
            "--inflow",
            "momentum,uniform",
        ])
        .unwrap();
        let Some(Command::Convert(args)) = cli.command else {
            panic!("not convert");
        };
        assert_eq!(
            args.inflow,
            [InflowModelKind::Momentum, InflowModelKind::Uniform]
        );
        // A bad name is a usage error (exit code 2) naming the flag and the accepted values.
        let err = Cli::try_parse_from([
            "tiltsweep",
            "point",
            "--tilt",
            "0",
            "--speed",
            "0.2",
            "--inflow",
            "vortex",
        ])
        .unwrap_err();
        assert_eq!(err.exit_code(), 2);
        let text = err.to_string();
        assert!(
            text.contains("--inflow") && text.contains("vortex"),
            "{text}"
        );
        assert!(text.contains("uniform, momentum, peters_he"), "{text}");
    }
}
