//! Noise: statistics, and seeding by (seed, view, frame).

mod common;

use common::*;
use config::Camera;
use render::{Renderer, View};

fn stats(data: &[u8]) -> (f64, f64) {
    let n = data.len() as f64;
    let m = data.iter().map(|&v| v as f64).sum::<f64>() / n;
    let v = data.iter().map(|&v| (v as f64 - m).powi(2)).sum::<f64>() / n;
    (m, v.sqrt())
}

#[test]
fn read_noise_has_the_configured_sigma_and_no_pixel_correlation() {
    let camera = Camera { noise_sigma: 3.0, ..clean_camera() };
    let f = renderer(&camera, View::Bottom).render(&rods(&[]), 5);
    let (m, s) = stats(&f.data);
    // Rounding to integers adds 1/12 to the variance.
    assert!((m - 220.0).abs() < 0.02, "mean {m}");
    assert!((s - (9.0f64 + 1.0 / 12.0).sqrt()).abs() < 0.03, "sigma {s}");
    let d: Vec<f64> = f.data.iter().map(|&v| v as f64 - m).collect();
    for lag in [1, 2, 3, 4, 5, 1024] {
        let c = d.iter().zip(&d[lag..]).map(|(a, b)| a * b).sum::<f64>() / (d.len() as f64 * s * s);
        assert!(c.abs() < 0.01, "lag {lag}: correlation {c}");
    }
}

#[test]
fn shot_noise_variance_grows_with_the_signal() {
    let camera = Camera { noise_sigma: 2.0, shot_noise: 0.5, ..clean_camera() };
    let f = renderer(&camera, View::Bottom).render(&rods(&[]), 0);
    let (_, s) = stats(&f.data);
    let expected = (4.0f64 + 0.5 * 220.0 + 1.0 / 12.0).sqrt();
    assert!((s - expected).abs() / expected < 0.01, "sigma {s} vs {expected}");
}

#[test]
fn same_seed_same_frame_same_image_and_otherwise_different() {
    let camera = Camera { noise_sigma: 3.0, ..Camera::default() };
    let snap = rods(&[([0.0; 3], [1.0, 0.2, 0.0])]);
    let make = |view, seed| Renderer::new(&camera, view, LENGTH_M, DIAMETER_M, geometry(), seed);
    let a = make(View::Bottom, 1).render(&snap, 17);
    assert_eq!(a, make(View::Bottom, 1).render(&snap, 17));
    let differs = |b: &render::Frame| a.data.iter().zip(&b.data).filter(|(x, y)| x != y).count();
    assert!(differs(&make(View::Bottom, 2).render(&snap, 17)) > 500_000, "another seed");
    assert!(differs(&make(View::Bottom, 1).render(&snap, 18)) > 500_000, "another frame");
    // The two views of one frame have independent noise (compare away from the rod).
    let f = make(View::Front, 1).render(&snap, 17);
    assert!(a.data[..100_000].iter().zip(&f.data[..100_000]).filter(|(x, y)| x != y).count() > 50_000);
}
