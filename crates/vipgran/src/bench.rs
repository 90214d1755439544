//! `vipgran bench`: particle-steps per second of the simulation in the driven steady state.

use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Configuration to measure (default: the paper's 367 rods of 3 mm).
    config: Option<PathBuf>,
    /// Excitation periods driven before timing starts.
    #[arg(long, default_value_t = 10.0)]
    settle_periods: f64,
    /// Wall-clock seconds to time.
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
}

pub fn run(a: Args) -> Result<()> {
    let cfg = match &a.config {
        Some(p) => config::Config::from_file(p)?,
        None => config::Config::default(),
    };
    let rate = dem_core::throughput(&cfg, a.settle_periods, a.seconds)?;
    let shape = if cfg.particles.length_mm == cfg.particles.diameter_mm { "spheres" } else { "rods" };
    println!(
        "{} {shape} of {} mm, one simulation on one thread: {:.3e} particle-steps/s",
        cfg.particles.count, cfg.particles.length_mm, rate
    );
    Ok(())
}
