//! Errors that say which file (and which frame or dataset) is wrong.

use std::fmt;
use std::path::Path;

/// What went wrong with which file.
#[derive(Debug)]
pub struct FormatError {
    /// The file at fault, as displayed (with `:line` for a TOML syntax error).
    pub path: String,
    /// What is wrong with it, or what could not be done.
    pub message: String,
}

impl FormatError {
    /// An error about `path`.
    pub fn new(path: impl AsRef<Path>, message: impl Into<String>) -> Self {
        FormatError { path: path.as_ref().display().to_string(), message: message.into() }
    }
}

impl fmt::Display for FormatError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path, self.message)
    }
}

impl std::error::Error for FormatError {}

/// Attaches a file path (and what was being done) to an error.
pub(crate) trait Context<T> {
    fn at(self, path: &Path, what: &str) -> crate::Result<T>;
}

impl<T, E: fmt::Display> Context<T> for std::result::Result<T, E> {
    fn at(self, path: &Path, what: &str) -> crate::Result<T> {
        self.map_err(|e| FormatError::new(path, format!("{what}: {e}")))
    }
}

/// An error opening an HDF5 file; HDF5's own lock error (errno 11, another process has the
/// file open for writing) is said in words.
pub(crate) fn open_error(path: &Path, e: hdf5::Error, what: &str) -> FormatError {
    let text = e.to_string();
    if text.contains("unable to lock file") {
        FormatError::new(
            path,
            "is open for writing by another process (a `vipgran simulate` or `run` still going?): \
             wait for it to finish, or stop it",
        )
    } else {
        FormatError::new(path, format!("{what}: {text}"))
    }
}
