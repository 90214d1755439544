//! Rods with known motions, rendered: each recovers its centre displacement within 0.1 px per
//! frame and its in-plane rate within 3%, where feature tracking reads rotation as motion.

mod common;

use common::{unit, Bench, Motion, FPS, PX_PER_M};
use rods::{angle_difference, RodFrame};

/// For each frame k ≥ 1 with a link of rod `which` (the link whose start is nearest the true
/// centre), the error of its displacement (px) and its rotation and the true rotation (rad).
fn link_errors(bench: &Bench, rods: &[Motion], frames: &[RodFrame], which: usize) -> Vec<(f64, f64, f64)> {
    let c = bench.centre();
    let mut out = Vec::new();
    for (k, f) in frames.iter().enumerate().skip(1) {
        let (p0, a0) = rods[which].projected(k - 1, c);
        let (p1, a1) = rods[which].projected(k, c);
        let nearest = f.links.iter().min_by(|a, b| {
            let da = (a.from.centre[0] - p0[0]).hypot(a.from.centre[1] - p0[1]);
            let db = (b.from.centre[0] - p0[0]).hypot(b.from.centre[1] - p0[1]);
            da.total_cmp(&db)
        });
        let Some(l) = nearest else { continue };
        if (l.from.centre[0] - p0[0]).hypot(l.from.centre[1] - p0[1]) > 3.0 {
            continue;
        }
        let d = l.displacement();
        let err = (d[0] - (p1[0] - p0[0])).hypot(d[1] - (p1[1] - p0[1]));
        out.push((err, l.rotation(), angle_difference(a0, a1)));
    }
    out
}

fn assert_motion(name: &str, errors: &[(f64, f64, f64)], min_links: usize, check_rate: bool) {
    assert!(errors.len() >= min_links, "{name}: {} links, expected at least {min_links}", errors.len());
    let worst = errors.iter().map(|e| e.0).fold(0.0, f64::max);
    assert!(worst < 0.1, "{name}: worst centre displacement error {worst:.3} px per frame");
    if check_rate {
        let (got, truth): (f64, f64) = errors.iter().fold((0.0, 0.0), |a, e| (a.0 + e.1, a.1 + e.2));
        assert!(
            (got / truth - 1.0).abs() < 0.03,
            "{name}: in-plane rate {:.1} rad/s, true {:.1}",
            got * FPS / errors.len() as f64,
            truth * FPS / errors.len() as f64
        );
    }
}

#[test]
fn translating_rod() {
    let b = Bench::new(320, 240, 3.0);
    let rods = [Motion {
        position: [-2e-3, -1e-3, 0.0],
        velocity: [0.15, 0.08, 0.0],
        axis: unit([0.8, 0.5, 0.2]),
        omega: [0.0; 3],
    }];
    let frames = b.track(&rods, 12, 3.0);
    let e = link_errors(&b, &rods, &frames, 0);
    assert_motion("translating rod", &e, 10, false);
    let moved = 0.15 * PX_PER_M / FPS;
    assert!(moved > 3.0, "the test moves the rod {moved:.2} px per frame");
}

#[test]
fn spinning_rod_at_rest_reads_no_velocity() {
    let b = Bench::new(320, 240, 3.0);
    // 250 rad/s about z: the tips move 2.8 px per frame, the centre not at all.
    let rods = [Motion {
        position: [0.3e-3, 0.2e-3, 0.0],
        velocity: [0.0; 3],
        axis: unit([1.0, 0.2, 0.0]),
        omega: [0.0, 0.0, 250.0],
    }];
    let frames = b.track(&rods, 14, 3.0);
    let e = link_errors(&b, &rods, &frames, 0);
    assert_motion("spinning rod", &e, 12, true);
}

#[test]
fn tumbling_rod() {
    let b = Bench::new(320, 240, 3.0);
    // Spins in the plane and tilts out of it while drifting: the projected length changes.
    let rods = [Motion {
        position: [-1e-3, 0.5e-3, 0.0],
        velocity: [0.05, -0.04, 0.1],
        axis: unit([1.0, 0.3, 0.1]),
        omega: [60.0, -40.0, 200.0],
    }];
    let frames = b.track(&rods, 14, 3.0);
    let e = link_errors(&b, &rods, &frames, 0);
    assert_motion("tumbling rod", &e, 10, true);
}

#[test]
fn crossing_rods() {
    let b = Bench::new(320, 240, 3.0);
    // Two rods in an X that slide across each other in opposite directions and spin.
    let rods = [
        Motion {
            position: [-0.6e-3, 0.0, 0.0],
            velocity: [0.1, 0.0, 0.0],
            axis: unit([1.0, 0.6, 0.0]),
            omega: [0.0, 0.0, 120.0],
        },
        Motion {
            position: [0.6e-3, 0.1e-3, 0.0],
            velocity: [-0.1, 0.02, 0.0],
            axis: unit([1.0, -0.7, 0.0]),
            omega: [0.0, 0.0, -90.0],
        },
    ];
    let frames = b.track(&rods, 14, 3.0);
    for which in 0..2 {
        let e = link_errors(&b, &rods, &frames, which);
        assert_motion(&format!("crossing rod {which}"), &e, 10, true);
    }
}

#[test]
fn rod_entering_the_frame() {
    let b = Bench::new(320, 240, 3.0);
    // Centre 1 px left of the image at frame 0, moving right 4.4 px per frame.
    let x0 = -(b.centre()[0] + 1.0) / PX_PER_M;
    let rods =
        [Motion { position: [x0, 0.0, 0.0], velocity: [0.2, 0.0, 0.0], axis: unit([1.0, 0.1, 0.0]), omega: [0.0; 3] }];
    let frames = b.track(&rods, 16, 3.0);
    let e = link_errors(&b, &rods, &frames, 0);
    assert_motion("entering rod", &e, 8, false);
}

/// Parameters that would leave every rod unmeasured or loop zero times are refused by name.
#[test]
fn parameters_out_of_range_are_refused() {
    let good = rods::RodParams::for_rods(3.0, 1.0, 20.0, 1.0);
    assert!(rods::RodTracker::new(good, 64, 48).is_ok());
    let bad = [
        rods::RodParams { max_residual_noise: f64::NAN, ..good },
        rods::RodParams { max_leverage_px: 0.0, ..good },
        rods::RodParams { sweeps: 0, ..good },
    ];
    for p in bad {
        let e = rods::RodTracker::new(p, 64, 48).unwrap_err().to_string();
        assert!(e.contains("max_residual_noise and max_leverage_px") && e.contains("sweeps"), "{e}");
    }
}
