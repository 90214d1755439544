//! Rod tracks through a frame sequence of one view: every frame, each rod of the previous
//! frame is moved by its predicted velocity, angular velocity and change of projected length
//! (constant-rate prediction) and refitted (the fit's starting point is the link: a rod's
//! identity follows its shape), then shadow that no rod explains is searched for new rods,
//! rods that fit shadow the frame does not show, duplicates and long-hidden rods are dropped,
//! and every rod measured in two consecutive frames gives a link: the displacement of its
//! centre and the change of its in-plane angle.

use crate::capsule_model::{angle_difference, EdgeModel, RodShape};
use crate::darkness::darkness;
use crate::detect::{chamfer_distance, propose, seeds};
use crate::scene::{FitQuality, Placed, Scene};

/// A rod is end-on when its projected half-length is below this share of the full one (its
/// axis within 17° of the line of sight): its in-plane angle is then not measured.
pub const END_ON_FRACTION: f64 = 0.3;

/// Gauss-Newton steps of each frame's last refit. A fit still moving after them is not
/// measured; on the 367-rod gas, 96% of the rods measured after 15 steps had converged
/// within 8, while 60% of all fits, nearly none of them measurable, used all 15.
const FINAL_ITERATIONS: usize = 8;

/// Parameters of [`RodTracker`]; [`RodParams::for_rods`] derives the geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RodParams {
    /// Shadow radius (half the rod diameter), px.
    pub radius_px: f64,
    /// Half-length of the projected axis segment of a rod lying in the image plane,
    /// (length − diameter)/2, px.
    pub max_half_length_px: f64,
    /// Optical blur of the footage (Gaussian σ), px: sets the width of the modelled edge.
    pub blur_sigma_px: f64,
    /// Gauss-Seidel sweeps over the predicted rods per frame (at least one is run).
    pub sweeps: usize,
    /// Gauss-Newton steps per rod and sweep (at least 1); the frame's last refit takes
    /// a fixed 8 (`FINAL_ITERATIONS`) instead.
    pub iterations: usize,
    /// Rounds of detection in unexplained shadow per frame.
    pub detect_rounds: usize,
    /// A rod is measured when its fit has converged (last step ≤ 0.05 px), its centre's
    /// standard deviation is at most `max_position_std_px` (px), at least
    /// `min_visible` of its shadow is not covered by other rods, and at most
    /// `max_false_shadow` of its visible core lies on back-light.
    pub max_position_std_px: f64,
    /// and the rms darkness residual on its visible edge is at most this many times the
    /// frame's back-light noise (at least 0.03).
    pub max_residual_noise: f64,
    /// and its centre is well determined by the edges it shows: a unit of darkness residual
    /// moves it by at most this (px; an isolated rod of 3 mm at 20 px/mm: 0.35, one with a
    /// hidden end: 2 or more).
    pub max_leverage_px: f64,
    /// Smallest share (0 to 1) of a measured rod's shadow that no other rod covers.
    pub min_visible: f64,
    /// Largest share (0 to 1) of a measured rod's visible core on back-light; a fit above
    /// twice it has lost its rod and is dropped.
    pub max_false_shadow: f64,
    /// Frames a rod may stay unmeasured (hidden) before its track ends.
    pub max_missed: usize,
}

impl RodParams {
    /// For rods `length_mm` tip to tip and `diameter_mm` thick filmed at `px_per_mm`.
    pub fn for_rods(length_mm: f64, diameter_mm: f64, px_per_mm: f64, blur_sigma_px: f64) -> RodParams {
        RodParams {
            radius_px: 0.5 * diameter_mm * px_per_mm,
            max_half_length_px: 0.5 * (length_mm - diameter_mm).max(0.0) * px_per_mm,
            blur_sigma_px,
            sweeps: 3,
            iterations: 3,
            detect_rounds: 2,
            max_position_std_px: 0.1,
            max_residual_noise: 3.0,
            max_leverage_px: 1.5,
            min_visible: 0.3,
            max_false_shadow: 0.15,
            max_missed: 3,
        }
    }

    /// Which gates of a measurement (docs/rod-tracking.md, "What is measured") a fit of
    /// quality `q` passes, in the order of [`MEASUREMENT_GATES`]; `max_residual` is the
    /// frame's residual gate ([`RodFrame::max_residual`]). A fit is measured when it passes all.
    pub fn gates_passed(&self, q: &FitQuality, max_residual: f64) -> [bool; 6] {
        [
            q.position_std_px <= self.max_position_std_px,
            q.last_step_px <= 0.05,
            q.residual_rms <= max_residual,
            q.leverage <= self.max_leverage_px,
            q.visible >= self.min_visible,
            q.false_shadow <= self.max_false_shadow,
        ]
    }

    fn check(&self) -> Result<(), tracking::TrackingError> {
        let ok = self.radius_px.is_finite()
            && self.radius_px >= 1.0
            && self.max_half_length_px.is_finite()
            && self.max_half_length_px >= 0.0
            && self.blur_sigma_px.is_finite()
            && self.blur_sigma_px >= 0.0
            && self.iterations >= 1
            && self.min_visible.is_finite()
            && self.max_false_shadow.is_finite()
            && self.max_position_std_px > 0.0
            && self.max_residual_noise > 0.0
            && self.max_leverage_px > 0.0
            && self.sweeps >= 1;
        if ok {
            Ok(())
        } else {
            Err(tracking::TrackingError::BadParameter(format!(
                "rod tracking needs a radius of at least 1 px, a non-negative half-length and blur, iterations and \
                 sweeps >= 1, finite min_visible and max_false_shadow, and positive max_position_std_px, \
                 max_residual_noise and max_leverage_px; got {self:?}"
            )))
        }
    }
}

/// One rod in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RodObservation {
    /// The track's identity, stable across frames.
    pub id: u64,
    /// The fitted shadow, px.
    pub shape: RodShape,
    /// How well the frame determines the fit.
    pub quality: FitQuality,
    /// Good enough to measure (see [`RodParams::max_position_std_px`]).
    pub measured: bool,
    /// Its whole shadow is seen: no other rod covers it and it lies inside the image.
    pub resolved: bool,
    /// Seen nearly along its axis (projected half-length below 30% of the maximum): its
    /// in-plane angle is not measured.
    pub end_on: bool,
}

/// A rod measured in two consecutive frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RodLink {
    /// The track's identity.
    pub id: u64,
    /// The rod in the earlier frame, px.
    pub from: RodShape,
    /// The rod in the later frame, px.
    pub to: RodShape,
    /// Resolved in both frames.
    pub resolved: bool,
    /// End-on in either frame (the angle change is not used).
    pub end_on: bool,
}

impl RodLink {
    /// Centre displacement, px.
    pub fn displacement(&self) -> [f64; 2] {
        [self.to.centre[0] - self.from.centre[0], self.to.centre[1] - self.from.centre[1]]
    }

    /// In-plane rotation, rad, in (−π/2, π/2].
    pub fn rotation(&self) -> f64 {
        angle_difference(self.from.theta, self.to.theta)
    }
}

/// The gates of [`RodParams::gates_passed`], in its order.
pub const MEASUREMENT_GATES: [&str; 6] = ["position std", "step", "residual", "leverage", "visible", "false shadow"];

/// What one frame gave: its rods and the links from the previous frame.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RodFrame {
    /// Every rod kept in this frame (duplicates and lost fits dropped), measured or not.
    pub rods: Vec<RodObservation>,
    /// Rods measured in both the previous frame and this one.
    pub links: Vec<RodLink>,
    /// The residual gate of this frame's measurements: `max_residual_noise` times its
    /// back-light noise in darkness, at least 0.03.
    pub max_residual: f64,
}

/// Pyramidal Lucas-Kanade of a window twice the rod's length, from the previous frame to
/// this one: it follows a rod's shadow as a whole. The two frames' pyramids are built on
/// first use and serve every call of the frame (new rods' first motion, the retry).
struct WindowMotion<'a> {
    /// The previous frame and this one; none on the first frame.
    frames: Option<(&'a [u8], &'a [u8])>,
    width: usize,
    height: usize,
    params: tracking::LkParams,
    pyramids: Option<(tracking::Pyramid, tracking::Pyramid)>,
}

impl<'a> WindowMotion<'a> {
    fn new(previous: Option<&'a [u8]>, image: &'a [u8], width: usize, height: usize, p: &RodParams) -> Self {
        let side = (2.0 * (p.max_half_length_px + p.radius_px)).max(15.0) as usize | 1;
        let params = tracking::LkParams { window_px: side, max_level: 2, ..Default::default() };
        WindowMotion { frames: previous.map(|prev| (prev, image)), width, height, params, pyramids: None }
    }

    /// Where the shadows around `points` (col, row) went; none on the first frame.
    fn track(&mut self, points: &[[f32; 2]]) -> Result<Option<tracking::LkResult>, tracking::TrackingError> {
        let Some((prev, image)) = self.frames else { return Ok(None) };
        if self.pyramids.is_none() {
            let (w, h, n, levels) = (self.width, self.height, self.params.window_px, self.params.max_level);
            let a = tracking::Pyramid::new(tracking::GrayImage::new(prev, w, h)?, n, levels, true);
            let b = tracking::Pyramid::new(tracking::GrayImage::new(image, w, h)?, n, levels, false);
            self.pyramids = Some((a, b));
        }
        let (a, b) = self.pyramids.as_ref().expect("built above");
        tracking::lk_pyramids(a, b, points, &self.params).map(Some)
    }
}

#[derive(Debug, Clone)]
struct Track {
    id: u64,
    shape: RodShape,
    /// Per frame: centre (px), angle (rad), half-length (px).
    rate: [f64; 4],
    /// Whether `rate` was measured (a link), rather than unknown (zero).
    has_rate: bool,
    /// Frames since the track began.
    age: usize,
    missed: usize,
    /// Its shape in the previous frame and whether it was resolved, when it was measured there.
    measured_before: Option<(RodShape, bool)>,
}

impl Track {
    /// A new track at `shape` with no rate yet.
    fn new(id: u64, shape: RodShape, age: usize) -> Track {
        Track { id, shape, rate: [0.0; 4], has_rate: false, age, missed: 0, measured_before: None }
    }
}

/// Tracks the rods of one view frame by frame ([`RodTracker::push`]).
#[derive(Debug, Clone)]
pub struct RodTracker {
    params: RodParams,
    edge: EdgeModel,
    width: usize,
    height: usize,
    tracks: Vec<Track>,
    next_id: u64,
    /// The previous frame, for the first motion of new rods.
    previous: Option<Vec<u8>>,
}

impl RodTracker {
    /// A tracker with no rods yet for `width` x `height` frames; errors on parameters out of
    /// range or an empty frame size.
    pub fn new(params: RodParams, width: usize, height: usize) -> Result<RodTracker, tracking::TrackingError> {
        params.check()?;
        if width == 0 || height == 0 {
            return Err(tracking::TrackingError::BadImage { len: 0, width, height });
        }
        Ok(RodTracker {
            params,
            edge: EdgeModel::for_blur(params.radius_px, params.blur_sigma_px),
            width,
            height,
            tracks: Vec::new(),
            next_id: 0,
            previous: None,
        })
    }

    /// The parameters it was made with.
    pub fn params(&self) -> &RodParams {
        &self.params
    }

    /// Whether a projected half-length means the rod is seen end-on ([`END_ON_FRACTION`]).
    fn end_on(&self, half_length: f64) -> bool {
        half_length < END_ON_FRACTION * self.params.max_half_length_px
    }

    /// Starts tracks at known rods (e.g. annotated ones); the next frame refits them.
    pub fn add_tracks(&mut self, shapes: &[RodShape]) {
        for s in shapes {
            self.tracks.push(Track::new(self.next_id, *s, 1));
            self.next_id += 1;
        }
    }

    /// The first motion of rods whose rate is not known yet (new rods): pyramidal
    /// Lucas-Kanade of a window twice the rod's length around its centre, from the previous
    /// frame to `image`; it follows the rod's shadow as a whole, so a fast new rod starts its
    /// fit near where it went instead of where it was.
    fn first_motion(tracks: &mut [Track], motion: &mut WindowMotion) -> Result<(), tracking::TrackingError> {
        let new: Vec<usize> = (0..tracks.len()).filter(|&k| !tracks[k].has_rate).collect();
        if new.is_empty() {
            return Ok(());
        }
        let points: Vec<[f32; 2]> = new.iter().map(|&k| tracks[k].shape.centre.map(|v| v as f32)).collect();
        let Some(lk) = motion.track(&points)? else { return Ok(()) };
        for (i, &k) in new.iter().enumerate() {
            if lk.status[i] {
                let t = &mut tracks[k];
                t.rate[0] = lk.points[i][0] as f64 - t.shape.centre[0];
                t.rate[1] = lk.points[i][1] as f64 - t.shape.centre[1];
            }
        }
        Ok(())
    }

    /// The last refit of a placed rod and its observation (identity not set).
    fn judge(&self, scene: &mut Scene, q: &mut Placed, prior: f64, max_residual: f64) -> RodObservation {
        let p = &self.params;
        let normal = scene.fit(q, p.max_half_length_px, prior, FINAL_ITERATIONS);
        let quality = scene.quality(q, &normal);
        let measured = p.gates_passed(&quality, max_residual).iter().all(|&g| g);
        let end_on = self.end_on(q.shape.half_length);
        let resolved = quality.visible >= 0.97 && quality.outside <= 0.02;
        RodObservation { id: 0, shape: q.shape, quality, measured, resolved, end_on }
    }

    /// A second chance for rods measured in the previous frame whose refit here is not
    /// measured (a rod kicked by a collision is far from its constant-rate prediction): the
    /// fit is started again from the previous measurement moved by Lucas-Kanade of the
    /// rod's window, and from the previous measurement unmoved; the first start whose fit
    /// is measured replaces the refit, else the refit stays.
    fn retry_starts(
        &self,
        motion: &mut WindowMotion,
        scene: &mut Scene,
        judged: &mut [(Track, Option<RodObservation>)],
        retry: Vec<(usize, Placed)>,
        max_residual: f64,
    ) -> Result<(), tracking::TrackingError> {
        if retry.is_empty() {
            return Ok(());
        }
        let before: Vec<RodShape> = retry
            .iter()
            .map(|(j, _)| judged[*j].0.measured_before.expect("retried rods were measured before").0)
            .collect();
        let points: Vec<[f32; 2]> = before.iter().map(|b| b.centre.map(|v| v as f32)).collect();
        let Some(lk) = motion.track(&points)? else { return Ok(()) };
        for (i, ((j, q), b)) in retry.into_iter().zip(before).enumerate() {
            let mut starts = vec![b];
            if lk.status[i] {
                starts.insert(0, RodShape { centre: lk.points[i].map(|v| v as f64), ..b });
            }
            scene.remove(&q);
            let mut found = None;
            for start in starts {
                let mut a = scene.place(start);
                let obs = self.judge(scene, &mut a, b.half_length, max_residual);
                if obs.measured {
                    found = Some(obs);
                    break;
                }
                scene.remove(&a);
            }
            match found {
                Some(obs) => judged[j].1 = Some(obs),
                None => {
                    scene.place(q.shape);
                }
            }
        }
        Ok(())
    }

    /// Gives a rod born in this frame the identity of a track that was measured in the
    /// previous frame and lost in this one (its fit failed, e.g. a fast rod far from its
    /// predicted place): within 2.5 radii of the track's predicted centre, with a similar
    /// angle (0.5 rad, unless end-on) and projected length (35% of the full one), lowest
    /// combined distance first, one to one. The lost track's own fit is dropped.
    fn relink(&self, judged: &mut [(Track, Option<RodObservation>)]) {
        let p = &self.params;
        let gate = 2.5 * p.radius_px;
        let dh_gate = 0.35 * p.max_half_length_px + 2.0;
        let measured = |o: &Option<RodObservation>| o.is_some_and(|o| o.measured);
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (l, (tl, ol)) in judged.iter().enumerate() {
            let Some((before, _)) = tl.measured_before.filter(|_| tl.age > 0 && !measured(ol)) else { continue };
            let predicted = [before.centre[0] + tl.rate[0], before.centre[1] + tl.rate[1]];
            for (n, (tn, on)) in judged.iter().enumerate() {
                let Some(o) = on.filter(|o| o.measured && tn.age == 0) else { continue };
                let dist = (o.shape.centre[0] - predicted[0]).hypot(o.shape.centre[1] - predicted[1]);
                let end_on = o.end_on || self.end_on(before.half_length);
                let dtheta =
                    if end_on { 0.0 } else { angle_difference(before.theta + tl.rate[2], o.shape.theta).abs() };
                let dh = (o.shape.half_length - before.half_length).abs();
                if dist < gate && dtheta < 0.5 && dh < dh_gate {
                    pairs.push((dist / gate + dtheta / 0.5 + dh / dh_gate, l, n));
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut used = vec![false; judged.len()];
        for (_, l, n) in pairs {
            if used[l] || used[n] {
                continue;
            }
            (used[l], used[n]) = (true, true);
            let (id, age, rate, before) = {
                let t = &judged[l].0;
                (t.id, t.age, t.rate, t.measured_before)
            };
            let t = &mut judged[n].0;
            (t.id, t.age, t.rate, t.measured_before, t.has_rate) = (id, age, rate, before, true);
            judged[l].1 = None;
        }
    }

    /// The next frame (`width` x `height` grey levels, row-major); rods are fitted only to
    /// pixels where `mask` is non-zero (e.g. the container minus the pistons).
    pub fn push(&mut self, image: &[u8], mask: Option<&[u8]>) -> Result<RodFrame, tracking::TrackingError> {
        let (w, h) = (self.width, self.height);
        if image.len() != w * h || mask.is_some_and(|m| m.len() != w * h) {
            return Err(tracking::TrackingError::BadImage { len: image.len(), width: w, height: h });
        }
        let p = self.params;
        let dark = darkness(image, w, h, mask);
        let mut scene = Scene::new(&dark.value, w, h, mask, self.edge);

        let mut motion = WindowMotion::new(self.previous.as_deref(), image, w, h, &p);
        Self::first_motion(&mut self.tracks, &mut motion)?;
        // Predict and refit the known rods.
        let mut placed: Vec<Placed> = self
            .tracks
            .iter()
            .map(|t| {
                let s = &t.shape;
                scene.place(RodShape {
                    centre: [s.centre[0] + t.rate[0], s.centre[1] + t.rate[1]],
                    theta: s.theta + t.rate[2],
                    half_length: (s.half_length + t.rate[3]).clamp(0.0, p.max_half_length_px),
                })
            })
            .collect();
        let priors: Vec<f64> = placed.iter().map(|q| q.shape.half_length).collect();
        let mut normals: Vec<crate::scene::Normal> = Vec::with_capacity(placed.len());
        // Later sweeps skip the rods whose first step of the previous sweep was already tiny.
        for sweep in 0..p.sweeps.max(1) {
            for (k, q) in placed.iter_mut().enumerate() {
                if sweep > 0 && normals[k].first_step < 0.02 {
                    continue;
                }
                let n = scene.fit(q, p.max_half_length_px, priors[k], p.iterations);
                if sweep == 0 {
                    normals.push(n);
                } else {
                    normals[k] = n;
                }
            }
        }

        // A fit that lies on back-light has lost its rod (e.g. one that moved much farther
        // than predicted): take it out so that the rod's shadow is found again below and
        // relinked to the track.
        let mut lost = vec![false; placed.len()];
        for (k, q) in placed.iter().enumerate() {
            if scene.quality(q, &normals[k]).false_shadow > 2.0 * p.max_false_shadow {
                scene.remove(q);
                lost[k] = true;
            }
        }

        // New rods in unexplained shadow.
        let mut born = Vec::new();
        for _ in 0..p.detect_rounds {
            let unexplained = scene.unexplained(0.5);
            let dist = chamfer_distance(&unexplained, w, h);
            let found = seeds(&dist, w, h, (0.6 * p.radius_px) as f32, p.radius_px);
            let mut added = 0;
            for seed in found {
                let i = seed[1] * w + seed[0];
                if dark.value[i] - scene.model(i) <= 0.5 {
                    continue;
                }
                let mut q = scene.place(propose(&unexplained, w, h, seed, p.radius_px, p.max_half_length_px, 24));
                let prior = q.shape.half_length;
                let normal = scene.fit(&mut q, p.max_half_length_px, prior, 2 * p.iterations);
                let quality = scene.quality(&q, &normal);
                if quality.false_shadow <= p.max_false_shadow && quality.visible >= 0.5 {
                    born.push((q, normal));
                    added += 1;
                } else {
                    scene.remove(&q);
                }
            }
            if added == 0 {
                break;
            }
        }

        // Drop rods that fit no shadow, left the image, or duplicate an older rod.
        let mut tracks = std::mem::take(&mut self.tracks);
        for (q, normal) in born {
            tracks.push(Track::new(self.next_id, q.shape, 0));
            self.next_id += 1;
            placed.push(q);
            normals.push(normal);
        }
        let mut keep = vec![true; tracks.len()];
        lost.resize(tracks.len(), false);
        for k in 0..tracks.len() {
            if lost[k] {
                keep[k] = false;
                continue;
            }
            let q = scene.quality(&placed[k], &normals[k]);
            let c = placed[k].shape.centre;
            let in_image = c[0] >= -0.5 && c[1] >= -0.5 && c[0] <= w as f64 - 0.5 && c[1] <= h as f64 - 0.5;
            let in_mask = in_image && mask.is_none_or(|m| m[c[1].round() as usize * w + c[0].round() as usize] != 0);
            if q.false_shadow > 2.0 * p.max_false_shadow || q.outside > 0.6 || !in_mask {
                keep[k] = false;
            }
        }
        for a in 0..tracks.len() {
            for b in a + 1..tracks.len() {
                if !(keep[a] && keep[b]) {
                    continue;
                }
                let (sa, sb) = (&placed[a].shape, &placed[b].shape);
                let close = (sa.centre[0] - sb.centre[0]).hypot(sa.centre[1] - sb.centre[1]) < p.radius_px;
                let end_on = self.end_on(sa.half_length.min(sb.half_length));
                if close && (end_on || angle_difference(sa.theta, sb.theta).abs() < 0.35) {
                    let younger = if tracks[a].age >= tracks[b].age { b } else { a };
                    keep[younger] = false;
                }
            }
        }
        for (k, q) in placed.iter().enumerate() {
            if !keep[k] && !lost[k] {
                scene.remove(q);
            }
        }
        // Refit the rods kept and judge them; removed rods have no observation. A rod that
        // fits the frame leaves a residual near the noise; one that explains a union of
        // other shadows leaves a larger one.
        let max_residual = (p.max_residual_noise * dark.noise as f64).max(0.03);
        let mut judged: Vec<(Track, Option<RodObservation>)> = Vec::with_capacity(tracks.len());
        // Rods measured in the previous frame whose refit is not measured in this one.
        let mut retry: Vec<(usize, Placed)> = Vec::new();
        for (k, (t, mut q)) in tracks.into_iter().zip(placed).enumerate() {
            if !keep[k] {
                judged.push((t, None));
                continue;
            }
            // A longer run to converge: fast rods start far from their prediction.
            let prior = q.shape.half_length;
            let obs = self.judge(&mut scene, &mut q, prior, max_residual);
            if !obs.measured && t.measured_before.is_some() {
                retry.push((judged.len(), q));
            }
            judged.push((t, Some(obs)));
        }
        self.retry_starts(&mut motion, &mut scene, &mut judged, retry, max_residual)?;
        self.relink(&mut judged);

        let mut survivors = Vec::with_capacity(judged.len());
        let mut rods = Vec::with_capacity(judged.len());
        let mut links = Vec::new();
        for (mut t, obs) in judged {
            let Some(mut obs) = obs else { continue };
            obs.id = t.id;
            rods.push(obs);
            if obs.measured {
                if let Some((before, was_resolved)) = t.measured_before {
                    let end_on = obs.end_on || self.end_on(before.half_length);
                    let both = obs.resolved && was_resolved;
                    let link = RodLink { id: t.id, from: before, to: obs.shape, resolved: both, end_on };
                    let d = link.displacement();
                    t.rate = [
                        d[0],
                        d[1],
                        if end_on { 0.0 } else { link.rotation() },
                        obs.shape.half_length - before.half_length,
                    ];
                    links.push(link);
                }
                t.missed = 0;
                t.measured_before = Some((obs.shape, obs.resolved));
            } else {
                t.missed += 1;
                t.measured_before = None;
            }
            t.shape = obs.shape;
            t.age += 1;
            if t.missed <= p.max_missed {
                survivors.push(t);
            }
        }
        self.tracks = survivors;
        match &mut self.previous {
            Some(prev) => prev.copy_from_slice(image),
            None => self.previous = Some(image.to_vec()),
        }
        Ok(RodFrame { rods, links, max_residual })
    }
}
