//! Homogeneous cooling of a granular gas of spheres (Haff 1983, J. Fluid Mech. 134:401):
//! T(t) = T0/(1 + t/τ)², with the kinetic-theory τ = 6/((1 − e²)·ω_E(T0)) of the Enskog
//! collision frequency ω_E = 4·n·σ²·χ(φ)·sqrt(π·T/m), T = m⟨v²⟩/3 (Brilliantov & Pöschel,
//! "Kinetic Theory of Granular Gases", Oxford 2004, chs. 6–7, to leading Sonine order) and
//! the contact value of the pair correlation of Carnahan & Starling (1969, J. Chem. Phys.
//! 51:635), χ(φ) = (1 − φ/2)/(1 − φ)³. docs/model.md, "Friction", gives the numbers.

use config::Config;
use dem_core::Simulation;

const N: usize = 1000;
const PHI: f64 = 0.05;
const E: f64 = 0.9;
const V0: f64 = 2.0;
const D: f64 = 1e-3;

/// Side of the cubic box that holds N spheres of diameter D at filling fraction φ, m.
fn side() -> f64 {
    (N as f64 * std::f64::consts::PI / 6.0 * D.powi(3) / PHI).cbrt()
}

/// The temperature T = m⟨v²⟩/3 (J) at `samples` equal steps over `duration` s, with Coulomb
/// μ between the spheres (the walls are elastic and frictionless).
fn cooling(mu: f64, samples: usize, duration: f64) -> (Vec<f64>, Vec<f64>, f64) {
    let l = side() * 1e3;
    let text = format!(
        "seed = 5\n[container]\nwidth_mm = {l}\nheight_mm = {l}\ngap_mm = {l}\n\
         [pistons]\nmode = \"fixed\"\namplitude_mm = 0.0\n\
         [particles]\ncount = {N}\nlength_mm = 1.0\ndiameter_mm = 1.0\nrestitution = {E}\nfriction = {mu}\n\
         initial_speed_m_s = {V0}\n[walls]\nrestitution = 1.0\n[run]\nwarmup_periods = 0\ndt_us = 0.5\n"
    );
    let cfg = Config::from_toml(&text, "test").unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(&cfg).unwrap();
    let mass = sim.rod().mass;
    let (mut t, mut temp) = (vec![], vec![]);
    for k in 0..=samples {
        sim.advance_to(duration * k as f64 / samples as f64);
        t.push(sim.time());
        temp.push(2.0 * sim.kinetic_energy().0 / (3.0 * N as f64));
    }
    (t, temp, mass)
}

/// Least-squares line through (x, y): (intercept, slope).
fn line(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let b = sxy / sxx;
    (my - b * mx, b)
}

/// Haff's law as a line: T^(-1/2) = T0^(-1/2)·(1 + t/τ); fitted from `from` s on, returns
/// (τ, T0) and the worst relative deviation of T from the fitted law there.
fn fit(t: &[f64], temp: &[f64], from: f64) -> (f64, f64, f64) {
    let k0 = t.iter().position(|&x| x >= from).unwrap();
    let y: Vec<f64> = temp[k0..].iter().map(|v| v.powf(-0.5)).collect();
    let (a, b) = line(&t[k0..], &y);
    let law = |x: f64| (a + b * x).powi(-2);
    let worst = t[k0..].iter().zip(&temp[k0..]).map(|(&x, &v)| (v / law(x) - 1.0).abs()).fold(0.0, f64::max);
    (a / b, a.powi(-2), worst)
}

#[test]
fn cooling_follows_haffs_law_with_the_kinetic_theory_tau() {
    let duration = 0.1;
    let (t, temp, m) = cooling(0.0, 100, duration);
    // after a few collisions per sphere (~2 ms) the speeds are Maxwellian
    let (tau, t0, worst) = fit(&t, &temp, 0.01);
    let n = N as f64 / side().powi(3);
    let chi = (1.0 - PHI / 2.0) / (1.0 - PHI).powi(3);
    let omega = 4.0 * n * D * D * chi * (std::f64::consts::PI * t0 / m).sqrt();
    let theory = 6.0 / ((1.0 - E * E) * omega);
    eprintln!(
        "{N} spheres, φ = {PHI}, e = {E}: τ = {:.2} ms fitted, {:.2} ms kinetic theory ({:+.1}%), T(0.1 s)/T0 = \
         {:.3}, worst deviation from the fitted law {:.1}%",
        tau * 1e3,
        theory * 1e3,
        100.0 * (tau / theory - 1.0),
        temp.last().unwrap() / t0,
        100.0 * worst
    );
    assert!(worst < 0.03, "T(t) leaves Haff's law by {worst}");
    assert!((tau / theory - 1.0).abs() < 0.1, "τ = {tau}, theory {theory}");
    // friction turns translational into rotational energy and dissipates by sliding
    let (tf, tempf, _) = cooling(0.3, 100, duration);
    let (tau_f, _, worst_f) = fit(&tf, &tempf, 0.01);
    eprintln!(
        "μ = 0.3: τ = {:.2} ms, worst deviation {:.1}%: τ(μ = 0.3)/τ(μ = 0) = {:.3}",
        tau_f * 1e3,
        100.0 * worst_f,
        tau_f / tau
    );
    assert!(tau_f < 0.9 * tau, "μ = 0.3 cools with τ = {tau_f}, frictionless {tau}");
}
