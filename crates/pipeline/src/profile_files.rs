//! The files of `vipgran truth`, `density` and `track` (truth.h5, density.h5, velocity.h5):
//! their layout in one place, so that the commands only call it.

use crate::{write_density, write_truth, DensityResult, Truth, VelocityResult};
use anyhow::Result;
use formats::{Attr, ProfilesWriter};
use std::ops::Range;
use std::path::Path;

/// truth.h5: the slices, the ground truth of `frames` of `trajectory`, and `slice_px`.
pub fn write_truth_file(path: &Path, t: &Truth, slice_px: f64, frames: Range<usize>, trajectory: &Path) -> Result<()> {
    let mut w = ProfilesWriter::create(path, "vipgran.truth")?;
    w.slices(&t.density.edges_mm)?;
    write_truth(&mut w, t)?;
    w.attr("slice_px", Attr::Number(slice_px))?;
    w.attr("frames", Attr::Text(format!("{}:{}", frames.start, frames.end)))?;
    w.attr("trajectory", Attr::Text(trajectory.display().to_string()))?;
    Ok(w.finish()?)
}

/// density.h5: the density analysis (phase bins `bins`) and, when given, the ground truth.
pub fn write_density_file(
    path: &Path,
    r: &DensityResult,
    truth: Option<&Truth>,
    bins: config::PhaseBins,
) -> Result<()> {
    let mut w = ProfilesWriter::create(path, "vipgran.density")?;
    write_density(&mut w, r, truth)?;
    write_bins(&mut w, bins)?;
    Ok(w.finish()?)
}

/// The phase binning of a footage analysis: `frames_per_period` = bins per period and the
/// drive's `cycles_per_frame` (1 / frames_per_period unless fps / f is not whole).
fn write_bins(w: &mut ProfilesWriter, bins: config::PhaseBins) -> Result<()> {
    w.attr("frames_per_period", Attr::Number(bins.bins as f64))?;
    w.attr("cycles_per_frame", Attr::Number(bins.cycles_per_frame))?;
    Ok(())
}

/// velocity.h5: the slices `edges_mm`, the velocity analysis of footage `source` (phase
/// bins `bins`) and, when given, the ground truth.
pub fn write_velocity_file(
    path: &Path,
    r: &VelocityResult,
    truth: Option<&Truth>,
    edges_mm: &[f64],
    bins: config::PhaseBins,
    source: &str,
) -> Result<()> {
    let mut w = ProfilesWriter::create(path, "vipgran.velocity")?;
    w.slices(edges_mm)?;
    r.write(&mut w)?;
    if let Some(t) = truth {
        write_truth(&mut w, t)?;
    }
    write_bins(&mut w, bins)?;
    w.attr("source", Attr::Text(source.to_string()))?;
    Ok(w.finish()?)
}
