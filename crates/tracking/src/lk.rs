//! Pyramidal Lucas-Kanade optical flow with cv2.calcOpticalFlowPyrLK's arithmetic
//! (Bouguet's iterative scheme as implemented in OpenCV's lkpyramid.cpp).

use crate::image::GrayImage;
use crate::pyramid::{Level, Pyramid};
use crate::TrackingError;

/// Parameters of [`lk`]; the defaults are the paper's best (PyTrx calcSparseVelocity with
/// a 30 px window).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LkParams {
    /// Side of the square search window, pixels (OpenCV's winSize; > 2).
    pub window_px: usize,
    /// Highest pyramid level (0 = no pyramid), lowered as OpenCV does for small images.
    pub max_level: usize,
    /// Iterations per level (TermCriteria COUNT; clamped to 0..=100 as OpenCV does).
    pub iterations: usize,
    /// Stop a level when the update is at most this long, pixels (TermCriteria EPS;
    /// clamped to 0..=10).
    pub eps: f64,
    /// Reject a point whose gradient matrix has a normalised minimum eigenvalue below this
    /// (OpenCV's minEigThreshold).
    pub min_eig: f64,
}

impl Default for LkParams {
    fn default() -> Self {
        LkParams { window_px: 30, max_level: 2, iterations: 10, eps: 0.03, min_eig: 1e-4 }
    }
}

/// What [`lk`] returns, one entry per input point.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LkResult {
    /// Tracked positions in the second image.
    pub points: Vec<[f32; 2]>,
    /// Whether the point was tracked (OpenCV's status).
    pub status: Vec<bool>,
    /// Mean absolute grey-level difference between the two windows (OpenCV's default
    /// error measure); 0 where the status is false.
    pub error: Vec<f32>,
}

const W_BITS: i32 = 14;
const FLT_SCALE: f32 = 1.0 / (1 << 20) as f32;

/// OpenCV's cvRound on a float: round half to even.
#[inline(always)]
fn cv_round(v: f32) -> i32 {
    v.round_ties_even() as i32
}

/// The four 14-bit bilinear weights of a fractional offset `(a, b)`, the last one taking
/// the remainder.
#[inline(always)]
fn weights(a: f32, b: f32) -> [i32; 4] {
    let s = (1 << W_BITS) as f32;
    let w00 = cv_round((1.0 - a) * (1.0 - b) * s);
    let w01 = cv_round(a * (1.0 - b) * s);
    let w10 = cv_round((1.0 - a) * b * s);
    [w00, w01, w10, (1 << W_BITS) - w00 - w01 - w10]
}

/// OpenCV's CV_DESCALE: round-shift right by `n` bits.
#[inline(always)]
fn descale(x: i32, n: i32) -> i32 {
    (x + (1 << (n - 1))) >> n
}

/// `v` is outside the region where a window starting at `v` can be read from the padded
/// level (OpenCV's bounds test).
#[inline(always)]
fn out_of_bounds(ix: i32, iy: i32, win: i32, level: &Level) -> bool {
    ix < -win || ix >= level.width as i32 || iy < -win || iy >= level.height as i32
}

/// Scratch buffers for one point: the template `I` (grey x 32) and its gradients.
struct Template {
    ival: Vec<i16>,
    deriv: Vec<[i16; 2]>,
}

/// Sum of 4-lane float accumulators in the order of SSE3's horizontal add.
#[inline(always)]
fn reduce4(l: [f32; 4]) -> f32 {
    (l[0] + l[1]) + (l[2] + l[3])
}

/// Mismatch vector `b` between the template and the window of `J` at integer corner
/// `(ix, iy)` with weights `w`, accumulated in OpenCV's SIMD order.
fn mismatch(t: &Template, next: &Level, ix: i32, iy: i32, w: [i32; 4], win: usize) -> (f32, f32) {
    let stride = next.stride();
    let base = ((iy + next.pad as i32) as usize) * stride + (ix + next.pad as i32) as usize;
    let simd = win / 8 * 8;
    let mut q0 = [0f32; 4];
    let mut q1 = [0f32; 4];
    let (mut b1, mut b2) = (0f32, 0f32);
    let mut it = [0i32; 8];
    for y in 0..win {
        let r0 = &next.img[base + y * stride..][..win + 1];
        let r1 = &next.img[base + (y + 1) * stride..][..win + 1];
        let trow = &t.ival[y * win..][..win];
        let drow = &t.deriv[y * win..][..win];
        let mut x = 0;
        while x < simd {
            for k in 0..8 {
                let j = x + k;
                let v = r0[j] as i32 * w[0] + r0[j + 1] as i32 * w[1] + r1[j] as i32 * w[2] + r1[j + 1] as i32 * w[3];
                it[k] = descale(v, W_BITS - 5) - trow[j] as i32;
            }
            let d = &drow[x..x + 8];
            for k in 0..2 {
                q0[2 * k] += (it[k] * d[k][0] as i32 + it[k + 4] * d[k + 4][0] as i32) as f32;
                q0[2 * k + 1] += (it[k] * d[k][1] as i32 + it[k + 4] * d[k + 4][1] as i32) as f32;
                q1[2 * k] += (it[k + 2] * d[k + 2][0] as i32 + it[k + 6] * d[k + 6][0] as i32) as f32;
                q1[2 * k + 1] += (it[k + 2] * d[k + 2][1] as i32 + it[k + 6] * d[k + 6][1] as i32) as f32;
            }
            x += 8;
        }
        for j in simd..win {
            let v = r0[j] as i32 * w[0] + r0[j + 1] as i32 * w[1] + r1[j] as i32 * w[2] + r1[j + 1] as i32 * w[3];
            let diff = descale(v, W_BITS - 5) - trow[j] as i32;
            b1 += (diff * drow[j][0] as i32) as f32;
            b2 += (diff * drow[j][1] as i32) as f32;
        }
    }
    let q = [q0[0] + q1[0], q0[1] + q1[1], q0[2] + q1[2], q0[3] + q1[3]];
    b1 += (q[0] + q[2]) + 0.0;
    b2 += (q[1] + q[3]) + 0.0;
    (b1 * FLT_SCALE, b2 * FLT_SCALE)
}

/// Extracts the template around `(ix, iy) + (a, b)` from level `prev` and returns the
/// gradient matrix `(A11, A12, A22)`.
fn template(t: &mut Template, prev: &Level, ix: i32, iy: i32, w: [i32; 4], win: usize) -> (f32, f32, f32) {
    let stride = prev.stride();
    let base = ((iy + prev.pad as i32) as usize) * stride + (ix + prev.pad as i32) as usize;
    let simd = win / 8 * 8;
    let mut l11 = [0f32; 4];
    let mut l12 = [0f32; 4];
    let mut l22 = [0f32; 4];
    let (mut a11, mut a12, mut a22) = (0f32, 0f32, 0f32);
    for y in 0..win {
        let r0 = &prev.img[base + y * stride..][..win + 1];
        let r1 = &prev.img[base + (y + 1) * stride..][..win + 1];
        let d0 = &prev.deriv[base + y * stride..][..win + 1];
        let d1 = &prev.deriv[base + (y + 1) * stride..][..win + 1];
        let trow = &mut t.ival[y * win..][..win];
        let drow = &mut t.deriv[y * win..][..win];
        for j in 0..win {
            let v = r0[j] as i32 * w[0] + r0[j + 1] as i32 * w[1] + r1[j] as i32 * w[2] + r1[j + 1] as i32 * w[3];
            trow[j] = descale(v, W_BITS - 5) as i16;
            let mut g = [0i16; 2];
            for c in 0..2 {
                let v = d0[j][c] as i32 * w[0] + d0[j + 1][c] as i32 * w[1] + d1[j][c] as i32 * w[2] + d1[j + 1][c] as i32 * w[3];
                g[c] = descale(v, W_BITS) as i16;
            }
            drow[j] = g;
            let (fx, fy) = (g[0] as f32, g[1] as f32);
            if j < simd {
                let k = j % 4;
                l22[k] += fy * fy;
                l12[k] += fx * fy;
                l11[k] += fx * fx;
            } else {
                a11 += fx * fx;
                a12 += fx * fy;
                a22 += fy * fy;
            }
        }
    }
    a11 += reduce4(l11);
    a12 += reduce4(l12);
    a22 += reduce4(l22);
    (a11 * FLT_SCALE, a12 * FLT_SCALE, a22 * FLT_SCALE)
}

/// Mean absolute difference between the template and the window of `J` at `pt` (top-left
/// corner coordinates), or `None` when that window is out of bounds.
fn window_error(t: &Template, next: &Level, pt: [f32; 2], win: usize) -> Option<f32> {
    let (ix, iy) = (pt[0].floor() as i32, pt[1].floor() as i32);
    if out_of_bounds(ix, iy, win as i32, next) {
        return None;
    }
    let w = weights(pt[0] - ix as f32, pt[1] - iy as f32);
    let stride = next.stride();
    let base = ((iy + next.pad as i32) as usize) * stride + (ix + next.pad as i32) as usize;
    let mut err = 0f32;
    for y in 0..win {
        let r0 = &next.img[base + y * stride..][..win + 1];
        let r1 = &next.img[base + (y + 1) * stride..][..win + 1];
        for j in 0..win {
            let v = r0[j] as i32 * w[0] + r0[j + 1] as i32 * w[1] + r1[j] as i32 * w[2] + r1[j + 1] as i32 * w[3];
            err += (descale(v, W_BITS - 5) - t.ival[y * win + j] as i32).abs() as f32;
        }
    }
    Some(err / (32 * win * win) as f32)
}

/// Tracks one point through every level, coarse to fine; OpenCV's LKTrackerInvoker.
fn track_point(prev: &Pyramid, next: &Pyramid, max_level: usize, p0: [f32; 2], params: &LkParams, t: &mut Template) -> ([f32; 2], bool, f32) {
    let win = prev.window;
    let iwin = win as i32;
    let half = (win as f32 - 1.0) * 0.5;
    let iterations = params.iterations.min(100);
    let eps2 = params.eps.clamp(0.0, 10.0).powi(2);
    let min_eig = params.min_eig as f32;
    let mut next_pt = [0f32; 2];
    let mut status = true;
    let mut error = 0f32;
    for level in (0..=max_level).rev() {
        let (pl, nl) = (&prev.levels[level], &next.levels[level]);
        let scale = (1.0 / (1u32 << level) as f64) as f32;
        let prev_pt = [p0[0] * scale - half, p0[1] * scale - half];
        let mut pt = if level == max_level { [p0[0] * scale, p0[1] * scale] } else { [next_pt[0] * 2.0, next_pt[1] * 2.0] };
        next_pt = pt;
        let (ipx, ipy) = (prev_pt[0].floor() as i32, prev_pt[1].floor() as i32);
        if out_of_bounds(ipx, ipy, iwin, pl) {
            if level == 0 {
                return (next_pt, false, 0.0);
            }
            continue;
        }
        let w = weights(prev_pt[0] - ipx as f32, prev_pt[1] - ipy as f32);
        let (a11, a12, a22) = template(t, pl, ipx, ipy, w, win);
        let det = a11 * a22 - a12 * a12;
        let eig = (a22 + a11 - ((a11 - a22) * (a11 - a22) + 4.0 * a12 * a12).sqrt()) / (2 * win * win) as f32;
        if eig < min_eig || det < f32::EPSILON {
            if level == 0 {
                status = false;
            }
            continue;
        }
        let inv_det = 1.0 / det;
        pt = [pt[0] - half, pt[1] - half];
        let mut prev_delta = [0f32; 2];
        for j in 0..iterations {
            let (ix, iy) = (pt[0].floor() as i32, pt[1].floor() as i32);
            if out_of_bounds(ix, iy, iwin, nl) {
                if level == 0 {
                    status = false;
                }
                break;
            }
            let w = weights(pt[0] - ix as f32, pt[1] - iy as f32);
            let (b1, b2) = mismatch(t, nl, ix, iy, w, win);
            let delta = [(a12 * b2 - a22 * b1) * inv_det, (a12 * b1 - a11 * b2) * inv_det];
            pt = [pt[0] + delta[0], pt[1] + delta[1]];
            next_pt = [pt[0] + half, pt[1] + half];
            if (delta[0] as f64).powi(2) + (delta[1] as f64).powi(2) <= eps2 {
                break;
            }
            if j > 0 && (((delta[0] + prev_delta[0]).abs() as f64) < 0.01) && (((delta[1] + prev_delta[1]).abs() as f64) < 0.01) {
                next_pt = [next_pt[0] - delta[0] * 0.5, next_pt[1] - delta[1] * 0.5];
                break;
            }
            prev_delta = delta;
        }
        if level == 0 && status {
            match window_error(t, nl, [next_pt[0] - half, next_pt[1] - half], win) {
                Some(e) => error = e,
                None => status = false,
            }
        }
    }
    (next_pt, status, error)
}

/// cv2.calcOpticalFlowPyrLK(img0, img1, points, None, winSize=(w, w), maxLevel, criteria
/// COUNT|EPS, flags=0, minEigThreshold) on prebuilt pyramids: `prev` must have
/// derivatives and both must share size and window. Levels used: the lower of both
/// pyramids' and `params.max_level`.
pub fn lk_pyramids(prev: &Pyramid, next: &Pyramid, points: &[[f32; 2]], params: &LkParams) -> Result<LkResult, TrackingError> {
    if !prev.has_derivatives() {
        return Err(TrackingError::BadParameter("lk_pyramids: the first pyramid was built without derivatives".into()));
    }
    if prev.size() != next.size() || prev.window != next.window || prev.window != params.window_px {
        return Err(TrackingError::BadParameter(format!(
            "lk_pyramids: pyramids of {:?} / {:?} px with windows {} / {} do not fit window_px = {}",
            prev.size(),
            next.size(),
            prev.window,
            next.window,
            params.window_px
        )));
    }
    let levels = prev.max_level().min(next.max_level()).min(params.max_level);
    let win = params.window_px;
    let mut t = Template { ival: vec![0; win * win], deriv: vec![[0; 2]; win * win] };
    let mut out = LkResult::default();
    for &p0 in points {
        let (p1, st, err) = track_point(prev, next, levels, p0, params, &mut t);
        out.points.push(p1);
        out.status.push(st);
        out.error.push(if st { err } else { 0.0 });
    }
    Ok(out)
}

/// cv2.calcOpticalFlowPyrLK(img0, img1, points, None, winSize=(window_px, window_px),
/// maxLevel=max_level, criteria=(COUNT|EPS, iterations, eps), minEigThreshold=min_eig):
/// pyramidal Lucas-Kanade from `img0` to `img1` with OpenCV's fixed-point arithmetic.
pub fn lk(img0: GrayImage, img1: GrayImage, points: &[[f32; 2]], params: &LkParams) -> Result<LkResult, TrackingError> {
    img0.check_same_size(&img1, "img1")?;
    if params.window_px <= 2 {
        return Err(TrackingError::BadParameter(format!("lk: window_px must be > 2, got {}", params.window_px)));
    }
    let prev = Pyramid::new(img0, params.window_px, params.max_level, true);
    let next = Pyramid::new(img1, params.window_px, params.max_level, false);
    lk_pyramids(&prev, &next, points, params)
}
