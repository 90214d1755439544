//! The camera from the footage itself (docs/camera-from-footage.md): the pistons are visible
//! in every frame as dark bands at the left and right, so their inner faces can be found
//! frame by frame ([`faces`]) and fitted with the drive's motion ([`fit_motion`]): the
//! frequency, the phase at the first frame, the amplitude, the gap and the container's
//! centre column, for the mirror and the parallel drive, whichever fits better.

#![warn(missing_docs)]

mod faces;
mod motion_fit;

pub use faces::{faces, shadow_rows, ColumnLevels, Faces};
pub use motion_fit::{fit_motion, Drive, MotionFit};

/// What the footage does not allow.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PistonError {
    /// The pistons could not be fitted: too few frames with both faces, or no motion above
    /// the faces' scatter; the message says which.
    #[error("{0}")]
    NotFound(String),
    /// The frame is malformed (narrower than 8 px, no rows, or a buffer of the wrong length).
    #[error("{0}")]
    BadInput(String),
}
