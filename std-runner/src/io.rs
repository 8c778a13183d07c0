//! File-system helpers of the runner: atomic writes, and reads and folder creation whose
//! error carries the path it concerns ([`IoError`]).
//!
//! Every output file goes through [`write_atomically`] (determinism rule 13 of
//! `docs/architecture.md`: a crash leaves the old file or the new one, never half of one).

use std::io::Write as _;
use std::path::{Path, PathBuf};

/// A failure and the path it concerns (shown as `PATH: cause`).
#[derive(Debug)]
pub struct AtPath<E> {
    /// The file or folder the message names.
    pub path: PathBuf,
    /// What went wrong there.
    pub source: E,
}

/// A file-system failure and the path it concerns.
pub type IoError = AtPath<std::io::Error>;

/// A JSON document that could not be parsed, and where it came from.
pub type JsonError = AtPath<serde_json::Error>;

impl<E: std::fmt::Display> std::fmt::Display for AtPath<E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.source)
    }
}

impl<E: std::error::Error + 'static> std::error::Error for AtPath<E> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.source)
    }
}

/// A `map_err` adapter: an error becomes an [`AtPath`] naming `path` (an [`IoError`]
/// from an [`std::io::Error`], a [`JsonError`] from a [`serde_json::Error`]).
pub fn at<E>(path: &Path) -> impl Fn(E) -> AtPath<E> + '_ {
    move |source| AtPath {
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
