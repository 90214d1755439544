//! Velocity profiles from consecutive frames (paper, "Mean velocity profiles extraction"):
//! every frame pair k → k+1 of each view tracked with PyTrx's sparse method, in parallel;
//! displacements become velocities in cm/s, binned by phase (k mod frames per period) and x
//! slice, averaged over periods; features outside the momentary container are dropped.

use crate::render_frames::Rendered;
use anyhow::Result;
use config::VelocityAnalysis;
use formats::{CameraFile, ProfilesWriter, ViewCamera};
use rayon::prelude::*;
use std::path::Path;
use tracking::{CornerParams, Equalization, GrayImage, LkParams, SparseParams, SparseTracks};

/// Sums of one view's features per phase bin and slice.
#[derive(Debug, Clone)]
struct Sums {
    count: Vec<Vec<f64>>,
    /// Σv and Σv² along x and across (the image-row axis: y for bottom, z for front).
    sum: [Vec<Vec<f64>>; 4],
}

/// One view's velocity profiles, P phase bins x S slices.
#[derive(Debug, Clone)]
pub struct ViewVelocity {
    pub view: String,
    /// Features counted [P][S].
    pub count: Vec<Vec<f64>>,
    /// ⟨v_x⟩, ⟨v_x²⟩, ⟨v_perp⟩, ⟨v_perp²⟩ in cm/s and (cm/s)², NaN without features.
    pub vx: Vec<Vec<f64>>,
    pub v2_x: Vec<Vec<f64>>,
    pub v_perp: Vec<Vec<f64>>,
    pub v2_perp: Vec<Vec<f64>>,
}

/// The tracking parameters of `[velocity]`.
pub fn sparse_params(v: &VelocityAnalysis) -> SparseParams {
    SparseParams {
        corners: CornerParams {
            max_corners: v.max_corners,
            quality: v.quality,
            min_distance: v.min_distance_px,
            block_size: v.block_size,
        },
        lk: LkParams { window_px: v.window_px, max_level: v.max_level, iterations: v.iterations, eps: v.eps, min_eig: v.min_eig },
        backtrack_px: v.backtrack_px as f32,
        equalization: v.equalize.then_some(Equalization::Pil),
    }
}

/// The container interior at time `t` minus the pistons, as a tracking mask (255 inside).
pub fn container_mask(camera: &CameraFile, v: &ViewCamera, view: &str, t: f64) -> Vec<u8> {
    let g = camera.geometry();
    let faces = g.pistons(t).0;
    let half = if view == "bottom" { g.half_y_m } else { g.half_z_m } * 1e3 * v.px_per_mm;
    let col = |x_m: f64| v.center_px[0] + x_m * 1e3 * v.px_per_mm;
    let (c0, c1) = (col(faces[0]), col(faces[1]));
    let (r0, r1) = (v.center_px[1] - half, v.center_px[1] + half);
    let mut mask = vec![0u8; v.width_px * v.height_px];
    for (r, row) in mask.chunks_exact_mut(v.width_px).enumerate() {
        if (r as f64) < r0 || (r as f64) > r1 {
            continue;
        }
        for (c, m) in row.iter_mut().enumerate() {
            if (c as f64) > c0 && (c as f64) < c1 {
                *m = 255;
            }
        }
    }
    mask
}

/// Streams rendered frames into per-view velocity sums.
pub struct VelocityStreams {
    camera: CameraFile,
    views: Vec<(String, ViewCamera, Sums)>,
    params: SparseParams,
    edges_mm: Vec<f64>,
    fpp: usize,
    /// Pairs k → k+1 are tracked for k < this.
    last_pair: usize,
    /// The previous batch's last frame: index and one image per view.
    prev: Option<(usize, Vec<Vec<u8>>)>,
    /// Tracks of the bottom view at the sample frame (the paper's Fig. 5).
    sample_frame: usize,
    sample: Option<SparseTracks>,
    pairs: usize,
    features: usize,
}

impl VelocityStreams {
    /// For `views` of `camera`, binned with slice edges `edges_mm`, over a trajectory of
    /// `frames` frames (only the first `v.periods` periods when that is not 0).
    pub fn new(camera: &CameraFile, views: &[String], v: &VelocityAnalysis, edges_mm: Vec<f64>, frames: usize) -> Result<Self> {
        let fpp = camera.frames_per_period().map_err(anyhow::Error::msg)?;
        let s = edges_mm.len() - 1;
        let zeros = vec![vec![0.0; s]; fpp];
        let sums = Sums { count: zeros.clone(), sum: [zeros.clone(), zeros.clone(), zeros.clone(), zeros] };
        let views = views
            .iter()
            .map(|n| {
                let vc = camera.view(n).ok_or_else(|| anyhow::anyhow!("the camera has no {n} view"))?.clone();
                Ok((n.clone(), vc, sums.clone()))
            })
            .collect::<Result<_>>()?;
        let last_pair = if v.periods == 0 { frames.saturating_sub(1) } else { (v.periods * fpp).min(frames.saturating_sub(1)) };
        Ok(VelocityStreams {
            camera: camera.clone(),
            views,
            params: sparse_params(v),
            edges_mm,
            fpp,
            last_pair,
            prev: None,
            sample_frame: crate::run::paper_phase(45, fpp),
            sample: None,
            pairs: 0,
            features: 0,
        })
    }

    /// Tracks every pair ending in `batch` (consecutive frames; the first pairs with the
    /// previous batch's last frame), in parallel over pairs and views, and bins the features.
    pub fn add_batch(&mut self, batch: &[Rendered]) -> Result<()> {
        let Some(last) = batch.last() else { return Ok(()) };
        let mut frames: Vec<(usize, Vec<&[u8]>)> = Vec::with_capacity(batch.len() + 1);
        if let Some((k, imgs)) = &self.prev {
            frames.push((*k, imgs.iter().map(|v| v.as_slice()).collect()));
        }
        frames.extend(batch.iter().map(|(k, _, imgs)| (*k, imgs.iter().map(|f| f.data.as_slice()).collect())));
        let jobs: Vec<(usize, usize)> = frames
            .windows(2)
            .filter(|w| w[1].0 == w[0].0 + 1 && w[0].0 < self.last_pair)
            .flat_map(|w| (0..self.views.len()).map(move |v| (w[0].0, v)))
            .collect();
        let index = |k: usize| frames.iter().position(|(i, _)| *i == k).expect("frame in batch");
        let tracked: Vec<(usize, usize, SparseTracks)> = jobs
            .par_iter()
            .map(|&(k, v)| {
                let (_, cam, _) = &self.views[v];
                let (w, h) = (cam.width_px, cam.height_px);
                let mask = container_mask(&self.camera, cam, &self.views[v].0, k as f64 / self.camera.fps);
                let a = GrayImage::new(frames[index(k)].1[v], w, h)?;
                let b = GrayImage::new(frames[index(k + 1)].1[v], w, h)?;
                let m = GrayImage::new(&mask, w, h)?;
                Ok((k, v, tracking::track_sparse(a, b, Some(m), &self.params)?))
            })
            .collect::<Result<_, tracking::TrackingError>>()?;
        for (k, v, t) in tracked {
            self.bin(k, v, &t);
            if k == self.sample_frame && v == 0 {
                self.sample = Some(t);
            }
        }
        self.prev = Some((last.0, last.2.iter().map(|f| f.data.clone()).collect()));
        Ok(())
    }

    /// Bins the features of pair k → k+1 of view `v` by their position at frame k.
    fn bin(&mut self, k: usize, v: usize, t: &SparseTracks) {
        let fps = self.camera.fps;
        let faces = self.camera.geometry().pistons(k as f64 / fps).0;
        let (name, cam, sums) = &mut self.views[v];
        let sign = if name == "bottom" { 1.0 } else { -1.0 };
        let scale = fps / cam.px_per_mm / 10.0; // px/frame → cm/s
        let p = k % self.fpp;
        let (lo, hi) = (self.edges_mm[0].max(faces[0] * 1e3), self.edges_mm[self.edges_mm.len() - 1].min(faces[1] * 1e3));
        self.pairs += 1;
        for (a, b) in t.p0.iter().zip(&t.p1) {
            let x = (a[0] as f64 - cam.center_px[0]) / cam.px_per_mm;
            if !(x > lo && x < hi) {
                continue;
            }
            let s = self.edges_mm.partition_point(|&e| e <= x) - 1;
            let vx = (b[0] - a[0]) as f64 * scale;
            let vp = sign * (b[1] - a[1]) as f64 * scale;
            sums.count[p][s] += 1.0;
            for (i, val) in [vx, vx * vx, vp, vp * vp].into_iter().enumerate() {
                sums.sum[i][p][s] += val;
            }
            self.features += 1;
        }
    }

    pub fn finish(self) -> Result<VelocityResult> {
        let views = self
            .views
            .into_iter()
            .map(|(view, _, s)| {
                let mean = |i: usize| -> Vec<Vec<f64>> {
                    s.sum[i]
                        .iter()
                        .zip(&s.count)
                        .map(|(r, c)| r.iter().zip(c).map(|(v, n)| if *n > 0.0 { v / n } else { f64::NAN }).collect())
                        .collect()
                };
                ViewVelocity { vx: mean(0), v2_x: mean(1), v_perp: mean(2), v2_perp: mean(3), count: s.count, view }
            })
            .collect();
        Ok(VelocityResult { views, sample: self.sample, pairs: self.pairs, features: self.features, params: self.params })
    }
}

/// The velocity analysis of all views.
#[derive(Debug, Clone)]
pub struct VelocityResult {
    pub views: Vec<ViewVelocity>,
    pub sample: Option<SparseTracks>,
    /// Frame pairs tracked (per view summed) and features kept.
    pub pairs: usize,
    pub features: usize,
    pub params: SparseParams,
}

/// E_T = ⟨Vx²⟩ (mean of the views) + ⟨Vy²⟩ (bottom) + ⟨Vz²⟩ (front) per bin, (cm/s)².
pub fn kinetic_energy(views: &[ViewVelocity]) -> Vec<Vec<f64>> {
    let (p, s) = (views[0].v2_x.len(), views[0].v2_x[0].len());
    (0..p)
        .map(|i| {
            (0..s)
                .map(|j| {
                    let xs: Vec<f64> = views.iter().map(|v| v.v2_x[i][j]).filter(|v| v.is_finite()).collect();
                    let ex = if xs.is_empty() { f64::NAN } else { xs.iter().sum::<f64>() / xs.len() as f64 };
                    views.iter().fold(ex, |acc, v| acc + v.v2_perp[i][j])
                })
                .collect()
        })
        .collect()
}

impl VelocityResult {
    /// Writes `/<view>/{count, vx, v2_x, v_perp, v2_perp}` and `/et`.
    pub fn write(&self, w: &mut ProfilesWriter) -> Result<()> {
        for v in &self.views {
            w.matrix(&format!("{}/count", v.view), &v.count)?;
            w.matrix(&format!("{}/vx", v.view), &v.vx)?;
            w.matrix(&format!("{}/v2_x", v.view), &v.v2_x)?;
            w.matrix(&format!("{}/v_perp", v.view), &v.v_perp)?;
            w.matrix(&format!("{}/v2_perp", v.view), &v.v2_perp)?;
        }
        w.matrix("et", &kinetic_energy(&self.views))?;
        let p = &self.params;
        use formats::Attr::Number;
        w.attr("window_px", Number(p.lk.window_px as f64))?;
        w.attr("backtrack_px", Number(p.backtrack_px as f64))?;
        w.attr("max_level", Number(p.lk.max_level as f64))?;
        w.attr("lk_iterations", Number(p.lk.iterations as f64))?;
        w.attr("lk_eps", Number(p.lk.eps))?;
        w.attr("min_eig", Number(p.lk.min_eig))?;
        w.attr("max_corners", Number(p.corners.max_corners as f64))?;
        w.attr("quality", Number(p.corners.quality))?;
        w.attr("min_distance_px", Number(p.corners.min_distance))?;
        w.attr("block_size", Number(p.corners.block_size as f64))?;
        w.attr("equalize", Number(p.equalization.is_some() as u8 as f64))?;
        w.attr("tracked_pairs", Number(self.pairs as f64))?;
        w.attr("tracked_features", Number(self.features as f64))?;
        Ok(())
    }

    /// The sample pair's tracks (p0x, p0y, p1x, p1y per line), for the displacement figure.
    pub fn write_sample(&self, path: &Path) -> Result<()> {
        let mut out = String::from("p0x,p0y,p1x,p1y\n");
        if let Some(t) = &self.sample {
            for (a, b) in t.p0.iter().zip(&t.p1) {
                out += &format!("{},{},{},{}\n", a[0], a[1], b[0], b[1]);
            }
        }
        formats::write_then_rename(path, out.as_bytes())?;
        Ok(())
    }
}
