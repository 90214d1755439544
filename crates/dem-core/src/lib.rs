//! dem-core: discrete-element simulation of a dense granular gas of rods in the Vip-Gran box
//! (Puzyrev et al., Sci. Rep. 2021): Hertzian spherocylinders with restitution damping
//! (LIGGGHTS `hertz`), frictionless as in the paper or with Coulomb friction (LIGGGHTS
//! `tangential history`), six walls of which the two x walls are vibrating pistons,
//! velocity Verlet with an exact symmetric-top rotation, a Verlet neighbour list, seeded
//! random placement, and checkpoints that resume bitwise.
//!
//! ```no_run
//! let cfg = config::Config::embedded_default();
//! let mut sim = dem_core::Simulation::new(&cfg).unwrap();
//! sim.warm_up();
//! let frame0 = sim.snapshot();
//! sim.advance_frame();
//! ```

mod cells;
mod forces;
pub mod hertz;
pub mod inertia;
mod integrator;
pub mod placement;
pub mod segment_contact;
mod simulation;
pub mod tangential;
pub mod tangential_history;
mod throughput;
pub mod timestep;
pub mod walls;

pub use inertia::Rod;
pub use simulation::{check_time_step, Checkpoint, Simulation, STATE_PER_ROD};
pub use throughput::throughput;

/// Why a simulation cannot start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DemError {
    #[error(
        "the rods do not fit: placed {placed} of {count} after {attempts} attempts for the next \
         (volume fraction {volume_fraction:.3} of the box at its narrowest); use fewer or \
         shorter rods, or a larger container"
    )]
    DoesNotFit { count: usize, placed: usize, attempts: usize, volume_fraction: f64 },
    #[error("initial.particles.{index}: position_mm {position_mm:?} is outside the box at its narrowest")]
    OutsideBox { index: usize, position_mm: [f64; 3] },
    #[error(
        "run.dt_us: {dt_us:.3} µs is too long for the Hertz contact time t_c = {t_c_us:.1} µs \
         ({steps:.1} steps per contact; at least 3 are needed, 10 for accuracy): use at most \
         {max_us:.2} µs, or \"auto\""
    )]
    TimeStep { dt_us: f64, t_c_us: f64, steps: f64, max_us: f64 },
    #[error(
        "the simulation became unstable at t = {time_s:.6} s: rod {rod} left the box (centre at \
         {position_mm:?} mm); use a shorter run.dt_us (or \"auto\")"
    )]
    Unstable { time_s: f64, rod: usize, position_mm: [f64; 3] },
    #[error("checkpoint holds {found} state values, the configuration needs {expected}")]
    Checkpoint { expected: usize, found: usize },
    #[error(
        "checkpoint holds {found} state values, not the {rods} of the rods followed by the tangential \
         springs that a configuration with friction needs"
    )]
    CheckpointSprings { rods: usize, found: usize },
}
