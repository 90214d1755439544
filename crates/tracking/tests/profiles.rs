//! VelocityAccumulator on synthetic displacements of known velocity.

use tracking::{SparseTracks, VelocityAccumulator, VelocityScale, View};

/// 20 px/mm, 900 fps, container centre at column 512: 1 px/frame is 4.5 cm/s.
fn camera(view: View) -> VelocityScale {
    VelocityScale { view, px_per_mm: 20.0, center_col: 512.0, fps: 900.0 }
}

/// Features at columns `cols` (row 300), each displaced by `d` px.
fn tracks(cols: &[f32], d: [f32; 2]) -> SparseTracks {
    let p0: Vec<[f32; 2]> = cols.iter().map(|&c| [c, 300.0]).collect();
    let p1 = p0.iter().map(|p| [p[0] + d[0], p[1] + d[1]]).collect();
    SparseTracks { backtrack_error: vec![0.0; p0.len()], p0, p1 }
}

const OPEN: (f64, f64) = (-20.0, 20.0);

#[test]
fn uniform_motion_gives_its_velocity_and_no_temperature() {
    // Slices of 2 mm from -4 to 4 mm: columns 432..592.
    let edges = vec![-4.0, -2.0, 0.0, 2.0, 4.0];
    for (view, perp) in [(View::Bottom, -4.5), (View::Front, 4.5)] {
        let mut acc = VelocityAccumulator::new(edges.clone(), 1).unwrap();
        let n =
            acc.add(0, &tracks(&[440.0, 480.0, 500.0, 530.0, 560.0, 580.0], [2.0, -1.0]), &camera(view), OPEN).unwrap();
        assert_eq!(n, 6);
        let p = acc.finish();
        assert_eq!(p.x_mm, vec![-3.0, -1.0, 1.0, 3.0]);
        assert_eq!(p.count, vec![vec![1, 2, 1, 2]]);
        for j in 0..4 {
            assert!((p.vx[0][j] - 9.0).abs() < 1e-9 && (p.v2_x[0][j] - 81.0).abs() < 1e-9);
            assert!((p.v_perp[0][j] - perp).abs() < 1e-9 && (p.v2_perp[0][j] - 20.25).abs() < 1e-9);
            assert!(p.temperature_x[0][j].abs() < 1e-9 && p.temperature_perp[0][j].abs() < 1e-9);
        }
    }
}

#[test]
fn opposite_velocities_average_out_and_heat_the_bin() {
    let mut acc = VelocityAccumulator::new(vec![-1.0, 1.0], 1).unwrap();
    acc.add(0, &tracks(&[510.0, 515.0], [1.0, 0.0]), &camera(View::Bottom), OPEN).unwrap();
    acc.add(0, &tracks(&[505.0, 520.0], [-1.0, 2.0]), &camera(View::Bottom), OPEN).unwrap();
    let p = acc.finish();
    assert_eq!(p.count[0][0], 4);
    assert!(p.vx[0][0].abs() < 1e-12);
    assert!((p.temperature_x[0][0] - 4.5f64.powi(2)).abs() < 1e-9);
    // v_perp: 0, 0, 9, 9 -> mean 4.5, <v^2> 40.5, temperature 20.25.
    assert!((p.v_perp[0][0] - 4.5).abs() < 1e-9 && (p.temperature_perp[0][0] - 20.25).abs() < 1e-9);
}

#[test]
fn phases_periods_and_their_spread() {
    // 3 frames per period, 4 periods: phase q moves by q + 1 px/frame in period 0..3,
    // plus 0.5 * period px, with period + 1 features, so periods weigh by their counts.
    let mut acc = VelocityAccumulator::new(vec![-5.0, 5.0], 3).unwrap();
    for k in 0..12 {
        let (period, phase) = (k / 3, k % 3);
        let cols: Vec<f32> = (0..=period).map(|i| 500.0 + i as f32).collect();
        acc.add(k, &tracks(&cols, [(phase + 1) as f32 + 0.5 * period as f32, 0.0]), &camera(View::Front), OPEN)
            .unwrap();
    }
    let p = acc.finish();
    for phase in 0..3 {
        assert_eq!((p.count[phase][0], p.periods[phase][0]), (10, 4));
        // Feature-weighted mean displacement: sum (q + 1 + 0.5 t)(t + 1) / 10 = q + 1 + 1.
        let want = (phase as f64 + 2.0) * 4.5;
        assert!((p.vx[phase][0] - want).abs() < 1e-9, "phase {phase}: {}", p.vx[phase][0]);
        // Per-period means q + 1 + 0.5 t, t = 0..3: sample std 0.5 * 1.29099 px/frame.
        let std = 0.5 * (5.0f64 / 3.0).sqrt() * 4.5;
        assert!((p.vx_std[phase][0] - std).abs() < 1e-9, "phase {phase}: {}", p.vx_std[phase][0]);
        assert!(p.v_perp_std[phase][0].abs() < 1e-12);
        assert!(p.temperature_x[phase][0] > 0.0);
    }
}

#[test]
fn features_outside_the_container_or_the_slices_are_dropped() {
    let mut acc = VelocityAccumulator::new(vec![-10.0, 0.0, 10.0], 2).unwrap();
    // Pistons at -3 and +6 mm (columns 452 and 632): only 460, 512, 600 are inside; 700
    // (+9.4 mm) is beyond the piston though within the slices, 300 (-10.6 mm) is outside.
    let t = tracks(&[300.0, 452.0, 460.0, 512.0, 600.0, 632.0, 700.0], [1.0, 1.0]);
    assert_eq!(acc.add(1, &t, &camera(View::Bottom), (-3.0, 6.0)).unwrap(), 3);
    let p = acc.finish();
    assert_eq!(p.count, vec![vec![0, 0], vec![1, 2]]);
    assert!(p.vx[0][0].is_nan() && p.temperature_perp[0][1].is_nan());
    // A single period: no spread.
    assert!(p.vx_std[1][1].is_nan());
}

#[test]
fn bad_input_is_rejected() {
    assert!(VelocityAccumulator::new(vec![0.0], 1).is_err());
    assert!(VelocityAccumulator::new(vec![1.0, 0.0], 1).is_err());
    assert!(VelocityAccumulator::new(vec![0.0, 1.0], 0).is_err());
    let mut acc = VelocityAccumulator::new(vec![0.0, 1.0], 1).unwrap();
    let mut t = tracks(&[512.0], [1.0, 0.0]);
    t.p1.push([0.0, 0.0]);
    assert!(acc.add(0, &t, &camera(View::Bottom), OPEN).is_err());
    let bad = VelocityScale { fps: 0.0, ..camera(View::Bottom) };
    assert!(acc.add(0, &tracks(&[512.0], [1.0, 0.0]), &bad, OPEN).is_err());
}
