//! The `silodem` command: the command line (clap) and the one mapping from a command's
//! error to the exit status. Each command lives in `silodem::commands`.

use clap::{Parser, Subcommand};
use silodem::commands::{self, cg, plan, run, scene, sweep, trade, validate};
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
    /// Fill, settle and discharge a silo; write summary.json, discharge.csv, plots, checkpoints.
    Run(run::RunArgs),
    /// Continue an interrupted run from its folder.
    Resume(run::ResumeArgs),
    /// Print a preset scene (default, paper, tiny) as TOML.
    Scene(scene::SceneArgs),
    /// Print what a scene models and its derived constants and cost.
    Plan(plan::PlanArgs),
    /// Time-averaged coarse-grained fields from the particle dumps of a run folder
    /// (the contact stress too where the dumps hold their contacts); writes OUT/fields,
    /// OUT/plots and OUT/cg_summary.json.
    Cg(cg::CgArgs),
    /// Run a grid of scenes (resumable: finished runs are skipped; runs sharing a fill
    /// start from one bed settled in OUT/beds) and write results.csv.
    Sweep(sweep::SweepArgs),
    /// Fits, figures and a Markdown report (with the paper's claims) of a sweep folder.
    Report(sweep::ReportArgs),
    /// The speed–accuracy study over Young's modulus × time step (resumable): writes
    /// results.csv, trade.md (tables, Pareto front) and trade.png into OUT.
    Trade(trade::TradeArgs),
    /// Run the kernel's analytic validations and print expected vs measured (Markdown).
    Validate(validate::ValidateArgs),
}

fn main() -> ExitCode {
    let outcome = match Cli::parse().command {
        Command::Run(a) => run::run(&a),
        Command::Resume(a) => run::resume(&a),
        Command::Scene(a) => scene::scene(&a),
        Command::Plan(a) => plan::plan(&a),
        Command::Cg(a) => cg::cg(&a),
        Command::Sweep(a) => sweep::sweep(&a),
        Command::Report(a) => sweep::report(&a),
        Command::Trade(a) => trade::trade(&a),
        Command::Validate(a) => validate::validate(&a),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => exit(&e),
    }
}

/// Print `e` on stderr and return its exit status (2: bad input, 1: the work failed).
fn exit(e: &commands::CommandError) -> ExitCode {
    // An MPI rank's failure is printed before the ranks leave (`Reported`).
    if !matches!(e, commands::CommandError::Reported { .. }) {
        eprintln!("{e}");
    }
    ExitCode::from(e.exit_code())
}
