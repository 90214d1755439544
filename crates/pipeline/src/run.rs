//! `vipgran run`: simulate, render both views, analyse the synthetic frames as real footage
//! would be, bin the ground truth the same way, compare, and write profiles.h5, figures,
//! metrics.json and report.html. A new simulation's frames stream through a bounded queue
//! into rendering and analysis while it runs (frames are never stored unless asked); a stage
//! is skipped when its inputs are unchanged, and an interrupted simulation resumes.
//! The analysis' files are written into a staging folder and committed together, so that a
//! folder's profiles, figures, metrics and report always come from one analysis.

use crate::figures::write_figures_and_report;
use crate::progress;
use crate::render_frames::{sixteen_bit, Stored};
use crate::run_folder::{RunOptions, RunPaths, StageTimes, VIEWS};
use crate::velocity_run::{FrameViews, VelocityStreams};
use crate::RodStreams;
use crate::{
    renderers, simulate_streaming, simulate_to_file, write_density, CalibrationGrid, DensityStreams, SimulateOptions,
    TruthAccumulators,
};
use anyhow::{bail, Context, Result};
use config::{Config, TrackMode};
use formats::{Attr, CameraFile, FramesWriter, ProfilesWriter, RenderedFrom, Staging, TrajectoryReader};
use std::borrow::Cow;
use std::path::Path;
use std::time::Instant;

/// The files and folders of one analysis, committed together.
const ANALYSIS: [&str; 9] = [
    "profiles.h5",
    "frames.h5",
    "sample-bottom.png",
    "sample-bottom-tracks.csv",
    "sample-bottom-rods.csv",
    "calibration",
    "figures",
    "metrics.json",
    "report.html",
];

/// The analysis' files carried over when the analysis is reused (figures, metrics and report
/// are made again).
const REUSED: [&str; 5] =
    ["profiles.h5", "frames.h5", "sample-bottom.png", "sample-bottom-tracks.csv", "sample-bottom-rods.csv"];

/// Runs the whole pipeline for `cfg` into `dir`; returns the metrics written to metrics.json.
pub fn run_pipeline(cfg: &Config, dir: &Path, opt: &RunOptions) -> Result<serde_json::Value> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let committed = RunPaths::new(dir);
    let staging = Staging::begin(dir)?;
    let paths = RunPaths::staged(dir, staging.path());
    std::fs::create_dir_all(&paths.figures).with_context(|| format!("cannot create {}", paths.figures.display()))?;
    let mut times = StageTimes::default();

    let t = Instant::now();
    let stored = TrajectoryReader::open(&paths.trajectory).ok();
    let same_simulation =
        stored.as_ref().and_then(|r| r.config().ok()).is_some_and(|s| s.simulation_toml() == cfg.simulation_toml());
    let complete = same_simulation && stored.as_ref().is_some_and(|r| r.is_complete());
    drop(stored); // the simulation below reopens the file for writing
    let keep_frames = opt.keep_frames || opt.calibrate;
    let opt = &RunOptions { keep_frames, ..opt.clone() };
    if !same_simulation {
        let simulated = simulate_and_analyse(cfg, &paths, opt)?;
        times.stages.push(("simulate".into(), simulated, false));
        times.record("render + analyse", t, false);
    } else {
        if !complete {
            let sim = SimulateOptions {
                resume: true,
                force: true,
                quiet: opt.quiet,
                bars: None,
                threads: None,
                warm_up_threads: None,
            };
            if let Err(e) = simulate_to_file(cfg, &paths.trajectory, &sim) {
                eprintln!(
                    "warning: cannot resume {} ({e:#}); simulating again from the start",
                    paths.trajectory.display()
                );
                simulate_to_file(cfg, &paths.trajectory, &SimulateOptions { resume: false, ..sim })?;
            }
        }
        times.record("simulate", t, complete);
        let t = Instant::now();
        let analysed = analysis_is_current(&committed.profiles, cfg) && (!keep_frames || committed.frames.exists());
        if analysed {
            for name in REUSED {
                staging.keep(name)?;
            }
        } else {
            let reader = TrajectoryReader::open(&paths.trajectory)?;
            let snapshots = (0..reader.len()).map(|k| Ok((k, reader.snapshot(k)?)));
            analyse(cfg, &paths, opt, snapshots, None)?;
        }
        times.record("render + analyse", t, analysed);
    }

    if opt.calibrate {
        let t = Instant::now();
        let frames = formats::FramesH5::open(&paths.frames, None)?;
        let reader = TrajectoryReader::open(&paths.trajectory)?;
        let c = crate::calibrate(
            &frames,
            &reader,
            cfg,
            &CalibrationGrid::default(),
            cfg.velocity.periods,
            &paths.dir.join("calibration"),
            opt.quiet,
        )?;
        let heatmap =
            c.files.iter().find(|f| f.ends_with("calibration_heatmap.png")).expect("the calibration writes a heatmap");
        std::fs::copy(heatmap, paths.figures.join("calibration_heatmap.png"))
            .context("cannot copy the calibration heatmap")?;
        times.record("calibrate", t, false);
    }

    let t = Instant::now();
    let metrics = write_figures_and_report(cfg, &paths, &mut times, t, opt)?;
    staging.commit(&ANALYSIS)?;
    Ok(metrics)
}

/// Whether profiles.h5 was made from this very configuration.
fn analysis_is_current(profiles: &Path, cfg: &Config) -> bool {
    formats::read_profiles(profiles).is_ok_and(|p| p.text("config_toml") == Some(cfg.to_toml().as_str()))
}

/// Frames the simulation may run ahead of the analysis (snapshots of a few hundred rods:
/// kilobytes each).
const QUEUE_FRAMES: usize = 64;

/// Simulates `cfg` into a new trajectory while rendering and analysing its frames as they
/// come, through a bounded queue; returns the simulation's seconds. Each side stops when the
/// other fails (the simulation at a checkpoint, so a rerun resumes it) and the first failure
/// is reported.
fn simulate_and_analyse(cfg: &Config, paths: &RunPaths, opt: &RunOptions) -> Result<f64> {
    let bars = (!opt.quiet).then(indicatif::MultiProgress::new);
    // The warm-up has no frames for the analysis: it takes every core. The frames step on
    // one thread beside the analysis below `Simulation::THREADED_FROM` rods, on all above
    // (where the simulation is the slower side). Bitwise the same frames either way.
    let sim = SimulateOptions {
        resume: false,
        force: true,
        quiet: opt.quiet,
        bars: bars.clone(),
        threads: None,
        warm_up_threads: Some(rayon::current_num_threads()),
    };
    let (send, frames) = std::sync::mpsc::sync_channel::<(usize, config::Snapshot)>(QUEUE_FRAMES);
    std::thread::scope(|s| {
        let simulation = s.spawn(move || {
            let started = Instant::now();
            simulate_streaming(cfg, &paths.trajectory, &sim, &mut |k, snap| send.send((k, snap.clone())).is_ok())
                .map(|_| started.elapsed().as_secs_f64())
        });
        let analysed = analyse(cfg, paths, opt, frames.into_iter().map(Ok), bars.as_ref());
        let simulated = simulation.join().map_err(|_| anyhow::anyhow!("the simulation thread panicked"))?;
        match (simulated, analysed) {
            (Ok(seconds), Ok(())) => Ok(seconds),
            // a simulation stopped by the analysis' failure: the analysis' error is the cause
            (Err(e), Err(a)) if e.downcast_ref::<crate::simulate::Stopped>().is_some() => Err(a),
            (Err(e), _) => Err(e),
            (Ok(_), Err(a)) => Err(a),
        }
    })
}

/// Renders the frames `snapshots` (every frame of the run, in order) into the density,
/// velocity and truth accumulators and writes profiles.h5 (and frames.h5 when asked), at
/// 16 bit when a camera is 16 bit (as `vipgran render` writes them and `density` and `track`
/// analyse them), else at 8 bit.
fn analyse<I>(
    cfg: &Config,
    paths: &RunPaths,
    opt: &RunOptions,
    snapshots: I,
    bars: Option<&indicatif::MultiProgress>,
) -> Result<()>
where
    I: Iterator<Item = Result<(usize, config::Snapshot)>>,
{
    let renderers = renderers(cfg, &VIEWS);
    match sixteen_bit(&renderers) {
        true => analyse_at::<u16, _>(cfg, paths, opt, &renderers, snapshots, bars),
        false => analyse_at::<u8, _>(cfg, paths, opt, &renderers, snapshots, bars),
    }
}

/// [`analyse`] on frames of sample type `P` from `renderers` (both views).
fn analyse_at<P: Stored, I>(
    cfg: &Config,
    paths: &RunPaths,
    opt: &RunOptions,
    renderers: &[render::Renderer],
    snapshots: I,
    bars: Option<&indicatif::MultiProgress>,
) -> Result<()>
where
    I: Iterator<Item = Result<(usize, config::Snapshot)>>,
{
    let n_frames = cfg.run.frames;
    let views = VIEWS.to_vec();
    let camera = CameraFile::from_config(cfg, &VIEWS);
    let fpp = camera.phase_bins().map_err(anyhow::Error::msg)?.bins;
    let p = &cfg.particles;
    let mut density = DensityStreams::new(&camera, &views, &cfg.density, p.length_mm, p.diameter_mm)?;
    let edges = density.edges_mm();
    let mut truth = TruthAccumulators::new(edges.clone(), cfg)?;
    let rods_mode = cfg.velocity.mode == TrackMode::Rods;
    let both = cfg.velocity.compare_modes;
    let mut velocity = (!rods_mode || both)
        .then(|| VelocityStreams::new(&camera, &views, &cfg.velocity, edges.clone(), n_frames))
        .transpose()?;
    let mut rod_tracks =
        (rods_mode || both).then(|| RodStreams::new(&camera, &views, cfg, edges, n_frames)).transpose()?;
    let mut frames = match opt.keep_frames {
        true => {
            let mut w = FramesWriter::create_with_depth(&paths.frames, &camera, P::BITS)?;
            w.rendered_from(&RenderedFrom { simulation_toml: cfg.simulation_toml(), first_frame: 0 })?;
            Some(w)
        }
        false => None,
    };
    let sample = config::paper_phase(45, fpp);

    let pb = progress::among(bars, progress::bar(n_frames as u64, "frames", opt.quiet));
    pb.set_prefix("render + analyse");
    let mut seen = 0;
    // Per view, the 16-bit frames' stretch for the trackers (from the first batch).
    let mut stretches = vec![None; views.len()];
    for batch in crate::rendered_batches::<P, _>(snapshots, renderers) {
        let batch = batch?;
        for (k, snap, imgs) in &batch {
            truth.add(*k, snap)?;
            for (i, f) in imgs.iter().enumerate() {
                density.add(i, *k, &f.data, f.width, f.height)?;
                if let Some(w) = frames.as_mut() {
                    P::write(w, views[i], *k, f)?;
                }
            }
            if let Some(w) = frames.as_mut() {
                w.write_time(*k, snap.time, snap.piston_x)?;
            }
            if *k == sample {
                let png = paths.dir.join("sample-bottom.png");
                let tmp = formats::partial_path(&png);
                P::save_png(&imgs[0], &tmp).context("cannot write sample-bottom.png")?;
                std::fs::rename(&tmp, &png).context("cannot rename sample-bottom.png into place")?;
            }
        }
        let tracked: Vec<Vec<Cow<[u8]>>> = (0..views.len())
            .map(|i| {
                P::tracked(
                    &batch.iter().map(|(_, _, imgs)| imgs[i].data.as_slice()).collect::<Vec<_>>(),
                    &mut stretches[i],
                )
            })
            .collect();
        let views_of: Vec<FrameViews> = batch
            .iter()
            .enumerate()
            .map(|(j, (k, _, _))| (*k, tracked.iter().map(|t| t[j].as_ref()).collect()))
            .collect();
        if let Some(v) = velocity.as_mut() {
            v.add_batch(&views_of)?;
        }
        if let Some(r) = rod_tracks.as_mut() {
            r.add_batch(&views_of)?;
        }
        seen += batch.len();
        pb.inc(batch.len() as u64);
    }
    pb.finish_and_clear();
    if seen < n_frames {
        bail!("the simulation ended after {seen} of {n_frames} frames");
    }
    if let Some(w) = frames {
        w.finish()?;
    }
    let result = density.finish(Vec::new())?;
    let truth = truth.finish()?;
    let features = velocity.map(|v| v.finish()).transpose()?;
    let rods = rod_tracks.map(|r| r.finish());
    let mut w = ProfilesWriter::create(&paths.profiles, "vipgran.profiles")?;
    write_density(&mut w, &result, Some(&truth))?;
    let rod_counts: Vec<&[Vec<f64>]> = result.views.iter().map(|v| v.density.count.as_slice()).collect();
    let main = if rods_mode { rods.as_ref() } else { features.as_ref() }.context("the configured mode was not run")?;
    main.write(&mut w)?;
    main.write_coverage(&mut w, "", &rod_counts)?;
    if let (Some(features), Some(rods)) = (&features, &rods) {
        features.write_profiles(&mut w, "sparse/")?;
        rods.write_profiles(&mut w, "rods/")?;
        rods.write_coverage(&mut w, "rods/", &rod_counts)?;
    }
    if let Some(features) = &features {
        features.write_sample(&paths.dir.join("sample-bottom-tracks.csv"))?;
    }
    if let Some(rods) = &rods {
        rods.write_sample_rods(&paths.dir.join("sample-bottom-rods.csv"))?;
    }
    w.attr("config_toml", Attr::Text(cfg.to_toml()))?;
    w.attr("frames", Attr::Number(n_frames as f64))?;
    w.attr("frames_per_period", Attr::Number(fpp as f64))?;
    w.finish()?;
    Ok(())
}
