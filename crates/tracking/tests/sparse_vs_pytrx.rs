//! track_sparse against PyTrx calcSparseVelocity's recipe on cv2, and the equalisation
//! lookup tables against cv2.equalizeHist and PyTrx's PIL table (fixtures from
//! make_fixtures.py).

mod common;

use common::{load_png, quantile, read_rows};
use std::collections::HashMap;
use tracking::{
    equalization_lut, track_sparse, track_sparse_pairs, Equalization, FramePair, GrayImage, SparseParams,
    SparseSequence,
};

fn check(pair: &str, expected: &str, mask: Option<&str>, equalization: Option<Equalization>) {
    let (a, w, h) = load_png(&format!("{pair}_a.png"));
    let (b, _, _) = load_png(&format!("{pair}_b.png"));
    let mask_data = mask.map(|m| load_png(m).0);
    let mask = mask_data.as_ref().map(|m| GrayImage::new(m, w, h).unwrap());
    let params = SparseParams { equalization, ..SparseParams::default() };
    let ours =
        track_sparse(GrayImage::new(&a, w, h).unwrap(), GrayImage::new(&b, w, h).unwrap(), mask, &params).unwrap();
    let rows = read_rows(expected);
    let theirs: HashMap<(i64, i64), &Vec<f64>> = rows.iter().map(|r| ((r[0] as i64, r[1] as i64), r)).collect();
    let mut both = 0;
    let mut d = Vec::new();
    let mut e = Vec::new();
    for i in 0..ours.p0.len() {
        if let Some(r) = theirs.get(&(ours.p0[i][0] as i64, ours.p0[i][1] as i64)) {
            both += 1;
            d.push(((ours.p1[i][0] - r[2] as f32) as f64).hypot((ours.p1[i][1] - r[3] as f32) as f64));
            e.push((ours.backtrack_error[i] as f64 - r[4]).abs());
        }
    }
    let agree = both as f64 / (ours.p0.len() + rows.len() - both) as f64;
    println!(
        "{expected}: {} kept ours, {} PyTrx/cv2, kept-set agreement {agree:.4}, p1 difference median {:.2e} p99 {:.2e} px, backtrack error difference p99 {:.2e}",
        ours.p0.len(), rows.len(), quantile(&d, 0.5), quantile(&d, 0.99), quantile(&e, 0.99)
    );
    assert!(agree >= 0.99, "{expected}: agreement {agree}");
    assert!(quantile(&d, 0.5) <= 0.01 && quantile(&d, 0.99) <= 0.1);
    assert!(ours.backtrack_error.iter().all(|&v| v < params.backtrack_px));
}

#[test]
fn rods_sparse_matches_pytrx() {
    check("rods", "rods_sparse.txt", Some("mask.png"), None);
}

#[test]
fn rods_sparse_with_pil_equalisation_matches_pytrx() {
    check("rods", "rods_sparse_pil.txt", Some("mask.png"), Some(Equalization::Pil));
}

#[test]
fn piv_sparse_matches_pytrx() {
    check("piv1", "piv1_sparse.txt", None, None);
}

#[test]
fn pairs_in_parallel_equal_one_by_one() {
    let (a, w, h) = load_png("piv1_a.png");
    let (b, _, _) = load_png("piv1_b.png");
    let (a, b) = (GrayImage::new(&a, w, h).unwrap(), GrayImage::new(&b, w, h).unwrap());
    let params = SparseParams::default();
    let pairs = [FramePair { img0: a, img1: b, mask: None }, FramePair { img0: b, img1: a, mask: None }];
    let many = track_sparse_pairs(&pairs, &params);
    assert_eq!(many[0].as_ref().unwrap(), &track_sparse(a, b, None, &params).unwrap());
    assert_eq!(many[1].as_ref().unwrap(), &track_sparse(b, a, None, &params).unwrap());
}

#[test]
fn equalisation_luts_match_cv2_and_pil() {
    let (a, w, h) = load_png("rods_a.png");
    let img = GrayImage::new(&a, w, h).unwrap();
    let (cv, pil) = (equalization_lut(img, Equalization::OpenCv), equalization_lut(img, Equalization::Pil));
    for r in read_rows("rods_equalize.txt") {
        let v = r[0] as usize;
        assert_eq!(cv[v] as f64, r[1], "cv2 lut at {v}");
        assert_eq!(pil[v] as f64, r[2], "PIL lut at {v}");
    }
}

#[test]
fn a_sequence_tracks_each_pair_as_track_sparse_does() {
    let (a, w, h) = load_png("rods_a.png");
    let (b, _, _) = load_png("rods_b.png");
    let (m, _, _) = load_png("mask.png");
    let (a, b, m) =
        (GrayImage::new(&a, w, h).unwrap(), GrayImage::new(&b, w, h).unwrap(), GrayImage::new(&m, w, h).unwrap());
    for params in
        [SparseParams::default(), SparseParams { equalization: Some(Equalization::Pil), ..SparseParams::default() }]
    {
        let mut seq = SparseSequence::new(&params).unwrap();
        let frames = [(a, Some(m)), (b, None), (a, Some(m)), (a, None)];
        let mut got = Vec::new();
        for (img, mask) in frames {
            got.push(seq.push(img, mask).unwrap());
        }
        assert_eq!(got[0], None);
        for (k, tracks) in got[1..].iter().enumerate() {
            let ((i0, m0), (i1, _)) = (frames[k], frames[k + 1]);
            let expected = track_sparse(i0, i1, m0, &params).unwrap();
            assert!(!expected.p0.is_empty());
            assert_eq!(tracks.as_ref(), Some(&expected), "pair {k}");
        }
    }
    let mut seq = SparseSequence::new(&SparseParams::default()).unwrap();
    seq.push(a, None).unwrap();
    let small = vec![0u8; 64 * 64];
    assert!(seq.push(GrayImage::new(&small, 64, 64).unwrap(), None).is_err());
}
