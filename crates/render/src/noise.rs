//! Sensor noise: Gaussian read noise plus shot noise whose variance grows with the signal,
//! drawn from a counter-based generator so that pixel i of frame k of a view is the same
//! whether the frame is rendered alone, in a stream or on another thread.
//!
//! A fixed table of 2¹⁸ standard-normal deviates (Acklam's inverse normal CDF of hashed
//! uniforms, normalised to zero mean and unit variance) is read at two independent random
//! offsets per run of up to 1024 pixels, the offsets coming from SplitMix64's finaliser of
//! (seed, view, frame, row, run). The pixel's deviate is the two entries' sum over √2: again
//! standard normal, independent between pixels of a run, and between runs unless both
//! offsets of two runs coincide with the same shift (probability ~ 2⁻²⁶ per pair). A run
//! costs one hash; a pixel two loads and a multiply-add, which the compiler vectorises.

use std::sync::OnceLock;

/// SplitMix64's output function (Steele, Lea & Flood 2014): a bijective 64-bit mixer.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

const GOLDEN: u64 = 0x9E37_79B9_7F4A_7C15;

/// The noise stream's key for one (seed, view, frame).
pub fn frame_key(seed: u64, view: u64, frame: u64) -> u64 {
    mix64(mix64(mix64(seed ^ GOLDEN).wrapping_add(view).wrapping_mul(GOLDEN)).wrapping_add(frame))
}

/// Entries of the deviate table.
pub const TABLE_LEN: usize = 1 << 18;

/// Pixels that share one pair of table offsets.
const RUN: usize = 1024;

/// The fixed table of unit-variance, zero-mean normal deviates.
pub fn gaussian_table() -> &'static [f32] {
    static TABLE: OnceLock<Vec<f32>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let q: Vec<f64> = (0..TABLE_LEN as u64)
            .map(|i| inverse_normal_cdf(((mix64(i ^ GOLDEN) >> 11) as f64 + 0.5) / (1u64 << 53) as f64))
            .collect();
        let n = q.len() as f64;
        let mean = q.iter().sum::<f64>() / n;
        let sd = (q.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
        q.iter().map(|x| ((x - mean) / sd) as f32).collect()
    })
}

/// Acklam's rational approximation of the standard normal quantile (relative error < 1.2e-9).
#[allow(clippy::excessive_precision)] // the published coefficients, digit for digit
pub fn inverse_normal_cdf(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e+01,
        2.209460984245205e+02,
        -2.759285104469687e+02,
        1.383577518672690e+02,
        -3.066479806614716e+01,
        2.506628277459239e+00,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e+01,
        1.615858368580409e+02,
        -1.556989798598866e+02,
        6.680131188771972e+01,
        -1.328068155288572e+01,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-03,
        -3.223964580411365e-01,
        -2.400758277161838e+00,
        -2.549732539343734e+00,
        4.374664141464968e+00,
        2.938163982698783e+00,
    ];
    const D: [f64; 4] = [7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00, 3.754408661907416e+00];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// Read noise σ and shot-noise gain (variance per unit of signal), in output units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    /// Standard deviation of the Gaussian read noise, output grey levels.
    pub read_sigma: f32,
    /// Shot-noise variance per grey level of signal.
    pub shot: f32,
}

impl Noise {
    /// Whether the frame gets no noise at all.
    pub fn is_off(&self) -> bool {
        self.read_sigma == 0.0 && self.shot == 0.0
    }

    /// Row `row` of the frame with key `key` made noisy and mapped by `f` (the response and
    /// quantisation) onto the end of `out`, in one pass: signal s becomes
    /// f(s + g·sqrt(σ² + shot·max(s, 0))), g standard normal.
    #[inline(always)]
    pub fn extend_noisy<T>(&self, key: u64, row: usize, line: &[f32], out: &mut Vec<T>, f: impl Fn(f32) -> T) {
        if self.is_off() {
            out.extend(line.iter().map(|&v| f(v)));
            return;
        }
        let table = gaussian_table();
        let var = self.read_sigma * self.read_sigma;
        let base = key.wrapping_add((row as u64) << 24);
        for (run, chunk) in line.chunks(RUN).enumerate() {
            let h = mix64(base.wrapping_add(run as u64).wrapping_mul(GOLDEN));
            let span = (TABLE_LEN - chunk.len() + 1) as u64;
            let (o1, o2) = (((h & 0xFFFF_FFFF) % span) as usize, ((h >> 32) % span) as usize);
            let (t1, t2) = (&table[o1..o1 + chunk.len()], &table[o2..o2 + chunk.len()]);
            if self.shot == 0.0 {
                let k = self.read_sigma * std::f32::consts::FRAC_1_SQRT_2;
                extend_by_blocks(out, chunk, t1, t2, |v, a, b| f(v + k * (a + b)));
            } else {
                extend_by_blocks(out, chunk, t1, t2, |v, a, b| {
                    let sigma = (0.5 * (var + self.shot * v.max(0.0))).sqrt();
                    f(v + sigma * (a + b))
                });
            }
        }
    }
}

/// Pixels whose samples [`extend_by_blocks`] computes as one straight-line block.
const BLOCK: usize = 32;

/// `g(line[i], t1[i], t2[i])` for every i onto the end of `out`, [`BLOCK`] samples at a time
/// as fixed-size arrays, so that the compiler converts and packs whole vectors of them.
#[inline(always)]
fn extend_by_blocks<T>(out: &mut Vec<T>, line: &[f32], t1: &[f32], t2: &[f32], g: impl Fn(f32, f32, f32) -> T) {
    let n = line.len();
    let (t1, t2) = (&t1[..n], &t2[..n]);
    out.reserve(n);
    let spare = &mut out.spare_capacity_mut()[..n];
    let whole = n - n % BLOCK;
    for i in (0..whole).step_by(BLOCK) {
        let (v, a, b): (&[f32; BLOCK], &[f32; BLOCK], &[f32; BLOCK]) = (
            line[i..i + BLOCK].try_into().unwrap(),
            t1[i..i + BLOCK].try_into().unwrap(),
            t2[i..i + BLOCK].try_into().unwrap(),
        );
        let dst: &mut [std::mem::MaybeUninit<T>; BLOCK] = (&mut spare[i..i + BLOCK]).try_into().unwrap();
        for j in 0..BLOCK {
            dst[j].write(g(v[j], a[j], b[j]));
        }
    }
    for i in whole..n {
        spare[i].write(g(line[i], t1[i], t2[i]));
    }
    // SAFETY: the n samples after the current length were written just above.
    unsafe { out.set_len(out.len() + n) };
}
