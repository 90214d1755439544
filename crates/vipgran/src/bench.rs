//! `vipgran bench`: particle-steps per second of the simulation in the driven steady state,
//! per rod count (boxes scaled to the same filling) and thread count.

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
    /// Rod counts to measure, e.g. 367,3000,30000: each in the config's box scaled to keep
    /// its filling fraction.
    #[arg(long, value_delimiter = ',')]
    counts: Vec<usize>,
    /// Thread counts to measure each case on, e.g. 1,2 (the frames are bitwise the same).
    #[arg(long, value_delimiter = ',', default_value = "1")]
    threads: Vec<usize>,
}

pub fn run(a: Args) -> Result<()> {
    let cfg = match &a.config {
        Some(p) => config::Config::from_file(p)?,
        None => config::Config::default(),
    }
    .with_overrides(&a.set)?;
    let counts = if a.counts.is_empty() { vec![cfg.particles.count] } else { a.counts.clone() };
    let mut first = None;
    for &n in &counts {
        let c = dem_core::with_count(&cfg, n);
        let mut one = None;
        for &threads in &a.threads {
            let rate = dem_core::throughput(&c, a.settle_periods, a.seconds, threads)?;
            let base = *first.get_or_insert(rate);
            let single = *one.get_or_insert(rate);
            let mut ratios = Vec::new();
            if counts.len() > 1 {
                ratios.push(format!("{:.2} of the first count's", rate / base));
            }
            if a.threads.len() > 1 {
                ratios.push(format!("{:.2}x its first thread count's", rate / single));
            }
            let ratios = if ratios.is_empty() { String::new() } else { format!(" ({})", ratios.join(", ")) };
            println!(
                "{} in {:.1} x {:.1} x {:.1} mm, {threads} thread(s): {rate:.3e} particle-steps/s{ratios}",
                describe(&c),
                c.container.gap_mm,
                c.container.width_mm,
                c.container.height_mm,
            );
        }
    }
    Ok(())
}

/// What is simulated: count, shape, size and friction.
fn describe(cfg: &config::Config) -> String {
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
    format!("{} {shape} of {} mm, {friction}", p.count, p.length_mm)
}
