//! The Shi-Tomasi corner response: the smaller eigenvalue of the gradient covariance
//! summed over a block, as cv2.cornerMinEigenVal(img, blockSize, ksize=3).

use crate::image::{reflect101, GrayImage};

/// `fma(a, b, c)` rounded once to f32 through an exact f64 product, the way OpenCV's
/// vectorised Sobel filters (built with FMA) round.
#[inline(always)]
fn fma32(a: f32, b: f32, c: f32) -> f32 {
    (a as f64 * b as f64 + c as f64) as f32
}

/// Sobel 3x3 derivatives scaled by `1 / (4 * block_size * 255)`, reflect-101 border, in
/// the rounding order of cv2.Sobel(img, CV_32F, ..., scale): for `dx` the row difference
/// then the column smoothing `fma(up + down, k1, centre * k2)`; for `dy` the row smoothing
/// as successive FMAs then the column difference.
fn sobel_scaled(img: GrayImage, block_size: usize) -> (Vec<f32>, Vec<f32>) {
    let (w, h) = (img.width(), img.height());
    let scale = 1.0 / (4.0 * block_size as f64 * 255.0);
    let k1 = scale as f32;
    let k2 = (2.0 * scale) as f32;
    let mut diff = vec![0f32; w * h];
    let mut smooth = vec![0f32; w * h];
    let mut padded = vec![0f32; w + 2];
    for y in 0..h {
        let row = img.row(y);
        for (p, &v) in padded[1..=w].iter_mut().zip(row) {
            *p = v as f32;
        }
        padded[0] = row[reflect101(-1, w)] as f32;
        padded[w + 1] = row[reflect101(w as isize, w)] as f32;
        let d = &mut diff[y * w..(y + 1) * w];
        let s = &mut smooth[y * w..(y + 1) * w];
        for (x, (d, s)) in d.iter_mut().zip(s.iter_mut()).enumerate() {
            let (a, b, c) = (padded[x], padded[x + 1], padded[x + 2]);
            *d = c - a;
            *s = fma32(c, k1, fma32(b, k2, a * k1));
        }
    }
    let mut dx = vec![0f32; w * h];
    let mut dy = vec![0f32; w * h];
    for y in 0..h {
        let up = reflect101(y as isize - 1, h) * w;
        let down = reflect101(y as isize + 1, h) * w;
        let (du, dm, dd) = (&diff[up..up + w], &diff[y * w..(y + 1) * w], &diff[down..down + w]);
        let (su, sd) = (&smooth[up..up + w], &smooth[down..down + w]);
        let ox = &mut dx[y * w..(y + 1) * w];
        let oy = &mut dy[y * w..(y + 1) * w];
        for x in 0..w {
            ox[x] = fma32(du[x] + dd[x], k1, dm[x] * k2);
            oy[x] = sd[x] - su[x];
        }
    }
    (dx, dy)
}

/// cv2.cornerMinEigenVal(img, block_size, 3): per pixel, the smaller eigenvalue of
/// `[[Sxx, Sxy], [Sxy, Syy]] / 2`, the Sobel gradient products summed (unnormalised box
/// filter, reflect-101) over `block_size x block_size`. Row-major `[height * width]`.
pub fn min_eigen_val(img: GrayImage, block_size: usize) -> Vec<f32> {
    assert!(block_size >= 1, "block_size must be at least 1");
    let (w, h) = (img.width(), img.height());
    let (dx, dy) = sobel_scaled(img, block_size);
    let lo = block_size / 2;
    let hi = block_size - 1 - lo;
    // Horizontal box sums of one row of the three products, in f64 as OpenCV's box filter
    // sums floats; a ring holds the rows the vertical sum needs.
    let ring = block_size + 1;
    let mut hsum = vec![[vec![0f64; w], vec![0f64; w], vec![0f64; w]]; ring];
    let mut cov = [vec![0f64; w + block_size - 1], vec![0f64; w + block_size - 1], vec![0f64; w + block_size - 1]];
    let mut make_row = |r: usize, out: &mut [Vec<f64>; 3]| {
        for i in 0..w + block_size - 1 {
            let x = if i >= lo && i < lo + w { i - lo } else { reflect101(i as isize - lo as isize, w) };
            let (gx, gy) = (dx[r * w + x], dy[r * w + x]);
            cov[0][i] = (gx * gx) as f64;
            cov[1][i] = (gx * gy) as f64;
            cov[2][i] = (gy * gy) as f64;
        }
        for c in 0..3 {
            let (src, dst) = (&cov[c], &mut out[c]);
            for x in 0..w {
                let mut s = 0f64;
                for k in 0..block_size {
                    s += src[x + k];
                }
                dst[x] = s;
            }
        }
    };
    let mut done = 0usize; // rows 0..done have been summed horizontally
    let mut eig = vec![0f32; w * h];
    let mut acc = [vec![0f64; w], vec![0f64; w], vec![0f64; w]];
    for y in 0..h {
        while done <= (y + hi).min(h - 1) {
            make_row(done, &mut hsum[done % ring]);
            done += 1;
        }
        for a in acc.iter_mut() {
            a.fill(0.0);
        }
        for o in 0..block_size {
            let r = reflect101(y as isize + o as isize - lo as isize, h);
            let src = &hsum[r % ring];
            for c in 0..3 {
                for (a, &v) in acc[c].iter_mut().zip(&src[c]) {
                    *a += v;
                }
            }
        }
        let out = &mut eig[y * w..(y + 1) * w];
        for x in 0..w {
            let a = acc[0][x] as f32 * 0.5;
            let b = acc[1][x] as f32;
            let c = acc[2][x] as f32 * 0.5;
            out[x] = (a + c) - ((a - c) * (a - c) + b * b).sqrt();
        }
    }
    eig
}
