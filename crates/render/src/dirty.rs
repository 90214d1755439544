//! Where the optics' blur can change the image: 64-column blocks of each row that a rod's
//! bounding box, a piston face or a wall line touches, dilated by the kernel. Elsewhere the
//! sharp irradiance is the back-light alone (or the flat piston level), and the blur of the
//! smooth quadratic fall-off differs from it by 2σ²·background·falloff/corner², about 1e-4
//! grey levels at the default camera, so those blocks skip the blur.

use std::ops::Range;

/// Columns per block.
pub const BLOCK: usize = 64;

/// Per row, which blocks hold something sharp.
#[derive(Debug, Default)]
pub struct Dirty {
    blocks: usize,
    rows: usize,
    flags: Vec<bool>,
    any: Vec<bool>,
}

impl Dirty {
    /// Clears the marks for a `width` x `height` frame.
    pub fn reset(&mut self, width: usize, height: usize) {
        self.blocks = width.div_ceil(BLOCK);
        self.rows = height;
        self.flags.clear();
        self.flags.resize(self.blocks * height, false);
    }

    /// Marks every block.
    pub fn mark_all(&mut self) {
        self.flags.fill(true);
    }

    /// Marks the blocks meeting the pixel rectangle cols [c0, c1] x rows [r0, r1] (clipped).
    pub fn mark_rect(&mut self, c0: f64, c1: f64, r0: f64, r1: f64) {
        let clamp = |v: f64, n: usize| v.max(0.0).min(n as f64 - 1.0) as usize;
        if c1 < 0.0 || r1 < 0.0 || c0 > (self.blocks * BLOCK) as f64 || r0 >= self.rows as f64 {
            return;
        }
        let (b0, b1) = (clamp(c0, self.blocks * BLOCK) / BLOCK, clamp(c1, self.blocks * BLOCK) / BLOCK);
        for row in clamp(r0, self.rows)..=clamp(r1, self.rows) {
            self.flags[row * self.blocks + b0..=row * self.blocks + b1].fill(true);
        }
    }

    /// The runs of columns of `row` where a kernel of `radius` reaches a mark, as ranges
    /// clipped to `width`.
    pub fn runs(&mut self, row: usize, radius: usize, width: usize, out: &mut Vec<Range<usize>>) {
        out.clear();
        let nb = self.blocks;
        self.any.clear();
        self.any.resize(nb, false);
        let (r0, r1) = (row.saturating_sub(radius), (row + radius).min(self.rows - 1));
        for rr in r0..=r1 {
            for (a, &f) in self.any.iter_mut().zip(&self.flags[rr * nb..(rr + 1) * nb]) {
                *a |= f;
            }
        }
        let reach = radius.div_ceil(BLOCK);
        let any = &self.any;
        let need = |b: usize| any[b.saturating_sub(reach)..(b + reach + 1).min(nb)].contains(&true);
        let mut b = 0;
        while b < nb {
            if !need(b) {
                b += 1;
                continue;
            }
            let start = b;
            while b < nb && need(b) {
                b += 1;
            }
            out.push(start * BLOCK..(b * BLOCK).min(width));
        }
    }
}
