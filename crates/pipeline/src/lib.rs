//! vipgran's stages as library calls, shared by the `vipgran` binary and the Python module:
//! simulate a configuration into trajectory.h5 (resumable), and the stages built on it.
//! Long stages show an indicatif progress bar unless asked to be quiet.

pub mod progress;
mod render_frames;
mod simulate;

pub use render_frames::{parse_range, parse_views, render_to_file, rendered_frames, renderers, RenderOptions, Rendered};
pub use simulate::{simulate_to_file, SimulateOptions, SimulateReport};
