//! Grey-level histograms, Otsu's threshold and the shadow level of a frame.
//!
//! Rods are dark on a bright back-light (paper, "Confirmation of the density profile
//! analysis"): a pixel is shadow when its grey value is below the *shadow level*.

use config::Threshold;

/// A grey pixel type of the frames: 8 or 16 bit.
pub trait Pixel: Copy + Into<u32> + Send + Sync + 'static {
    /// Number of grey levels (histogram bins).
    const LEVELS: usize;

    /// Histogram of several rows of pixels (`LEVELS` bins).
    fn histogram<'a>(rows: impl Iterator<Item = &'a [Self]>) -> Vec<u64>;
}

impl Pixel for u8 {
    const LEVELS: usize = 256;

    /// Four interleaved u32 sub-histograms hide the store-to-load latency of repeated grey
    /// values; they are flushed before they could overflow.
    fn histogram<'a>(rows: impl Iterator<Item = &'a [u8]>) -> Vec<u64> {
        let mut sub = [[0u32; 256]; 4];
        let mut hist = vec![0u64; 256];
        let mut pending = 0usize;
        let flush = |sub: &mut [[u32; 256]; 4], hist: &mut Vec<u64>| {
            for s in sub.iter_mut() {
                for (h, c) in hist.iter_mut().zip(s.iter_mut()) {
                    *h += *c as u64;
                    *c = 0;
                }
            }
        };
        for row in rows {
            for block in row.chunks(1 << 30) {
                if pending + block.len() > u32::MAX as usize {
                    flush(&mut sub, &mut hist);
                    pending = 0;
                }
                pending += block.len();
                let mut quads = block.chunks_exact(4);
                for q in &mut quads {
                    sub[0][q[0] as usize] += 1;
                    sub[1][q[1] as usize] += 1;
                    sub[2][q[2] as usize] += 1;
                    sub[3][q[3] as usize] += 1;
                }
                for &p in quads.remainder() {
                    sub[0][p as usize] += 1;
                }
            }
        }
        flush(&mut sub, &mut hist);
        hist
    }
}

impl Pixel for u16 {
    const LEVELS: usize = 1 << 16;

    fn histogram<'a>(rows: impl Iterator<Item = &'a [u16]>) -> Vec<u64> {
        let mut hist = vec![0u64; 1 << 16];
        for row in rows {
            for &p in row {
                hist[p as usize] += 1;
            }
        }
        hist
    }
}

/// Histogram of a buffer of pixels (`T::LEVELS` bins).
pub fn histogram<T: Pixel>(pixels: &[T]) -> Vec<u64> {
    T::histogram(std::iter::once(pixels))
}

/// Otsu's threshold (Otsu 1979) of a histogram: the grey level t that maximises the
/// between-class variance w0·w1·(μ0 − μ1)² of the classes {≤ t} and {> t}; the first
/// maximum wins. This is OpenCV's `THRESH_OTSU` value (`dst = src > t`), computed in exact
/// integer sums; OpenCV additionally skips levels whose class weight is below FLT_EPSILON,
/// which differs only for images above 8.4 Mpx with a near-empty class. A histogram with a
/// single occupied level has no split and returns 0, as OpenCV does.
pub fn otsu_level(hist: &[u64]) -> usize {
    let n: u64 = hist.iter().sum();
    let s: u128 = hist.iter().enumerate().map(|(i, &h)| i as u128 * h as u128).sum();
    let (n_i, s_i) = (n as i128, s as i128);
    let (mut n1, mut s1) = (0i128, 0i128);
    let (mut best, mut best_t) = (0.0f64, 0usize);
    for (t, &h) in hist.iter().enumerate() {
        n1 += h as i128;
        s1 += t as i128 * h as i128;
        let n2 = n_i - n1;
        if n1 == 0 || n2 == 0 {
            continue;
        }
        // w0·w1·(μ0 − μ1)² = (N·s1 − n1·S)² / (N²·n1·n2); the constant N² is dropped.
        let diff = (n_i * s1 - n1 * s_i) as f64;
        let sigma = diff * diff / (n1 as f64 * n2 as f64);
        if sigma > best {
            best = sigma;
            best_t = t;
        }
    }
    best_t
}

/// The shadow level of a frame: a pixel with grey value `p` is shadow when `p < level`.
/// Otsu's t (classes {≤ t}, {> t}) of the histogram becomes level t + 1; a fixed
/// `Threshold::Level(v)` becomes [`fixed_level`].
pub fn shadow_level(threshold: Threshold, hist: &[u64]) -> u32 {
    match threshold {
        Threshold::Otsu => otsu_level(hist) as u32 + 1,
        Threshold::Level(v) => fixed_level(v, hist.len()),
    }
}

/// The shadow level of a fixed grey level v, given on the 8-bit scale as every grey level of
/// the config is: ⌈v (levels − 1) / 255⌉ (⌈v⌉ for 8-bit frames, so that `p < v` holds exactly
/// for integer `p`; × 257 for 16-bit frames), clamped to 0..=levels (levels makes every pixel
/// shadow).
pub fn fixed_level(v: f64, levels: usize) -> u32 {
    let scaled = if levels == 256 { v } else { v * (levels - 1) as f64 / 255.0 };
    scaled.ceil().clamp(0.0, levels as f64) as u32
}

/// The shadow mask of a buffer: 1 where `p < level`, else 0 (row-major, same layout).
pub fn shadow_mask<T: Pixel>(pixels: &[T], level: u32) -> Vec<u8> {
    pixels.iter().map(|&p| (p.into() < level) as u8).collect()
}
