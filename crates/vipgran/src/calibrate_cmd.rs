//! `vipgran calibrate`: grid search of the tracking parameters against ground truth.

use anyhow::Result;
use formats::open_frames;
use pipeline::{calibrate, CalibrationGrid};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// frames.h5 (or an image folder) rendered from the trajectory.
    frames: PathBuf,
    /// The trajectory the frames were rendered from.
    #[arg(long)]
    truth: PathBuf,
    /// camera.toml (default: the one stored with the frames).
    #[arg(long)]
    camera: Option<PathBuf>,
    /// Window sizes to try, px.
    #[arg(long, value_delimiter = ',', default_value = "10,20,30,40,50")]
    windows: Vec<usize>,
    /// Backtracking thresholds to try, px.
    #[arg(long, value_delimiter = ',', default_value = "1,2,5,10,20")]
    backtracks: Vec<f64>,
    /// Histogram equalisation settings to try (false,true).
    #[arg(long, value_delimiter = ',', default_value = "false,true")]
    equalize: Vec<bool>,
    /// Also score the dense correlation mode.
    #[arg(long)]
    dense: bool,
    /// Also score the rods mode (rod-level tracking).
    #[arg(long)]
    rods: bool,
    /// Periods of the recording to use (0 = all).
    #[arg(long, default_value_t = 20)]
    periods: usize,
    /// Override a key of the trajectory's config (repeatable).
    #[arg(long)]
    set: Vec<String>,
    /// Accept a --truth whose simulation did not finish (use the frames it has).
    #[arg(long)]
    allow_incomplete: bool,
    /// Replace the results of an earlier calibration in the output folder.
    #[arg(long)]
    force: bool,
    /// Output folder (calibration.csv, calibration_heatmap.png, best.toml, figures).
    #[arg(short, long)]
    output: PathBuf,
    #[arg(short, long)]
    quiet: bool,
}

pub fn run(a: Args) -> Result<()> {
    let mut inputs = vec![("frames", a.frames.as_path()), ("--truth", a.truth.as_path())];
    inputs.extend(a.camera.as_deref().map(|p| ("--camera", p)));
    let outputs: Vec<PathBuf> =
        ["calibration.csv", "calibration_heatmap.png", "best.toml"].iter().map(|f| a.output.join(f)).collect();
    crate::outputs::check(&inputs, &outputs, a.force)?;
    let source = open_frames(&a.frames, a.camera.as_deref())?;
    let reader = crate::inputs::open_trajectory(&a.truth, a.allow_incomplete)?;
    crate::inputs::check_truth_matches(source.as_ref(), &reader)?;
    let cfg = reader.config()?.with_overrides(&a.set)?;
    let grid = CalibrationGrid {
        windows_px: a.windows,
        backtracks_px: a.backtracks,
        equalize: a.equalize,
        dense: a.dense,
        rods: a.rods,
    };
    let c = calibrate(source.as_ref(), &reader, &cfg, &grid, a.periods, &a.output, a.quiet)?;
    let b = &c.best;
    println!(
        "best: {:?} mode, window {} px, backtracking {} px, equalisation {}: E_T relative error {:.3} (frames 15/35/55: {:.3} / {:.3} / {:.3})",
        b.mode,
        b.window_px,
        b.backtrack_px,
        if b.equalize { "on" } else { "off" },
        b.mean_error,
        b.errors[0],
        b.errors[1],
        b.errors[2]
    );
    for f in &c.files {
        println!("wrote {}", f.display());
    }
    Ok(())
}
