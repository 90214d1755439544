use config::{Estimator, Threshold};
use density::{
    count_shadow, normalise, particle_area, region_pixels, shadow_level, DensityAccumulator, DensityParams, Pixel,
    SingleArea, SliceGrid,
};
use rand::SeedableRng;

mod common;

fn grid() -> SliceGrid {
    SliceGrid::new(&common::camera(), (-16.0, 16.0), 15.0, 34.0).unwrap()
}

#[test]
fn grid_of_the_paper_setup() {
    let g = grid();
    // cx = 511.5: columns 192..832 (640 px = 32 mm), 18 slices of 34 px and one of 28 px.
    assert_eq!(g.region_cols(), 192..832);
    assert_eq!(g.len(), 19);
    assert!(g.cols[..18].iter().all(|c| c.len() == 34));
    assert_eq!(g.cols[18], 804..832);
    // cy = 449.5: rows 150..750 (600 px = 30 mm).
    assert_eq!(g.rows, 150..750);
    let e = g.edges_mm();
    assert!((e[0] + 16.0).abs() < 1e-12 && (e[19] - 16.0).abs() < 1e-12);
    assert!((e[1] - e[0] - 1.7).abs() < 1e-12);
    assert!((e[19] - e[18] - 1.4).abs() < 1e-12);
    // The pistons never enter the inner region; faces at ±15 mm cut 20 columns each side.
    assert_eq!(g.open_cols([-0.020, 0.020]), g.region_cols());
    assert_eq!(g.open_cols([-0.015, 0.015]), 212..812);
    assert_eq!(g.open_cols([0.030, 0.040]), 832..832);
}

#[test]
fn counts_per_slice_on_images_with_known_discs() {
    let cam = common::camera();
    let g = grid();
    let mut canvas = common::Canvas::new(cam.width_px, cam.height_px);
    // Slice k gets k % 4 discs of radius 10 px, at its centre column, well apart in rows.
    let mut truth = vec![0usize; g.len()];
    for (k, c) in g.cols.iter().enumerate() {
        let col = 0.5 * (c.start + c.end - 1) as f64;
        for j in 0..k % 4 {
            canvas.disc(col, 200.0 + 150.0 * j as f64, 10.0);
            truth[k] += 1;
        }
    }
    let mut one = common::Canvas::new(cam.width_px, cam.height_px);
    one.disc(300.0, 300.0, 10.0);
    let a1 = one.covered() as f64;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let img = canvas.to_u8(220.0, 30.0, 3.0, &mut rng);
    let hist = u8::histogram(region_pixels(&img, &g, g.region_cols()));
    let level = shadow_level(Threshold::Otsu, &hist);
    let counts = count_shadow(&img, &g, g.region_cols(), level);
    assert!(counts.area[..18].iter().all(|&a| a == 34 * 600));
    assert_eq!(counts.area[18], 28 * 600);
    for est in [Estimator::Linear, Estimator::Overlap] {
        let n: Vec<f64> = particle_area(&counts, est).iter().map(|v| v / a1).collect();
        for (k, (&got, &want)) in n.iter().zip(&truth).enumerate() {
            // Overlap: the random-overlap correction adds ~s/2 = 1% at 3 discs per slice.
            assert!((got - want as f64).abs() <= 0.03 * want as f64 + 0.02, "{est:?} slice {k}: {got} vs {want}");
        }
    }
}

#[test]
fn overlap_estimator_recovers_the_count_of_a_dense_random_image_better_than_linear() {
    let cam = common::camera();
    let g = grid();
    let mut one = common::Canvas::new(cam.width_px, cam.height_px);
    one.capsule(480.0, 400.0, 520.0, 400.0, 10.0);
    let a1 = one.covered() as f64;
    for n in [183usize, 367, 733] {
        // Eight images per density: one image's overlap area fluctuates by ±4%.
        let (mut truth, mut lin, mut ovl) = (0.0, 0.0, 0.0);
        for seed in 0..8 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(100 * n as u64 + seed);
            let mut canvas = common::Canvas::new(cam.width_px, cam.height_px);
            // Rods spill over the window on all sides, so that the window is homogeneous
            // (the estimator's assumption); the truth is the window's share of each rod.
            let rods = common::random_rods(&mut canvas, &cam, n, (-18.0, 18.0), (-17.0, 17.0), &mut rng);
            truth += rods.iter().map(|r| r.pixels_in(g.rows.clone(), g.region_cols())).sum::<usize>() as f64 / a1;
            let img = canvas.to_u8(220.0, 30.0, 3.0, &mut rng);
            let level = shadow_level(Threshold::Otsu, &u8::histogram(region_pixels(&img, &g, g.region_cols())));
            let counts = count_shadow(&img, &g, g.region_cols(), level);
            lin += particle_area(&counts, Estimator::Linear).iter().sum::<f64>() / a1;
            ovl += particle_area(&counts, Estimator::Overlap).iter().sum::<f64>() / a1;
        }
        let (el, eo) = ((lin - truth) / truth, (ovl - truth) / truth);
        println!(
            "{n} rods drawn, {:.1} rods in the window per image: linear {:+.1}%, overlap {:+.1}%",
            truth / 8.0,
            100.0 * el,
            100.0 * eo
        );
        assert!(eo.abs() < el.abs(), "{n} rods: overlap {ovl} not better than linear {lin} (truth {truth})");
        assert!(eo.abs() < 0.04, "{n} rods: overlap {ovl} vs truth {truth}");
    }
}

#[test]
fn overlap_estimator_clamps_a_fully_dark_slice() {
    let c = density::SliceCounts { shadowed: vec![100, 0, 50], area: vec![100, 0, 100] };
    let n = particle_area(&c, Estimator::Overlap);
    assert!((n[0] - 100.0 * (200.0f64).ln()).abs() < 1e-9);
    assert_eq!(n[1], 0.0);
    assert!((n[2] - 100.0 * 2f64.ln()).abs() < 1e-9);
    assert_eq!(particle_area(&c, Estimator::Linear), vec![100.0, 0.0, 50.0]);
}

#[test]
fn normalised_profiles_have_unit_integral() {
    let widths = [1.7, 1.7, 1.7, 1.4];
    let rho = normalise(&[3.0, 0.0, 7.5, 2.25], &widths).unwrap();
    let integral: f64 = rho.iter().zip(&widths).map(|(r, w)| r * w).sum();
    assert!((integral - 1.0).abs() < 1e-12);
    assert_eq!(normalise(&[0.0; 4], &widths), None);

    // Through the accumulator, over many frames and phases, with the partial slice.
    let cam = common::camera();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    for est in [Estimator::Linear, Estimator::Overlap] {
        let params =
            DensityParams { threshold: Threshold::Otsu, estimator: est, single_area: SingleArea::Given(1100.0) };
        let mut acc = DensityAccumulator::new(params, grid(), 3, None).unwrap();
        for f in 0..6 {
            let mut canvas = common::Canvas::new(cam.width_px, cam.height_px);
            common::random_rods(&mut canvas, &cam, 100 + 100 * f, (-18.0, 18.0), (-13.5, 13.5), &mut rng);
            acc.add(f, &canvas.to_u8(220.0, 30.0, 3.0, &mut rng), cam.width_px, cam.height_px).unwrap();
        }
        let p = acc.finish().unwrap();
        let w = p.widths_mm();
        for (k, rho) in p.density.iter().enumerate() {
            let integral: f64 = rho.iter().zip(&w).map(|(r, w)| r * w).sum();
            assert!((integral - 1.0).abs() < 1e-12, "{est:?} phase {k}: {integral}");
            assert_eq!(p.frames[k], 2);
        }
    }
}

#[test]
fn pistons_are_masked_from_the_geometry() {
    let cam = common::camera();
    // The outer region (−20, 20) mm; pistons (grey 90, darker than a typical threshold)
    // fill everything beyond ±17 mm.
    let g = SliceGrid::new(&cam, (-20.0, 20.0), 15.0, 34.0).unwrap();
    let [cx, _] = cam.center();
    let mut img = vec![220u8; cam.width_px * cam.height_px];
    for r in 0..cam.height_px {
        for c in 0..cam.width_px {
            if ((c as f64 - cx) / 20.0).abs() > 17.0 {
                img[r * cam.width_px + c] = 30;
            }
        }
    }
    // One disc in the middle, 10 px radius.
    let mut canvas = common::Canvas::new(cam.width_px, cam.height_px);
    canvas.disc(cx, 449.5, 10.0);
    for (p, &c) in img.iter_mut().zip(&canvas.cov) {
        if c >= 0.5 {
            *p = 30;
        }
    }
    let params = DensityParams {
        threshold: Threshold::Level(128.0),
        estimator: Estimator::Linear,
        single_area: SingleArea::Given(1.0),
    };
    let mut masked = DensityAccumulator::new(params, g.clone(), 1, None).unwrap();
    masked.add_with_pistons(0, &img, cam.width_px, cam.height_px, [-0.017, 0.017]).unwrap();
    let masked = masked.finish().unwrap();
    let mut open = DensityAccumulator::new(params, g.clone(), 1, None).unwrap();
    open.add(0, &img, cam.width_px, cam.height_px).unwrap();
    let open = open.finish().unwrap();
    let disc = canvas.covered() as f64;
    assert_eq!(masked.particles[0], disc);
    assert!(
        open.particles[0] > disc + 2.0 * 3.0 * 20.0 * 600.0 - 1.0,
        "the pistons' 3 mm each side count when not masked"
    );
    let first = masked.count[0][0];
    assert_eq!(first, 0.0);
    assert!(open.count[0][0] > 0.0);
}
