//! The arguments `density`, `track` and `calibrate` share: footage, its camera, the optional
//! ground truth and the analysis configuration.

use anyhow::Result;
use config::Config;
use formats::{open_frames, FrameSource, TrajectoryReader};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Footage {
    /// frames.h5, or a folder of PNG/TIFF/BMP/JPEG frames.
    pub frames: PathBuf,
    /// camera.toml (default: the one stored with the frames, or FOLDER/camera.toml).
    #[arg(long)]
    pub camera: Option<PathBuf>,
    /// trajectory.h5 of a simulation: adds the ground truth and the error against it.
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// Analysis configuration ([density], [velocity] and [particles] keys); default: the
    /// trajectory's config with --truth, else the embedded default.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Override a config key, e.g. --set velocity.window_px=20 (repeatable).
    #[arg(long)]
    pub set: Vec<String>,
}

/// Opened footage, its truth and the configuration to analyse it with.
pub struct Opened {
    pub source: Box<dyn FrameSource>,
    pub truth: Option<TrajectoryReader>,
    pub cfg: Config,
}

impl Footage {
    pub fn open(&self) -> Result<Opened> {
        let source = open_frames(&self.frames, self.camera.as_deref())?;
        let truth = self.truth.as_deref().map(TrajectoryReader::open).transpose()?;
        let cfg = match (&self.config, &truth) {
            (Some(p), _) => Config::from_file(p)?,
            (None, Some(r)) => r.config()?,
            (None, None) => Config::embedded_default(),
        }
        .with_overrides(&self.set)?;
        Ok(Opened { source, truth, cfg })
    }
}

/// The figures folder beside an output file.
pub fn figures_beside(output: &Path) -> Result<PathBuf> {
    let dir = match output.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.join("figures"),
        _ => PathBuf::from("figures"),
    };
    std::fs::create_dir_all(&dir).map_err(|e| anyhow::anyhow!("cannot create {}: {e}", dir.display()))?;
    Ok(dir)
}
