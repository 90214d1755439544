//! Rendering a trajectory into frames.h5 (and PNG footage): snapshots read in order and
//! rendered in batches ([`crate::batches`]), so memory holds one batch whatever the frame
//! count.

use crate::progress;
use anyhow::{bail, Context, Result};
use config::Config;
use formats::{CameraFile, FramesWriter, RenderedFrom, TrajectoryReader};
use render::{Renderer, View};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One renderer per view, with the config's cameras and seed.
pub fn renderers(cfg: &Config, views: &[View]) -> Vec<Renderer> {
    let p = &cfg.particles;
    views
        .iter()
        .map(|&v| {
            let cam = match v {
                View::Bottom => &cfg.camera.bottom,
                View::Front => &cfg.camera.front,
            };
            Renderer::new(cam, v, p.length_mm * 1e-3, p.diameter_mm * 1e-3, cfg.geometry(), cfg.seed)
        })
        .collect()
}

/// Parses "bottom,front".
pub fn parse_views(s: &str) -> Result<Vec<View>> {
    let views: Vec<View> = s
        .split(',')
        .map(|v| v.trim().parse::<View>().map_err(|e| anyhow::anyhow!("--views: {e}")))
        .collect::<Result<_>>()?;
    if views.is_empty() {
        bail!("--views: name at least one of bottom, front");
    }
    Ok(views)
}

/// Parses "A:B" (either end may be left out) against `len` frames.
pub fn parse_range(s: Option<&str>, len: usize) -> Result<Range<usize>> {
    let Some(s) = s else { return Ok(0..len) };
    let (a, b) = s.split_once(':').with_context(|| format!("--frames {s:?}: expected A:B"))?;
    let a: usize = if a.is_empty() { 0 } else { a.parse().with_context(|| format!("--frames start {a:?}"))? };
    let b: usize = if b.is_empty() { len } else { b.parse().with_context(|| format!("--frames end {b:?}"))? };
    if a >= b || b > len {
        bail!("--frames {s}: needs start < end <= {len} (the trajectory's frame count)");
    }
    Ok(a..b)
}

/// The PNG file of frame `k` of `view` that `render --png DIR` writes, relative to DIR: one
/// sub-folder per view, as footage is read (with DIR/camera.toml beside them).
pub fn png_name(view: &str, k: usize) -> String {
    format!("{view}/frame-{k:06}.png")
}

/// What `vipgran render` was asked for.
#[derive(Debug, Clone)]
pub struct RenderOptions {
    pub views: Vec<View>,
    pub png_dir: Option<PathBuf>,
    pub frames: Option<String>,
    /// `key=value` overrides of the config stored in the trajectory (e.g. camera keys).
    pub set: Vec<String>,
    pub quiet: bool,
}

/// Renders a trajectory into frames.h5 (plus camera.toml beside it, and if asked PNGs in
/// `png_dir/<view>/` with `png_dir/camera.toml`).
pub fn render_to_file(trajectory: &Path, out: &Path, opt: &RenderOptions) -> Result<usize> {
    let reader = TrajectoryReader::open(trajectory)?;
    let cfg = reader.config()?.with_overrides(&opt.set)?;
    let range = parse_range(opt.frames.as_deref(), reader.len())?;
    let renderers = renderers(&cfg, &opt.views);
    let names: Vec<&str> = opt.views.iter().map(|v| v.name()).collect();
    let camera = CameraFile::from_config(&cfg, &names);
    let mut writer = FramesWriter::create(out, &camera)?;
    writer.rendered_from(&RenderedFrom {
        simulation_toml: reader.config()?.simulation_toml(),
        first_frame: range.start,
    })?;
    if let Some(d) = &opt.png_dir {
        for name in &names {
            let sub = d.join(name);
            std::fs::create_dir_all(&sub).with_context(|| format!("cannot create {}", sub.display()))?;
        }
    }
    let pb = progress::bar(range.len() as u64, "frames", opt.quiet);
    pb.set_prefix("render");
    let mut last_flush = Instant::now();
    let snapshots = range.clone().map(|k| Ok((k, reader.snapshot(k)?)));
    for batch in crate::batches::rendered_batches(snapshots, &renderers) {
        for (k, snap, frames) in batch? {
            let row = k - range.start;
            for ((name, f), r) in names.iter().zip(&frames).zip(&renderers) {
                writer.write(name, row, &f.data)?;
                if let Some(d) = &opt.png_dir {
                    let p = d.join(png_name(name, k));
                    // frames.h5 holds 8-bit frames; a 16-bit camera gets 16-bit PNGs
                    let saved =
                        if r.bit_depth() == 16 { r.render_u16(&snap, k as u64).save_png(&p) } else { f.save_png(&p) };
                    saved.with_context(|| format!("cannot write {}", p.display()))?;
                }
            }
            writer.write_time(row, snap.time, snap.piston_x)?;
            if last_flush.elapsed().as_secs_f64() > 5.0 {
                writer.flush()?;
                last_flush = Instant::now();
            }
            pb.inc(1);
        }
    }
    writer.finish()?;
    camera.save(&out.with_file_name("camera.toml"))?;
    if let Some(d) = &opt.png_dir {
        // The PNG folder is footage as it stands: its camera beside the view folders.
        camera.save(&d.join("camera.toml"))?;
    }
    pb.finish_and_clear();
    Ok(range.len())
}
