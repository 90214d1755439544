//! PNG export round-trips.

mod common;

use common::*;
use config::Camera;
use render::View;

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
