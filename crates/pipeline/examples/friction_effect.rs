//! The effect of friction on a case (README.md, "Physics beyond the paper"): simulates the
//! configuration frictionless (every μ set to 0) and as configured, with any `--set`
//! overrides (e.g. `particles.friction=0.3`), and prints for each the ground truth of the whole recording:
//! mean translational and rotational kinetic energy per particle, their ratio, E_T (⟨v²⟩ of
//! the particles in the analysis region, (cm/s)²) and the x-density profile averaged over all
//! phases; then the L1 distance between the two phase-resolved densities (mean over phases).
//!
//!     cargo run --release -p pipeline --example friction_effect -- CONFIG [--set key=value]...

use anyhow::{bail, Result};
use config::Config;
use pipeline::{config_slice_edges, l1_per_phase, Truth, TruthAccumulators};

/// The ground truth of `cfg`'s run: warm-up, then `run.frames` frames.
fn truth(cfg: &Config) -> Result<Truth> {
    let mut acc = TruthAccumulators::new(config_slice_edges(cfg)?, cfg)?;
    let mut sim = dem_core::Simulation::new(cfg)?;
    sim.warm_up();
    for k in 0..cfg.run.frames {
        if k > 0 {
            sim.advance_frame();
        }
        acc.add(k, &sim.snapshot())?;
    }
    acc.finish()
}

/// E_T over every particle counted in the region: Σ count·⟨v²⟩ / Σ count, (cm/s)².
fn mean_et(t: &Truth) -> f64 {
    let (et, count) = (t.velocity.et(), &t.velocity.count);
    let (mut sum, mut n) = (0.0, 0.0);
    for (e, c) in et.iter().flatten().zip(count.iter().flatten()) {
        if *c > 0.0 {
            sum += e * c;
            n += c;
        }
    }
    sum / n
}

fn report(name: &str, t: &Truth) {
    let e = &t.energy;
    println!(
        "{name}: E_trans = {:.4e} J, E_rot = {:.4e} J per particle, E_rot/E_trans = {:.4}, E_T = {:.1} (cm/s)²",
        e.translational_j,
        e.rotational_j,
        e.rotational_j / e.translational_j,
        mean_et(t)
    );
    let d = &t.density;
    let p = d.density.len() as f64;
    let mean: Vec<f64> = (0..d.x_mm.len()).map(|s| d.density.iter().map(|r| r[s]).sum::<f64>() / p).collect();
    println!("{name}: edges_mm {:?}", d.edges_mm.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>());
    println!("{name}: density_per_mm {:?}", mean.iter().map(|v| format!("{v:.5}")).collect::<Vec<_>>());
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else { bail!("usage: friction_effect CONFIG [--set key=value]...") };
    let sets: Vec<String> =
        args[1..].chunks(2).filter(|c| c[0] == "--set" && c.len() == 2).map(|c| c[1].clone()).collect();
    let cfg = Config::from_file(std::path::Path::new(path))?;
    let mut off = cfg.clone();
    off.particles.friction = 0.0;
    off.walls.friction = 0.0;
    for o in [
        &mut off.walls.left,
        &mut off.walls.right,
        &mut off.walls.y_min,
        &mut off.walls.y_max,
        &mut off.walls.z_min,
        &mut off.walls.z_max,
    ]
    .into_iter()
    .flatten()
    {
        o.friction = None;
    }
    let on = cfg.with_overrides(&sets)?;
    let (t_off, t_on) = (truth(&off)?, truth(&on)?);
    report("frictionless", &t_off);
    report(&if sets.is_empty() { "as configured".to_string() } else { format!("with {}", sets.join(" ")) }, &t_on);
    let l1 = l1_per_phase(&t_on.density, &t_off.density);
    let l1_mean = l1.iter().sum::<f64>() / l1.len() as f64;
    let ratio = |f: fn(&Truth) -> f64| f(&t_on) / f(&t_off);
    println!(
        "change: density L1 (mean over {} phases) = {l1_mean:.4}; E_T ratio = {:.4}; E_trans ratio = {:.4}; \
         E_rot/E_trans {:.4} -> {:.4}",
        l1.len(),
        ratio(mean_et),
        ratio(|t| t.energy.translational_j),
        t_off.energy.rotational_j / t_off.energy.translational_j,
        t_on.energy.rotational_j / t_on.energy.translational_j
    );
    Ok(())
}
