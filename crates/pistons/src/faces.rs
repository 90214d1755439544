//! The pistons' inner faces in one frame. Per column, the 75th percentile of the grey levels
//! over the rows: in a piston column it is the piston's level (the piston spans at least 75% of
//! the rows), in a container column the back-light's (rods cover less than 75% of any column).
//! A face is where that profile crosses halfway between the piston level (at the image edge)
//! and the back-light (the median of the middle columns), interpolated between pixel centres:
//! for a box-filtered or symmetrically blurred edge, the half level is the edge itself.

use crate::PistonError;

/// The quantile of each column's grey levels that separates pistons from rods.
const QUANTILE: f64 = 0.75;

/// The column profile of one frame and its two levels.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnLevels {
    /// The 75th percentile of each column's grey levels over the rows, 8-bit scale, one per column.
    pub profile: Vec<f64>,
    /// The levels of the left and right pistons (mean profile of the outermost three columns),
    /// grey levels.
    pub piston: [f64; 2],
    /// The back-light (median profile of the middle half of the columns), grey levels.
    pub background: f64,
}

/// The inner faces (left, right) in one frame, as columns (px, pixel centres at integers);
/// `None` where a piston is not in view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Faces {
    /// Left piston's inner face, column in px, found in the left half of the frame.
    pub left: Option<f64>,
    /// Right piston's inner face, column in px, found in the right half of the frame.
    pub right: Option<f64>,
}

fn column_levels(img: &[u8], width: usize, height: usize) -> ColumnLevels {
    let mut hist = vec![0u32; width * 256];
    for row in img.chunks_exact(width) {
        for (c, &v) in row.iter().enumerate() {
            hist[c * 256 + v as usize] += 1;
        }
    }
    let rank = (QUANTILE * height as f64).ceil().max(1.0) as u32;
    let profile: Vec<f64> = hist
        .chunks_exact(256)
        .map(|h| {
            let mut seen = 0;
            h.iter()
                .position(|&n| {
                    seen += n;
                    seen >= rank
                })
                .unwrap_or(255) as f64
        })
        .collect();
    let edge = 3.min(width);
    let piston =
        [profile[..edge].iter().sum::<f64>() / edge as f64, profile[width - edge..].iter().sum::<f64>() / edge as f64];
    let mut middle = profile[width / 4..(3 * width / 4).max(width / 4 + 1)].to_vec();
    middle.sort_by(|a, b| a.total_cmp(b));
    ColumnLevels { piston, background: middle[middle.len() / 2], profile }
}

/// The first crossing of `level` by `p` walking in the order of `cols`, interpolated.
fn crossing(p: &[f64], level: f64, cols: impl Iterator<Item = usize>) -> Option<f64> {
    let mut prev: Option<usize> = None;
    for c in cols {
        if p[c] >= level {
            let a = prev?;
            let t = (level - p[a]) / (p[c] - p[a]);
            return Some(a as f64 + t * (c as f64 - a as f64));
        }
        prev = Some(c);
    }
    None
}

/// The faces in a `width` x `height` 8-bit frame (row-major). A side whose outermost columns
/// are not clearly darker than the back-light (by a fifth of it) has no piston in view.
pub fn faces(img: &[u8], width: usize, height: usize) -> Result<(Faces, ColumnLevels), PistonError> {
    if width < 8 || height == 0 || img.len() != width * height {
        return Err(PistonError::BadInput(format!("a {width} x {height} frame cannot hold {} pixels", img.len())));
    }
    let levels = column_levels(img, width, height);
    let bg = levels.background;
    let face = |side: usize| -> Option<f64> {
        let p = levels.piston[side];
        if bg - p < 0.2 * bg {
            return None;
        }
        let mid = 0.5 * (p + bg);
        if side == 0 {
            crossing(&levels.profile, mid, 0..width / 2)
        } else {
            crossing(&levels.profile, mid, (width / 2..width).rev())
        }
    };
    Ok((Faces { left: face(0), right: face(1) }, levels))
}

/// The rows on which shadow darker than `threshold` (the camera command passes halfway between
/// the pistons' level and the back-light) falls between the columns `cols` in any of the given
/// frames of `width` columns: the union of the rods' shadows over a recording spans the
/// container's rows. Returns the first and last such row; frames of another size than the
/// first are skipped, and columns outside the frame give `None`.
pub fn shadow_rows<'a>(
    frames: impl Iterator<Item = &'a [u8]>,
    width: usize,
    cols: [usize; 2],
    threshold: f64,
) -> Option<[usize; 2]> {
    let mut hit: Vec<u32> = Vec::new();
    if width == 0 || cols[0] > cols[1] || cols[1] > width {
        return None;
    }
    for img in frames {
        if hit.is_empty() {
            hit = vec![0; img.len() / width];
        }
        // a frame of another size than the first is not counted
        if img.len() != hit.len() * width {
            continue;
        }
        for (r, row) in img.chunks_exact(width).enumerate() {
            hit[r] += row[cols[0]..cols[1]].iter().filter(|&&v| (v as f64) < threshold).count() as u32;
        }
    }
    // At least three dark pixels, so that noise does not widen the extent.
    let first = hit.iter().position(|&n| n >= 3)?;
    let last = hit.iter().rposition(|&n| n >= 3)?;
    Some([first, last])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A frame with pistons (level 90) left of `left` and right of `right`, box-filtered.
    fn frame(w: usize, h: usize, left: f64, right: f64) -> Vec<u8> {
        let mut img = vec![0u8; w * h];
        for r in 0..h {
            for c in 0..w {
                let x = c as f64;
                let cover_l = (left - (x - 0.5)).clamp(0.0, 1.0);
                let cover_r = ((x + 0.5) - right).clamp(0.0, 1.0);
                let cover = cover_l + cover_r;
                // A rod-like dark blob in the middle of some rows.
                let dark = r % 5 == 0 && (w / 3..w / 2).contains(&c);
                let base = if dark { 30.0 } else { 220.0 };
                img[r * w + c] = (base * (1.0 - cover) + 90.0 * cover).round() as u8;
            }
        }
        img
    }

    #[test]
    fn faces_are_found_to_a_tenth_of_a_pixel() {
        for &(l, r) in &[(100.3, 900.7), (57.5, 980.25), (12.9, 1001.1)] {
            let img = frame(1024, 60, l, r);
            let (f, levels) = faces(&img, 1024, 60).unwrap();
            assert!((levels.background - 220.0).abs() < 1.0);
            assert!((f.left.unwrap() - l).abs() < 0.1, "left {:?} vs {l}", f.left);
            assert!((f.right.unwrap() - r).abs() < 0.1, "right {:?} vs {r}", f.right);
        }
    }

    #[test]
    fn shadow_rows_skip_frames_of_another_size_and_refuse_columns_outside() {
        let mut a = vec![200u8; 8 * 6];
        a[3 * 8 + 4] = 10;
        a[3 * 8 + 5] = 10;
        a[3 * 8 + 6] = 10;
        let taller = vec![10u8; 8 * 9];
        let rows = shadow_rows([a.as_slice(), taller.as_slice()].into_iter(), 8, [2, 8], 100.0);
        assert_eq!(rows, Some([3, 3]), "the taller frame is skipped");
        assert_eq!(shadow_rows(std::iter::once(a.as_slice()), 8, [2, 9], 100.0), None);
        assert_eq!(shadow_rows(std::iter::once(a.as_slice()), 0, [0, 0], 100.0), None);
    }

    #[test]
    fn a_side_without_piston_has_no_face() {
        let img = frame(256, 40, -5.0, 200.0);
        let (f, _) = faces(&img, 256, 40).unwrap();
        assert_eq!(f.left, None);
        assert!((f.right.unwrap() - 200.0).abs() < 0.1);
    }
}
