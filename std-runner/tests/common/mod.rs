//! What the tests that launch the `silodem` binary share: a scratch folder and the tiny
//! preset with a few edits.

use silodem::run::{Run, RunOptions, Summary};
use silodem::scene::Scene;
use std::path::{Path, PathBuf};

/// Advance `run` quietly to its end or `max_steps`, in this process.
#[allow(dead_code)] // not every test file drives a Run
pub fn advance(mut run: Run, max_steps: Option<u64>) -> Summary {
    run.advance(&RunOptions {
        quiet: true,
        stop: None,
        max_steps,
    })
    .unwrap()
}

/// A fresh, empty folder for one test: `silodem-PREFIX-PID-NAME` in the temp folder.
pub fn scratch(prefix: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("silodem-{prefix}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The tiny preset with each `(from, to)` replaced once, in order, written as
/// `DIR/scene.toml`. A `from` the text lacks fails the test (the preset changed).
#[allow(dead_code)] // not every test file edits the tiny preset
pub fn tiny_scene(dir: &Path, edits: &[(&str, &str)]) -> PathBuf {
    let mut text = silodem::scene::TINY_SCENE.to_string();
    for (from, to) in edits {
        assert!(text.contains(from), "the tiny scene has no `{from}`");
        text = text.replacen(from, to, 1);
    }
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// `silodem run --quiet --max-steps STEPS --out OUT SCENE`, which must succeed; its
/// `summary.json`, which must say it took STEPS steps.
#[allow(dead_code)] // not every test file runs a scene this way
pub fn run_steps(scene: &Path, out: &Path, steps: u64) -> serde_json::Value {
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_silodem"))
        .args(["run", "--quiet", "--max-steps", &steps.to_string(), "--out"])
        .arg(out)
        .arg(scene)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["steps"].as_u64(), Some(steps), "{summary}");
    summary
}

/// `silodem run --quiet --out DIR/out SCENE` for a scene that must be refused: its exit
/// status and stderr; nothing may be written as a result (no `summary.json`).
#[allow(dead_code)] // not every test file has a scene to refuse
pub fn run_refused(scene: &Path, dir: &Path) -> (Option<i32>, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_silodem"))
        .args(["run", "--quiet", "--out"])
        .arg(dir.join("out"))
        .arg(scene)
        .output()
        .unwrap();
    assert!(!dir.join("out").join("summary.json").exists());
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// [`run_refused`] on a scene that must be refused at the first line starting with `at`:
/// exit status 2, that line's number in the message, and every one of `wants` in it.
#[allow(dead_code)] // not every test file has a scene to refuse
pub fn refused_at(scene: &Path, dir: &Path, at: &str, wants: &[&str]) {
    let text = std::fs::read_to_string(scene).unwrap();
    let line = text.lines().position(|l| l.starts_with(at)).unwrap() + 1;
    let (code, err) = run_refused(scene, dir);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(&format!("line {line}: ")),
        "line {line}: {err}"
    );
    for w in wants {
        assert!(err.contains(w), "{w}: {err}");
    }
}

/// `examples/slot-bin.toml` (the periodic slot bin) made short: 400 spheres, 0.3 s of
/// discharge, a checkpoint every 0.1 s; written as `DIR/scene.toml`.
#[allow(dead_code)] // not every test file runs the bin
pub fn short_slot_bin(dir: &Path) -> PathBuf {
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/slot-bin.toml");
    let mut text = std::fs::read_to_string(example).unwrap();
    for (from, to) in [
        ("count = 800", "count = 400"),
        ("duration = 2.0", "duration = 0.3"),
        ("checkpoint_interval = 0.5", "checkpoint_interval = 0.1"),
    ] {
        assert!(text.contains(from), "the slot bin has no `{from}`");
        text = text.replacen(from, to, 1);
    }
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// A fresh run of the scene file `scene_file` into `out` (emptied first).
#[allow(dead_code)] // not every test file starts runs from a file
pub fn start(scene_file: &Path, out: &Path) -> Run {
    let (scene, text) = Scene::load(scene_file.to_str().unwrap()).unwrap();
    let _ = std::fs::remove_dir_all(out);
    Run::start(scene, &text, out).unwrap()
}

/// The run of `scene` on each of `domains` (folders `DIR/dN`), and one stopped after
/// `stop` steps and resumed (`DIR/part`), end with the state and run hash of `whole`, its
/// serial run; the stopped run's summary (not finished).
#[allow(dead_code)] // not every test file compares engines
pub fn domains_and_resume_keep_the_bits(
    scene: &Path,
    dir: &Path,
    whole: &Summary,
    domains: &[usize],
    stop: u64,
) -> Summary {
    for &n in domains {
        let mut run = start(scene, &dir.join(format!("d{n}")));
        run.set_domains(n);
        let d = advance(run, None);
        assert_eq!(
            (&d.state_hash, &d.run_hash),
            (&whole.state_hash, &whole.run_hash),
            "{n} domains"
        );
    }
    let part = dir.join("part");
    let p = advance(start(scene, &part), Some(stop));
    assert!(!p.finished);
    let done = advance(Run::resume(&part).unwrap(), None);
    assert_eq!(
        (&done.state_hash, &done.run_hash),
        (&whole.state_hash, &whole.run_hash),
        "resumed"
    );
    p
}
