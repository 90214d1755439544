//! Gases of overlapping rods with random translations and rotations, rendered: the rods
//! the tracker links must be measured right (their mean squared displacement and in-plane
//! rotation against their own truth) and must be a fair sample of the ensemble (no bias
//! from rotation, none towards slow or isolated rods).

#![allow(clippy::needless_range_loop, clippy::type_complexity)]

mod common;

use common::{random_gas, Bench, Motion};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rods::{angle_difference, END_ON_FRACTION};

/// Sums of squared true and measured displacements (x, y) and rotations, with counts.
#[derive(Default)]
struct Sums {
    all: [f64; 3],
    all_rot: [f64; 2],
    linked_true: [f64; 3],
    linked: [f64; 2],
    linked_rot: [f64; 3],
}

fn scene(seed: u64, sums: &mut Sums) {
    let (w, h, frames) = (480, 360, 6);
    let b = Bench::new(w, h, 3.0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let rods = random_gas(&mut rng, 80, 0.15, 150.0);
    let tracked = b.track(&rods, frames, 3.0);
    let c = b.centre();
    let in_plane = |m: &Motion, k: usize| {
        let a = m.at(k).1;
        a[0].hypot(a[1]) >= END_ON_FRACTION
    };
    for k in 1..frames {
        let truth: Vec<_> = rods.iter().map(|m| (m.projected(k - 1, c), m.projected(k, c))).collect();
        for (m, ((p0, a0), (p1, a1))) in rods.iter().zip(&truth) {
            if (0.0..w as f64).contains(&p0[0]) && (0.0..h as f64).contains(&p0[1]) {
                sums.all[0] += (p1[0] - p0[0]).powi(2);
                sums.all[1] += (p1[1] - p0[1]).powi(2);
                sums.all[2] += 1.0;
                if in_plane(m, k - 1) && in_plane(m, k) {
                    sums.all_rot[0] += angle_difference(*a0, *a1).powi(2);
                    sums.all_rot[1] += 1.0;
                }
            }
        }
        for l in &tracked[k].links {
            let dist = |t: &(([f64; 2], f64), ([f64; 2], f64))| {
                (t.0 .0[0] - l.from.centre[0]).hypot(t.0 .0[1] - l.from.centre[1])
            };
            let i = (0..rods.len()).min_by(|&a, &b| dist(&truth[a]).total_cmp(&dist(&truth[b]))).unwrap();
            let ((p0, a0), (p1, a1)) = truth[i];
            let d = l.displacement();
            sums.linked_true[0] += (p1[0] - p0[0]).powi(2);
            sums.linked_true[1] += (p1[1] - p0[1]).powi(2);
            sums.linked_true[2] += 1.0;
            sums.linked[0] += d[0] * d[0];
            sums.linked[1] += d[1] * d[1];
            if !l.end_on {
                sums.linked_rot[0] += l.rotation().powi(2);
                sums.linked_rot[1] += angle_difference(a0, a1).powi(2);
                sums.linked_rot[2] += 1.0;
            }
        }
    }
}

#[test]
fn linked_rods_are_measured_right_and_are_a_fair_sample() {
    let mut s = Sums::default();
    for seed in 0..16 {
        scene(seed, &mut s);
    }
    let n = s.linked_true[2];
    let share = n / s.all[2];
    let measured = [s.linked[0] / s.linked_true[0], s.linked[1] / s.linked_true[1], s.linked_rot[0] / s.linked_rot[1]];
    let selection = [
        s.linked_true[0] / n / (s.all[0] / s.all[2]),
        s.linked_true[1] / n / (s.all[1] / s.all[2]),
        s.linked_rot[1] / s.linked_rot[2] / (s.all_rot[0] / s.all_rot[1]),
    ];
    eprintln!("links per rod and frame {share:.2}; measured / true over the links: {measured:.3?}; linked / all, true: {selection:.3?}");
    assert!(share > 0.15, "only {share:.2} of the rods were linked");
    for (what, m, sel) in [
        ("<dx²>", measured[0], selection[0]),
        ("<dy²>", measured[1], selection[1]),
        ("<dθ²>", measured[2], selection[2]),
    ] {
        assert!((0.97..1.03).contains(&m), "{what} measured / true over the linked rods = {m:.3}");
        assert!((0.85..1.15).contains(&sel), "{what} of the linked rods / of all rods = {sel:.3}");
    }
}
