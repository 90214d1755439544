//! Inputs checked before they are used: a trajectory is complete (unless
//! `--allow-incomplete`), and a `--truth` is the simulation the frames were rendered from.

use anyhow::{bail, Result};
use formats::{FrameSource, TrajectoryReader};
use std::collections::BTreeMap;
use std::path::Path;

/// Opens a trajectory, refusing one whose simulation did not finish unless `allow_incomplete`.
pub fn open_trajectory(path: &Path, allow_incomplete: bool) -> Result<TrajectoryReader> {
    let r = TrajectoryReader::open(path)?;
    if !r.is_complete() && !allow_incomplete {
        let asked = r.config().map(|c| c.run.frames.to_string()).unwrap_or_else(|_| "?".into());
        bail!(
            "{}: the simulation did not finish (it holds {} of {asked} frames; was it stopped?): continue it with \
             `vipgran simulate CONFIG -o {} --resume`, or pass --allow-incomplete to use the frames it has",
            path.display(),
            r.len(),
            path.display()
        );
    }
    Ok(r)
}

/// Refuses a `--truth` that is not the simulation `source` was rendered from (when the
/// footage records it: frames.h5 written by `vipgran render` or `run`).
pub fn check_truth_matches(source: &dyn FrameSource, truth: &TrajectoryReader) -> Result<()> {
    let Some(from) = source.rendered_from() else { return Ok(()) };
    let differ = differences(&from.simulation_toml, &truth.config()?.simulation_toml());
    if !differ.is_empty() {
        let shown: Vec<&str> = differ.iter().take(6).map(|s| s.as_str()).collect();
        bail!(
            "--truth {} is not the simulation {} was rendered from; they differ in {}{}: give the trajectory the \
             frames were rendered from",
            truth.path().display(),
            source.name(),
            shown.join(", "),
            if differ.len() > shown.len() {
                format!(" and {} more keys", differ.len() - shown.len())
            } else {
                String::new()
            }
        );
    }
    if from.first_frame != 0 {
        bail!(
            "{} was rendered from frame {} of its trajectory on (`render --frames`), but the truth is compared from \
             frame 0: render from frame 0 to compare with --truth",
            source.name(),
            from.first_frame
        );
    }
    Ok(())
}

/// The keys whose values differ between two TOML documents, as `key: a (frames) vs b (truth)`.
fn differences(frames: &str, truth: &str) -> Vec<String> {
    let (a, b) = (flat(frames), flat(truth));
    let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    let show = |v: Option<&String>| v.cloned().unwrap_or_else(|| "(none)".into());
    keys.into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .map(|k| format!("{k} = {} (frames) vs {} (truth)", show(a.get(k)), show(b.get(k))))
        .collect()
}

/// A TOML document as dotted keys and their values.
fn flat(text: &str) -> BTreeMap<String, String> {
    fn walk(prefix: &str, t: &toml::Table, out: &mut BTreeMap<String, String>) {
        for (k, v) in t {
            let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
            match v {
                toml::Value::Table(sub) => walk(&key, sub, out),
                other => {
                    out.insert(key, other.to_string());
                }
            }
        }
    }
    let mut out = BTreeMap::new();
    if let Ok(t) = text.parse::<toml::Table>() {
        walk("", &t, &mut out);
    }
    out
}
