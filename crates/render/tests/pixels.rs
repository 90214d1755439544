//! The renderer's pixels do not change when its code is made faster: frames of a 367-rod
//! gas under several cameras (blur, read and shot noise, gamma, 16 bits, motion blur, wall
//! lines, rods over the image border) hash to the values the renderer of commit c7ed8c9
//! (before the speed work of issue 10) gave.

mod common;

use common::*;
use config::{Camera, Snapshot};
use render::noise::mix64;
use render::View;

/// A uniform deviate in [-1, 1) from a counter.
fn uniform(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    (mix64(*state) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// 367 rods of 3 mm spread over the box and a little beyond the image border, random axes,
/// velocities and spins (for motion blur), with the pistons inside the image.
fn gas(seed: u64) -> Snapshot {
    let g = geometry();
    let mut s = seed;
    let mut snap = Snapshot { time: 0.013, piston_x: g.pistons(0.013).0, ..Snapshot::default() };
    for i in 0..367 {
        // Every 40th rod straddles the image's left, right, top or bottom border.
        let half = if i % 40 == 0 { [26.5e-3, 23.0e-3, 23.0e-3] } else { [18e-3, 14e-3, 14e-3] };
        snap.position.push(half.map(|h| h * uniform(&mut s)));
        let axis = loop {
            let v = [0; 3].map(|_| uniform(&mut s));
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if n > 0.1 && n <= 1.0 {
                break v.map(|c| c / n);
            }
        };
        snap.axis.push(axis);
        snap.velocity.push([0; 3].map(|_| 0.4 * uniform(&mut s)));
        snap.angular_velocity.push([0; 3].map(|_| 300.0 * uniform(&mut s)));
    }
    snap
}

/// FNV-1a over the samples' little-endian bytes.
fn fnv(bytes: impl IntoIterator<Item = u8>) -> u64 {
    bytes.into_iter().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

/// (name, camera, seed of the gas) of each recorded case.
fn cases() -> Vec<(&'static str, Camera, u64)> {
    let d = Camera::default();
    vec![
        ("default", d.clone(), 1),
        ("default, other gas", d.clone(), 2),
        (
            "shot noise, gamma, wall lines",
            Camera { shot_noise: 0.7, gamma: 0.8, container_edges: true, ..d.clone() },
            3,
        ),
        ("16 bit, wide blur", Camera { bit_depth: 16, blur_sigma_px: 1.7, noise_sigma: 2.0, ..d.clone() }, 4),
        ("motion blur", Camera { exposure_us: 200.0, ..d.clone() }, 5),
        ("sharp, no noise", Camera { blur_sigma_px: 0.0, noise_sigma: 0.0, ..d.clone() }, 6),
    ]
}

/// Hashes of frames 0 and 77 of each case and view (bottom, front), as recorded.
const RECORDED: [[u64; 4]; 6] = [
    [0xa96ee74e6d89b3ae, 0x566d949341734d67, 0x2675a8f2ea5a596e, 0x6b9588bfcec674fb],
    [0x875bd38d6c62b3cc, 0xa37558b10aa23320, 0xdd141f5c0420252e, 0xde46706781a212b9],
    [0x86706abeec3ef34d, 0x4b21956fd5c69a65, 0xa5e97e0614455544, 0x8ad221ac9aded9df],
    [0xdb43220121c48433, 0xea685ec4dcf6acc0, 0x5a22cd99c3507104, 0xd54eb94ed20516ab],
    [0xa1edebb124bd4fde, 0x9f8105a6a7db4ca1, 0x08bd062a669df01d, 0xec911bd5d0267c78],
    [0x02b8b3093aa728f6, 0x02b8b3093aa728f6, 0xb82e406e5f79384c, 0xb82e406e5f79384c],
];

#[test]
fn frames_hash_to_the_recorded_values() {
    for ((name, camera, seed), recorded) in cases().into_iter().zip(RECORDED) {
        let snap = gas(seed);
        let mut hashes = [0u64; 4];
        for (v, view) in View::ALL.into_iter().enumerate() {
            let r = renderer(&camera, view);
            for (f, frame) in [0u64, 77].into_iter().enumerate() {
                hashes[2 * v + f] = if camera.bit_depth == 16 {
                    fnv(r.render_u16(&snap, frame).data.iter().flat_map(|p| p.to_le_bytes()))
                } else {
                    fnv(r.render(&snap, frame).data)
                };
            }
        }
        assert_eq!(hashes, recorded, "{name}");
    }
}
