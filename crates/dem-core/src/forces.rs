//! Contact forces and torques on every rod: rod–rod pairs from the neighbour list and the six
//! walls, Hertz with β damping (LIGGGHTS `hertz`; the paper's model), frictionless or with
//! LIGGGHTS `tangential history` (docs/model.md, "Friction").

use crate::cells::NeighbourList;
use crate::hertz::{Body, Hertz};
use crate::inertia::{Rod, Vec3};
use crate::segment_contact::{certainly_apart, closest_axis_points};
use crate::tangential::{Contact, Friction, Frictionless, Tangential, WithHistory};
use crate::tangential_history::{Mindlin, TangentialHistory};
use crate::walls::{self, wall_contact, Damping, Plane};

/// Everything the force law needs that does not change during a run.
#[derive(Debug, Clone)]
pub struct Model {
    pub rod: Rod,
    pub rod_rod: Hertz,
    /// Rod–wall constants per wall, in `config::WALL_NAMES` order (per-wall materials).
    pub rod_wall: [Hertz; 6],
    /// The tangential laws; `None` when every μ is 0 (the paper's frictionless model).
    pub friction: Option<Friction>,
    pub damping: Damping,
    pub clamp: bool,
    pub gravity: Vec3,
    pub geometry: config::Geometry,
}

impl Model {
    pub fn from_config(cfg: &config::Config) -> Model {
        let p = &cfg.particles;
        let rod = Rod::from_config(p);
        let (y, nu) = (p.youngs_modulus_gpa * 1e9, p.poisson_ratio);
        let (r, m) = (rod.radius, rod.mass);
        let body = Body { youngs: y, poisson: nu, radius: r, mass: m };
        let rod_rod = Hertz::new(&body, &body, p.restitution);
        let wall = |i: usize| {
            let w = cfg.walls.material(i);
            let inf = f64::INFINITY;
            (Body { youngs: w.youngs_modulus_gpa * 1e9, poisson: w.poisson_ratio, radius: inf, mass: inf }, w)
        };
        let rod_wall = std::array::from_fn(|i| {
            let (b, w) = wall(i);
            Hertz::new(&body, &b, w.restitution)
        });
        let frictional = p.friction > 0.0 || (0..6).any(|i| cfg.walls.material(i).friction > 0.0);
        let friction = frictional.then(|| Friction {
            rod_rod: Mindlin::new(&body, &body, p.restitution, p.friction),
            rod_wall: std::array::from_fn(|i| {
                let (b, w) = wall(i);
                Mindlin::new(&body, &b, w.restitution, w.friction)
            }),
        });
        let damping = match cfg.run.damping_mass {
            config::DampingMass::Translational => Damping::Translational,
            config::DampingMass::Effective => Damping::Effective,
        };
        Model {
            rod,
            rod_rod,
            rod_wall,
            friction,
            damping,
            clamp: cfg.run.clamp_attraction,
            gravity: Vec3::from(cfg.gravity.acceleration_m_s2),
            geometry: cfg.geometry(),
        }
    }

    /// Forces `f` and torques `tau` (about the centres) at time `t` for centres `x`, axes
    /// `u`, velocities `v` and angular momenta `l`. Pairs are summed in the list's fixed
    /// (i, j) order, then the walls in `WALL_NAMES` order: the result is bitwise reproducible.
    /// With friction the tangential springs of `history`'s last step are advanced by `dt`
    /// into the history's pass (kept by [`TangentialHistory::commit`]). Returns the elastic
    /// energy stored in the normal springs of all contacts.
    #[allow(clippy::too_many_arguments)]
    pub fn forces(
        &self,
        list: &NeighbourList,
        t: f64,
        x: &[Vec3],
        u: &[Vec3],
        v: &[Vec3],
        l: &[Vec3],
        f: &mut [Vec3],
        tau: &mut [Vec3],
        history: &mut TangentialHistory,
        dt: f64,
    ) -> f64 {
        match &self.friction {
            None => self.forces_with(&mut Frictionless, list, t, x, u, v, l, f, tau),
            Some(laws) => {
                history.begin();
                self.forces_with(&mut WithHistory { laws, history, dt }, list, t, x, u, v, l, f, tau)
            }
        }
    }

    /// [`Model::forces`] with the tangential law `tangential`, one function per law (not
    /// inlined, so each keeps its own inlining as the single loop before friction did). A
    /// frictionless sphere (h = 0) feels no torque, so none is accumulated (its rounding
    /// would only spin it up by ~1e-16).
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    fn forces_with<T: Tangential>(
        &self,
        tangential: &mut T,
        list: &NeighbourList,
        t: f64,
        x: &[Vec3],
        u: &[Vec3],
        v: &[Vec3],
        l: &[Vec3],
        f: &mut [Vec3],
        tau: &mut [Vec3],
    ) -> f64 {
        f.fill(Vec3::zeros());
        tau.fill(Vec3::zeros());
        let reach = self.reach();
        let h = self.rod.half_length;
        let mut energy = 0.0;
        for i in 0..x.len() {
            for &j in list.partners(i) {
                let j = j as usize;
                let Some(c) = self.pair_contact(&reach, i, j, x, u, v, l) else { continue };
                c.apply(f, tau, h);
                let pair = Contact::Pair { i, j };
                if let Some(ft) = tangential.force(pair, &c.n, &c.v_rel, c.delta, c.f_n, self.rod_rod.m_star) {
                    f[i] += ft;
                    f[j] -= ft;
                    tau[i] += c.ai.cross(&ft);
                    tau[j] -= c.aj.cross(&ft);
                }
                energy += self.rod_rod.energy(c.delta);
            }
        }
        self.wall_forces(tangential, 0, &walls::planes(&self.geometry, t), x, u, v, l, f, tau, energy)
    }

    /// The squared centre distances beyond which two rods cannot touch and below which
    /// their axes' closest points are in contact.
    pub(crate) fn reach(&self) -> Reach {
        let (r, h) = (self.rod.radius, self.rod.half_length);
        Reach { centres2: (2.0 * (h + r)).powi(2), axes2: (2.0 * r).powi(2) }
    }

    /// The Hertz contact of rods i < j, `None` when they do not touch (nearly every listed
    /// pair, rejected by [`certainly_apart`] without a branch on the pair's geometry): normal
    /// from the closest points of their axes (parry's segment distance), contact point midway
    /// in the overlap, damping with the configured mass.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn pair_contact(
        &self,
        reach: &Reach,
        i: usize,
        j: usize,
        x: &[Vec3],
        u: &[Vec3],
        v: &[Vec3],
        l: &[Vec3],
    ) -> Option<PairContact> {
        let rod = &self.rod;
        let (r, h) = (rod.radius, rod.half_length);
        if certainly_apart(&x[i], &u[i], &x[j], &u[j], h, reach.axes2) {
            return None;
        }
        if (x[j] - x[i]).norm_squared() >= reach.centres2 {
            return None;
        }
        let (s, q) = if h > 0.0 { closest_axis_points(&x[i], &u[i], h, &x[j], &u[j], h) } else { (0.0, 0.0) };
        let (pi, pj) = (x[i] + u[i] * s, x[j] + u[j] * q);
        let d = pj - pi;
        let dist2 = d.norm_squared();
        if dist2 >= reach.axes2 {
            return None;
        }
        let dist = dist2.sqrt();
        let n = if dist > 0.0 { d / dist } else { any_normal(&u[i], &u[j]) };
        let delta = 2.0 * r - dist;
        let c = pi + n * (r - delta / 2.0);
        let (ai, aj) = (c - x[i], c - x[j]);
        let (wi, wj) = (rod.omega(&u[i], &l[i]), rod.omega(&u[j], &l[j]));
        let v_rel = (v[i] + wi.cross(&ai)) - (v[j] + wj.cross(&aj));
        let v_n = v_rel.dot(&n);
        let mass = match self.damping {
            Damping::Translational => self.rod_rod.m_star,
            Damping::Effective => {
                let inv = 2.0 / rod.mass
                    + rod.inverse_inertia_along(&u[i], &ai.cross(&n))
                    + rod.inverse_inertia_along(&u[j], &aj.cross(&n));
                1.0 / inv
            }
        };
        let f_n = self.rod_rod.force(delta, v_n, mass, self.clamp);
        Some(PairContact { i: i as u32, j: j as u32, n, v_rel, delta, f_n, fj: n * f_n, ai, aj })
    }

    /// Adds the forces and torques of the walls `planes` ([`walls::planes`] at the time of
    /// the forces) on the rods `first..first + x.len()`, whose rows `x`, `u`, …, `tau` are,
    /// to `f` and `tau` (after their pairs, in `WALL_NAMES` order); returns `energy` plus
    /// the walls' elastic energy, added in that order.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn wall_forces<T: Tangential>(
        &self,
        tangential: &mut T,
        first: usize,
        planes: &[Plane; 6],
        x: &[Vec3],
        u: &[Vec3],
        v: &[Vec3],
        l: &[Vec3],
        f: &mut [Vec3],
        tau: &mut [Vec3],
        mut energy: f64,
    ) -> f64 {
        let rod = &self.rod;
        let (r, h) = (rod.radius, rod.half_length);
        let xw = [planes[0].offset, -planes[1].offset];
        let (hy, hz) = (self.geometry.half_y_m, self.geometry.half_z_m);
        for k in 0..x.len() {
            let i = first + k;
            let ext = u[k].abs() * h + Vec3::repeat(r);
            let p = &x[k];
            if p.x - ext.x > xw[0] && p.x + ext.x < xw[1] && p.y.abs() + ext.y < hy && p.z.abs() + ext.z < hz {
                continue;
            }
            let w = rod.omega(&u[k], &l[k]);
            for (wall, (plane, hertz)) in planes.iter().zip(&self.rod_wall).enumerate() {
                let contact = |cap| Contact::Wall { i, wall, cap };
                if let Some((fw, tw, ew)) = wall_contact(
                    plane,
                    hertz,
                    rod,
                    self.damping,
                    self.clamp,
                    tangential,
                    contact,
                    &x[k],
                    &u[k],
                    &v[k],
                    &w,
                ) {
                    f[k] += fw;
                    tau[k] += tw;
                    energy += ew;
                }
            }
        }
        energy
    }
}

/// Squared centre distances of [`Model::pair_contact`]'s two tests.
pub(crate) struct Reach {
    /// Beyond this the rods cannot touch: (2(h + r))².
    centres2: f64,
    /// Below this the axes' closest points are in contact: (2r)².
    axes2: f64,
}

/// A touching pair i < j of [`Model::pair_contact`]: the normal force `fj` on j (i feels
/// −`fj`) along the unit normal `n` from i to j, with overlap `delta`, magnitude `f_n`, the
/// relative surface velocity `v_rel` of i against j and the lever arms `ai`, `aj` from the
/// centres to the contact point.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PairContact {
    pub i: u32,
    pub j: u32,
    pub n: Vec3,
    pub v_rel: Vec3,
    pub delta: f64,
    pub f_n: f64,
    pub fj: Vec3,
    pub ai: Vec3,
    pub aj: Vec3,
}

impl PairContact {
    /// Adds the normal force and its torques (about the centres; none for spheres, h = 0)
    /// to both rods.
    #[inline(always)]
    pub(crate) fn apply(&self, f: &mut [Vec3], tau: &mut [Vec3], h: f64) {
        let (i, j) = (self.i as usize, self.j as usize);
        f[i] -= self.fj;
        f[j] += self.fj;
        if h > 0.0 {
            tau[i] -= self.ai.cross(&self.fj);
            tau[j] += self.aj.cross(&self.fj);
        }
    }
}

/// A unit normal for axes that intersect (zero distance): perpendicular to both, or to uᵢ.
fn any_normal(ui: &Vec3, uj: &Vec3) -> Vec3 {
    let c = ui.cross(uj);
    if c.norm() > 1e-9 {
        c.normalize()
    } else {
        let a = if ui.x.abs() < 0.9 { Vec3::x() } else { Vec3::y() };
        ui.cross(&a).normalize()
    }
}
