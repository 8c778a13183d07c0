//! File-system helpers of the runner: atomic writes, and reads and folder creation whose
//! error carries the path it concerns ([`IoError`]).
//!
//! Every output file goes through [`write_atomically`] (determinism rule 13 of
//! `docs/architecture.md`: a crash leaves the old file or the new one, never half of one).

use std::io::Write as _;
use std::path::{Path, PathBuf};

/// A file-system failure and the path it concerns (shown as `PATH: cause`).
#[derive(Debug)]
pub struct IoError {
    /// The file or folder the message names.
    pub path: PathBuf,
    /// What the operating system said.
    pub source: std::io::Error,
}

impl std::fmt::Display for IoError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.source)
    }
}

impl std::error::Error for IoError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.source)
    }
}

/// A `map_err` adapter: an [`std::io::Error`] becomes an [`IoError`] naming `path`.
pub fn at(path: &Path) -> impl Fn(std::io::Error) -> IoError + '_ {
    move |source| IoError {
        path: path.to_path_buf(),
        source,
    }
}

/// Write `bytes` to `path` atomically: a temporary file in the same folder, flushed to
/// disk, then renamed over the target (a crash leaves the old file or the new one).
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    write_atomically_raw(path, bytes).map_err(at(path))
}

fn write_atomically_raw(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp"));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)?;
    Ok(())
}

/// The text of `path`.
pub fn read_to_string(path: &Path) -> Result<String, IoError> {
    std::fs::read_to_string(path).map_err(at(path))
}

/// The bytes of `path`.
pub fn read(path: &Path) -> Result<Vec<u8>, IoError> {
    std::fs::read(path).map_err(at(path))
}

/// Create `dir` and its parents.
pub fn create_dir_all(dir: &Path) -> Result<(), IoError> {
    std::fs::create_dir_all(dir).map_err(at(dir))
}

/// A JSON document that could not be parsed, and where it came from.
#[derive(Debug)]
pub struct JsonError {
    /// The file (or folder) the message names.
    pub path: PathBuf,
    /// The parser's complaint.
    pub source: serde_json::Error,
}

impl std::fmt::Display for JsonError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.source)
    }
}

impl std::error::Error for JsonError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.source)
    }
}

/// A `map_err` adapter: a [`serde_json::Error`] becomes a [`JsonError`] naming `path`.
pub fn json_at(path: &Path) -> impl Fn(serde_json::Error) -> JsonError + '_ {
    move |source| JsonError {
        path: path.to_path_buf(),
        source,
    }
}
