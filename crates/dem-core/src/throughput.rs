//! Speed measurement for `vipgran bench` and the criterion benchmark.

use crate::{DemError, Simulation};
use std::time::Instant;

/// Particle-steps per second of `cfg` in the driven steady state: the ensemble is first
/// driven for `settle_periods` excitation periods (not timed), then stepped in 1/fps chunks
/// for at least `wall_seconds` of wall-clock time.
pub fn throughput(cfg: &config::Config, settle_periods: f64, wall_seconds: f64) -> Result<f64, DemError> {
    let mut sim = Simulation::new(cfg)?;
    sim.advance_to(settle_periods / cfg.pistons.frequency_hz);
    let (start, steps0) = (Instant::now(), sim.steps());
    let chunk = 1.0 / cfg.run.fps;
    while start.elapsed().as_secs_f64() < wall_seconds {
        sim.advance_to(sim.time() + chunk);
    }
    let elapsed = start.elapsed().as_secs_f64();
    Ok((sim.steps() - steps0) as f64 * sim.len() as f64 / elapsed)
}
