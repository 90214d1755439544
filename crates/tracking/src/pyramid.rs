//! The image pyramid pyramidal Lucas-Kanade works on, laid out as
//! cv::buildOpticalFlowPyramid does inside cv2.calcOpticalFlowPyrLK.

use crate::image::{reflect101, GrayImage};
use crate::pyr_down::pyr_down_into;
use crate::scharr::scharr_planar;

/// Values after the last padded row of every buffer of a [`Level`]: the AVX2 kernels of
/// Lucas-Kanade read whole steps of 16 pixels, up to 15 past a window's last row.
const SLACK: usize = 16;

/// One pyramid level: the image padded by `pad` pixels on every side (reflect-101) and,
/// when asked for, its Scharr derivatives (x and y planes) padded by `pad` zeros. Same
/// padded layout for all three: row stride `width + 2 * pad`, then [`SLACK`] zeros.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Level {
    pub width: usize,
    pub height: usize,
    pub pad: usize,
    pub img: Vec<u8>,
    pub dx: Vec<i16>,
    pub dy: Vec<i16>,
}

impl Level {
    pub fn stride(&self) -> usize {
        self.width + 2 * self.pad
    }

    /// Offset of pixel (0, 0) in the padded buffers.
    fn origin(&self) -> usize {
        self.pad * self.stride() + self.pad
    }

    /// Sizes the buffers for a `width x height` level, reusing their memory; the image
    /// content is left to the caller.
    fn resize(&mut self, width: usize, height: usize, pad: usize) {
        if (self.width, self.height, self.pad) != (width, height, pad) {
            // Another layout: the derivative padding must be zeroed again.
            self.dx.clear();
            self.dy.clear();
        }
        (self.width, self.height, self.pad) = (width, height, pad);
        let n = self.stride() * (height + 2 * pad) + SLACK;
        self.img.resize(n, 0);
    }

    /// Fills the padding of the image from its inside, reflect-101.
    #[inline(always)]
    fn reflect_padding(&mut self) {
        let (w, h, pad, stride) = (self.width, self.height, self.pad, self.stride());
        // Where the left and right padding columns come from, the same in every row.
        let left: Vec<usize> = (0..pad).map(|x| reflect101(x as isize - pad as isize, w)).collect();
        let right: Vec<usize> = (0..pad).map(|x| reflect101((w + x) as isize, w)).collect();
        for y in pad..pad + h {
            let (l, rest) = self.img[y * stride..(y + 1) * stride].split_at_mut(pad);
            let (inside, r) = rest.split_at_mut(w);
            if w > pad {
                // Every padding column within one reflection: the mirror image of the columns
                // next to the edge (what the tables say, as plain reversed copies).
                l.iter_mut().zip(inside[1..=pad].iter().rev()).for_each(|(d, &v)| *d = v);
                r.iter_mut().zip(inside[w - 1 - pad..w - 1].iter().rev()).for_each(|(d, &v)| *d = v);
            } else {
                l.iter_mut().zip(&left).for_each(|(d, &x)| *d = inside[x]);
                r.iter_mut().zip(&right).for_each(|(d, &x)| *d = inside[x]);
            }
        }
        for y in (0..pad).chain(pad + h..h + 2 * pad) {
            let src = pad + reflect101(y as isize - pad as isize, h);
            self.img.copy_within(src * stride..(src + 1) * stride, y * stride);
        }
    }

    /// Scharr derivatives of the inside, zero padding (left from the last build of the
    /// same layout, which only wrote the inside).
    #[inline(always)]
    fn derivatives(&mut self) {
        let n = self.img.len();
        if self.dx.len() != n {
            self.dx.clear();
            self.dy.clear();
            self.dx.resize(n, 0);
            self.dy.resize(n, 0);
        }
        let (o, stride) = (self.origin(), self.stride());
        scharr_planar(&self.img[o..], stride, self.width, self.height, &mut self.dx, &mut self.dy, stride, o);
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
        let mut p = Pyramid { levels: Vec::new(), window };
        p.rebuild(img, window, max_level, with_derivatives);
        p
    }

    /// [`Pyramid::new`] in place, reusing this pyramid's memory (no page faults for the
    /// big buffers when frames of one size are tracked one after another).
    pub fn rebuild(&mut self, img: GrayImage, window: usize, max_level: usize, with_derivatives: bool) {
        assert!(window > 2, "the Lucas-Kanade window must be larger than 2 pixels");
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            return unsafe { self.rebuild_avx2(img, window, max_level, with_derivatives) };
        }
        self.rebuild_any(img, window, max_level, with_derivatives)
    }

    /// [`Self::rebuild_any`] compiled with AVX2: the integer filters vectorise twice as
    /// wide; integer arithmetic, so the result is the same.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn rebuild_avx2(&mut self, img: GrayImage, window: usize, max_level: usize, with_derivatives: bool) {
        self.rebuild_any(img, window, max_level, with_derivatives)
    }

    #[inline(always)]
    fn rebuild_any(&mut self, img: GrayImage, window: usize, max_level: usize, with_derivatives: bool) {
        self.window = window;
        let count = level_count(img.width(), img.height(), window, max_level);
        self.levels.resize_with(count, Level::default);
        let first = &mut self.levels[0];
        first.resize(img.width(), img.height(), window);
        let (o, stride) = (first.origin(), first.stride());
        for y in 0..img.height() {
            first.img[o + y * stride..][..img.width()].copy_from_slice(img.row(y));
        }
        for k in 0..count {
            let (done, rest) = self.levels.split_at_mut(k);
            let level = &mut rest[0];
            if let Some(prev) = done.last() {
                level.resize(prev.width.div_ceil(2), prev.height.div_ceil(2), window);
                let (o, stride) = (level.origin(), level.stride());
                pyr_down_into(
                    &prev.img[prev.origin()..],
                    prev.stride(),
                    prev.width,
                    prev.height,
                    &mut level.img[o..],
                    stride,
                );
            }
            level.reflect_padding();
            if with_derivatives {
                level.derivatives();
            } else {
                level.dx.clear();
                level.dy.clear();
            }
        }
    }

    /// Whether this pyramid is what [`Pyramid::new`] would build from these arguments (the
    /// same image bytes): a frame pair that starts where the last one ended can reuse it.
    pub(crate) fn is_of(&self, img: GrayImage, window: usize, max_level: usize, with_derivatives: bool) -> bool {
        let first = &self.levels[0];
        self.window == window
            && (first.width, first.height) == (img.width(), img.height())
            && self.levels.len() == level_count(img.width(), img.height(), window, max_level)
            && self.has_derivatives() == with_derivatives
            && (0..img.height()).all(|y| &first.img[first.origin() + y * first.stride()..][..img.width()] == img.row(y))
    }

    /// The highest level built (0 = the image alone).
    pub fn max_level(&self) -> usize {
        self.levels.len() - 1
    }

    /// The Lucas-Kanade window side the pyramid's borders were built for, px.
    pub fn window(&self) -> usize {
        self.window
    }

    /// Whether the Scharr derivatives of every level are built.
    pub fn has_derivatives(&self) -> bool {
        !self.levels[0].dx.is_empty()
    }

    /// Width and height of level 0.
    pub fn size(&self) -> (usize, usize) {
        (self.levels[0].width, self.levels[0].height)
    }
}

/// Levels of a pyramid of a `w x h` image: up to `max_level + 1`, stopping, as OpenCV
/// does, before a level whose width or height would be `<= window`.
fn level_count(mut w: usize, mut h: usize, window: usize, max_level: usize) -> usize {
    let mut count = 1;
    while count <= max_level && w.div_ceil(2) > window && h.div_ceil(2) > window {
        (w, h) = (w.div_ceil(2), h.div_ceil(2));
        count += 1;
    }
    count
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

    /// Every padded pixel is the image's pixel at the reflect-101 position, for images wider
    /// than the padding (mirrored copies) and narrower (reflected more than once).
    #[test]
    fn every_padded_pixel_reflects_101() {
        for (w, h, window) in [(5, 4, 3), (9, 7, 4), (2, 3, 5), (3, 2, 7), (1, 4, 3)] {
            let data: Vec<u8> = (0..w * h).map(|i| (i * 37 % 251) as u8).collect();
            let l = &Pyramid::new(GrayImage::new(&data, w, h).unwrap(), window, 0, false).levels[0];
            let (s, pad) = (l.stride(), l.pad as isize);
            for y in 0..h + 2 * window {
                for x in 0..s {
                    let (ix, iy) = (reflect101(x as isize - pad, w), reflect101(y as isize - pad, h));
                    assert_eq!(l.img[y * s + x], data[iy * w + ix], "{w} x {h}, window {window}, at ({x}, {y})");
                }
            }
        }
    }

    #[test]
    fn is_of_tells_the_image_and_the_layout() {
        let mut data: Vec<u8> = (0..40 * 30).map(|i| (i * 13 % 251) as u8).collect();
        let p = Pyramid::new(GrayImage::new(&data, 40, 30).unwrap(), 5, 2, true);
        let img = GrayImage::new(&data, 40, 30).unwrap();
        assert!(p.is_of(img, 5, 2, true));
        assert!(!p.is_of(img, 6, 2, true) && !p.is_of(img, 5, 1, true) && !p.is_of(img, 5, 2, false));
        assert!(!p.is_of(GrayImage::new(&data, 30, 40).unwrap(), 5, 2, true));
        data[40 * 29 + 39] ^= 1;
        assert!(!p.is_of(GrayImage::new(&data, 40, 30).unwrap(), 5, 2, true));
    }

    #[test]
    fn rebuild_in_place_equals_a_fresh_pyramid() {
        let img = |w: usize, h: usize, k: usize| -> Vec<u8> {
            (0..w * h).map(|i| ((i * 31 + k * 17 + i / w * 7) % 253) as u8).collect()
        };
        let (a, b, c) = (img(90, 70, 1), img(90, 70, 2), img(70, 90, 3));
        fn g(d: &[u8], w: usize, h: usize) -> GrayImage<'_> {
            GrayImage::new(d, w, h).unwrap()
        }
        let mut p = Pyramid::new(g(&a, 90, 70), 5, 3, true);
        for (data, w, h, deriv) in [(&b, 90, 70, true), (&c, 70, 90, true), (&a, 90, 70, false), (&b, 90, 70, true)] {
            p.rebuild(g(data, w, h), 5, 3, deriv);
            let fresh = Pyramid::new(g(data, w, h), 5, 3, deriv);
            assert_eq!((&p.levels, p.has_derivatives()), (&fresh.levels, deriv));
        }
    }
}
