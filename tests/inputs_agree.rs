//! Inputs checked against each other: a `--truth` must be the simulation the frames were
//! rendered from, a trajectory whose simulation did not finish is refused unless
//! `--allow-incomplete`, and a simulation stopped in its warm-up is started again (issue 13,
//! items 5 and 6).

use e2e::{wait_until, Scratch, TINY};
use formats::{Checkpoint, TrajectoryReader, TrajectoryWriter};

#[test]
fn truth_of_another_simulation_is_refused_naming_the_values_that_differ() {
    let s = Scratch::new(TINY);
    std::fs::write(s.path("other.toml"), TINY.replace("seed = 4", "seed = 5")).unwrap();
    s.ok(&["simulate", "c.toml", "-o", "t.h5"]);
    s.ok(&["simulate", "other.toml", "-o", "other.h5"]);
    s.ok(&["render", "t.h5", "-o", "frames.h5", "--views", "bottom"]);
    for cmd in ["density", "track"] {
        let e = s.fails(&[cmd, "frames.h5", "--truth", "other.h5", "-o", "x.h5"]);
        assert!(e.contains("is not the simulation frames.h5 was rendered from"), "{cmd}: {e}");
        assert!(e.contains("seed = 4 (frames) vs 5 (truth)"), "{cmd}: {e}");
    }
    let e = s.fails(&["calibrate", "frames.h5", "--truth", "other.h5", "-o", "calib"]);
    assert!(e.contains("seed = 4 (frames) vs 5 (truth)"), "{e}");
    s.ok(&["density", "frames.h5", "--truth", "t.h5", "-o", "d.h5"]);
    // frames rendered from a later frame on are not binned like the truth
    s.ok(&["render", "t.h5", "-o", "late/frames.h5", "--views", "bottom", "--frames", "10:61"]);
    let e = s.fails(&["density", "late/frames.h5", "--truth", "t.h5", "-o", "late/d.h5"]);
    assert!(e.contains("rendered from frame 10 of its trajectory"), "{e}");
}

#[test]
fn incomplete_trajectory_is_refused_unless_allowed() {
    let s = Scratch::new(TINY);
    s.ok(&["simulate", "c.toml", "-o", "t.h5"]);
    s.ok(&["render", "t.h5", "-o", "frames.h5", "--views", "bottom"]);
    // the first 20 frames and a checkpoint, as a simulation killed at frame 20 leaves them
    {
        let _no_command_starts = e2e::no_command_starts(); // the commands below read part.h5
        let full = TrajectoryReader::open(&s.path("t.h5")).unwrap();
        let mut w = TrajectoryWriter::create(&s.path("part.h5"), full.info()).unwrap();
        for k in 0..20 {
            w.append(&full.snapshot(k).unwrap()).unwrap();
        }
        w.checkpoint(&Checkpoint { frames_done: 20, ..full.checkpoint().unwrap() }).unwrap();
    }
    let cases: [&[&str]; 4] = [
        &["truth", "part.h5", "-o", "truth.h5"],
        &["render", "part.h5", "-o", "part/frames.h5", "--views", "bottom"],
        &["density", "frames.h5", "--truth", "part.h5", "-o", "d.h5"],
        &["track", "frames.h5", "--truth", "part.h5", "-o", "v.h5"],
    ];
    for args in cases {
        let e = s.fails(args);
        assert!(
            e.contains("part.h5: the simulation did not finish (it holds 20 of 61 frames")
                && e.contains("--resume")
                && e.contains("--allow-incomplete"),
            "vipgran {}: {e}",
            args.join(" ")
        );
        s.ok(&[args, &["--allow-incomplete"]].concat());
    }
}

#[test]
fn simulation_stopped_in_its_warm_up_is_started_again() {
    let s = Scratch::new(TINY);
    std::fs::write(s.path("slow.toml"), TINY.replace("warmup_periods = 1", "warmup_periods = 2000")).unwrap();
    for (out, extra) in [("t.h5", None), ("r.h5", Some("--resume"))] {
        let child = s.spawn(&["simulate", "slow.toml", "-o", out]);
        wait_until("the simulation to create its file", || s.path(&format!("{out}.partial")).exists());
        drop(child); // kill -9
        assert!(!s.path(out).exists(), "a simulation stopped in its warm-up left {out}");
        let mut args = vec!["simulate", "c.toml", "-o", out];
        args.extend(extra);
        let o = s.ok(&args);
        assert!(e2e::stderr(&o).contains("starting from the beginning"), "{}", e2e::stderr(&o));
        let t = TrajectoryReader::open(&s.path(out)).unwrap();
        assert!(t.is_complete() && t.len() == 61);
    }
}
