//! Range, sign and fit checks of every value, reported by dotted key path.

use crate::{frames_per_period, Auto, Camera, Config, Material, Threshold, WALL_NAMES};

/// Largest image side a camera may have, px: a frame is held several times over (render
/// buffers, pyramids, the analysis), so larger images run for hours in gigabytes.
pub const MAX_IMAGE_PX: usize = 8192;

/// Largest tracking window (and dense template), px: the cost of a feature grows with its
/// square, and a window this size already spans several rods at any sensible resolution.
pub const MAX_WINDOW_PX: usize = 255;

/// Fewest slices across the region between the pistons: fewer is no profile.
pub const MIN_SLICES: f64 = 2.0;

type Check = Option<(String, String)>;

fn require(key: &str, ok: bool, msg: impl FnOnce() -> String) -> Check {
    (!ok).then(|| (key.to_string(), msg()))
}

fn positive(key: &str, v: f64) -> Check {
    require(key, v.is_finite() && v > 0.0, || format!("must be a positive number, got {v}"))
}

fn non_negative(key: &str, v: f64) -> Check {
    require(key, v.is_finite() && v >= 0.0, || format!("must be ≥ 0, got {v}"))
}

fn within(key: &str, v: f64, lo: f64, hi: f64) -> Check {
    require(key, v.is_finite() && v >= lo && v <= hi, || format!("must be in [{lo}, {hi}], got {v}"))
}

fn material(prefix: &str, m: &Material) -> Check {
    positive(&format!("{prefix}.youngs_modulus_gpa"), m.youngs_modulus_gpa)
        .or_else(|| within(&format!("{prefix}.poisson_ratio"), m.poisson_ratio, -1.0, 0.5))
        .or_else(|| {
            let r = m.restitution;
            require(&format!("{prefix}.restitution"), r > 0.0 && r <= 1.0, || format!("must be in (0, 1], got {r}"))
        })
        .or_else(|| {
            let mu = m.friction;
            require(&format!("{prefix}.friction"), mu.is_finite() && mu >= 0.0, || {
                format!("is a Coulomb coefficient and must be a finite number ≥ 0, got {mu}")
            })
        })
}

fn camera(prefix: &str, c: &Camera) -> Check {
    let k = |s: &str| format!("{prefix}.{s}");
    let side = |name: &str, v: usize| {
        require(&k(name), (8..=MAX_IMAGE_PX).contains(&v), || format!("must be in [8, {MAX_IMAGE_PX}], got {v}"))
    };
    side("width_px", c.width_px)
        .or_else(|| side("height_px", c.height_px))
        .or_else(|| positive(&k("px_per_mm"), c.px_per_mm))
        .or_else(|| within(&k("background"), c.background, 0.0, 255.0))
        .or_else(|| within(&k("shadow"), c.shadow, 0.0, 255.0))
        .or_else(|| within(&k("piston"), c.piston, 0.0, 255.0))
        .or_else(|| {
            require(&k("shadow"), c.shadow < c.background, || {
                format!("must be darker than background ({}), got {}", c.background, c.shadow)
            })
        })
        .or_else(|| within(&k("falloff"), c.falloff, 0.0, 0.9))
        .or_else(|| non_negative(&k("blur_sigma_px"), c.blur_sigma_px))
        .or_else(|| non_negative(&k("noise_sigma"), c.noise_sigma))
        .or_else(|| non_negative(&k("shot_noise"), c.shot_noise))
        .or_else(|| positive(&k("gamma"), c.gamma))
        .or_else(|| non_negative(&k("exposure_us"), c.exposure_us))
        .or_else(|| {
            require(&k("bit_depth"), c.bit_depth == 8 || c.bit_depth == 16, || {
                format!("must be 8 or 16, got {}", c.bit_depth)
            })
        })
}

/// `density.slice_px` against one camera: at least [`MIN_SLICES`] slices across the region
/// between the pistons' inner turning points.
fn slices(prefix: &str, c: &Config, cam: &Camera) -> Check {
    let region_mm = c.container.gap_mm - 2.0 * c.pistons.amplitude_mm;
    let region_px = region_mm * cam.px_per_mm;
    let d = c.density.slice_px;
    require("density.slice_px", d * MIN_SLICES <= region_px, || {
        format!(
            "{d} px gives fewer than {MIN_SLICES} slices across the {region_mm} mm between the pistons \
             ({region_px} px in {prefix}); use at most {} px",
            (region_px / MIN_SLICES).floor()
        )
    })
}

/// The first invalid value as (key path, what is wrong), or None when all are valid.
pub fn first_error(c: &Config) -> Option<(String, String)> {
    let p = &c.particles;
    let rod = Material {
        youngs_modulus_gpa: p.youngs_modulus_gpa,
        poisson_ratio: p.poisson_ratio,
        restitution: p.restitution,
        friction: p.friction,
    };
    positive("container.width_mm", c.container.width_mm)
        .or_else(|| positive("container.height_mm", c.container.height_mm))
        .or_else(|| positive("container.gap_mm", c.container.gap_mm))
        .or_else(|| non_negative("pistons.amplitude_mm", c.pistons.amplitude_mm))
        .or_else(|| {
            let (a, l) = (c.pistons.amplitude_mm, c.container.gap_mm);
            require("pistons.amplitude_mm", 2.0 * a < l, || format!("the pistons would meet: 2·{a} ≥ gap_mm {l}"))
        })
        .or_else(|| positive("pistons.frequency_hz", c.pistons.frequency_hz))
        .or_else(|| {
            let v = c.pistons.phase_deg;
            require("pistons.phase_deg", v.is_finite(), || format!("must be finite, got {v}"))
        })
        .or_else(|| require("particles.count", p.count >= 1, || "must be ≥ 1".into()))
        .or_else(|| positive("particles.diameter_mm", p.diameter_mm))
        .or_else(|| {
            require("particles.length_mm", p.length_mm >= p.diameter_mm && p.length_mm.is_finite(), || {
                format!("is tip to tip and must be ≥ diameter_mm ({}), got {}", p.diameter_mm, p.length_mm)
            })
        })
        .or_else(|| {
            let inner = c.container.width_mm.min(c.container.height_mm);
            let gap = c.container.gap_mm - 2.0 * c.pistons.amplitude_mm;
            require("particles.diameter_mm", p.diameter_mm < inner.min(gap), || {
                format!("a rod of diameter {} mm does not fit the box", p.diameter_mm)
            })
        })
        .or_else(|| positive("particles.density_kg_m3", p.density_kg_m3))
        .or_else(|| material("particles", &rod))
        .or_else(|| non_negative("particles.initial_speed_m_s", p.initial_speed_m_s))
        .or_else(|| non_negative("particles.initial_angular_speed_rad_s", p.initial_angular_speed_rad_s))
        .or_else(|| {
            let base = Material {
                youngs_modulus_gpa: c.walls.youngs_modulus_gpa,
                poisson_ratio: c.walls.poisson_ratio,
                restitution: c.walls.restitution,
                friction: c.walls.friction,
            };
            material("walls", &base)
                .or_else(|| (0..6).find_map(|i| material(&format!("walls.{}", WALL_NAMES[i]), &c.walls.material(i))))
        })
        .or_else(|| {
            let g = c.gravity.acceleration_m_s2;
            require("gravity.acceleration_m_s2", g.iter().all(|v| v.is_finite()), || {
                format!("must be finite, got {g:?}")
            })
        })
        .or_else(|| match c.run.dt_us {
            Auto::Auto => None,
            Auto::Value(v) => positive("run.dt_us", v),
        })
        .or_else(|| within("run.dt_divisor", c.run.dt_divisor, 5.0, 1e4))
        .or_else(|| require("run.frames", c.run.frames >= 1, || "must be ≥ 1".into()))
        .or_else(|| positive("run.fps", c.run.fps))
        .or_else(|| {
            let (fps, f) = (c.run.fps, c.pistons.frequency_hz);
            require("run.fps", frames_per_period(fps, f).is_some(), || {
                format!(
                    "must be a whole multiple of pistons.frequency_hz ({f} Hz), got {fps} ({:.3} frames per \
                     period): the profiles are averaged per phase of the period",
                    fps / f
                )
            })
        })
        .or_else(|| positive("run.flush_interval_s", c.run.flush_interval_s))
        .or_else(|| {
            let n = c.initial.particles.len();
            require("particles.count", n == 0 || n == p.count, || {
                format!("is {} but [[initial.particles]] has {n} entries", p.count)
            })
        })
        .or_else(|| {
            c.initial.particles.iter().enumerate().find_map(|(i, q)| {
                let norm = q.axis.iter().map(|a| a * a).sum::<f64>().sqrt();
                require(&format!("initial.particles.{i}.axis"), norm > 1e-12 && norm.is_finite(), || {
                    format!("must be a non-zero vector, got {:?}", q.axis)
                })
            })
        })
        .or_else(|| camera("camera.bottom", &c.camera.bottom))
        .or_else(|| camera("camera.front", &c.camera.front))
        .or_else(|| match c.density.threshold {
            Threshold::Otsu => None,
            Threshold::Level(v) => require("density.threshold", v.is_finite() && v > 0.0 && v < 255.0, || {
                format!(
                    "must be a grey level in (0, 255) (frames are analysed as 8-bit; 0 marks no pixel as \
                     shadow, 255 every one), got {v}"
                )
            }),
        })
        .or_else(|| {
            let d = c.density.slice_px;
            require("density.slice_px", d.is_finite() && d >= 1.0, || format!("must be ≥ 1 px, got {d}"))
        })
        .or_else(|| slices("camera.bottom", c, &c.camera.bottom).or_else(|| slices("camera.front", c, &c.camera.front)))
        .or_else(|| match c.density.single_area_px {
            Auto::Auto => None,
            Auto::Value(v) => positive("density.single_area_px", v),
        })
        .or_else(|| within("density.ks_alpha", c.density.ks_alpha, 1e-9, 0.5))
        .or_else(|| {
            let v = &c.velocity;
            let px = |key: &str, v: usize, lo: usize, hi: usize| {
                require(key, (lo..=hi).contains(&v), || format!("must be in [{lo}, {hi}], got {v}"))
            };
            px("velocity.window_px", v.window_px, 3, MAX_WINDOW_PX)
                .or_else(|| positive("velocity.backtrack_px", v.backtrack_px))
                .or_else(|| require("velocity.max_level", v.max_level <= 8, || "must be ≤ 8".into()))
                .or_else(|| require("velocity.iterations", v.iterations >= 1, || "must be ≥ 1".into()))
                .or_else(|| non_negative("velocity.eps", v.eps))
                .or_else(|| non_negative("velocity.min_eig", v.min_eig))
                .or_else(|| require("velocity.max_corners", v.max_corners >= 1, || "must be ≥ 1".into()))
                .or_else(|| within("velocity.quality", v.quality, 1e-9, 1.0))
                .or_else(|| non_negative("velocity.min_distance_px", v.min_distance_px))
                .or_else(|| px("velocity.dense_grid_px", v.dense_grid_px, 1, MAX_IMAGE_PX))
                .or_else(|| px("velocity.dense_template_px", v.dense_template_px, 2, MAX_WINDOW_PX))
                .or_else(|| px("velocity.dense_search_px", v.dense_search_px, 4, 2 * MAX_WINDOW_PX))
                .or_else(|| {
                    require("velocity.dense_search_px", v.dense_search_px >= v.dense_template_px + 2, || {
                        format!("must exceed dense_template_px by at least 2, got {}", v.dense_search_px)
                    })
                })
                .or_else(|| within("velocity.dense_min_correlation", v.dense_min_correlation, 0.0, 1.0))
                .or_else(|| match v.rods_blur_sigma_px {
                    Auto::Auto => None,
                    Auto::Value(b) => within("velocity.rods_blur_sigma_px", b, 0.0, 20.0),
                })
                .or_else(|| positive("velocity.rods_max_position_std_px", v.rods_max_position_std_px))
                .or_else(|| within("velocity.rods_min_visible", v.rods_min_visible, 0.0, 1.0))
                .or_else(|| require("velocity.rods_sweeps", v.rods_sweeps >= 1, || "must be ≥ 1".into()))
                .or_else(|| {
                    let b = v.block_size;
                    require("velocity.block_size", (1..=MAX_WINDOW_PX).contains(&b) && b % 2 == 1, || {
                        format!("must be odd and in [1, {MAX_WINDOW_PX}], got {b}")
                    })
                })
        })
}

/// 1-based line of a dotted key in the TOML text (a numeric part indexes an array of tables).
pub fn line_of_key(text: &str, key: &str) -> Option<usize> {
    let doc = toml_edit::Document::parse(text.to_string()).ok()?;
    let mut table: &dyn toml_edit::TableLike = doc.as_table();
    let mut span = None;
    let mut parts = key.split('.');
    while let Some(part) = parts.next() {
        let Some((k, item)) = table.get_key_value(part) else {
            break;
        };
        span = k.span().or(span);
        if let Some(array) = item.as_array_of_tables() {
            let Some(t) = parts.next().and_then(|p| p.parse::<usize>().ok()).and_then(|i| array.get(i)) else {
                break;
            };
            span = t.span().or(span);
            table = t;
        } else if let Some(t) = item.as_table_like() {
            table = t;
        } else {
            break;
        }
    }
    span.map(|s| crate::line_of(text, s.start))
}

/// Legal but suspicious values as (key path, why): windows larger than the images, a fixed
/// threshold at or above the background.
pub fn warnings(c: &Config) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for (name, cam) in [("camera.bottom", &c.camera.bottom), ("camera.front", &c.camera.front)] {
        let side = cam.width_px.min(cam.height_px);
        let v = &c.velocity;
        for (key, px) in [("velocity.window_px", v.window_px), ("velocity.dense_search_px", v.dense_search_px)] {
            if px > side {
                out.push((
                    key.to_string(),
                    format!("{px} px is larger than {name}'s {}×{} image", cam.width_px, cam.height_px),
                ));
            }
        }
        if let Threshold::Level(t) = c.density.threshold {
            if t > cam.background {
                let why =
                    format!("{t} is above {name}.background ({}): every background pixel is shadow", cam.background);
                out.push(("density.threshold".to_string(), why));
            }
        }
    }
    out
}
