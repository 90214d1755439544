//! frames.h5 (docs/model.md, "Contract: files"): `/bottom`, `/front` [F, H, W] uint8 (uint16
//! for 16-bit cameras), one chunk per frame, with the camera as attributes, and `/time`,
//! `/piston_x`.

use crate::error::{open_error, Context};
use crate::h5util::*;
use crate::{CameraFile, FormatError, FrameSource, GrayFrame, RenderedFrom, Result, ViewCamera, SOFTWARE};
use config::View;
use hdf5::{Dataset, File, OpenMode};
use std::path::{Path, PathBuf};

fn write_camera_attrs(ds: &Dataset, c: &CameraFile, v: &ViewCamera) -> hdf5::Result<()> {
    set_attr_f64(ds, "px_per_mm", v.px_per_mm)?;
    set_attr_f64s(ds, "center_px", &v.center_px)?;
    set_attr_f64(ds, "fps", c.fps)?;
    if let Some(f) = c.frequency_hz {
        set_attr_f64(ds, "frequency_hz", f)?;
    }
    if let Some(phase) = c.phase_deg {
        set_attr_f64(ds, "phase_deg", phase)?;
    }
    set_attr_f64(ds, "gap_mm", c.gap_mm)?;
    set_attr_f64(ds, "amplitude_mm", c.amplitude_mm)?;
    set_attr_f64(ds, "width_mm", c.width_mm)?;
    set_attr_f64(ds, "height_mm", c.height_mm)?;
    let mode = toml::Value::try_from(c.mode).map(|v| v.as_str().unwrap_or("mirror").to_string());
    set_attr_str(ds, "mode", &mode.unwrap_or_else(|_| "mirror".into()))
}

fn read_camera_attrs(file: &File, views: &[View]) -> hdf5::Result<CameraFile> {
    let first = file.dataset(views[0].name())?;
    let view = |name: View| -> hdf5::Result<Option<ViewCamera>> {
        if !views.contains(&name) {
            return Ok(None);
        }
        let ds = file.dataset(name.name())?;
        let c = attr_f64s(&ds, "center_px")?;
        let shape = ds.shape();
        if shape.len() != 3 || c.len() != 2 {
            let what = format!("/{name} is {shape:?} with center_px {c:?}: expected [F, H, W] frames and [cx, cy]");
            return Err(hdf5::Error::from(what));
        }
        Ok(Some(ViewCamera {
            px_per_mm: attr_f64(&ds, "px_per_mm")?,
            center_px: [c[0], c[1]],
            width_px: shape[2],
            height_px: shape[1],
        }))
    };
    let mode: config::PistonMode = toml::Value::String(attr_str(&first, "mode")?)
        .try_into()
        .map_err(|e| hdf5::Error::from(format!("mode: {e}")))?;
    Ok(CameraFile {
        fps: attr_f64(&first, "fps")?,
        frequency_hz: attr_f64(&first, "frequency_hz").ok(),
        phase_deg: attr_f64(&first, "phase_deg").ok(),
        gap_mm: attr_f64(&first, "gap_mm")?,
        amplitude_mm: attr_f64(&first, "amplitude_mm")?,
        mode,
        width_mm: attr_f64(&first, "width_mm")?,
        height_mm: attr_f64(&first, "height_mm")?,
        bottom: view(View::Bottom)?,
        front: view(View::Front)?,
    })
}

/// Writes frames.h5 under `NAME.partial`, renamed into place by [`FramesWriter::finish`].
pub struct FramesWriter {
    path: PathBuf,
    tmp: PathBuf,
    file: File,
    views: Vec<(View, Dataset, usize)>,
    bit_depth: u32,
    time: Dataset,
    piston_x: Dataset,
}

impl FramesWriter {
    /// frames.h5 of 8-bit frames of `camera`'s views.
    pub fn create(path: &Path, camera: &CameraFile) -> Result<FramesWriter> {
        FramesWriter::create_with_depth(path, camera, 8)
    }

    /// frames.h5 of `bit_depth` (8 or 16) frames: uint8 or uint16 datasets.
    pub fn create_with_depth(path: &Path, camera: &CameraFile, bit_depth: u32) -> Result<FramesWriter> {
        if bit_depth != 8 && bit_depth != 16 {
            return Err(FormatError::new(path, format!("bit depth {bit_depth}: frames are 8 or 16 bit")));
        }
        crate::create_parent(path)?;
        let tmp = crate::partial_path(path);
        crate::ensure_room(&tmp, 0, "creating the frames")?;
        let file = open_h5(&tmp, OpenMode::Create).at(&tmp, "cannot create")?;
        let build = || -> hdf5::Result<FramesWriter> {
            set_attr_str(&file, "format", "vipgran.frames")?;
            set_attr_str(&file, "software", SOFTWARE)?;
            let mut views = Vec::new();
            for (name, v) in camera.views() {
                let ds = match bit_depth {
                    16 => extendable::<u16>(&file, name.name(), &[v.height_px, v.width_px])?,
                    _ => extendable::<u8>(&file, name.name(), &[v.height_px, v.width_px])?,
                };
                write_camera_attrs(&ds, camera, v)?;
                views.push((name, ds, v.width_px * v.height_px));
            }
            Ok(FramesWriter {
                path: path.to_path_buf(),
                tmp: tmp.clone(),
                time: extendable::<f64>(&file, "time", &[])?,
                piston_x: extendable::<f64>(&file, "piston_x", &[2])?,
                file: file.clone(),
                views,
                bit_depth,
            })
        };
        build().at(&tmp, "cannot lay out frames")
    }

    /// Writes 8-bit frame `k` of `view`.
    pub fn write(&mut self, view: View, k: usize, data: &[u8]) -> Result<()> {
        self.write_pixels(view, k, data, 8)
    }

    /// Writes 16-bit frame `k` of `view` (a file made with bit depth 16).
    pub fn write_u16(&mut self, view: View, k: usize, data: &[u16]) -> Result<()> {
        self.write_pixels(view, k, data, 16)
    }

    fn write_pixels<T: hdf5::H5Type>(&mut self, view: View, k: usize, data: &[T], bits: u32) -> Result<()> {
        if bits != self.bit_depth {
            return Err(FormatError::new(
                &self.tmp,
                format!("frame {k} of {view} is {bits} bit, the file holds {}-bit frames", self.bit_depth),
            ));
        }
        let (_, ds, size) = self
            .views
            .iter()
            .find(|(n, _, _)| *n == view)
            .ok_or_else(|| FormatError::new(&self.tmp, format!("no view {view} in this file")))?;
        if data.len() != *size {
            return Err(FormatError::new(
                &self.tmp,
                format!("frame {k} of {view} has {} pixels, expected {size}", data.len()),
            ));
        }
        let bytes = std::mem::size_of_val(data) as u64;
        crate::ensure_room(&self.tmp, bytes, &format!("frame {k} of {view}"))?;
        write_row(ds, k, data).at(&self.tmp, &format!("cannot write frame {k} of {view}"))
    }

    /// Records the simulation the frames were rendered from, so that a `--truth` can be
    /// checked against it.
    pub fn rendered_from(&mut self, from: &RenderedFrom) -> Result<()> {
        let w = || -> hdf5::Result<()> {
            set_attr_str(&self.file, "simulation_toml", &from.simulation_toml)?;
            set_attr_u64(&self.file, "first_frame", from.first_frame as u64)
        };
        w().at(&self.tmp, "cannot write the simulation it was rendered from")
    }

    /// Records the time and piston faces of frame `k`.
    pub fn write_time(&mut self, k: usize, time: f64, piston_x: [f64; 2]) -> Result<()> {
        let w = || -> hdf5::Result<()> {
            write_row(&self.time, k, &[time])?;
            write_row(&self.piston_x, k, &piston_x)
        };
        w().at(&self.tmp, &format!("cannot write time of frame {k}"))
    }

    /// Flushes HDF5's buffers to the `.partial` file (it is renamed into place only by
    /// [`FramesWriter::finish`]).
    pub fn flush(&self) -> Result<()> {
        self.file.flush().at(&self.tmp, "cannot flush")
    }

    /// Closes the file and renames it into place.
    pub fn finish(self) -> Result<()> {
        self.file.flush().at(&self.tmp, "cannot flush")?;
        drop(self.views);
        drop(self.time);
        drop(self.piston_x);
        self.file.close().at(&self.tmp, "cannot close")?;
        std::fs::rename(&self.tmp, &self.path).at(&self.path, "cannot rename into place")
    }
}

/// Reads frames.h5.
pub struct FramesH5 {
    path: PathBuf,
    camera: CameraFile,
    rendered_from: Option<RenderedFrom>,
    views: Vec<(View, Dataset)>,
    frames: usize,
}

impl FramesH5 {
    /// Opens frames.h5 with `camera`, or the camera stored in its attributes when `None`;
    /// each view's dataset must be `[frames, height_px, width_px]`.
    pub fn open(path: &Path, camera: Option<CameraFile>) -> Result<FramesH5> {
        let file = open_h5(path, OpenMode::Read).map_err(|e| open_error(path, e, "cannot open as HDF5"))?;
        let present: Vec<View> = View::ALL.into_iter().filter(|v| file.link_exists(v.name())).collect();
        if present.is_empty() {
            return Err(FormatError::new(path, "holds neither /bottom nor /front"));
        }
        let camera = match camera {
            Some(c) => c,
            None => read_camera_attrs(&file, &present).at(path, "camera attributes")?,
        };
        let mut views = Vec::new();
        let mut frames = usize::MAX;
        for (name, v) in camera.views() {
            let ds = file.dataset(name.name()).at(path, &format!("camera names view {name}"))?;
            let s = ds.shape();
            if s.len() != 3 || s[1] != v.height_px || s[2] != v.width_px {
                return Err(FormatError::new(
                    path,
                    format!("/{name} is {s:?}, the camera says [F, {}, {}]", v.height_px, v.width_px),
                ));
            }
            frames = frames.min(s[0]);
            views.push((name, ds));
        }
        let rendered_from = attr_str(&file, "simulation_toml").ok().map(|simulation_toml| RenderedFrom {
            simulation_toml,
            first_frame: attr_u64(&file, "first_frame").unwrap_or(0) as usize,
        });
        Ok(FramesH5 { path: path.to_path_buf(), camera, rendered_from, views, frames })
    }
}

impl FrameSource for FramesH5 {
    fn name(&self) -> String {
        self.path.display().to_string()
    }

    fn camera(&self) -> &CameraFile {
        &self.camera
    }

    fn len(&self) -> usize {
        self.frames
    }

    fn rendered_from(&self) -> Option<&RenderedFrom> {
        self.rendered_from.as_ref()
    }

    fn read(&self, view: View, k: usize) -> Result<GrayFrame> {
        let (_, ds) = self
            .views
            .iter()
            .find(|(n, _)| *n == view)
            .ok_or_else(|| FormatError::new(&self.path, format!("no view {view}")))?;
        if k >= self.frames {
            return Err(FormatError::new(&self.path, format!("frame {k} of {view} out of range (0..{})", self.frames)));
        }
        let s = ds.shape();
        let what = || format!("cannot read frame {k} of {view}");
        let bytes = ds.dtype().map(|t| t.size()).at(&self.path, &what())?;
        Ok(match bytes {
            2 => GrayFrame::gray16(s[2], s[1], read_row::<u16>(ds, k).at(&self.path, &what())?),
            _ => GrayFrame::gray8(s[2], s[1], read_row::<u8>(ds, k).at(&self.path, &what())?),
        })
    }
}
