//! The camera from the footage itself (docs/camera-from-footage.md): the pistons are visible
//! in every frame as dark bands at the left and right, so their inner faces can be found
//! frame by frame ([`faces`]) and fitted with the drive's motion ([`fit_motion`]): the
//! frequency, the phase at the first frame, the amplitude, the gap and the container's
//! centre column, for the mirror and the parallel drive, whichever fits better.

mod faces;
mod motion_fit;

pub use faces::{faces, shadow_rows, ColumnLevels, Faces};
pub use motion_fit::{fit_motion, Drive, MotionFit};

/// What the footage does not allow.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PistonError {
    #[error("{0}")]
    NotFound(String),
    #[error("{0}")]
    BadInput(String),
}
