//! Velocity profiles of footage (frames.h5, image folders, TIFF stacks): the frames read in
//! batches ([`crate::batches`]; 16-bit footage through the recording's stretch) into the
//! analysis `[velocity] mode` asks for, pairwise trackers or rod tracks.

use crate::velocity_run::{FrameViews, PairTracks, VelocityResult, VelocityStreams};
use crate::RodStreams;
use anyhow::Result;
use config::{Config, TrackMode, VelocityAnalysis, View};
use formats::CameraFile;

/// Velocity profiles of every consecutive frame pair of `source` (the first
/// `velocity.periods` periods when not 0) with `cfg`'s `[velocity]` mode (the rods mode with
/// `cfg`'s rods), binned with slice edges `edges_mm`.
pub fn velocity_of_source(
    source: &dyn formats::FrameSource,
    cfg: &Config,
    edges_mm: Vec<f64>,
    quiet: bool,
) -> Result<VelocityResult> {
    let mut analysis = VelocityAnalyser::new(source.camera(), &source.views(), cfg, edges_mm, source.len())?;
    feed_source(source, analysis.last_frame() + 1, quiet, &mut |b| analysis.add_batch(b))?;
    analysis.finish()
}

/// The velocity analysis that `[velocity] mode` asks for: pairwise trackers or rod tracks.
pub enum VelocityAnalyser {
    /// Feature tracking (sparse or dense), pair by pair.
    Pairs(Box<VelocityStreams>),
    /// Rod-level tracking, frame by frame in order.
    Rods(Box<RodStreams>),
}

impl VelocityAnalyser {
    /// The analysis of `cfg`'s `[velocity] mode` for `views` of `camera`, slices `edges_mm`, a recording of `frames` frames.
    pub fn new(camera: &CameraFile, views: &[View], cfg: &Config, edges_mm: Vec<f64>, frames: usize) -> Result<Self> {
        Ok(match cfg.velocity.mode {
            TrackMode::Rods => VelocityAnalyser::Rods(Box::new(RodStreams::new(camera, views, cfg, edges_mm, frames)?)),
            _ => {
                VelocityAnalyser::Pairs(Box::new(VelocityStreams::new(camera, views, &cfg.velocity, edges_mm, frames)?))
            }
        })
    }

    /// Pairs k → k+1 are analysed for k below this.
    pub fn last_frame(&self) -> usize {
        match self {
            VelocityAnalyser::Pairs(s) => s.last_frame(),
            VelocityAnalyser::Rods(s) => s.last_frame(),
        }
    }

    /// Feeds consecutive frames (every view of each).
    pub fn add_batch(&mut self, batch: &[FrameViews]) -> Result<()> {
        match self {
            VelocityAnalyser::Pairs(s) => s.add_batch(batch),
            VelocityAnalyser::Rods(s) => s.add_batch(batch),
        }
    }

    /// The profiles of every view.
    pub fn finish(self) -> Result<VelocityResult> {
        match self {
            VelocityAnalyser::Pairs(s) => s.finish(),
            VelocityAnalyser::Rods(s) => Ok((*s).finish()),
        }
    }
}

/// As [`velocity_of_source`], also returning every pair's tracks (frame k, view, tracks).
pub fn tracks_of_source(
    source: &dyn formats::FrameSource,
    v: &VelocityAnalysis,
    edges_mm: Vec<f64>,
    quiet: bool,
) -> Result<(VelocityResult, Vec<PairTracks>)> {
    let mut streams = VelocityStreams::new(source.camera(), &source.views(), v, edges_mm, source.len())?.keep_tracks();
    feed_source(source, streams.last_frame() + 1, quiet, &mut |b| streams.add_batch(b))?;
    streams.finish_with_tracks()
}

/// Feeds the first `n` frames of `source` to `add`, in batches.
fn feed_source(
    source: &dyn formats::FrameSource,
    n: usize,
    quiet: bool,
    add: &mut dyn FnMut(&[FrameViews]) -> Result<()>,
) -> Result<()> {
    let views = source.views();
    let pb = crate::progress::bar(n as u64, "frames", quiet);
    pb.set_prefix("track");
    // 16-bit footage reaches the tracker through one stretch per view for the whole recording
    let stretch: Vec<Option<formats::Stretch>> =
        views.iter().map(|v| formats::Stretch::of_source(source, *v)).collect::<formats::Result<_>>()?;
    let read = |k: usize| -> Result<(usize, Vec<Vec<u8>>)> {
        let frames =
            views.iter().zip(&stretch).map(|(view, s)| Ok(source.read(*view, k)?.to_u8(s.as_ref()).into_owned()));
        Ok((k, frames.collect::<formats::Result<_>>()?))
    };
    for frames in crate::batches::batches((0..n).map(read), crate::batches::batch_len()) {
        let frames = frames?;
        let refs: Vec<FrameViews> =
            frames.iter().map(|(k, f)| (*k, f.iter().map(|g| g.as_slice()).collect())).collect();
        add(&refs)?;
        pb.inc(refs.len() as u64);
    }
    pb.finish_and_clear();
    Ok(())
}
