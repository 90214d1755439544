//! Shared set-up for the render tests: the default box and a noise-free camera.
#![allow(dead_code)]

use config::{Camera, Config, Geometry, Snapshot};
use render::{Renderer, View};

pub const LENGTH_M: f64 = 3e-3;
pub const DIAMETER_M: f64 = 1e-3;

pub fn geometry() -> Geometry {
    Config::embedded_default().geometry()
}

/// The default camera with noise, blur and fall-off off: pixel values are exact.
pub fn clean_camera() -> Camera {
    Camera { noise_sigma: 0.0, blur_sigma_px: 0.0, falloff: 0.0, ..Camera::default() }
}

pub fn renderer(camera: &Camera, view: View) -> Renderer {
    Renderer::new(camera, view, LENGTH_M, DIAMETER_M, geometry(), 1)
}

/// Rods at rest, with the pistons outside the image.
pub fn rods(rods: &[([f64; 3], [f64; 3])]) -> Snapshot {
    Snapshot {
        time: 0.0,
        piston_x: [-1.0, 1.0],
        position: rods.iter().map(|r| r.0).collect(),
        axis: rods.iter().map(|r| normalise(r.1)).collect(),
        velocity: vec![[0.0; 3]; rods.len()],
        angular_velocity: vec![[0.0; 3]; rods.len()],
    }
}

pub fn normalise(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|c| c / n)
}

/// Σ (background − pixel) / (background − shadow) over a frame: the shadowed area in px².
pub fn darkness(data: &[u16], background: f64, shadow: f64) -> f64 {
    data.iter().map(|&v| (background - v as f64) / (background - shadow)).sum()
}
