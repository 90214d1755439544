//! `vipgran track`: velocity profiles of footage with `[velocity] mode` (sparse feature
//! tracking as PyTrx's calcSparseVelocity, dense correlation, or rod-level tracking), against
//! the ground truth when a trajectory is given.

use crate::footage::{figures_beside, Footage, Opened};
use anyhow::Result;
use pipeline::{
    et_figures, kinetic_energy, paper_phase, pistons_mm, relative_l2, slice_grid, truth_of_trajectory,
    velocity_of_source, write_velocity_file,
};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    footage: Footage,
    /// Output velocity.h5; figures go to figures/ beside it.
    #[arg(short, long)]
    output: PathBuf,
    #[arg(short, long)]
    quiet: bool,
}

pub fn run(a: Args) -> Result<()> {
    crate::outputs::check(&a.footage.inputs(), std::slice::from_ref(&a.output), a.footage.force)?;
    let Opened { source, truth: reader, cfg } = a.footage.open()?;
    let camera = source.camera().clone();
    let bins = camera.phase_bins().map_err(anyhow::Error::msg)?;
    let fpp = bins.bins;
    let grid = slice_grid(&camera, source.views()[0], &cfg.density)?;
    let edges = grid.edges_mm();
    let started = std::time::Instant::now();
    let result = velocity_of_source(source.as_ref(), &cfg, edges.clone(), a.quiet)?;
    let seconds = started.elapsed().as_secs_f64();
    let truth = match &reader {
        Some(r) => Some(truth_of_trajectory(r, edges.clone(), 0..source.len().min(r.len()), a.quiet)?),
        None => None,
    };
    let et = kinetic_energy(&result.views);
    let et_truth = truth.as_ref().map(|t| t.velocity.et());
    write_velocity_file(&a.output, &result, truth.as_ref(), &edges, bins, &source.name())?;
    let x = &result.views[0].p.x_mm;
    et_figures(
        &figures_beside(&a.output)?,
        cfg.velocity.mode,
        x,
        &et,
        et_truth.as_deref(),
        &pistons_mm(&camera.geometry(), camera.fps, bins),
        fpp,
    )?;
    if !a.quiet {
        let what = if cfg.velocity.mode == config::TrackMode::Rods { "rod links" } else { "features kept" };
        eprintln!(
            "{} frame pairs tracked, {} {what}, in {seconds:.1} s ({:.1} ms per frame pair and view, {} threads)",
            result.pairs,
            result.features,
            1e3 * seconds / result.pairs.max(1) as f64,
            rayon::current_num_threads()
        );
        if let Some(t) = &et_truth {
            let err: Vec<String> = [15, 35, 55]
                .iter()
                .map(|&n| {
                    let k = paper_phase(n, fpp);
                    format!("frame {k}: {:.3}", relative_l2(&et[k], &t[k]))
                })
                .collect();
            eprintln!("E_T relative L2 error against truth: {}", err.join(", "));
        }
    }
    Ok(())
}
