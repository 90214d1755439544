//! Time steps a contact cannot be resolved with are refused up front; a run that blows up
//! anyway (rods fired out of the box) is reported, not an abort allocating the neighbour grid.

use config::Config;
use dem_core::{check_time_step, DemError, Simulation};

/// 20 rods with `particles` and `run` keys added.
fn cfg(particles: &str, run: &str) -> Config {
    let text = format!("seed = 3\n[particles]\ncount = 20\n{particles}[run]\nwarmup_periods = 0\n{run}");
    Config::from_toml(&text, "case").unwrap()
}

#[test]
fn too_long_a_time_step_is_refused_with_the_longest_that_works() {
    for dt in ["20.0", "1000.0", "1000000.0"] {
        let c = cfg("", &format!("dt_us = {dt}\n"));
        let e = Simulation::new(&c).expect_err("a contact needs at least 3 steps");
        let DemError::TimeStep { max_us, steps, .. } = e else { panic!("{e}") };
        assert!(steps < 3.0 && max_us > 1.0 && max_us < 20.0, "{e}");
        assert!(e.to_string().contains("run.dt_us"), "{e}");
    }
}

#[test]
fn a_time_step_of_few_steps_per_contact_warns_and_auto_does_not() {
    let w = check_time_step(&cfg("", "dt_us = 12.0\n")).unwrap().expect("3.4 steps per contact warns");
    assert!(w.contains("run.dt_us") && w.contains("3.4 steps"), "{w}");
    assert_eq!(check_time_step(&cfg("", "")).unwrap(), None);
}

#[test]
fn rods_fired_out_of_the_box_are_reported_as_escaped() {
    let mut sim = Simulation::new(&cfg("initial_speed_m_s = 1e9\n", "")).unwrap();
    assert_eq!(sim.escaped(), None);
    sim.advance_to(1e-5);
    let (rod, x) = sim.escaped().expect("a rod at 1e9 m/s leaves the box within a step");
    assert!(rod < 20 && x.iter().any(|v| v.is_nan() || v.abs() >= 1.0), "{x:?}");
}
