//! Rod-level velocity profiles (`[velocity] mode = "rods"`): one [`rods::RodTracker`] per
//! view follows the rods through the frames in order (views in parallel), and the links of
//! each pair k → k+1 are binned by the rods' centres at frame k, with their in-plane rotation.

use crate::velocity_run::{container_mask, velocity_scale, FrameViews, Tracker, Tracks, VelocityResult, ViewVelocity};
use anyhow::Result;
use config::{Auto, Config, View};
use formats::CameraFile;
use rayon::prelude::*;
use rods::{RodFrame, RodLink, RodLinks, RodParams, RodProfiles, RodTracker};

/// The rod tracker's parameters for `cfg`'s rods (`particles.length_mm`, `diameter_mm`) at
/// `px_per_mm`, with the `[velocity]` rods keys; blur "auto" is the bottom camera's.
pub fn rod_params(cfg: &Config, px_per_mm: f64) -> RodParams {
    let v = &cfg.velocity;
    let blur = match v.rods_blur_sigma_px {
        Auto::Auto => cfg.camera.bottom.blur_sigma_px,
        Auto::Value(b) => b,
    };
    RodParams {
        max_position_std_px: v.rods_max_position_std_px,
        min_visible: v.rods_min_visible,
        sweeps: v.rods_sweeps,
        max_missed: v.rods_max_missed,
        ..RodParams::for_rods(cfg.particles.length_mm, cfg.particles.diameter_mm, px_per_mm, blur)
    }
}

struct ViewRods {
    name: View,
    camera: formats::ViewCamera,
    tracker: RodTracker,
    profiles: RodProfiles,
    /// The frame the tracker saw last.
    last: Option<usize>,
}

/// Tracks rods through frames as they stream past and bins their links.
pub struct RodStreams {
    camera: CameraFile,
    views: Vec<ViewRods>,
    params: RodParams,
    /// Pairs k → k+1 are binned for k < this.
    last_pair: usize,
    /// Pairs binned per phase bin (per view).
    pairs_per_phase: Vec<u64>,
    bins: config::PhaseBins,
    sample_frame: usize,
    sample: Option<Vec<RodLink>>,
    links: usize,
    pairs: usize,
}

impl RodStreams {
    /// For `views` of `camera` with `cfg`'s rods and `[velocity]` keys, slices `edges_mm`,
    /// over a recording of `frames` frames (the first `velocity.periods` periods unless 0).
    pub fn new(camera: &CameraFile, views: &[View], cfg: &Config, edges_mm: Vec<f64>, frames: usize) -> Result<Self> {
        let bins = camera.phase_bins().map_err(anyhow::Error::msg)?;
        let fpp = bins.bins;
        let mut out = Vec::new();
        let mut params = None;
        for &name in views {
            let cam = camera.require(name).map_err(anyhow::Error::msg)?.clone();
            let p = rod_params(cfg, cam.px_per_mm);
            params.get_or_insert(p);
            out.push(ViewRods {
                name,
                tracker: RodTracker::new(p, cam.width_px, cam.height_px)?,
                profiles: RodProfiles::new(edges_mm.clone(), bins)?,
                camera: cam,
                last: None,
            });
        }
        let last = frames.saturating_sub(1);
        let periods = cfg.velocity.periods;
        Ok(RodStreams {
            camera: camera.clone(),
            views: out,
            params: params.ok_or_else(|| anyhow::anyhow!("rod tracking needs at least one view"))?,
            last_pair: if periods == 0 { last } else { bins.frames_in(periods).min(last) },
            pairs_per_phase: vec![0; fpp],
            bins,
            sample_frame: config::paper_phase(45, fpp),
            sample: None,
            links: 0,
            pairs: 0,
        })
    }

    /// The last frame index this stream needs.
    pub fn last_frame(&self) -> usize {
        self.last_pair
    }

    /// Feeds consecutive frames (every view of each); a gap in the frame indices starts the
    /// tracks afresh.
    pub fn add_batch(&mut self, batch: &[FrameViews]) -> Result<()> {
        let (camera, last_pair) = (&self.camera, self.last_pair);
        let results: Vec<Vec<(usize, RodFrame)>> = self
            .views
            .par_iter_mut()
            .enumerate()
            .map(|(v, view)| {
                let mut out = Vec::new();
                for (k, imgs) in batch.iter().filter(|(k, _)| *k <= last_pair) {
                    if view.last.is_some_and(|l| l + 1 != *k) {
                        view.tracker =
                            RodTracker::new(*view.tracker.params(), view.camera.width_px, view.camera.height_px)?;
                    }
                    let mask = container_mask(camera, &view.camera, view.name, *k as f64 / camera.fps);
                    let frame = view.tracker.push(imgs[v], Some(&mask))?;
                    if view.last.is_some_and(|l| l + 1 == *k) {
                        let faces = camera.geometry().pistons((k - 1) as f64 / camera.fps).0;
                        let cam = velocity_scale(camera, view.name, &view.camera);
                        view.profiles.add(k - 1, &frame.links, &cam, (faces[0] * 1e3, faces[1] * 1e3))?;
                        out.push((k - 1, frame));
                    }
                    view.last = Some(*k);
                }
                Ok(out)
            })
            .collect::<Result<_>>()?;
        for (v, pairs) in results.into_iter().enumerate() {
            for (k, frame) in pairs {
                self.links += frame.links.len();
                self.pairs += 1;
                if v == 0 {
                    self.pairs_per_phase[self.bins.of(k).1] += 1;
                    if k == self.sample_frame {
                        self.sample = Some(frame.links);
                    }
                }
            }
        }
        Ok(())
    }

    /// The profiles of every view, with the rotation profiles and the sample pair's links.
    pub fn finish(self) -> VelocityResult {
        let mut views = Vec::new();
        let mut rotation = Vec::new();
        for v in &self.views {
            let (p, r) = v.profiles.finish();
            views.push(ViewVelocity { view: v.name, p });
            rotation.push(r);
        }
        VelocityResult {
            views,
            sample: self.sample.as_ref().map(|l| Tracks::Rods(RodLinks::of(l))),
            pairs: self.pairs,
            features: self.links,
            tracker: Tracker::Rods(self.params),
            rods: Some(crate::velocity_run::RodExtras {
                rotation,
                pairs_per_phase: self.pairs_per_phase,
                sample_links: self.sample.unwrap_or_default(),
            }),
        }
    }
}
