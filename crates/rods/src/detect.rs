//! New rods from shadow that the placed rods do not explain: seeds on the medial axis of the
//! unexplained mask (local maxima of its chamfer distance), an axis direction from the
//! longest chord through the seed, and a first shape that fits inside that chord; the
//! Gauss-Newton fit of [`crate::scene`] refines it.

use crate::capsule_model::RodShape;

/// Chamfer distance to the nearest zero pixel of `mask` (3-4 weights, in px), two passes.
/// Zero pixels keep distance 0, so the passes visit only the set pixels of each row, in
/// order (runs of eight zero pixels are skipped at once): the same minima in the same order
/// as visiting every pixel.
pub fn chamfer_distance(mask: &[u8], width: usize, height: usize) -> Vec<f32> {
    const BIG: f32 = 1e9;
    let mut d: Vec<f32> = mask.iter().map(|&m| if m != 0 { BIG } else { 0.0 }).collect();
    let (a, b) = (1.0f32, 4.0 / 3.0);
    let zeros = |line: &[u8], at: usize| {
        line.get(at..at + 8).is_some_and(|w| u64::from_ne_bytes(w.try_into().expect("eight bytes")) == 0)
    };
    // Row by row with the finished neighbour row as a slice.
    for row in 0..height {
        let (done, rest) = d.split_at_mut(row * width);
        let up = if row > 0 { Some(&done[(row - 1) * width..]) } else { None };
        let cur = &mut rest[..width];
        let line = &mask[row * width..(row + 1) * width];
        let mut col = 0;
        while col < width {
            if zeros(line, col) {
                col += 8;
                continue;
            }
            if line[col] != 0 {
                let mut v = cur[col];
                v = v.min(if col > 0 { cur[col - 1] + a } else { a });
                match up {
                    Some(up) => {
                        v = v.min(up[col] + a);
                        v = v.min(if col > 0 { up[col - 1] + b } else { b });
                        v = v.min(if col + 1 < width { up[col + 1] + b } else { b });
                    }
                    None => v = v.min(a),
                }
                cur[col] = v;
            }
            col += 1;
        }
    }
    for row in (0..height).rev() {
        let (rest, done) = d.split_at_mut((row + 1) * width);
        let down = if row + 1 < height { Some(&done[..width]) } else { None };
        let cur = &mut rest[row * width..];
        let line = &mask[row * width..(row + 1) * width];
        let mut end = width;
        while end > 0 {
            if end >= 8 && zeros(line, end - 8) {
                end -= 8;
                continue;
            }
            let col = end - 1;
            if line[col] != 0 {
                let mut v = cur[col];
                v = v.min(if col + 1 < width { cur[col + 1] + a } else { a });
                match down {
                    Some(down) => {
                        v = v.min(down[col] + a);
                        v = v.min(if col + 1 < width { down[col + 1] + b } else { b });
                        v = v.min(if col > 0 { down[col - 1] + b } else { b });
                    }
                    None => v = v.min(a),
                }
                cur[col] = v;
            }
            end -= 1;
        }
    }
    d
}

/// Seeds: pixels whose distance is at least `min_distance` and not below any 8-neighbour,
/// strongest first, none closer than `spacing` px to a stronger one.
pub fn seeds(distance: &[f32], width: usize, height: usize, min_distance: f32, spacing: f64) -> Vec<[usize; 2]> {
    let mut cand: Vec<(f32, usize, usize)> = Vec::new();
    for row in 1..height.saturating_sub(1) {
        let line = &distance[row * width..(row + 1) * width];
        let mut col = 1;
        while col < width.saturating_sub(1) {
            // Eight pixels below the minimum at once.
            if line.get(col..col + 8).is_some_and(|w| w.iter().all(|&v| v < min_distance)) {
                col += 8;
                continue;
            }
            let (c, v) = (col, line[col]);
            col += 1;
            if v < min_distance {
                continue;
            }
            let peak = (-1i64..=1).all(|dy| {
                (-1i64..=1).all(|dx| distance[((row as i64 + dy) as usize) * width + (c as i64 + dx) as usize] <= v)
            });
            if peak {
                cand.push((v, c, row));
            }
        }
    }
    cand.sort_by(|a, b| b.0.total_cmp(&a.0).then((a.2, a.1).cmp(&(b.2, b.1))));
    let mut out: Vec<[usize; 2]> = Vec::new();
    for (_, col, row) in cand {
        // A seed `spacing` or more away along a row or column is far without the hypotenuse.
        let far = out.iter().all(|s| {
            let (dx, dy) = (s[0] as f64 - col as f64, s[1] as f64 - row as f64);
            dx.abs() >= spacing || dy.abs() >= spacing || dx.hypot(dy) >= spacing
        });
        if far {
            out.push([col, row]);
        }
    }
    out
}

/// Length of the run of set pixels of `mask` from `seed` along direction (ux, uy), px, at
/// most `limit`.
fn run_length(mask: &[u8], width: usize, height: usize, seed: [usize; 2], u: [f64; 2], limit: f64) -> f64 {
    let mut s = 0.0;
    while s < limit {
        let next = s + 1.0;
        let (c, r) = ((seed[0] as f64 + u[0] * next).round(), (seed[1] as f64 + u[1] * next).round());
        if c < 0.0 || r < 0.0 || c >= width as f64 || r >= height as f64 || mask[r as usize * width + c as usize] == 0 {
            break;
        }
        s = next;
    }
    s
}

/// A first shape for the rod under `seed`: the direction of the longest chord of `mask`
/// through the seed (of `directions` over π), the half-length from the chord's length (at
/// most `max_half_length`), the centre placed so that the rod stays within the chord and
/// as close to the seed as that allows.
pub fn propose(
    mask: &[u8],
    width: usize,
    height: usize,
    seed: [usize; 2],
    radius: f64,
    max_half_length: f64,
    directions: usize,
) -> RodShape {
    let limit = 2.0 * (max_half_length + radius) + 2.0;
    let mut best = (f64::NEG_INFINITY, 0.0, 0.0, 0.0);
    for k in 0..directions {
        let theta = std::f64::consts::PI * k as f64 / directions as f64;
        let u = [theta.cos(), theta.sin()];
        let fwd = run_length(mask, width, height, seed, u, limit) + 0.5;
        let back = run_length(mask, width, height, seed, [-u[0], -u[1]], limit) + 0.5;
        if fwd + back > best.0 {
            best = (fwd + back, theta, fwd, back);
        }
    }
    let (chord, theta, fwd, back) = best;
    let h = (chord / 2.0 - radius).clamp(0.0, max_half_length);
    // The capsule spans [s − h − r, s + h + r] along u from the seed; keep it in [−back, fwd].
    let (lo, hi) = (h + radius - back, fwd - h - radius);
    let s = if lo <= hi { 0f64.clamp(lo, hi) } else { 0.5 * (lo + hi) };
    RodShape { centre: [seed[0] as f64 + s * theta.cos(), seed[1] as f64 + s * theta.sin()], theta, half_length: h }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chord_finds_a_bar_and_its_centre() {
        let (w, h) = (120, 80);
        let mut mask = vec![0u8; w * h];
        // A horizontal bar 60 px long, 20 px thick, centred at (60, 40).
        for row in 30..50 {
            for col in 30..90 {
                mask[row * w + col] = 255;
            }
        }
        let d = chamfer_distance(&mask, w, h);
        assert!((d[40 * w + 60] - 10.0).abs() <= 1.0, "distance at the bar's middle {}", d[40 * w + 60]);
        let s = seeds(&d, w, h, 5.0, 10.0);
        assert!(!s.is_empty());
        let shape = propose(&mask, w, h, [45, 40], 10.0, 20.0, 24);
        assert!(shape.theta.abs() < 1e-9, "direction {}", shape.theta);
        assert!((shape.half_length - 20.0).abs() <= 1.0, "half-length {}", shape.half_length);
        assert!((shape.centre[0] - 59.5).abs() <= 1.0 && (shape.centre[1] - 40.0).abs() < 1e-9, "{:?}", shape.centre);
    }
}
