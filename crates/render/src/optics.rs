//! The camera's optics and response: back-light with a radial fall-off, separable Gaussian
//! blur of the irradiance, and the grey-level response (gamma).

/// The back-light: `background` at the image centre, falling off quadratically with radius
/// to (1 − `falloff`)·`background` at the corners, a smooth vignetting profile. Stored
/// separably, B(col, row) = `row_term[row]` − `col_term[col]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Illumination {
    pub row_term: Vec<f32>,
    pub col_term: Vec<f32>,
}

impl Illumination {
    /// `background` is the linear signal at the centre of a `width` x `height` image.
    pub fn new(width: usize, height: usize, background: f64, falloff: f64) -> Illumination {
        let (hx, hy) = ((width as f64 - 1.0) / 2.0, (height as f64 - 1.0) / 2.0);
        let corner2 = (hx * hx + hy * hy).max(f64::MIN_POSITIVE);
        let k = background * falloff / corner2;
        let row_term = (0..height).map(|r| (background - k * (r as f64 - hy).powi(2)) as f32).collect();
        let col_term = (0..width).map(|c| (k * (c as f64 - hx).powi(2)) as f32).collect();
        Illumination { row_term, col_term }
    }

    /// The back-light at pixel (col, row).
    pub fn at(&self, col: usize, row: usize) -> f32 {
        self.row_term[row] - self.col_term[col]
    }
}

/// A sampled, normalised Gaussian kernel of radius ⌈3σ⌉ (the optics' point-spread function).
#[derive(Debug, Clone, PartialEq)]
pub struct Gaussian {
    weights: Vec<f32>,
}

impl Gaussian {
    /// None when `sigma_px` is 0 (no blur).
    pub fn new(sigma_px: f64) -> Option<Gaussian> {
        if sigma_px <= 0.0 {
            return None;
        }
        let radius = (3.0 * sigma_px).ceil() as i64;
        let raw: Vec<f64> =
            (-radius..=radius).map(|i| (-(i * i) as f64 / (2.0 * sigma_px * sigma_px)).exp()).collect();
        let sum: f64 = raw.iter().sum();
        Some(Gaussian { weights: raw.iter().map(|w| (w / sum) as f32).collect() })
    }

    pub fn radius(&self) -> usize {
        self.weights.len() / 2
    }

    pub fn weights(&self) -> &[f32] {
        &self.weights
    }

    /// Blurs the row-major `width`-wide `image` in place, first along columns then along rows,
    /// with clamp-to-edge borders (a weight-preserving filter: a region's integrated darkness
    /// is kept wherever the kernel does not reach the border). `scratch` is resized as needed.
    pub fn blur(&self, image: &mut [f32], width: usize, scratch: &mut Vec<f32>) {
        let height = image.len() / width;
        let r = self.radius();
        scratch.resize(image.len() + width + 2 * r, 0.0);
        let (vertical, padded) = scratch.split_at_mut(image.len());
        for row in 0..height {
            let out = &mut vertical[row * width..(row + 1) * width];
            out.fill(0.0);
            for (k, &w) in self.weights.iter().enumerate() {
                let src = (row + k).saturating_sub(r).min(height - 1);
                let line = &image[src * width..(src + 1) * width];
                for (o, &v) in out.iter_mut().zip(line) {
                    *o += w * v;
                }
            }
        }
        for row in 0..height {
            let line = &vertical[row * width..(row + 1) * width];
            padded[..r].fill(line[0]);
            padded[r..r + width].copy_from_slice(line);
            padded[r + width..].fill(line[width - 1]);
            let out = &mut image[row * width..(row + 1) * width];
            out.fill(0.0);
            for (k, &w) in self.weights.iter().enumerate() {
                for (o, &v) in out.iter_mut().zip(&padded[k..k + width]) {
                    *o += w * v;
                }
            }
        }
    }
}

/// The sensor's grey-level response, GenICam style: output = full·(signal/full)^gamma.
/// Configured levels (`background`, `shadow`, `piston`) are output grey levels, so
/// [`Response::linear`] inverts the response to get the signal that produces them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Response {
    pub gamma: f32,
    /// Full scale of the output: 255 or 65535.
    pub full: f32,
}

impl Response {
    /// The linear signal whose output is `level_8bit` (given on the 0–255 scale).
    pub fn linear(&self, level_8bit: f64) -> f32 {
        let rel = (level_8bit / 255.0).clamp(0.0, 1.0);
        (self.full as f64 * rel.powf(1.0 / self.gamma as f64)) as f32
    }

    /// Applies the response to a linear signal (clamped to [0, full]).
    #[inline]
    pub fn apply(&self, signal: f32) -> f32 {
        let v = signal.clamp(0.0, self.full);
        if self.gamma == 1.0 {
            v
        } else {
            self.full * (v / self.full).powf(self.gamma)
        }
    }
}
