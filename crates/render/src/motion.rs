//! Motion blur: the exposure is split into equally spaced sub-exposures, centred on the
//! frame time, in which the rods move rigidly with their velocity and angular velocity; the
//! frame is their average. Enough sub-exposures are taken that no rod point moves more than
//! half a pixel between two of them.

/// Most sub-exposures per frame.
pub const MAX_SUB_EXPOSURES: usize = 64;

/// Time offsets (s) from the frame time of `n` sub-exposures spanning `exposure_s`.
pub fn offsets(exposure_s: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| ((k as f64 + 0.5) / n as f64 - 0.5) * exposure_s).collect()
}

/// Sub-exposures needed so that no point of a rod (half segment + radius `reach_m` from its
/// centre) moves more than 0.5 px between samples: ⌈travel / 0.5 px⌉, 1 to
/// [`MAX_SUB_EXPOSURES`].
pub fn sub_exposures(
    velocity: &[[f64; 3]],
    angular_velocity: &[[f64; 3]],
    reach_m: f64,
    exposure_s: f64,
    px_per_m: f64,
) -> usize {
    let fastest = velocity.iter().zip(angular_velocity).map(|(v, w)| norm(*v) + norm(*w) * reach_m).fold(0.0, f64::max);
    let travel_px = fastest * exposure_s * px_per_m;
    ((travel_px / 0.5).ceil() as usize).clamp(1, MAX_SUB_EXPOSURES)
}

/// A rod's centre and axis after moving rigidly for `dt` (Rodrigues' rotation about ω).
pub fn advance(
    position: [f64; 3],
    axis: [f64; 3],
    velocity: [f64; 3],
    omega: [f64; 3],
    dt: f64,
) -> ([f64; 3], [f64; 3]) {
    let p = [position[0] + velocity[0] * dt, position[1] + velocity[1] * dt, position[2] + velocity[2] * dt];
    let w = norm(omega);
    if w == 0.0 || dt == 0.0 {
        return (p, axis);
    }
    let k = [omega[0] / w, omega[1] / w, omega[2] / w];
    let (s, c) = (w * dt).sin_cos();
    let kxa = [k[1] * axis[2] - k[2] * axis[1], k[2] * axis[0] - k[0] * axis[2], k[0] * axis[1] - k[1] * axis[0]];
    let kda = k[0] * axis[0] + k[1] * axis[1] + k[2] * axis[2];
    let a = [0, 1, 2].map(|i| axis[i] * c + kxa[i] * s + k[i] * kda * (1.0 - c));
    (p, a)
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}
