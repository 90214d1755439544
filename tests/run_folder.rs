//! A run folder: locked while a `vipgran run` writes it, and its analysis committed together
//! (issue 13, items 4 and 6).

use e2e::{wait_until, Scratch, TINY};
use formats::{read_profiles, Attr};

fn holder(s: &Scratch) -> String {
    std::fs::read_to_string(s.path("out/.lock")).unwrap_or_default()
}

#[test]
fn a_second_run_into_a_folder_is_refused_and_a_killed_holder_is_taken_over() {
    let s = Scratch::new(TINY);
    let child = s.spawn(&["run", "c.toml", "-o", "out"]);
    let pid = child.id();
    wait_until("the run to lock its folder", || holder(&s).contains(&format!("pid {pid} ")));
    let e = s.fails(&["run", "c.toml", "-o", "out", "--set", "density.slice_px=20"]);
    for part in ["out is in use by another `vipgran run`", &format!("pid {pid} on "), "started ", "run c.toml -o out"] {
        assert!(e.contains(part), "{e}");
    }
    drop(child); // kill -9
    let o = s.ok(&["run", "c.toml", "-o", "out"]);
    let said = e2e::stderr(&o);
    assert!(
        said.contains("taking over the lock of a run that is no longer running")
            && said.contains(&format!("pid {pid} ")),
        "{said}"
    );
    assert!(holder(&s).is_empty(), "a finished run leaves its lock empty: {}", holder(&s));
}

#[test]
fn a_file_being_written_is_said_to_be_in_use() {
    let s = Scratch::new(&TINY.replace("frames = 61", "frames = 100000"));
    let child = s.spawn(&["simulate", "c.toml", "-o", "t.h5"]);
    wait_until("the first checkpoint", || s.path("t.h5").exists());
    let e = s.fails(&["truth", "t.h5", "-o", "truth.h5", "--allow-incomplete"]);
    drop(child); // kill -9
    assert!(e.contains("t.h5: is open for writing by another process") && !e.contains("errno"), "{e}");
}

/// The configuration profiles.h5 and metrics.json were made with.
fn analyses(s: &Scratch) -> (String, String) {
    let p = read_profiles(&s.path("out/profiles.h5")).unwrap();
    let Some(Attr::Text(profiles)) = p.attrs.get("config_toml").cloned() else {
        panic!("profiles.h5 has no config_toml")
    };
    let m: serde_json::Value = serde_json::from_slice(&std::fs::read(s.path("out/metrics.json")).unwrap()).unwrap();
    (profiles, m["config_toml"].as_str().unwrap().to_string())
}

#[test]
fn a_run_stopped_after_writing_its_profiles_leaves_one_analysis() {
    let s = Scratch::new(TINY);
    s.ok(&["run", "c.toml", "-o", "out"]);
    let modified = || std::fs::metadata(s.path("out/profiles.h5")).and_then(|m| m.modified()).ok();
    let before = modified();
    let child = s.spawn(&["run", "c.toml", "-o", "out", "--set", "density.slice_px=20"]);
    wait_until("the new profiles", || s.path("out/.staging/profiles.h5").exists() || modified() != before);
    drop(child); // kill -9
    let (profiles, metrics) = analyses(&s);
    assert_eq!(profiles, metrics, "profiles.h5 and metrics.json come from two analyses");
    s.ok(&["run", "c.toml", "-o", "out", "--set", "density.slice_px=20"]);
    let (profiles, metrics) = analyses(&s);
    assert!(profiles == metrics && profiles.contains("slice_px = 20"));
    assert!(!s.path("out/.staging").exists());
}
