//! The normal contact law: Hertz with restitution-based damping (LIGGGHTS `hertz`, the
//! paper's model; docs/model.md "Physics"). Frictionless: there is no tangential force.

/// One side of a contact: Young's modulus (Pa), Poisson's ratio, radius (m), mass (kg).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Young's modulus, Pa.
    pub youngs: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Radius of curvature at the contact, m (infinite for a wall).
    pub radius: f64,
    /// Mass, kg (infinite for a wall).
    pub mass: f64,
}

/// Constants of one kind of contact (rod–rod, or rod–one wall).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hertz {
    /// Effective Young's modulus Y* = 1/((1-νᵢ²)/Yᵢ + (1-νⱼ²)/Yⱼ).
    pub y_star: f64,
    /// Effective radius R* = rᵢrⱼ/(rᵢ+rⱼ) (a wall: R* = r).
    pub r_star: f64,
    /// Translational effective mass m* = mᵢmⱼ/(mᵢ+mⱼ) (a wall: m* = m).
    pub m_star: f64,
    /// β = ln e / sqrt(ln² e + π²).
    pub beta: f64,
    /// 4/3·Y*·sqrt(R*): the elastic force is this times δ^(3/2).
    k_coef: f64,
    /// 2·sqrt(5/6)·(-β)·sqrt(2·Y*·sqrt(R*)): γ_n = this · sqrt(m)·δ^(1/4).
    d_coef: f64,
}

impl Hertz {
    /// Contact of bodies i and j that restitutes e; a wall has infinite radius and mass.
    pub fn new(i: &Body, j: &Body, e: f64) -> Hertz {
        let y_star = 1.0 / ((1.0 - i.poisson * i.poisson) / i.youngs + (1.0 - j.poisson * j.poisson) / j.youngs);
        let r_star = if j.radius.is_infinite() { i.radius } else { i.radius * j.radius / (i.radius + j.radius) };
        let m_star = if j.mass.is_infinite() { i.mass } else { i.mass * j.mass / (i.mass + j.mass) };
        let beta = beta(e);
        let k_coef = 4.0 / 3.0 * y_star * r_star.sqrt();
        let d_coef = 2.0 * (5.0f64 / 6.0).sqrt() * (-beta) * (2.0 * y_star * r_star.sqrt()).sqrt();
        Hertz { y_star, r_star, m_star, beta, k_coef, d_coef }
    }

    /// Normal force (positive = repulsive) at overlap δ > 0 and approach speed `v_n` (positive
    /// when the surfaces approach; a moving wall's velocity included), damped with mass `m`:
    /// F = k_n·δ + γ_n·v_n, k_n = 4/3·Y*·sqrt(R*δ), γ_n = -2·sqrt(5/6)·β·sqrt(S_n·m),
    /// S_n = 2·Y*·sqrt(R*δ). `clamp` forbids the attractive tail (F ≥ 0).
    #[inline]
    pub fn force(&self, delta: f64, v_n: f64, m: f64, clamp: bool) -> f64 {
        let sd = delta.sqrt();
        let f = self.k_coef * delta * sd + self.d_coef * (m * sd).sqrt() * v_n;
        if clamp {
            f.max(0.0)
        } else {
            f
        }
    }
}

impl Hertz {
    /// Elastic energy stored at overlap δ: ∫F_el dδ = (2/5)·(4/3)·Y*·sqrt(R*)·δ^(5/2).
    #[inline]
    pub fn energy(&self, delta: f64) -> f64 {
        0.4 * self.k_coef * delta * delta * delta.sqrt()
    }
}

/// The damping parameter β = ln e / sqrt(ln² e + π²) of restitution e (0 for e = 1).
pub fn beta(e: f64) -> f64 {
    let l = e.ln();
    l / (l * l + std::f64::consts::PI.powi(2)).sqrt()
}
