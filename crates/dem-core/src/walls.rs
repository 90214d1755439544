//! The six walls of the box and the rod–wall contacts (the paper: "the interaction of a
//! spherocylinder with an infinite moving plane"). The x walls are the pistons, moving per
//! `config::Geometry::pistons`; the y and z walls stay at ±width/2 and ±height/2.

use crate::hertz::Hertz;
use crate::inertia::{Rod, Vec3};
use crate::tangential::{Contact, Tangential};

/// One wall at one instant: the plane n·p = `offset` with inward unit normal `n`, moving
/// with velocity `velocity` (m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// Inward unit normal.
    pub normal: Vec3,
    /// The plane is n·p = offset, m.
    pub offset: f64,
    /// The wall's velocity, m/s.
    pub velocity: Vec3,
}

/// The six walls, in `config::WALL_NAMES` order, at time t.
pub fn planes(g: &config::Geometry, t: f64) -> [Plane; 6] {
    let (x, v) = g.pistons(t);
    let p =
        |n: [f64; 3], offset: f64, vx: f64| Plane { normal: Vec3::from(n), offset, velocity: Vec3::new(vx, 0.0, 0.0) };
    [
        p([1.0, 0.0, 0.0], x[0], v[0]),
        p([-1.0, 0.0, 0.0], -x[1], v[1]),
        p([0.0, 1.0, 0.0], -g.half_y_m, 0.0),
        p([0.0, -1.0, 0.0], -g.half_y_m, 0.0),
        p([0.0, 0.0, 1.0], -g.half_z_m, 0.0),
        p([0.0, 0.0, -1.0], -g.half_z_m, 0.0),
    ]
}

/// Which mass damps a contact (docs/model.md, "Off-centre contacts").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Damping {
    /// The paper's m*.
    Translational,
    /// The contact's normal effective mass, translation and rotation.
    Effective,
}

/// Force, torque (about the centre) and elastic energy of one wall on one rod at centre `x`, axis `u`,
/// velocity `v` and angular velocity `w`; zero when it does not touch. The tangential law
/// `tangential` adds its force at each touching cap k, the contact `contact(k)`, damped with
/// that cap's share of the rod's mass.
///
/// Each hemispherical end cap touches separately, so a rod lying flat touches with both ends.
/// With two caps in contact their damping mass M is shared in proportion to their overlaps
/// δₖ/(δ₁+δ₂), M being that of a single contact at the overlap-weighted mean point: a flat
/// impact then restitutes exactly e, and the split is continuous as the second cap arrives.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn wall_contact(
    plane: &Plane,
    hertz: &Hertz,
    rod: &Rod,
    damping: Damping,
    clamp: bool,
    tangential: &mut impl Tangential,
    contact: impl Fn(usize) -> Contact,
    x: &Vec3,
    u: &Vec3,
    v: &Vec3,
    w: &Vec3,
) -> Option<(Vec3, Vec3, f64)> {
    let n = &plane.normal;
    let (r, h) = (rod.radius, rod.half_length);
    let gap_centre = n.dot(x) - plane.offset;
    let un = u.dot(n);
    if gap_centre - h * un.abs() >= r {
        return None;
    }
    let caps: &[f64] = if h > 0.0 { &[-1.0, 1.0] } else { &[0.0] };
    let mut delta = [0.0; 2];
    for (k, s) in caps.iter().enumerate() {
        delta[k] = r - (gap_centre + s * h * un);
    }
    let total: f64 = delta.iter().filter(|d| **d > 0.0).sum();
    let lever = |k: usize| u * (caps[k] * h) - n * (r - delta[k] / 2.0);
    let mass = match damping {
        Damping::Translational => rod.mass,
        Damping::Effective => {
            let mut mean = Vec3::zeros();
            for (k, d) in delta.iter().enumerate().take(caps.len()) {
                if *d > 0.0 {
                    mean += lever(k) * (d / total);
                }
            }
            1.0 / (1.0 / rod.mass + rod.inverse_inertia_along(u, &mean.cross(n)))
        }
    };
    let (mut f, mut tau, mut energy) = (Vec3::zeros(), Vec3::zeros(), 0.0);
    for (k, &d) in delta.iter().enumerate().take(caps.len()) {
        if d <= 0.0 {
            continue;
        }
        let arm = lever(k);
        let v_n = (plane.velocity - v - w.cross(&arm)).dot(n);
        let f_n = hertz.force(d, v_n, mass * d / total, clamp);
        let fk = n * f_n;
        f += fk;
        if h > 0.0 {
            tau += arm.cross(&fk);
        }
        let v_rel = v + w.cross(&arm) - plane.velocity;
        if let Some(ft) = tangential.force(contact(k), n, &v_rel, d, f_n, rod.mass * d / total) {
            f += ft;
            tau += arm.cross(&ft);
        }
        energy += hertz.energy(d);
    }
    Some((f, tau, energy))
}
