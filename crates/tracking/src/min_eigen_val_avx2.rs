//! AVX2 kernel of [`crate::min_eigen_val`] (OpenCV cornerMinEigenVal, ksize 3): the scalar
//! code's operations, roundings and summation order, 8 pixels at a time in f32 lanes (Sobel,
//! gradient products, eigenvalue) and 4 at a time in f64 lanes (box sums, each pixel's
//! additions in the scalar order). The scalar `fma32` (an exact f64 product and sum rounded
//! once to f32) is the hardware f32 FMA here: on Sobel's inputs (integers up to 510 times the
//! kernel weights) the f64 sum is exact (see `fma32_is_one_rounding_on_sobel_inputs`). The
//! image is streamed in vertical strips of 128 columns so that the row buffers stay in the
//! L1 cache. Row buffers are padded to whole vectors; the lanes past a row are computed from
//! finite leftovers and never reach the result.

use std::arch::x86_64::*;
use std::ops::Range;

use crate::image::{reflect101, GrayImage};
use crate::min_eigen_val::{min_eigen_val_scalar, EigRows, RowRing};

/// Sobel's row pass (the scalar `row_pass`) over the columns `cols` of image row `src`:
/// `diff = c - a` and `smooth = fma(c, k1, fma(b, k2, a * k1))` on the row reflect-101
/// padded by one pixel, over `diff.len()` (whole vectors) columns from `cols.start`;
/// `padded` holds `diff.len() + 2` floats.
#[target_feature(enable = "avx2,fma")]
fn row_pass(
    src: &[u8],
    cols: std::ops::Range<usize>,
    k: (__m256, __m256),
    padded: &mut [f32],
    diff: &mut [f32],
    smooth: &mut [f32],
) {
    let (w, mv) = (src.len(), diff.len());
    let (g0, g1) = (cols.start, cols.end);
    assert!(g0 < g1 && g1 <= w && mv.is_multiple_of(8) && g1 - g0 <= mv);
    assert!(padded.len() == mv + 2 && smooth.len() == mv);
    // The image pixels of the padded columns g0 - 1 ..= g1, from padded[from].
    let (a, b) = (g0.max(1) - 1, (g1 + 1).min(w));
    let from = a + 1 - g0;
    let whole = a + (b - a) / 8 * 8;
    for x in (a..whole).step_by(8) {
        // SAFETY: bytes up to x + 8 <= whole <= w read, floats from + x - a + 8 <= from + b - a
        // <= g1 - g0 + 2 <= padded.len() written.
        unsafe {
            let v = _mm_loadl_epi64(src.as_ptr().add(x) as *const __m128i);
            _mm256_storeu_ps(padded.as_mut_ptr().add(from + x - a), _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(v)));
        }
    }
    for (p, &v) in padded[from + whole - a..from + b - a].iter_mut().zip(&src[whole..b]) {
        *p = v as f32;
    }
    if g0 == 0 {
        padded[0] = src[reflect101(-1, w)] as f32;
    }
    if g1 == w {
        padded[g1 - g0 + 1] = src[reflect101(w as isize, w)] as f32;
    }
    let (p, d, s) = (padded.as_ptr(), diff.as_mut_ptr(), smooth.as_mut_ptr());
    for x in (0..mv).step_by(8) {
        // SAFETY: x + 8 <= mv: floats up to x + 10 <= padded.len() read, up to x + 8 <= mv
        // written into `diff` and `smooth` (lengths asserted above).
        unsafe {
            let (a, b, c) = (_mm256_loadu_ps(p.add(x)), _mm256_loadu_ps(p.add(x + 1)), _mm256_loadu_ps(p.add(x + 2)));
            _mm256_storeu_ps(d.add(x), _mm256_sub_ps(c, a));
            _mm256_storeu_ps(s.add(x), _mm256_fmadd_ps(c, k.0, _mm256_fmadd_ps(b, k.1, _mm256_mul_ps(a, k.0))));
        }
    }
}

/// The Sobel derivatives of one row from the row passes of the rows above (`du`, `su`), at
/// (`dm`) and below (`dd`, `sd`) it: `gx = fma(du + dd, k1, dm * k2)`, `gy = sd - su`; their
/// products `gx * gx`, `gx * gy`, `gy * gy` in f32, widened to f64 into `cov[..][at..]`.
#[target_feature(enable = "avx2,fma")]
fn gradient_products(d: [&[f32]; 3], s: [&[f32]; 2], k: (__m256, __m256), at: usize, cov: &mut [Vec<f64>; 3]) {
    let wv = d[0].len();
    assert!(
        wv.is_multiple_of(8) && d.iter().chain(&s).all(|r| r.len() == wv) && cov.iter().all(|c| c.len() >= at + wv)
    );
    let [c0, c1, c2] = cov.each_mut().map(|c| c.as_mut_ptr());
    for x in (0..wv).step_by(8) {
        // SAFETY: x + 8 <= wv floats read from each row, doubles up to at + x + 8 <= at + wv
        // written into each `cov` row (lengths asserted above).
        unsafe {
            let sum = _mm256_add_ps(_mm256_loadu_ps(d[0].as_ptr().add(x)), _mm256_loadu_ps(d[2].as_ptr().add(x)));
            let a = _mm256_fmadd_ps(sum, k.0, _mm256_mul_ps(_mm256_loadu_ps(d[1].as_ptr().add(x)), k.1));
            let b = _mm256_sub_ps(_mm256_loadu_ps(s[1].as_ptr().add(x)), _mm256_loadu_ps(s[0].as_ptr().add(x)));
            for (c, p) in [c0, c1, c2].into_iter().zip([_mm256_mul_ps(a, a), _mm256_mul_ps(a, b), _mm256_mul_ps(b, b)])
            {
                _mm256_storeu_pd(c.add(at + x), _mm256_cvtps_pd(_mm256_castps256_ps128(p)));
                _mm256_storeu_pd(c.add(at + x + 4), _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(p)));
            }
        }
    }
}

/// Row box sums over `B` pixels: `dst[x] = ((c[x] + c[x + 1]) + ...) + c[x + B - 1]`.
#[target_feature(enable = "avx2,fma")]
fn row_sums<const B: usize>(c: &[f64], dst: &mut [f64]) {
    let wv = dst.len();
    assert!(wv.is_multiple_of(4) && c.len() >= wv + B - 1);
    for x in (0..wv).step_by(4) {
        // SAFETY: doubles up to x + B - 1 + 4 <= wv + B - 1 <= c.len() read, up to x + 4 <= wv
        // written (asserted above).
        unsafe {
            let mut s = _mm256_loadu_pd(c.as_ptr().add(x));
            for o in 1..B {
                s = _mm256_add_pd(s, _mm256_loadu_pd(c.as_ptr().add(x + o)));
            }
            _mm256_storeu_pd(dst.as_mut_ptr().add(x), s);
        }
    }
}

/// One output row: the column sums of the `B` row sums `rows` (each the three channels of
/// `wv` doubles in turn), added in that order, then the eigenvalue
/// `(a + c) - sqrt((a - c)^2 + b^2)` with `a`, `c` the f32 sums halved, into `out`.
#[target_feature(enable = "avx2,fma")]
fn eigen_row<const B: usize>(rows: [&[f64]; B], wv: usize, out: &mut [f32]) {
    let w = out.len();
    assert!(wv.is_multiple_of(8) && w <= wv && rows.iter().all(|r| r.len() == 3 * wv));
    let half = _mm256_set1_ps(0.5);
    for x in (0..w).step_by(8) {
        let sum = |c: usize| {
            let at = |i: usize| {
                // SAFETY: c * wv + x + 8 <= 3 * wv doubles in each row (asserted above).
                unsafe {
                    let mut s = _mm256_loadu_pd(rows[0].as_ptr().add(c * wv + x + i));
                    for r in &rows[1..] {
                        s = _mm256_add_pd(s, _mm256_loadu_pd(r.as_ptr().add(c * wv + x + i)));
                    }
                    _mm256_cvtpd_ps(s)
                }
            };
            _mm256_set_m128(at(4), at(0))
        };
        let (a, b, c) = (_mm256_mul_ps(sum(0), half), sum(1), _mm256_mul_ps(sum(2), half));
        let d = _mm256_sub_ps(a, c);
        let e =
            _mm256_sub_ps(_mm256_add_ps(a, c), _mm256_sqrt_ps(_mm256_add_ps(_mm256_mul_ps(d, d), _mm256_mul_ps(b, b))));
        let mut t = [0f32; 8];
        let n = (w - x).min(8);
        if n == 8 {
            // SAFETY: x + 8 <= w floats of `out` written.
            unsafe { _mm256_storeu_ps(out.as_mut_ptr().add(x), e) };
        } else {
            // SAFETY: 8 floats into a local array.
            unsafe { _mm256_storeu_ps(t.as_mut_ptr(), e) };
            out[x..x + n].copy_from_slice(&t[..n]);
        }
    }
}

/// [`crate::min_eigen_val`] with AVX2 and FMA, bit for bit the scalar code's result: the
/// kernel for block sizes 1 to 7, the scalar code compiled for AVX2 for larger blocks.
#[target_feature(enable = "avx2,fma")]
pub(crate) fn min_eigen_val(img: GrayImage, block_size: usize, on_row: impl FnMut([&[f32]; 3], usize, Range<usize>)) {
    match block_size {
        1 => block::<1>(img, on_row),
        2 => block::<2>(img, on_row),
        3 => block::<3>(img, on_row),
        4 => block::<4>(img, on_row),
        5 => block::<5>(img, on_row),
        6 => block::<6>(img, on_row),
        7 => block::<7>(img, on_row),
        _ => min_eigen_val_scalar(img, block_size, on_row),
    }
}

/// Columns per strip of [`block`]: its row buffers then stay in the L1 cache.
const STRIP: usize = 128;

/// The kernel for blocks of `B x B` pixels: the scalar code's streaming over rows, in
/// vertical strips of [`STRIP`] output columns (each with the gradients of the `B - 1`
/// columns around it); `on_row` as for `min_eigen_val_rows`, a strip's row at a time.
#[target_feature(enable = "avx2,fma")]
fn block<const B: usize>(img: GrayImage, mut on_row: impl FnMut([&[f32]; 3], usize, Range<usize>)) {
    let (w, h) = (img.width(), img.height());
    let mut eig = EigRows::new(w, h);
    let (k1, k2) = crate::min_eigen_val::sobel_weights(B);
    let k = (_mm256_set1_ps(k1), _mm256_set1_ps(k2));
    let (lo, hi) = (B / 2, B - 1 - B / 2);
    // Output columns per strip and gradient columns per strip, rounded up to whole vectors;
    // the product rows hold a strip's gradients, its reflected columns and the last vector's
    // overhang.
    let sv = STRIP.min(w.div_ceil(8) * 8);
    let gv = (sv + B - 1).div_ceil(8) * 8;
    let mut padded = vec![0f32; gv + 2];
    let (mut diff, mut smooth) = (RowRing::<f32>::new(4, gv), RowRing::<f32>::new(4, gv));
    // An output row sums B consecutive row sums (reflected at the ends into the same span),
    // the last of them the newest: with B slots a new row overwrites one no output row needs.
    let mut hsum = RowRing::<f64>::new(B, 3 * sv);
    let mut cov = [vec![0f64; gv + B + lo], vec![0f64; gv + B + lo], vec![0f64; gv + B + lo]];
    // The rows summed into each output row, in order (reflect-101).
    let blocks: Vec<[usize; B]> =
        (0..h).map(|y| std::array::from_fn(|o| reflect101(y as isize + o as isize - lo as isize, h))).collect();
    for x0 in (0..w).step_by(STRIP) {
        let x1 = (x0 + STRIP).min(w);
        let (n, nv) = (x1 - x0, (x1 - x0).div_ceil(8) * 8);
        // The image columns whose gradients the strip needs (all of them when w <= STRIP,
        // which covers every reflection), and where the first one goes in `cov`.
        let (g0, g1) = (x0.saturating_sub(lo), (x1 + hi).min(w));
        let mv = (g1 - g0).div_ceil(8) * 8;
        let base = g0 + lo - x0;
        (diff.done, hsum.done) = (0, 0);
        for (y, rows) in blocks.iter().enumerate() {
            let need = *rows.iter().max().unwrap();
            while hsum.done <= need {
                let r = hsum.done;
                let (up, down) = (reflect101(r as isize - 1, h), reflect101(r as isize + 1, h));
                while diff.done <= up.max(down).max(r) {
                    let q = diff.done;
                    let (d, s) = (&mut diff.row_mut(q)[..mv], &mut smooth.row_mut(q)[..mv]);
                    row_pass(img.row(q), g0..g1, k, &mut padded[..mv + 2], d, s);
                    diff.done += 1;
                }
                let d = [&diff.row(up)[..mv], &diff.row(r)[..mv], &diff.row(down)[..mv]];
                gradient_products(d, [&smooth.row(up)[..mv], &smooth.row(down)[..mv]], k, base, &mut cov);
                for i in (0..lo.saturating_sub(x0)).chain(w + lo - x0..n + B - 1) {
                    let x = reflect101(x0 as isize + i as isize - lo as isize, w) + lo - x0;
                    for c in cov.iter_mut() {
                        c[i] = c[x];
                    }
                }
                for (c, dst) in cov.iter().zip(hsum.row_mut(r).chunks_exact_mut(sv)) {
                    row_sums::<B>(c, &mut dst[..nv]);
                }
                hsum.done += 1;
            }
            eigen_row::<B>(std::array::from_fn(|o| hsum.row(rows[o])), sv, eig.row_mut(y, x0..x1));
            eig.done(y, x0..x1, &mut on_row);
        }
    }
}
