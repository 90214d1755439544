//! Gaussian pyramid reduction, as cv2.pyrDown with its default size and border.

/// cv2.pyrDown: blur with the 5x5 kernel `[1 4 6 4 1]^T [1 4 6 4 1] / 256` (rounded as
/// `(s + 128) >> 8`), reflect-101 border, keep every second pixel. `src` is `w x h`
/// row-major; the result is `((w + 1) / 2) x ((h + 1) / 2)`.
pub fn pyr_down(src: &[u8], w: usize, h: usize) -> (Vec<u8>, usize, usize) {
    assert_eq!(src.len(), w * h, "pyr_down: buffer does not hold {w} x {h} pixels");
    let (dw, dh) = ((w + 1) / 2, (h + 1) / 2);
    // Column indices 2x-2 ..= 2x+2 for every output column, reflected.
    let cols: Vec<[usize; 5]> = (0..dw)
        .map(|x| std::array::from_fn(|k| crate::image::reflect101(2 * x as isize + k as isize - 2, w)))
        .collect();
    let mut dst = vec![0u8; dw * dh];
    let mut rowsum = vec![0u32; w];
    for y in 0..dh {
        let r: [usize; 5] = std::array::from_fn(|k| crate::image::reflect101(2 * y as isize + k as isize - 2, h));
        let (r0, r1, r2, r3, r4) = (&src[r[0] * w..][..w], &src[r[1] * w..][..w], &src[r[2] * w..][..w], &src[r[3] * w..][..w], &src[r[4] * w..][..w]);
        for x in 0..w {
            rowsum[x] = r0[x] as u32 + r4[x] as u32 + 4 * (r1[x] as u32 + r3[x] as u32) + 6 * r2[x] as u32;
        }
        let out = &mut dst[y * dw..(y + 1) * dw];
        for (x, c) in cols.iter().enumerate() {
            let s = rowsum[c[0]] + rowsum[c[4]] + 4 * (rowsum[c[1]] + rowsum[c[3]]) + 6 * rowsum[c[2]];
            out[x] = ((s + 128) >> 8) as u8;
        }
    }
    (dst, dw, dh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_image_stays_constant_and_sizes_round_up() {
        let (d, w, h) = pyr_down(&[77u8; 7 * 5], 7, 5);
        assert_eq!((w, h), (4, 3));
        assert!(d.iter().all(|&v| v == 77));
    }

    #[test]
    fn single_bright_pixel_spreads_with_the_binomial_weights() {
        let mut src = vec![0u8; 9 * 9];
        src[4 * 9 + 4] = 255;
        let (d, w, _) = pyr_down(&src, 9, 9);
        // Output (2, 2) sits on the pixel: 255 * 36 / 256 = 35.86 -> 36.
        assert_eq!(d[2 * w + 2], 36);
        // Output (1, 2) is two columns away: 255 * 6 / 256 = 5.98 -> 6.
        assert_eq!(d[2 * w + 1], 6);
    }
}
