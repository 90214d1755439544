//! Test images: anti-aliased dark capsules and discs on a bright back-light.
#![allow(dead_code)] // each test binary uses a different part

use rand::Rng;

/// Shadow coverage in [0, 1] per pixel; overlapping shadows take the larger coverage.
pub struct Canvas {
    pub width: usize,
    pub height: usize,
    pub cov: Vec<f32>,
}

impl Canvas {
    pub fn new(width: usize, height: usize) -> Canvas {
        Canvas { width, height, cov: vec![0.0; width * height] }
    }

    /// A capsule: the points within `r` px of the segment (x0, y0)-(x1, y1) (pixel
    /// coordinates, centre of pixel (c, r) at (c, r)); coverage ramps over one pixel.
    pub fn capsule(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, r: f64) {
        let (c0, c1) = (
            (x0.min(x1) - r - 1.0).floor().max(0.0) as usize,
            ((x0.max(x1) + r + 1.0).ceil() as usize).min(self.width - 1),
        );
        let (r0, r1) = (
            (y0.min(y1) - r - 1.0).floor().max(0.0) as usize,
            ((y0.max(y1) + r + 1.0).ceil() as usize).min(self.height - 1),
        );
        let (dx, dy) = (x1 - x0, y1 - y0);
        let len2 = dx * dx + dy * dy;
        for row in r0..=r1 {
            for col in c0..=c1 {
                let (px, py) = (col as f64 - x0, row as f64 - y0);
                let t = if len2 > 0.0 { ((px * dx + py * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
                let d = ((px - t * dx).powi(2) + (py - t * dy).powi(2)).sqrt();
                let c = (r + 0.5 - d).clamp(0.0, 1.0) as f32;
                let p = &mut self.cov[row * self.width + col];
                *p = p.max(c);
            }
        }
    }

    pub fn disc(&mut self, x: f64, y: f64, r: f64) {
        self.capsule(x, y, x, y, r);
    }

    /// Pixels covered at least half: the mask a mid-level threshold should give.
    pub fn covered(&self) -> usize {
        self.cov.iter().filter(|&&c| c >= 0.5).count()
    }

    /// Grey image: background `bg`, full shadow `shadow`, Gaussian noise `sigma`.
    pub fn to_u8(&self, bg: f64, shadow: f64, sigma: f64, rng: &mut impl Rng) -> Vec<u8> {
        self.cov
            .iter()
            .map(|&c| {
                let noise = if sigma > 0.0 { sigma * gauss(rng) } else { 0.0 };
                (bg - (bg - shadow) * c as f64 + noise).round().clamp(0.0, 255.0) as u8
            })
            .collect()
    }
}

/// A standard normal deviate (Box–Muller).
pub fn gauss(rng: &mut impl Rng) -> f64 {
    let u: f64 = rng.random_range(f64::EPSILON..1.0);
    let v: f64 = rng.random();
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

/// A paper-like camera: 1024 x 900 px, 20 px/mm, centre at the image centre.
pub fn camera() -> config::Camera {
    config::Camera::default()
}

/// A rod's shadow: segment end points and radius, px.
#[derive(Debug, Clone, Copy)]
pub struct Rod {
    pub x_mm: f64,
    pub seg: [f64; 4],
    pub r: f64,
}

impl Rod {
    /// Pixels of this rod alone covered at least half, inside the window `rows` x `cols`.
    pub fn pixels_in(&self, rows: std::ops::Range<usize>, cols: std::ops::Range<usize>) -> usize {
        let [x0, y0, x1, y1] = self.seg;
        let (dx, dy) = (x1 - x0, y1 - y0);
        let len2 = dx * dx + dy * dy;
        let mut n = 0;
        let c0 = ((x0.min(x1) - self.r - 1.0).floor().max(cols.start as f64)) as usize;
        let c1 = ((x0.max(x1) + self.r + 1.0).ceil().min(cols.end as f64)) as usize;
        let r0 = ((y0.min(y1) - self.r - 1.0).floor().max(rows.start as f64)) as usize;
        let r1 = ((y0.max(y1) + self.r + 1.0).ceil().min(rows.end as f64)) as usize;
        for row in r0..r1.max(r0) {
            for col in c0..c1.max(c0) {
                let (px, py) = (col as f64 - x0, row as f64 - y0);
                let t = if len2 > 0.0 { ((px * dx + py * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
                let d = ((px - t * dx).powi(2) + (py - t * dy).powi(2)).sqrt();
                n += (self.r + 0.5 - d >= 0.5) as usize;
            }
        }
        n
    }
}

/// `n` rods of 3 mm x 1 mm at random in the projection (centre x within `x_mm`, the other
/// coordinate within `y_mm`), in-plane orientation random; draws them and returns them.
pub fn random_rods(
    canvas: &mut Canvas,
    cam: &config::Camera,
    n: usize,
    x_mm: (f64, f64),
    y_mm: (f64, f64),
    rng: &mut impl Rng,
) -> Vec<Rod> {
    let xs: Vec<f64> = (0..n).map(|_| rng.random_range(x_mm.0..x_mm.1)).collect();
    rods_at(canvas, cam, &xs, y_mm, rng)
}

/// Rods of 3 mm x 1 mm with centres at `xs` (mm), the other coordinate uniform in `y_mm`,
/// in-plane orientation random; draws them and returns them.
pub fn rods_at(
    canvas: &mut Canvas,
    cam: &config::Camera,
    xs: &[f64],
    y_mm: (f64, f64),
    rng: &mut impl Rng,
) -> Vec<Rod> {
    let [cx, cy] = cam.center();
    let s = cam.px_per_mm;
    xs.iter()
        .map(|&x| {
            let y = rng.random_range(y_mm.0..y_mm.1);
            let th: f64 = rng.random_range(0.0..std::f64::consts::PI);
            let (ux, uy) = (th.cos(), th.sin());
            let h = 1.0 * s; // half segment: (3 - 1)/2 mm
            let (px, py) = (cx + x * s, cy + y * s);
            let seg = [px - h * ux, py - h * uy, px + h * ux, py + h * uy];
            canvas.capsule(seg[0], seg[1], seg[2], seg[3], 0.5 * s);
            Rod { x_mm: x, seg, r: 0.5 * s }
        })
        .collect()
}
