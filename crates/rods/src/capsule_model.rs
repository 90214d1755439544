//! The shadow of one rod as the fit sees it: a capsule (centre, in-plane angle, half-length
//! of the axis segment, fixed radius) whose edge is a smooth step of the signed distance, and
//! the derivatives of that distance with respect to the four parameters.
//!
//! Signed distance of pixel p: t = clamp((p − c)·u, −h, h), q = p − c − t·u,
//! sd = |q| − r, with u = (cos θ, sin θ). With n = q/|q|: ∂sd/∂c = −n,
//! ∂sd/∂θ = −t (n·u⊥), ∂sd/∂h = −sign(t)(n·u) where the clamp is active and 0 inside.
//! The edge profile is the cubic smoothstep of half-width `w` (coverage 1 inside, 0
//! outside), whose slope at the edge, 0.75/w, matches a Gaussian-blurred step of standard
//! deviation w/1.88.

/// One rod's shadow parameters in pixels: centre (col, row), in-plane angle θ of the axis
/// (rad, from +col towards +row, defined mod π) and half-length of the projected axis segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RodShape {
    /// Centre of the projected axis (the projection of the rod's centre), (col, row) px.
    pub centre: [f64; 2],
    /// In-plane angle of the axis, rad, from +col towards +row; θ and θ + π are the same rod.
    pub theta: f64,
    /// Half-length of the projected axis segment (between the cap centres), px.
    pub half_length: f64,
}

/// The rod-independent part of the model: radius and edge half-width, px.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeModel {
    /// Shadow radius (half the rod diameter), px.
    pub radius: f64,
    /// Half-width `w` of the smoothstep edge, px: coverage goes from 1 at sd = −w to 0 at w.
    pub half_width: f64,
}

impl EdgeModel {
    /// The edge half-width for a Gaussian blur of `blur_sigma_px` on box-filtered pixels.
    pub fn for_blur(radius: f64, blur_sigma_px: f64) -> EdgeModel {
        EdgeModel { radius, half_width: 1.88 * (blur_sigma_px * blur_sigma_px + 1.0 / 12.0).sqrt() }
    }

    /// Coverage for signed distance `sd` and its derivative d coverage / d sd.
    #[inline(always)]
    pub fn step(&self, sd: f32) -> (f32, f32) {
        let w = self.half_width as f32;
        let t = ((w - sd) / (2.0 * w)).clamp(0.0, 1.0);
        (t * t * (3.0 - 2.0 * t), -3.0 * t * (1.0 - t) / w)
    }
}

/// A [`RodShape`] prepared for evaluation at many pixels.
#[derive(Debug, Clone, Copy)]
pub struct Evaluator {
    c: [f32; 2],
    u: [f32; 2],
    h: f32,
    r: f32,
}

/// Signed distance of one pixel and its gradient with respect to (cx, cy, θ, h).
#[derive(Debug, Clone, Copy)]
pub struct Distance {
    /// Signed distance to the capsule's surface, px (negative inside).
    pub sd: f32,
    /// ∂sd/∂(cx, cy, θ, h): px/px, px/px, px/rad, px/px.
    pub grad: [f32; 4],
}

impl Evaluator {
    /// `s` with the radius of `m`, its axis direction precomputed, in f32.
    pub fn new(s: &RodShape, m: &EdgeModel) -> Evaluator {
        Evaluator {
            c: [s.centre[0] as f32, s.centre[1] as f32],
            u: [s.theta.cos() as f32, s.theta.sin() as f32],
            h: s.half_length as f32,
            r: m.radius as f32,
        }
    }

    /// Signed distance of pixel centre (col, row).
    #[inline(always)]
    pub fn sd(&self, col: f32, row: f32) -> f32 {
        let (px, py) = (col - self.c[0], row - self.c[1]);
        let t = (px * self.u[0] + py * self.u[1]).clamp(-self.h, self.h);
        let (qx, qy) = (px - t * self.u[0], py - t * self.u[1]);
        (qx * qx + qy * qy).sqrt() - self.r
    }

    /// Signed distance of pixel centre (col, row) with its parameter gradient.
    #[inline(always)]
    pub fn sd_grad(&self, col: f32, row: f32) -> Distance {
        let (px, py) = (col - self.c[0], row - self.c[1]);
        let along = px * self.u[0] + py * self.u[1];
        let t = along.clamp(-self.h, self.h);
        let (qx, qy) = (px - t * self.u[0], py - t * self.u[1]);
        let d = (qx * qx + qy * qy).sqrt();
        // Both branches are computed and one is selected, so that lanes of pixels vectorise.
        let (nx, ny) = (qx / d, qy / d);
        let (nx, ny) = if d > 1e-6 { (nx, ny) } else { (0.0, 0.0) };
        let n_perp = -nx * self.u[1] + ny * self.u[0];
        let n_along = nx * self.u[0] + ny * self.u[1];
        let dh = if along > self.h {
            -n_along
        } else if along < -self.h {
            n_along
        } else {
            0.0
        };
        Distance { sd: d - self.r, grad: [-nx, -ny, -t * n_perp, dh] }
    }
}

impl RodShape {
    /// The two ends of the projected axis segment.
    pub fn ends(&self) -> [[f64; 2]; 2] {
        let (ux, uy) = (self.theta.cos() * self.half_length, self.theta.sin() * self.half_length);
        [[self.centre[0] - ux, self.centre[1] - uy], [self.centre[0] + ux, self.centre[1] + uy]]
    }

    /// Pixel rows and columns (inclusive start, exclusive end) within `reach` px of the
    /// segment, clipped to a `width` x `height` image; `None` when nothing is inside.
    pub fn bounds(&self, reach: f64, width: usize, height: usize) -> Option<([usize; 2], [usize; 2])> {
        let [a, b] = self.ends();
        let c0 = (a[0].min(b[0]) - reach).floor().max(0.0);
        let c1 = (a[0].max(b[0]) + reach).ceil().min(width as f64 - 1.0);
        let r0 = (a[1].min(b[1]) - reach).floor().max(0.0);
        let r1 = (a[1].max(b[1]) + reach).ceil().min(height as f64 - 1.0);
        if !(c0 <= c1 && r0 <= r1) {
            return None;
        }
        Some(([c0 as usize, c1 as usize + 1], [r0 as usize, r1 as usize + 1]))
    }
}

/// A [`RodShape`] prepared for slicing into pixel rows.
#[derive(Debug, Clone, Copy)]
pub struct RowSpans {
    ends: [[f64; 2]; 2],
    centre: [f64; 2],
    u: [f64; 2],
    /// 1 / u, for the slabs' bounds (a product instead of a quotient: the bounds move by
    /// rounding only, far less than the band's margin).
    inv_u: [f64; 2],
    half_length: f64,
}

impl RowSpans {
    /// The segment ends, centre and axis direction of `s`, precomputed.
    pub fn new(s: &RodShape) -> RowSpans {
        let u = [s.theta.cos(), s.theta.sin()];
        RowSpans { ends: s.ends(), centre: s.centre, u, inv_u: u.map(|v| 1.0 / v), half_length: s.half_length }
    }

    /// The columns `x` at which pixel centre (x, `y`) lies within `rho` of the axis segment,
    /// as [first, last] bounds: one interval, as the capsule is convex (the union of the
    /// rectangle along the segment and the discs at its ends); `None` where the row misses it.
    #[inline(always)]
    pub fn at(&self, y: f64, rho: f64) -> Option<[f64; 2]> {
        if rho <= 0.0 {
            return None;
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for e in self.ends {
            let dy = y - e[1];
            if dy.abs() <= rho {
                let s = (rho * rho - dy * dy).sqrt();
                (lo, hi) = (lo.min(e[0] - s), hi.max(e[0] + s));
            }
        }
        // The rectangle: |(p − c)·u| ≤ h and |(p − c)·u⊥| ≤ rho, each a slab in x.
        let ([ux, uy], [inv_ux, inv_uy]) = (self.u, self.inv_u);
        let dy = y - self.centre[1];
        #[inline(always)]
        fn slab(a: f64, inv_a: f64, b: f64, half: f64) -> Option<[f64; 2]> {
            if a.abs() < 1e-12 {
                return (b.abs() <= half).then_some([f64::NEG_INFINITY, f64::INFINITY]);
            }
            let (x0, x1) = ((-half - b) * inv_a, (half - b) * inv_a);
            Some([x0.min(x1), x0.max(x1)])
        }
        if let (Some(a), Some(b)) = (slab(ux, inv_ux, dy * uy, self.half_length), slab(-uy, -inv_uy, dy * ux, rho)) {
            let (l, r) = (a[0].max(b[0]), a[1].min(b[1]));
            if l <= r {
                (lo, hi) = (lo.min(self.centre[0] + l), hi.max(self.centre[0] + r));
            }
        }
        (lo <= hi).then_some([lo, hi])
    }
}

/// The in-plane angle difference `b − a` wrapped into (−π/2, π/2]: rod axes have no sign.
pub fn angle_difference(a: f64, b: f64) -> f64 {
    use std::f64::consts::PI;
    let d = (b - a).rem_euclid(PI);
    if d > PI / 2.0 {
        d - PI
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_matches_finite_differences() {
        let m = EdgeModel { radius: 10.0, half_width: 2.0 };
        let s = RodShape { centre: [50.3, 40.7], theta: 0.6, half_length: 18.0 };
        let eps = 1e-3;
        for &(col, row) in &[(70.0f32, 60.0f32), (52.0, 30.0), (30.0, 35.0), (66.0, 41.0)] {
            let g = Evaluator::new(&s, &m).sd_grad(col, row).grad;
            let bump = |k: usize| {
                let mut p = s;
                match k {
                    0 => p.centre[0] += eps,
                    1 => p.centre[1] += eps,
                    2 => p.theta += eps,
                    _ => p.half_length += eps,
                }
                (Evaluator::new(&p, &m).sd(col, row) as f64 - Evaluator::new(&s, &m).sd(col, row) as f64) / eps
            };
            for (k, gk) in g.iter().enumerate() {
                assert!((bump(k) - *gk as f64).abs() < 2e-2, "d sd / d p{k} at ({col}, {row}): {} vs {gk}", bump(k));
            }
        }
    }

    #[test]
    fn row_spans_bound_the_pixels_within_reach() {
        for &(theta, h) in &[(0.0, 18.0), (0.6, 18.0), (std::f64::consts::FRAC_PI_2, 12.0), (2.3, 0.0), (1.1, 25.0)] {
            let s = RodShape { centre: [50.3, 40.7], theta, half_length: h };
            let spans = RowSpans::new(&s);
            let ev = Evaluator::new(&s, &EdgeModel { radius: 0.0, half_width: 1.0 });
            for rho in [4.0, 10.5] {
                for row in 0..90 {
                    let span = spans.at(row as f64, rho);
                    for col in 0..110 {
                        let d = ev.sd(col as f32, row as f32) as f64;
                        let within = span.is_some_and(|[a, b]| a <= col as f64 && col as f64 <= b);
                        if (d - rho).abs() > 1e-3 {
                            assert_eq!(within, d < rho, "theta {theta}, rho {rho}: ({col}, {row}) at distance {d}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn angles_wrap_modulo_pi() {
        use std::f64::consts::PI;
        assert!((angle_difference(0.1, PI - 0.1) + 0.2).abs() < 1e-12);
        assert!((angle_difference(PI - 0.1, 0.1) - 0.2).abs() < 1e-12);
        assert!((angle_difference(0.3, 0.5) - 0.2).abs() < 1e-12);
    }
}
