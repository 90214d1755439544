//! vipgran's stages as library calls, shared by the `vipgran` binary and the Python module:
//! simulate a configuration into trajectory.h5 (resumable), and the stages built on it.
//! Long stages show an indicatif progress bar unless asked to be quiet.

pub mod progress;
mod simulate;

pub use simulate::{simulate_to_file, SimulateOptions, SimulateReport};
