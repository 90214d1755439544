//! Velocity profiles (paper, "Mean velocity profiles extraction"): feature displacements
//! of one camera view binned by excitation phase and x slice into mean velocities, mean
//! squared velocities and granular temperatures, averaged over periods.

use crate::dense::DenseTracks;
use crate::sparse::SparseTracks;
use crate::TrackingError;
use config::View;

/// Tracked features of one frame pair: positions in the first frame and in the second,
/// pixels `(col, row)`.
pub trait Displacements {
    /// Positions in the first frame, px (col, row).
    fn p0(&self) -> &[[f32; 2]];
    /// Positions in the second frame, px.
    fn p1(&self) -> &[[f32; 2]];
}

impl Displacements for SparseTracks {
    fn p0(&self) -> &[[f32; 2]] {
        &self.p0
    }
    fn p1(&self) -> &[[f32; 2]] {
        &self.p1
    }
}

impl Displacements for DenseTracks {
    fn p0(&self) -> &[[f32; 2]] {
        &self.p0
    }
    fn p1(&self) -> &[[f32; 2]] {
        &self.p1
    }
}

/// How one view's pixel displacements become positions and velocities in the container
/// (docs/model.md, "Coordinates, units, phase"): image columns are x in both views; image
/// rows are y for the bottom view and −z for the front view, so `v_perp` is the row
/// velocity times [`View::row_sign`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityScale {
    /// Which camera.
    pub view: View,
    /// Pixels per millimetre.
    pub px_per_mm: f64,
    /// Image column of the container centre (x = 0).
    pub center_col: f64,
    /// Frames per second: a displacement in px/frame is `fps / px_per_mm / 10` cm/s.
    pub fps: f64,
}

/// Sums of one (period, phase, slice) bin: count, Σvx, Σvx², Σv_perp, Σv_perp².
type Sums = [f64; 5];

/// Accumulates the velocity profiles of one view over frame pairs; see [`Self::add`] and
/// [`Self::finish`].
#[derive(Debug, Clone)]
pub struct VelocityAccumulator {
    edges_mm: Vec<f64>,
    bins: config::PhaseBins,
    /// Per period, `[phase * slices + slice]` sums.
    periods: Vec<Vec<Sums>>,
}

/// Profiles of one view, each `[phase bin][x slice]`; NaN where a bin has no feature
/// (std: fewer than two periods with features).
#[derive(Debug, Clone, PartialEq)]
pub struct VelocityProfiles {
    /// Slice centres, mm.
    pub x_mm: Vec<f64>,
    /// Features per bin, all periods together.
    pub count: Vec<Vec<u64>>,
    /// ⟨vx⟩, cm/s: the mean over all features of all periods in the bin.
    pub vx: Vec<Vec<f64>>,
    /// ⟨vx²⟩, (cm/s)².
    pub v2_x: Vec<Vec<f64>>,
    /// ⟨v_perp⟩, cm/s.
    pub v_perp: Vec<Vec<f64>>,
    /// ⟨v_perp²⟩, (cm/s)².
    pub v2_perp: Vec<Vec<f64>>,
    /// Granular temperature ⟨vx²⟩ - ⟨vx⟩², (cm/s)².
    pub temperature_x: Vec<Vec<f64>>,
    /// ⟨v_perp²⟩ - ⟨v_perp⟩², (cm/s)².
    pub temperature_perp: Vec<Vec<f64>>,
    /// Periods with at least one feature in the bin.
    pub periods: Vec<Vec<u64>>,
    /// Standard deviations (n - 1) across those periods of the per-period means of vx,
    /// vx², v_perp and v_perp²: the error bars of the period average.
    pub vx_std: Vec<Vec<f64>>,
    /// Standard deviation of the per-period ⟨vx²⟩.
    pub v2_x_std: Vec<Vec<f64>>,
    /// Standard deviation of the per-period ⟨v_perp⟩.
    pub v_perp_std: Vec<Vec<f64>>,
    /// Standard deviation of the per-period ⟨v_perp²⟩.
    pub v2_perp_std: Vec<Vec<f64>>,
}

impl VelocityAccumulator {
    /// Slices between consecutive `edges_mm` (strictly increasing, at least two); the phase
    /// bin of pair `k -> k + 1` is frame k's bin of `bins` (k mod P for P whole frames per period).
    pub fn new(edges_mm: Vec<f64>, bins: impl Into<config::PhaseBins>) -> Result<Self, TrackingError> {
        let bins = bins.into();
        let frames_per_period = bins.bins;
        if edges_mm.len() < 2 || !edges_mm.windows(2).all(|e| e[0] < e[1]) || frames_per_period == 0 {
            return Err(TrackingError::BadParameter(format!(
                "VelocityAccumulator needs at least two strictly increasing edges_mm and frames_per_period >= 1, got edges {edges_mm:?} and {frames_per_period}"
            )));
        }
        Ok(VelocityAccumulator { edges_mm, bins, periods: Vec::new() })
    }

    /// Slices along x.
    pub fn slices(&self) -> usize {
        self.edges_mm.len() - 1
    }

    /// Phase bins per period.
    pub fn frames_per_period(&self) -> usize {
        self.bins.bins
    }

    /// How frames fall into phase bins.
    pub fn phase_bins(&self) -> config::PhaseBins {
        self.bins
    }

    /// The slice of image column `col`, `x = (col - center_col) / px_per_mm`, or `None` when
    /// `x` lies outside the container at that frame, `piston_x_mm` = (left face, right face)
    /// (strictly), or outside the slices.
    pub fn slice_of(&self, col: f64, camera: &VelocityScale, piston_x_mm: (f64, f64)) -> Option<usize> {
        let x = (col - camera.center_col) / camera.px_per_mm;
        let inside =
            x > piston_x_mm.0 && x < piston_x_mm.1 && x >= self.edges_mm[0] && x < self.edges_mm[self.slices()];
        inside.then(|| self.edges_mm.partition_point(|&e| e <= x) - 1)
    }

    /// Adds the features of pair `frame_index -> frame_index + 1`: velocity
    /// `(p1 - p0) * fps / px_per_mm / 10` cm/s, binned at the position of `p0` (frame
    /// `frame_index`), `x = (col - center_col) / px_per_mm`. Features with `x` outside the
    /// container at that frame, `piston_x_mm = (left face, right face)` (strictly), or
    /// outside the slices are dropped. Returns how many were binned.
    pub fn add(
        &mut self,
        frame_index: usize,
        tracks: &impl Displacements,
        camera: &VelocityScale,
        piston_x_mm: (f64, f64),
    ) -> Result<usize, TrackingError> {
        let (p0, p1) = (tracks.p0(), tracks.p1());
        if p0.len() != p1.len()
            || camera.px_per_mm.is_nan()
            || camera.px_per_mm <= 0.0
            || camera.fps.is_nan()
            || camera.fps <= 0.0
        {
            return Err(TrackingError::BadParameter(format!(
                "VelocityAccumulator::add needs as many p1 as p0 ({} / {}) and positive px_per_mm and fps, got {camera:?}",
                p0.len(),
                p1.len()
            )));
        }
        let (s, fpp) = (self.slices(), self.bins.bins);
        let (period, phase) = self.bins.of(frame_index);
        if self.periods.len() <= period {
            self.periods.resize(period + 1, vec![[0.0; 5]; fpp * s]);
        }
        let scale = camera.fps / camera.px_per_mm / 10.0;
        let sign = camera.view.row_sign();
        let mut binned = 0;
        for (a, b) in p0.iter().zip(p1) {
            let Some(slice) = self.slice_of(a[0] as f64, camera, piston_x_mm) else { continue };
            let vx = (b[0] - a[0]) as f64 * scale;
            let vp = sign * (b[1] - a[1]) as f64 * scale;
            let bin = &mut self.periods[period][phase * s + slice];
            for (acc, v) in bin.iter_mut().zip([1.0, vx, vx * vx, vp, vp * vp]) {
                *acc += v;
            }
            binned += 1;
        }
        Ok(binned)
    }

    /// The profiles: per bin the mean over all features of all periods (each feature
    /// weighs the same, so periods with more features weigh more), the temperatures from
    /// those means, and the spread across periods of the per-period means.
    pub fn finish(&self) -> VelocityProfiles {
        let (s, fpp) = (self.slices(), self.bins.bins);
        let grid = |v: f64| vec![vec![v; s]; fpp];
        let mut out = VelocityProfiles {
            x_mm: self.edges_mm.windows(2).map(|e| 0.5 * (e[0] + e[1])).collect(),
            count: vec![vec![0; s]; fpp],
            vx: grid(f64::NAN),
            v2_x: grid(f64::NAN),
            v_perp: grid(f64::NAN),
            v2_perp: grid(f64::NAN),
            temperature_x: grid(f64::NAN),
            temperature_perp: grid(f64::NAN),
            periods: vec![vec![0; s]; fpp],
            vx_std: grid(f64::NAN),
            v2_x_std: grid(f64::NAN),
            v_perp_std: grid(f64::NAN),
            v2_perp_std: grid(f64::NAN),
        };
        for p in 0..fpp {
            for j in 0..s {
                let bins: Vec<&Sums> = self.periods.iter().map(|b| &b[p * s + j]).filter(|b| b[0] > 0.0).collect();
                let mut total = [0f64; 5];
                for b in &bins {
                    for (t, v) in total.iter_mut().zip(b.iter()) {
                        *t += v;
                    }
                }
                out.count[p][j] = total[0] as u64;
                out.periods[p][j] = bins.len() as u64;
                if total[0] == 0.0 {
                    continue;
                }
                let m: Vec<f64> = total[1..].iter().map(|v| v / total[0]).collect();
                (out.vx[p][j], out.v2_x[p][j], out.v_perp[p][j], out.v2_perp[p][j]) = (m[0], m[1], m[2], m[3]);
                out.temperature_x[p][j] = m[1] - m[0] * m[0];
                out.temperature_perp[p][j] = m[3] - m[2] * m[2];
                if bins.len() >= 2 {
                    let n = bins.len() as f64;
                    let std = |k: usize| {
                        let means: Vec<f64> = bins.iter().map(|b| b[k] / b[0]).collect();
                        let mean = means.iter().sum::<f64>() / n;
                        (means.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
                    };
                    (out.vx_std[p][j], out.v2_x_std[p][j], out.v_perp_std[p][j], out.v2_perp_std[p][j]) =
                        (std(1), std(2), std(3), std(4));
                }
            }
        }
        out
    }
}
