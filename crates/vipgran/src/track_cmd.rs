//! `vipgran track`: velocity profiles of footage by sparse feature tracking (PyTrx's
//! calcSparseVelocity, natively), against the ground truth when a trajectory is given.

use anyhow::Result;
use config::Config;
use formats::{open_frames, Attr, ProfilesWriter, TrajectoryReader};
use pipeline::{et_figures, kinetic_energy, paper_phase, pistons_mm, relative_l2, slice_grid, truth_of_trajectory, velocity_of_source, write_truth};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// frames.h5, or a folder of PNG/TIFF/BMP/JPEG frames.
    frames: PathBuf,
    /// camera.toml (default: the one stored with the frames, or FOLDER/camera.toml).
    #[arg(long)]
    camera: Option<PathBuf>,
    /// trajectory.h5 of a simulation: adds the ground truth and E_T's error against it.
    #[arg(long)]
    truth: Option<PathBuf>,
    /// Analysis configuration ([velocity] and [density] keys); default: the trajectory's
    /// config with --truth, else the embedded default.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Override a key, e.g. --set velocity.window_px=20 (repeatable).
    #[arg(long)]
    set: Vec<String>,
    /// Output velocity.h5; figures go to figures/ beside it.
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
    let camera = source.camera().clone();
    let fpp = camera.frames_per_period().map_err(anyhow::Error::msg)?;
    let grid = slice_grid(&camera, &source.views()[0], &cfg.density)?;
    let edges = grid.edges_mm();
    let result = velocity_of_source(source.as_ref(), &cfg.velocity, edges.clone(), a.quiet)?;
    let truth = match &reader {
        Some(r) => Some(truth_of_trajectory(r, edges.clone(), 0..source.len().min(r.len()), a.quiet)?),
        None => None,
    };
    let et = kinetic_energy(&result.views);
    let et_truth = truth.as_ref().map(|t| t.velocity.et());
    let x: Vec<f64> = edges.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let mut w = ProfilesWriter::create(&a.output, "vipgran.velocity")?;
    w.vector("x_mm", &x)?;
    w.vector("edges_mm", &edges)?;
    result.write(&mut w)?;
    if let Some(t) = &truth {
        write_truth(&mut w, t)?;
    }
    w.attr("frames_per_period", Attr::Number(fpp as f64))?;
    w.attr("source", Attr::Text(source.name()))?;
    w.finish()?;
    let dir = a.output.parent().map(|p| p.join("figures")).unwrap_or_else(|| "figures".into());
    std::fs::create_dir_all(&dir)?;
    et_figures(&dir, &x, &et, et_truth.as_deref(), &pistons_mm(&camera.geometry(), camera.fps, fpp), fpp)?;
    if !a.quiet {
        eprintln!("{} frame pairs tracked, {} features kept", result.pairs, result.features);
        if let Some(t) = &et_truth {
            let err: Vec<String> = [15, 35, 55]
                .iter()
                .map(|&n| {
                    let k = paper_phase(n, fpp);
                    format!("frame {k}: {:.3}", relative_l2(&et[k], &t[k]))
                })
                .collect();
            eprintln!("E_T relative L2 error against truth: {}", err.join(", "));
        }
    }
    Ok(())
}
