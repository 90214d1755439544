//! Pistons and walls: which columns and rows they darken.

mod common;

use common::*;
use config::Camera;
use render::View;

fn piston_frame(view: View, t: f64) -> (Vec<f64>, [f64; 2]) {
    let g = geometry();
    let faces = g.pistons(t).0;
    let snap = config::Snapshot { time: t, piston_x: faces, ..rods(&[]) };
    let frame = renderer(&clean_camera(), view).render_u16(&snap, 0);
    // Fraction of piston darkness per column, read on a middle and an edge row.
    let (bg, piston) = (220.0 * 257.0, 90.0 * 257.0);
    let cols = (0..1024)
        .map(|c| {
            let a = (bg - frame.get(c, 450) as f64) / (bg - piston);
            let b = (bg - frame.get(c, 3) as f64) / (bg - piston);
            assert!((a - b).abs() < 1e-4, "column {c} differs between rows");
            a
        })
        .collect();
    (cols, faces)
}

#[test]
fn pistons_cover_the_columns_outside_their_faces() {
    // (t as a fraction of the 1/15 s period, last fully covered column on the left, coverage
    // of the next one, first fully covered column on the right, coverage of the one before).
    // Mirror mode, L = 40, A = 4 mm, 20 px/mm, x = 0 at col 511.5.
    let t_of = |phase: f64| phase / 15.0;
    let cases = [
        (0.0, 31, 0.0, 992, 0.0),             // faces ∓24 mm: cols 31.5 and 991.5
        (0.25, 111, 0.0, 912, 0.0),           // ∓20 mm: 111.5, 911.5
        (0.5, 191, 0.0, 832, 0.0),            // ∓16 mm: 191.5, 831.5
        (0.125, 54, 0.431458, 969, 0.431458), // ∓(20 + 4 cos 45°) mm: 54.931, 968.069
        (0.75, 111, 0.0, 912, 0.0),           // frame 45: L = 40 mm, moving outward
    ];
    for view in View::ALL {
        for (phase, left_full, left_next, right_full, right_prev) in cases {
            let (cols, faces) = piston_frame(view, t_of(phase));
            for (c, v) in cols.iter().enumerate().take(left_full + 1) {
                assert!((v - 1.0).abs() < 1e-4, "{view} phase {phase}: col {c} = {v}");
            }
            assert!((cols[left_full + 1] - left_next).abs() < 1e-4, "{view} phase {phase}: faces {faces:?}");
            for (c, v) in cols.iter().enumerate().take(right_full - 1).skip(left_full + 2) {
                assert!(v.abs() < 1e-4, "{view} phase {phase}: open col {c} = {v}");
            }
            assert!((cols[right_full - 1] - right_prev).abs() < 1e-4, "{view} phase {phase}");
            for (c, v) in cols.iter().enumerate().skip(right_full) {
                assert!((v - 1.0).abs() < 1e-4, "{view} phase {phase}: col {c} = {v}");
            }
        }
    }
}

#[test]
fn container_edges_are_drawn_on_the_wall_rows() {
    let camera = Camera { container_edges: true, ..clean_camera() };
    // Walls at y (bottom) or z (front) = ±15 mm: rows 449.5 ∓ 300, drawn 2 px wide.
    for view in View::ALL {
        let frame = renderer(&camera, view).render(&rods(&[]), 0);
        for row in [149, 150, 749, 750] {
            assert_eq!(frame.get(500, row), 90, "{view} row {row}");
        }
        for row in [147, 148, 151, 152, 449, 748, 751] {
            assert_eq!(frame.get(500, row), 220, "{view} row {row}");
        }
    }
    let plain = renderer(&clean_camera(), View::Bottom).render(&rods(&[]), 0);
    assert!(plain.data.iter().all(|&v| v == 220));
}
