//! Speed measurement for `vipgran bench` and the criterion benchmark, and the scaled boxes
//! `vipgran bench --counts` measures.

use crate::{DemError, Simulation};
use std::time::Instant;

/// Particle-steps per second of `cfg` on `threads` threads in the driven steady state: the
/// ensemble is first driven for `settle_periods` excitation periods (not timed), then
/// stepped in 1/fps chunks for at least `wall_seconds` of wall-clock time.
pub fn throughput(
    cfg: &config::Config,
    settle_periods: f64,
    wall_seconds: f64,
    threads: usize,
) -> Result<f64, DemError> {
    let mut sim = Simulation::new(cfg)?;
    sim.set_threads(threads);
    sim.advance_to(settle_periods / cfg.pistons.frequency_hz);
    let (start, steps0) = (Instant::now(), sim.steps());
    let chunk = 1.0 / cfg.run.fps;
    while start.elapsed().as_secs_f64() < wall_seconds {
        sim.advance_to(sim.time() + chunk);
    }
    let elapsed = start.elapsed().as_secs_f64();
    Ok((sim.steps() - steps0) as f64 * sim.len() as f64 / elapsed)
}

/// `cfg` with `count` rods in a box scaled by (count / its count)^(1/3) along every side (and
/// the piston amplitude with it), so that the filling fraction stays the same.
pub fn with_count(cfg: &config::Config, count: usize) -> config::Config {
    let mut c = cfg.clone();
    let s = (count as f64 / cfg.particles.count.max(1) as f64).cbrt();
    c.particles.count = count;
    c.container.gap_mm *= s;
    c.container.width_mm *= s;
    c.container.height_mm *= s;
    c.pistons.amplitude_mm *= s;
    c
}
