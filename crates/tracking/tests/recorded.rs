//! The tracker's output does not change when its code is made faster: track_sparse and lk
//! (with its error measure) on the fixture pairs with windows of 30, 21 and 13 px hash, bit
//! for bit, to the value recorded from the code before the speed work (commit c7ed8c9).

mod common;

use common::load_png;
use tracking::{lk, track_sparse, GrayImage, LkParams, SparseParams};

/// FNV-1a over the little-endian bits of the values.
fn fnv(values: impl IntoIterator<Item = f32>) -> u64 {
    values
        .into_iter()
        .flat_map(|v| v.to_bits().to_le_bytes())
        .fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

#[test]
fn tracks_hash_to_the_recorded_value() {
    let mut values = Vec::new();
    for pair in ["rods", "piv1", "piv4"] {
        let (a, w, h) = load_png(&format!("{pair}_a.png"));
        let (b, _, _) = load_png(&format!("{pair}_b.png"));
        let (a, b) = (GrayImage::new(&a, w, h).unwrap(), GrayImage::new(&b, w, h).unwrap());
        for window_px in [30, 21, 13] {
            let p = SparseParams { lk: LkParams { window_px, ..LkParams::default() }, ..SparseParams::default() };
            let t = track_sparse(a, b, None, &p).unwrap();
            assert!(!t.p0.is_empty(), "{pair}, window {window_px}");
            values.extend(t.p0.iter().chain(&t.p1).flatten());
            values.extend(&t.backtrack_error);
            let r = lk(a, b, &t.p0, &p.lk).unwrap();
            values.extend(r.points.iter().flatten());
            values.extend(&r.error);
        }
    }
    assert_eq!(fnv(values), 0x1666_8889_45ab_3e95);
}
