//! Helpers of the physics tests: two-body configurations and collision measurements.
#![allow(dead_code)]

use config::Config;
use dem_core::segment_contact::closest_axis_points;
use dem_core::Simulation;
use nalgebra::Vector3;

pub type V = Vector3<f64>;

/// One rod of `[[initial.particles]]`: position (mm), axis, velocity (m/s), angular velocity.
pub struct Body {
    pub x_mm: [f64; 3],
    pub axis: [f64; 3],
    pub v: [f64; 3],
    pub w: [f64; 3],
}

pub fn body(x_mm: [f64; 3], axis: [f64; 3], v: [f64; 3]) -> Body {
    Body { x_mm, axis, v, w: [0.0; 3] }
}

/// A configuration with fixed pistons, no warm-up and the given rods; `extra` is appended
/// (e.g. a `[walls]` table) and `run` extends `[run]`.
pub fn bodies_config(bodies: &[Body], run: &str, extra: &str) -> Config {
    let mut t = format!(
        "[pistons]\nmode = \"fixed\"\n[particles]\ncount = {}\nrestitution = 0.8\n[run]\nwarmup_periods = 0\n{run}\n{extra}\n",
        bodies.len()
    );
    for b in bodies {
        t += &format!(
            "[[initial.particles]]\nposition_mm = {:?}\naxis = {:?}\nvelocity_m_s = {:?}\nangular_velocity_rad_s = {:?}\n",
            b.x_mm, b.axis, b.v, b.w
        );
    }
    Config::from_toml(&t, "test").unwrap_or_else(|e| panic!("{e}\n{t}"))
}

pub fn v3(a: [f64; 3]) -> V {
    V::from(a)
}

/// Closest axis points of rods 0 and 1: (p0, p1).
pub fn closest(sim: &Simulation) -> (V, V) {
    let s = sim.snapshot();
    let h = sim.rod().half_length;
    let (x0, u0, x1, u1) = (v3(s.position[0]), v3(s.axis[0]), v3(s.position[1]), v3(s.axis[1]));
    let (a, b) = closest_axis_points(&x0, &u0, h, &x1, &u1, h);
    (x0 + u0 * a, x1 + u1 * b)
}

/// Approach speed of rods 0 and 1 at their closest surface points, along the line of centres
/// of those points (positive when approaching).
pub fn pair_approach_speed(sim: &Simulation) -> f64 {
    let s = sim.snapshot();
    let (p0, p1) = closest(sim);
    let n = (p1 - p0).normalize();
    let c = (p0 + p1) / 2.0;
    let vel = |i: usize| v3(s.velocity[i]) + v3(s.angular_velocity[i]).cross(&(c - v3(s.position[i])));
    (vel(0) - vel(1)).dot(&n)
}

/// Runs rods 0 and 1 through one collision in 1 µs chunks; returns the normal restitution at
/// the contact point, -v_n(after)/v_n(before), and the simulation right after separation.
pub fn pair_collision(cfg: &Config) -> (f64, Simulation) {
    let mut sim = Simulation::new(cfg).unwrap();
    let before = pair_approach_speed(&sim);
    let d = 2.0 * sim.rod().radius;
    let mut touched = false;
    for _ in 0..200_000 {
        sim.advance_to(sim.time() + 1e-6);
        let (p0, p1) = closest(&sim);
        let dist = (p1 - p0).norm();
        if dist < d {
            touched = true;
        } else if touched {
            return (-pair_approach_speed(&sim) / before, sim);
        }
    }
    panic!("no collision completed");
}

/// Lowest point of rod 0 above the z_min wall: z - h|u_z| - r + height/2.
pub fn wall_gap(sim: &Simulation, half_z: f64) -> f64 {
    let s = sim.snapshot();
    let rod = sim.rod();
    s.position[0][2] - rod.half_length * s.axis[0][2].abs() - rod.radius + half_z
}

/// Runs rod 0 into the z_min wall; returns -v_z(after)/v_z(before) and the simulation.
pub fn wall_collision(cfg: &Config) -> (f64, Simulation) {
    let mut sim = Simulation::new(cfg).unwrap();
    let half_z = cfg.container.height_mm * 0.5e-3;
    let before = sim.snapshot().velocity[0][2];
    let mut touched = false;
    for _ in 0..200_000 {
        sim.advance_to(sim.time() + 1e-6);
        let g = wall_gap(&sim, half_z);
        if g < 0.0 {
            touched = true;
        } else if touched {
            return (-sim.snapshot().velocity[0][2] / before, sim);
        }
    }
    panic!("no wall collision completed");
}
