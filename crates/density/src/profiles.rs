//! Phase-resolved averaging of normalised profiles over periods (paper: "averaged over 100
//! periods ... error bars for the standard deviation"), shared by the shadow-density and
//! ground-truth accumulators.

use crate::{centres_and_widths, normalise, DensityError};

/// Phase-averaged density profiles of one view (or of the ground truth): P phase bins x S
/// slices. Row k holds the frames whose index modulo the frames per period is `phases[k]`.
#[derive(Debug, Clone, PartialEq)]
pub struct DensityProfiles {
    /// Slice centres, mm `[S]`.
    pub x_mm: Vec<f64>,
    /// Slice edges, mm [S + 1].
    pub edges_mm: Vec<f64>,
    /// Phase bin (frame index modulo the frames per period) of each row `[P]`.
    pub phases: Vec<usize>,
    /// Mean over the bin's frames (one per period) of each frame's normalised profile,
    /// 1/mm `[P][S]`; NaN in a bin without frames.
    pub density: Vec<Vec<f64>>,
    /// Sample standard deviation (n − 1) of the normalised profile across periods `[P][S]`;
    /// NaN with fewer than two frames.
    pub density_std: Vec<Vec<f64>>,
    /// Mean particles per slice `[P][S]` (shadow density: estimated with the single-rod area).
    pub count: Vec<Vec<f64>>,
    /// Mean particles in the region per frame `[P]` (the n of the KS test).
    pub particles: Vec<f64>,
    /// Frames with a profile, per bin `[P]`.
    pub frames: Vec<usize>,
    /// Frames of the bin with nothing in the region (no profile; they count in `count` as
    /// zeros but not in `density`) `[P]`.
    pub empty_frames: Vec<usize>,
    /// Single-rod shadow area used, px² (shadow density only).
    pub single_area_px: Option<f64>,
    /// Isolated blobs behind an estimated single area; Some(0) when the fallback was used
    /// (fewer than `MIN_BLOBS` found),
    /// None when the area was given (or for the ground truth).
    pub single_area_blobs: Option<u64>,
    /// Mean shadow level over the frames analysed (shadow density only).
    pub mean_level: Option<f64>,
}

impl DensityProfiles {
    /// Slice widths, mm `[S]`.
    pub fn widths_mm(&self) -> Vec<f64> {
        centres_and_widths(&self.edges_mm).1
    }

    /// The row of phase bin `phase`, if it was accumulated.
    pub fn row(&self, phase: usize) -> Option<usize> {
        self.phases.iter().position(|&p| p == phase)
    }
}

/// Welford sums of one phase bin.
#[derive(Debug, Clone, PartialEq)]
struct BinStats {
    n: usize,
    empty: usize,
    mean: Vec<f64>,
    m2: Vec<f64>,
    /// Σ over all frames of the unscaled counts per slice.
    count_sum: Vec<f64>,
}

/// Phase bins and their running statistics.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PhaseAverager {
    /// How frames fall into phase bins.
    bins: config::PhaseBins,
    /// Row of each phase bin, None when the phase is not accumulated.
    row_of: Vec<Option<usize>>,
    phases: Vec<usize>,
    edges_mm: Vec<f64>,
    widths_mm: Vec<f64>,
    stats: Vec<BinStats>,
}

impl PhaseAverager {
    /// All phases of the period, or only `phases` (in the given order, duplicates dropped).
    pub(crate) fn new(
        edges_mm: Vec<f64>,
        bins: config::PhaseBins,
        phases: Option<&[usize]>,
    ) -> Result<PhaseAverager, DensityError> {
        let frames_per_period = bins.bins;
        if frames_per_period == 0 {
            return Err(DensityError::InvalidParameter {
                name: "frames_per_period",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        if edges_mm.len() < 2 || edges_mm.windows(2).any(|w| !(w[1] > w[0])) {
            return Err(DensityError::InvalidParameter {
                name: "edges_mm",
                value: edges_mm.len() as f64,
                reason: "need at least two strictly increasing slice edges",
            });
        }
        let all: Vec<usize> = (0..frames_per_period).collect();
        let mut row_of = vec![None; frames_per_period];
        let mut chosen = Vec::new();
        for &p in phases.unwrap_or(&all) {
            if p >= frames_per_period {
                return Err(DensityError::PhaseOutOfRange { phase: p, frames_per_period });
            }
            if row_of[p].is_none() {
                row_of[p] = Some(chosen.len());
                chosen.push(p);
            }
        }
        let s = edges_mm.len() - 1;
        let bin = BinStats { n: 0, empty: 0, mean: vec![0.0; s], m2: vec![0.0; s], count_sum: vec![0.0; s] };
        let widths_mm = centres_and_widths(&edges_mm).1;
        Ok(PhaseAverager { bins, stats: vec![bin; chosen.len()], row_of, phases: chosen, edges_mm, widths_mm })
    }

    pub(crate) fn edges(&self) -> &[f64] {
        &self.edges_mm
    }

    /// Row of frame `frame`, None when its phase is not accumulated.
    pub(crate) fn row(&self, frame: usize) -> Option<usize> {
        self.row_of[self.bins.of(frame).1]
    }

    /// Adds one frame's counts per slice (any unit) to row `row`.
    pub(crate) fn add(&mut self, row: usize, counts: &[f64]) {
        let b = &mut self.stats[row];
        for (s, c) in b.count_sum.iter_mut().zip(counts) {
            *s += c;
        }
        let Some(rho) = normalise(counts, &self.widths_mm) else {
            b.empty += 1;
            return;
        };
        b.n += 1;
        let n = b.n as f64;
        for ((m, m2), r) in b.mean.iter_mut().zip(b.m2.iter_mut()).zip(rho) {
            let d = r - *m;
            *m += d / n;
            *m2 += d * (r - *m);
        }
    }

    /// Frames added so far (with or without a profile).
    pub(crate) fn frames(&self) -> usize {
        self.stats.iter().map(|b| b.n + b.empty).sum()
    }

    /// The profiles; counts are multiplied by `count_scale` (1/a1 for shadow areas).
    pub(crate) fn finish(self, count_scale: f64) -> DensityProfiles {
        let (x_mm, _) = centres_and_widths(&self.edges_mm);
        let mut p = DensityProfiles {
            x_mm,
            edges_mm: self.edges_mm,
            phases: self.phases,
            density: Vec::new(),
            density_std: Vec::new(),
            count: Vec::new(),
            particles: Vec::new(),
            frames: Vec::new(),
            empty_frames: Vec::new(),
            single_area_px: None,
            single_area_blobs: None,
            mean_level: None,
        };
        for b in self.stats {
            let all = (b.n + b.empty) as f64;
            let count: Vec<f64> = b.count_sum.iter().map(|c| c * count_scale / all).collect();
            p.particles.push(count.iter().sum());
            p.count.push(count);
            p.density.push(if b.n > 0 { b.mean } else { vec![f64::NAN; b.m2.len()] });
            p.density_std
                .push(b.m2.iter().map(|m2| if b.n > 1 { (m2 / (b.n - 1) as f64).sqrt() } else { f64::NAN }).collect());
            p.frames.push(b.n);
            p.empty_frames.push(b.empty);
        }
        p
    }
}

/// The average of two views' profiles (same slices and phases): densities, counts and
/// particles are the means of the two. The two views see the same rods, so their errors are
/// correlated; the standard deviation is the mean of the two (exact for fully correlated
/// views, an upper bound otherwise). `frames` is the smaller of the two per bin.
pub fn average_views(a: &DensityProfiles, b: &DensityProfiles) -> Result<DensityProfiles, DensityError> {
    if a.edges_mm != b.edges_mm {
        return Err(DensityError::LengthMismatch {
            what: "views' slice edges",
            expected: a.edges_mm.len(),
            got: b.edges_mm.len(),
        });
    }
    if a.phases != b.phases {
        return Err(DensityError::LengthMismatch {
            what: "views' phase bins",
            expected: a.phases.len(),
            got: b.phases.len(),
        });
    }
    let mean2 = |x: &Vec<Vec<f64>>, y: &Vec<Vec<f64>>| -> Vec<Vec<f64>> {
        x.iter().zip(y).map(|(u, v)| u.iter().zip(v).map(|(p, q)| 0.5 * (p + q)).collect()).collect()
    };
    Ok(DensityProfiles {
        x_mm: a.x_mm.clone(),
        edges_mm: a.edges_mm.clone(),
        phases: a.phases.clone(),
        density: mean2(&a.density, &b.density),
        density_std: mean2(&a.density_std, &b.density_std),
        count: mean2(&a.count, &b.count),
        particles: a.particles.iter().zip(&b.particles).map(|(p, q)| 0.5 * (p + q)).collect(),
        frames: a.frames.iter().zip(&b.frames).map(|(&p, &q)| p.min(q)).collect(),
        empty_frames: a.empty_frames.iter().zip(&b.empty_frames).map(|(&p, &q)| p.max(q)).collect(),
        single_area_px: None,
        single_area_blobs: None,
        mean_level: None,
    })
}
