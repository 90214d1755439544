//! `vipgran run`: the end-to-end pipeline, from a configuration (or the embedded default) to
//! profiles, figures, metrics and a report.

use anyhow::Result;
use config::Config;
use pipeline::{run_pipeline, RunOptions};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Configuration (TOML); none runs the embedded default (`vipgran config --default`).
    config: Option<PathBuf>,
    /// Output folder.
    #[arg(short, long, default_value = "out")]
    output: PathBuf,
    /// Override a key, e.g. --set particles.count=183 (repeatable).
    #[arg(long)]
    set: Vec<String>,
    /// Also store the rendered frames in OUTPUT/frames.h5.
    #[arg(long)]
    keep_frames: bool,
    /// Also calibrate the tracker against truth (keeps the frames; grid in OUTPUT/calibration).
    #[arg(long)]
    calibrate: bool,
    /// No progress bars.
    #[arg(short, long)]
    quiet: bool,
}

pub fn run(a: Args) -> Result<()> {
    let cfg = match &a.config {
        Some(p) => Config::from_file(p)?,
        None => Config::embedded_default(),
    }
    .with_overrides(&a.set)?;
    if let Some(c) = &a.config {
        let outputs: Vec<PathBuf> = ["trajectory.h5", "profiles.h5", "frames.h5", "metrics.json", "report.html"]
            .iter()
            .map(|f| a.output.join(f))
            .collect();
        crate::outputs::check_not_inputs(&[("configuration", c)], &outputs)?;
    }
    let _lock = pipeline::lock_run_folder(&a.output)?;
    let opt = RunOptions { keep_frames: a.keep_frames, calibrate: a.calibrate, quiet: a.quiet };
    let m = run_pipeline(&cfg, &a.output, &opt)?;
    if !a.quiet {
        let d = &m["accuracy"]["density"]["both_density"];
        let v = &m["accuracy"]["velocity"];
        eprintln!(
            "{}: density L1 vs truth at frame 45 = {} (both views); E_T relative error at frames 15/35/55 = {} / {} / {}",
            a.output.display(),
            d["l1_frame45"],
            v["et_relative_l2_frame15"],
            v["et_relative_l2_frame35"],
            v["et_relative_l2_frame55"]
        );
        eprintln!("report: {}", a.output.join("report.html").display());
    }
    Ok(())
}
