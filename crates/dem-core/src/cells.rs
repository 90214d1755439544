//! Verlet neighbour list with a skin, built by binning centres into cells (Verlet 1967;
//! LAMMPS `neighbor ... bin`). Pairs (i, j), i < j, are stored in ascending (i, j) order, so
//! the force summation order depends only on the positions at the last rebuild.
//!
//! A pair is listed when its axis segments are closer than the diameter + skin, not merely
//! its centres closer than the tip-to-tip length + skin (the cells' edge): the staleness test
//! bounds the displacement of every point of a rod, not only of its centre, by half the skin,
//! so no pair farther apart at a rebuild can touch before the next. In the default's gas
//! (φ = 2%) that lists 0.11–0.14 pairs per rod instead of 0.84–0.86.

use crate::inertia::Vec3;
use crate::segment_contact::certainly_apart;

/// Most cells of the binning per rod (a box holds ~4 per rod at the paper's densities).
const MAX_CELLS_PER_ROD: usize = 1000;

#[derive(Debug, Clone, Default)]
pub struct NeighbourList {
    /// Centre distance below which a pair may be listed: tip-to-tip length + skin.
    cutoff: f64,
    /// Axis distance below which it is: diameter + skin; and the rods' half-length.
    gap: f64,
    half_len: f64,
    /// Half the skin: any point of a rod may move this far before the list is stale.
    half_skin: f64,
    /// Pairs of particle i are `partners[start[i]..start[i + 1]]`, all > i, ascending.
    start: Vec<usize>,
    partners: Vec<u32>,
    /// Centres and axes at the last rebuild.
    x0: Vec<Vec3>,
    u0: Vec<Vec3>,
    /// The binning of the last rebuild.
    bins: Bins,
}

/// Centres binned into cubic cells of the cutoff (or longer, [`NeighbourList::bin`]).
#[derive(Debug, Clone, Default)]
pub struct Bins {
    lo: Vec3,
    edge: f64,
    dims: [usize; 3],
    cutoff2: f64,
    gap2: f64,
    half_len: f64,
    /// Rods of cell k are `order[cell_start[k]..cell_start[k + 1]]`.
    cell_start: Vec<usize>,
    order: Vec<u32>,
    /// Scratch of the binning (each rod's cell), kept to avoid allocating at each rebuild.
    cell_of: Vec<usize>,
}

impl Bins {
    fn cell(&self, p: &Vec3) -> [usize; 3] {
        std::array::from_fn(|k| (((p[k] - self.lo[k]) / self.edge) as usize).min(self.dims[k] - 1))
    }

    fn index(&self, q: [usize; 3]) -> usize {
        q[0] + self.dims[0] * (q[1] + self.dims[1] * q[2])
    }

    /// Appends the partners j > i of each rod i in `rods` (centres `x`, axes `u`), ascending,
    /// to `partners`, and after each rod the length of `partners` to `ends`: those whose
    /// centres are closer than the cutoff and axes not [`certainly_apart`] by the gap.
    pub fn search(
        &self,
        rods: std::ops::Range<usize>,
        x: &[Vec3],
        u: &[Vec3],
        partners: &mut Vec<u32>,
        ends: &mut Vec<usize>,
    ) {
        let dims = self.dims;
        for i in rods {
            let q = self.cell(&x[i]);
            let from = partners.len();
            // The (up to) three cells of a row along x are consecutive in `order`.
            let (x0, x1) = (q[0].saturating_sub(1), (q[0] + 2).min(dims[0]));
            for dz in q[2].saturating_sub(1)..(q[2] + 2).min(dims[2]) {
                for dy in q[1].saturating_sub(1)..(q[1] + 2).min(dims[1]) {
                    let (first, last) = (self.index([x0, dy, dz]), self.index([x1 - 1, dy, dz]));
                    for &j in &self.order[self.cell_start[first]..self.cell_start[last + 1]] {
                        let j = j as usize;
                        if j > i
                            && (x[j] - x[i]).norm_squared() < self.cutoff2
                            && !certainly_apart(&x[i], &u[i], &x[j], &u[j], self.half_len, self.gap2)
                        {
                            partners.push(j as u32);
                        }
                    }
                }
            }
            partners[from..].sort_unstable();
            ends.push(partners.len());
        }
    }
}

impl NeighbourList {
    /// A list for rods of tip-to-tip `length` and `diameter` with `skin` (m).
    pub fn new(length: f64, diameter: f64, skin: f64) -> NeighbourList {
        let (cutoff, gap, half_len) = (length + skin, diameter + skin, (length - diameter) / 2.0);
        NeighbourList { cutoff, gap, half_len, half_skin: skin / 2.0, ..Default::default() }
    }

    /// The partners j > i of particle i.
    #[inline]
    pub fn partners(&self, i: usize) -> &[u32] {
        &self.partners[self.start[i]..self.start[i + 1]]
    }

    /// Whether a rod point may have moved more than half the skin since the last rebuild:
    /// |Δx| + h·|Δu| bounds the displacement of every point of a rod of half-length h, and
    /// (a + b)² ≤ 2(a² + b²) tests it without square roots.
    pub fn is_stale(&self, x: &[Vec3], u: &[Vec3], h: f64) -> bool {
        self.x0.len() != x.len() || self.moved(0, x, u, h)
    }

    /// [`NeighbourList::is_stale`] for the rods `first..first + x.len()` (their slices). The
    /// rods over the limit are counted, not searched for: a loop without an early exit, which
    /// the compiler vectorises.
    pub fn moved(&self, first: usize, x: &[Vec3], u: &[Vec3], h: f64) -> bool {
        let (x0, u0) = (&self.x0[first..first + x.len()], &self.u0[first..first + x.len()]);
        let limit2 = self.half_skin * self.half_skin;
        if h == 0.0 {
            return x.iter().zip(x0).map(|(x, x0)| ((x - x0).norm_squared() > limit2) as usize).sum::<usize>() > 0;
        }
        let (half_limit2, h2) = (limit2 / 2.0, h * h);
        let over = |((x, u), (x0, u0)): ((&Vec3, &Vec3), (&Vec3, &Vec3))| {
            ((x - x0).norm_squared() + h2 * (u - u0).norm_squared() > half_limit2) as usize
        };
        x.iter().zip(u).zip(x0.iter().zip(u0)).map(over).sum::<usize>() > 0
    }

    /// Rebuilds the list from centres `x` (and records axes `u` for the staleness test).
    pub fn rebuild(&mut self, x: &[Vec3], u: &[Vec3]) {
        self.record(x, u);
        self.bin(x);
        self.start.clear();
        self.start.push(0);
        self.partners.clear();
        self.bins.search(0..x.len(), x, u, &mut self.partners, &mut self.start);
    }

    /// Records the centres and axes of a rebuild, from which [`NeighbourList::moved`] measures.
    fn record(&mut self, x: &[Vec3], u: &[Vec3]) {
        self.x0.clear();
        self.x0.extend_from_slice(x);
        self.u0.clear();
        self.u0.extend_from_slice(u);
    }

    /// The first half of a rebuild in parts: bins the centres `x` into cells. The caller
    /// renumbers its rods in [`NeighbourList::cell_order`] and says so with
    /// [`NeighbourList::renumbered`]; [`Bins::search`] over consecutive ranges of rods then
    /// finds their pairs, which [`NeighbourList::assemble`] makes the list.
    pub fn bin(&mut self, x: &[Vec3]) {
        let n = x.len();
        let (mut lo, mut hi) = (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY));
        for p in x {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let c = self.cell_size(&lo, &hi, n);
        let dims: [usize; 3] = std::array::from_fn(|k| (((hi[k] - lo[k]) / c).floor() as usize + 1).max(1));
        let b = &mut self.bins;
        (b.lo, b.edge, b.dims, b.cutoff2) = (lo, c, dims, self.cutoff * self.cutoff);
        (b.gap2, b.half_len) = (self.gap * self.gap, self.half_len);
        let cells = dims[0] * dims[1] * dims[2];
        let mut cell_of = std::mem::take(&mut b.cell_of);
        cell_of.clear();
        cell_of.extend(x.iter().map(|p| b.index(b.cell(p))));
        b.cell_start.clear();
        b.cell_start.resize(cells + 1, 0);
        for &k in &cell_of {
            b.cell_start[k + 1] += 1;
        }
        for k in 0..cells {
            b.cell_start[k + 1] += b.cell_start[k];
        }
        b.order.clear();
        b.order.resize(n, 0);
        let mut fill = b.cell_start.clone();
        for (i, &k) in cell_of.iter().enumerate() {
            b.order[fill[k]] = i as u32;
            fill[k] += 1;
        }
        b.cell_of = cell_of;
    }

    /// The bins of the last [`NeighbourList::bin`].
    pub fn bins(&self) -> &Bins {
        &self.bins
    }

    /// The rods of the last [`NeighbourList::bin`] cell by cell (cells in index order, each
    /// cell's rods ascending): the caller's new order when it sorts its rods spatially, after
    /// which it calls [`NeighbourList::renumbered`].
    pub fn cell_order(&self) -> &[u32] {
        &self.bins.order
    }

    /// The rods have been renumbered in [`NeighbourList::cell_order`]: `x` and `u` are their
    /// centres and axes (those binned) in the new order.
    pub fn renumbered(&mut self, x: &[Vec3], u: &[Vec3]) {
        self.record(x, u);
        for (k, o) in self.bins.order.iter_mut().enumerate() {
            *o = k as u32;
        }
    }

    /// The second half of a rebuild from [`Bins::search`]'s output for consecutive ranges of
    /// rods from rod 0, in order: the same list as [`NeighbourList::rebuild`].
    pub fn assemble<'a>(&mut self, parts: impl Iterator<Item = (&'a [u32], &'a [usize])>) {
        self.start.clear();
        self.start.push(0);
        self.partners.clear();
        for (partners, ends) in parts {
            let base = self.partners.len();
            self.partners.extend_from_slice(partners);
            self.start.extend(ends.iter().map(|e| base + e));
        }
    }

    /// The cell edge: the cutoff, or longer when the rods spread so far (a run blowing up)
    /// that cells of the cutoff would exceed [`MAX_CELLS_PER_ROD`] per rod. Longer cells find
    /// the same pairs, so the list (sorted) does not depend on it.
    fn cell_size(&self, lo: &Vec3, hi: &Vec3, n: usize) -> f64 {
        let c = self.cutoff;
        let extent = hi - lo;
        let cells: f64 = (0..3).map(|k| (extent[k] / c).floor() + 1.0).product();
        let limit = (MAX_CELLS_PER_ROD * n.max(1)) as f64;
        if !extent.iter().all(|e| e.is_finite()) {
            return f64::INFINITY;
        }
        if cells <= limit {
            return c;
        }
        // (e/c' + 1)³ ≤ limit holds for c' = max extent / (limit^(1/3) − 1)
        let widest = extent.max();
        c.max(widest / (limit.cbrt() - 1.0).max(1.0))
    }

    /// Number of listed pairs.
    pub fn len(&self) -> usize {
        self.partners.len()
    }
}
