//! Rods kicked by collisions: in gases of overlapping rods every rod's velocity is drawn
//! anew at one frame, so each track's constant-rate prediction is off by the change; the
//! links of that frame pair must not be lost, and they must be measured right.

#[allow(dead_code)] // `Bench::track`: this test steps the tracker itself
mod common;

use common::{random_gas, Bench, Motion, FPS};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rods::RodTracker;

/// The frame at which every velocity changes.
const KICK: usize = 4;

/// Per pair k → k+1 of one gas of 80 rods, kicked at frame KICK or not: links, and the
/// links whose displacement is within 0.2 px of the truth.
fn gas(seed: u64, kick: bool) -> Vec<[f64; 2]> {
    let (w, h, frames) = (480, 360, KICK + 3);
    let b = Bench::new(w, h, 3.0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let before = random_gas(&mut rng, 80, 0.25, 150.0);
    let v = Normal::new(0.0, 0.25).unwrap();
    // The same rods from frame KICK on, with new velocities: continuous in position.
    let t = KICK as f64 / FPS;
    let after: Vec<Motion> = before
        .iter()
        .map(|m| {
            let velocity = [v.sample(&mut rng), v.sample(&mut rng), v.sample(&mut rng)];
            Motion {
                position: std::array::from_fn(|i| m.position[i] + (m.velocity[i] - velocity[i]) * t),
                velocity,
                ..*m
            }
        })
        .collect();
    let motion = |k: usize| if k < KICK || !kick { &before } else { &after };
    let mut tracker = RodTracker::new(b.params(3.0), b.width, b.height).unwrap();
    let c = b.centre();
    let mut out = Vec::new();
    for k in 0..frames {
        let f = tracker.push(&b.frame(motion(k), k), None).unwrap();
        if k == 0 {
            continue;
        }
        let mut good = 0.0;
        for l in &f.links {
            // the rod whose centre was nearest the link's start
            let start = |m: &Motion| {
                let p = m.projected(k - 1, c).0;
                (p[0] - l.from.centre[0]).hypot(p[1] - l.from.centre[1])
            };
            let (was, is) = (motion(k - 1), motion(k));
            let i = (0..was.len()).min_by(|&a, &b| start(&was[a]).total_cmp(&start(&was[b]))).unwrap();
            let (p0, p1) = (was[i].projected(k - 1, c).0, is[i].projected(k, c).0);
            let d = l.displacement();
            if (d[0] - (p1[0] - p0[0])).hypot(d[1] - (p1[1] - p0[1])) < 0.2 {
                good += 1.0;
            }
        }
        out.push([f.links.len() as f64, good]);
    }
    out
}

#[test]
fn kicked_rods_keep_their_links() {
    // [kicked, not][pair]
    let mut pairs = [vec![[0f64; 2]; KICK + 2], vec![[0f64; 2]; KICK + 2]];
    for seed in 0..12 {
        for (sums, kick) in pairs.iter_mut().zip([true, false]) {
            for (s, p) in sums.iter_mut().zip(gas(seed, kick)) {
                s[0] += p[0];
                s[1] += p[1];
            }
        }
    }
    // pairs[_][k] is pair k → k+1: pair KICK → KICK+1 is the first whose prediction is off
    let (kicked, control) = (pairs[0][KICK], pairs[1][KICK]);
    eprintln!("links per pair (good), kicked: {:?}; not kicked: {:?}", pairs[0], pairs[1]);
    assert!(
        kicked[1] >= 0.9 * kicked[0],
        "{} of {} links after the kick are off the truth",
        kicked[0] - kicked[1],
        kicked[0]
    );
    assert!(kicked[0] >= 0.9 * control[0], "{} links after the kick against {} without it", kicked[0], control[0]);
}
