//! Shadow-density analysis of footage (paper, "Confirmation of the density profile
//! analysis"): both estimators per view, streamed frame by frame, the views' average, the KS
//! gas/cluster test per phase, and density.h5 / CSV output with every parameter recorded.

use crate::progress;
use crate::truth::Truth;
use anyhow::{Context, Result};
use config::{DensityAnalysis, Estimator, View};
use density::{average_views, ks_per_phase, DensityAccumulator, DensityParams, DensityProfiles, KsTest, SliceGrid};
use formats::{Attr, CameraFile, FrameSource, ProfilesWriter};
use std::path::Path;

/// Both estimators' accumulators of one view.
struct ViewAccumulators {
    name: View,
    linear: DensityAccumulator,
    overlap: DensityAccumulator,
}

/// The density of one view.
#[derive(Debug, Clone)]
pub struct ViewDensity {
    /// The view.
    pub view: View,
    /// With the configured estimator.
    pub density: DensityProfiles,
    /// With the paper's linear estimator.
    pub linear: DensityProfiles,
    /// With the overlap-aware estimator n = -(A/a1) ln(1 - s).
    pub overlap: DensityProfiles,
    /// The KS gas/cluster test per phase bin (`None` where too few slices hold rods).
    pub ks: Vec<Option<KsTest>>,
}

/// The density analysis of all views.
#[derive(Debug, Clone)]
pub struct DensityResult {
    /// One per view, in the footage's order.
    pub views: Vec<ViewDensity>,
    /// The average of the two views, when both are present.
    pub both: Option<DensityProfiles>,
    /// Frames that could not be read and were skipped.
    pub skipped: Vec<String>,
    /// The `[density]` parameters used.
    pub params: DensityAnalysis,
}

impl DensityResult {
    /// The slice edges along x, mm.
    pub fn edges_mm(&self) -> &[f64] {
        &self.views[0].density.edges_mm
    }
}

/// The slice grid of view `view` over the region between the closest piston positions.
pub fn slice_grid(camera: &CameraFile, view: View, d: &DensityAnalysis) -> Result<SliceGrid> {
    let g = camera.geometry();
    let (x0, x1) = g.inner_region_m();
    let v = camera.require(view).map_err(anyhow::Error::msg)?;
    let half = view.wall_half_extent(&g) * 1e3;
    Ok(SliceGrid::new(&v.to_camera(), (x0 * 1e3, x1 * 1e3), half, d.slice_px)?)
}

/// The slice edges (mm) of a simulation config's bottom camera: the ground truth's slices
/// where no footage gives them.
pub fn config_slice_edges(cfg: &config::Config) -> Result<Vec<f64>> {
    Ok(slice_grid(&CameraFile::from_config(cfg, &[View::Bottom]), View::Bottom, &cfg.density)?.edges_mm())
}

/// Streams frames of every view into the shadow-density accumulators.
pub struct DensityStreams {
    camera: CameraFile,
    views: Vec<ViewAccumulators>,
    params: DensityAnalysis,
}

impl DensityStreams {
    /// For the views `views` of `camera`, rods of `length_mm` x `diameter_mm`.
    pub fn new(
        camera: &CameraFile,
        views: &[View],
        d: &DensityAnalysis,
        length_mm: f64,
        diameter_mm: f64,
    ) -> Result<Self> {
        let bins = camera.phase_bins().map_err(anyhow::Error::msg)?;
        let mut accs = Vec::new();
        for &name in views {
            let v = camera.require(name).map_err(anyhow::Error::msg)?;
            let grid = slice_grid(camera, name, d)?;
            let make = |e: Estimator| -> Result<DensityAccumulator> {
                let mut p = DensityParams::from_config(d, length_mm, diameter_mm, v.px_per_mm);
                p.estimator = e;
                Ok(DensityAccumulator::new(p, grid.clone(), bins, None)?)
            };
            accs.push(ViewAccumulators { name, linear: make(Estimator::Linear)?, overlap: make(Estimator::Overlap)? });
        }
        Ok(DensityStreams { camera: camera.clone(), views: accs, params: d.clone() })
    }

    /// The slice edges (mm) of the first view, which the ground truth bins with.
    pub fn edges_mm(&self) -> Vec<f64> {
        self.views[0].linear.grid().edges_mm()
    }

    /// Adds frame `k` of view number `view` at its own bit depth (a 16-bit frame is
    /// thresholded on its 16-bit histogram).
    pub fn add_frame(&mut self, view: usize, k: usize, f: &formats::GrayFrame) -> Result<()> {
        match &f.pixels {
            formats::Pixels::U8(d) => self.add(view, k, d, f.width, f.height),
            formats::Pixels::U16(d) => self.add(view, k, d, f.width, f.height),
        }
    }

    /// Adds frame `k` of view number `view` (in the order given to [`DensityStreams::new`]),
    /// 8- or 16-bit pixels `px` of `w` x `h`.
    pub fn add<T: density::Pixel>(&mut self, view: usize, k: usize, px: &[T], w: usize, h: usize) -> Result<()> {
        let t = k as f64 / self.camera.fps;
        let pistons = self.camera.geometry().pistons(t).0;
        let v = &mut self.views[view];
        for acc in [&mut v.linear, &mut v.overlap] {
            acc.add_with_pistons(k, px, w, h, pistons).with_context(|| format!("{} frame {k}", v.name))?;
        }
        Ok(())
    }

    /// The profiles of every view (and their average), with the frames skipped as `skipped`.
    pub fn finish(self, skipped: Vec<String>) -> Result<DensityResult> {
        let mut views = Vec::new();
        for v in self.views {
            let (linear, overlap) = (v.linear.finish()?, v.overlap.finish()?);
            let density = match self.params.estimator {
                Estimator::Linear => linear.clone(),
                Estimator::Overlap => overlap.clone(),
            };
            let ks = ks_per_phase(&density, self.params.ks_alpha)?;
            views.push(ViewDensity { view: v.name, density, linear, overlap, ks });
        }
        let both = match views.as_slice() {
            [a, b] => Some(average_views(&a.density, &b.density)?),
            _ => None,
        };
        Ok(DensityResult { views, both, skipped, params: self.params })
    }
}

/// The shadow density of every frame of `source`; unreadable frames are an error, or
/// skipped and reported with `skip_bad`.
pub fn density_of_source(
    source: &dyn FrameSource,
    d: &DensityAnalysis,
    length_mm: f64,
    diameter_mm: f64,
    skip_bad: bool,
    quiet: bool,
) -> Result<DensityResult> {
    let views = source.views();
    let mut streams = DensityStreams::new(source.camera(), &views, d, length_mm, diameter_mm)?;
    let pb = progress::bar(source.len() as u64, "frames", quiet);
    pb.set_prefix("density");
    let mut skipped = Vec::new();
    for k in 0..source.len() {
        for (i, view) in views.iter().enumerate() {
            match source.read(*view, k) {
                Ok(f) => streams.add_frame(i, k, &f)?,
                Err(e) if skip_bad => skipped.push(e.to_string()),
                Err(e) => return Err(e.into()),
            }
        }
        pb.inc(1);
    }
    pb.finish_and_clear();
    streams.finish(skipped)
}

fn write_profile(w: &mut ProfilesWriter, prefix: &str, p: &DensityProfiles) -> Result<()> {
    w.matrix(&format!("{prefix}/density"), &p.density)?;
    w.matrix(&format!("{prefix}/density_std"), &p.density_std)?;
    w.matrix(&format!("{prefix}/density_count"), &p.count)?;
    Ok(())
}

/// The L1 distance of each phase bin's profile to the truth's.
pub fn l1_per_phase(a: &DensityProfiles, truth: &DensityProfiles) -> Vec<f64> {
    let dx = a.widths_mm();
    a.density.iter().zip(&truth.density).map(|(p, t)| density::l1_distance(p, t, &dx).unwrap_or(f64::NAN)).collect()
}

/// Writes the density analysis (and the ground truth, when given) into an open profiles file.
pub fn write_density(w: &mut ProfilesWriter, r: &DensityResult, truth: Option<&Truth>) -> Result<()> {
    let first = &r.views[0].density;
    w.slices(&first.edges_mm)?;
    w.vector("phases", &first.phases.iter().map(|&p| p as f64).collect::<Vec<_>>())?;
    for v in &r.views {
        write_profile(w, v.view.name(), &v.density)?;
        w.matrix(&format!("{}/density_linear", v.view), &v.linear.density)?;
        w.matrix(&format!("{}/density_overlap", v.view), &v.overlap.density)?;
        let ks = |f: fn(&KsTest) -> f64| -> Vec<f64> { v.ks.iter().map(|k| k.as_ref().map_or(f64::NAN, f)).collect() };
        w.vector(&format!("{}/ks_statistic", v.view), &ks(|k| k.statistic))?;
        w.vector(&format!("{}/ks_p_value", v.view), &ks(|k| k.p_value))?;
        w.vector(&format!("{}/ks_cluster", v.view), &ks(|k| (k.verdict == density::Verdict::Cluster) as u8 as f64))?;
        w.attr(&format!("{}_single_area_px", v.view), Attr::Number(v.density.single_area_px.unwrap_or(f64::NAN)))?;
        w.attr(&format!("{}_mean_threshold", v.view), Attr::Number(v.density.mean_level.unwrap_or(f64::NAN)))?;
        if let Some(t) = truth {
            w.vector(&format!("{}/l1_vs_truth", v.view), &l1_per_phase(&v.density, &t.density))?;
        }
    }
    if let Some(b) = &r.both {
        w.matrix("both/density", &b.density)?;
        w.matrix("both/density_std", &b.density_std)?;
        if let Some(t) = truth {
            w.vector("both/l1_vs_truth", &l1_per_phase(b, &t.density))?;
        }
    }
    if let Some(t) = truth {
        crate::truth::write_truth(w, t)?;
    }
    let p = &r.params;
    let threshold = match p.threshold {
        config::Threshold::Otsu => Attr::Text("otsu".into()),
        config::Threshold::Level(v) => Attr::Number(v),
    };
    w.attr("threshold", threshold)?;
    w.attr("slice_px", Attr::Number(p.slice_px))?;
    w.attr("estimator", Attr::Text(format!("{:?}", p.estimator).to_lowercase()))?;
    w.attr("ks_alpha", Attr::Number(p.ks_alpha))?;
    w.attr("frames_per_bin_min", Attr::Number(first.frames.iter().copied().min().unwrap_or(0) as f64))?;
    w.attr("skipped_frames", Attr::Number(r.skipped.len() as f64))?;
    Ok(())
}

/// density.csv: one row per phase bin and slice, the views, their average and the truth.
pub fn write_density_csv(path: &Path, r: &DensityResult, truth: Option<&Truth>) -> Result<()> {
    let mut header = vec!["phase".to_string(), "x_mm".into()];
    for v in &r.views {
        header.extend([
            v.view.name().to_string(),
            format!("{}_std", v.view),
            format!("{}_linear", v.view),
            format!("{}_overlap", v.view),
        ]);
    }
    if r.both.is_some() {
        header.push("both".into());
    }
    if truth.is_some() {
        header.extend(["truth".into(), "truth_spread".into()]);
    }
    let mut out = header.join(",") + "\n";
    let first = &r.views[0].density;
    for (row, phase) in first.phases.iter().enumerate() {
        for (s, x) in first.x_mm.iter().enumerate() {
            let mut cells = vec![phase.to_string(), format!("{x:.4}")];
            for v in &r.views {
                for p in [&v.density.density, &v.density.density_std, &v.linear.density, &v.overlap.density] {
                    cells.push(format!("{:.6}", p[row][s]));
                }
            }
            if let Some(b) = &r.both {
                cells.push(format!("{:.6}", b.density[row][s]));
            }
            if let Some(t) = truth {
                cells.push(format!("{:.6}", t.density.density[row][s]));
                cells.push(format!("{:.6}", t.density_spread.density[row][s]));
            }
            out += &(cells.join(",") + "\n");
        }
    }
    formats::write_then_rename(path, out.as_bytes())?;
    Ok(())
}
