//! Real footage as multi-page TIFF stacks, one file per view: `FOLDER/bottom.tif` and/or
//! `FOLDER/front.tif` (or `.tiff`) with `FOLDER/camera.toml`, or one stack file as the bottom
//! view with its camera given. Pages are 8- or 16-bit grey (16-bit scaled by 1/257, as image
//! folders are read); a page that cannot be read, or of another size than the camera's, is an
//! error naming the file and the page.

use crate::error::Context;
use crate::{CameraFile, FormatError, FrameSource, GrayFrame, Result};
use config::View;
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use tiff::decoder::{Decoder, DecodingResult};

/// Whether `path` names a TIFF file (a stack of one view).
pub fn is_stack_file(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("tif") || e.eq_ignore_ascii_case("tiff"))
}

/// The stack file of `view` in `dir`, if there is one.
pub fn stack_file(dir: &Path, view: View) -> Option<PathBuf> {
    ["tif", "tiff", "TIF", "TIFF"].iter().map(|e| dir.join(format!("{view}.{e}"))).find(|p| p.is_file())
}

/// One view's stack: the decoder (pages are read one at a time) and its page count.
struct Stack {
    view: View,
    path: PathBuf,
    decoder: Mutex<Decoder<BufReader<File>>>,
    pages: usize,
}

/// Footage in TIFF stacks.
pub struct TiffStack {
    name: String,
    camera: CameraFile,
    stacks: Vec<Stack>,
    frames: usize,
}

fn page_error(path: &Path, page: usize, e: impl std::fmt::Display) -> FormatError {
    FormatError::new(path, format!("page {page}: {e}"))
}

impl TiffStack {
    /// `path`: a folder with `bottom.tif` / `front.tif` (camera default `camera.toml` in it),
    /// or one stack file (the bottom view; camera default `camera.toml` beside it).
    pub fn open(path: &Path, camera: Option<CameraFile>) -> Result<TiffStack> {
        let dir =
            if path.is_dir() { path.to_path_buf() } else { path.parent().unwrap_or(Path::new(".")).to_path_buf() };
        let camera = CameraFile::given_or_in(camera, &dir, path)?;
        let mut stacks = Vec::new();
        for (view, _) in camera.views() {
            let file = if path.is_dir() {
                stack_file(path, view).ok_or_else(|| {
                    FormatError::new(path, format!("the camera has a {view} view but there is no {view}.tif"))
                })?
            } else if view == View::Bottom {
                path.to_path_buf()
            } else {
                return Err(FormatError::new(path, format!("one stack file is one view; the camera also has {view}")));
            };
            let reader = BufReader::new(File::open(&file).at(&file, "cannot open")?);
            let mut decoder = Decoder::new(reader).map_err(|e| page_error(&file, 0, e))?;
            let mut pages = 1;
            while decoder.more_images() {
                decoder.next_image().map_err(|e| page_error(&file, pages, e))?;
                pages += 1;
            }
            stacks.push(Stack { view, path: file, decoder: Mutex::new(decoder), pages });
        }
        let frames = stacks.iter().map(|s| s.pages).min().unwrap_or(0);
        Ok(TiffStack { name: path.display().to_string(), camera, stacks, frames })
    }
}

impl FrameSource for TiffStack {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn camera(&self) -> &CameraFile {
        &self.camera
    }

    fn len(&self) -> usize {
        self.frames
    }

    fn read(&self, view: View, k: usize) -> Result<GrayFrame> {
        let s = self
            .stacks
            .iter()
            .find(|s| s.view == view)
            .ok_or_else(|| FormatError::new(&self.name, format!("no view {view}")))?;
        if k >= s.pages {
            return Err(FormatError::new(&s.path, format!("page {k} out of range ({} pages)", s.pages)));
        }
        let v = self.camera.view(view).expect("view listed by camera");
        let mut d = s.decoder.lock().unwrap_or_else(|p| p.into_inner());
        d.seek_to_image(k).map_err(|e| page_error(&s.path, k, e))?;
        let (w, h) = d.dimensions().map_err(|e| page_error(&s.path, k, e))?;
        if (w as usize, h as usize) != (v.width_px, v.height_px) {
            return Err(page_error(
                &s.path,
                k,
                format!("is {w}x{h} px, camera.toml says {}x{}", v.width_px, v.height_px),
            ));
        }
        let (w, h) = (v.width_px, v.height_px);
        let frame = match d.read_image().map_err(|e| page_error(&s.path, k, e))? {
            DecodingResult::U8(data) if data.len() == w * h => GrayFrame::gray8(w, h, data),
            DecodingResult::U16(data) if data.len() == w * h => GrayFrame::gray16(w, h, data),
            DecodingResult::U8(_) | DecodingResult::U16(_) => {
                return Err(page_error(&s.path, k, "is not one grey channel"))
            }
            _ => return Err(page_error(&s.path, k, "is not 8- or 16-bit grey")),
        };
        Ok(frame)
    }
}
