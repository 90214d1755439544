//! Exact rasterisation of a 2-D capsule (the orthographic shadow of a spherocylinder) with
//! analytic anti-aliasing from its signed distance.
//!
//! Pixel (col, row) has its centre at (col, row). A pixel's coverage is
//! clamp(0.5 − sd, 0, 1), sd being the signed distance from its centre to the capsule's
//! boundary: a one-pixel ramp that integrates to the exact area across a straight edge at any
//! offset (the residue on a curved edge of radius R is 2π/24 px² per full turn, independent of
//! R). Work is limited to the capsule's rows and, per row, to the span of its oriented
//! bounding rectangle widened by half a pixel; there each pixel evaluates sd branch-free in
//! f32 (the distance to the axis segment from its projections along and across the axis), a
//! loop the compiler vectorises. Overlapping shadows combine by maximum coverage (opaque
//! rods: a union).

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
        std::f64::consts::PI * self.radius * self.radius + 2.0 * self.radius * self.length()
    }

    /// Length of the axis segment.
    pub fn length(&self) -> f64 {
        let (dx, dy) = (self.b[0] - self.a[0], self.b[1] - self.a[1]);
        (dx * dx + dy * dy).sqrt()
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

    /// Draws the capsule's coverage into the row-major `width`-wide `coverage` buffer as a
    /// union (per-pixel maximum).
    #[inline(always)]
    pub fn rasterise_union(&self, coverage: &mut [f32], width: usize) {
        if width == 0 {
            return;
        }
        let height = coverage.len() / width;
        let len = self.length();
        let (ux, uy) = if len > 0.0 {
            ((self.b[0] - self.a[0]) / len, (self.b[1] - self.a[1]) / len)
        } else {
            (1.0, 0.0)
        };
        let (nx, ny) = (-uy, ux);
        let reach = self.radius + 0.5;
        let r0 = (self.a[1].min(self.b[1]) - reach).ceil().max(0.0);
        let r1 = (self.a[1].max(self.b[1]) + reach).floor().min(height as f64 - 1.0);
        if r0 > r1 {
            return;
        }
        let (len32, reach32) = (len as f32, reach as f32);
        let (ux32, nx32) = (ux as f32, nx as f32);
        let last_col = width as f64 - 1.0;
        for row in r0 as usize..=r1 as usize {
            let qy = row as f64 - self.a[1];
            // Columns where |across| ≤ reach and −reach ≤ along ≤ len + reach, with
            // across(x) = (x − ax)·nx + qy·ny and along(x) = (x − ax)·ux + qy·uy.
            let span = clip((0.0, last_col), nx, qy * ny - self.a[0] * nx, -reach, reach)
                .and_then(|s| clip(s, ux, qy * uy - self.a[0] * ux, -reach, len + reach));
            let Some((lo, hi)) = span else { continue };
            let (c0, c1) = (lo.ceil(), hi.floor());
            if c0 > c1 {
                continue;
            }
            let qx0 = (c0 - self.a[0]) as f32;
            let (along0, across0) = ((qy * uy) as f32, (qy * ny) as f32);
            let line = &mut coverage[row * width + c0 as usize..=row * width + c1 as usize];
            for (i, dst) in line.iter_mut().enumerate() {
                let qx = qx0 + i as f32;
                let along = qx * ux32 + along0;
                let across = qx * nx32 + across0;
                let beyond = along - along.max(0.0).min(len32);
                let d = (across * across + beyond * beyond).sqrt();
                *dst = dst.max((reach32 - d).max(0.0).min(1.0));
            }
        }
    }
}

/// Narrows `span` to the x where lo ≤ coef·x + k ≤ hi, or None when that is empty.
#[inline(always)]
fn clip(span: (f64, f64), coef: f64, k: f64, lo: f64, hi: f64) -> Option<(f64, f64)> {
    let (a, b) = if coef > 0.0 {
        ((lo - k) / coef, (hi - k) / coef)
    } else if coef < 0.0 {
        ((hi - k) / coef, (lo - k) / coef)
    } else if (lo..=hi).contains(&k) {
        return Some(span);
    } else {
        return None;
    };
    let (s0, s1) = (span.0.max(a), span.1.min(b));
    (s0 <= s1).then_some((s0, s1))
}
