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

/// How frames fall into phase bins of the drive: `bins` per period, frame k in bin
/// ⌊frac(x)·bins⌋ of period ⌊x⌋, x = kν + 1/(2·bins), ν the drive's cycles per frame. Bin b
/// holds the frames whose phase, counted from the first frame's, lies within half a bin of
/// b/bins of a period. With a whole number P of frames per period (every simulation) the
/// bins are exactly k mod P and the periods k div P; real footage, whose frame rate is rarely
/// a whole multiple of the drive, gets P = fps/f rounded bins of equal phase width
/// (docs/model.md, "Coordinates, units, phase").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseBins {
    /// Phase bins per period (≥ 1).
    pub bins: usize,
    /// The drive's cycles per frame, f / fps.
    pub cycles_per_frame: f64,
}

impl PhaseBins {
    /// Bins of one frame each, `frames_per_period` to a period.
    pub fn whole(frames_per_period: usize) -> PhaseBins {
        PhaseBins { bins: frames_per_period, cycles_per_frame: 1.0 / frames_per_period as f64 }
    }

    /// The bins of a drive at `frequency_hz` filmed at `fps`: whole frames per period when
    /// fps/f is whole, else fps/f rounded bins; `None` below one frame per period or for
    /// rates that are not positive and finite.
    pub fn for_rate(fps: f64, frequency_hz: f64) -> Option<PhaseBins> {
        if let Some(p) = frames_per_period(fps, frequency_hz) {
            return Some(PhaseBins::whole(p));
        }
        let per_period = fps / frequency_hz;
        (per_period.is_finite() && per_period >= 1.0)
            .then(|| PhaseBins { bins: per_period.round() as usize, cycles_per_frame: frequency_hz / fps })
    }

    /// Whether every bin is one frame of each period (a whole number of frames per period).
    pub fn is_whole(&self) -> bool {
        (self.cycles_per_frame * self.bins as f64 - 1.0).abs() < 1e-12
    }

    /// (period, bin) of frame `k`.
    pub fn of(&self, k: usize) -> (usize, usize) {
        if self.is_whole() {
            return (k / self.bins, k % self.bins);
        }
        let x = k as f64 * self.cycles_per_frame + 0.5 / self.bins as f64;
        let period = x.floor();
        (period as usize, (((x - period) * self.bins as f64) as usize).min(self.bins - 1))
    }

    /// The frames that `periods` whole periods span.
    pub fn frames_in(&self, periods: usize) -> usize {
        (periods as f64 / self.cycles_per_frame).round() as usize
    }

    /// Time of bin `b`'s centre phase in the first period, s, at `fps`: b/(bins · f).
    pub fn time_of(&self, b: usize, fps: f64) -> f64 {
        b as f64 / (self.bins as f64 * self.cycles_per_frame * fps)
    }
}

impl From<usize> for PhaseBins {
    fn from(frames_per_period: usize) -> PhaseBins {
        PhaseBins::whole(frames_per_period)
    }
}

/// The frame (phase bin) of the paper's frame `n` of 60, i.e. phase n/60 of a period, at
/// `fpp` frames per period: the one rule by which every figure, metric and sample frame
/// names its phase (docs/model.md, "Coordinates and phase").
pub fn paper_phase(n: usize, fpp: usize) -> usize {
    ((n as f64 / 60.0) * fpp as f64).round() as usize % fpp
}
