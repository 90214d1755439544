//! Property tests of the configuration parser: random TOML made of the schema's own tables,
//! keys and awkward values, and random `--set key=value` overrides, never panic; an override
//! error always cites the `--set` argument (never a line of the merged TOML), and whatever is
//! accepted validates again from its own TOML.

use config::Config;
use proptest::prelude::*;

const TABLES: &[&str] = &[
    "container",
    "pistons",
    "particles",
    "walls",
    "walls.left",
    "gravity",
    "run",
    "camera.bottom",
    "camera.front",
    "density",
    "velocity",
    "[initial.particles]",
    "nosuch",
];
const KEYS: &[&str] = &[
    "seed",
    "count",
    "length_mm",
    "diameter_mm",
    "gap_mm",
    "width_mm",
    "height_mm",
    "amplitude_mm",
    "frequency_hz",
    "mode",
    "phase_deg",
    "restitution",
    "poisson_ratio",
    "youngs_modulus_gpa",
    "acceleration_m_s2",
    "dt_us",
    "frames",
    "fps",
    "warmup_periods",
    "width_px",
    "height_px",
    "px_per_mm",
    "background",
    "shadow",
    "bit_depth",
    "threshold",
    "slice_px",
    "window_px",
    "max_level",
    "block_size",
    "dense_search_px",
    "position_mm",
    "axis",
    "x",
    "0",
];
const VALUES: &[&str] = &[
    "0",
    "1",
    "-1",
    "3",
    "255",
    "300",
    "100000",
    "18446744073709551615",
    "1e308",
    "-1e-308",
    "nan",
    "inf",
    "-inf",
    "0.5",
    "20.0",
    "\"auto\"",
    "\"otsu\"",
    "\"fixed\"",
    "\"x\"",
    "true",
    "[]",
    "[1, 2]",
    "[0.0, 0.0, -9.81]",
    "[nan, 1, 2]",
    "{ a = 1 }",
    "[[1]]",
    "1979-05-27",
    "\"\"",
];

fn pick(list: &'static [&'static str]) -> impl Strategy<Value = &'static str> {
    prop::sample::select(list)
}

/// A table header, a key with a value, or printable junk.
fn line() -> impl Strategy<Value = String> {
    prop_oneof![
        pick(TABLES).prop_map(|t| format!("[{t}]")),
        (pick(KEYS), pick(VALUES)).prop_map(|(k, v)| format!("{k} = {v}")),
        prop::collection::vec(any::<char>(), 0..20).prop_map(|c| c.into_iter().collect()),
    ]
}

/// A dotted key of one to four parts: tables, keys, indices and empty parts.
fn key() -> impl Strategy<Value = String> {
    prop::collection::vec(prop_oneof![pick(TABLES), pick(KEYS), Just(""), Just("9")], 1..5)
        .prop_map(|parts| parts.join("."))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn any_text_is_a_config_or_an_error(lines in prop::collection::vec(line(), 0..14)) {
        let text = lines.join("\n");
        if let Ok(c) = Config::from_toml(&text, "fuzz.toml") {
            prop_assert!(Config::from_toml(&c.to_toml(), "resolved").is_ok());
            let _ = c.warnings();
        }
    }

    #[test]
    fn any_override_is_applied_or_cited(sets in prop::collection::vec((key(), pick(VALUES)), 1..4)) {
        let sets: Vec<String> = sets.into_iter().map(|(k, v)| format!("{k}={v}")).collect();
        match Config::embedded_default().with_overrides(&sets) {
            Ok(c) => prop_assert!(Config::from_toml(&c.to_toml(), "resolved").is_ok()),
            Err(e) => prop_assert!(e.line.is_none() && e.source_name.starts_with("--set "), "{}", e),
        }
    }
}
