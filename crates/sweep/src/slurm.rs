//! A sweep as a Slurm job array: `DIR/sweep.sbatch` with one array task per case, each
//! running `vipgran sweep DIR --case $SLURM_ARRAY_TASK_ID`, its time and memory estimated
//! from the largest case.

use crate::cases::Sweep;
use anyhow::{Context, Result};
use config::Config;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// How the array is submitted.
#[derive(Debug, Clone)]
pub struct SlurmOptions {
    /// The vipgran binary the tasks run (an absolute path on the cluster's shared file system).
    pub program: PathBuf,
    /// At most this many tasks at once (`%M`); none for no limit.
    pub max_parallel: Option<usize>,
    /// `--cpus-per-task`: the two views are analysed in parallel, so 2 by default.
    pub cpus_per_task: usize,
    /// Further `#SBATCH` options, e.g. `--partition=short` (passed through unchanged).
    pub extra: Vec<String>,
}

/// Seconds per rod and simulated frame (warm-up included) of the DEM, measured on the
/// embedded default (367 rods of 3 mm, 44 s for 1,800 frames on one core).
const SIMULATE_S_PER_ROD_FRAME: f64 = 6.7e-5;
/// Seconds per pixel of every view and frame for rendering and the sparse and rods
/// analyses (0.15 s per 1024 x 900 frame of one view).
const ANALYSE_S_PER_PIXEL: f64 = 1.6e-7;

/// The wall time (s) and memory (MB) one case is expected to need on one core per view:
/// three times the cost model above plus 10 minutes, and 1 GB plus 64 frames in flight.
pub fn estimate(cfg: &Config) -> (f64, f64) {
    let per_period = config::frames_per_period(cfg.run.fps, cfg.pistons.frequency_hz).unwrap_or(1);
    let simulated = (cfg.run.warmup_periods as usize * per_period + cfg.run.frames) as f64;
    let pixels = [&cfg.camera.bottom, &cfg.camera.front].iter().map(|c| (c.width_px * c.height_px) as f64).sum::<f64>();
    let seconds = simulated * cfg.particles.count as f64 * SIMULATE_S_PER_ROD_FRAME
        + cfg.run.frames as f64 * pixels * ANALYSE_S_PER_PIXEL;
    (3.0 * seconds + 600.0, 1024.0 + 64.0 * 4.0 * pixels / 1e6)
}

/// The job script for the sweep in `dir` (absolute paths, so that it runs from anywhere).
pub fn sbatch_script(dir: &Path, sweep: &Sweep, opt: &SlurmOptions) -> Result<String> {
    let dir = std::path::absolute(dir).with_context(|| format!("{}", dir.display()))?;
    let (mut seconds, mut mem_mb) = (0f64, 0f64);
    for c in &sweep.cases {
        let (s, m) = estimate(&c.config);
        (seconds, mem_mb) = (seconds.max(s), mem_mb.max(m));
    }
    let minutes = (seconds / 60.0).ceil() as u64;
    let last = sweep.cases.len().saturating_sub(1);
    let mut s = String::from("#!/bin/bash\n");
    writeln!(s, "# vipgran sweep of {} cases ({}); one array task per case.", sweep.cases.len(), dir.display())?;
    writeln!(s, "#SBATCH --job-name=vipgran-sweep")?;
    match opt.max_parallel {
        Some(m) => writeln!(s, "#SBATCH --array=0-{last}%{m}")?,
        None => writeln!(s, "#SBATCH --array=0-{last}")?,
    }
    writeln!(s, "#SBATCH --cpus-per-task={}", opt.cpus_per_task)?;
    writeln!(s, "#SBATCH --mem={}M", (mem_mb / 256.0).ceil() as u64 * 256)?;
    writeln!(s, "#SBATCH --time={}:{:02}:00", minutes / 60, minutes % 60)?;
    writeln!(s, "#SBATCH --output={}", dir.join("logs").join("case-%a.log").display())?;
    for a in &opt.extra {
        writeln!(s, "#SBATCH {a}")?;
    }
    writeln!(s, "export RAYON_NUM_THREADS=${{SLURM_CPUS_PER_TASK:-{}}}", opt.cpus_per_task)?;
    writeln!(s, "exec '{}' sweep '{}' --case \"$SLURM_ARRAY_TASK_ID\" --quiet", opt.program.display(), dir.display())?;
    Ok(s)
}

/// Writes `DIR/sweep.sbatch` for the sweep stored in `dir` and returns its path and text.
pub fn write_sbatch(dir: &Path, opt: &SlurmOptions) -> Result<(PathBuf, String)> {
    let sweep = Sweep::read(dir)?;
    let script = sbatch_script(dir, &sweep, opt)?;
    let path = dir.join("sweep.sbatch");
    formats::write_then_rename(&path, script.as_bytes())?;
    Ok((path, script))
}
