//! `with_count`: the boxes `vipgran bench --counts` measures keep the filling fraction.

#[test]
fn a_scaled_box_keeps_the_filling_fraction_and_fits_its_rods() {
    let base = config::Config::default();
    let volume = |c: &config::Config| c.container.gap_mm * c.container.width_mm * c.container.height_mm;
    let c = dem_core::with_count(&base, 3000);
    assert_eq!(c.particles.count, 3000);
    let ratio = (volume(&c) / c.particles.count as f64) / (volume(&base) / base.particles.count as f64);
    assert!((ratio - 1.0).abs() < 1e-12, "volume per rod changed by {ratio}");
    assert!(
        (c.pistons.amplitude_mm / c.container.gap_mm - base.pistons.amplitude_mm / base.container.gap_mm).abs() < 1e-15
    );
    let sim = dem_core::Simulation::new(&c).expect("3000 rods fit the scaled box");
    assert_eq!(sim.len(), 3000);
}
