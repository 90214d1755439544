//! One recorded frame of the ensemble: what the simulation writes, the renderer draws and
//! the ground-truth profiles bin. SI units, as in trajectory.h5.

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
    pub fn len(&self) -> usize {
        self.position.len()
    }

    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }
}
