//! vipgran's files, read and written the same way by every stage: trajectory.h5 (the
//! simulation, written incrementally with a resumable checkpoint), frames.h5 and folders of
//! images with a camera.toml (synthetic and real footage alike), profiles.h5, and the staging
//! that commits a run's results together.

#![warn(missing_docs)]

mod camera_file;
mod disk_space;
mod error;
mod export;
mod frame_source;
mod frames_h5;
mod h5util;
mod image_folder;
mod profiles_h5;
mod profiles_read;
mod staging;
mod stretch;
mod tiff_stack;
mod trajectory;

pub use camera_file::{CameraFile, ViewCamera};
pub use config::{Checkpoint, View};
pub use disk_space::{ensure_room, free_bytes};
pub use error::FormatError;
pub use export::{quaternion_from_z, vtk_frame, xyz_frame, RodSize};
pub use frame_source::{open_footage, open_frames, FrameSource, GrayFrame, Pixels, RenderedFrom};
pub use frames_h5::{FramesH5, FramesWriter};
pub use image_folder::{list_images, read_gray, ImageFolder};
pub use profiles_h5::ProfilesWriter;
pub use profiles_read::{read_profiles, Attr, Profiles};
pub use staging::Staging;
pub use stretch::{Stretch, STRETCH_CLIP, STRETCH_SAMPLES};
pub use tiff_stack::{is_stack_file, stack_file, TiffStack};
pub use trajectory::{TrajectoryInfo, TrajectoryReader, TrajectoryWriter};

/// This software's name and version, recorded in every file it writes.
pub const SOFTWARE: &str = concat!("vipgran ", env!("CARGO_PKG_VERSION"));

/// The result of every fallible function of this crate: the error names the file.
pub type Result<T> = std::result::Result<T, FormatError>;

/// Writes a whole file under a temporary name, then renames it into place, so that a reader
/// never sees it half written.
pub fn write_then_rename(path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    use error::Context;
    use std::io::Write;
    create_parent(path)?;
    let tmp = partial_path(path);
    let mut f = std::fs::File::create(&tmp).at(&tmp, "cannot create")?;
    f.write_all(bytes).and_then(|_| f.sync_all()).at(&tmp, "cannot write")?;
    std::fs::rename(&tmp, path).at(path, "cannot rename into place")
}

/// Creates the folder `path` will be written in, if missing.
pub(crate) fn create_parent(path: &std::path::Path) -> Result<()> {
    use error::Context;
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => std::fs::create_dir_all(p).at(p, "cannot create folder"),
        _ => Ok(()),
    }
}

/// `name.ext` → `name.ext.partial`: where a file is written before it is complete.
pub fn partial_path(path: &std::path::Path) -> std::path::PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".partial");
    s.into()
}
