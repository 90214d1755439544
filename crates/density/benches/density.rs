//! Threshold and slicing of 1024 x 900 u8 frames (issue 4: ≥ 1,000 frames/s per core).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use density::{
    count_shadow, region_pixels, shadow_level, DensityAccumulator, DensityParams, Pixel, SingleArea, SliceGrid,
};
use rand::SeedableRng;

#[path = "../tests/common/mod.rs"]
mod common;

fn bench(c: &mut Criterion) {
    let cam = common::camera();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let frames: Vec<Vec<u8>> = (0..8)
        .map(|_| {
            let mut canvas = common::Canvas::new(cam.width_px, cam.height_px);
            common::random_rods(&mut canvas, &cam, 367, (-22.0, 22.0), (-13.5, 13.5), &mut rng);
            canvas.to_u8(220.0, 30.0, 3.0, &mut rng)
        })
        .collect();
    let grid = SliceGrid::new(&cam, (-16.0, 16.0), 15.0, 34.0).unwrap();
    let mut g = c.benchmark_group("density");
    g.throughput(Throughput::Elements(1));
    g.bench_function("otsu+slices 1024x900 u8 (per frame)", |b| {
        let mut i = 0;
        b.iter(|| {
            let img = &frames[i % frames.len()];
            i += 1;
            let open = grid.region_cols();
            let hist = u8::histogram(region_pixels(img, &grid, open.clone()));
            let level = shadow_level(config::Threshold::Otsu, &hist);
            count_shadow(img, &grid, open, level)
        })
    });
    g.bench_function("accumulator add, overlap, given a1 (per frame)", |b| {
        let params = DensityParams {
            threshold: config::Threshold::Otsu,
            estimator: config::Estimator::Overlap,
            single_area: SingleArea::Given(2000.0),
        };
        let mut acc = DensityAccumulator::new(params, grid.clone(), 60, None).unwrap();
        let mut i = 0;
        b.iter(|| {
            acc.add(i, &frames[i % frames.len()], cam.width_px, cam.height_px).unwrap();
            i += 1;
        })
    });
    g.bench_function("accumulator add, overlap, a1 estimated every 31st frame (per frame)", |b| {
        let params = DensityParams::from_config(&config::DensityAnalysis::default(), 3.0, 1.0, cam.px_per_mm);
        let mut acc = DensityAccumulator::new(params, grid.clone(), 60, None).unwrap();
        let mut i = 0;
        b.iter(|| {
            acc.add(i, &frames[i % frames.len()], cam.width_px, cam.height_px).unwrap();
            i += 1;
        })
    });
    g.bench_function("isolated-blob labelling (per sampled frame)", |b| {
        let mut i = 0;
        b.iter(|| {
            let img = &frames[i % frames.len()];
            i += 1;
            density::shadow_blobs(img, cam.width_px, grid.rows.clone(), grid.region_cols(), 126)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
