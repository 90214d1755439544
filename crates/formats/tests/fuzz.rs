//! Property tests of the readers: random camera.toml text, random image bytes behind real
//! image headers, and HDF5 files of random layout (datasets of any rank, type and size,
//! attributes missing, of the wrong type or length, NaN values) give a value or an error,
//! never a panic.

use formats::{open_frames, read_profiles, CameraFile, FrameSource, TrajectoryReader};
use hdf5::types::VarLenUnicode;
use proptest::prelude::*;
use std::path::Path;

const CAMERA_KEYS: &[&str] = &[
    "fps",
    "frequency_hz",
    "phase_deg",
    "gap_mm",
    "amplitude_mm",
    "mode",
    "width_mm",
    "height_mm",
    "px_per_mm",
    "center_px",
    "width_px",
    "height_px",
    "zoom",
];
const VALUES: &[&str] =
    &["0", "1", "-1", "8", "15.0", "900.0", "1e12", "nan", "inf", "\"mirror\"", "\"x\"", "[1.0, 2.0]", "[1.0]", "[]"];

/// camera.toml-like text: [bottom]/[front] headers and keys with awkward values.
fn camera_text() -> impl Strategy<Value = String> {
    let line = prop_oneof![
        prop::sample::select(&["[bottom]", "[front]", "[other]"][..]).prop_map(str::to_string),
        (prop::sample::select(CAMERA_KEYS), prop::sample::select(VALUES)).prop_map(|(k, v)| format!("{k} = {v}")),
    ];
    prop::collection::vec(line, 0..16).prop_map(|l| l.join("\n"))
}

/// Bytes after a PNG, TIFF, BMP or JPEG signature (or none).
fn image_bytes() -> impl Strategy<Value = Vec<u8>> {
    const MAGIC: &[&[u8]] = &[b"\x89PNG\r\n\x1a\n", b"II*\0", b"MM\0*", b"BM", b"\xff\xd8\xff", b""];
    let magic = prop::sample::select(MAGIC);
    (magic, prop::collection::vec(any::<u8>(), 0..300)).prop_map(|(m, rest)| [m, &rest[..]].concat())
}

/// Reads every frame of every view (and one past the end).
fn read_all(s: &dyn FrameSource) {
    for v in s.views() {
        for k in 0..=s.len().min(4) {
            let _ = s.read(v, k);
        }
    }
}

const CAMERA: &str = "fps = 900.0\nfrequency_hz = 15.0\ngap_mm = 40.0\namplitude_mm = 4.0\n\
    [bottom]\npx_per_mm = 1.0\ncenter_px = [1.0, 1.0]\nwidth_px = 4\nheight_px = 3\n";

/// One dataset of a random HDF5 layout: a name, a shape, whether it holds bytes or doubles.
fn dataset() -> impl Strategy<Value = (&'static str, Vec<usize>, bool)> {
    let names = &[
        "bottom",
        "front",
        "time",
        "piston_x",
        "particles/position",
        "particles/axis",
        "particles/velocity",
        "particles/angular_velocity",
        "checkpoint/state",
        "checkpoint/state_a",
        "checkpoint/state_b",
        "x_mm",
        "bottom/density",
    ][..];
    (prop::sample::select(names), prop::collection::vec(0usize..4, 0..5), any::<bool>())
}

/// An attribute: a name and a value that is a number, several numbers or text.
fn attribute() -> impl Strategy<Value = (&'static str, u8, f64)> {
    let names = &[
        "format",
        "config_toml",
        "dt_s",
        "fps",
        "frequency_hz",
        "px_per_mm",
        "center_px",
        "mode",
        "gap_mm",
        "amplitude_mm",
        "phase_deg",
        "width_mm",
        "height_mm",
        "frames_done",
        "time_s",
        "steps",
    ][..];
    let v = prop_oneof![Just(f64::NAN), Just(0.0), Just(-1.0), Just(3.0), Just(1e300)];
    (prop::sample::select(names), 0u8..4, v)
}

fn write_h5(path: &Path, sets: &[(&str, Vec<usize>, bool)], attrs: &[(&str, u8, f64)]) -> hdf5::Result<()> {
    let f = hdf5::File::create(path)?;
    for (name, shape, bytes) in sets {
        if f.link_exists(name) {
            continue;
        }
        if let Some((g, _)) = name.split_once('/') {
            if !f.link_exists(g) {
                f.create_group(g)?;
            }
        }
        let n: usize = shape.iter().product();
        let r = if *bytes {
            f.new_dataset::<u8>().shape(shape.clone()).create(*name).map(|d| d.write_raw(&vec![7u8; n]))
        } else {
            f.new_dataset::<f64>().shape(shape.clone()).create(*name).map(|d| d.write_raw(&vec![f64::NAN; n]))
        };
        let Ok(d) = r else { continue };
        d?;
    }
    for (name, kind, v) in attrs {
        let root: &hdf5::Location = &f;
        let locs: Vec<hdf5::Location> = std::iter::once(root.clone())
            .chain(f.datasets().unwrap_or_default().iter().map(|d| -> hdf5::Location { (***d).clone() }))
            .collect();
        for loc in locs {
            if loc.attr(name).is_ok() {
                continue;
            }
            match kind {
                0 => loc.new_attr::<f64>().shape(()).create(*name)?.write_scalar(v)?,
                1 => loc.new_attr::<u64>().shape(()).create(*name)?.write_scalar(&(*v as u64))?,
                2 => loc.new_attr_builder().with_data(&[*v; 3][..]).create(*name).map(|_| ())?,
                _ => {
                    let s: VarLenUnicode = "vipgran.trajectory".parse().unwrap();
                    loc.new_attr::<VarLenUnicode>().shape(()).create(*name)?.write_scalar(&s)?
                }
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1500))]

    #[test]
    fn camera_toml_loads_or_errs(text in camera_text()) {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("camera.toml");
        std::fs::write(&p, &text).unwrap();
        let _ = CameraFile::load(&p);
    }

    #[test]
    fn image_folders_read_or_err(bytes in image_bytes(), ext in prop::sample::select(&["png", "tif", "bmp", "jpg"][..])) {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("camera.toml"), CAMERA).unwrap();
        std::fs::write(dir.path().join(format!("f0.{ext}")), &bytes).unwrap();
        if let Ok(s) = open_frames(dir.path(), None) {
            read_all(s.as_ref());
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn hdf5_files_of_any_layout_read_or_err(
        sets in prop::collection::vec(dataset(), 0..8),
        attrs in prop::collection::vec(attribute(), 0..10),
    ) {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("f.h5");
        if write_h5(&p, &sets, &attrs).is_err() {
            return Ok(());
        }
        if let Ok(s) = open_frames(&p, None) {
            read_all(s.as_ref());
        }
        if let Ok(t) = TrajectoryReader::open(&p) {
            let _ = (t.config(), t.times(), t.checkpoint(), t.is_complete());
            for k in 0..=t.len().min(3) {
                let _ = t.snapshot(k);
            }
        }
        let _ = read_profiles(&p);
    }
}
