//! The accuracy metric of reconstructed profiles (issue 4): the L1 distance between two
//! normalised densities, ∫|ρa − ρb| dx, which lies in [0, 2].

use crate::DensityError;

/// Σ_i |a_i − b_i|·dx_i for densities `a`, `b` on slices of widths `dx` (mm).
pub fn l1_distance(a: &[f64], b: &[f64], dx: &[f64]) -> Result<f64, DensityError> {
    for (what, v) in [("L1 second profile", b), ("L1 slice widths", dx)] {
        if v.len() != a.len() {
            return Err(DensityError::LengthMismatch { what, expected: a.len(), got: v.len() });
        }
    }
    Ok(a.iter().zip(b).zip(dx).map(|((p, q), w)| (p - q).abs() * w).sum())
}
