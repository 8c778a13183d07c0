//! A run stopped by a signal — SIGTERM (what Slurm sends at a job's time limit or on
//! `scancel`, and what `mpirun` forwards to its ranks), SIGINT (Ctrl-C) or SIGHUP — writes
//! its checkpoint and summary, and `silodem resume` then ends with the bits of the run
//! that was never stopped.
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_silodem");

mod common;

/// The tiny preset with the bottom turning (it keeps flowing) and a checkpoint every
/// 0.05 s, so that the first checkpoint comes long before the end.
fn scene(dir: &Path) -> PathBuf {
    common::tiny_scene(
        dir,
        &[
            ("name = \"tiny\"", "name = \"tiny-signal\""),
            ("frequency = 0.0", "frequency = 1.0"),
            ("checkpoint_interval = 0.5", "checkpoint_interval = 0.05"),
        ],
    )
}

/// (finished, state hash, run hash) from a run folder's summary.
fn summary(dir: &Path) -> (bool, String, String) {
    let text = std::fs::read_to_string(dir.join("summary.json"))
        .unwrap_or_else(|e| panic!("no summary in {}: {e}", dir.display()));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    (
        v["finished"].as_bool().unwrap(),
        v["state_hash"].as_str().unwrap().to_string(),
        v["run_hash"].as_str().unwrap().to_string(),
    )
}

fn ok(c: &mut Command) {
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "{c:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Start `command` (which writes `dir`), send `signal` once its first checkpoint is on
/// disk, and wait for it to exit.
fn stop_with(signal: &str, mut command: Command, dir: &Path) {
    let mut child = command.stdout(Stdio::null()).spawn().unwrap();
    let start = Instant::now();
    while !dir.join("checkpoint.bin").exists() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before its first checkpoint"
        );
        assert!(start.elapsed() < Duration::from_secs(300), "no checkpoint");
        std::thread::sleep(Duration::from_millis(20));
    }
    // The shell's own `kill` (a builtin: no procps needed).
    ok(Command::new("sh")
        .arg("-c")
        .arg(format!("kill -{signal} {}", child.id())));
    let status = child.wait().unwrap();
    assert!(status.success(), "stopped by {signal}: {status}");
}

#[test]
fn a_run_stopped_by_sigterm_sigint_or_sighup_checkpoints_and_resumes_to_the_same_bits() {
    let dir = common::scratch("signal", "serial");
    let scene = scene(&dir);
    let reference = dir.join("whole");
    ok(Command::new(BIN)
        .args(["run", scene.to_str().unwrap(), "--quiet", "--out"])
        .arg(&reference));
    let want = summary(&reference);
    assert!(want.0, "the uninterrupted run finished");
    for signal in ["TERM", "INT", "HUP"] {
        let out = dir.join(signal);
        let mut c = Command::new(BIN);
        c.args(["run", scene.to_str().unwrap(), "--quiet", "--out"])
            .arg(&out);
        stop_with(signal, c, &out);
        let stopped = summary(&out);
        assert!(!stopped.0, "SIG{signal}: the run says it is not finished");
        assert_ne!(stopped.1, want.1, "SIG{signal}: stopped before the end");
        ok(Command::new(BIN).args(["resume", "--quiet"]).arg(&out));
        assert_eq!(summary(&out), want, "SIG{signal}, then resume");
    }
}
