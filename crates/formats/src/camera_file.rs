//! camera.toml: what the analysis needs to know about footage, real or synthetic: the drive
//! (fps, frequency, phase at frame 0, gap, amplitude) and, per view, the pixel scale and the
//! pixel position of the container centre.

use crate::error::Context;
use crate::{FormatError, Result};
use config::{Camera, Config, Geometry, PistonMode, View};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One camera's pixel geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewCamera {
    /// Image scale, px per mm (orthographic: the same at every depth).
    pub px_per_mm: f64,
    /// Pixel (col, row) of the container centre.
    pub center_px: [f64; 2],
    /// Image width, px.
    pub width_px: usize,
    /// Image height, px.
    pub height_px: usize,
}

fn mirror() -> PistonMode {
    PistonMode::Mirror
}

fn thirty() -> f64 {
    30.0
}

/// The contents of camera.toml.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraFile {
    /// Frame rate of the footage, frames per second.
    pub fps: f64,
    /// Piston frequency; `None` where camera.toml leaves it out: `density` and `track` then
    /// find it (with the phase) from the pistons in the footage.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency_hz: Option<f64>,
    /// Piston phase at frame 0 (0 = widest separation); `None` where camera.toml leaves it
    /// out: `density` and `track` then find it from the pistons in the footage.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase_deg: Option<f64>,
    /// Distance L between the pistons' inner faces at rest (faces at x = ∓L/2), mm.
    pub gap_mm: f64,
    /// Piston amplitude A, mm; 0 ≤ A < L/2.
    pub amplitude_mm: f64,
    /// How the pistons move (docs/model.md); `mirror` when left out.
    #[serde(default = "mirror")]
    pub mode: PistonMode,
    /// Container cross-section (y, z extents), mm.
    #[serde(default = "thirty")]
    pub width_mm: f64,
    /// Container extent along z (the front view's rows), mm; 30 when left out.
    #[serde(default = "thirty")]
    pub height_mm: f64,
    /// The bottom view (x along the columns, y along the rows), if filmed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bottom: Option<ViewCamera>,
    /// The front view (x along the columns, z up the rows), if filmed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub front: Option<ViewCamera>,
}

impl ViewCamera {
    /// The pixel geometry of a config's camera, its "auto" centre resolved to the image centre.
    pub fn from_camera(c: &Camera) -> ViewCamera {
        ViewCamera { px_per_mm: c.px_per_mm, center_px: c.center(), width_px: c.width_px, height_px: c.height_px }
    }

    /// A [`Camera`] with this pixel geometry (optics at their defaults).
    pub fn to_camera(&self) -> Camera {
        Camera {
            width_px: self.width_px,
            height_px: self.height_px,
            px_per_mm: self.px_per_mm,
            center_px: config::Auto::Value(self.center_px),
            ..Camera::default()
        }
    }
}

impl CameraFile {
    /// The cameras of a simulation config, for the views `views`.
    pub fn from_config(c: &Config, views: &[View]) -> CameraFile {
        let has = |v: View| views.contains(&v);
        CameraFile {
            fps: c.run.fps,
            frequency_hz: Some(c.pistons.frequency_hz),
            phase_deg: Some(c.pistons.phase_deg),
            gap_mm: c.container.gap_mm,
            amplitude_mm: c.pistons.amplitude_mm,
            mode: c.pistons.mode,
            width_mm: c.container.width_mm,
            height_mm: c.container.height_mm,
            bottom: has(View::Bottom).then(|| ViewCamera::from_camera(&c.camera.bottom)),
            front: has(View::Front).then(|| ViewCamera::from_camera(&c.camera.front)),
        }
    }

    /// Reads and checks camera.toml; errors name the file and, for syntax, the line.
    pub fn load(path: &Path) -> Result<CameraFile> {
        let text = std::fs::read_to_string(path).at(path, "cannot read camera file")?;
        let c: CameraFile = toml::from_str(&text).map_err(|e| {
            let line = e.span().map(|s| text[..s.start].matches('\n').count() + 1);
            let at = line.map(|l| format!(":{l}")).unwrap_or_default();
            FormatError::new(format!("{}{at}", path.display()), e.message().trim().to_string())
        })?;
        c.check().map_err(|m| FormatError::new(path, m))?;
        Ok(c)
    }

    /// `camera` if given, else `dir/camera.toml`; footage `what` is named when there is none.
    pub fn given_or_in(camera: Option<CameraFile>, dir: &Path, what: &Path) -> Result<CameraFile> {
        if let Some(c) = camera {
            return Ok(c);
        }
        let p = dir.join("camera.toml");
        if !p.exists() {
            return Err(FormatError::new(what, format!("has no camera file {} (give one with --camera)", p.display())));
        }
        CameraFile::load(&p)
    }

    /// Writes camera.toml (to a temporary file, then renamed into place).
    pub fn save(&self, path: &Path) -> Result<()> {
        let text = toml::to_string(self).at(path, "cannot serialise camera")?;
        crate::write_then_rename(path, text.as_bytes())
    }

    fn check(&self) -> std::result::Result<(), String> {
        let positive = [
            ("fps", self.fps),
            ("frequency_hz", self.frequency_hz.unwrap_or(1.0)),
            ("gap_mm", self.gap_mm),
            ("width_mm", self.width_mm),
            ("height_mm", self.height_mm),
        ];
        for (k, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("`{k}` must be positive, got {v}"));
            }
        }
        let (a, l) = (self.amplitude_mm, self.gap_mm);
        if !(a >= 0.0 && 2.0 * a < l && self.phase_deg.is_none_or(f64::is_finite)) {
            return Err(format!("`amplitude_mm` must be ≥ 0 and under half of gap_mm ({l}), and `phase_deg` finite"));
        }
        if self.bottom.is_none() && self.front.is_none() {
            return Err("names no view: add a [bottom] or [front] table".into());
        }
        for (name, v) in self.views() {
            let max = config::MAX_IMAGE_PX;
            let sides = (1..=max).contains(&v.width_px) && (1..=max).contains(&v.height_px);
            if !(v.px_per_mm.is_finite() && v.px_per_mm > 0.0 && sides && v.center_px.iter().all(|c| c.is_finite())) {
                return Err(format!(
                    "[{name}]: px_per_mm must be positive, width_px and height_px in [1, {max}], center_px finite"
                ));
            }
        }
        Ok(())
    }

    /// The views present, in the order bottom, front.
    pub fn views(&self) -> Vec<(View, &ViewCamera)> {
        View::ALL.into_iter().filter_map(|v| self.view(v).map(|c| (v, c))).collect()
    }

    /// View `view`, if present.
    pub fn view(&self, view: View) -> Option<&ViewCamera> {
        match view {
            View::Bottom => self.bottom.as_ref(),
            View::Front => self.front.as_ref(),
        }
    }

    /// View `view`, or an error saying the camera has none.
    pub fn require(&self, view: View) -> std::result::Result<&ViewCamera, String> {
        self.view(view).ok_or_else(|| format!("the camera has no {view} view"))
    }

    /// Puts `v` as view `view`.
    pub fn set_view(&mut self, view: View, v: ViewCamera) {
        match view {
            View::Bottom => self.bottom = Some(v),
            View::Front => self.front = Some(v),
        }
    }

    /// The camera with only view `view` (the other removed).
    pub fn only(mut self, view: View) -> CameraFile {
        match view {
            View::Bottom => self.front = None,
            View::Front => self.bottom = None,
        }
        self
    }

    /// The drive and box, in SI units (phase 0 and standing pistons where they are not known:
    /// `density` and `track` fill both in from the footage before they use it).
    pub fn geometry(&self) -> Geometry {
        let mm = [self.gap_mm, self.width_mm, self.height_mm, self.amplitude_mm];
        Geometry::from_mm(mm, self.frequency_hz.unwrap_or(0.0), self.phase_deg.unwrap_or(0.0), self.mode)
    }

    /// The phase bins of the footage: one frame each when fps / f is whole, else fps / f
    /// rounded bins of equal phase ([`config::PhaseBins`]); an error below one frame per period.
    pub fn phase_bins(&self) -> std::result::Result<config::PhaseBins, String> {
        let f = self.frequency_hz.ok_or("the camera gives no frequency_hz")?;
        config::PhaseBins::for_rate(self.fps, f).ok_or_else(|| {
            format!("fps / frequency_hz = {} is below one frame per period: the drive is not resolved", self.fps / f)
        })
    }
}
