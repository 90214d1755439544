#![warn(missing_docs)]
//! vipgran's stages as library calls, shared by the `vipgran` binary and the Python module:
//! simulate a configuration into trajectory.h5 (resumable), render it, the density and
//! velocity analyses, the ground truth, and the end-to-end run with figures and a report.
//! Long stages show an indicatif progress bar unless asked to be quiet.

pub mod batches;
mod calibrate;
mod density_run;
mod export;
mod figures;
mod footage_velocity;
mod profile_files;
pub mod progress;
mod render_frames;
mod rods_run;
mod run;
mod run_folder;
mod run_lock;
mod simulate;
mod truth;
mod velocity_run;

pub use batches::{rendered_batches, Rendered};
pub use calibrate::{calibrate, Calibration, CalibrationGrid, CalibrationRow};
pub use config::paper_phase;
pub use density_run::{
    config_slice_edges, density_of_source, l1_per_phase, slice_grid, write_density, write_density_csv, DensityResult,
    DensityStreams, ViewDensity,
};
pub use export::{export_frames, export_path, write_xyz_animation, ExportFormat};
pub use figures::{density_figures, et_figures, pistons_mm, relative_l2, DensityFigureData, Matrix};
pub use footage_velocity::{tracks_of_source, velocity_of_source, VelocityAnalyser};
pub use profile_files::{write_density_file, write_truth_file, write_velocity_file};
pub use render_frames::{parse_range, parse_views, png_name, render_to_file, renderers, RenderOptions};
pub use rods_run::{rod_params, RodStreams};
pub use run::run_pipeline;
pub use run_folder::{RunOptions, RunPaths, StageTimes, VIEWS};
pub use run_lock::{host, lock_run_folder, FolderInUse, RunLock};
pub use simulate::{config_warnings, simulate_streaming, simulate_to_file, SimulateOptions, SimulateReport};
pub use truth::{
    et_of, truth_et, truth_of_trajectory, write_truth, Truth, TruthAccumulators, VelocityTruth,
    VelocityTruthAccumulator,
};
pub use velocity_run::{
    container_mask, counts, kinetic_energy, sparse_params, velocity_named, velocity_scale, FrameViews, PairTracks,
    RodExtras, Tracker, Tracks, VelocityBins, VelocityResult, VelocityStreams, ViewVelocity,
};
