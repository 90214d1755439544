//! The frictionless path is bitwise the model before friction existed (docs/model.md,
//! "Friction"): short runs hash to the values computed on main before the friction change.

use config::Config;
use dem_core::Simulation;

/// FNV-1a over the bits of every value of the checkpoint's state and the frame, stepped on
/// `threads` threads.
fn run_hash_on(text: &str, frames: usize, threads: usize) -> u64 {
    let c = Config::from_toml(text, "test").unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(&c).unwrap();
    sim.set_threads(threads);
    for _ in 0..frames {
        sim.advance_frame();
    }
    let s = sim.snapshot();
    let frame = s.position.iter().chain(&s.axis).chain(&s.velocity).chain(&s.angular_velocity).flatten();
    let bits = sim.checkpoint().state.into_iter().chain(frame.copied()).map(f64::to_bits);
    bits.fold(0xcbf2_9ce4_8422_2325, |h, v| {
        v.to_le_bytes().iter().fold(h, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
    })
}

fn run_hash(text: &str, frames: usize) -> u64 {
    run_hash_on(text, frames, 1)
}

#[test]
fn driven_rods_without_friction_hash_as_before() {
    let rods = "seed = 3\n[particles]\ncount = 367\ninitial_speed_m_s = 1.0\n\
                initial_angular_speed_rad_s = 100.0\n[run]\nwarmup_periods = 0\n";
    assert_eq!(run_hash(rods, 40), 0x4d8f_c612_1b48_e233);
    let explicit =
        rods.replace("[run]", "friction = 0.0\n[walls]\nfriction = 0.0\n[walls.left]\nfriction = 0.0\n[run]");
    assert_eq!(run_hash(&explicit, 40), 0x4d8f_c612_1b48_e233);
}

#[test]
fn driven_spheres_without_friction_hash_as_before() {
    let spheres = "seed = 4\n[particles]\ncount = 441\nlength_mm = 1.0\ninitial_speed_m_s = 1.0\n\
                   [run]\nwarmup_periods = 0\ndt_us = 1.0\n";
    assert_eq!(run_hash(spheres, 40), 0xbf2d_5a45_6a1b_f4d1);
}

/// The threaded steps add each rod's contacts in the one-thread order: the same bits on 2 and
/// 3 threads (3 blocks of a 367-rod list, rebuilt many times in 40 frames), rods and spheres.
#[test]
fn threads_step_to_the_same_bits() {
    let rods = "seed = 3\n[particles]\ncount = 367\ninitial_speed_m_s = 1.0\n\
                initial_angular_speed_rad_s = 100.0\n[run]\nwarmup_periods = 0\n";
    let spheres = "seed = 4\n[particles]\ncount = 441\nlength_mm = 1.0\ninitial_speed_m_s = 1.0\n\
                   [run]\nwarmup_periods = 0\ndt_us = 1.0\n";
    for threads in [2, 3] {
        assert_eq!(run_hash_on(rods, 40, threads), 0x4d8f_c612_1b48_e233, "rods, {threads} threads");
        assert_eq!(run_hash_on(spheres, 40, threads), 0xbf2d_5a45_6a1b_f4d1, "spheres, {threads} threads");
    }
}
