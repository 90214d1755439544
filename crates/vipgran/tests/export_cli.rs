//! `vipgran export` as a user runs it: one file per frame, positions and axes that read back
//! (the quaternion turns z onto the axis), and outputs replaced only with --force.

use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_vipgran");

fn vipgran(dir: &Path, args: &[&str]) -> Output {
    e2e::output(Command::new(BIN).args(args).arg("-q").current_dir(dir))
}

#[test]
fn xyz_and_vtk_frames_read_back_and_are_replaced_only_with_force() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("c.toml"), "seed = 2\n[particles]\ncount = 20\n[run]\nwarmup_periods = 1\nframes = 5\n")
        .unwrap();
    assert!(vipgran(d, &["simulate", "c.toml", "-o", "t.h5"]).status.success());
    let o = vipgran(d, &["export", "t.h5", "--format", "xyz", "--frames", "2:4", "-o", "x"]);
    assert!(o.status.success(), "{}", e2e::stderr(&o));
    let names: Vec<String> = {
        let mut v: Vec<String> =
            std::fs::read_dir(d.join("x")).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
        v.sort();
        v
    };
    assert_eq!(names, ["frame-000002.xyz", "frame-000003.xyz"]);
    let reader = formats::TrajectoryReader::open(&d.join("t.h5")).unwrap();
    let snap = reader.snapshot(3).unwrap();
    let text = std::fs::read_to_string(d.join("x/frame-000003.xyz")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "20");
    for (i, line) in lines[2..].iter().enumerate() {
        let v: Vec<f64> = line.split_whitespace().skip(1).map(|x| x.parse().unwrap()).collect();
        assert_eq!(&v[0..3], &snap.position[i], "rod {i}");
        let (x, y, z, w) = (v[3], v[4], v[5], v[6]);
        let axis = [2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y)];
        assert!((0..3).all(|k| (axis[k] - snap.axis[i][k]).abs() < 1e-12), "rod {i}: {axis:?} vs {:?}", snap.axis[i]);
    }
    let again = vipgran(d, &["export", "t.h5", "--format", "xyz", "--frames", "2:4", "-o", "x"]);
    assert!(!again.status.success() && e2e::stderr(&again).contains("--force"));
    assert!(vipgran(d, &["export", "t.h5", "--format", "xyz", "--frames", "2:4", "-o", "x", "--force"])
        .status
        .success());
    assert!(vipgran(d, &["export", "t.h5", "--format", "vtk", "-o", "v"]).status.success());
    let vtk = std::fs::read_to_string(d.join("v/frame-000004.vtk")).unwrap();
    assert!(
        vtk.starts_with("# vtk DataFile Version 3.0\n")
            && vtk.contains("POINTS 20 double")
            && vtk.contains("VECTORS axis double")
    );
}
