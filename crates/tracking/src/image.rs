//! The borrowed grey-image view every function of the crate takes.

use crate::TrackingError;

/// A borrowed 8-bit grey image: `width * height` bytes, row-major, no padding
/// (a C-contiguous numpy `uint8` array of shape `[height, width]`).
#[derive(Debug, Clone, Copy)]
pub struct GrayImage<'a> {
    data: &'a [u8],
    width: usize,
    height: usize,
}

impl<'a> GrayImage<'a> {
    /// Wraps `data`; fails unless `data.len() == width * height` and both sizes are non-zero.
    pub fn new(data: &'a [u8], width: usize, height: usize) -> Result<Self, TrackingError> {
        if width == 0 || height == 0 || data.len() != width * height {
            return Err(TrackingError::BadImage { len: data.len(), width, height });
        }
        Ok(GrayImage { data, width, height })
    }

    /// The pixels, row-major.
    pub fn data(&self) -> &'a [u8] {
        self.data
    }

    /// Width, px.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height, px.
    pub fn height(&self) -> usize {
        self.height
    }

    /// One row of pixels.
    pub fn row(&self, y: usize) -> &'a [u8] {
        &self.data[y * self.width..(y + 1) * self.width]
    }

    /// Fails unless `other` has the same width and height; `what` names it in the error.
    pub(crate) fn check_same_size(&self, other: &GrayImage, what: &'static str) -> Result<(), TrackingError> {
        if self.width != other.width || self.height != other.height {
            return Err(TrackingError::SizeMismatch {
                what,
                expected: (self.width, self.height),
                found: (other.width, other.height),
            });
        }
        Ok(())
    }
}

/// OpenCV's BORDER_REFLECT_101 (`gfedcb|abcdefgh|gfedcba`) index into `0..n`.
pub(crate) fn reflect101(i: isize, n: usize) -> usize {
    let n = n as isize;
    if n == 1 {
        return 0;
    }
    let mut i = i;
    loop {
        if i < 0 {
            i = -i;
        } else if i >= n {
            i = 2 * (n - 1) - i;
        } else {
            return i as usize;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reflect101_matches_opencv_border() {
        let got: Vec<usize> = (-3..8).map(|i| reflect101(i, 5)).collect();
        assert_eq!(got, vec![3, 2, 1, 0, 1, 2, 3, 4, 3, 2, 1]);
        assert_eq!(reflect101(-2, 1), 0);
    }

    #[test]
    fn new_rejects_wrong_length() {
        assert!(GrayImage::new(&[0u8; 6], 3, 2).is_ok());
        assert!(GrayImage::new(&[0u8; 5], 3, 2).is_err());
        assert!(GrayImage::new(&[], 0, 0).is_err());
    }
}
