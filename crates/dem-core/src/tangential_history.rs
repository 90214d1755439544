//! The tangential contact law of LIGGGHTS `tangential history` (a Mindlin spring with a
//! dashpot and the Coulomb limit; docs/model.md, "Friction"), and the per-contact spring
//! displacements it keeps from step to step.

use crate::hertz::{beta, Body};
use crate::inertia::Vec3;

/// Constants of the tangential law of one kind of contact (rod–rod, or rod–one wall).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mindlin {
    /// Effective shear modulus G* = 1/(2(2−νᵢ)(1+νᵢ)/Yᵢ + 2(2−νⱼ)(1+νⱼ)/Yⱼ), Pa.
    pub g_star: f64,
    /// Coulomb coefficient μ.
    pub mu: f64,
    /// 8·G*·sqrt(R*): the stiffness is k_t = this · sqrt(δ), N/m.
    k_coef: f64,
    /// 2·sqrt(5/6)·(−β)·sqrt(8·G*·sqrt(R*)): γ_t = this · sqrt(m·sqrt(δ)), kg/s.
    d_coef: f64,
}

impl Mindlin {
    /// The law between bodies i and j (a wall: infinite radius) restituting e, with Coulomb μ.
    pub fn new(i: &Body, j: &Body, e: f64, mu: f64) -> Mindlin {
        let compliance = |b: &Body| 2.0 * (2.0 - b.poisson) * (1.0 + b.poisson) / b.youngs;
        let g_star = 1.0 / (compliance(i) + compliance(j));
        let r_star = if j.radius.is_infinite() { i.radius } else { i.radius * j.radius / (i.radius + j.radius) };
        let k_coef = 8.0 * g_star * r_star.sqrt();
        let d_coef = 2.0 * (5.0f64 / 6.0).sqrt() * (-beta(e)) * k_coef.sqrt();
        Mindlin { g_star, mu, k_coef, d_coef }
    }

    /// One step of a contact's spring: the stored displacement `xi` (m) is rotated into the
    /// tangent plane of the unit normal `n` (its length kept) and grows by the tangential part
    /// of the relative velocity `v_rel` (of body i's surface against j's) times `dt`; the
    /// force on i is F_t = −k_t·ξ − γ_t·v_t with k_t = 8·G*·sqrt(R*δ),
    /// γ_t = −2·sqrt(5/6)·β·sqrt(k_t·m). Where |k_t·ξ| > μ·|F_n| the contact slides: ξ is cut
    /// back to the Coulomb limit and F_t = −k_t·ξ, without the dashpot (LIGGGHTS).
    /// Returns (F_t, new ξ).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn step(&self, xi: &Vec3, n: &Vec3, v_rel: &Vec3, delta: f64, f_n: f64, m: f64, dt: f64) -> (Vec3, Vec3) {
        let v_t = v_rel - n * v_rel.dot(n);
        let mut xi = into_plane(xi, n) + v_t * dt;
        let sd = delta.sqrt();
        let k_t = self.k_coef * sd;
        let spring = xi * -k_t;
        let limit = self.mu * f_n.abs();
        let f2 = spring.norm_squared();
        if f2 > limit * limit {
            let ratio = limit / f2.sqrt();
            xi *= ratio;
            (spring * ratio, xi)
        } else {
            (spring - v_t * (self.d_coef * (m * sd).sqrt()), xi)
        }
    }
}

/// ξ rotated into the plane normal to n: its normal part removed, its length restored.
#[inline]
fn into_plane(xi: &Vec3, n: &Vec3) -> Vec3 {
    let p = xi - n * xi.dot(n);
    let (p2, x2) = (p.norm_squared(), xi.norm_squared());
    if p2 > 0.0 && p2 != x2 {
        p * (x2 / p2).sqrt()
    } else {
        p
    }
}

/// The springs of the contacts of one kind, keyed and in ascending key order: those of the
/// last step, and those being written by the current force pass. A force pass asks for the
/// keys in ascending order, so finding the last step's spring is a merge, and a contact that
/// was not asked for (its surfaces apart) drops its spring.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Springs {
    last: Vec<(u64, Vec3)>,
    next: Vec<(u64, Vec3)>,
    cursor: usize,
}

impl Springs {
    fn begin(&mut self) {
        self.next.clear();
        self.cursor = 0;
    }

    /// The last step's spring of `key` (zero for a new contact); keys ascend within a pass.
    #[inline]
    pub fn last(&mut self, key: u64) -> Vec3 {
        while self.cursor < self.last.len() && self.last[self.cursor].0 < key {
            self.cursor += 1;
        }
        match self.last.get(self.cursor) {
            Some(&(k, xi)) if k == key => xi,
            _ => Vec3::zeros(),
        }
    }

    /// Keeps spring `xi` (m) of contact `key` for the step being computed (keys in ascending order).
    #[inline]
    pub fn put(&mut self, key: u64, xi: Vec3) {
        self.next.push((key, xi));
    }

    fn commit(&mut self) {
        std::mem::swap(&mut self.last, &mut self.next);
    }

    fn len(&self) -> usize {
        self.last.len()
    }
}

/// The tangential history of a run: rod–rod springs keyed by the pair (i, j), rod–wall ones
/// by (rod, 2·wall + end cap). Part of the checkpoint.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TangentialHistory {
    /// Rod–rod springs keyed by the pair (i, j).
    pub pairs: Springs,
    /// Rod–wall springs keyed by (rod, 2·wall + end cap).
    pub walls: Springs,
}

/// The key of a contact of rod `i` with `other` (a rod j > i, or a wall slot).
#[inline]
pub fn key(i: usize, other: usize) -> u64 {
    ((i as u64) << 32) | other as u64
}

impl TangentialHistory {
    /// Starts a force pass.
    pub fn begin(&mut self) {
        self.pairs.begin();
        self.walls.begin();
    }

    /// Makes the springs of the pass just done those of the last step (once per time step;
    /// a force evaluation that is not a step leaves the history as it was).
    pub fn commit(&mut self) {
        self.pairs.commit();
        self.walls.commit();
    }

    /// Number of contacts holding a spring (rod–rod, rod–wall).
    pub fn contacts(&self) -> (usize, usize) {
        (self.pairs.len(), self.walls.len())
    }

    /// The history as checkpoint values: the number P of rod–rod springs, then P records
    /// (i, j, ξx, ξy, ξz), then the rod–wall records (i, slot, ξx, ξy, ξz); ξ in m.
    pub fn to_state(&self, out: &mut Vec<f64>) {
        out.push(self.pairs.last.len() as f64);
        for (k, xi) in self.pairs.last.iter().chain(&self.walls.last) {
            out.extend_from_slice(&[(k >> 32) as f64, (k & 0xffff_ffff) as f64, xi.x, xi.y, xi.z]);
        }
    }

    /// The history of [`TangentialHistory::to_state`]'s values; `None` when they do not
    /// have its layout or their keys do not ascend.
    pub fn from_state(values: &[f64]) -> Option<TangentialHistory> {
        let (&count, rest) = values.split_first()?;
        if rest.len() % 5 != 0 || count.fract() != 0.0 || count < 0.0 || count as usize * 5 > rest.len() {
            return None;
        }
        let records = |r: &[f64]| -> Option<Vec<(u64, Vec3)>> {
            let out: Vec<(u64, Vec3)> =
                r.chunks_exact(5).map(|c| (key(c[0] as usize, c[1] as usize), Vec3::new(c[2], c[3], c[4]))).collect();
            out.windows(2).all(|w| w[0].0 < w[1].0).then_some(out)
        };
        let (p, w) = rest.split_at(count as usize * 5);
        let springs = |last| Springs { last, ..Default::default() };
        Some(TangentialHistory { pairs: springs(records(p)?), walls: springs(records(w)?) })
    }
}
