#![warn(missing_docs)]
//! vipgran's feature tracking: the sparse velocity method of the paper (PyTrx
//! calcSparseVelocity on OpenCV) re-implemented natively on 8-bit grey buffers.
//!
//! Shi-Tomasi corners ([`good_features`], cv2.goodFeaturesToTrack) are tracked with
//! pyramidal Lucas-Kanade ([`lk`], cv2.calcOpticalFlowPyrLK) from one frame to the next and
//! back; only the points that come back close to where they started are kept
//! ([`track_sparse`]; [`SparseSequence`] over frames fed in order, each frame's pyramid
//! built once for both of its pairs). Both building blocks follow OpenCV's arithmetic (fixed-point
//! interpolation, rounding, stopping rules) so their output matches cv2 to a small fraction
//! of a pixel. Images are [`GrayImage`] views: row-major `u8`, pixel `(col, row)` centred
//! at `(col, row)` as in OpenCV.
//!
//! The dense alternative ([`track_dense`]) correlates grid windows as PyTrx
//! calcDenseVelocity does, without its defects. [`VelocityAccumulator`] turns the tracks of
//! many frame pairs into phase-binned velocity profiles along x.

mod dense;
mod equalize;
mod good_features;
mod image;
mod lk;
#[cfg(target_arch = "x86_64")]
mod lk_avx2;
#[cfg(target_arch = "x86_64")]
mod lk_sse2;
mod min_eigen_val;
#[cfg(target_arch = "x86_64")]
mod min_eigen_val_avx2;
mod profiles;
mod pyr_down;
mod pyramid;
mod scharr;
mod sparse;

pub use config::View;
pub use dense::{track_dense, DenseParams, DenseTracks};
pub use equalize::{equalization_lut, equalize, Equalization};
pub use good_features::{good_features, CornerParams};
pub use image::GrayImage;
pub use lk::{lk, lk_pyramids, LkParams, LkResult};
pub use min_eigen_val::min_eigen_val;
pub use profiles::{Displacements, VelocityAccumulator, VelocityProfiles, VelocityScale};
pub use pyr_down::pyr_down;
pub use pyramid::Pyramid;
pub use scharr::scharr_deriv;
pub use sparse::{track_sparse, track_sparse_pairs, FramePair, SparseParams, SparseSequence, SparseTracks};

/// What went wrong, with the sizes or values involved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrackingError {
    /// An image buffer whose length is not width × height (or a zero side).
    #[error("image buffer of {len} bytes does not hold {width} x {height} pixels (width and height must be non-zero)")]
    BadImage {
        /// Bytes in the buffer.
        len: usize,
        /// The width given, px.
        width: usize,
        /// The height given, px.
        height: usize,
    },
    /// An image or mask whose size differs from the first image's.
    #[error("{what} is {found:?} (width, height) but the image is {expected:?}")]
    SizeMismatch {
        /// Which input: "second image", "mask", ….
        what: &'static str,
        /// The first image's (width, height), px.
        expected: (usize, usize),
        /// The input's (width, height), px.
        found: (usize, usize),
    },
    /// A tracking parameter out of range (the message says which).
    #[error("{0}")]
    BadParameter(String),
}
