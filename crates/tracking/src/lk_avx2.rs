//! AVX2 kernels of [`crate::lk`]: the template extraction, the mismatch vector and the
//! window error of OpenCV's LKTrackerInvoker (lkpyramid.cpp), 16 template pixels per step:
//! two groups of 8, each with the integer arithmetic of the SSE2 kernels in `lk_sse2.rs`,
//! the float sums in the same order (lane `k` of a group: pixels `k` and `k + 4`, groups in
//! turn; the tail pixels one after the other). Template rows are padded to
//! [`Template::stride`], a multiple of 16, so a row is whole steps; the pixels past the
//! window in the last step are computed and left out of every sum. The bilinear sums take
//! the 16 i16 values at x and at x + 1 as they are loaded: as i32 pairs, the first holds the
//! neighbour pairs `(p[x], p[x + 1])` of the even pixels, the second those of the odd ones,
//! so the even and the odd pixels come out of `_mm256_madd_epi16` without unpacking.

use std::arch::x86_64::*;

use crate::lk::{prefetch, Template, AHEAD, W_BITS};
use crate::pyramid::Level;

/// How the steps of 16 pixels cover a window row of `win` pixels.
#[derive(Clone, Copy)]
struct Shape {
    /// Steps whose two groups are both full (OpenCV's SIMD groups, `win / 8` of them).
    pairs: usize,
    /// Whether a last step follows (a full group without a partner, or the tail).
    last: bool,
    /// The last step's low group is full.
    low_full: bool,
    /// Pixels in the tail group (`win % 8`): the high half of the last step when
    /// `low_full`, else its low half.
    tail: usize,
}

impl Shape {
    fn new(win: usize) -> Shape {
        let simd = win / 8 * 8;
        let low_full = simd % 16 == 8;
        Shape { pairs: simd / 16, last: low_full || simd < win, low_full, tail: win - simd }
    }
}

/// Byte shuffle of the even and odd pixels packed to i16 (each 128-bit half: pixels 0 2 4 6
/// 1 3 5 7 of its group of 8) putting each half in [`crate::lk::LANE_ORDER`] (0 4 1 5 2 6 3
/// 7); `low_only`: only the low half, the high half in pixel order.
#[target_feature(enable = "avx2")]
#[inline]
fn lane_order(low_only: bool) -> __m256i {
    let lane = [0, 1, 4, 5, 8, 9, 12, 13, 2, 3, 6, 7, 10, 11, 14, 15];
    let pixel = PIXEL_ORDER;
    let high = if low_only { pixel } else { lane };
    let b: [i8; 32] = std::array::from_fn(|i| if i < 16 { lane[i] } else { high[i - 16] });
    // SAFETY: an unaligned load of 32 bytes from a local array.
    unsafe { _mm256_loadu_si256(b.as_ptr() as *const __m256i) }
}

/// The bytes of a 128-bit half of packed even and odd pixels in pixel order.
const PIXEL_ORDER: [i8; 16] = [0, 1, 8, 9, 2, 3, 10, 11, 4, 5, 12, 13, 6, 7, 14, 15];

/// The shuffle of the last step: its low group in lane order when full, else pixel order.
#[target_feature(enable = "avx2")]
#[inline]
fn last_order(s: Shape) -> __m256i {
    if s.low_full {
        lane_order(true)
    } else {
        let b: [i8; 32] = std::array::from_fn(|i| PIXEL_ORDER[i % 16]);
        // SAFETY: an unaligned load of 32 bytes from a local array.
        unsafe { _mm256_loadu_si256(b.as_ptr() as *const __m256i) }
    }
}

/// Weight pairs `(w00, w01)` and `(w10, w11)` for `_mm256_madd_epi16` on neighbour pairs.
#[target_feature(enable = "avx2")]
#[inline]
fn weight_pairs(w: [i32; 4]) -> (__m256i, __m256i) {
    let pair = |a: i32, b: i32| _mm256_set1_epi32((b << 16) | (a & 0xffff));
    (pair(w[0], w[1]), pair(w[2], w[3]))
}

/// `acc + a[2i] * b[2i] + a[2i + 1] * b[2i + 1]` in each i32 lane (wrapping, as int32
/// sums are): `_mm256_madd_epi16` then an add, or with `VNNI` the one instruction of
/// AVX-VNNI that computes the same (vpdpwssd, the CPU checked by the caller).
#[target_feature(enable = "avx2")]
#[inline]
fn dot_add<const VNNI: bool>(acc: __m256i, a: __m256i, b: __m256i) -> __m256i {
    if VNNI {
        let mut acc = acc;
        // SAFETY: a register-only instruction; `VNNI` only where the CPU has AVX-VNNI.
        unsafe {
            std::arch::asm!(
                "{{vex}} vpdpwssd {acc}, {a}, {b}",
                acc = inout(ymm_reg) acc,
                a = in(ymm_reg) a,
                b = in(ymm_reg) b,
                options(pure, nomem, nostack),
            )
        };
        acc
    } else {
        _mm256_add_epi32(acc, _mm256_madd_epi16(a, b))
    }
}

/// Bilinear interpolation of 16 pixels from the i16 values of row 0 at x and x + 1 (`r0`)
/// and of row 1 (`r1`), descaled by `n` bits: the even pixels `[0 2 4 6 | 8 10 12 14]` and
/// the odd ones `[1 3 5 7 | 9 11 13 15]` as i32. The rounding term is added first (integer
/// sums: the same result in any order).
#[target_feature(enable = "avx2")]
#[inline]
fn interp<const VNNI: bool>(
    r0: (__m256i, __m256i),
    r1: (__m256i, __m256i),
    q: (__m256i, __m256i),
    n: i32,
) -> (__m256i, __m256i) {
    let d = _mm256_set1_epi32(1 << (n - 1));
    let c = _mm_cvtsi32_si128(n);
    let lo = dot_add::<VNNI>(dot_add::<VNNI>(d, r0.0, q.0), r1.0, q.1);
    let hi = dot_add::<VNNI>(dot_add::<VNNI>(d, r0.1, q.0), r1.1, q.1);
    (_mm256_sra_epi32(lo, c), _mm256_sra_epi32(hi, c))
}

/// The 16 u8 pixels at `p` and at `p + 1`, widened to i16, for [`interp`].
///
/// # Safety
/// `p .. p + 17` must be readable.
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn pairs_u8(p: *const u8) -> (__m256i, __m256i) {
    // SAFETY: the caller's guarantee.
    unsafe { (load_u8(p), load_u8(p.add(1))) }
}

/// 16 u8 pixels at `p`, widened to i16.
///
/// # Safety
/// `p .. p + 16` must be readable.
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn load_u8(p: *const u8) -> __m256i {
    // SAFETY: the caller's guarantee.
    unsafe { _mm256_cvtepu8_epi16(_mm_loadu_si128(p as *const __m128i)) }
}

/// 16 i16 at `p`.
///
/// # Safety
/// `p .. p + 16` must be readable.
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn load_i16(p: *const i16) -> __m256i {
    // SAFETY: the caller's guarantee.
    unsafe { _mm256_loadu_si256(p as *const __m256i) }
}

/// The interpolated grey values (x 32) of the 16 pixels of rows `r0`, `r1` at a step,
/// packed to i16 and shuffled by `order`, minus the template's `ti`: OpenCV's `It`.
///
/// # Safety
/// 17 bytes of both rows and 16 values of `ti` must be readable.
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn diff16<const VNNI: bool>(
    r0: *const u8,
    r1: *const u8,
    ti: *const i16,
    q: (__m256i, __m256i),
    order: __m256i,
) -> __m256i {
    // SAFETY: the caller's guarantee.
    unsafe { diff16_pairs::<VNNI>(pairs_u8(r0), pairs_u8(r1), ti, q, order) }
}

/// [`diff16`] on rows already loaded by [`pairs_u8`].
///
/// # Safety
/// 16 values of `ti` must be readable.
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn diff16_pairs<const VNNI: bool>(
    r0: (__m256i, __m256i),
    r1: (__m256i, __m256i),
    ti: *const i16,
    q: (__m256i, __m256i),
    order: __m256i,
) -> __m256i {
    let (even, odd) = interp::<VNNI>(r0, r1, q, W_BITS - 5);
    // SAFETY: the caller's guarantee.
    _mm256_subs_epi16(_mm256_shuffle_epi8(_mm256_packs_epi32(even, odd), order), unsafe { load_i16(ti) })
}

/// The low or high 128-bit half of `v` as 8 i32 (sign-extended i16).
#[target_feature(enable = "avx2")]
#[inline]
fn half_i32(v: __m256i, high: bool) -> __m256i {
    _mm256_cvtepi16_epi32(if high { _mm256_extracti128_si256::<1>(v) } else { _mm256_castsi256_si128(v) })
}

/// Three of OpenCV's scalar tail sums at once: lanes 0, 1 and 2 of `t` plus the first `N`
/// (< 8) triples `(a[j], b[j], c[j])`, one triple after the other (lane 3 adds zeros).
#[target_feature(enable = "avx2")]
#[inline]
fn add_triples_in_order<const N: usize>(mut t: __m128, a: __m256, b: __m256, c: __m256) -> __m128 {
    let z = _mm256_setzero_ps();
    let (ab_lo, ab_hi) = (_mm256_unpacklo_ps(a, b), _mm256_unpackhi_ps(a, b));
    let (c_lo, c_hi) = (_mm256_unpacklo_ps(c, z), _mm256_unpackhi_ps(c, z));
    // Triple j in the low half of `triples[j]`, triple j + 4 in its high half.
    let triples = [
        _mm256_shuffle_ps::<0x44>(ab_lo, c_lo),
        _mm256_shuffle_ps::<0xEE>(ab_lo, c_lo),
        _mm256_shuffle_ps::<0x44>(ab_hi, c_hi),
        _mm256_shuffle_ps::<0xEE>(ab_hi, c_hi),
    ];
    for (j, &v) in triples.iter().cycle().take(N).enumerate() {
        t = _mm_add_ps(t, if j < 4 { _mm256_castps256_ps128(v) } else { _mm256_extractf128_ps::<1>(v) });
    }
    t
}

/// Two of OpenCV's scalar tail sums at once: lanes 0 and 1 of `t` plus the first `N`
/// (< 8) pairs `(a[j], b[j])`, one pair after the other (lanes 2 and 3 are not used).
#[target_feature(enable = "avx2")]
#[inline]
fn add_pairs_in_order<const N: usize>(mut t: __m128, a: __m256, b: __m256) -> __m128 {
    let (lo, hi) = (_mm256_unpacklo_ps(a, b), _mm256_unpackhi_ps(a, b));
    // The pairs 0 1, 2 3, 4 5 and 6 7, two per vector.
    let quads = [
        _mm256_castps256_ps128(lo),
        _mm256_castps256_ps128(hi),
        _mm256_extractf128_ps::<1>(lo),
        _mm256_extractf128_ps::<1>(hi),
    ];
    for j in 0..N {
        let v = quads[j / 2];
        t = _mm_add_ps(t, if j % 2 == 0 { v } else { _mm_movehl_ps(v, v) });
    }
    t
}

/// Calls `$f::<LOW_FULL, TAIL, $v>($args)` with the const parameters of the [`Shape`] `$s`,
/// so that the kernels' row loops carry no test of the window's shape.
macro_rules! by_shape {
    ($s:expr, $v:ident, $f:ident($($a:expr),*)) => {
        match ($s.low_full, $s.tail) {
            (false, 0) => $f::<false, 0, $v>($($a),*),
            (false, 1) => $f::<false, 1, $v>($($a),*),
            (false, 2) => $f::<false, 2, $v>($($a),*),
            (false, 3) => $f::<false, 3, $v>($($a),*),
            (false, 4) => $f::<false, 4, $v>($($a),*),
            (false, 5) => $f::<false, 5, $v>($($a),*),
            (false, 6) => $f::<false, 6, $v>($($a),*),
            (false, _) => $f::<false, 7, $v>($($a),*),
            (true, 0) => $f::<true, 0, $v>($($a),*),
            (true, 1) => $f::<true, 1, $v>($($a),*),
            (true, 2) => $f::<true, 2, $v>($($a),*),
            (true, 3) => $f::<true, 3, $v>($($a),*),
            (true, 4) => $f::<true, 4, $v>($($a),*),
            (true, 5) => $f::<true, 5, $v>($($a),*),
            (true, 6) => $f::<true, 6, $v>($($a),*),
            (true, _) => $f::<true, 7, $v>($($a),*),
        }
    };
}

#[target_feature(enable = "avx2")]
#[inline]
fn lanes(v: __m128) -> [f32; 4] {
    let mut l = [0f32; 4];
    // SAFETY: an unaligned store of 4 floats into a local array.
    unsafe { _mm_storeu_ps(l.as_mut_ptr(), v) };
    l
}

/// AVX2 version of `lk::template` (same arguments, same results as the scalar kernel);
/// `VNNI`: with AVX-VNNI's multiply-adds.
///
/// # Safety
/// Reads rows `0..=win` and columns `0..=t.stride` from `base` of the level's buffers and
/// writes `win` template rows; both are checked against the buffers' lengths. `VNNI` only
/// where the CPU has AVX-VNNI.
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) unsafe fn template<const VNNI: bool>(
    t: &mut Template,
    prev: &Level,
    base: usize,
    w: [i32; 4],
    win: usize,
) -> ([[f32; 4]; 3], [f32; 3]) {
    let (stride, ts) = (prev.stride(), t.stride);
    let end = base + win * stride + ts + 1;
    assert!(end <= prev.img.len() && end <= prev.dx.len() && end <= prev.dy.len());
    assert!(t.ival.len() >= win * ts && t.ix.len() >= win * ts && t.iy.len() >= win * ts);
    let s = Shape::new(win);
    // SAFETY: the reads and writes checked above.
    unsafe { by_shape!(s, VNNI, template_shape(t, prev, base, w, win)) }
}

/// [`template`] for a window of [`Shape`] `LOW_FULL`, `TAIL`.
///
/// # Safety
/// As [`template`], whose checks cover the reads and writes.
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn template_shape<const LOW_FULL: bool, const TAIL: usize, const VNNI: bool>(
    t: &mut Template,
    prev: &Level,
    base: usize,
    w: [i32; 4],
    win: usize,
) -> ([[f32; 4]; 3], [f32; 3]) {
    let (stride, ts) = (prev.stride(), t.stride);
    let s = Shape { low_full: LOW_FULL, tail: TAIL, last: LOW_FULL || TAIL > 0, ..Shape::new(win) };
    let q = weight_pairs(w);
    let (full, last) = (lane_order(false), last_order(s));
    // The lane sums of A11 and A12 (low and high half), of A22.
    let (mut l01, mut l2) = (_mm256_setzero_ps(), _mm_setzero_ps());
    // The sums plus the low or (`high`) the high 128-bit halves of the products `p`: lane by
    // lane the additions of three 128-bit accumulators.
    let add_half = |(l01, l2): (__m256, __m128), p: &[__m256; 3], high: bool| {
        if high {
            (
                _mm256_add_ps(l01, _mm256_permute2f128_ps::<0x31>(p[0], p[1])),
                _mm_add_ps(l2, _mm256_extractf128_ps::<1>(p[2])),
            )
        } else {
            (
                _mm256_add_ps(l01, _mm256_permute2f128_ps::<0x20>(p[0], p[1])),
                _mm_add_ps(l2, _mm256_castps256_ps128(p[2])),
            )
        }
    };
    // The three tail sums in lanes 0, 1 and 2.
    let mut tail = _mm_setzero_ps();
    // Row pointers, moved on a row at a time (at most one past the end after the last).
    // SAFETY: inside the ranges asserted by `template`.
    let (mut r0, mut x0, mut y0) =
        unsafe { (prev.img.as_ptr().add(base), prev.dx.as_ptr().add(base), prev.dy.as_ptr().add(base)) };
    let (mut ti, mut tx, mut ty) = (t.ival.as_mut_ptr(), t.ix.as_mut_ptr(), t.iy.as_mut_ptr());
    for _ in 0..win {
        // The row AHEAD rows down (one of the last ones or past the window at the end).
        let ahead = AHEAD * stride;
        prefetch(r0.wrapping_add(ahead), ts + 1);
        prefetch(x0.wrapping_add(ahead), ts + 1);
        prefetch(y0.wrapping_add(ahead), ts + 1);
        // SAFETY: every pointer below stays inside the ranges asserted above.
        unsafe {
            let (r1, x1, y1) = (r0.add(stride), x0.add(stride), y0.add(stride));
            // One step at x: stores the template, returns the gradient products
            // [Ix², IxIy, Iy²] of pixels [0..4 | 8..12] and [4..8 | 12..16].
            let step = |x: usize, order: __m256i| {
                let pack = |even, odd| _mm256_shuffle_epi8(_mm256_packs_epi32(even, odd), order);
                let (ie, io) = interp::<VNNI>(pairs_u8(r0.add(x)), pairs_u8(r1.add(x)), q, W_BITS - 5);
                let i16s = |a: *const i16, b: *const i16| {
                    let pairs = |p: *const i16| (load_i16(p.add(x)), load_i16(p.add(x + 1)));
                    interp::<VNNI>(pairs(a), pairs(b), q, W_BITS)
                };
                let ((xe, xo), (ye, yo)) = (i16s(x0, x1), i16s(y0, y1));
                _mm256_storeu_si256(ti.add(x) as *mut __m256i, pack(ie, io));
                _mm256_storeu_si256(tx.add(x) as *mut __m256i, pack(xe, xo));
                _mm256_storeu_si256(ty.add(x) as *mut __m256i, pack(ye, yo));
                // Pixels [0..4 | 8..12] and [4..8 | 12..16] of the even and the odd ones.
                let (xl, xh) = (_mm256_unpacklo_epi32(xe, xo), _mm256_unpackhi_epi32(xe, xo));
                let (yl, yh) = (_mm256_unpacklo_epi32(ye, yo), _mm256_unpackhi_epi32(ye, yo));
                let products = |a: __m256i, b: __m256i| {
                    let (a, b) = (_mm256_cvtepi32_ps(a), _mm256_cvtepi32_ps(b));
                    [_mm256_mul_ps(a, a), _mm256_mul_ps(a, b), _mm256_mul_ps(b, b)]
                };
                (products(xl, yl), products(xh, yh))
            };
            let mut x = 0;
            for _ in 0..s.pairs {
                let (pl, ph) = step(x, full);
                // Group 0: pixels 0..4 then 4..8; then group 1.
                let g0 = add_half(add_half((l01, l2), &pl, false), &ph, false);
                (l01, l2) = add_half(add_half(g0, &pl, true), &ph, true);
                x += 16;
            }
            if s.last {
                let (pl, ph) = step(x, last);
                if s.low_full {
                    (l01, l2) = add_half(add_half((l01, l2), &pl, false), &ph, false);
                }
                if s.tail > 0 {
                    // The tail group's pixels 0..4 and 4..8, in pixel order.
                    let v: [__m256; 3] = std::array::from_fn(|k| {
                        if s.low_full {
                            _mm256_permute2f128_ps::<0x31>(pl[k], ph[k])
                        } else {
                            _mm256_permute2f128_ps::<0x20>(pl[k], ph[k])
                        }
                    });
                    tail = add_triples_in_order::<TAIL>(tail, v[0], v[1], v[2]);
                }
            }
            (r0, x0, y0) = (r1, x1, y1);
            (ti, tx, ty) = (ti.add(ts), tx.add(ts), ty.add(ts));
        }
    }
    let tail = lanes(tail);
    let (l0, l1) = (_mm256_castps256_ps128(l01), _mm256_extractf128_ps::<1>(l01));
    ([lanes(l0), lanes(l1), lanes(l2)], [tail[0], tail[1], tail[2]])
}

/// AVX2 version of `lk::mismatch` (same arguments, same results as the scalar kernel);
/// `VNNI` as for [`template`].
///
/// # Safety
/// Reads rows `0..=win` and columns `0..=t.stride` from `base` of the level's image,
/// checked against its length. `VNNI` only where the CPU has AVX-VNNI.
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) unsafe fn mismatch<const VNNI: bool>(
    t: &Template,
    next: &Level,
    base: usize,
    w: [i32; 4],
    win: usize,
) -> ([[f32; 4]; 2], [f32; 2]) {
    let (stride, ts) = (next.stride(), t.stride);
    assert!(base + win * stride + ts < next.img.len());
    assert!(t.ival.len() >= win * ts && t.ix.len() >= win * ts && t.iy.len() >= win * ts);
    let s = Shape::new(win);
    // SAFETY: the reads checked above.
    unsafe { by_shape!(s, VNNI, mismatch_shape(t, next, base, w, win)) }
}

/// `rows(first, middle)` with constants for windows of `pairs` steps of two full groups:
/// whether a row has its first step and steps between the first and the last, so that each
/// of the three versions of the row loop has no test of them per row.
#[inline(always)]
fn by_pairs(pairs: usize, mut rows: impl FnMut(bool, bool)) {
    match pairs {
        0 => rows(false, false),
        1 => rows(true, false),
        _ => rows(true, true),
    }
}

/// [`mismatch`] for a window of [`Shape`] `LOW_FULL`, `TAIL`.
///
/// # Safety
/// As [`mismatch`], whose checks cover the reads and writes.
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn mismatch_shape<const LOW_FULL: bool, const TAIL: usize, const VNNI: bool>(
    t: &Template,
    next: &Level,
    base: usize,
    w: [i32; 4],
    win: usize,
) -> ([[f32; 4]; 2], [f32; 2]) {
    let (stride, ts) = (next.stride(), t.stride);
    let s = Shape { low_full: LOW_FULL, tail: TAIL, last: LOW_FULL || TAIL > 0, ..Shape::new(win) };
    let q = weight_pairs(w);
    let (full, last) = (lane_order(false), last_order(s));
    // The lane sums of b1 in the low half, of b2 in the high half.
    let mut l = _mm256_setzero_ps();
    // `l` plus the low 128-bit halves of the pair sums `v1` (of b1) and `v2` (of b2), then
    // with `both` their high halves: lane by lane the additions of two 128-bit accumulators.
    let add_groups = |l: __m256, v1: __m256, v2: __m256, both: bool| {
        let l = _mm256_add_ps(l, _mm256_permute2f128_ps::<0x20>(v1, v2));
        if both {
            _mm256_add_ps(l, _mm256_permute2f128_ps::<0x31>(v1, v2))
        } else {
            l
        }
    };
    // The two tail sums in lanes 0 and 1.
    let mut tail = _mm_setzero_ps();
    // Row pointers, moved on a row at a time (at most one past the end after the last).
    // SAFETY: inside the ranges asserted by `mismatch`.
    let mut r0 = unsafe { next.img.as_ptr().add(base) };
    let (mut ti, mut tx, mut ty) = (t.ival.as_ptr(), t.ix.as_ptr(), t.iy.as_ptr());
    // The upper source rows of the first and the last step (as `pairs_u8` loads them): the
    // lower ones of the row before.
    let xl = s.pairs * 16;
    let zeros = (_mm256_setzero_si256(), _mm256_setzero_si256());
    // SAFETY: row 0 of the window, inside the ranges asserted by `mismatch`.
    let (mut upper_first, mut upper) =
        unsafe { (if s.pairs > 0 { pairs_u8(r0) } else { zeros }, if s.last { pairs_u8(r0.add(xl)) } else { zeros }) };
    // The rows, with the first step (`first`, when a pair of groups is full) and the steps
    // between the first and the last (`middle`) or without.
    by_pairs(
        s.pairs,
        #[inline(always)]
        |first: bool, middle: bool| {
            for _ in 0..win {
                // The row AHEAD rows down, as in `template_shape`.
                prefetch(r0.wrapping_add(AHEAD * stride), ts + 1);
                // SAFETY: every pointer below stays inside the ranges asserted above.
                unsafe {
                    let r1 = r0.add(stride);
                    // Lane k: It_k * Ix_k + It_{k+4} * Ix_{k+4}, exact in int32.
                    let pair = |it, g| _mm256_cvtepi32_ps(_mm256_madd_epi16(it, g));
                    let mut pair_sums = |it, x: usize| {
                        l = add_groups(l, pair(it, load_i16(tx.add(x))), pair(it, load_i16(ty.add(x))), true);
                    };
                    if first {
                        let lower = pairs_u8(r1);
                        pair_sums(diff16_pairs::<VNNI>(upper_first, lower, ti, q, full), 0);
                        upper_first = lower;
                    }
                    for x in (16..if middle { xl } else { 16 }).step_by(16) {
                        pair_sums(diff16::<VNNI>(r0.add(x), r1.add(x), ti.add(x), q, full), x);
                    }
                    if s.last {
                        let lower = pairs_u8(r1.add(xl));
                        let it = diff16_pairs::<VNNI>(upper, lower, ti.add(xl), q, last);
                        upper = lower;
                        let (gx, gy) = (load_i16(tx.add(xl)), load_i16(ty.add(xl)));
                        if s.low_full {
                            l = add_groups(l, pair(it, gx), pair(it, gy), false);
                        }
                        if s.tail > 0 {
                            let it = half_i32(it, s.low_full);
                            let product = |g| _mm256_cvtepi32_ps(_mm256_mullo_epi32(it, half_i32(g, s.low_full)));
                            tail = add_pairs_in_order::<TAIL>(tail, product(gx), product(gy));
                        }
                    }
                    (r0, ti, tx, ty) = (r1, ti.add(ts), tx.add(ts), ty.add(ts));
                }
            }
        },
    );
    let tail = lanes(tail);
    ([lanes(_mm256_castps256_ps128(l)), lanes(_mm256_extractf128_ps::<1>(l))], [tail[0], tail[1]])
}

/// Sum of `|J - I|` (grey x 32) over the window at `base` of `next` with weights `w`, as
/// integers (exact in any order): `lk::window_error`'s numerator.
///
/// # Safety
/// As [`mismatch`].
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) unsafe fn abs_diff_sum(t: &Template, next: &Level, base: usize, w: [i32; 4], win: usize) -> i32 {
    let (stride, ts) = (next.stride(), t.stride);
    assert!(base + win * stride + ts < next.img.len() && t.ival.len() >= win * ts);
    let s = Shape::new(win);
    let q = weight_pairs(w);
    let (full, last) = (lane_order(false), last_order(s));
    // The lanes of the last step inside the window: a full low group, the tail's first pixels.
    let valid: [i16; 16] = std::array::from_fn(|i| {
        let (group, j) = (i / 8, i % 8);
        let inside = match (group, s.low_full) {
            (0, true) => true,
            (0, false) | (1, true) => j < s.tail,
            _ => false,
        };
        if inside {
            -1
        } else {
            0
        }
    });
    // SAFETY: an unaligned load of 16 i16 from a local array.
    let valid = unsafe { load_i16(valid.as_ptr()) };
    let ones = _mm256_set1_epi16(1);
    let mut acc = _mm256_setzero_si256();
    for y in 0..win {
        // SAFETY: as in `mismatch`.
        unsafe {
            let r0 = next.img.as_ptr().add(base + y * stride);
            let r1 = r0.add(stride);
            let ti = t.ival.as_ptr().add(y * ts);
            let mut x = 0;
            for _ in 0..s.pairs {
                let it = diff16::<false>(r0.add(x), r1.add(x), ti.add(x), q, full);
                acc = _mm256_add_epi32(acc, _mm256_madd_epi16(_mm256_abs_epi16(it), ones));
                x += 16;
            }
            if s.last {
                let it = _mm256_and_si256(diff16::<false>(r0.add(x), r1.add(x), ti.add(x), q, last), valid);
                acc = _mm256_add_epi32(acc, _mm256_madd_epi16(_mm256_abs_epi16(it), ones));
            }
        }
    }
    let mut l = [0i32; 8];
    // SAFETY: an unaligned store of 8 i32 into a local array.
    unsafe { _mm256_storeu_si256(l.as_mut_ptr() as *mut __m256i, acc) };
    l.iter().sum()
}
