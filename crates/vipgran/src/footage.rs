//! The arguments `density` and `track` share: footage, its camera, the optional ground truth
//! and the analysis configuration.

use crate::inputs::{check_truth_matches, open_trajectory};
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
    /// Accept a --truth whose simulation did not finish (use the frames it has).
    #[arg(long)]
    pub allow_incomplete: bool,
    /// Replace existing output files.
    #[arg(long)]
    pub force: bool,
}

/// Opened footage, its truth and the configuration to analyse it with.
pub struct Opened {
    pub source: Box<dyn FrameSource>,
    pub truth: Option<TrajectoryReader>,
    pub cfg: Config,
}

impl Footage {
    /// The files read, by what they are (to keep outputs off them).
    pub fn inputs(&self) -> Vec<(&'static str, &Path)> {
        let mut v = vec![("frames", self.frames.as_path())];
        v.extend(self.camera.as_deref().map(|p| ("--camera", p)));
        v.extend(self.truth.as_deref().map(|p| ("--truth", p)));
        v.extend(self.config.as_deref().map(|p| ("--config", p)));
        v
    }

    /// Opens the footage and the truth, checked against each other.
    pub fn open(&self) -> Result<Opened> {
        let source = with_drive(open_frames(&self.frames, self.camera.as_deref())?, &self.frames)?;
        let truth = self.truth.as_deref().map(|p| open_trajectory(p, self.allow_incomplete)).transpose()?;
        if let Some(t) = &truth {
            check_truth_matches(source.as_ref(), t)?;
        }
        let cfg = match (&self.config, &truth) {
            (Some(p), _) => Config::from_file(p)?,
            (None, Some(r)) => r.config()?,
            (None, None) => Config::embedded_default(),
        }
        .with_overrides(&self.set)?;
        Ok(Opened { source, truth, cfg })
    }
}

/// Footage whose camera leaves out the piston phase or frequency gets those its pistons show
/// (found as `vipgran camera` finds them, docs/camera-from-footage.md), said on stderr, with a
/// warning where the pistons disagree with the camera's frequency or drive.
fn with_drive(source: Box<dyn FrameSource>, frames: &Path) -> Result<Box<dyn FrameSource>> {
    let cam = source.camera();
    if cam.phase_deg.is_some() && cam.frequency_hz.is_some() {
        return Ok(source);
    }
    let view = source.views()[0];
    let fit = crate::camera_cmd::fit_view(source.as_ref(), view, true)?.fits[0];
    let mut cam = cam.clone();
    let (phase, hz) = (crate::camera_cmd::degrees(fit.phase_rad), fit.cycles_per_frame * cam.fps);
    let drive = crate::camera_cmd::drive_name(fit.drive);
    let missing = match (cam.phase_deg, cam.frequency_hz) {
        (None, None) => "phase_deg nor frequency_hz",
        (None, Some(_)) => "phase_deg",
        _ => "frequency_hz",
    };
    eprintln!(
        "{}: the camera gives no {missing}; the pistons in the {view} view give {phase:.2}° at the first frame \
         ({drive} drive, {hz:.4} Hz, faces fitted to {:.3} px rms)",
        source.name(),
        fit.residual_px
    );
    match cam.frequency_hz {
        Some(f) if (hz / f - 1.0).abs() > 0.01 => {
            eprintln!("warning: the pistons move at {hz:.4} Hz, the camera says {f} Hz")
        }
        Some(_) => {}
        None => {
            let f = crate::camera_cmd::snapped_frequency(fit.cycles_per_frame, cam.fps);
            eprintln!("{}: frequency_hz = {f} ({})", source.name(), crate::camera_cmd::binning(cam.fps, f));
            cam.frequency_hz = Some(f);
        }
    }
    let same_drive = matches!(
        (fit.drive, cam.mode),
        (pistons::Drive::Mirror, config::PistonMode::Mirror) | (pistons::Drive::Parallel, config::PistonMode::Parallel)
    );
    if !same_drive {
        eprintln!("warning: the pistons move in the {drive} drive, the camera says {:?}", cam.mode);
    }
    if cam.phase_deg.is_none() {
        cam.phase_deg = Some(phase);
    }
    Ok(formats::open_footage(frames, Some(cam))?)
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
