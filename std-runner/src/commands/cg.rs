//! `silodem cg`: time-averaged coarse-grained fields from the particle dumps of a run
//! folder.

use super::{five, CommandError};
use crate::cg::{Geometry, KernelKind};
use crate::run::cg_dumps::{from_dumps, DumpOverrides};
use std::path::PathBuf;

/// Arguments of `silodem cg`.
#[derive(clap::Args, Debug)]
pub struct CgArgs {
    /// The run folder (particles_NNNNNN.csv dumps, scene.toml, summary.json).
    pub dir: PathBuf,
    /// Output folder (default: DIR/cg).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Kernel: gaussian, lucy or heaviside (default: the scene's [cg], else gaussian).
    #[arg(long)]
    pub kernel: Option<String>,
    /// Kernel width w, m (default: the mean particle radius).
    #[arg(long)]
    pub width: Option<f64>,
    /// axisymmetric or cartesian.
    #[arg(long)]
    pub geometry: Option<String>,
    /// Nodes, e.g. 21,90 (nr,nz) or 21,21,90 (nx,ny,nz).
    #[arg(long, value_delimiter = ',')]
    pub grid: Option<Vec<usize>>,
    /// First dump used, s after the opening (default: discharge.skip_initial).
    #[arg(long)]
    pub start: Option<f64>,
    /// Last dump used, s after the opening.
    #[arg(long)]
    pub end: Option<f64>,
    /// Use every dump in the window, not only those in flowing intervals.
    #[arg(long)]
    pub all: bool,
}

/// The kernel named on the command line.
fn kernel(name: Option<&str>) -> Result<Option<KernelKind>, CommandError> {
    Ok(match name {
        None => None,
        Some("gaussian") => Some(KernelKind::Gaussian),
        Some("lucy") => Some(KernelKind::Lucy),
        Some("heaviside") => Some(KernelKind::Heaviside),
        Some(k) => {
            return Err(CommandError::Argument(format!(
                "--kernel {k}: allowed gaussian, lucy, heaviside"
            )))
        }
    })
}

/// The coordinate system named on the command line.
fn geometry(name: Option<&str>) -> Result<Option<Geometry>, CommandError> {
    Ok(match name {
        None => None,
        Some("axisymmetric") => Some(Geometry::Axisymmetric),
        Some("cartesian") => Some(Geometry::Cartesian),
        Some(g) => {
            return Err(CommandError::Argument(format!(
                "--geometry {g}: allowed axisymmetric, cartesian"
            )))
        }
    })
}

/// `silodem cg`.
pub fn cg(a: &CgArgs) -> Result<(), CommandError> {
    let overrides = DumpOverrides {
        kernel: kernel(a.kernel.as_deref())?,
        width: a.width,
        geometry: geometry(a.geometry.as_deref())?,
        grid: a.grid.clone(),
        start: a.start,
        end: a.end,
        flowing_only: a.all.then_some(false),
    };
    let out = a.out.clone().unwrap_or_else(|| a.dir.join("cg"));
    let r = from_dumps(&a.dir, &overrides, &out)?;
    println!(
        "{} of {} dumps averaged; Q_cg = {} ± {} kg/s (particle count: {} kg/s); \
         <p^k> over the orifice = {} ± {} Pa; contact stress {} -> {}",
        r.samples,
        r.dumps,
        five(r.flow_rate_cg_kg_per_s),
        five(r.flow_rate_cg_ci95_kg_per_s),
        five(r.flow_rate_kg_per_s),
        five(r.kinetic_pressure_orifice_pa),
        five(r.kinetic_pressure_orifice_ci95_pa),
        r.contact_stress,
        out.display()
    );
    Ok(())
}
