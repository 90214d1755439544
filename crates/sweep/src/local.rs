//! A sweep on this machine: up to `jobs` cases at once, each a child process running
//! `vipgran sweep DIR --case K` (the same entry point as a Slurm array task), its output in
//! `DIR/logs/case-K.log`; the cores are shared out (RAYON_NUM_THREADS = cores / jobs).

use crate::cases::Sweep;
use crate::run_case::is_finished;
use anyhow::{Context, Result};
use std::path::Path;
use std::process::{Child, Command, Stdio};

/// Runs every unfinished case of the sweep in `dir` with `program` (the vipgran binary), at
/// most `jobs` at once. Returns, per case, whether it finished (skipped cases count as
/// finished); a failed case does not stop the others.
pub fn run_local(dir: &Path, program: &Path, jobs: usize, quiet: bool) -> Result<Vec<bool>> {
    let sweep = Sweep::read(dir)?;
    let jobs = jobs.max(1);
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    let threads = (cores / jobs).max(1).to_string();
    let bar = pipeline::progress::bar(sweep.cases.len() as u64, "cases", quiet);
    bar.set_prefix("sweep");
    let mut ok = vec![false; sweep.cases.len()];
    let mut running: Vec<(usize, Child)> = Vec::new();
    let mut pending: Vec<usize> = Vec::new();
    for (k, c) in sweep.cases.iter().enumerate() {
        if is_finished(&Sweep::case_dir(dir, &c.name), &c.config) {
            ok[k] = true;
            bar.inc(1);
        } else {
            pending.push(k);
        }
    }
    pending.reverse();
    while !pending.is_empty() || !running.is_empty() {
        while running.len() < jobs {
            let Some(k) = pending.pop() else { break };
            let log_path = Sweep::log_path(dir, k);
            let log =
                std::fs::File::create(&log_path).with_context(|| format!("cannot create {}", log_path.display()))?;
            let child = Command::new(program)
                .arg("sweep")
                .arg(dir)
                .arg("--case")
                .arg(k.to_string())
                .arg("--quiet")
                .env("RAYON_NUM_THREADS", std::env::var("RAYON_NUM_THREADS").unwrap_or(threads.clone()))
                .stdin(Stdio::null())
                .stdout(log.try_clone()?)
                .stderr(log)
                .spawn()
                .with_context(|| format!("cannot start {}", program.display()))?;
            running.push((k, child));
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
        let mut i = 0;
        while i < running.len() {
            if let Some(status) = running[i].1.try_wait()? {
                let (k, _) = running.swap_remove(i);
                ok[k] = status.success();
                bar.set_message(format!("{}: {}", sweep.cases[k].name, if ok[k] { "done" } else { "failed" }));
                bar.inc(1);
            } else {
                i += 1;
            }
        }
    }
    bar.finish_and_clear();
    Ok(ok)
}
