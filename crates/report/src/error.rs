//! The one error type of the crate; every variant names the file being written.

use std::path::PathBuf;

/// What went wrong while making a figure or the report, and for which output file.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The plot data cannot be drawn (mismatched lengths, no data, bad size, not a PNG).
    #[error("{}: {message}", path.display())]
    Invalid { path: PathBuf, message: String },
    /// Plotting failed (the embedded font or the drawing backend).
    #[error("{}: cannot draw the figure: {message}", path.display())]
    Draw { path: PathBuf, message: String },
    /// The pixels could not be encoded as PNG.
    #[error("{}: cannot encode PNG: {cause}", path.display())]
    Encode { path: PathBuf, cause: image::ImageError },
    /// Reading an input or writing the output failed.
    #[error("{}: cannot {action}: {cause}", path.display())]
    Io { path: PathBuf, action: &'static str, cause: std::io::Error },
}

impl Error {
    pub(crate) fn invalid(path: &std::path::Path, message: impl Into<String>) -> Self {
        Error::Invalid { path: path.to_path_buf(), message: message.into() }
    }
}
