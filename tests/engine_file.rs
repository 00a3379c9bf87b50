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

/// Why an engine file's text is refused, as the one line a user sees.
fn refusal(text: &str) -> String {
    EngineFile::parse(text, "test.toml")
        .expect_err("the text is refused")
        .to_string()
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

/// A name with a control character (TOML's `\e`, `\u0007`, …) is refused: it would go into
/// URDF, CSV headers and plot titles. Regression (found by the `engine_file` fuzz target).
#[test]
fn a_name_with_a_control_character_is_refused() {
    for escape in ["\\e", "\\u0007", "\\n", "\\u007F"] {
        let text = BUILTIN_ENGINE_TOML.replace(
            "name = \"thesis-appendix-a\"",
            &format!("name = \"thesis{escape}appendix-a\""),
        );
        let e = EngineFile::parse(&text, "named.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("named.toml") && e.contains("name") && e.contains("control character"),
            "{escape}: {e}"
        );
        assert!(!e.contains('\n'), "{e}");
    }
}

/// Valve heads larger together than the bore's area cannot fit in the cylinder head, and are
/// refused naming them. Regression (found by the `engine_numbers` fuzz target): the built-in
/// engine's 30 and 26 mm valve pairs in an 18 mm bore ran, the overlap's flows through areas
/// ten times the piston's past what the error control holds.
#[test]
fn valve_heads_that_do_not_fit_the_bore_are_refused() {
    let small = BUILTIN_ENGINE_TOML.replace("bore_m = 0.072 ", "bore_m = 0.018 ");
    let e = EngineFile::parse(&small, "small.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("small.toml: valves.exhaust.head_diameter_m:")
            && e.contains("2 × 0.03 m intake and 2 × 0.026 m exhaust")
            && e.contains("do not fit"),
        "{e}"
    );
    assert!(!e.contains('\n'), "{e}");
    // the heads' areas are 61% of the built-in bore's: 2·0.030² + 2·0.026² against 0.072²; the
    // bound is their sum, so a bore just wider than its square root passes, just narrower not
    let edge = (2.0f64 * 0.03 * 0.03 + 2.0 * 0.026 * 0.026).sqrt();
    for (bore, fits) in [(edge * 1.001, true), (edge * 0.999, false)] {
        let text = BUILTIN_ENGINE_TOML.replace("bore_m = 0.072 ", &format!("bore_m = {bore:?} "));
        assert_eq!(
            EngineFile::parse(&text, "edge.toml").is_ok(),
            fits,
            "{bore}"
        );
    }
    // one set of valves alone is bounded by its own heads
    let intake_only = BUILTIN_ENGINE_TOML
        .split("[valves.exhaust]")
        .next()
        .unwrap()
        .replace("bore_m = 0.072 ", "bore_m = 0.04 ");
    let e = refusal(&intake_only);
    assert!(
        e.contains("valves.intake.head_diameter_m") && e.contains("2 × 0.03 m intake valve heads"),
        "{e}"
    );
}

#[test]
fn name_defaults_to_the_file_stem() {
    let text = BUILTIN_ENGINE_TOML.replace("name = \"thesis-appendix-a\"", "");
    let parsed = EngineFile::parse(&text, "engines/my-engine.toml").unwrap();
    assert_eq!(parsed.name, "my-engine");
}

/// A lobe that would lift its valve further than the valve head is wide is refused (a lift
/// in mm where metres are meant, a rocker ratio too large), as is a rocker-ratio map with a
/// ratio outside (0, 5]; the built-in engine's 8.3 mm on 30 mm and 26 mm heads is far inside.
#[test]
fn a_valve_lift_wider_than_its_valve_or_a_bad_rocker_map_is_refused() {
    let refused = |from: &str, to: &str, needle: &str| {
        let text = BUILTIN_ENGINE_TOML.replacen(from, to, 1);
        assert_ne!(text, BUILTIN_ENGINE_TOML, "{from}");
        let e = refusal(&text);
        assert!(e.contains(needle) && !e.contains('\n'), "{e}");
    };
    refused(
        "max_lift_m = 0.0085",
        "max_lift_m = 0.031",
        "cams.intake.max_lift_m: opens the valve 30.80 mm (rocker ratio 1 × (lobe lift 31.000 mm − clearance 0.200 mm)), more than the 0.03 m valve head is wide",
    );
    // 5 × (8.5 − 0.25) mm = 41.25 mm on the 26 mm exhaust valve: each bound alone passes
    refused(
        "clearance_m = 0.00025",
        "clearance_m = 0.00025\nrocker_ratio = 5.0",
        "cams.exhaust.max_lift_m: opens the valve 41.25 mm",
    );
    // the largest ratio of a map counts: 3.7 × 8.3 mm = 30.71 mm on 30 mm
    refused(
        "clearance_m = 0.0002",
        "clearance_m = 0.0002\nrocker_rpm = [1000.0, 6000.0]\nrocker_ratio_map = [1.0, 3.7]",
        "cams.intake.max_lift_m: opens the valve 30.71 mm (rocker ratio 3.7",
    );
    let fits = BUILTIN_ENGINE_TOML.replacen(
        "clearance_m = 0.0002",
        "clearance_m = 0.0002\nrocker_rpm = [1000.0, 6000.0]\nrocker_ratio_map = [1.0, 3.6]",
        1,
    );
    EngineFile::parse(&fits, "fits.toml").unwrap(); // 3.6 × 8.3 = 29.88 mm
    for bad in ["-0.5", "0.0", "5.5"] {
        refused(
            "clearance_m = 0.0002",
            &format!("clearance_m = 0.0002\nrocker_rpm = [1000.0, 6000.0]\nrocker_ratio_map = [1.0, {bad}]"),
            &format!("cams.intake.rocker_ratio_map: holds {}: each ratio must be in (0, 5]", bad.parse::<f64>().unwrap()),
        );
    }
}

/// A syntax error names the line and column of the offending text, counted by hand here: the
/// value of `strokes` on the file's third line, after its 10 characters `strokes = `.
#[test]
fn a_syntax_error_names_its_line_and_column() {
    let text = "# a comment\nname = \"x\"\nstrokes = \"four\"\n";
    let e = EngineFile::parse(text, "x.toml").unwrap_err().to_string();
    assert!(e.starts_with("x.toml:3:11: "), "{e}");
    // and on the first line, at its first column
    let e = EngineFile::parse("strokes 4\n", "y.toml")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("y.toml:1:"), "{e}");
}

/// The crankcase volume at TDC: positive and at most 1e6 m³ (each bound alone), and large
/// enough that the pistons never sweep it to nothing.
#[test]
fn crankcase_volumes_out_of_bounds_are_refused_each_bound_alone() {
    let with = |v: &str| {
        BUILTIN_ENGINE_TOML.replace(
            "crankcase_volume_tdc_m3 = 0.004",
            &format!("crankcase_volume_tdc_m3 = {v}"),
        )
    };
    for bad in ["-0.004", "0.0", "2e6"] {
        let e = refusal(&with(bad));
        assert!(
            e.contains("crank.crankcase_volume_tdc_m3")
                && e.contains("must be greater than zero and at most 1e6 m³"),
            "{bad}: {e}"
        );
    }
    EngineFile::parse(&with("1e6"), "c.toml").unwrap();
    // the four pistons' displacements cancel at first order and add at second: together they
    // sweep 2·K²/L·A out of the crankcase at most (4.566e-5 m³ for Appendix A, K = 27 mm,
    // L = 130 mm, a 72 mm bore), so 1e-5 m³ goes to about −3.57e-5 m³ (the offset and the
    // fourth order, (K/L)²/4 ≈ 1%, aside)
    let e = refusal(&with("1e-5"));
    assert!(e.contains("0.00001 m³ is too small"), "{e}");
    let swept: f64 = e
        .split("crankcase volume to ")
        .nth(1)
        .and_then(|t| t.split(" m³").next())
        .unwrap()
        .parse()
        .unwrap();
    let (k, l, bore) = (0.027, 0.13, 0.072);
    let estimate = 1e-5 - 2.0 * k * k / l * std::f64::consts::PI / 4.0 * bore * bore;
    assert!(
        (swept - estimate).abs() < 0.03 * 4.566e-5,
        "{swept:e} against {estimate:e}"
    );
}

/// A mass or inertia the analytic crate refuses is reported under its engine-file key, the
/// offset that locks the mechanism under the rod length it outgrows.
#[test]
fn analytic_refusals_name_the_engine_file_key() {
    for (from, to, needle) in [
        (
            "piston_kg = 0.30",
            "piston_kg = -0.3",
            "masses.piston_kg: -0.3: must be greater than zero",
        ),
        (
            "rod_kg = 0.40",
            "rod_kg = -1.0",
            "masses.rod_kg: -1: must be greater than zero",
        ),
        (
            "rod_inertia_kg_m2 = 1.5e-3",
            "rod_inertia_kg_m2 = -1.0",
            "masses.rod_inertia_kg_m2: -1: must be greater than zero",
        ),
        (
            "crankshaft_inertia_kg_m2 = 1.0",
            "crankshaft_inertia_kg_m2 = 0.0",
            "masses.crankshaft_inertia_kg_m2: 0: must be greater than zero",
        ),
        (
            "crank_offset_m = 0.0",
            "crank_offset_m = 0.2",
            "crank.rod_length_m: 0.13: must exceed crank_radius + |total offset| = 0.222 m",
        ),
    ] {
        let text = BUILTIN_ENGINE_TOML.replacen(from, to, 1);
        assert_ne!(text, BUILTIN_ENGINE_TOML, "{from}");
        let file = EngineFile::parse(&text, "m.toml");
        // masses are checked when a command needs the cranktrain
        let e = match file {
            Err(e) => e.to_string(),
            Ok(f) => f.cranktrain("the test").unwrap_err().to_string(),
        };
        assert!(e.contains(needle), "{e}");
    }
}

/// The throttle's bounds each alone: a bore up to 1000 m (a typo's guard, 1000 itself taken),
/// a shaft of no width taken and a negative one refused.
#[test]
fn throttle_bounds_are_refused_each_alone() {
    let with = |from: &str, to: &str| BUILTIN_ENGINE_TOML.replacen(from, to, 1);
    let bore = |v: &str| with("bore_m = 0.050", &format!("bore_m = {v}"));
    let e = refusal(&bore("1000.5"));
    assert!(
        e.contains("throttle.bore_m: 1000.5: must not exceed 1000 m"),
        "{e}"
    );
    EngineFile::parse(&bore("1000.0"), "t.toml").unwrap();
    let shaft = |v: &str| {
        with(
            "shaft_diameter_m = 0.006",
            &format!("shaft_diameter_m = {v}"),
        )
    };
    let e = refusal(&shaft("-0.001"));
    assert!(
        e.contains("throttle.shaft_diameter_m: -0.001: must not be negative"),
        "{e}"
    );
    EngineFile::parse(&shaft("0.0"), "t.toml").unwrap();
}

/// Valves per cylinder: 1 to 16 (sixteen 9 mm intake heads fit the 72 mm bore beside the
/// two exhausts, 51% of its area), 0 and 17 refused.
#[test]
fn valve_counts_from_1_to_16_are_taken() {
    let with = |count: u32| {
        BUILTIN_ENGINE_TOML.replacen(
            "count_per_cylinder = 2\nhead_diameter_m = 0.030\ninner_seat_diameter_m = 0.026\nstem_diameter_m = 0.005",
            &format!("count_per_cylinder = {count}\nhead_diameter_m = 0.009\ninner_seat_diameter_m = 0.007\nstem_diameter_m = 0.002"),
            1,
        )
    };
    assert_ne!(with(2), BUILTIN_ENGINE_TOML);
    for count in [1, 16] {
        let file =
            EngineFile::parse(&with(count), "v.toml").unwrap_or_else(|e| panic!("{count}: {e}"));
        assert_eq!(file.intake_valves.unwrap().count_per_cylinder, count);
    }
    for count in [0, 17] {
        let e = refusal(&with(count));
        assert!(
            e.contains(&format!(
                "valves.intake.count_per_cylinder: {count}: must be between 1 and 16"
            )),
            "{e}"
        );
    }
}

/// A valve's stem and seat angle, each bound alone: a stem of no width taken and a negative
/// one refused; a seat angle strictly between 0° and 90°.
#[test]
fn valve_stem_and_seat_bounds_are_refused_each_alone() {
    let with = |from: &str, to: &str| BUILTIN_ENGINE_TOML.replacen(from, to, 1);
    let stem = |v: &str| with("stem_diameter_m = 0.005", &format!("stem_diameter_m = {v}"));
    EngineFile::parse(&stem("0.0"), "s.toml").unwrap();
    let e = refusal(&stem("-0.001"));
    assert!(
        e.contains("valves.intake.stem_diameter_m: -0.001 m: the stem must be at least 0"),
        "{e}"
    );
    let seat = |v: &str| with("seat_angle_deg = 45.0", &format!("seat_angle_deg = {v}"));
    let thirty = EngineFile::parse(&seat("30.0"), "s.toml").unwrap();
    assert!((thirty.intake_valves.unwrap().seat_angle - PI / 6.0).abs() < 1e-15);
    EngineFile::parse(&seat("89.9"), "s.toml").unwrap();
    EngineFile::parse(&seat("0.1"), "s.toml").unwrap();
    for bad in ["0.0", "90.0", "95.0", "-10.0"] {
        let e = refusal(&seat(bad));
        assert!(
            e.contains("valves.intake.seat_angle_deg")
                && e.contains("must be between 0 and 90 degrees"),
            "{bad}: {e}"
        );
    }
    // a head diameter must be a finite number, and positive
    let head = |v: &str| with("head_diameter_m = 0.030", &format!("head_diameter_m = {v}"));
    let e = refusal(&head("nan"));
    assert!(
        e.contains("valves.intake.head_diameter_m: must be a finite number, got NaN"),
        "{e}"
    );
    let e = refusal(&head("0.0"));
    assert!(
        e.contains("valves.intake.head_diameter_m: 0: must be greater than zero"),
        "{e}"
    );
}

/// A cam section's timing keys, each bound alone: the peak in [0, 720)°, the clearance at
/// least 0, the rocker ratio in (0, 5], the phasing and rocker maps given whole, their speeds
/// increasing, the phasing read in degrees and the speeds in rpm.
#[test]
fn cam_timing_keys_are_refused_each_bound_alone() {
    let with = |to: &str| {
        BUILTIN_ENGINE_TOML.replacen(
            "peak_crank_deg = 470.0\nclearance_m = 0.0002",
            &format!("peak_crank_deg = 470.0\nclearance_m = 0.0002\n{to}"),
            1,
        )
    };
    let peak = |v: &str| {
        BUILTIN_ENGINE_TOML.replacen(
            "peak_crank_deg = 470.0",
            &format!("peak_crank_deg = {v}"),
            1,
        )
    };
    let clearance = |v: &str| {
        BUILTIN_ENGINE_TOML.replacen("clearance_m = 0.0002", &format!("clearance_m = {v}"), 1)
    };
    assert_ne!(peak("1.0"), BUILTIN_ENGINE_TOML);
    assert_ne!(clearance("0.0"), BUILTIN_ENGINE_TOML);
    let refused = |text: String, needle: &str| {
        let e = refusal(&text);
        assert!(e.contains(needle), "{e}");
    };
    for ok in ["0.0", "719.9"] {
        EngineFile::parse(&peak(ok), "c.toml").unwrap_or_else(|e| panic!("{ok}: {e}"));
    }
    for bad in ["-1.0", "720.0"] {
        refused(peak(bad), "cams.intake.peak_crank_deg");
    }
    EngineFile::parse(&clearance("0.0"), "c.toml").unwrap();
    refused(
        clearance("-0.0001"),
        "cams.intake.clearance_m: -0.0001: must be at least 0",
    );
    EngineFile::parse(&with("rocker_ratio = 3.0"), "c.toml").unwrap();
    for bad in ["0.0", "5.01"] {
        refused(
            with(&format!("rocker_ratio = {bad}")),
            &format!(
                "cams.intake.rocker_ratio: {}: must be in (0, 5]",
                bad.parse::<f64>().unwrap()
            ),
        );
    }
    refused(
        with("phasing_rpm = [1000.0, 6000.0]"),
        "cams.intake.phasing_deg: give both phasing_rpm and phasing_deg, or neither",
    );
    refused(
        with("phasing_rpm = [6000.0, 1000.0]\nphasing_deg = [0.0, 10.0]"),
        "cams.intake.phasing_rpm: its speeds must increase",
    );
    let phased = EngineFile::parse(
        &with("phasing_rpm = [1000.0, 3000.0]\nphasing_deg = [0.0, 10.0]"),
        "c.toml",
    )
    .unwrap();
    let phasing = phased.intake_cam.unwrap().phasing;
    // halfway in speed (2000 rpm), halfway in advance: 5°
    assert!((phasing.at(2000.0 * PI / 30.0) - 5f64.to_radians()).abs() < 1e-15);
}

/// A name of spaces alone is no name.
#[test]
fn a_blank_name_is_refused() {
    for blank in ["", "   ", "\t"] {
        let text = BUILTIN_ENGINE_TOML.replace(
            "name = \"thesis-appendix-a\"",
            &format!("name = \"{blank}\""),
        );
        let e = refusal(&text);
        assert!(e.contains("name: must not be empty"), "{blank:?}: {e}");
    }
}

/// `--pitch-m` spaces an inline engine's cylinders that far apart along the crankshaft
/// (Appendix A's four at z = 0, −p, −2p, −3p), within (0, 10] m, and is refused where a
/// `[[cylinder]]` table places the cylinders itself.
#[test]
fn the_cylinder_pitch_spaces_an_inline_engine_within_its_bounds() {
    let file = EngineFile::builtin();
    assert_eq!(file.cylinder_count(), 4);
    for pitch in [0.09, 10.0] {
        let train = file.cranktrain_with_pitch("the test", Some(pitch)).unwrap();
        let z: Vec<f64> = train
            .engine()
            .placements()
            .iter()
            .map(|p| p.axial_position)
            .collect();
        // cylinder 1 at the front, the rest behind it (z = −(i − 1)·pitch)
        for (i, w) in z.windows(2).enumerate() {
            assert!((w[0] - w[1] - pitch).abs() < 1e-12, "{pitch}: {i}: {z:?}");
        }
    }
    let default = file.cranktrain_with_pitch("the test", None).unwrap();
    assert_eq!(
        default.engine(),
        file.cranktrain("the test").unwrap().engine()
    );
    for bad in [0.0, -0.09, 10.000001, f64::NAN, f64::INFINITY] {
        let e = file
            .cranktrain_with_pitch("the test", Some(bad))
            .unwrap_err();
        assert_eq!(e, format!("--pitch-m {bad}: must be in (0, 10] m"));
    }
    let placed = EngineFile::load("examples/engines/v8-crossplane.toml".as_ref()).unwrap();
    assert_eq!(placed.cylinder_count(), 8);
    let e = placed
        .cranktrain_with_pitch("the test", Some(0.1))
        .unwrap_err();
    assert!(e.contains("[[cylinder]] table"), "{e}");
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

// ---- The [[cylinder]] layout table ----

fn phases_deg(file: &EngineFile) -> Vec<f64> {
    file.phases
        .iter()
        .map(|p| (p.to_degrees() * 1e9).round() / 1e9)
        .collect()
}

#[test]
fn layout_examples_fire_as_their_sources_say() {
    let load = |name: &str| EngineFile::load(std::path::Path::new(name)).unwrap();
    // 90° V-twin: 450° then 270°
    let v2 = load("examples/engines/v-twin-90.toml");
    assert_eq!(phases_deg(&v2), [0.0, 450.0]);
    let p = v2.placements.as_ref().unwrap();
    assert!((p[1].bank_angle - p[0].bank_angle - PI / 2.0).abs() < 1e-12);
    // flat-four 1-3-2-4 at 180° each
    assert_eq!(
        phases_deg(&load("examples/engines/flat-four.toml")),
        [0.0, 360.0, 180.0, 540.0]
    );
    // crossplane V8 1-8-4-3-6-5-7-2 at 90° each
    let v8 = load("examples/engines/v8-crossplane.toml");
    let order = v8.firing_order.clone().unwrap();
    let p = phases_deg(&v8);
    for (k, cylinder) in order.iter().enumerate() {
        assert_eq!(p[(*cylinder - 1) as usize], 90.0 * k as f64, "{p:?}");
    }
    // the engine built from the file keeps the placements and reproduces the pins
    let e = v8.engine("test").unwrap();
    let pins: Vec<f64> = (0..8)
        .map(|i| (e.pin_angle(i).to_degrees() * 1e9).round() / 1e9)
        .collect();
    assert_eq!(pins, [0.0, 0.0, 90.0, 90.0, 270.0, 270.0, 180.0, 180.0]);
    assert_eq!(e.placements()[3].axial_position, -0.13526);
}

const V_TWIN: &str = r#"
strokes = 4
firing_order = [1, 2]
[crank]
crank_radius_m = 0.036
rod_length_m = 0.124
crank_offset_m = 0.0
pin_offset_m = 0.0
bore_m = 0.094
compression_ratio = 11.0
[[cylinder]]
bank_deg = -45.0
pin_deg = 0.0
z_m = 0.0
[[cylinder]]
bank_deg = 45.0
pin_deg = 0.0
z_m = -0.022
"#;

/// A cylinder's given phase is taken when it is one of the cylinder's TDCs to within 1e-9 rad
/// either side (the other bank's 90°, or 450°, written with a rounding's error above or below
/// it, the wrap of 360° included), and refused a millionth of a degree off.
#[test]
fn a_given_phase_within_rounding_of_a_tdc_is_taken_either_side() {
    let with_phase = |deg: &str| {
        V_TWIN
            .replace("firing_order = [1, 2]\n", "")
            .replace("z_m = 0.0\n", "z_m = 0.0\nphase_deg = 0.0\n")
            .replace(
                "z_m = -0.022\n",
                &format!("z_m = -0.022\nphase_deg = {deg}\n"),
            )
    };
    for deg in [
        "90.0",
        "450.0",
        "90.0000000001",
        "89.9999999999",
        "449.9999999999",
        "450.0000000001",
    ] {
        EngineFile::parse(&with_phase(deg), "v2.toml").unwrap_or_else(|e| panic!("{deg}: {e}"));
    }
    for deg in ["90.000001", "89.999999", "449.999999"] {
        let e = refusal(&with_phase(deg));
        assert!(
            e.contains("disagrees with the bank and pin angles"),
            "{deg}: {e}"
        );
    }
}

#[test]
fn explicit_layout_phases_equal_the_derived_ones() {
    let derived = EngineFile::parse(V_TWIN, "v2.toml").unwrap();
    let given = V_TWIN
        .replace("firing_order = [1, 2]\n", "")
        .replace("z_m = 0.0\n", "z_m = 0.0\nphase_deg = 0.0\n")
        .replace("z_m = -0.022\n", "z_m = -0.022\nphase_deg = 450.0\n");
    let given = EngineFile::parse(&given, "v2.toml").unwrap();
    assert_eq!(given.phases, derived.phases);
    // phases alone fix the pins
    let no_pins = V_TWIN
        .replace("firing_order = [1, 2]\n", "")
        .replace("pin_deg = 0.0\nz_m = 0.0\n", "z_m = 0.0\nphase_deg = 0.0\n")
        .replace(
            "pin_deg = 0.0\nz_m = -0.022\n",
            "z_m = -0.022\nphase_deg = 450.0\n",
        );
    let no_pins = EngineFile::parse(&no_pins, "v2.toml").unwrap();
    assert!(no_pins.engine("t").is_err(), "no [masses]");
    assert_eq!(no_pins.phases, derived.phases);
}

#[test]
fn bad_layouts_are_refused_with_the_key_and_the_reason() {
    let cases: Vec<(String, &str)> = vec![
        (V_TWIN.replace("z_m = -0.022\n", ""), "missing field `z_m`"),
        (
            V_TWIN.replace("pin_deg = 0.0\nz_m = -0.022", "z_m = -0.022"),
            "cylinder[2].pin_deg: missing: give pin_deg for every cylinder or for none",
        ),
        (
            V_TWIN.replace("firing_order = [1, 2]", "firing_order = [1, 2, 3]"),
            "firing_order: lists 3 cylinders; the [[cylinder]] table has 2",
        ),
        (
            V_TWIN.replace("firing_order = [1, 2]", "phases_deg = [0, 450]"),
            "phases_deg: with a [[cylinder]] table give each cylinder's phase_deg instead",
        ),
        (
            V_TWIN.replace("firing_order = [1, 2]\n", ""),
            "firing_order: missing: a four-stroke cylinder fires at one of its two TDCs",
        ),
        (
            V_TWIN.replace("z_m = -0.022\n", "z_m = -0.022\nphase_deg = 400.0\n"),
            "cylinder[1].phase_deg: missing: give phase_deg for every cylinder or for none",
        ),
        (
            V_TWIN
                .replace("z_m = 0.0\n", "z_m = 0.0\nphase_deg = 0.0\n")
                .replace("z_m = -0.022\n", "z_m = -0.022\nphase_deg = 450.0\n"),
            "firing_order: give either firing_order or each cylinder's phase_deg, not both",
        ),
        (
            V_TWIN
                .replace("firing_order = [1, 2]\n", "")
                .replace("z_m = 0.0\n", "z_m = 0.0\nphase_deg = 0.0\n")
                .replace("z_m = -0.022\n", "z_m = -0.022\nphase_deg = 400.0\n"),
            "cylinder[2].phase_deg: 400° disagrees with the bank and pin angles, which put this cylinder's TDC at 90° (mod 360°)",
        ),
        (
            V_TWIN.replace("bank_deg = 45.0", "bank_deg = nan"),
            "cylinder[2].bank_deg: NaN is not a finite number",
        ),
        (
            V_TWIN.replace("bank_deg = 45.0", "bank_deg = 400.0"),
            "cylinder[2].bank_deg: 400° is outside [−360°, 360°]",
        ),
        (
            V_TWIN.replace("z_m = -0.022", "z_m = 11.0"),
            "cylinder[2].z_m: 11 m is more than 10 m from the origin",
        ),
        (
            V_TWIN.replace("pin_deg = 0.0\nz_m = 0.0\n", "pin_deg = 0.0\nz_m = 0.0\nbore_m = 1.0\n"),
            "unknown field `bore_m`",
        ),
        (
            V_TWIN.replace("firing_order = [1, 2]", "firing_order = [2, 1]"),
            "firing_order: [2, 1] must begin with cylinder 1",
        ),
    ];
    for (text, expected) in cases {
        let e = EngineFile::parse(&text, "layout.toml")
            .expect_err(expected)
            .to_string();
        assert!(e.contains(expected), "{e}\n  expected: {expected}");
        assert!(e.starts_with("layout.toml"), "{e}");
        assert!(!e.contains('\n'), "{e}");
    }
    // four upright cylinders whose TDCs fall at 0, 300, 200, 100°: no choice of TDCs fires
    // them 1-2-3-4 within one cycle
    let mut four = String::from(
        "strokes = 4\nfiring_order = [1, 2, 3, 4]\n[crank]\ncrank_radius_m = 0.036\n\
         rod_length_m = 0.124\ncrank_offset_m = 0.0\npin_offset_m = 0.0\nbore_m = 0.094\n\
         compression_ratio = 11.0\n",
    );
    for (i, pin) in [0.0, 60.0, 160.0, 260.0].iter().enumerate() {
        four += &format!("[[cylinder]]\npin_deg = {pin}\nz_m = {}\n", -0.1 * i as f64);
    }
    let e = refusal(&four);
    assert!(
        e.contains("firing_order: [1, 2, 3, 4] cannot be fired by this layout"),
        "{e}"
    );
    // a two-stroke fires at every TDC: 1-3-2 cannot follow TDCs at 0, 120, 240°
    let two = four
        .replace("strokes = 4", "strokes = 2")
        .replace("firing_order = [1, 2, 3, 4]", "firing_order = [1, 3, 2, 4]")
        .replace("pin_deg = 60", "pin_deg = 240")
        .replace("pin_deg = 160", "pin_deg = 120")
        .replace("pin_deg = 260", "pin_deg = 0.5");
    let e = refusal(&two);
    assert!(e.contains("a two-stroke fires at every TDC"), "{e}");
}

proptest! {
    #![proptest_config(config(256))]

    /// Any layout table either parses, with phases that fire in the given order at the
    /// cylinders' own TDCs, or is refused with one line; never a panic.
    #[test]
    fn any_layout_parses_to_a_consistent_engine_or_is_refused(
        cylinders in proptest::collection::vec((-400.0f64..400.0, -400.0f64..400.0), 1..9),
        shuffle in proptest::collection::vec(0usize..100, 8),
        two_stroke in any::<bool>(),
    ) {
        let n = cylinders.len();
        let mut order: Vec<i64> = (2..=n as i64).collect();
        let len = order.len();
        for (i, s) in shuffle.iter().enumerate().take(len) {
            order.swap(i % len, s % len);
        }
        order.insert(0, 1);
        let mut text = format!(
            "strokes = {}\nfiring_order = {order:?}\n[crank]\ncrank_radius_m = 0.036\n\
             rod_length_m = 0.124\ncrank_offset_m = 0.0\npin_offset_m = 0.0\nbore_m = 0.094\n\
             compression_ratio = 11.0\n",
            if two_stroke { 2 } else { 4 }
        );
        for (i, (bank, pin)) in cylinders.iter().enumerate() {
            text += &format!("[[cylinder]]\nbank_deg = {bank}\npin_deg = {pin}\nz_m = {}\n", -0.1 * i as f64);
        }
        match EngineFile::parse(&text, "random.toml") {
            Err(e) => prop_assert!(!e.to_string().contains('\n')),
            Ok(file) => {
                let p = &file.phases;
                for w in order.windows(2) {
                    prop_assert!(p[(w[1] - 1) as usize] >= p[(w[0] - 1) as usize]);
                }
                for (i, (bank, pin)) in cylinders.iter().enumerate() {
                    let tdc = ((bank - cylinders[0].0) - (pin - cylinders[0].1)).to_radians();
                    let d = (p[i] - tdc).rem_euclid(2.0 * PI);
                    prop_assert!(d.min(2.0 * PI - d) < 1e-9, "cylinder {}: {} vs {}", i + 1, p[i], tdc);
                }
            }
        }
    }
}

/// `[valves.*] discharge`: C_D against lift over head diameter, as (L/D, C_D) pairs; a table
/// that is not one (too short, L/D not rising, C_D beyond 1) is refused naming the key.
#[test]
fn valve_discharge_tables_parse_or_are_refused() {
    let with = |table: &str| {
        // the header's own comment moves to a line of its own
        BUILTIN_ENGINE_TOML.replacen(
            "[valves.intake]",
            &format!("[valves.intake]\ndischarge = {table}\n#"),
            1,
        )
    };
    let file = EngineFile::parse(&with("[[0.0, 0.3], [0.25, 0.7]]"), "cd.toml").unwrap();
    assert_eq!(
        file.intake_valves.unwrap().discharge,
        Some(vec![(0.0, 0.3), (0.25, 0.7)])
    );
    assert_eq!(file.exhaust_valves.unwrap().discharge, None);
    for bad in [
        "[[0.0, 0.3]]",
        "[[0.1, 0.3], [0.1, 0.5]]",
        "[[0.0, 0.3], [0.2, 1.5]]",
    ] {
        let e = refusal(&with(bad));
        assert!(e.contains("valves.intake.discharge"), "{e}");
        assert!(!e.contains('\n'), "{e}");
    }
}

/// The `[manifolds]` section: the volumes the whole engine's cycle model breathes through,
/// parsed in SI units, absent by default, and each value outside the flags' ranges refused
/// naming its key, as is a tailpipe without an exhaust volume and an unknown key.
#[test]
fn manifold_volumes_parse_or_are_refused() {
    assert_eq!(EngineFile::builtin().manifolds, None);
    let with = |section: &str| format!("{BUILTIN_ENGINE_TOML}\n[manifolds]\n{section}\n");
    let file = EngineFile::parse(
        &with("intake_volume_m3 = 0.003\nexhaust_volume_m3 = 0.0025\ntailpipe_area_m2 = 0.0012"),
        "m.toml",
    )
    .unwrap();
    let m = file.manifolds.unwrap();
    assert_eq!(m.intake_volume, Some(0.003));
    assert_eq!(m.exhaust, Some((0.0025, Some(0.0012))));
    let only_intake = EngineFile::parse(&with("intake_volume_m3 = 0.003"), "m.toml").unwrap();
    assert_eq!(only_intake.manifolds.unwrap().exhaust, None);
    for (bad, key) in [
        ("intake_volume_m3 = -0.003", "manifolds.intake_volume_m3"),
        ("intake_volume_m3 = 2.0", "manifolds.intake_volume_m3"),
        ("intake_volume_m3 = nan", "manifolds.intake_volume_m3"),
        ("exhaust_volume_m3 = 0.0", "manifolds.exhaust_volume_m3"),
        (
            "exhaust_volume_m3 = 0.003\ntailpipe_area_m2 = inf",
            "manifolds.tailpipe_area_m2",
        ),
        ("tailpipe_area_m2 = 0.001", "manifolds.exhaust_volume_m3"),
        ("plenum_m3 = 0.003", "plenum_m3"),
    ] {
        let e = refusal(&with(bad));
        assert!(e.contains(key) && !e.contains('\n'), "{bad}: {e}");
    }
}
