//! A trajectory's frames as files for OVITO (extended XYZ) or ParaView (legacy VTK), one per
//! frame (`formats::xyz_frame`, `formats::vtk_frame`); `vipgran export` and Python's
//! `vipgran.export` call it.

use crate::{parse_range, progress};
use anyhow::Result;
use formats::{vtk_frame, write_then_rename, xyz_frame, RodSize, TrajectoryReader};
use std::path::{Path, PathBuf};

/// The viewer file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    Xyz,
    Vtk,
}

impl ExportFormat {
    pub fn extension(self) -> &'static str {
        match self {
            ExportFormat::Xyz => "xyz",
            ExportFormat::Vtk => "vtk",
        }
    }
}

/// The file of frame `k` in folder `dir`.
pub fn export_path(dir: &Path, k: usize, format: ExportFormat) -> PathBuf {
    dir.join(format!("frame-{k:06}.{}", format.extension()))
}

/// Writes frames `frames` (A:B, default all) of `reader` into `dir`; returns how many.
pub fn export_frames(
    reader: &TrajectoryReader,
    dir: &Path,
    format: ExportFormat,
    frames: Option<&str>,
    quiet: bool,
) -> Result<usize> {
    let cfg = reader.config()?;
    let range = parse_range(frames, reader.len())?;
    let size = RodSize { length_m: cfg.particles.length_mm * 1e-3, diameter_m: cfg.particles.diameter_mm * 1e-3 };
    let c = &cfg.container;
    let box_m = [c.gap_mm * 1e-3, c.width_mm * 1e-3, c.height_mm * 1e-3];
    let bar = progress::bar(range.len() as u64, "frames", quiet);
    bar.set_prefix("export");
    for k in range.clone() {
        let snap = reader.snapshot(k)?;
        let text = match format {
            ExportFormat::Xyz => xyz_frame(&snap, size, box_m),
            ExportFormat::Vtk => vtk_frame(&snap, k),
        };
        write_then_rename(&export_path(dir, k, format), text.as_bytes())?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(range.len())
}
