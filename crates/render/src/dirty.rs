//! Where the optics' blur can change the image: 64-column blocks of each row that a rod's
//! bounding box, a piston face or a wall line touches, dilated by the kernel. Elsewhere the
//! sharp irradiance is the back-light alone (or the flat piston level), and the blur of the
//! smooth quadratic fall-off differs from it by 2σ²·background·falloff/corner², about 1e-4
//! grey levels at the default camera, so those blocks skip the blur.

use std::ops::Range;

/// Columns per block.
pub const BLOCK: usize = 64;

/// Per row, which blocks hold something sharp: a bit per block, `words` 64-bit words per row.
#[derive(Debug, Default)]
pub struct Dirty {
    blocks: usize,
    rows: usize,
    words: usize,
    bits: Vec<u64>,
    any: Vec<u64>,
}

impl Dirty {
    /// Clears the marks for a `width` x `height` frame.
    pub fn reset(&mut self, width: usize, height: usize) {
        self.blocks = width.div_ceil(BLOCK);
        self.rows = height;
        self.words = self.blocks.div_ceil(64);
        self.bits.clear();
        self.bits.resize(self.words * height, 0);
    }

    /// Marks every block.
    pub fn mark_all(&mut self) {
        self.mark_blocks(0..self.rows, 0, self.blocks - 1);
    }

    /// Marks the blocks meeting the pixel rectangle cols [c0, c1] x rows [r0, r1] (clipped).
    pub fn mark_rect(&mut self, c0: f64, c1: f64, r0: f64, r1: f64) {
        let clamp = |v: f64, n: usize| v.max(0.0).min(n as f64 - 1.0) as usize;
        if c1 < 0.0 || r1 < 0.0 || c0 > (self.blocks * BLOCK) as f64 || r0 >= self.rows as f64 {
            return;
        }
        let (b0, b1) = (clamp(c0, self.blocks * BLOCK) / BLOCK, clamp(c1, self.blocks * BLOCK) / BLOCK);
        self.mark_blocks(clamp(r0, self.rows)..clamp(r1, self.rows) + 1, b0, b1);
    }

    /// Sets the bits of blocks b0..=b1 of `rows`: each word's mask once, then row by row.
    #[inline]
    fn mark_blocks(&mut self, rows: Range<usize>, b0: usize, b1: usize) {
        for w in b0 / 64..=b1 / 64 {
            let (lo, hi) = (b0.max(w * 64) - w * 64, b1.min(w * 64 + 63) - w * 64);
            let mask = (u64::MAX >> (63 - hi)) & (u64::MAX << lo);
            for word in self.bits[rows.start * self.words..rows.end * self.words].iter_mut().skip(w).step_by(self.words)
            {
                *word |= mask;
            }
        }
    }

    /// The runs of columns of `row` where a kernel of `radius` reaches a mark, as ranges
    /// clipped to `width`: the union of each marked block of the rows within `radius`,
    /// widened by the blocks the kernel reaches, in column order. The rows' words are OR-ed,
    /// dilated by shifts, and the runs of set bits read off with bit scans.
    pub fn runs(&mut self, row: usize, radius: usize, width: usize, out: &mut Vec<Range<usize>>) {
        out.clear();
        let nw = self.words;
        self.any.clear();
        self.any.resize(nw, 0);
        let (r0, r1) = (row.saturating_sub(radius), (row + radius).min(self.rows - 1));
        for words in self.bits[r0 * nw..(r1 + 1) * nw].chunks_exact(nw) {
            for (a, &f) in self.any.iter_mut().zip(words) {
                *a |= f;
            }
        }
        for _ in 0..radius.div_ceil(BLOCK).min(self.blocks) {
            let mut carry_up = 0;
            for w in 0..nw {
                let word = self.any[w];
                let from_above = self.any.get(w + 1).map_or(0, |&n| n << 63);
                self.any[w] = word | (word << 1) | carry_up | (word >> 1) | from_above;
                carry_up = word >> 63;
            }
        }
        if let Some(last) = self.any.last_mut() {
            let used = self.blocks - (nw - 1) * 64;
            *last &= u64::MAX >> (64 - used);
        }
        let mut b = 0;
        while let Some(start) = self.scan(b, false) {
            let end = self.scan(start, true).unwrap_or(self.blocks);
            out.push(start * BLOCK..(end * BLOCK).min(width));
            b = end;
        }
    }

    /// The first block from `from` on whose dilated mark (in `any`) is unset if `unset`, else
    /// set.
    fn scan(&self, from: usize, unset: bool) -> Option<usize> {
        let mut w = from / 64;
        let mut mask = u64::MAX << (from % 64);
        while w < self.words {
            let word = if unset { !self.any[w] } else { self.any[w] } & mask;
            if word != 0 {
                return Some(w * 64 + word.trailing_zeros() as usize).filter(|&b| b < self.blocks);
            }
            (w, mask) = (w + 1, u64::MAX);
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::noise::mix64;

    /// [`Dirty::runs`] as first written: a flag per block, OR-ed over the kernel's rows, and
    /// the maximal runs of blocks within reach of a flag.
    fn runs_by_flags(flags: &[Vec<bool>], row: usize, radius: usize, width: usize) -> Vec<Range<usize>> {
        let nb = flags[0].len();
        let mut any = vec![false; nb];
        for f in &flags[row.saturating_sub(radius)..=(row + radius).min(flags.len() - 1)] {
            any.iter_mut().zip(f).for_each(|(a, &f)| *a |= f);
        }
        let reach = radius.div_ceil(BLOCK);
        let need = |b: usize| any[b.saturating_sub(reach)..(b + reach + 1).min(nb)].contains(&true);
        let mut out = Vec::new();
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
        out
    }

    /// The bit-word runs are the flag runs, for widths of one to three words of blocks,
    /// kernels reaching one to three blocks, and random rectangles.
    #[test]
    fn runs_match_the_flag_scan() {
        let mut state = 5u64;
        let mut next = |n: usize| {
            state = state.wrapping_add(1);
            (mix64(state) % n as u64) as usize
        };
        for (width, height) in [(1024, 60), (64 * 64, 30), (64 * 150 + 17, 40), (10, 5)] {
            for radius in [3, 64, 150] {
                let mut dirty = Dirty::default();
                dirty.reset(width, height);
                let mut flags = vec![vec![false; width.div_ceil(BLOCK)]; height];
                for _ in 0..12 {
                    let (c0, r0) = (next(width + 40) as f64 - 20.0, next(height) as f64);
                    let (c1, r1) = (c0 + next(300) as f64, r0 + next(10) as f64);
                    dirty.mark_rect(c0, c1, r0, r1);
                    if c1 >= 0.0 && c0 <= (flags[0].len() * BLOCK) as f64 {
                        let clamp = |v: f64, n: usize| v.max(0.0).min(n as f64 - 1.0) as usize;
                        let n = flags[0].len() * BLOCK;
                        for f in &mut flags[clamp(r0, height)..=clamp(r1, height)] {
                            f[clamp(c0, n) / BLOCK..=clamp(c1, n) / BLOCK].fill(true);
                        }
                    }
                }
                let mut out = Vec::new();
                for row in 0..height {
                    dirty.runs(row, radius, width, &mut out);
                    assert_eq!(out, runs_by_flags(&flags, row, radius, width), "{width} x {height}, r {radius}");
                }
                dirty.mark_all();
                dirty.runs(0, radius, width, &mut out);
                assert_eq!(out, vec![0..width]);
            }
        }
    }
}
