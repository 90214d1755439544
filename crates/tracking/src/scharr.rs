//! Scharr image derivatives in 16-bit integers, as OpenCV's pyramidal Lucas-Kanade
//! computes them (calcScharrDeriv in lkpyramid.cpp).

use crate::image::reflect101;

/// Interleaved `(dI/dx, dI/dy)` of a `w x h` 8-bit image with the unnormalised Scharr
/// kernels (`[3 10 3]` smoothing, `[-1 0 1]` difference), reflect-101 border.
pub fn scharr_deriv(src: &[u8], w: usize, h: usize) -> Vec<[i16; 2]> {
    assert_eq!(src.len(), w * h, "scharr_deriv: buffer does not hold {w} x {h} pixels");
    let (mut dx, mut dy) = (vec![0i16; w * h], vec![0i16; w * h]);
    scharr_planar(src, w, w, h, &mut dx, &mut dy, w, 0);
    dx.into_iter().zip(dy).map(|(a, b)| [a, b]).collect()
}

/// [`scharr_deriv`] of the `w x h` image whose rows start every `src_stride` bytes of
/// `src`, into separate x and y planes: pixel `(x, y)` goes to index
/// `offset + y * stride + x` of `dx` and `dy` (e.g. the inside of a padded level).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn scharr_planar(
    src: &[u8],
    src_stride: usize,
    w: usize,
    h: usize,
    dx: &mut [i16],
    dy: &mut [i16],
    stride: usize,
    offset: usize,
) {
    // Vertical pass into rows padded by one column on each side.
    let mut smooth = vec![0i16; w + 2];
    let mut diff = vec![0i16; w + 2];
    let (l, r) = (reflect101(-1, w), reflect101(w as isize, w));
    for y in 0..h {
        let up = &src[reflect101(y as isize - 1, h) * src_stride..][..w];
        let mid = &src[y * src_stride..][..w];
        let down = &src[reflect101(y as isize + 1, h) * src_stride..][..w];
        for ((((s, d), &u), &m), &dn) in smooth[1..=w].iter_mut().zip(&mut diff[1..=w]).zip(up).zip(mid).zip(down) {
            *s = 3 * (u as i16 + dn as i16) + 10 * m as i16;
            *d = dn as i16 - u as i16;
        }
        smooth[0] = smooth[l + 1];
        diff[0] = diff[l + 1];
        smooth[w + 1] = smooth[r + 1];
        diff[w + 1] = diff[r + 1];
        let o = offset + y * stride;
        let (ox, oy) = (&mut dx[o..o + w], &mut dy[o..o + w]);
        let (s0, s2) = (&smooth[..w], &smooth[2..]);
        let (d0, d1, d2) = (&diff[..w], &diff[1..=w], &diff[2..]);
        for (((gx, &a), &b), ((gy, &c), (&e, &f))) in
            ox.iter_mut().zip(s0).zip(s2).zip(oy.iter_mut().zip(d0).zip(d1.iter().zip(d2)))
        {
            *gx = b - a;
            *gy = 3 * (c + f) + 10 * e;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn horizontal_ramp_has_constant_x_derivative() {
        let (w, h) = (6, 4);
        let src: Vec<u8> = (0..w * h).map(|i| (10 * (i % w)) as u8).collect();
        let d = scharr_deriv(&src, w, h);
        // Interior: (3 + 10 + 3) * (20 - 0) = 320; no y derivative anywhere.
        assert_eq!(d[w + 2], [320, 0]);
        // Reflect-101 at the left edge: columns -1 and 1 are equal, so dx = 0.
        assert_eq!(d[w][0], 0);
        assert!(d.iter().all(|v| v[1] == 0));
    }
}
