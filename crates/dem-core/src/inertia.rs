//! Mass and principal moments of inertia of a solid spherocylinder (a cylinder capped by two
//! hemispheres), docs/model.md "Physics".

/// One rod's shape and rigid-body constants, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rod {
    /// Radius r of the cylinder and of the end caps.
    pub radius: f64,
    /// Half the length of the axis segment: (tip-to-tip length - diameter) / 2.
    pub half_length: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Moment of inertia about an axis through the centre, perpendicular to the rod.
    pub i_perp: f64,
    /// Moment of inertia about the rod's own axis.
    pub i_par: f64,
}

impl Rod {
    /// A spherocylinder of tip-to-tip `length`, `diameter` and `density` (m, m, kg/m³).
    ///
    /// With l the cylinder length, m_c its mass and m_h one hemisphere's mass:
    /// I⊥ = m_c(l²/12 + r²/4) + 2[(83/320) m_h r² + m_h (3r/8 + l/2)²],
    /// I∥ = m_c r²/2 + (4/5) m_h r² (hemisphere about its centroid, then parallel axes).
    pub fn new(length: f64, diameter: f64, density: f64) -> Rod {
        use std::f64::consts::PI;
        let r = diameter / 2.0;
        let l = length - diameter;
        let m_c = density * PI * r * r * l;
        let m_h = density * 2.0 / 3.0 * PI * r * r * r;
        let i_perp = m_c * (l * l / 12.0 + r * r / 4.0)
            + 2.0 * (83.0 / 320.0 * m_h * r * r + m_h * (3.0 * r / 8.0 + l / 2.0).powi(2));
        let i_par = m_c * r * r / 2.0 + 0.8 * m_h * r * r;
        Rod { radius: r, half_length: l / 2.0, mass: m_c + 2.0 * m_h, i_perp, i_par }
    }

    /// The rod of a configuration's `[particles]` table.
    pub fn from_config(p: &config::Particles) -> Rod {
        Rod::new(p.length_mm * 1e-3, p.diameter_mm * 1e-3, p.density_kg_m3)
    }

    /// Angular velocity ω = I⁻¹L of a rod with axis `u` (unit) and angular momentum `l`.
    #[inline]
    pub fn omega(&self, u: &Vec3, l: &Vec3) -> Vec3 {
        l / self.i_perp + u * ((1.0 / self.i_par - 1.0 / self.i_perp) * l.dot(u))
    }

    /// Angular momentum L = Iω of a rod with axis `u` and angular velocity `w`.
    #[inline]
    pub fn angular_momentum(&self, u: &Vec3, w: &Vec3) -> Vec3 {
        w * self.i_perp + u * ((self.i_par - self.i_perp) * w.dot(u))
    }

    /// w·I⁻¹·w, the rotational term of a contact's inverse effective mass for w = (c - x) × n.
    #[inline]
    pub fn inverse_inertia_along(&self, u: &Vec3, w: &Vec3) -> f64 {
        let wu = w.dot(u);
        w.norm_squared() / self.i_perp + (1.0 / self.i_par - 1.0 / self.i_perp) * wu * wu
    }
}

/// A 3-vector in SI units (m, m/s, rad/s, N, N m).
pub type Vec3 = nalgebra::Vector3<f64>;
