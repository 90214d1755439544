//! Sparse velocity: corners tracked forward and back with pyramidal Lucas-Kanade, kept when
//! they return close to where they started (PyTrx calcSparseVelocity, the paper's tracker).

use rayon::prelude::*;

use crate::equalize::{equalize, Equalization};
use crate::good_features::{good_features, CornerParams};
use crate::image::GrayImage;
use crate::lk::{track_all, LkParams};
use crate::pyramid::Pyramid;
use crate::TrackingError;

/// Parameters of [`track_sparse`]; the defaults are the paper's best: PyTrx's corner
/// settings, a 30 px window, maxLevel 2, 10 iterations / 0.03, a 10 px backtracking
/// threshold and no equalisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SparseParams {
    /// Shi–Tomasi corner detection.
    pub corners: CornerParams,
    /// Pyramidal Lucas-Kanade.
    pub lk: LkParams,
    /// Keep a point when the backward-tracked position is strictly closer than this to the
    /// corner it started from, pixels.
    pub backtrack_px: f32,
    /// Equalise both frames before detection and tracking (PyTrx `equal=True`).
    pub equalization: Option<Equalization>,
}

impl Default for SparseParams {
    fn default() -> Self {
        SparseParams {
            corners: CornerParams::default(),
            lk: LkParams::default(),
            backtrack_px: 10.0,
            equalization: None,
        }
    }
}

/// The kept tracks of one frame pair.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SparseTracks {
    /// Corners in the first frame.
    pub p0: Vec<[f32; 2]>,
    /// Where they were found in the second frame.
    pub p1: Vec<[f32; 2]>,
    /// Distance between each corner and its backward-tracked position, pixels.
    pub backtrack_error: Vec<f32>,
}

/// One frame pair for [`track_sparse_pairs`], with the mask of where corners may be
/// seeded in the first frame (e.g. the container interior minus the pistons at that time).
#[derive(Debug, Clone, Copy)]
pub struct FramePair<'a> {
    /// The first frame.
    pub img0: GrayImage<'a>,
    /// The second frame.
    pub img1: GrayImage<'a>,
    /// Where corners may be seeded in the first frame (255 = yes).
    pub mask: Option<GrayImage<'a>>,
}

/// PyTrx calcSparseVelocity: Shi-Tomasi corners of `img0` (inside `mask` when given),
/// Lucas-Kanade to `img1`, then back from the found points to `img0`; keeps the points
/// whose Euclidean forward-backward distance is `< backtrack_px`. As in PyTrx the LK
/// status and error are not used: the backtracking test alone decides. Pyramids are built
/// once per frame and shared by both directions (the result is the same as two
/// cv2.calcOpticalFlowPyrLK calls).
pub fn track_sparse(
    img0: GrayImage,
    img1: GrayImage,
    mask: Option<GrayImage>,
    params: &SparseParams,
) -> Result<SparseTracks, TrackingError> {
    // Taken out of the thread's slot for the call, so that a pair rayon runs on this
    // thread meanwhile (work stealing inside `join`) gets its own buffers.
    let mut s = SCRATCH.take();
    let out = track_sparse_in(&mut s, img0, img1, mask, params);
    SCRATCH.set(s);
    out
}

/// The two pyramids (with derivatives, about 13 MB for 1024 x 900 frames) of the last pair
/// that [`track_sparse`] tracked on this thread, which the next pair rebuilds in place
/// ([`Pyramid::rebuild`]) instead of faulting in fresh pages.
#[derive(Default)]
struct Scratch {
    pyramids: Option<(Pyramid, Pyramid)>,
}

thread_local! {
    static SCRATCH: std::cell::Cell<Scratch> = std::cell::Cell::new(Scratch::default());
}

fn track_sparse_in(
    s: &mut Scratch,
    img0: GrayImage,
    img1: GrayImage,
    mask: Option<GrayImage>,
    params: &SparseParams,
) -> Result<SparseTracks, TrackingError> {
    img0.check_same_size(&img1, "img1")?;
    check_params(params)?;
    let equalized = params.equalization.map(|m| (equalize(img0, m), equalize(img1, m)));
    let (a, b) = match &equalized {
        Some((a, b)) => {
            (GrayImage::new(a, img0.width(), img0.height())?, GrayImage::new(b, img1.width(), img1.height())?)
        }
        None => (img0, img1),
    };
    let p0 = good_features(a, &params.corners, mask)?;
    let (win, levels) = (params.lk.window_px, params.lk.max_level);
    let (pa, pb) = match &mut s.pyramids {
        Some((pa, pb)) => {
            if pb.is_of(a, win, levels, true) {
                // This pair starts with the last pair's second frame (consecutive pairs of a
                // sequence): its pyramid is reused, as SparseSequence does.
                std::mem::swap(pa, pb);
                pb.rebuild(b, win, levels, true);
            } else {
                rayon::join(|| pa.rebuild(a, win, levels, true), || pb.rebuild(b, win, levels, true));
            }
            (&*pa, &*pb)
        }
        none => {
            let (pa, pb) =
                none.insert(rayon::join(|| Pyramid::new(a, win, levels, true), || Pyramid::new(b, win, levels, true)));
            (&*pa, &*pb)
        }
    };
    Ok(forward_backward(pa, pb, p0, params))
}

/// Checks shared by [`track_sparse`] and [`SparseSequence`].
fn check_params(params: &SparseParams) -> Result<(), TrackingError> {
    if params.lk.window_px <= 2 {
        return Err(TrackingError::BadParameter(format!(
            "track_sparse: window_px must be > 2, got {}",
            params.lk.window_px
        )));
    }
    Ok(())
}

/// The corners `p0` of the frame of `pa` tracked to the frame of `pb` and back, kept by the
/// backtracking test (both pyramids built with derivatives for `params.lk`).
fn forward_backward(pa: &Pyramid, pb: &Pyramid, p0: Vec<[f32; 2]>, params: &SparseParams) -> SparseTracks {
    // Same levels, window and derivatives as lk_pyramids checks; the error is not needed.
    let levels = pa.max_level().min(params.lk.max_level);
    let (fwd, back) = track_all(pa, pb, levels, &p0, &params.lk, false, true);
    let mut out = SparseTracks::default();
    for ((q0, q1), qb) in p0.iter().zip(&fwd.points).zip(&back) {
        let (dx, dy) = (q0[0] - qb[0], q0[1] - qb[1]);
        let dist = (dx * dx + dy * dy).sqrt();
        if dist < params.backtrack_px {
            out.p0.push(*q0);
            out.p1.push(*q1);
            out.backtrack_error.push(dist);
        }
    }
    out
}

/// [`track_sparse`] over a sequence of frames fed in order: each frame's pyramid (with its
/// derivatives) is built once and serves both the pair that ends at it and the pair that
/// starts at it, and its corners are found when it arrives. The tracks of pair (k, k+1)
/// equal `track_sparse(frame k, frame k+1, mask k, params)`.
#[derive(Debug, Clone)]
pub struct SparseSequence {
    params: SparseParams,
    /// The last frame's pyramid and corners.
    last: Option<(Pyramid, Vec<[f32; 2]>)>,
    /// The pyramid of the frame before it, rebuilt in place for the next frame.
    spare: Option<Pyramid>,
}

impl SparseSequence {
    /// A sequence with `params`, before its first frame.
    pub fn new(params: &SparseParams) -> Result<SparseSequence, TrackingError> {
        check_params(params)?;
        Ok(SparseSequence { params: *params, last: None, spare: None })
    }

    /// Feeds the next frame, with the mask its corners may be seeded in (as `mask` of
    /// [`track_sparse`] for the pair it starts); returns the tracks from the previous frame
    /// to this one, or None for the first frame.
    pub fn push(&mut self, img: GrayImage, mask: Option<GrayImage>) -> Result<Option<SparseTracks>, TrackingError> {
        if let Some((last, _)) = &self.last {
            let (w, h) = last.size();
            if (img.width(), img.height()) != (w, h) {
                return Err(TrackingError::SizeMismatch {
                    what: "frame",
                    expected: (w, h),
                    found: (img.width(), img.height()),
                });
            }
        }
        let equalized = self.params.equalization.map(|m| equalize(img, m));
        let img = match &equalized {
            Some(e) => GrayImage::new(e, img.width(), img.height())?,
            None => img,
        };
        let (win, levels) = (self.params.lk.window_px, self.params.lk.max_level);
        let (corners, pyramid) = rayon::join(
            || good_features(img, &self.params.corners, mask),
            || match self.spare.take() {
                Some(mut p) => {
                    p.rebuild(img, win, levels, true);
                    p
                }
                None => Pyramid::new(img, win, levels, true),
            },
        );
        let corners = corners?;
        let tracks = match self.last.take() {
            Some((prev, p0)) => {
                let tracks = forward_backward(&prev, &pyramid, p0, &self.params);
                self.spare = Some(prev);
                Some(tracks)
            }
            None => None,
        };
        self.last = Some((pyramid, corners));
        Ok(tracks)
    }
}

/// [`track_sparse`] over many frame pairs in parallel (rayon), results in input order.
pub fn track_sparse_pairs(pairs: &[FramePair], params: &SparseParams) -> Vec<Result<SparseTracks, TrackingError>> {
    pairs.par_iter().map(|p| track_sparse(p.img0, p.img1, p.mask, params)).collect()
}
