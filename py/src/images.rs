//! `render` (the synthetic camera) and `shadow_density` on numpy arrays.

use crate::value_error;
use config::{Config, Snapshot};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn triples(a: &PyReadonlyArray2<'_, f64>, name: &str) -> PyResult<Vec<[f64; 3]>> {
    let a = a.as_array();
    if a.ncols() != 3 {
        return Err(value_error(format!("{name} must be [N, 3], got {:?}", a.shape())));
    }
    Ok(a.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

/// render_snapshot(config, time, piston_x, position, axis, velocity, angular_velocity, frame,
/// view, overrides) -> [H, W] uint8: one frame as the back-lit camera sees it.
#[allow(clippy::too_many_arguments)]
#[pyfunction]
fn render_snapshot<'py>(
    py: Python<'py>,
    config: &str,
    time: f64,
    piston_x: [f64; 2],
    position: PyReadonlyArray2<'py, f64>,
    axis: PyReadonlyArray2<'py, f64>,
    velocity: PyReadonlyArray2<'py, f64>,
    angular_velocity: PyReadonlyArray2<'py, f64>,
    frame: u64,
    view: &str,
    overrides: Vec<String>,
) -> PyResult<Bound<'py, PyArray2<u8>>> {
    let cfg = Config::from_path_or_text(config).and_then(|c| c.with_overrides(&overrides)).map_err(value_error)?;
    let view: render::View = view.parse().map_err(value_error)?;
    let snap = Snapshot {
        time,
        piston_x,
        position: triples(&position, "position")?,
        axis: triples(&axis, "axis")?,
        velocity: triples(&velocity, "velocity")?,
        angular_velocity: triples(&angular_velocity, "angular_velocity")?,
    };
    let r = pipeline::renderers(&cfg, &[view]).remove(0);
    let f = py.detach(|| r.render(&snap, frame));
    Ok(Array2::from_shape_vec((f.height, f.width), f.data).map_err(value_error)?.into_pyarray(py))
}

/// shadow_density(frames [F, H, W] uint8 or uint16, camera_toml, view, overrides, length_mm,
/// diameter_mm) -> dict of [P, S] arrays: the shadow-density profiles of one view (16-bit
/// frames thresholded at 16 bit).
#[pyfunction]
fn shadow_density<'py>(
    py: Python<'py>,
    frames: &Bound<'py, PyAny>,
    camera_toml: &str,
    view: &str,
    overrides: Vec<String>,
    length_mm: f64,
    diameter_mm: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let camera: formats::CameraFile = toml::from_str(camera_toml).map_err(|e| value_error(format!("camera: {e}")))?;
    let cfg = Config::default().with_overrides(&overrides).map_err(value_error)?;
    let views = [view.parse::<config::View>().map_err(value_error)?];
    let mut s = pipeline::DensityStreams::new(&camera, &views, &cfg.density, length_mm, diameter_mm)
        .map_err(|e| value_error(format!("{e:#}")))?;
    if let Ok(a) = frames.extract::<PyReadonlyArray3<'py, u8>>() {
        add_frames(py, &mut s, &a)?;
    } else if let Ok(a) = frames.extract::<PyReadonlyArray3<'py, u16>>() {
        add_frames(py, &mut s, &a)?;
    } else {
        return Err(value_error("frames must be a [F, H, W] uint8 or uint16 array"));
    }
    let r = s.finish(Vec::new()).map_err(|e| value_error(format!("{e:#}")))?;
    let v = &r.views[0];
    let d = PyDict::new(py);
    let mat = |m: &Vec<Vec<f64>>| -> PyResult<Bound<'py, PyArray2<f64>>> {
        let cols = m.first().map_or(0, |r| r.len());
        Ok(Array2::from_shape_vec((m.len(), cols), m.concat()).map_err(value_error)?.into_pyarray(py))
    };
    d.set_item("x_mm", v.density.x_mm.clone().into_pyarray(py))?;
    d.set_item("edges_mm", v.density.edges_mm.clone().into_pyarray(py))?;
    d.set_item("density", mat(&v.density.density)?)?;
    d.set_item("density_std", mat(&v.density.density_std)?)?;
    d.set_item("count", mat(&v.density.count)?)?;
    d.set_item("density_linear", mat(&v.linear.density)?)?;
    d.set_item("density_overlap", mat(&v.overlap.density)?)?;
    d.set_item("single_area_px", v.density.single_area_px)?;
    Ok(d)
}

/// Adds every frame of `frames` to view 0 of `s`, outside the GIL.
fn add_frames<T: density::Pixel + numpy::Element>(
    py: Python<'_>,
    s: &mut pipeline::DensityStreams,
    frames: &PyReadonlyArray3<'_, T>,
) -> PyResult<()> {
    let a = frames.as_array();
    let (f, h, w) = a.dim();
    let data: std::borrow::Cow<[T]> = match frames.as_slice() {
        Ok(s) => s.into(),
        Err(_) => a.iter().copied().collect::<Vec<T>>().into(),
    };
    py.detach(|| -> anyhow::Result<()> {
        for k in 0..f {
            s.add(0, k, &data[k * h * w..(k + 1) * h * w], w, h)?;
        }
        Ok(())
    })
    .map_err(|e| value_error(format!("{e:#}")))
}

/// camera_toml(config, views) -> str: the camera.toml of a simulation config's cameras.
#[pyfunction]
fn camera_toml(config: &str, views: Vec<String>) -> PyResult<String> {
    let cfg = Config::from_path_or_text(config).map_err(value_error)?;
    let views: Vec<config::View> = views.iter().map(|v| v.parse()).collect::<Result<_, _>>().map_err(value_error)?;
    toml::to_string(&formats::CameraFile::from_config(&cfg, &views)).map_err(value_error)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(camera_toml, m)?)?;
    m.add_function(wrap_pyfunction!(render_snapshot, m)?)?;
    m.add_function(wrap_pyfunction!(shadow_density, m)?)?;
    Ok(())
}
