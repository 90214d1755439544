//! The image pyramid pyramidal Lucas-Kanade works on, laid out as
//! cv::buildOpticalFlowPyramid does inside cv2.calcOpticalFlowPyrLK.

use crate::image::{reflect101, GrayImage};
use crate::pyr_down::pyr_down_strided;
use crate::scharr::scharr_planar;

/// One pyramid level: the image padded by `pad` pixels on every side (reflect-101) and,
/// when asked for, its Scharr derivatives (x and y planes) padded by `pad` zeros. Same
/// padded layout for all three: row stride `width + 2 * pad`.
#[derive(Debug, Clone)]
pub(crate) struct Level {
    pub width: usize,
    pub height: usize,
    pub pad: usize,
    pub img: Vec<u8>,
    pub dx: Vec<i16>,
    pub dy: Vec<i16>,
}

impl Level {
    fn new(src: &[u8], width: usize, height: usize, pad: usize, with_deriv: bool) -> Level {
        let stride = width + 2 * pad;
        let rows = height + 2 * pad;
        let left: Vec<usize> = (0..pad).map(|x| reflect101(x as isize - pad as isize, width)).collect();
        let right: Vec<usize> = (0..pad).map(|x| reflect101((width + x) as isize, width)).collect();
        let mut img = vec![0u8; stride * rows];
        for y in 0..rows {
            let sy = reflect101(y as isize - pad as isize, height);
            let srow = &src[sy * width..(sy + 1) * width];
            let drow = &mut img[y * stride..(y + 1) * stride];
            drow[pad..pad + width].copy_from_slice(srow);
            for x in 0..pad {
                drow[x] = srow[left[x]];
                drow[pad + width + x] = srow[right[x]];
            }
        }
        let (mut dx, mut dy) = (Vec::new(), Vec::new());
        if with_deriv {
            dx = vec![0i16; stride * rows];
            dy = vec![0i16; stride * rows];
            scharr_planar(src, width, height, &mut dx, &mut dy, stride, pad * stride + pad);
        }
        Level { width, height, pad, img, dx, dy }
    }

    pub fn stride(&self) -> usize {
        self.width + 2 * self.pad
    }
}

/// A Gaussian pyramid (cv2.pyrDown per level) padded for a `window`-pixel tracking window,
/// optionally with the Scharr derivatives the Lucas-Kanade template needs. Build it once
/// per frame and reuse it for every [`crate::lk_pyramids`] call that involves the frame.
#[derive(Debug, Clone)]
pub struct Pyramid {
    pub(crate) levels: Vec<Level>,
    pub(crate) window: usize,
}

impl Pyramid {
    /// Levels 0..=`max_level`, stopping early, as OpenCV does, before a level whose width or
    /// height would be `<= window`. `with_derivatives`: needed when the pyramid is the
    /// *first* image of a tracking call.
    pub fn new(img: GrayImage, window: usize, max_level: usize, with_derivatives: bool) -> Pyramid {
        assert!(window > 2, "the Lucas-Kanade window must be larger than 2 pixels");
        let (mut w, mut h) = (img.width(), img.height());
        let mut levels = vec![Level::new(img.data(), w, h, window, with_derivatives)];
        for _ in 0..max_level {
            let (nw, nh) = ((w + 1) / 2, (h + 1) / 2);
            if nw <= window || nh <= window {
                break;
            }
            let prev = levels.last().unwrap();
            let (down, dw, dh) = pyr_down_strided(&prev.img[window * prev.stride() + window..], prev.stride(), w, h);
            levels.push(Level::new(&down, dw, dh, window, with_derivatives));
            (w, h) = (dw, dh);
        }
        Pyramid { levels, window }
    }

    /// The highest level built (0 = the image alone).
    pub fn max_level(&self) -> usize {
        self.levels.len() - 1
    }

    pub fn window(&self) -> usize {
        self.window
    }

    pub fn has_derivatives(&self) -> bool {
        !self.levels[0].dx.is_empty()
    }

    /// Width and height of level 0.
    pub fn size(&self) -> (usize, usize) {
        (self.levels[0].width, self.levels[0].height)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn level_count_follows_opencv_rule() {
        let data = vec![100u8; 1024 * 900];
        let img = GrayImage::new(&data, 1024, 900).unwrap();
        assert_eq!(Pyramid::new(img, 30, 2, false).max_level(), 2);
        // 1024x900 -> 512x450 -> 256x225 -> 128x113 -> 64x57 -> 32x29: 29 <= 30 stops at 4.
        assert_eq!(Pyramid::new(img, 30, 9, false).max_level(), 4);
        // 61 -> 31 > 30 is built, 59 -> 30 is not.
        let small = vec![0u8; 61 * 61];
        assert_eq!(Pyramid::new(GrayImage::new(&small, 61, 61).unwrap(), 30, 3, true).max_level(), 1);
        assert_eq!(Pyramid::new(GrayImage::new(&small[..59 * 59], 59, 59).unwrap(), 30, 3, true).max_level(), 0);
    }

    #[test]
    fn padding_reflects_and_derivative_padding_is_zero() {
        let data: Vec<u8> = (0..20u8).collect();
        let img = GrayImage::new(&data, 5, 4).unwrap();
        let p = Pyramid::new(img, 3, 0, true);
        let l = &p.levels[0];
        let s = l.stride();
        // Row 3 of the padded image is image row 0; columns 0..3 reflect columns 3, 2, 1.
        assert_eq!(&l.img[3 * s..3 * s + 4], &[3, 2, 1, 0]);
        assert_eq!((l.dx[0], l.dy[0]), (0, 0));
        assert_ne!((l.dx[3 * s + 3 + 2], l.dy[3 * s + 3 + 2]), (0, 0));
    }
}
