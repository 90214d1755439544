//! Small HDF5 helpers: files kept from child processes, attributes by name, and
//! frame-extendable datasets (one chunk per frame).

use hdf5::types::VarLenUnicode;
use hdf5::{Dataset, File, H5Type, Location, OpenMode};
use hdf5::{Hyperslab, SliceOrIndex};
use ndarray::{ArrayViewD, IxDyn};

/// Opens or creates an HDF5 file whose descriptor child processes do not inherit. HDF5 opens
/// without `O_CLOEXEC`, so a process started while the file is open (a sweep's runs, a
/// script's next command) would hold the file's lock until it exits, and a later writer of the
/// same path would be refused as if another run were still writing it.
pub fn open_h5(path: &std::path::Path, mode: OpenMode) -> hdf5::Result<File> {
    let file = File::open_as(path, mode)?;
    hdf5::sync::sync(|| {
        let mut handle: *mut std::ffi::c_void = std::ptr::null_mut();
        // SAFETY: the default (sec2) driver's handle is a pointer to the file's descriptor,
        // valid while `file` is open; another driver gives no handle and is left as it is.
        unsafe {
            if hdf5_sys::h5f::H5Fget_vfd_handle(file.id(), hdf5_sys::h5p::H5P_DEFAULT, &mut handle) >= 0
                && !handle.is_null()
            {
                let fd = *(handle as *const libc::c_int);
                libc::fcntl(fd, libc::F_SETFD, libc::fcntl(fd, libc::F_GETFD) | libc::FD_CLOEXEC);
            }
        }
    });
    Ok(file)
}

pub fn set_attr_f64(loc: &Location, name: &str, v: f64) -> hdf5::Result<()> {
    if loc.attr(name).is_err() {
        loc.new_attr::<f64>().shape(()).create(name)?;
    }
    loc.attr(name)?.as_writer().write_scalar(&v)
}

pub fn set_attr_u64(loc: &Location, name: &str, v: u64) -> hdf5::Result<()> {
    if loc.attr(name).is_err() {
        loc.new_attr::<u64>().shape(()).create(name)?;
    }
    loc.attr(name)?.as_writer().write_scalar(&v)
}

pub fn set_attr_str(loc: &Location, name: &str, v: &str) -> hdf5::Result<()> {
    if loc.attr(name).is_ok() {
        loc.delete_attr(name)?;
    }
    let s: VarLenUnicode = v.parse().map_err(|e| hdf5::Error::from(format!("{e:?}")))?;
    loc.new_attr::<VarLenUnicode>().shape(()).create(name)?.as_writer().write_scalar(&s)
}

pub fn set_attr_f64s(loc: &Location, name: &str, v: &[f64]) -> hdf5::Result<()> {
    if loc.attr(name).is_ok() {
        loc.delete_attr(name)?;
    }
    loc.new_attr_builder().with_data(v).create(name).map(|_| ())
}

pub fn attr_f64(loc: &Location, name: &str) -> hdf5::Result<f64> {
    loc.attr(name)?.as_reader().read_scalar()
}

pub fn attr_u64(loc: &Location, name: &str) -> hdf5::Result<u64> {
    loc.attr(name)?.as_reader().read_scalar()
}

pub fn attr_str(loc: &Location, name: &str) -> hdf5::Result<String> {
    let s: VarLenUnicode = loc.attr(name)?.as_reader().read_scalar()?;
    Ok(s.as_str().to_string())
}

pub fn attr_f64s(loc: &Location, name: &str) -> hdf5::Result<Vec<f64>> {
    loc.attr(name)?.as_reader().read_raw()
}

/// A dataset of shape [0.., tail...] chunked one frame at a time.
pub fn extendable<T: H5Type>(group: &hdf5::Group, name: &str, tail: &[usize]) -> hdf5::Result<Dataset> {
    let mut chunk = vec![1usize];
    chunk.extend_from_slice(tail);
    let mut shape: Vec<hdf5::Extent> = vec![(0..).into()];
    shape.extend(tail.iter().map(|&n| hdf5::Extent::from(n)));
    group.new_dataset::<T>().chunk(chunk).shape(shape).create(name)
}

/// The hyperslab of row `k` of an `ndim`-dimensional dataset.
fn row(k: usize, ndim: usize) -> Hyperslab {
    let mut sel = vec![SliceOrIndex::from(k..k + 1)];
    sel.extend((1..ndim).map(|_| SliceOrIndex::from(..)));
    Hyperslab::from(sel)
}

/// Writes `data` (one frame's worth, row-major) as row `k`, growing the dataset if needed.
pub fn write_row<T: H5Type>(ds: &Dataset, k: usize, data: &[T]) -> hdf5::Result<()> {
    let mut shape = ds.shape();
    if shape[0] <= k {
        shape[0] = k + 1;
        ds.resize(shape.clone())?;
    }
    let mut one = shape.clone();
    one[0] = 1;
    let view = ArrayViewD::from_shape(IxDyn(&one), data)
        .map_err(|e| hdf5::Error::from(format!("row {k} of {}: {e}", ds.name())))?;
    ds.write_slice(&view, row(k, shape.len()))
}

/// Reads row `k` (one frame) as a flat vector.
pub fn read_row<T: H5Type>(ds: &Dataset, k: usize) -> hdf5::Result<Vec<T>> {
    let a: ndarray::ArrayD<T> = ds.read_slice(row(k, ds.ndim()))?;
    Ok(a.into_raw_vec_and_offset().0)
}

/// Shrinks (or grows) the leading dimension to `n` rows.
pub fn set_rows(ds: &Dataset, n: usize) -> hdf5::Result<()> {
    let mut shape = ds.shape();
    shape[0] = n;
    ds.resize(shape)
}
