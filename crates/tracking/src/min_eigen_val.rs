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
    let left = reflect101(-1, w);
    let right = reflect101(w as isize, w);
    for y in 0..h {
        let row = img.row(y);
        let d = &mut diff[y * w..(y + 1) * w];
        let s = &mut smooth[y * w..(y + 1) * w];
        for x in 0..w {
            let (xl, xr) = (if x == 0 { left } else { x - 1 }, if x + 1 == w { right } else { x + 1 });
            let (a, b, c) = (row[xl] as f32, row[x] as f32, row[xr] as f32);
            d[x] = c - a;
            s[x] = fma32(c, k1, fma32(b, k2, a * k1));
        }
    }
    let mut dx = vec![0f32; w * h];
    let mut dy = vec![0f32; w * h];
    for y in 0..h {
        let up = reflect101(y as isize - 1, h) * w;
        let down = reflect101(y as isize + 1, h) * w;
        let mid = y * w;
        for x in 0..w {
            dx[mid + x] = fma32(diff[up + x] + diff[down + x], k1, diff[mid + x] * k2);
            dy[mid + x] = smooth[down + x] - smooth[up + x];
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
    let lo = (block_size / 2) as isize;
    let hi = (block_size - 1 - block_size / 2) as isize;
    let cols: Vec<Vec<usize>> = (0..w)
        .map(|x| (-lo..=hi).map(|o| reflect101(x as isize + o, w)).collect())
        .collect();
    // Horizontal box sums of the three products, kept in f64 as OpenCV's box filter does.
    let mut hsum = vec![[0f64; 3]; w * h];
    let mut cov = vec![[0f32; 3]; w];
    for y in 0..h {
        for x in 0..w {
            let (gx, gy) = (dx[y * w + x], dy[y * w + x]);
            cov[x] = [gx * gx, gx * gy, gy * gy];
        }
        let out = &mut hsum[y * w..(y + 1) * w];
        for x in 0..w {
            let mut s = [0f64; 3];
            for &xx in &cols[x] {
                for c in 0..3 {
                    s[c] += cov[xx][c] as f64;
                }
            }
            out[x] = s;
        }
    }
    let mut eig = vec![0f32; w * h];
    for y in 0..h {
        let rows: Vec<usize> = (-lo..=hi).map(|o| reflect101(y as isize + o, h) * w).collect();
        for x in 0..w {
            let mut s = [0f64; 3];
            for &r in &rows {
                let v = hsum[r + x];
                s[0] += v[0];
                s[1] += v[1];
                s[2] += v[2];
            }
            let a = s[0] as f32 * 0.5;
            let b = s[1] as f32;
            let c = s[2] as f32 * 0.5;
            eig[y * w + x] = (a + c) - ((a - c) * (a - c) + b * b).sqrt();
        }
    }
    eig
}
