//! The `vipgran._vipgran` extension module: a thin pyo3 layer over vipgran's crates, numpy
//! in and out, releasing the GIL during long calls. The Python package `vipgran` wraps it.

mod images;
mod profiles;
mod rods;
mod sweep;
mod tracking;
mod trajectory;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Turns any displayable error into a Python ValueError with its message.
pub(crate) fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

#[pymodule]
fn _vipgran(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("DEFAULT_CONFIG", config::DEFAULT_TOML)?;
    trajectory::register(m)?;
    tracking::register(m)?;
    images::register(m)?;
    profiles::register(m)?;
    rods::register(m)?;
    sweep::register(m)?;
    Ok(())
}
