use super::*;

fn err(text: &str) -> ConfigError {
    Config::from_toml(text, "case.toml").expect_err("config should be rejected")
}

#[test]
fn embedded_default_is_valid_and_round_trips() {
    let c = Config::embedded_default();
    assert_eq!(c.particles.count, 367);
    assert_eq!(c.run.frames, 1200);
    let again = Config::from_toml(&c.to_toml(), "resolved").unwrap();
    assert_eq!(c, again);
}

#[test]
fn empty_text_gives_the_papers_values() {
    let c = Config::from_toml("", "empty").unwrap();
    assert_eq!(c.container.gap_mm, 40.0);
    assert_eq!(c.pistons.frequency_hz, 15.0);
    assert_eq!(c.run.frames, 10_000);
    assert_eq!(c.velocity.window_px, 30);
    assert_eq!(c.density.slice_px, 34.0);
}

#[test]
fn unknown_key_is_named_with_its_line() {
    let e = err("seed = 2\n[particles]\ncount = 10\nlenght_mm = 3.0\n");
    assert_eq!(e.key, "lenght_mm");
    assert_eq!(e.line, Some(4));
    assert!(e.to_string().starts_with("case.toml:4:"), "{e}");
}

#[test]
fn out_of_range_value_is_named_with_its_line() {
    let e = err("[particles]\ncount = 10\n\nrestitution = 1.5\n");
    assert_eq!(e.key, "particles.restitution");
    assert_eq!(e.line, Some(4));
    let e = err("[camera.front]\nwidth_px = 100\nshadow = 250\n");
    assert_eq!(e.key, "camera.front.shadow");
    assert_eq!(e.line, Some(3));
    let e = err("[pistons]\namplitude_mm = 25.0\n");
    assert_eq!(e.key, "pistons.amplitude_mm");
    let e = err("[particles]\nlength_mm = 0.5\n");
    assert_eq!(e.key, "particles.length_mm");
    let e = err("[walls.left]\nrestitution = 0.0\n");
    assert_eq!(e.key, "walls.left.restitution");
    assert_eq!(e.line, Some(2));
}

#[test]
fn wrong_type_is_located() {
    let e = err("[run]\nframes = \"many\"\n");
    assert_eq!(e.line, Some(2));
    let e = err("[run]\ndt_us = \"fast\"\n");
    assert!(e.message.contains("auto"), "{e}");
}

#[test]
fn initial_particles_must_match_count() {
    let text = "[particles]\ncount = 2\n[[initial.particles]]\nposition_mm = [0.0, 0.0, 0.0]\naxis = [1.0, 0.0, 0.0]\n";
    let e = err(text);
    assert_eq!(e.key, "particles.count");
    assert_eq!(e.line, Some(2));
    let text = "[particles]\ncount = 2\n[[initial.particles]]\nposition_mm = [0.0, 0.0, 0.0]\naxis = [1.0, 0.0, 0.0]\n[[initial.particles]]\nposition_mm = [5.0, 0.0, 0.0]\naxis = [0.0, 0.0, 0.0]\n";
    let e = err(text);
    assert_eq!(e.key, "initial.particles.1.axis");
    assert_eq!(e.line, Some(8));
}

#[test]
fn per_wall_override_applies_to_that_wall_only() {
    let c = Config::from_toml("[walls]\nrestitution = 0.8\n[walls.right]\nrestitution = 0.7\n", "w").unwrap();
    assert_eq!(c.walls.material(0).restitution, 0.8);
    assert_eq!(c.walls.material(1).restitution, 0.7);
    assert_eq!(c.walls.material(1).youngs_modulus_gpa, 6.0);
}

#[test]
fn pistons_follow_the_contract() {
    let mut c = Config::default();
    let g = c.geometry();
    let (x, v) = g.pistons(0.0);
    assert!((x[0] + 0.024).abs() < 1e-15 && (x[1] - 0.024).abs() < 1e-15);
    assert!(v[0].abs() < 1e-15);
    // frame 45 of 60: L = 40 mm, moving outward
    let (x, v) = g.pistons(45.0 / 900.0);
    assert!((x[1] - 0.020).abs() < 1e-12, "{x:?}");
    assert!(v[1] > 0.0 && v[0] < 0.0);
    c.pistons.mode = PistonMode::Parallel;
    let (x, v) = c.geometry().pistons(0.0);
    assert!((x[1] - x[0] - 0.040).abs() < 1e-15 && v[0] == v[1]);
    assert_eq!(frames_per_period(900.0, 15.0), Some(60));
    assert_eq!(frames_per_period(1000.0, 15.0), None);
    // the paper's frame n of 60 at other frame rates; frame 60 is the next period's 0
    assert_eq!([45, 15, 60].map(|n| crate::paper_phase(n, 60)), [45, 15, 0]);
    assert_eq!([45, 15, 35].map(|n| crate::paper_phase(n, 90)), [68, 23, 53]);
    assert_eq!(c.geometry().inner_region_m(), (-0.016, 0.016));
}

#[test]
fn path_or_text() {
    assert!(Config::from_path_or_text("[particles]\ncount = 5\n").is_ok());
    let e = Config::from_path_or_text("/no/such/config.toml").unwrap_err();
    assert!(e.to_string().contains("/no/such/config.toml"));
}

#[test]
fn overrides_apply_and_are_validated() {
    let c = Config::embedded_default();
    let o = c
        .with_overrides(&[
            "camera.bottom.noise_sigma=0".into(),
            "particles.count = 183".into(),
            "pistons.mode=fixed".into(),
        ])
        .unwrap();
    assert_eq!(o.camera.bottom.noise_sigma, 0.0);
    assert_eq!(o.particles.count, 183);
    assert_eq!(o.pistons.mode, PistonMode::Fixed);
    assert_eq!(o.camera.front, c.camera.front);
    let e = c.with_overrides(&["particles.restitution=3".into()]).unwrap_err();
    assert_eq!(e.key, "particles.restitution");
    let e = c.with_overrides(&["camera.bottom.zoom=2".into()]).unwrap_err();
    assert!(e.to_string().contains("zoom"), "{e}");
    assert!(c.with_overrides(&["seed".into()]).is_err());
}

fn set(sets: &[&str]) -> ConfigError {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Config::embedded_default().with_overrides(&sets).expect_err("override should be rejected")
}

#[test]
fn overrides_through_a_value_or_out_of_an_array_are_errors_citing_the_set() {
    let e = set(&["seed.x=1"]);
    assert_eq!((e.source_name.as_str(), e.line), ("--set seed.x=1", None));
    assert!(e.message.contains("`seed` is a value"), "{e}");
    let e = set(&["gravity.acceleration_m_s2.3=1"]);
    assert!(e.message.contains("array of 3"), "{e}");
    let c = Config::embedded_default().with_overrides(&["gravity.acceleration_m_s2.0=0.1".into()]).unwrap();
    assert_eq!(c.gravity.acceleration_m_s2, [0.1, 0.0, 0.0]);
}

#[test]
fn override_errors_cite_the_set_argument_not_a_merged_line() {
    let e = set(&["particles.count=10", "run.dt_us=-1"]);
    assert_eq!(e.to_string(), "--set run.dt_us=-1: `run.dt_us`: must be a positive number, got -1");
    let e = set(&["run.foo=1"]);
    assert!(e.source_name == "--set run.foo=1" && e.line.is_none(), "{e}");
    let e = set(&["run.frames=abc"]);
    assert!(e.source_name == "--set run.frames=abc" && e.line.is_none(), "{e}");
}

#[test]
fn limits_that_ran_degenerate_or_for_hours_are_errors() {
    for (text, key) in [
        ("[density]\nthreshold = 0\n", "density.threshold"),
        ("[density]\nthreshold = 255\n", "density.threshold"),
        ("[density]\nthreshold = 300\n", "density.threshold"),
        ("[density]\nslice_px = 100000\n", "density.slice_px"),
        ("[camera.bottom]\nwidth_px = 100000\n", "camera.bottom.width_px"),
        ("[velocity]\nwindow_px = 5000\n", "velocity.window_px"),
        ("[run]\nfps = 100.0\n", "run.fps"),
    ] {
        let e = err(text);
        assert_eq!(e.key, key, "{text}: {e}");
        assert_eq!(e.line, Some(2), "{text}: {e}");
    }
}

#[test]
fn windows_larger_than_the_image_and_a_threshold_above_the_background_warn() {
    let c = Config::from_toml(
        "[camera.front]\nwidth_px = 200\nheight_px = 100\npx_per_mm = 5.0\n[velocity]\nwindow_px = 150\n",
        "w",
    )
    .unwrap();
    let w = c.warnings();
    assert!(w.iter().any(|w| w.key == "velocity.window_px" && w.message.contains("camera.front")), "{w:?}");
    let c = Config::from_toml("[density]\nthreshold = 240\n", "w").unwrap();
    assert!(c.warnings().iter().any(|w| w.key == "density.threshold"));
    assert!(Config::embedded_default().warnings().is_empty());
}

#[test]
fn friction_defaults_to_zero_and_takes_per_wall_overrides() {
    let c = Config::from_toml("", "empty").unwrap();
    assert_eq!((c.particles.friction, c.walls.friction), (0.0, 0.0));
    let c =
        Config::from_toml("[particles]\nfriction = 0.3\n[walls]\nfriction = 0.2\n[walls.left]\nfriction = 0.5\n", "f")
            .unwrap();
    assert_eq!(c.particles.friction, 0.3);
    assert_eq!(c.walls.material(0).friction, 0.5);
    assert_eq!(c.walls.material(1).friction, 0.2);
}

#[test]
fn bad_friction_is_named_with_its_line() {
    let e = err("[particles]\ncount = 10\nfriction = -0.1\n");
    assert_eq!(e.key, "particles.friction");
    assert_eq!(e.line, Some(3));
    assert!(e.message.contains("≥ 0"), "{e}");
    let e = err("[walls]\nfriction = nan\n");
    assert_eq!(e.key, "walls.friction");
    let e = err("[walls.z_min]\nfriction = inf\n");
    assert_eq!(e.key, "walls.z_min.friction");
    assert_eq!(e.line, Some(2));
}

#[test]
fn phase_bins_of_whole_periods_are_frames_mod_p() {
    let b = PhaseBins::for_rate(900.0, 15.0).unwrap();
    assert_eq!(b, PhaseBins::whole(60));
    for k in [0, 1, 59, 60, 61, 119, 120, 1_000_003] {
        assert_eq!(b.of(k), (k / 60, k % 60), "frame {k}");
    }
    assert_eq!(b.frames_in(20), 1200);
    assert!((b.time_of(30, 900.0) - 30.0 / 900.0).abs() < 1e-15);
}

#[test]
fn phase_bins_of_footage_hold_frames_of_one_phase() {
    // 3.3258 frames per period (a real recording's drive): 3 bins, each a third of a period.
    let nu = 1.0 / 3.3258;
    let b = PhaseBins::for_rate(500.0, 500.0 * nu).unwrap();
    assert_eq!(b.bins, 3);
    assert!(!b.is_whole());
    let mut per_bin = [0usize; 3];
    for k in 0..100_000 {
        let (period, bin) = b.of(k);
        let phase = k as f64 * nu;
        assert_eq!(period, (phase + 1.0 / 6.0).floor() as usize, "frame {k}");
        // The frame's phase lies within half a bin of the bin's centre b/3.
        let off = (phase - period as f64 - bin as f64 / 3.0).abs();
        assert!(off <= 1.0 / 6.0 + 1e-9, "frame {k}: phase {phase}, bin {bin}");
        per_bin[bin] += 1;
    }
    // Equal phase widths get equal shares of the frames.
    assert!(per_bin.iter().all(|&n| (n as f64 / 100_000.0 - 1.0 / 3.0).abs() < 1e-3), "{per_bin:?}");
    assert_eq!(PhaseBins::for_rate(500.0, 600.0), None);
    assert_eq!(PhaseBins::for_rate(500.0, f64::NAN), None);
}
