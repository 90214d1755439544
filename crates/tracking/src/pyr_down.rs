//! Gaussian pyramid reduction, as cv2.pyrDown with its default size and border.

/// cv2.pyrDown: blur with the 5x5 kernel `[1 4 6 4 1]^T [1 4 6 4 1] / 256` (rounded as
/// `(s + 128) >> 8`), reflect-101 border, keep every second pixel. `src` is `w x h`
/// row-major; the result is `((w + 1) / 2) x ((h + 1) / 2)`.
pub fn pyr_down(src: &[u8], w: usize, h: usize) -> (Vec<u8>, usize, usize) {
    assert_eq!(src.len(), w * h, "pyr_down: buffer does not hold {w} x {h} pixels");
    let (dw, dh) = (w.div_ceil(2), h.div_ceil(2));
    let mut dst = vec![0u8; dw * dh];
    pyr_down_into(src, w, w, h, &mut dst, dw);
    (dst, dw, dh)
}

/// [`pyr_down`] of the `w x h` image whose rows start every `stride` bytes of `src`, into
/// `dst` with rows every `dst_stride` bytes (e.g. the inside of the next padded level).
#[inline(always)]
pub(crate) fn pyr_down_into(src: &[u8], stride: usize, w: usize, h: usize, dst: &mut [u8], dst_stride: usize) {
    let (dw, dh) = (w.div_ceil(2), h.div_ceil(2));
    // Column sums of one output row over the columns -2 ..= w + 1 (reflected at the ends),
    // so the row pass needs no border logic; one more for whole pairs. The sums (at most
    // 16 * 255) and the blurred values (at most 256 * 255 + 128) fit in u16.
    let mut rowsum = vec![0u16; w + 5];
    for y in 0..dh {
        let r: [usize; 5] =
            std::array::from_fn(|k| crate::image::reflect101(2 * y as isize + k as isize - 2, h) * stride);
        let row = |k: usize| &src[r[k]..r[k] + w];
        let (r0, r1, r2, r3, r4) = (row(0), row(1), row(2), row(3), row(4));
        let inner = &mut rowsum[2..w + 2];
        for (x, s) in inner.iter_mut().enumerate() {
            *s = r0[x] as u16 + r4[x] as u16 + 4 * (r1[x] as u16 + r3[x] as u16) + 6 * r2[x] as u16;
        }
        for i in [0, 1, w + 2, w + 3] {
            rowsum[i] = rowsum[2 + crate::image::reflect101(i as isize - 2, w)];
        }
        // Output x blurs the sums 2x ..= 2x + 4: the pairs x and x + 1 and the first of x + 2.
        let (pairs, _) = rowsum.as_chunks::<2>();
        let out = &mut dst[y * dst_stride..][..dw];
        for (o, ((a, b), c)) in out.iter_mut().zip(pairs.iter().zip(&pairs[1..]).zip(&pairs[2..])) {
            let s = a[0] + c[0] + 4 * (a[1] + b[1]) + 6 * b[0];
            *o = ((s + 128) >> 8) as u8;
        }
    }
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
