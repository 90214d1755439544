//! Scharr image derivatives in 16-bit integers, as OpenCV's pyramidal Lucas-Kanade
//! computes them (calcScharrDeriv in lkpyramid.cpp).

use crate::image::reflect101;

/// Interleaved `(dI/dx, dI/dy)` of a `w x h` 8-bit image with the unnormalised Scharr
/// kernels (`[3 10 3]` smoothing, `[-1 0 1]` difference), reflect-101 border.
pub fn scharr_deriv(src: &[u8], w: usize, h: usize) -> Vec<[i16; 2]> {
    assert_eq!(src.len(), w * h, "scharr_deriv: buffer does not hold {w} x {h} pixels");
    let mut dst = vec![[0i16; 2]; w * h];
    // Vertical pass into rows padded by one column on each side.
    let mut smooth = vec![0i16; w + 2];
    let mut diff = vec![0i16; w + 2];
    for y in 0..h {
        let up = &src[reflect101(y as isize - 1, h) * w..][..w];
        let mid = &src[y * w..][..w];
        let down = &src[reflect101(y as isize + 1, h) * w..][..w];
        for x in 0..w {
            smooth[x + 1] = 3 * (up[x] as i16 + down[x] as i16) + 10 * mid[x] as i16;
            diff[x + 1] = down[x] as i16 - up[x] as i16;
        }
        let (l, r) = (reflect101(-1, w), reflect101(w as isize, w));
        smooth[0] = smooth[l + 1];
        diff[0] = diff[l + 1];
        smooth[w + 1] = smooth[r + 1];
        diff[w + 1] = diff[r + 1];
        let out = &mut dst[y * w..(y + 1) * w];
        for x in 0..w {
            out[x] = [smooth[x + 2] - smooth[x], 3 * (diff[x] + diff[x + 2]) + 10 * diff[x + 1]];
        }
    }
    dst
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
