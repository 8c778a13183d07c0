//! `silodem sweep` (a grid of runs) and `silodem report` (its fits, figures and claims).

use super::{install_ctrl_c, quiet, CommandError, STOP};
use crate::sweep::{load, run_sweep, SweepOptions};
use std::path::PathBuf;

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
}

/// Arguments of `silodem report`.
#[derive(clap::Args, Debug)]
pub struct ReportArgs {
    /// The sweep's output folder.
    pub dir: PathBuf,
}

/// `silodem sweep`.
pub fn sweep(a: &SweepArgs) -> Result<(), CommandError> {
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
    };
    let r = run_sweep(&spec, &base, &out, &opts)?;
    println!(
        "{}: {} runs finished now, {} already done, {} unfinished -> {}",
        spec.name,
        r.ran.len(),
        r.skipped.len(),
        r.unfinished.len(),
        out.join("results.csv").display()
    );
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

/// `silodem report`.
pub fn report(a: &ReportArgs) -> Result<(), CommandError> {
    crate::sweep::report::write_report(&a.dir)?;
    println!("{}", a.dir.join("report.md").display());
    Ok(())
}
