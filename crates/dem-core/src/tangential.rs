//! The tangential half of the contact model, composed with the normal Hertz law the way
//! LIGGGHTS composes `model hertz tangential ...`: the force loop is generic over
//! [`Tangential`] and monomorphised for each, so the frictionless loop (the paper's model)
//! compiles to what it was before friction existed (docs/model.md, "Friction").

use crate::inertia::Vec3;
use crate::tangential_history::{key, Mindlin, TangentialHistory};

/// Which contact a tangential force acts at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contact {
    /// Rods i < j.
    Pair {
        /// The first rod.
        i: usize,
        /// The second rod, j > i.
        j: usize,
    },
    /// Rod i with wall `wall` (index into `config::WALL_NAMES`) at end cap `cap` (0 or 1).
    Wall {
        /// The rod.
        i: usize,
        /// The wall, an index into `config::WALL_NAMES`.
        wall: usize,
        /// The rod's end cap touching it, 0 or 1.
        cap: usize,
    },
}

/// A tangential contact law.
pub trait Tangential {
    /// The tangential force on body i (rod i; for a pair, j feels the opposite) at contact
    /// `c` with unit normal `n`, relative surface velocity `v_rel` (i against j or the wall),
    /// overlap δ, normal force `f_n` and damping mass `m`; `None` for no tangential force.
    /// Within a force pass the contacts come in the force loop's fixed order.
    #[allow(clippy::too_many_arguments)]
    fn force(&mut self, c: Contact, n: &Vec3, v_rel: &Vec3, delta: f64, f_n: f64, m: f64) -> Option<Vec3>;
}

/// The paper's model: no tangential force (LIGGGHTS `tangential no_history` with μ = 0).
pub struct Frictionless;

impl Tangential for Frictionless {
    #[inline(always)]
    fn force(&mut self, _: Contact, _: &Vec3, _: &Vec3, _: f64, _: f64, _: f64) -> Option<Vec3> {
        None
    }
}

/// The laws of LIGGGHTS `tangential history`: rod–rod, and rod–wall per wall.
#[derive(Debug, Clone, PartialEq)]
pub struct Friction {
    /// The law of rod–rod contacts.
    pub rod_rod: Mindlin,
    /// The law of rod–wall contacts, per wall in `config::WALL_NAMES` order.
    pub rod_wall: [Mindlin; 6],
}

/// `tangential history` over one force pass: each contact's spring advanced by `dt` (0 for
/// an evaluation that is not a time step) from the history's last step.
pub struct WithHistory<'a> {
    /// The laws.
    pub laws: &'a Friction,
    /// The springs: last step's read, this step's written.
    pub history: &'a mut TangentialHistory,
    /// The time step, s.
    pub dt: f64,
}

impl Tangential for WithHistory<'_> {
    #[inline]
    fn force(&mut self, c: Contact, n: &Vec3, v_rel: &Vec3, delta: f64, f_n: f64, m: f64) -> Option<Vec3> {
        let (law, springs, k) = match c {
            Contact::Pair { i, j } => (&self.laws.rod_rod, &mut self.history.pairs, key(i, j)),
            Contact::Wall { i, wall, cap } => {
                (&self.laws.rod_wall[wall], &mut self.history.walls, key(i, 2 * wall + cap))
            }
        };
        if law.mu == 0.0 {
            return None;
        }
        let (f, xi) = law.step(&springs.last(k), n, v_rel, delta, f_n, m, self.dt);
        springs.put(k, xi);
        Some(f)
    }
}
