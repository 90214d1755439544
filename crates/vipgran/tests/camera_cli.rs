//! `vipgran camera` on rendered footage whose camera.toml is withheld: several starting
//! phases, both drives, noise on. The camera it writes must match the true one (phase within
//! 2°, frequency within 0.2%, amplitude within 3%, centre within 1 px) and give the same
//! shadow-density profiles (L1 within 0.005).

use config::{Config, Geometry, PistonMode, Snapshot, View};
use formats::{read_profiles, CameraFile};
use rand::{Rng, SeedableRng};
use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_vipgran");

/// The embedded default on a 512 x 320 camera at 8 px/mm, with the drive's `mode` and `phase`.
fn config(mode: &str, phase_deg: f64) -> Config {
    Config::embedded_default()
        .with_overrides(&[
            format!("pistons.mode=\"{mode}\""),
            format!("pistons.phase_deg={phase_deg}"),
            "camera.bottom.width_px=512".into(),
            "camera.bottom.height_px=320".into(),
            "camera.bottom.px_per_mm=8.0".into(),
        ])
        .unwrap()
}

/// 120 frames (two periods) of 60 rods drifting slowly inside the container (not into the
/// pistons' reach) and 4 lying against the side walls, as PNGs in `dir/bottom/`.
fn render_footage(cfg: &Config, dir: &Path) {
    render_footage_of(cfg, &Geometry::from_config(cfg), 120, dir)
}

/// `frames` frames of that footage with the pistons driven as `geometry`.
fn render_footage_of(cfg: &Config, geometry: &Geometry, frames: u64, dir: &Path) {
    let renderer = pipeline::renderers(cfg, &pipeline::VIEWS[..1]).remove(0);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut rods: Vec<([f64; 3], [f64; 3], [f64; 3])> = (0..60)
        .map(|_| {
            let p =
                [rng.random_range(-0.012..0.012), rng.random_range(-0.0125..0.0125), rng.random_range(-0.0125..0.0125)];
            let a: [f64; 3] = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
            let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
            let v = [rng.random_range(-0.01..0.01), rng.random_range(-0.003..0.003), 0.0];
            (p, a.map(|x| x / n), v)
        })
        .collect();
    // Rods lying against the side walls (y = ±15 mm), as rods of a gas touch them.
    for (x, y) in [(-0.006, -0.0145), (0.004, -0.0145), (-0.002, 0.0145), (0.007, 0.0145)] {
        rods.push(([x, y, 0.0], [1.0, 0.0, 0.0], [0.0; 3]));
    }
    std::fs::create_dir_all(dir.join("bottom")).unwrap();
    for k in 0..frames {
        let t = k as f64 / cfg.run.fps;
        let snap = Snapshot {
            time: t,
            piston_x: geometry.pistons(t).0,
            position: rods.iter().map(|(p, _, v)| [p[0] + v[0] * t, p[1] + v[1] * t, p[2]]).collect(),
            axis: rods.iter().map(|r| r.1).collect(),
            velocity: rods.iter().map(|r| r.2).collect(),
            angular_velocity: vec![[0.0; 3]; rods.len()],
        };
        let f = renderer.render(&snap, k);
        image::GrayImage::from_raw(f.width as u32, f.height as u32, f.data)
            .unwrap()
            .save(dir.join(format!("bottom/frame-{k:04}.png")))
            .unwrap();
    }
}

/// L1 distance between two `[phase][slice]` density profiles of `a`'s slices, mean over the
/// phase bins (NaN bins left out).
fn density_l1(a: &formats::Profiles, ra: &[f64], rb: &[f64]) -> f64 {
    let phases = a.arrays["bottom/density"].0[0];
    let dx = a.arrays["edges_mm"].1[1] - a.arrays["edges_mm"].1[0];
    ra.iter().zip(rb).map(|(x, y)| (x - y).abs()).filter(|v| v.is_finite()).sum::<f64>() * dx / phases as f64
}

fn vipgran(dir: &Path, args: &[&str]) -> String {
    let o = e2e::output(Command::new(BIN).args(args).arg("-q").current_dir(dir));
    let err = e2e::stderr(&o);
    assert!(o.status.success(), "vipgran {args:?}: {err}");
    err
}

#[test]
fn the_camera_found_in_the_footage_is_the_true_one() {
    for (mode, phase) in [("mirror", 0.0), ("mirror", 137.0), ("parallel", 250.0)] {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let cfg = config(mode, phase);
        render_footage(&cfg, &d.join("footage"));
        let truth = CameraFile::from_config(&cfg, &[View::Bottom]);
        truth.save(&d.join("true.toml")).unwrap();
        vipgran(d, &["camera", "footage", "--fps", "900", "--gap-mm", "40", "-o", "found.toml"]);
        let found = CameraFile::load(&d.join("found.toml")).unwrap();
        assert!(d.join("found-fit.png").exists());
        let want = if mode == "mirror" { PistonMode::Mirror } else { PistonMode::Parallel };
        assert_eq!(found.mode, want, "{mode} {phase}");
        let found_phase = found.phase_deg.expect("camera writes the phase");
        let dphi = (found_phase - phase + 180.0).rem_euclid(360.0) - 180.0;
        assert!(dphi.abs() < 2.0, "{mode} {phase}: phase {found_phase}");
        assert!(
            (found.frequency_hz.unwrap() / 15.0 - 1.0).abs() < 0.002,
            "{mode} {phase}: {:?} Hz",
            found.frequency_hz
        );
        assert!((found.amplitude_mm / 4.0 - 1.0).abs() < 0.03, "{mode} {phase}: {} mm", found.amplitude_mm);
        let (f, t) = (found.bottom.as_ref().unwrap(), truth.bottom.as_ref().unwrap());
        for i in 0..2 {
            assert!(
                (f.center_px[i] - t.center_px[i]).abs() < 1.0,
                "{mode} {phase}: centre {:?} vs {:?}",
                f.center_px,
                t.center_px
            );
        }
        assert!((f.px_per_mm / 8.0 - 1.0).abs() < 0.003, "{mode} {phase}: {} px/mm", f.px_per_mm);

        // The density profiles with the camera found equal those with the true camera.
        vipgran(d, &["density", "footage", "--camera", "true.toml", "-o", "true.h5"]);
        vipgran(d, &["density", "footage", "--camera", "found.toml", "-o", "found.h5"]);
        let (a, b) = (read_profiles(&d.join("true.h5")).unwrap(), read_profiles(&d.join("found.h5")).unwrap());
        let ra = &a.arrays["bottom/density"].1;
        let l1 = density_l1(&a, ra, &b.arrays["bottom/density"].1);
        eprintln!(
            "{mode} {phase}°: phase error {dphi:.3}°, frequency {:.5} Hz, amplitude {:.4} mm, centre {:?}, density L1 {l1:.5}",
            found.frequency_hz.unwrap(), found.amplitude_mm, f.center_px
        );
        assert!(l1 < 0.005, "{mode} {phase}: density L1 between the cameras {l1}");

        // The same footage as one TIFF stack without a camera gives the same camera.
        if phase == 137.0 {
            let file = std::fs::File::create(d.join("stack.tif")).unwrap();
            let mut enc = tiff::encoder::TiffEncoder::new(file).unwrap();
            for k in 0..120 {
                let f = formats::read_gray(&d.join(format!("footage/bottom/frame-{k:04}.png"))).unwrap();
                enc.write_image::<tiff::encoder::colortype::Gray8>(f.width as u32, f.height as u32, &f.to_u8(None))
                    .unwrap();
            }
            drop(enc);
            vipgran(d, &["camera", "stack.tif", "--fps", "900", "--gap-mm", "40", "-o", "stack.toml"]);
            assert_eq!(CameraFile::load(&d.join("stack.toml")).unwrap(), found, "camera from the TIFF stack");
        }

        // A camera.toml without phase_deg: density finds the phase from the pistons itself.
        let text = std::fs::read_to_string(d.join("true.toml")).unwrap();
        std::fs::write(
            d.join("nophase.toml"),
            text.lines().filter(|l| !l.starts_with("phase_deg")).collect::<Vec<_>>().join("\n"),
        )
        .unwrap();
        let said = vipgran(d, &["density", "footage", "--camera", "nophase.toml", "-o", "nophase.h5"]);
        assert!(said.contains("the camera gives no phase_deg; the pistons in the bottom view give"), "{said}");
        let rc = &read_profiles(&d.join("nophase.h5")).unwrap().arrays["bottom/density"].1;
        let l1 = density_l1(&a, ra, rc);
        assert!(l1 < 0.005, "{mode} {phase}: density L1 without the phase {l1}");

        // Without the frequency too: both found, the same profiles.
        let nofreq: Vec<&str> =
            text.lines().filter(|l| !l.starts_with("phase_deg") && !l.starts_with("frequency_hz")).collect();
        std::fs::write(d.join("nofreq.toml"), nofreq.join("\n")).unwrap();
        let said = vipgran(d, &["density", "footage", "--camera", "nofreq.toml", "-o", "nofreq.h5"]);
        assert!(
            said.contains("gives no phase_deg nor frequency_hz")
                && said.contains("frequency_hz = 15 (60 frames per period)"),
            "{said}"
        );
        let rf = &read_profiles(&d.join("nofreq.h5")).unwrap().arrays["bottom/density"].1;
        assert!(
            rf.iter().zip(rc).all(|(a, b)| a.to_bits() == b.to_bits()),
            "{mode} {phase}: the found frequency is the true one"
        );
    }
}

/// Real footage's frame rate is rarely a whole multiple of the drive: 16.5 Hz at 900 fps is
/// 54.55 frames per period. `camera` must find 16.5 Hz (not the 900/55 = 16.36 Hz of the
/// nearest whole number), and `density` must bin every frame by its phase into 55 bins, with
/// the same profiles as from the true camera (that a frame goes to the bin of its phase is
/// density's `frames_of_footage_go_to_the_bin_of_their_phase`).
#[test]
fn footage_without_whole_frames_per_period_is_binned_by_phase() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cfg = config("mirror", 40.0);
    let mut geometry = Geometry::from_config(&cfg);
    geometry.frequency_hz = 16.5;
    render_footage_of(&cfg, &geometry, 480, &d.join("footage"));
    let mut truth = CameraFile::from_config(&cfg, &[View::Bottom]);
    truth.frequency_hz = Some(16.5);
    truth.save(&d.join("true.toml")).unwrap();
    let said = vipgran(d, &["camera", "footage", "--fps", "900", "--gap-mm", "40", "-o", "found.toml"]);
    let found = CameraFile::load(&d.join("found.toml")).unwrap();
    let hz = found.frequency_hz.unwrap();
    assert!((hz / 16.5 - 1.0).abs() < 0.002, "{hz} Hz; {said}");
    let dphi = (found.phase_deg.unwrap() - 40.0 + 180.0).rem_euclid(360.0) - 180.0;
    assert!(dphi.abs() < 2.0, "phase {:?}", found.phase_deg);

    vipgran(d, &["density", "footage", "--camera", "true.toml", "-o", "true.h5"]);
    vipgran(d, &["density", "footage", "--camera", "found.toml", "-o", "found.h5"]);
    let (a, b) = (read_profiles(&d.join("true.h5")).unwrap(), read_profiles(&d.join("found.h5")).unwrap());
    let (shape, ra) = &a.arrays["bottom/density"];
    assert_eq!(shape[0], 55, "phase bins");
    assert_eq!(a.frames_per_period().unwrap(), 55);
    assert!(matches!(a.attrs["cycles_per_frame"], formats::Attr::Number(n) if (n - 16.5 / 900.0).abs() < 1e-15));
    // 480 frames over 55 bins of equal phase: 8 or 9 in each.
    assert!(
        matches!(a.attrs["frames_per_bin_min"], formats::Attr::Number(n) if n >= 8.0),
        "{:?}",
        a.attrs["frames_per_bin_min"]
    );
    let l1 = density_l1(&a, ra, &b.arrays["bottom/density"].1);
    assert!(l1 < 0.005, "density L1 between the cameras {l1}");
}
