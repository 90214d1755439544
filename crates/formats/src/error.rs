//! Errors that say which file (and which frame or dataset) is wrong.

use std::fmt;
use std::path::Path;

/// What went wrong with which file.
#[derive(Debug)]
pub struct FormatError {
    pub path: String,
    pub message: String,
}

impl FormatError {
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
