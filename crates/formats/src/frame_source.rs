//! One way to read footage, whether it is frames.h5 or a folder of images with camera.toml.

use crate::{CameraFile, FramesH5, ImageFolder, Result};
use std::path::Path;

/// An 8-bit grey frame, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct GrayFrame {
    pub width: usize,
    pub height: usize,
    pub data: Vec<u8>,
}

/// The simulation synthetic footage was rendered from.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderedFrom {
    /// The simulation part of the trajectory's configuration (`Config::simulation_toml`).
    pub simulation_toml: String,
    /// The trajectory frame that became frame 0 of the footage.
    pub first_frame: usize,
}

/// Footage: numbered frames of one or two views with their camera.
pub trait FrameSource: Send + Sync {
    /// Where the frames come from (for messages).
    fn name(&self) -> String;
    fn camera(&self) -> &CameraFile;
    /// Frames per view.
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Frame `k` of `view` ("bottom" or "front").
    fn read(&self, view: &str, k: usize) -> Result<GrayFrame>;
    /// The simulation the footage was rendered from, when it says (frames.h5 written by
    /// `vipgran render` or `run`); `None` for real footage.
    fn rendered_from(&self) -> Option<&RenderedFrom> {
        None
    }
    /// The views present.
    fn views(&self) -> Vec<String> {
        self.camera().views().into_iter().map(|(n, _)| n.to_string()).collect()
    }
}

/// Opens frames.h5, an image folder, or TIFF stacks (a `.tif` file, or a folder holding
/// `bottom.tif` / `front.tif`); `camera` overrides the camera stored with the frames (a
/// folder's default is `camera.toml` inside it).
pub fn open_frames(path: &Path, camera: Option<&Path>) -> Result<Box<dyn FrameSource>> {
    open_footage(path, camera.map(CameraFile::load).transpose()?)
}

/// [`open_frames`] with the camera itself (`None`: the one stored with the frames).
pub fn open_footage(path: &Path, camera: Option<CameraFile>) -> Result<Box<dyn FrameSource>> {
    let holds_stacks = path.is_dir() && ["bottom", "front"].iter().any(|v| crate::stack_file(path, v).is_some());
    if crate::is_stack_file(path) || holds_stacks {
        Ok(Box::new(crate::TiffStack::open(path, camera)?))
    } else if path.is_dir() {
        Ok(Box::new(ImageFolder::open(path, camera)?))
    } else {
        Ok(Box::new(FramesH5::open(path, camera)?))
    }
}
