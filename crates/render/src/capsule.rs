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
//! inside the rectangle is filled without evaluation. Of the rest, the pixels farther than
//! √2/2 px (plus a margin for rounding) outside the capsule, whose coverage is exactly 0,
//! are skipped and those as far inside its end discs, exactly 1, filled: per row the chords
//! of the widened capsule and of the narrowed discs, 8 rows at a time. What is left, a few
//! pixels at each end of a row, evaluates branch-free in f32 (distance to the axis segment
//! from the projections along and across the axis) with the 8 rows as the vector lanes.
//! Overlapping shadows combine by maximum coverage (opaque rods: a union).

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
        // Farther than `outer` from the segment coverage is exactly 0, within `solid` exactly 1.
        let (outer, solid) = (reach + SURE_PX, inner - SURE_PX);
        // The rows' spans are computed ROW_LANES rows at a time (the same f64 operations
        // per row as before the sure sections were used), then drawn.
        for first in (r0..=r1).step_by(ROW_LANES) {
            let rows_here = ROW_LANES.min(r1 + 1 - first);
            let qy: [f64; ROW_LANES] = std::array::from_fn(|j| (first as f64 + j as f64) - self.a[1]);
            // across(x) = nx·x + kn and along(x) = ux·x + ku, x the column.
            let kn = qy.map(|q| q * ny - self.a[0] * nx);
            let ku = qy.map(|q| q * uy - self.a[0] * ux);
            // The oriented rectangle: columns with |across| < reach and
            // −reach < along < len + reach.
            let span = clip_rows(([0.0; ROW_LANES], [last_col; ROW_LANES]), nx, inv_nx, kn, -reach, reach);
            let (lo, hi) = clip_rows(span, ux, inv_ux, ku, -reach, len + reach);
            let (c0, c1) = (lo.map(f64::ceil), hi.map(f64::floor));
            // Its full span: |across| ≤ r − √2/2 and 0 ≤ along ≤ len, coverage 1.
            let full = clip_rows((c0, c1), nx, inv_nx, kn, -inner, inner);
            let (f0, f1) = clip_rows(full, ux, inv_ux, ku, 0.0, len);
            let (f0, f1) = (f0.map(f64::ceil), f1.map(f64::floor));
            // The capsule widened to `outer`, as far as it meets the rectangle: the
            // rectangle's part beside the segment (0 ≤ along ≤ len) and the end discs.
            let side = clip_rows(span, ux, inv_ux, ku, 0.0, len);
            let (disc_a, disc_b) = (chords(self.a, outer, first), chords(self.b, outer, first));
            let (sure_a, sure_b) = (chords(self.a, solid, first), chords(self.b, solid, first));
            let mut plan = RowPlan::default();
            for j in 0..ROW_LANES {
                // Empty spans stay empty through the clips (lo > hi, or infinite bounds).
                let valid = j < rows_here && lo[j] <= hi[j] && c0[j] <= c1[j];
                let side_ok = side.0[j] <= side.1[j];
                let (side_lo, side_hi) = (pick(side_ok, side.0[j], EMPTY.0), pick(side_ok, side.1[j], EMPTY.1));
                // The rectangle's run, less the pixels beyond `outer` (the hull of the
                // three parts' chords, which may only add pixels of the rectangle).
                let o0 = larger(c0[j], smaller(smaller(side_lo, disc_a.0[j]), disc_b.0[j]).ceil());
                let o1 = smaller(c1[j], larger(larger(side_hi, disc_a.1[j]), disc_b.1[j]).floor());
                let valid = valid && o0 <= o1;
                // Filled: the full span, joined by the end discs' sure chords it meets.
                let filled = inner > 0.0 && f0[j] <= f1[j];
                let (mut g0, mut g1) = (pick(filled, f0[j], EMPTY.0), pick(filled, f1[j], EMPTY.1));
                for (t0, t1) in [(sure_a.0[j], sure_a.1[j]), (sure_b.0[j], sure_b.1[j])] {
                    let (t0, t1) = (larger(t0.ceil(), o0), smaller(t1.floor(), o1));
                    let joins = t0 <= t1 && (g0 > g1 || (t0 <= g1 + 1.0 && t1 + 1.0 >= g0));
                    (g0, g1) = (pick(joins, smaller(g0, t0), g0), pick(joins, larger(g1, t1), g1));
                }
                let has_fill = valid && g0 <= g1;
                // The runs left and right of the fill; each pixel's offset from a rounds as
                // from the column its run of the rectangle starts at (c0, or f1 + 1 right of
                // the full span).
                let left_end = pick(has_fill, g0 - 1.0, o1);
                let right_start = pick(has_fill, g1 + 1.0, o1 + 1.0);
                let right_from = pick(filled, f1[j] + 1.0, c0[j]);
                // SAFETY: for a valid row these are whole numbers in [0, width] (finite: the
                // fill's ends come from the full span or the clamped chords), and 0 otherwise,
                // so they fit an i32 and convert exactly.
                let int = |v: f64| unsafe { pick(valid, v, 0.0).to_int_unchecked::<i32>() };
                plan.left.start[j] = int(o0);
                plan.left.len[j] = int(larger(left_end - o0 + 1.0, 0.0));
                plan.left.skip[j] = int(o0 - c0[j]);
                plan.left.q0[j] = (c0[j] - self.a[0]) as f32;
                plan.right.start[j] = int(right_start);
                plan.right.len[j] = int(larger(o1 - right_start + 1.0, 0.0));
                plan.right.skip[j] = int(right_start - right_from);
                plan.right.q0[j] = (right_from - self.a[0]) as f32;
                plan.fill0[j] = int(pick(has_fill, g0, 0.0));
                plan.fill1[j] = int(pick(has_fill, g1 + 1.0, 0.0));
                plan.along0[j] = (qy[j] * uy) as f32;
                plan.across0[j] = (qy[j] * ny) as f32;
            }
            plan.line = std::array::from_fn(|j| if j < rows_here { (first + j - rows.start) * width } else { 0 });
            for j in 0..rows_here {
                let line = &mut band[plan.line[j]..plan.line[j] + width];
                line[plan.fill0[j] as usize..plan.fill1[j] as usize].fill(1.0);
            }
            ramp.draw_rows(band, &plan, &plan.left);
            ramp.draw_rows(band, &plan, &plan.right);
        }
    }
}

/// `a` if `take`, else `b`: a select.
#[inline(always)]
fn pick(take: bool, a: f64, b: f64) -> f64 {
    if take {
        a
    } else {
        b
    }
}

/// The drawing of ROW_LANES rows of a capsule: per row its filled columns [fill0,
/// fill1), the edge runs left and right of them, where its line starts in the band, and its
/// offsets along and across the axis.
#[derive(Default)]
struct RowPlan {
    fill0: [i32; ROW_LANES],
    fill1: [i32; ROW_LANES],
    left: Runs,
    right: Runs,
    line: [usize; ROW_LANES],
    along0: [f32; ROW_LANES],
    across0: [f32; ROW_LANES],
}

/// One run per row: `len` pixels from column `start`, which is `skip` pixels after the
/// column at offset `q0` from a.
#[derive(Default)]
struct Runs {
    start: [i32; ROW_LANES],
    len: [i32; ROW_LANES],
    skip: [i32; ROW_LANES],
    q0: [f32; ROW_LANES],
}

/// An empty span.
const EMPTY: (f64, f64) = (f64::INFINITY, f64::NEG_INFINITY);

/// Margin of the sure sections, px: f32 rounding moves a pixel's distance from the
/// segment by less than 1e-4 px, so farther than √2/2 + `SURE_PX` inside or outside the
/// boundary (the half-diagonal of the pixel square along any normal, and the margin)
/// coverage is exactly 1 or 0.
const SURE_PX: f64 = 0.01;

/// The chords of rows `first`.. of the disc of radius `r` about `centre`: [x0, x1] per row,
/// [`EMPTY`] where the row misses it or r ≤ 0.
#[inline(always)]
fn chords(centre: [f64; 2], r: f64, first: usize) -> ([f64; ROW_LANES], [f64; ROW_LANES]) {
    let mut out = ([0.0; ROW_LANES], [0.0; ROW_LANES]);
    let dy0 = first as f64 - centre[1];
    for j in 0..ROW_LANES {
        let dy = dy0 + j as f64;
        let h2 = r * r - dy * dy;
        let h = larger(h2, 0.0).sqrt();
        let inside = r > 0.0 && h2 >= 0.0;
        (out.0[j], out.1[j]) = (pick(inside, centre[0] - h, EMPTY.0), pick(inside, centre[0] + h, EMPTY.1));
    }
    out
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
    /// Exact box-filter coverage of the runs `runs` of the rows of `plan` by the half-plane
    /// tangent to the capsule at each pixel's nearest boundary point, drawn into `band` as a
    /// union. Runs are short (a pixel or a few at each edge of a row), so they are computed
    /// with the rows as the lanes, pixel k of every run at once, as deep as the longest run
    /// of up to [`DEPTH`] pixels; longer runs are computed along their row.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // lane j indexes the plan's arrays and the results
    fn draw_rows(&self, band: &mut [f32], plan: &RowPlan, runs: &Runs) {
        let depth = runs.len.iter().filter(|&&n| n as usize <= DEPTH).max().copied().unwrap_or(0) as usize;
        let mut c = [[0f32; ROW_LANES]; DEPTH];
        for (k, ck) in c.iter_mut().enumerate().take(depth) {
            for (j, v) in ck.iter_mut().enumerate() {
                let q = offset(runs.q0[j], runs.skip[j] + k as i32);
                *v = self.coverage(q, plan.along0[j], plan.across0[j]);
            }
        }
        for j in 0..ROW_LANES {
            let n = runs.len[j] as usize;
            if n == 0 {
                continue;
            }
            let at = plan.line[j] + runs.start[j] as usize;
            let run = &mut band[at..at + n];
            if n <= DEPTH {
                for (k, dst) in run.iter_mut().enumerate() {
                    *dst = larger(*dst, c[k][j]);
                }
            } else {
                self.draw(run, runs.q0[j], runs.skip[j], plan.along0[j], plan.across0[j]);
            }
        }
    }

    /// The coverage of `run` as [`Edge::draw_rows`] draws it, along its row, 8 lanes at a
    /// time: the run starts `skip` pixels after the column at offset `q0` from a;
    /// `along0` and `across0` are the row's offsets along and across the axis.
    #[inline(always)]
    fn draw(&self, run: &mut [f32], q0: f32, skip: i32, along0: f32, across0: f32) {
        for (k, chunk) in run.chunks_mut(EDGE_LANES).enumerate() {
            let first = skip + (k * EDGE_LANES) as i32;
            let mut c = [0f32; EDGE_LANES];
            for (j, v) in c.iter_mut().enumerate() {
                *v = self.coverage(offset(q0, first + j as i32), along0, across0);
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

/// The offset from a of the pixel `k` columns after a column at offset `q0`, rounded as when
/// the row is computed in 8-pixel chunks from that column (as the recorded pixels were):
/// (q0 + 8⌊k/8⌋) + k mod 8 in f32.
#[inline(always)]
fn offset(q0: f32, k: i32) -> f32 {
    (q0 + (k & !7) as f32) + (k & 7) as f32
}

/// The larger of `x` and `y` as one compare-and-select (`maxps`), where `f32::max` adds NaN
/// handling: the values here are never NaN (a NaN `x` gives `y`), and the sign of a zero
/// result does not reach the pixels (coverage multiplies a level difference that is added
/// to a positive level, and enters the edge normal only squared or under `abs`).
#[inline(always)]
fn larger<T: PartialOrd>(x: T, y: T) -> T {
    if x > y {
        x
    } else {
        y
    }
}

/// The smaller of `x` and `y`, as [`larger`].
#[inline(always)]
fn smaller<T: PartialOrd>(x: T, y: T) -> T {
    if x < y {
        x
    } else {
        y
    }
}

/// Pixels of a long edge run evaluated together along its row.
const EDGE_LANES: usize = 8;

/// Longest edge run evaluated with the rows as lanes.
const DEPTH: usize = 4;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::noise::mix64;

    /// Uniform numbers in [0, 1), a splitmix64 sequence from `seed`.
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            (mix64(state) >> 11) as f64 / (1u64 << 53) as f64
        }
    }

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
        let mut uniform = uniform(1);
        let mut unit = || uniform() as f32;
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

    /// [`Capsule::rasterise_rows`] before the sure sections: every pixel of the oriented
    /// rectangle's run evaluated but the full span, which is filled.
    fn rasterise_whole_runs(c: &Capsule, image: &mut [f32], width: usize) {
        let height = image.len() / width;
        let len = c.length();
        let (ux, uy) = if len > 0.0 { ((c.b[0] - c.a[0]) / len, (c.b[1] - c.a[1]) / len) } else { (1.0, 0.0) };
        let (nx, ny) = (-uy, ux);
        let (reach, inner) = (c.radius + std::f64::consts::FRAC_1_SQRT_2, c.radius - std::f64::consts::FRAC_1_SQRT_2);
        let ramp = Edge { len: len as f32, radius: c.radius as f32, ux: ux as f32, uy: uy as f32 };
        let (top, bottom) = c.row_extent();
        for row in (top.ceil().max(0.0) as usize)..=(bottom.floor().min(height as f64 - 1.0) as usize) {
            let first = row - row % ROW_LANES;
            let qy: [f64; ROW_LANES] = std::array::from_fn(|j| (first + j) as f64 - c.a[1]);
            let kn = qy.map(|q| q * ny - c.a[0] * nx);
            let ku = qy.map(|q| q * uy - c.a[0] * ux);
            let span = clip_rows(([0.0; ROW_LANES], [width as f64 - 1.0; ROW_LANES]), nx, 1.0 / nx, kn, -reach, reach);
            let (lo, hi) = clip_rows(span, ux, 1.0 / ux, ku, -reach, len + reach);
            let (c0, c1) = (lo.map(f64::ceil), hi.map(f64::floor));
            let full = clip_rows((c0, c1), nx, 1.0 / nx, kn, -inner, inner);
            let (f0, f1) = clip_rows(full, ux, 1.0 / ux, ku, 0.0, len);
            let j = row - first;
            if !(lo[j] <= hi[j] && c0[j] <= c1[j]) {
                continue;
            }
            let line = &mut image[row * width..(row + 1) * width];
            let (along0, across0) = ((qy[j] * uy) as f32, (qy[j] * ny) as f32);
            let (c0, c1, f0, f1) = (c0[j] as usize, c1[j] as usize, f0[j].ceil(), f1[j].floor());
            let q0 = (c0 as f64 - c.a[0]) as f32;
            if inner > 0.0 && f0 <= f1 {
                let (f0, f1) = (f0 as usize, f1 as usize);
                ramp.draw(&mut line[c0..f0], q0, 0, along0, across0);
                line[f0..=f1].fill(1.0);
                ramp.draw(&mut line[f1 + 1..=c1], (f1 as f64 + 1.0 - c.a[0]) as f32, 0, along0, across0);
            } else {
                ramp.draw(&mut line[c0..=c1], q0, 0, along0, across0);
            }
        }
    }

    /// Skipping the pixels beyond the sure sections' bounds and filling those within them
    /// gives the pixels of evaluating whole runs, bit for bit, for capsules of every size
    /// and orientation (axis-aligned and point-like ones included), over the image border
    /// and drawn in bands.
    #[test]
    fn sure_sections_give_the_pixels_of_whole_runs() {
        let mut unit = uniform(11);
        let (width, height) = (96, 80);
        for i in 0..3000 {
            let angle = if i % 7 == 0 { (i / 7 % 4) as f64 * std::f64::consts::FRAC_PI_2 } else { 6.3 * unit() };
            let half = if i % 11 == 0 { 0.0 } else { 25.0 * unit() };
            let (cx, cy) = (130.0 * unit() - 17.0, 110.0 * unit() - 15.0);
            let (dx, dy) = (half * angle.cos(), half * angle.sin());
            let c = Capsule { a: [cx - dx, cy - dy], b: [cx + dx, cy + dy], radius: 0.2 + 14.0 * unit() };
            let mut want = vec![0.0f32; width * height];
            rasterise_whole_runs(&c, &mut want, width);
            let mut got = vec![0.0f32; width * height];
            for band in (0..height).step_by(32) {
                let rows = band..(band + 32).min(height);
                c.rasterise_rows(&mut got[band * width..rows.end * width], width, rows);
            }
            assert!(got.iter().zip(&want).all(|(g, w)| g.to_bits() == w.to_bits()), "{c:?}");
        }
    }
}
