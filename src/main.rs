//! The `tiltsweep` binary: parses arguments and calls the library (`tiltsweep::cli`).
use clap::Parser;
use std::process::ExitCode;
use tiltsweep::cli::Cli;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match tiltsweep::cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("tiltsweep: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
