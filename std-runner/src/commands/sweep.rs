//! `silodem sweep` (a grid of runs) and `silodem report` (its fits, figures and claims).

use super::{install_ctrl_c, quiet, CommandError, STOP};
use crate::sweep::{load, run_sweep, Shard, SweepOptions, SweepOutcome};
use std::path::{Path, PathBuf};

/// Arguments of `silodem sweep`.
#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// The sweep file (TOML: name, base, parallel, [grid]).
    pub file: PathBuf,
    /// Output folder (default: sweep-NAME next to the current directory).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Runs at once (default: the file's `parallel`, else the cores).
    #[arg(long)]
    pub parallel: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Run only share K of N of the grid (1 ≤ K ≤ N): the runs whose index i in the
    /// grid's order has i mod N = K − 1, for the tasks of a job array. Shards may share
    /// one --out folder; results.csv lists every run finished there.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Spread the runs over MPI ranks (`mpirun -n N silodem sweep SWEEP.toml --mpi`):
    /// rank 0 hands the runs out one at a time, each other rank runs them serially.
    /// Needs a build with `--features mpi`.
    #[arg(long)]
    pub mpi: bool,
}

/// Arguments of `silodem report`.
#[derive(clap::Args, Debug)]
pub struct ReportArgs {
    /// The sweep's output folder.
    pub dir: PathBuf,
}

/// `silodem sweep`.
pub fn sweep(a: &SweepArgs) -> Result<(), CommandError> {
    if a.mpi {
        return super::ranks::sweep(a);
    }
    let shard = a
        .shard
        .as_deref()
        .map(Shard::parse)
        .transpose()
        .map_err(CommandError::Argument)?;
    let spec = load(&a.file).map_err(CommandError::SweepFile)?;
    install_ctrl_c();
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("sweep-{}", spec.name)));
    let base = a.file.parent().map(|p| p.to_path_buf()).unwrap_or_default();
    let opts = SweepOptions {
        parallel: a.parallel,
        stop: Some(&STOP),
        on_finished: None,
        quiet: quiet(a.quiet),
        shard,
    };
    let r = run_sweep(&spec, &base, &out, &opts)?;
    print_outcome(&spec.name, shard, "", &r, &out);
    let f = &r.fill;
    if f.beds > 0 {
        println!(
            "fill once, branch many: {} runs start from {} settled beds ({}): {} fills saved, \
             {:.1} s of fill wall time, {:.3e} particle-steps",
            f.branched,
            f.beds,
            out.join("beds").display(),
            f.branched - f.beds,
            f.saved_wall_s,
            f.saved_particle_steps
        );
    }
    Ok(())
}

/// The line a sweep ends with: its name, share and `place` (e.g. " on 3 ranks"), the runs
/// finished now, already done and unfinished, and where `results.csv` is.
pub(super) fn print_outcome(
    name: &str,
    shard: Option<Shard>,
    place: &str,
    r: &SweepOutcome,
    out: &Path,
) {
    println!(
        "{name}{}{place}: {} runs finished now, {} already done, {} unfinished -> {}",
        shard.map_or(String::new(), |s| format!(" (share {s})")),
        r.ran.len(),
        r.skipped.len(),
        r.unfinished.len(),
        out.join("results.csv").display()
    );
}

/// `silodem report`.
pub fn report(a: &ReportArgs) -> Result<(), CommandError> {
    crate::sweep::report::write_report(&a.dir)?;
    println!("{}", a.dir.join("report.md").display());
    Ok(())
}
