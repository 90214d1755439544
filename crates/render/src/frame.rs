//! Rendered frames: row-major grey images of 8 or 16 bits, and their PNG export.

use std::path::Path;

/// A grey-level sample type of a frame: u8 (8-bit cameras) or u16 (`bit_depth = 16`).
pub trait Pixel: Copy + Send + Sync + 'static {
    /// Full scale: 255 or 65535.
    const FULL: f32;

    /// Rounds a grey level to the nearest sample value, saturating at 0 and full scale (NaN
    /// gives 0).
    fn quantise(v: f32) -> Self;
}

impl Pixel for u8 {
    const FULL: f32 = 255.0;

    #[inline(always)]
    #[allow(clippy::manual_clamp)] // max/min maps NaN to 0, where clamp keeps it
    fn quantise(v: f32) -> u8 {
        // In range after max/min (NaN → 0), so the truncation is exact and vectorises; the
        // clamp, which changes nothing, lets vectors of samples narrow by saturating packs.
        unsafe { (v.max(0.0).min(255.0) + 0.5).to_int_unchecked::<i32>() }.clamp(0, 255) as u8
    }
}

impl Pixel for u16 {
    const FULL: f32 = 65535.0;

    #[inline(always)]
    #[allow(clippy::manual_clamp)] // max/min maps NaN to 0, where clamp keeps it
    fn quantise(v: f32) -> u16 {
        // In range after max/min (NaN → 0), so the truncation is exact and vectorises.
        unsafe { (v.max(0.0).min(65535.0) + 0.5).to_int_unchecked::<i32>() as u16 }
    }
}

/// One grey image, `data[row * width + col]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Frame<P = u8> {
    /// Image width, px.
    pub width: usize,
    /// Image height, px.
    pub height: usize,
    /// Grey levels, row-major.
    pub data: Vec<P>,
}

impl<P: Pixel> Frame<P> {
    /// The sample at (col, row).
    pub fn get(&self, col: usize, row: usize) -> P {
        self.data[row * self.width + col]
    }

    /// Row `row` as a slice.
    pub fn row(&self, row: usize) -> &[P] {
        &self.data[row * self.width..(row + 1) * self.width]
    }
}

impl Frame<u8> {
    /// Writes the frame as an 8-bit greyscale PNG.
    pub fn save_png(&self, path: impl AsRef<Path>) -> std::io::Result<()> {
        let path = path.as_ref();
        image::save_buffer_with_format(
            path,
            &self.data,
            self.width as u32,
            self.height as u32,
            image::ExtendedColorType::L8,
            image::ImageFormat::Png,
        )
        .map_err(|e| std::io::Error::other(format!("{}: cannot write PNG: {e}", path.display())))
    }
}

impl Frame<u16> {
    /// Writes the frame as a 16-bit greyscale PNG.
    pub fn save_png(&self, path: impl AsRef<Path>) -> std::io::Result<()> {
        let path = path.as_ref();
        let img: image::ImageBuffer<image::Luma<u16>, &[u16]> =
            image::ImageBuffer::from_raw(self.width as u32, self.height as u32, &self.data[..])
                .expect("frame data matches its size");
        img.save_with_format(path, image::ImageFormat::Png)
            .map_err(|e| std::io::Error::other(format!("{}: cannot write PNG: {e}", path.display())))
    }
}
