//! Shadow darkness of a back-lit frame: 0 on the back-light, 1 inside an opaque shadow.
//!
//! The back-light B(p) is estimated locally, so that uneven illumination (the fall-off of a
//! real lamp, or a front-lit background) does not read as shadow: the image is cut into
//! square cells, each cell's bright level is the 90th percentile of its pixels, cells
//! without enough back-light (a bright level below the shadow level plus 60% of the contrast
//! to the frame's 95th percentile) take the mean of their valid neighbours, grown outwards
//! until every cell has a value, and B is the bilinear interpolation of the cell centres.
//! The shadow level S is the median of the darkest cluster of grey levels: the pixels below
//! halfway from the darkest 0.1% to the frame's Otsu threshold (the cores of the shadows,
//! not their blurred edges nor a grey piston band). Darkness is (B − I)/(B − S).

/// Side of the background cells, px.
const CELL_PX: usize = 32;

/// Per-pixel darkness of one frame and the levels it was computed from.
#[derive(Debug, Clone)]
pub struct Darkness {
    /// Frame width, px.
    pub width: usize,
    /// Frame height, px.
    pub height: usize,
    /// Row-major darkness, clamped to [−1, 2].
    pub value: Vec<f32>,
    /// The frame's shadow level S (median of the shadows' cores), grey levels (8-bit scale).
    pub shadow_level: f32,
    /// The median of the cells' back-light levels (B at the cell centres), grey levels.
    pub background_level: f32,
    /// Noise of the darkness on the back-light: 1.4826 × the median absolute darkness of
    /// the pixels below 0.25 (a robust standard deviation).
    pub noise: f32,
}

fn percentile(hist: &[u32; 256], n: u32, q: f64) -> f32 {
    let target = ((n as f64) * q).ceil().max(1.0) as u32;
    let mut seen = 0;
    for (v, &c) in hist.iter().enumerate() {
        seen += c;
        if seen >= target {
            return v as f32;
        }
    }
    255.0
}

/// The darkness of `image` (`width` x `height`, row-major); only pixels where `mask` is
/// non-zero (all when `None`) take part in the level estimates.
pub fn darkness(image: &[u8], width: usize, height: usize, mask: Option<&[u8]>) -> Darkness {
    let inside = |i: usize| mask.is_none_or(|m| m[i] != 0);
    let mut hist = [0u32; 256];
    for (i, &v) in image.iter().enumerate() {
        if inside(i) {
            hist[v as usize] += 1;
        }
    }
    let n: u32 = hist.iter().sum();
    let bright = percentile(&hist, n, 0.95);
    let t = density::otsu_level(&hist.map(u64::from));
    // The darkest shadow cluster: pixels below halfway from the darkest 0.1% to the Otsu
    // threshold (so a grey piston band or a dim background does not set the level).
    let darkest = percentile(&hist, n, 0.001);
    let cut = (darkest + 0.5 * (t as f32 - darkest)).max(darkest) as usize;
    let below: u32 = hist[..=cut].iter().sum();
    let shadow = if below > 0 {
        let mut h = [0u32; 256];
        h[..=cut].copy_from_slice(&hist[..=cut]);
        percentile(&h, below, 0.5)
    } else {
        0.0
    };
    let valid_level = shadow + 0.6 * (bright - shadow);

    let (gw, gh) = (width.div_ceil(CELL_PX), height.div_ceil(CELL_PX));
    let mut cells: Vec<Option<f32>> = vec![None; gw * gh];
    for gy in 0..gh {
        for gx in 0..gw {
            let mut h = [0u32; 256];
            for row in gy * CELL_PX..((gy + 1) * CELL_PX).min(height) {
                for col in gx * CELL_PX..((gx + 1) * CELL_PX).min(width) {
                    let i = row * width + col;
                    if inside(i) {
                        h[image[i] as usize] += 1;
                    }
                }
            }
            let c: u32 = h.iter().sum();
            if c >= 32 {
                let p = percentile(&h, c, 0.9);
                if p >= valid_level {
                    cells[gy * gw + gx] = Some(p);
                }
            }
        }
    }
    fill_from_neighbours(&mut cells, gw, gh, bright);
    let cell: Vec<f32> = cells.iter().map(|c| c.unwrap_or(bright)).collect();
    let mut levels = cell.clone();
    levels.sort_by(f32::total_cmp);
    let background_level = levels[levels.len() / 2];

    let mut value = vec![0f32; width * height];
    // Cell centres (the last cell may be partial) and, per pixel, the two cells around it.
    let centres = |len: usize, n: usize| -> Vec<f64> {
        (0..n).map(|g| 0.5 * ((g * CELL_PX) as f64 + (((g + 1) * CELL_PX).min(len) - 1) as f64)).collect()
    };
    let weights = |len: usize, n: usize| -> Vec<(usize, usize, f32)> {
        let c = centres(len, n);
        (0..len)
            .map(|x| {
                let x = x as f64;
                let g1 = c.partition_point(|&v| v <= x).min(n - 1);
                let g0 = g1.saturating_sub(1);
                let f = if g1 == g0 { 0.0 } else { ((x - c[g0]) / (c[g1] - c[g0])).clamp(0.0, 1.0) };
                (g0, g1, f as f32)
            })
            .collect()
    };
    let (wx, wy) = (weights(width, gw), weights(height, gh));
    // Interpolated along the rows of cell centres first: one pair of lines per pair of cells.
    let along = |g: usize| -> Vec<f32> {
        wx.iter().map(|&(x0, x1, fx)| cell[g * gw + x0] * (1.0 - fx) + cell[g * gw + x1] * fx).collect()
    };
    let (mut pair, mut top, mut bottom) = ((usize::MAX, usize::MAX), Vec::new(), Vec::new());
    for (row, &(y0, y1, fy)) in wy.iter().enumerate() {
        if pair != (y0, y1) {
            (pair, top, bottom) = ((y0, y1), along(y0), along(y1));
        }
        let line = &image[row * width..(row + 1) * width];
        for (((v, &px), &top), &bottom) in
            value[row * width..(row + 1) * width].iter_mut().zip(line).zip(&top).zip(&bottom)
        {
            let b = top * (1.0 - fy) + bottom * fy;
            let contrast = (b - shadow).max(1.0);
            *v = ((b - px as f32) / contrast).clamp(-1.0, 2.0);
        }
    }
    let mut quiet: Vec<f32> =
        value.iter().enumerate().filter(|&(i, v)| inside(i) && v.abs() < 0.25).map(|(_, v)| v.abs()).collect();
    let noise = if quiet.is_empty() {
        0.0
    } else {
        let mid = quiet.len() / 2;
        1.4826 * *quiet.select_nth_unstable_by(mid, f32::total_cmp).1
    };
    Darkness { width, height, value, shadow_level: shadow, background_level, noise }
}

/// Gives every empty cell the mean of its filled 8-neighbours, ring by ring; `fallback` when
/// no cell is filled.
fn fill_from_neighbours(cells: &mut [Option<f32>], gw: usize, gh: usize, fallback: f32) {
    if cells.iter().all(|c| c.is_none()) {
        cells.iter_mut().for_each(|c| *c = Some(fallback));
        return;
    }
    while cells.iter().any(|c| c.is_none()) {
        let snapshot = cells.to_vec();
        for gy in 0..gh {
            for gx in 0..gw {
                if snapshot[gy * gw + gx].is_some() {
                    continue;
                }
                let (mut s, mut k) = (0.0, 0);
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        let (x, y) = (gx as i64 + dx, gy as i64 + dy);
                        if x >= 0 && y >= 0 && (x as usize) < gw && (y as usize) < gh {
                            if let Some(v) = snapshot[y as usize * gw + x as usize] {
                                s += v;
                                k += 1;
                            }
                        }
                    }
                }
                if k > 0 {
                    cells[gy * gw + gx] = Some(s / k as f32);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uneven_backlight_reads_as_no_shadow_and_a_dark_bar_as_one() {
        let (w, h) = (200, 160);
        // A back-light falling from 230 on the left to 150 on the right, a bar of grey 40.
        let mut img = vec![0u8; w * h];
        for row in 0..h {
            for col in 0..w {
                let b = 230.0 - 80.0 * col as f64 / w as f64;
                let bar = (70..90).contains(&row) && (20..180).contains(&col);
                img[row * w + col] = if bar { 40 } else { b.round() as u8 };
            }
        }
        let d = darkness(&img, w, h, None);
        assert_eq!(d.shadow_level, 40.0);
        for &(col, row) in &[(10usize, 10usize), (190, 150), (100, 40), (190, 10)] {
            assert!(
                d.value[row * w + col].abs() < 0.05,
                "background at ({col}, {row}) reads {}",
                d.value[row * w + col]
            );
        }
        for &(col, row) in &[(25usize, 75usize), (175, 85), (100, 80)] {
            assert!(
                (d.value[row * w + col] - 1.0).abs() < 0.05,
                "bar at ({col}, {row}) reads {}",
                d.value[row * w + col]
            );
        }
    }
}
