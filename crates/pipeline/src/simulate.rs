//! Simulation into trajectory.h5: warm-up, then one frame at a time, with a checkpoint at
//! every flush so that a killed run resumes and ends with the same frames as one never killed.
//! Each new frame can also be handed on as it is made (`vipgran run` analyses it meanwhile).

use crate::progress;
use anyhow::{bail, Context, Result};
use config::{Config, Snapshot};
use dem_core::Simulation;
use formats::{TrajectoryInfo, TrajectoryWriter};
use std::path::Path;
use std::time::Instant;

/// Frames held in memory between checkpoints at most (bytes): a checkpoint is taken early
/// when they would exceed it.
const MAX_PENDING_BYTES: usize = 64 << 20;

/// How to run a simulation into a file.
#[derive(Debug, Clone, Default)]
pub struct SimulateOptions {
    /// Continue an interrupted file instead of refusing to touch it.
    pub resume: bool,
    /// Replace an existing file.
    pub force: bool,
    /// No progress bar.
    pub quiet: bool,
    /// Draw the progress bars among these (when other stages show theirs at the same time).
    pub bars: Option<indicatif::MultiProgress>,
    /// Threads of the simulation; `None`: [`Simulation::threads_for`] the rods on rayon's
    /// threads (the cores, or `RAYON_NUM_THREADS`). The frames are bitwise the same for any
    /// number.
    pub threads: Option<usize>,
    /// Threads of the warm-up, if other than `threads` (`vipgran run` warms up on every core,
    /// while its analysis has no frames to work on, then steps the frames on `threads`).
    pub warm_up_threads: Option<usize>,
}

/// What a finished simulation did.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateReport {
    /// Frames in the file.
    pub frames: usize,
    /// Integration time step, s.
    pub dt_s: f64,
    /// Hertz contact time at the reference speed, s.
    pub contact_time_s: f64,
    /// Frames that were already in the file when resuming.
    pub resumed_at: usize,
    /// Wall-clock time of this call, s.
    pub wall_seconds: f64,
}

/// Every warning about `cfg`: its legal but suspicious settings and a time step that resolves
/// a contact in few steps; an error when the time step cannot resolve one at all.
pub fn config_warnings(cfg: &Config) -> Result<Vec<String>> {
    let mut out: Vec<String> = cfg.warnings().iter().map(|w| w.to_string()).collect();
    out.extend(dem_core::check_time_step(cfg)?);
    Ok(out)
}

/// How `n` threads set on `sim` step it.
fn say_threads(n: usize, sim: &Simulation) -> String {
    match (n, sim.threads()) {
        (1, _) => "one thread".to_string(),
        (_, 1) => "one thread (with friction the steps run on one)".to_string(),
        _ => format!("{n} threads"),
    }
}

/// A simulation stopped because the consumer of its frames went away; its file ends at a
/// checkpoint that `--resume` continues.
#[derive(Debug)]
pub struct Stopped {
    pub file: std::path::PathBuf,
    pub frame: usize,
}

impl std::fmt::Display for Stopped {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}: stopped at frame {}, as the analysis it feeds ended", self.file.display(), self.frame)
    }
}

impl std::error::Error for Stopped {}

/// Fails when a rod has left the box: the integration is unstable and the frames would be
/// meaningless.
fn ensure_stable(sim: &Simulation) -> Result<()> {
    match sim.escaped() {
        Some((rod, x)) => {
            let position_mm = x.map(|v| v * 1e3);
            Err(dem_core::DemError::Unstable { time_s: sim.time(), rod, position_mm }.into())
        }
        None => Ok(()),
    }
}

/// Simulates `cfg` into `out` (trajectory.h5 per the contract).
pub fn simulate_to_file(cfg: &Config, out: &Path, opt: &SimulateOptions) -> Result<SimulateReport> {
    simulate_streaming(cfg, out, opt, &mut |_, _| true)
}

/// As [`simulate_to_file`], handing each new frame (index, snapshot) to `sink` once it is
/// appended (frames already in a resumed file are not handed on). When `sink` returns false
/// the simulation takes a checkpoint (so `--resume` continues it) and fails with "stopped".
pub fn simulate_streaming(
    cfg: &Config,
    out: &Path,
    opt: &SimulateOptions,
    sink: &mut dyn FnMut(usize, &Snapshot) -> bool,
) -> Result<SimulateReport> {
    let started = Instant::now();
    if let Some(w) = dem_core::check_time_step(cfg)? {
        eprintln!("warning: {w}");
    }
    let resolved = cfg.to_toml();
    let (mut writer, mut sim) = if out.exists() && opt.resume {
        let (w, info, cp) = TrajectoryWriter::resume(out)?;
        let stored = Config::from_toml(&info.config_toml, &format!("{} (config_toml)", out.display()))?;
        if stored.simulation_toml() != cfg.simulation_toml() {
            bail!("{}: was simulated with a different configuration; resume it with the same one", out.display());
        }
        let sim = Simulation::restore(cfg, &cp).with_context(|| format!("{}: checkpoint", out.display()))?;
        (w, sim)
    } else {
        if out.exists() && !opt.force {
            bail!("{} exists: pass --resume to continue it or --force to replace it", out.display());
        }
        let partial = formats::partial_path(out);
        if partial.exists() {
            eprintln!(
                "{}: starting from the beginning, replacing {} (a simulation stopped during its warm-up, before \
                 its first checkpoint, has nothing to resume)",
                out.display(),
                partial.display()
            );
        }
        let sim = Simulation::new(cfg)?;
        let info = TrajectoryInfo {
            config_toml: resolved,
            dt_s: sim.dt(),
            fps: cfg.run.fps,
            frequency_hz: cfg.pistons.frequency_hz,
            n_particles: sim.len(),
        };
        (TrajectoryWriter::create(out, &info)?, sim)
    };
    // the threads rayon would use: all cores, or what RAYON_NUM_THREADS grants (a sweep's case)
    let threads = opt.threads.unwrap_or_else(|| Simulation::threads_for(sim.len(), rayon::current_num_threads()));
    let warm_up_threads = opt.warm_up_threads.filter(|_| sim.frames_done() == 0);
    sim.set_threads(warm_up_threads.unwrap_or(threads));
    let resumed_at = writer.frames();
    let name = out.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
    if !opt.quiet {
        eprintln!(
            "{name}: {} rods, dt = {:.3} µs (Hertz contact time {:.1} µs / {}), {} frames at {} fps, {}{}",
            sim.len(),
            sim.dt() * 1e6,
            sim.contact_time() * 1e6,
            cfg.run.dt_divisor,
            cfg.run.frames,
            cfg.run.fps,
            match warm_up_threads {
                Some(w) if w != threads =>
                    format!("warm-up on {}, frames on {}", say_threads(w, &sim), say_threads(threads, &sim)),
                _ => say_threads(threads, &sim),
            },
            if resumed_at > 0 { format!(", resuming at frame {resumed_at}") } else { String::new() }
        );
    }
    if sim.frames_done() == 0 {
        let periods = cfg.run.warmup_periods as u64;
        let pb = progress::among(opt.bars.as_ref(), progress::bar(periods, "warm-up periods", opt.quiet));
        pb.set_prefix(name.clone());
        for k in 1..=periods {
            sim.advance_to(k as f64 / cfg.pistons.frequency_hz);
            ensure_stable(&sim)?;
            pb.inc(1);
        }
        pb.finish_and_clear();
        sim.warm_up();
        sim.set_threads(threads);
        let first = sim.snapshot();
        writer.append(&first)?;
        writer.checkpoint(&sim.checkpoint())?;
        if !sink(0, &first) {
            return Err(Stopped { file: out.to_path_buf(), frame: 0 }.into());
        }
    }
    let pb = progress::among(opt.bars.as_ref(), progress::bar(cfg.run.frames as u64, "frames", opt.quiet));
    pb.set_prefix(name);
    pb.set_position(writer.frames() as u64);
    let (t_start, wall_start) = (sim.time(), Instant::now());
    let mut last_flush = Instant::now();
    while writer.frames() < cfg.run.frames {
        sim.advance_frame();
        ensure_stable(&sim)?;
        let snap = sim.snapshot();
        writer.append(&snap)?;
        if !sink(writer.frames() - 1, &snap) {
            writer.checkpoint(&sim.checkpoint())?;
            return Err(Stopped { file: out.to_path_buf(), frame: writer.frames() - 1 }.into());
        }
        if last_flush.elapsed().as_secs_f64() >= cfg.run.flush_interval_s || writer.pending_bytes() > MAX_PENDING_BYTES
        {
            writer.checkpoint(&sim.checkpoint())?;
            last_flush = Instant::now();
        }
        pb.inc(1);
        let wall = wall_start.elapsed().as_secs_f64();
        if wall > 0.0 {
            pb.set_message(format!("{:.3} simulated s per wall s", (sim.time() - t_start) / wall));
        }
    }
    writer.checkpoint(&sim.checkpoint())?;
    writer.finish()?;
    pb.finish_and_clear();
    Ok(SimulateReport {
        frames: cfg.run.frames,
        dt_s: sim.dt(),
        contact_time_s: sim.contact_time(),
        resumed_at,
        wall_seconds: started.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The frames of a run simulated with `opt`.
    fn frames(cfg: &Config, opt: &SimulateOptions) -> Vec<Snapshot> {
        let dir = tempfile::tempdir().unwrap();
        let mut got = Vec::new();
        simulate_streaming(cfg, &dir.path().join("trajectory.h5"), opt, &mut |_, s| {
            got.push(s.clone());
            true
        })
        .unwrap();
        got
    }

    #[test]
    fn a_warm_up_on_two_threads_gives_the_frames_of_one() {
        let toml = "[particles]\ncount = 60\n[run]\nwarmup_periods = 2\nframes = 3\n";
        let cfg = Config::from_toml(toml, "test").unwrap();
        let one = SimulateOptions { quiet: true, threads: Some(1), ..Default::default() };
        let two = SimulateOptions { warm_up_threads: Some(2), ..one.clone() };
        let (a, b) = (frames(&cfg, &one), frames(&cfg, &two));
        assert_eq!(a.len(), 3);
        assert!(a[0].time > 0.13, "frame 0 comes after two periods of warm-up");
        assert_eq!(a, b, "the frames do not depend on the warm-up's threads");
        assert_ne!(a[1].position, a[0].position, "the rods move");
    }
}
