//! `run`, `load_profiles`, `truth_profiles`, `velocity_profiles`: whole analyses as dicts of
//! numpy arrays.

use crate::value_error;
use config::{Config, View};
use formats::{CameraFile, FrameSource, GrayFrame};
use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{IntoPyArray, PyReadonlyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

fn err(e: anyhow::Error) -> PyErr {
    value_error(format!("{e:#}"))
}

/// [P][S] rows as a 2-D numpy array.
fn matrix<'py>(py: Python<'py>, m: &[Vec<f64>]) -> PyResult<Bound<'py, PyAny>> {
    let cols = m.first().map_or(0, |r| r.len());
    Ok(ArrayD::from_shape_vec(IxDyn(&[m.len(), cols]), m.concat()).map_err(value_error)?.into_pyarray(py).into_any())
}

/// run(config, out, keep_frames, calibrate, quiet) -> metrics JSON text: the end-to-end pipeline.
#[pyfunction]
#[pyo3(signature = (config, out, keep_frames=false, calibrate=false, quiet=true))]
fn run(
    py: Python<'_>,
    config: Option<&str>,
    out: PathBuf,
    keep_frames: bool,
    calibrate: bool,
    quiet: bool,
) -> PyResult<String> {
    let cfg = match config {
        Some(c) => Config::from_path_or_text(c).map_err(value_error)?,
        None => Config::embedded_default(),
    };
    let opt = pipeline::RunOptions { keep_frames, calibrate, quiet };
    let _lock = pipeline::lock_run_folder(&out).map_err(err)?;
    let m = py.detach(|| pipeline::run_pipeline(&cfg, &out, &opt)).map_err(err)?;
    Ok(m.to_string())
}

/// load_profiles(path) -> (arrays, attrs): every dataset of profiles.h5 / density.h5 /
/// velocity.h5 by its path ("bottom/density"), and the root attributes.
#[pyfunction]
fn load_profiles<'py>(py: Python<'py>, path: PathBuf) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let p = py.detach(|| formats::read_profiles(&path)).map_err(value_error)?;
    let arrays = PyDict::new(py);
    for (name, (shape, data)) in p.arrays {
        arrays.set_item(name, ArrayD::from_shape_vec(IxDyn(&shape), data).map_err(value_error)?.into_pyarray(py))?;
    }
    let attrs = PyDict::new(py);
    for (name, a) in p.attrs {
        match a {
            formats::Attr::Number(v) => attrs.set_item(name, v)?,
            formats::Attr::Text(s) => attrs.set_item(name, s)?,
        }
    }
    Ok((arrays, attrs))
}

/// truth_profiles(trajectory_path, overrides) -> dict: ground-truth density and velocity
/// profiles with the analysis' slices (bottom camera) and phase bins.
#[pyfunction]
fn truth_profiles<'py>(py: Python<'py>, trajectory: PathBuf, overrides: Vec<String>) -> PyResult<Bound<'py, PyDict>> {
    let t = py
        .detach(|| -> anyhow::Result<pipeline::Truth> {
            let r = formats::TrajectoryReader::open(&trajectory)?;
            let cfg = r.config()?.with_overrides(&overrides)?;
            pipeline::truth_of_trajectory(&r, pipeline::config_slice_edges(&cfg)?, 0..r.len(), true)
        })
        .map_err(err)?;
    let d = PyDict::new(py);
    d.set_item("x_mm", t.density.x_mm.clone().into_pyarray(py))?;
    d.set_item("edges_mm", t.density.edges_mm.clone().into_pyarray(py))?;
    for (name, m) in t.named() {
        d.set_item(name, matrix(py, m)?)?;
    }
    d.set_item("et", matrix(py, &t.velocity.et())?)?;
    Ok(d)
}

/// Frames of one view held in memory, as a frame source.
struct ArrayFrames {
    camera: CameraFile,
    view: View,
    data: Vec<u8>,
    frames: usize,
    width: usize,
    height: usize,
}

impl FrameSource for ArrayFrames {
    fn name(&self) -> String {
        "numpy frames".into()
    }
    fn camera(&self) -> &CameraFile {
        &self.camera
    }
    fn len(&self) -> usize {
        self.frames
    }
    fn views(&self) -> Vec<View> {
        vec![self.view]
    }
    fn read(&self, _view: View, k: usize) -> formats::Result<GrayFrame> {
        let n = self.width * self.height;
        Ok(GrayFrame::gray8(self.width, self.height, self.data[k * n..(k + 1) * n].to_vec()))
    }
}

/// velocity_profiles(frames [F, H, W] uint8, camera_toml, view, overrides) -> dict of [P, S]:
/// every consecutive pair tracked with `[velocity] mode` (sparse by default; rods mode adds
/// `omega2`, `omega_count`), binned by phase and x slice.
#[pyfunction]
fn velocity_profiles<'py>(
    py: Python<'py>,
    frames: PyReadonlyArray3<'py, u8>,
    camera_toml: &str,
    view: &str,
    overrides: Vec<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let camera: CameraFile = toml::from_str(camera_toml).map_err(|e| value_error(format!("camera: {e}")))?;
    let view: View = view.parse().map_err(value_error)?;
    let cfg = Config::default().with_overrides(&overrides).map_err(value_error)?;
    let (f, h, w) = frames.as_array().dim();
    let v = camera.require(view).map_err(value_error)?;
    if (v.width_px, v.height_px) != (w, h) {
        return Err(value_error(format!(
            "frames are {w}x{h} px, the camera's {view} view {}x{}",
            v.width_px, v.height_px
        )));
    }
    let src = ArrayFrames {
        camera: camera.only(view),
        view,
        data: frames.as_array().iter().copied().collect(),
        frames: f,
        width: w,
        height: h,
    };
    let r = py
        .detach(|| -> anyhow::Result<_> {
            let edges = pipeline::slice_grid(&src.camera, view, &cfg.density)?.edges_mm();
            pipeline::velocity_of_source(&src, &cfg, edges, true)
        })
        .map_err(err)?;
    let v = &r.views[0].p;
    let d = PyDict::new(py);
    d.set_item("x_mm", v.x_mm.clone().into_pyarray(py))?;
    d.set_item("count", matrix(py, &pipeline::counts(&v.count))?)?;
    for (name, m) in pipeline::velocity_named(v) {
        d.set_item(name, matrix(py, m)?)?;
    }
    if let Some(rods) = &r.rods {
        d.set_item("omega2", matrix(py, &rods.rotation[0].omega2)?)?;
        d.set_item("omega_count", matrix(py, &pipeline::counts(&rods.rotation[0].count))?)?;
    }
    d.set_item("pairs", r.pairs)?;
    d.set_item("features", r.features)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(load_profiles, m)?)?;
    m.add_function(wrap_pyfunction!(truth_profiles, m)?)?;
    m.add_function(wrap_pyfunction!(velocity_profiles, m)?)?;
    Ok(())
}
