use config::{Estimator, Threshold};
use density::{
    average_views, normalise, single_area_range_px, DensityAccumulator, DensityError, DensityParams, SingleArea,
    SingleAreaEstimator, SliceGrid,
};
use rand::{Rng, SeedableRng};

mod common;

fn grid() -> SliceGrid {
    SliceGrid::new(&common::camera(), (-16.0, 16.0), 15.0, 34.0).unwrap()
}

fn linear(a1: f64) -> DensityParams {
    DensityParams {
        threshold: Threshold::Level(128.0),
        estimator: Estimator::Linear,
        single_area: SingleArea::Given(a1),
    }
}

/// A clean image with discs of radius 10 px at the given (col, row).
fn discs(at: &[(f64, f64)]) -> Vec<u8> {
    let cam = common::camera();
    let mut c = common::Canvas::new(cam.width_px, cam.height_px);
    for &(x, y) in at {
        c.disc(x, y, 10.0);
    }
    c.to_u8(220.0, 30.0, 0.0, &mut rand_chacha::ChaCha8Rng::seed_from_u64(0))
}

#[test]
fn phase_bins_mean_and_std_across_periods() {
    let (w, h) = (1024, 900);
    let g = grid();
    let col = |k: usize| 0.5 * (g.cols[k].start + g.cols[k].end - 1) as f64;
    // Phase 0 alternates between one disc in slice 2 and discs in slices 2 and 5; phase 1
    // always has one disc in slice 9; phase 2 is empty (no profile).
    let a = discs(&[(col(2), 400.0)]);
    let b = discs(&[(col(2), 400.0), (col(5), 400.0)]);
    let c = discs(&[(col(9), 300.0)]);
    let empty = discs(&[]);
    let mut acc = DensityAccumulator::new(linear(1.0), g.clone(), 3, None).unwrap();
    for period in 0..4 {
        acc.add(3 * period, if period % 2 == 0 { &a } else { &b }, w, h).unwrap();
        acc.add(3 * period + 1, &c, w, h).unwrap();
        acc.add(3 * period + 2, &empty, w, h).unwrap();
    }
    let p = acc.finish().unwrap();
    assert_eq!(p.phases, vec![0, 1, 2]);
    assert_eq!(p.frames, vec![4, 4, 0]);
    assert_eq!(p.empty_frames, vec![0, 0, 4]);
    let wd = p.widths_mm();
    let ra = normalise(&[0., 0., 1., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0.], &wd).unwrap();
    let rb = normalise(&[0., 0., 1., 0., 0., 1., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0.], &wd).unwrap();
    for k in 0..19 {
        let mean = 0.5 * (ra[k] + rb[k]);
        // Sample std of {ra, rb, ra, rb}: |ra − rb|/2 · sqrt(4/3).
        let std = 0.5 * (ra[k] - rb[k]).abs() * (4.0f64 / 3.0).sqrt();
        assert!((p.density[0][k] - mean).abs() < 1e-12, "slice {k}");
        assert!((p.density_std[0][k] - std).abs() < 1e-12, "slice {k}");
    }
    assert!((p.density[1][9] - 1.0 / wd[9]).abs() < 1e-12);
    assert!(p.density_std[1].iter().all(|&s| s.abs() < 1e-12));
    assert!(p.density[2].iter().all(|v| v.is_nan()));
    // Counts: area / a1 = pixels of a disc below the level (a1 = 1 px²); all discs sit at
    // half-integer columns and integer rows, so they cover the same pixel count.
    let area = c.iter().filter(|&&p| p < 128).count() as f64;
    assert!((p.count[0][5] - 0.5 * area).abs() < 1e-9);
    assert!((p.particles[1] - area).abs() < 1e-9);
    assert_eq!(p.particles[2], 0.0);
    assert_eq!(p.single_area_px, Some(1.0));
    assert_eq!(p.mean_level, Some(128.0));
}

#[test]
fn chosen_phases_only() {
    let g = grid();
    let img = discs(&[(500.0, 400.0)]);
    let mut acc = DensityAccumulator::new(linear(300.0), g, 60, Some(&[45, 15, 45])).unwrap();
    for f in 0..180 {
        acc.add(f, &img, 1024, 900).unwrap();
    }
    let p = acc.finish().unwrap();
    assert_eq!(p.phases, vec![45, 15]);
    assert_eq!(p.frames, vec![3, 3]);
    assert_eq!(p.row(15), Some(1));
    assert_eq!(p.row(16), None);
    let err = DensityAccumulator::new(linear(300.0), grid(), 60, Some(&[60])).unwrap_err();
    assert_eq!(err, DensityError::PhaseOutOfRange { phase: 60, frames_per_period: 60 });
}

#[test]
fn wrong_image_size_names_the_frame() {
    let mut acc = DensityAccumulator::new(linear(300.0), grid(), 60, None).unwrap();
    let small = vec![220u8; 1000 * 900];
    let err = acc.add(7, &small, 1000, 900).unwrap_err();
    assert_eq!(err, DensityError::ImageSize { frame: 7, width: 1024, height: 900, got_width: 1000, got_height: 900 });
    assert!(err.to_string().contains("frame 7"), "{err}");
    let err = acc.add(8, &small, 1024, 900).unwrap_err();
    assert!(matches!(err, DensityError::BufferLength { frame: 8, len: 900_000, .. }), "{err}");
    assert!(err.to_string().starts_with("frame 8: buffer holds 900000 pixels"), "{err}");
    // Frames of other phases are checked too.
    let mut acc = DensityAccumulator::new(linear(300.0), grid(), 60, Some(&[0])).unwrap();
    assert!(matches!(acc.add(3, &small, 1000, 900), Err(DensityError::ImageSize { frame: 3, .. })));
    assert_eq!(acc.finish().unwrap_err(), DensityError::NoFrames);
}

#[test]
fn grid_errors() {
    let cam = common::camera();
    assert_eq!(
        SliceGrid::new(&cam, (5.0, 5.0), 15.0, 34.0).unwrap_err(),
        DensityError::EmptyRegion { x0_mm: 5.0, x1_mm: 5.0 }
    );
    assert!(matches!(
        SliceGrid::new(&cam, (-16.0, 16.0), 15.0, 0.5),
        Err(DensityError::InvalidParameter { name: "slice_px", .. })
    ));
    let err = SliceGrid::new(&cam, (-30.0, 16.0), 15.0, 34.0).unwrap_err();
    assert!(matches!(err, DensityError::RegionOutsideImage { first_col: -88, width: 1024, .. }), "{err}");
    let mut off = cam.clone();
    off.center_px = config::Auto::Value([511.5, 2000.0]);
    assert!(matches!(SliceGrid::new(&off, (-16.0, 16.0), 15.0, 34.0), Err(DensityError::NoContainerRows { .. })));
    // A non-integer slice width: slices of 33 or 34 columns, anchored at the left edge.
    let g = SliceGrid::new(&cam, (-16.0, 16.0), 15.0, 33.5).unwrap();
    assert_eq!(g.cols[0], 192..226);
    assert_eq!(g.cols[1], 226..259);
    assert_eq!(g.cols.last().unwrap().end, 832);
    assert!(matches!(
        DensityAccumulator::new(linear(0.0), grid(), 60, None),
        Err(DensityError::InvalidParameter { name: "single_area_px", .. })
    ));
    assert!(matches!(
        DensityAccumulator::new(linear(1.0), grid(), 0, None),
        Err(DensityError::InvalidParameter { name: "frames_per_period", .. })
    ));
}

#[test]
fn single_area_estimate_recovers_a_known_area() {
    let cam = common::camera();
    let g = grid();
    let (min_px, max_px) = single_area_range_px(3.0, 1.0, 20.0);
    assert_eq!((min_px, max_px), (157, 1672));
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
    let mut truth = Vec::new();
    let params = DensityParams {
        threshold: Threshold::Otsu,
        estimator: Estimator::Overlap,
        single_area: SingleArea::Estimate { min_px, max_px, every: 1, max_coverage: 1.0, fallback_px: None },
    };
    let mut acc = DensityAccumulator::new(params, g.clone(), 60, None).unwrap();
    for f in 0..3 {
        let mut canvas = common::Canvas::new(cam.width_px, cam.height_px);
        // Isolated rods on a 4 mm lattice in random in-plane orientations ...
        for i in 0..7 {
            for j in 0..6 {
                let (x, y) =
                    (g.cols[0].start as f64 + 60.0 + 80.0 * i as f64, g.rows.start as f64 + 60.0 + 80.0 * j as f64);
                let th: f64 = rng.random_range(0.0..std::f64::consts::PI);
                let (dx, dy) = (20.0 * th.cos(), 20.0 * th.sin());
                let rod = common::Rod { x_mm: 0.0, seg: [x - dx, y - dy, x + dx, y + dy], r: 10.0 };
                canvas.capsule(x - dx, y - dy, x + dx, y + dy, 10.0);
                truth.push(rod.pixels_in(0..900, 0..1024) as f64);
            }
        }
        // ... plus crossed pairs (merged blobs) and rods cut by the window's border.
        for k in 0..10 {
            let (x, y) = (g.cols[0].start as f64 + 620.0, g.rows.start as f64 + 40.0 + 55.0 * k as f64);
            canvas.capsule(x - 20.0, y, x + 20.0, y, 10.0);
            canvas.capsule(x, y - 20.0, x, y + 20.0, 10.0);
            canvas.capsule(g.cols[0].start as f64 - 5.0, y, g.cols[0].start as f64 + 30.0, y, 10.0);
        }
        acc.add(f, &canvas.to_u8(220.0, 30.0, 3.0, &mut rng), cam.width_px, cam.height_px).unwrap();
    }
    let p = acc.finish().unwrap();
    truth.sort_by(f64::total_cmp);
    let median = 0.5 * (truth[truth.len() / 2 - 1] + truth[truth.len() / 2]);
    let a1 = p.single_area_px.unwrap();
    println!("single-rod area: estimated {a1} px², median of the isolated rods {median} px², geometric 1114.2 px²");
    assert!((a1 - median).abs() / median < 0.03, "{a1} vs {median}");
    assert!((a1 - 1114.16).abs() / 1114.16 < 0.03);

    // The coverage gate: a slice shadowed more than max_coverage gives no samples.
    let mut canvas = common::Canvas::new(cam.width_px, cam.height_px);
    let x = 0.5 * (g.cols[3].start + g.cols[3].end) as f64;
    canvas.capsule(x - 6.0, 300.0, x + 6.0, 300.0, 10.0); // 34 x 21 px: 3.5% of the slice
    let img = canvas.to_u8(220.0, 30.0, 0.0, &mut rng);
    let counts = density::count_shadow(&img, &g, g.region_cols(), 128);
    for (max_coverage, kept) in [(0.05, 1), (0.02, 0)] {
        let mut est = SingleAreaEstimator::new(100, 2000, max_coverage).unwrap();
        est.add(&img, &g, g.region_cols(), 128, &counts);
        assert_eq!(est.blobs(), kept, "max_coverage {max_coverage}");
    }
    assert!(matches!(
        SingleAreaEstimator::new(1, 2, 0.0),
        Err(DensityError::InvalidParameter { name: "max_coverage", .. })
    ));

    let mut est = SingleAreaEstimator::new(10, 20, 0.35).unwrap();
    let blank = discs(&[]);
    est.add(&blank, &g, g.region_cols(), 128, &density::count_shadow(&blank, &g, g.region_cols(), 128));
    assert_eq!(est.median().unwrap_err(), DensityError::NoIsolatedBlobs { min_px: 10, max_px: 20, sampled_frames: 1 });
}

#[test]
fn averaging_two_views() {
    let g = grid();
    let mut a = DensityAccumulator::new(linear(1.0), g.clone(), 1, None).unwrap();
    let mut b = DensityAccumulator::new(linear(1.0), g.clone(), 1, None).unwrap();
    a.add(0, &discs(&[(300.0, 400.0)]), 1024, 900).unwrap();
    b.add(0, &discs(&[(700.0, 400.0)]), 1024, 900).unwrap();
    let (a, b) = (a.finish().unwrap(), b.finish().unwrap());
    let m = average_views(&a, &b).unwrap();
    let wd = m.widths_mm();
    let integral: f64 = m.density[0].iter().zip(&wd).map(|(r, w)| r * w).sum();
    assert!((integral - 1.0).abs() < 1e-12);
    for k in 0..19 {
        assert!((m.density[0][k] - 0.5 * (a.density[0][k] + b.density[0][k])).abs() < 1e-15);
    }
    let mut other = DensityAccumulator::new(linear(1.0), g, 2, None).unwrap();
    other.add(0, &discs(&[(300.0, 400.0)]), 1024, 900).unwrap();
    assert!(matches!(average_views(&a, &other.finish().unwrap()), Err(DensityError::LengthMismatch { .. })));
}

#[test]
fn isotropic_rods_mean_and_median_shadow_area() {
    // Rods in isotropic 3D orientation: projected segment 2 mm·sinθ with cosθ uniform.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
    let mut areas: Vec<f64> = (0..4000)
        .map(|_| {
            let cos: f64 = rng.random_range(0.0..1.0);
            let phi: f64 = rng.random_range(0.0..std::f64::consts::PI);
            let h = 20.0 * (1.0 - cos * cos).sqrt();
            let (x, y) = (100.5 + rng.random::<f64>(), 100.5 + rng.random::<f64>());
            let rod = common::Rod {
                x_mm: 0.0,
                seg: [x - h * phi.cos(), y - h * phi.sin(), x + h * phi.cos(), y + h * phi.sin()],
                r: 10.0,
            };
            rod.pixels_in(0..200, 0..200) as f64
        })
        .collect();
    let mean = areas.iter().sum::<f64>() / areas.len() as f64;
    areas.sort_by(f64::total_cmp);
    let median = areas[areas.len() / 2];
    let cauchy = density::mean_projected_area_px(3.0, 1.0, 20.0);
    println!("isotropic rods: mean {mean:.1} px² (Cauchy {cauchy:.1}), median {median:.1} px²");
    assert!((mean - cauchy).abs() < 0.01 * cauchy);
    assert!((median - 1007.0).abs() < 0.02 * 1007.0);
    assert_eq!(
        density::TruthMode::spread_for(3.0, 1.0),
        density::TruthMode::Spread { half_length_m: 1e-3, radius_m: 0.5e-3 }
    );
}

#[test]
fn single_area_falls_back_when_few_blobs_qualify() {
    let img = discs(&[(500.0, 400.0)]);
    let disc = img.iter().filter(|&&p| p < 128).count() as f64;
    for (fallback_px, want, blobs) in [(Some(500.0), 500.0, 0), (None, disc, 1)] {
        let single_area = SingleArea::Estimate { min_px: 100, max_px: 2000, every: 1, max_coverage: 0.35, fallback_px };
        let params = DensityParams { threshold: Threshold::Level(128.0), estimator: Estimator::Linear, single_area };
        let mut acc = DensityAccumulator::new(params, grid(), 1, None).unwrap();
        acc.add(0, &img, 1024, 900).unwrap();
        let p = acc.finish().unwrap();
        assert_eq!((p.single_area_px, p.single_area_blobs), (Some(want), Some(blobs)));
        assert!((p.particles[0] - disc / want).abs() < 1e-12);
    }
    let from_config = DensityParams::from_config(&config::DensityAnalysis::default(), 3.0, 1.0, 20.0);
    assert!(
        matches!(from_config.single_area, SingleArea::Estimate { min_px: 157, max_px: 1672, every: 31, fallback_px: Some(a), .. } if (a - 942.48).abs() < 0.01)
    );
}

/// Footage whose period is not a whole number of frames (3.4 here): each frame goes to the
/// bin of its own phase. The disc sits in a slice chosen by the frame's true phase, so every
/// bin must see its own slice only (binning by index mod 3 would mix them).
#[test]
fn frames_of_footage_go_to_the_bin_of_their_phase() {
    let (w, h) = (1024, 900);
    let g = grid();
    let col = |k: usize| 0.5 * (g.cols[k].start + g.cols[k].end - 1) as f64;
    let slice_of_bin = [2, 9, 15];
    let images: Vec<Vec<u8>> = slice_of_bin.iter().map(|&s| discs(&[(col(s), 400.0)])).collect();
    let bins = config::PhaseBins { bins: 3, cycles_per_frame: 1.0 / 3.4 };
    let mut acc = DensityAccumulator::new(linear(1.0), g.clone(), bins, None).unwrap();
    for k in 0..100 {
        let phase = (k as f64 / 3.4).fract();
        // The nearest bin centre b/3 of the true phase.
        let b = ((phase * 3.0).round() as usize) % 3;
        acc.add(k, &images[b], w, h).unwrap();
    }
    let p = acc.finish().unwrap();
    assert_eq!(p.frames.iter().sum::<usize>(), 100);
    for (b, &s) in slice_of_bin.iter().enumerate() {
        for (j, &v) in p.density[b].iter().enumerate() {
            assert_eq!(v > 0.0, j == s, "bin {b}, slice {j}: {v}");
        }
    }
}
