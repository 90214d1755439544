//! Piston motion and phase bins (docs/model.md, "Coordinates, units, phase"), in SI units.

use crate::{Config, PistonMode};
use std::f64::consts::PI;

/// The box and its drive, in metres, seconds and radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Mean gap L between the piston faces.
    pub gap_m: f64,
    /// Half-extents of the fixed walls in y and z.
    pub half_y_m: f64,
    /// Half-extent of the fixed walls in z, m.
    pub half_z_m: f64,
    /// Piston amplitude A, m.
    pub amplitude_m: f64,
    /// Piston frequency f, Hz.
    pub frequency_hz: f64,
    /// Piston phase φ0 at t = 0, rad.
    pub phase_rad: f64,
    /// How the two pistons move.
    pub mode: PistonMode,
}

impl Geometry {
    /// The geometry of a configuration's `[container]` and `[pistons]`.
    pub fn from_config(c: &Config) -> Geometry {
        let (box_, p) = (&c.container, &c.pistons);
        let mm = [box_.gap_mm, box_.width_mm, box_.height_mm, p.amplitude_mm];
        Geometry::from_mm(mm, p.frequency_hz, p.phase_deg, p.mode)
    }

    /// From the gap, the container's width and height and the amplitude in mm
    /// (`[gap, width, height, amplitude]`), the frequency, the phase at t = 0 in degrees and
    /// the drive: what config files and camera.toml give.
    pub fn from_mm(mm: [f64; 4], frequency_hz: f64, phase_deg: f64, mode: PistonMode) -> Geometry {
        let [gap, width, height, amplitude] = mm;
        Geometry {
            gap_m: gap * 1e-3,
            half_y_m: width * 0.5e-3,
            half_z_m: height * 0.5e-3,
            amplitude_m: amplitude * 1e-3,
            frequency_hz,
            phase_rad: phase_deg.to_radians(),
            mode,
        }
    }

    /// Inner faces (left, right) in m and their velocities in m/s at time t.
    pub fn pistons(&self, t: f64) -> ([f64; 2], [f64; 2]) {
        let w = 2.0 * PI * self.frequency_hz;
        let arg = w * t + self.phase_rad;
        let (s, c) = (self.amplitude_m * arg.cos(), -self.amplitude_m * w * arg.sin());
        let h = self.gap_m / 2.0;
        match self.mode {
            PistonMode::Mirror => ([-(h + s), h + s], [-c, c]),
            PistonMode::Parallel => ([-h + s, h + s], [c, c]),
            PistonMode::Fixed => ([-h, h], [0.0, 0.0]),
        }
    }

    /// The region the pistons never enter: (-L/2 + A, L/2 - A) in mirror and parallel mode.
    pub fn inner_region_m(&self) -> (f64, f64) {
        let a = if self.mode == PistonMode::Fixed { 0.0 } else { self.amplitude_m };
        (-self.gap_m / 2.0 + a, self.gap_m / 2.0 - a)
    }
}

/// Frames per excitation period, when fps/f is (close to) a whole number.
pub fn frames_per_period(fps: f64, frequency_hz: f64) -> Option<usize> {
    let p = fps / frequency_hz;
    let r = p.round();
    (r >= 1.0 && (p - r).abs() < 1e-6 * p).then_some(r as usize)
}

/// The frame (phase bin) of the paper's frame `n` of 60, i.e. phase n/60 of a period, at
/// `fpp` frames per period: the one rule by which every figure, metric and sample frame
/// names its phase (docs/model.md, "Coordinates and phase").
pub fn paper_phase(n: usize, fpp: usize) -> usize {
    ((n as f64 / 60.0) * fpp as f64).round() as usize % fpp
}
