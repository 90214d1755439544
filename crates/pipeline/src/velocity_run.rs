//! Velocity profiles from consecutive frames (paper, "Mean velocity profiles extraction"):
//! every frame pair k → k+1 of each view tracked with PyTrx's sparse method, in parallel;
//! displacements become velocities in cm/s, binned by phase (k mod frames per period) and x
//! slice, averaged over periods; features outside the momentary container are dropped.

use anyhow::Result;
use config::VelocityAnalysis;
use formats::{CameraFile, ProfilesWriter, ViewCamera};
use rayon::prelude::*;
use std::path::Path;
use tracking::{CornerParams, Equalization, GrayImage, LkParams, SparseParams, SparseTracks};

/// Per-view sums of feature velocities per phase bin and x slice: the velocity profiles of
/// one set of tracks, fed pair by pair.
#[derive(Debug, Clone)]
pub struct VelocityBins {
    camera: CameraFile,
    views: Vec<(String, ViewCamera)>,
    edges_mm: Vec<f64>,
    fpp: usize,
    count: Vec<Vec<Vec<f64>>>,
    /// Per view: Σv_x, Σv_x², Σv_perp, Σv_perp² [4][P][S].
    sum: Vec<[Vec<Vec<f64>>; 4]>,
    pairs: usize,
    features: usize,
}

impl VelocityBins {
    pub fn new(camera: &CameraFile, views: &[String], edges_mm: Vec<f64>) -> Result<Self> {
        let fpp = camera.frames_per_period().map_err(anyhow::Error::msg)?;
        let zeros = vec![vec![0.0; edges_mm.len() - 1]; fpp];
        let views: Vec<(String, ViewCamera)> = views
            .iter()
            .map(|n| {
                Ok((n.clone(), camera.view(n).ok_or_else(|| anyhow::anyhow!("the camera has no {n} view"))?.clone()))
            })
            .collect::<Result<_>>()?;
        Ok(VelocityBins {
            camera: camera.clone(),
            count: vec![zeros.clone(); views.len()],
            sum: vec![[zeros.clone(), zeros.clone(), zeros.clone(), zeros]; views.len()],
            views,
            edges_mm,
            fpp,
            pairs: 0,
            features: 0,
        })
    }

    /// Bins the features of pair k → k+1 of view number `v` by their position at frame k;
    /// those outside the container at frame k (beyond a piston face) are dropped.
    pub fn add(&mut self, k: usize, v: usize, t: &SparseTracks) {
        self.add_filtered(k, v, t, f32::INFINITY)
    }

    /// As [`VelocityBins::add`], keeping only features with backtrack error < `backtrack_px`.
    pub fn add_filtered(&mut self, k: usize, v: usize, t: &SparseTracks, backtrack_px: f32) {
        let fps = self.camera.fps;
        let faces = self.camera.geometry().pistons(k as f64 / fps).0;
        let (name, cam) = &self.views[v];
        let sign = if name == "bottom" { 1.0 } else { -1.0 };
        let scale = fps / cam.px_per_mm / 10.0; // px/frame → cm/s
        let p = k % self.fpp;
        let last = self.edges_mm.len() - 1;
        let (lo, hi) = (self.edges_mm[0].max(faces[0] * 1e3), self.edges_mm[last].min(faces[1] * 1e3));
        self.pairs += 1;
        for ((a, b), e) in t.p0.iter().zip(&t.p1).zip(&t.backtrack_error) {
            let x = (a[0] as f64 - cam.center_px[0]) / cam.px_per_mm;
            if !(x > lo && x < hi && *e < backtrack_px) {
                continue;
            }
            let s = self.edges_mm.partition_point(|&e| e <= x) - 1;
            let vx = (b[0] - a[0]) as f64 * scale;
            let vp = sign * (b[1] - a[1]) as f64 * scale;
            self.count[v][p][s] += 1.0;
            for (i, val) in [vx, vx * vx, vp, vp * vp].into_iter().enumerate() {
                self.sum[v][i][p][s] += val;
            }
            self.features += 1;
        }
    }

    /// Means per bin (NaN without features).
    pub fn finish(self, params: SparseParams, sample: Option<SparseTracks>) -> VelocityResult {
        let views = self
            .views
            .into_iter()
            .zip(self.count)
            .zip(self.sum)
            .map(|(((view, _), count), sum)| {
                let mean = |i: usize| -> Vec<Vec<f64>> {
                    sum[i]
                        .iter()
                        .zip(&count)
                        .map(|(r, c)| r.iter().zip(c).map(|(v, n)| if *n > 0.0 { v / n } else { f64::NAN }).collect())
                        .collect()
                };
                ViewVelocity { vx: mean(0), v2_x: mean(1), v_perp: mean(2), v2_perp: mean(3), count, view }
            })
            .collect();
        VelocityResult { views, sample, pairs: self.pairs, features: self.features, params }
    }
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

impl ViewVelocity {
    /// The granular temperature along x: ⟨v_x²⟩ − ⟨v_x⟩² per bin, (cm/s)² (paper,
    /// "Interpretation of the results": subtract the local mean velocity before squaring).
    pub fn temperature_x(&self) -> Vec<Vec<f64>> {
        fluctuation(&self.v2_x, &self.vx)
    }

    /// The granular temperature across the view, ⟨v_perp²⟩ − ⟨v_perp⟩².
    pub fn temperature_perp(&self) -> Vec<Vec<f64>> {
        fluctuation(&self.v2_perp, &self.v_perp)
    }
}

fn fluctuation(v2: &[Vec<f64>], v: &[Vec<f64>]) -> Vec<Vec<f64>> {
    v2.iter().zip(v).map(|(a, b)| a.iter().zip(b).map(|(s, m)| s - m * m).collect()).collect()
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
        lk: LkParams {
            window_px: v.window_px,
            max_level: v.max_level,
            iterations: v.iterations,
            eps: v.eps,
            min_eig: v.min_eig,
        },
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

/// One frame of every view: its index and its images (in the views' order).
pub type FrameViews<'a> = (usize, Vec<&'a [u8]>);

/// Tracks consecutive frames as they stream past and bins their features.
pub struct VelocityStreams {
    camera: CameraFile,
    views: Vec<(String, ViewCamera)>,
    params: SparseParams,
    bins: VelocityBins,
    /// Pairs k → k+1 are tracked for k < this.
    last_pair: usize,
    /// The previous batch's last frame: index and one image per view.
    prev: Option<(usize, Vec<Vec<u8>>)>,
    /// Tracks of the bottom view at the sample frame (the paper's Fig. 5).
    sample_frame: usize,
    sample: Option<SparseTracks>,
    /// Every pair's tracks, when asked to keep them (calibration re-bins them).
    kept: Option<Vec<(usize, usize, SparseTracks)>>,
}

impl VelocityStreams {
    /// For `views` of `camera`, binned with slice edges `edges_mm`, over a recording of
    /// `frames` frames (only the first `v.periods` periods when that is not 0).
    pub fn new(
        camera: &CameraFile,
        views: &[String],
        v: &VelocityAnalysis,
        edges_mm: Vec<f64>,
        frames: usize,
    ) -> Result<Self> {
        let bins = VelocityBins::new(camera, views, edges_mm)?;
        let fpp = bins.fpp;
        let last_pair =
            if v.periods == 0 { frames.saturating_sub(1) } else { (v.periods * fpp).min(frames.saturating_sub(1)) };
        Ok(VelocityStreams {
            camera: camera.clone(),
            views: bins.views.clone(),
            params: sparse_params(v),
            bins,
            last_pair,
            prev: None,
            sample_frame: crate::run::paper_phase(45, fpp),
            sample: None,
            kept: None,
        })
    }

    /// Keeps every pair's tracks for [`VelocityStreams::finish_with_tracks`].
    pub fn keep_tracks(mut self) -> Self {
        self.kept = Some(Vec::new());
        self
    }

    /// Tracks every pair ending in `batch` (consecutive frames; the first pairs with the
    /// previous batch's last frame), in parallel over pairs and views, and bins the features.
    pub fn add_batch(&mut self, batch: &[FrameViews]) -> Result<()> {
        let Some(last) = batch.last() else {
            return Ok(());
        };
        let mut frames: Vec<FrameViews> = Vec::with_capacity(batch.len() + 1);
        if let Some((k, imgs)) = &self.prev {
            frames.push((*k, imgs.iter().map(|v| v.as_slice()).collect()));
        }
        frames.extend(batch.iter().cloned());
        let jobs: Vec<(usize, usize)> = frames
            .windows(2)
            .enumerate()
            .filter(|(_, w)| w[1].0 == w[0].0 + 1 && w[0].0 < self.last_pair)
            .flat_map(|(i, _)| (0..self.views.len()).map(move |v| (i, v)))
            .collect();
        let tracked: Vec<(usize, usize, SparseTracks)> = jobs
            .par_iter()
            .map(|&(i, v)| {
                let k = frames[i].0;
                let cam = &self.views[v].1;
                let (w, h) = (cam.width_px, cam.height_px);
                let mask = container_mask(&self.camera, cam, &self.views[v].0, k as f64 / self.camera.fps);
                let a = GrayImage::new(frames[i].1[v], w, h)?;
                let b = GrayImage::new(frames[i + 1].1[v], w, h)?;
                let m = GrayImage::new(&mask, w, h)?;
                Ok((k, v, tracking::track_sparse(a, b, Some(m), &self.params)?))
            })
            .collect::<Result<_, tracking::TrackingError>>()?;
        for (k, v, t) in tracked {
            self.bins.add(k, v, &t);
            if k == self.sample_frame && v == 0 {
                self.sample = Some(t.clone());
            }
            if let Some(kept) = self.kept.as_mut() {
                kept.push((k, v, t));
            }
        }
        self.prev = Some((last.0, last.1.iter().map(|f| f.to_vec()).collect()));
        Ok(())
    }

    pub fn finish(self) -> Result<VelocityResult> {
        Ok(self.bins.finish(self.params, self.sample))
    }

    /// The profiles and every pair's tracks as (frame k, view, tracks of k → k+1).
    pub fn finish_with_tracks(mut self) -> Result<(VelocityResult, Vec<(usize, usize, SparseTracks)>)> {
        let kept = self.kept.take().unwrap_or_default();
        Ok((self.finish()?, kept))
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
            w.matrix(&format!("{}/temperature_x", v.view), &v.temperature_x())?;
            w.matrix(&format!("{}/temperature_perp", v.view), &v.temperature_perp())?;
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

/// Velocity profiles of every consecutive frame pair of `source` (the first `v.periods`
/// periods when not 0), binned with slice edges `edges_mm`.
pub fn velocity_of_source(
    source: &dyn formats::FrameSource,
    v: &VelocityAnalysis,
    edges_mm: Vec<f64>,
    quiet: bool,
) -> Result<VelocityResult> {
    let streams = VelocityStreams::new(source.camera(), &source.views(), v, edges_mm, source.len())?;
    stream_source(source, streams, quiet)?.finish()
}

/// As [`velocity_of_source`], also returning every pair's tracks (frame k, view, tracks).
pub fn tracks_of_source(
    source: &dyn formats::FrameSource,
    v: &VelocityAnalysis,
    edges_mm: Vec<f64>,
    quiet: bool,
) -> Result<(VelocityResult, Vec<(usize, usize, SparseTracks)>)> {
    let streams = VelocityStreams::new(source.camera(), &source.views(), v, edges_mm, source.len())?.keep_tracks();
    stream_source(source, streams, quiet)?.finish_with_tracks()
}

/// Feeds every frame `streams` needs from `source`, in parallel batches.
fn stream_source(
    source: &dyn formats::FrameSource,
    mut streams: VelocityStreams,
    quiet: bool,
) -> Result<VelocityStreams> {
    let views = source.views();
    let n = streams.last_pair + 1;
    let pb = crate::progress::bar(n as u64, "frames", quiet);
    pb.set_prefix("track");
    let batch = 2 * rayon::current_num_threads() + 1;
    for start in (0..n).step_by(batch) {
        let frames: Vec<(usize, Vec<formats::GrayFrame>)> = (start..(start + batch).min(n))
            .map(|k| Ok((k, views.iter().map(|view| source.read(view, k)).collect::<formats::Result<Vec<_>>>()?)))
            .collect::<Result<_>>()?;
        let refs: Vec<FrameViews> =
            frames.iter().map(|(k, f)| (*k, f.iter().map(|g| g.data.as_slice()).collect())).collect();
        streams.add_batch(&refs)?;
        pb.inc(refs.len() as u64);
    }
    pb.finish_and_clear();
    Ok(streams)
}
