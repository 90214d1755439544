//! SSE2 kernels of [`crate::lk`]: the template extraction and the mismatch vector of
//! OpenCV's LKTrackerInvoker (lkpyramid.cpp, its 128-bit universal-intrinsics path),
//! 8 pixels per step with the same integer arithmetic and the same float lane order as the
//! scalar kernels in `lk.rs`, which they replace on x86_64 (SSE2 is part of the baseline).

use std::arch::x86_64::*;

use crate::lk::{Template, W_BITS};
use crate::pyramid::Level;

/// Weight pairs `(w00, w01)` and `(w10, w11)` for `_mm_madd_epi16` on zipped neighbours.
#[inline(always)]
unsafe fn weight_pairs(w: [i32; 4]) -> (__m128i, __m128i) {
    let pair = |a: i32, b: i32| _mm_set1_epi32((b << 16) | (a & 0xffff));
    (pair(w[0], w[1]), pair(w[2], w[3]))
}

/// Eight u8 at `p`, widened to i16.
#[inline(always)]
unsafe fn load_u8x8(p: *const u8) -> __m128i {
    _mm_unpacklo_epi8(_mm_loadl_epi64(p as *const __m128i), _mm_setzero_si128())
}

/// Bilinear sums (not yet descaled) of pixels 0..4 and 4..8 from the i16 rows
/// `v00`/`v01` (row 0 at x and x + 1) and `v10`/`v11` (row 1).
#[inline(always)]
unsafe fn bilinear(
    v00: __m128i,
    v01: __m128i,
    v10: __m128i,
    v11: __m128i,
    q: (__m128i, __m128i),
) -> (__m128i, __m128i) {
    let lo = _mm_add_epi32(
        _mm_madd_epi16(_mm_unpacklo_epi16(v00, v01), q.0),
        _mm_madd_epi16(_mm_unpacklo_epi16(v10, v11), q.1),
    );
    let hi = _mm_add_epi32(
        _mm_madd_epi16(_mm_unpackhi_epi16(v00, v01), q.0),
        _mm_madd_epi16(_mm_unpackhi_epi16(v10, v11), q.1),
    );
    (lo, hi)
}

#[inline(always)]
unsafe fn descale(x: __m128i, n: i32) -> __m128i {
    _mm_sra_epi32(_mm_add_epi32(x, _mm_set1_epi32(1 << (n - 1))), _mm_cvtsi32_si128(n))
}

/// Packs pixels 0..4 and 4..8 to i16 in the order [`LANE_ORDER`]: 0 4 1 5 2 6 3 7.
#[inline(always)]
unsafe fn pack_lane_order(lo: __m128i, hi: __m128i) -> __m128i {
    let p = _mm_packs_epi32(lo, hi);
    _mm_unpacklo_epi16(p, _mm_srli_si128(p, 8))
}

/// The i32 products of the i16 lanes of `a` and `b` (exact), as floats (rounded as
/// `as f32`): lanes 0..4 and 4..8.
#[inline(always)]
unsafe fn products(a: __m128i, b: __m128i) -> (__m128, __m128) {
    let (lo, hi) = (_mm_mullo_epi16(a, b), _mm_mulhi_epi16(a, b));
    (_mm_cvtepi32_ps(_mm_unpacklo_epi16(lo, hi)), _mm_cvtepi32_ps(_mm_unpackhi_epi16(lo, hi)))
}

/// Masks keeping lanes `skip..8` of a pair of 4-lane vectors.
#[inline(always)]
unsafe fn tail_masks(skip: usize) -> (__m128, __m128) {
    let s = _mm_set1_epi32(skip as i32);
    (
        _mm_castsi128_ps(_mm_cmpgt_epi32(_mm_setr_epi32(1, 2, 3, 4), s)),
        _mm_castsi128_ps(_mm_cmpgt_epi32(_mm_setr_epi32(5, 6, 7, 8), s)),
    )
}

/// `t` plus the 8 lanes one after the other, as the scalar tail sums of OpenCV add them
/// (masked lanes are +0.0 and leave the sum unchanged).
#[inline(always)]
unsafe fn add_in_order(t: f32, lo: __m128, hi: __m128) -> f32 {
    let (a, b) = (lanes(lo), lanes(hi));
    (((((((t + a[0]) + a[1]) + a[2]) + a[3]) + b[0]) + b[1]) + b[2]) + b[3]
}

#[inline(always)]
unsafe fn lanes(v: __m128) -> [f32; 4] {
    let mut l = [0f32; 4];
    _mm_storeu_ps(l.as_mut_ptr(), v);
    l
}

/// The weight pairs of [`weight_pairs`] in both 128-bit halves.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn weight_pairs256(w: [i32; 4]) -> (__m256i, __m256i) {
    let pair = |a: i32, b: i32| _mm256_set1_epi32((b << 16) | (a & 0xffff));
    (pair(w[0], w[1]), pair(w[2], w[3]))
}

/// [`bilinear`] then [`descale`] by `n` bits on both 128-bit halves: pixels 0..4 and 4..8
/// of each half's group of 8.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn interp256(v: [__m256i; 4], q: (__m256i, __m256i), n: i32) -> (__m256i, __m256i) {
    let d = _mm256_set1_epi32(1 << (n - 1));
    let c = _mm_cvtsi32_si128(n);
    let lo = _mm256_add_epi32(
        _mm256_madd_epi16(_mm256_unpacklo_epi16(v[0], v[1]), q.0),
        _mm256_madd_epi16(_mm256_unpacklo_epi16(v[2], v[3]), q.1),
    );
    let hi = _mm256_add_epi32(
        _mm256_madd_epi16(_mm256_unpackhi_epi16(v[0], v[1]), q.0),
        _mm256_madd_epi16(_mm256_unpackhi_epi16(v[2], v[3]), q.1),
    );
    (_mm256_sra_epi32(_mm256_add_epi32(lo, d), c), _mm256_sra_epi32(_mm256_add_epi32(hi, d), c))
}

/// Packs pixels 0..4 and 4..8 of both halves to i16: in pixel order, and in [`LANE_ORDER`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn pack256(lo: __m256i, hi: __m256i) -> (__m256i, __m256i) {
    let p = _mm256_packs_epi32(lo, hi);
    (p, _mm256_unpacklo_epi16(p, _mm256_srli_si256(p, 8)))
}

/// The float products `[a², ab, b²]` of the i32 lanes of `a` and `b`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn products256(a: __m256i, b: __m256i) -> [__m256; 3] {
    let (a, b) = (_mm256_cvtepi32_ps(a), _mm256_cvtepi32_ps(b));
    [_mm256_mul_ps(a, a), _mm256_mul_ps(a, b), _mm256_mul_ps(b, b)]
}

/// Two groups of 8 u8 pixels, at `lo` and `hi`, widened to i16 in the two 128-bit halves.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn load_u8x8x2(lo: *const u8, hi: *const u8) -> __m256i {
    _mm256_cvtepu8_epi16(_mm_unpacklo_epi64(
        _mm_loadl_epi64(lo as *const __m128i),
        _mm_loadl_epi64(hi as *const __m128i),
    ))
}

/// Two groups of 8 i16 at `lo` and `hi`, in the two 128-bit halves.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn load_i16x8x2(lo: *const i16, hi: *const i16) -> __m256i {
    _mm256_set_m128i(_mm_loadu_si128(hi as *const __m128i), _mm_loadu_si128(lo as *const __m128i))
}

/// `t` plus the 8 values one after the other, as OpenCV's scalar tail loop adds them
/// (masked values are +0.0 and leave the sum unchanged).
#[inline(always)]
fn add_all(t: f32, v: &[f32; 8]) -> f32 {
    (((((((t + v[0]) + v[1]) + v[2]) + v[3]) + v[4]) + v[5]) + v[6]) + v[7]
}

/// The upper 128-bit halves of `lo` and `hi` as 8 floats (pixels 0..4 then 4..8 of the
/// upper group), those outside `mask` zeroed.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn upper8(lo: __m256, hi: __m256, mask: __m256) -> [f32; 8] {
    let mut v = [0f32; 8];
    _mm256_storeu_ps(v.as_mut_ptr(), _mm256_and_ps(_mm256_permute2f128_ps(lo, hi, 0x31), mask));
    v
}

/// The mask keeping lanes `skip..8` of 8 floats.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn tail_mask8(skip: usize) -> __m256 {
    _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_setr_epi32(1, 2, 3, 4, 5, 6, 7, 8), _mm256_set1_epi32(skip as i32)))
}

/// Sixteen pixels `x..x + 16` of a template row with AVX2 (pointers at `x`): the two
/// groups of 8 in the two 128-bit halves, stored as the SSE2 step stores them; returns
/// the gradient products `[Ix², IxIy, Iy²]` of pixels `[0..4 | 8..12]` and `[4..8 | 12..16]`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
#[allow(clippy::too_many_arguments)]
unsafe fn template16(
    r: [*const u8; 2],
    dx: [*const i16; 2],
    dy: [*const i16; 2],
    ti: *mut i16,
    tx: *mut i16,
    ty: *mut i16,
    w: [i32; 4],
) -> ([__m256; 3], [__m256; 3]) {
    let q = weight_pairs256(w);
    let ld8 = |p: *const u8| _mm256_cvtepu8_epi16(_mm_loadu_si128(p as *const __m128i));
    let ld16 = |p: *const i16| _mm256_loadu_si256(p as *const __m256i);
    let (il, ih) = interp256([ld8(r[0]), ld8(r[0].add(1)), ld8(r[1]), ld8(r[1].add(1))], q, W_BITS - 5);
    _mm256_storeu_si256(ti as *mut __m256i, pack256(il, ih).1);
    let (xl, xh) = interp256([ld16(dx[0]), ld16(dx[0].add(1)), ld16(dx[1]), ld16(dx[1].add(1))], q, W_BITS);
    let (yl, yh) = interp256([ld16(dy[0]), ld16(dy[0].add(1)), ld16(dy[1]), ld16(dy[1].add(1))], q, W_BITS);
    _mm256_storeu_si256(tx as *mut __m256i, pack256(xl, xh).1);
    _mm256_storeu_si256(ty as *mut __m256i, pack256(yl, yh).1);
    (products256(xl, yl), products256(xh, yh))
}

/// The last full group of a template row (pixels `x..x + 8`, stored in lane order) and the
/// row's tail group (pixels `xt..xt + 8` ending at the window's edge, stored in pixel order
/// before the group, which overwrites their overlap) in one AVX2 step, each half exactly
/// as the SSE2 code computes it (pointers at the row's column 0). Returns the group's
/// gradient products `[Ix², IxIy, Iy²]` of pixels 0..4 and 4..8, and the tail's in
/// pixel order.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
#[allow(clippy::too_many_arguments)]
unsafe fn template_group_tail(
    r: [*const u8; 2],
    dx: [*const i16; 2],
    dy: [*const i16; 2],
    t: [*mut i16; 3],
    x: usize,
    xt: usize,
    w: [i32; 4],
    mask: __m256,
) -> ([[__m128; 3]; 2], [[f32; 8]; 3]) {
    let q = weight_pairs256(w);
    let u8s = |p: *const u8| load_u8x8x2(p.add(x), p.add(xt));
    let i16s = |p: *const i16| load_i16x8x2(p.add(x), p.add(xt));
    let (il, ih) = interp256([u8s(r[0]), u8s(r[0].add(1)), u8s(r[1]), u8s(r[1].add(1))], q, W_BITS - 5);
    let (xl, xh) = interp256([i16s(dx[0]), i16s(dx[0].add(1)), i16s(dx[1]), i16s(dx[1].add(1))], q, W_BITS);
    let (yl, yh) = interp256([i16s(dy[0]), i16s(dy[0].add(1)), i16s(dy[1]), i16s(dy[1].add(1))], q, W_BITS);
    let store = |dst: *mut i16, lo: __m256i, hi: __m256i| {
        let (pixel, lane) = pack256(lo, hi);
        _mm_storeu_si128(dst.add(xt) as *mut __m128i, _mm256_extracti128_si256(pixel, 1));
        _mm_storeu_si128(dst.add(x) as *mut __m128i, _mm256_castsi256_si128(lane));
    };
    store(t[0], il, ih);
    store(t[1], xl, xh);
    store(t[2], yl, yh);
    let (pl, ph) = (products256(xl, yl), products256(xh, yh));
    let low =
        |p: [__m256; 3]| [_mm256_castps256_ps128(p[0]), _mm256_castps256_ps128(p[1]), _mm256_castps256_ps128(p[2])];
    ([low(pl), low(ph)], [upper8(pl[0], ph[0], mask), upper8(pl[1], ph[1], mask), upper8(pl[2], ph[2], mask)])
}

/// SSE2 version of `lk::template` (same arguments, same results); `AVX2`: the caller
/// runs with AVX2, pairs of groups go through [`template16`] (same sums, same order).
#[inline(always)]
pub(crate) unsafe fn template<const AVX2: bool>(
    t: &mut Template,
    prev: &Level,
    base: usize,
    w: [i32; 4],
    win: usize,
) -> ([[f32; 4]; 3], [f32; 3]) {
    let stride = prev.stride();
    let simd = win / 8 * 8;
    // Every read below is of rows 0..=win and columns 0..=win from `base`; checked once.
    let end = base + win * stride + win + 1;
    assert!(end <= prev.img.len() && end <= prev.dx.len() && end <= prev.dy.len() && t.ival.len() >= win * win);
    assert!(t.ix.len() >= win * win && t.iy.len() >= win * win);
    let (img, dxp, dyp) = (prev.img.as_ptr().add(base), prev.dx.as_ptr().add(base), prev.dy.as_ptr().add(base));
    let q = weight_pairs(w);
    // With AVX2, a last odd group and the tail go through one 256-bit step.
    let merged = AVX2 && win >= 8 && simd < win && simd / 8 % 2 == 1;
    let mask = if merged { tail_mask8(simd + 8 - win) } else { _mm256_setzero_ps() };
    let (mut l11, mut l12, mut l22) = (_mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps());
    let mut tail = [0f32; 3];
    for y in 0..win {
        let (o0, o1) = (y * stride, (y + 1) * stride);
        let (r0, r1) = (img.add(o0), img.add(o1));
        let (x0, x1) = (dxp.add(o0), dxp.add(o1));
        let (y0, y1) = (dyp.add(o0), dyp.add(o1));
        let row = y * win;
        let (ti, tx, ty) = (t.ival.as_mut_ptr().add(row), t.ix.as_mut_ptr().add(row), t.iy.as_mut_ptr().add(row));
        if win >= 8 && simd < win && !merged {
            // The tail pixels simd..win are the last lanes of the 8 pixels ending at win,
            // stored in pixel order before the groups (which overwrite the overlap).
            let x = win - 8;
            let (lo, hi) = bilinear(
                load_u8x8(r0.add(x)),
                load_u8x8(r0.add(x + 1)),
                load_u8x8(r1.add(x)),
                load_u8x8(r1.add(x + 1)),
                q,
            );
            let ld = |p: *const i16| _mm_loadu_si128(p as *const __m128i);
            let (gxl, gxh) = bilinear(ld(x0.add(x)), ld(x0.add(x + 1)), ld(x1.add(x)), ld(x1.add(x + 1)), q);
            let (gyl, gyh) = bilinear(ld(y0.add(x)), ld(y0.add(x + 1)), ld(y1.add(x)), ld(y1.add(x + 1)), q);
            let (gxl, gxh, gyl, gyh) =
                (descale(gxl, W_BITS), descale(gxh, W_BITS), descale(gyl, W_BITS), descale(gyh, W_BITS));
            _mm_storeu_si128(
                ti.add(x) as *mut __m128i,
                _mm_packs_epi32(descale(lo, W_BITS - 5), descale(hi, W_BITS - 5)),
            );
            _mm_storeu_si128(tx.add(x) as *mut __m128i, _mm_packs_epi32(gxl, gxh));
            _mm_storeu_si128(ty.add(x) as *mut __m128i, _mm_packs_epi32(gyl, gyh));
            let (ml, mh) = tail_masks(simd - x);
            let (al, ah) = (_mm_and_ps(_mm_cvtepi32_ps(gxl), ml), _mm_and_ps(_mm_cvtepi32_ps(gxh), mh));
            let (bl, bh) = (_mm_and_ps(_mm_cvtepi32_ps(gyl), ml), _mm_and_ps(_mm_cvtepi32_ps(gyh), mh));
            tail[0] = add_in_order(tail[0], _mm_mul_ps(al, al), _mm_mul_ps(ah, ah));
            tail[1] = add_in_order(tail[1], _mm_mul_ps(al, bl), _mm_mul_ps(ah, bh));
            tail[2] = add_in_order(tail[2], _mm_mul_ps(bl, bl), _mm_mul_ps(bh, bh));
        }
        let mut x = 0;
        if AVX2 {
            while x + 16 <= simd {
                let (lo, hi) = template16(
                    [r0.add(x), r1.add(x)],
                    [x0.add(x), x1.add(x)],
                    [y0.add(x), y1.add(x)],
                    ti.add(x),
                    tx.add(x),
                    ty.add(x),
                    w,
                );
                // Pixels 0..4, 4..8 (first group), then 8..12, 12..16.
                for (l, k) in [(&mut l11, 0), (&mut l12, 1), (&mut l22, 2)] {
                    *l = _mm_add_ps(*l, _mm256_castps256_ps128(lo[k]));
                    *l = _mm_add_ps(*l, _mm256_castps256_ps128(hi[k]));
                    *l = _mm_add_ps(*l, _mm256_extractf128_ps(lo[k], 1));
                    *l = _mm_add_ps(*l, _mm256_extractf128_ps(hi[k], 1));
                }
                x += 16;
            }
        }
        if merged {
            let (group, tail_products) =
                template_group_tail([r0, r1], [x0, x1], [y0, y1], [ti, tx, ty], x, win - 8, w, mask);
            for (l, k) in [(&mut l11, 0), (&mut l12, 1), (&mut l22, 2)] {
                *l = _mm_add_ps(_mm_add_ps(*l, group[0][k]), group[1][k]);
                tail[k] = add_all(tail[k], &tail_products[k]);
            }
            x += 8;
        }
        while x < simd {
            let (lo, hi) = bilinear(
                load_u8x8(r0.add(x)),
                load_u8x8(r0.add(x + 1)),
                load_u8x8(r1.add(x)),
                load_u8x8(r1.add(x + 1)),
                q,
            );
            _mm_storeu_si128(
                ti.add(x) as *mut __m128i,
                pack_lane_order(descale(lo, W_BITS - 5), descale(hi, W_BITS - 5)),
            );
            let ld = |p: *const i16| _mm_loadu_si128(p as *const __m128i);
            let (gxl, gxh) = bilinear(ld(x0.add(x)), ld(x0.add(x + 1)), ld(x1.add(x)), ld(x1.add(x + 1)), q);
            let (gyl, gyh) = bilinear(ld(y0.add(x)), ld(y0.add(x + 1)), ld(y1.add(x)), ld(y1.add(x + 1)), q);
            let (gxl, gxh, gyl, gyh) =
                (descale(gxl, W_BITS), descale(gxh, W_BITS), descale(gyl, W_BITS), descale(gyh, W_BITS));
            _mm_storeu_si128(tx.add(x) as *mut __m128i, pack_lane_order(gxl, gxh));
            _mm_storeu_si128(ty.add(x) as *mut __m128i, pack_lane_order(gyl, gyh));
            for (gx, gy) in [(gxl, gyl), (gxh, gyh)] {
                let (a, b) = (_mm_cvtepi32_ps(gx), _mm_cvtepi32_ps(gy));
                l22 = _mm_add_ps(l22, _mm_mul_ps(b, b));
                l12 = _mm_add_ps(l12, _mm_mul_ps(a, b));
                l11 = _mm_add_ps(l11, _mm_mul_ps(a, a));
            }
            x += 8;
        }
        if win < 8 {
            crate::lk::template_tail(t, prev, base + o0, base + o1, row, w, simd, win, &mut tail);
        }
    }
    ([lanes(l11), lanes(l12), lanes(l22)], tail)
}

/// Sixteen pixels `x..x + 16` of a mismatch row with AVX2: the two groups of 8 in the two
/// 128-bit halves, each exactly as the SSE2 step computes it; returns the float
/// products with `Ix` and `Iy` (low half: the first group).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn mismatch16(
    r0: *const u8,
    r1: *const u8,
    ti: *const i16,
    tx: *const i16,
    ty: *const i16,
    w: [i32; 4],
) -> (__m256, __m256) {
    let ld = |p: *const u8| _mm256_cvtepu8_epi16(_mm_loadu_si128(p as *const __m128i));
    let (lo, hi) = interp256([ld(r0), ld(r0.add(1)), ld(r1), ld(r1.add(1))], weight_pairs256(w), W_BITS - 5);
    let it = _mm256_subs_epi16(pack256(lo, hi).1, _mm256_loadu_si256(ti as *const __m256i));
    let f1 = _mm256_cvtepi32_ps(_mm256_madd_epi16(it, _mm256_loadu_si256(tx as *const __m256i)));
    let f2 = _mm256_cvtepi32_ps(_mm256_madd_epi16(it, _mm256_loadu_si256(ty as *const __m256i)));
    (f1, f2)
}

/// The last full group of a mismatch row (pixels `x..x + 8`) and its tail group (pixels
/// `xt..xt + 8`) in one AVX2 step, each half exactly as the SSE2 code computes it
/// (pointers at the row's column 0): returns the group's lane sums with `Ix` and `Iy`
/// and the tail's products with them in pixel order.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn mismatch_group_tail(
    r: [*const u8; 2],
    t: [*const i16; 3],
    x: usize,
    xt: usize,
    w: [i32; 4],
    mask: __m256,
) -> ([__m128; 2], [[f32; 8]; 2]) {
    let u8s = |p: *const u8| load_u8x8x2(p.add(x), p.add(xt));
    let i16s = |p: *const i16| load_i16x8x2(p.add(x), p.add(xt));
    let (lo, hi) =
        interp256([u8s(r[0]), u8s(r[0].add(1)), u8s(r[1]), u8s(r[1].add(1))], weight_pairs256(w), W_BITS - 5);
    // The group in lane order (low half), the tail in pixel order (high half).
    let (pixel, lane) = pack256(lo, hi);
    let it = _mm256_subs_epi16(_mm256_blend_epi32(lane, pixel, 0xF0), i16s(t[0]));
    let (gx, gy) = (i16s(t[1]), i16s(t[2]));
    let group = |g: __m256i| _mm256_castps256_ps128(_mm256_cvtepi32_ps(_mm256_madd_epi16(it, g)));
    let tail = |g: __m256i| {
        let (l, h) = (_mm256_mullo_epi16(it, g), _mm256_mulhi_epi16(it, g));
        let (pl, ph) =
            (_mm256_cvtepi32_ps(_mm256_unpacklo_epi16(l, h)), _mm256_cvtepi32_ps(_mm256_unpackhi_epi16(l, h)));
        upper8(pl, ph, mask)
    };
    ([group(gx), group(gy)], [tail(gx), tail(gy)])
}

/// SSE2 version of `lk::mismatch` (same arguments, same results); `AVX2`: the caller runs
/// with AVX2, pairs of groups go through [`mismatch16`] (same lane sums, same order).
#[inline(always)]
pub(crate) unsafe fn mismatch<const AVX2: bool>(
    t: &Template,
    next: &Level,
    base: usize,
    w: [i32; 4],
    win: usize,
) -> ([[f32; 4]; 2], [f32; 2]) {
    let stride = next.stride();
    let simd = win / 8 * 8;
    // As in `template`: one bounds check for every read.
    assert!(
        base + win * stride + win < next.img.len()
            && t.ival.len() >= win * win
            && t.ix.len() >= win * win
            && t.iy.len() >= win * win
    );
    let img = next.img.as_ptr().add(base);
    let q = weight_pairs(w);
    // As in `template`: a last odd group and the tail in one 256-bit step with AVX2.
    let merged = AVX2 && win >= 8 && simd < win && simd / 8 % 2 == 1;
    let mask = if merged { tail_mask8(simd + 8 - win) } else { _mm256_setzero_ps() };
    let (mut l1, mut l2) = (_mm_setzero_ps(), _mm_setzero_ps());
    let mut tail = [0f32; 2];
    for y in 0..win {
        let (o0, o1) = (y * stride, (y + 1) * stride);
        let (r0, r1) = (img.add(o0), img.add(o1));
        let row = y * win;
        let (ti, tx, ty) = (t.ival.as_ptr().add(row), t.ix.as_ptr().add(row), t.iy.as_ptr().add(row));
        let mut x = 0;
        if AVX2 {
            while x + 16 <= simd {
                let (f1, f2) = mismatch16(r0.add(x), r1.add(x), ti.add(x), tx.add(x), ty.add(x), w);
                l1 = _mm_add_ps(_mm_add_ps(l1, _mm256_castps256_ps128(f1)), _mm256_extractf128_ps(f1, 1));
                l2 = _mm_add_ps(_mm_add_ps(l2, _mm256_castps256_ps128(f2)), _mm256_extractf128_ps(f2, 1));
                x += 16;
            }
        }
        if merged {
            let (group, tail_products) = mismatch_group_tail([r0, r1], [ti, tx, ty], x, win - 8, w, mask);
            l1 = _mm_add_ps(l1, group[0]);
            l2 = _mm_add_ps(l2, group[1]);
            for k in 0..2 {
                tail[k] = add_all(tail[k], &tail_products[k]);
            }
            continue;
        }
        while x < simd {
            let (lo, hi) = bilinear(
                load_u8x8(r0.add(x)),
                load_u8x8(r0.add(x + 1)),
                load_u8x8(r1.add(x)),
                load_u8x8(r1.add(x + 1)),
                q,
            );
            let j = pack_lane_order(descale(lo, W_BITS - 5), descale(hi, W_BITS - 5));
            let it = _mm_subs_epi16(j, _mm_loadu_si128(ti.add(x) as *const __m128i));
            // Lane k: It_k * Ix_k + It_{k+4} * Ix_{k+4}, exact in int32.
            l1 = _mm_add_ps(l1, _mm_cvtepi32_ps(_mm_madd_epi16(it, _mm_loadu_si128(tx.add(x) as *const __m128i))));
            l2 = _mm_add_ps(l2, _mm_cvtepi32_ps(_mm_madd_epi16(it, _mm_loadu_si128(ty.add(x) as *const __m128i))));
            x += 8;
        }
        if win >= 8 && simd < win {
            // As in `template`: the tail is the last lanes of the 8 pixels ending at win.
            let x = win - 8;
            let (lo, hi) = bilinear(
                load_u8x8(r0.add(x)),
                load_u8x8(r0.add(x + 1)),
                load_u8x8(r1.add(x)),
                load_u8x8(r1.add(x + 1)),
                q,
            );
            let j = _mm_packs_epi32(descale(lo, W_BITS - 5), descale(hi, W_BITS - 5));
            let it = _mm_subs_epi16(j, _mm_loadu_si128(ti.add(x) as *const __m128i));
            let ld = |p: *const i16| _mm_loadu_si128(p as *const __m128i);
            let (gx, gy) = (ld(tx.add(x)), ld(ty.add(x)));
            let (p1, p2) = (products(it, gx), products(it, gy));
            let (ml, mh) = tail_masks(simd - x);
            tail[0] = add_in_order(tail[0], _mm_and_ps(p1.0, ml), _mm_and_ps(p1.1, mh));
            tail[1] = add_in_order(tail[1], _mm_and_ps(p2.0, ml), _mm_and_ps(p2.1, mh));
        } else {
            crate::lk::mismatch_tail(t, next, base + o0, base + o1, row, w, simd, win, &mut tail);
        }
    }
    ([lanes(l1), lanes(l2)], tail)
}
