//! Histogram equalisation of 8-bit grey images, in the two flavours the method meets:
//! PyTrx's PIL lookup table and cv2.equalizeHist.

use crate::image::GrayImage;

/// Which equalisation to apply before tracking (the paper's best is none).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Equalization {
    /// PyTrx CamImage with `equal=True`: `lut[i] = round(255 * #(pixels < i) / N)` (PIL
    /// `Image.point` rounds half to even); the darkest level maps to 0, the brightest
    /// stays below 255.
    Pil,
    /// cv2.equalizeHist: the darkest level present maps to 0, then
    /// `round(cumulative count * 255 / (N - count of the darkest))`.
    OpenCv,
}

fn histogram(img: GrayImage) -> [u64; 256] {
    let mut h = [0u64; 256];
    for &v in img.data() {
        h[v as usize] += 1;
    }
    h
}

/// The 256-entry lookup table `mode` builds for `img`.
pub fn equalization_lut(img: GrayImage, mode: Equalization) -> [u8; 256] {
    let h = histogram(img);
    let total: u64 = h.iter().sum();
    let mut lut = [0u8; 256];
    match mode {
        Equalization::Pil => {
            let step = total as f64 / 255.0;
            let mut n = 0u64;
            for i in 0..256 {
                lut[i] = (n as f64 / step).round_ties_even().min(255.0) as u8;
                n += h[i];
            }
        }
        Equalization::OpenCv => {
            let first = h.iter().position(|&c| c > 0).unwrap_or(0);
            if h[first] == total {
                return [first as u8; 256];
            }
            let scale = 255f32 / (total - h[first]) as f32;
            let mut sum = 0u64;
            for i in first + 1..256 {
                sum += h[i];
                lut[i] = (sum as f32 * scale).round_ties_even().clamp(0.0, 255.0) as u8;
            }
        }
    }
    lut
}

/// `img` equalised by `mode`, as a new row-major buffer of the same size.
pub fn equalize(img: GrayImage, mode: Equalization) -> Vec<u8> {
    let lut = equalization_lut(img, mode);
    img.data().iter().map(|&v| lut[v as usize]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_level_image() {
        // 3 pixels of 10 and 1 of 200.
        let data = [10u8, 10, 10, 200];
        let img = GrayImage::new(&data, 2, 2).unwrap();
        assert_eq!(equalize(img, Equalization::OpenCv), vec![0, 0, 0, 255]);
        // PIL: lut[200] = 255 * 3 / 4 = 191.25 -> 191.
        assert_eq!(equalize(img, Equalization::Pil), vec![0, 0, 0, 191]);
        let flat = [7u8; 4];
        assert_eq!(equalize(GrayImage::new(&flat, 2, 2).unwrap(), Equalization::OpenCv), vec![7; 4]);
    }
}
