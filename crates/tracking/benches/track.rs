//! Corner detection plus forward and backward Lucas-Kanade on one 1024 x 900 frame pair of
//! rendered rods with the paper's settings (window 30, backtracking 10, maxLevel 2):
//! one pair on one thread, and the throughput of `track_sparse_pairs` on the machine's
//! threads. `bench/vs_cv2.py` runs cv2 and `examples/pair_timing.rs` side by side.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use tracking::{track_sparse, track_sparse_pairs, FramePair, GrayImage, SparseParams};

fn load(name: &str) -> (Vec<u8>, usize, usize) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name);
    let img = image::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).into_luma8();
    let (w, h) = (img.width() as usize, img.height() as usize);
    (img.into_raw(), w, h)
}

fn bench(c: &mut Criterion) {
    let (a, w, h) = load("rods_a.png");
    let (b, _, _) = load("rods_b.png");
    let (a, b) = (GrayImage::new(&a, w, h).unwrap(), GrayImage::new(&b, w, h).unwrap());
    let params = SparseParams::default();
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let mut g = c.benchmark_group("track_sparse_1024x900");
    g.sample_size(30);
    g.throughput(Throughput::Elements(1));
    g.bench_function("one pair, 1 thread", |bch| {
        bch.iter(|| one.install(|| track_sparse(black_box(a), black_box(b), None, &params).unwrap()))
    });
    let pairs: Vec<FramePair> = (0..16).map(|_| FramePair { img0: a, img1: b, mask: None }).collect();
    g.throughput(Throughput::Elements(pairs.len() as u64));
    g.bench_function("16 pairs, all threads", |bch| bch.iter(|| track_sparse_pairs(black_box(&pairs), &params)));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
