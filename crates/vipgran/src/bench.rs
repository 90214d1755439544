//! `vipgran bench`: particle-steps per second of the simulation in the driven steady state.

use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Configuration to measure (default: the paper's 367 rods of 3 mm).
    config: Option<PathBuf>,
    /// Override a key, e.g. --set particles.friction=0.3 (repeatable).
    #[arg(long)]
    set: Vec<String>,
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
    }
    .with_overrides(&a.set)?;
    let rate = dem_core::throughput(&cfg, a.settle_periods, a.seconds)?;
    let shape = if cfg.particles.length_mm == cfg.particles.diameter_mm { "spheres" } else { "rods" };
    let p = &cfg.particles;
    let walls: Vec<f64> = (0..6).map(|i| cfg.walls.material(i).friction).collect();
    let friction = if p.friction == 0.0 && walls.iter().all(|&m| m == 0.0) {
        "frictionless".to_string()
    } else if walls.iter().all(|&m| m == walls[0]) {
        format!("friction μ = {} (walls {})", p.friction, walls[0])
    } else {
        format!("friction μ = {} (walls {walls:?})", p.friction)
    };
    println!(
        "{} {shape} of {} mm, {friction}, one simulation on one thread: {:.3e} particle-steps/s",
        p.count, p.length_mm, rate
    );
    Ok(())
}
