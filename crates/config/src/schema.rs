//! The configuration schema: every key of `config.toml`, with its unit in its name.
//!
//! Defaults reproduce the paper's PFC71 case (367 rods of 3 mm, Puzyrev et al. 2021);
//! `deny_unknown_fields` turns a misspelt key into an error that names it.

use serde::{Deserialize, Serialize};

/// A whole configuration file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// Seed of the random placement, velocities and camera noise.
    pub seed: u64,
    /// `[container]`: the box.
    pub container: Container,
    /// `[pistons]`: the drive.
    pub pistons: Pistons,
    /// `[particles]`: the rods.
    pub particles: Particles,
    /// `[walls]`: the walls' material.
    pub walls: Walls,
    /// `[gravity]`: a constant body acceleration.
    pub gravity: Gravity,
    /// `[run]`: time step, warm-up, frames.
    pub run: Run,
    /// `[initial]`: explicit starting rods.
    pub initial: Initial,
    /// `[camera]`: the two synthetic cameras.
    pub camera: Cameras,
    /// `[density]`: the shadow-density analysis.
    pub density: DensityAnalysis,
    /// `[velocity]`: the velocity analysis.
    pub velocity: VelocityAnalysis,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            seed: 1,
            container: Container::default(),
            pistons: Pistons::default(),
            particles: Particles::default(),
            walls: Walls::default(),
            gravity: Gravity::default(),
            run: Run::default(),
            initial: Initial::default(),
            camera: Cameras::default(),
            density: DensityAnalysis::default(),
            velocity: VelocityAnalysis::default(),
        }
    }
}

/// The box: cross-section `width_mm` (y) x `height_mm` (z), mean piston gap `gap_mm` (x).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Container {
    /// Extent along y, mm.
    pub width_mm: f64,
    /// Extent along z, mm.
    pub height_mm: f64,
    /// Mean gap L between the piston faces along x, mm.
    pub gap_mm: f64,
}

impl Default for Container {
    fn default() -> Self {
        Container { width_mm: 30.0, height_mm: 30.0, gap_mm: 40.0 }
    }
}

/// How the two pistons (the x walls) move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PistonMode {
    /// Both faces move out together: x = ∓(L/2 + A cos(2πft + φ0)) (Vip-Gran).
    Mirror,
    /// Both faces move by +A cos(2πft + φ0): the volume is conserved.
    Parallel,
    /// Faces stay at x = ∓L/2.
    Fixed,
}

/// `[pistons]`: faces at ∓(L/2 + A cos(2πft + φ0)) (mirror) or both at +A cos(…) (parallel).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Pistons {
    /// Amplitude A, mm.
    pub amplitude_mm: f64,
    /// Frequency f, Hz.
    pub frequency_hz: f64,
    /// How the faces move: mirror, parallel or fixed.
    pub mode: PistonMode,
    /// φ0; 0 means the widest separation at t = 0.
    pub phase_deg: f64,
}

impl Default for Pistons {
    fn default() -> Self {
        Pistons { amplitude_mm: 4.0, frequency_hz: 15.0, mode: PistonMode::Mirror, phase_deg: 0.0 }
    }
}

/// The rods: monodisperse spherocylinders; `length_mm` is tip to tip.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Particles {
    /// Number of rods.
    pub count: usize,
    /// Tip-to-tip length, mm (equal to the diameter: spheres).
    pub length_mm: f64,
    /// Diameter, mm.
    pub diameter_mm: f64,
    /// Material density, kg/m³.
    pub density_kg_m3: f64,
    /// Young's modulus, GPa (Hertz contact).
    pub youngs_modulus_gpa: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
    /// Normal coefficient of restitution of rod–rod impacts.
    pub restitution: f64,
    /// Coulomb coefficient μ of rod–rod contacts (0: frictionless, the paper's model); the
    /// tangential spring and dashpot follow from the material (docs/model.md, "Friction").
    pub friction: f64,
    /// Speed of every rod at random placement (random directions).
    pub initial_speed_m_s: f64,
    /// Angular speed of every rod at random placement (random axes perpendicular to the rod).
    pub initial_angular_speed_rad_s: f64,
}

impl Default for Particles {
    fn default() -> Self {
        Particles {
            count: 367,
            length_mm: 3.0,
            diameter_mm: 1.0,
            density_kg_m3: 7850.0,
            youngs_modulus_gpa: 1.0,
            poisson_ratio: 0.3,
            restitution: 0.8,
            friction: 0.0,
            initial_speed_m_s: 0.3,
            initial_angular_speed_rad_s: 0.0,
        }
    }
}

/// A wall's material; the six walls share `[walls]` unless overridden per wall.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Young's modulus, GPa.
    pub youngs_modulus_gpa: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
    /// Normal coefficient of restitution of rod–wall impacts.
    pub restitution: f64,
    /// Coulomb coefficient μ of rod–wall contacts.
    pub friction: f64,
}

/// Per-wall overrides of the wall material (any key left out keeps `[walls]`'s value).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialOverride {
    /// Young's modulus, GPa.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub youngs_modulus_gpa: Option<f64>,
    /// Poisson's ratio.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub poisson_ratio: Option<f64>,
    /// Normal coefficient of restitution.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub restitution: Option<f64>,
    /// Coulomb coefficient μ.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
}

/// The six walls, in the order `left` (piston at -x), `right` (piston at +x), `y_min`,
/// `y_max`, `z_min`, `z_max`.
pub const WALL_NAMES: [&str; 6] = ["left", "right", "y_min", "y_max", "z_min", "z_max"];

/// `[walls]`: the material of all six walls, with per-wall overrides.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Walls {
    /// Young's modulus, GPa.
    pub youngs_modulus_gpa: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
    /// Normal coefficient of restitution of rod–wall impacts.
    pub restitution: f64,
    /// Coulomb coefficient μ of rod–wall contacts (0: frictionless walls).
    pub friction: f64,
    /// Overrides for the left piston (at −x).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub left: Option<MaterialOverride>,
    /// Overrides for the right piston (at +x).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub right: Option<MaterialOverride>,
    /// Overrides for the wall at −y.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub y_min: Option<MaterialOverride>,
    /// Overrides for the wall at +y.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub y_max: Option<MaterialOverride>,
    /// Overrides for the wall at −z.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub z_min: Option<MaterialOverride>,
    /// Overrides for the wall at +z.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub z_max: Option<MaterialOverride>,
}

impl Default for Walls {
    fn default() -> Self {
        Walls {
            youngs_modulus_gpa: 6.0,
            poisson_ratio: 0.3,
            restitution: 0.8,
            friction: 0.0,
            left: None,
            right: None,
            y_min: None,
            y_max: None,
            z_min: None,
            z_max: None,
        }
    }
}

impl Walls {
    /// The material of wall `i` (index into [`WALL_NAMES`]), overrides applied.
    pub fn material(&self, i: usize) -> Material {
        let o = [&self.left, &self.right, &self.y_min, &self.y_max, &self.z_min, &self.z_max][i];
        let o = o.clone().unwrap_or_default();
        Material {
            youngs_modulus_gpa: o.youngs_modulus_gpa.unwrap_or(self.youngs_modulus_gpa),
            poisson_ratio: o.poisson_ratio.unwrap_or(self.poisson_ratio),
            restitution: o.restitution.unwrap_or(self.restitution),
            friction: o.friction.unwrap_or(self.friction),
        }
    }
}

/// `[gravity]`: a body acceleration on every rod (none in microgravity).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Gravity {
    /// A constant body acceleration, e.g. residual g-jitter along x.
    pub acceleration_m_s2: [f64; 3],
}

impl Default for Gravity {
    fn default() -> Self {
        Gravity { acceleration_m_s2: [0.0; 3] }
    }
}

/// A value that is either computed ("auto") or given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Auto<T> {
    /// Computed ("auto" in TOML).
    Auto,
    /// Given.
    Value(T),
}

impl<T: Serialize> Serialize for Auto<T> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Auto::Auto => s.serialize_str("auto"),
            Auto::Value(v) => v.serialize(s),
        }
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Auto<T> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw<T> {
            Text(String),
            Value(T),
        }
        match Raw::<T>::deserialize(d)? {
            Raw::Text(s) if s == "auto" => Ok(Auto::Auto),
            Raw::Text(s) => Err(serde::de::Error::custom(format!("expected \"auto\" or a number, found \"{s}\""))),
            Raw::Value(v) => Ok(Auto::Value(v)),
        }
    }
}

/// Which mass damps a contact (docs/model.md, "Off-centre contacts").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DampingMass {
    /// The paper's model: m* = mi·mj/(mi+mj) (a wall: m).
    Translational,
    /// The true normal effective mass, rotation included; restitutes e off-centre too.
    Effective,
}

/// `[run]`: the integration and the recording.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Run {
    /// Integration step in µs, or "auto": t_c / `dt_divisor` (see dem-core's `timestep`).
    pub dt_us: Auto<f64>,
    /// With `dt_us = "auto"`: how many steps resolve one Hertz contact.
    pub dt_divisor: f64,
    /// Whole periods simulated before frame 0 (not recorded).
    pub warmup_periods: u32,
    /// Frames recorded after the warm-up.
    pub frames: usize,
    /// Frames per second of the recording (a whole multiple of the piston frequency).
    pub fps: f64,
    /// The mass in the dashpot of a contact: the rods' translational or the contact's effective mass.
    pub damping_mass: DampingMass,
    /// Clamp F_n ≥ 0 (no attractive tail); the default lets e restitute exactly.
    pub clamp_attraction: bool,
    /// Wall-clock seconds between flushes (and checkpoints) of trajectory.h5.
    pub flush_interval_s: f64,
}

impl Default for Run {
    fn default() -> Self {
        Run {
            dt_us: Auto::Auto,
            dt_divisor: 50.0,
            warmup_periods: 30,
            frames: 10_000,
            fps: 900.0,
            damping_mass: DampingMass::Translational,
            clamp_attraction: false,
            flush_interval_s: 5.0,
        }
    }
}

/// `[[initial.particles]]`: explicit initial rods; replaces random placement when present.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Initial {
    /// The rods, one table each.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub particles: Vec<InitialParticle>,
}

/// One rod of `[[initial.particles]]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialParticle {
    /// Centre, mm.
    pub position_mm: [f64; 3],
    /// Axis direction (normalised on reading).
    pub axis: [f64; 3],
    /// Centre-of-mass velocity, m/s.
    #[serde(default)]
    pub velocity_m_s: [f64; 3],
    /// Angular velocity, rad/s.
    #[serde(default)]
    pub angular_velocity_rad_s: [f64; 3],
}

/// `[camera]`: the bottom view (looking along z) and the front view (looking along y).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Cameras {
    /// `[camera.bottom]`.
    pub bottom: Camera,
    /// `[camera.front]`.
    pub front: Camera,
}

/// A back-lit orthographic camera (docs/model.md, "Coordinates, units, phase"): container centre at
/// `center_px` (default ((W-1)/2, (H-1)/2)), `px_per_mm` pixels per millimetre.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Camera {
    /// Image width, px.
    pub width_px: usize,
    /// Image height, px.
    pub height_px: usize,
    /// Pixels per millimetre.
    pub px_per_mm: f64,
    /// Pixel (col, row) of the container centre; "auto" is the image centre.
    pub center_px: Auto<[f64; 2]>,
    /// Grey level of the back-light at the image centre.
    pub background: f64,
    /// Grey level inside a rod's shadow.
    pub shadow: f64,
    /// Grey level of the pistons.
    pub piston: f64,
    /// Relative drop of the back-light from the centre to the image corners.
    pub falloff: f64,
    /// Gaussian optical blur, px (standard deviation).
    pub blur_sigma_px: f64,
    /// Read noise, grey levels (Gaussian).
    pub noise_sigma: f64,
    /// Shot noise: variance per grey level of signal (0 = none).
    pub shot_noise: f64,
    /// Response curve exponent applied to the normalised grey level (1 = linear).
    pub gamma: f64,
    /// Exposure time for motion blur; 0 = instantaneous.
    pub exposure_us: f64,
    /// Draw the container's edges (the fixed walls' outline).
    pub container_edges: bool,
    /// 8 or 16.
    pub bit_depth: u32,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            width_px: 1024,
            height_px: 900,
            px_per_mm: 20.0,
            center_px: Auto::Auto,
            background: 220.0,
            shadow: 30.0,
            piston: 90.0,
            falloff: 0.1,
            blur_sigma_px: 1.0,
            noise_sigma: 3.0,
            shot_noise: 0.0,
            gamma: 1.0,
            exposure_us: 0.0,
            container_edges: false,
            bit_depth: 8,
        }
    }
}

impl Camera {
    /// The pixel (col, row) of the container centre.
    pub fn center(&self) -> [f64; 2] {
        match self.center_px {
            Auto::Auto => [(self.width_px as f64 - 1.0) / 2.0, (self.height_px as f64 - 1.0) / 2.0],
            Auto::Value(c) => c,
        }
    }
}

/// Threshold of the shadow mask: Otsu's, or a fixed grey level (dark below it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Threshold {
    /// Otsu's threshold of each frame's histogram (Otsu 1979).
    Otsu,
    /// A fixed grey level on the 8-bit scale.
    Level(f64),
}

impl Serialize for Threshold {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Threshold::Otsu => s.serialize_str("otsu"),
            Threshold::Level(v) => s.serialize_f64(*v),
        }
    }
}

impl<'de> Deserialize<'de> for Threshold {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Text(String),
            Value(f64),
        }
        match Raw::deserialize(d)? {
            Raw::Text(s) if s == "otsu" => Ok(Threshold::Otsu),
            Raw::Text(s) => Err(serde::de::Error::custom(format!("expected \"otsu\" or a grey level, found \"{s}\""))),
            Raw::Value(v) => Ok(Threshold::Level(v)),
        }
    }
}

/// How shadowed area becomes a particle count (docs/model.md, "Shadow density").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Estimator {
    /// The paper's: n = shadowed area / single-rod area.
    Linear,
    /// Random overlap: n = -(A_slice / a1)·ln(1 - s).
    Overlap,
}

/// `[density]`: the shadow-density analysis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DensityAnalysis {
    /// How the shadow mask is thresholded.
    pub threshold: Threshold,
    /// Slice width d' along x, px (paper: 34 px = 1.7 mm).
    pub slice_px: f64,
    /// Shadow area of one rod, px²; "auto" estimates it from isolated blobs.
    pub single_area_px: Auto<f64>,
    /// How the shadow fraction becomes a rod count: the paper's linear one or the overlap-aware one.
    pub estimator: Estimator,
    /// Significance level of the KS gas/cluster test.
    pub ks_alpha: f64,
}

impl Default for DensityAnalysis {
    fn default() -> Self {
        DensityAnalysis {
            threshold: Threshold::Otsu,
            slice_px: 34.0,
            single_area_px: Auto::Auto,
            estimator: Estimator::Overlap,
            ks_alpha: 0.05,
        }
    }
}

/// `[velocity] mode`: how velocities are measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TrackMode {
    /// Shi-Tomasi corners + pyramidal Lucas-Kanade, forward-backward (PyTrx calcSparseVelocity).
    Sparse,
    /// Grid window cross-correlation (PyTrx calcDenseVelocity, corrected).
    Dense,
    /// Whole rods: projected capsules fitted to the shadows and linked across frames
    /// (docs/rod-tracking.md); velocities of the rods' centres and in-plane rotation.
    Rods,
}

impl TrackMode {
    /// The name used in configs and files.
    pub fn name(self) -> &'static str {
        match self {
            TrackMode::Sparse => "sparse",
            TrackMode::Dense => "dense",
            TrackMode::Rods => "rods",
        }
    }
}

/// `[velocity]`: the feature-tracking analysis (paper's best settings by default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VelocityAnalysis {
    /// How velocities are measured.
    pub mode: TrackMode,
    /// `vipgran run` also analyses with the other of the sparse and rods modes and compares
    /// both with the truth (profiles.h5 `/sparse/…` and `/rods/…`, `et_methods.png`).
    pub compare_modes: bool,
    /// Lucas-Kanade window side, px (paper: 30).
    pub window_px: usize,
    /// Forward-backward threshold, px (paper: 10).
    pub backtrack_px: f64,
    /// Pyramid levels above the full image (OpenCV maxLevel).
    pub max_level: usize,
    /// Lucas-Kanade iterations per level.
    pub iterations: usize,
    /// Lucas-Kanade stopping step, px.
    pub eps: f64,
    /// Smallest minimum eigenvalue of a tracked window (OpenCV minEigThreshold).
    pub min_eig: f64,
    /// Most corners per frame (Shi–Tomasi).
    pub max_corners: usize,
    /// Corner quality relative to the best corner (Shi–Tomasi qualityLevel).
    pub quality: f64,
    /// Least distance between corners, px.
    pub min_distance_px: f64,
    /// Corner detection block size, px.
    pub block_size: usize,
    /// Equalise the frames' histograms before tracking.
    pub equalize: bool,
    /// Periods of the recording used for velocity profiles (0 = all).
    pub periods: usize,
    /// Dense mode: grid spacing, template and search window sides (px), minimum correlation
    /// (PyTrx calcDenseVelocity: template 10, search 50, correlation 0.8).
    pub dense_grid_px: usize,
    /// Dense mode: template side, px.
    pub dense_template_px: usize,
    /// Dense mode: search window side, px.
    pub dense_search_px: usize,
    /// Dense mode: least normalised cross-correlation kept.
    pub dense_min_correlation: f64,
    /// Rods mode: optical blur of the footage ("auto" = the camera's `blur_sigma_px`), px;
    /// a rod is measured when its centre's standard deviation is at most
    /// `rods_max_position_std_px` and at least `rods_min_visible` of its shadow is uncovered;
    /// Gauss-Seidel sweeps per frame; frames a hidden rod is kept before its track ends.
    pub rods_blur_sigma_px: Auto<f64>,
    /// Rods mode: the largest standard deviation of a measured centre, px.
    pub rods_max_position_std_px: f64,
    /// Rods mode: the least share of a rod's shadow not covered by others.
    pub rods_min_visible: f64,
    /// Rods mode: Gauss-Seidel sweeps over the rods per frame.
    pub rods_sweeps: usize,
    /// Rods mode: frames a hidden rod is kept before its track ends.
    pub rods_max_missed: usize,
}

impl Default for VelocityAnalysis {
    fn default() -> Self {
        VelocityAnalysis {
            mode: TrackMode::Sparse,
            compare_modes: false,
            window_px: 30,
            backtrack_px: 10.0,
            max_level: 2,
            iterations: 10,
            eps: 0.03,
            min_eig: 1e-4,
            max_corners: 50_000,
            quality: 0.1,
            min_distance_px: 5.0,
            block_size: 3,
            equalize: false,
            periods: 0,
            dense_grid_px: 20,
            dense_template_px: 10,
            dense_search_px: 50,
            dense_min_correlation: 0.8,
            rods_blur_sigma_px: Auto::Auto,
            rods_max_position_std_px: 0.1,
            rods_min_visible: 0.3,
            rods_sweeps: 3,
            rods_max_missed: 3,
        }
    }
}
