//! `silodem run --mpi` and `silodem resume --mpi`: the run on MPI ranks, one domain
//! each (`mpirun -n N silodem run SCENE --mpi`). Every rank runs the whole runner in
//! lock-step and ends with the serial state hash; rank 0 writes the files and prints.
//!
//! Before the first step the ranks compare what they read: a rank that could not start,
//! or that holds another scene, state or build than rank 0 (a fingerprint of the scene,
//! the run hash and the version), stops every rank with an error. A rank that fails
//! alone later (a file rank 0 cannot write) aborts the job, so none waits forever.
//!
//! `silodem sweep --mpi`: rank 0 hands the runs of the grid out one at a time to the
//! other ranks, which run them serially into the same folder (each resumable as in a
//! sweep on one machine) and report back; rank 0 writes `results.csv` at the end.
//!
//! Without the `mpi` feature `--mpi` is an error that says how to build it.

use super::run::{ResumeArgs, RunArgs};
use super::sweep::SweepArgs;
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

/// `silodem sweep --mpi`.
#[cfg(not(feature = "mpi"))]
pub fn sweep(_: &SweepArgs) -> Result<(), CommandError> {
    Err(CommandError::Argument(NOT_BUILT.to_string()))
}

#[cfg(feature = "mpi")]
pub use with_mpi::{resume, run, sweep};

#[cfg(feature = "mpi")]
mod with_mpi {
    use super::super::run::summary_line;
    use super::super::{install_ctrl_c, quiet, STOP};
    use super::*;
    use crate::engine::Engine;
    use crate::mpi_comm::Mpi;
    use crate::parallel::wire;
    use crate::run::{Run, RunError, RunOptions};
    use crate::sweep::{jobs, load, run_jobs, run_sweep, write_results, Job, Shard};
    use crate::sweep::{SweepError, SweepOptions, SweepOutcome};
    use std::path::{Path, PathBuf};
    use std::sync::atomic::Ordering;

    /// `silodem run --mpi`.
    pub fn run(a: &RunArgs) -> Result<(), CommandError> {
        refuse_domains(a.domains)?;
        let mpi = Mpi::init().map_err(CommandError::Argument)?;
        let outcome = run_on(&mpi, a);
        reported(&mpi, outcome)
    }

    fn run_on(mpi: &Mpi, a: &RunArgs) -> Result<(), CommandError> {
        let writes = mpi.rank() == 0;
        let started = super::super::run::load_scene(a).and_then(|(scene, source)| {
            // Refused before rank 0 creates the run folder.
            Run::check_ranks(&scene)
                .and_then(|()| Run::start_writing(scene, &source, &a.out, writes))
                .map_err(|source| CommandError::Start {
                    what: a.scene.clone(),
                    source,
                })
        });
        let run = agree(mpi, started, &a.scene)?;
        on_ranks(mpi, run, a.quiet, a.max_steps, &a.out)
    }

    /// `silodem resume --mpi`.
    pub fn resume(a: &ResumeArgs) -> Result<(), CommandError> {
        refuse_domains(a.domains)?;
        let mpi = Mpi::init().map_err(CommandError::Argument)?;
        let outcome = resume_on(&mpi, a);
        reported(&mpi, outcome)
    }

    fn resume_on(mpi: &Mpi, a: &ResumeArgs) -> Result<(), CommandError> {
        let what = a.dir.display().to_string();
        let started = Run::resume(&a.dir).map_err(|source| CommandError::Start {
            what: what.clone(),
            source,
        });
        let run = agree(mpi, started, &what)?;
        on_ranks(mpi, run, a.quiet, a.max_steps, &a.dir)
    }

    /// Print this rank's failure (rank 0's, or a rank's own that rank 0 did not share)
    /// and wait for every rank before any leaves: `mpirun` stops the job as soon as one
    /// rank exits with an error, which would cut rank 0's message off.
    fn reported(mpi: &Mpi, outcome: Result<(), CommandError>) -> Result<(), CommandError> {
        let code = match &outcome {
            Ok(()) => None,
            Err(CommandError::ReportedByRankZero { code, .. }) => Some(*code),
            Err(e) => {
                eprintln!("{e}");
                Some(e.exit_code())
            }
        };
        mpi.barrier();
        code.map_or(Ok(()), |code| Err(CommandError::Reported { code }))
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
        let mine = mine.map(|run| {
            let print = fingerprint(&run);
            (run, print)
        });
        agree_on(mpi, mine, what)
    }

    /// What this rank read (with its fingerprint), once every rank has read the same;
    /// else the same refusal on every rank.
    fn agree_on<T>(
        mpi: &Mpi,
        mine: Result<(T, u64), CommandError>,
        what: &str,
    ) -> Result<T, CommandError> {
        let (rank, size) = (mpi.rank(), mpi.size());
        let words = match &mine {
            Ok((_, print)) => vec![0, *print],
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
        mine.map(|(t, _)| t)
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
                             ({:.3} s waiting for the other ranks, {:.3} s in {} refreshes)",
                            s.steps,
                            s.bytes as f64 / s.steps.max(1) as f64,
                            ghost_bytes as f64 / s.steps.max(1) as f64,
                            s.compute.as_secs_f64(),
                            s.exchange.as_secs_f64(),
                            s.wait.as_secs_f64(),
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

    /// Messages of `silodem sweep --mpi` (the first word).
    const READY: u64 = 0;
    const DONE: u64 = 1;
    const JOB: u64 = 2;
    const NO_MORE: u64 = 3;
    /// How a run handed out ended (the third word of `DONE`).
    const RAN: u64 = 0;
    const SKIPPED: u64 = 1;
    const UNFINISHED: u64 = 2;
    const FAILED: u64 = 3;

    /// `silodem sweep --mpi`.
    pub fn sweep(a: &SweepArgs) -> Result<(), CommandError> {
        if let Some(p) = a.parallel {
            return Err(CommandError::Argument(format!(
                "--parallel {p}: not with --mpi (every rank but 0 runs one run at a time: \
                 choose the runs at once with `mpirun -n N`, N − 1 of them)"
            )));
        }
        let shard = a
            .shard
            .as_deref()
            .map(Shard::parse)
            .transpose()
            .map_err(CommandError::Argument)?;
        let mpi = Mpi::init().map_err(CommandError::Argument)?;
        let outcome = sweep_on(&mpi, a, shard);
        reported(&mpi, outcome)
    }

    fn sweep_on(mpi: &Mpi, a: &SweepArgs, shard: Option<Shard>) -> Result<(), CommandError> {
        let (rank, size) = (mpi.rank(), mpi.size());
        let read = load(&a.file)
            .map_err(CommandError::SweepFile)
            .and_then(|spec| {
                let base = a.file.parent().map(|p| p.to_path_buf()).unwrap_or_default();
                let all = jobs(&spec, &base)?;
                let print = jobs_fingerprint(&all);
                Ok(((spec, all), print))
            });
        let (spec, all) = agree_on(mpi, read, &a.file.display().to_string())?;
        let out = a
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from(format!("sweep-{}", spec.name)));
        install_ctrl_c();
        let outcome = if size == 1 {
            // No other rank to hand runs to: rank 0 runs them, as without --mpi.
            let base = a.file.parent().map(|p| p.to_path_buf()).unwrap_or_default();
            let opts = SweepOptions {
                parallel: Some(1),
                stop: Some(&STOP),
                quiet: quiet(a.quiet),
                shard,
                ..SweepOptions::default()
            };
            run_sweep(&spec, &base, &out, &opts).map_err(CommandError::from)
        } else if rank == 0 {
            let mine: Vec<usize> = (0..all.len())
                .filter(|&i| shard.is_none_or(|s| s.holds(i)))
                .collect();
            schedule(mpi, &all, &mine, &out, quiet(a.quiet))
        } else {
            work(mpi, &all, &out);
            return Ok(());
        };
        let r = outcome?;
        super::super::sweep::print_outcome(
            &spec.name,
            shard,
            &format!(" on {size} ranks"),
            &r,
            &out,
        );
        Ok(())
    }

    /// What every rank of a sweep must hold alike: the runs' names and scenes.
    fn jobs_fingerprint(all: &[Job]) -> u64 {
        let mut h = silodem_core::hash::StateHasher::new();
        for j in all {
            words_of(&mut h, j.name.as_bytes());
            words_of(&mut h, j.scene_toml.as_bytes());
        }
        words_of(&mut h, env!("CARGO_PKG_VERSION").as_bytes());
        h.finish()
    }

    fn words_of(h: &mut silodem_core::hash::StateHasher, bytes: &[u8]) {
        h.word(bytes.len() as u64);
        for chunk in bytes.chunks(8) {
            let mut w = [0u8; 8];
            w[..chunk.len()].copy_from_slice(chunk);
            h.word(u64::from_le_bytes(w));
        }
    }

    /// Rank 0 of a sweep: hand the runs `mine` (indices into `all`) out one at a time to
    /// whichever rank asks, collect how each ended, then write `results.csv` (from every
    /// run finished in `out`, as a sweep on one machine does). A stop (Ctrl-C on rank 0,
    /// or a run a rank reports stopped) hands out no more runs.
    fn schedule(
        mpi: &Mpi,
        all: &[Job],
        mine: &[usize],
        out: &Path,
        quiet: bool,
    ) -> Result<SweepOutcome, CommandError> {
        std::fs::create_dir_all(out.join("runs"))
            .map_err(|e| CommandError::Sweep(crate::io::at(out)(e).into()))?;
        let mut outcome = SweepOutcome::default();
        let mut errors = Vec::new();
        let (mut next, mut working, mut stopping) = (0, mpi.size() - 1, false);
        while working > 0 {
            let (from, msg) = mpi.receive_words(None);
            if let [DONE, job, how, text @ ..] = msg.as_slice() {
                let name = all[*job as usize].name.clone();
                if !quiet {
                    eprintln!(
                        "{name}: rank {from}: {}",
                        ["finished", "already done", "stopped", "failed"][*how as usize]
                    );
                }
                match *how {
                    RAN => outcome.ran.push(name),
                    SKIPPED => outcome.skipped.push(name),
                    UNFINISHED => {
                        outcome.unfinished.push(name);
                        stopping = true;
                    }
                    _ => errors.push(format!("{name} (on rank {from}): {}", text_of(text))),
                }
            }
            stopping |= STOP.load(Ordering::Relaxed);
            if !stopping && next < mine.len() {
                mpi.send_words(from, &[JOB, mine[next] as u64]);
                next += 1;
            } else {
                mpi.send_words(from, &[NO_MORE]);
                working -= 1;
            }
        }
        outcome
            .unfinished
            .extend(mine[next..].iter().map(|&i| all[i].name.clone()));
        // The table is written even when a run failed: finished runs are never lost.
        write_results(all, out)?;
        if errors.is_empty() {
            Ok(outcome)
        } else {
            Err(SweepError::RunsFailed(errors).into())
        }
    }

    /// A rank other than 0 of a sweep: ask rank 0 for a run, run it (or resume it, or
    /// skip it when finished), report how it ended, until rank 0 has no more.
    fn work(mpi: &Mpi, all: &[Job], out: &Path) {
        mpi.send_words(0, &[READY]);
        loop {
            let (_, msg) = mpi.receive_words(Some(0));
            let [JOB, job] = msg.as_slice() else {
                return;
            };
            let opts = SweepOptions {
                stop: Some(&STOP),
                quiet: true,
                ..SweepOptions::default()
            };
            let ran = run_jobs(
                std::slice::from_ref(&all[*job as usize]),
                out,
                Some(1),
                &opts,
            );
            let mut reply = vec![DONE, *job];
            match ran {
                Ok(o) if !o.ran.is_empty() => reply.push(RAN),
                Ok(o) if !o.skipped.is_empty() => reply.push(SKIPPED),
                Ok(_) => reply.push(UNFINISHED),
                Err(e) => {
                    reply.push(FAILED);
                    reply.extend(words_of_text(&e.to_string()));
                }
            }
            mpi.send_words(0, &reply);
        }
    }

    /// A message as words: its length in bytes, then the bytes.
    fn words_of_text(text: &str) -> Vec<u64> {
        let mut out = vec![text.len() as u64];
        for chunk in text.as_bytes().chunks(8) {
            let mut w = [0u8; 8];
            w[..chunk.len()].copy_from_slice(chunk);
            out.push(u64::from_le_bytes(w));
        }
        out
    }

    fn text_of(words: &[u64]) -> String {
        let Some((&len, rest)) = words.split_first() else {
            return String::new();
        };
        let bytes: Vec<u8> = rest.iter().flat_map(|w| w.to_le_bytes()).collect();
        String::from_utf8_lossy(&bytes[..(len as usize).min(bytes.len())]).into_owned()
    }
}
