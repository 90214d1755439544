//! Kick–drift–kick splitting: velocity Verlet for translation and, for rotation, the exact
//! free flow of a symmetric top between torque kicks (a symplectic, time-reversible splitting
//! in the spirit of Dullweber, Leimkuhler & McLachlan 1997, with the free rotor solved exactly
//! instead of by sub-rotations).
//!
//! A rod is a symmetric top (I₁ = I₂ = I⊥, I₃ = I∥ along its axis u). Between kicks its
//! angular momentum L (space frame) is constant and u precesses about L at the rate |L|/I⊥;
//! the spin about u itself changes nothing a rod's shape can show, so the state is (x, v, u,
//! L). Free flight conserves the kinetic energy exactly; frictionless contacts exert torques
//! perpendicular to u, so L·u is conserved too (friction spins rods about their axes as well).

use crate::inertia::Vec3;

/// Half a kick: v += (h/2)·(F/m + g), L += (h/2)·τ.
#[inline]
pub fn kick(v: &mut [Vec3], l: &mut [Vec3], f: &[Vec3], tau: &[Vec3], inv_mass: f64, g: &Vec3, half_h: f64) {
    for ((v, l), (f, tau)) in v.iter_mut().zip(l.iter_mut()).zip(f.iter().zip(tau)) {
        (*v, *l) = kicked(v, l, f, tau, inv_mass, g, half_h);
    }
}

/// [`kick`] from `v`, `l` into `v_out`, `l_out`.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn kick_into(
    v: &[Vec3],
    l: &[Vec3],
    f: &[Vec3],
    tau: &[Vec3],
    inv_mass: f64,
    g: &Vec3,
    half_h: f64,
    v_out: &mut [Vec3],
    l_out: &mut [Vec3],
) {
    for (((v, l), (f, tau)), (v_out, l_out)) in v.iter().zip(l).zip(f.iter().zip(tau)).zip(v_out.iter_mut().zip(l_out))
    {
        (*v_out, *l_out) = kicked(v, l, f, tau, inv_mass, g, half_h);
    }
}

/// One rod's half kick.
#[inline(always)]
fn kicked(v: &Vec3, l: &Vec3, f: &Vec3, tau: &Vec3, inv_mass: f64, g: &Vec3, half_h: f64) -> (Vec3, Vec3) {
    (v + (f * inv_mass + g) * half_h, l + tau * half_h)
}

/// A drift over h: x += h·v, and u rotated about L by |L|·h/I⊥ (the exact free precession).
/// Rodrigues' rotation keeps |u| = 1 to rounding; [`normalise`] removes the drift of that
/// rounding once per frame.
#[inline]
pub fn drift(x: &mut [Vec3], u: &mut [Vec3], v: &[Vec3], l: &[Vec3], inv_i_perp: f64, h: f64) {
    for ((x, u), (v, l)) in x.iter_mut().zip(u.iter_mut()).zip(v.iter().zip(l)) {
        (*x, *u) = drifted(x, u, v, l, inv_i_perp, h);
    }
}

/// [`drift`] from `x`, `u` into `x_out`, `u_out`.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn drift_into(
    x: &[Vec3],
    u: &[Vec3],
    v: &[Vec3],
    l: &[Vec3],
    inv_i_perp: f64,
    h: f64,
    x_out: &mut [Vec3],
    u_out: &mut [Vec3],
) {
    for (((x, u), (v, l)), (x_out, u_out)) in x.iter().zip(u).zip(v.iter().zip(l)).zip(x_out.iter_mut().zip(u_out)) {
        (*x_out, *u_out) = drifted(x, u, v, l, inv_i_perp, h);
    }
}

/// One rod's drift.
#[inline(always)]
fn drifted(x: &Vec3, u: &Vec3, v: &Vec3, l: &Vec3, inv_i_perp: f64, h: f64) -> (Vec3, Vec3) {
    let l2 = l.norm_squared();
    if l2 > 0.0 {
        let norm = l2.sqrt();
        let (s, c1) = sin_and_versine(norm * inv_i_perp * h);
        let inv = 1.0 / norm;
        (x + v * h, u + (l.cross(u) * (s * inv) + (l * (l.dot(u) * inv * inv) - u) * c1))
    } else {
        (x + v * h, *u)
    }
}

/// Restores |u| = 1 exactly (to rounding) for every axis.
pub fn normalise(u: &mut [Vec3]) {
    for u in u {
        *u /= u.norm();
    }
}

/// (sin φ, 1 - cos φ), by their Taylor series to φ⁹ and φ¹⁰ in Horner form with the
/// coefficients 1/n! stored (multiplications: the eight divisions of the nested form were the
/// drift's largest cost), to full precision for the small angles of one step (|φ| < 0.05),
/// and by the library otherwise.
#[inline]
fn sin_and_versine(phi: f64) -> (f64, f64) {
    if phi.abs() < 0.05 {
        let p2 = phi * phi;
        let s = phi * (1.0 - p2 * (1.0 / 6.0 - p2 * (1.0 / 120.0 - p2 * (1.0 / 5040.0 - p2 * (1.0 / 362880.0)))));
        let c1 = p2 * (0.5 - p2 * (1.0 / 24.0 - p2 * (1.0 / 720.0 - p2 * (1.0 / 40320.0 - p2 * (1.0 / 3628800.0)))));
        (s, c1)
    } else {
        let (s, c) = phi.sin_cos();
        (s, 1.0 - c)
    }
}

#[cfg(test)]
mod tests {
    use super::sin_and_versine;

    #[test]
    fn the_series_is_sine_and_versine_to_rounding() {
        for k in -1000..=1000 {
            let phi = 0.0499 * k as f64 / 1000.0;
            let (s, c1) = sin_and_versine(phi);
            let versine = 2.0 * (phi / 2.0).sin().powi(2);
            assert!((s - phi.sin()).abs() <= 4e-16 * phi.abs(), "sin {phi}: {s} vs {}", phi.sin());
            assert!((c1 - versine).abs() <= 1e-15 * versine, "1 - cos {phi}: {c1} vs {versine}");
        }
    }
}
