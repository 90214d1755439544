//! The camera's optics and response: back-light with a radial fall-off, separable Gaussian
//! blur of the irradiance, and the grey-level response (gamma).

use std::ops::Range;

/// The back-light: `background` at the image centre, falling off quadratically with radius
/// to (1 − `falloff`)·`background` at the corners, a smooth vignetting profile. Stored
/// separably, B(col, row) = `row_term[row]` − `col_term[col]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Illumination {
    /// Back-light per row (the row part of the separable profile).
    pub row_term: Vec<f32>,
    /// Fall-off per column, subtracted from the row term.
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
        let raw: Vec<f64> = (-radius..=radius).map(|i| (-(i * i) as f64 / (2.0 * sigma_px * sigma_px)).exp()).collect();
        let sum: f64 = raw.iter().sum();
        Some(Gaussian { weights: raw.iter().map(|w| (w / sum) as f32).collect() })
    }

    /// Half-width of the kernel, px.
    pub fn radius(&self) -> usize {
        self.weights.len() / 2
    }

    /// The normalised kernel weights, 2·radius + 1 of them.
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
        let mut padded = vec![0.0; width + 2 * self.radius()];
        for (row, out) in image.chunks_exact_mut(width).enumerate() {
            slots.clear();
            slots.extend((-r..=r).map(|k| (row as isize + k).clamp(0, height as isize - 1) as usize));
            self.vertical(&source, width, &slots, 0..width, &mut padded);
            self.horizontal(&padded, 0..width, out);
        }
    }

    /// The vertical pass for columns `cols` of one output row: Σ_k w_k · row `slots[k]` of
    /// `rows` (row-major, `width` wide; the slots are the kernel's rows after border
    /// clamping), written to `padded[radius + c]`. Where `cols` reaches an image border the
    /// pads beyond it are filled with the border value, as [`Gaussian::horizontal`] expects.
    /// The kernel is symmetric, so rows r ± k are added before their weight is applied.
    #[inline(always)]
    pub fn vertical(&self, rows: &[f32], width: usize, slots: &[usize], cols: Range<usize>, padded: &mut [f32]) {
        match self.radius() {
            2 => self.vertical_with(2, rows, width, slots, cols, padded),
            3 => self.vertical_with(3, rows, width, slots, cols, padded),
            4 => self.vertical_with(4, rows, width, slots, cols, padded),
            r => self.vertical_with(r, rows, width, slots, cols, padded),
        }
    }

    /// [`Gaussian::vertical`] with the radius `r` as an argument: called with a constant, the
    /// tap loops unroll and each tap's row is found once per call.
    #[inline(always)]
    fn vertical_with(
        &self,
        r: usize,
        rows: &[f32],
        width: usize,
        slots: &[usize],
        cols: Range<usize>,
        padded: &mut [f32],
    ) {
        let w = &self.weights[..2 * r + 1];
        let find = |k: usize| &rows[slots[k] * width..][..width];
        // The kernel's rows found before the column loop (up to the unrolled radii).
        let mut found = [&rows[..0]; 2 * UNROLLED_RADIUS + 1];
        let early = r <= UNROLLED_RADIUS;
        if early {
            for (k, f) in found.iter_mut().enumerate().take(2 * r + 1) {
                *f = find(k);
            }
        }
        let row = |k: usize| if early { found[k] } else { find(k) };
        let mut c = cols.start;
        while c + LANES <= cols.end {
            let centre: &[f32; LANES] = row(r)[c..c + LANES].try_into().unwrap();
            let mut acc = centre.map(|v| w[r] * v);
            for k in 1..=r {
                let above: &[f32; LANES] = row(r - k)[c..c + LANES].try_into().unwrap();
                let below: &[f32; LANES] = row(r + k)[c..c + LANES].try_into().unwrap();
                for j in 0..LANES {
                    acc[j] += w[r + k] * (above[j] + below[j]);
                }
            }
            padded[r + c..r + c + LANES].copy_from_slice(&acc);
            c += LANES;
        }
        for c in c..cols.end {
            let mut acc = w[r] * row(r)[c];
            for k in 1..=r {
                acc += w[r + k] * (row(r - k)[c] + row(r + k)[c]);
            }
            padded[r + c] = acc;
        }
        if cols.start == 0 && !cols.is_empty() {
            let v = padded[r];
            padded[..r].fill(v);
        }
        if cols.end == width && !cols.is_empty() {
            let v = padded[r + width - 1];
            padded[r + width..].fill(v);
        }
    }

    /// The horizontal pass for columns `cols` of one row: `out[c]` = Σ_k w_k ·
    /// `padded[c + k]`, `padded` holding the row at offset `radius` (from
    /// [`Gaussian::vertical`], valid over `cols` widened by the radius). Symmetric likewise.
    #[inline(always)]
    pub fn horizontal(&self, padded: &[f32], cols: Range<usize>, out: &mut [f32]) {
        match self.radius() {
            2 => self.horizontal_with(2, padded, cols, out),
            3 => self.horizontal_with(3, padded, cols, out),
            4 => self.horizontal_with(4, padded, cols, out),
            r => self.horizontal_with(r, padded, cols, out),
        }
    }

    /// [`Gaussian::horizontal`] with the radius `r` as an argument, as
    /// [`Gaussian::vertical_with`].
    #[inline(always)]
    fn horizontal_with(&self, r: usize, padded: &[f32], cols: Range<usize>, out: &mut [f32]) {
        let w = &self.weights[..2 * r + 1];
        let mut c = cols.start;
        while c + LANES <= cols.end {
            let centre: &[f32; LANES] = padded[c + r..c + r + LANES].try_into().unwrap();
            let mut acc = centre.map(|v| w[r] * v);
            for k in 1..=r {
                let left: &[f32; LANES] = padded[c + r - k..c + r - k + LANES].try_into().unwrap();
                let right: &[f32; LANES] = padded[c + r + k..c + r + k + LANES].try_into().unwrap();
                for j in 0..LANES {
                    acc[j] += w[r + k] * (left[j] + right[j]);
                }
            }
            out[c..c + LANES].copy_from_slice(&acc);
            c += LANES;
        }
        for c in c..cols.end {
            let mut acc = w[r] * padded[c + r];
            for k in 1..=r {
                acc += w[r + k] * (padded[c + r - k] + padded[c + r + k]);
            }
            out[c] = acc;
        }
    }
}

/// Largest radius [`Gaussian::vertical`] and [`Gaussian::horizontal`] take as a constant.
const UNROLLED_RADIUS: usize = 4;

/// Columns processed together by the blur passes (vector width the compiler fills).
const LANES: usize = 64;

/// The sensor's grey-level response, GenICam style: output = full·(signal/full)^gamma.
/// Configured levels (`background`, `shadow`, `piston`) are output grey levels, so
/// [`Response::linear`] inverts the response to get the signal that produces them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Response {
    /// Exponent of the response curve (1 = linear).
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
