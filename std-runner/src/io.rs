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
    write_through_temporary(
        path,
        |tmp| {
            let mut f = std::fs::File::create(tmp).map_err(at(path))?;
            f.write_all(bytes).map_err(at(path))
        },
        at(path),
    )
}

/// The temporary file beside `path` that [`write_through_temporary`] writes: hidden, in
/// the same folder (so the rename is atomic), and ending in `path`'s extension (an image
/// encoder picks its format from it): `DIR/.NAME.tmp.EXT`.
pub fn temporary_beside(path: &Path) -> PathBuf {
    let dir = path.parent().unwrap_or(Path::new("."));
    let stem = path
        .file_stem()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    match path.extension() {
        Some(ext) => dir.join(format!(".{stem}.tmp.{}", ext.to_string_lossy())),
        None => dir.join(format!(".{stem}.tmp")),
    }
}

/// Write `path` atomically through `write`, which writes the file it is given (the
/// [`temporary_beside`] `path`) completely or fails: the temporary is then flushed to
/// disk and renamed over `path`. On any failure the temporary is removed and `path` is
/// as it was, so no partial file is ever left (a full disk, a folder in the way).
/// `io_error` turns the flush's or the rename's failure into `write`'s error type.
pub fn write_through_temporary<E>(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), E>,
    io_error: impl Fn(std::io::Error) -> E,
) -> Result<(), E> {
    let tmp = temporary_beside(path);
    let result = write(&tmp).and_then(|()| {
        std::fs::File::open(&tmp)
            .and_then(|f| f.sync_all())
            .and_then(|()| std::fs::rename(&tmp, path))
            .map_err(&io_error)
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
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
