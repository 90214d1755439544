//! 16-bit footage as 8 bit for the tracker and the piston finder: one linear map per
//! recording and view, from the 0.1st to the 99.9th percentile of grey values over frames
//! sampled through the recording, onto 0..255 (docs/footage-16-bit.md). Unlike dropping the
//! low byte, a camera that fills only part of its 16-bit range keeps its contrast, and one map
//! for the whole recording keeps a rod's grey level the same from frame to frame.

use crate::{FrameSource, Pixels, Result};

/// Share of the pixels below the low end and above the high end of the stretch.
pub const STRETCH_CLIP: f64 = 0.001;

/// Frames sampled, evenly spread over the recording, for its stretch.
pub const STRETCH_SAMPLES: usize = 16;

/// The map `v -> round(255 (v - lo) / (hi - lo))`, clamped to 0..=255.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stretch {
    /// 16-bit grey level mapped to 0 (and everything below it).
    pub lo: u16,
    /// 16-bit grey level mapped to 255 (and everything above it); must exceed `lo`.
    pub hi: u16,
}

impl Stretch {
    /// The stretch of the grey values of `frames` (percentiles [`STRETCH_CLIP`] and
    /// 1 - [`STRETCH_CLIP`] of all their pixels).
    pub fn of_frames(frames: &[&[u16]]) -> Stretch {
        let mut hist = vec![0u64; 1 << 16];
        for f in frames {
            for &v in f.iter() {
                hist[v as usize] += 1;
            }
        }
        let total: u64 = hist.iter().sum();
        let at = |share: f64| -> u16 {
            let target = (share * total as f64).ceil().max(1.0) as u64;
            let mut seen = 0;
            for (v, &n) in hist.iter().enumerate() {
                seen += n;
                if seen >= target {
                    return v as u16;
                }
            }
            u16::MAX
        };
        let lo = at(STRETCH_CLIP);
        let hi = at(1.0 - STRETCH_CLIP).max(lo.saturating_add(1));
        Stretch { lo: lo.min(hi - 1), hi }
    }

    /// The stretch of view `view` of a 16-bit recording, from [`STRETCH_SAMPLES`] frames;
    /// `None` when the recording is 8 bit.
    pub fn of_source(source: &dyn FrameSource, view: config::View) -> Result<Option<Stretch>> {
        let n = source.len();
        let mut sampled = Vec::new();
        for i in 0..STRETCH_SAMPLES.min(n) {
            let k = i * n / STRETCH_SAMPLES.min(n);
            match source.read(view, k)?.pixels {
                Pixels::U8(_) => return Ok(None),
                Pixels::U16(d) => sampled.push(d),
            }
        }
        if sampled.is_empty() {
            return Ok(None);
        }
        let refs: Vec<&[u16]> = sampled.iter().map(|d| d.as_slice()).collect();
        Ok(Some(Stretch::of_frames(&refs)))
    }

    /// `pixels` mapped to 8 bit.
    pub fn apply(&self, pixels: &[u16]) -> Vec<u8> {
        let span = (self.hi.saturating_sub(self.lo) as u32).max(1);
        pixels.iter().map(|&v| (((v.saturating_sub(self.lo) as u32).min(span) * 255 + span / 2) / span) as u8).collect()
    }
}
