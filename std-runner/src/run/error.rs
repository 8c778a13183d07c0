//! The errors of a run. Each variant says which layer failed; its message is the one
//! `silodem` prints after `error: ` (the tests and users read these texts, so a
//! variant's `Display` is part of the interface).

use crate::cg::CgError;
use crate::fpenv::FloatEnvError;
use crate::io::{IoError, JsonError};
use crate::plot::PlotError;
use crate::scene::SceneError;
use silodem_core::{ConfigError, StepError};
use std::path::PathBuf;

/// An error of a run (start, resume, step, outputs) or of reading a run folder.
#[derive(Debug)]
pub enum RunError {
    /// The scene is invalid.
    Scene(SceneError),
    /// The scene file of a run folder is invalid (shown with its path, not as `scene:`).
    SceneFile {
        /// The `scene.toml`.
        path: PathBuf,
        /// What is wrong with it.
        source: SceneError,
    },
    /// The kernel refused a value of the scene.
    Config(ConfigError),
    /// The kernel refused to continue (blow-up).
    Step(StepError),
    /// A file or folder.
    Io(IoError),
    /// A JSON file of the run folder (`summary.json`).
    Json(JsonError),
    /// A checkpoint could not be read.
    Checkpoint {
        /// The checkpoint file.
        path: PathBuf,
        /// Which part failed.
        cause: CheckpointCause,
    },
    /// The floating-point environment would change the bits of the run.
    Environment(FloatEnvError),
    /// The coarse-graining's outputs.
    Cg(CgError),
    /// A plot.
    Plot(PlotError),
    /// A removed particle could not be put back at the top (recycling).
    Recycle {
        /// The particle.
        id: u32,
        /// The kernel's refusal (`None`: no free position was found).
        cause: Option<ConfigError>,
    },
    /// A run folder whose summary has no opening time: nothing to average.
    NeverOpened,
    /// A settled bed a run cannot start from.
    Bed {
        /// The bed's folder.
        dir: PathBuf,
        /// Why.
        problem: &'static str,
    },
    /// A run folder without particle dumps.
    NoDumps {
        /// The run folder.
        dir: PathBuf,
    },
}

/// Which part of a checkpoint could not be read.
#[derive(Debug)]
pub enum CheckpointCause {
    /// The kernel's image.
    Image(silodem_core::checkpoint::CheckpointError),
    /// The runner's state (JSON in the image's extra section).
    RunnerState(serde_json::Error),
}

impl std::fmt::Display for CheckpointCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CheckpointCause::Image(e) => write!(f, "{e}"),
            CheckpointCause::RunnerState(e) => write!(f, "runner state: {e}"),
        }
    }
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Scene(e) => write!(f, "scene: {e}"),
            RunError::SceneFile { path, source } => write!(f, "{}: {source}", path.display()),
            RunError::Config(e) => write!(f, "scene: {e}"),
            RunError::Step(e) => write!(f, "simulation stopped: {e}"),
            RunError::Io(e) => write!(f, "{e}"),
            RunError::Json(e) => write!(f, "{e}"),
            RunError::Checkpoint { path, cause } => {
                write!(f, "checkpoint: {}: {cause}", path.display())
            }
            RunError::Environment(e) => write!(f, "{e}"),
            RunError::Cg(e) => write!(f, "{e}"),
            RunError::Plot(e) => write!(f, "{e}"),
            RunError::Recycle { id, cause: Some(e) } => {
                write!(f, "recycling particle {id}: {e}")
            }
            RunError::Recycle { id, cause: None } => {
                write!(
                    f,
                    "recycling: no free position at the top for particle {id}"
                )
            }
            RunError::NeverOpened => write!(
                f,
                "summary.json has no fill.opening_time_s: the run never opened the orifice"
            ),
            RunError::Bed { dir, problem } => {
                write!(f, "bed {}: {problem}", dir.display())
            }
            RunError::NoDumps { dir } => write!(
                f,
                "{}: output.dump_interval = 0: the run wrote no particle dumps",
                dir.display()
            ),
        }
    }
}

impl std::error::Error for RunError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            RunError::Scene(e) | RunError::SceneFile { source: e, .. } => Some(e),
            RunError::Io(e) => Some(e),
            RunError::Json(e) => Some(e),
            RunError::Cg(e) => Some(e),
            RunError::Plot(e) => Some(e),
            RunError::Environment(e) => Some(e),
            _ => None,
        }
    }
}

impl From<SceneError> for RunError {
    fn from(e: SceneError) -> Self {
        RunError::Scene(e)
    }
}
impl From<ConfigError> for RunError {
    fn from(e: ConfigError) -> Self {
        RunError::Config(e)
    }
}
impl From<StepError> for RunError {
    fn from(e: StepError) -> Self {
        RunError::Step(e)
    }
}
impl From<IoError> for RunError {
    fn from(e: IoError) -> Self {
        RunError::Io(e)
    }
}
impl From<JsonError> for RunError {
    fn from(e: JsonError) -> Self {
        RunError::Json(e)
    }
}
impl From<FloatEnvError> for RunError {
    fn from(e: FloatEnvError) -> Self {
        RunError::Environment(e)
    }
}
impl From<CgError> for RunError {
    fn from(e: CgError) -> Self {
        RunError::Cg(e)
    }
}
impl From<PlotError> for RunError {
    fn from(e: PlotError) -> Self {
        RunError::Plot(e)
    }
}
