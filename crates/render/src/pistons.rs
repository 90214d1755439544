//! The pistons and the fixed walls as seen by the cameras (the dark grey bands of the
//! paper's Figs. 4 and 8): exact box-filter coverage of half-planes and thin bands.
//!
//! The pistons move along x, the image columns in both views: the left piston covers every
//! column left of its inner face, the right piston every column right of its face, over the
//! whole image height. Pixel col c spans [c − 0.5, c + 0.5], so its coverage is the covered
//! fraction of that interval.

/// Fraction of the pixel interval [i − 0.5, i + 0.5] that lies inside [lo, hi].
pub fn interval_coverage(i: usize, lo: f64, hi: f64) -> f64 {
    let p = i as f64;
    ((p + 0.5).min(hi) - (p - 0.5).max(lo)).max(0.0)
}

/// Adds `weight` × the pistons' coverage of each column to `columns` (one entry per image
/// column). `faces` are the inner faces (left, right) in m, `center_col` the column of x = 0,
/// `px_per_m` the scale.
pub fn add_piston_columns(columns: &mut [f32], center_col: f64, px_per_m: f64, faces: [f64; 2], weight: f32) {
    let left = center_col + faces[0] * px_per_m;
    let right = center_col + faces[1] * px_per_m;
    for (c, dst) in columns.iter_mut().enumerate() {
        let cover = interval_coverage(c, f64::NEG_INFINITY, left) + interval_coverage(c, right, f64::INFINITY);
        *dst += weight * cover.min(1.0) as f32;
    }
}

/// Coverage of each image row by the fixed walls' outline: two lines `line_px` wide centred
/// on rows `center_row` ∓ `half_extent_m`·`px_per_m` (the walls y = ±w/2 in the bottom view,
/// z = ±h/2 in the front view).
pub fn wall_rows(rows: usize, center_row: f64, px_per_m: f64, half_extent_m: f64, line_px: f64) -> Vec<f32> {
    let half = 0.5 * line_px;
    let walls = [center_row - half_extent_m * px_per_m, center_row + half_extent_m * px_per_m];
    (0..rows)
        .map(|r| {
            let cover: f64 = walls.iter().map(|&w| interval_coverage(r, w - half, w + half)).sum();
            cover.min(1.0) as f32
        })
        .collect()
}
