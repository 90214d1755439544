//! Drawing into memory, PNG encoding and atomic file writes shared by every figure.

use crate::{font, Error};
use image::{codecs::png::PngEncoder, ExtendedColorType, ImageEncoder};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// What a drawing closure returns: plotters' errors are boxed and reported as text.
pub(crate) type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// The root drawing area every figure draws on.
pub(crate) type Root<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Largest figure side accepted, in pixels.
const MAX_SIDE: u32 = 16384;

/// Draw a `size` figure on white with `draw`, encode it as PNG and write it atomically to `path`.
pub(crate) fn render_png(path: &Path, size: (u32, u32), draw: impl FnOnce(&Root) -> DrawResult) -> Result<(), Error> {
    let (w, h) = size;
    if w < 64 || h < 64 || w > MAX_SIDE || h > MAX_SIDE {
        return Err(Error::invalid(path, format!("figure size {w} x {h} px is outside 64..={MAX_SIDE} px per side")));
    }
    font::register().map_err(|message| Error::Draw { path: path.to_path_buf(), message })?;
    let mut pixels = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        let drawn = draw(&root).and_then(|()| root.present().map_err(|e| e.into()));
        drawn.map_err(|e| Error::Draw { path: path.to_path_buf(), message: e.to_string() })?;
    }
    let mut png = Vec::new();
    PngEncoder::new(&mut png)
        .write_image(&pixels, w, h, ExtendedColorType::Rgb8)
        .map_err(|cause| Error::Encode { path: path.to_path_buf(), cause })?;
    write_atomic(path, &png)
}

/// Write `bytes` to a temporary file beside `path`, flush it to disk and rename it into place.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let io = |action, cause| Error::Io { path: path.to_path_buf(), action, cause };
    let name = path.file_name().ok_or_else(|| Error::invalid(path, "the output path names no file"))?.to_string_lossy();
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = dir.join(format!(".{name}.{}.{n}.tmp", std::process::id()));
    let written = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|()| f.sync_all()))
        .map_err(|e| io("write a temporary file", e))
        .and_then(|()| std::fs::rename(&tmp, path).map_err(|e| io("rename the temporary file into place", e)));
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// A text style of the embedded font at `size` px.
pub(crate) fn text(size: f64) -> TextStyle<'static> {
    (font::FAMILY, size).into_font().into()
}

/// Smallest and largest finite value, widened when they coincide; `None` when none is finite.
pub(crate) fn finite_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if lo > hi {
        return None;
    }
    if lo == hi {
        let pad = if lo == 0.0 { 1.0 } else { lo.abs() * 0.05 };
        return Some((lo - pad, hi + pad));
    }
    Some((lo, hi))
}

/// A tick label: the value rounded to nine decimals, without trailing zeros ("-25", "2.5").
pub(crate) fn tick(v: f64) -> String {
    let r = (v * 1e9).round() / 1e9;
    format!("{}", if r == 0.0 { 0.0 } else { r })
}

/// The area below a title drawn at the top of `root`, clear of the image's upper edge.
pub(crate) fn titled<'a>(root: &Root<'a>, title: &str, size: f64) -> Result<Root<'a>, Box<dyn std::error::Error>> {
    Ok(root.margin(8, 0, 0, 0).titled(title, text(size))?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(-25.0), "-25");
        assert_eq!(tick(2.5), "2.5");
        assert_eq!(tick(0.1 + 0.2), "0.3");
        assert_eq!(tick(-0.0), "0");
    }

    #[test]
    fn finite_range_skips_nan_and_widens_constants() {
        assert_eq!(finite_range([3.0, f64::NAN, -1.0, f64::INFINITY]), Some((-1.0, 3.0)));
        assert_eq!(finite_range([f64::NAN]), None);
        assert_eq!(finite_range([0.0, 0.0]), Some((-1.0, 1.0)));
        assert_eq!(finite_range([2.0]), Some((1.9, 2.1)));
    }

    #[test]
    fn too_small_figure_is_rejected() {
        let err = render_png(Path::new("/nonexistent/x.png"), (10, 500), |_| Ok(())).unwrap_err();
        assert!(err.to_string().contains("/nonexistent/x.png: figure size 10 x 500"), "{err}");
    }
}
