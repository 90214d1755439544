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
    /// is kept wherever the kernel does not reach the border).
    pub fn blur(&self, image: &mut [f32], width: usize) {
        let height = image.len() / width;
        let r = self.radius() as isize;
        let source = image.to_vec();
        let mut slots = Vec::new();
        let (mut column_pass, mut padded) = (vec![0.0; width], Vec::new());
        for (row, out) in image.chunks_exact_mut(width).enumerate() {
            slots.clear();
            slots.extend((-r..=r).map(|k| (row as isize + k).clamp(0, height as isize - 1) as usize));
            self.vertical(&source, width, &slots, &mut column_pass);
            self.horizontal(&column_pass, &mut padded, out);
        }
    }

    /// One output row of the vertical pass: Σ_k w_k · row `slots[k]` of `rows` (a row-major
    /// `width`-wide buffer), the slots being the kernel's rows after border clamping.
    #[inline(always)]
    pub fn vertical(&self, rows: &[f32], width: usize, slots: &[usize], out: &mut [f32]) {
        let out = &mut out[..width];
        let full = width / LANES * LANES;
        for c in (0..full).step_by(LANES) {
            let mut acc = [0f32; LANES];
            for (&w, &s) in self.weights.iter().zip(slots) {
                let start = s * width + c;
                let src: &[f32; LANES] = rows[start..start + LANES].try_into().unwrap();
                for j in 0..LANES {
                    acc[j] += w * src[j];
                }
            }
            out[c..c + LANES].copy_from_slice(&acc);
        }
        for c in full..width {
            out[c] = self.weights.iter().zip(slots).map(|(&w, &s)| w * rows[s * width + c]).sum();
        }
    }

    /// The horizontal pass of one row, `line` → `out`, clamping at the ends; `padded` is
    /// scratch space.
    #[inline(always)]
    pub fn horizontal(&self, line: &[f32], padded: &mut Vec<f32>, out: &mut [f32]) {
        let (r, width) = (self.radius(), line.len());
        padded.clear();
        padded.extend(std::iter::repeat_n(line[0], r));
        padded.extend_from_slice(line);
        padded.extend(std::iter::repeat_n(line[width - 1], r));
        let full = width / LANES * LANES;
        for c in (0..full).step_by(LANES) {
            let mut acc = [0f32; LANES];
            for (k, &w) in self.weights.iter().enumerate() {
                let src: &[f32; LANES] = padded[c + k..c + k + LANES].try_into().unwrap();
                for j in 0..LANES {
                    acc[j] += w * src[j];
                }
            }
            out[c..c + LANES].copy_from_slice(&acc);
        }
        for c in full..width {
            out[c] = self.weights.iter().enumerate().map(|(k, &w)| w * padded[c + k]).sum();
        }
    }
}

/// Columns processed together by the blur passes (vector width the compiler fills).
const LANES: usize = 64;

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
    #[inline(always)]
    pub fn apply(&self, signal: f32) -> f32 {
        let v = signal.clamp(0.0, self.full);
        if self.gamma == 1.0 {
            v
        } else {
            self.full * (v / self.full).powf(self.gamma)
        }
    }
}
