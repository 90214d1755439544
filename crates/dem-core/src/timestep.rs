//! The automatic time step from the Hertz contact time (docs/model.md, "Time step").

use crate::hertz::Hertz;

/// Fewest time steps per contact a simulation accepts: fewer and the rods pass through each
/// other and the walls within a step, and the run blows up.
pub const MIN_STEPS_PER_CONTACT: f64 = 3.0;

/// Fewest time steps per contact that resolve it accurately (below: a warning).
pub const WARN_STEPS_PER_CONTACT: f64 = 10.0;

/// Duration of a Hertz collision at impact speed `v`:
/// t_c = 2.87·(m*²/(R*·Y*²·v))^(1/5) (Hertz 1882; Johnson, "Contact Mechanics", §11.4).
pub fn contact_time(h: &Hertz, v: f64) -> f64 {
    2.87 * (h.m_star * h.m_star / (h.r_star * h.y_star * h.y_star * v)).powf(0.2)
}

/// The reference impact speed of the automatic time step: max(1 m/s, 2·2πfA), twice the
/// pistons' peak speed (0 amplitude in "fixed" mode). A faster impact is shorter, so this
/// bounds the speeds a driven gas reaches from below and keeps t_c on the safe side.
pub fn reference_speed(cfg: &config::Config) -> f64 {
    let g = cfg.geometry();
    let a = if g.mode == config::PistonMode::Fixed { 0.0 } else { g.amplitude_m };
    (2.0 * 2.0 * std::f64::consts::PI * g.frequency_hz * a).max(1.0)
}
