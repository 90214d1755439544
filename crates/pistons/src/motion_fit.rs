//! The pistons' motion fitted to their faces: with g(t) = A cos(2πνk + φ) at frame k, the
//! mirror drive moves the faces as (c − h − g, c + h + g) and the parallel drive as
//! (c − h + g, c + h + g) (docs/model.md's piston law: the faces at ∓(L/2 + A cos(ωt + φ))
//! or at ∓L/2 + A cos(ωt + φ), in pixels). For a trial frequency ν the model is linear in
//! (c, h, A cos φ, A sin φ), solved by least squares; ν is the best of a periodogram grid of
//! the faces' gap (mirror) or sum (parallel), refined by golden-section search.

use crate::PistonError;
use nalgebra::{Matrix4, Vector4};
use std::f64::consts::PI;

/// The drive that moves the pistons.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Drive {
    /// The pistons move in opposition, faces at c ∓ (h + g): the gap breathes by 2g.
    Mirror,
    /// The pistons move together, faces at c ∓ h + g: the gap is constant, the pair shifts.
    Parallel,
}

/// The motion fitted to one view's faces, in pixels and frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionFit {
    /// The drive this fit assumes.
    pub drive: Drive,
    /// Cycles per frame.
    pub cycles_per_frame: f64,
    /// Phase at frame 0, rad in [0, 2π): 0 = the faces farthest apart (mirror).
    pub phase_rad: f64,
    /// Amplitude A, px.
    pub amplitude_px: f64,
    /// Mean gap between the faces, 2h, px.
    pub gap_px: f64,
    /// The container's centre column c, px.
    pub centre_px: f64,
    /// Root mean square of the faces' residuals, px.
    pub residual_px: f64,
    /// Face positions used (both sides together).
    pub faces: usize,
}

/// One face observation: frame, side (−1 left, +1 right), column.
type Obs = (f64, f64, f64);

/// Least squares of the faces for drive `d` at frequency `nu`: (c, h, a, b) with
/// g = a cos + b sin, and the rms residual.
fn linear_fit(obs: &[Obs], d: Drive, nu: f64) -> Option<([f64; 4], f64)> {
    let rows = |&(k, side, x): &Obs| {
        let (s, c) = (2.0 * PI * nu * k).sin_cos();
        // Mirror: the left face moves by −g, the right by +g; parallel: both by +g.
        let sign = if d == Drive::Mirror { side } else { 1.0 };
        (Vector4::new(1.0, side, sign * c, sign * s), x)
    };
    let (mut ata, mut atb) = (Matrix4::zeros(), Vector4::zeros());
    for o in obs {
        let (j, x) = rows(o);
        ata += j * j.transpose();
        atb += j * x;
    }
    // The normal equations are symmetric positive definite unless the columns are dependent.
    let p = ata.cholesky()?.solve(&atb);
    let ss: f64 = obs
        .iter()
        .map(|o| {
            let (j, x) = rows(o);
            (x - j.dot(&p)).powi(2)
        })
        .sum();
    Some((p.into(), (ss / obs.len() as f64).sqrt()))
}

/// The fit for drive `d`: grid over ν from one cycle per recording to 0.5 per frame in steps
/// of an eighth of a cycle per recording (on at most 2,000 frames), then golden section.
fn fit_drive(obs: &[Obs], frames: usize, d: Drive) -> Option<MotionFit> {
    let coarse: Vec<Obs> = obs.iter().copied().filter(|o| o.0 < 2000.0).collect();
    let span = frames.min(2000) as f64;
    let step = 1.0 / (8.0 * span);
    let residual = |set: &[Obs], nu: f64| linear_fit(set, d, nu).map_or(f64::INFINITY, |f| f.1);
    let mut best = (f64::INFINITY, 0.0);
    let mut nu = 1.0 / span;
    while nu <= 0.5 {
        let r = residual(&coarse, nu);
        if r < best.0 {
            best = (r, nu);
        }
        nu += step;
    }
    let (mut lo, mut hi) = (best.1 - step, best.1 + step);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let (a, b) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if residual(obs, a) < residual(obs, b) {
            hi = b;
        } else {
            lo = a;
        }
    }
    let nu = 0.5 * (lo + hi);
    let (p, rms) = linear_fit(obs, d, nu)?;
    // g = a cos(2πνk) + b sin(2πνk) = A cos(2πνk + φ) with A cos φ = a, A sin φ = −b.
    let amplitude = p[2].hypot(p[3]);
    Some(MotionFit {
        drive: d,
        cycles_per_frame: nu,
        phase_rad: (-p[3]).atan2(p[2]).rem_euclid(2.0 * PI),
        amplitude_px: amplitude,
        gap_px: 2.0 * p[1],
        centre_px: p[0],
        residual_px: rms,
        faces: obs.len(),
    })
}

/// Fits both drives to the faces (`faces[k]` = left and right face column of frame k, `None`
/// where not found) and returns the better fit first. Needs both faces in at least
/// 8 frames and motion well above the residual.
pub fn fit_motion(faces: &[[Option<f64>; 2]]) -> Result<[MotionFit; 2], PistonError> {
    let obs: Vec<Obs> = faces
        .iter()
        .enumerate()
        .flat_map(|(k, f)| {
            [(k as f64, -1.0, f[0]), (k as f64, 1.0, f[1])].into_iter().filter_map(|(k, s, x)| x.map(|x| (k, s, x)))
        })
        .collect();
    let both = faces.iter().filter(|f| f[0].is_some() && f[1].is_some()).count();
    if both < 8 {
        return Err(PistonError::NotFound(format!(
            "both piston faces were found in {both} of {} frames; at least 8 are needed",
            faces.len()
        )));
    }
    let fit = |d| fit_drive(&obs, faces.len(), d).ok_or_else(|| PistonError::NotFound("the faces do not move".into()));
    let (m, p) = (fit(Drive::Mirror)?, fit(Drive::Parallel)?);
    let [a, b] = if m.residual_px <= p.residual_px { [m, p] } else { [p, m] };
    if a.amplitude_px < 3.0 * a.residual_px {
        return Err(PistonError::NotFound(format!(
            "the pistons' motion ({:.2} px) is not above the faces' scatter ({:.2} px)",
            a.amplitude_px, a.residual_px
        )));
    }
    Ok([a, b])
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};

    /// `n` frames of faces moved by drive `d` with [ν, φ, A, h, c] = `m`, plus Gaussian noise.
    fn faces(d: Drive, m: [f64; 5], n: usize, noise: f64) -> Vec<[Option<f64>; 2]> {
        let [nu, phase, a, h, c] = m;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let z = Normal::new(0.0, noise.max(1e-12)).unwrap();
        (0..n)
            .map(|k| {
                let g = a * (2.0 * PI * nu * k as f64 + phase).cos();
                let (l, r) = match d {
                    Drive::Mirror => (c - h - g, c + h + g),
                    Drive::Parallel => (c - h + g, c + h + g),
                };
                [Some(l + z.sample(&mut rng)), Some(r + z.sample(&mut rng))]
            })
            .collect()
    }

    #[test]
    fn recovers_either_drive_at_any_phase() {
        for d in [Drive::Mirror, Drive::Parallel] {
            for phase in [0.0, 1.0, 2.5, 4.0, 6.0] {
                let f = faces(d, [1.0 / 60.0, phase, 80.0, 400.0, 511.5], 300, 0.2);
                let [best, other] = fit_motion(&f).unwrap();
                assert_eq!(best.drive, d);
                assert!(other.residual_px > 10.0 * best.residual_px);
                assert!((best.cycles_per_frame * 60.0 - 1.0).abs() < 1e-4, "{best:?}");
                let dphi = (best.phase_rad - phase + PI).rem_euclid(2.0 * PI) - PI;
                assert!(dphi.abs() < 0.01, "phase {} vs {phase}", best.phase_rad);
                assert!((best.amplitude_px - 80.0).abs() < 0.1 && (best.gap_px - 800.0).abs() < 0.1);
                assert!((best.centre_px - 511.5).abs() < 0.05 && best.residual_px < 0.25);
            }
        }
    }

    #[test]
    fn still_pistons_and_missing_faces_are_errors() {
        let still = faces(Drive::Mirror, [1.0 / 60.0, 0.0, 0.0, 400.0, 500.0], 100, 0.3);
        assert!(matches!(fit_motion(&still), Err(PistonError::NotFound(_))));
        let none = vec![[None, Some(3.0)]; 50];
        assert!(fit_motion(&none).unwrap_err().to_string().contains("0 of 50 frames"));
    }
}
