//! Outputs are never inputs, whatever name they are given by, and existing outputs are
//! replaced only with `--force` (issue 13, item 2).

use e2e::{bytes, Scratch, TINY};

#[test]
fn a_command_refuses_to_write_over_its_input() {
    let s = Scratch::new(TINY);
    s.ok(&["simulate", "c.toml", "-o", "t.h5"]);
    s.ok(&["render", "t.h5", "-o", "frames.h5", "--views", "bottom"]);
    std::fs::hard_link(s.path("t.h5"), s.path("link.h5")).unwrap();
    std::fs::create_dir(s.path("calib")).unwrap();
    std::fs::copy(s.path("frames.h5"), s.path("calib/best.toml")).unwrap();
    std::fs::create_dir(s.path("out")).unwrap();
    std::fs::copy(s.path("c.toml"), s.path("out/trajectory.h5")).unwrap();
    let (t, frames) = (bytes(&s.path("t.h5")), bytes(&s.path("frames.h5")));
    let cases: [(&[&str], &str); 9] = [
        (&["truth", "t.h5", "-o", "t.h5"], "the output t.h5 is the trajectory t.h5"),
        (&["truth", "t.h5", "-o", "link.h5", "--force"], "the output link.h5 is the trajectory t.h5"),
        (&["truth", "t.h5", "-o", "./t.h5", "--force"], "the output ./t.h5 is the trajectory t.h5"),
        (&["render", "t.h5", "-o", "t.h5", "--force"], "the output t.h5 is the trajectory t.h5"),
        (&["density", "frames.h5", "-o", "frames.h5", "--force"], "the output frames.h5 is the frames frames.h5"),
        (&["track", "frames.h5", "--truth", "t.h5", "-o", "link.h5"], "the output link.h5 is the --truth t.h5"),
        (
            &["calibrate", "calib/best.toml", "--truth", "t.h5", "-o", "calib", "--force"],
            "the output calib/best.toml is the frames calib/best.toml",
        ),
        (&["simulate", "c.toml", "-o", "c.toml", "--force"], "the output c.toml is the configuration c.toml"),
        (
            &["run", "out/trajectory.h5", "-o", "out"],
            "the output out/trajectory.h5 is the configuration out/trajectory.h5",
        ),
    ];
    for (args, says) in cases {
        let e = s.fails(args);
        assert!(e.contains(says) && e.contains("same file"), "vipgran {}: {e}", args.join(" "));
    }
    assert!(bytes(&s.path("t.h5")) == t && bytes(&s.path("frames.h5")) == frames, "an input was changed");
}

#[test]
fn existing_outputs_are_replaced_only_with_force() {
    let s = Scratch::new(TINY);
    s.ok(&["simulate", "c.toml", "-o", "t.h5"]);
    let cases: [(&[&str], &str); 4] = [
        (&["truth", "t.h5", "-o", "truth.h5"], "truth.h5"),
        (&["render", "t.h5", "-o", "frames.h5", "--views", "bottom"], "frames.h5"),
        (&["density", "frames.h5", "-o", "d.h5"], "d.h5"),
        (&["track", "frames.h5", "-o", "v.h5"], "v.h5"),
    ];
    for (args, out) in cases {
        s.ok(args);
        let before = bytes(&s.path(out));
        let e = s.fails(args);
        assert!(e.contains(&format!("{out} exists: pass --force")), "vipgran {}: {e}", args.join(" "));
        assert!(bytes(&s.path(out)) == before, "{out} was changed without --force");
        s.ok(&[args, &["--force"]].concat());
    }
    // what a command writes beside its output counts too
    std::fs::remove_file(s.path("d.h5")).unwrap();
    let e = s.fails(&["density", "frames.h5", "-o", "d.h5"]);
    assert!(e.contains("d.csv exists: pass --force"), "{e}");
    std::fs::remove_file(s.path("frames.h5")).unwrap();
    let e = s.fails(&["render", "t.h5", "-o", "frames.h5", "--views", "bottom"]);
    assert!(e.contains("camera.toml exists: pass --force"), "{e}");
}
