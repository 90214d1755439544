//! `vipgran export`: a trajectory's frames for OVITO (extended XYZ, rods as spherocylinders)
//! or ParaView (legacy VTK polydata), one file per frame.

use anyhow::Result;
use pipeline::{export_frames, export_path, parse_range, ExportFormat};
use std::path::PathBuf;

#[derive(Clone, Copy, clap::ValueEnum)]
enum Format {
    /// Extended XYZ (OVITO): orientation quaternion, aspherical shape, velocity, omega.
    Xyz,
    /// Legacy VTK polydata (ParaView): centres with axis, velocity and omega vectors.
    Vtk,
}

#[derive(clap::Args)]
pub struct Args {
    /// trajectory.h5 written by `vipgran simulate`.
    trajectory: PathBuf,
    #[arg(long, value_enum)]
    format: Format,
    /// Frames A:B (end exclusive); default all.
    #[arg(long)]
    frames: Option<String>,
    /// Output folder: DIR/frame-000000.xyz (or .vtk), ...
    #[arg(short, long)]
    output: PathBuf,
    /// Accept a trajectory whose simulation did not finish (export the frames it has).
    #[arg(long)]
    allow_incomplete: bool,
    /// Replace existing frame files.
    #[arg(long)]
    force: bool,
    #[arg(short, long)]
    quiet: bool,
}

pub fn run(a: Args) -> Result<()> {
    let reader = crate::inputs::open_trajectory(&a.trajectory, a.allow_incomplete)?;
    let format = match a.format {
        Format::Xyz => ExportFormat::Xyz,
        Format::Vtk => ExportFormat::Vtk,
    };
    let outputs: Vec<PathBuf> =
        parse_range(a.frames.as_deref(), reader.len())?.map(|k| export_path(&a.output, k, format)).collect();
    crate::outputs::check(&[("trajectory", &a.trajectory)], &outputs, a.force)?;
    let n = export_frames(&reader, &a.output, format, a.frames.as_deref(), a.quiet)?;
    if !a.quiet {
        eprintln!("{}: {n} frames as {}", a.output.display(), format.extension());
    }
    Ok(())
}
