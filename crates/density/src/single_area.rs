//! The single-rod shadow area a1, estimated from the images as the median area of isolated
//! blobs (the paper chose d' from "the average single particle shadow area").
//!
//! A blob is a connected component (8-connectivity) of the shadow mask inside the analysed
//! window (container rows x open region columns). It is taken as one isolated rod when it
//! does not touch the window's border (a cut blob is smaller than its rod) and its area lies
//! in a plausible range (see [`single_area_range_px`]): smaller blobs are noise or rods
//! mostly hidden by the window edge, larger ones are overlapping rods. Overlapping rods
//! merge into one blob, so every kept blob is separated from all others by lit pixels.
//! In dense regions only the smallest shadows (rods seen end-on) stay isolated, so the
//! median there is biased low (about −40% at 733 rods, φ ≈ 4%): blobs count only where
//! their slice's shadowed fraction is at most `max_coverage` (0.35 by default). Areas are
//! kept in a histogram, so memory depends on the range, not on the frame count.

use crate::{DensityError, Pixel, SliceCounts, SliceGrid};
use std::f64::consts::PI;
use std::ops::Range;

/// A plausible range of single-rod shadow areas (px²) for spherocylinders of tip-to-tip
/// `length_mm` and `diameter_mm`: from half the end-on disc πd²/4 (a rod seen along its
/// axis, eroded by the blur) to 1.5 times the side-on capsule (l − d)·d + πd²/4 (blur and
/// noise grow it).
pub fn single_area_range_px(length_mm: f64, diameter_mm: f64, px_per_mm: f64) -> (usize, usize) {
    let px2 = px_per_mm * px_per_mm;
    let disc = PI * diameter_mm * diameter_mm / 4.0;
    let side = (length_mm - diameter_mm).max(0.0) * diameter_mm + disc;
    ((0.5 * disc * px2).floor().max(1.0) as usize, (1.5 * side * px2).ceil() as usize)
}

/// The mean projected (shadow) area, px², of spherocylinders of tip-to-tip `length_mm` and
/// `diameter_mm` in isotropic random orientation: a quarter of the surface area, π·d·l/4
/// (Cauchy's formula for convex bodies). Side-on rods cast more (l − d)·d + πd²/4, and the
/// median over orientations lies between: for 3 mm x 1 mm rods 942, 1114 and about 1007 px²
/// at 20 px/mm. The median of isolated blobs therefore over-estimates the mean shadow area
/// of isotropic rods by about 7% (counts 7% low); profiles are unaffected.
pub fn mean_projected_area_px(length_mm: f64, diameter_mm: f64, px_per_mm: f64) -> f64 {
    PI * diameter_mm * length_mm / 4.0 * px_per_mm * px_per_mm
}

/// One connected component of a shadow mask.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Blob {
    /// Pixels in the component.
    pub area: usize,
    /// Whether it touches the window's border.
    pub touches_border: bool,
    /// Leftmost and rightmost image columns.
    pub cols: (usize, usize),
}

/// Connected components (8-connectivity) of the pixels `p < level` in the window `rows` x
/// `cols` of a row-major image `width` wide; two-pass labelling with union-find.
pub fn shadow_blobs<T: Pixel>(
    image: &[T],
    width: usize,
    rows: Range<usize>,
    cols: Range<usize>,
    level: u32,
) -> Vec<Blob> {
    let (w, h) = (cols.len(), rows.len());
    let mut labels = vec![0u32; w * h];
    let mut parent: Vec<u32> = vec![0];
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            parent[x as usize] = parent[parent[x as usize] as usize];
            x = parent[x as usize];
        }
        x
    }
    for j in 0..h {
        let row = &image[(rows.start + j) * width + cols.start..(rows.start + j) * width + cols.end];
        for i in 0..w {
            if row[i].into() >= level {
                continue;
            }
            let mut nb = [0u32; 4];
            nb[0] = if i > 0 { labels[j * w + i - 1] } else { 0 };
            if j > 0 {
                let up = (j - 1) * w;
                nb[1] = if i > 0 { labels[up + i - 1] } else { 0 };
                nb[2] = labels[up + i];
                nb[3] = if i + 1 < w { labels[up + i + 1] } else { 0 };
            }
            let mut root = 0u32;
            for &l in nb.iter().filter(|&&l| l != 0) {
                let r = find(&mut parent, l);
                root = match root {
                    0 => r,
                    _ if r == root => root,
                    _ => {
                        let (lo, hi) = (root.min(r), root.max(r));
                        parent[hi as usize] = lo;
                        lo
                    }
                };
            }
            if root == 0 {
                root = parent.len() as u32;
                parent.push(root);
            }
            labels[j * w + i] = root;
        }
    }
    let mut blob_of = vec![u32::MAX; parent.len()];
    let mut blobs: Vec<Blob> = Vec::new();
    for j in 0..h {
        for i in 0..w {
            let l = labels[j * w + i];
            if l == 0 {
                continue;
            }
            let r = find(&mut parent, l) as usize;
            if blob_of[r] == u32::MAX {
                blob_of[r] = blobs.len() as u32;
                blobs.push(Blob { area: 0, touches_border: false, cols: (cols.start + i, cols.start + i) });
            }
            let b = &mut blobs[blob_of[r] as usize];
            b.area += 1;
            b.touches_border |= i == 0 || j == 0 || i + 1 == w || j + 1 == h;
            b.cols = (b.cols.0.min(cols.start + i), b.cols.1.max(cols.start + i));
        }
    }
    blobs
}

/// Default largest shadowed fraction of a slice whose isolated blobs are kept.
pub const DEFAULT_MAX_COVERAGE: f64 = 0.35;

/// Streaming median of isolated-blob areas over many frames.
#[derive(Debug, Clone, PartialEq)]
pub struct SingleAreaEstimator {
    min_px: usize,
    max_px: usize,
    max_coverage: f64,
    /// hist[a - min_px]: isolated blobs of area a.
    hist: Vec<u64>,
    frames: usize,
}

impl SingleAreaEstimator {
    /// Keeps isolated blobs with `min_px` ≤ area ≤ `max_px` in slices whose shadowed
    /// fraction is at most `max_coverage`.
    pub fn new(min_px: usize, max_px: usize, max_coverage: f64) -> Result<SingleAreaEstimator, DensityError> {
        if !(max_coverage > 0.0 && max_coverage <= 1.0) {
            return Err(DensityError::InvalidParameter {
                name: "max_coverage",
                value: max_coverage,
                reason: "must lie in (0, 1]",
            });
        }
        if min_px == 0 || max_px < min_px || max_px > 1 << 24 {
            return Err(DensityError::InvalidParameter {
                name: "single-area range",
                value: max_px as f64,
                reason: "needs 1 ≤ min ≤ max ≤ 2^24 px²",
            });
        }
        Ok(SingleAreaEstimator { min_px, max_px, max_coverage, hist: vec![0; max_px - min_px + 1], frames: 0 })
    }

    /// Adds the isolated blobs of one frame's analysed window; `counts` are the frame's
    /// shadow counts (see [`count_shadow`](crate::count_shadow)) for the coverage gate.
    pub fn add<T: Pixel>(
        &mut self,
        image: &[T],
        grid: &SliceGrid,
        open: Range<usize>,
        level: u32,
        counts: &SliceCounts,
    ) {
        self.frames += 1;
        let dilute: Vec<bool> = counts
            .shadowed
            .iter()
            .zip(&counts.area)
            .map(|(&s, &a)| a > 0 && s as f64 <= self.max_coverage * a as f64)
            .collect();
        for b in shadow_blobs(image, grid.width, grid.rows.clone(), open, level) {
            let mid = (b.cols.0 + b.cols.1) / 2;
            let slice = grid.cols.partition_point(|c| c.end <= mid);
            if !b.touches_border && (self.min_px..=self.max_px).contains(&b.area) && dilute.get(slice) == Some(&true) {
                self.hist[b.area - self.min_px] += 1;
            }
        }
    }

    /// Isolated blobs kept so far.
    pub fn blobs(&self) -> u64 {
        self.hist.iter().sum()
    }

    /// Median area (px²) of the kept blobs (mean of the two middle ones for an even count).
    pub fn median(&self) -> Result<f64, DensityError> {
        let n = self.blobs();
        if n == 0 {
            return Err(DensityError::NoIsolatedBlobs {
                min_px: self.min_px,
                max_px: self.max_px,
                sampled_frames: self.frames,
            });
        }
        let kth = |k: u64| {
            let mut seen = 0;
            for (i, &h) in self.hist.iter().enumerate() {
                seen += h;
                if seen > k {
                    return (i + self.min_px) as f64;
                }
            }
            unreachable!("k < total count")
        };
        Ok(0.5 * (kth((n - 1) / 2) + kth(n / 2)))
    }
}
