//! `vipgran truth`: ground-truth profiles of a trajectory with the analysis' slices and phase bins.

use crate::trajectory_args::TrajectoryArgs;
use anyhow::Result;
use pipeline::{config_slice_edges, parse_range, truth_of_trajectory, write_truth_file};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    input: TrajectoryArgs,
    /// Output truth.h5.
    #[arg(short, long)]
    output: PathBuf,
    /// Override a key of the stored config, e.g. --set density.slice_px=20 (repeatable).
    #[arg(long)]
    set: Vec<String>,
}

pub fn run(a: Args) -> Result<()> {
    let t = &a.input;
    t.check_outputs(std::slice::from_ref(&a.output))?;
    let reader = t.open()?;
    let cfg = reader.config()?.with_overrides(&a.set)?;
    let edges = config_slice_edges(&cfg)?;
    let range = parse_range(t.frames.as_deref(), reader.len())?;
    let truth = truth_of_trajectory(&reader, edges, range.clone(), t.quiet)?;
    write_truth_file(&a.output, &truth, cfg.density.slice_px, range, &t.trajectory)
}
