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
    /// Time-averaged coarse-grained fields from the particle dumps of a run folder
    /// (kinetic fields only: dumps hold no forces); writes OUT/fields, OUT/plots and
    /// OUT/cg_summary.json.
    Cg {
        /// The run folder (particles_NNNNNN.csv dumps, scene.toml, summary.json).
        dir: PathBuf,
        /// Output folder (default: DIR/cg).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Kernel: gaussian, lucy or heaviside (default: the scene's [cg], else gaussian).
        #[arg(long)]
        kernel: Option<String>,
        /// Kernel width w, m (default: the mean particle radius).
        #[arg(long)]
        width: Option<f64>,
        /// axisymmetric or cartesian.
        #[arg(long)]
        geometry: Option<String>,
        /// Nodes, e.g. 21,90 (nr,nz) or 21,21,90 (nx,ny,nz).
        #[arg(long, value_delimiter = ',')]
        grid: Option<Vec<usize>>,
        /// First dump used, s after the opening (default: discharge.skip_initial).
        #[arg(long)]
        start: Option<f64>,
        /// Last dump used, s after the opening.
        #[arg(long)]
        end: Option<f64>,
        /// Use every dump in the window, not only those in flowing intervals.
        #[arg(long)]
        all: bool,
    },
    /// Run a grid of scenes (resumable: finished runs are skipped) and write results.csv.
    Sweep {
        /// The sweep file (TOML: name, base, parallel, [grid]).
        file: PathBuf,
        /// Output folder (default: sweep-NAME next to the current directory).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Runs at once (default: the file's `parallel`, else the cores).
        #[arg(long)]
        parallel: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Fits, figures and a Markdown report (with the paper's claims) of a sweep folder.
    Report {
        /// The sweep's output folder.
        dir: PathBuf,
    },
    /// The speed–accuracy study over Young's modulus × time step (resumable): writes
    /// results.csv, trade.md (tables, Pareto front) and trade.png into OUT.
    Trade {
        /// Output folder.
        #[arg(long, default_value = "trade")]
        out: PathBuf,
        /// Young's moduli, Pa (comma-separated).
        #[arg(long, value_delimiter = ',', default_values_t = silodem::trade::YOUNGS)]
        youngs: Vec<f64>,
        /// Steps per Hertz time k, dt = t_H / k (comma-separated).
        #[arg(long, value_delimiter = ',', default_values_t = silodem::trade::DIVISORS)]
        divisors: Vec<f64>,
        /// Only the collision and energy tests (no discharges).
        #[arg(long)]
        no_discharges: bool,
        /// Discharges at once (default: the cores).
        #[arg(long)]
        parallel: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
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

/// Run (or continue) `run` on its domains until done or stopped, and report.
fn advance(
    mut run: Run,
    domains: Option<usize>,
    quiet: bool,
    max_steps: Option<u64>,
    dir: &std::path::Path,
) -> ExitCode {
    run.set_domains(domains.unwrap_or_else(|| default_domains(run.engine.len())));
    let opts = RunOptions {
        quiet: quiet || !std::io::stderr().is_terminal(),
        stop: Some(&STOP),
        max_steps,
    };
    match run.advance(&opts) {
        Ok(s) => {
            report(&s, dir);
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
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
            let run = match Run::start(parsed, &source, &out) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("error: {scene}: {e}");
                    return ExitCode::from(2);
                }
            };
            advance(run, domains, quiet, max_steps, &out)
        }
        Command::Resume {
            dir,
            quiet,
            max_steps,
            domains,
        } => {
            install_ctrl_c();
            let run = match Run::resume(&dir) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("error: {}: {e}", dir.display());
                    return ExitCode::from(2);
                }
            };
            advance(run, domains, quiet, max_steps, &dir)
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
        Command::Cg {
            dir,
            out,
            kernel,
            width,
            geometry,
            grid,
            start,
            end,
            all,
        } => {
            let kernel = match kernel.as_deref() {
                None => None,
                Some("gaussian") => Some(silodem::cg::KernelKind::Gaussian),
                Some("lucy") => Some(silodem::cg::KernelKind::Lucy),
                Some("heaviside") => Some(silodem::cg::KernelKind::Heaviside),
                Some(k) => {
                    eprintln!("error: --kernel {k}: allowed gaussian, lucy, heaviside");
                    return ExitCode::from(2);
                }
            };
            let geometry = match geometry.as_deref() {
                None => None,
                Some("axisymmetric") => Some(silodem::cg::Geometry::Axisymmetric),
                Some("cartesian") => Some(silodem::cg::Geometry::Cartesian),
                Some(g) => {
                    eprintln!("error: --geometry {g}: allowed axisymmetric, cartesian");
                    return ExitCode::from(2);
                }
            };
            let overrides = silodem::run::cg_dumps::DumpOverrides {
                kernel,
                width,
                geometry,
                grid,
                start,
                end,
                flowing_only: all.then_some(false),
            };
            let out = out.unwrap_or_else(|| dir.join("cg"));
            match silodem::run::cg_dumps::from_dumps(&dir, &overrides, &out) {
                Ok(r) => {
                    let f = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.5}"));
                    println!(
                        "{} of {} dumps averaged; Q_cg = {} ± {} kg/s (particle count: {} kg/s); \
                         <p^k> over the orifice = {} ± {} Pa; contact stress not computed (dumps \
                         hold no forces) -> {}",
                        r.samples,
                        r.dumps,
                        f(r.flow_rate_cg_kg_per_s),
                        f(r.flow_rate_cg_ci95_kg_per_s),
                        f(r.flow_rate_kg_per_s),
                        f(r.kinetic_pressure_orifice_pa),
                        f(r.kinetic_pressure_orifice_ci95_pa),
                        out.display()
                    );
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Sweep {
            file,
            out,
            parallel,
            quiet,
        } => {
            let spec = match silodem::sweep::load(&file) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            install_ctrl_c();
            let out = out.unwrap_or_else(|| PathBuf::from(format!("sweep-{}", spec.name)));
            let base = file.parent().map(|p| p.to_path_buf()).unwrap_or_default();
            let opts = silodem::sweep::SweepOptions {
                parallel,
                stop: Some(&STOP),
                on_finished: None,
                quiet: quiet || !std::io::stderr().is_terminal(),
            };
            match silodem::sweep::run_sweep(&spec, &base, &out, &opts) {
                Ok(r) => {
                    println!(
                        "{}: {} runs finished now, {} already done, {} unfinished -> {}",
                        spec.name,
                        r.ran.len(),
                        r.skipped.len(),
                        r.unfinished.len(),
                        out.join("results.csv").display()
                    );
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Report { dir } => match silodem::sweep::report::write_report(&dir) {
            Ok(_) => {
                println!("{}", dir.join("report.md").display());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
        Command::Trade {
            out,
            youngs,
            divisors,
            no_discharges,
            parallel,
            quiet,
        } => {
            for (field, values, min, range) in [
                ("--youngs", &youngs, f64::MIN_POSITIVE, "> 0 Pa"),
                ("--divisors", &divisors, 1.0, ">= 1"),
            ] {
                if let Some(v) = values.iter().find(|v| !(v.is_finite() && **v >= min)) {
                    eprintln!("error: {field}: {v} is outside the allowed range ({range})");
                    return ExitCode::from(2);
                }
            }
            let opts = silodem::trade::TradeOptions {
                youngs,
                divisors,
                discharges: !no_discharges,
                parallel,
                quiet: quiet || !std::io::stderr().is_terminal(),
                stop: Some(&STOP),
            };
            install_ctrl_c();
            match silodem::trade::write_trade(&out, &opts) {
                Ok(t) => {
                    print!("{}", t.markdown());
                    println!("-> {}", out.join("trade.md").display());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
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
