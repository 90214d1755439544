//! The two camera views and their orthographic projections (docs/model.md, "Coordinates,
//! units, phase"): the one `View` of every crate (render, tracking, pipeline, the CLI).

use std::fmt;
use std::str::FromStr;

/// Which camera: `Bottom` looks along z (rows follow +y), `Front` along y (rows follow −z).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum View {
    /// The bottom camera, looking along z.
    Bottom,
    /// The front camera, looking along y.
    Front,
}

impl View {
    /// Both views, in the order frames.h5 lists them.
    pub const ALL: [View; 2] = [View::Bottom, View::Front];

    /// "bottom" or "front": the dataset name in frames.h5 and the config table name.
    pub fn name(self) -> &'static str {
        match self {
            View::Bottom => "bottom",
            View::Front => "front",
        }
    }

    /// The sign that turns the image-row velocity into the view's perpendicular axis: +1
    /// (bottom: rows follow +y), −1 (front: rows follow −z).
    pub fn row_sign(self) -> f64 {
        match self {
            View::Bottom => 1.0,
            View::Front => -1.0,
        }
    }

    /// Image-plane direction (right, down) of a 3-D vector, in the units of the vector.
    pub fn project(self, v: [f64; 3]) -> [f64; 2] {
        match self {
            View::Bottom => [v[0], v[1]],
            View::Front => [v[0], -v[2]],
        }
    }

    /// The half-extent (m) of the fixed walls along the image rows: y (bottom) or z (front).
    pub fn wall_half_extent(self, geometry: &crate::Geometry) -> f64 {
        match self {
            View::Bottom => geometry.half_y_m,
            View::Front => geometry.half_z_m,
        }
    }

    /// 0 (bottom) or 1 (front): the view's part of the render noise key.
    pub fn id(self) -> u64 {
        match self {
            View::Bottom => 0,
            View::Front => 1,
        }
    }
}

impl fmt::Display for View {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A view name that is neither "bottom" nor "front".
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseViewError(pub String);

impl fmt::Display for ParseViewError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown view `{}`: expected \"bottom\" or \"front\"", self.0)
    }
}

impl std::error::Error for ParseViewError {}

impl FromStr for View {
    type Err = ParseViewError;

    fn from_str(s: &str) -> Result<View, ParseViewError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "bottom" => Ok(View::Bottom),
            "front" => Ok(View::Front),
            _ => Err(ParseViewError(s.to_string())),
        }
    }
}
