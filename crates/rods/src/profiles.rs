//! Profiles from rod links: the centre velocities binned by phase and by the x of the rod's
//! centre at the first frame of the link, through [`tracking::VelocityAccumulator`] (the
//! same bins, means and temperatures as the feature profiles), and the mean squared
//! in-plane angular velocity ⟨ω²⟩ of the links whose rod is not end-on.

use crate::tracker::RodLink;
use tracking::{Displacements, TrackingError, VelocityAccumulator, VelocityProfiles, VelocityScale};

/// The centres of a frame pair's links as feature-like displacements (f32 pixels).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RodLinks {
    /// Each link's rod centre in the first frame, (col, row) px.
    pub p0: Vec<[f32; 2]>,
    /// The same rods' centres in the second frame, (col, row) px.
    pub p1: Vec<[f32; 2]>,
}

impl RodLinks {
    /// The centres of `links`, in their order.
    pub fn of(links: &[RodLink]) -> RodLinks {
        let c = |p: [f64; 2]| [p[0] as f32, p[1] as f32];
        RodLinks {
            p0: links.iter().map(|l| c(l.from.centre)).collect(),
            p1: links.iter().map(|l| c(l.to.centre)).collect(),
        }
    }
}

impl Displacements for RodLinks {
    fn p0(&self) -> &[[f32; 2]] {
        &self.p0
    }
    fn p1(&self) -> &[[f32; 2]] {
        &self.p1
    }
}

/// ⟨ω²⟩ per `[phase][slice]`, (rad/s)², NaN where no link was binned, and the links binned.
#[derive(Debug, Clone, PartialEq)]
pub struct RotationProfiles {
    /// Mean squared in-plane angular velocity `[phase][slice]`, (rad/s)²; NaN without links.
    pub omega2: Vec<Vec<f64>>,
    /// Links binned `[phase][slice]` (end-on rods excluded).
    pub count: Vec<Vec<u64>>,
}

/// Velocity and rotation profiles of one view's rod links.
#[derive(Debug, Clone)]
pub struct RodProfiles {
    velocity: VelocityAccumulator,
    /// `[phase * slices + slice]`: links, Σω².
    rotation: Vec<[f64; 2]>,
}

impl RodProfiles {
    /// Empty profiles on the slices with edges `edges_mm` (mm, increasing) and
    /// phase bins `bins`; errors as [`VelocityAccumulator::new`].
    pub fn new(edges_mm: Vec<f64>, bins: impl Into<config::PhaseBins>) -> Result<RodProfiles, TrackingError> {
        let velocity = VelocityAccumulator::new(edges_mm, bins)?;
        let n = velocity.frames_per_period() * velocity.slices();
        Ok(RodProfiles { velocity, rotation: vec![[0.0; 2]; n] })
    }

    /// Adds the links of pair `frame_index -> frame_index + 1` (rods inside the container at
    /// that frame, `piston_x_mm` = the faces, strictly); returns the links binned.
    pub fn add(
        &mut self,
        frame_index: usize,
        links: &[RodLink],
        camera: &VelocityScale,
        piston_x_mm: (f64, f64),
    ) -> Result<usize, TrackingError> {
        let binned = self.velocity.add(frame_index, &RodLinks::of(links), camera, piston_x_mm)?;
        let s = self.velocity.slices();
        let phase = self.velocity.phase_bins().of(frame_index).1;
        for l in links.iter().filter(|l| !l.end_on) {
            let Some(slice) = self.velocity.slice_of(l.from.centre[0], camera, piston_x_mm) else { continue };
            let w = l.rotation() * camera.fps;
            let bin = &mut self.rotation[phase * s + slice];
            bin[0] += 1.0;
            bin[1] += w * w;
        }
        Ok(binned)
    }

    /// The velocity profiles (as the feature tracker's) and the rotation profiles.
    pub fn finish(&self) -> (VelocityProfiles, RotationProfiles) {
        let s = self.velocity.slices();
        let rows = |f: &dyn Fn(&[f64; 2]) -> f64| -> Vec<Vec<f64>> {
            self.rotation.chunks(s).map(|r| r.iter().map(f).collect()).collect()
        };
        let omega2 = rows(&|b| if b[0] > 0.0 { b[1] / b[0] } else { f64::NAN });
        let count = self.rotation.chunks(s).map(|r| r.iter().map(|b| b[0] as u64).collect()).collect();
        (self.velocity.finish(), RotationProfiles { omega2, count })
    }
}
