//! `good_features`, `lk`, `track_sparse`: cv2.goodFeaturesToTrack / calcOpticalFlowPyrLK
//! semantics and PyTrx's forward-backward tracking, on uint8 numpy images.

use crate::value_error;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tracking::{CornerParams, Equalization, GrayImage, LkParams, SparseParams};

/// A read-only 2-D uint8 array as a grey image (copied only if not C-contiguous).
pub(crate) fn gray<'a>(
    a: &'a PyReadonlyArray2<'a, u8>,
    name: &str,
) -> PyResult<(std::borrow::Cow<'a, [u8]>, usize, usize)> {
    let (h, w) = a.as_array().dim();
    let data = match a.as_slice() {
        Ok(s) => std::borrow::Cow::Borrowed(s),
        Err(_) => std::borrow::Cow::Owned(a.as_array().iter().copied().collect()),
    };
    if w == 0 || h == 0 {
        return Err(value_error(format!("{name} is empty")));
    }
    Ok((data, w, h))
}

/// An optional mask buffer (from [`gray`]) as an image view.
fn mask_image<'a>(
    m: &'a Option<(std::borrow::Cow<'_, [u8]>, usize, usize)>,
) -> Result<Option<GrayImage<'a>>, tracking::TrackingError> {
    m.as_ref().map(|(d, w, h)| GrayImage::new(d, *w, *h)).transpose()
}

fn points_array<'py>(py: Python<'py>, p: &[[f32; 2]]) -> Bound<'py, PyArray2<f32>> {
    Array2::from_shape_vec((p.len(), 2), p.iter().flatten().copied().collect()).expect("K x 2").into_pyarray(py)
}

fn equalization(e: Option<&str>) -> PyResult<Option<Equalization>> {
    match e {
        None | Some("none") => Ok(None),
        Some("pil") | Some("pytrx") => Ok(Some(Equalization::Pil)),
        Some("opencv") | Some("cv2") => Ok(Some(Equalization::OpenCv)),
        Some(o) => Err(value_error(format!("equalize must be None, 'pil' or 'opencv', got {o:?}"))),
    }
}

/// good_features(img, max_corners=50000, quality=0.1, min_distance=5.0, block_size=3, mask=None)
/// -> [K, 2] float32 (x, y): Shi-Tomasi corners as cv2.goodFeaturesToTrack.
#[pyfunction]
#[pyo3(signature = (img, max_corners=50000, quality=0.1, min_distance=5.0, block_size=3, mask=None))]
fn good_features<'py>(
    py: Python<'py>,
    img: PyReadonlyArray2<'py, u8>,
    max_corners: usize,
    quality: f64,
    min_distance: f64,
    block_size: usize,
    mask: Option<PyReadonlyArray2<'py, u8>>,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let (data, w, h) = gray(&img, "img")?;
    let m = mask.as_ref().map(|m| gray(m, "mask")).transpose()?;
    let params = CornerParams { max_corners, quality, min_distance, block_size };
    let pts = py
        .detach(|| {
            let im = GrayImage::new(&data, w, h)?;
            let mk = mask_image(&m)?;
            tracking::good_features(im, &params, mk)
        })
        .map_err(value_error)?;
    Ok(points_array(py, &pts))
}

fn points_from(p: &PyReadonlyArray2<'_, f32>) -> PyResult<Vec<[f32; 2]>> {
    let a = p.as_array();
    if a.ncols() != 2 {
        return Err(value_error(format!("points must be [K, 2], got {:?}", a.shape())));
    }
    Ok(a.rows().into_iter().map(|r| [r[0], r[1]]).collect())
}

/// lk's points [K, 2], status [K] and error [K], as cv2.calcOpticalFlowPyrLK returns them.
type LkArrays<'py> = (Bound<'py, PyArray2<f32>>, Bound<'py, PyArray1<u8>>, Bound<'py, PyArray1<f32>>);

/// lk(img0, img1, points, window_px=30, max_level=2, iterations=10, eps=0.03, min_eig=1e-4)
/// -> (points1 [K, 2] float32, status [K] uint8, error [K] float32), as cv2.calcOpticalFlowPyrLK.
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (img0, img1, points, window_px=30, max_level=2, iterations=10, eps=0.03, min_eig=1e-4))]
fn lk<'py>(
    py: Python<'py>,
    img0: PyReadonlyArray2<'py, u8>,
    img1: PyReadonlyArray2<'py, u8>,
    points: PyReadonlyArray2<'py, f32>,
    window_px: usize,
    max_level: usize,
    iterations: usize,
    eps: f64,
    min_eig: f64,
) -> PyResult<LkArrays<'py>> {
    let (a, w, h) = gray(&img0, "img0")?;
    let (b, w1, h1) = gray(&img1, "img1")?;
    let pts = points_from(&points)?;
    let params = LkParams { window_px, max_level, iterations, eps, min_eig };
    let r = py
        .detach(|| tracking::lk(GrayImage::new(&a, w, h)?, GrayImage::new(&b, w1, h1)?, &pts, &params))
        .map_err(value_error)?;
    let status: Vec<u8> = r.status.iter().map(|&s| s as u8).collect();
    Ok((points_array(py, &r.points), status.into_pyarray(py), r.error.into_pyarray(py)))
}

/// track_sparse(img0, img1, window_px=30, backtrack_px=10.0, max_level=2, iterations=10,
/// eps=0.03, min_eig=1e-4, max_corners=50000, quality=0.1, min_distance=5.0, block_size=3,
/// equalize=None, mask=None) -> {"p0", "p1": [K, 2], "backtrack_error": [K]} of the kept points.
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (img0, img1, window_px=30, backtrack_px=10.0, max_level=2, iterations=10, eps=0.03, min_eig=1e-4, max_corners=50000, quality=0.1, min_distance=5.0, block_size=3, equalize=None, mask=None))]
fn track_sparse<'py>(
    py: Python<'py>,
    img0: PyReadonlyArray2<'py, u8>,
    img1: PyReadonlyArray2<'py, u8>,
    window_px: usize,
    backtrack_px: f32,
    max_level: usize,
    iterations: usize,
    eps: f64,
    min_eig: f64,
    max_corners: usize,
    quality: f64,
    min_distance: f64,
    block_size: usize,
    equalize: Option<&str>,
    mask: Option<PyReadonlyArray2<'py, u8>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (a, w, h) = gray(&img0, "img0")?;
    let (b, w1, h1) = gray(&img1, "img1")?;
    let m = mask.as_ref().map(|m| gray(m, "mask")).transpose()?;
    let params = SparseParams {
        corners: CornerParams { max_corners, quality, min_distance, block_size },
        lk: LkParams { window_px, max_level, iterations, eps, min_eig },
        backtrack_px,
        equalization: equalization(equalize)?,
    };
    let t = py
        .detach(|| {
            let mk = mask_image(&m)?;
            tracking::track_sparse(GrayImage::new(&a, w, h)?, GrayImage::new(&b, w1, h1)?, mk, &params)
        })
        .map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("p0", points_array(py, &t.p0))?;
    d.set_item("p1", points_array(py, &t.p1))?;
    d.set_item("backtrack_error", t.backtrack_error.into_pyarray(py))?;
    Ok(d)
}

/// track_dense(img0, img1, grid_px=20, template_px=10, search_px=50, min_correlation=0.8,
/// min_peak_ratio=1.0, mask=None) -> {"p0", "p1": [K, 2], "correlation", "peak_ratio": [K]}:
/// grid cross-correlation (PyTrx calcDenseVelocity without its half-pixel bias, with full
/// windows and a sub-pixel Gaussian peak fit).
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (img0, img1, grid_px=20, template_px=10, search_px=50, min_correlation=0.8, min_peak_ratio=1.0, mask=None))]
fn track_dense<'py>(
    py: Python<'py>,
    img0: PyReadonlyArray2<'py, u8>,
    img1: PyReadonlyArray2<'py, u8>,
    grid_px: usize,
    template_px: usize,
    search_px: usize,
    min_correlation: f32,
    min_peak_ratio: f32,
    mask: Option<PyReadonlyArray2<'py, u8>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (a, w, h) = gray(&img0, "img0")?;
    let (b, w1, h1) = gray(&img1, "img1")?;
    let m = mask.as_ref().map(|m| gray(m, "mask")).transpose()?;
    let params = tracking::DenseParams { grid_px, template_px, search_px, min_correlation, min_peak_ratio };
    let t = py
        .detach(|| {
            let mk = mask_image(&m)?;
            tracking::track_dense(GrayImage::new(&a, w, h)?, GrayImage::new(&b, w1, h1)?, mk, &params)
        })
        .map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("p0", points_array(py, &t.p0))?;
    d.set_item("p1", points_array(py, &t.p1))?;
    d.set_item("correlation", t.correlation.into_pyarray(py))?;
    d.set_item("peak_ratio", t.peak_ratio.into_pyarray(py))?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(track_dense, m)?)?;
    m.add_function(wrap_pyfunction!(good_features, m)?)?;
    m.add_function(wrap_pyfunction!(lk, m)?)?;
    m.add_function(wrap_pyfunction!(track_sparse, m)?)?;
    Ok(())
}
