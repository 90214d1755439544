//! `sweep_prepare`, `sweep_case`, `sweep_collect`: the sweep machinery of `vipgran sweep`
//! for `vipgran.sweep`, which runs the cases locally or as Dask tasks.

use crate::value_error;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};
use sweep::{CaseOutcome, Sweep, SweepSpec};

fn err(e: anyhow::Error) -> PyErr {
    value_error(format!("{e:#}"))
}

/// sweep_prepare(spec, out) -> case names: expands SWEEP.toml (a path, or TOML text with
/// paths relative to the working folder) into `out`'s manifest and case configs.
#[pyfunction]
fn sweep_prepare(spec: &str, out: PathBuf) -> PyResult<Vec<String>> {
    let spec = if !spec.contains('\n') && !spec.contains('=') && Path::new(spec).exists() {
        SweepSpec::from_file(Path::new(spec))
    } else {
        SweepSpec::from_toml(spec, "<sweep>", Path::new("."))
    }
    .map_err(err)?;
    let sweep = Sweep::from_spec(&spec).map_err(err)?;
    sweep.write(&out).map_err(err)?;
    Ok(sweep.cases.into_iter().map(|c| c.name).collect())
}

/// sweep_case(out, k, quiet=True) -> "skipped", "finished", "busy: <holder>" or
/// "failed: <error>": runs case k.
#[pyfunction]
#[pyo3(signature = (out, k, quiet=true))]
fn sweep_case(py: Python<'_>, out: PathBuf, k: usize, quiet: bool) -> PyResult<String> {
    Ok(match py.detach(|| sweep::run_case(&out, k, quiet)).map_err(err)? {
        CaseOutcome::Skipped => "skipped".into(),
        CaseOutcome::Busy { holder } => format!("busy: {holder}"),
        CaseOutcome::Finished { .. } => "finished".into(),
        CaseOutcome::Failed { error, .. } => format!("failed: {error}"),
    })
}

/// sweep_collect(out) -> list of dicts, one per case, with the columns of sweep.csv
/// (parameters as numbers where they are numbers); also writes sweep.csv, sweep.h5, the
/// figures and report.html.
#[pyfunction]
fn sweep_collect<'py>(py: Python<'py>, out: PathBuf) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let c = py.detach(|| sweep::collect(&out)).map_err(err)?;
    c.rows
        .iter()
        .map(|r| {
            let d = PyDict::new(py);
            d.set_item("case", &r.name)?;
            d.set_item("status", &r.status)?;
            for (k, v) in &r.params {
                match v.parse::<f64>() {
                    Ok(x) => d.set_item(k, x)?,
                    Err(_) => d.set_item(k, v.trim_matches('"'))?,
                }
            }
            for (k, v) in &r.metrics {
                d.set_item(k, v)?;
            }
            for (k, v) in &r.seconds {
                d.set_item(format!("seconds {k}"), v)?;
            }
            d.set_item("log", out.join(&r.log).display().to_string())?;
            d.set_item("error", &r.error)?;
            Ok(d)
        })
        .collect()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(sweep_prepare, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_case, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_collect, m)?)?;
    Ok(())
}
