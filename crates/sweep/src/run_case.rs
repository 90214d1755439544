//! Running one case: locked (its folder is a run folder: one process at a time), idempotent
//! (a case whose metrics.json comes from its config is skipped), resumable (`vipgran run` resumes a killed simulation and reuses finished
//! stages), and recorded in `cases/<name>/status.json` (state, error, seconds).

use crate::cases::Sweep;
use anyhow::{bail, Result};
use config::Config;
use pipeline::{run_pipeline, RunOptions};
use std::path::Path;
use std::time::Instant;

/// What [`run_case`] did.
#[derive(Debug, Clone, PartialEq)]
pub enum CaseOutcome {
    /// Already finished with this config: nothing was run.
    Skipped,
    /// Another process is running it (its folder is locked): nothing was run.
    Busy {
        /// The lock's error message, naming the process that holds it.
        holder: String,
    },
    /// The case ran to completion.
    Finished {
        /// Wall-clock time of the run, s.
        seconds: f64,
    },
    /// The run returned an error or panicked; recorded in the case's status.json.
    Failed {
        /// Wall-clock time until the failure, s.
        seconds: f64,
        /// The run's error chain, or `panic: <message>`.
        error: String,
    },
}

/// Whether `case_dir` holds a complete run of `cfg`: its metrics.json parses and records
/// this configuration.
pub(crate) fn is_finished(case_dir: &Path, cfg: &Config) -> bool {
    let Ok(text) = std::fs::read_to_string(case_dir.join("metrics.json")) else { return false };
    let Ok(m) = serde_json::from_str::<serde_json::Value>(&text) else { return false };
    m["config_toml"].as_str().and_then(|t| Config::from_toml(t, "metrics.json").ok()).is_some_and(|c| &c == cfg)
}

fn write_status(case_dir: &Path, status: &serde_json::Value) -> Result<()> {
    Ok(formats::write_then_rename(&case_dir.join("status.json"), serde_json::to_string_pretty(status)?.as_bytes())?)
}

/// Runs case `k` of the sweep in `dir` (`vipgran sweep DIR --case K`, one Slurm array task).
/// A failing run is recorded in its status.json and returned as [`CaseOutcome::Failed`];
/// an error is returned only when the sweep folder itself is unusable.
pub fn run_case(dir: &Path, k: usize, quiet: bool) -> Result<CaseOutcome> {
    let sweep = Sweep::read(dir)?;
    let n = sweep.cases.len();
    let Some(case) = sweep.cases.get(k) else {
        bail!("{}: no case {k} (the sweep has {n} cases, numbered from 0)", dir.display())
    };
    let case_dir = Sweep::case_dir(dir, &case.name);
    let _lock = match pipeline::lock_run_folder(&case_dir) {
        Ok(lock) => lock,
        Err(e) if e.downcast_ref::<pipeline::FolderInUse>().is_some() => {
            return Ok(CaseOutcome::Busy { holder: format!("{e:#}") })
        }
        Err(e) => return Err(e),
    };
    if is_finished(&case_dir, &case.config) {
        return Ok(CaseOutcome::Skipped);
    }
    write_status(
        &case_dir,
        &serde_json::json!({"status": "running", "host": pipeline::host(), "pid": std::process::id()}),
    )?;
    let t = Instant::now();
    let opt = RunOptions { keep_frames: false, calibrate: false, quiet };
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run_pipeline(&case.config, &case_dir, &opt)));
    let seconds = t.elapsed().as_secs_f64();
    let error = match result {
        Ok(Ok(_)) => None,
        Ok(Err(e)) => Some(format!("{e:#}")),
        Err(p) => Some(format!(
            "panic: {}",
            p.downcast_ref::<String>().map(String::as_str).or(p.downcast_ref::<&str>().copied()).unwrap_or("?")
        )),
    };
    let status = match &error {
        None => serde_json::json!({"status": "ok", "seconds": seconds}),
        Some(e) => serde_json::json!({"status": "failed", "seconds": seconds, "error": e}),
    };
    write_status(&case_dir, &status)?;
    Ok(match error {
        None => CaseOutcome::Finished { seconds },
        Some(error) => CaseOutcome::Failed { seconds, error },
    })
}
