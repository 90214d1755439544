//! The Shi-Tomasi corner response: the smaller eigenvalue of the gradient covariance
//! summed over a block, as cv2.cornerMinEigenVal(img, blockSize, ksize=3).

use std::ops::Range;

use crate::image::{reflect101, GrayImage};

/// `fma(a, b, c)` rounded once to f32 through an exact f64 product, the way OpenCV's
/// vectorised Sobel filters (built with FMA) round. On Sobel's inputs the f64 sum is exact
/// too, so this is the hardware f32 FMA (`fma32_is_one_rounding_on_sobel_inputs`).
#[inline(always)]
fn fma32(a: f32, b: f32, c: f32) -> f32 {
    (a as f64 * b as f64 + c as f64) as f32
}

/// Sobel's row pass over image row `src`: the horizontal difference `c - a` and the
/// horizontal smoothing as successive FMAs `fma(c, k1, fma(b, k2, a * k1))` (reflect-101).
#[inline(always)]
fn row_pass(src: &[u8], k: (f32, f32), padded: &mut [f32], diff: &mut [f32], smooth: &mut [f32]) {
    let w = src.len();
    for (p, &v) in padded[1..=w].iter_mut().zip(src) {
        *p = v as f32;
    }
    padded[0] = src[reflect101(-1, w)] as f32;
    padded[w + 1] = src[reflect101(w as isize, w)] as f32;
    let (a, b, c) = (&padded[..w], &padded[1..=w], &padded[2..w + 2]);
    for ((((d, s), &a), &b), &c) in diff.iter_mut().zip(smooth.iter_mut()).zip(a).zip(b).zip(c) {
        *d = c - a;
        *s = fma32(c, k.0, fma32(b, k.1, a * k.0));
    }
}

/// Sobel's weights (k1, k2) = (1, 2) · scale in f32, scale = 1 / (4 · `block_size` · 255) in
/// f64, as OpenCV scales them for cornerMinEigenVal.
pub(crate) fn sobel_weights(block_size: usize) -> (f32, f32) {
    let scale = 1.0 / (4.0 * block_size as f64 * 255.0);
    (scale as f32, (2.0 * scale) as f32)
}

/// Rows computed in increasing order into a ring of buffers of `len` values each, as far as
/// the rows asked for need: at least `slots` of them, a power of two, so that finding a
/// row's buffer is a mask (a division per row and ring was a good part of the kernel's time
/// per row).
pub(crate) struct RowRing<T> {
    rows: Vec<Vec<T>>,
    /// Rows computed so far.
    pub(crate) done: usize,
}

impl<T: Copy + Default> RowRing<T> {
    pub(crate) fn new(slots: usize, len: usize) -> Self {
        RowRing { rows: vec![vec![T::default(); len]; slots.next_power_of_two()], done: 0 }
    }

    pub(crate) fn row(&self, r: usize) -> &[T] {
        &self.rows[r & (self.rows.len() - 1)]
    }

    pub(crate) fn row_mut(&mut self, r: usize) -> &mut [T] {
        let mask = self.rows.len() - 1;
        &mut self.rows[r & mask]
    }
}

/// The last three rows of the response as a kernel computes them, for its consumer: a
/// ring of three full-width rows, and the last two columns of every row of the previous
/// vertical strip (the AVX2 kernel works in strips; a strip's first pixels have neighbours
/// in the one before), so that the whole response is never stored.
pub(crate) struct EigRows {
    rows: [Vec<f32>; 3],
    /// Columns `x0 - 2` and `x0 - 1` of every row, of the strip ending at `x0`.
    seam: Vec<[f32; 2]>,
}

impl EigRows {
    pub(crate) fn new(w: usize, h: usize) -> Self {
        EigRows { rows: std::array::from_fn(|_| vec![0.0; w]), seam: vec![[0.0; 2]; h] }
    }

    /// Where the columns `cols` of row `y` go.
    pub(crate) fn row_mut(&mut self, y: usize, cols: Range<usize>) -> &mut [f32] {
        &mut self.rows[y % 3][cols]
    }

    /// The columns `cols` of row `y` are written: `on_row([row y - 2, row y - 1, row y], y,
    /// cols)`, each row holding its columns `cols.start - 2 .. cols.end` (those of the rows
    /// above from `y = 2` on). Inlined, so that `on_row` is compiled with the caller's
    /// target features (the AVX2 kernel's).
    #[inline(always)]
    pub(crate) fn done(
        &mut self,
        y: usize,
        cols: Range<usize>,
        on_row: &mut impl FnMut([&[f32]; 3], usize, Range<usize>),
    ) {
        let (x0, x1) = (cols.start, cols.end);
        let w = self.rows[0].len();
        let row = &mut self.rows[y % 3];
        if x0 >= 2 {
            row[x0 - 2..x0].copy_from_slice(&self.seam[y]);
        }
        if x1 < w {
            self.seam[y].copy_from_slice(&row[x1 - 2..x1]);
        }
        on_row([&self.rows[(y + 1) % 3], &self.rows[(y + 2) % 3], &self.rows[y % 3]], y, cols);
    }
}

/// cv2.cornerMinEigenVal(img, block_size, 3): per pixel, the smaller eigenvalue of
/// `[[Sxx, Sxy], [Sxy, Syy]] / 2`, the Sobel gradient products summed (unnormalised box
/// filter, reflect-101) over `block_size x block_size`. Row-major `[height * width]`.
///
/// Rounding as OpenCV's: Sobel scaled by `1 / (4 * block_size * 255)` in f32 with FMAs
/// (for `dx` the row difference then the column smoothing `fma(up + down, k1, centre * k2)`;
/// for `dy` the row smoothing then the column difference), products in f32, box sums in
/// f64 (row sums then column sums), eigenvalue in f32. Streams over rows: a few row buffers,
/// no whole-image temporaries.
pub fn min_eigen_val(img: GrayImage, block_size: usize) -> Vec<f32> {
    let w = img.width();
    let mut eig = vec![0.0; w * img.height()];
    min_eigen_val_rows(img, block_size, |rows, y, cols| {
        eig[y * w..][cols.clone()].copy_from_slice(&rows[2][cols]);
    });
    eig
}

/// [`min_eigen_val`] handed over a row at a time instead of stored: `on_row(rows, y, cols)`
/// as [`EigRows::done`] calls it, each time the columns `cols` of row `y` are final, the
/// rows of a column in increasing order (the AVX2 kernel works in vertical strips), the
/// columns left of `cols` final in every row.
pub(crate) fn min_eigen_val_rows(
    img: GrayImage,
    block_size: usize,
    on_row: impl FnMut([&[f32]; 3], usize, Range<usize>),
) {
    assert!(block_size >= 1, "block_size must be at least 1");
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU supports AVX2 and FMA, checked just above.
        return unsafe { crate::min_eigen_val_avx2::min_eigen_val(img, block_size, on_row) };
    }
    min_eigen_val_scalar(img, block_size, on_row)
}

/// cornerMinEigenVal one pixel at a time (vectorised by the compiler where it can): the
/// reference of the AVX2 kernel (`min_eigen_val_avx2.rs`), and the code for CPUs without
/// AVX2 and FMA and for blocks larger than 7.
#[inline(always)]
pub(crate) fn min_eigen_val_scalar(
    img: GrayImage,
    block_size: usize,
    mut on_row: impl FnMut([&[f32]; 3], usize, Range<usize>),
) {
    let (w, h) = (img.width(), img.height());
    let mut eig = EigRows::new(w, h);
    let k = sobel_weights(block_size);
    let lo = block_size / 2;
    let reflect_rows = |y: usize| -> Vec<usize> {
        (0..block_size).map(|o| reflect101(y as isize + o as isize - lo as isize, h)).collect()
    };
    // Row passes (difference, smoothing) of the image rows; three consecutive rows suffice
    // for one Sobel row, a fourth slot keeps the reflected one at the borders.
    let mut padded = vec![0f32; w + 2];
    let (mut diff, mut smooth) = (RowRing::<f32>::new(4, w), RowRing::<f32>::new(4, w));
    // Row box sums of the three products, for the rows the column sum needs.
    let mut hsum: [RowRing<f64>; 3] = std::array::from_fn(|_| RowRing::new(block_size + 2, w));
    let mut cov = [vec![0f64; w + block_size - 1], vec![0f64; w + block_size - 1], vec![0f64; w + block_size - 1]];
    let (mut gx, mut gy) = (vec![0f32; w], vec![0f32; w]);
    let mut acc = [vec![0f64; w], vec![0f64; w], vec![0f64; w]];
    for y in 0..h {
        let rows = reflect_rows(y);
        let need = *rows.iter().max().unwrap();
        while hsum[0].done <= need {
            let r = hsum[0].done;
            let (up, down) = (reflect101(r as isize - 1, h), reflect101(r as isize + 1, h));
            while diff.done <= up.max(down).max(r) {
                let q = diff.done;
                row_pass(img.row(q), k, &mut padded, diff.row_mut(q), smooth.row_mut(q));
                diff.done += 1;
            }
            let (du, dm, dd) = (diff.row(up), diff.row(r), diff.row(down));
            let (su, sd) = (smooth.row(up), smooth.row(down));
            for (g, ((&u, &d), &m)) in gx.iter_mut().zip(du.iter().zip(dd).zip(dm)) {
                *g = fma32(u + d, k.0, m * k.1);
            }
            for (g, (&d, &u)) in gy.iter_mut().zip(sd.iter().zip(su)) {
                *g = d - u;
            }
            let [c0, c1, c2] = &mut cov;
            for (((c0, c1), c2), (&a, &b)) in
                c0[lo..lo + w].iter_mut().zip(&mut c1[lo..lo + w]).zip(&mut c2[lo..lo + w]).zip(gx.iter().zip(&gy))
            {
                *c0 = (a * a) as f64;
                *c1 = (a * b) as f64;
                *c2 = (b * b) as f64;
            }
            for i in (0..lo).chain(lo + w..w + block_size - 1) {
                let x = reflect101(i as isize - lo as isize, w);
                for c in cov.iter_mut() {
                    c[i] = c[lo + x];
                }
            }
            for (c, ring) in cov.iter().zip(hsum.iter_mut()) {
                let dst = ring.row_mut(r);
                dst.copy_from_slice(&c[..w]);
                for o in 1..block_size {
                    for (d, &v) in dst.iter_mut().zip(&c[o..o + w]) {
                        *d += v;
                    }
                }
                ring.done += 1;
            }
        }
        for (a, ring) in acc.iter_mut().zip(&hsum) {
            a.copy_from_slice(ring.row(rows[0]));
            for &r in &rows[1..] {
                for (a, &v) in a.iter_mut().zip(ring.row(r)) {
                    *a += v;
                }
            }
        }
        let out = eig.row_mut(y, 0..w);
        for (o, ((&s0, &s1), &s2)) in out.iter_mut().zip(acc[0].iter().zip(&acc[1]).zip(&acc[2])) {
            let (a, b, c) = (s0 as f32 * 0.5, s1 as f32, s2 as f32 * 0.5);
            *o = (a + c) - ((a - c) * (a - c) + b * b).sqrt();
        }
        eig.done(y, 0..w, &mut on_row);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every FMA Sobel evaluates (row pass: pixels 0..=255; column pass of `dx`: sums of two
    /// differences and a difference) rounds once, as a hardware f32 FMA does, so that the
    /// AVX2 kernel may use one.
    #[test]
    fn fma32_is_one_rounding_on_sobel_inputs() {
        for block_size in 1..=7 {
            let k = sobel_weights(block_size);
            let same = |a: f32, b: f32, c: f32| assert_eq!(fma32(a, b, c).to_bits(), a.mul_add(b, c).to_bits());
            for a in 0..=255 {
                for b in 0..=255 {
                    let (a, b) = (a as f32, b as f32);
                    let inner = fma32(b, k.1, a * k.0);
                    same(b, k.1, a * k.0);
                    for c in 0..=255 {
                        same(c as f32, k.0, inner);
                    }
                }
            }
            for s in -510..=510 {
                for m in -255..=255 {
                    same(s as f32, k.0, m as f32 * k.1);
                }
            }
        }
    }

    /// Pseudo-random bytes (xorshift64*), smooth or noisy.
    fn image(w: usize, h: usize, seed: u64, smooth: bool) -> Vec<u8> {
        let mut s = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
        let mut next = move || {
            s ^= s >> 12;
            s ^= s << 25;
            s ^= s >> 27;
            (s.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 56) as u8
        };
        if !smooth {
            return (0..w * h).map(|_| next()).collect();
        }
        let (fx, fy, p) = (0.05 + next() as f64 / 900.0, 0.05 + next() as f64 / 700.0, next() as f64);
        (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as f64, (i / w) as f64);
                let v = 127.5 + 100.0 * (x * fx + p).sin() * (y * fy).cos() + (next() % 8) as f64;
                v.clamp(0.0, 255.0) as u8
            })
            .collect()
    }

    /// The response around each pixel of `cols` of row `y` that the rows `rows` (rows `y - 2
    /// ..= y`, only row `y` for `y < 2`) hand over, as `(y, x, bits)`.
    fn handed_over(out: &mut Vec<(usize, usize, Vec<u32>)>, rows: [&[f32]; 3], y: usize, cols: Range<usize>) {
        let rows = if y >= 2 { &rows[..] } else { &rows[2..] };
        for x in cols {
            let around = (x.saturating_sub(2)..=x).flat_map(|c| rows.iter().map(move |r| r[c].to_bits()));
            out.push((y, x, around.collect()));
        }
    }

    #[test]
    fn avx2_kernel_matches_scalar_bit_for_bit() {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // Widths across the AVX2 kernel's strips of 128 columns too.
            let sizes = [
                (1, 1),
                (1, 9),
                (9, 1),
                (2, 3),
                (7, 5),
                (8, 8),
                (13, 17),
                (16, 4),
                (33, 31),
                (100, 61),
                (129, 12),
                (131, 7),
                (300, 20),
            ];
            for (n, &(w, h)) in sizes.iter().enumerate() {
                for smooth in [false, true] {
                    let data = image(w, h, n as u64 + 1, smooth);
                    let img = GrayImage::new(&data, w, h).unwrap();
                    for block_size in 1..=8 {
                        // What each call hands over: every pixel of `cols` with the ones up to two
                        // columns left of it, in its row and the two above (bits).
                        let (mut simd, mut scalar) = (Vec::new(), Vec::new());
                        // SAFETY: the CPU supports AVX2 and FMA, checked above.
                        unsafe {
                            crate::min_eigen_val_avx2::min_eigen_val(img, block_size, |r, y, c| {
                                handed_over(&mut simd, r, y, c)
                            })
                        };
                        min_eigen_val_scalar(img, block_size, |r, y, c| handed_over(&mut scalar, r, y, c));
                        simd.sort_unstable();
                        assert_eq!(simd, scalar, "{w} x {h}, smooth {smooth}, block {block_size}");
                    }
                }
            }
        }
    }
}
