//! Illumination, blur, gamma, bit depth and motion blur.

mod common;

use common::*;
use config::Camera;
use render::optics::Gaussian;
use render::View;

#[test]
fn gaussian_kernel_is_normalised_with_variance_sigma_squared() {
    for sigma in [0.7, 1.0, 1.5, 2.5] {
        let g = Gaussian::new(sigma).unwrap();
        let r = g.radius() as f64;
        let sum: f64 = g.weights().iter().map(|&w| w as f64).sum();
        let var: f64 = g.weights().iter().enumerate().map(|(i, &w)| w as f64 * (i as f64 - r).powi(2)).sum();
        assert!((sum - 1.0).abs() < 1e-6);
        assert!((var - sigma * sigma).abs() / (sigma * sigma) < 0.02, "σ {sigma}: variance {var}");
    }
    assert!(Gaussian::new(0.0).is_none());
}

#[test]
fn blur_preserves_integrated_darkness_and_softens_edges() {
    let snap = rods(&[([0.5e-3, -1.2e-3, 0.3e-3], normalise([1.0, 0.6, 0.2])), ([5e-3, 3e-3, 0.0], [0.0, 1.0, 0.0])]);
    let sharp = renderer(&clean_camera(), View::Bottom).render_u16(&snap, 0);
    let (bg, sh) = (220.0 * 257.0, 30.0 * 257.0);
    let d0 = darkness(&sharp.data, bg, sh);
    for sigma in [1.0, 2.0, 3.5] {
        let camera = Camera { blur_sigma_px: sigma, ..clean_camera() };
        let blurred = renderer(&camera, View::Bottom).render_u16(&snap, 0);
        let d = darkness(&blurred.data, bg, sh);
        assert!((d - d0).abs() / d0 < 1e-4, "σ {sigma}: darkness {d} vs {d0}");
        if sigma <= 2.0 {
            let darkest = *blurred.data.iter().min().unwrap();
            assert_eq!(darkest, 30 * 257, "σ {sigma}: the rods' cores (20 px wide) stay at the shadow level");
        }
        // A pixel on the edge of the vertical rod (x = 5 mm, col 611.5, radius 10 px).
        assert!(blurred.get(622, 509) + 1000 < sharp.get(622, 509), "σ {sigma}: the edge is not softened");
    }
}

#[test]
fn back_light_falls_off_smoothly_to_the_corners() {
    let camera = Camera { falloff: 0.2, ..clean_camera() };
    let f = renderer(&camera, View::Front).render_u16(&rods(&[]), 0);
    let corner = 220.0 * 257.0 * 0.8;
    for (c, r) in [(0, 0), (1023, 0), (0, 899), (1023, 899)] {
        assert!((f.get(c, r) as f64 - corner).abs() <= 1.0, "corner ({c}, {r}) = {}", f.get(c, r));
    }
    assert!((f.get(511, 449) as f64 - 220.0 * 257.0).abs() < 2.0);
    // Monotone along a radius.
    let row: Vec<u16> = (512..1024).map(|c| f.get(c, 450)).collect();
    assert!(row.windows(2).all(|w| w[1] <= w[0]));
}

#[test]
fn gamma_keeps_the_configured_levels_and_bends_the_edges() {
    let snap = rods(&[([0.0; 3], [1.0, 0.0, 0.0])]);
    let linear = renderer(&Camera { blur_sigma_px: 2.0, ..clean_camera() }, View::Bottom).render(&snap, 0);
    let bent = renderer(&Camera { blur_sigma_px: 2.0, gamma: 0.5, ..clean_camera() }, View::Bottom).render(&snap, 0);
    assert_eq!(bent.get(0, 0), 220);
    assert_eq!(bent.get(511, 449), 30);
    // Half-way between the levels in signal is brighter than half-way in output for γ < 1.
    let edge = (430..470).find(|&r| linear.get(511, r) < 125).unwrap();
    assert!(bent.get(511, edge) > linear.get(511, edge) + 5, "{} vs {}", bent.get(511, edge), linear.get(511, edge));
}

#[test]
fn sixteen_bit_frames_are_the_eight_bit_image_scaled() {
    let camera = Camera { blur_sigma_px: 1.0, ..clean_camera() };
    let r = renderer(&camera, View::Bottom);
    let snap = rods(&[([1e-3, 2e-3, 0.0], normalise([1.0, 1.0, 0.0]))]);
    let (f8, f16) = (r.render(&snap, 3), r.render_u16(&snap, 3));
    assert_eq!(f16.get(0, 0), 220 * 257);
    for (a, b) in f8.data.iter().zip(&f16.data) {
        assert!((*a as f64 - *b as f64 / 257.0).abs() <= 0.5 + 1e-9);
    }
}

#[test]
fn motion_blur_smears_a_moving_rod_along_its_path() {
    // A rod moving at 1 m/s along x for 400 µs: 0.4 mm = 8 px of travel.
    let mut snap = rods(&[([0.0; 3], [0.0, 1.0, 0.0])]);
    snap.velocity[0] = [1.0, 0.0, 0.0];
    let still = renderer(&clean_camera(), View::Bottom).shadow_coverage(&snap);
    let camera = Camera { exposure_us: 400.0, ..clean_camera() };
    let moving = renderer(&camera, View::Bottom).shadow_coverage(&snap);
    let moments = |cov: &[f32]| {
        let (mut s, mut sx, mut sxx) = (0.0, 0.0, 0.0);
        for (i, &c) in cov.iter().enumerate() {
            let (c, x) = (c as f64, (i % 1024) as f64);
            s += c;
            sx += c * x;
            sxx += c * x * x;
        }
        (s, sx / s, sxx / s - (sx / s).powi(2))
    };
    let (a0, x0, v0) = moments(&still);
    let (a1, x1, v1) = moments(&moving);
    assert!((a1 - a0).abs() / a0 < 1e-3, "area {a1} vs {a0}");
    assert!((x1 - x0).abs() < 0.01, "centred exposure: {x1} vs {x0}");
    // A uniform smear of 8 px adds 8²/12 to the variance (less 1/n² for n samples); the
    // sampled second moment of an anti-aliased edge varies by ~0.1 px² with its sub-pixel
    // offset, hence the tolerance.
    let n = 16.0;
    let expected = 64.0 / 12.0 * (1.0 - 1.0 / (n * n));
    assert!((v1 - v0 - expected).abs() / expected < 0.05, "variance grew by {} not {expected}", v1 - v0);
    // A rod at rest is not blurred.
    let rest = rods(&[([0.0; 3], [0.0, 1.0, 0.0])]);
    assert_eq!(
        renderer(&camera, View::Bottom).shadow_coverage(&rest),
        renderer(&clean_camera(), View::Bottom).shadow_coverage(&rest)
    );
}

#[test]
fn motion_blur_turns_a_spinning_rod_into_a_fan() {
    // 2000 rad/s about z for 200 µs: the rod sweeps 0.4 rad in the bottom view, centred on
    // the frame time, so its shadow is symmetric about the still one and wider at the tips.
    let mut snap = rods(&[([0.0; 3], [1.0, 0.0, 0.0])]);
    snap.angular_velocity[0] = [0.0, 0.0, 2000.0];
    let camera = Camera { exposure_us: 200.0, ..clean_camera() };
    let cov = renderer(&camera, View::Bottom).shadow_coverage(&snap);
    let at = |c: usize, r: usize| cov[r * 1024 + c];
    // Tip centre at col 531.5; swept ±0.2 rad: ±4 px in rows at the tip.
    assert!(at(530, 449 - 12) > 0.05 && at(530, 449 + 13) > 0.05);
    assert!((at(530, 437) - at(493, 462)).abs() < 1e-5, "point symmetry about the centre");
    assert!(at(511, 438) < 0.5 && at(511, 441) > 0.9999, "the middle barely moves");
}

#[test]
fn blurring_an_impulse_gives_the_kernel_outer_product() {
    let g = Gaussian::new(1.3).unwrap();
    let (w, h) = (40, 30);
    let mut img = vec![0.0f32; w * h];
    img[12 * w + 20] = 1.0;
    g.blur(&mut img, w);
    let k = g.weights();
    let r = g.radius();
    for row in 0..h {
        for col in 0..w {
            let (dr, dc) = (row as isize - 12 + r as isize, col as isize - 20 + r as isize);
            let inside = |d: isize| (0..k.len() as isize).contains(&d);
            let want = if inside(dr) && inside(dc) { k[dr as usize] * k[dc as usize] } else { 0.0 };
            assert!((img[row * w + col] - want).abs() < 1e-7, "({col}, {row})");
        }
    }
}

#[test]
fn rendered_blur_matches_blurring_the_sharp_frame() {
    // The renderer blurs row by row in a ring, only near rods, pistons and walls; the
    // whole-image filter must agree everywhere, borders (a piston, a rod across the top edge,
    // a rod at the right edge) and the fall-off included.
    let mut snap = rods(&[
        ([0.0, -22.4e-3, 0.0], [1.0, 0.0, 0.0]),
        ([3e-3, 4e-3, 0.0], normalise([1.0, 2.0, 0.5])),
        ([25.5e-3, 10e-3, 0.0], [0.0, 1.0, 0.0]),
    ]);
    snap.piston_x = [-24.3e-3, 20.01e-3];
    for (sigma, edges) in [(1.7, false), (1.0, true), (4.0, true)] {
        let base = Camera { falloff: 0.3, container_edges: edges, ..clean_camera() };
        let sharp = renderer(&base, View::Bottom).render_u16(&snap, 0);
        let camera = Camera { blur_sigma_px: sigma, ..base };
        let blurred = renderer(&camera, View::Bottom).render_u16(&snap, 0);
        let mut reference: Vec<f32> = sharp.data.iter().map(|&v| v as f32).collect();
        Gaussian::new(sigma).unwrap().blur(&mut reference, 1024);
        // Away from the image border they agree to ~1 16-bit level. On the border the
        // reference's clamped padding bends the sloped fall-off (the renderer leaves the smooth
        // back-light unblurred, as if it went on beyond the frame): < 0.25 8-bit levels.
        let diff = |i: usize| (reference[i] - blurred.data[i] as f32).abs();
        let inner = |i: &usize| (16..884).contains(&(i / 1024)) && (16..1008).contains(&(i % 1024));
        let worst_inner = (0..reference.len()).filter(inner).map(diff).fold(0.0, f32::max);
        let worst = (0..reference.len()).map(diff).fold(0.0, f32::max);
        assert!(worst_inner <= 2.0, "σ {sigma}: worst difference {worst_inner} (16-bit levels)");
        assert!(worst <= 0.25 * 257.0, "σ {sigma}: worst difference on the border {worst}");
    }
    let sharp = renderer(&clean_camera(), View::Bottom).render_u16(&snap, 0);
    let blurred = renderer(&Camera { blur_sigma_px: 1.7, ..clean_camera() }, View::Bottom).render_u16(&snap, 0);
    assert!(blurred.get(511, 12) + 1000 < sharp.get(511, 12), "the rod on the border is blurred");
}

#[test]
fn odd_sized_frames_blur_like_the_reference_up_to_their_borders() {
    // 37 x 23 px at 2 px/mm: widths that are not multiples of the vector or block widths,
    // and a kernel (σ = 2.5, radius 8) that reaches across most of the frame.
    let base = Camera { width_px: 37, height_px: 23, px_per_mm: 2.0, ..clean_camera() };
    let snap = rods(&[([1.0e-3, 2.0e-3, 0.0], normalise([1.0, 0.4, 0.0])), ([-6e-3, -4e-3, 0.0], [0.0, 1.0, 0.0])]);
    let sharp = renderer(&base, View::Bottom).render_u16(&snap, 0);
    let blurred = renderer(&Camera { blur_sigma_px: 2.5, ..base }, View::Bottom).render_u16(&snap, 0);
    let mut reference: Vec<f32> = sharp.data.iter().map(|&v| v as f32).collect();
    Gaussian::new(2.5).unwrap().blur(&mut reference, 37);
    let worst = reference.iter().zip(&blurred.data).map(|(a, &b)| (a - b as f32).abs()).fold(0.0, f32::max);
    assert!(worst <= 1.5, "worst difference {worst} (16-bit levels)");
    assert_ne!(sharp, blurred);
}
