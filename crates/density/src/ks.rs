//! The Kolmogorov–Smirnov test of a measured x-distribution against a homogeneous one: the
//! gas/cluster criterion of the Space Grains experiments for spheres (Noirhomme et al.;
//! paper refs. 28, 45, 56). The paper warns that for elongated rods the test's conditions
//! (independent samples, enough slices) are violated, so its verdict is indicative only.

use crate::{DensityError, DensityProfiles};

/// Gas (homogeneity not rejected) or cluster (rejected at the chosen level).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// p ≥ α: homogeneity is not rejected.
    Gas,
    /// p < α: the distribution is significantly inhomogeneous (a cluster).
    Cluster,
}

/// Result of one KS test against the uniform distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KsTest {
    /// D = sup |F_measured − F_uniform|.
    pub statistic: f64,
    /// Sample size used for the p-value.
    pub n: f64,
    /// Asymptotic p-value with Stephens' small-sample correction.
    pub p_value: f64,
    /// Cluster when `p_value` is below the test's α, else gas.
    pub verdict: Verdict,
}

impl KsTest {
    fn new(statistic: f64, n: f64, alpha: f64) -> KsTest {
        let p_value = ks_p_value(statistic, n);
        let verdict = if p_value < alpha { Verdict::Cluster } else { Verdict::Gas };
        KsTest { statistic, n, p_value, verdict }
    }
}

/// The Kolmogorov distribution's survival function Q(λ) = 2 Σ_{j≥1} (−1)^{j−1} e^{−2j²λ²};
/// for λ < 1.18 the equivalent 1 − (√(2π)/λ) Σ_{j≥1} e^{−(2j−1)²π²/(8λ²)}, which converges
/// fast there (Numerical Recipes, 3rd ed., §6.14).
pub fn kolmogorov_q(lambda: f64) -> f64 {
    if lambda <= 0.0 {
        return 1.0;
    }
    if lambda < 1.18 {
        let y = (-std::f64::consts::PI.powi(2) / (8.0 * lambda * lambda)).exp();
        let sum: f64 = (1..=6).map(|j: i32| y.powi((2 * j - 1).pow(2))).sum();
        (1.0 - (2.0 * std::f64::consts::PI).sqrt() / lambda * sum).clamp(0.0, 1.0)
    } else {
        let x = (-2.0 * lambda * lambda).exp();
        let sum: f64 = (1..=6).map(|j: i32| if j % 2 == 1 { 1.0 } else { -1.0 } * x.powi(j * j)).sum();
        (2.0 * sum).clamp(0.0, 1.0)
    }
}

/// p-value of statistic `d` for `n` samples: Q((√n + 0.12 + 0.11/√n)·D) (Stephens 1970).
pub fn ks_p_value(d: f64, n: f64) -> f64 {
    let sn = n.sqrt();
    kolmogorov_q((sn + 0.12 + 0.11 / sn) * d)
}

fn check_alpha(alpha: f64) -> Result<(), DensityError> {
    if alpha > 0.0 && alpha < 1.0 {
        Ok(())
    } else {
        Err(DensityError::InvalidParameter { name: "ks_alpha", value: alpha, reason: "must lie in (0, 1)" })
    }
}

/// KS test of sample positions (e.g. rod centres, mm) against the uniform distribution on
/// [lo, hi]; n is the number of samples.
pub fn ks_uniform_samples(samples: &[f64], lo: f64, hi: f64, alpha: f64) -> Result<KsTest, DensityError> {
    check_alpha(alpha)?;
    if samples.is_empty() {
        return Err(DensityError::LengthMismatch { what: "KS samples", expected: 1, got: 0 });
    }
    if !(hi > lo) {
        return Err(DensityError::EmptyRegion { x0_mm: lo, x1_mm: hi });
    }
    let mut x = samples.to_vec();
    x.sort_by(f64::total_cmp);
    let n = x.len() as f64;
    let d = x.iter().enumerate().fold(0.0f64, |d, (i, &v)| {
        let f = ((v - lo) / (hi - lo)).clamp(0.0, 1.0);
        d.max((i + 1) as f64 / n - f).max(f - i as f64 / n)
    });
    Ok(KsTest::new(d, n, alpha))
}

/// KS test of a profile (density per slice with edges `edges_mm`) against the uniform
/// distribution over [edges₀, edges_S]. The profile's CDF is taken piecewise linear (uniform
/// within each slice), so D is the largest gap at the slice edges; binning makes D a lower
/// bound of the sample statistic. `n` is the number of particles the profile stands for;
/// for a shadow-density profile, the estimated number of rods in the region in one frame
/// (`DensityProfiles::particles`), not summed over periods, since periods repeat the same
/// ensemble.
pub fn ks_uniform_profile(density: &[f64], edges_mm: &[f64], n: f64, alpha: f64) -> Result<KsTest, DensityError> {
    check_alpha(alpha)?;
    if edges_mm.len() != density.len() + 1 {
        return Err(DensityError::LengthMismatch {
            what: "KS profile edges",
            expected: density.len() + 1,
            got: edges_mm.len(),
        });
    }
    if !(n > 0.0) {
        return Err(DensityError::InvalidParameter { name: "KS n", value: n, reason: "must be positive" });
    }
    let (lo, hi) = (edges_mm[0], edges_mm[density.len()]);
    let mass: Vec<f64> = density.iter().zip(edges_mm.windows(2)).map(|(r, w)| r * (w[1] - w[0])).collect();
    let total: f64 = mass.iter().sum();
    if !(total > 0.0 && total.is_finite()) {
        return Err(DensityError::InvalidParameter {
            name: "KS profile integral",
            value: total,
            reason: "must be positive and finite",
        });
    }
    let mut f = 0.0;
    let mut d = 0.0f64;
    for (m, e) in mass.iter().zip(&edges_mm[1..]) {
        f += m / total;
        d = d.max((f - (e - lo) / (hi - lo)).abs());
    }
    Ok(KsTest::new(d, n, alpha))
}

/// The KS test of every phase bin of `profiles`, with n = the bin's mean particles in the
/// region. The period average is smoother than one frame's positions, so D (and the chance
/// of a cluster verdict) is smaller than a single frame's would be: the verdict leans to
/// "gas". Bins without a profile (no frames) give None.
pub fn ks_per_phase(profiles: &DensityProfiles, alpha: f64) -> Result<Vec<Option<KsTest>>, DensityError> {
    check_alpha(alpha)?;
    profiles
        .density
        .iter()
        .zip(&profiles.particles)
        .zip(&profiles.frames)
        .map(|((rho, &n), &frames)| {
            if frames == 0 || !(n > 0.0) {
                Ok(None)
            } else {
                ks_uniform_profile(rho, &profiles.edges_mm, n, alpha).map(Some)
            }
        })
        .collect()
}
