//! Geometric checks of lk that need no reference: known sub-pixel translations of a smooth
//! image are recovered, and points that cannot be tracked lose their status.

use tracking::{lk, GrayImage, LkParams};

/// A smooth textured image (sum of sines) shifted by `(dx, dy)`: pixel `(x, y)` shows the
/// pattern at `(x - dx, y - dy)`, so content moves by `+(dx, dy)`.
fn pattern(w: usize, h: usize, dx: f64, dy: f64) -> Vec<u8> {
    let mut v = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let (u, t) = (x as f64 - dx, y as f64 - dy);
            let s =
                (u / 9.0).sin() * (t / 11.0).cos() + 0.5 * ((u + t) / 7.0).sin() + 0.3 * ((u - 2.0 * t) / 13.0).cos();
            v.push((128.0 + 55.0 * s).round() as u8);
        }
    }
    v
}

#[test]
fn sub_pixel_translations_are_recovered() {
    let (w, h) = (320, 240);
    let a = pattern(w, h, 0.0, 0.0);
    let points: Vec<[f32; 2]> =
        (0..5).flat_map(|i| (0..4).map(move |j| [60.0 + 50.0 * i as f32, 50.0 + 45.0 * j as f32])).collect();
    for &(dx, dy) in &[(0.25, -0.4), (1.7, 0.6), (-3.3, 2.2), (7.5, -6.25)] {
        let b = pattern(w, h, dx, dy);
        let res =
            lk(GrayImage::new(&a, w, h).unwrap(), GrayImage::new(&b, w, h).unwrap(), &points, &LkParams::default())
                .unwrap();
        for (p, (q, &st)) in points.iter().zip(res.points.iter().zip(&res.status)) {
            assert!(st, "shift ({dx}, {dy}) lost the point at {p:?}");
            let (ex, ey) = (q[0] as f64 - p[0] as f64 - dx, q[1] as f64 - p[1] as f64 - dy);
            assert!(ex.hypot(ey) < 0.05, "shift ({dx}, {dy}) at {p:?}: found {q:?}");
        }
    }
}

#[test]
fn flat_windows_and_far_points_lose_their_status() {
    let (w, h) = (200, 200);
    let flat = vec![90u8; w * h];
    let img = GrayImage::new(&flat, w, h).unwrap();
    let res = lk(img, img, &[[100.0, 100.0], [-80.0, 50.0]], &LkParams::default()).unwrap();
    assert_eq!(res.status, vec![false, false]);

    let a = pattern(w, h, 0.0, 0.0);
    let tex = GrayImage::new(&a, w, h).unwrap();
    let res = lk(tex, tex, &[[100.0, 100.0], [250.0, 100.0]], &LkParams::default()).unwrap();
    assert_eq!(res.status, vec![true, false]);
    assert_eq!(res.points[0], [100.0, 100.0]);
    assert_eq!(res.error[0], 0.0);
}
