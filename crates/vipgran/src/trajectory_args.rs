//! The arguments `export`, `render` and `truth` share: the trajectory they read, which of its
//! frames, whether an unfinished one is accepted, whether outputs are replaced, and quiet.

use anyhow::Result;
use formats::TrajectoryReader;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct TrajectoryArgs {
    /// trajectory.h5 written by `vipgran simulate`.
    pub trajectory: PathBuf,
    /// Frames A:B of the trajectory (end exclusive; either end may be left out); default all.
    #[arg(long)]
    pub frames: Option<String>,
    /// Accept a trajectory whose simulation did not finish (use the frames it has).
    #[arg(long)]
    pub allow_incomplete: bool,
    /// Replace existing output files.
    #[arg(long)]
    pub force: bool,
    /// No progress bar.
    #[arg(short, long)]
    pub quiet: bool,
}

impl TrajectoryArgs {
    /// Opens the trajectory, refusing an unfinished one unless `--allow-incomplete`.
    pub fn open(&self) -> Result<TrajectoryReader> {
        crate::inputs::open_trajectory(&self.trajectory, self.allow_incomplete)
    }

    /// Refuses `outputs` that are the trajectory, or that exist without `--force`.
    pub fn check_outputs(&self, outputs: &[PathBuf]) -> Result<()> {
        crate::outputs::check(&[("trajectory", &self.trajectory)], outputs, self.force)
    }
}
