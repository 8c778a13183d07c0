//! The `silodem` command.

use clap::{Parser, Subcommand};
use silodem::run::{plan_scene, Run, RunOptions};
use silodem::scene::{preset, Scene};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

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
    Run {
        /// Scene file, or a preset: default, paper, tiny.
        #[arg(default_value = "default")]
        scene: String,
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Stop (resumably) after this many steps.
        #[arg(long)]
        max_steps: Option<u64>,
        /// Domains (threads) of the decomposition; results are identical for any count.
        /// Default: the cores, but at least 5000 particles per domain.
        #[arg(long)]
        domains: Option<usize>,
    },
    /// Continue an interrupted run from its folder.
    Resume {
        /// The run's output folder.
        dir: PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Stop (resumably) after this many more steps.
        #[arg(long)]
        max_steps: Option<u64>,
        /// Domains (threads); results are identical for any count.
        #[arg(long)]
        domains: Option<usize>,
    },
    /// Print a preset scene (default, paper, tiny) as TOML.
    Scene {
        /// Preset name.
        #[arg(default_value = "default")]
        name: String,
    },
    /// Print what a scene models and its derived constants and cost.
    Plan {
        /// Scene file, or a preset.
        #[arg(default_value = "default")]
        scene: String,
    },
    /// Run the kernel's analytic validations and print expected vs measured (Markdown).
    Validate {
        /// Steps of the energy-conservation check.
        #[arg(long, default_value_t = 100_000)]
        energy_steps: u64,
    },
}

static STOP: AtomicBool = AtomicBool::new(false);

fn install_ctrl_c() {
    let _ = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::SeqCst) {
            // Second Ctrl-C: give up at once.
            std::process::exit(130);
        }
        eprintln!("\nstopping: writing checkpoint and summary (Ctrl-C again to abort)");
    });
}

/// The default domain count: the cores, but at least 5000 particles per domain (below
/// that the per-step synchronisation costs more than the second core gives).
fn default_domains(particles: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    cores.min(particles / 5000).max(1)
}

fn report(summary: &silodem::run::Summary, dir: &std::path::Path) {
    let q = summary
        .flow_rate_kg_per_s
        .map_or("-".to_string(), |q| format!("{q:.5}"));
    let ci = summary
        .flow_rate_ci95_kg_per_s
        .map_or("-".to_string(), |c| format!("{c:.5}"));
    println!(
        "{}: {} of {} particles out ({:.4} kg) in {:.3} s simulated; Q = {q} ± {ci} kg/s; clogged: {}; \
         {:.3e} particle-steps/s; state hash {}; {} -> {}",
        summary.scene,
        summary.discharged_count,
        summary.particles,
        summary.discharged_mass_kg,
        summary.simulated_time_s,
        summary.clogged,
        summary.particle_steps_per_second,
        summary.state_hash,
        if summary.finished { "finished" } else { "interrupted (resume with `silodem resume`)" },
        dir.display()
    );
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scene,
            out,
            quiet,
            max_steps,
            domains,
        } => {
            let (parsed, source) = match Scene::load(&scene) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("error: {scene}: {e}");
                    return ExitCode::from(2);
                }
            };
            install_ctrl_c();
            let mut run = match Run::start(parsed, &source, &out) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("error: {scene}: {e}");
                    return ExitCode::from(2);
                }
            };
            run.set_domains(domains.unwrap_or_else(|| default_domains(run.engine.len())));
            let opts = RunOptions {
                quiet: quiet || !std::io::stderr().is_terminal(),
                stop: Some(&STOP),
                max_steps,
            };
            match run.advance(&opts) {
                Ok(s) => {
                    report(&s, &out);
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Resume {
            dir,
            quiet,
            max_steps,
            domains,
        } => {
            install_ctrl_c();
            let mut run = match Run::resume(&dir) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("error: {}: {e}", dir.display());
                    return ExitCode::from(2);
                }
            };
            run.set_domains(domains.unwrap_or_else(|| default_domains(run.engine.len())));
            let opts = RunOptions {
                quiet: quiet || !std::io::stderr().is_terminal(),
                stop: Some(&STOP),
                max_steps,
            };
            match run.advance(&opts) {
                Ok(s) => {
                    report(&s, &dir);
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Scene { name } => match preset(&name) {
            Some(text) => {
                print!("{text}");
                ExitCode::SUCCESS
            }
            None => {
                eprintln!("error: no preset named {name:?} (presets: default, paper, tiny)");
                ExitCode::from(2)
            }
        },
        Command::Plan { scene } => {
            let (parsed, source) = match Scene::load(&scene) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("error: {scene}: {e}");
                    return ExitCode::from(2);
                }
            };
            match plan_scene(&parsed, &source) {
                Ok(plan) => {
                    print!("{}", silodem::run::describe_plan(&parsed, &plan));
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {scene}: {e}");
                    ExitCode::from(2)
                }
            }
        }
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
