//! The one error type of the crate; every variant names the file being written.

use std::path::PathBuf;

/// What went wrong while making a figure or the report, and for which output file.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The plot data cannot be drawn (mismatched lengths, no data, bad size, not a PNG).
    #[error("{}: {message}", path.display())]
    Invalid {
        /// The figure or report being written.
        path: PathBuf,
        /// What is wrong with the data.
        message: String,
    },
    /// Plotting failed (the embedded font or the drawing backend).
    #[error("{}: cannot draw the figure: {message}", path.display())]
    Draw {
        /// The figure being written.
        path: PathBuf,
        /// The plotting library's error.
        message: String,
    },
    /// The pixels could not be encoded as PNG.
    #[error("{}: cannot encode PNG: {cause}", path.display())]
    Encode {
        /// The figure being written.
        path: PathBuf,
        /// The PNG encoder's error.
        cause: image::ImageError,
    },
    /// Reading an input or writing the output failed.
    #[error("{}: cannot {action}: {cause}", path.display())]
    Io {
        /// The file being written, or the figure PNG being read into the report.
        path: PathBuf,
        /// What was being done, as completes "cannot …" (e.g. "read the figure for the report").
        action: &'static str,
        /// The operating system's error.
        cause: std::io::Error,
    },
}

impl Error {
    pub(crate) fn invalid(path: &std::path::Path, message: impl Into<String>) -> Self {
        Error::Invalid { path: path.to_path_buf(), message: message.into() }
    }
}
