//! good_features against cv2.goodFeaturesToTrack (fixtures from make_fixtures.py).

mod common;

use common::{load_png, read_rows};
use std::collections::HashSet;
use tracking::{good_features, CornerParams, GrayImage};

/// Fraction of the union of both corner sets that both hold (exact pixel positions).
fn agreement(ours: &[[f32; 2]], theirs: &[Vec<f64>]) -> f64 {
    let a: HashSet<(i64, i64)> = ours.iter().map(|p| (p[0] as i64, p[1] as i64)).collect();
    let b: HashSet<(i64, i64)> = theirs.iter().map(|p| (p[0] as i64, p[1] as i64)).collect();
    a.intersection(&b).count() as f64 / a.union(&b).count() as f64
}

fn check(png: &str, expected: &str, mask: Option<&str>) {
    let (data, w, h) = load_png(png);
    let img = GrayImage::new(&data, w, h).unwrap();
    let mask_data = mask.map(|m| load_png(m).0);
    let mask = mask_data.as_ref().map(|m| GrayImage::new(m, w, h).unwrap());
    let ours = good_features(img, &CornerParams::default(), mask).unwrap();
    let theirs = read_rows(expected);
    let agree = agreement(&ours, &theirs);
    println!("{png}: {} corners ours, {} cv2, agreement {:.4}", ours.len(), theirs.len(), agree);
    assert!(agree >= 0.99, "{png}: agreement {agree}");
    // The strongest corners come first in both.
    let k = 20.min(theirs.len());
    let same_order = (0..k).filter(|&i| ours[i][0] as f64 == theirs[i][0] && ours[i][1] as f64 == theirs[i][1]).count();
    assert!(same_order >= k * 9 / 10, "{png}: only {same_order} of the first {k} in the same order");
}

#[test]
fn rods_corners_match_opencv() {
    check("rods_a.png", "rods_corners.txt", None);
}

#[test]
fn rods_corners_with_mask_match_opencv() {
    check("rods_a.png", "rods_corners_mask.txt", Some("mask.png"));
}

#[test]
fn piv_corners_match_opencv() {
    check("piv1_a.png", "piv1_corners.txt", None);
    check("piv4_a.png", "piv4_corners.txt", None);
}
