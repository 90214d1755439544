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
