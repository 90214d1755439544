//! Streaming, phase-resolved shadow density of one view: feed frames one at a time; memory
//! does not depend on the number of frames.

use crate::profiles::PhaseAverager;
use crate::{
    check_frame, count_shadow, fixed_level, mean_projected_area_px, particle_area, region_pixels, shadow_level,
    single_area_range_px, DensityError, DensityProfiles, Pixel, SingleAreaEstimator, SliceGrid, DEFAULT_MAX_COVERAGE,
};
use config::{Auto, DensityAnalysis, Estimator, Threshold};
use std::ops::Range;

/// Where the single-rod shadow area a1 comes from.
///
/// a1 only scales the counts: both estimators give n_i = f(slice i)/a1 with the same a1 in
/// every slice, so the normalised profiles do not depend on it. It matters for `count`,
/// `particles` and hence the KS test's n.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SingleArea {
    /// A known area, px².
    Given(f64),
    /// The median isolated-blob area (see [`SingleAreaEstimator`]) over every `every`-th
    /// analysed frame, keeping blobs of `min_px..=max_px` px² in slices shadowed at most
    /// `max_coverage`. When fewer than [`MIN_BLOBS`] blobs qualify (a dense ensemble in
    /// every frame), the `fallback_px` area is used; without one, `finish` uses what there
    /// is, or fails when there is nothing.
    Estimate {
        /// Smallest blob area kept, px² (see [`single_area_range_px`]).
        min_px: usize,
        /// Largest blob area kept, px²; larger blobs are taken as overlapping rods.
        max_px: usize,
        /// Sample every `every`-th analysed frame (at least 1; default [`DEFAULT_AREA_EVERY`]).
        every: usize,
        /// Largest shadowed fraction (0 to 1) of a blob's slice for the blob to count.
        max_coverage: f64,
        /// Area used when fewer than [`MIN_BLOBS`] blobs qualify, px².
        fallback_px: Option<f64>,
    },
}

/// Analysed frames between two single-area samples by default: labelling a frame costs
/// about 13 times thresholding and slicing it (3.6 ms vs 0.27 ms for 1024 x 900), so one
/// frame in 31 adds under 0.12 ms per frame; 31 is coprime with the usual 60 frames per
/// period, so every phase gets sampled, and 10,000 frames give over 300 sampled frames.
pub const DEFAULT_AREA_EVERY: usize = 31;

/// Fewest isolated blobs for a trusted single-area median (its relative standard error is
/// then about 5%); below it an estimate falls back on its `fallback_px` when given.
pub const MIN_BLOBS: u64 = 30;

/// Parameters of the shadow-density analysis of one view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DensityParams {
    /// The shadow level: Otsu's (Otsu 1979) per frame, on the analysed pixels' histogram, or
    /// a fixed grey level on the 8-bit scale (see [`fixed_level`]).
    pub threshold: Threshold,
    /// Shadowed pixels to particles: the paper's linear n = A_shadow/a1 (Puzyrev et al. 2021)
    /// or the overlap-aware n = −(A_slice/a1)·ln(1 − s) (docs/model.md, "Shadow density").
    pub estimator: Estimator,
    /// Where the single-rod shadow area a1 comes from.
    pub single_area: SingleArea,
}

impl DensityParams {
    /// From the `[density]` section; "auto" single area estimates with the plausible range
    /// of rods of `length_mm` x `diameter_mm` at `px_per_mm`, falling back on their mean
    /// projected area in isotropic orientation ([`mean_projected_area_px`]).
    pub fn from_config(d: &DensityAnalysis, length_mm: f64, diameter_mm: f64, px_per_mm: f64) -> DensityParams {
        let single_area = match d.single_area_px {
            Auto::Value(a) => SingleArea::Given(a),
            Auto::Auto => {
                let (min_px, max_px) = single_area_range_px(length_mm, diameter_mm, px_per_mm);
                SingleArea::Estimate {
                    min_px,
                    max_px,
                    every: DEFAULT_AREA_EVERY,
                    max_coverage: DEFAULT_MAX_COVERAGE,
                    fallback_px: Some(mean_projected_area_px(length_mm, diameter_mm, px_per_mm)),
                }
            }
        };
        DensityParams { threshold: d.threshold, estimator: d.estimator, single_area }
    }
}

/// Accumulates the shadow-density profiles of one view, phase-resolved: frame k goes to
/// its [`config::PhaseBins`] bin (k mod P for P whole frames per period). Per frame: the shadow level (Otsu's, on the
/// histogram of the analysed pixels only, so pistons and the area outside the container do
/// not pull it, or a fixed level), shadowed pixels per slice, particles per slice with the
/// estimator, the profile normalised to unit integral, averaged per bin (Welford).
#[derive(Debug, Clone)]
pub struct DensityAccumulator {
    grid: SliceGrid,
    params: DensityParams,
    avg: PhaseAverager,
    area: Option<(SingleAreaEstimator, usize)>,
    analysed: usize,
    level_sum: f64,
}

impl DensityAccumulator {
    /// An accumulator for the view `grid`; `phases` restricts it to chosen phase bins (in
    /// that order), None keeps all.
    pub fn new(
        params: DensityParams,
        grid: SliceGrid,
        bins: impl Into<config::PhaseBins>,
        phases: Option<&[usize]>,
    ) -> Result<DensityAccumulator, DensityError> {
        let area = match params.single_area {
            SingleArea::Given(a) if !(a.is_finite() && a > 0.0) => {
                return Err(DensityError::InvalidParameter {
                    name: "single_area_px",
                    value: a,
                    reason: "must be positive",
                })
            }
            SingleArea::Given(_) => None,
            SingleArea::Estimate { every: 0, .. } => {
                return Err(DensityError::InvalidParameter {
                    name: "single-area every",
                    value: 0.0,
                    reason: "must be at least 1",
                })
            }
            SingleArea::Estimate { fallback_px: Some(a), .. } if !(a.is_finite() && a > 0.0) => {
                return Err(DensityError::InvalidParameter {
                    name: "single-area fallback_px",
                    value: a,
                    reason: "must be positive",
                })
            }
            SingleArea::Estimate { min_px, max_px, every, max_coverage, .. } => {
                Some((SingleAreaEstimator::new(min_px, max_px, max_coverage)?, every))
            }
        };
        if let Threshold::Level(v) = params.threshold {
            if !(v.is_finite() && v > 0.0) {
                return Err(DensityError::InvalidParameter {
                    name: "threshold",
                    value: v,
                    reason: "must be a grey level above 0 (0 marks no pixel as shadow)",
                });
            }
        }
        let avg = PhaseAverager::new(grid.edges_mm(), bins.into(), phases)?;
        Ok(DensityAccumulator { grid, params, avg, area, analysed: 0, level_sum: 0.0 })
    }

    /// The view's slice grid.
    pub fn grid(&self) -> &SliceGrid {
        &self.grid
    }

    /// Adds 8-bit frame `frame_index` (row-major, `width` x `height`), no piston mask.
    pub fn add(&mut self, frame_index: usize, image: &[u8], width: usize, height: usize) -> Result<(), DensityError> {
        let open = self.grid.region_cols();
        self.add_pixels(frame_index, image, width, height, open)
    }

    /// Adds frame `frame_index` (8 or 16 bit) with the piston faces at `piston_x_m` (m):
    /// columns beyond the faces do not count (see [`SliceGrid::open_cols`]).
    pub fn add_with_pistons<T: Pixel>(
        &mut self,
        frame_index: usize,
        image: &[T],
        width: usize,
        height: usize,
        piston_x_m: [f64; 2],
    ) -> Result<(), DensityError> {
        let open = self.grid.open_cols(piston_x_m);
        self.add_pixels(frame_index, image, width, height, open)
    }

    /// Adds frame `frame_index` of any pixel type, counting only the columns `open`.
    pub fn add_pixels<T: Pixel>(
        &mut self,
        frame: usize,
        image: &[T],
        width: usize,
        height: usize,
        open: Range<usize>,
    ) -> Result<(), DensityError> {
        check_frame(&self.grid, frame, image.len(), width, height)?;
        let Some(row) = self.avg.row(frame) else {
            return Ok(());
        };
        let level = match self.params.threshold {
            Threshold::Level(v) => fixed_level(v, T::LEVELS),
            // No open pixel: level 0, nothing is shadow.
            Threshold::Otsu if open.is_empty() => 0,
            Threshold::Otsu => {
                shadow_level(Threshold::Otsu, &T::histogram(region_pixels(image, &self.grid, open.clone())))
            }
        };
        let counts = count_shadow(image, &self.grid, open.clone(), level);
        if let Some((est, every)) = &mut self.area {
            #[allow(clippy::manual_is_multiple_of)] // is_multiple_of needs Rust 1.87; MSRV 1.80
            if self.analysed % *every == 0 {
                est.add(image, &self.grid, open, level, &counts);
            }
        }
        self.avg.add(row, &particle_area(&counts, self.params.estimator));
        self.analysed += 1;
        self.level_sum += level as f64;
        Ok(())
    }

    /// The profiles. Errors when no frame was analysed, or when the single-rod area was to
    /// be estimated and no isolated blob was found.
    pub fn finish(self) -> Result<DensityProfiles, DensityError> {
        if self.analysed == 0 {
            return Err(DensityError::NoFrames);
        }
        let (a1, blobs) = match (&self.area, self.params.single_area) {
            (Some((est, _)), SingleArea::Estimate { fallback_px, .. }) => match fallback_px {
                Some(a) if est.blobs() < MIN_BLOBS => (a, Some(0)),
                _ => (est.median()?, Some(est.blobs())),
            },
            (_, SingleArea::Given(a)) => (a, None),
            (None, SingleArea::Estimate { .. }) => {
                unreachable!("an estimate always has an estimator")
            }
        };
        let mut p = self.avg.finish(1.0 / a1);
        p.single_area_px = Some(a1);
        p.single_area_blobs = blobs;
        p.mean_level = Some(self.level_sum / self.analysed as f64);
        Ok(p)
    }
}
