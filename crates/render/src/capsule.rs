//! Exact rasterisation of a 2-D capsule (the orthographic shadow of a spherocylinder) with
//! analytic anti-aliasing from its signed distance.
//!
//! Pixel (col, row) has its centre at (col, row). A pixel's coverage is
//! clamp(0.5 − sd, 0, 1), sd being the signed distance from its centre to the capsule's
//! boundary: a one-pixel ramp that integrates to the exact area across a straight edge at any
//! offset (the residue on a curved edge of radius R is 2π/24 px² per full turn, independent of
//! R). Work is limited to the capsule's rows and, per row, to the span that the capsule widened
//! by half a pixel covers: interior pixels are filled without a distance evaluation, and only
//! the ≈ 1-pixel boundary band evaluates sd. Overlapping shadows combine by maximum coverage
//! (opaque rods: a union).

/// A capsule in pixel coordinates: the segment `a`–`b` widened by `radius`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    pub a: [f64; 2],
    pub b: [f64; 2],
    pub radius: f64,
}

impl Capsule {
    /// Exact area: π r² + 2 r |b − a|.
    pub fn area(&self) -> f64 {
        let len = (self.b[0] - self.a[0]).hypot(self.b[1] - self.a[1]);
        std::f64::consts::PI * self.radius * self.radius + 2.0 * self.radius * len
    }

    /// Distance from `p` to the segment a–b.
    pub fn segment_distance(&self, p: [f64; 2]) -> f64 {
        let (dx, dy) = (self.b[0] - self.a[0], self.b[1] - self.a[1]);
        let (px, py) = (p[0] - self.a[0], p[1] - self.a[1]);
        let len2 = dx * dx + dy * dy;
        let t = if len2 > 0.0 { ((px * dx + py * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
        (px - t * dx).hypot(py - t * dy)
    }

    /// Signed distance from `p` to the boundary (negative inside).
    pub fn signed_distance(&self, p: [f64; 2]) -> f64 {
        self.segment_distance(p) - self.radius
    }

    /// The x-interval where the horizontal line at `y` meets the capsule with radius `rho`
    /// around the same segment, or None. The capsule is convex and the union of two discs and
    /// a rectangle, so the interval is the hull of the three pieces' intervals.
    pub fn row_span(&self, y: f64, rho: f64) -> Option<(f64, f64)> {
        if rho <= 0.0 {
            return None;
        }
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for c in [self.a, self.b] {
            let dy = y - c[1];
            let h2 = rho * rho - dy * dy;
            if h2 >= 0.0 {
                let h = h2.sqrt();
                lo = lo.min(c[0] - h);
                hi = hi.max(c[0] + h);
            }
        }
        let (dx, dy) = (self.b[0] - self.a[0], self.b[1] - self.a[1]);
        let len = dx.hypot(dy);
        if len > 0.0 {
            let (nx, ny) = (-dy / len * rho, dx / len * rho);
            let quad = [
                [self.a[0] + nx, self.a[1] + ny],
                [self.b[0] + nx, self.b[1] + ny],
                [self.b[0] - nx, self.b[1] - ny],
                [self.a[0] - nx, self.a[1] - ny],
            ];
            for i in 0..4 {
                let (p, q) = (quad[i], quad[(i + 1) % 4]);
                if (p[1] - y) * (q[1] - y) <= 0.0 && p[1] != q[1] {
                    let x = p[0] + (y - p[1]) / (q[1] - p[1]) * (q[0] - p[0]);
                    lo = lo.min(x);
                    hi = hi.max(x);
                }
            }
        }
        (lo <= hi).then_some((lo, hi))
    }

    /// Draws the capsule's coverage into the row-major `width`-wide `coverage` buffer as a
    /// union (per-pixel maximum), touching only pixels whose coverage is positive.
    pub fn rasterise_union(&self, coverage: &mut [f32], width: usize) {
        let height = coverage.len() / width;
        let outer = self.radius + 0.5;
        let inner = self.radius - 0.5;
        let y_min = self.a[1].min(self.b[1]) - outer;
        let y_max = self.a[1].max(self.b[1]) + outer;
        let r0 = y_min.ceil().max(0.0);
        let r1 = y_max.floor().min(height as f64 - 1.0);
        if r0 > r1 || width == 0 {
            return;
        }
        let last_col = width as f64 - 1.0;
        for row in r0 as usize..=r1 as usize {
            let y = row as f64;
            let Some((xl, xr)) = self.row_span(y, outer) else { continue };
            let c0 = xl.ceil().max(0.0);
            let c1 = xr.floor().min(last_col);
            if c0 > c1 {
                continue;
            }
            let (c0, c1) = (c0 as usize, c1 as usize);
            // Columns [f0, f1) lie inside the capsule shrunk by half a pixel: coverage 1.
            let (lo, hi) = (c0 as f64, c1 as f64 + 1.0);
            let (f0, f1) = match self.row_span(y, inner) {
                Some((il, ir)) => {
                    let f0 = il.ceil().clamp(lo, hi);
                    (f0 as usize, (ir.floor() + 1.0).clamp(f0, hi) as usize)
                }
                None => (c0, c0),
            };
            let line = &mut coverage[row * width..(row + 1) * width];
            let edge = |col: usize, dst: &mut f32| {
                let sd = self.signed_distance([col as f64, y]);
                *dst = dst.max((0.5 - sd).clamp(0.0, 1.0) as f32);
            };
            for col in c0..f0 {
                edge(col, &mut line[col]);
            }
            line[f0..f1].fill(1.0);
            for col in f1..=c1 {
                edge(col, &mut line[col]);
            }
        }
    }
}
