use config::Snapshot;
use density::{l1_distance, truth_counts, DensityError, TruthAccumulator, TruthMode};

fn snapshot(rods: &[([f64; 3], [f64; 3])]) -> Snapshot {
    Snapshot {
        position: rods.iter().map(|r| r.0).collect(),
        axis: rods.iter().map(|r| r.1).collect(),
        ..Default::default()
    }
}

const EDGES: [f64; 5] = [-4.0, -2.0, 0.0, 2.0, 3.0]; // mm, a partial last slice

#[test]
fn centres_fall_in_their_slices() {
    let s = snapshot(&[
        ([-0.0035, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ([-0.001, 0.001, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.0, 0.002], [0.0, 0.0, 1.0]), // on an edge: the slice to its right
        ([0.0025, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ([0.005, 0.0, 0.0], [1.0, 0.0, 0.0]),   // outside
        ([-0.0041, 0.0, 0.0], [1.0, 0.0, 0.0]), // outside
    ]);
    assert_eq!(truth_counts(&s, &EDGES, TruthMode::Centres), vec![1.0, 1.0, 1.0, 1.0]);
    // no slices: no counts, and no panic
    assert!(truth_counts(&s, &[], TruthMode::Centres).is_empty());
    assert!(truth_counts(&s, &[1.0], TruthMode::Centres).is_empty());
}

#[test]
fn spread_rods_share_their_projected_extent() {
    // A rod along x at x = -1 mm: segment ±1 mm, radius 0.5 mm: uniform on [-2.5, 0.5].
    let spread = TruthMode::Spread { half_length_m: 0.001, radius_m: 0.0005 };
    let s = snapshot(&[([-0.001, 0.0, 0.0], [1.0, 0.0, 0.0])]);
    let c = truth_counts(&s, &EDGES, spread);
    let want = [0.5 / 3.0, 2.0 / 3.0, 0.5 / 3.0, 0.0];
    for (g, w) in c.iter().zip(want) {
        assert!((g - w).abs() < 1e-12, "{c:?}");
    }
    // Tilted 60° from x: projected half-length 0.5 mm; plus radius: [-2, 0].
    let s = snapshot(&[([-0.001, 0.0, 0.0], [0.5, 0.75f64.sqrt(), 0.0])]);
    let c = truth_counts(&s, &EDGES, spread);
    assert!((c[1] - 1.0).abs() < 1e-12 && c[0].abs() < 1e-12, "{c:?}");
    // Across the region's right edge: only the part inside counts.
    let s = snapshot(&[([0.003, 0.0, 0.0], [1.0, 0.0, 0.0])]);
    let c = truth_counts(&s, &EDGES, TruthMode::Spread { half_length_m: 0.001, radius_m: 0.0 });
    assert_eq!(c, vec![0.0, 0.0, 0.0, 0.5]);
}

#[test]
fn truth_profiles_are_phase_averaged_and_normalised() {
    let mut acc = TruthAccumulator::new(EDGES.to_vec(), TruthMode::Centres, 2, None).unwrap();
    let a = snapshot(&[([-0.003, 0.0, 0.0], [1.0, 0.0, 0.0]), ([0.001, 0.0, 0.0], [1.0, 0.0, 0.0])]);
    let b = snapshot(&[([-0.003, 0.0, 0.0], [1.0, 0.0, 0.0])]);
    for period in 0..3 {
        acc.add(2 * period, &a).unwrap();
        acc.add(2 * period + 1, &b).unwrap();
    }
    let p = acc.finish().unwrap();
    assert_eq!(p.x_mm, vec![-3.0, -1.0, 1.0, 2.5]);
    assert_eq!(p.frames, vec![3, 3]);
    assert_eq!(p.particles, vec![2.0, 1.0]);
    assert_eq!(p.count[0], vec![1.0, 0.0, 1.0, 0.0]);
    assert_eq!(p.density[0], vec![0.25, 0.0, 0.25, 0.0]);
    assert_eq!(p.density[1], vec![0.5, 0.0, 0.0, 0.0]);
    assert_eq!(p.density_std[1], vec![0.0; 4]);
    let w = p.widths_mm();
    for rho in &p.density {
        assert!((rho.iter().zip(&w).map(|(r, w)| r * w).sum::<f64>() - 1.0).abs() < 1e-12);
    }
    assert_eq!(l1_distance(&p.density[0], &p.density[1], &w).unwrap(), 1.0);
    assert_eq!(p.single_area_px, None);
}

#[test]
fn truth_errors() {
    let mut acc = TruthAccumulator::new(EDGES.to_vec(), TruthMode::Centres, 2, None).unwrap();
    let mut bad = snapshot(&[([0.0; 3], [1.0, 0.0, 0.0])]);
    bad.axis.clear();
    assert_eq!(acc.add(5, &bad).unwrap_err(), DensityError::SnapshotInconsistent { frame: 5, positions: 1, axes: 0 });
    assert_eq!(acc.finish().unwrap_err(), DensityError::NoFrames);
    assert!(matches!(
        TruthAccumulator::new(vec![1.0, 1.0], TruthMode::Centres, 2, None),
        Err(DensityError::InvalidParameter { name: "edges_mm", .. })
    ));
    assert!(matches!(
        TruthAccumulator::new(EDGES.to_vec(), TruthMode::Spread { half_length_m: -1.0, radius_m: 0.0 }, 2, None),
        Err(DensityError::InvalidParameter { name: "half_length_m", .. })
    ));
    assert!(matches!(l1_distance(&[1.0], &[1.0, 2.0], &[1.0]), Err(DensityError::LengthMismatch { got: 2, .. })));
}
