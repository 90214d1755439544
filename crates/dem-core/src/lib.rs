#![warn(missing_docs)]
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
mod threaded_steps;
mod throughput;
pub mod timestep;
pub mod walls;

pub use inertia::Rod;
pub use simulation::{check_time_step, Checkpoint, Simulation, STATE_PER_ROD};
pub use throughput::{throughput, with_count};

/// Why a simulation cannot start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DemError {
    /// Random placement found no room for every rod.
    #[error(
        "the rods do not fit: placed {placed} of {count} after {attempts} attempts for the next \
         (volume fraction {volume_fraction:.3} of the box at its narrowest); use fewer or \
         shorter rods, or a larger container"
    )]
    DoesNotFit {
        /// Rods asked for.
        count: usize,
        /// Rods placed before giving up.
        placed: usize,
        /// Random placements tried for the next rod.
        attempts: usize,
        /// The rods' volume over the box's at its narrowest.
        volume_fraction: f64,
    },
    /// An explicit initial rod lies outside the box.
    #[error("initial.particles.{index}: position_mm {position_mm:?} is outside the box at its narrowest")]
    OutsideBox {
        /// Index into `[[initial.particles]]`.
        index: usize,
        /// The rod's centre, mm.
        position_mm: [f64; 3],
    },
    /// The time step cannot resolve a Hertz contact.
    #[error(
        "run.dt_us: {dt_us:.3} µs is too long for the Hertz contact time t_c = {t_c_us:.1} µs \
         ({steps:.1} steps per contact; at least 3 are needed, 10 for accuracy): use at most \
         {max_us:.2} µs, or \"auto\""
    )]
    TimeStep {
        /// The time step given, µs.
        dt_us: f64,
        /// The Hertz contact time, µs.
        t_c_us: f64,
        /// Steps per contact at that time step.
        steps: f64,
        /// The longest time step allowed, µs.
        max_us: f64,
    },
    /// A rod left the box: the integration blew up.
    #[error(
        "the simulation became unstable at t = {time_s:.6} s: rod {rod} left the box (centre at \
         {position_mm:?} mm); use a shorter run.dt_us (or \"auto\")"
    )]
    Unstable {
        /// When, s.
        time_s: f64,
        /// Which rod left the box.
        rod: usize,
        /// Its centre then, mm.
        position_mm: [f64; 3],
    },
    /// A checkpoint of the wrong size for the configuration.
    #[error("checkpoint holds {found} state values, the configuration needs {expected}")]
    Checkpoint {
        /// State values the configuration needs.
        expected: usize,
        /// State values the checkpoint holds.
        found: usize,
    },
    /// A friction configuration's checkpoint without its tangential springs.
    #[error(
        "checkpoint holds {found} state values, not the {rods} of the rods followed by the tangential \
         springs that a configuration with friction needs"
    )]
    CheckpointSprings {
        /// State values of the rods.
        rods: usize,
        /// State values the checkpoint holds.
        found: usize,
    },
}
