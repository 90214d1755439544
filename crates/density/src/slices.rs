//! The slices of one camera view: columns along x cut into slices of d' px, and the rows
//! inside the container (paper: d' = 34 px = 1.7 mm, region −L/2 + A < x < L/2 − A).

use crate::DensityError;
use config::Camera;
use std::ops::Range;

/// Pixel geometry of the density analysis in one view.
///
/// Columns: the pixel columns whose centre x = (col − cx)/ppmm lies in [x0, x1). Slices are
/// anchored at the region's left edge: slice i holds columns first + ⌈i·d'⌉ ..
/// first + ⌈(i+1)·d'⌉, so with an integer d' every slice has d' columns except possibly the
/// last. The last, partial slice is kept with its true (narrower) width: densities are per
/// mm, so it needs no correction, and dropping it would lose the particles beside the right
/// edge. Slice edges in mm lie on pixel boundaries (col ∓ 0.5), so the region is rounded to
/// whole pixels (≤ 0.5 px at each end); the ground truth bins with the same edges.
///
/// Rows: the rows whose centre lies within the container's half-extent (y for the bottom
/// view, z for the front view) of the centre row, clipped to the image.
#[derive(Debug, Clone, PartialEq)]
pub struct SliceGrid {
    /// Image width the grid was built for, px.
    pub width: usize,
    /// Image height the grid was built for, px.
    pub height: usize,
    /// The camera's scale, px per mm.
    pub px_per_mm: f64,
    /// Pixel (col, row) of the container centre.
    pub center: [f64; 2],
    /// Column ranges of the slices, left to right; contiguous.
    pub cols: Vec<Range<usize>>,
    /// Rows inside the container.
    pub rows: Range<usize>,
}

impl SliceGrid {
    /// The grid of `camera` for the region `region_mm` = (x0, x1) in mm (usually
    /// `Geometry::inner_region_m()` in mm), the container's half-extent across the view in
    /// mm (bottom: width/2, front: height/2) and slices of `slice_px` columns.
    pub fn new(
        camera: &Camera,
        region_mm: (f64, f64),
        half_extent_mm: f64,
        slice_px: f64,
    ) -> Result<SliceGrid, DensityError> {
        let (x0, x1) = region_mm;
        if !(slice_px.is_finite() && slice_px >= 1.0) {
            return Err(DensityError::InvalidParameter {
                name: "slice_px",
                value: slice_px,
                reason: "must be at least 1 px",
            });
        }
        if !(camera.px_per_mm.is_finite() && camera.px_per_mm > 0.0) {
            return Err(DensityError::InvalidParameter {
                name: "px_per_mm",
                value: camera.px_per_mm,
                reason: "must be positive",
            });
        }
        if !(half_extent_mm.is_finite() && half_extent_mm > 0.0) {
            return Err(DensityError::InvalidParameter {
                name: "half_extent_mm",
                value: half_extent_mm,
                reason: "must be positive",
            });
        }
        let ppmm = camera.px_per_mm;
        let [cx, cy] = camera.center();
        // Columns c with x0 ≤ (c − cx)/ppmm < x1.
        let first = (cx + x0 * ppmm).ceil();
        let end = (cx + x1 * ppmm).ceil();
        if !(end > first) {
            return Err(DensityError::EmptyRegion { x0_mm: x0, x1_mm: x1 });
        }
        if first < 0.0 || end > camera.width_px as f64 {
            return Err(DensityError::RegionOutsideImage {
                x0_mm: x0,
                x1_mm: x1,
                first_col: first as i64,
                last_col: end as i64 - 1,
                width: camera.width_px,
            });
        }
        let (first, end) = (first as usize, end as usize);
        let mut cols = Vec::new();
        let mut i = 0usize;
        loop {
            let a = first + (i as f64 * slice_px).ceil() as usize;
            if a >= end {
                break;
            }
            let b = (first + ((i + 1) as f64 * slice_px).ceil() as usize).min(end);
            cols.push(a..b);
            i += 1;
        }
        if cols.len() < 2 {
            return Err(DensityError::InvalidParameter {
                name: "slice_px",
                value: slice_px,
                reason: "leaves a single slice across the region between the pistons: a profile needs two",
            });
        }
        let r0 = (cy - half_extent_mm * ppmm).ceil().max(0.0);
        let r1 = (cy + half_extent_mm * ppmm).ceil().min(camera.height_px as f64);
        if !(r1 > r0) {
            return Err(DensityError::NoContainerRows { half_extent_mm, center_row: cy, height: camera.height_px });
        }
        Ok(SliceGrid {
            width: camera.width_px,
            height: camera.height_px,
            px_per_mm: ppmm,
            center: [cx, cy],
            cols,
            rows: r0 as usize..r1 as usize,
        })
    }

    /// Number of slices.
    pub fn len(&self) -> usize {
        self.cols.len()
    }

    /// A grid always has at least one slice.
    pub fn is_empty(&self) -> bool {
        self.cols.is_empty()
    }

    /// All columns of the region.
    pub fn region_cols(&self) -> Range<usize> {
        self.cols[0].start..self.cols[self.cols.len() - 1].end
    }

    /// x (mm) of a pixel column's centre.
    pub fn col_to_mm(&self, col: f64) -> f64 {
        (col - self.center[0]) / self.px_per_mm
    }

    /// Slice edges in mm (S + 1 values, on pixel boundaries).
    pub fn edges_mm(&self) -> Vec<f64> {
        let mut e: Vec<f64> = self.cols.iter().map(|c| self.col_to_mm(c.start as f64 - 0.5)).collect();
        e.push(self.col_to_mm(self.region_cols().end as f64 - 0.5));
        e
    }

    /// Open columns of the region when the piston faces are at `piston_x_m` (m): a column
    /// counts when its centre lies strictly between the faces. In the inner region the
    /// pistons never enter and this is the whole region.
    pub fn open_cols(&self, piston_x_m: [f64; 2]) -> Range<usize> {
        let r = self.region_cols();
        let [cx, _] = self.center;
        // Columns c with left < (c − cx)/ppmm < right.
        let lo = (cx + piston_x_m[0] * 1e3 * self.px_per_mm).floor() + 1.0;
        let hi = (cx + piston_x_m[1] * 1e3 * self.px_per_mm).ceil();
        let lo = lo.clamp(r.start as f64, r.end as f64) as usize;
        let hi = hi.clamp(lo as f64, r.end as f64) as usize;
        lo..hi
    }
}

/// Slice centres (mm) and widths (mm) from slice edges.
pub fn centres_and_widths(edges_mm: &[f64]) -> (Vec<f64>, Vec<f64>) {
    edges_mm.windows(2).map(|w| (0.5 * (w[0] + w[1]), w[1] - w[0])).unzip()
}
