//! Dense velocity: grid window cross-correlation, the method of PyTrx calcDenseVelocity
//! (a template of frame 0 at each grid point searched in a larger window of frame 1 with
//! cv2.matchTemplate(TM_CCORR_NORMED)) without its defects: the template is centred on
//! the reported point exactly (PyTrx is biased by (-0.5, -0.5) px for even sizes and
//! swaps height and width in the y offset), no truncated windows at the edges, a
//! Gaussian three-point sub-pixel peak fit, and correlation and signal-to-noise filters.

use rayon::prelude::*;

use crate::image::GrayImage;
use crate::TrackingError;

/// Parameters of [`track_dense`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DenseParams {
    /// Spacing of the grid points in both directions, pixels.
    pub grid_px: usize,
    /// Side of the square template taken from frame 0 around each grid point (PyTrx: 10).
    pub template_px: usize,
    /// Side of the square search window of frame 1 around the same point (PyTrx: 50); the
    /// displacements searched are `-r..=r` px per axis with `r = (search_px - template_px) / 2`.
    pub search_px: usize,
    /// Keep a point when its correlation peak (TM_CCORR_NORMED, at most 1) is at least this.
    pub min_correlation: f32,
    /// Keep a point when `(peak - mean) / (second - mean)` is at least this, with `mean` the
    /// surface's mean and `second` its highest value more than 2 px from the peak (openpiv's
    /// peak2peak on the mean-removed surface); 1 accepts every point with a unique peak.
    pub min_peak_ratio: f32,
}

impl Default for DenseParams {
    /// PyTrx calcDenseVelocity's sizes (template 10 px, search 50 px, threshold 0.8) on a
    /// 20 px grid, signal-to-noise filter off.
    fn default() -> Self {
        DenseParams { grid_px: 20, template_px: 10, search_px: 50, min_correlation: 0.8, min_peak_ratio: 1.0 }
    }
}

/// The kept grid points of one frame pair.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DenseTracks {
    /// Grid points in frame 0: the exact centres of their templates, pixel `(col, row)`
    /// centred at `(col, row)` (half-integers for even template sizes).
    pub p0: Vec<[f32; 2]>,
    /// Where the template was found in frame 1 (sub-pixel).
    pub p1: Vec<[f32; 2]>,
    /// Correlation peak (TM_CCORR_NORMED) of each point.
    pub correlation: Vec<f32>,
    /// Signal-to-noise ratio `(peak - mean) / (second - mean)` of each point.
    pub peak_ratio: Vec<f32>,
}

/// One kept grid point: p0, p1, correlation peak, peak ratio.
type Match = ([f32; 2], [f32; 2], f32, f32);

/// Offset of a three-point peak `(m, c, p)` (values at -1, 0, +1): Gaussian fit when all
/// three are positive, parabolic otherwise.
fn peak_offset(m: f64, c: f64, p: f64) -> f64 {
    let (m2, c2, p2) = if m > 0.0 && c > 0.0 && p > 0.0 { (m.ln(), c.ln(), p.ln()) } else { (m, c, p) };
    let den = 2.0 * m2 - 4.0 * c2 + 2.0 * p2;
    if den < 0.0 {
        (m2 - p2) / den
    } else {
        0.0
    }
}

/// Inclusive sums of squares, `(w + 1) x (h + 1)`, for window energies.
fn integral_squares(img: GrayImage) -> Vec<u64> {
    let (w, h) = (img.width(), img.height());
    let mut s = vec![0u64; (w + 1) * (h + 1)];
    for y in 0..h {
        let mut row = 0u64;
        for (x, &v) in img.row(y).iter().enumerate() {
            row += (v as u64) * (v as u64);
            s[(y + 1) * (w + 1) + x + 1] = s[y * (w + 1) + x + 1] + row;
        }
    }
    s
}

/// Top-left corners of the search windows along one axis: as many as fit entirely in
/// `len` pixels at spacing `grid`, the whole grid centred (openpiv's get_coordinates).
fn grid_starts(len: usize, window: usize, grid: usize) -> Vec<usize> {
    if len < window {
        return Vec::new();
    }
    let n = (len - window) / grid + 1;
    let off = (len - ((n - 1) * grid + window)) / 2;
    (0..n).map(|k| off + k * grid).collect()
}

/// One grid point: template top-left `(tx, ty)` in frame 0, search top-left `(sx, sy)` in
/// frame 1. Returns the integer peak, its sub-pixel offset, the peak value and the ratio.
fn correlate(
    a: GrayImage,
    b: GrayImage,
    sq: &[u64],
    t: usize,
    r: usize,
    (tx, ty): (usize, usize),
    (sx, sy): (usize, usize),
) -> Option<([f64; 2], f32, f32)> {
    let side = 2 * r + 1;
    let tmpl: Vec<i16> = (0..t).flat_map(|i| a.row(ty + i)[tx..tx + t].iter().map(|&v| v as i16)).collect();
    let t_energy: u64 = tmpl.iter().map(|&v| (v as u64) * (v as u64)).sum();
    if t_energy == 0 {
        return None;
    }
    let search: Vec<i16> =
        (0..t + 2 * r).flat_map(|i| b.row(sy + i)[sx..sx + t + 2 * r].iter().map(|&v| v as i16)).collect();
    let sw = t + 2 * r;
    let mut num = vec![0i64; side * side];
    for i in 0..t {
        let trow = &tmpl[i * t..(i + 1) * t];
        for dy in 0..side {
            let srow = &search[(dy + i) * sw..(dy + i + 1) * sw];
            let out = &mut num[dy * side..(dy + 1) * side];
            for (dx, o) in out.iter_mut().enumerate() {
                let dot: i32 = trow.iter().zip(&srow[dx..dx + t]).map(|(&p, &q)| p as i32 * q as i32).sum();
                *o += dot as i64;
            }
        }
    }
    let stride = a.width() + 1;
    let mut surface = vec![0f64; side * side];
    for dy in 0..side {
        for dx in 0..side {
            let (x0, y0) = (sx + dx, sy + dy);
            let e = sq[(y0 + t) * stride + x0 + t] + sq[y0 * stride + x0]
                - sq[y0 * stride + x0 + t]
                - sq[(y0 + t) * stride + x0];
            let den = ((t_energy as f64) * (e as f64)).sqrt();
            surface[dy * side + dx] = if den > 0.0 { num[dy * side + dx] as f64 / den } else { 0.0 };
        }
    }
    let (best, &peak) = surface.iter().enumerate().max_by(|x, y| x.1.total_cmp(y.1))?;
    let (px, py) = (best % side, best / side);
    if px == 0 || py == 0 || px == side - 1 || py == side - 1 {
        return None; // at the search limit: no three-point fit, likely beyond the range
    }
    let mean = surface.iter().sum::<f64>() / surface.len() as f64;
    // The fit sees the peak above the surface's mean: TM_CCORR_NORMED sits on a large
    // constant (the windows' mean grey levels), which a Gaussian fit would take for width.
    let at = |x: usize, y: usize| surface[y * side + x] - mean;
    let dx = peak_offset(at(px - 1, py), peak - mean, at(px + 1, py));
    let dy = peak_offset(at(px, py - 1), peak - mean, at(px, py + 1));
    let second = (0..side * side)
        .filter(|&k| (k % side).abs_diff(px) > 2 || (k / side).abs_diff(py) > 2)
        .map(|k| surface[k])
        .fold(f64::NEG_INFINITY, f64::max);
    let ratio = if second > mean { (peak - mean) / (second - mean) } else { f64::INFINITY };
    Some(([px as f64 - r as f64 + dx, py as f64 - r as f64 + dy], peak as f32, ratio as f32))
}

/// PyTrx calcDenseVelocity without its defects: at each point of a grid of spacing
/// `grid_px` (centred in the image; only points whose whole search window lies inside the
/// image, so nothing is truncated at the edges; only points where `mask` is non-zero), the
/// `template_px` square of `img0` centred exactly on the point is located in the
/// `search_px` square of `img1` around the same point by normalised cross-correlation
/// (cv2 TM_CCORR_NORMED), the peak refined by a three-point Gaussian fit per axis.
/// Points are dropped when the peak lies on the border of the search range, is below
/// `min_correlation`, or its signal-to-noise ratio is below `min_peak_ratio`.
pub fn track_dense(
    img0: GrayImage,
    img1: GrayImage,
    mask: Option<GrayImage>,
    params: &DenseParams,
) -> Result<DenseTracks, TrackingError> {
    img0.check_same_size(&img1, "img1")?;
    if let Some(m) = &mask {
        img0.check_same_size(m, "mask")?;
    }
    let (t, s) = (params.template_px, params.search_px);
    if params.grid_px == 0 || t < 2 || s < t + 2 {
        return Err(TrackingError::BadParameter(format!(
            "track_dense needs grid_px >= 1, template_px >= 2 and search_px >= template_px + 2, got {params:?}"
        )));
    }
    let r = (s - t) / 2;
    let window = t + 2 * r;
    let (xs, ys) =
        (grid_starts(img0.width(), window, params.grid_px), grid_starts(img0.height(), window, params.grid_px));
    let sq = integral_squares(img1);
    let half = (t as f64 - 1.0) / 2.0;
    let rows: Vec<Vec<Match>> = ys
        .par_iter()
        .map(|&sy| {
            xs.iter()
                .filter_map(|&sx| {
                    let (tx, ty) = (sx + r, sy + r);
                    if mask.is_some_and(|m| m.data()[(ty + t / 2) * img0.width() + tx + t / 2] == 0) {
                        return None;
                    }
                    let (d, peak, ratio) = correlate(img0, img1, &sq, t, r, (tx, ty), (sx, sy))?;
                    if peak < params.min_correlation || ratio < params.min_peak_ratio {
                        return None;
                    }
                    let c = [tx as f64 + half, ty as f64 + half];
                    Some(([c[0] as f32, c[1] as f32], [(c[0] + d[0]) as f32, (c[1] + d[1]) as f32], peak, ratio))
                })
                .collect()
        })
        .collect();
    let mut out = DenseTracks::default();
    for (p0, p1, c, q) in rows.into_iter().flatten() {
        out.p0.push(p0);
        out.p1.push(p1);
        out.correlation.push(c);
        out.peak_ratio.push(q);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_fit_is_exact_on_a_sampled_gaussian() {
        let g = |x: f64| (-(x - 0.3f64).powi(2) / 3.0).exp();
        assert!((peak_offset(g(-1.0), g(0.0), g(1.0)) - 0.3).abs() < 1e-12);
        // Parabolic fallback for non-positive values: exact on a parabola.
        let q = |x: f64| -(x + 0.2f64).powi(2);
        assert!((peak_offset(q(-1.0), q(0.0), q(1.0)) + 0.2).abs() < 1e-12);
    }

    #[test]
    fn grid_is_centred_and_windows_fit() {
        // openpiv get_coordinates: 511 px, window 64, step 32 -> 14 windows from 15 (centre
        // 47 in openpiv's convention, 46.5 in pixel-centre coordinates), the last ending at 495.
        let s = grid_starts(511, 64, 32);
        assert_eq!((s.len(), s[0], *s.last().unwrap() + 64), (14, 15, 495));
        assert!(grid_starts(50, 64, 8).is_empty());
    }
}
