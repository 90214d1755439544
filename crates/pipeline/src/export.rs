//! A trajectory's frames as files for OVITO (extended XYZ) or ParaView (legacy VTK), one per
//! frame (`formats::xyz_frame`, `formats::vtk_frame`); `vipgran export` and Python's
//! `vipgran.export` call it; or all frames in one extended XYZ file (`Trajectory.to_xyz`).

use crate::{parse_range, progress};
use anyhow::{Context, Result};
use config::{Config, Snapshot};
use formats::{vtk_frame, write_then_rename, xyz_frame, RodSize, TrajectoryReader};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The viewer file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    /// OVITO's extended XYZ.
    Xyz,
    /// ParaView's legacy VTK polydata.
    Vtk,
}

impl ExportFormat {
    /// The file name extension, without the dot.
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
    let (size, box_m) = shape_of(&cfg);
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

/// The rods' size and the container's extents (gap, width, height) of `cfg`, m.
fn shape_of(cfg: &Config) -> (RodSize, [f64; 3]) {
    let size = RodSize { length_m: cfg.particles.length_mm * 1e-3, diameter_m: cfg.particles.diameter_mm * 1e-3 };
    let c = &cfg.container;
    (size, [c.gap_mm * 1e-3, c.width_mm * 1e-3, c.height_mm * 1e-3])
}

/// Every snapshot of `frames` in one extended XYZ file, frame after frame (OVITO opens it as
/// an animation), written under a temporary name and renamed into place; returns how many.
pub fn write_xyz_animation(cfg: &Config, frames: impl Iterator<Item = Snapshot>, path: &Path) -> Result<usize> {
    let (size, box_m) = shape_of(cfg);
    let tmp = formats::partial_path(path);
    let file = std::fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    let mut out = std::io::BufWriter::new(file);
    let mut n = 0;
    for snap in frames {
        out.write_all(xyz_frame(&snap, size, box_m).as_bytes())
            .with_context(|| format!("cannot write {}", tmp.display()))?;
        n += 1;
    }
    let file =
        out.into_inner().map_err(|e| e.into_error()).with_context(|| format!("cannot write {}", tmp.display()))?;
    file.sync_all().with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot rename {} into place", path.display()))?;
    Ok(n)
}
