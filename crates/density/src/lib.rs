//! Shadow-density profiles of dense granular gases, as in Puzyrev et al., "Visual analysis
//! of density and velocity profiles in dense 3D granular gases" (Sci. Rep. 2021), section
//! "Confirmation of the density profile analysis": back-lit frames are thresholded (a fixed
//! level or Otsu's), the region between the closest piston positions is cut into slices of
//! d' px along the piston axis, shadowed pixels per slice become particles per slice (the
//! paper's linear estimator or an overlap-aware one), and each frame's profile, normalised
//! to unit integral, is averaged per phase of the excitation over periods.
//!
//! Beside it: ground-truth profiles from the simulation with the same slices and phase
//! bins ([`TruthAccumulator`]), the Kolmogorov–Smirnov gas/cluster test ([`ks`]), and the
//! L1 distance between profiles ([`l1_distance`]), the accuracy metric.
//!
//! Free functions work on row-major pixel buffers (`&[u8]` or `&[u16]`); the accumulators
//! stream frames so that memory does not grow with the number of frames.

#![warn(missing_docs)]
// Parameter checks are written `!(x > 0.0)` on purpose, so that NaN fails them too.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod accumulator;
mod error;
pub mod ks;
mod l1;
mod profiles;
mod shadow_density;
mod single_area;
mod slices;
mod threshold;
mod truth;

pub use accumulator::{DensityAccumulator, DensityParams, SingleArea, DEFAULT_AREA_EVERY, MIN_BLOBS};
pub use error::DensityError;
pub use ks::{ks_per_phase, ks_uniform_profile, ks_uniform_samples, KsTest, Verdict};
pub use l1::l1_distance;
pub use profiles::{average_views, DensityProfiles};
pub use shadow_density::{check_frame, count_shadow, normalise, particle_area, region_pixels, SliceCounts};
pub use single_area::{
    mean_projected_area_px, shadow_blobs, single_area_range_px, Blob, SingleAreaEstimator, DEFAULT_MAX_COVERAGE,
};
pub use slices::{centres_and_widths, SliceGrid};
pub use threshold::{fixed_level, histogram, otsu_level, shadow_level, shadow_mask, Pixel};
pub use truth::{truth_counts, TruthAccumulator, TruthMode};
