//! One way to read footage, whether it is frames.h5 or a folder of images with camera.toml.

use crate::{CameraFile, FramesH5, ImageFolder, Result, Stretch};
use config::View;
use std::path::Path;

/// A grey frame, row-major, at the bit depth it was stored with: the density analysis
/// thresholds it as it is; the tracker and the piston finder take it as 8 bit
/// ([`GrayFrame::to_u8`]).
#[derive(Debug, Clone, PartialEq)]
pub struct GrayFrame {
    /// Image width, px.
    pub width: usize,
    /// Image height, px.
    pub height: usize,
    /// The `width` x `height` grey values, row-major.
    pub pixels: Pixels,
}

/// The grey values of a frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Pixels {
    /// 8-bit grey levels, 0..=255.
    U8(Vec<u8>),
    /// 16-bit grey levels, 0..=65535 (docs/footage-16-bit.md).
    U16(Vec<u16>),
}

impl GrayFrame {
    /// An 8-bit frame; `data.len()` is not checked against `width` x `height`.
    pub fn gray8(width: usize, height: usize, data: Vec<u8>) -> GrayFrame {
        GrayFrame { width, height, pixels: Pixels::U8(data) }
    }

    /// A 16-bit frame; `data.len()` is not checked against `width` x `height`.
    pub fn gray16(width: usize, height: usize, data: Vec<u16>) -> GrayFrame {
        GrayFrame { width, height, pixels: Pixels::U16(data) }
    }

    /// 8 or 16.
    pub fn bit_depth(&self) -> u32 {
        match self.pixels {
            Pixels::U8(_) => 8,
            Pixels::U16(_) => 16,
        }
    }

    /// The frame as 8 bit: an 8-bit frame as it is, a 16-bit one through `stretch`, the
    /// recording's (a whole-frame stretch when `None`).
    pub fn to_u8(&self, stretch: Option<&Stretch>) -> std::borrow::Cow<'_, [u8]> {
        match &self.pixels {
            Pixels::U8(d) => std::borrow::Cow::Borrowed(d),
            Pixels::U16(d) => {
                let s = stretch.copied().unwrap_or_else(|| Stretch::of_frames(&[d]));
                std::borrow::Cow::Owned(s.apply(d))
            }
        }
    }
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
    /// The camera of the footage: given with it, or stored with or beside the frames.
    fn camera(&self) -> &CameraFile;
    /// Frames per view.
    fn len(&self) -> usize;
    /// Whether the footage has no frames.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Frame `k` of `view`.
    fn read(&self, view: View, k: usize) -> Result<GrayFrame>;
    /// The simulation the footage was rendered from, when it says (frames.h5 written by
    /// `vipgran render` or `run`); `None` for real footage.
    fn rendered_from(&self) -> Option<&RenderedFrom> {
        None
    }
    /// The views present.
    fn views(&self) -> Vec<View> {
        self.camera().views().into_iter().map(|(v, _)| v).collect()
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
    let holds_stacks = path.is_dir() && View::ALL.into_iter().any(|v| crate::stack_file(path, v).is_some());
    if crate::is_stack_file(path) || holds_stacks {
        Ok(Box::new(crate::TiffStack::open(path, camera)?))
    } else if path.is_dir() {
        Ok(Box::new(ImageFolder::open(path, camera)?))
    } else {
        Ok(Box::new(FramesH5::open(path, camera)?))
    }
}
