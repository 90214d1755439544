//! AVX2 kernel of [`crate::min_eigen_val`] (OpenCV cornerMinEigenVal, ksize 3): the scalar
//! code's operations, roundings and summation order, 8 pixels at a time in f32 lanes (Sobel,
//! gradient products, eigenvalue) and 4 at a time in f64 lanes (box sums, each pixel's
//! additions in the scalar order). The scalar `fma32` (an exact f64 product and sum rounded
//! once to f32) is the hardware f32 FMA here: on Sobel's inputs (integers up to 510 times the
//! kernel weights) the f64 sum is exact (see `fma32_is_one_rounding_on_sobel_inputs`). Row
//! buffers are padded to whole vectors; the lanes past a row are computed from finite
//! leftovers and never reach the result.

use std::arch::x86_64::*;

use crate::image::{reflect101, GrayImage};
use crate::min_eigen_val::{min_eigen_val_scalar, RowRing};

/// Sobel's row pass over image row `src` (the scalar `row_pass`): `diff = c - a` and
/// `smooth = fma(c, k1, fma(b, k2, a * k1))` on the reflect-101 padded row, over
/// `diff.len()` (a multiple of 8) pixels; `padded` holds `diff.len() + 2` floats.
#[target_feature(enable = "avx2,fma")]
fn row_pass(src: &[u8], k: (__m256, __m256), padded: &mut [f32], diff: &mut [f32], smooth: &mut [f32]) {
    let (w, wv) = (src.len(), diff.len());
    assert!(wv.is_multiple_of(8) && w <= wv && padded.len() == wv + 2 && smooth.len() == wv);
    let whole = w / 8 * 8;
    for x in (0..whole).step_by(8) {
        // SAFETY: x + 8 <= whole <= w bytes read, floats 1 + x .. 9 + x <= w + 1 < padded.len()
        // written.
        unsafe {
            let v = _mm_loadl_epi64(src.as_ptr().add(x) as *const __m128i);
            _mm256_storeu_ps(padded.as_mut_ptr().add(1 + x), _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(v)));
        }
    }
    for (p, &v) in padded[1 + whole..=w].iter_mut().zip(&src[whole..]) {
        *p = v as f32;
    }
    padded[0] = src[reflect101(-1, w)] as f32;
    padded[w + 1] = src[reflect101(w as isize, w)] as f32;
    let (p, d, s) = (padded.as_ptr(), diff.as_mut_ptr(), smooth.as_mut_ptr());
    for x in (0..wv).step_by(8) {
        // SAFETY: x + 8 <= wv: floats up to x + 10 <= padded.len() read, up to x + 8 <= wv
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
/// products `gx * gx`, `gx * gy`, `gy * gy` in f32, widened to f64 into `cov[..][lo..]`.
#[target_feature(enable = "avx2,fma")]
fn gradient_products(d: [&[f32]; 3], s: [&[f32]; 2], k: (__m256, __m256), lo: usize, cov: &mut [Vec<f64>; 3]) {
    let wv = d[0].len();
    assert!(
        wv.is_multiple_of(8) && d.iter().chain(&s).all(|r| r.len() == wv) && cov.iter().all(|c| c.len() >= lo + wv)
    );
    let [c0, c1, c2] = cov.each_mut().map(|c| c.as_mut_ptr());
    for x in (0..wv).step_by(8) {
        // SAFETY: x + 8 <= wv floats read from each row, doubles up to lo + x + 8 <= lo + wv
        // written into each `cov` row (lengths asserted above).
        unsafe {
            let sum = _mm256_add_ps(_mm256_loadu_ps(d[0].as_ptr().add(x)), _mm256_loadu_ps(d[2].as_ptr().add(x)));
            let a = _mm256_fmadd_ps(sum, k.0, _mm256_mul_ps(_mm256_loadu_ps(d[1].as_ptr().add(x)), k.1));
            let b = _mm256_sub_ps(_mm256_loadu_ps(s[1].as_ptr().add(x)), _mm256_loadu_ps(s[0].as_ptr().add(x)));
            for (c, p) in [c0, c1, c2].into_iter().zip([_mm256_mul_ps(a, a), _mm256_mul_ps(a, b), _mm256_mul_ps(b, b)])
            {
                _mm256_storeu_pd(c.add(lo + x), _mm256_cvtps_pd(_mm256_castps256_ps128(p)));
                _mm256_storeu_pd(c.add(lo + x + 4), _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(p)));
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
    for x in (0..wv).step_by(8) {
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
        let n = (w - x.min(w)).min(8);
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
pub(crate) fn min_eigen_val(img: GrayImage, block_size: usize, eig: &mut [f32]) {
    match block_size {
        1 => block::<1>(img, eig),
        2 => block::<2>(img, eig),
        3 => block::<3>(img, eig),
        4 => block::<4>(img, eig),
        5 => block::<5>(img, eig),
        6 => block::<6>(img, eig),
        7 => block::<7>(img, eig),
        _ => min_eigen_val_scalar(img, block_size, eig),
    }
}

/// The kernel for blocks of `B x B` pixels: the scalar code's streaming over rows.
#[target_feature(enable = "avx2,fma")]
fn block<const B: usize>(img: GrayImage, eig: &mut [f32]) {
    let (w, h) = (img.width(), img.height());
    let scale = 1.0 / (4.0 * B as f64 * 255.0);
    let k = (_mm256_set1_ps(scale as f32), _mm256_set1_ps((2.0 * scale) as f32));
    let lo = B / 2;
    // Pixels per row rounded up to whole vectors; the product rows hold `lo` reflected
    // pixels each side and the last vector's overhang.
    let wv = w.div_ceil(8) * 8;
    let mut padded = vec![0f32; wv + 2];
    let (mut diff, mut smooth) = (RowRing::<f32>::new(4, wv), RowRing::<f32>::new(4, wv));
    let mut hsum = RowRing::<f64>::new(B + 2, 3 * wv);
    let mut cov = [vec![0f64; wv + B - 1], vec![0f64; wv + B - 1], vec![0f64; wv + B - 1]];
    for y in 0..h {
        let rows: [usize; B] = std::array::from_fn(|o| reflect101(y as isize + o as isize - lo as isize, h));
        let need = *rows.iter().max().unwrap();
        while hsum.done <= need {
            let r = hsum.done;
            let (up, down) = (reflect101(r as isize - 1, h), reflect101(r as isize + 1, h));
            while diff.done <= up.max(down).max(r) {
                let q = diff.done;
                row_pass(img.row(q), k, &mut padded, &mut diff.rows[q % 4], &mut smooth.rows[q % 4]);
                diff.done += 1;
            }
            gradient_products(
                [diff.row(up), diff.row(r), diff.row(down)],
                [smooth.row(up), smooth.row(down)],
                k,
                lo,
                &mut cov,
            );
            for i in (0..lo).chain(lo + w..w + B - 1) {
                let x = lo + reflect101(i as isize - lo as isize, w);
                for c in cov.iter_mut() {
                    c[i] = c[x];
                }
            }
            let slots = hsum.rows.len();
            for (c, dst) in cov.iter().zip(hsum.rows[r % slots].chunks_exact_mut(wv)) {
                row_sums::<B>(c, dst);
            }
            hsum.done += 1;
        }
        eigen_row(rows.map(|r| hsum.row(r)), wv, &mut eig[y * w..(y + 1) * w]);
    }
}
