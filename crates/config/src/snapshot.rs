//! One recorded frame of the ensemble (what the simulation writes, the renderer draws and the
//! ground-truth profiles bin; SI units, as in trajectory.h5), and the checkpoint a simulation
//! resumes from.

/// The state at one frame time.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Snapshot {
    /// Seconds since the start of the warm-up.
    pub time: f64,
    /// Inner faces of the left and right pistons, m.
    pub piston_x: [f64; 2],
    /// Rod centres, m.
    pub position: Vec<[f64; 3]>,
    /// Unit vectors along the rods' axes.
    pub axis: Vec<[f64; 3]>,
    /// Centre-of-mass velocities, m/s.
    pub velocity: Vec<[f64; 3]>,
    /// Angular velocities, rad/s.
    pub angular_velocity: Vec<[f64; 3]>,
}

impl Snapshot {
    /// Number of rods.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// Whether the snapshot holds no rod.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }
}

/// A simulation's full-precision state between two frames, from which it continues bit for
/// bit as if never interrupted (dem-core writes and reads it; trajectory.h5 stores it).
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    /// Seconds since the start of the warm-up.
    pub time: f64,
    /// Integration steps taken since t = 0.
    pub steps: u64,
    /// Frames reached since the warm-up, frame 0 included (0: not warmed up yet).
    pub frames_done: u64,
    /// The state, flat; its layout is the simulation's (dem-core: 12 values per rod).
    pub state: Vec<f64>,
}
