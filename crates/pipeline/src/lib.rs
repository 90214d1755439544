//! vipgran's stages as library calls, shared by the `vipgran` binary and the Python module:
//! simulate a configuration into trajectory.h5 (resumable), and the stages built on it.
//! Long stages show an indicatif progress bar unless asked to be quiet.

pub mod progress;
mod density_run;
mod render_frames;
mod simulate;
mod truth;

pub use render_frames::{parse_range, parse_views, render_to_file, rendered_frames, renderers, RenderOptions, Rendered};
pub use density_run::{density_of_source, l1_per_phase, slice_grid, write_density, write_density_csv, DensityResult, DensityStreams, ViewDensity};
pub use simulate::{simulate_to_file, SimulateOptions, SimulateReport};
pub use truth::{truth_of_trajectory, write_truth, Truth, TruthAccumulators, VelocityTruth, VelocityTruthAccumulator};
