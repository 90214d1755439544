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

pub(crate) const W_BITS: i32 = 14;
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

/// Scratch buffers for one point: the template `I` (grey x 32) and its gradients, row by
/// row, a row every `stride` values; in each full group of 8 pixels slot `s` holds pixel
/// [`LANE_ORDER`]`[s]` of the group, the tail of the row is in pixel order.
pub(crate) struct Template {
    pub ival: Vec<i16>,
    pub ix: Vec<i16>,
    pub iy: Vec<i16>,
    /// The window side rounded up to a multiple of 16 (whole AVX2 steps per row).
    pub stride: usize,
}

impl Template {
    fn new(win: usize) -> Template {
        let stride = win.div_ceil(16) * 16;
        let n = win * stride;
        Template { ival: vec![0; n], ix: vec![0; n], iy: vec![0; n], stride }
    }
}

/// Storage order of a group of 8 template pixels: slots `2k`, `2k + 1` hold pixels `k` and
/// `k + 4`, the pair OpenCV's SSE code sums exactly in int32 into float lane `k`.
pub(crate) const LANE_ORDER: [usize; 8] = [0, 4, 1, 5, 2, 6, 3, 7];

/// Sum of 4-lane float accumulators in the order of SSE3's horizontal add.
#[inline(always)]
fn reduce4(l: [f32; 4]) -> f32 {
    (l[0] + l[1]) + (l[2] + l[3])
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

/// The pixels `simd..win` of one template row (rows at offsets `o0`, `o1` of `prev`),
/// stored in pixel order; their gradient products go to the scalar sums `tail`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn template_tail(
    t: &mut Template,
    prev: &Level,
    o0: usize,
    o1: usize,
    row: usize,
    w: [i32; 4],
    simd: usize,
    win: usize,
    tail: &mut [f32; 3],
) {
    let (r0, r1) = (&prev.img[o0..][..win + 1], &prev.img[o1..][..win + 1]);
    let (x0, x1) = (&prev.dx[o0..][..win + 1], &prev.dx[o1..][..win + 1]);
    let (y0, y1) = (&prev.dy[o0..][..win + 1], &prev.dy[o1..][..win + 1]);
    for j in simd..win {
        t.ival[row + j] = descale(interp1(r0, r1, j, w), W_BITS - 5) as i16;
        let (a, b) = (descale(interp1(x0, x1, j, w), W_BITS), descale(interp1(y0, y1, j, w), W_BITS));
        t.ix[row + j] = a as i16;
        t.iy[row + j] = b as i16;
        let (a, b) = (a as f32, b as f32);
        tail[0] += a * a;
        tail[1] += a * b;
        tail[2] += b * b;
    }
}

/// The pixels `simd..win` of one row of the mismatch vector, summed as scalars into `tail`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn mismatch_tail(
    t: &Template,
    next: &Level,
    o0: usize,
    o1: usize,
    row: usize,
    w: [i32; 4],
    simd: usize,
    win: usize,
    tail: &mut [f32; 2],
) {
    let (r0, r1) = (&next.img[o0..][..win + 1], &next.img[o1..][..win + 1]);
    for j in simd..win {
        let diff = descale(interp1(r0, r1, j, w), W_BITS - 5) - t.ival[row + j] as i32;
        tail[0] += (diff * t.ix[row + j] as i32) as f32;
        tail[1] += (diff * t.iy[row + j] as i32) as f32;
    }
}

/// Scalar template kernel: extracts the template at padded offset `base` of `prev` with
/// weights `w` and returns the gradient-product lane sums `[A11, A12, A22]` (lane = pixel
/// mod 4 over the groups of 8, OpenCV's SSE order) and the scalar tail sums.
#[cfg(any(not(target_arch = "x86_64"), test))]
#[allow(clippy::needless_range_loop)] // k is the SSE lane, as in OpenCV's code
pub(crate) fn template_scalar(
    t: &mut Template,
    prev: &Level,
    base: usize,
    w: [i32; 4],
    win: usize,
) -> ([[f32; 4]; 3], [f32; 3]) {
    let stride = prev.stride();
    let simd = win / 8 * 8;
    let mut l = [[0f32; 4]; 3];
    let mut tail = [0f32; 3];
    for y in 0..win {
        let (o0, o1) = (base + y * stride, base + (y + 1) * stride);
        let (r0, r1) = (&prev.img[o0..][..win + 1], &prev.img[o1..][..win + 1]);
        let (x0, x1) = (&prev.dx[o0..][..win + 1], &prev.dx[o1..][..win + 1]);
        let (y0, y1) = (&prev.dy[o0..][..win + 1], &prev.dy[o1..][..win + 1]);
        let row = y * t.stride;
        for x in (0..simd).step_by(8) {
            for half in [0, 4] {
                for k in 0..4 {
                    let p = x + half + k;
                    let a = descale(interp1(x0, x1, p, w), W_BITS);
                    let b = descale(interp1(y0, y1, p, w), W_BITS);
                    let (fa, fb) = (a as f32, b as f32);
                    l[2][k] += fb * fb;
                    l[1][k] += fa * fb;
                    l[0][k] += fa * fa;
                    let slot = row + x + 2 * k + half / 4;
                    t.ival[slot] = descale(interp1(r0, r1, p, w), W_BITS - 5) as i16;
                    t.ix[slot] = a as i16;
                    t.iy[slot] = b as i16;
                }
            }
        }
        template_tail(t, prev, o0, o1, row, w, simd, win, &mut tail);
    }
    (l, tail)
}

/// Scalar mismatch kernel: the lane sums `[b1, b2]` and scalar tail sums of the mismatch
/// between the template and the window of `J` at padded offset `base` with weights `w`.
/// Lane `k` gets, per group of 8, pixels `k` and `k + 4` summed exactly in int32.
#[cfg(any(not(target_arch = "x86_64"), test))]
#[allow(clippy::needless_range_loop)] // k is the SSE lane, as in OpenCV's code
pub(crate) fn mismatch_scalar(
    t: &Template,
    next: &Level,
    base: usize,
    w: [i32; 4],
    win: usize,
) -> ([[f32; 4]; 2], [f32; 2]) {
    let stride = next.stride();
    let simd = win / 8 * 8;
    let mut l = [[0f32; 4]; 2];
    let mut tail = [0f32; 2];
    for y in 0..win {
        let (o0, o1) = (base + y * stride, base + (y + 1) * stride);
        let (r0, r1) = (&next.img[o0..][..win + 1], &next.img[o1..][..win + 1]);
        let row = y * t.stride;
        for x in (0..simd).step_by(8) {
            for k in 0..4 {
                let (mut s1, mut s2) = (0i32, 0i32);
                for slot in [2 * k, 2 * k + 1] {
                    let p = x + LANE_ORDER[slot];
                    let it = descale(interp1(r0, r1, p, w), W_BITS - 5) - t.ival[row + x + slot] as i32;
                    s1 += it * t.ix[row + x + slot] as i32;
                    s2 += it * t.iy[row + x + slot] as i32;
                }
                l[0][k] += s1 as f32;
                l[1][k] += s2 as f32;
            }
        }
        mismatch_tail(t, next, o0, o1, row, w, simd, win, &mut tail);
    }
    (l, tail)
}

/// The kernels a tracking loop is compiled with (the `K` of [`track_all_any`]): SSE2 on
/// x86_64 (the scalar ones elsewhere).
const SSE2: u8 = 0;
/// The AVX2 kernels.
#[cfg(target_arch = "x86_64")]
const AVX2: u8 = 1;
/// The AVX2 kernels with AVX-VNNI's multiply-adds.
#[cfg(target_arch = "x86_64")]
const AVX2_VNNI: u8 = 2;

/// Extracts the template around `(ix, iy) + (a, b)` from level `prev` and returns the
/// gradient matrix `(A11, A12, A22)` in OpenCV's summation order.
#[inline(always)]
fn template<const K: u8>(t: &mut Template, prev: &Level, ix: i32, iy: i32, w: [i32; 4], win: usize) -> (f32, f32, f32) {
    let base = offset(prev, ix, iy);
    #[cfg(target_arch = "x86_64")]
    // SAFETY: `K` above SSE2 only from `track_all_avx2`, which checked the CPU (for AVX2,
    // and AVX-VNNI with AVX2_VNNI); SSE2 is part of the x86_64 baseline; the kernels check
    // the reads and writes against the buffers.
    let (l, tail) = unsafe {
        if K == AVX2_VNNI {
            crate::lk_avx2::template::<true>(t, prev, base, w, win)
        } else if K == AVX2 {
            crate::lk_avx2::template::<false>(t, prev, base, w, win)
        } else {
            crate::lk_sse2::template(t, prev, base, w, win)
        }
    };
    #[cfg(not(target_arch = "x86_64"))]
    let (l, tail) = template_scalar(t, prev, base, w, win);
    (
        (tail[0] + reduce4(l[0])) * FLT_SCALE,
        (tail[1] + reduce4(l[1])) * FLT_SCALE,
        (tail[2] + reduce4(l[2])) * FLT_SCALE,
    )
}

/// Mismatch vector `b` between the template and the window of `J` at integer corner
/// `(ix, iy)` with weights `w`, in OpenCV's summation order.
#[inline(always)]
fn mismatch<const K: u8>(t: &Template, next: &Level, ix: i32, iy: i32, w: [i32; 4], win: usize) -> (f32, f32) {
    let base = offset(next, ix, iy);
    #[cfg(target_arch = "x86_64")]
    // SAFETY: as in `template`.
    let (l, tail) = unsafe {
        if K == AVX2_VNNI {
            crate::lk_avx2::mismatch::<true>(t, next, base, w, win)
        } else if K == AVX2 {
            crate::lk_avx2::mismatch::<false>(t, next, base, w, win)
        } else {
            crate::lk_sse2::mismatch(t, next, base, w, win)
        }
    };
    #[cfg(not(target_arch = "x86_64"))]
    let (l, tail) = mismatch_scalar(t, next, base, w, win);
    // Lanes 0..4 hold OpenCV's (qb0 + qb1) b1 entries in the order [q0, q2 | q0', q2'].
    let b = |l: [f32; 4], tail: f32| (tail + ((l[0] + l[2]) + (l[1] + l[3]))) * FLT_SCALE;
    (b(l[0], tail[0]), b(l[1], tail[1]))
}

/// Mean absolute difference between the template and the window of `J` at `pt` (top-left
/// corner coordinates), or `None` when that window is out of bounds. The sum is of
/// integers below 2^24, exact in any order.
#[inline(always)]
fn window_error<const K: u8>(t: &Template, next: &Level, pt: [f32; 2], win: usize) -> Option<f32> {
    let (ix, iy) = (pt[0].floor() as i32, pt[1].floor() as i32);
    if out_of_bounds(ix, iy, win as i32, next) {
        return None;
    }
    let w = weights(pt[0] - ix as f32, pt[1] - iy as f32);
    let base = offset(next, ix, iy);
    #[cfg(target_arch = "x86_64")]
    if K >= AVX2 {
        // SAFETY: `K` above SSE2 only from `track_all_avx2`, which checked the CPU; the
        // kernel checks its reads against the buffers.
        let err = unsafe { crate::lk_avx2::abs_diff_sum(t, next, base, w, win) };
        return Some(err as f32 / (32 * win * win) as f32);
    }
    let stride = next.stride();
    let simd = win / 8 * 8;
    let mut err = 0i32;
    for y in 0..win {
        let r0 = &next.img[base + y * stride..][..win + 1];
        let r1 = &next.img[base + (y + 1) * stride..][..win + 1];
        for j in 0..win {
            let pixel = if j < simd { j / 8 * 8 + LANE_ORDER[j % 8] } else { j };
            err += (descale(interp1(r0, r1, pixel, w), W_BITS - 5) - t.ival[y * t.stride + j] as i32).abs();
        }
    }
    Some(err as f32 / (32 * win * win) as f32)
}

/// How many rows ahead of the ones they read the SIMD kernels ask the cache for the rows of
/// their window, so that each row is on its way while the rows before it are computed (on
/// the rods pair 4 and 8 rows ahead in the template, 2 and 4 in the mismatch kernel timed
/// the same; without, the first loads of each row took ~40% of the template's time).
pub(crate) const AHEAD: usize = 4;

/// Asks the cache for the lines of the first and the last of `len` values from `p`: all of
/// their lines when the last starts at most 64 bytes after the first (the kernels' rows for
/// windows up to 32 px), the ends of longer rows (a hint: the address need not be inside
/// any buffer). A loop over the lines between kept the template kernel out of line and cost
/// ~5% of the LK time.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn prefetch<T>(p: *const T, len: usize) {
    use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
    // Where the last value starts (an aligned value lies within one line).
    let (p, last) = (p as *const i8, (len - 1) * std::mem::size_of::<T>());
    // SAFETY: prefetching never faults, whatever the address.
    unsafe {
        _mm_prefetch::<_MM_HINT_T0>(p);
        _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(last));
    }
}

/// Asks the cache for the first [`AHEAD`] rows of the windows a point at `p0` (level-0
/// pixels) will read on the pyramid levels `levels`: its template in `prev` (image and
/// derivatives) and, where small motions keep it, its window in `next`; the kernels ask for
/// the later rows themselves as they go. The levels are megabytes and the points far apart,
/// so these rows are otherwise fetched from memory while the tracker waits.
#[inline(always)]
fn prefetch_windows(prev: &Pyramid, next: &Pyramid, levels: std::ops::RangeInclusive<usize>, p0: [f32; 2]) {
    let win = prev.window;
    let half = (win as f32 - 1.0) * 0.5;
    for level in levels {
        let (prev, next) = (&prev.levels[level], &next.levels[level]);
        let scale = (1.0 / (1u32 << level) as f64) as f32;
        let (ix, iy) = ((p0[0] * scale - half).floor() as i32, (p0[1] * scale - half).floor() as i32);
        if out_of_bounds(ix, iy, win as i32, prev) {
            continue;
        }
        #[cfg(target_arch = "x86_64")]
        {
            let (base, stride) = (offset(prev, ix, iy), prev.stride());
            for y in 0..AHEAD {
                let o = base + y * stride;
                prefetch(prev.img.as_ptr().wrapping_add(o), win + 1);
                prefetch(next.img.as_ptr().wrapping_add(o), win + 1);
                prefetch(prev.dx.as_ptr().wrapping_add(o), win + 1);
                prefetch(prev.dy.as_ptr().wrapping_add(o), win + 1);
            }
        }
    }
}

/// Tracks one point through every level, coarse to fine; OpenCV's LKTrackerInvoker.
#[inline(always)]
fn track_point<const K: u8>(
    prev: &Pyramid,
    next: &Pyramid,
    max_level: usize,
    p0: [f32; 2],
    params: &LkParams,
    t: &mut Template,
    with_error: bool,
) -> ([f32; 2], bool, f32) {
    let win = prev.window;
    let iwin = win as i32;
    let half = (win as f32 - 1.0) * 0.5;
    let iterations = params.iterations.min(100);
    let eps2 = params.eps.clamp(0.0, 10.0).powi(2);
    let min_eig = params.min_eig as f32;
    let mut next_pt = [0f32; 2];
    let mut status = true;
    let mut error = 0f32;
    // The full-resolution windows, read last, after the coarser levels.
    prefetch_windows(prev, next, 0..=0, p0);
    for level in (0..=max_level).rev() {
        let (pl, nl) = (&prev.levels[level], &next.levels[level]);
        let scale = (1.0 / (1u32 << level) as f64) as f32;
        let prev_pt = [p0[0] * scale - half, p0[1] * scale - half];
        let mut pt =
            if level == max_level { [p0[0] * scale, p0[1] * scale] } else { [next_pt[0] * 2.0, next_pt[1] * 2.0] };
        next_pt = pt;
        let (ipx, ipy) = (prev_pt[0].floor() as i32, prev_pt[1].floor() as i32);
        if out_of_bounds(ipx, ipy, iwin, pl) {
            if level == 0 {
                return (next_pt, false, 0.0);
            }
            continue;
        }
        let w = weights(prev_pt[0] - ipx as f32, prev_pt[1] - ipy as f32);
        let (a11, a12, a22) = template::<K>(t, pl, ipx, ipy, w, win);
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
            let (b1, b2) = mismatch::<K>(t, nl, ix, iy, w, win);
            let delta = [(a12 * b2 - a22 * b1) * inv_det, (a12 * b1 - a11 * b2) * inv_det];
            pt = [pt[0] + delta[0], pt[1] + delta[1]];
            next_pt = [pt[0] + half, pt[1] + half];
            if (delta[0] as f64).powi(2) + (delta[1] as f64).powi(2) <= eps2 {
                break;
            }
            if j > 0
                && (((delta[0] + prev_delta[0]).abs() as f64) < 0.01)
                && (((delta[1] + prev_delta[1]).abs() as f64) < 0.01)
            {
                next_pt = [next_pt[0] - delta[0] * 0.5, next_pt[1] - delta[1] * 0.5];
                break;
            }
            prev_delta = delta;
        }
        if level == 0 && status && with_error {
            match window_error::<K>(t, nl, [next_pt[0] - half, next_pt[1] - half], win) {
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
pub fn lk_pyramids(
    prev: &Pyramid,
    next: &Pyramid,
    points: &[[f32; 2]],
    params: &LkParams,
) -> Result<LkResult, TrackingError> {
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
    Ok(track_all(prev, next, levels, points, params, true, false).0)
}

/// [`track_point`] for every point; `with_error`: compute the error (and the status test
/// it carries), which [`crate::track_sparse`] does not use; `back`: also track each found
/// point back from `next` to `prev` right after it (the positions returned second, else
/// none), as a second call from the found points would, while the windows both directions
/// read in the same frames are still in the cache.
pub(crate) fn track_all(
    prev: &Pyramid,
    next: &Pyramid,
    levels: usize,
    points: &[[f32; 2]],
    params: &LkParams,
    with_error: bool,
    back: bool,
) -> (LkResult, Vec<[f32; 2]>) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above, and AVX-VNNI where asked for.
        return unsafe {
            if std::arch::is_x86_feature_detected!("avxvnni") {
                track_all_avx2::<AVX2_VNNI>(prev, next, levels, points, params, with_error, back)
            } else {
                track_all_avx2::<AVX2>(prev, next, levels, points, params, with_error, back)
            }
        };
    }
    track_all_any::<SSE2>(prev, next, levels, points, params, with_error, back)
}

/// [`track_all_any`] compiled with AVX2 enabled, with the AVX2 kernels (16 pixels a step;
/// the operations and roundings are the same); `K`: [`AVX2`] or [`AVX2_VNNI`] (the CPU must
/// have AVX-VNNI).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn track_all_avx2<const K: u8>(
    prev: &Pyramid,
    next: &Pyramid,
    levels: usize,
    points: &[[f32; 2]],
    params: &LkParams,
    with_error: bool,
    back: bool,
) -> (LkResult, Vec<[f32; 2]>) {
    track_all_any::<K>(prev, next, levels, points, params, with_error, back)
}

#[inline(always)]
fn track_all_any<const K: u8>(
    prev: &Pyramid,
    next: &Pyramid,
    levels: usize,
    points: &[[f32; 2]],
    params: &LkParams,
    with_error: bool,
    back: bool,
) -> (LkResult, Vec<[f32; 2]>) {
    let mut t = Template::new(params.window_px);
    let n = points.len();
    let mut out = LkResult { points: vec![[0.0; 2]; n], status: vec![false; n], error: vec![0.0; n] };
    let mut returned = vec![[0.0; 2]; if back { n } else { 0 }];
    // Points are independent: visiting them in raster order of bands of rows lets windows
    // that overlap share the cache (the results go back to the input order).
    let band = params.window_px.max(1) as f32;
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_unstable_by_key(|&i| {
        let p = points[i as usize];
        (((p[1] / band).max(0.0) as u32), p[0].max(0.0) as u32)
    });
    for (k, i) in order.iter().map(|&i| i as usize).enumerate() {
        // The coarse windows of the next point, read first, while this one is tracked.
        if let Some(&j) = order.get(k + 1) {
            prefetch_windows(prev, next, 1..=levels, points[j as usize]);
            if back {
                prefetch_windows(next, prev, 1..=levels, points[j as usize]);
            }
        }
        // Forward, then (with `back`) from where it was found back: one call site, so that the
        // kernels are inlined once.
        let mut from = points[i];
        for (d, (a, b)) in [(prev, next), (next, prev)].into_iter().take(1 + back as usize).enumerate() {
            let (found, st, err) = track_point::<K>(a, b, levels, from, params, &mut t, with_error && d == 0);
            if d == 0 {
                out.points[i] = found;
                out.status[i] = st;
                out.error[i] = if st { err } else { 0.0 };
            } else {
                returned[i] = found;
            }
            from = found;
        }
    }
    (out, returned)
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

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;

    /// The SSE2 and AVX2 (with and without AVX-VNNI) kernels give bit for bit what the
    /// scalar ones give, on a textured level with odd window sizes, fractional weights,
    /// both tails and zero to two 16-pixel steps before the last.
    #[test]
    fn sse2_kernels_equal_the_scalar_ones() {
        let (w, h) = (97, 83);
        let data: Vec<u8> = (0..w * h).map(|i| ((i * 7919 + (i / w) * 104_729) % 251) as u8).collect();
        let pyr = Pyramid::new(GrayImage::new(&data, w, h).unwrap(), 21, 0, true);
        let level = &pyr.levels[0];
        for (win, ix, iy, a, b) in [
            (21, 10, 12, 0.3f32, 0.71f32),
            (16, -5, 40, 0.0, 0.5),
            (13, 60, -3, 0.99, 0.01),
            (30, 20, 20, 0.6, 0.2),
            (35, 5, 8, 0.45, 0.8),
            (41, 20, 20, 0.1, 0.3),
        ] {
            let wts = weights(a, b);
            let base = offset(level, ix, iy);
            let (mut t1, mut t2) = (Template::new(win), Template::new(win));
            let s = template_scalar(&mut t1, level, base, wts, win);
            // SAFETY: SSE2 is in the x86_64 baseline; the window lies inside the padded level.
            let v = unsafe { crate::lk_sse2::template(&mut t2, level, base, wts, win) };
            assert_eq!((s, &t1.ival, &t1.ix, &t1.iy), (v, &t2.ival, &t2.ix, &t2.iy));
            let avx2 = std::arch::is_x86_feature_detected!("avx2");
            let vnni = avx2 && std::arch::is_x86_feature_detected!("avxvnni");
            // The AVX2 kernels without and (where the CPU has it) with AVX-VNNI.
            let variants: &[bool] = match (avx2, vnni) {
                (false, _) => &[],
                (true, false) => &[false],
                (true, true) => &[false, true],
            };
            for &with_vnni in variants {
                let mut t3 = Template::new(win);
                // SAFETY: AVX2 checked just above, AVX-VNNI where used.
                let v = unsafe {
                    if with_vnni {
                        crate::lk_avx2::template::<true>(&mut t3, level, base, wts, win)
                    } else {
                        crate::lk_avx2::template::<false>(&mut t3, level, base, wts, win)
                    }
                };
                // The same template inside the window (the AVX2 rows also hold the pixels up to
                // the padded stride).
                let inside = |t: &Template, p: &[i16]| -> Vec<i16> {
                    (0..win * win).map(|i| p[i / win * t.stride + i % win]).collect()
                };
                assert_eq!(s, v);
                for (a, b) in [(&t1.ival, &t3.ival), (&t1.ix, &t3.ix), (&t1.iy, &t3.iy)] {
                    assert_eq!(inside(&t1, a), inside(&t3, b));
                }
            }
            let shifted = offset(level, ix + 1, iy + 2);
            let s = mismatch_scalar(&t1, level, shifted, wts, win);
            // SAFETY: as above.
            let v = unsafe { crate::lk_sse2::mismatch(&t1, level, shifted, wts, win) };
            assert_eq!(s, v);
            if avx2 {
                // SAFETY: AVX2 checked above.
                assert_eq!(s, unsafe { crate::lk_avx2::mismatch::<false>(&t1, level, shifted, wts, win) });
            }
            if vnni {
                // SAFETY: AVX2 and AVX-VNNI checked above.
                assert_eq!(s, unsafe { crate::lk_avx2::mismatch::<true>(&t1, level, shifted, wts, win) });
            }
            assert!(s.0.iter().flatten().any(|&x| x != 0.0));
        }
    }
}
