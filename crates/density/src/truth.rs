//! Ground-truth density profiles from the simulation's rods, with the same slices and phase
//! bins as the shadow density (paper, Fig. 3 "ground truth").

use crate::profiles::PhaseAverager;
use crate::{DensityError, DensityProfiles};
use config::Snapshot;

/// How a rod contributes to the slices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TruthMode {
    /// One count in the slice holding its centre (the paper's ground truth).
    Centres,
    /// One count spread uniformly over the rod's projected x-extent: the axis segment of
    /// half-length `half_length_m` ((length − diameter)/2) projected on x, widened by
    /// `radius_m` at each end (the x-extent of its shadow; 0 spreads over the segment only).
    /// A rod spanning a region edge contributes only the part inside.
    Spread {
        /// Half-length of the rod's axis segment (between its cap centres), m.
        half_length_m: f64,
        /// Rod radius added at each end of the projected segment, m.
        radius_m: f64,
    },
}

impl TruthMode {
    /// Spread over the shadow's x-extent of spherocylinders of tip-to-tip `length_mm` and
    /// `diameter_mm`: segment half-length (l − d)/2, radius d/2.
    pub fn spread_for(length_mm: f64, diameter_mm: f64) -> TruthMode {
        TruthMode::Spread { half_length_m: 0.5e-3 * (length_mm - diameter_mm).max(0.0), radius_m: 0.5e-3 * diameter_mm }
    }
}

/// Rods per slice of one snapshot, for slice edges `edges_mm` (S + 1, increasing).
/// Rods (or parts of rods) outside the edges do not count.
pub fn truth_counts(snapshot: &Snapshot, edges_mm: &[f64], mode: TruthMode) -> Vec<f64> {
    let s = edges_mm.len().saturating_sub(1);
    let mut counts = vec![0.0; s];
    if s == 0 {
        return counts;
    }
    let (lo, hi) = (edges_mm[0], edges_mm[s]);
    for (i, p) in snapshot.position.iter().enumerate() {
        let x = p[0] * 1e3;
        let half = match mode {
            TruthMode::Centres => 0.0,
            TruthMode::Spread { half_length_m, radius_m } => {
                (half_length_m * snapshot.axis[i][0].abs() + radius_m) * 1e3
            }
        };
        if half <= 0.0 {
            if (lo..hi).contains(&x) {
                let k = edges_mm.partition_point(|&e| e <= x) - 1;
                counts[k] += 1.0;
            }
            continue;
        }
        let (a, b) = (x - half, x + half);
        if b <= lo || a >= hi {
            continue;
        }
        // Slices overlapping [a, b]: from the one holding max(a, lo) on.
        let first = edges_mm.partition_point(|&e| e <= a.max(lo)).saturating_sub(1);
        for k in first..s {
            let (e0, e1) = (edges_mm[k], edges_mm[k + 1]);
            if e0 >= b {
                break;
            }
            counts[k] += (e1.min(b) - e0.max(a)).max(0.0) / (2.0 * half);
        }
    }
    counts
}

/// Accumulates ground-truth profiles, phase-resolved exactly like
/// [`DensityAccumulator`](crate::DensityAccumulator): frame k goes to bin k mod
/// `frames_per_period`, each frame's profile is normalised to unit integral, then averaged.
#[derive(Debug, Clone)]
pub struct TruthAccumulator {
    mode: TruthMode,
    avg: PhaseAverager,
}

impl TruthAccumulator {
    /// For slice edges `edges_mm` (e.g. [`SliceGrid::edges_mm`](crate::SliceGrid::edges_mm)
    /// of the view compared with).
    pub fn new(
        edges_mm: Vec<f64>,
        mode: TruthMode,
        frames_per_period: usize,
        phases: Option<&[usize]>,
    ) -> Result<TruthAccumulator, DensityError> {
        if let TruthMode::Spread { half_length_m, radius_m } = mode {
            for (name, v) in [("half_length_m", half_length_m), ("radius_m", radius_m)] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(DensityError::InvalidParameter { name, value: v, reason: "must be finite and ≥ 0" });
                }
            }
        }
        Ok(TruthAccumulator { mode, avg: PhaseAverager::new(edges_mm, frames_per_period.into(), phases)? })
    }

    /// Adds the snapshot of frame `frame_index`.
    pub fn add(&mut self, frame_index: usize, snapshot: &Snapshot) -> Result<(), DensityError> {
        if snapshot.axis.len() != snapshot.position.len() {
            return Err(DensityError::SnapshotInconsistent {
                frame: frame_index,
                positions: snapshot.position.len(),
                axes: snapshot.axis.len(),
            });
        }
        let Some(row) = self.avg.row(frame_index) else {
            return Ok(());
        };
        let counts = truth_counts(snapshot, self.avg.edges(), self.mode);
        self.avg.add(row, &counts);
        Ok(())
    }

    /// The profiles; `count` is rods per slice, `particles` rods in the region.
    pub fn finish(self) -> Result<DensityProfiles, DensityError> {
        if self.avg.frames() == 0 {
            return Err(DensityError::NoFrames);
        }
        Ok(self.avg.finish(1.0))
    }
}
