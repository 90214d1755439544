//! Exact rasterisation of a 2-D capsule (the orthographic shadow of a spherocylinder) with
//! analytic anti-aliasing from its signed distance.
//!
//! Pixel (col, row) spans [col ± 0.5] x [row ± 0.5]. Its coverage is the exact area of the
//! pixel square on the inner side of the boundary's tangent line, from the signed distance sd
//! of its centre and the boundary normal n (the distance's gradient): with a ≥ b the absolute
//! components of n, the square's extent along n is a trapezoid, so coverage is linear,
//! 0.5 − sd/a, for |sd| ≤ (a − b)/2 and quadratic in the corners out to |sd| = (a + b)/2
//! (Gupta & Sproull's area sampling of a line, in closed form). It is exact for straight edges
//! at any angle and offset, and on the 10 px caps of the paper's rods the tangent-line error is
//! O(1/R²) per pixel. Work is limited to the capsule's rows and, per row, to the span of its
//! oriented bounding rectangle widened by √2/2 px; the part of the span that lies √2/2 px
//! inside the rectangle is filled without evaluation, and the rest evaluates branch-free in
//! f32 (distance to the axis segment from the projections along and across the axis), loops
//! the compiler vectorises. Overlapping shadows combine by maximum coverage (opaque rods: a
//! union).

/// A capsule in pixel coordinates: the segment `a`–`b` widened by `radius`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    /// One end of the segment, px (col, row).
    pub a: [f64; 2],
    /// The other end, px.
    pub b: [f64; 2],
    /// Half-width, px.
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

    /// The rows (fractional) between which the capsule's coverage can be positive: its
    /// vertical extent widened by √2/2 px.
    #[inline(always)]
    pub fn row_extent(&self) -> (f64, f64) {
        let reach = self.radius + std::f64::consts::FRAC_1_SQRT_2;
        (self.a[1].min(self.b[1]) - reach, self.a[1].max(self.b[1]) + reach)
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
        self.rasterise_rows(coverage, width, 0..coverage.len() / width);
    }

    /// The rows `rows` of the capsule's coverage as [`Capsule::rasterise_union`] draws them
    /// into a `width`-wide image, drawn into `band`, which holds those rows (row
    /// `rows.start` first). Every row is computed on its own, so drawing an image band by
    /// band gives the same pixels as drawing it whole.
    #[inline(always)]
    pub fn rasterise_rows(&self, band: &mut [f32], width: usize, rows: std::ops::Range<usize>) {
        let height = rows.end;
        let len = self.length();
        let (ux, uy) =
            if len > 0.0 { ((self.b[0] - self.a[0]) / len, (self.b[1] - self.a[1]) / len) } else { (1.0, 0.0) };
        let (nx, ny) = (-uy, ux);
        let (inv_ux, inv_nx) = (1.0 / ux, 1.0 / nx);
        let reach = self.radius + std::f64::consts::FRAC_1_SQRT_2;
        let inner = self.radius - std::f64::consts::FRAC_1_SQRT_2;
        let (top, bottom) = self.row_extent();
        let r0 = top.ceil().max(rows.start as f64);
        let r1 = bottom.floor().min(height as f64 - 1.0);
        if r0 > r1 {
            return;
        }
        let ramp = Edge { len: len as f32, radius: self.radius as f32, ux: ux as f32, uy: uy as f32 };
        let last_col = width as f64 - 1.0;
        let (r0, r1) = (r0 as usize, r1 as usize);
        // The rows' spans are computed ROW_LANES rows at a time (the same f64 operations
        // per row), then drawn row by row.
        for first in (r0..=r1).step_by(ROW_LANES) {
            let qy: [f64; ROW_LANES] = std::array::from_fn(|j| (first + j) as f64 - self.a[1]);
            // across(x) = nx·x + kn and along(x) = ux·x + ku, x the column.
            let kn = qy.map(|q| q * ny - self.a[0] * nx);
            let ku = qy.map(|q| q * uy - self.a[0] * ux);
            // Columns with positive coverage lie where |across| < reach and
            // −reach < along < len + reach.
            let span = clip_rows(([0.0; ROW_LANES], [last_col; ROW_LANES]), nx, inv_nx, kn, -reach, reach);
            let (lo, hi) = clip_rows(span, ux, inv_ux, ku, -reach, len + reach);
            let (c0, c1) = (lo.map(f64::ceil), hi.map(f64::floor));
            // Columns with |across| ≤ r − √2/2 and 0 ≤ along ≤ len have coverage 1.
            let full = clip_rows((c0, c1), nx, inv_nx, kn, -inner, inner);
            let (f0, f1) = clip_rows(full, ux, inv_ux, ku, 0.0, len);
            let (f0, f1) = (f0.map(f64::ceil), f1.map(f64::floor));
            for j in 0..ROW_LANES.min(r1 + 1 - first) {
                // Empty spans stay empty through the clips (lo > hi, or infinite bounds).
                if !(lo[j] <= hi[j] && c0[j] <= c1[j]) {
                    continue;
                }
                let row = first + j;
                let line = &mut band[(row - rows.start) * width..(row - rows.start + 1) * width];
                let (along0, across0) = ((qy[j] * uy) as f32, (qy[j] * ny) as f32);
                let (c0, c1) = (c0[j] as usize, c1[j] as usize);
                if inner > 0.0 && f0[j] <= f1[j] {
                    let (f0, f1) = (f0[j] as usize, f1[j] as usize);
                    ramp.draw(&mut line[c0..f0], (c0 as f64 - self.a[0]) as f32, along0, across0);
                    line[f0..=f1].fill(1.0);
                    ramp.draw(&mut line[f1 + 1..=c1], (f1 as f64 + 1.0 - self.a[0]) as f32, along0, across0);
                } else {
                    ramp.draw(&mut line[c0..=c1], (c0 as f64 - self.a[0]) as f32, along0, across0);
                }
            }
        }
    }
}

/// Rows whose spans [`Capsule::rasterise_rows`] computes together.
const ROW_LANES: usize = 8;

/// Narrows each of [`ROW_LANES`] rows' `span` to the x where lo ≤ coef·x + k ≤ hi (`inv` =
/// 1/coef, `k` per row). An empty span comes out as lo > hi (∞ and −∞ where coef = 0 and k
/// is outside [lo, hi]) and stays empty when narrowed again.
#[inline(always)]
fn clip_rows(
    span: ([f64; ROW_LANES], [f64; ROW_LANES]),
    coef: f64,
    inv: f64,
    k: [f64; ROW_LANES],
    lo: f64,
    hi: f64,
) -> ([f64; ROW_LANES], [f64; ROW_LANES]) {
    let (mut s0, mut s1) = span;
    for j in 0..ROW_LANES {
        let (a, b) = if coef > 0.0 {
            ((lo - k[j]) * inv, (hi - k[j]) * inv)
        } else if coef < 0.0 {
            ((hi - k[j]) * inv, (lo - k[j]) * inv)
        } else if lo <= k[j] && k[j] <= hi {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            (f64::INFINITY, f64::NEG_INFINITY)
        };
        (s0[j], s1[j]) = (s0[j].max(a), s1[j].min(b));
    }
    (s0, s1)
}

/// The anti-aliased boundary of one capsule along a row, in f32 relative to the end `a`.
struct Edge {
    len: f32,
    radius: f32,
    ux: f32,
    uy: f32,
}

impl Edge {
    /// Exact box-filter coverage of each pixel of `run` by the half-plane tangent to the
    /// capsule at its nearest boundary point, drawn as a union; `qx0` is the first pixel's
    /// column minus a's, `along0` and `across0` the row's offsets along and across the axis.
    /// Runs are short (a pixel or two each side of a row), so they are computed 8 lanes at a
    /// time whatever their length and only the run's pixels are stored.
    #[inline(always)]
    fn draw(&self, run: &mut [f32], qx0: f32, along0: f32, across0: f32) {
        for (k, chunk) in run.chunks_mut(EDGE_LANES).enumerate() {
            let first = qx0 + (k * EDGE_LANES) as f32;
            let mut c = [0f32; EDGE_LANES];
            for (j, v) in c.iter_mut().enumerate() {
                *v = self.coverage(first + j as f32, along0, across0);
            }
            for (dst, &v) in chunk.iter_mut().zip(&c) {
                *dst = larger(*dst, v);
            }
        }
    }

    /// The coverage of the pixel at `qx` columns from a, on the row with offsets `along0`
    /// and `across0`.
    #[inline(always)]
    fn coverage(&self, qx: f32, along0: f32, across0: f32) -> f32 {
        let (ux, uy) = (self.ux, self.uy);
        let along = qx * ux + along0;
        let across = qx * -uy + across0;
        let beyond = along - smaller(larger(along, 0.0), self.len);
        let d = (across * across + beyond * beyond).sqrt();
        let t = self.radius - d;
        // The boundary normal in image axes, |components| sorted: a ≥ b, a² + b² = 1.
        let inv_d = 1.0 / larger(d, 1e-6);
        let gx = ((beyond * ux - across * uy) * inv_d).abs();
        let gy = ((beyond * uy + across * ux) * inv_d).abs();
        let (a, b) = (larger(gx, gy), smaller(gx, gy));
        let (half, flat) = (0.5 * (a + b), 0.5 * (a - b));
        let at = t.abs();
        let corner = larger(half - at, 0.0);
        // 0.5 + at/a on the trapezoid's flank, 1 − corner²/2ab in its corner: one division
        // of the selected operands (the divider is what limits these loops).
        let flank = at <= flat;
        let (num, den) = if flank { (at, a) } else { (corner * corner, larger(2.0 * a * b, 1e-12)) };
        let q = num / den;
        let inside = if flank { 0.5 + q } else { 1.0 - q };
        let c = if t >= 0.0 { inside } else { 1.0 - inside };
        smaller(larger(c, 0.0), 1.0)
    }
}

/// The larger of `x` and `y` as one compare-and-select (`maxps`), where `f32::max` adds NaN
/// handling: the values here are never NaN (a NaN `x` gives `y`), and the sign of a zero
/// result does not reach the pixels (coverage multiplies a level difference that is added
/// to a positive level, and enters the edge normal only squared or under `abs`).
#[inline(always)]
fn larger(x: f32, y: f32) -> f32 {
    if x > y {
        x
    } else {
        y
    }
}

/// The smaller of `x` and `y`, as [`larger`].
#[inline(always)]
fn smaller(x: f32, y: f32) -> f32 {
    if x < y {
        x
    } else {
        y
    }
}

/// Pixels of an edge run evaluated together.
const EDGE_LANES: usize = 8;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::noise::mix64;

    /// [`Edge::coverage`] as first written, with a division in each branch.
    #[allow(clippy::manual_clamp)]
    fn coverage_two_divisions(e: &Edge, qx: f32, along0: f32, across0: f32) -> f32 {
        let along = qx * e.ux + along0;
        let across = qx * -e.uy + across0;
        let beyond = along - along.max(0.0).min(e.len);
        let d = (across * across + beyond * beyond).sqrt();
        let t = e.radius - d;
        let inv_d = 1.0 / larger(d, 1e-6);
        let gx = ((beyond * e.ux - across * e.uy) * inv_d).abs();
        let gy = ((beyond * e.uy + across * e.ux) * inv_d).abs();
        let (a, b) = (larger(gx, gy), smaller(gx, gy));
        let (half, flat) = (0.5 * (a + b), 0.5 * (a - b));
        let at = t.abs();
        let corner = larger(half - at, 0.0);
        let inside = if at <= flat { 0.5 + at / a } else { 1.0 - corner * corner / (2.0 * a * b).max(1e-12) };
        let c = if t >= 0.0 { inside } else { 1.0 - inside };
        c.max(0.0).min(1.0)
    }

    /// The one-division coverage is bit for bit the two-division one, over pixels around
    /// capsules of every orientation (axis-aligned ones included).
    #[test]
    fn coverage_matches_the_two_division_form() {
        let mut state = 1u64;
        let mut unit = || {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            (mix64(state) >> 40) as f32 / (1u64 << 24) as f32
        };
        let mut partial = 0;
        for i in 0..2000 {
            let angle = if i % 10 == 0 { (i / 10 % 4) as f32 * std::f32::consts::FRAC_PI_2 } else { 6.3 * unit() };
            let e = Edge { len: 40.0 * unit(), radius: 1.0 + 10.0 * unit(), ux: angle.cos(), uy: angle.sin() };
            let (along0, across0) = (30.0 * unit() - 15.0, 30.0 * unit() - 15.0);
            for k in 0..64 {
                let qx = k as f32 - 32.0 + unit();
                let c = e.coverage(qx, along0, across0);
                assert_eq!(c.to_bits(), coverage_two_divisions(&e, qx, along0, across0).to_bits());
                partial += (c > 0.0 && c < 1.0) as usize;
            }
        }
        assert!(partial > 2000, "partly covered pixels are exercised ({partial})");
    }
}
