//! track_dense on synthetic particle images with known motion, and against openpiv's
//! extended_search_area_piv on a real PIV pair (fixture from make_fixtures.py).

mod common;

use common::{load_png, quantile, read_rows};
use tracking::{track_dense, DenseParams, GrayImage};

/// A PIV-like image: Gaussian particles (sigma 1.5 px) on a dark background, particle `i`
/// at `motion(p_i)` for the fixed random positions `p_i`.
fn particles(w: usize, h: usize, motion: impl Fn([f64; 2]) -> [f64; 2]) -> Vec<u8> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut img = vec![0f64; w * h];
    for _ in 0..w * h / 16 {
        let p = [next() * (w + 20) as f64 - 10.0, next() * (h + 20) as f64 - 10.0];
        let a = 0.5 + 0.5 * next();
        let [x, y] = motion(p);
        let (x0, x1) = ((x - 6.0).max(0.0) as usize, ((x + 7.0).max(0.0) as usize).min(w));
        let (y0, y1) = ((y - 6.0).max(0.0) as usize, ((y + 7.0).max(0.0) as usize).min(h));
        for r in y0..y1 {
            for c in x0..x1 {
                let d2 = (c as f64 - x).powi(2) + (r as f64 - y).powi(2);
                img[r * w + c] += a * (-d2 / (2.0 * 1.5 * 1.5)).exp();
            }
        }
    }
    img.iter().map(|&v| (20.0 + 180.0 * v).round().clamp(0.0, 255.0) as u8).collect()
}

fn params(template_px: usize) -> DenseParams {
    DenseParams { grid_px: 16, template_px, search_px: template_px + 16, min_correlation: 0.5, min_peak_ratio: 1.0 }
}

/// Per-point error of `p1 - p0` against `truth(p0)`: (median length, mean x, mean y).
fn errors(t: &tracking::DenseTracks, truth: impl Fn([f64; 2]) -> [f64; 2]) -> (f64, f64, f64) {
    let e: Vec<[f64; 2]> =
        t.p0.iter()
            .zip(&t.p1)
            .map(|(p, q)| {
                let d = truth([p[0] as f64, p[1] as f64]);
                [q[0] as f64 - p[0] as f64 - d[0], q[1] as f64 - p[1] as f64 - d[1]]
            })
            .collect();
    let n = e.len() as f64;
    let len: Vec<f64> = e.iter().map(|v| v[0].hypot(v[1])).collect();
    (quantile(&len, 0.5), e.iter().map(|v| v[0]).sum::<f64>() / n, e.iter().map(|v| v[1]).sum::<f64>() / n)
}

#[test]
fn integer_and_sub_pixel_translations_are_recovered() {
    let (w, h) = (256, 224);
    let a = particles(w, h, |p| p);
    for shift in [[3.0, -2.0], [2.3, -1.7], [0.5, 0.5], [-4.25, 1.8]] {
        let b = particles(w, h, |p| [p[0] + shift[0], p[1] + shift[1]]);
        for t in [32, 33] {
            let res =
                track_dense(GrayImage::new(&a, w, h).unwrap(), GrayImage::new(&b, w, h).unwrap(), None, &params(t))
                    .unwrap();
            let (median, bx, by) = errors(&res, |_| shift);
            println!(
                "shift {shift:?}, template {t}: {} points, error median {median:.4} px, mean ({bx:.4}, {by:.4})",
                res.p0.len()
            );
            assert!(res.p0.len() >= 100, "only {} points", res.p0.len());
            assert!(median <= 0.05, "shift {shift:?}, template {t}: median error {median}");
            assert!(bx.abs() <= 0.03 && by.abs() <= 0.03, "shift {shift:?}, template {t}: mean error ({bx}, {by})");
        }
    }
}

/// Under a dilation the displacement depends on position, so a template that is not
/// centred on its reported point shows as a bias of `eps` times the offset: PyTrx's half
/// pixel would give 0.025 px here.
#[test]
fn no_position_bias_for_even_or_odd_templates() {
    let (w, h) = (256, 224);
    let c = [w as f64 / 2.0, h as f64 / 2.0];
    let eps = 0.05;
    let flow = move |p: [f64; 2]| [eps * (p[0] - c[0]), eps * (p[1] - c[1])];
    let a = particles(w, h, |p| p);
    let b = particles(w, h, |p| {
        let d = flow(p);
        [p[0] + d[0], p[1] + d[1]]
    });
    for t in [24, 25] {
        let res = track_dense(GrayImage::new(&a, w, h).unwrap(), GrayImage::new(&b, w, h).unwrap(), None, &params(t))
            .unwrap();
        let (_, bx, by) = errors(&res, flow);
        // The same vectors reported half a pixel up and left, as PyTrx does.
        let off = |v: &Vec<[f32; 2]>| v.iter().map(|p| [p[0] - 0.5, p[1] - 0.5]).collect();
        let shifted = tracking::DenseTracks { p0: off(&res.p0), p1: off(&res.p1), ..res.clone() };
        let (_, sx, sy) = errors(&shifted, flow);
        println!("dilation {eps}, template {t}: {} points, mean error ({bx:.4}, {by:.4}); reported half a pixel off ({sx:.4}, {sy:.4})", res.p0.len());
        assert!(res.p0.len() >= 100, "only {} points", res.p0.len());
        assert!(bx.abs() <= 0.008 && by.abs() <= 0.008, "template {t}: bias ({bx}, {by})");
        assert!(sx.abs() >= 0.017 && sy.abs() >= 0.017, "the test would not see a half-pixel offset");
    }
}

#[test]
fn windows_stay_inside_and_filters_reject_uncorrelated_pairs() {
    let (w, h) = (200, 170);
    let a = particles(w, h, |p| p);
    let b = particles(w, h, |p| [p[0] + 1.5, p[1] - 0.5]);
    let other = particles(w, h, |p| [p[1] * 1.1 + 7.0, p[0] * 0.9 - 3.0]);
    let p = DenseParams { min_correlation: 0.0, ..params(16) };
    let (ia, ib, io) =
        (GrayImage::new(&a, w, h).unwrap(), GrayImage::new(&b, w, h).unwrap(), GrayImage::new(&other, w, h).unwrap());
    let all = track_dense(ia, ib, None, &p).unwrap();
    // Search windows of 32 px at a 16 px spacing, centred: 11 x 9 points.
    assert_eq!(all.p0.len(), 11 * 9);
    let r = (p.search_px as f32 - 1.0) / 2.0;
    assert!(all
        .p0
        .iter()
        .all(|q| q[0] - r >= 0.0 && q[1] - r >= 0.0 && q[0] + r <= (w - 1) as f32 && q[1] + r <= (h - 1) as f32));
    let strict = DenseParams { min_correlation: 0.8, min_peak_ratio: 1.5, ..p };
    let kept = track_dense(ia, ib, None, &strict).unwrap().p0.len();
    let noise = track_dense(ia, io, None, &strict).unwrap().p0.len();
    println!("filters: {kept} of {} kept on the matching pair, {noise} on an unrelated one", all.p0.len());
    assert!(kept >= all.p0.len() * 9 / 10 && noise <= all.p0.len() / 10);
    // A mask keeps only the points on non-zero pixels.
    let mut m = vec![0u8; w * h];
    m[..w * h / 2].fill(255);
    let masked = track_dense(ia, ib, Some(GrayImage::new(&m, w, h).unwrap()), &p).unwrap();
    assert!(!masked.p0.is_empty() && masked.p0.len() < all.p0.len() && masked.p0.iter().all(|q| q[1] < (h / 2) as f32));
}

#[test]
fn piv_pair_agrees_with_openpiv() {
    let (a, w, h) = load_png("piv1_a.png");
    let (b, _, _) = load_png("piv1_b.png");
    let rows = read_rows("piv1_openpiv.txt");
    let p = DenseParams { grid_px: 32, template_px: 32, search_px: 64, min_correlation: 0.0, min_peak_ratio: 1.0 };
    let res = track_dense(GrayImage::new(&a, w, h).unwrap(), GrayImage::new(&b, w, h).unwrap(), None, &p).unwrap();
    // openpiv's centres are half a pixel right of and below the pixel-centre coordinates.
    let (mut diffs, mut mean) = (Vec::new(), [0f64; 2]);
    for r in &rows {
        let (x, y) = (r[0] - 0.5, r[1] - 0.5);
        if let Some(i) = res.p0.iter().position(|q| (q[0] as f64 - x).abs() < 1e-3 && (q[1] as f64 - y).abs() < 1e-3) {
            let (u, v) = ((res.p1[i][0] - res.p0[i][0]) as f64, (res.p1[i][1] - res.p0[i][1]) as f64);
            diffs.push((u - r[2]).hypot(v - r[3]));
            mean = [mean[0] + (u - r[2]) / rows.len() as f64, mean[1] + (v - r[3]) / rows.len() as f64];
        }
    }
    let (median, p90) = (quantile(&diffs, 0.5), quantile(&diffs, 0.9));
    println!(
        "piv1 vs openpiv: {} of {} vectors compared, difference median {median:.4} px, p90 {p90:.4} px, mean ({:.4}, {:.4}) px",
        diffs.len(),
        rows.len(),
        mean[0],
        mean[1]
    );
    // openpiv correlates mean-removed windows without the local energy normalisation, so the
    // two differ vector by vector on this pair (strong gradients) but not on average.
    assert_eq!(diffs.len(), rows.len(), "points off openpiv's grid");
    assert!(median <= 0.35, "median difference {median}");
    assert!(mean[0].abs() <= 0.1 && mean[1].abs() <= 0.1, "mean difference {mean:?}");
}
