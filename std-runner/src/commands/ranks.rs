//! `silodem run --mpi` and `silodem resume --mpi`: the run on MPI ranks, one domain
//! each (`mpirun -n N silodem run SCENE --mpi`). Every rank runs the whole runner in
//! lock-step and ends with the serial state hash; rank 0 writes the files and prints.
//!
//! Before the first step the ranks compare what they read: a rank that could not start,
//! or that holds another scene, state or build than rank 0 (a fingerprint of the scene,
//! the run hash and the version), stops every rank with an error. A rank that fails
//! alone later (a file rank 0 cannot write) aborts the job, so none waits forever.
//! Without the `mpi` feature `--mpi` is an error that says how to build it.

use super::run::{ResumeArgs, RunArgs};
use super::CommandError;

/// The error of `--mpi` in a build without the `mpi` feature.
pub const NOT_BUILT: &str = "--mpi: this silodem was built without MPI; build it with \
     `cargo build --release -p silodem --features mpi` (it needs an MPI library and its \
     compiler wrappers, e.g. OpenMPI's libopenmpi-dev and openmpi-bin, plus libclang-dev \
     and pkg-config) and start it with `mpirun -n N target/release/silodem run SCENE --mpi`";

/// `silodem run --mpi`.
#[cfg(not(feature = "mpi"))]
pub fn run(_: &RunArgs) -> Result<(), CommandError> {
    Err(CommandError::Argument(NOT_BUILT.to_string()))
}

/// `silodem resume --mpi`.
#[cfg(not(feature = "mpi"))]
pub fn resume(_: &ResumeArgs) -> Result<(), CommandError> {
    Err(CommandError::Argument(NOT_BUILT.to_string()))
}

#[cfg(feature = "mpi")]
pub use with_mpi::{resume, run};

#[cfg(feature = "mpi")]
mod with_mpi {
    use super::super::run::summary_line;
    use super::super::{install_ctrl_c, quiet, STOP};
    use super::*;
    use crate::engine::Engine;
    use crate::mpi_comm::Mpi;
    use crate::parallel::wire;
    use crate::run::{Run, RunError, RunOptions};
    use crate::scene::Scene;
    use std::path::Path;

    /// `silodem run --mpi`.
    pub fn run(a: &RunArgs) -> Result<(), CommandError> {
        refuse_domains(a.domains)?;
        let mpi = Mpi::init().map_err(CommandError::Argument)?;
        let writes = mpi.rank() == 0;
        let started = Scene::load(&a.scene)
            .map_err(|source| CommandError::Scene {
                what: a.scene.clone(),
                source,
            })
            .and_then(|(scene, source)| {
                Run::start_writing(scene, &source, &a.out, writes).map_err(|source| {
                    CommandError::Start {
                        what: a.scene.clone(),
                        source,
                    }
                })
            });
        let run = agree(&mpi, started, &a.scene)?;
        on_ranks(&mpi, run, a.quiet, a.max_steps, &a.out)
    }

    /// `silodem resume --mpi`.
    pub fn resume(a: &ResumeArgs) -> Result<(), CommandError> {
        refuse_domains(a.domains)?;
        let mpi = Mpi::init().map_err(CommandError::Argument)?;
        let what = a.dir.display().to_string();
        let started = Run::resume(&a.dir).map_err(|source| CommandError::Start {
            what: what.clone(),
            source,
        });
        let run = agree(&mpi, started, &what)?;
        on_ranks(&mpi, run, a.quiet, a.max_steps, &a.dir)
    }

    fn refuse_domains(domains: Option<usize>) -> Result<(), CommandError> {
        match domains {
            Some(n) => Err(CommandError::Argument(format!(
                "--domains {n}: not with --mpi (one domain per rank: choose the domains with \
                 `mpirun -n N`)"
            ))),
            None => Ok(()),
        }
    }

    /// What every rank must hold alike: the scene (as its TOML), the run hash of the
    /// state it starts from, and the version.
    fn fingerprint(run: &Run) -> u64 {
        let mut h = silodem_core::hash::StateHasher::new();
        for bytes in [
            run.scene.to_toml().into_bytes(),
            env!("CARGO_PKG_VERSION").as_bytes().to_vec(),
        ] {
            h.word(bytes.len() as u64);
            for chunk in bytes.chunks(8) {
                let mut w = [0u8; 8];
                w[..chunk.len()].copy_from_slice(chunk);
                h.word(u64::from_le_bytes(w));
            }
        }
        h.word(run.run_hash());
        h.finish()
    }

    /// The run every rank started, once all ranks have started the same one; else the
    /// same refusal on every rank (printed by rank 0, or by a rank that failed alone).
    fn agree(mpi: &Mpi, mine: Result<Run, CommandError>, what: &str) -> Result<Run, CommandError> {
        let (rank, size) = (mpi.rank(), mpi.size());
        let words = match &mine {
            Ok(run) => vec![0, fingerprint(run)],
            Err(e) => vec![1, e.exit_code() as u64],
        };
        let all = mpi.all_gather_words(words);
        let failed: Vec<usize> = (0..size).filter(|&r| all[r][0] == 1).collect();
        if let Some(&first) = failed.first() {
            let code = all[first][1] as u8;
            return Err(match mine {
                Err(e) if rank == 0 => e,
                Err(e) if first != 0 => CommandError::OnRank {
                    rank,
                    source: Box::new(e),
                },
                _ if rank == 0 => CommandError::Argument(format!(
                    "--mpi: rank(s) {failed:?} of {size} could not start {what} (their \
                     messages are above)"
                )),
                _ => CommandError::ReportedByRankZero { rank, code },
            });
        }
        let differ: Vec<usize> = (0..size).filter(|&r| all[r][1] != all[0][1]).collect();
        if let Some(&r) = differ.first() {
            return Err(if rank == 0 {
                CommandError::Argument(format!(
                    "--mpi: rank(s) {differ:?} of {size} read another scene or state than \
                     rank 0 from {what} (fingerprint {:016x} on rank {r}, {:016x} on rank 0): \
                     every rank must run the same build on the same scene file",
                    all[r][1], all[0][1]
                ))
            } else {
                CommandError::ReportedByRankZero { rank, code: 2 }
            });
        }
        mine
    }

    /// Advance `run` on the ranks until done or stopped; rank 0 prints its line and the
    /// ranks' communication and timing.
    fn on_ranks(
        mpi: &Mpi,
        mut run: Run,
        quiet_asked: bool,
        max_steps: Option<u64>,
        dir: &Path,
    ) -> Result<(), CommandError> {
        let (rank, size) = (mpi.rank(), mpi.size());
        let consistent = |e: CommandError| {
            if rank == 0 {
                e
            } else {
                CommandError::ReportedByRankZero {
                    rank,
                    code: e.exit_code(),
                }
            }
        };
        run.set_ranks(Box::new(mpi.comm()), rank)
            .map_err(|source| {
                consistent(CommandError::Start {
                    what: dir.display().to_string(),
                    source,
                })
            })?;
        install_ctrl_c();
        let opts = RunOptions {
            quiet: rank != 0 || quiet(quiet_asked),
            stop: Some(&STOP),
            max_steps,
        };
        match run.advance(&opts) {
            Ok(summary) => {
                let stats = match &run.engine {
                    Engine::Distributed(d) => d.stats(),
                    _ => Vec::new(),
                };
                if rank == 0 {
                    println!("{}", summary_line(&summary, dir));
                    for (r, s) in stats.iter().enumerate() {
                        let ghost_bytes = s.ghost_updates * 8 * wire::GHOST_WORDS as u64;
                        eprintln!(
                            "mpi rank {r} of {size}: {} steps, {:.0} bytes sent per step \
                             ({:.0} in ghost updates), compute {:.3} s, communication {:.3} s \
                             ({:.3} s in {} refreshes)",
                            s.steps,
                            s.bytes as f64 / s.steps.max(1) as f64,
                            ghost_bytes as f64 / s.steps.max(1) as f64,
                            s.compute.as_secs_f64(),
                            s.exchange.as_secs_f64(),
                            s.refresh_time.as_secs_f64(),
                            s.refreshes
                        );
                    }
                }
                Ok(())
            }
            // A step that fails fails on every rank at once (the ranks agree on it).
            Err(e @ RunError::Step(_)) => Err(consistent(e.into())),
            Err(e) => {
                eprintln!("error: rank {rank} of {size}: {e} (stopping every rank)");
                mpi.abort(1)
            }
        }
    }
}
