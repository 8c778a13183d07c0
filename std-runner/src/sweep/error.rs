//! The errors of the studies built on many runs: a sweep (its file, its grid, its runs,
//! its report) and the speed–accuracy trade study, which runs its discharges as sweep
//! jobs.

use crate::io::{IoError, JsonError};
use crate::plot::PlotError;
use crate::run::RunError;
use crate::scene::SceneError;
use silodem_core::ConfigError;
use std::path::PathBuf;

/// An error of a sweep, its report or the trade study.
#[derive(Debug)]
pub enum SweepError {
    /// The sweep file is not valid TOML of the expected shape.
    SweepFile {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        source: toml::de::Error,
    },
    /// The base scene cannot be read.
    BaseScene {
        /// Its name in the sweep file.
        name: String,
        /// Why.
        source: std::io::Error,
    },
    /// The base scene is not valid TOML.
    BaseToml(toml::de::Error),
    /// A grid entry that cannot be applied to the base scene.
    Grid(String),
    /// A job's scene could not be written as TOML.
    JobToml(toml::ser::Error),
    /// A job's scene (or a run's saved scene) is invalid.
    Scene(SceneError),
    /// A run's value the kernel refuses.
    Config(ConfigError),
    /// A run folder holding another scene than its job's.
    ForeignFolder(PathBuf),
    /// Runs that failed, each as `NAME: error`.
    RunsFailed(Vec<String>),
    /// A sweep folder without finished runs.
    NoFinishedRuns(PathBuf),
    /// A kernel check of the trade study.
    Check {
        /// Which check ("collision", "energy test").
        check: &'static str,
        /// At which Young's modulus, Pa.
        youngs: f64,
        /// The kernel's refusal.
        source: ConfigError,
    },
    /// Stopped (Ctrl-C) before the trade study's discharges were done.
    Stopped,
    /// A run.
    Run(RunError),
    /// A file or folder.
    Io(IoError),
    /// A run's `summary.json`.
    Json(JsonError),
    /// A CSV table that cannot be read (a row of another width than its header).
    Csv(crate::io::AtPath<csv::Error>),
    /// A figure.
    Plot(PlotError),
}

impl std::fmt::Display for SweepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SweepError::SweepFile { path, source } => {
                write!(f, "scene: {}: {source}", path.display())
            }
            SweepError::BaseScene { name, source } => {
                write!(f, "scene: base scene {name}: {source}")
            }
            SweepError::BaseToml(e) => write!(f, "scene: base scene: {e}"),
            SweepError::Grid(m) => write!(f, "scene: {m}"),
            SweepError::JobToml(e) => write!(f, "scene: {e}"),
            SweepError::Scene(e) => write!(f, "scene: {e}"),
            SweepError::Config(e) => write!(f, "{e}"),
            SweepError::ForeignFolder(path) => write!(
                f,
                "{}: holds another scene than this job's; move the folder away or choose another output folder",
                path.display()
            ),
            SweepError::RunsFailed(errors) => write!(f, "runs failed: {}", errors.join("; ")),
            SweepError::NoFinishedRuns(dir) => write!(f, "{}: no finished runs", dir.display()),
            SweepError::Check {
                check,
                youngs,
                source,
            } => write!(f, "{check} at Y = {youngs:e}: {source}"),
            SweepError::Stopped => write!(
                f,
                "stopped: finished discharges are kept; run the same command again to go on"
            ),
            SweepError::Run(e) => write!(f, "{e}"),
            SweepError::Io(e) => write!(f, "{e}"),
            SweepError::Json(e) => write!(f, "{e}"),
            SweepError::Csv(e) => write!(f, "{e}"),
            SweepError::Plot(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for SweepError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            SweepError::SweepFile { source, .. } => Some(source),
            SweepError::BaseScene { source, .. } => Some(source),
            SweepError::BaseToml(e) => Some(e),
            SweepError::JobToml(e) => Some(e),
            SweepError::Scene(e) => Some(e),
            SweepError::Run(e) => Some(e),
            SweepError::Io(e) => Some(e),
            SweepError::Json(e) => Some(e),
            SweepError::Csv(e) => Some(e),
            SweepError::Plot(e) => Some(e),
            _ => None,
        }
    }
}

impl From<RunError> for SweepError {
    fn from(e: RunError) -> Self {
        SweepError::Run(e)
    }
}
impl From<SceneError> for SweepError {
    fn from(e: SceneError) -> Self {
        SweepError::Scene(e)
    }
}
impl From<IoError> for SweepError {
    fn from(e: IoError) -> Self {
        SweepError::Io(e)
    }
}
impl From<JsonError> for SweepError {
    fn from(e: JsonError) -> Self {
        SweepError::Json(e)
    }
}
impl From<PlotError> for SweepError {
    fn from(e: PlotError) -> Self {
        SweepError::Plot(e)
    }
}
