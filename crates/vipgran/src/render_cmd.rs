//! `vipgran render`: a trajectory as the back-lit cameras see it, into frames.h5 (+ camera.toml).

use crate::trajectory_args::TrajectoryArgs;
use anyhow::Result;
use pipeline::{parse_range, parse_views, png_name, render_to_file, RenderOptions};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    input: TrajectoryArgs,
    /// Output frames.h5 (camera.toml is written beside it).
    #[arg(short, long)]
    output: PathBuf,
    /// Views to render, comma-separated.
    #[arg(long, default_value = "bottom,front")]
    views: String,
    /// Also write every frame as PNG into this folder.
    #[arg(long)]
    png: Option<PathBuf>,
    /// Override a key of the stored config, e.g. --set camera.bottom.noise_sigma=0 (repeatable).
    #[arg(long)]
    set: Vec<String>,
}

pub fn run(a: Args) -> Result<()> {
    let views = parse_views(&a.views)?;
    let t = a.input;
    let reader = t.open()?;
    let mut outputs = vec![a.output.clone(), a.output.with_file_name("camera.toml")];
    if let Some(d) = &a.png {
        let range = parse_range(t.frames.as_deref(), reader.len())?;
        outputs.push(d.join("camera.toml"));
        outputs.extend(views.iter().flat_map(|v| range.clone().map(move |k| d.join(png_name(*v, k)))));
    }
    drop(reader); // rendering reopens it
    t.check_outputs(&outputs)?;
    let opt = RenderOptions { views, png_dir: a.png, frames: t.frames, set: a.set, quiet: t.quiet };
    let n = render_to_file(&t.trajectory, &a.output, &opt)?;
    if !t.quiet {
        eprintln!("{}: {n} frames of {}", a.output.display(), a.views);
    }
    Ok(())
}
