//! `silodem run` and `silodem resume`: start (or continue) a run on its domains until it
//! is done or stopped, and print its summary line.

use super::{five, install_ctrl_c, quiet, CommandError, STOP};
use crate::run::{Run, RunOptions, Summary};
use crate::scene::Scene;
use std::path::{Path, PathBuf};

/// Arguments of `silodem run`.
#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// Scene file, or a preset: default, paper, tiny.
    #[arg(default_value = "default")]
    pub scene: String,
    /// Output folder.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Stop (resumably) after this many steps.
    #[arg(long)]
    pub max_steps: Option<u64>,
    /// Domains (threads) of the decomposition; results are identical for any count.
    /// Default: the cores, but at least 5000 particles per domain.
    #[arg(long)]
    pub domains: Option<usize>,
    /// Also write `plots/slice.gif`: the vertical slice through the axis, animated over
    /// the discharge (results do not change).
    #[arg(long)]
    pub animate: bool,
    /// Simulated time between the animation's frames, s.
    #[arg(long, default_value_t = 0.02, requires = "animate")]
    pub frame_interval: f64,
    /// One domain per MPI rank: start with `mpirun -n N silodem run SCENE --mpi`
    /// (results are identical for any N; rank 0 writes the outputs). Needs a build with
    /// `--features mpi`.
    #[arg(long)]
    pub mpi: bool,
    /// Particle dumps every this much simulated time, s (the scene's
    /// `output.dump_interval`; 0: none). The saved `scene.toml` holds the value used.
    #[arg(long)]
    pub dump_interval: Option<f64>,
    /// Dump formats, comma-separated: csv (particle list and contacts), vtu (binary VTK
    /// with `.pvd` series for ParaView) (the scene's `output.dump_formats`).
    #[arg(long, value_delimiter = ',')]
    pub dump_formats: Option<Vec<String>>,
}

/// Arguments of `silodem resume`.
#[derive(clap::Args, Debug)]
pub struct ResumeArgs {
    /// The run's output folder.
    pub dir: PathBuf,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Stop (resumably) after this many more steps.
    #[arg(long)]
    pub max_steps: Option<u64>,
    /// Domains (threads); results are identical for any count.
    #[arg(long)]
    pub domains: Option<usize>,
    /// One domain per MPI rank (`mpirun -n N silodem resume DIR --mpi`; a build with
    /// `--features mpi`). A run resumes on any number of ranks, threads or serially.
    #[arg(long)]
    pub mpi: bool,
}

/// The scene of `silodem run` and its text, with the dump options of the command line
/// applied (then the text is the scene's TOML, so the run folder's `scene.toml` holds
/// what ran).
pub fn load_scene(a: &RunArgs) -> Result<(Scene, String), CommandError> {
    let scene_error = |source| CommandError::Scene {
        what: a.scene.clone(),
        source,
    };
    let (mut parsed, source) = Scene::load(&a.scene).map_err(scene_error)?;
    if a.dump_interval.is_none() && a.dump_formats.is_none() {
        return Ok((parsed, source));
    }
    if let Some(d) = a.dump_interval {
        if !(d.is_finite() && d >= 0.0) {
            return Err(CommandError::Argument(format!(
                "--dump-interval {d}: allowed a finite interval >= 0 s (0: no dumps)"
            )));
        }
        parsed.output.dump_interval = d;
    }
    if let Some(f) = &a.dump_formats {
        if let Some(bad) = f.iter().find(|f| *f != "csv" && *f != "vtu") {
            return Err(CommandError::Argument(format!(
                "--dump-formats {bad}: allowed csv, vtu"
            )));
        }
        parsed.output.dump_formats = f.clone();
    }
    let text = parsed.to_toml();
    Ok((parsed, text))
}

/// `silodem run`.
pub fn run(a: &RunArgs) -> Result<(), CommandError> {
    if a.mpi {
        return super::ranks::run(a);
    }
    let (parsed, source) = load_scene(a)?;
    if a.animate && !(a.frame_interval.is_finite() && a.frame_interval > 0.0) {
        return Err(CommandError::Argument(format!(
            "--frame-interval {}: allowed a finite interval > 0 s",
            a.frame_interval
        )));
    }
    install_ctrl_c();
    let mut run = Run::start(parsed, &source, &a.out).map_err(|source| CommandError::Start {
        what: a.scene.clone(),
        source,
    })?;
    if a.animate {
        run.animate(a.frame_interval)
            .map_err(|source| CommandError::Start {
                what: a.scene.clone(),
                source,
            })?;
    }
    advance(run, a.domains, a.quiet, a.max_steps, &a.out)
}

/// `silodem resume`.
pub fn resume(a: &ResumeArgs) -> Result<(), CommandError> {
    if a.mpi {
        return super::ranks::resume(a);
    }
    install_ctrl_c();
    let run = Run::resume(&a.dir).map_err(|source| CommandError::Start {
        what: a.dir.display().to_string(),
        source,
    })?;
    advance(run, a.domains, a.quiet, a.max_steps, &a.dir)
}

/// The default domain count: the cores, but at least 5000 particles per domain (below
/// that the per-step synchronisation costs more than the second core gives).
pub fn default_domains(particles: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    cores.min(particles / 5000).max(1)
}

/// Run (or continue) `run` on its domains until done or stopped, and print its line.
fn advance(
    mut run: Run,
    domains: Option<usize>,
    quiet_asked: bool,
    max_steps: Option<u64>,
    dir: &Path,
) -> Result<(), CommandError> {
    run.set_domains(domains.unwrap_or_else(|| default_domains(run.engine.len())));
    let opts = RunOptions {
        quiet: quiet(quiet_asked),
        stop: Some(&STOP),
        max_steps,
    };
    let summary = run.advance(&opts)?;
    println!("{}", summary_line(&summary, dir));
    Ok(())
}

/// The line `silodem run` prints at the end.
pub fn summary_line(summary: &Summary, dir: &Path) -> String {
    format!(
        "{}: {} of {} particles out ({:.4} kg) in {:.3} s simulated; Q = {} ± {} kg/s; clogged: {}; \
         {:.3e} particle-steps/s; state hash {}; {} -> {}",
        summary.scene,
        summary.discharged_count,
        summary.particles,
        summary.discharged_mass_kg,
        summary.simulated_time_s,
        five(summary.flow_rate_kg_per_s),
        five(summary.flow_rate_ci95_kg_per_s),
        summary.clogged,
        summary.particle_steps_per_second,
        summary.state_hash,
        if summary.finished { "finished" } else { "interrupted (resume with `silodem resume`)" },
        dir.display()
    )
}
