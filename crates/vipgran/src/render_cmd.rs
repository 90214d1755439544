//! `vipgran render`: a trajectory as the back-lit cameras see it, into frames.h5 (+ camera.toml).

use anyhow::Result;
use pipeline::{parse_range, parse_views, png_name, render_to_file, RenderOptions};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// trajectory.h5 written by `vipgran simulate`.
    trajectory: PathBuf,
    /// Output frames.h5 (camera.toml is written beside it).
    #[arg(short, long)]
    output: PathBuf,
    /// Views to render, comma-separated.
    #[arg(long, default_value = "bottom,front")]
    views: String,
    /// Also write every frame as PNG into this folder.
    #[arg(long)]
    png: Option<PathBuf>,
    /// Frames A:B of the trajectory (end exclusive; either end may be left out).
    #[arg(long)]
    frames: Option<String>,
    /// Override a key of the stored config, e.g. --set camera.bottom.noise_sigma=0 (repeatable).
    #[arg(long)]
    set: Vec<String>,
    /// Accept a trajectory whose simulation did not finish (render the frames it has).
    #[arg(long)]
    allow_incomplete: bool,
    /// Replace existing output files (frames.h5, camera.toml, PNGs).
    #[arg(long)]
    force: bool,
    /// No progress bar.
    #[arg(short, long)]
    quiet: bool,
}

pub fn run(a: Args) -> Result<()> {
    let views = parse_views(&a.views)?;
    let reader = crate::inputs::open_trajectory(&a.trajectory, a.allow_incomplete)?;
    let mut outputs = vec![a.output.clone(), a.output.with_file_name("camera.toml")];
    if let Some(d) = &a.png {
        let range = parse_range(a.frames.as_deref(), reader.len())?;
        outputs.push(d.join("camera.toml"));
        outputs.extend(views.iter().flat_map(|v| range.clone().map(move |k| d.join(png_name(*v, k)))));
    }
    drop(reader); // rendering reopens it
    crate::outputs::check(&[("trajectory", &a.trajectory)], &outputs, a.force)?;
    let opt = RenderOptions { views, png_dir: a.png, frames: a.frames, set: a.set, quiet: a.quiet };
    let n = render_to_file(&a.trajectory, &a.output, &opt)?;
    if !a.quiet {
        eprintln!("{}: {n} frames of {}", a.output.display(), a.views);
    }
    Ok(())
}
