//! `simulate` and `load`: trajectories as dicts of numpy arrays.

use crate::value_error;
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};

/// Reads a whole trajectory.h5 into numpy arrays (a dict).
fn read_trajectory<'py>(py: Python<'py>, path: &Path) -> PyResult<Bound<'py, PyDict>> {
    let (info, time, piston, arrays) = py
        .detach(|| -> formats::Result<_> {
            let r = formats::TrajectoryReader::open(path)?;
            let (f, n) = (r.len(), r.info().n_particles);
            let mut piston = Vec::with_capacity(f * 2);
            let mut arrays: [Vec<f64>; 4] = std::array::from_fn(|_| Vec::with_capacity(f * n * 3));
            for k in 0..f {
                let s = r.snapshot(k)?;
                piston.extend_from_slice(&s.piston_x);
                for (dst, src) in arrays.iter_mut().zip([&s.position, &s.axis, &s.velocity, &s.angular_velocity]) {
                    dst.extend(src.iter().flatten());
                }
            }
            Ok((r.info().clone(), r.times()?, piston, arrays))
        })
        .map_err(value_error)?;
    let (f, n) = (time.len(), info.n_particles);
    let d = PyDict::new(py);
    d.set_item("path", path.display().to_string())?;
    d.set_item("config", info.config_toml)?;
    d.set_item("dt", info.dt_s)?;
    d.set_item("fps", info.fps)?;
    d.set_item("frequency_hz", info.frequency_hz)?;
    d.set_item("time", Array1::from_vec(time).into_pyarray(py))?;
    d.set_item("piston_x", Array2::from_shape_vec((f, 2), piston).map_err(value_error)?.into_pyarray(py))?;
    let names = ["position", "axis", "velocity", "angular_velocity"];
    for (name, a) in names.into_iter().zip(arrays) {
        d.set_item(name, Array3::from_shape_vec((f, n, 3), a).map_err(value_error)?.into_pyarray(py))?;
    }
    Ok(d)
}

/// load(path) -> dict: a trajectory.h5 as numpy arrays.
#[pyfunction]
fn load<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    read_trajectory(py, &path)
}

/// simulate(config, out, resume=False, quiet=True, threads=None) -> dict: runs the simulation
/// into `out` (trajectory.h5) and returns it as numpy arrays. `config` is a path or TOML
/// text; `threads`: None = all cores from 2,000 rods on, else one (bitwise the same frames).
#[pyfunction]
#[pyo3(signature = (config, out, resume=false, quiet=true, threads=None))]
fn simulate<'py>(
    py: Python<'py>,
    config: &str,
    out: PathBuf,
    resume: bool,
    quiet: bool,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg = config::Config::from_path_or_text(config).map_err(value_error)?;
    let opt = pipeline::SimulateOptions { resume, force: !resume, quiet, threads, ..Default::default() };
    py.detach(|| pipeline::simulate_to_file(&cfg, &out, &opt)).map_err(|e| value_error(format!("{e:#}")))?;
    read_trajectory(py, &out)
}

/// check_config(config) -> str: validates a config (path or TOML text), returns it resolved.
#[pyfunction]
fn check_config(config: &str) -> PyResult<String> {
    Ok(config::Config::from_path_or_text(config).map_err(value_error)?.to_toml())
}

/// export(trajectory, out, format, frames=None) -> frames written: the trajectory's frames as
/// OVITO extended XYZ or ParaView VTK files, one per frame (out/frame-000000.xyz, ...).
#[pyfunction]
#[pyo3(signature = (trajectory, out, format, frames=None))]
fn export(py: Python<'_>, trajectory: PathBuf, out: PathBuf, format: &str, frames: Option<&str>) -> PyResult<usize> {
    let format = match format {
        "xyz" => pipeline::ExportFormat::Xyz,
        "vtk" => pipeline::ExportFormat::Vtk,
        other => return Err(value_error(format!("format {other:?}: expected \"xyz\" or \"vtk\""))),
    };
    let reader = formats::TrajectoryReader::open(&trajectory).map_err(value_error)?;
    py.detach(|| pipeline::export_frames(&reader, &out, format, frames, true))
        .map_err(|e| value_error(format!("{e:#}")))
}

/// write_xyz(path, config, time, piston_x, position, axis, velocity, angular_velocity) ->
/// frames written: every frame of a trajectory's arrays in one extended XYZ file.
#[allow(clippy::too_many_arguments)]
#[pyfunction]
fn write_xyz(
    path: PathBuf,
    config: &str,
    time: PyReadonlyArray1<'_, f64>,
    piston_x: PyReadonlyArray2<'_, f64>,
    position: PyReadonlyArray3<'_, f64>,
    axis: PyReadonlyArray3<'_, f64>,
    velocity: PyReadonlyArray3<'_, f64>,
    angular_velocity: PyReadonlyArray3<'_, f64>,
) -> PyResult<usize> {
    let cfg = config::Config::from_toml(config, "Trajectory.config").map_err(value_error)?;
    let (time, piston_x) = (time.as_array(), piston_x.as_array());
    let arrays = [position.as_array(), axis.as_array(), velocity.as_array(), angular_velocity.as_array()];
    let (f, n) = (time.len(), arrays[0].shape()[1]);
    for (a, name) in arrays.iter().zip(["position", "axis", "velocity", "angular_velocity"]) {
        if a.shape() != [f, n, 3] {
            return Err(value_error(format!(
                "{name} is {:?}, expected [{f}, {n}, 3] like time and position",
                a.shape()
            )));
        }
    }
    if piston_x.shape() != [f, 2] {
        return Err(value_error(format!("piston_x is {:?}, expected [{f}, 2]", piston_x.shape())));
    }
    let triples = |a: &numpy::ndarray::ArrayView3<f64>, k: usize| -> Vec<[f64; 3]> {
        (0..n).map(|i| [a[[k, i, 0]], a[[k, i, 1]], a[[k, i, 2]]]).collect()
    };
    let frames = (0..f).map(|k| config::Snapshot {
        time: time[k],
        piston_x: [piston_x[[k, 0]], piston_x[[k, 1]]],
        position: triples(&arrays[0], k),
        axis: triples(&arrays[1], k),
        velocity: triples(&arrays[2], k),
        angular_velocity: triples(&arrays[3], k),
    });
    pipeline::write_xyz_animation(&cfg, frames, &path).map_err(|e| value_error(format!("{e:#}")))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(write_xyz, m)?)?;
    m.add_function(wrap_pyfunction!(export, m)?)?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(check_config, m)?)?;
    Ok(())
}
