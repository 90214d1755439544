//! Oblique impacts of a sphere on a wall at constant speed and incidence angles 0–80° (Chung
//! & Ooi 2011, "Benchmark tests for verifying discrete element modelling codes at particle
//! impact level", Granular Matter 13:643–656, the test of a constant resultant velocity at
//! different incident angles: an alumina sphere of 5 mm, E = 380 GPa, ν = 0.23, 4000 kg/m³,
//! μ = 0.092, 3.9 m/s, on a rigid plane; the experiment is Kharaz, Gorham & Salman 2001).
//!
//! Rigid-body impulse theory (Maw, Barber & Fawcett 1976, Wear 38:101; Chung & Ooi's
//! analytical gross-sliding solution): when the contact slides throughout, the tangential
//! velocity falls by μ(1+e)·v_n and the sphere leaves spinning at (5/2)·μ(1+e)·v_n/R, for
//! tan θ ≥ (7/2)·μ(1+e). Below, Hertz–Mindlin curves of the contact point's rebound angle
//! have a stick regime at small incidence (the rebound angle proportional to the incidence
//! angle: no slip, a linear response), then micro-slip with the contact point's tangential
//! velocity reversed (a negative rebound angle, its minimum below the gross-sliding limit),
//! then the gross-sliding line.

use config::Config;
use dem_core::Simulation;

const SPEED: f64 = 3.9;
const MU: f64 = 0.092;
const E: f64 = 0.98;
const R: f64 = 2.5e-3;

/// The sphere's velocity (v_t, v_n) and spin ω_y after one impact on the z_min wall at
/// incidence `theta_deg` from the normal, and its contact point's tangential velocity.
struct Rebound {
    v_t: f64,
    v_n: f64,
    spin: f64,
    contact_v_t: f64,
}

fn impact(theta_deg: f64) -> Rebound {
    let t = theta_deg.to_radians();
    let z = -15.0 + 2.5 + 0.01;
    let text = format!(
        "[pistons]\nmode = \"fixed\"\namplitude_mm = 0.0\n\
         [particles]\ncount = 1\nlength_mm = 5.0\ndiameter_mm = 5.0\ndensity_kg_m3 = 4000.0\n\
         youngs_modulus_gpa = 380.0\npoisson_ratio = 0.23\nrestitution = {E}\n\
         [walls]\nyoungs_modulus_gpa = 1e6\npoisson_ratio = 0.23\nrestitution = {E}\nfriction = {MU}\n\
         [run]\nwarmup_periods = 0\n\
         [[initial.particles]]\nposition_mm = [0.0, 0.0, {z}]\naxis = [1.0, 0.0, 0.0]\n\
         velocity_m_s = [{}, 0.0, {}]\n",
        SPEED * t.sin(),
        -SPEED * t.cos()
    );
    let cfg = Config::from_toml(&text, "test").unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(&cfg).unwrap();
    let gap = |s: &Simulation| s.snapshot().position[0][2] - R + 0.015;
    let mut touched = false;
    for _ in 0..100_000 {
        sim.advance_to(sim.time() + 1e-7);
        if gap(&sim) < 0.0 {
            touched = true;
        } else if touched {
            let s = sim.snapshot();
            let (v, w) = (s.velocity[0], s.angular_velocity[0]);
            return Rebound { v_t: v[0], v_n: v[2], spin: w[1], contact_v_t: v[0] - w[1] * R };
        }
    }
    panic!("no impact completed at {theta_deg}°");
}

#[test]
fn gross_sliding_loses_mu_one_plus_e_v_n_and_spins_up_five_halves_of_it() {
    for theta in [45.0f64, 60.0, 70.0, 80.0] {
        let t = theta.to_radians();
        assert!(t.tan() > 3.5 * MU * (1.0 + E));
        let (vt0, vn0) = (SPEED * t.sin(), SPEED * t.cos());
        let r = impact(theta);
        let dv = vt0 - r.v_t;
        let (dv_exact, spin_exact) = (MU * (1.0 + E) * vn0, 2.5 * MU * (1.0 + E) * vn0 / R);
        eprintln!(
            "{theta}°: Δv_t = {dv:.5} m/s (exact {dv_exact:.5}), ω = {:.2} rad/s (exact {spin_exact:.2}), e = {:.4}",
            r.spin,
            r.v_n / vn0
        );
        assert!((dv / dv_exact - 1.0).abs() < 0.01, "{theta}°: Δv_t {dv} vs {dv_exact}");
        assert!((r.spin / spin_exact - 1.0).abs() < 0.01, "{theta}°: ω {} vs {spin_exact}", r.spin);
    }
}

#[test]
fn rebound_angle_follows_the_hertz_mindlin_curve() {
    let angles: Vec<f64> = [1.0, 2.0, 3.0].into_iter().chain((0..=16).map(|k| 5.0 * k as f64)).collect();
    let rebounds: Vec<Rebound> = angles.iter().map(|&a| impact(a)).collect();
    let limit = (3.5 * MU * (1.0 + E)).atan().to_degrees();
    eprintln!("gross sliding from {limit:.1}° (tan θ = 7/2 μ(1+e))");
    eprintln!("incidence°  rebound° (centre)  rebound° (contact point)  ω R / v");
    for (a, r) in angles.iter().zip(&rebounds) {
        eprintln!(
            "{a:>9.0}  {:>17.2}  {:>24.2}  {:>8.4}",
            (r.v_t / r.v_n).atan().to_degrees(),
            (r.contact_v_t / r.v_n).atan().to_degrees(),
            r.spin * R / SPEED
        );
    }
    let contact = |k: usize| rebounds[k].contact_v_t / (SPEED * angles[k].to_radians().sin());
    // stick at 1–3°: the contact point keeps the same share of its tangential velocity
    assert!((contact(1) / contact(0) - 1.0).abs() < 5e-3 && (contact(2) / contact(0) - 1.0).abs() < 5e-3);
    // normal incidence: no tangential motion at all
    assert!(rebounds[3].v_t.abs() < 1e-12 && rebounds[3].spin.abs() < 1e-9);
    // micro-slip: the contact point's rebound angle dips below zero before gross sliding
    let (k_min, min) = (3..angles.len())
        .map(|k| (k, rebounds[k].contact_v_t / rebounds[k].v_n))
        .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    eprintln!("deepest contact-point rebound angle {:.2}° at {}°", min.atan().to_degrees(), angles[k_min]);
    assert!(min < 0.0 && angles[k_min] < limit, "no negative dip below {limit}°");
    for (&a, r) in angles.iter().zip(&rebounds).skip(3) {
        let t = a.to_radians();
        if a > 1.2 * limit {
            // gross sliding: tan θ_r = (tan θ − μ(1+e))/e, rigid-body theory
            let want = ((t.tan() - MU * (1.0 + E)) / E).atan();
            let got = (r.v_t / r.v_n).atan();
            assert!((got - want).abs() < 0.01 * want, "{a}°: rebound {got} rad, theory {want}");
        }
    }
    // the rebound angle of the centre rises with the incidence angle throughout
    let centre: Vec<f64> = rebounds[3..].iter().map(|r| (r.v_t / r.v_n).atan()).collect();
    assert!(centre.windows(2).all(|w| w[1] > w[0]), "{centre:?}");
}
