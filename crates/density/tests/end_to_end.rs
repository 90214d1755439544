//! Shadow density of synthetic frames against the ground truth of the rods drawn in them.

use config::{Estimator, Snapshot, Threshold};
use density::{
    ks_per_phase, l1_distance, single_area_range_px, DensityAccumulator, DensityParams, SingleArea, SliceGrid,
    TruthAccumulator, TruthMode, Verdict,
};
use rand::{Rng, SeedableRng};

mod common;

#[test]
fn shadow_profiles_match_the_truth_and_tell_gas_from_cluster() {
    let cam = common::camera();
    let grid = SliceGrid::new(&cam, (-16.0, 16.0), 15.0, 34.0).unwrap();
    let (min_px, max_px) = single_area_range_px(3.0, 1.0, cam.px_per_mm);
    let mk = |estimator| {
        let params = DensityParams {
            threshold: Threshold::Otsu,
            estimator,
            single_area: SingleArea::Estimate {
                min_px,
                max_px,
                every: 1,
                max_coverage: density::DEFAULT_MAX_COVERAGE,
                fallback_px: None,
            },
        };
        DensityAccumulator::new(params, grid.clone(), 2, None).unwrap()
    };
    let (mut lin, mut ovl) = (mk(Estimator::Linear), mk(Estimator::Overlap));
    let spread = TruthMode::Spread { half_length_m: 1e-3, radius_m: 0.5e-3 };
    let mut truth = TruthAccumulator::new(grid.edges_mm(), spread, 2, None).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    for frame in 0..24 {
        // Phase 0: homogeneous gas; phase 1: a cluster around x = 0 (σ = 4 mm) in a dilute gas.
        let xs: Vec<f64> = (0..367)
            .map(|i| {
                if frame % 2 == 0 || i % 3 == 0 {
                    rng.random_range(-16.0..16.0)
                } else {
                    (4.0 * common::gauss(&mut rng)).clamp(-16.0, 16.0)
                }
            })
            .collect();
        let mut canvas = common::Canvas::new(cam.width_px, cam.height_px);
        let rods = common::rods_at(&mut canvas, &cam, &xs, (-14.0, 14.0), &mut rng);
        let img = canvas.to_u8(220.0, 30.0, 3.0, &mut rng);
        lin.add(frame, &img, cam.width_px, cam.height_px).unwrap();
        ovl.add(frame, &img, cam.width_px, cam.height_px).unwrap();
        let snap = Snapshot {
            position: rods.iter().map(|r| [r.x_mm * 1e-3, 0.0, 0.0]).collect(),
            axis: rods.iter().map(|r| [(r.seg[2] - r.seg[0]) / 40.0, (r.seg[3] - r.seg[1]) / 40.0, 0.0]).collect(),
            ..Default::default()
        };
        truth.add(frame, &snap).unwrap();
    }
    let (lin, ovl, truth) = (lin.finish().unwrap(), ovl.finish().unwrap(), truth.finish().unwrap());
    let w = truth.widths_mm();
    for phase in 0..2 {
        let l_lin = l1_distance(&lin.density[phase], &truth.density[phase], &w).unwrap();
        let l_ovl = l1_distance(&ovl.density[phase], &truth.density[phase], &w).unwrap();
        println!("phase {phase}: L1 linear {l_lin:.4}, overlap {l_ovl:.4}; particles: truth {:.1}, linear {:.1}, overlap {:.1}", truth.particles[phase], lin.particles[phase], ovl.particles[phase]);
        assert!(l_ovl <= 0.10, "phase {phase}: overlap L1 {l_ovl}");
        assert!((ovl.particles[phase] - truth.particles[phase]).abs() < 0.08 * truth.particles[phase]);
        if phase == 1 {
            // The cluster's core saturates a linear count.
            assert!(l_ovl < l_lin, "phase {phase}: overlap {l_ovl} vs linear {l_lin}");
        }
    }
    let a1 = ovl.single_area_px.unwrap();
    println!("single-rod area estimated {a1} px² (geometric 1114.2)");
    assert!((a1 - 1114.2).abs() < 0.05 * 1114.2);
    let ks = ks_per_phase(&ovl, 0.05).unwrap();
    println!("KS: {ks:?}");
    assert_eq!(ks[0].unwrap().verdict, Verdict::Gas);
    assert_eq!(ks[1].unwrap().verdict, Verdict::Cluster);
    assert!(ks[1].unwrap().p_value < 1e-6);
}
