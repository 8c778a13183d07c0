//! What the tests that launch the `silodem` binary share: a scratch folder and the tiny
//! preset with a few edits.

use std::path::{Path, PathBuf};

/// A fresh, empty folder for one test: `silodem-PREFIX-PID-NAME` in the temp folder.
pub fn scratch(prefix: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("silodem-{prefix}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The tiny preset with each `(from, to)` replaced once, in order, written as
/// `DIR/scene.toml`. A `from` the text lacks fails the test (the preset changed).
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
