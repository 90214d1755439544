use density::{fixed_level, histogram, otsu_level, shadow_level, shadow_mask, Pixel};
use rand::{Rng, SeedableRng};

mod common;

/// Otsu by the textbook: w0·w1·(μ0 − μ1)² from class means, first maximum; every level t
/// is tried (the 16-bit case only where the histogram is occupied, to keep it fast).
fn brute_force_otsu(hist: &[u64]) -> usize {
    let n: f64 = hist.iter().map(|&h| h as f64).sum();
    let occupied: Vec<usize> = (0..hist.len()).filter(|&i| hist[i] > 0).collect();
    let mut best = (0.0, 0);
    for t in 0..hist.len() {
        if hist.len() > 256 && hist[t] == 0 {
            continue; // same split as the previous occupied level, never a strict maximum
        }
        let (mut w0, mut m0, mut w1, mut m1) = (0.0, 0.0, 0.0, 0.0);
        for &i in &occupied {
            let h = hist[i];
            if i <= t {
                w0 += h as f64;
                m0 += i as f64 * h as f64;
            } else {
                w1 += h as f64;
                m1 += i as f64 * h as f64;
            }
        }
        if w0 == 0.0 || w1 == 0.0 {
            continue;
        }
        let s = (w0 / n) * (w1 / n) * (m0 / w0 - m1 / w1).powi(2);
        if s > best.0 {
            best = (s, t);
        }
    }
    best.1
}

fn bimodal(n: usize, dark: f64, bright: f64, frac_dark: f64, sigma: f64, seed: u64) -> Vec<u8> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let m = if rng.random::<f64>() < frac_dark { dark } else { bright };
            (m + sigma * common::gauss(&mut rng)).round().clamp(0.0, 255.0) as u8
        })
        .collect()
}

#[test]
fn otsu_on_bimodal_images_lies_between_the_modes_and_matches_brute_force() {
    for (seed, (dark, bright, frac, sigma)) in
        [(30.0, 220.0, 0.3, 8.0), (60.0, 140.0, 0.1, 12.0), (100.0, 180.0, 0.6, 20.0)].into_iter().enumerate()
    {
        let img = bimodal(200_000, dark, bright, frac, sigma, seed as u64);
        let hist = histogram(&img);
        assert_eq!(hist.iter().sum::<u64>(), img.len() as u64);
        let t = otsu_level(&hist);
        assert_eq!(t, brute_force_otsu(&hist), "seed {seed}");
        assert!((t as f64) > dark + sigma && (t as f64) < bright - sigma, "t = {t} not between {dark} and {bright}");
    }
}

#[test]
fn otsu_on_16_bit_images() {
    let img: Vec<u16> = bimodal(50_000, 40.0, 200.0, 0.4, 5.0, 9).iter().map(|&p| p as u16 * 256 + 17).collect();
    let hist = histogram(&img);
    assert_eq!(hist.len(), 65536);
    let t = otsu_level(&hist);
    assert_eq!(t, brute_force_otsu(&hist));
    assert!(t > 50 * 256 && t < 190 * 256, "t = {t}");
}

#[test]
fn histogram_of_rows_sums_the_rows_and_handles_tails() {
    let a: Vec<u8> = (0..=255).collect();
    let b: Vec<u8> = vec![7; 5]; // not a multiple of 4
    let h = u8::histogram([&a[..], &b[..]].into_iter());
    assert_eq!(h.iter().sum::<u64>(), 261);
    assert_eq!(h[7], 6);
    assert_eq!(h[8], 1);
}

#[test]
fn constant_image_has_no_split_and_shadow_level_semantics() {
    let hist = histogram(&[200u8; 100]);
    assert_eq!(otsu_level(&hist), 0);
    // Two levels: t is the lower one; pixels <= t are shadow, i.e. p < t + 1.
    let img = [10u8, 10, 10, 250, 250, 250, 250];
    let hist = histogram(&img);
    assert_eq!(otsu_level(&hist), 10);
    let level = shadow_level(config::Threshold::Otsu, &hist);
    assert_eq!(level, 11);
    assert_eq!(shadow_mask(&img, level), vec![1, 1, 1, 0, 0, 0, 0]);
    // Fixed levels: p < v for integer p.
    assert_eq!(fixed_level(100.0, 256), 100);
    assert_eq!(fixed_level(100.2, 256), 101);
    assert_eq!(fixed_level(-5.0, 256), 0);
    assert_eq!(fixed_level(1e9, 256), 256);
    // 16-bit frames: the 8-bit scale times 257
    assert_eq!(fixed_level(100.0, 1 << 16), 25_700);
    assert_eq!(shadow_level(config::Threshold::Level(10.5), &hist), 11);
}
