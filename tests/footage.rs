//! The real renderer into the analysis: shadow density against the ground truth, and
//! frames.h5, the same frames as an image folder and as a TIFF stack giving the same profiles.

use e2e::{Scratch, TINY};
use formats::read_profiles;

#[test]
fn rendered_shadow_density_follows_the_truth() {
    let s = Scratch::new(&TINY.replace("count = 30", "count = 60").replace("frames = 61", "frames = 121"));
    s.ok(&["simulate", "c.toml", "-o", "t.h5"]);
    s.ok(&["render", "t.h5", "-o", "frames.h5"]);
    s.ok(&["density", "frames.h5", "--truth", "t.h5", "-o", "d.h5"]);
    let p = read_profiles(&s.path("d.h5")).unwrap();
    let edges = &p.arrays["edges_mm"].1;
    let dx: Vec<f64> = edges.windows(2).map(|w| w[1] - w[0]).collect();
    let (shape, both) = &p.arrays["both/density"];
    let truth = &p.arrays["truth/density"].1;
    assert_eq!(shape[1], dx.len());
    let mut l1 = Vec::new();
    for (a, t) in both.chunks(dx.len()).zip(truth.chunks(dx.len())) {
        if a.iter().chain(t).all(|v| v.is_finite()) {
            let mass: f64 = t.iter().zip(&dx).map(|(t, d)| t * d).sum();
            assert!((mass - 1.0).abs() < 1e-9, "truth profile integrates to {mass}");
            l1.push(a.iter().zip(t).zip(&dx).map(|((a, t), d)| (a - t).abs() * d).sum::<f64>());
        }
    }
    let mean = l1.iter().sum::<f64>() / l1.len() as f64;
    eprintln!("density L1 against truth over {} phases: {mean:.3}", l1.len());
    assert!(l1.len() == 60 && mean < L1_BOUND, "mean L1 {mean:.3} over {} phases", l1.len());
}

/// Two periods of 60 rods: the shadow density (both views) stays this close to the truth.
const L1_BOUND: f64 = 0.2;

#[test]
fn frames_h5_images_and_a_tiff_stack_of_the_same_frames_give_the_same_profiles() {
    let s = Scratch::new(&TINY.replace("frames = 61", "frames = 20"));
    s.ok(&["simulate", "c.toml", "-o", "t.h5"]);
    s.ok(&["render", "t.h5", "-o", "frames.h5", "--views", "bottom", "--png", "footage"]);
    // The same frames as one multi-page TIFF stack.
    std::fs::create_dir(s.path("stack")).unwrap();
    std::fs::copy(s.path("footage/camera.toml"), s.path("stack/camera.toml")).unwrap();
    {
        let file = std::fs::File::create(s.path("stack/bottom.tif")).unwrap();
        let mut enc = tiff::encoder::TiffEncoder::new(file).unwrap();
        for k in 0..20 {
            let f = formats::read_gray(&s.path(&format!("footage/bottom/frame-{k:06}.png"))).unwrap();
            enc.write_image::<tiff::encoder::colortype::Gray8>(f.width as u32, f.height as u32, &f.to_u8(None))
                .unwrap();
        }
    }
    for (cmd, name) in [("density", "d.h5"), ("track", "v.h5")] {
        s.ok(&[cmd, "frames.h5", "-o", &format!("h5/{name}")]);
        for other in ["png", "tif"] {
            let input = if other == "png" { "footage" } else { "stack" };
            s.ok(&[cmd, input, "-o", &format!("{other}/{name}")]);
            let (a, b) = (
                read_profiles(&s.path(&format!("h5/{name}"))).unwrap(),
                read_profiles(&s.path(&format!("{other}/{name}"))).unwrap(),
            );
            assert!(a.arrays.len() > 5, "{cmd}: {:?}", a.arrays.keys());
            for (k, (shape, v)) in &a.arrays {
                let (shape_b, w) = &b.arrays[k];
                assert_eq!(shape, shape_b, "{cmd} {other} /{k}");
                let same = v.iter().zip(w).all(|(x, y)| x == y || (x.is_nan() && y.is_nan()));
                assert!(same, "{cmd}: /{k} of the {other} frames differs from frames.h5");
            }
        }
    }
}
