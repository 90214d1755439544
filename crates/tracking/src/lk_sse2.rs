//! SSE2 kernels of [`crate::lk`]: the template extraction and the mismatch vector of
//! OpenCV's LKTrackerInvoker (lkpyramid.cpp, its 128-bit universal-intrinsics path),
//! 8 pixels per step with the same integer arithmetic and the same float lane order as the
//! scalar kernels in `lk.rs`, which they replace on x86_64 (SSE2 is part of the baseline).

use std::arch::x86_64::*;

use crate::lk::{prefetch, Template, AHEAD, W_BITS};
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

/// SSE2 version of `lk::template` (same arguments, same results).
#[inline(always)]
pub(crate) unsafe fn template(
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
    let ts = t.stride;
    assert!(end <= prev.img.len() && end <= prev.dx.len() && end <= prev.dy.len() && t.ival.len() >= win * ts);
    assert!(t.ix.len() >= win * ts && t.iy.len() >= win * ts);
    let (img, dxp, dyp) = (prev.img.as_ptr().add(base), prev.dx.as_ptr().add(base), prev.dy.as_ptr().add(base));
    let q = weight_pairs(w);
    let (mut l11, mut l12, mut l22) = (_mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps());
    let mut tail = [0f32; 3];
    for y in 0..win {
        let (o0, o1) = (y * stride, (y + 1) * stride);
        let (r0, r1) = (img.add(o0), img.add(o1));
        let (x0, x1) = (dxp.add(o0), dxp.add(o1));
        let (y0, y1) = (dyp.add(o0), dyp.add(o1));
        // The row AHEAD rows down, as in the AVX2 kernels.
        let ahead = o0 + AHEAD * stride;
        prefetch(img.wrapping_add(ahead), win + 1);
        prefetch(dxp.wrapping_add(ahead), win + 1);
        prefetch(dyp.wrapping_add(ahead), win + 1);
        let row = y * ts;
        let (ti, tx, ty) = (t.ival.as_mut_ptr().add(row), t.ix.as_mut_ptr().add(row), t.iy.as_mut_ptr().add(row));
        if win >= 8 && simd < win {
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

/// SSE2 version of `lk::mismatch` (same arguments, same results).
#[inline(always)]
pub(crate) unsafe fn mismatch(
    t: &Template,
    next: &Level,
    base: usize,
    w: [i32; 4],
    win: usize,
) -> ([[f32; 4]; 2], [f32; 2]) {
    let stride = next.stride();
    let simd = win / 8 * 8;
    // As in `template`: one bounds check for every read.
    let ts = t.stride;
    assert!(
        base + win * stride + win < next.img.len()
            && t.ival.len() >= win * ts
            && t.ix.len() >= win * ts
            && t.iy.len() >= win * ts
    );
    let img = next.img.as_ptr().add(base);
    let q = weight_pairs(w);
    let (mut l1, mut l2) = (_mm_setzero_ps(), _mm_setzero_ps());
    let mut tail = [0f32; 2];
    for y in 0..win {
        let (o0, o1) = (y * stride, (y + 1) * stride);
        let (r0, r1) = (img.add(o0), img.add(o1));
        prefetch(img.wrapping_add(o0 + AHEAD * stride), win + 1);
        let row = y * ts;
        let (ti, tx, ty) = (t.ival.as_ptr().add(row), t.ix.as_ptr().add(row), t.iy.as_ptr().add(row));
        let mut x = 0;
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
