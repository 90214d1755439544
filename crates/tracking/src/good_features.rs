//! Shi-Tomasi "good features to track", as cv2.goodFeaturesToTrack without the Harris
//! detector: the strongest local maxima of the min-eigenvalue response, at least
//! `min_distance` apart.

use std::ops::Range;

use crate::image::GrayImage;
use crate::min_eigen_val::min_eigen_val_rows;
use crate::TrackingError;

/// Parameters of [`good_features`]; the defaults are PyTrx calcSparseVelocity's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CornerParams {
    /// At most this many corners, strongest first; 0 means no limit.
    pub max_corners: usize,
    /// Keep responses strictly above `quality * max response` (OpenCV's qualityLevel).
    pub quality: f64,
    /// Minimum Euclidean distance between returned corners, in pixels.
    pub min_distance: f64,
    /// Side of the block the gradient covariance is summed over.
    pub block_size: usize,
}

impl Default for CornerParams {
    fn default() -> Self {
        CornerParams { max_corners: 50_000, quality: 0.1, min_distance: 5.0, block_size: 3 }
    }
}

/// The largest value, or 0 for an all-negative slice (8 lanes so that it vectorises).
#[inline(always)]
fn max_f32(v: &[f32]) -> f32 {
    let mut m = [0f32; 8];
    let chunks = v.chunks_exact(8);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..8 {
            m[k] = if c[k] > m[k] { c[k] } else { m[k] };
        }
    }
    rest.iter().chain(&m).fold(0f32, |a, &b| if b > a { b } else { a })
}

/// [`max_f32`] of the values where `mask` is not 0.
#[inline(always)]
fn max_masked(v: &[f32], mask: &[u8]) -> f32 {
    let mut m = [0f32; 8];
    let (chunks, masks) = (v.chunks_exact(8), mask.chunks_exact(8));
    let rest = chunks.remainder().iter().zip(masks.remainder());
    for (c, k) in chunks.zip(masks) {
        for i in 0..8 {
            m[i] = if (k[i] != 0) & (c[i] > m[i]) { c[i] } else { m[i] };
        }
    }
    rest.filter(|(_, &k)| k != 0).map(|(&v, _)| v).chain(m).fold(0f32, |a, b| if b > a { b } else { a })
}

/// Bit `i` set where `v[i] > t` (16 lanes so that it vectorises to compares and a mask).
#[inline(always)]
fn above(v: &[f32; 16], t: f32) -> u32 {
    v.iter().enumerate().fold(0, |bits, (i, &x)| bits | (((x > t) as u32) << i))
}

/// The candidate corners of [`good_features`], found while the response is computed: the
/// interior pixels above the threshold that equal the maximum of their 3x3 neighbourhood
/// in the thresholded response (OpenCV's dilate). With `v > thresh` a neighbour zeroed by
/// the threshold is below `v` anyway, so raw neighbours compare the same way and the
/// thresholded image is never built. The threshold needs the maximum of the whole response;
/// the maximum so far is not above it, so a pixel at most `quality` times it is no corner
/// and the others are kept until the final threshold is known.
struct Candidates<'a> {
    w: usize,
    quality: f64,
    mask: Option<&'a [u8]>,
    /// Maximum of the response so far (over the mask), at least 0.
    max: f32,
    /// The same maximum over the last row handed over alone: that of row `y - 1` over the
    /// same columns when row `y` comes (the rows of a strip come in order).
    row_max: f32,
    /// `(response, y * w + x)` of the local maxima above the threshold of the maximum so far.
    cand: Vec<(f32, u32)>,
}

impl Candidates<'_> {
    /// OpenCV's threshold for the maximum so far.
    fn thresh(&self) -> f32 {
        (self.max as f64 * self.quality) as f32
    }

    /// The columns `cols` of row `y` of the response are final (and the rows above them, and
    /// the columns left of them in every row), `rows` the rows `y - 2 ..= y`: takes them into
    /// the maximum, then tests the pixels of row `y - 1` whose neighbours are all final,
    /// columns `cols` moved one to the left.
    #[inline(always)]
    fn row(&mut self, rows: [&[f32]; 3], y: usize, cols: Range<usize>) {
        let w = self.w;
        let r = &rows[2][cols.clone()];
        let m = match self.mask {
            None => max_f32(r),
            Some(m) => max_masked(r, &m[y * w..][cols.clone()]),
        };
        self.max = if m > self.max { m } else { self.max };
        let before = std::mem::replace(&mut self.row_max, m);
        if y < 2 {
            return;
        }
        let (y, thresh) = (y - 1, self.thresh());
        let [up, row, down] = rows;
        let (a, b) = (cols.start.saturating_sub(1).max(1), cols.end - 1);
        // Most rows have no pixel above the threshold (the scan covers the row's columns of
        // the last call and the one left of them).
        if before <= thresh && row[cols.start.saturating_sub(1)] <= thresh {
            return;
        }
        // Most of the response is below the threshold: the pixels above it, 16 at a time.
        for x0 in (a..b).step_by(16) {
            let mut bits = match row[x0..b].first_chunk::<16>() {
                Some(c) => above(c, thresh),
                None => row[x0..b].iter().enumerate().fold(0, |bits, (i, &v)| bits | (((v > thresh) as u32) << i)),
            };
            while bits != 0 {
                let x = x0 + bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let v = row[x];
                if self.mask.is_none_or(|m| m[y * w + x] != 0) {
                    let is_max = [&up[x - 1..x + 2], &row[x - 1..x + 2], &down[x - 1..x + 2]]
                        .iter()
                        .all(|r| r.iter().all(|&n| n <= v));
                    if is_max {
                        self.cand.push((v, (y * w + x) as u32));
                    }
                }
            }
        }
    }
}

/// cv2.goodFeaturesToTrack(img, max_corners, quality, min_distance, mask, block_size,
/// useHarrisDetector=False): [`min_eigen_val`](fn@crate::min_eigen_val), threshold at `quality` times its maximum
/// (over the mask), 3x3 dilation non-maximum suppression on the interior pixels, sort by
/// response descending (ties: later raster position first, OpenCV's deterministic order),
/// then greedy acceptance on a grid of cell `round(min_distance)`. Returns `(x, y)` pixel
/// positions. `mask`: pixels where it is 0 are never corners (and do not set the maximum).
pub fn good_features(
    img: GrayImage,
    params: &CornerParams,
    mask: Option<GrayImage>,
) -> Result<Vec<[f32; 2]>, TrackingError> {
    if params.quality.is_nan()
        || params.quality <= 0.0
        || params.min_distance.is_nan()
        || params.min_distance < 0.0
        || params.block_size == 0
    {
        return Err(TrackingError::BadParameter(format!(
            "good_features needs quality > 0, min_distance >= 0 and block_size >= 1, got {params:?}"
        )));
    }
    if let Some(m) = &mask {
        img.check_same_size(m, "mask")?;
    }
    let (w, h) = (img.width(), img.height());
    let mask = mask.map(|m| m.data());
    let mut scan = Candidates { w, quality: params.quality, mask, max: 0.0, row_max: 0.0, cand: Vec::new() };
    // Inlined (with `Candidates::row`) into the corner kernel, so compiled with its AVX2.
    min_eigen_val_rows(
        img,
        params.block_size,
        #[inline(always)]
        |rows, y, cols| scan.row(rows, y, cols),
    );
    let thresh = scan.thresh();
    let mut cand = scan.cand;
    cand.retain(|c| c.0 > thresh);
    cand.sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(b.1.cmp(&a.1)));

    let mut corners = Vec::new();
    let full = |n: usize| params.max_corners > 0 && n == params.max_corners;
    if params.min_distance >= 1.0 {
        let cell = params.min_distance.round_ties_even() as usize;
        let (gw, gh) = (w.div_ceil(cell), h.div_ceil(cell));
        // The accepted corners of each cell as a linked list: the cell's last corner (index
        // into `corners`, NONE for none) and each corner's predecessor in its cell.
        const NONE: u32 = u32::MAX;
        let (mut last, mut before) = (vec![NONE; gw * gh], Vec::new());
        let min_d2 = params.min_distance * params.min_distance;
        for &(_, i) in &cand {
            let (x, y) = (i as usize % w, i as usize / w);
            let (cx, cy) = (x / cell, y / cell);
            let (fx, fy) = (x as f32, y as f32);
            let near = (cy.saturating_sub(1)..=(cy + 1).min(gh - 1)).any(|gy| {
                (cx.saturating_sub(1)..=(cx + 1).min(gw - 1)).any(|gx| {
                    let mut k = last[gy * gw + gx];
                    while k != NONE {
                        let p: [f32; 2] = corners[k as usize];
                        let (ddx, ddy) = (fx - p[0], fy - p[1]);
                        if ((ddx * ddx + ddy * ddy) as f64) < min_d2 {
                            return true;
                        }
                        k = before[k as usize];
                    }
                    false
                })
            });
            if !near {
                before.push(last[cy * gw + cx]);
                last[cy * gw + cx] = corners.len() as u32;
                corners.push([fx, fy]);
                if full(corners.len()) {
                    break;
                }
            }
        }
    } else {
        for &(_, i) in &cand {
            corners.push([(i as usize % w) as f32, (i as usize / w) as f32]);
            if full(corners.len()) {
                break;
            }
        }
    }
    Ok(corners)
}
