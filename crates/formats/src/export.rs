//! One frame of a trajectory for the viewers DEM users use (docs/model.md, "Contract: files"):
//! extended XYZ for OVITO, with each rod as a spherocylinder (its orientation as the unit
//! quaternion turning the local z axis onto the rod's axis, the aspherical shape as radius,
//! radius and length of the cylindrical part), and legacy VTK polydata for ParaView (the
//! centres as vertices, the axis, velocity and angular velocity as point vectors). SI units,
//! as in trajectory.h5; numbers in Rust's shortest round-trip form.

use config::Snapshot;
use std::fmt::Write;

/// The rods' shape, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RodSize {
    /// Tip-to-tip length of the spherocylinder, m.
    pub length_m: f64,
    /// Diameter (twice the cap radius), m.
    pub diameter_m: f64,
}

/// The unit quaternion (x, y, z, w) of the shortest rotation from (0, 0, 1) to the unit vector `a`.
pub fn quaternion_from_z(a: [f64; 3]) -> [f64; 4] {
    let w = 1.0 + a[2];
    if w < 1e-12 {
        return [1.0, 0.0, 0.0, 0.0]; // a = −z: half a turn about x
    }
    // (z × a, 1 + z·a), normalised
    let q = [-a[1], a[0], 0.0, w];
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    q.map(|v| v / n)
}

/// Frame `snap` as extended XYZ; `box_m` = the container's extents (gap, width, height).
pub fn xyz_frame(snap: &Snapshot, size: RodSize, box_m: [f64; 3]) -> String {
    let mut s = String::with_capacity(200 * snap.len() + 400);
    let r = 0.5 * size.diameter_m;
    let cylinder = (size.length_m - size.diameter_m).max(0.0);
    let _ = writeln!(s, "{}", snap.len());
    let _ = writeln!(
        s,
        "Lattice=\"{} 0 0 0 {} 0 0 0 {}\" Origin=\"{} {} {}\" \
         Properties=species:S:1:pos:R:3:orientation:R:4:aspherical_shape:R:3:velo:R:3:omega:R:3 \
         Time={} piston_x=\"{} {}\" pbc=\"F F F\"",
        box_m[0],
        box_m[1],
        box_m[2],
        -0.5 * box_m[0],
        -0.5 * box_m[1],
        -0.5 * box_m[2],
        snap.time,
        snap.piston_x[0],
        snap.piston_x[1]
    );
    for i in 0..snap.len() {
        let (p, v, w) = (snap.position[i], snap.velocity[i], snap.angular_velocity[i]);
        let q = quaternion_from_z(snap.axis[i]);
        let _ = writeln!(
            s,
            "rod {} {} {} {} {} {} {} {r} {r} {cylinder} {} {} {} {} {} {}",
            p[0], p[1], p[2], q[0], q[1], q[2], q[3], v[0], v[1], v[2], w[0], w[1], w[2]
        );
    }
    s
}

/// Frame `snap` (frame `k`) as legacy ASCII VTK polydata.
pub fn vtk_frame(snap: &Snapshot, k: usize) -> String {
    let n = snap.len();
    let mut s = String::with_capacity(150 * n + 400);
    let _ = write!(
        s,
        "# vtk DataFile Version 3.0\nvipgran frame {k}, t = {} s\nASCII\nDATASET POLYDATA\nPOINTS {n} double\n",
        snap.time
    );
    for p in &snap.position {
        let _ = writeln!(s, "{} {} {}", p[0], p[1], p[2]);
    }
    let _ = writeln!(s, "VERTICES {n} {}", 2 * n);
    for i in 0..n {
        let _ = writeln!(s, "1 {i}");
    }
    let _ = writeln!(s, "POINT_DATA {n}");
    for (name, values) in
        [("axis", &snap.axis), ("velocity", &snap.velocity), ("angular_velocity", &snap.angular_velocity)]
    {
        let _ = writeln!(s, "VECTORS {name} double");
        for v in values.iter() {
            let _ = writeln!(s, "{} {} {}", v[0], v[1], v[2]);
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rotates (0, 0, 1) by the unit quaternion q = (x, y, z, w).
    fn rotate_z(q: [f64; 4]) -> [f64; 3] {
        let [x, y, z, w] = q;
        [2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y)]
    }

    #[test]
    fn the_quaternion_turns_z_onto_the_axis() {
        let s = 0.5f64.sqrt();
        for a in [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, s, s], [0.48, -0.6, 0.64]] {
            let q = quaternion_from_z(a);
            assert!((q.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-12);
            let b = rotate_z(q);
            assert!((0..3).all(|i| (a[i] - b[i]).abs() < 1e-12), "{a:?} -> {b:?}");
        }
    }
}
