//! The engine file parser: the sample files, the built-in engine, and fuzzing by property
//! (any text and any value either parses to a valid engine or is rejected — never a panic).

use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use std::f64::consts::PI;
use vengine::engine_file::{EngineFile, EngineFileError, BUILTIN_ENGINE_TOML};

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/proptest-regressions/engine-file.txt"
        )))),
        ..ProptestConfig::default()
    }
}

#[test]
fn builtin_engine_is_appendix_a() {
    let builtin = EngineFile::builtin();
    let file = EngineFile::load("examples/engines/appendix-a.toml".as_ref()).unwrap();
    assert_eq!(builtin.crank, file.crank);
    assert_eq!(builtin.masses, file.masses);
    assert_eq!(builtin.phases, file.phases);
    assert_eq!(builtin.name, "thesis-appendix-a");
    let c = builtin.crank;
    assert_eq!((c.crank_radius, c.rod_length, c.bore), (0.027, 0.13, 0.072));
    assert_eq!(c.crank_offset + c.pin_offset, -0.005);
    assert_eq!(c.compression_ratio, 10.0);
    assert_eq!(c.crankcase_volume_tdc, Some(0.004));
    let degrees: Vec<f64> = builtin
        .phases
        .iter()
        .map(|p| (p * 180.0 / PI).round())
        .collect();
    assert_eq!(degrees, [0.0, 540.0, 180.0, 360.0]);
    let t = builtin.throttle.unwrap();
    assert_eq!((t.bore, t.shaft_diameter), (0.050, 0.006));
    assert!((t.closed_angle - 4f64.to_radians()).abs() < 1e-15);
    let i = builtin.intake_valves.unwrap();
    let e = builtin.exhaust_valves.unwrap();
    assert_eq!(
        (i.count_per_cylinder, i.head_diameter, i.inner_seat_diameter),
        (2, 0.030, 0.026)
    );
    assert_eq!(
        (e.count_per_cylinder, e.head_diameter, e.inner_seat_diameter),
        (2, 0.026, 0.022)
    );
}

#[test]
fn every_sample_engine_loads() {
    let mut seen = 0;
    for entry in std::fs::read_dir("examples/engines").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let file = EngineFile::load(&path).unwrap_or_else(|e| panic!("{e}"));
            file.engine("test").unwrap();
            seen += 1;
        }
    }
    assert!(seen >= 2);
}

#[test]
fn explicit_phases_equal_the_firing_order() {
    let text = BUILTIN_ENGINE_TOML.replace(
        "firing_order = [1, 3, 4, 2]",
        "phases_deg = [0, 540, 180, 360]",
    );
    let a = EngineFile::parse(&text, "phases.toml").unwrap();
    let b = EngineFile::builtin();
    for (x, y) in a.phases.iter().zip(&b.phases) {
        assert!((x - y).abs() < 1e-12);
    }
    assert_eq!(a.firing_order, None);
}

#[test]
fn integer_literals_are_accepted_for_real_values() {
    let text = BUILTIN_ENGINE_TOML.replace("compression_ratio = 10.0", "compression_ratio = 10");
    let parsed = EngineFile::parse(&text, "int.toml").unwrap();
    assert_eq!(parsed.crank.compression_ratio, 10.0);
}

#[test]
fn name_defaults_to_the_file_stem() {
    let text = BUILTIN_ENGINE_TOML.replace("name = \"thesis-appendix-a\"", "");
    let parsed = EngineFile::parse(&text, "engines/my-engine.toml").unwrap();
    assert_eq!(parsed.name, "my-engine");
}

const KEYS: [&str; 15] = [
    "crank_radius_m = 0.027",
    "rod_length_m = 0.13",
    "crank_offset_m = 0.0",
    "pin_offset_m = -0.005",
    "bore_m = 0.072",
    "compression_ratio = 10.0",
    "crankcase_volume_tdc_m3 = 0.004",
    "piston_kg = 0.30",
    "rod_kg = 0.40",
    "rod_cg_from_big_end_m = 0.040",
    "rod_inertia_kg_m2 = 1.5e-3",
    "crankshaft_inertia_kg_m2 = 1.0",
    "bore_m = 0.050",
    "shaft_diameter_m = 0.006",
    "closed_angle_deg = 4.0",
];

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        (-1.0f64..1.0).prop_map(|v| format!("{v:?}")),
        (-1e3f64..1e3).prop_map(|v| format!("{v:?}")),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("0.0".to_string()),
        Just("1e308".to_string()),
        Just("-1e-308".to_string()),
        Just("\"text\"".to_string()),
        Just("[1, 2]".to_string()),
        Just("true".to_string()),
    ]
}

proptest! {
    #![proptest_config(config(2000))]

    /// Any value in any key: a clean rejection, or an engine whose every check holds.
    #[test]
    fn any_value_in_any_key_is_rejected_or_valid(key in 0..KEYS.len(), v in value()) {
        let line = KEYS[key];
        let name = line.split(" = ").next().unwrap();
        let text = BUILTIN_ENGINE_TOML.replacen(line, &format!("{name} = {v}"), 1);
        match EngineFile::parse(&text, "fuzz.toml") {
            Ok(file) => {
                let engine = file.engine("test").unwrap();
                let m = engine.mechanism();
                prop_assert!(m.stroke().is_finite() && m.stroke() > 0.0);
                prop_assert!(file.crank.rod_length > file.crank.crank_radius);
                let s = engine.evaluate_cylinder(0, 1.0, 100.0, 0.0);
                prop_assert!(s.piston_acceleration.is_finite() && s.rod_angle.is_finite());
            }
            Err(e) => {
                let message = e.to_string();
                prop_assert!(message.starts_with("fuzz.toml"), "{message}");
                prop_assert!(!message.contains('\n'), "one line: {message}");
                if let EngineFileError::Invalid { key, .. } = &e {
                    prop_assert!(!key.is_empty());
                }
            }
        }
    }

    /// Arbitrary text never panics the parser, and errors stay on one line.
    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,300}") {
        if let Err(e) = EngineFile::parse(&text, "noise.toml") {
            prop_assert!(!e.to_string().contains('\n'));
        }
    }

    /// Byte-level damage to the real file: truncation and character replacement.
    #[test]
    fn damaged_files_never_panic(cut in 0usize..2000, at in 0usize..2000, c in any::<char>()) {
        let mut text: String = BUILTIN_ENGINE_TOML.chars().take(cut).collect();
        if at < text.chars().count() {
            text = text.chars().enumerate().map(|(i, x)| if i == at { c } else { x }).collect();
        }
        if let Err(e) = EngineFile::parse(&text, "damaged.toml") {
            prop_assert!(!e.to_string().contains('\n'));
        }
    }
}
