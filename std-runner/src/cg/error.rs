//! What can go wrong in the coarse-graining: a `[cg]` table that cannot be resolved
//! for its scene, a particle dump that cannot be read, or an output that cannot be
//! written or drawn.

use super::fields::DumpCsvError;
use crate::io::IoError;
use crate::plot::PlotError;
use silodem_core::ConfigError;
use std::path::PathBuf;

/// A coarse-graining error.
#[derive(Debug)]
pub enum CgError {
    /// A value out of range (the scene's or the table's).
    Config(ConfigError),
    /// The grid's top at or below its bottom.
    ZRange {
        /// Lowest node height, m.
        z_min: f64,
        /// Highest node height, m.
        z_max: f64,
    },
    /// `particles.material` indexes no material (so no particle density).
    NoMaterial,
    /// A particle dump that is not in the `particles_csv` format.
    Dump {
        /// The dump.
        path: PathBuf,
        /// What is wrong, with its line.
        source: DumpCsvError,
    },
    /// An output file.
    Io(IoError),
    /// A map or profile plot.
    Plot(PlotError),
}

impl std::fmt::Display for CgError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CgError::Config(e) => write!(f, "{e}"),
            CgError::ZRange { z_min, z_max } => write!(
                f,
                "cg.z_max = {z_max} m must lie above cg.z_min = {z_min} m"
            ),
            CgError::NoMaterial => write!(f, "particles.material names no material"),
            CgError::Dump { path, source } => write!(f, "{}: {source}", path.display()),
            CgError::Io(e) => write!(f, "{e}"),
            CgError::Plot(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for CgError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            CgError::Io(e) => Some(e),
            CgError::Plot(e) => Some(e),
            _ => None,
        }
    }
}

impl From<ConfigError> for CgError {
    fn from(e: ConfigError) -> Self {
        CgError::Config(e)
    }
}

impl From<IoError> for CgError {
    fn from(e: IoError) -> Self {
        CgError::Io(e)
    }
}

impl From<PlotError> for CgError {
    fn from(e: PlotError) -> Self {
        CgError::Plot(e)
    }
}
