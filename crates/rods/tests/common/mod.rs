//! Rendered test scenes: rods with known rigid motions drawn by vipgran's renderer (the
//! default camera's blur and noise) in a small bottom view.

use config::{Camera, Config, Snapshot};
use render::{Renderer, View};
use rods::{RodFrame, RodParams, RodTracker};

pub const FPS: f64 = 900.0;
pub const PX_PER_M: f64 = 20_000.0;

/// One rod's rigid motion: centre (m) and velocity (m/s), unit axis and angular velocity (rad/s).
#[derive(Debug, Clone, Copy)]
pub struct Motion {
    pub position: [f64; 3],
    pub velocity: [f64; 3],
    pub axis: [f64; 3],
    pub omega: [f64; 3],
}

fn rotate(v: [f64; 3], w: [f64; 3], t: f64) -> [f64; 3] {
    let n = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    if n == 0.0 {
        return v;
    }
    let k = [w[0] / n, w[1] / n, w[2] / n];
    let (s, c) = (n * t).sin_cos();
    let kxv = [k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]];
    let kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
    std::array::from_fn(|i| v[i] * c + kxv[i] * s + k[i] * kv * (1.0 - c))
}

impl Motion {
    pub fn at(&self, frame: usize) -> ([f64; 3], [f64; 3]) {
        let t = frame as f64 / FPS;
        (std::array::from_fn(|i| self.position[i] + self.velocity[i] * t), rotate(self.axis, self.omega, t))
    }

    /// Projected centre (col, row) and in-plane angle at `frame` in a bottom view centred at `centre`.
    pub fn projected(&self, frame: usize, centre: [f64; 2]) -> ([f64; 2], f64) {
        let (p, a) = self.at(frame);
        ([centre[0] + p[0] * PX_PER_M, centre[1] + p[1] * PX_PER_M], a[1].atan2(a[0]))
    }
}

/// `n` rods spread over 22 x 16 mm around the view's centre in the image plane, with normal
/// velocity components of σ `v_mps` (m/s), random axes and angular velocity components of σ
/// `omega_rad_s` (rad/s).
#[allow(dead_code)] // the gas tests use it, known_motions does not
pub fn random_gas(rng: &mut impl rand::Rng, n: usize, v_mps: f64, omega_rad_s: f64) -> Vec<Motion> {
    use rand_distr::{Distribution, Normal};
    let (v, omega) = (Normal::new(0.0, v_mps).unwrap(), Normal::new(0.0, omega_rad_s).unwrap());
    (0..n)
        .map(|_| Motion {
            position: [rng.random_range(-11e-3..11e-3), rng.random_range(-8e-3..8e-3), 0.0],
            velocity: [v.sample(rng), v.sample(rng), v.sample(rng)],
            axis: unit([v.sample(rng), v.sample(rng), v.sample(rng)]),
            omega: [omega.sample(rng), omega.sample(rng), omega.sample(rng)],
        })
        .collect()
}

pub fn unit(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / n, v[1] / n, v[2] / n]
}

pub struct Bench {
    pub renderer: Renderer,
    pub width: usize,
    pub height: usize,
}

impl Bench {
    /// A `width` x `height` bottom view at 20 px/mm of rods 3 mm x 1 mm (`length_mm` to change).
    pub fn new(width: usize, height: usize, length_mm: f64) -> Bench {
        let cfg = Config::embedded_default();
        let camera = Camera { width_px: width, height_px: height, ..cfg.camera.bottom.clone() };
        let renderer = Renderer::new(&camera, View::Bottom, length_mm * 1e-3, 1e-3, cfg.geometry(), 7);
        Bench { renderer, width, height }
    }

    pub fn centre(&self) -> [f64; 2] {
        self.renderer.camera().center()
    }

    pub fn frame(&self, rods: &[Motion], k: usize) -> Vec<u8> {
        let (position, axis): (Vec<_>, Vec<_>) = rods.iter().map(|m| m.at(k)).unzip();
        let snap = Snapshot {
            time: k as f64 / FPS,
            piston_x: [-1.0, 1.0],
            velocity: vec![[0.0; 3]; rods.len()],
            angular_velocity: vec![[0.0; 3]; rods.len()],
            position,
            axis,
        };
        self.renderer.render(&snap, k as u64).data
    }

    pub fn params(&self, length_mm: f64) -> RodParams {
        RodParams::for_rods(length_mm, 1.0, 20.0, 1.0)
    }

    /// Tracks `frames` frames of `rods`.
    pub fn track(&self, rods: &[Motion], frames: usize, length_mm: f64) -> Vec<RodFrame> {
        let mut t = RodTracker::new(self.params(length_mm), self.width, self.height).unwrap();
        (0..frames).map(|k| t.push(&self.frame(rods, k), None).unwrap()).collect()
    }
}
