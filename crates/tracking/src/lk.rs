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
    ix: Vec<i16>,
    iy: Vec<i16>,
}

/// Sum of 4-lane float accumulators in the order of SSE3's horizontal add.
#[inline(always)]
fn reduce4(l: [f32; 4]) -> f32 {
    (l[0] + l[1]) + (l[2] + l[3])
}

/// Bilinear interpolation of 8 consecutive values from rows `r0`, `r1` at column `x`.
#[inline(always)]
fn interp8<T: Copy + Into<i32>>(r0: &[T], r1: &[T], x: usize, w: [i32; 4]) -> [i32; 8] {
    let (a, b) = (&r0[x..x + 9], &r1[x..x + 9]);
    std::array::from_fn(|k| a[k].into() * w[0] + a[k + 1].into() * w[1] + b[k].into() * w[2] + b[k + 1].into() * w[3])
}

#[inline(always)]
fn interp1<T: Copy + Into<i32>>(r0: &[T], r1: &[T], x: usize, w: [i32; 4]) -> i32 {
    r0[x].into() * w[0] + r0[x + 1].into() * w[1] + r1[x].into() * w[2] + r1[x + 1].into() * w[3]
}

/// Offset of the padded sample at level coordinates `(ix, iy)`.
#[inline(always)]
fn offset(level: &Level, ix: i32, iy: i32) -> usize {
    ((iy + level.pad as i32) as usize) * level.stride() + (ix + level.pad as i32) as usize
}

/// Mismatch vector `b` between the template and the window of `J` at integer corner
/// `(ix, iy)` with weights `w`, accumulated in the lane order of OpenCV's SSE code: in
/// each group of 8 pixels, pixels k and k + 4 are summed exactly in int32, rounded to
/// float and added to lane k; the tail of each row goes to a scalar sum.
#[inline(always)]
fn mismatch(t: &Template, next: &Level, ix: i32, iy: i32, w: [i32; 4], win: usize) -> (f32, f32) {
    let stride = next.stride();
    let base = offset(next, ix, iy);
    let simd = win / 8 * 8;
    let (mut l1, mut l2) = ([0f32; 4], [0f32; 4]);
    let (mut b1, mut b2) = (0f32, 0f32);
    for y in 0..win {
        let r0 = &next.img[base + y * stride..][..win + 1];
        let r1 = &next.img[base + (y + 1) * stride..][..win + 1];
        let trow = &t.ival[y * win..][..win];
        let (gx, gy) = (&t.ix[y * win..][..win], &t.iy[y * win..][..win]);
        let mut x = 0;
        while x < simd {
            let v = interp8(r0, r1, x, w);
            let it: [i32; 8] = std::array::from_fn(|k| descale(v[k], W_BITS - 5) - trow[x + k] as i32);
            let px: [i32; 8] = std::array::from_fn(|k| it[k] * gx[x + k] as i32);
            let py: [i32; 8] = std::array::from_fn(|k| it[k] * gy[x + k] as i32);
            for k in 0..4 {
                l1[k] += (px[k] + px[k + 4]) as f32;
                l2[k] += (py[k] + py[k + 4]) as f32;
            }
            x += 8;
        }
        for j in simd..win {
            let diff = descale(interp1(r0, r1, j, w), W_BITS - 5) - trow[j] as i32;
            b1 += (diff * gx[j] as i32) as f32;
            b2 += (diff * gy[j] as i32) as f32;
        }
    }
    // Lanes 0..4 hold OpenCV's (qb0 + qb1) b1 entries in the order [q0, q2 | q0', q2'].
    b1 += (l1[0] + l1[2]) + (l1[1] + l1[3]);
    b2 += (l2[0] + l2[2]) + (l2[1] + l2[3]);
    (b1 * FLT_SCALE, b2 * FLT_SCALE)
}

/// Extracts the template around `(ix, iy) + (a, b)` from level `prev` and returns the
/// gradient matrix `(A11, A12, A22)`, summed in OpenCV's SSE lane order (lane = x mod 4
/// over the groups of 8, scalar tail).
#[inline(always)]
fn template(t: &mut Template, prev: &Level, ix: i32, iy: i32, w: [i32; 4], win: usize) -> (f32, f32, f32) {
    let stride = prev.stride();
    let base = offset(prev, ix, iy);
    let simd = win / 8 * 8;
    let (mut l11, mut l12, mut l22) = ([0f32; 4], [0f32; 4], [0f32; 4]);
    let (mut a11, mut a12, mut a22) = (0f32, 0f32, 0f32);
    for y in 0..win {
        let (o0, o1) = (base + y * stride, base + (y + 1) * stride);
        let (r0, r1) = (&prev.img[o0..][..win + 1], &prev.img[o1..][..win + 1]);
        let (x0, x1) = (&prev.dx[o0..][..win + 1], &prev.dx[o1..][..win + 1]);
        let (y0, y1) = (&prev.dy[o0..][..win + 1], &prev.dy[o1..][..win + 1]);
        let trow = &mut t.ival[y * win..][..win];
        let gx = &mut t.ix[y * win..][..win];
        let gy = &mut t.iy[y * win..][..win];
        let mut x = 0;
        while x < simd {
            let v = interp8(r0, r1, x, w);
            let vx = interp8(x0, x1, x, w);
            let vy = interp8(y0, y1, x, w);
            let fx: [f32; 8] = std::array::from_fn(|k| descale(vx[k], W_BITS) as f32);
            let fy: [f32; 8] = std::array::from_fn(|k| descale(vy[k], W_BITS) as f32);
            for k in 0..8 {
                trow[x + k] = descale(v[k], W_BITS - 5) as i16;
                gx[x + k] = fx[k] as i16;
                gy[x + k] = fy[k] as i16;
            }
            for half in [0, 4] {
                for k in 0..4 {
                    let (a, b) = (fx[half + k], fy[half + k]);
                    l22[k] += b * b;
                    l12[k] += a * b;
                    l11[k] += a * a;
                }
            }
            x += 8;
        }
        for j in simd..win {
            trow[j] = descale(interp1(r0, r1, j, w), W_BITS - 5) as i16;
            let (a, b) = (descale(interp1(x0, x1, j, w), W_BITS), descale(interp1(y0, y1, j, w), W_BITS));
            gx[j] = a as i16;
            gy[j] = b as i16;
            let (a, b) = (a as f32, b as f32);
            a11 += a * a;
            a12 += a * b;
            a22 += b * b;
        }
    }
    a11 += reduce4(l11);
    a12 += reduce4(l12);
    a22 += reduce4(l22);
    (a11 * FLT_SCALE, a12 * FLT_SCALE, a22 * FLT_SCALE)
}

/// Mean absolute difference between the template and the window of `J` at `pt` (top-left
/// corner coordinates), or `None` when that window is out of bounds.
#[inline(always)]
fn window_error(t: &Template, next: &Level, pt: [f32; 2], win: usize) -> Option<f32> {
    let (ix, iy) = (pt[0].floor() as i32, pt[1].floor() as i32);
    if out_of_bounds(ix, iy, win as i32, next) {
        return None;
    }
    let w = weights(pt[0] - ix as f32, pt[1] - iy as f32);
    let stride = next.stride();
    let base = offset(next, ix, iy);
    let mut err = 0f32;
    for y in 0..win {
        let r0 = &next.img[base + y * stride..][..win + 1];
        let r1 = &next.img[base + (y + 1) * stride..][..win + 1];
        for j in 0..win {
            err += (descale(interp1(r0, r1, j, w), W_BITS - 5) - t.ival[y * win + j] as i32).abs() as f32;
        }
    }
    Some(err / (32 * win * win) as f32)
}

/// Tracks one point through every level, coarse to fine; OpenCV's LKTrackerInvoker.
#[inline(always)]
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
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        return Ok(unsafe { track_all_avx2(prev, next, levels, points, params) });
    }
    Ok(track_all(prev, next, levels, points, params))
}

/// [`track_point`] for every point.
#[inline(always)]
fn track_all(prev: &Pyramid, next: &Pyramid, levels: usize, points: &[[f32; 2]], params: &LkParams) -> LkResult {
    let win = params.window_px;
    let mut t = Template { ival: vec![0; win * win], ix: vec![0; win * win], iy: vec![0; win * win] };
    let mut out = LkResult::default();
    for &p0 in points {
        let (p1, st, err) = track_point(prev, next, levels, p0, params, &mut t);
        out.points.push(p1);
        out.status.push(st);
        out.error.push(if st { err } else { 0.0 });
    }
    out
}

/// [`track_all`] compiled for AVX2 (integer arithmetic and float lanes are the same; only
/// the vector width changes, never the rounding).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn track_all_avx2(prev: &Pyramid, next: &Pyramid, levels: usize, points: &[[f32; 2]], params: &LkParams) -> LkResult {
    track_all(prev, next, levels, points, params)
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
