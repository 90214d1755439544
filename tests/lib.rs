//! Helpers for the end-to-end tests: the `vipgran` binary of this build, run in a scratch
//! folder with tiny configurations, and small checks on what it wrote.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

/// A tiny simulation: 30 rods, one warm-up period, 61 frames (a second of it takes well under
/// a second to simulate and render).
pub const TINY: &str =
    "seed = 4\n[particles]\ncount = 30\n[run]\nwarmup_periods = 1\nframes = 61\nflush_interval_s = 0.05\n[velocity]\nwindow_px = 40\n";

/// The `vipgran` binary built beside these tests (`cargo test --release` from the workspace
/// root builds it; alone, `cargo test --release -p e2e -p vipgran`).
pub fn bin() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable");
    let dir = exe.parent().and_then(Path::parent).expect("target/<profile>/deps");
    let bin = dir.join(format!("vipgran{}", std::env::consts::EXE_SUFFIX));
    assert!(
        bin.exists(),
        "{} is missing: run `cargo test --release -p e2e -p vipgran` (or from the root)",
        bin.display()
    );
    bin
}

static STARTING: Mutex<()> = Mutex::new(());

/// Keeps this test process from starting commands while held. Hold it while a test has open
/// an HDF5 file that a later command writes, or writes one that a later command reads: HDF5
/// opens files inheritably (vipgran marks them close-on-exec only once open), and a command
/// another test starts in that moment would hold the file's lock until it exits.
pub fn no_command_starts() -> MutexGuard<'static, ()> {
    STARTING.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Starts `cmd` while no HDF5 file is being opened by this process (see [`no_command_starts`]).
pub fn start(cmd: &mut Command) -> Child {
    let _one_at_a_time = no_command_starts();
    cmd.spawn().unwrap_or_else(|e| panic!("cannot start {cmd:?}: {e}"))
}

/// Runs `cmd` to its end as [`start`] starts it, with its output captured.
pub fn output(cmd: &mut Command) -> Output {
    start(cmd.stdout(Stdio::piped()).stderr(Stdio::piped())).wait_with_output().expect("wait for the command")
}

/// A scratch folder holding `c.toml` = `config`.
pub struct Scratch {
    dir: tempfile::TempDir,
}

impl Scratch {
    pub fn new(config: &str) -> Scratch {
        let dir = tempfile::tempdir().expect("temporary folder");
        std::fs::write(dir.path().join("c.toml"), config).expect("write c.toml");
        Scratch { dir }
    }

    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    /// Runs `vipgran ARGS -q` in the folder.
    pub fn vipgran(&self, args: &[&str]) -> Output {
        output(Command::new(bin()).args(args).arg("-q").current_dir(self.dir.path()))
    }

    /// Runs `vipgran ARGS -q` and asserts it succeeded.
    pub fn ok(&self, args: &[&str]) -> Output {
        let o = self.vipgran(args);
        assert!(o.status.success(), "vipgran {}: {}", args.join(" "), stderr(&o));
        o
    }

    /// Runs `vipgran ARGS -q`, asserts it failed and returns its message.
    pub fn fails(&self, args: &[&str]) -> String {
        let o = self.vipgran(args);
        assert!(!o.status.success(), "vipgran {} should have failed: {}", args.join(" "), stderr(&o));
        stderr(&o)
    }

    /// Starts `vipgran ARGS -q` in the background.
    pub fn spawn(&self, args: &[&str]) -> Running {
        let child = start(
            Command::new(bin())
                .args(args)
                .arg("-q")
                .current_dir(self.dir.path())
                .stdout(Stdio::null())
                .stderr(Stdio::null()),
        );
        Running { child }
    }
}

/// A `vipgran` running in the background, killed (-9) when dropped, also when a test fails.
pub struct Running {
    child: Child,
}

impl Running {
    pub fn id(&self) -> u32 {
        self.child.id()
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        self.child.kill().ok();
        self.child.wait().ok();
    }
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// Waits (up to a minute) until `done` holds, checking every 2 ms.
pub fn wait_until(what: &str, mut done: impl FnMut() -> bool) {
    let t = Instant::now();
    while !done() {
        assert!(t.elapsed() < Duration::from_secs(60), "waited a minute for {what}");
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// The bytes of a file (to show it was left alone).
pub fn bytes(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}
