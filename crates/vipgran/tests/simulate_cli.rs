//! The `vipgran simulate` command as a user runs it: kill -9 and --resume, refusals, errors.

use formats::TrajectoryReader;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_vipgran");

const CFG: &str =
    "seed = 7\n[particles]\ncount = 100\n[run]\nwarmup_periods = 1\nframes = 600\nflush_interval_s = 0.1\n";

fn simulate(dir: &Path, out: &str, extra: &[&str]) -> std::process::Output {
    e2e::output(Command::new(BIN).args(["simulate", "c.toml", "-o", out, "-q"]).args(extra).current_dir(dir))
}

fn file_size(path: &Path) -> u64 {
    std::fs::metadata(path).map_or(0, |m| m.len())
}

#[test]
fn killed_run_resumes_to_the_same_frames() {
    killed_run_resumes(CFG);
}

/// With friction the contacts' tangential springs are part of the checkpoint.
#[test]
fn killed_run_with_friction_resumes_to_the_same_frames() {
    killed_run_resumes(&CFG.replace("count = 100\n", "count = 100\nfriction = 0.3\n[walls]\nfriction = 0.5\n"));
}

fn killed_run_resumes(cfg: &str) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("c.toml"), cfg).unwrap();
    assert!(simulate(dir.path(), "full.h5", &[]).status.success());

    let part = dir.path().join("part.h5");
    let mut child = e2e::start(
        Command::new(BIN)
            .args(["simulate", "c.toml", "-o", "part.h5", "-q"])
            .current_dir(dir.path())
            .stderr(Stdio::null()),
    );
    let start = Instant::now();
    // HDF5 locks a file being written, so watch its size: ~10 kB a frame, ~6 MB when done.
    while file_size(&part) < 1_500_000 && start.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let at = {
        let _no_command_starts = e2e::no_command_starts(); // it is resumed below
        let killed = TrajectoryReader::open(&part).expect("a killed run leaves a readable file");
        assert!(!killed.is_complete());
        killed.checkpoint().unwrap().frames_done
    };
    assert!(at >= 50 && (at as usize) < 600, "killed at frame {at}");

    assert!(!simulate(dir.path(), "part.h5", &[]).status.success(), "must not overwrite without --resume");
    let out = simulate(dir.path(), "part.h5", &["--resume"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));

    let (a, b) = (TrajectoryReader::open(&dir.path().join("full.h5")).unwrap(), TrajectoryReader::open(&part).unwrap());
    assert!(b.is_complete());
    assert_eq!(a.len(), 600);
    assert_eq!(b.len(), 600);
    for k in [0, at as usize - 1, at as usize, at as usize + 1, 599] {
        assert_eq!(a.snapshot(k).unwrap(), b.snapshot(k).unwrap(), "frame {k} differs after resume at {at}");
    }
}

#[test]
fn config_errors_name_file_key_and_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("c.toml"), "[particles]\ncount = 10\nrestitution = -0.2\n").unwrap();
    let out = simulate(dir.path(), "t.h5", &[]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("c.toml:3") && err.contains("particles.restitution"), "{err}");
    assert!(!dir.path().join("t.h5").exists());
    // --frames 0 names the key it overrides (it used to cite a line of the resolved TOML)
    std::fs::write(dir.path().join("c.toml"), "[particles]\ncount = 10\n").unwrap();
    let out = simulate(dir.path(), "t.h5", &["--frames", "0"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("`run.frames`: must be ≥ 1") && err.contains("--frames"), "{err}");
    assert!(!err.contains("panicked") && !dir.path().join("t.h5").exists(), "{err}");
}

#[test]
fn several_seeds_run_at_once_into_a_directory() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("c.toml"), CFG).unwrap();
    let out = simulate(dir.path(), "runs", &["--seeds", "1,2", "--frames", "5"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let a = TrajectoryReader::open(&dir.path().join("runs/c-s1.h5")).unwrap();
    let b = TrajectoryReader::open(&dir.path().join("runs/c-s2.h5")).unwrap();
    assert_eq!((a.len(), b.len()), (5, 5));
    assert_ne!(a.snapshot(0).unwrap().position, b.snapshot(0).unwrap().position);
    assert_eq!(a.config().unwrap().seed, 1);
}
