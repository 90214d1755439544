//! Initial state: explicit `[[initial.particles]]`, or seeded random sequential placement
//! (random centres and isotropic axes, rejected on overlap) in the box at its narrowest.

use crate::inertia::{Rod, Vec3};
use crate::segment_contact::closest_axis_points;
use crate::DemError;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, UnitSphere};

/// Attempts per rod before random placement gives up.
pub const ATTEMPTS_PER_ROD: usize = 20_000;

/// Clearance between placed rods and from the walls, as a fraction of the diameter.
const CLEARANCE: f64 = 0.02;

/// Centres, axes, velocities and angular velocities of the initial rods.
pub struct Initial {
    /// Centres, m.
    pub x: Vec<Vec3>,
    /// Unit axes.
    pub u: Vec<Vec3>,
    /// Centre-of-mass velocities, m/s.
    pub v: Vec<Vec3>,
    /// Angular velocities, rad/s.
    pub w: Vec<Vec3>,
}

/// The configured initial state: `[[initial.particles]]` as given (axes normalised), else
/// random placement.
pub fn initial_state(cfg: &config::Config, rod: &Rod) -> Result<Initial, DemError> {
    if cfg.initial.particles.is_empty() {
        return random_placement(cfg, rod);
    }
    let (lo, hi) = inner_box(cfg);
    let mut s = Initial { x: vec![], u: vec![], v: vec![], w: vec![] };
    for (index, p) in cfg.initial.particles.iter().enumerate() {
        let x = Vec3::from(p.position_mm) * 1e-3;
        if (0..3).any(|k| x[k] < lo[k] || x[k] > hi[k]) {
            return Err(DemError::OutsideBox { index, position_mm: p.position_mm });
        }
        s.x.push(x);
        s.u.push(Vec3::from(p.axis).normalize());
        s.v.push(Vec3::from(p.velocity_m_s));
        s.w.push(Vec3::from(p.angular_velocity_rad_s));
    }
    Ok(s)
}

/// The box at its narrowest piston position: x within the region the pistons never enter.
fn inner_box(cfg: &config::Config) -> (Vec3, Vec3) {
    let g = cfg.geometry();
    let (x0, x1) = g.inner_region_m();
    (Vec3::new(x0, -g.half_y_m, -g.half_z_m), Vec3::new(x1, g.half_y_m, g.half_z_m))
}

/// Random sequential addition: each rod gets an isotropic axis and a uniform centre such that
/// both end caps are inside the narrowest box, and is kept when it clears every placed rod.
/// Velocities have speed `initial_speed_m_s` in isotropic directions; angular velocities have
/// `initial_angular_speed_rad_s` about random axes perpendicular to the rod.
pub fn random_placement(cfg: &config::Config, rod: &Rod) -> Result<Initial, DemError> {
    let p = &cfg.particles;
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let (lo, hi) = inner_box(cfg);
    let (r, h) = (rod.radius, rod.half_length);
    let gap = CLEARANCE * 2.0 * r;
    let cell = 2.0 * (h + r) + gap;
    let dims: [usize; 3] = std::array::from_fn(|k| ((hi[k] - lo[k]) / cell).ceil().max(1.0) as usize);
    let cell_of = |x: &Vec3| -> [usize; 3] {
        std::array::from_fn(|k| (((x[k] - lo[k]) / cell).max(0.0) as usize).min(dims[k] - 1))
    };
    let mut grid: Vec<Vec<usize>> = vec![Vec::new(); dims[0] * dims[1] * dims[2]];
    let (mut xs, mut us) = (Vec::with_capacity(p.count), Vec::with_capacity(p.count));
    for _ in 0..p.count {
        let mut placed = false;
        for _ in 0..ATTEMPTS_PER_ROD {
            let u = Vec3::from(UnitSphere.sample(&mut rng));
            let reach: Vec3 = u.abs() * h + Vec3::repeat(r + gap);
            let (a, b) = (lo + reach, hi - reach);
            if (0..3).any(|k| a[k] >= b[k]) {
                continue;
            }
            let x = Vec3::from_fn(|k, _| rng.random_range(a[k]..b[k]));
            let q = cell_of(&x);
            let clear = (q[2].saturating_sub(1)..(q[2] + 2).min(dims[2])).all(|cz| {
                (q[1].saturating_sub(1)..(q[1] + 2).min(dims[1])).all(|cy| {
                    (q[0].saturating_sub(1)..(q[0] + 2).min(dims[0])).all(|cx| {
                        grid[cx + dims[0] * (cy + dims[1] * cz)].iter().all(|&j| {
                            let (s, t) = closest_axis_points(&x, &u, h, &xs[j], &us[j], h);
                            ((xs[j] + us[j] * t) - (x + u * s)).norm() > 2.0 * r + gap
                        })
                    })
                })
            });
            if clear {
                grid[{
                    let q = cell_of(&x);
                    q[0] + dims[0] * (q[1] + dims[1] * q[2])
                }]
                .push(xs.len());
                xs.push(x);
                us.push(u);
                placed = true;
                break;
            }
        }
        if !placed {
            let volume = (hi - lo).product();
            let rod_volume = std::f64::consts::PI * r * r * (2.0 * h + 4.0 / 3.0 * r);
            return Err(DemError::DoesNotFit {
                count: p.count,
                placed: xs.len(),
                attempts: ATTEMPTS_PER_ROD,
                volume_fraction: p.count as f64 * rod_volume / volume,
            });
        }
    }
    let v = (0..p.count).map(|_| Vec3::from(UnitSphere.sample(&mut rng)) * p.initial_speed_m_s).collect();
    let w = us
        .iter()
        .map(|u: &Vec3| loop {
            let a = Vec3::from(UnitSphere.sample(&mut rng));
            let perp = a - u * a.dot(u);
            let n = perp.norm();
            if n > 1e-6 {
                break perp * (p.initial_angular_speed_rad_s / n);
            }
        })
        .collect();
    Ok(Initial { x: xs, u: us, v, w })
}
