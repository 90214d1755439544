//! Analysis by synthesis: the frame's darkness is modelled as the union of the rods' smooth
//! capsule shadows, 1 − Π(1 − m_i), and each rod's four parameters are fitted by damped
//! Gauss-Newton (Levenberg-Marquardt) on the pixels of its edge band while the other rods
//! stay fixed (Gauss-Seidel over the rods). The product Π(1 − m_i) is kept per pixel, so the
//! other rods' part at a pixel is Π / (1 − m_i): where another shadow covers a rod's edge,
//! that edge carries no weight, and a hidden end does not pull the fit.

use crate::capsule_model::{Distance, EdgeModel, Evaluator, RodShape, RowSpans};
use std::ops::Range;

/// Pixels per step of the band loops: the band pixels of a rod, row after row, are taken
/// [`LANES`] at a time and the per-pixel arithmetic of a step is written lane by lane so
/// that the compiler runs it in SIMD; sums still take the pixels one after the other in
/// that order, so the fits are the same as pixel by pixel.
const LANES: usize = 8;

/// Runs `f` compiled for AVX2 when the CPU has it (the workspace builds for baseline x86-64,
/// SSE2), so that the [`LANES`] of a step are one 256-bit vector; everything `f` calls in
/// its loops is `#[inline(always)]` to be compiled so too. Rust never fuses a multiply and an
/// add, and each lane rounds as the scalar operation does: both paths give the same fits.
#[inline(always)]
fn simd<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        #[target_feature(enable = "avx2")]
        unsafe fn avx2<R>(f: impl FnOnce() -> R) -> R {
            f()
        }
        // SAFETY: the CPU supports AVX2, checked just above.
        return unsafe { avx2(f) };
    }
    f()
}

/// One step of band pixels: columns and rows of `len` pixels, their index in the frame and
/// in the rod's own clear fractions; the lanes past `len` repeat pixels of the rod (their
/// results are not used).
struct Lanes {
    col: [usize; LANES],
    row: [usize; LANES],
    pixel: [usize; LANES],
    own: [usize; LANES],
    len: usize,
}

impl Lanes {
    /// The lanes' pixel centres, (col, row) px.
    fn centres(&self) -> ([f32; LANES], [f32; LANES]) {
        (self.col.map(|c| c as f32), self.row.map(|r| r as f32))
    }
}

/// Calls `step` on the band pixels of `parts` (one per row from `row0`, in a frame `width`
/// px wide), row after row and left to right, [`LANES`] at a time.
#[inline(always)]
fn band_lanes(row0: usize, width: usize, parts: &[RowParts], mut step: impl FnMut(&Lanes)) {
    let mut lanes = Lanes { col: [0; LANES], row: [0; LANES], pixel: [0; LANES], own: [0; LANES], len: 0 };
    for (row, parts) in (row0..).zip(parts) {
        let first = parts.band[0].start;
        for span in &parts.band {
            for col in span.clone() {
                let l = lanes.len;
                (lanes.col[l], lanes.row[l]) = (col, row);
                (lanes.pixel[l], lanes.own[l]) = (row * width + col, parts.own + col - first);
                lanes.len += 1;
                if lanes.len == LANES {
                    step(&lanes);
                    lanes.len = 0;
                }
            }
        }
    }
    if lanes.len > 0 {
        for l in lanes.len..LANES {
            (lanes.col[l], lanes.row[l], lanes.pixel[l], lanes.own[l]) =
                (lanes.col[0], lanes.row[0], lanes.pixel[0], lanes.own[0]);
        }
        step(&lanes);
    }
}

/// Whether pixel index `i` is fitted: inside `mask` (everywhere when `None`).
#[inline(always)]
fn inside(mask: Option<&[u8]>, i: usize) -> bool {
    mask.is_none_or(|m| m[i] != 0)
}

/// Coverage is clamped below 1 so that the product can be divided by (1 − m_i).
const MAX_COVERAGE: f32 = 1.0 - 1e-3;

/// Weight of the prior that keeps the projected half-length near its prediction (in units
/// of squared darkness per px²; a fully visible end weighs about 10⁴ times more).
const HALF_LENGTH_PRIOR: f64 = 1e-3;

/// Margin, px, by which a row's band is widened against rounding of the signed distance.
const SPAN_SLACK: f64 = 0.01;

/// One row of a placed rod's box: the columns on its edge band |sd| < w (left and right of
/// `inside`) and those inside its core (sd ≤ −w); the rest of the box is outside (sd ≥ w).
#[derive(Debug, Clone)]
struct RowParts {
    band: [Range<usize>; 2],
    inside: Range<usize>,
    /// Where the row's covered columns start in the rod's own clear fractions.
    own: usize,
}

impl RowParts {
    /// The columns where the rod has some coverage: its band and core.
    fn covered(&self) -> Range<usize> {
        self.band[0].start..self.band[1].end
    }
}

/// Columns `cols` of pixel row `row` split by the rod's exact row spans at distances r ± w.
#[inline(always)]
fn row_parts(spans: &RowSpans, edge: &EdgeModel, cols: [usize; 2], row: usize) -> RowParts {
    #[inline(always)]
    fn clip(span: Option<[f64; 2]>, within: [usize; 2]) -> Range<usize> {
        let Some([lo, hi]) = span else { return within[1]..within[1] };
        // Clamped to the (integer) bounds before rounding, which gives the same columns, and
        // rounded by truncation: without SSE4.1, ceil and floor are calls into libm.
        let lo = lo.clamp(within[0] as f64, within[1] as f64);
        let a = (lo as i64 + i64::from((lo as i64 as f64) < lo)) as usize;
        let hi = hi.clamp(a as f64 - 1.0, within[1] as f64);
        let floor = hi as i64 - i64::from((hi as i64 as f64) > hi);
        let b = (floor + 1).clamp(a as i64, within[1] as i64) as usize;
        a..b
    }
    let (r, w) = (edge.radius, edge.half_width);
    let outer = clip(spans.at(row as f64, r + w + SPAN_SLACK), cols);
    let inner = clip(spans.at(row as f64, r - w - SPAN_SLACK), [outer.start, outer.end]);
    if inner.is_empty() {
        return RowParts { band: [outer.clone(), outer.end..outer.end], inside: outer.end..outer.end, own: 0 };
    }
    RowParts { band: [outer.start..inner.start, inner.end..outer.end], inside: inner, own: 0 }
}

/// A rod drawn into a [`Scene`]: its shape and its cached clear fraction 1 − m_i on the
/// covered columns of each row of `rows` (1 elsewhere).
#[derive(Debug, Clone)]
pub struct Placed {
    /// The shape it was drawn with (updated by [`Scene::fit`]).
    pub shape: RodShape,
    rows: [usize; 2],
    /// The rows' covered columns one after the other (see [`RowParts::own`]).
    clear: Vec<f32>,
    /// Each row's band and core.
    parts: Vec<RowParts>,
}

/// How well one rod is determined by the frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitQuality {
    /// Standard deviation of the centre along its worst direction, px, from the
    /// Gauss-Newton covariance scaled by the residual variance of the rod's edge band.
    pub position_std_px: f64,
    /// Size of the fit's last Gauss-Newton step, px: large when it had not converged.
    pub last_step_px: f64,
    /// Share of the rod's shadow that no other rod covers.
    pub visible: f64,
    /// See [`Normal::leverage`], px per unit of darkness.
    pub leverage: f64,
    /// Root mean square of the darkness residual on the rod's visible edge band.
    pub residual_rms: f64,
    /// Share of the rod's visible core where the frame shows back-light.
    pub false_shadow: f64,
    /// Share of the rod's shadow outside the image or the mask.
    pub outside: f64,
}

/// One frame's darkness, mask and the product of the placed rods' clear fractions.
pub struct Scene<'a> {
    width: usize,
    height: usize,
    dark: &'a [f32],
    mask: Option<&'a [u8]>,
    clear: Vec<f32>,
    edge: EdgeModel,
}

#[allow(clippy::needless_range_loop)] // index arithmetic of a 4 x 4 elimination
/// Solves the symmetric 4 x 4 system `a x = b` by Gaussian elimination with partial pivoting.
fn solve4(mut a: [[f64; 4]; 4], mut b: [f64; 4]) -> Option<[f64; 4]> {
    for k in 0..4 {
        let p = (k..4).max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))?;
        if a[p][k].abs() < 1e-12 {
            return None;
        }
        a.swap(k, p);
        b.swap(k, p);
        for i in k + 1..4 {
            let f = a[i][k] / a[k][k];
            for j in k..4 {
                a[i][j] -= f * a[k][j];
            }
            b[i] -= f * b[k];
        }
    }
    let mut x = [0.0; 4];
    for k in (0..4).rev() {
        x[k] = (b[k] - (k + 1..4).map(|j| a[k][j] * x[j]).sum::<f64>()) / a[k][k];
    }
    Some(x)
}

impl<'a> Scene<'a> {
    /// An empty scene (no rods placed) over the darkness `dark` (row-major, `width` x
    /// `height`), fitting only pixels where `mask` is non-zero (all when `None`).
    pub fn new(dark: &'a [f32], width: usize, height: usize, mask: Option<&'a [u8]>, edge: EdgeModel) -> Scene<'a> {
        Scene { width, height, dark, mask, clear: vec![1.0; width * height], edge }
    }

    fn reach(&self) -> f64 {
        self.edge.radius + self.edge.half_width + 1.0
    }

    /// The modelled darkness 1 − Π(1 − m_i) at pixel index `i`.
    pub fn model(&self, i: usize) -> f32 {
        1.0 - self.clear[i]
    }

    /// Draws `shape` into the scene.
    pub fn place(&mut self, shape: RodShape) -> Placed {
        let mut p = Placed { shape, rows: [0, 0], clear: Vec::new(), parts: Vec::new() };
        simd(
            #[inline(always)]
            || self.draw(&mut p, shape),
        );
        p
    }

    /// Draws `shape` into the scene as `p`, reusing its buffers (`p` must not be drawn).
    #[inline(always)]
    fn draw(&mut self, p: &mut Placed, shape: RodShape) {
        self.draw_then::<false>(p, shape, 0.0);
    }

    /// Draws `shape` as [`Scene::draw`] does and, when `NORMAL`, returns the normal equations
    /// of the drawn rod (what [`Scene::normal_equations`] gives right after the drawing,
    /// bitwise): both visit the same band pixels in the same order, and a band pixel's
    /// normal-equation terms read only its own drawn value, so one pass over the band does
    /// both and the signed distance and edge step are evaluated once.
    #[inline(always)]
    fn draw_then<const NORMAL: bool>(&mut self, p: &mut Placed, shape: RodShape, half_length_prior: f64) -> Normal {
        p.shape = shape;
        p.clear.clear();
        p.parts.clear();
        let mut sums = NormalSums::new(0);
        let Some((cols, rows)) = shape.bounds(self.reach(), self.width, self.height) else {
            p.rows = [0, 0];
            return sums.finish(&shape, half_length_prior);
        };
        p.rows = rows;
        sums.row = rows[0];
        let ev = Evaluator::new(&shape, &self.edge);
        let spans = RowSpans::new(&shape);
        let mut own = 0;
        for row in rows[0]..rows[1] {
            let mut parts = row_parts(&spans, &self.edge, cols, row);
            parts.own = own;
            own += parts.covered().len();
            p.parts.push(parts);
        }
        // The core's clear fraction everywhere; the band's is written below.
        p.clear.resize(own, 1.0 - MAX_COVERAGE);
        let (edge, mask, dark) = (self.edge, self.mask, self.dark);
        let (clear, own) = (&mut self.clear, &mut p.clear);
        band_lanes(
            rows[0],
            self.width,
            &p.parts,
            #[inline(always)]
            |lanes| {
                let (x, y) = lanes.centres();
                let mut d = [Distance { sd: 0.0, grad: [0.0; 4] }; LANES];
                for l in 0..LANES {
                    d[l] = if NORMAL {
                        ev.sd_grad(x[l], y[l])
                    } else {
                        Distance { sd: ev.sd(x[l], y[l]), grad: [0.0; 4] }
                    };
                }
                let steps = Steps::at(&edge, &d);
                let mut lane_clear = [0f32; LANES];
                for (c, m) in lane_clear.iter_mut().zip(steps.coverage) {
                    *c = 1.0 - m.min(MAX_COVERAGE);
                }
                for l in 0..lanes.len {
                    clear[lanes.pixel[l]] *= lane_clear[l];
                    own[lanes.own[l]] = lane_clear[l];
                }
                if NORMAL {
                    let pixels = Pixels::gather(lanes, mask, dark, clear, |l| lane_clear[l]);
                    sums.add(lanes, &d, &steps, &pixels, &edge);
                }
            },
        );
        for (row, parts) in (rows[0]..rows[1]).zip(&p.parts) {
            for c in &mut clear[row * self.width..][parts.inside.clone()] {
                *c *= 1.0 - MAX_COVERAGE;
            }
        }
        sums.finish(&shape, half_length_prior)
    }

    /// Takes a placed rod out of the scene again.
    pub fn remove(&mut self, p: &Placed) {
        simd(
            #[inline(always)]
            || self.take_out(p),
        )
    }

    #[inline(always)]
    fn take_out(&mut self, p: &Placed) {
        for (row, parts) in (p.rows[0]..p.rows[1]).zip(&p.parts) {
            let span = parts.covered();
            let own = &p.clear[parts.own..parts.own + span.len()];
            for (c, own) in self.clear[row * self.width..][span].iter_mut().zip(own) {
                *c = (*c / own).min(1.0);
            }
        }
    }

    /// Fits `p` to the frame with the others fixed: at most `iterations` damped Gauss-Newton
    /// steps on the rod's edge band, the half-length kept in [0, `max_half_length`] and
    /// weakly tied to `half_length_prior`. Returns the residual variance and normal matrix
    /// of the last step, for [`Scene::quality`].
    pub fn fit(&mut self, p: &mut Placed, max_half_length: f64, half_length_prior: f64, iterations: usize) -> Normal {
        simd(
            #[inline(always)]
            || self.fit_steps(p, max_half_length, half_length_prior, iterations),
        )
    }

    #[inline(always)]
    fn fit_steps(&mut self, p: &mut Placed, max_half_length: f64, half_length_prior: f64, iterations: usize) -> Normal {
        let inf = f64::INFINITY;
        let mut normal = Normal { a: [[0.0; 4]; 4], b: [0.0; 4], ssr: 0.0, count: 0, last_step: inf, first_step: inf };
        // The normal equations at the rod as drawn by the previous step, when there was one.
        let mut drawn: Option<Normal> = None;
        for iteration in 0..iterations {
            let (last_step, first_step) = (normal.last_step, normal.first_step);
            normal = drawn.take().unwrap_or_else(|| self.normal_equations(p, half_length_prior));
            (normal.last_step, normal.first_step) = (last_step, first_step);
            let mut a = normal.a;
            for (k, row) in a.iter_mut().enumerate() {
                row[k] = row[k] * 1.05 + 1e-6;
            }
            let Some(d) = solve4(a, normal.b) else { break };
            let s = &p.shape;
            let dc = d[0].hypot(d[1]);
            let scale = if dc > 4.0 { 4.0 / dc } else { 1.0 };
            let next = RodShape {
                centre: [s.centre[0] + d[0] * scale, s.centre[1] + d[1] * scale],
                theta: s.theta + d[2].clamp(-0.25, 0.25),
                half_length: (s.half_length + d[3].clamp(-4.0, 4.0)).clamp(0.0, max_half_length),
            };
            let moved = dc * scale + d[2].abs() * s.half_length.max(self.edge.radius) + d[3].abs();
            self.take_out(p);
            if moved >= 0.02 && iteration + 1 < iterations {
                drawn = Some(self.draw_then::<true>(p, next, half_length_prior));
            } else {
                self.draw(p, next);
            }
            normal.last_step = moved;
            if normal.first_step.is_infinite() {
                normal.first_step = moved;
            }
            if moved < 0.02 {
                break;
            }
        }
        normal
    }

    /// Normal equations JᵀJ, Jᵀe of rod `p` over its edge band, with the half-length prior.
    #[inline(always)]
    fn normal_equations(&self, p: &Placed, half_length_prior: f64) -> Normal {
        let ev = Evaluator::new(&p.shape, &self.edge);
        let mut sums = NormalSums::new(p.rows[0]);
        band_lanes(
            p.rows[0],
            self.width,
            &p.parts,
            #[inline(always)]
            |lanes| {
                let (x, y) = lanes.centres();
                let pixels = Pixels::gather(lanes, self.mask, self.dark, &self.clear, |l| p.clear[lanes.own[l]]);
                let mut d = [Distance { sd: 0.0, grad: [0.0; 4] }; LANES];
                for l in 0..LANES {
                    d[l] = ev.sd_grad(x[l], y[l]);
                }
                sums.add(lanes, &d, &Steps::at(&self.edge, &d), &pixels, &self.edge);
            },
        );
        sums.finish(&p.shape, half_length_prior)
    }

    /// How well `p` is determined: position uncertainty from `normal` (the last fit's
    /// normal equations), its visible share, false shadow and share outside.
    pub fn quality(&self, p: &Placed, normal: &Normal) -> FitQuality {
        let [area, visible, core, false_core] = simd(
            #[inline(always)]
            || self.shadow_sums(p),
        );
        let r = self.edge.radius;
        let full = std::f64::consts::PI * r * r + 4.0 * r * p.shape.half_length;
        FitQuality {
            position_std_px: normal.position_std(),
            leverage: normal.leverage(),
            last_step_px: normal.last_step,
            residual_rms: if normal.count > 0 { (normal.ssr / normal.count as f64).sqrt() } else { f64::INFINITY },
            visible: if area > 0.0 { visible / area } else { 0.0 },
            false_shadow: if core > 0.0 { false_core / core } else { 1.0 },
            outside: (1.0 - area / full).clamp(0.0, 1.0),
        }
    }

    /// Over the pixels of `p`'s shadow inside the mask: Σ m_i (its area), Σ m_i Π/(1 − m_i)
    /// (the part no other rod covers), and the latter over its core (m_i > 0.75) and over
    /// the core pixels that show back-light (darkness below 0.3).
    #[inline(always)]
    fn shadow_sums(&self, p: &Placed) -> [f64; 4] {
        let (mut area, mut visible, mut core, mut false_core) = (0f64, 0f64, 0f64, 0f64);
        for (row, parts) in (p.rows[0]..p.rows[1]).zip(&p.parts) {
            let span = parts.covered();
            let line = row * self.width + span.start..row * self.width + span.end;
            let own = &p.clear[parts.own..parts.own + span.len()];
            for (i, (&own, (&clear, &dark))) in
                line.clone().zip(own.iter().zip(self.clear[line.clone()].iter().zip(&self.dark[line])))
            {
                if !inside(self.mask, i) {
                    continue;
                }
                let m = (1.0 - own) as f64;
                let vis = m * (clear / own) as f64;
                area += m;
                visible += vis;
                if m > 0.75 {
                    core += vis;
                    if dark < 0.3 {
                        false_core += vis;
                    }
                }
            }
        }
        [area, visible, core, false_core]
    }

    /// Pixels inside the mask whose darkness the placed rods do not explain by more than
    /// `threshold` (255), as a mask for detection.
    pub fn unexplained(&self, threshold: f32) -> Vec<u8> {
        let unexplained = |(&dark, &clear): (&f32, &f32)| dark - (1.0 - clear) > threshold;
        let pixels = self.dark.iter().zip(&self.clear);
        match self.mask {
            None => pixels.map(|p| if unexplained(p) { 255 } else { 0 }).collect(),
            Some(mask) => pixels.zip(mask).map(|(p, &m)| if m != 0 && unexplained(p) { 255 } else { 0 }).collect(),
        }
    }

    /// Frame width, px.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Frame height, px.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The radius and edge half-width every rod of the scene is drawn with.
    pub fn edge(&self) -> EdgeModel {
        self.edge
    }
}

/// The edge profile at the lanes' signed distances ([`EdgeModel::step`]): each lane's
/// coverage and its slope d coverage / d sd.
struct Steps {
    coverage: [f32; LANES],
    slope: [f32; LANES],
}

impl Steps {
    /// The steps at signed distances `d`.
    #[inline(always)]
    fn at(edge: &EdgeModel, d: &[Distance; LANES]) -> Steps {
        let mut steps = Steps { coverage: [0.0; LANES], slope: [0.0; LANES] };
        for (l, d) in d.iter().enumerate() {
            (steps.coverage[l], steps.slope[l]) = edge.step(d.sd);
        }
        steps
    }
}

/// What the normal equations read at the pixels of one step: inside the mask, darkness,
/// the scene's clear fraction and the rod's own.
struct Pixels {
    inside: [bool; LANES],
    dark: [f32; LANES],
    clear: [f32; LANES],
    own: [f32; LANES],
}

impl Pixels {
    /// The lanes' pixels; `own(l)` is the rod's clear fraction at lane `l`.
    #[inline(always)]
    fn gather(lanes: &Lanes, mask: Option<&[u8]>, dark: &[f32], clear: &[f32], own: impl Fn(usize) -> f32) -> Pixels {
        let mut px = Pixels { inside: [false; LANES], dark: [0.0; LANES], clear: [0.0; LANES], own: [0.0; LANES] };
        for l in 0..LANES {
            let i = lanes.pixel[l];
            (px.inside[l], px.dark[l], px.clear[l], px.own[l]) = (inside(mask, i), dark[i], clear[i], own(l));
        }
        px
    }
}

/// Running sums of one rod's normal equations over its band pixels. Each row's sums are kept
/// in f32 and added to the f64 totals at the end of the row: the upper triangle of JᵀJ row by
/// row, then Jᵀe (two lanes unused).
struct NormalSums {
    a: [[f64; 4]; 4],
    b: [f64; 4],
    ssr: f64,
    count: usize,
    acc: [f32; 16],
    row: usize,
}

impl NormalSums {
    fn new(row: usize) -> NormalSums {
        NormalSums { a: [[0.0; 4]; 4], b: [0.0; 4], ssr: 0.0, count: 0, acc: [0.0; 16], row }
    }

    #[inline(always)]
    fn flush(&mut self) {
        let mut q = 0;
        for r in 0..4 {
            for c in r..4 {
                self.a[r][c] += self.acc[q] as f64;
                q += 1;
            }
            self.b[r] += self.acc[10 + r] as f64;
        }
        self.acc = [0f32; 16];
    }

    /// Adds the lanes' pixels, at signed distances and gradients `d` and the edge profile
    /// `steps` there.
    #[inline(always)]
    fn add(&mut self, lanes: &Lanes, d: &[Distance; LANES], steps: &Steps, px: &Pixels, edge: &EdgeModel) {
        let w = edge.half_width as f32;
        // Per lane: whether the pixel counts, its residual and Jacobian row.
        let mut valid = [false; LANES];
        let mut e = [0f32; LANES];
        let mut jv = [[0f32; 4]; LANES];
        for l in 0..LANES {
            // The negation of the skip test `|sd| >= w`, which a NaN distance does not pass.
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            let on_edge = !(d[l].sd.abs() >= w);
            valid[l] = on_edge && px.inside[l];
            let others = px.clear[l] / px.own[l];
            let (m, slope) = (steps.coverage[l], steps.slope[l]);
            e[l] = px.dark[l] - (1.0 - others * (1.0 - m));
            let g = others * slope;
            jv[l] = d[l].grad.map(|dg| g * dg);
        }
        for l in 0..lanes.len {
            if lanes.row[l] != self.row {
                self.flush();
                self.row = lanes.row[l];
            }
            if !valid[l] {
                continue;
            }
            let ([j0, j1, j2, j3], e) = (jv[l], e[l]);
            let left = [j0, j0, j0, j0, j1, j1, j1, j2, j2, j3, j0, j1, j2, j3, 0.0, 0.0];
            let right = [j0, j1, j2, j3, j1, j2, j3, j2, j3, j3, e, e, e, e, 0.0, 0.0];
            for q in 0..16 {
                self.acc[q] += left[q] * right[q];
            }
            self.ssr += (e * e) as f64;
            self.count += 1;
        }
    }

    /// The normal equations of a rod of shape `s`, with the half-length prior.
    #[allow(clippy::needless_range_loop)] // the upper triangle of a 4 x 4 matrix
    fn finish(mut self, s: &RodShape, half_length_prior: f64) -> Normal {
        self.flush();
        let mut a = self.a;
        for r in 0..4 {
            for c in 0..r {
                a[r][c] = a[c][r];
            }
        }
        a[3][3] += HALF_LENGTH_PRIOR;
        let mut b = self.b;
        b[3] += HALF_LENGTH_PRIOR * (half_length_prior - s.half_length);
        Normal { a, b, ssr: self.ssr, count: self.count, last_step: f64::INFINITY, first_step: f64::INFINITY }
    }
}

/// The normal equations of one rod's last Gauss-Newton step.
#[derive(Debug, Clone, Copy)]
pub struct Normal {
    a: [[f64; 4]; 4],
    b: [f64; 4],
    ssr: f64,
    count: usize,
    /// How far the last step moved the rod (centre shift plus end shifts), px.
    pub last_step: f64,
    /// How far the fit's first step moved it, px.
    pub first_step: f64,
}

impl Normal {
    /// √(largest eigenvalue of the centre block of (JᵀJ)⁻¹): how far the centre moves, in its
    /// worst direction, per unit of darkness residual (px); it depends only on how much of the
    /// rod's edge is visible, not on the noise. Infinite when the rod is not determined.
    pub fn leverage(&self) -> f64 {
        if self.count <= 8 {
            return f64::INFINITY;
        }
        let col = |k: usize| {
            let mut e = [0.0; 4];
            e[k] = 1.0;
            solve4(self.a, e)
        };
        let (Some(c0), Some(c1)) = (col(0), col(1)) else { return f64::INFINITY };
        let (xx, yy, xy) = (c0[0], c1[1], c0[1]);
        let tr = 0.5 * (xx + yy);
        let lmax = tr + (0.25 * (xx - yy).powi(2) + xy * xy).sqrt();
        if lmax.is_finite() && lmax > 0.0 {
            lmax.sqrt()
        } else {
            f64::INFINITY
        }
    }

    /// The centre's standard deviation along its worst direction, px: [`Normal::leverage`]
    /// times the residual's standard deviation σ, σ² = ssr / (n − 4).
    pub fn position_std(&self) -> f64 {
        if self.count <= 8 {
            return f64::INFINITY;
        }
        (self.ssr / (self.count - 4) as f64).max(1e-6).sqrt() * self.leverage()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fit's steps dispatched to AVX2 (where the CPU has it) and compiled for baseline
    /// x86-64 give bitwise the same rods, normal equations, quality and scene, over a mask and
    /// with two overlapping rods.
    #[test]
    fn dispatched_and_baseline_fits_are_the_same() {
        let (w, h) = (160, 120);
        let edge = EdgeModel::for_blur(10.0, 1.0);
        let truth = [
            RodShape { centre: [70.3, 58.6], theta: 0.4, half_length: 18.0 },
            RodShape { centre: [88.1, 64.2], theta: 2.2, half_length: 15.0 },
        ];
        let mut drawn = Scene::new(&[], w, h, None, edge);
        for s in truth {
            drawn.place(s);
        }
        let dark: Vec<f32> = (0..w * h).map(|i| drawn.model(i) + 0.01 * ((i * 7919 % 13) as f32 - 6.0)).collect();
        let mask: Vec<u8> = (0..w * h).map(|i| u8::from(i % w < 140)).collect();
        let start =
            truth.map(|s| RodShape { centre: [s.centre[0] + 2.5, s.centre[1] - 1.5], theta: s.theta + 0.1, ..s });
        let run = |dispatched: bool| {
            let mut scene = Scene::new(&dark, w, h, Some(&mask), edge);
            let mut placed: Vec<Placed> = start.iter().map(|&s| scene.place(s)).collect();
            let mut out = Vec::new();
            for q in &mut placed {
                let n = if dispatched { scene.fit(q, 20.0, 16.0, 8) } else { scene.fit_steps(q, 20.0, 16.0, 8) };
                out.push((q.shape, n.a, n.b, n.ssr, n.count, scene.quality(q, &n)));
            }
            (out, scene.clear)
        };
        let (a, b) = (run(true), run(false));
        let c = a.0[0].0.centre;
        assert!((c[0] - 70.3).hypot(c[1] - 58.6) < 1.0, "fitted centre {c:?}, started 2.9 px off");
        assert_eq!(format!("{:?}", a.0), format!("{:?}", b.0));
        assert!(a.1.iter().zip(&b.1).all(|(x, y)| x.to_bits() == y.to_bits()));
    }
}
