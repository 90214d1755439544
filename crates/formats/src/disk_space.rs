//! Free space on the disk a file is written to, checked before each write: a full disk then
//! gives a clear error and leaves the file as it was, instead of a failed HDF5 write (after
//! which HDF5 crashes closing the file, and a trajectory's checkpoint may claim frames that
//! never reached the disk).

use crate::{FormatError, Result};
use std::path::Path;

/// Room kept free beyond the bytes of a write, for the metadata HDF5 adds (chunk indices,
/// object headers, the superblock).
const MARGIN_BYTES: u64 = 1 << 20;

/// Bytes available to this user on the file system holding `path` (or, when it does not exist
/// yet, its folder); `None` when the system cannot tell.
pub fn free_bytes(path: &Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let probe = if path.exists() {
        path
    } else {
        path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
    };
    let c = std::ffi::CString::new(probe.as_os_str().as_bytes()).ok()?;
    let mut s: libc::statvfs = unsafe { std::mem::zeroed() };
    // SAFETY: `c` is a NUL-terminated path and `s` a statvfs that the call fills in.
    if unsafe { libc::statvfs(c.as_ptr(), &mut s) } != 0 {
        return None;
    }
    Some(s.f_bavail as u64 * s.f_frsize as u64)
}

/// Fails with "disk full" (what was being written, how much it needs, how much is free)
/// unless the disk holding `path` has room for `bytes` more plus a margin.
pub fn ensure_room(path: &Path, bytes: u64, what: &str) -> Result<()> {
    let Some(free) = free_bytes(path) else { return Ok(()) };
    let need = bytes + bytes / 8 + MARGIN_BYTES;
    if free >= need {
        return Ok(());
    }
    Err(FormatError::new(
        path,
        format!(
            "disk full: {what} needs about {} more and {} is free; free some space and run again",
            mb(need),
            mb(free)
        ),
    ))
}

fn mb(bytes: u64) -> String {
    format!("{:.1} MB", bytes as f64 / 1e6)
}
