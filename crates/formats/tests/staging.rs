//! A set of files committed together: replaced whole, a stopped commit finished, a set never
//! committed dropped.

use formats::Staging;
use std::fs;
use std::path::Path;

fn read(p: &Path) -> String {
    fs::read_to_string(p).unwrap_or_else(|e| format!("<{e}>"))
}

fn committed_folder() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::create_dir(d.join("figures")).unwrap();
    fs::write(d.join("a.txt"), "old a").unwrap();
    fs::write(d.join("figures/x.png"), "old x").unwrap();
    fs::write(d.join("stale.txt"), "old only").unwrap();
    fs::write(d.join("mine.toml"), "not a member").unwrap();
    dir
}

const MEMBERS: [&str; 4] = ["a.txt", "figures", "stale.txt", "kept.txt"];

#[test]
fn commit_replaces_the_whole_set() {
    let dir = committed_folder();
    let d = dir.path();
    fs::write(d.join("kept.txt"), "kept").unwrap();
    let s = Staging::begin(d).unwrap();
    fs::write(s.path().join("a.txt"), "new a").unwrap();
    fs::create_dir(s.path().join("figures")).unwrap();
    fs::write(s.path().join("figures/y.png"), "new y").unwrap();
    s.keep("kept.txt").unwrap();
    assert_eq!(read(&d.join("a.txt")), "old a", "nothing changes before the commit");
    s.commit(&MEMBERS).unwrap();
    assert_eq!(read(&d.join("a.txt")), "new a");
    assert_eq!(read(&d.join("kept.txt")), "kept");
    assert_eq!(read(&d.join("mine.toml")), "not a member");
    assert!(d.join("figures/y.png").exists() && !d.join("figures/x.png").exists() && !d.join("stale.txt").exists());
    assert!(!d.join(".staging").exists());
}

#[test]
fn a_stopped_commit_is_finished_and_an_uncommitted_set_dropped() {
    let dir = committed_folder();
    let d = dir.path();
    // stopped after moving a.txt: figures still staged, stale.txt still there
    fs::write(d.join("a.txt"), "new a").unwrap();
    fs::create_dir_all(d.join(".staging/figures")).unwrap();
    fs::write(d.join(".staging/figures/y.png"), "new y").unwrap();
    fs::write(d.join(".staging/COMMIT"), "+a.txt\n+figures\n-stale.txt\n-kept.txt\n").unwrap();
    let s = Staging::begin(d).unwrap();
    assert_eq!(read(&d.join("a.txt")), "new a");
    assert!(d.join("figures/y.png").exists() && !d.join("figures/x.png").exists() && !d.join("stale.txt").exists());
    assert_eq!(fs::read_dir(s.path()).unwrap().count(), 0, "the new set starts empty");
    // a set that was never committed is dropped, the committed one left alone
    fs::write(s.path().join("a.txt"), "never committed").unwrap();
    drop(s);
    let s = Staging::begin(d).unwrap();
    assert_eq!(fs::read_dir(s.path()).unwrap().count(), 0);
    assert_eq!(read(&d.join("a.txt")), "new a");
}
