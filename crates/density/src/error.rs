//! What can go wrong in the density analysis, with the context needed to find it.

/// Errors of the density analysis; each names the frame, the sizes or the parameter at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DensityError {
    #[error("frame {frame}: image is {got_width}x{got_height} px, expected {width}x{height} px")]
    ImageSize { frame: usize, width: usize, height: usize, got_width: usize, got_height: usize },
    #[error("frame {frame}: buffer holds {len} pixels, but {width}x{height} = {} were declared", width * height)]
    BufferLength { frame: usize, width: usize, height: usize, len: usize },
    #[error("region {x0_mm} mm < x < {x1_mm} mm is empty (no pixel column of the image has its centre inside)")]
    EmptyRegion { x0_mm: f64, x1_mm: f64 },
    #[error("region {x0_mm} mm < x < {x1_mm} mm spans columns {first_col}..={last_col}, outside the image (width {width} px)")]
    RegionOutsideImage { x0_mm: f64, x1_mm: f64, first_col: i64, last_col: i64, width: usize },
    #[error("the container's rows ({half_extent_mm} mm either side of row {center_row}) do not meet the image (height {height} px)")]
    NoContainerRows { half_extent_mm: f64, center_row: f64, height: usize },
    #[error("`{name}` = {value}: {reason}")]
    InvalidParameter { name: &'static str, value: f64, reason: &'static str },
    #[error("phase {phase} is not a phase bin (frames per period: {frames_per_period})")]
    PhaseOutOfRange { phase: usize, frames_per_period: usize },
    #[error("frame {frame}: snapshot has {positions} positions but {axes} axes")]
    SnapshotInconsistent { frame: usize, positions: usize, axes: usize },
    #[error("{what}: expected {expected} values, got {got}")]
    LengthMismatch { what: &'static str, expected: usize, got: usize },
    #[error("cannot estimate the single-rod area: no isolated blob with an area in {min_px}..={max_px} px² in a dilute slice of the {sampled_frames} sampled frames; give the area (e.g. the mean projected area of isotropic rods, πdl/4)")]
    NoIsolatedBlobs { min_px: usize, max_px: usize, sampled_frames: usize },
    #[error("no frame was added")]
    NoFrames,
}
