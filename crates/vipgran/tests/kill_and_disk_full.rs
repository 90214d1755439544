//! The harness of "nothing lost": `simulate` and `run` killed with SIGKILL at random moments
//! and resumed end bit for bit where an uninterrupted run ends, and a disk that fills during
//! `simulate` and `run` (a small tmpfs, mounted when running as root; skipped with a message
//! elsewhere) gives a clear error, no file that claims to be complete, and a trajectory whose
//! last checkpoint resumes on a disk with room.

use formats::{read_profiles, TrajectoryReader};
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant, SystemTime};

const BIN: &str = env!("CARGO_BIN_EXE_vipgran");

/// Kills per command.
const KILLS: usize = 10;

/// A run of about a second: 30 rods, 150 frames, small cameras, a checkpoint every 20 ms.
const TINY: &str = "seed = 5\n[particles]\ncount = 30\n[run]\nwarmup_periods = 1\nframes = 150\n\
    flush_interval_s = 0.02\n[camera.bottom]\nwidth_px = 170\nheight_px = 130\npx_per_mm = 4.0\n\
    [camera.front]\nwidth_px = 170\nheight_px = 170\npx_per_mm = 4.0\n[density]\nslice_px = 16\n\
    [velocity]\nwindow_px = 15\n";

fn vipgran(dir: &Path, args: &[&str]) -> Output {
    e2e::output(Command::new(BIN).args(args).arg("-q").current_dir(dir))
}

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", e2e::stderr(o));
}

/// Moments in [0, span) from a seed printed with the test's output (to replay a failure).
fn moments(span: Duration, n: usize) -> Vec<Duration> {
    let seed = SystemTime::now().duration_since(SystemTime::UNIX_EPOCH).unwrap().as_nanos() as u64;
    eprintln!("kill moments from seed {seed}");
    let mut x = seed | 1;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            span.mul_f64((x >> 11) as f64 / (1u64 << 53) as f64)
        })
        .collect()
}

/// Starts `args` in `dir` and sends SIGKILL after `after`.
fn kill_after(dir: &Path, args: &[&str], after: Duration) {
    let mut child = e2e::start(Command::new(BIN).args(args).arg("-q").current_dir(dir).stderr(Stdio::null()));
    std::thread::sleep(after);
    child.kill().unwrap();
    child.wait().unwrap();
}

/// Asserts that two trajectories hold the same frames, bit for bit.
fn same_frames(a: &Path, b: &Path) {
    let (a, b) = (TrajectoryReader::open(a).unwrap(), TrajectoryReader::open(b).unwrap());
    assert!(a.is_complete() && b.is_complete());
    assert_eq!(a.len(), b.len());
    for k in 0..a.len() {
        assert_eq!(a.snapshot(k).unwrap(), b.snapshot(k).unwrap(), "frame {k} of {}", b.path().display());
    }
}

/// The profiles' arrays as bits (NaN, an empty bin, equals itself).
fn bits(p: &formats::Profiles) -> Vec<(&String, &Vec<usize>, Vec<u64>)> {
    p.arrays.iter().map(|(k, (shape, v))| (k, shape, v.iter().map(|x| x.to_bits()).collect())).collect()
}

fn timed(dir: &Path, args: &[&str]) -> Duration {
    let t = Instant::now();
    ok(&vipgran(dir, args));
    t.elapsed()
}

#[test]
fn simulate_killed_at_random_moments_resumes_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("c.toml"), TINY).unwrap();
    let span = timed(d, &["simulate", "c.toml", "-o", "full.h5"]);
    for (i, at) in moments(span, KILLS).into_iter().enumerate() {
        let out = format!("part{i}.h5");
        kill_after(d, &["simulate", "c.toml", "-o", &out], at);
        // killed before the file existed, during the warm-up or mid-run: --resume continues
        // what there is, --force starts what is not resumable
        let resumed = vipgran(d, &["simulate", "c.toml", "-o", &out, "--resume"]);
        if !resumed.status.success() {
            ok(&vipgran(d, &["simulate", "c.toml", "-o", &out, "--force"]));
        }
        same_frames(&d.join("full.h5"), &d.join(&out));
    }
}

#[test]
fn run_killed_at_random_moments_ends_with_the_same_profiles() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("c.toml"), TINY).unwrap();
    let span = timed(d, &["run", "c.toml", "-o", "full"]);
    let reference = read_profiles(&d.join("full/profiles.h5")).unwrap();
    for (i, at) in moments(span, KILLS).into_iter().enumerate() {
        let out = format!("part{i}");
        kill_after(d, &["run", "c.toml", "-o", &out], at);
        ok(&vipgran(d, &["run", "c.toml", "-o", &out]));
        same_frames(&d.join("full/trajectory.h5"), &d.join(&out).join("trajectory.h5"));
        let p = read_profiles(&d.join(&out).join("profiles.h5")).unwrap();
        assert!(bits(&p) == bits(&reference), "run {out} killed after {at:?}: its profiles differ");
    }
}

/// A tmpfs of `bytes` mounted at a temporary folder, unmounted when dropped.
struct SmallDisk {
    dir: tempfile::TempDir,
}

impl SmallDisk {
    /// None (with a message) when this is not root or the mount fails.
    fn mount(bytes: u64) -> Option<SmallDisk> {
        let dir = tempfile::tempdir().unwrap();
        let mounted = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={bytes}"), "tmpfs"])
            .arg(dir.path())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        if !mounted {
            eprintln!("SKIPPED: the disk-full cases need to mount a tmpfs (root, as in CI)");
            return None;
        }
        Some(SmallDisk { dir })
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(self.dir.path()).status();
    }
}

fn assert_clear_disk_full_error(o: &Output) {
    let err = e2e::stderr(o);
    assert_eq!(o.status.code(), Some(1), "exit status {:?} (a signal is a crash): {err}", o.status);
    assert!(err.contains("disk full") || err.contains("No space left"), "{err}");
}

#[test]
fn simulate_on_a_full_disk_fails_clearly_and_its_checkpoint_resumes_elsewhere() {
    let Some(small) = SmallDisk::mount(3 << 20) else { return };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // ~10 MB of frames: the disk fills part way
    let cfg = TINY.replace("count = 30", "count = 300").replace("frames = 150", "frames = 300");
    std::fs::write(d.join("c.toml"), cfg).unwrap();
    ok(&vipgran(d, &["simulate", "c.toml", "-o", "full.h5"]));
    let on_small = small.path().join("t.h5");
    let o = vipgran(d, &["simulate", "c.toml", "-o", on_small.to_str().unwrap()]);
    assert_clear_disk_full_error(&o);
    let left = TrajectoryReader::open(&on_small).expect("the file stays readable");
    assert!(!left.is_complete());
    let at = left.checkpoint().expect("a checkpoint").frames_done as usize;
    let full = TrajectoryReader::open(&d.join("full.h5")).unwrap();
    for k in 0..at {
        assert_eq!(left.snapshot(k).unwrap(), full.snapshot(k).unwrap(), "frame {k} of the checkpoint at {at}");
    }
    drop((left, full));
    std::fs::copy(&on_small, d.join("moved.h5")).unwrap();
    ok(&vipgran(d, &["simulate", "c.toml", "-o", "moved.h5", "--resume"]));
    same_frames(&d.join("full.h5"), &d.join("moved.h5"));
}

#[test]
fn run_on_a_disk_that_fills_fails_clearly_and_claims_nothing() {
    let Some(small) = SmallDisk::mount(6 << 20) else { return };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("c.toml"), TINY).unwrap();
    ok(&vipgran(d, &["run", "c.toml", "-o", "full"]));
    let run = small.path().join("run");
    // the simulation is done; with more and more room the disk fills at each stage of the
    // analysis in turn, until the run fits
    for (failures, free_kb) in (0..4000u64).step_by(150).enumerate() {
        let _ = std::fs::remove_dir_all(&run);
        std::fs::create_dir_all(&run).unwrap();
        std::fs::copy(d.join("full/trajectory.h5"), run.join("trajectory.h5")).unwrap();
        let fill = small.path().join("fill");
        let _ = std::fs::remove_file(&fill);
        let room = formats::free_bytes(small.path()).unwrap().saturating_sub(free_kb * 1024);
        std::fs::write(&fill, vec![1u8; room as usize]).unwrap();
        let o = vipgran(d, &["run", "c.toml", "-o", run.to_str().unwrap()]);
        if o.status.success() {
            assert!(failures >= 3, "the disk filled only {failures} times before the run fit");
            assert!(
                bits(&read_profiles(&run.join("profiles.h5")).unwrap())
                    == bits(&read_profiles(&d.join("full/profiles.h5")).unwrap())
            );
            return;
        }
        assert_clear_disk_full_error(&o);
        assert!(!run.join("report.html").exists(), "a failed run has no report ({free_kb} kB free)");
        if run.join("profiles.h5").exists() {
            read_profiles(&run.join("profiles.h5")).expect("profiles.h5 under its name is whole");
        }
    }
    panic!("the run never fit in 4 MB");
}
