//! Many-rod runs: energy conservation, containment in the moving box, reproducibility,
//! checkpoints, and the placement error.

use config::Config;
use dem_core::{DemError, Simulation};

fn cfg(text: &str) -> Config {
    Config::from_toml(text, "test").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn elastic_rods_in_a_closed_box_conserve_energy() {
    let c = cfg("[pistons]\nmode = \"fixed\"\n[particles]\ncount = 100\nrestitution = 1.0\n\
                 initial_speed_m_s = 1.0\ninitial_angular_speed_rad_s = 300.0\n\
                 [walls]\nrestitution = 1.0\n[run]\nwarmup_periods = 0\nfps = 75.0\n");
    let mut sim = Simulation::new(&c).unwrap();
    let kinetic = |s: &Simulation| {
        let (t, r) = s.kinetic_energy();
        t + r
    };
    let e0 = kinetic(&sim);
    assert_eq!(sim.elastic_energy(), 0.0);
    let (mut worst_kinetic, mut worst_total): (f64, f64) = (0.0, 0.0);
    for _ in 0..15 {
        sim.advance_frame();
        // kinetic energy alone dips while contacts store elastic energy
        worst_kinetic = worst_kinetic.max(((kinetic(&sim) - e0) / e0).abs());
        worst_total = worst_total.max(((kinetic(&sim) + sim.elastic_energy() - e0) / e0).abs());
    }
    let (t, r) = sim.kinetic_energy();
    eprintln!(
        "100 elastic rods, 0.2 s: worst relative error of kinetic energy {worst_kinetic:.2e}, \
         of kinetic + elastic {worst_total:.2e} (trans {t:.3e}, rot {r:.3e} J)"
    );
    assert!((sim.time() - 0.2).abs() < 1e-15);
    assert!(worst_kinetic < 5e-3, "{worst_kinetic}");
    assert!(worst_total < 1e-4, "{worst_total}");
    // collisions did exchange translational and rotational energy
    assert!(r > 0.05 * (t + r));
}

#[test]
fn driven_rods_never_leave_the_moving_box() {
    let c = cfg("[particles]\ncount = 367\n[run]\nwarmup_periods = 0\n");
    let g = c.geometry();
    let mut sim = Simulation::new(&c).unwrap();
    let (r, h) = (sim.rod().radius, sim.rod().half_length);
    let tol = 0.1 * r;
    let mut worst: f64 = 0.0;
    for _ in 0..900 {
        sim.advance_frame();
        let s = sim.snapshot();
        let (xw, _) = g.pistons(s.time);
        assert_eq!(xw, s.piston_x);
        for (x, u) in s.position.iter().zip(&s.axis) {
            for e in [-h, 0.0, h] {
                let p = [x[0] + e * u[0], x[1] + e * u[1], x[2] + e * u[2]];
                let over =
                    [xw[0] - (p[0] - r), (p[0] + r) - xw[1], p[1].abs() + r - g.half_y_m, p[2].abs() + r - g.half_z_m];
                worst = over.iter().fold(worst, |a, b| a.max(*b));
            }
        }
    }
    let (t, rot) = sim.kinetic_energy();
    eprintln!("367 rods, 1 s driven: deepest wall overlap {:.1} µm; KE {t:.2e} + {rot:.2e} J", worst * 1e6);
    assert!(worst < tol, "a rod is {worst} m beyond a wall");
    assert!(t.is_finite() && t > 0.0);
}

fn run_frames(c: &Config, frames: usize) -> Vec<config::Snapshot> {
    let mut sim = Simulation::new(c).unwrap();
    sim.warm_up();
    let mut out = vec![sim.snapshot()];
    for _ in 1..frames {
        sim.advance_frame();
        out.push(sim.snapshot());
    }
    out
}

const SMALL: &str = "seed = 7\n[particles]\ncount = 150\ninitial_speed_m_s = 1.0\n\
                     [run]\nwarmup_periods = 1\nfps = 900.0\n";

#[test]
fn the_same_seed_gives_the_same_trajectory() {
    let c = cfg(SMALL);
    let a = run_frames(&c, 20);
    let b = run_frames(&c, 20);
    assert!(a == b, "two runs with seed 7 differ");
    let other = run_frames(&cfg(&SMALL.replace("seed = 7", "seed = 8")), 2);
    assert!(other[0].position != a[0].position);
    assert!((a[0].time - 1.0 / 15.0).abs() < 1e-15 && (a[15].time - (1.0 / 15.0 + 15.0 / 900.0)).abs() < 1e-15);
}

#[test]
fn a_restored_checkpoint_continues_bitwise() {
    let c = cfg(SMALL);
    let whole = run_frames(&c, 30);
    let mut sim = Simulation::new(&c).unwrap();
    sim.warm_up();
    for _ in 1..12 {
        sim.advance_frame();
    }
    let ck = sim.checkpoint();
    assert_eq!(ck.frames_done, 12);
    drop(sim);
    let mut resumed = Simulation::restore(&c, &ck).unwrap();
    assert!(resumed.snapshot() == whole[11]);
    for (k, frame) in whole.iter().enumerate().skip(12) {
        resumed.advance_frame();
        assert!(resumed.snapshot() == *frame, "frame {k} differs after restore");
    }
    let bad = dem_core::Checkpoint { state: vec![0.0; 5], ..ck };
    assert!(matches!(Simulation::restore(&c, &bad), Err(DemError::Checkpoint { .. })));
}

#[test]
fn rods_that_do_not_fit_are_reported() {
    let c = cfg("[container]\nwidth_mm = 5.0\nheight_mm = 5.0\ngap_mm = 10.0\n\
                 [pistons]\namplitude_mm = 1.0\n[particles]\ncount = 200\n");
    let e = Simulation::new(&c).unwrap_err();
    assert!(matches!(e, DemError::DoesNotFit { count: 200, placed, .. } if placed > 5 && placed < 200), "{e:?}");
    assert!(e.to_string().contains("do not fit"), "{e}");
    // explicit rods outside the box are refused too
    let c =
        cfg("[particles]\ncount = 1\n[[initial.particles]]\nposition_mm = [0.0, 20.0, 0.0]\naxis = [1.0, 0.0, 0.0]\n");
    assert!(matches!(Simulation::new(&c), Err(DemError::OutsideBox { index: 0, .. })));
}

#[test]
fn random_placement_is_inside_and_clear() {
    let c = cfg("[particles]\ncount = 367\ninitial_speed_m_s = 0.5\ninitial_angular_speed_rad_s = 50.0\n");
    let sim = Simulation::new(&c).unwrap();
    let s = sim.snapshot();
    let (lo, hi) = c.geometry().inner_region_m();
    let (r, h) = (sim.rod().radius, sim.rod().half_length);
    for (i, (x, u)) in s.position.iter().zip(&s.axis).enumerate() {
        for e in [-h, h] {
            let p = [x[0] + e * u[0], x[1] + e * u[1], x[2] + e * u[2]];
            assert!(p[0] - r > lo && p[0] + r < hi && p[1].abs() + r < 0.015 && p[2].abs() + r < 0.015);
        }
        let v = &s.velocity[i];
        assert!(((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt() - 0.5).abs() < 1e-12);
        let w = &s.angular_velocity[i];
        let wn = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        assert!((wn - 50.0).abs() < 1e-9 && (w[0] * u[0] + w[1] * u[1] + w[2] * u[2]).abs() < 1e-9);
    }
    // no overlaps: the initial forces vanish, so a tiny step changes no velocity
    let mut sim = sim;
    let v0 = sim.snapshot().velocity;
    sim.advance_to(1e-9);
    assert!(v0 == sim.snapshot().velocity);
}

#[test]
fn throughput_counts_particle_steps() {
    let c = cfg("[particles]\ncount = 100\n[run]\nwarmup_periods = 0\n");
    let rate = dem_core::throughput(&c, 0.1, 0.3, 1).unwrap();
    // the same work counted here: steps (of t_c / dt_divisor each) times rods per wall second
    let mut sim = Simulation::new(&c).unwrap();
    assert!((sim.dt() - sim.contact_time() / c.run.dt_divisor).abs() <= 1e-12 * sim.dt());
    sim.advance_to(0.1 / c.pistons.frequency_hz);
    let (start, steps0, time0) = (std::time::Instant::now(), sim.steps(), sim.time());
    while start.elapsed().as_secs_f64() < 0.3 {
        sim.advance_frame();
    }
    let wall = start.elapsed().as_secs_f64();
    let steps = sim.steps() - steps0;
    assert!(((sim.time() - time0) / (steps as f64 * sim.dt()) - 1.0).abs() < 0.01, "steps are of dt");
    let counted = steps as f64 * 100.0 / wall;
    eprintln!("100 rods: {rate:.3e} particle-steps/s (counted here: {counted:.3e}), dt {:.4} µs", sim.dt() * 1e6);
    // timing on a shared machine varies, a miscount (per step, per frame, per rod) is 100x off
    assert!((rate / counted) > 1.0 / 3.0 && (rate / counted) < 3.0, "throughput {rate:.3e} vs {counted:.3e}");
}
