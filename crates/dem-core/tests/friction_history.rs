//! The tangential history (docs/model.md, "Friction"): springs per contact that are dropped
//! when the surfaces part, kept in the checkpoint so a restored run continues bitwise.

use config::Config;
use dem_core::{DemError, Simulation};

fn cfg(text: &str) -> Config {
    Config::from_toml(text, "test").unwrap_or_else(|e| panic!("{e}"))
}

const DRIVEN: &str = "seed = 7\n[particles]\ncount = 150\ninitial_speed_m_s = 1.0\nfriction = 0.3\n\
                      [walls]\nfriction = 0.4\n[walls.left]\nfriction = 0.2\n[run]\nwarmup_periods = 1\n";

#[test]
fn a_restored_checkpoint_with_friction_continues_bitwise() {
    let c = cfg(DRIVEN);
    let mut whole = Simulation::new(&c).unwrap();
    whole.warm_up();
    let mut sim = whole.clone();
    for _ in 1..12 {
        sim.advance_frame();
    }
    let ck = sim.checkpoint();
    let (pairs, walls) = sim.tangential_contacts();
    assert!(pairs + walls > 0, "no contact holds a spring at the checkpoint");
    assert_eq!(ck.state.len(), 150 * dem_core::STATE_PER_ROD + 1 + 5 * (pairs + walls));
    for _ in 1..12 {
        whole.advance_frame();
    }
    drop(sim);
    let mut resumed = Simulation::restore(&c, &ck).unwrap();
    let mut springs_seen = 0;
    for k in 12..30 {
        whole.advance_frame();
        resumed.advance_frame();
        assert!(resumed.snapshot() == whole.snapshot(), "frame {k} differs after restore");
        assert!(resumed.checkpoint() == whole.checkpoint(), "the springs differ at frame {k}");
        springs_seen += whole.tangential_contacts().0 + whole.tangential_contacts().1;
    }
    assert!(springs_seen > 0);
    // the rods' state alone, as without friction, is refused
    let rods_only = dem_core::Checkpoint { state: ck.state[..150 * dem_core::STATE_PER_ROD].to_vec(), ..ck.clone() };
    let e = Simulation::restore(&c, &rods_only).unwrap_err();
    assert!(matches!(e, DemError::CheckpointSprings { rods: 1800, found: 1800 }), "{e:?}");
    assert!(e.to_string().contains("tangential springs"), "{e}");
    // and a frictionless configuration refuses springs
    let frictionless = cfg(&DRIVEN
        .replace("friction = 0.3", "friction = 0.0")
        .replace("friction = 0.4", "friction = 0.0")
        .replace("friction = 0.2", "friction = 0.0"));
    assert!(matches!(Simulation::restore(&frictionless, &ck), Err(DemError::Checkpoint { .. })));
}

/// Two rods crossing at right angles meet obliquely: while they touch their contact holds a
/// spring, and once they part it is gone; the friction turned some of the sliding into spin.
#[test]
fn pairs_that_separate_drop_their_spring() {
    let text = "[pistons]\nmode = \"fixed\"\n[particles]\ncount = 2\nfriction = 0.5\n[run]\nwarmup_periods = 0\n\
                [[initial.particles]]\nposition_mm = [0.0, 0.0, 0.0]\naxis = [1.0, 0.0, 0.0]\nvelocity_m_s = [0.0, 0.3, 0.5]\n\
                [[initial.particles]]\nposition_mm = [0.0, 0.0, 1.05]\naxis = [0.0, 1.0, 0.0]\nvelocity_m_s = [0.0, -0.3, -0.5]\n";
    let mut sim = Simulation::new(&cfg(text)).unwrap();
    let mut touching = 0;
    for _ in 0..400 {
        sim.advance_to(sim.time() + 1e-6);
        touching += sim.tangential_contacts().0;
    }
    assert!(touching > 10, "the rods never touched");
    assert_eq!(sim.tangential_contacts(), (0, 0));
    assert_eq!(sim.checkpoint().state.len(), 2 * dem_core::STATE_PER_ROD + 1);
    let s = sim.snapshot();
    assert!(s.velocity[0][2] < 0.0, "no rebound");
    let w = s.angular_velocity[0];
    assert!((w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt() > 1.0, "no spin from friction: {w:?}");
    // momentum is conserved by the tangential forces too
    let p = sim.momentum().0;
    assert!(p.iter().all(|v| v.abs() < 1e-15), "{p:?}");
}
