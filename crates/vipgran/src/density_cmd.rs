//! `vipgran density`: shadow-density profiles of footage (frames.h5 or an image folder with
//! camera.toml), phase-averaged, with the KS test, against the ground truth when given.

use crate::footage::{figures_beside, Footage, Opened};
use anyhow::Result;
use pipeline::{
    density_figures, density_of_source, pistons_mm, truth_of_trajectory, write_density_csv, write_density_file,
    DensityFigureData,
};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    footage: Footage,
    /// Skip frames that cannot be read (and report how many) instead of stopping.
    #[arg(long)]
    skip_bad: bool,
    /// Output density.h5 (density.csv and figures/ are written beside it).
    #[arg(short, long)]
    output: PathBuf,
    #[arg(short, long)]
    quiet: bool,
}

pub fn run(a: Args) -> Result<()> {
    crate::outputs::check(&a.footage.inputs(), &[a.output.clone(), a.output.with_extension("csv")], a.footage.force)?;
    let Opened { source, truth: reader, cfg } = a.footage.open()?;
    let p = &cfg.particles;
    let result = density_of_source(source.as_ref(), &cfg.density, p.length_mm, p.diameter_mm, a.skip_bad, a.quiet)?;
    let truth = match &reader {
        Some(r) => Some(truth_of_trajectory(r, result.edges_mm().to_vec(), 0..source.len().min(r.len()), a.quiet)?),
        None => None,
    };
    let camera = source.camera();
    let bins = camera.phase_bins().map_err(anyhow::Error::msg)?;
    write_density_file(&a.output, &result, truth.as_ref(), bins)?;
    write_density_csv(&a.output.with_extension("csv"), &result, truth.as_ref())?;
    let data = DensityFigureData {
        x: result.views[0].density.x_mm.clone(),
        views: result
            .views
            .iter()
            .map(|v| (v.view, v.density.density.clone(), v.density.density_std.clone()))
            .collect(),
        both: result.both.as_ref().map(|b| b.density.clone()),
        truth: truth.as_ref().map(|t| (t.density.density.clone(), t.density_spread.density.clone())),
    };
    density_figures(&figures_beside(&a.output)?, &data, &pistons_mm(&camera.geometry(), camera.fps, bins), bins.bins)?;
    if !result.skipped.is_empty() {
        eprintln!("skipped {} unreadable frames:", result.skipped.len());
        for s in result.skipped.iter().take(10) {
            eprintln!("  {s}");
        }
    }
    if !a.quiet {
        for v in &result.views {
            let a1 = v.density.single_area_px.unwrap_or(f64::NAN);
            eprintln!("{}: single-rod shadow area {a1:.0} px², {} phase bins", v.view, v.density.phases.len());
        }
    }
    Ok(())
}
