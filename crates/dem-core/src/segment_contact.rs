//! Closest points of two rods' axis segments, the contact geometry of spherocylinders
//! (the paper: "the contact detection between two spherocylinders reduces to finding the
//! closest point between two line segments").

use crate::inertia::Vec3;
use nalgebra::Point3;
use parry3d_f64::query::closest_points::closest_points_segment_segment_with_locations_nD;
use parry3d_f64::shape::SegmentPointLocation;

/// Below this 1 - (uᵢ·uⱼ)² the axes count as parallel (Chrono's criterion).
pub const PARALLEL_SIN2: f64 = 1e-4;

/// Closest points of the segments xᵢ + s·uᵢ (|s| ≤ hᵢ) and xⱼ + t·uⱼ (|t| ≤ hⱼ), as the signed
/// arc lengths (s, t) from the centres.
///
/// Non-parallel axes: parry's `closest_points_segment_segment_with_locations_nD` (Ericson).
/// Parallel and near-parallel axes have a line of closest points; any one end of it would
/// create a spurious torque, so the middle of the overlapping interval of the two axes'
/// projections is taken instead (docs/model.md, "Spherocylinder contact"). Inlined into each
/// force loop (frictionless and frictional), as the single loop before friction had it.
#[inline(always)]
pub fn closest_axis_points(xi: &Vec3, ui: &Vec3, hi: f64, xj: &Vec3, uj: &Vec3, hj: f64) -> (f64, f64) {
    let d = xj - xi;
    let b = ui.dot(uj);
    if hi > 0.0 && hj > 0.0 && 1.0 - b * b < PARALLEL_SIN2 {
        let centre = d.dot(ui);
        let half = hj * b.abs();
        let (lo, hi_) = ((centre - half).max(-hi), (centre + half).min(hi));
        if lo <= hi_ {
            let s = 0.5 * (lo + hi_);
            let t = ((s * ui - d).dot(uj)).clamp(-hj, hj);
            return (s, t);
        }
    }
    let (a1, b1) = (Point3::from(-hi * ui), Point3::from(hi * ui));
    let (a2, b2) = (Point3::from(d - hj * uj), Point3::from(d + hj * uj));
    let (l1, l2) = closest_points_segment_segment_with_locations_nD((&a1, &b1), (&a2, &b2));
    (arc(l1, hi), arc(l2, hj))
}

/// A parry segment location as the signed arc length from the segment's centre.
#[inline]
fn arc(loc: SegmentPointLocation, h: f64) -> f64 {
    match loc {
        SegmentPointLocation::OnVertex(0) => -h,
        SegmentPointLocation::OnVertex(_) => h,
        SegmentPointLocation::OnEdge([_, t]) => h * (2.0 * t - 1.0),
    }
}

/// Whether the axis segments xᵢ + s·uᵢ and xⱼ + t·uⱼ (|s|, |t| ≤ h, unit axes) are certainly
/// farther apart than `reach` (squared): a filter before [`closest_axis_points`] that rejects
/// nearly every listed pair without a data-dependent branch (a mispredicted branch costs more
/// than the whole test). Ericson's clamped solution (Real-Time Collision Detection, §5.1.9):
/// s from the infinite lines clamped, t for that s clamped, s for that t clamped; its
/// distance is the exact minimum up to a relative rounding far below `SOUND_MARGIN`, so a pair
/// farther apart than that margin cannot touch. Near-parallel axes (where the line solution
/// is ill-conditioned) are never rejected.
#[inline(always)]
pub fn certainly_apart(xi: &Vec3, ui: &Vec3, xj: &Vec3, uj: &Vec3, h: f64, reach2: f64) -> bool {
    let d = xj - xi;
    let (b, c, f) = (ui.dot(uj), ui.dot(&d), uj.dot(&d));
    let denom = 1.0 - b * b;
    let s = ((c - b * f) / denom).clamp(-h, h);
    let t = (s * b - f).clamp(-h, h);
    let s = (c + t * b).clamp(-h, h);
    let gap = d + uj * t - ui * s;
    (gap.norm_squared() > reach2 * (1.0 + SOUND_MARGIN)) & (denom >= PARALLEL_SIN2)
}

/// Relative margin on the squared reach by which [`certainly_apart`] must exceed it.
const SOUND_MARGIN: f64 = 1e-6;

#[cfg(test)]
mod tests {
    use super::{certainly_apart, closest_axis_points, PARALLEL_SIN2};
    use crate::inertia::Vec3;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, UnitSphere};

    /// Over random pairs of 3 mm rods, some nearly parallel: a rejected pair is farther apart
    /// than the reach, and a pair whose exact distance exceeds it by 1e-5 is rejected.
    #[test]
    fn rejects_exactly_the_pairs_beyond_reach() {
        let (h, reach2) = (1e-3, 1e-6);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let unit = |rng: &mut ChaCha8Rng| Vec3::from(UnitSphere.sample(rng));
        let (mut rejected, mut kept) = (0, 0);
        for k in 0..200_000 {
            let (xi, ui) = (Vec3::from([0.1, -0.05, 0.02]), unit(&mut rng));
            let xj = xi + unit(&mut rng) * rng.random_range(0.0..3.5e-3);
            let uj = if k % 10 == 0 { (ui + unit(&mut rng) * 1e-3).normalize() } else { unit(&mut rng) };
            let (s, t) = closest_axis_points(&xi, &ui, h, &xj, &uj, h);
            let dist2 = ((xj + uj * t) - (xi + ui * s)).norm_squared();
            let apart = certainly_apart(&xi, &ui, &xj, &uj, h, reach2);
            assert!(!apart || dist2 > reach2, "rejected at {dist2:e}: {xi:?} {ui:?} {xj:?} {uj:?}");
            let parallel = 1.0 - ui.dot(&uj).powi(2) < PARALLEL_SIN2;
            assert!(apart || parallel || dist2 <= reach2 * (1.0 + 1e-5), "kept at {dist2:e}");
            (rejected, kept) = if apart { (rejected + 1, kept) } else { (rejected, kept + 1) };
        }
        assert!(rejected > 50_000 && kept > 50_000, "rejected {rejected}, kept {kept}");
    }
}
