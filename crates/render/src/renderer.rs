//! One camera of one view: projects a [`Snapshot`] and runs the camera model of the crate
//! docs to produce a frame.

use crate::capsule::Capsule;
use crate::dirty::Dirty;
use crate::dispatch::dispatch;
use crate::frame::{Frame, Pixel};
use crate::motion;
use crate::noise::{self, Noise};
use crate::optics::{Gaussian, Illumination, Response};
use crate::pistons;
use config::View;
use config::{Camera, Geometry, Snapshot};
use std::cell::RefCell;
use std::ops::Range;

/// Width of the fixed walls' outline when `container_edges` is on, px.
const WALL_LINE_PX: f64 = 2.0;

/// A synthetic camera for one view, built once and shared (it is `Sync`) by the threads
/// that render frames.
#[derive(Debug, Clone)]
pub struct Renderer {
    camera: Camera,
    view: View,
    geometry: Geometry,
    seed: u64,
    half_segment_m: f64,
    radius_m: f64,
    center: [f64; 2],
    px_per_m: f64,
    /// Back-light in linear 8-bit units.
    illumination: Illumination,
    shadow_linear: f32,
    piston_linear: f32,
    blur: Option<Gaussian>,
    wall_rows: Option<Vec<f32>>,
}

/// Rows of rod coverage drawn at a time, so that a band (256 KB at 1024 columns) is still in
/// cache when the irradiance is computed from it, and few capsules are split between bands.
const BAND_ROWS: usize = 64;

/// Per-thread buffers reused from frame to frame, so that rendering does not allocate
/// (and fault in) a fresh image every time. `coverage` (a band of [`BAND_ROWS`] rows) is
/// all zero between bands: each row is cleared as soon as it has been read (`clean` says a
/// frame finished, so a frame interrupted by a panic cannot leak shadows into the next one).
#[derive(Default)]
struct Scratch {
    clean: bool,
    coverage: Vec<f32>,
    /// The rods' shadows, `instants` runs of equal length (one per sub-exposure).
    shadows: Vec<Capsule>,
    instants: usize,
    sub_exposure: Vec<f32>,
    columns: Vec<f32>,
    /// The last 2R + 1 irradiance rows, R the blur radius (row i in slot i mod 2R + 1).
    ring: Vec<f32>,
    slots: Vec<usize>,
    padded: Vec<f32>,
    line: Vec<f32>,
    dirty: Dirty,
    runs: Vec<std::ops::Range<usize>>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

impl Renderer {
    /// A camera from its configuration, for rods `rod_length_m` tip to tip and
    /// `rod_diameter_m` thick, in the box `geometry`; `seed` seeds the noise.
    pub fn new(
        camera: &Camera,
        view: View,
        rod_length_m: f64,
        rod_diameter_m: f64,
        geometry: Geometry,
        seed: u64,
    ) -> Renderer {
        let (w, h) = (camera.width_px, camera.height_px);
        let response8 = Response { gamma: camera.gamma as f32, full: 255.0 };
        let px_per_m = camera.px_per_mm * 1e3;
        let wall_rows = camera.container_edges.then(|| {
            pistons::wall_rows(h, camera.center()[1], px_per_m, view.wall_half_extent(&geometry), WALL_LINE_PX)
        });
        Renderer {
            camera: camera.clone(),
            view,
            geometry,
            seed,
            half_segment_m: ((rod_length_m - rod_diameter_m) / 2.0).max(0.0),
            radius_m: rod_diameter_m / 2.0,
            center: camera.center(),
            px_per_m,
            illumination: Illumination::new(w, h, response8.linear(camera.background) as f64, camera.falloff),
            shadow_linear: response8.linear(camera.shadow),
            piston_linear: response8.linear(camera.piston),
            blur: Gaussian::new(camera.blur_sigma_px),
            wall_rows,
        }
    }

    /// Which camera this renders.
    pub fn view(&self) -> View {
        self.view
    }

    /// The camera's settings.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// Frame width, px.
    pub fn width(&self) -> usize {
        self.camera.width_px
    }

    /// Frame height, px.
    pub fn height(&self) -> usize {
        self.camera.height_px
    }

    /// 8 or 16: which of [`Renderer::render`] and [`Renderer::render_u16`] the camera asks for.
    pub fn bit_depth(&self) -> u32 {
        self.camera.bit_depth
    }

    /// The shadow of a rod with centre `position` (m) and unit `axis`, in pixel coordinates.
    pub fn capsule(&self, position: [f64; 3], axis: [f64; 3]) -> Capsule {
        let p = self.view.project(position);
        let a = self.view.project(axis);
        let c = [self.center[0] + p[0] * self.px_per_m, self.center[1] + p[1] * self.px_per_m];
        let h = self.half_segment_m * self.px_per_m;
        Capsule {
            a: [c[0] - a[0] * h, c[1] - a[1] * h],
            b: [c[0] + a[0] * h, c[1] + a[1] * h],
            radius: self.radius_m * self.px_per_m,
        }
    }

    /// The rods' shadow coverage in [0, 1] per pixel (row-major), averaged over the exposure,
    /// before illumination, blur and noise; pistons and walls are not included.
    pub fn shadow_coverage(&self, snapshot: &Snapshot) -> Vec<f32> {
        let mut s = Scratch::default();
        self.prepare(snapshot, &mut s);
        let mut coverage = vec![0.0; self.width() * self.height()];
        dispatch!(draw_all_avx512, draw_all_avx2, draw_all, self, &mut s, &mut coverage);
        coverage
    }

    /// The 8-bit frame `frame_index` (which, with the seed and view, fixes the noise).
    pub fn render(&self, snapshot: &Snapshot, frame_index: u64) -> Frame<u8> {
        self.render_as(snapshot, frame_index)
    }

    /// The same image on a 16-bit scale (levels and noise scaled by 65535/255).
    pub fn render_u16(&self, snapshot: &Snapshot, frame_index: u64) -> Frame<u16> {
        self.render_as(snapshot, frame_index)
    }

    /// The frame with samples of type `P`.
    pub fn render_as<P: Pixel>(&self, snapshot: &Snapshot, frame_index: u64) -> Frame<P> {
        SCRATCH.with(|s| {
            let s = &mut *s.borrow_mut();
            self.render_with(snapshot, frame_index, s)
        })
    }

    fn render_with<P: Pixel>(&self, snapshot: &Snapshot, frame_index: u64, s: &mut Scratch) -> Frame<P> {
        if !s.clean {
            s.coverage.fill(0.0);
        }
        s.clean = false;
        s.coverage.resize(BAND_ROWS.min(self.height()) * self.width(), 0.0);
        self.prepare(snapshot, s);
        let frame =
            dispatch!(compose_rows_avx512::<P>, compose_rows_avx2::<P>, compose_rows::<P>, self, s, frame_index);
        s.clean = true;
        frame
    }

    /// The frame's shadows before drawing: the capsules of every sub-exposure instant into
    /// `s.shadows` (one instant after the other), the pistons' column coverage into
    /// `s.columns`, and the blocks where the image is not the smooth back-light into
    /// `s.dirty`.
    fn prepare(&self, snap: &Snapshot, s: &mut Scratch) {
        s.columns.clear();
        s.columns.resize(self.width(), 0.0);
        s.dirty.reset(self.width(), self.height());
        s.shadows.clear();
        let exposure_s = self.camera.exposure_us * 1e-6;
        let moving = snap.velocity.len() == snap.len() && snap.angular_velocity.len() == snap.len();
        s.instants = if exposure_s > 0.0 && moving {
            let reach = self.half_segment_m + self.radius_m;
            let piston_speed = self.geometry.pistons(snap.time).1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let rods = motion::sub_exposures(&snap.velocity, &snap.angular_velocity, reach, exposure_s, self.px_per_m);
            let pistons =
                motion::sub_exposures(&[[piston_speed, 0.0, 0.0]], &[[0.0; 3]], 0.0, exposure_s, self.px_per_m);
            rods.max(pistons)
        } else {
            1
        };
        let cx = self.center[0];
        if let Some(rows) = &self.wall_rows {
            for (row, _) in rows.iter().enumerate().filter(|(_, &e)| e > 0.0) {
                s.dirty.mark_rect(0.0, self.width() as f64, row as f64, row as f64);
            }
        }
        if s.instants == 1 {
            self.add_shadows(snap.position.iter().copied().zip(snap.axis.iter().copied()), s);
            pistons::add_piston_columns(&mut s.columns, cx, self.px_per_m, snap.piston_x, 1.0);
            for face in snap.piston_x {
                let col = cx + face * self.px_per_m;
                s.dirty.mark_rect(col - 1.0, col + 1.0, 0.0, self.height() as f64);
            }
            return;
        }
        s.dirty.mark_all();
        let piston_velocity = self.geometry.pistons(snap.time).1;
        let weight = 1.0 / s.instants as f32;
        for dt in motion::offsets(exposure_s, s.instants) {
            let poses = snap
                .position
                .iter()
                .zip(&snap.axis)
                .zip(snap.velocity.iter().zip(&snap.angular_velocity))
                .map(|((&p, &a), (&v, &o))| motion::advance(p, a, v, o, dt));
            self.add_shadows(poses, s);
            let faces = [0, 1].map(|k| snap.piston_x[k] + piston_velocity[k] * dt);
            pistons::add_piston_columns(&mut s.columns, cx, self.px_per_m, faces, weight);
        }
    }

    /// The shadows of rods at the given (position, axis) poses onto `s.shadows`, their
    /// bounding boxes into `s.dirty`.
    fn add_shadows(&self, poses: impl Iterator<Item = ([f64; 3], [f64; 3])>, s: &mut Scratch) {
        for (p, a) in poses {
            let c = self.capsule(p, a);
            let reach = c.radius + std::f64::consts::FRAC_1_SQRT_2; // as far as coverage reaches
            let (top, bottom) = c.row_extent();
            s.dirty.mark_rect(c.a[0].min(c.b[0]) - reach, c.a[0].max(c.b[0]) + reach, top, bottom);
            s.shadows.push(c);
        }
    }

    /// The rods' coverage of image rows `rows` into `band` (all zero, holding those rows):
    /// per instant the union of the `shadows` (`instants` equal runs of them), averaged over
    /// the instants in their order.
    #[inline(always)]
    fn draw_band(
        &self,
        shadows: &[Capsule],
        instants: usize,
        rows: Range<usize>,
        band: &mut [f32],
        sub: &mut Vec<f32>,
    ) {
        let w = self.width();
        let meets = |c: &&Capsule| {
            let (top, bottom) = c.row_extent();
            top < rows.end as f64 && bottom >= rows.start as f64
        };
        if instants == 1 {
            for c in shadows.iter().filter(meets) {
                c.rasterise_rows(band, w, rows.clone());
            }
            return;
        }
        let weight = 1.0 / instants as f32;
        sub.resize(band.len(), 0.0);
        for instant in shadows.chunks((shadows.len() / instants).max(1)) {
            sub.fill(0.0);
            for c in instant.iter().filter(meets) {
                c.rasterise_rows(sub, w, rows.clone());
            }
            for (c, &v) in band.iter_mut().zip(sub.iter()) {
                *c += weight * v;
            }
        }
    }
}

/// The frame from the coverage, one row at a time: irradiance rows enter a ring as the blur's
/// vertical pass needs them, and each output row is blurred, made noisy and quantised while
/// it is in cache.
#[inline(always)]
fn compose_rows<P: Pixel>(r: &Renderer, s: &mut Scratch, frame_index: u64) -> Frame<P> {
    let (w, h) = (r.width(), r.height());
    // Irradiance: back-light, darkened to the piston level by the pistons and walls and to
    // the shadow level by the rods, as an opaque layer over each. Per column the
    // unobstructed light is light_row·open + piston_part.
    let scale = P::FULL / 255.0;
    let piston = r.piston_linear * scale;
    let shadow = r.shadow_linear * scale;
    let (open, piston_part): (Vec<f32>, Vec<f32>) = s
        .columns
        .iter()
        .zip(&r.illumination.col_term)
        .map(|(&p, &ct)| ((1.0 - p) * scale, piston * p - ct * (1.0 - p) * scale))
        .unzip();
    let radius = r.blur.as_ref().map_or(0, |g| g.radius());
    let ring_rows = 2 * radius + 1;
    s.ring.resize(ring_rows * w, 0.0);
    s.line.resize(w, 0.0);
    s.padded.resize(w + 2 * radius, 0.0);

    let noise = Noise { read_sigma: (r.camera.noise_sigma as f32) * scale, shot: (r.camera.shot_noise as f32) * scale };
    let key = noise::frame_key(r.seed, r.view.id(), frame_index);
    let response = Response { gamma: r.camera.gamma as f32, full: P::FULL };
    // Written row by row, each sample once (no zero fill first).
    let mut data = Vec::with_capacity(w * h);
    let mut next = 0;
    // next % ring_rows, kept as a counter: a division here is rematerialised in the
    // irradiance loop.
    let mut next_slot = 0;
    // row % ring_rows, likewise.
    let mut row_slot = 0;
    let mut band = 0..0;
    for row in 0..h {
        while next <= (row + radius).min(h - 1) {
            if next == band.end {
                band = next..(next + BAND_ROWS).min(h);
                let cover = &mut s.coverage[..band.len() * w];
                r.draw_band(&s.shadows, s.instants, band.clone(), cover, &mut s.sub_exposure);
            }
            let light = r.illumination.row_term[next];
            let wall = r.wall_rows.as_ref().map_or(0.0, |e| e[next]);
            let cover = &mut s.coverage[(next - band.start) * w..][..w];
            let slot = &mut s.ring[next_slot * w..][..w];
            irradiance_row(slot, cover, &open, &piston_part, [light, wall, piston, shadow]);
            next += 1;
            next_slot = if next_slot + 1 == ring_rows { 0 } else { next_slot + 1 };
        }
        // The blurred runs, and the sharp irradiance between them.
        let line = &mut s.line;
        let here = row_slot * w;
        let sharp = &s.ring[here..here + w];
        let mut done = 0;
        if let Some(g) = &r.blur {
            s.slots.clear();
            // The kernel rows' slots from this row's: they are within `radius` of it.
            s.slots.extend((0..ring_rows).map(|k| {
                let y = (row + k).saturating_sub(radius).min(h - 1);
                let slot = row_slot + ring_rows + y - row;
                if slot >= 2 * ring_rows {
                    slot - 2 * ring_rows
                } else if slot >= ring_rows {
                    slot - ring_rows
                } else {
                    slot
                }
            }));
            s.dirty.runs(row, radius, w, &mut s.runs);
            for run in &s.runs {
                line[done..run.start].copy_from_slice(&sharp[done..run.start]);
                let wide = run.start.saturating_sub(radius)..(run.end + radius).min(w);
                g.vertical(&s.ring, w, &s.slots, wide, &mut s.padded);
                g.horizontal(&s.padded, run.clone(), line);
                done = run.end;
            }
        }
        line[done..].copy_from_slice(&sharp[done..]);
        if response.gamma == 1.0 {
            noise.extend_noisy(key, row, line, &mut data, P::quantise);
        } else {
            noise.extend_noisy(key, row, line, &mut data, |v| P::quantise(response.apply(v)));
        }
        row_slot = if row_slot + 1 == ring_rows { 0 } else { row_slot + 1 };
    }
    Frame { width: w, height: h, data }
}

/// One row of irradiance into `slot` from its rod coverage `cover` (cleared on the way),
/// the columns' open fraction and piston part; `[light, wall, piston, shadow]`: the row's
/// back-light term, its wall-line coverage, and the piston and shadow levels.
#[inline(always)]
fn irradiance_row(slot: &mut [f32], cover: &mut [f32], open: &[f32], piston_part: &[f32], levels: [f32; 4]) {
    let [light, wall, piston, shadow] = levels;
    let n = slot.len();
    let (cover, open, piston_part) = (&mut cover[..n], &open[..n], &piston_part[..n]);
    // Off the wall lines (wall = 0) the piston blend adds exactly 0 and is skipped.
    if wall == 0.0 {
        for i in 0..n {
            let base = light * open[i] + piston_part[i];
            slot[i] = base + (shadow - base) * cover[i];
            cover[i] = 0.0;
        }
        return;
    }
    for i in 0..n {
        let base = light * open[i] + piston_part[i];
        let base = base + (piston - base) * wall;
        slot[i] = base + (shadow - base) * cover[i];
        cover[i] = 0.0;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn compose_rows_avx2<P: Pixel>(r: &Renderer, s: &mut Scratch, frame_index: u64) -> Frame<P> {
    compose_rows(r, s, frame_index)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512bw,avx512dq,avx512vl")]
unsafe fn compose_rows_avx512<P: Pixel>(r: &Renderer, s: &mut Scratch, frame_index: u64) -> Frame<P> {
    compose_rows(r, s, frame_index)
}

/// [`Renderer::draw_band`] of the whole image.
#[inline(always)]
fn draw_all(r: &Renderer, s: &mut Scratch, coverage: &mut [f32]) {
    r.draw_band(&s.shadows, s.instants, 0..r.height(), coverage, &mut s.sub_exposure);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn draw_all_avx2(r: &Renderer, s: &mut Scratch, coverage: &mut [f32]) {
    draw_all(r, s, coverage)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512bw,avx512dq,avx512vl")]
unsafe fn draw_all_avx512(r: &Renderer, s: &mut Scratch, coverage: &mut [f32]) {
    draw_all(r, s, coverage)
}

#[cfg(test)]
mod tests {
    use super::*;
    use config::Config;

    /// Every dispatch path the CPU can run (generic, AVX2, AVX-512) gives the same frame,
    /// with blur, noise and shot noise, for rods spread over the image.
    #[test]
    fn dispatch_paths_give_the_same_pixels() {
        let camera = Camera { shot_noise: 0.5, ..Camera::default() };
        let r = Renderer::new(&camera, View::Bottom, 3e-3, 1e-3, Config::embedded_default().geometry(), 3);
        let mut snap = Snapshot { piston_x: r.geometry.pistons(0.0).0, ..Snapshot::default() };
        for i in 0..200 {
            let t = i as f64 * 0.61;
            snap.position.push([0.018 * t.sin(), 0.014 * (1.7 * t).cos(), 0.0]);
            snap.axis.push([t.cos(), t.sin(), 0.3]);
        }
        let frame = |path: fn(&Renderer, &mut Scratch, u64) -> Frame<u8>| {
            let mut s = Scratch::default();
            s.coverage.resize(BAND_ROWS * r.width(), 0.0);
            r.prepare(&snap, &mut s);
            path(&r, &mut s, 5)
        };
        let generic = frame(compose_rows::<u8>);
        assert!(generic.data.iter().any(|&v| v < 100), "the rods' shadows are drawn");
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") {
                assert!(frame(|r, s, k| unsafe { compose_rows_avx2(r, s, k) }) == generic, "AVX2");
            }
            if crate::dispatch::has_avx512() {
                assert!(frame(|r, s, k| unsafe { compose_rows_avx512(r, s, k) }) == generic, "AVX-512");
            }
        }
    }
}
