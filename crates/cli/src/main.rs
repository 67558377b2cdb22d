//! `probesim`: run scenes, benchmarks, experiments and kinematics from the command line.

mod commands;
mod error;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// probesim: a fast, deterministic simulator of a da Vinci PSM probe pressing on rigid and
/// soft bodies.
#[derive(Parser)]
#[command(name = "probesim", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Forward/inverse kinematics of the dVRK PSM and the probe PSM.
    Psm(commands::psm::PsmArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let mut stdout = std::io::stdout().lock();
    let result = match &cli.command {
        Command::Psm(args) => commands::psm::run(args, &mut stdout),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("probesim: {e}");
            e.exit_code()
        }
    }
}
