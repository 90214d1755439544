//! What can go wrong in the density analysis, with the context needed to find it.

/// Errors of the density analysis; each names the frame, the sizes or the parameter at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DensityError {
    /// A frame's size differs from the slice grid's.
    #[error("frame {frame}: image is {got_width}x{got_height} px, expected {width}x{height} px")]
    ImageSize {
        /// Index of the frame.
        frame: usize,
        /// The grid's image width, px.
        width: usize,
        /// The grid's image height, px.
        height: usize,
        /// The frame's width, px.
        got_width: usize,
        /// The frame's height, px.
        got_height: usize,
    },
    /// A frame's buffer does not hold width x height pixels.
    #[error("frame {frame}: buffer holds {len} pixels, but {width}x{height} = {} were declared", width * height)]
    BufferLength {
        /// Index of the frame.
        frame: usize,
        /// Declared width, px.
        width: usize,
        /// Declared height, px.
        height: usize,
        /// Pixels in the buffer.
        len: usize,
    },
    /// The analysed region holds no pixel column (or, for a KS test, has x1 ≤ x0).
    #[error("region {x0_mm} mm < x < {x1_mm} mm is empty (no pixel column of the image has its centre inside)")]
    EmptyRegion {
        /// Left end of the region, mm.
        x0_mm: f64,
        /// Right end of the region, mm.
        x1_mm: f64,
    },
    /// The analysed region reaches beyond the image's columns.
    #[error("region {x0_mm} mm < x < {x1_mm} mm spans columns {first_col}..={last_col}, outside the image (width {width} px)")]
    RegionOutsideImage {
        /// Left end of the region, mm.
        x0_mm: f64,
        /// Right end of the region, mm.
        x1_mm: f64,
        /// First column the region needs (negative: left of the image).
        first_col: i64,
        /// Last column the region needs.
        last_col: i64,
        /// Image width, px.
        width: usize,
    },
    /// No image row lies within the container's half-extent of its centre row.
    #[error("the container's rows ({half_extent_mm} mm either side of row {center_row}) do not meet the image (height {height} px)")]
    NoContainerRows {
        /// The container's half-extent across the view, mm.
        half_extent_mm: f64,
        /// Row of the container's centre, px.
        center_row: f64,
        /// Image height, px.
        height: usize,
    },
    /// A parameter is out of its range (NaN included).
    #[error("`{name}` = {value}: {reason}")]
    InvalidParameter {
        /// The parameter, as the config or the API names it.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        reason: &'static str,
    },
    /// A chosen phase bin is not below the frames per period.
    #[error("phase {phase} is not a phase bin (frames per period: {frames_per_period})")]
    PhaseOutOfRange {
        /// The phase bin asked for.
        phase: usize,
        /// Frames per excitation period, the number of phase bins.
        frames_per_period: usize,
    },
    /// A simulation snapshot has different numbers of positions and axes.
    #[error("frame {frame}: snapshot has {positions} positions but {axes} axes")]
    SnapshotInconsistent {
        /// Index of the frame.
        frame: usize,
        /// Rod centres in the snapshot.
        positions: usize,
        /// Rod axes in the snapshot.
        axes: usize,
    },
    /// Two inputs that must match in length do not (or a sample is empty).
    #[error("{what}: expected {expected} values, got {got}")]
    LengthMismatch {
        /// Which input, e.g. "L1 slice widths".
        what: &'static str,
        /// Length it must have.
        expected: usize,
        /// Length it has.
        got: usize,
    },
    /// The single-rod area was to be estimated, and no blob qualified in any sampled frame.
    #[error("cannot estimate the single-rod area: no isolated blob with an area in {min_px}..={max_px} px² in a dilute slice of the {sampled_frames} sampled frames; give the area (e.g. the mean projected area of isotropic rods, πdl/4)")]
    NoIsolatedBlobs {
        /// Smallest blob area kept, px².
        min_px: usize,
        /// Largest blob area kept, px².
        max_px: usize,
        /// Frames the estimator looked at.
        sampled_frames: usize,
    },
    /// `finish` was called before any frame (of the chosen phases) was added.
    #[error("no frame was added")]
    NoFrames,
}
