//! `vipgran density`: shadow-density profiles of footage (frames.h5 or an image folder with
//! camera.toml), phase-averaged, with the KS test, against the ground truth when given.

use anyhow::Result;
use config::Config;
use formats::{open_frames, ProfilesWriter, TrajectoryReader};
use pipeline::{density_figures, density_of_source, pistons_mm, truth_of_trajectory, write_density, write_density_csv, DensityFigureData};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// frames.h5, or a folder of PNG/TIFF/BMP/JPEG frames.
    frames: PathBuf,
    /// camera.toml (default: the one stored with the frames, or FOLDER/camera.toml).
    #[arg(long)]
    camera: Option<PathBuf>,
    /// trajectory.h5 of a simulation: adds the ground truth and the L1 distance to it.
    #[arg(long)]
    truth: Option<PathBuf>,
    /// Analysis configuration ([density] and [particles] keys); default: the trajectory's
    /// config with --truth, else the embedded default.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Override a key, e.g. --set density.estimator=linear (repeatable).
    #[arg(long)]
    set: Vec<String>,
    /// Skip frames that cannot be read (and report how many) instead of stopping.
    #[arg(long)]
    skip_bad: bool,
    /// Output density.h5 (density.csv and figures/ are written beside it).
    #[arg(short, long)]
    output: PathBuf,
    #[arg(short, long)]
    quiet: bool,
}

pub fn run(a: Args) -> Result<()> {
    let source = open_frames(&a.frames, a.camera.as_deref())?;
    let reader = a.truth.as_deref().map(TrajectoryReader::open).transpose()?;
    let cfg = match (&a.config, &reader) {
        (Some(p), _) => Config::from_file(p)?,
        (None, Some(r)) => r.config()?,
        (None, None) => Config::embedded_default(),
    }
    .with_overrides(&a.set)?;
    let p = &cfg.particles;
    let result = density_of_source(source.as_ref(), &cfg.density, p.length_mm, p.diameter_mm, a.skip_bad, a.quiet)?;
    let truth = match &reader {
        Some(r) => Some(truth_of_trajectory(r, result.edges_mm().to_vec(), 0..source.len().min(r.len()), a.quiet)?),
        None => None,
    };
    let mut w = ProfilesWriter::create(&a.output, "vipgran.density")?;
    write_density(&mut w, &result, truth.as_ref())?;
    w.finish()?;
    write_density_csv(&a.output.with_extension("csv"), &result, truth.as_ref())?;
    let camera = source.camera();
    let fpp = camera.frames_per_period().map_err(anyhow::Error::msg)?;
    let data = DensityFigureData {
        x: result.views[0].density.x_mm.clone(),
        views: result.views.iter().map(|v| (v.view.clone(), v.density.density.clone(), v.density.density_std.clone())).collect(),
        both: result.both.as_ref().map(|b| b.density.clone()),
        truth: truth.as_ref().map(|t| (t.density.density.clone(), t.density_spread.density.clone())),
    };
    let dir = a.output.parent().map(|p| p.join("figures")).unwrap_or_else(|| "figures".into());
    std::fs::create_dir_all(&dir)?;
    density_figures(&dir, &data, &pistons_mm(&camera.geometry(), camera.fps, fpp), fpp)?;
    if !result.skipped.is_empty() {
        eprintln!("skipped {} unreadable frames:", result.skipped.len());
        for s in result.skipped.iter().take(10) {
            eprintln!("  {s}");
        }
    }
    if !a.quiet {
        for v in &result.views {
            let a1 = v.density.single_area_px.unwrap_or(f64::NAN);
            eprintln!("{}: single-rod shadow area {a1:.0} px², {} phase bins", v.view, v.density.phases.len());
        }
    }
    Ok(())
}
