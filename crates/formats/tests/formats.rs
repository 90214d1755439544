use config::{Config, Snapshot};
use formats::*;
use std::path::Path;

fn snap(k: usize, n: usize) -> Snapshot {
    let f = k as f64;
    Snapshot {
        time: 0.1 + f / 900.0,
        piston_x: [-0.02 - f * 1e-6, 0.02 + f * 1e-6],
        position: (0..n).map(|i| [i as f64 * 1e-3, f * 1e-4, -1e-3]).collect(),
        axis: (0..n).map(|_| [0.0, 0.6, 0.8]).collect(),
        velocity: (0..n).map(|i| [f, i as f64, 1.0 / 3.0]).collect(),
        angular_velocity: (0..n).map(|i| [0.0, 0.0, i as f64 * f]).collect(),
    }
}

fn info(n: usize) -> TrajectoryInfo {
    TrajectoryInfo {
        config_toml: Config::embedded_default().to_toml(),
        dt_s: 1e-6,
        fps: 900.0,
        frequency_hz: 15.0,
        n_particles: n,
    }
}

#[test]
fn trajectory_round_trips_every_frame_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.h5");
    let mut w = TrajectoryWriter::create(&path, &info(5)).unwrap();
    for k in 0..4 {
        w.append(&snap(k, 5)).unwrap();
    }
    w.finish().unwrap();
    let r = TrajectoryReader::open(&path).unwrap();
    assert_eq!(r.len(), 4);
    assert!(r.is_complete());
    assert_eq!(r.info(), &info(5));
    for k in 0..4 {
        assert_eq!(r.snapshot(k).unwrap(), snap(k, 5));
    }
    assert_eq!(r.config().unwrap(), Config::embedded_default());
    assert!(r.snapshot(4).unwrap_err().to_string().contains("frame 4 out of range"));
}

#[test]
fn resume_drops_frames_after_the_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.h5");
    let mut w = TrajectoryWriter::create(&path, &info(3)).unwrap();
    for k in 0..3 {
        w.append(&snap(k, 3)).unwrap();
    }
    let cp = Checkpoint { time: 0.5, steps: 1234, frames_done: 3, state: vec![1.0, 2.0, 1.0 / 3.0] };
    w.checkpoint(&cp).unwrap();
    w.append(&snap(3, 3)).unwrap();
    assert_eq!(w.frames(), 4);
    drop(w); // killed before the next checkpoint: frame 3 never reached the file
    let r = TrajectoryReader::open(&path).unwrap();
    assert!(!r.is_complete());
    assert_eq!(r.len(), 3);
    drop(r);
    let (mut w, i, got) = TrajectoryWriter::resume(&path).unwrap();
    assert_eq!(got, cp);
    assert_eq!(i, info(3));
    assert_eq!(w.frames(), 3);
    w.append(&snap(3, 3)).unwrap();
    w.finish().unwrap();
    let r = TrajectoryReader::open(&path).unwrap();
    assert_eq!(r.len(), 4);
    assert_eq!(r.snapshot(3).unwrap(), snap(3, 3));
}

/// A process started while a reader has the file open (a sweep's next run, a script's next
/// command) must not inherit the file and its lock: the run that resumes the file after the
/// reader closed it would be refused as if another run were still writing it.
#[test]
fn a_child_started_while_a_trajectory_is_open_does_not_keep_its_lock() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.h5");
    let mut w = TrajectoryWriter::create(&path, &info(3)).unwrap();
    w.append(&snap(0, 3)).unwrap();
    w.checkpoint(&Checkpoint { time: 0.1, steps: 10, frames_done: 1, state: vec![] }).unwrap();
    drop(w);
    let r = TrajectoryReader::open(&path).unwrap();
    let mut child = std::process::Command::new("sleep").arg("30").spawn().unwrap();
    drop(r);
    let resumed = TrajectoryWriter::resume(&path).map(|(w, _, cp)| (w.frames(), cp.frames_done));
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(resumed.unwrap(), (1, 1));
}

/// A kill while a checkpoint is written (here: its record torn, as a partly written dataset
/// leaves it) must leave the previous checkpoint to resume from, never a mix of the two.
#[test]
fn a_torn_checkpoint_falls_back_to_the_one_before() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.h5");
    let mut w = TrajectoryWriter::create(&path, &info(2)).unwrap();
    let cps: Vec<Checkpoint> = (1..=3)
        .map(|k| Checkpoint { time: 0.1 * k as f64, steps: 100 * k, frames_done: 2 * k, state: vec![k as f64; 24] })
        .collect();
    for (k, cp) in cps.iter().enumerate() {
        w.append(&snap(2 * k, 2)).unwrap();
        w.append(&snap(2 * k + 1, 2)).unwrap();
        w.checkpoint(cp).unwrap();
    }
    drop(w);
    assert_eq!(TrajectoryReader::open(&path).unwrap().checkpoint().unwrap(), cps[2]);
    // Checkpoints alternate between two slots: the third is in the first slot. Tear it.
    {
        let f = hdf5::File::open_rw(&path).unwrap();
        let ds = f.dataset("checkpoint/state_a").unwrap();
        let mut record: Vec<f64> = ds.read_raw().unwrap();
        record[10] = 99.0;
        ds.write_raw(&record).unwrap();
    }
    let (mut w, _, got) = TrajectoryWriter::resume(&path).unwrap();
    assert_eq!(got, cps[1], "the torn third checkpoint must not be used");
    assert_eq!(w.frames(), 4);
    // The next checkpoint goes to the torn slot, not over the one resumed from.
    w.append(&snap(4, 2)).unwrap();
    let fourth = Checkpoint { time: 0.45, steps: 450, frames_done: 5, state: vec![4.0; 24] };
    w.checkpoint(&fourth).unwrap();
    drop(w);
    assert_eq!(TrajectoryReader::open(&path).unwrap().checkpoint().unwrap(), fourth);
}

#[test]
fn a_new_trajectory_replaces_a_file_only_at_its_first_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.h5");
    std::fs::write(&path, "an earlier run").unwrap();
    let mut w = TrajectoryWriter::create(&path, &info(3)).unwrap();
    w.append(&snap(0, 3)).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "an earlier run", "killed in the warm-up: nothing lost");
    w.checkpoint(&Checkpoint { time: 0.1, steps: 10, frames_done: 1, state: vec![0.0] }).unwrap();
    assert!(!partial_path(&path).exists());
    drop(w);
    assert_eq!(TrajectoryReader::open(&path).unwrap().len(), 1);
}

#[test]
fn wrong_particle_count_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut w = TrajectoryWriter::create(&dir.path().join("t.h5"), &info(3)).unwrap();
    let e = w.append(&snap(0, 4)).unwrap_err();
    assert!(e.to_string().contains("frame 0 has 4 particles"), "{e}");
}

#[test]
fn non_trajectory_file_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("junk.h5");
    std::fs::write(&path, b"not hdf5 at all").unwrap();
    let e = TrajectoryReader::open(&path).err().unwrap();
    assert!(e.to_string().contains("junk.h5"), "{e}");
}

fn camera() -> CameraFile {
    let mut c = Config::default();
    c.camera.bottom.width_px = 16;
    c.camera.bottom.height_px = 10;
    c.camera.front.width_px = 12;
    c.camera.front.height_px = 8;
    CameraFile::from_config(&c, &View::ALL)
}

#[test]
fn frames_h5_round_trips_with_camera() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frames.h5");
    let cam = camera();
    let mut w = FramesWriter::create(&path, &cam).unwrap();
    let from = RenderedFrom { simulation_toml: "seed = 3\n".into(), first_frame: 7 };
    w.rendered_from(&from).unwrap();
    for k in 0..3 {
        w.write(View::Bottom, k, &[k as u8; 160]).unwrap();
        w.write(View::Front, k, &[(10 + k) as u8; 96]).unwrap();
        w.write_time(k, k as f64, [-0.02, 0.02]).unwrap();
    }
    assert!(!path.exists(), "frames.h5 appears only when complete");
    assert!(w.write(View::Bottom, 3, &[0; 10]).unwrap_err().to_string().contains("10 pixels"));
    w.finish().unwrap();
    let r = open_frames(&path, None).unwrap();
    assert_eq!(r.len(), 3);
    assert_eq!(r.camera(), &cam);
    assert_eq!(r.views(), View::ALL.to_vec());
    assert_eq!(r.rendered_from(), Some(&from));
    let f = r.read(View::Front, 2).unwrap();
    assert_eq!((f.width, f.height), (12, 8));
    assert_eq!(f.pixels, Pixels::U8(vec![12; 96]));
}

/// An 8-bit frame's grey values (a test failure for a 16-bit one).
fn bytes(f: GrayFrame) -> Vec<u8> {
    match f.pixels {
        Pixels::U8(d) => d,
        Pixels::U16(_) => panic!("a 16-bit frame where 8 bit was written"),
    }
}

#[test]
fn frames_h5_keeps_16_bit_frames_and_refuses_a_mixed_depth() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frames16.h5");
    let mut cam = camera();
    cam.front = None;
    let mut w = FramesWriter::create_with_depth(&path, &cam, 16).unwrap();
    let frame: Vec<u16> = (0..160).map(|i| (i * 409) as u16).collect();
    w.write_u16(View::Bottom, 0, &frame).unwrap();
    let e = w.write(View::Bottom, 1, &[0u8; 160]).unwrap_err().to_string();
    assert!(e.contains("8 bit") && e.contains("16-bit"), "{e}");
    w.write_time(0, 0.0, [-0.02, 0.02]).unwrap();
    w.finish().unwrap();
    let r = open_frames(&path, None).unwrap();
    let f = r.read(View::Bottom, 0).unwrap();
    assert_eq!((f.bit_depth(), f.pixels), (16, Pixels::U16(frame)));
    assert!(FramesWriter::create_with_depth(&dir.path().join("x.h5"), &cam, 12).is_err());
}

#[test]
fn the_stretch_maps_the_recordings_percentiles_onto_0_to_255() {
    // 10,000 pixels from 1,000 to 10,999: the 0.1% and 99.9% points are 1,009 and 10,989
    let px: Vec<u16> = (0..10_000).map(|i| 1_000 + i as u16).collect();
    let s = Stretch::of_frames(&[&px]);
    assert_eq!((s.lo, s.hi), (1_009, 10_989));
    let out = s.apply(&[0, 1_009, 5_999, 10_989, 65_535]);
    assert_eq!(out, vec![0, 0, 128, 255, 255]);
    // a flat frame does not divide by zero
    let flat = Stretch::of_frames(&[&[7u16; 50]]);
    assert!(flat.hi > flat.lo);
    // 16-bit frames whose values sit in the low byte keep their contrast (not black)
    let low: Vec<u16> = (0..256).collect();
    let f = GrayFrame::gray16(16, 16, low);
    let eight = f.to_u8(None);
    assert!(eight[0] == 0 && eight[255] == 255 && eight[128].abs_diff(128) <= 2, "{:?}", &eight[120..136]);
}

#[test]
fn camera_toml_round_trips_and_errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("camera.toml");
    camera().save(&p).unwrap();
    assert_eq!(CameraFile::load(&p).unwrap(), camera());
    std::fs::write(&p, "fps = 900.0\nfrequency_hz = 15.0\ngap_mm = 40.0\namplitude_mm = 4.0\nzoom = 2\n").unwrap();
    let e = CameraFile::load(&p).unwrap_err().to_string();
    assert!(e.contains("camera.toml:5") && e.contains("zoom"), "{e}");
    std::fs::write(&p, "fps = 900.0\nfrequency_hz = 15.0\ngap_mm = 40.0\namplitude_mm = 4.0\n").unwrap();
    assert!(CameraFile::load(&p).unwrap_err().to_string().contains("no view"));
}

fn write_png(path: &Path, w: u32, h: u32, v: u8) {
    image::GrayImage::from_pixel(w, h, image::Luma([v])).save(path).unwrap();
}

#[test]
fn image_folder_reads_sorted_frames_and_names_bad_ones() {
    let dir = tempfile::tempdir().unwrap();
    let mut cam = camera();
    cam.front = None;
    cam.save(&dir.path().join("camera.toml")).unwrap();
    write_png(&dir.path().join("f002.png"), 16, 10, 2);
    write_png(&dir.path().join("f001.png"), 16, 10, 1);
    image::RgbImage::from_pixel(16, 10, image::Rgb([30, 30, 30])).save(dir.path().join("f003.bmp")).unwrap();
    write_png(&dir.path().join("f004.png"), 15, 10, 4);
    std::fs::write(dir.path().join("f005.png"), b"\x89PNG broken").unwrap();
    let src = open_frames(dir.path(), None).unwrap();
    assert_eq!(src.len(), 5);
    assert_eq!(bytes(src.read(View::Bottom, 0).unwrap())[0], 1);
    assert_eq!(bytes(src.read(View::Bottom, 2).unwrap())[0], 30);
    let e = src.read(View::Bottom, 3).unwrap_err().to_string();
    assert!(e.contains("f004.png") && e.contains("15x10"), "{e}");
    let e = src.read(View::Bottom, 4).unwrap_err().to_string();
    assert!(e.contains("f005.png"), "{e}");
    let empty = tempfile::tempdir().unwrap();
    let e = open_frames(empty.path(), None).err().unwrap().to_string();
    assert!(e.contains("camera.toml"), "{e}");
}

#[test]
fn profiles_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("profiles.h5");
    let mut w = ProfilesWriter::create(&p, "vipgran.profiles").unwrap();
    w.vector("x_mm", &[1.0, 2.0]).unwrap();
    w.matrix("bottom/density", &[vec![0.1, 0.2], vec![0.3, 0.4], vec![0.5, 0.6]]).unwrap();
    w.attr("slice_px", Attr::Number(34.0)).unwrap();
    w.attr("threshold", Attr::Text("otsu".into())).unwrap();
    assert!(w.matrix("bad", &[vec![1.0], vec![1.0, 2.0]]).is_err());
    for empty in ["", "/", "//"] {
        let e = w.vector(empty, &[1.0]).unwrap_err().to_string();
        assert!(e.contains("names no dataset"), "{empty:?}: {e}");
    }
    w.finish().unwrap();
    let r = read_profiles(&p).unwrap();
    assert_eq!(r.arrays["x_mm"], (vec![2], vec![1.0, 2.0]));
    assert_eq!(r.arrays["bottom/density"].0, vec![3, 2]);
    assert_eq!(r.arrays["bottom/density"].1[5], 0.6);
    assert_eq!(r.attrs["slice_px"], Attr::Number(34.0));
    assert_eq!(r.attrs["threshold"], Attr::Text("otsu".into()));
}

#[test]
fn profiles_typed_reader_names_file_and_dataset() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("velocity.h5");
    let mut w = ProfilesWriter::create(&p, "vipgran.velocity").unwrap();
    w.slices(&[0.0, 1.0, 3.0]).unwrap();
    w.matrix("et", &[vec![1.0, 2.0], vec![3.0, 4.0]]).unwrap();
    w.attr("frames_per_period", Attr::Number(2.0)).unwrap();
    w.attr("source", Attr::Text("frames.h5".into())).unwrap();
    w.finish().unwrap();
    let r = read_profiles(&p).unwrap();
    assert_eq!(r.x_mm().unwrap(), vec![0.5, 2.0]);
    assert_eq!(r.edges_mm().unwrap(), vec![0.0, 1.0, 3.0]);
    assert_eq!(r.matrix("et").unwrap(), vec![vec![1.0, 2.0], vec![3.0, 4.0]]);
    assert_eq!(r.profile_at("et", 1), Some((vec![0.5, 2.0], vec![3.0, 4.0])));
    assert_eq!(r.profile_at("et", 2), None);
    assert_eq!((r.frames_per_period().unwrap(), r.text("source")), (2, Some("frames.h5")));
    let e = r.matrix("truth/et").unwrap_err().to_string();
    assert!(e.contains("velocity.h5") && e.contains("/truth/et"), "{e}");
    let mut no_fpp = r.clone();
    no_fpp.attrs.remove("frames_per_period");
    let e = no_fpp.frames_per_period().unwrap_err().to_string();
    assert!(e.contains("frames_per_period is missing") && e.contains("delete the file"), "{e}");
}

#[test]
fn a_frame_with_nan_positions_is_refused_naming_frame_and_rod() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.h5");
    let mut w = TrajectoryWriter::create(&path, &info(3)).unwrap();
    let mut bad = snap(1, 3);
    bad.position[2][1] = f64::NAN;
    for s in [snap(0, 3), bad] {
        w.append(&s).unwrap();
    }
    w.finish().unwrap();
    let r = TrajectoryReader::open(&path).unwrap();
    assert!(r.snapshot(0).is_ok());
    let e = r.snapshot(1).unwrap_err().to_string();
    assert!(e.contains("frame 1") && e.contains("rod 2") && e.contains("not finite"), "{e}");
}

#[test]
fn a_view_that_is_not_frames_is_an_error_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frames.h5");
    let mut w = FramesWriter::create(&path, &camera()).unwrap();
    w.write_time(0, 0.0, [0.0, 0.0]).unwrap();
    w.finish().unwrap();
    // replace /bottom by a 2-D dataset with the same attributes
    let f = hdf5::File::open_rw(&path).unwrap();
    let old = f.dataset("bottom").unwrap();
    let two_d = f.new_dataset::<u8>().shape([3, 4]).create("bottom2").unwrap();
    for name in old.attr_names().unwrap() {
        let a = old.attr(&name).unwrap();
        if let Ok(v) = a.read_scalar::<f64>() {
            two_d.new_attr::<f64>().shape(()).create(name.as_str()).unwrap().write_scalar(&v).unwrap();
        } else if let Ok(v) = a.read_raw::<f64>() {
            two_d.new_attr_builder().with_data(&v[..]).create(name.as_str()).unwrap();
        } else {
            let s: hdf5::types::VarLenUnicode = a.read_scalar().unwrap();
            two_d
                .new_attr::<hdf5::types::VarLenUnicode>()
                .shape(())
                .create(name.as_str())
                .unwrap()
                .write_scalar(&s)
                .unwrap();
        }
    }
    drop((old, two_d));
    f.unlink("bottom").unwrap();
    f.link_soft("/bottom2", "bottom").unwrap();
    drop(f);
    let e = FramesH5::open(&path, None).err().expect("a 2-D view is refused").to_string();
    assert!(e.contains("/bottom") && e.contains("[F, H, W]"), "{e}");
}

/// A gradient frame `k` of `w` x `h` grey levels, distinct per frame and pixel.
fn gradient(k: usize, w: usize, h: usize) -> Vec<u8> {
    (0..w * h).map(|i| ((i * 7 + k * 31) % 251) as u8).collect()
}

fn write_stack(path: &Path, pages: &[(usize, usize, Vec<u8>)]) {
    let mut enc = tiff::encoder::TiffEncoder::new(std::fs::File::create(path).unwrap()).unwrap();
    for (w, h, data) in pages {
        enc.write_image::<tiff::encoder::colortype::Gray8>(*w as u32, *h as u32, data).unwrap();
    }
}

#[test]
fn tiff_stacks_read_page_by_page_like_the_same_frames_as_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    camera().save(&d.join("camera.toml")).unwrap();
    write_stack(&d.join("bottom.tif"), &(0..4).map(|k| (16, 10, gradient(k, 16, 10))).collect::<Vec<_>>());
    write_stack(&d.join("front.tiff"), &(0..5).map(|k| (12, 8, gradient(k + 9, 12, 8))).collect::<Vec<_>>());
    let s = open_frames(d, None).unwrap();
    assert_eq!(s.len(), 4, "the shorter view sets the frame count");
    for k in [3, 0, 2, 1] {
        assert_eq!(s.read(View::Bottom, k).unwrap().pixels, Pixels::U8(gradient(k, 16, 10)), "bottom page {k}");
        assert_eq!(s.read(View::Front, k).unwrap().pixels, Pixels::U8(gradient(k + 9, 12, 8)), "front page {k}");
    }
    // 16-bit pages read as 16 bit, and through the recording's stretch as 8 bit.
    let one = d.join("one");
    std::fs::create_dir(&one).unwrap();
    let mut cam = camera();
    cam.front = None;
    cam.save(&one.join("camera.toml")).unwrap();
    {
        let mut enc = tiff::encoder::TiffEncoder::new(std::fs::File::create(one.join("stack.tif")).unwrap()).unwrap();
        for k in 0..2 {
            let wide: Vec<u16> = gradient(k, 16, 10).iter().map(|&v| v as u16 * 257).collect();
            enc.write_image::<tiff::encoder::colortype::Gray16>(16, 10, &wide).unwrap();
        }
    }
    let s = open_frames(&one.join("stack.tif"), None).unwrap();
    let wide: Vec<u16> = gradient(1, 16, 10).iter().map(|&v| v as u16 * 257).collect();
    assert_eq!((s.len(), s.read(View::Bottom, 1).unwrap().pixels), (2, Pixels::U16(wide)));
}

#[test]
fn a_bad_tiff_page_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut cam = camera();
    cam.front = None;
    cam.save(&d.join("camera.toml")).unwrap();
    write_stack(
        &d.join("bottom.tif"),
        &[(16, 10, gradient(0, 16, 10)), (15, 10, gradient(1, 15, 10)), (16, 10, gradient(2, 16, 10))],
    );
    let s = open_frames(d, None).unwrap();
    assert_eq!(bytes(s.read(View::Bottom, 2).unwrap()), gradient(2, 16, 10));
    let e = s.read(View::Bottom, 1).unwrap_err().to_string();
    assert!(e.contains("bottom.tif") && e.contains("page 1") && e.contains("15x10"), "{e}");
    assert!(s.read(View::Bottom, 3).unwrap_err().to_string().contains("page 3 out of range"));
    // A stack cut short names where it breaks, and nothing panics.
    let bytes = std::fs::read(d.join("bottom.tif")).unwrap();
    std::fs::write(d.join("bottom.tif"), &bytes[..bytes.len() / 2]).unwrap();
    let e = match open_frames(d, None) {
        Err(e) => e.to_string(),
        Ok(s) => (0..s.len())
            .find_map(|k| s.read(View::Bottom, k).err())
            .expect("a truncated stack reads with an error")
            .to_string(),
    };
    assert!(e.contains("bottom.tif") && e.contains("page"), "{e}");
}
