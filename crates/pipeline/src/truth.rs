//! Ground truth from trajectory.h5 with the analysis' slices and phase bins: density (rod
//! centres, and rods spread over their projected x-extent) and mean (squared) velocities.

use anyhow::Result;
use config::Snapshot;
use density::{DensityProfiles, TruthAccumulator, TruthMode};

/// Phase-resolved mean velocities of the rods whose centre lies in each slice, averaged over
/// every rod of every period in the bin: ⟨v⟩ in cm/s and ⟨v²⟩ in (cm/s)², per axis.
#[derive(Debug, Clone, PartialEq)]
pub struct VelocityTruth {
    pub edges_mm: Vec<f64>,
    /// Rods counted per bin and slice [P][S] (over all periods).
    pub count: Vec<Vec<f64>>,
    /// ⟨v_a⟩ per axis a = x, y, z [3][P][S], cm/s; NaN where no rod was counted.
    pub v: [Vec<Vec<f64>>; 3],
    /// ⟨v_a²⟩ per axis [3][P][S], (cm/s)².
    pub v2: [Vec<Vec<f64>>; 3],
}

/// E_T = ⟨vx²⟩ + ⟨vy²⟩ + ⟨vz²⟩ per bin, from the three [P][S] matrices.
pub fn et_of(v2: [&[Vec<f64>]; 3]) -> Vec<Vec<f64>> {
    v2[0]
        .iter()
        .zip(v2[1])
        .zip(v2[2])
        .map(|((a, b), c)| a.iter().zip(b).zip(c).map(|((a, b), c)| a + b + c).collect())
        .collect()
}

impl VelocityTruth {
    /// The true E_T per bin, (cm/s)².
    pub fn et(&self) -> Vec<Vec<f64>> {
        et_of([&self.v2[0], &self.v2[1], &self.v2[2]])
    }
}

/// Accumulates [`VelocityTruth`] frame by frame.
#[derive(Debug, Clone)]
pub struct VelocityTruthAccumulator {
    edges_mm: Vec<f64>,
    frames_per_period: usize,
    count: Vec<Vec<f64>>,
    sum: [Vec<Vec<f64>>; 3],
    sum2: [Vec<Vec<f64>>; 3],
}

impl VelocityTruthAccumulator {
    pub fn new(edges_mm: Vec<f64>, frames_per_period: usize) -> VelocityTruthAccumulator {
        let zeros = vec![vec![0.0; edges_mm.len() - 1]; frames_per_period];
        VelocityTruthAccumulator {
            edges_mm,
            frames_per_period,
            count: zeros.clone(),
            sum: [zeros.clone(), zeros.clone(), zeros.clone()],
            sum2: [zeros.clone(), zeros.clone(), zeros],
        }
    }

    pub fn add(&mut self, frame_index: usize, s: &Snapshot) {
        let p = frame_index % self.frames_per_period;
        let (lo, hi) = (self.edges_mm[0], *self.edges_mm.last().expect("edges"));
        for (x, v) in s.position.iter().zip(&s.velocity) {
            let xm = x[0] * 1e3;
            if !(lo..hi).contains(&xm) {
                continue;
            }
            let k = self.edges_mm.partition_point(|&e| e <= xm) - 1;
            self.count[p][k] += 1.0;
            for (a, va) in v.iter().enumerate() {
                let c = va * 100.0;
                self.sum[a][p][k] += c;
                self.sum2[a][p][k] += c * c;
            }
        }
    }

    pub fn finish(self) -> VelocityTruth {
        let mean = |s: &Vec<Vec<f64>>| -> Vec<Vec<f64>> {
            s.iter()
                .zip(&self.count)
                .map(|(r, c)| r.iter().zip(c).map(|(v, n)| if *n > 0.0 { v / n } else { f64::NAN }).collect())
                .collect()
        };
        VelocityTruth {
            v: [mean(&self.sum[0]), mean(&self.sum[1]), mean(&self.sum[2])],
            v2: [mean(&self.sum2[0]), mean(&self.sum2[1]), mean(&self.sum2[2])],
            edges_mm: self.edges_mm,
            count: self.count,
        }
    }
}

/// Ground truth of one trajectory.
#[derive(Debug, Clone)]
pub struct Truth {
    /// Density from rod centres (the paper's ground truth).
    pub density: DensityProfiles,
    /// Density with each rod spread over its shadow's x-extent.
    pub density_spread: DensityProfiles,
    pub velocity: VelocityTruth,
}

/// Accumulates all ground truth at once.
pub struct TruthAccumulators {
    centres: TruthAccumulator,
    spread: TruthAccumulator,
    velocity: VelocityTruthAccumulator,
}

impl TruthAccumulators {
    pub fn new(edges_mm: Vec<f64>, frames_per_period: usize, length_mm: f64, diameter_mm: f64) -> Result<Self> {
        Ok(TruthAccumulators {
            centres: TruthAccumulator::new(edges_mm.clone(), TruthMode::Centres, frames_per_period, None)?,
            spread: TruthAccumulator::new(
                edges_mm.clone(),
                TruthMode::spread_for(length_mm, diameter_mm),
                frames_per_period,
                None,
            )?,
            velocity: VelocityTruthAccumulator::new(edges_mm, frames_per_period),
        })
    }

    pub fn add(&mut self, k: usize, s: &Snapshot) -> Result<()> {
        self.centres.add(k, s)?;
        self.spread.add(k, s)?;
        self.velocity.add(k, s);
        Ok(())
    }

    pub fn finish(self) -> Result<Truth> {
        Ok(Truth {
            density: self.centres.finish()?,
            density_spread: self.spread.finish()?,
            velocity: self.velocity.finish(),
        })
    }
}

/// Writes the ground truth under `/truth` (density [P, S] in 1/mm, velocities in cm/s and
/// (cm/s)²).
pub fn write_truth(w: &mut formats::ProfilesWriter, t: &Truth) -> Result<()> {
    w.matrix("truth/density", &t.density.density)?;
    w.matrix("truth/density_std", &t.density.density_std)?;
    w.matrix("truth/density_spread", &t.density_spread.density)?;
    let v = &t.velocity;
    w.matrix("truth/count", &v.count)?;
    for (a, name) in ["x", "y", "z"].iter().enumerate() {
        w.matrix(&format!("truth/v{name}"), &v.v[a])?;
        w.matrix(&format!("truth/v2_{name}"), &v.v2[a])?;
    }
    Ok(())
}

/// The ground truth of frames `range` of a trajectory, binned with slice edges `edges_mm`.
pub fn truth_of_trajectory(
    reader: &formats::TrajectoryReader,
    edges_mm: Vec<f64>,
    range: std::ops::Range<usize>,
    quiet: bool,
) -> Result<Truth> {
    let cfg = reader.config()?;
    let fpp = config::frames_per_period(cfg.run.fps, cfg.pistons.frequency_hz)
        .ok_or_else(|| anyhow::anyhow!("run.fps / pistons.frequency_hz is not a whole number of frames"))?;
    let mut acc = TruthAccumulators::new(edges_mm, fpp, cfg.particles.length_mm, cfg.particles.diameter_mm)?;
    let pb = crate::progress::bar(range.len() as u64, "frames", quiet);
    pb.set_prefix("truth");
    for k in range {
        acc.add(k, &reader.snapshot(k)?)?;
        pb.inc(1);
    }
    pb.finish_and_clear();
    acc.finish()
}
