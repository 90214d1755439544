//! Rendering a trajectory into frames.h5 (and PNG footage): snapshots read in order and
//! rendered in batches ([`crate::batches`]), so memory holds one batch whatever the frame
//! count.

use crate::progress;
use crate::Rendered;
use anyhow::{bail, Context, Result};
use config::Config;
use formats::{CameraFile, FramesWriter, RenderedFrom, TrajectoryReader};
use render::{Frame, Renderer, View};
use std::borrow::Cow;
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
pub fn png_name(view: View, k: usize) -> String {
    format!("{view}/frame-{k:06}.png")
}

/// What `vipgran render` was asked for.
#[derive(Debug, Clone)]
pub struct RenderOptions {
    /// The views to render.
    pub views: Vec<View>,
    /// Also write PNG footage here (`<view>/frame-NNNNNN.png` and camera.toml).
    pub png_dir: Option<PathBuf>,
    /// Frames "A:B" of the trajectory (default all).
    pub frames: Option<String>,
    /// `key=value` overrides of the config stored in the trajectory (e.g. camera keys).
    pub set: Vec<String>,
    /// No progress bar.
    pub quiet: bool,
}

/// Renders a trajectory into frames.h5 (plus camera.toml beside it, and if asked PNGs in
/// `png_dir/<view>/` with `png_dir/camera.toml`).
pub fn render_to_file(trajectory: &Path, out: &Path, opt: &RenderOptions) -> Result<usize> {
    let reader = TrajectoryReader::open(trajectory)?;
    let cfg = reader.config()?.with_overrides(&opt.set)?;
    let range = parse_range(opt.frames.as_deref(), reader.len())?;
    let renderers = renderers(&cfg, &opt.views);
    let names = &opt.views;
    let camera = CameraFile::from_config(&cfg, names);
    let deep = sixteen_bit(&renderers);
    let mut writer = FramesWriter::create_with_depth(out, &camera, if deep { 16 } else { 8 })?;
    writer.rendered_from(&RenderedFrom {
        simulation_toml: reader.config()?.simulation_toml(),
        first_frame: range.start,
    })?;
    if let Some(d) = &opt.png_dir {
        for name in names {
            let sub = d.join(name.name());
            std::fs::create_dir_all(&sub).with_context(|| format!("cannot create {}", sub.display()))?;
        }
    }
    let pb = progress::bar(range.len() as u64, "frames", opt.quiet);
    pb.set_prefix("render");
    let to = Output { writer: &mut writer, names, png_dir: opt.png_dir.as_deref(), first: range.start };
    let snapshots = range.clone().map(|k| Ok((k, reader.snapshot(k)?)));
    match deep {
        true => write_rendered::<u16>(to, crate::rendered_batches(snapshots, &renderers), &pb)?,
        false => write_rendered::<u8>(to, crate::rendered_batches(snapshots, &renderers), &pb)?,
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

/// Whether frames of `renderers` are stored and analysed at 16 bit: one bit depth per
/// recording, 16 when a view's camera is 16 bit.
pub(crate) fn sixteen_bit(renderers: &[Renderer]) -> bool {
    renderers.iter().any(|r| r.bit_depth() == 16)
}

/// Where `vipgran render` puts frames.
struct Output<'a> {
    writer: &'a mut FramesWriter,
    names: &'a [View],
    png_dir: Option<&'a Path>,
    /// The trajectory frame that is row 0 of the file.
    first: usize,
}

/// A frame sample type as `vipgran render` and `vipgran run` store and analyse it: frames.h5
/// rows, PNGs, and the 8-bit images the trackers take.
pub(crate) trait Stored: render::Pixel + density::Pixel {
    /// The bit depth of frames.h5 for this type.
    const BITS: u32;
    fn write(w: &mut FramesWriter, view: View, row: usize, f: &Frame<Self>) -> Result<()>;
    fn save_png(f: &Frame<Self>, path: &Path) -> std::io::Result<()>;
    /// One view's frames as the trackers see them: 8-bit frames as they are; 16-bit frames
    /// through `stretch`, the view's percentile stretch (docs/footage-16-bit.md), made from
    /// these frames when it is `None` (the first batch of the recording).
    fn tracked<'a>(frames: &[&'a [Self]], stretch: &mut Option<formats::Stretch>) -> Vec<Cow<'a, [u8]>>;
}

impl Stored for u8 {
    const BITS: u32 = 8;
    fn write(w: &mut FramesWriter, view: View, row: usize, f: &Frame<u8>) -> Result<()> {
        Ok(w.write(view, row, &f.data)?)
    }
    fn save_png(f: &Frame<u8>, path: &Path) -> std::io::Result<()> {
        f.save_png(path)
    }
    fn tracked<'a>(frames: &[&'a [u8]], _: &mut Option<formats::Stretch>) -> Vec<Cow<'a, [u8]>> {
        frames.iter().map(|f| Cow::Borrowed(*f)).collect()
    }
}

impl Stored for u16 {
    const BITS: u32 = 16;
    fn write(w: &mut FramesWriter, view: View, row: usize, f: &Frame<u16>) -> Result<()> {
        Ok(w.write_u16(view, row, &f.data)?)
    }
    fn save_png(f: &Frame<u16>, path: &Path) -> std::io::Result<()> {
        f.save_png(path)
    }
    fn tracked<'a>(frames: &[&'a [u16]], stretch: &mut Option<formats::Stretch>) -> Vec<Cow<'a, [u8]>> {
        let s = stretch.get_or_insert_with(|| formats::Stretch::of_frames(frames));
        frames.iter().map(|f| Cow::Owned(s.apply(f))).collect()
    }
}

/// Writes rendered batches into frames.h5 (flushed every 5 s) and the PNGs.
fn write_rendered<P: Stored>(
    to: Output,
    batches: impl Iterator<Item = Result<Vec<Rendered<P>>>>,
    pb: &indicatif::ProgressBar,
) -> Result<()> {
    let mut last_flush = Instant::now();
    for batch in batches {
        for (k, snap, frames) in batch? {
            let row = k - to.first;
            for (name, f) in to.names.iter().zip(&frames) {
                P::write(to.writer, *name, row, f)?;
                if let Some(d) = to.png_dir {
                    let p = d.join(png_name(*name, k));
                    P::save_png(f, &p).with_context(|| format!("cannot write {}", p.display()))?;
                }
            }
            to.writer.write_time(row, snap.time, snap.piston_x)?;
            if last_flush.elapsed().as_secs_f64() > 5.0 {
                to.writer.flush()?;
                last_flush = Instant::now();
            }
            pb.inc(1);
        }
    }
    Ok(())
}
