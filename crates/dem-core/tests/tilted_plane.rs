//! A sphere and a rod on a plane tilted by θ (the z_min wall under `[gravity]` tilted in the
//! x–z plane), against the exact rigid-body answers (docs/model.md, "Friction"; e.g. Goldstein,
//! "Classical Mechanics", or any mechanics text on the inclined plane):
//! a body sliding on its plane accelerates with a = g(sin θ − μ cos θ) when tan θ > μ and
//! stays at rest otherwise; a solid sphere (I = 2/5 m r²) rolls without slipping with
//! a = (5/7) g sin θ when tan θ < (7/2) μ, and slides with g(sin θ − μ cos θ) beyond.

use config::Config;
use dem_core::Simulation;

const G: f64 = 9.81;
const MU: f64 = 0.3;
/// Velocities are compared between these times (s), after the landing transient.
const T1: f64 = 0.02;
const T2: f64 = 0.06;

/// One body of length `length_mm` (1 = a sphere) lying on the z_min wall, its axis along the
/// slope (x), under gravity tilted by `theta_deg`; walls of friction μ.
fn on_slope(length_mm: f64, theta_deg: f64) -> Simulation {
    let t = theta_deg.to_radians();
    let z = -15.0 + 0.5;
    let text = format!(
        "[container]\ngap_mm = 100.0\n[pistons]\nmode = \"fixed\"\namplitude_mm = 0.0\n\
         [particles]\ncount = 1\nlength_mm = {length_mm}\n[walls]\nfriction = {MU}\n\
         [gravity]\nacceleration_m_s2 = [{}, 0.0, {}]\n[run]\nwarmup_periods = 0\n\
         [[initial.particles]]\nposition_mm = [-40.0, 0.0, {z}]\naxis = [1.0, 0.0, 0.0]\n",
        G * t.sin(),
        -G * t.cos()
    );
    let cfg = Config::from_toml(&text, "test").unwrap_or_else(|e| panic!("{e}"));
    Simulation::new(&cfg).unwrap()
}

/// (x, v_x) of the body at times T1 and T2.
fn run(sim: &mut Simulation) -> [(f64, f64); 2] {
    [T1, T2].map(|t| {
        sim.advance_to(t);
        let s = sim.snapshot();
        (s.position[0][0], s.velocity[0][0])
    })
}

fn acceleration(length_mm: f64, theta_deg: f64) -> f64 {
    let [(_, v1), (_, v2)] = run(&mut on_slope(length_mm, theta_deg));
    (v2 - v1) / (T2 - T1)
}

fn assert_close(got: f64, want: f64, what: &str) {
    eprintln!("{what}: a = {got:.5} m/s², exact {want:.5} ({:+.3}%)", 100.0 * (got / want - 1.0));
    assert!((got / want - 1.0).abs() < 0.01, "{what}: a = {got}, exact {want}");
}

#[test]
fn rod_slides_with_g_sin_minus_mu_cos_when_tan_exceeds_mu() {
    for theta in [25.0f64, 40.0] {
        let t = theta.to_radians();
        assert!(t.tan() > MU);
        assert_close(acceleration(3.0, theta), G * (t.sin() - MU * t.cos()), &format!("rod, θ = {theta}°"));
    }
}

#[test]
fn rod_and_sphere_stay_at_rest_when_tan_is_below_mu() {
    // a sphere would roll here; only the rod tests the static friction
    let theta = 12.0f64;
    assert!(theta.to_radians().tan() < MU);
    let mut sim = on_slope(3.0, theta);
    let [(x1, _), (x2, v2)] = run(&mut sim);
    eprintln!("rod, θ = {theta}°: moved {:.2e} m in {} s, v = {v2:.2e} m/s", x2 - x1, T2 - T1);
    // free sliding would cover g(sin θ − μ cos θ)·(T2² − T1²)/2 ≈ 0 here; without friction
    // the rod would have moved g sin θ (T2² − T1²)/2 = 3.3 mm: the tangential spring's
    // static stretch is only nanometres
    assert!((x2 - x1).abs() < 1e-7 && v2.abs() < 1e-5, "rod crept {} m, v = {v2}", x2 - x1);
}

#[test]
fn sphere_rolls_with_five_sevenths_g_sin_when_tan_is_below_seven_halves_mu() {
    for theta in [10.0f64, 30.0] {
        let t = theta.to_radians();
        assert!(t.tan() < 3.5 * MU);
        let mut sim = on_slope(1.0, theta);
        let [(_, v1), (_, v2)] = run(&mut sim);
        assert_close((v2 - v1) / (T2 - T1), 5.0 / 7.0 * G * t.sin(), &format!("sphere, θ = {theta}°"));
        // rolling without slipping: the contact point is at rest, v = ω r
        let s = sim.snapshot();
        let slip = s.velocity[0][0] - s.angular_velocity[0][1] * sim.rod().radius;
        assert!(slip.abs() < 1e-4 * v2.abs(), "slip {slip} m/s at v = {v2}");
    }
}

#[test]
fn sphere_slides_with_g_sin_minus_mu_cos_beyond_seven_halves_mu() {
    let theta = 55.0f64;
    let t = theta.to_radians();
    assert!(t.tan() > 3.5 * MU);
    assert_close(acceleration(1.0, theta), G * (t.sin() - MU * t.cos()), &format!("sphere, θ = {theta}°"));
}
