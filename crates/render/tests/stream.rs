//! Streams render in order, identically to single frames; PNG export round-trips.

mod common;

use common::*;
use config::Camera;
use render::View;

#[test]
fn a_stream_yields_every_frame_in_order_as_rendered_alone() {
    let camera = Camera::default();
    let r = renderer(&camera, View::Front);
    let snaps: Vec<(u64, config::Snapshot)> =
        (0..7u64).map(|k| (100 + k, rods(&[([k as f64 * 1e-3, 0.0, -2e-3], [1.0, 0.0, k as f64 * 0.1])]))).collect();
    let expected: Vec<_> = snaps.iter().map(|(k, s)| (*k, r.render(s, *k))).collect();
    let got: Vec<_> = render::stream(&r, snaps.clone()).with_batch(3).collect();
    assert_eq!(got, expected);
    let wide: Vec<_> = render::stream(r.clone(), snaps.clone()).collect();
    assert_eq!(wide, expected);
    let deep: Vec<_> = render::stream_u16(&r, snaps.clone()).with_batch(2).collect();
    assert_eq!(deep.len(), 7);
    assert_eq!(deep[4].1, r.render_u16(&snaps[4].1, 104));
}

#[test]
fn png_export_round_trips_8_and_16_bit() {
    let dir = tempfile::tempdir().unwrap();
    let r = renderer(&Camera::default(), View::Bottom);
    let snap = rods(&[([0.0; 3], [1.0, 1.0, 0.0])]);
    let f8 = r.render(&snap, 0);
    let p8 = dir.path().join("f8.png");
    f8.save_png(&p8).unwrap();
    let back = image::open(&p8).unwrap().into_luma8();
    assert_eq!((back.width(), back.height()), (1024, 900));
    assert_eq!(back.as_raw(), &f8.data);
    let f16 = r.render_u16(&snap, 0);
    let p16 = dir.path().join("f16.png");
    f16.save_png(&p16).unwrap();
    let back = image::open(&p16).unwrap().into_luma16();
    assert_eq!(back.as_raw(), &f16.data);
    let err = f8.save_png(dir.path().join("missing/dir/f.png")).unwrap_err();
    assert!(err.to_string().contains("missing/dir/f.png"), "{err}");
}

#[test]
fn views_parse_and_print_by_name() {
    for v in View::ALL {
        assert_eq!(v.name().parse::<View>().unwrap(), v);
        assert_eq!(v.to_string(), v.name());
    }
    assert_eq!(" Front ".parse::<View>().unwrap(), View::Front);
    let e = "side".parse::<View>().unwrap_err();
    assert_eq!(e.to_string(), "unknown view `side`: expected \"bottom\" or \"front\"");
}
