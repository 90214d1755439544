//! Ground truth from trajectory.h5 with the analysis' slices and phase bins: density (rod
//! centres, and rods spread over their projected x-extent) and mean (squared) velocities.

use anyhow::Result;
use config::{Config, Snapshot};
use density::{DensityProfiles, TruthAccumulator, TruthMode};
use render::View;

/// Phase-resolved mean velocities of the rods whose centre lies in each slice, averaged over
/// every rod of every period in the bin: ⟨v⟩ in cm/s and ⟨v²⟩ in (cm/s)², per axis.
#[derive(Debug, Clone, PartialEq)]
pub struct VelocityTruth {
    /// Slice edges along x, mm.
    pub edges_mm: Vec<f64>,
    /// Rods counted per bin and slice [P][S] (over all periods).
    pub count: Vec<Vec<f64>>,
    /// ⟨v_a⟩ per axis a = x, y, z [3][P][S], cm/s; NaN where no rod was counted.
    pub v: [Vec<Vec<f64>>; 3],
    /// ⟨v_a²⟩ per axis [3][P][S], (cm/s)².
    pub v2: [Vec<Vec<f64>>; 3],
}

/// E_T = ⟨Vx²⟩ + ⟨Vy²⟩ + ⟨Vz²⟩ per bin (paper, Eq. 3), the one place it is summed: from the
/// components' [P][S] matrices, added in the order given (NaN where a component is).
pub fn et_of(components: &[&[Vec<f64>]]) -> Vec<Vec<f64>> {
    let (first, rest) = components.split_first().expect("E_T of at least one component");
    first
        .iter()
        .enumerate()
        .map(|(i, row)| (0..row.len()).map(|j| rest.iter().fold(row[j], |acc, c| acc + c[i][j])).collect())
        .collect()
}

impl VelocityTruth {
    /// The true E_T per bin, (cm/s)².
    pub fn et(&self) -> Vec<Vec<f64>> {
        et_of(&[&self.v2[0], &self.v2[1], &self.v2[2]])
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
    /// For slices `edges_mm` and `frames_per_period` phase bins.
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

    /// Bins every rod of frame `frame_index` (snapshot `s`) by its centre's x.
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

    /// The per-bin means.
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

/// What a camera sees of the rods' rotation, per view: ⟨ω²⟩ of the in-plane angle of the
/// projected axis, (rad/s)², [P][S], from consecutive frames (`omega2`, binned at the first
/// frame, what the rods mode measures) and from the rods' angular velocities at the frame
/// (`omega2_rate`: dθ/dt = (a × ȧ)/|a|², ȧ = ω × a projected); rods seen end-on (projected
/// axis shorter than [`rods::END_ON_FRACTION`]) are left out, as the rods mode leaves them.
#[derive(Debug, Clone, PartialEq)]
pub struct RotationTruth {
    pub view: View,
    pub omega2: Vec<Vec<f64>>,
    pub omega2_rate: Vec<Vec<f64>>,
}

/// Mean kinetic energy per rod over all frames, J: translational ½m⟨v²⟩ and rotational
/// ½⟨ω·Iω⟩.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EnergySplit {
    pub translational_j: f64,
    pub rotational_j: f64,
}

struct RotationTruthAccumulator {
    view: View,
    /// Per bin: count and Σω² of the finite difference, count and Σ(dθ/dt)².
    sums: Vec<[f64; 4]>,
}

/// Sums over `[phase * slices + slice]` bins, binned by x (mm) and phase.
fn bin_of(edges_mm: &[f64], x_mm: f64, phase: usize) -> Option<usize> {
    let s = edges_mm.len() - 1;
    (edges_mm[0]..edges_mm[s]).contains(&x_mm).then(|| phase * s + edges_mm.partition_point(|&e| e <= x_mm) - 1)
}

/// Ground truth of one trajectory.
#[derive(Debug, Clone)]
pub struct Truth {
    /// Density from rod centres (the paper's ground truth).
    pub density: DensityProfiles,
    /// Density with each rod spread over its shadow's x-extent.
    pub density_spread: DensityProfiles,
    /// Velocity moments per bin.
    pub velocity: VelocityTruth,
    /// In-plane rotation per view (bottom, front).
    pub rotation: Vec<RotationTruth>,
    /// Mean translational and rotational kinetic energy per rod.
    pub energy: EnergySplit,
}

/// Accumulates all ground truth at once.
pub struct TruthAccumulators {
    centres: TruthAccumulator,
    spread: TruthAccumulator,
    velocity: VelocityTruthAccumulator,
    rotation: Vec<RotationTruthAccumulator>,
    edges_mm: Vec<f64>,
    frames_per_period: usize,
    fps: f64,
    rod: dem_core::Rod,
    /// The previous frame: index, centres' x (mm) and axes.
    previous: Option<(usize, Vec<f64>, Vec<[f64; 3]>)>,
    /// Σ½mv², Σ½ω·Iω and rods counted.
    energy: [f64; 3],
}

impl TruthAccumulators {
    /// Truth of `cfg`'s rods (sizes, fps, drive) in slices `edges_mm`.
    pub fn new(edges_mm: Vec<f64>, cfg: &Config) -> Result<Self> {
        let fpp = config::frames_per_period(cfg.run.fps, cfg.pistons.frequency_hz)
            .ok_or_else(|| anyhow::anyhow!("run.fps / pistons.frequency_hz is not a whole number of frames"))?;
        let (length_mm, diameter_mm) = (cfg.particles.length_mm, cfg.particles.diameter_mm);
        let zero = vec![[0.0; 4]; fpp * (edges_mm.len() - 1)];
        Ok(TruthAccumulators {
            centres: TruthAccumulator::new(edges_mm.clone(), TruthMode::Centres, fpp, None)?,
            spread: TruthAccumulator::new(edges_mm.clone(), TruthMode::spread_for(length_mm, diameter_mm), fpp, None)?,
            velocity: VelocityTruthAccumulator::new(edges_mm.clone(), fpp),
            rotation: View::ALL.iter().map(|&view| RotationTruthAccumulator { view, sums: zero.clone() }).collect(),
            edges_mm,
            frames_per_period: fpp,
            fps: cfg.run.fps,
            rod: dem_core::Rod::from_config(&cfg.particles),
            previous: None,
            energy: [0.0; 3],
        })
    }

    /// Adds frame `k` (snapshot `s`).
    pub fn add(&mut self, k: usize, s: &Snapshot) -> Result<()> {
        self.centres.add(k, s)?;
        self.spread.add(k, s)?;
        self.velocity.add(k, s);
        self.add_rotation(k, s);
        Ok(())
    }

    fn add_rotation(&mut self, k: usize, s: &Snapshot) {
        let (fpp, fps, rod) = (self.frames_per_period, self.fps, self.rod);
        let cross = |a: [f64; 3], b: [f64; 3]| {
            [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
        };
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let seen = |a: [f64; 2]| a[0].hypot(a[1]) >= rods::END_ON_FRACTION;
        for ((x, a), (v, w)) in s.position.iter().zip(&s.axis).zip(s.velocity.iter().zip(&s.angular_velocity)) {
            let w_par = dot(*w, *a);
            let w_perp2 = dot(*w, *w) - w_par * w_par;
            self.energy[0] += 0.5 * rod.mass * dot(*v, *v);
            self.energy[1] += 0.5 * (rod.i_perp * w_perp2 + rod.i_par * w_par * w_par);
            self.energy[2] += 1.0;
            for r in &mut self.rotation {
                let (p, pd) = (r.view.project(*a), r.view.project(cross(*w, *a)));
                if let (true, Some(b)) = (seen(p), bin_of(&self.edges_mm, x[0] * 1e3, k % fpp)) {
                    let rate = (p[0] * pd[1] - p[1] * pd[0]) / (p[0] * p[0] + p[1] * p[1]);
                    r.sums[b][2] += 1.0;
                    r.sums[b][3] += rate * rate;
                }
            }
        }
        if let Some((j, xs, axes)) = self.previous.take().filter(|(j, ..)| j + 1 == k) {
            for r in &mut self.rotation {
                for ((x, a0), a1) in xs.iter().zip(&axes).zip(&s.axis) {
                    let (p0, p1) = (r.view.project(*a0), r.view.project(*a1));
                    if let (true, Some(b)) = (seen(p0) && seen(p1), bin_of(&self.edges_mm, *x, j % fpp)) {
                        let w = rods::angle_difference(p0[1].atan2(p0[0]), p1[1].atan2(p1[0])) * fps;
                        r.sums[b][0] += 1.0;
                        r.sums[b][1] += w * w;
                    }
                }
            }
        }
        self.previous = Some((k, s.position.iter().map(|p| p[0] * 1e3).collect(), s.axis.clone()));
    }

    /// The truth of every frame added.
    pub fn finish(self) -> Result<Truth> {
        let s = self.edges_mm.len() - 1;
        let mean = |sums: &[[f64; 4]], n: usize, t: usize| -> Vec<Vec<f64>> {
            sums.chunks(s)
                .map(|r| r.iter().map(|b| if b[n] > 0.0 { b[t] / b[n] } else { f64::NAN }).collect())
                .collect()
        };
        let e = self.energy;
        Ok(Truth {
            density: self.centres.finish()?,
            density_spread: self.spread.finish()?,
            velocity: self.velocity.finish(),
            rotation: self
                .rotation
                .iter()
                .map(|r| RotationTruth { view: r.view, omega2: mean(&r.sums, 0, 1), omega2_rate: mean(&r.sums, 2, 3) })
                .collect(),
            energy: if e[2] > 0.0 {
                EnergySplit { translational_j: e[0] / e[2], rotational_j: e[1] / e[2] }
            } else {
                EnergySplit::default()
            },
        })
    }
}

impl Truth {
    /// The density and velocity profiles [P][S] by name: the datasets under `/truth` and the
    /// keys of Python's `truth_profiles`.
    pub fn named(&self) -> Vec<(String, &Vec<Vec<f64>>)> {
        let v = &self.velocity;
        let mut out = vec![
            ("density".to_string(), &self.density.density),
            ("density_std".into(), &self.density.density_std),
            ("density_spread".into(), &self.density_spread.density),
            ("count".into(), &v.count),
        ];
        for (a, name) in ["x", "y", "z"].iter().enumerate() {
            out.push((format!("v{name}"), &v.v[a]));
            out.push((format!("v2_{name}"), &v.v2[a]));
        }
        out
    }
}

/// Writes the ground truth under `/truth` (density [P, S] in 1/mm, velocities in cm/s and
/// (cm/s)²).
pub fn write_truth(w: &mut formats::ProfilesWriter, t: &Truth) -> Result<()> {
    for (name, m) in t.named() {
        w.matrix(&format!("truth/{name}"), m)?;
    }
    for r in &t.rotation {
        w.matrix(&format!("truth/omega2_{}", r.view.name()), &r.omega2)?;
        w.matrix(&format!("truth/omega2_rate_{}", r.view.name()), &r.omega2_rate)?;
    }
    w.attr("truth_translational_energy_j", formats::Attr::Number(t.energy.translational_j))?;
    w.attr("truth_rotational_energy_j", formats::Attr::Number(t.energy.rotational_j))?;
    Ok(())
}

/// The true E_T [P][S] of a profiles file, from its `/truth/v2_{x,y,z}`.
pub fn truth_et(p: &formats::Profiles) -> Result<Vec<Vec<f64>>> {
    let v2: Vec<Vec<Vec<f64>>> =
        ["x", "y", "z"].iter().map(|a| p.matrix(&format!("truth/v2_{a}"))).collect::<Result<_, _>>()?;
    let shape = |m: &Vec<Vec<f64>>| (m.len(), m.first().map_or(0, |r| r.len()));
    if v2.iter().any(|m| shape(m) != shape(&v2[0])) {
        anyhow::bail!("{}: /truth/v2_x, v2_y and v2_z differ in shape", p.path.display());
    }
    Ok(et_of(&[&v2[0], &v2[1], &v2[2]]))
}

/// The ground truth of frames `range` of a trajectory, binned with slice edges `edges_mm`.
pub fn truth_of_trajectory(
    reader: &formats::TrajectoryReader,
    edges_mm: Vec<f64>,
    range: std::ops::Range<usize>,
    quiet: bool,
) -> Result<Truth> {
    let cfg = reader.config()?;
    let mut acc = TruthAccumulators::new(edges_mm, &cfg)?;
    let pb = crate::progress::bar(range.len() as u64, "frames", quiet);
    pb.set_prefix("truth");
    for k in range {
        acc.add(k, &reader.snapshot(k)?)?;
        pb.inc(1);
    }
    pb.finish_and_clear();
    acc.finish()
}
