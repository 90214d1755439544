//! Milliseconds per 1024 x 900 frame pair of rendered rods (the `rods` fixture) with the
//! paper's settings: corner detection plus forward and backward Lucas-Kanade, as
//! `bench/vs_cv2.py` times cv2 on the same pairs (the frames a, b, a, b, ... paired in
//! order). Prints the stages on one thread, one pair on one thread, `track_sparse_pairs`
//! over many pairs on all threads (parallel over frame pairs), and [`SparseSequence`] over
//! the frames on one thread and as two sequences at once, one thread each (as the
//! analysis' two views).
//!
//!     cargo run --release -p tracking --example pair_timing [-- pairs repeats]

use std::time::Instant;
use tracking::{
    good_features, lk_pyramids, track_sparse, track_sparse_pairs, FramePair, GrayImage, Pyramid, SparseParams,
    SparseSequence,
};

fn load(name: &str) -> (Vec<u8>, usize, usize) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name);
    let img = image::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).into_luma8();
    let (w, h) = (img.width() as usize, img.height() as usize);
    (img.into_raw(), w, h)
}

/// Median wall time of `f` over `repeats` runs, milliseconds.
fn median_ms(repeats: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..repeats)
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

fn main() {
    let mut args = std::env::args().skip(1).map(|a| a.parse::<usize>().expect("arguments: pairs repeats"));
    let n_pairs = args.next().unwrap_or(16);
    let repeats = args.next().unwrap_or(15);
    let (a, w, h) = load("rods_a.png");
    let (b, _, _) = load("rods_b.png");
    let (a, b) = (GrayImage::new(&a, w, h).unwrap(), GrayImage::new(&b, w, h).unwrap());
    let params = SparseParams::default();
    let (win, lev) = (params.lk.window_px, params.lk.max_level);
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    one.install(|| {
        let p0 = good_features(a, &params.corners, None).unwrap();
        let (pa, pb) = (Pyramid::new(a, win, lev, true), Pyramid::new(b, win, lev, true));
        let fwd = lk_pyramids(&pa, &pb, &p0, &params.lk).unwrap();
        let corners = median_ms(repeats, || drop(good_features(a, &params.corners, None).unwrap()));
        let pyramid = median_ms(repeats, || drop(Pyramid::new(a, win, lev, true)));
        let forward = median_ms(repeats, || drop(lk_pyramids(&pa, &pb, &p0, &params.lk).unwrap()));
        let backward = median_ms(repeats, || drop(lk_pyramids(&pb, &pa, &fwd.points, &params.lk).unwrap()));
        println!(
            "stages, 1 thread: corners {corners:.2} ms ({} points), pyramid {pyramid:.2} ms (x2), LK forward {forward:.2} ms, backward {backward:.2} ms",
            p0.len()
        );
        let pair = median_ms(repeats, || drop(track_sparse(a, b, None, &params).unwrap()));
        println!("rust, 1 thread: {pair:.2} ms per pair");
    });
    let frames: Vec<GrayImage> = (0..=n_pairs).map(|k| if k % 2 == 0 { a } else { b }).collect();
    let pairs: Vec<FramePair> = frames.windows(2).map(|f| FramePair { img0: f[0], img1: f[1], mask: None }).collect();
    let all = median_ms(repeats.div_ceil(3).max(3), || drop(track_sparse_pairs(&pairs, &params))) / n_pairs as f64;
    println!("rust, {} threads over {n_pairs} pairs: {all:.2} ms per pair", rayon::current_num_threads());
    let sequence = |frames: &[GrayImage]| {
        let mut s = SparseSequence::new(&params).unwrap();
        for &f in frames {
            drop(s.push(f, None).unwrap());
        }
    };
    let one_seq = one.install(|| median_ms(repeats.div_ceil(3).max(3), || sequence(&frames))) / n_pairs as f64;
    println!("rust, sequence on 1 thread: {one_seq:.2} ms per pair");
    let half = &frames[..=n_pairs / 2];
    let other = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let two_seq = median_ms(repeats.div_ceil(3).max(3), || {
        std::thread::scope(|s| {
            s.spawn(|| one.install(|| sequence(half)));
            other.install(|| sequence(half));
        })
    }) / (2 * (half.len() - 1)) as f64;
    println!("rust, 2 sequences at once, 1 thread each: {two_seq:.2} ms per pair");
}
