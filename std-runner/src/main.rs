//! The `silodem` command.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "silodem",
    version,
    about = "Deterministic DEM of granular silo discharge"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the kernel's analytic validations and print expected vs measured (Markdown).
    Validate {
        /// Steps of the energy-conservation check.
        #[arg(long, default_value_t = 100_000)]
        energy_steps: u64,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Validate { energy_steps } => {
            let checks = silodem::validate::all(energy_steps);
            print!("{}", silodem::validate::markdown(&checks));
            if checks.iter().all(|c| c.passed()) {
                ExitCode::SUCCESS
            } else {
                eprintln!("some validations failed");
                ExitCode::FAILURE
            }
        }
    }
}
