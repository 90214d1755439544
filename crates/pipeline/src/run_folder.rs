//! A run folder's vocabulary, shared by the run itself (run.rs) and its figures and report
//! (figures.rs): what was asked, where each output goes, and the time each stage took.

use render::View;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What `vipgran run` was asked for.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Also store the rendered frames in DIR/frames.h5.
    pub keep_frames: bool,
    /// Also run the calibration grid search over the tracking parameters (keeps the frames).
    pub calibrate: bool,
    /// No progress bars.
    pub quiet: bool,
}

/// Where a run puts its outputs.
#[derive(Debug, Clone)]
pub struct RunPaths {
    /// The folder the analysis' files are written in.
    pub dir: PathBuf,
    /// DIR/trajectory.h5, the simulation.
    pub trajectory: PathBuf,
    /// profiles.h5: every profile and its truth.
    pub profiles: PathBuf,
    /// frames.h5, with `--keep-frames`.
    pub frames: PathBuf,
    /// The figures folder.
    pub figures: PathBuf,
    /// metrics.json: accuracy against truth, energies, stage times.
    pub metrics: PathBuf,
    /// report.html.
    pub report: PathBuf,
}

impl RunPaths {
    /// The outputs of a run in folder `dir`.
    pub fn new(dir: &Path) -> RunPaths {
        RunPaths {
            dir: dir.to_path_buf(),
            trajectory: dir.join("trajectory.h5"),
            profiles: dir.join("profiles.h5"),
            frames: dir.join("frames.h5"),
            figures: dir.join("figures"),
            metrics: dir.join("metrics.json"),
            report: dir.join("report.html"),
        }
    }

    /// The analysis' files in the staging folder `stage` of the run folder `dir`.
    pub fn staged(dir: &Path, stage: &Path) -> RunPaths {
        RunPaths { trajectory: dir.join("trajectory.h5"), ..RunPaths::new(stage) }
    }
}

/// Seconds spent per stage (0 when a stage was reused).
#[derive(Debug, Clone, Default)]
pub struct StageTimes {
    /// (stage, seconds, reused) in the order run.
    pub stages: Vec<(String, f64, bool)>,
}

impl StageTimes {
    pub(crate) fn record(&mut self, name: &str, started: Instant, reused: bool) {
        self.stages.push((name.to_string(), started.elapsed().as_secs_f64(), reused));
    }
}

/// The two cameras' views, in the order the profiles store them.
pub const VIEWS: [View; 2] = [View::Bottom, View::Front];
