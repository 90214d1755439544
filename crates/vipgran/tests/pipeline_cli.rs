//! `vipgran run`, `render`, `density`, `track` as a user runs them: outputs, stage reuse,
//! resume after kill -9, and errors that name the bad file.

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_vipgran");

const SMALL: &str = "seed = 4\n[particles]\ncount = 60\n[run]\nwarmup_periods = 1\nframes = 121\nflush_interval_s = 0.05\n[velocity]\nwindow_px = 40\ncompare_modes = true\n";

fn vipgran(dir: &Path, args: &[&str]) -> Output {
    e2e::output(Command::new(BIN).args(args).arg("-q").current_dir(dir))
}

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

#[test]
fn run_writes_everything_reuses_stages_and_resumes_after_kill() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("c.toml"), SMALL).unwrap();
    // kill -9 during the simulation, then run again: it resumes and completes
    let mut child =
        e2e::start(Command::new(BIN).args(["run", "c.toml", "-o", "out", "-q"]).current_dir(d).stderr(Stdio::null()));
    let t = Instant::now();
    while std::fs::metadata(d.join("out/trajectory.h5")).map_or(0, |m| m.len()) < 200_000
        && t.elapsed() < Duration::from_secs(60)
    {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    {
        let _no_command_starts = e2e::no_command_starts();
        let killed = formats::TrajectoryReader::open(&d.join("out/trajectory.h5")).expect("readable after kill -9");
        assert!(!killed.is_complete() && !killed.is_empty() && killed.len() < 121, "killed at {} frames", killed.len());
    }
    let o = vipgran(d, &["run", "c.toml", "-o", "out"]);
    ok(&o);
    assert!(!stderr(&o).contains("simulating again"), "resumed rather than restarted: {}", stderr(&o));
    for f in [
        "trajectory.h5",
        "profiles.h5",
        "metrics.json",
        "report.html",
        "figures/density_profile.png",
        "figures/et_space_time.png",
        "figures/displacements.png",
        "figures/rods.png",
        "figures/et_methods.png",
    ] {
        assert!(d.join("out").join(f).metadata().unwrap().len() > 0, "{f}");
    }
    // both methods, against truth: the rods' in-plane rotation and the rods measured per slice
    let p = formats::read_profiles(&d.join("out/profiles.h5")).unwrap();
    for name in
        ["sparse/bottom/v2_x", "rods/bottom/v2_x", "rods/front/omega2", "rods/bottom/coverage", "truth/omega2_bottom"]
    {
        assert!(p.arrays.contains_key(name), "profiles.h5 has no /{name}");
    }
    let coverage = &p.arrays["rods/bottom/coverage"].1;
    assert!(coverage.iter().any(|c| c.is_finite() && *c > 0.05 && *c <= 1.5), "coverage {coverage:?}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/metrics.json")).unwrap()).unwrap();
    let rods = &m["accuracy"]["velocity"]["rods"];
    let omega = rods["omega2_bottom_ratio"].as_f64().expect("omega2 ratio");
    assert!((0.5..1.5).contains(&omega), "in-plane ω² against truth: {omega}");
    assert!(m["kinetic_energy_per_rod"]["truth_rotational_j"].as_f64().unwrap() > 0.0);
    let m1 = std::fs::read_to_string(d.join("out/metrics.json")).unwrap();
    // unchanged inputs: both stages reused
    ok(&vipgran(d, &["run", "c.toml", "-o", "out"]));
    let m2 = std::fs::read_to_string(d.join("out/metrics.json")).unwrap();
    assert!(m2.matches("\"reused\": true").count() == 2, "{m2}");
    assert!(m1.matches("\"reused\": true").count() < 2);
    // an analysis change re-analyses without re-simulating
    ok(&vipgran(d, &["run", "c.toml", "-o", "out", "--set", "density.slice_px=20"]));
    let m3 = std::fs::read_to_string(d.join("out/metrics.json")).unwrap();
    assert!(m3.contains("\"stage\": \"simulate\"") && m3.matches("\"reused\": true").count() == 1, "{m3}");
}

/// The rods mode alone (no features tracked) ends with its profiles, rods figure and report.
#[test]
fn a_run_in_the_rods_mode_alone_writes_its_report() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cfg = SMALL.replace("frames = 121", "frames = 61").replace("compare_modes = true", "mode = \"rods\"");
    std::fs::write(d.join("c.toml"), cfg).unwrap();
    ok(&vipgran(d, &["run", "c.toml", "-o", "out"]));
    for f in ["profiles.h5", "metrics.json", "report.html", "figures/rods.png"] {
        assert!(d.join("out").join(f).metadata().unwrap().len() > 0, "{f}");
    }
    assert!(!d.join("out/figures/displacements.png").exists(), "no features, no feature figure");
    let p = formats::read_profiles(&d.join("out/profiles.h5")).unwrap();
    assert!(p.arrays.contains_key("bottom/omega2") && !p.arrays.contains_key("sparse/bottom/v2_x"));
}

/// A new run simulates and analyses at once (frames through a queue); a run on a finished
/// trajectory analyses it from the file: both give the same profiles, bit for bit.
#[test]
fn a_run_alongside_its_simulation_equals_one_after_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("c.toml"), SMALL.replace("frames = 121", "frames = 61")).unwrap();
    ok(&vipgran(d, &["run", "c.toml", "-o", "live"]));
    std::fs::create_dir(d.join("after")).unwrap();
    std::fs::copy(d.join("live/trajectory.h5"), d.join("after/trajectory.h5")).unwrap();
    ok(&vipgran(d, &["run", "c.toml", "-o", "after"]));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("after/metrics.json")).unwrap()).unwrap();
    assert_eq!(m["stages"][0]["reused"], true, "the copied trajectory is reused: {}", m["stages"]);
    let live = formats::read_profiles(&d.join("live/profiles.h5")).unwrap();
    let after = formats::read_profiles(&d.join("after/profiles.h5")).unwrap();
    assert!(live.arrays.len() > 40, "{} arrays", live.arrays.len());
    assert_eq!(live.arrays.keys().collect::<Vec<_>>(), after.arrays.keys().collect::<Vec<_>>());
    for (name, (shape, values)) in &live.arrays {
        let (s2, v2) = &after.arrays[name];
        assert_eq!(shape, s2, "{name}");
        let same = values.iter().zip(v2).all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "/{name} differs between the two runs");
    }
}

#[test]
fn corrupt_or_wrong_inputs_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("bad.h5"), b"\x89HDF\r\n\x1a\n truncated garbage").unwrap();
    let o = vipgran(d, &["render", "bad.h5", "-o", "frames.h5"]);
    assert!(!o.status.success() && stderr(&o).contains("bad.h5"), "{}", stderr(&o));
    assert!(!d.join("frames.h5").exists());
    let o = vipgran(d, &["density", "missing-folder", "-o", "density.h5"]);
    assert!(!o.status.success() && stderr(&o).contains("missing-folder"), "{}", stderr(&o));
}

#[test]
fn image_folder_footage_gives_profiles_and_figures_and_bad_frames_are_named_or_skipped() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("c.toml"), SMALL.replace("frames = 121", "frames = 20")).unwrap();
    ok(&vipgran(d, &["simulate", "c.toml", "-o", "t.h5"]));
    ok(&vipgran(d, &["render", "t.h5", "-o", "frames.h5", "--views", "bottom", "--png", "footage"]));
    // The PNG folder is footage as it stands: footage/bottom/frame-*.png and footage/camera.toml.
    assert!(d.join("footage/camera.toml").exists() && d.join("footage/bottom/frame-000000.png").exists());
    ok(&vipgran(d, &["density", "footage", "-o", "res/density.h5"]));
    ok(&vipgran(d, &["track", "footage", "-o", "res/velocity.h5"]));
    ok(&vipgran(
        d,
        &["track", "frames.h5", "--truth", "t.h5", "--set", "velocity.mode=rods", "-o", "rods/velocity.h5"],
    ));
    let rods = formats::read_profiles(&d.join("rods/velocity.h5")).unwrap();
    assert_eq!(rods.attrs.get("velocity_mode"), Some(&formats::Attr::Text("rods".into())));
    assert!(rods.arrays.contains_key("bottom/omega2") && rods.arrays.contains_key("truth/omega2_bottom"));
    for f in [
        "res/density.h5",
        "res/density.csv",
        "res/figures/density_profile.png",
        "res/velocity.h5",
        "res/figures/et_profiles.png",
    ] {
        assert!(d.join(f).exists(), "{f}");
    }
    // a 16-bit camera writes 16-bit PNGs; the folder reads them as grey
    ok(&vipgran(
        d,
        &[
            "render",
            "t.h5",
            "-o",
            "f16/frames.h5",
            "--views",
            "bottom",
            "--png",
            "png16",
            "--frames",
            "0:2",
            "--set",
            "camera.bottom.bit_depth=16",
        ],
    ));
    let img = image::open(d.join("png16/bottom/frame-000001.png")).unwrap();
    assert_eq!(img.color(), image::ColorType::L16);
    let eight = image::open(d.join("footage/bottom/frame-000001.png")).unwrap().to_luma8();
    let sixteen = img.to_luma16();
    let max_diff = eight
        .pixels()
        .zip(sixteen.pixels())
        .map(|(a, b)| (a[0] as i32 - (b[0] as i32 + 128) / 257).abs())
        .max()
        .unwrap();
    assert!(max_diff <= 2, "16-bit frame differs from the 8-bit one by {max_diff} levels");
    std::fs::write(d.join("footage/bottom/frame-000003.png"), b"not a png").unwrap();
    let o = vipgran(d, &["density", "footage", "-o", "res/d2.h5"]);
    assert!(!o.status.success() && stderr(&o).contains("frame-000003.png"), "{}", stderr(&o));
    let o = vipgran(d, &["density", "footage", "-o", "res/d2.h5", "--skip-bad"]);
    ok(&o);
    assert!(stderr(&o).contains("skipped 1 unreadable frames"), "{}", stderr(&o));
}

/// 16-bit footage is analysed at 16 bit: frames whose grey levels sit in the low byte give the
/// density of the same frames at 8 bit (dropping the low byte would leave black frames), a
/// 16-bit camera's frames.h5 is uint16, and its density and velocity match the 8-bit render's.
#[test]
fn sixteen_bit_footage_is_analysed_at_sixteen_bit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("c.toml"), SMALL.replace("frames = 121", "frames = 61")).unwrap();
    ok(&vipgran(d, &["simulate", "c.toml", "-o", "t.h5"]));
    ok(&vipgran(d, &["render", "t.h5", "-o", "f8/frames.h5", "--views", "bottom", "--png", "png8"]));
    std::fs::create_dir_all(d.join("low/bottom")).unwrap();
    std::fs::copy(d.join("png8/camera.toml"), d.join("low/camera.toml")).unwrap();
    for e in std::fs::read_dir(d.join("png8/bottom")).unwrap() {
        let p = e.unwrap().path();
        let g = image::open(&p).unwrap().to_luma8();
        let low: image::ImageBuffer<image::Luma<u16>, Vec<u16>> =
            image::ImageBuffer::from_fn(g.width(), g.height(), |x, y| image::Luma([g.get_pixel(x, y)[0] as u16]));
        low.save(d.join("low/bottom").join(p.file_name().unwrap())).unwrap();
    }
    ok(&vipgran(d, &["density", "png8", "-o", "r8/density.h5"]));
    ok(&vipgran(d, &["density", "low", "-o", "rlow/density.h5"]));
    let a = formats::read_profiles(&d.join("r8/density.h5")).unwrap();
    let b = formats::read_profiles(&d.join("rlow/density.h5")).unwrap();
    let (da, db) = (&a.arrays["bottom/density"].1, &b.arrays["bottom/density"].1);
    assert!(da.iter().any(|v| *v > 0.01), "the 8-bit density is not empty");
    assert!(da.iter().zip(db).all(|(x, y)| x.to_bits() == y.to_bits()), "low-byte 16-bit density differs");

    ok(&vipgran(
        d,
        &["render", "t.h5", "-o", "f16/frames.h5", "--views", "bottom", "--set", "camera.bottom.bit_depth=16"],
    ));
    let f = hdf5::File::open(d.join("f16/frames.h5")).unwrap();
    assert_eq!(f.dataset("bottom").unwrap().dtype().unwrap().size(), 2, "uint16 frames");
    drop(f);
    for (frames, out) in [("f8/frames.h5", "r8"), ("f16/frames.h5", "r16")] {
        ok(&vipgran(d, &["density", frames, "-o", &format!("{out}/d.h5")]));
        ok(&vipgran(d, &["track", frames, "--truth", "t.h5", "-o", &format!("{out}/v.h5")]));
    }
    let l1 = |name: &str| {
        let (a, b) =
            (formats::read_profiles(&d.join("r8/d.h5")).unwrap(), formats::read_profiles(&d.join("r16/d.h5")).unwrap());
        let (x, y) = (&a.arrays[name].1, &b.arrays[name].1);
        x.iter().zip(y).filter(|(p, q)| p.is_finite() && q.is_finite()).map(|(p, q)| (p - q).abs()).sum::<f64>()
            / x.iter().filter(|p| p.is_finite()).map(|p| p.abs()).sum::<f64>()
    };
    let dl1 = l1("bottom/density");
    assert!(dl1 < 0.005, "16-bit density differs from 8-bit by relative L1 {dl1}");
    let et = |out: &str| -> f64 {
        let v = formats::read_profiles(&d.join(out).join("v.h5")).unwrap();
        let e = &v.arrays["et"].1;
        e.iter().filter(|x| x.is_finite()).sum::<f64>()
    };
    let (e8, e16) = (et("r8"), et("r16"));
    eprintln!("16-bit vs 8-bit: density relative L1 {dl1:.5}, E_T ratio {:.4}", e16 / e8);
    assert!((e16 / e8 - 1.0).abs() < 0.05, "E_T summed over bins: 16-bit {e16} vs 8-bit {e8}");

    // `run` with 16-bit cameras analyses its renders at 16 bit too: the frames it keeps are
    // uint16, and its density is, bit for bit, `density` of those frames.
    ok(&vipgran(
        d,
        &[
            "run",
            "c.toml",
            "-o",
            "run16",
            "--keep-frames",
            "--set",
            "camera.bottom.bit_depth=16",
            "--set",
            "camera.front.bit_depth=16",
        ],
    ));
    let f = hdf5::File::open(d.join("run16/frames.h5")).unwrap();
    assert_eq!(f.dataset("front").unwrap().dtype().unwrap().size(), 2, "uint16 frames kept by run");
    drop(f);
    ok(&vipgran(d, &["density", "run16/frames.h5", "--config", "c.toml", "-o", "r16run/d.h5"]));
    let (a, b) = (
        formats::read_profiles(&d.join("run16/profiles.h5")).unwrap(),
        formats::read_profiles(&d.join("r16run/d.h5")).unwrap(),
    );
    for name in ["bottom/density", "front/density"] {
        let (x, y) = (&a.arrays[name].1, &b.arrays[name].1);
        assert!(x.iter().any(|v| *v > 0.01), "{name} of the 16-bit run is not empty");
        assert!(x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits()), "{name}: run and density differ");
    }
}

/// A reused profiles.h5 that lacks its attributes (another version's, or a damaged one) is an
/// error naming the file and the attribute, not a division by zero in the figures.
#[test]
fn a_reused_profiles_file_without_its_attributes_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("c.toml"), SMALL.replace("frames = 121", "frames = 31")).unwrap();
    ok(&vipgran(d, &["run", "c.toml", "-o", "out"]));
    {
        let _no_command_starts = e2e::no_command_starts();
        let f = hdf5::File::open_rw(d.join("out/profiles.h5")).unwrap();
        f.delete_attr("frames_per_period").unwrap();
    }
    let o = vipgran(d, &["run", "c.toml", "-o", "out"]);
    let err = stderr(&o);
    assert!(!o.status.success(), "a profiles.h5 without frames_per_period was accepted");
    assert!(
        err.contains("profiles.h5") && err.contains("frames_per_period") && err.contains("delete the file"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}
