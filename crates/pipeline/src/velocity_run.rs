//! Velocity profiles from consecutive frames (paper, "Mean velocity profiles extraction"):
//! every frame pair k → k+1 of each view tracked (PyTrx's sparse method, or the corrected
//! dense correlation), in parallel; the features binned by phase and x slice with
//! [`tracking::VelocityAccumulator`], those outside the momentary container dropped.

use anyhow::Result;
use config::{TrackMode, VelocityAnalysis, View};
use formats::{CameraFile, ProfilesWriter};
use rayon::prelude::*;
use std::path::Path;
use tracking::{
    CornerParams, DenseParams, DenseTracks, Displacements, Equalization, GrayImage, LkParams, SparseParams,
    SparseSequence, SparseTracks, VelocityAccumulator, VelocityProfiles,
};

/// One frame pair's features, from either tracker.
#[derive(Debug, Clone)]
pub enum Tracks {
    /// Shi-Tomasi corners tracked by pyramidal Lucas-Kanade, forward-backward checked.
    Sparse(SparseTracks),
    /// Window correlation on a grid.
    Dense(DenseTracks),
    /// Rod centres of the pair's links.
    Rods(rods::RodLinks),
}

impl Displacements for Tracks {
    fn p0(&self) -> &[[f32; 2]] {
        match self {
            Tracks::Sparse(t) => &t.p0,
            Tracks::Dense(t) => &t.p0,
            Tracks::Rods(t) => &t.p0,
        }
    }
    fn p1(&self) -> &[[f32; 2]] {
        match self {
            Tracks::Sparse(t) => &t.p1,
            Tracks::Dense(t) => &t.p1,
            Tracks::Rods(t) => &t.p1,
        }
    }
}

/// A tracker with its parameters, from `[velocity]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tracker {
    /// Sparse feature tracking (the paper's method).
    Sparse(SparseParams),
    /// Dense window correlation.
    Dense(DenseParams),
    /// Rod-level tracking ([`crate::RodStreams`]), which follows frames in order rather
    /// than pair by pair.
    Rods(rods::RodParams),
}

impl Tracker {
    /// The pairwise tracker of `[velocity]`: sparse for modes "sparse" and "rods" (the
    /// paper's method, which `vipgran run` computes beside the rods), dense for "dense".
    pub fn from_config(v: &VelocityAnalysis) -> Tracker {
        match v.mode {
            TrackMode::Sparse | TrackMode::Rods => Tracker::Sparse(sparse_params(v)),
            TrackMode::Dense => Tracker::Dense(DenseParams {
                grid_px: v.dense_grid_px,
                template_px: v.dense_template_px,
                search_px: v.dense_search_px,
                min_correlation: v.dense_min_correlation as f32,
                ..DenseParams::default()
            }),
        }
    }

    /// Tracks one pair, seeding features only where `mask` is set.
    pub fn track(&self, a: GrayImage, b: GrayImage, mask: GrayImage) -> Result<Tracks, tracking::TrackingError> {
        Ok(match self {
            Tracker::Sparse(p) => Tracks::Sparse(tracking::track_sparse(a, b, Some(mask), p)?),
            Tracker::Dense(p) => Tracks::Dense(tracking::track_dense(a, b, Some(mask), p)?),
            Tracker::Rods(_) => {
                return Err(tracking::TrackingError::BadParameter(
                    "rods are tracked through the frame sequence (RodStreams), not pair by pair".into(),
                ))
            }
        })
    }
}

/// The sparse-tracking parameters of `[velocity]`.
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

/// How the pixel displacements of view `view` (`v` of `camera`) become velocities.
pub fn velocity_scale(camera: &CameraFile, view: View, v: &formats::ViewCamera) -> tracking::VelocityScale {
    tracking::VelocityScale { view, px_per_mm: v.px_per_mm, center_col: v.center_px[0], fps: camera.fps }
}

/// The container interior at time `t` minus the pistons, as a tracking mask (255 inside):
/// the pixels whose column lies strictly between the two piston faces and whose row lies
/// between the walls (inclusive), filled row span by row span.
pub fn container_mask(camera: &CameraFile, v: &formats::ViewCamera, view: View, t: f64) -> Vec<u8> {
    let g = camera.geometry();
    let faces = g.pistons(t).0;
    let half = view.wall_half_extent(&g) * 1e3 * v.px_per_mm;
    let col = |x_m: f64| v.center_px[0] + x_m * 1e3 * v.px_per_mm;
    let (c0, c1) = (col(faces[0]), col(faces[1]));
    let (r0, r1) = (v.center_px[1] - half, v.center_px[1] + half);
    let (w, h) = (v.width_px, v.height_px);
    // c > c0 and c < c1 for integer c: c in floor(c0) + 1 ..= ceil(c1) - 1
    let clip = |x: f64, n: usize| x.clamp(0.0, n as f64) as usize;
    let cols = clip(c0.floor() + 1.0, w)..clip(c1.ceil(), w);
    let rows = clip(r0.ceil(), h)..clip(r1.floor() + 1.0, h);
    let mut mask = vec![0u8; w * h];
    if !cols.is_empty() {
        for row in mask.chunks_exact_mut(w).take(rows.end).skip(rows.start) {
            row[cols.clone()].fill(255);
        }
    }
    mask
}

/// The velocity profiles of every view, fed pair by pair.
#[derive(Debug, Clone)]
pub struct VelocityBins {
    camera: CameraFile,
    views: Vec<(View, formats::ViewCamera)>,
    accs: Vec<VelocityAccumulator>,
    pairs: usize,
    features: usize,
}

impl VelocityBins {
    /// Bins for `views` of `camera` with slice edges `edges_mm`.
    pub fn new(camera: &CameraFile, views: &[View], edges_mm: Vec<f64>) -> Result<Self> {
        let bins = camera.phase_bins().map_err(anyhow::Error::msg)?;
        let views: Vec<(View, formats::ViewCamera)> = views
            .iter()
            .map(|&v| Ok((v, camera.require(v).map_err(anyhow::Error::msg)?.clone())))
            .collect::<Result<_>>()?;
        let accs = views.iter().map(|_| VelocityAccumulator::new(edges_mm.clone(), bins)).collect::<Result<_, _>>()?;
        Ok(VelocityBins { camera: camera.clone(), views, accs, pairs: 0, features: 0 })
    }

    /// Bins the features of pair k → k+1 of view number `v` by their position at frame k;
    /// those beyond a piston face at frame k are dropped.
    pub fn add(&mut self, k: usize, v: usize, t: &impl Displacements) -> Result<()> {
        let faces = self.camera.geometry().pistons(k as f64 / self.camera.fps).0;
        let (name, cam) = &self.views[v];
        let camera = velocity_scale(&self.camera, *name, cam);
        self.features += self.accs[v].add(k, t, &camera, (faces[0] * 1e3, faces[1] * 1e3))?;
        self.pairs += 1;
        Ok(())
    }

    /// As [`VelocityBins::add`], keeping the sparse features with backtrack error < `backtrack_px`.
    pub fn add_filtered(&mut self, k: usize, v: usize, t: &SparseTracks, backtrack_px: f32) -> Result<()> {
        let keep: Vec<usize> = (0..t.p0.len()).filter(|&i| t.backtrack_error[i] < backtrack_px).collect();
        let kept = SparseTracks {
            p0: keep.iter().map(|&i| t.p0[i]).collect(),
            p1: keep.iter().map(|&i| t.p1[i]).collect(),
            backtrack_error: keep.iter().map(|&i| t.backtrack_error[i]).collect(),
        };
        self.add(k, v, &kept)
    }

    /// The profiles, with the `tracker` used and the `sample` pair's tracks.
    pub fn finish(self, tracker: Tracker, sample: Option<Tracks>) -> VelocityResult {
        let views =
            self.views.into_iter().zip(&self.accs).map(|((view, _), a)| ViewVelocity { view, p: a.finish() }).collect();
        VelocityResult { views, sample, pairs: self.pairs, features: self.features, tracker, rods: None }
    }
}

/// One view's velocity profiles.
#[derive(Debug, Clone)]
pub struct ViewVelocity {
    /// The view.
    pub view: View,
    /// Its velocity profiles.
    pub p: VelocityProfiles,
}

/// One pair's tracks: (frame k, view number, the tracks of k → k+1).
pub type PairTracks = (usize, usize, Tracks);

/// One frame of every view: its index and its images (in the views' order).
pub type FrameViews<'a> = (usize, Vec<&'a [u8]>);

/// Tracks consecutive frames as they stream past and bins their features.
pub struct VelocityStreams {
    camera: CameraFile,
    views: Vec<(View, formats::ViewCamera)>,
    tracker: Tracker,
    bins: VelocityBins,
    /// Pairs k → k+1 are tracked for k < this.
    last_pair: usize,
    /// The previous batch's last frame: index and one image per view.
    prev: Option<(usize, Vec<Vec<u8>>)>,
    /// Sparse mode: per view, the index of the last frame fed to its sequence, and the
    /// sequence (each frame's pyramid serves both of its pairs).
    sequences: Vec<Option<(usize, SparseSequence)>>,
    /// Tracks of the bottom view at the sample frame (the paper's Fig. 5).
    sample_frame: usize,
    sample: Option<Tracks>,
    /// Every pair's tracks, when asked to keep them (calibration re-bins them).
    kept: Option<Vec<PairTracks>>,
}

impl VelocityStreams {
    /// For `views` of `camera`, binned with slice edges `edges_mm`, over a recording of
    /// `frames` frames (only the first `v.periods` periods when that is not 0).
    pub fn new(
        camera: &CameraFile,
        views: &[View],
        v: &VelocityAnalysis,
        edges_mm: Vec<f64>,
        frames: usize,
    ) -> Result<Self> {
        let bins = VelocityBins::new(camera, views, edges_mm)?;
        let phase_bins = camera.phase_bins().map_err(anyhow::Error::msg)?;
        let last = frames.saturating_sub(1);
        let last_pair = if v.periods == 0 { last } else { phase_bins.frames_in(v.periods).min(last) };
        Ok(VelocityStreams {
            camera: camera.clone(),
            views: bins.views.clone(),
            tracker: Tracker::from_config(v),
            bins,
            last_pair,
            prev: None,
            sequences: Vec::new(),
            sample_frame: config::paper_phase(45, phase_bins.bins),
            sample: None,
            kept: None,
        })
    }

    /// Pairs k → k+1 are tracked for k below this.
    pub fn last_frame(&self) -> usize {
        self.last_pair
    }

    /// Keeps every pair's tracks for [`VelocityStreams::finish_with_tracks`].
    pub fn keep_tracks(mut self) -> Self {
        self.kept = Some(Vec::new());
        self
    }

    /// Tracks every pair ending in `batch` (consecutive frames; the first pairs with the
    /// previous batch's last frame), in parallel over pairs and views (sparse mode: over
    /// views, each through its [`SparseSequence`]), and bins the features.
    pub fn add_batch(&mut self, batch: &[FrameViews]) -> Result<()> {
        let Some(last) = batch.last() else { return Ok(()) };
        let tracked = match self.tracker {
            Tracker::Sparse(p) => self.track_sequences(batch, &p)?,
            _ => self.track_pairs(batch)?,
        };
        for (k, v, t) in tracked {
            self.bins.add(k, v, &t)?;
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

    /// The pairs ending in `batch`, tracked one by one in parallel, by pair then view.
    fn track_pairs(&self, batch: &[FrameViews]) -> Result<Vec<PairTracks>, tracking::TrackingError> {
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
        jobs.par_iter()
            .map(|&(i, v)| {
                let k = frames[i].0;
                let (name, cam) = &self.views[v];
                let (w, h) = (cam.width_px, cam.height_px);
                let mask = container_mask(&self.camera, cam, *name, k as f64 / self.camera.fps);
                let a = GrayImage::new(frames[i].1[v], w, h)?;
                let b = GrayImage::new(frames[i + 1].1[v], w, h)?;
                Ok((k, v, self.tracker.track(a, b, GrayImage::new(&mask, w, h)?)?))
            })
            .collect()
    }

    /// The pairs ending in `batch` in sparse mode: each view's frames fed in order to its
    /// [`SparseSequence`] (a new one after a gap), the views in parallel; the tracks equal
    /// [`Tracker::track`]'s, in [`VelocityStreams::track_pairs`]' order.
    fn track_sequences(
        &mut self,
        batch: &[FrameViews],
        params: &SparseParams,
    ) -> Result<Vec<PairTracks>, tracking::TrackingError> {
        let (camera, views, last_pair) = (&self.camera, &self.views, self.last_pair);
        self.sequences.resize_with(views.len(), || None);
        let per_view: Vec<Vec<PairTracks>> = self
            .sequences
            .par_iter_mut()
            .enumerate()
            .map(|(v, slot)| {
                let (name, cam) = &views[v];
                let (w, h) = (cam.width_px, cam.height_px);
                let mut out = Vec::new();
                // Frame k ends pair k - 1 → k, tracked when k - 1 < last_pair.
                for (k, imgs) in batch.iter().take_while(|(k, _)| *k <= last_pair) {
                    if !matches!(slot, Some((j, _)) if *j + 1 == *k) {
                        *slot = Some((*k, SparseSequence::new(params)?));
                    }
                    let (j, seq) = slot.as_mut().expect("set just above");
                    // The mask of pair k → k + 1, where frame k's corners are seeded.
                    let mask = container_mask(camera, cam, *name, *k as f64 / camera.fps);
                    let tracks = seq.push(GrayImage::new(imgs[v], w, h)?, Some(GrayImage::new(&mask, w, h)?))?;
                    *j = *k;
                    out.extend(tracks.map(|t| (*k - 1, v, Tracks::Sparse(t))));
                }
                Ok(out)
            })
            .collect::<Result<_, tracking::TrackingError>>()?;
        let mut tracked: Vec<PairTracks> = per_view.into_iter().flatten().collect();
        tracked.sort_by_key(|&(k, v, _)| (k, v));
        Ok(tracked)
    }

    /// The profiles of every view.
    pub fn finish(self) -> Result<VelocityResult> {
        Ok(self.bins.finish(self.tracker, self.sample))
    }

    /// The profiles and every pair's tracks as (frame k, view, tracks of k → k+1).
    pub fn finish_with_tracks(mut self) -> Result<(VelocityResult, Vec<PairTracks>)> {
        let kept = self.kept.take().unwrap_or_default();
        Ok((self.finish()?, kept))
    }
}

/// The velocity analysis of all views.
#[derive(Debug, Clone)]
pub struct VelocityResult {
    /// One per view.
    pub views: Vec<ViewVelocity>,
    /// The tracks of the sample pair (the paper's frame 45 of 60), for the displacement figure.
    pub sample: Option<Tracks>,
    /// Frame pairs tracked, summed over views.
    pub pairs: usize,
    /// Features (rods mode: links) binned.
    pub features: usize,
    /// The tracker and its parameters.
    pub tracker: Tracker,
    /// What only the rods mode measures.
    pub rods: Option<RodExtras>,
}

/// The rods mode's rotation profiles (one per view), the pairs binned per phase (for the
/// coverage) and the links of the sample pair (for the figure).
#[derive(Debug, Clone)]
pub struct RodExtras {
    /// In-plane rotation ⟨ω²⟩ per view.
    pub rotation: Vec<rods::RotationProfiles>,
    /// Frame pairs binned per phase bin.
    pub pairs_per_phase: Vec<u64>,
    /// The sample pair's links.
    pub sample_links: Vec<rods::RodLink>,
}

impl RodExtras {
    /// Coverage of view `v` per bin: links binned per pair / rods per slice in `count`
    /// (the density stage's estimate, [P][S]); NaN where the estimate is not positive.
    pub fn coverage(&self, links: &[Vec<u64>], count: &[Vec<f64>]) -> Vec<Vec<f64>> {
        links
            .iter()
            .zip(count)
            .zip(&self.pairs_per_phase)
            .map(|((l, c), &pairs)| {
                l.iter()
                    .zip(c)
                    .map(|(&n, &c)| if c > 0.0 && pairs > 0 { n as f64 / pairs as f64 / c } else { f64::NAN })
                    .collect()
            })
            .collect()
    }
}

/// E_T = ⟨Vx²⟩ (mean of the views) + ⟨Vy²⟩ (bottom) + ⟨Vz²⟩ (front) per bin, (cm/s)²
/// ([`crate::et_of`] of the measured components).
pub fn kinetic_energy(views: &[ViewVelocity]) -> Vec<Vec<f64>> {
    let x_mean: Vec<Vec<f64>> = (0..views[0].p.v2_x.len())
        .map(|i| {
            (0..views[0].p.v2_x[i].len())
                .map(|j| {
                    let xs: Vec<f64> = views.iter().map(|v| v.p.v2_x[i][j]).filter(|v| v.is_finite()).collect();
                    if xs.is_empty() {
                        f64::NAN
                    } else {
                        xs.iter().sum::<f64>() / xs.len() as f64
                    }
                })
                .collect()
        })
        .collect();
    let mut parts: Vec<&[Vec<f64>]> = vec![&x_mean];
    parts.extend(views.iter().map(|v| v.p.v2_perp.as_slice()));
    crate::et_of(&parts)
}

/// A view's mean-velocity profiles [P][S] by name: the datasets under `/<view>` and the keys
/// of Python's `velocity_profiles`.
pub fn velocity_named(p: &VelocityProfiles) -> [(&'static str, &Vec<Vec<f64>>); 10] {
    [
        ("vx", &p.vx),
        ("v2_x", &p.v2_x),
        ("v_perp", &p.v_perp),
        ("v2_perp", &p.v2_perp),
        ("temperature_x", &p.temperature_x),
        ("temperature_perp", &p.temperature_perp),
        ("vx_std", &p.vx_std),
        ("v2_x_std", &p.v2_x_std),
        ("v_perp_std", &p.v_perp_std),
        ("v2_perp_std", &p.v2_perp_std),
    ]
}

/// Counts as floats, the dtype of every profiles dataset.
pub fn counts(c: &[Vec<u64>]) -> Vec<Vec<f64>> {
    c.iter().map(|r| r.iter().map(|&n| n as f64).collect()).collect()
}

impl VelocityResult {
    /// Writes `/<view>/{count, vx, v2_x, v_perp, v2_perp, temperature_*, *_std}` and `/et`
    /// (rods mode: also `/<view>/omega2`, `omega_count`), and the parameters as attributes.
    pub fn write(&self, w: &mut ProfilesWriter) -> Result<()> {
        self.write_profiles(w, "")?;
        self.write_attrs(w)
    }

    /// The datasets of [`VelocityResult::write`] under `prefix` (e.g. "rods/"), no attributes.
    pub fn write_profiles(&self, w: &mut ProfilesWriter, prefix: &str) -> Result<()> {
        for v in &self.views {
            let n = &format!("{prefix}{}", v.view);
            let p = &v.p;
            w.matrix(&format!("{n}/count"), &counts(&p.count))?;
            w.matrix(&format!("{n}/periods_observed"), &counts(&p.periods))?;
            for (name, m) in velocity_named(p) {
                w.matrix(&format!("{n}/{name}"), m)?;
            }
        }
        w.matrix(&format!("{prefix}et"), &kinetic_energy(&self.views))?;
        if let Some(r) = &self.rods {
            for (v, rot) in self.views.iter().zip(&r.rotation) {
                w.matrix(&format!("{prefix}{}/omega2", v.view), &rot.omega2)?;
                w.matrix(&format!("{prefix}{}/omega_count", v.view), &counts(&rot.count))?;
            }
        }
        Ok(())
    }

    /// Rods mode: `/<prefix><view>/coverage` from the density stage's rods per slice, one
    /// [P][S] matrix per view in this result's order.
    pub fn write_coverage(&self, w: &mut ProfilesWriter, prefix: &str, counts: &[&[Vec<f64>]]) -> Result<()> {
        if let Some(r) = &self.rods {
            for (v, c) in self.views.iter().zip(counts) {
                w.matrix(&format!("{prefix}{}/coverage", v.view), &r.coverage(&v.p.count, c))?;
            }
        }
        Ok(())
    }

    fn write_attrs(&self, w: &mut ProfilesWriter) -> Result<()> {
        use formats::Attr::{Number, Text};
        match &self.tracker {
            Tracker::Sparse(p) => {
                w.attr("velocity_mode", Text("sparse".into()))?;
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
            }
            Tracker::Rods(p) => {
                w.attr("velocity_mode", Text("rods".into()))?;
                w.attr("rods_radius_px", Number(p.radius_px))?;
                w.attr("rods_max_half_length_px", Number(p.max_half_length_px))?;
                w.attr("rods_blur_sigma_px", Number(p.blur_sigma_px))?;
                w.attr("rods_max_position_std_px", Number(p.max_position_std_px))?;
                w.attr("rods_min_visible", Number(p.min_visible))?;
                w.attr("rods_sweeps", Number(p.sweeps as f64))?;
                w.attr("rods_max_missed", Number(p.max_missed as f64))?;
            }
            Tracker::Dense(p) => {
                w.attr("velocity_mode", Text("dense".into()))?;
                w.attr("dense_grid_px", Number(p.grid_px as f64))?;
                w.attr("dense_template_px", Number(p.template_px as f64))?;
                w.attr("dense_search_px", Number(p.search_px as f64))?;
                w.attr("dense_min_correlation", Number(p.min_correlation as f64))?;
            }
        }
        w.attr("tracked_pairs", Number(self.pairs as f64))?;
        w.attr("tracked_features", Number(self.features as f64))?;
        Ok(())
    }

    /// Rods mode: the sample pair's links (centre, angle and half-length in both frames, px
    /// and rad), for the rods figure; nothing for the other modes.
    pub fn write_sample_rods(&self, path: &Path) -> Result<()> {
        let Some(r) = &self.rods else { return Ok(()) };
        let mut out = String::from("x0,y0,theta0,h0,x1,y1,theta1,h1,resolved\n");
        for l in &r.sample_links {
            let (a, b) = (&l.from, &l.to);
            out += &format!(
                "{},{},{},{},{},{},{},{},{}\n",
                a.centre[0],
                a.centre[1],
                a.theta,
                a.half_length,
                b.centre[0],
                b.centre[1],
                b.theta,
                b.half_length,
                l.resolved as u8
            );
        }
        formats::write_then_rename(path, out.as_bytes())?;
        Ok(())
    }

    /// The sample pair's tracks (p0x, p0y, p1x, p1y per line), for the displacement figure.
    pub fn write_sample(&self, path: &Path) -> Result<()> {
        let mut out = String::from("p0x,p0y,p1x,p1y\n");
        if let Some(t) = &self.sample {
            for (a, b) in t.p0().iter().zip(t.p1()) {
                out += &format!("{},{},{},{}\n", a[0], a[1], b[0], b[1]);
            }
        }
        formats::write_then_rename(path, out.as_bytes())?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use config::{Config, Snapshot};

    /// 40 tilted rods on a grid, drifting along x by 0.05 mm per frame; the outer columns
    /// lie beyond the pistons, outside the tracking mask.
    fn snapshot(cfg: &Config, k: usize) -> Snapshot {
        let t = k as f64 / cfg.run.fps;
        let mut s = Snapshot { time: t, piston_x: cfg.geometry().pistons(t).0, ..Snapshot::default() };
        for i in 0..40 {
            let (c, r) = ((i % 8) as f64, (i / 8) as f64);
            let x = match i % 8 {
                0 => -22.5,
                7 => 22.5,
                _ => c * 3.0 - 10.5,
            };
            s.position.push([(x + 0.05 * k as f64) * 1e-3, (r * 4.0 - 8.0) * 1e-3, (r * 3.0 - 6.0) * 1e-3]);
            let a = [1.0, (c - 3.5) * 0.3, (r - 2.0) * 0.4];
            let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
            s.axis.push(a.map(|v| v / n));
            s.velocity.push([0.0; 3]);
            s.angular_velocity.push([0.0; 3]);
        }
        s
    }

    #[test]
    fn sparse_sequences_give_each_pairs_tracks() {
        let cfg = Config::embedded_default();
        let names = View::ALL;
        let views = names.to_vec();
        let camera = CameraFile::from_config(&cfg, &names);
        let renderers = crate::renderers(&cfg, &crate::VIEWS);
        // Frame 4 is missing: pairs 3 → 4 and 4 → 5 are not tracked.
        let frames: Vec<(usize, Vec<Vec<u8>>)> = [0, 1, 2, 3, 5, 6, 7]
            .into_iter()
            .map(|k| (k, renderers.iter().map(|r| r.render(&snapshot(&cfg, k), k as u64).data).collect()))
            .collect();
        let edges = vec![-20.0, -10.0, 0.0, 10.0, 20.0];
        let mut streams = VelocityStreams::new(&camera, &views, &cfg.velocity, edges, 8).unwrap().keep_tracks();
        for batch in frames.chunks(3) {
            let batch: Vec<FrameViews> =
                batch.iter().map(|(k, f)| (*k, f.iter().map(|v| v.as_slice()).collect())).collect();
            streams.add_batch(&batch).unwrap();
        }
        let (_, got) = streams.finish_with_tracks().unwrap();
        let pairs: Vec<(usize, usize)> = got.iter().map(|(k, v, _)| (*k, *v)).collect();
        let expected: Vec<(usize, usize)> = [0, 1, 2, 5, 6].into_iter().flat_map(|k| [(k, 0), (k, 1)]).collect();
        assert_eq!(pairs, expected);
        let tracker = Tracker::from_config(&cfg.velocity);
        let image = |k: usize, v: usize| &frames.iter().find(|f| f.0 == k).unwrap().1[v];
        for (k, v, t) in &got {
            let cam = camera.view(names[*v]).unwrap();
            let (w, h) = (cam.width_px, cam.height_px);
            let mask = container_mask(&camera, cam, names[*v], *k as f64 / camera.fps);
            let (a, b) =
                (GrayImage::new(image(*k, *v), w, h).unwrap(), GrayImage::new(image(k + 1, *v), w, h).unwrap());
            let (Tracks::Sparse(t), Tracks::Sparse(e)) =
                (t, tracker.track(a, b, GrayImage::new(&mask, w, h).unwrap()).unwrap())
            else {
                panic!("sparse tracks expected");
            };
            assert!(!e.p0.is_empty(), "pair {k} view {v}");
            assert_eq!(t, &e, "pair {k} view {v}");
        }
    }

    /// The mask is the per-pixel rule (columns strictly between the faces, rows between the
    /// walls inclusive) at faces and walls on and between pixel centres, both views, a whole
    /// period: its piston columns move by the drive's 4 mm = 80 px.
    #[test]
    fn container_mask_is_the_per_pixel_rule() {
        let cfg = Config::embedded_default();
        let camera = CameraFile::from_config(&cfg, &View::ALL);
        for view in View::ALL {
            let mut cam = camera.view(view).unwrap().clone();
            for centre in [[512.0, 450.0], [512.25, 450.5], [511.5, 449.75]] {
                cam.center_px = centre;
                let g = camera.geometry();
                let half = view.wall_half_extent(&g) * 1e3 * cam.px_per_mm;
                let (mut inside, mut total) = (0, 0);
                for k in 0..60 {
                    let t = k as f64 / camera.fps;
                    let mask = container_mask(&camera, &cam, view, t);
                    let faces = g.pistons(t).0.map(|x| cam.center_px[0] + x * 1e3 * cam.px_per_mm);
                    for (i, &m) in mask.iter().enumerate() {
                        let (r, c) = ((i / cam.width_px) as f64, (i % cam.width_px) as f64);
                        let rule = c > faces[0] && c < faces[1] && r >= centre[1] - half && r <= centre[1] + half;
                        assert_eq!(m == 255, rule, "{view:?} centre {centre:?} frame {k} pixel ({c}, {r})");
                        assert!(m == 0 || m == 255);
                        inside += rule as usize;
                        total += 1;
                    }
                }
                assert!(inside > total / 3, "the container covers much of the view: {inside} of {total}");
            }
        }
    }
}
