//! The commands of the `silodem` binary, one file each, callable from tests: each takes
//! its parsed arguments, prints what the command prints on stdout, and returns a
//! [`CommandError`] whose [`exit_code`](CommandError::exit_code) `main` returns.
//!
//! A new command is a new file here with its `Args` struct and function, and one
//! variant in `main.rs`'s `Command`.

pub mod cg;
pub mod plan;
pub mod ranks;
pub mod run;
pub mod scene;
pub mod sweep;
pub mod trade;
pub mod validate;

use crate::run::RunError;
use crate::scene::SceneError;
use crate::sweep::SweepError;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by Ctrl-C, SIGTERM or SIGHUP: runs, sweeps and the trade study stop cleanly
/// (checkpoint, summary).
pub static STOP: AtomicBool = AtomicBool::new(false);

/// Install the handler of SIGINT (Ctrl-C), SIGTERM (what Slurm sends at a job's time limit
/// or `scancel`, and what `mpirun` forwards to its ranks) and SIGHUP (a closed terminal):
/// the first sets [`STOP`], a second exits at once.
pub fn install_ctrl_c() {
    let _ = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::SeqCst) {
            // A second signal: give up at once.
            std::process::exit(130);
        }
        eprintln!("\nstopping: writing checkpoint and summary (Ctrl-C again to abort)");
    });
}

/// Whether progress bars are hidden: asked for, or stderr is not a terminal.
pub fn quiet(asked: bool) -> bool {
    use std::io::IsTerminal;
    asked || !std::io::stderr().is_terminal()
}

/// Why a command failed, and whether it was the input (exit status 2) or the work (1).
#[derive(Debug)]
pub enum CommandError {
    /// A scene that cannot be loaded or planned (`what`: the name the user gave).
    Scene {
        /// The scene argument.
        what: String,
        /// What is wrong.
        source: SceneError,
    },
    /// A run that cannot start or resume (`what`: the scene or the run folder).
    Start {
        /// The scene argument or the run folder.
        what: String,
        /// What is wrong.
        source: RunError,
    },
    /// A command-line value outside what is allowed.
    Argument(String),
    /// An invalid sweep file.
    SweepFile(SweepError),
    /// A run that failed while stepping or writing.
    Run(RunError),
    /// A sweep, its report or the trade study failed.
    Sweep(SweepError),
    /// `silodem validate`: a check failed (the table says which).
    ValidationsFailed,
    /// On an MPI rank: the failure was printed already (before the ranks left together);
    /// `main` prints nothing more.
    Reported {
        /// The exit status.
        code: u8,
    },
    /// On one MPI rank that failed where rank 0 did not.
    OnRank {
        /// This rank.
        rank: usize,
        /// What failed.
        source: Box<CommandError>,
    },
    /// On an MPI rank other than 0: the error every rank met, printed by rank 0 (the
    /// exit status is the one rank 0 exits with).
    ReportedByRankZero {
        /// This rank.
        rank: usize,
        /// Rank 0's exit status.
        code: u8,
    },
}

impl CommandError {
    /// The exit status: 2 for bad input, 1 for a failure of the work itself.
    pub fn exit_code(&self) -> u8 {
        match self {
            CommandError::Scene { .. }
            | CommandError::Start { .. }
            | CommandError::Argument(_)
            | CommandError::SweepFile(_) => 2,
            CommandError::Run(_) | CommandError::Sweep(_) | CommandError::ValidationsFailed => 1,
            CommandError::ReportedByRankZero { code, .. } | CommandError::Reported { code } => {
                *code
            }
            CommandError::OnRank { source, .. } => source.exit_code(),
        }
    }
}

impl std::fmt::Display for CommandError {
    /// The line printed on stderr.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CommandError::Scene { what, source } => write!(f, "error: {what}: {source}"),
            CommandError::Start { what, source } => write!(f, "error: {what}: {source}"),
            CommandError::Argument(m) => write!(f, "error: {m}"),
            CommandError::SweepFile(e) | CommandError::Sweep(e) => write!(f, "error: {e}"),
            CommandError::Run(e) => write!(f, "error: {e}"),
            CommandError::ValidationsFailed => write!(f, "some validations failed"),
            CommandError::OnRank { rank, source } => write!(f, "rank {rank}: {source}"),
            CommandError::Reported { .. } => Ok(()),
            CommandError::ReportedByRankZero { rank, .. } => {
                write!(f, "rank {rank}: stopped on the error rank 0 reports")
            }
        }
    }
}

impl std::error::Error for CommandError {}

impl From<RunError> for CommandError {
    fn from(e: RunError) -> Self {
        CommandError::Run(e)
    }
}

impl From<SweepError> for CommandError {
    fn from(e: SweepError) -> Self {
        CommandError::Sweep(e)
    }
}

/// `"-"` or the value with five decimals (for optional numbers in a summary line).
fn five(x: Option<f64>) -> String {
    x.map_or("-".to_string(), |v| format!("{v:.5}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unknown_preset_is_bad_input_with_the_message_users_see() {
        let e = scene::scene(&scene::SceneArgs {
            name: "nopreset".into(),
        })
        .unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert_eq!(
            e.to_string(),
            "error: no preset named \"nopreset\" (presets: default, paper, tiny)"
        );
    }

    #[test]
    fn a_missing_scene_file_is_bad_input_named_by_the_argument() {
        let e = plan::plan(&plan::PlanArgs {
            scene: "no-such-scene.toml".into(),
        })
        .unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(
            e.to_string()
                .starts_with("error: no-such-scene.toml: cannot read scene file"),
            "{e}"
        );
    }

    #[cfg(not(feature = "mpi"))]
    #[test]
    fn mpi_in_a_build_without_the_feature_says_how_to_build_it() {
        let e = run::run(&run::RunArgs {
            scene: "tiny".into(),
            out: "no-such-run-folder".into(),
            quiet: true,
            max_steps: Some(1),
            domains: None,
            animate: false,
            frame_interval: 0.02,
            mpi: true,
            dump_interval: None,
            dump_formats: None,
        })
        .unwrap_err();
        assert_eq!(e.exit_code(), 2);
        let m = e.to_string();
        assert!(
            m.starts_with("error: --mpi: this silodem was built without MPI"),
            "{m}"
        );
        assert!(
            m.contains("cargo build --release -p silodem --features mpi"),
            "{m}"
        );
        assert!(!std::path::Path::new("no-such-run-folder").exists());
        let e = run::resume(&run::ResumeArgs {
            dir: "no-such-run-folder".into(),
            quiet: true,
            max_steps: None,
            domains: None,
            mpi: true,
        })
        .unwrap_err();
        assert!(e.to_string().contains("--features mpi"), "{e}");
    }

    #[test]
    fn failures_of_the_work_exit_with_one_and_validations_without_prefix() {
        let e = sweep::report(&sweep::ReportArgs {
            dir: "no-such-sweep-folder".into(),
        })
        .unwrap_err();
        assert_eq!(e.exit_code(), 1);
        assert!(
            e.to_string().starts_with("error: no-such-sweep-folder"),
            "{e}"
        );
        assert_eq!(CommandError::ValidationsFailed.exit_code(), 1);
        assert_eq!(
            CommandError::ValidationsFailed.to_string(),
            "some validations failed"
        );
    }
}
