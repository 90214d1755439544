//! Calibration of the tracker against ground truth (paper: "a comprehensive search for the
//! best combination of ... window size and backtracking threshold"): every window size and
//! equalisation is tracked once with the largest threshold; each smaller threshold re-bins
//! the same tracks (a point kept at threshold t is one whose backtrack error is below t).

use crate::figures::{et_figures, pistons_mm, relative_l2};
use crate::{kinetic_energy, tracks_of_source, truth_of_trajectory, Tracker, Tracks, VelocityBins};
use anyhow::{bail, Result};
use config::paper_phase;
use config::{Config, TrackMode, VelocityAnalysis};
use formats::{FrameSource, TrajectoryReader};
use std::path::{Path, PathBuf};

/// The parameter grid.
#[derive(Debug, Clone)]
pub struct CalibrationGrid {
    /// LK window sides to try, px.
    pub windows_px: Vec<usize>,
    /// Forward-backward thresholds to try, px.
    pub backtracks_px: Vec<f64>,
    /// Histogram equalisation off and/or on.
    pub equalize: Vec<bool>,
    /// Also score the dense mode (with the `[velocity]` dense parameters).
    pub dense: bool,
    /// Also score the rods mode (with the `[velocity]` rods parameters).
    pub rods: bool,
}

impl Default for CalibrationGrid {
    /// Around the paper's best (window 30 px, backtracking 10 px), equalisation off and on.
    fn default() -> Self {
        CalibrationGrid {
            windows_px: vec![10, 20, 30, 40, 50],
            backtracks_px: vec![1.0, 2.0, 5.0, 10.0, 20.0],
            equalize: vec![false, true],
            dense: true,
            rods: true,
        }
    }
}

/// One grid point's error against truth.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationRow {
    /// The tracking mode scored.
    pub mode: TrackMode,
    /// Sparse: the LK window; dense: the template side; rods: 0.
    pub window_px: usize,
    /// Sparse: the forward-backward threshold, px; otherwise 0.
    pub backtrack_px: f64,
    /// Whether the frames were equalised.
    pub equalize: bool,
    /// Relative L2 error of E_T at the paper's frames 15, 35, 55 of 60, and their mean.
    pub errors: [f64; 3],
    /// Mean of `errors`.
    pub mean_error: f64,
    /// Features (rods mode: links) binned over the recording.
    pub features: usize,
}

/// What the calibration found and wrote.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// Every grid point scored, in grid order.
    pub rows: Vec<CalibrationRow>,
    /// The point with the smallest mean error.
    pub best: CalibrationRow,
    /// The files written (CSV, heatmap, best.toml, E_T figures).
    pub files: Vec<PathBuf>,
}

/// Runs the grid over the frames of `source` (the first `periods` periods, 0 = all) against
/// the trajectory's truth and writes calibration.csv, calibration_heatmap.png, best.toml and
/// the best point's E_T figures into `dir`.
pub fn calibrate(
    source: &dyn FrameSource,
    truth: &TrajectoryReader,
    cfg: &Config,
    grid: &CalibrationGrid,
    periods: usize,
    dir: &Path,
    quiet: bool,
) -> Result<Calibration> {
    if grid.windows_px.is_empty() || grid.backtracks_px.is_empty() || grid.equalize.is_empty() {
        bail!("the calibration grid is empty: give at least one window, backtracking threshold and equalisation");
    }
    std::fs::create_dir_all(dir)?;
    let camera = source.camera().clone();
    let bins = camera.phase_bins().map_err(anyhow::Error::msg)?;
    let fpp = bins.bins;
    let edges = crate::slice_grid(&camera, source.views()[0], &cfg.density)?.edges_mm();
    let n = if periods == 0 { source.len() } else { (bins.frames_in(periods) + 1).min(source.len()) };
    let et_truth = truth_of_trajectory(truth, edges.clone(), 0..n.min(truth.len()), quiet)?.velocity.et();
    let max_bt = grid.backtracks_px.iter().cloned().fold(f64::MIN, f64::max);
    // relative L2 error of E_T at the paper's frames 15, 35, 55 of 60, and their mean
    let score = |et: &[Vec<f64>]| {
        let errors = [15, 35, 55].map(|f| relative_l2(&et[paper_phase(f, fpp)], &et_truth[paper_phase(f, fpp)]));
        (errors, errors.iter().sum::<f64>() / 3.0)
    };
    let mut rows = Vec::new();
    let mut best_et: Option<(f64, Vec<Vec<f64>>)> = None;
    for &window in &grid.windows_px {
        for &eq in &grid.equalize {
            let v = VelocityAnalysis {
                window_px: window,
                backtrack_px: max_bt,
                equalize: eq,
                periods,
                ..cfg.velocity.clone()
            };
            if !quiet {
                eprintln!("calibration: window {window} px, equalisation {}", if eq { "on" } else { "off" });
            }
            let (_, tracks) = tracks_of_source(source, &v, edges.clone(), quiet)?;
            for &bt in &grid.backtracks_px {
                let mut bins = VelocityBins::new(&camera, &source.views(), edges.clone())?;
                for (k, view, t) in &tracks {
                    if let Tracks::Sparse(t) = t {
                        bins.add_filtered(*k, *view, t, bt as f32)?;
                    }
                }
                let r = bins.finish(Tracker::Sparse(crate::sparse_params(&v)), None);
                let et = kinetic_energy(&r.views);
                let (errors, mean_error) = score(&et);
                if best_et.as_ref().is_none_or(|(e, _)| mean_error < *e) {
                    best_et = Some((mean_error, et));
                }
                let mode = TrackMode::Sparse;
                let features = r.features;
                rows.push(CalibrationRow {
                    mode,
                    window_px: window,
                    backtrack_px: bt,
                    equalize: eq,
                    errors,
                    mean_error,
                    features,
                });
            }
        }
    }
    // Whole modes, scored with their `[velocity]` parameters.
    let modes = [(grid.dense, TrackMode::Dense), (grid.rods, TrackMode::Rods)];
    for mode in modes.into_iter().filter_map(|(on, m)| on.then_some(m)) {
        if !quiet {
            eprintln!("calibration: {} mode", mode.name());
        }
        let v = VelocityAnalysis { mode, periods, ..cfg.velocity.clone() };
        let r =
            crate::velocity_of_source(source, &Config { velocity: v.clone(), ..cfg.clone() }, edges.clone(), quiet)?;
        let et = kinetic_energy(&r.views);
        let (errors, mean_error) = score(&et);
        if best_et.as_ref().is_none_or(|(e, _)| mean_error < *e) {
            best_et = Some((mean_error, et));
        }
        rows.push(CalibrationRow {
            mode,
            window_px: if mode == TrackMode::Dense { v.dense_template_px } else { 0 },
            backtrack_px: f64::NAN,
            equalize: false,
            errors,
            mean_error,
            features: r.features,
        });
    }
    let best = rows
        .iter()
        .filter(|r| r.mean_error.is_finite())
        .min_by(|a, b| a.mean_error.total_cmp(&b.mean_error))
        .cloned()
        .ok_or_else(|| anyhow::anyhow!("no grid point gave an E_T profile (no features tracked?)"))?;
    let mut files = write_table(dir, &rows)?;
    let sparse_best =
        rows.iter().filter(|r| r.mode == TrackMode::Sparse).min_by(|a, b| a.mean_error.total_cmp(&b.mean_error));
    files.push(write_heatmap(dir, grid, &rows, sparse_best.is_some_and(|r| r.equalize))?);
    let best_toml = dir.join("best.toml");
    let head = format!(
        "# Best tracking parameters against ground truth (mean relative L2 error of E_T at frames 15, 35, 55: {:.4})\n[velocity]\n",
        best.mean_error
    );
    let text = match best.mode {
        TrackMode::Sparse => format!(
            "{head}mode = \"sparse\"\nwindow_px = {}\nbacktrack_px = {:?}\nequalize = {}\n",
            best.window_px, best.backtrack_px, best.equalize
        ),
        mode => format!("{head}mode = \"{}\"\n", mode.name()),
    };
    formats::write_then_rename(&best_toml, text.as_bytes())?;
    files.push(best_toml);
    let x: Vec<f64> = edges.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let et = best_et.expect("a best point exists").1;
    for f in
        et_figures(dir, best.mode, &x, &et, Some(&et_truth), &pistons_mm(&camera.geometry(), camera.fps, bins), fpp)?
    {
        files.push(f.path);
    }
    Ok(Calibration { rows, best, files })
}

fn write_table(dir: &Path, rows: &[CalibrationRow]) -> Result<Vec<PathBuf>> {
    let mut csv =
        String::from("window_px,backtrack_px,equalize,mode,err_frame15,err_frame35,err_frame55,mean_error,features\n");
    for r in rows {
        csv += &format!(
            "{},{},{},{},{:.5},{:.5},{:.5},{:.5},{}\n",
            r.window_px,
            r.backtrack_px,
            r.equalize,
            r.mode.name(),
            r.errors[0],
            r.errors[1],
            r.errors[2],
            r.mean_error,
            r.features
        );
    }
    let path = dir.join("calibration.csv");
    formats::write_then_rename(&path, csv.as_bytes())?;
    Ok(vec![path])
}

fn write_heatmap(dir: &Path, grid: &CalibrationGrid, rows: &[CalibrationRow], equalize: bool) -> Result<PathBuf> {
    let values: Vec<Vec<f64>> = grid
        .backtracks_px
        .iter()
        .map(|&bt| {
            grid.windows_px
                .iter()
                .map(|&w| {
                    rows.iter()
                        .find(|r| {
                            r.mode == TrackMode::Sparse
                                && r.window_px == w
                                && r.backtrack_px == bt
                                && r.equalize == equalize
                        })
                        .map_or(f64::NAN, |r| r.mean_error)
                })
                .collect()
        })
        .collect();
    let plot = report::HeatmapPlot {
        title: format!("Calibration: E_T error against truth (equalisation {})", if equalize { "on" } else { "off" }),
        x_name: "window size (px)".into(),
        y_name: "backtracking threshold (px)".into(),
        x_labels: grid.windows_px.iter().map(|w| w.to_string()).collect(),
        y_labels: grid.backtracks_px.iter().map(|b| format!("{b}")).collect(),
        values,
        value_label: "relative L2 error of E_T".into(),
        size: report::HeatmapPlot::SIZE,
    };
    let path = dir.join("calibration_heatmap.png");
    report::heatmap_figure(&path, &plot)?;
    Ok(path)
}
