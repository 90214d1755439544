//! `vipgran truth`: ground-truth profiles of a trajectory with the analysis' slices and phase bins.

use anyhow::Result;
use pipeline::{config_slice_edges, parse_range, truth_of_trajectory, write_truth_file};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// trajectory.h5 written by `vipgran simulate`.
    trajectory: PathBuf,
    /// Output truth.h5.
    #[arg(short, long)]
    output: PathBuf,
    /// Frames A:B (end exclusive).
    #[arg(long)]
    frames: Option<String>,
    /// Override a key of the stored config, e.g. --set density.slice_px=20 (repeatable).
    #[arg(long)]
    set: Vec<String>,
    /// Accept a trajectory whose simulation did not finish (use the frames it has).
    #[arg(long)]
    allow_incomplete: bool,
    /// Replace an existing output file.
    #[arg(long)]
    force: bool,
    #[arg(short, long)]
    quiet: bool,
}

pub fn run(a: Args) -> Result<()> {
    crate::outputs::check(&[("trajectory", &a.trajectory)], std::slice::from_ref(&a.output), a.force)?;
    let reader = crate::inputs::open_trajectory(&a.trajectory, a.allow_incomplete)?;
    let cfg = reader.config()?.with_overrides(&a.set)?;
    let edges = config_slice_edges(&cfg)?;
    let range = parse_range(a.frames.as_deref(), reader.len())?;
    let truth = truth_of_trajectory(&reader, edges, range.clone(), a.quiet)?;
    write_truth_file(&a.output, &truth, cfg.density.slice_px, range, &a.trajectory)
}
