//! `vipgran export`: a trajectory's frames for OVITO (extended XYZ, rods as spherocylinders)
//! or ParaView (legacy VTK polydata), one file per frame.

use crate::trajectory_args::TrajectoryArgs;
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
    #[command(flatten)]
    input: TrajectoryArgs,
    #[arg(long, value_enum)]
    format: Format,
    /// Output folder: DIR/frame-000000.xyz (or .vtk), ...
    #[arg(short, long)]
    output: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    let t = &a.input;
    let reader = t.open()?;
    let format = match a.format {
        Format::Xyz => ExportFormat::Xyz,
        Format::Vtk => ExportFormat::Vtk,
    };
    let outputs: Vec<PathBuf> =
        parse_range(t.frames.as_deref(), reader.len())?.map(|k| export_path(&a.output, k, format)).collect();
    t.check_outputs(&outputs)?;
    let n = export_frames(&reader, &a.output, format, t.frames.as_deref(), t.quiet)?;
    if !t.quiet {
        eprintln!("{}: {n} frames as {}", a.output.display(), format.extension());
    }
    Ok(())
}
