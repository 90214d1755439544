//! `vipgran sweep` as a user runs it: a local sweep of four tiny cases, a rerun that skips
//! them, a failing case that does not stop the others, `collect` on a half-finished sweep,
//! errors naming the bad key, and the same sweep as a job array on a real Slurm (started
//! by scripts/slurm-local.sh in CI; skipped with a message where no Slurm answers).

use e2e::stderr;
use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_vipgran");

/// Four cases of 10 or 20 rods, two seeds, 2 periods on 256 x 225 cameras.
const TINY: &str = "seeds = [1, 2]\n\n[base.run]\nframes = 120\nwarmup_periods = 1\n\n\
[base.camera.bottom]\nwidth_px = 256\nheight_px = 225\npx_per_mm = 5.0\n\n\
[base.camera.front]\nwidth_px = 256\nheight_px = 225\npx_per_mm = 5.0\n\n\
[grid]\n\"particles.count\" = [10, 20]\n";

const NAMES: [&str; 4] = ["count=10,seed=1", "count=10,seed=2", "count=20,seed=1", "count=20,seed=2"];

fn vipgran(dir: &Path, args: &[&str]) -> Output {
    e2e::output(Command::new(BIN).args(args).current_dir(dir))
}

/// sweep.csv as rows of cells, without the columns that differ between runs (times, logs).
fn table(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut rows: Vec<Vec<String>> = Vec::new();
    for line in text.lines() {
        // Case names hold commas and are quoted; no other field here is.
        let mut cells = Vec::new();
        let mut rest = line;
        while !rest.is_empty() {
            if let Some(r) = rest.strip_prefix('"') {
                let end = r.find('"').unwrap();
                cells.push(r[..end].to_string());
                rest = r[end + 1..].strip_prefix(',').unwrap_or("");
            } else {
                let end = rest.find(',').unwrap_or(rest.len());
                cells.push(rest[..end].to_string());
                rest = rest.get(end + 1..).unwrap_or("");
            }
        }
        rows.push(cells);
    }
    let keep: Vec<usize> =
        (0..rows[0].len()).filter(|&i| !rows[0][i].starts_with("seconds") && rows[0][i] != "log").collect();
    rows.iter().map(|r| keep.iter().map(|&i| r.get(i).cloned().unwrap_or_default()).collect()).collect()
}

fn column<'a>(t: &'a [Vec<String>], name: &str) -> Vec<&'a str> {
    let i = t[0].iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name} in {:?}", t[0]));
    t[1..].iter().map(|r| r[i].as_str()).collect()
}

#[test]
fn local_sweep_runs_every_case_skips_finished_ones_and_collects() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("tiny.toml"), TINY).unwrap();
    let dry = vipgran(d, &["sweep", "tiny.toml", "-o", "out", "--dry-run"]);
    assert!(dry.status.success(), "{}", stderr(&dry));
    for (k, name) in NAMES.iter().enumerate() {
        assert!(String::from_utf8_lossy(&dry.stdout).contains(&format!("case {k}: {name}")));
    }
    assert!(!d.join("out").exists(), "--dry-run wrote the sweep folder");

    let o = vipgran(d, &["sweep", "tiny.toml", "-o", "out", "-q", "--jobs", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = table(&d.join("out/sweep.csv"));
    assert_eq!(column(&t, "case"), NAMES);
    assert_eq!(column(&t, "status"), ["ok"; 4]);
    assert_eq!(column(&t, "particles.count"), ["10", "10", "20", "20"]);
    assert_eq!(column(&t, "seed"), ["1", "2", "1", "2"]);
    for (name, l1) in NAMES.iter().zip(column(&t, "density.both_density.l1_frame45")) {
        let m: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(d.join("out/cases").join(name).join("metrics.json")).unwrap(),
        )
        .unwrap();
        let v: f64 = l1.parse().unwrap();
        assert_eq!(v, m["accuracy"]["density"]["both_density"]["l1_frame45"].as_f64().unwrap(), "{name}");
        assert!(v > 0.0 && v < 0.5, "{name}: density L1 {v}");
        let cfg = std::fs::read_to_string(d.join("out/cases").join(name).join("config.toml")).unwrap();
        assert!(cfg.contains(&format!("count = {}", &name[6..8])), "{name}: {cfg}");
    }
    // Seeds differ, so do the ensembles.
    let l1 = column(&t, "density.both_density.l1_frame45");
    assert_ne!(l1[0], l1[1]);
    for f in [
        "sweep.h5",
        "report.html",
        "figures/density.png",
        "figures/et_frame35.png",
        "figures/accuracy_particles_count.png",
    ] {
        assert!(d.join("out").join(f).exists(), "{f} missing");
    }
    let report = std::fs::read_to_string(d.join("out/report.html")).unwrap();
    assert!(report.contains("<a href=\"cases/count=20,seed=2/report.html\">"), "report links the cases");

    // A second sweep skips the finished cases: no metrics.json is rewritten.
    let stamp = |name: &str| {
        std::fs::metadata(d.join("out/cases").join(name).join("metrics.json")).unwrap().modified().unwrap()
    };
    let before: Vec<_> = NAMES.iter().map(|n| stamp(n)).collect();
    let t0 = Instant::now();
    let again = vipgran(d, &["sweep", "out", "-q"]);
    assert!(again.status.success(), "{}", stderr(&again));
    assert!(t0.elapsed() < Duration::from_secs(5), "rerun took {:?}", t0.elapsed());
    assert_eq!(NAMES.iter().map(|n| stamp(n)).collect::<Vec<_>>(), before);
    assert_eq!(table(&d.join("out/sweep.csv")), t);

    // collect on a half-finished sweep lists the missing case and does not fail.
    std::fs::remove_file(d.join("out/cases").join(NAMES[3]).join("metrics.json")).unwrap();
    let c = vipgran(d, &["sweep", "collect", "out"]);
    assert!(c.status.success(), "{}", stderr(&c));
    assert!(stderr(&c).contains("3 finished, 0 failed, 0 running, 1 missing"), "{}", stderr(&c));
    assert_eq!(column(&table(&d.join("out/sweep.csv")), "status"), ["ok", "ok", "ok", "missing"]);

    // A case whose folder another process holds is not run, and its status is left alone.
    let case3 = d.join("out/cases").join(NAMES[3]);
    let status = std::fs::read_to_string(case3.join("status.json")).unwrap();
    let held = pipeline::lock_run_folder(&case3).unwrap();
    let busy = vipgran(d, &["sweep", "out", "--case", "3", "-q"]);
    assert!(!busy.status.success() && stderr(&busy).contains("case 3 was not run"), "{}", stderr(&busy));
    assert!(stderr(&busy).contains("in use by another"), "{}", stderr(&busy));
    assert_eq!(std::fs::read_to_string(case3.join("status.json")).unwrap(), status);
    assert!(!case3.join("metrics.json").exists());
    drop(held);
    // A case folder whose lock file cannot be opened is an error that says so, not "busy".
    std::fs::remove_file(case3.join(".lock")).unwrap();
    std::fs::create_dir(case3.join(".lock")).unwrap();
    let broken = vipgran(d, &["sweep", "out", "--case", "3", "-q"]);
    assert!(!broken.status.success() && stderr(&broken).contains("cannot open"), "{}", stderr(&broken));
    assert!(!stderr(&broken).contains("in use by another"), "{}", stderr(&broken));
    std::fs::remove_dir(case3.join(".lock")).unwrap();
    let rerun = vipgran(d, &["sweep", "out", "--case", "3", "-q"]);
    assert!(rerun.status.success(), "{}", stderr(&rerun));
    assert!(case3.join("metrics.json").exists());
}

#[test]
fn a_failing_case_is_recorded_and_the_others_finish() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("tiny.toml"), TINY.replace("seeds = [1, 2]", "seeds = [1]")).unwrap();
    // The first case cannot create its trajectory: a folder is in the way.
    std::fs::create_dir_all(d.join("out/cases/count=10,seed=1/trajectory.h5/x")).unwrap();
    let o = vipgran(d, &["sweep", "tiny.toml", "-o", "out", "-q"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("1 case(s) failed"), "{}", stderr(&o));
    let t = table(&d.join("out/sweep.csv"));
    assert_eq!(column(&t, "status"), ["failed", "ok"]);
    assert!(column(&t, "error")[0].contains("trajectory.h5"), "{:?}", column(&t, "error"));
    assert!(d.join("out/cases/count=20,seed=1/metrics.json").exists());
}

#[test]
fn bad_sweeps_name_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases = [
        ("[grid]\n\"particles.cuont\" = [1, 2]\n", "particles.cuont"),
        ("[grid]\n\"particles.count\" = []\n", "grid key `particles.count` has no values"),
        ("[grid]\n\"particles.count\" = 5\n", "needs a list of values"),
        ("seeds = [1]\n", "nothing to sweep"),
        ("sedes = [1, 2]\n", "unknown key `sedes`"),
        ("base = \"missing.toml\"\n[grid]\n\"particles.count\" = [1, 2]\n", "missing.toml"),
        ("[grid]\n\"particles.count\" = [10, 10]\n", "two cases are both named count=10"),
    ];
    for (text, expected) in cases {
        std::fs::write(d.join("bad.toml"), text).unwrap();
        let o = vipgran(d, &["sweep", "bad.toml", "-o", "out"]);
        assert!(!o.status.success(), "{text} was accepted");
        assert!(stderr(&o).contains(expected), "{text}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    }
    let o = vipgran(d, &["sweep", "collect", "nowhere"]);
    assert!(!o.status.success() && stderr(&o).contains("not a sweep folder"), "{}", stderr(&o));
}

/// Whether a Slurm controller answers (SLURM_CONF from scripts/slurm-local.sh, or the
/// system's own configuration).
fn slurm_answers() -> bool {
    Command::new("sinfo").arg("-h").output().is_ok_and(|o| o.status.success() && !o.stdout.is_empty())
}

/// Waits until Slurm job `id` has left the queue.
fn wait_for(id: &str) {
    let t = Instant::now();
    loop {
        let q = Command::new("squeue").args(["-h", "-j", id]).output().unwrap();
        if String::from_utf8_lossy(&q.stdout).trim().is_empty() {
            return;
        }
        assert!(t.elapsed() < Duration::from_secs(600), "job {id} still queued after 10 minutes");
        std::thread::sleep(Duration::from_millis(500));
    }
}

#[test]
fn slurm_array_gives_the_local_table_and_skips_finished_cases() {
    if !slurm_answers() {
        eprintln!("skipped: no Slurm controller answers sinfo (CI starts one with scripts/slurm-local.sh)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("tiny.toml"), TINY).unwrap();
    let local = vipgran(d, &["sweep", "tiny.toml", "-o", "local", "-q"]);
    assert!(local.status.success(), "{}", stderr(&local));

    let submit = vipgran(d, &["sweep", "tiny.toml", "-o", "slurm", "--slurm", "--submit", "--jobs", "2", "-q"]);
    assert!(submit.status.success(), "{}", stderr(&submit));
    let id = String::from_utf8_lossy(&submit.stdout).trim().to_string();
    assert!(id.parse::<u64>().is_ok(), "job id {id:?}");
    let script = std::fs::read_to_string(d.join("slurm/sweep.sbatch")).unwrap();
    assert!(script.contains("#SBATCH --array=0-3%2"), "{script}");
    wait_for(&id);
    let c = vipgran(d, &["sweep", "collect", "slurm"]);
    assert!(c.status.success(), "{}", stderr(&c));
    assert!(stderr(&c).contains("4 finished"), "{}", stderr(&c));
    // Seeded runs: the array's table is the local one, value for value.
    assert_eq!(table(&d.join("slurm/sweep.csv")), table(&d.join("local/sweep.csv")));

    // A second submission finds every case finished.
    let again = vipgran(d, &["sweep", "slurm", "--slurm", "--submit", "-q"]);
    assert!(again.status.success(), "{}", stderr(&again));
    wait_for(String::from_utf8_lossy(&again.stdout).trim());
    for k in 0..4 {
        let log = std::fs::read_to_string(d.join(format!("slurm/logs/case-{k}.log"))).unwrap();
        assert!(log.contains("finished before, skipped"), "case {k}: {log}");
    }
}
