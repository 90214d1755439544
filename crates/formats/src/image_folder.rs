//! Real footage: a folder of PNG/TIFF/BMP/JPEG frames sorted by name (8 or 16 bit, colour
//! converted to grey), with camera.toml; two views as sub-folders `bottom/` and `front/`.

use crate::error::Context;
use crate::{CameraFile, FormatError, FrameSource, GrayFrame, Result};
use config::View;
use std::path::{Path, PathBuf};

const EXTENSIONS: [&str; 6] = ["png", "tif", "tiff", "bmp", "jpg", "jpeg"];

/// The PNG/TIFF/BMP/JPEG files in `dir`, sorted by name.
pub fn list_images(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .at(dir, "cannot list")?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
        })
        .collect();
    files.sort();
    Ok(files)
}

/// A folder of frames.
pub struct ImageFolder {
    dir: PathBuf,
    camera: CameraFile,
    views: Vec<(View, Vec<PathBuf>)>,
    frames: usize,
}

impl ImageFolder {
    /// `camera` defaults to `dir/camera.toml`.
    pub fn open(dir: &Path, camera: Option<CameraFile>) -> Result<ImageFolder> {
        let camera = CameraFile::given_or_in(camera, dir, dir)?;
        let names: Vec<View> = camera.views().into_iter().map(|(v, _)| v).collect();
        let mut views = Vec::new();
        for name in &names {
            let sub = dir.join(name.name());
            let files = if sub.is_dir() {
                list_images(&sub)?
            } else if names.len() == 1 {
                list_images(dir)?
            } else {
                return Err(FormatError::new(dir, format!("camera has two views but there is no {name}/ folder")));
            };
            if files.is_empty() {
                let d = if sub.is_dir() { sub } else { dir.to_path_buf() };
                return Err(FormatError::new(d, "holds no PNG/TIFF/BMP/JPEG frames"));
            }
            views.push((*name, files));
        }
        let frames = views.iter().map(|(_, f)| f.len()).min().unwrap_or(0);
        Ok(ImageFolder { dir: dir.to_path_buf(), camera, views, frames })
    }
}

/// Decodes an image file to grey at its own depth: 16-bit images (grey or colour) as 16 bit,
/// all others as 8 bit (colour by luma).
pub fn read_gray(path: &Path) -> Result<GrayFrame> {
    let img = image::ImageReader::open(path)
        .at(path, "cannot open")?
        .with_guessed_format()
        .at(path, "cannot read")?
        .decode()
        .at(path, "corrupt or unsupported image")?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    let sixteen = img.color().bits_per_pixel() / u16::from(img.color().channel_count()) == 16;
    Ok(match sixteen {
        true => GrayFrame::gray16(w, h, img.to_luma16().into_raw()),
        false => GrayFrame::gray8(w, h, img.to_luma8().into_raw()),
    })
}

impl FrameSource for ImageFolder {
    fn name(&self) -> String {
        self.dir.display().to_string()
    }

    fn camera(&self) -> &CameraFile {
        &self.camera
    }

    fn len(&self) -> usize {
        self.frames
    }

    fn read(&self, view: View, k: usize) -> Result<GrayFrame> {
        let (_, files) = self
            .views
            .iter()
            .find(|(n, _)| *n == view)
            .ok_or_else(|| FormatError::new(&self.dir, format!("no view {view}")))?;
        let path =
            files.get(k).ok_or_else(|| FormatError::new(&self.dir, format!("frame {k} of {view} out of range")))?;
        let f = read_gray(path)?;
        let v = self.camera.view(view).expect("view listed by camera");
        if f.width != v.width_px || f.height != v.height_px {
            return Err(FormatError::new(
                path,
                format!("is {}x{} px, camera.toml says {}x{} (frame {k})", f.width, f.height, v.width_px, v.height_px),
            ));
        }
        Ok(f)
    }
}
