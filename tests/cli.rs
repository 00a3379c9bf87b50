//! The command line as a user runs it: outputs, and every rejection path of the engine file
//! and the flags (one-line message, non-zero exit, never a panic).

use std::path::PathBuf;
use std::process::{Command, Output};

#[path = "support/dcm.rs"]
mod dcm;
use dcm::read_dcm;

fn vengine(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vengine"))
        .args(args)
        .output()
        .expect("the vengine binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

/// The standard output of a run that must succeed (its stderr shown if it does not).
fn succeeded(args: &[&str]) -> String {
    let o = vengine(args);
    assert!(o.status.success(), "{}", stderr(&o));
    stdout(&o)
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

/// Writes `text` to a fresh engine file under the test's scratch directory.
fn engine_file(name: &str, text: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-engines");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

const TABLE_4_1: &str = "examples/engines/table-4-1.toml";

fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let index = header
        .iter()
        .position(|h| *h == name)
        .expect("column exists");
    lines
        .map(|l| l.split(',').nth(index).unwrap().parse::<f64>().unwrap())
        .collect()
}

#[test]
fn table_4_1_at_9000_rpm_has_720_rows_and_the_offset_stroke() {
    let o = vengine(&[
        "kinematics",
        "--engine",
        TABLE_4_1,
        "--rpm",
        "9000",
        "--step-deg",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    assert_eq!(csv.lines().count(), 721, "header + 720 rows");
    let x = column(&csv, "x_m");
    let largest = x.iter().cloned().fold(f64::MIN, f64::max);
    // √(0.157² − 0.005²) − √(0.103² − 0.005²) = 0.0540418 m, not 2K = 0.054 m
    assert!((largest - 0.0540418).abs() < 1e-6, "largest x_m {largest}");
    assert!((largest - 0.054).abs() > 1e-5);
    let theta = column(&csv, "theta_deg");
    assert_eq!(theta[0], 0.0);
    assert_eq!(theta[719], 719.0);
}

#[test]
fn kinematics_header_is_the_contract() {
    let o = vengine(&["kinematics", "--rpm", "3000"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let header = stdout(&o).lines().next().unwrap().to_string();
    assert_eq!(
        header,
        "theta_deg,psi_deg,x_m,v_m_s,a_m_s2,volume_m3,dvolume_m3_s,d2volume_m3_s2,area_m2,\
         rod_cg_x_m,rod_cg_y_m,rod_cg_vx_m_s,rod_cg_vy_m_s,rod_cg_ax_m_s2,rod_cg_ay_m_s2,\
         rod_angle_rad,rod_omega_rad_s,rod_alpha_rad_s2"
    );
}

#[test]
fn each_cylinder_of_the_builtin_engine_is_at_tdc_at_its_phase() {
    // Appendix A, 1-3-4-2: phases 0, 540, 180, 360°.
    for (cylinder, phase) in [("1", 0usize), ("2", 540), ("3", 180), ("4", 360)] {
        let o = vengine(&["kinematics", "--rpm", "2000", "--cylinder", cylinder]);
        assert!(o.status.success(), "{}", stderr(&o));
        let x = column(&stdout(&o), "x_m");
        assert_eq!(x.len(), 720);
        assert!(
            x[phase].abs() < 1e-12,
            "cylinder {cylinder} x at {phase}° = {}",
            x[phase]
        );
        let smallest = x.iter().cloned().fold(f64::MAX, f64::min);
        assert_eq!(smallest, x[phase]);
    }
}

/// A table longer than the block the kinematics are evaluated in (4096 angles) is one table:
/// every row of a 0.1° table (7200 rows, two blocks) at an even index is the 0.2° table's row
/// (3600 rows, one block) at half that index, a cylinder with a phase and an acceleration
/// given: measured within 2.4e-15 of each column's largest value, held to 1e-13.
#[test]
fn a_kinematics_table_longer_than_a_block_is_one_table() {
    let run = |step: &str| {
        succeeded(&[
            "kinematics",
            "--rpm",
            "3000",
            "--alpha",
            "800",
            "--cylinder",
            "3",
            "--step-deg",
            step,
        ])
    };
    let (fine, coarse) = (run("0.1"), run("0.2"));
    let header: Vec<String> = fine
        .lines()
        .next()
        .unwrap()
        .split(',')
        .map(String::from)
        .collect();
    for name in &header {
        let (f, c) = (column(&fine, name), column(&coarse, name));
        assert_eq!((f.len(), c.len()), (7200, 3600), "{name}");
        let scale = c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (k, value) in c.iter().enumerate() {
            let mut difference = (f[2 * k] - value).abs();
            if name == "psi_deg" {
                difference = difference.min(360.0 - difference);
            }
            assert!(
                difference <= 1e-13 * scale,
                "{name} at row {k}: {} against {value}",
                f[2 * k]
            );
        }
    }
}

#[test]
fn output_file_and_two_stroke_rows() {
    let engine = engine_file(
        "two-stroke",
        &std::fs::read_to_string(TABLE_4_1)
            .unwrap()
            .replace("strokes = 4", "strokes = 2"),
    );
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("two-stroke.csv");
    let o = vengine(&[
        "kinematics",
        "--engine",
        engine.to_str().unwrap(),
        "--rpm",
        "6000",
        "--step-deg",
        "0.5",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty());
    let csv = std::fs::read_to_string(&out).unwrap();
    assert_eq!(csv.lines().count(), 1 + 720, "360° in 0.5° steps");
}

/// Expects a rejection: non-zero exit, one line on stderr holding every `needles`, no panic.
fn rejected(o: &Output, needles: &[&str]) {
    let err = stderr(o);
    assert!(!o.status.success(), "accepted; stderr: {err}");
    assert!(!err.contains("panicked"), "panic: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(err.starts_with("vengine: error: "), "{err}");
    for needle in needles {
        assert!(err.contains(needle), "'{needle}' missing from: {err}");
    }
    assert!(o.stdout.is_empty(), "no partial table on error");
}

fn base() -> String {
    std::fs::read_to_string("examples/engines/appendix-a.toml").unwrap()
}

#[test]
fn engine_file_rejections_name_file_key_and_reason() {
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        ("unknown-top", base().replace("strokes = 4", "strokes = 4\ncolour = \"red\""), vec!["unknown field `colour`", ":12:1:"]),
        ("unknown-crank", base().replace("bore_m = 0.072", "bore_m = 0.072\ncrank_radus_m = 1.0"), vec!["unknown field `crank_radus_m`"]),
        ("missing-crank-key", base().replace("rod_length_m = 0.13", ""), vec!["rod_length_m"]),
        ("missing-crank", "name = \"x\"\nstrokes = 4\nfiring_order = [1]\n".to_string(), vec!["crank"]),
        ("wrong-type", base().replace("bore_m = 0.072", "bore_m = \"big\""), vec!["invalid type"]),
        ("not-toml", "this is [not toml".to_string(), vec![":1:"]),
        ("nan", base().replace("crank_radius_m = 0.027", "crank_radius_m = nan"), vec!["crank.crank_radius_m", "finite"]),
        ("inf", base().replace("rod_length_m = 0.13", "rod_length_m = inf"), vec!["crank.rod_length_m", "finite"]),
        ("neg-inf", base().replace("pin_offset_m = -0.005", "pin_offset_m = -inf"), vec!["crank.pin_offset_m", "finite"]),
        ("nan-mass", base().replace("piston_kg = 0.30", "piston_kg = nan"), vec!["masses.piston_kg", "finite"]),
        // Regression (found by the engine-file property test): 1e308 overflowed (L + K)².
        ("huge-rod", base().replace("rod_length_m = 0.13", "rod_length_m = 1e308"), vec!["crank.rod_length_m", "between"]),
        ("huge-mass", base().replace("piston_kg = 0.30", "piston_kg = 1e300"), vec!["masses.piston_kg", "exceed"]),
        ("locked", base().replace("rod_length_m = 0.13", "rod_length_m = 0.031"), vec!["crank.rod_length_m", "locks"]),
        ("locked-by-offset", base().replace("crank_offset_m = 0.0", "crank_offset_m = -0.1"), vec!["crank.rod_length_m", "locks"]),
        ("r-one", base().replace("compression_ratio = 10.0", "compression_ratio = 1.0"), vec!["crank.compression_ratio", "greater than 1"]),
        ("r-below", base().replace("compression_ratio = 10.0", "compression_ratio = 0.5"), vec!["crank.compression_ratio"]),
        ("k-zero", base().replace("crank_radius_m = 0.027", "crank_radius_m = 0.0"), vec!["crank.crank_radius_m", "greater than zero"]),
        ("bore-neg", base().replace("bore_m = 0.072", "bore_m = -0.072"), vec!["crank.bore_m"]),
        ("mass-neg", base().replace("rod_kg = 0.40", "rod_kg = -0.40"), vec!["masses.rod_kg", "greater than zero"]),
        ("inertia-zero", base().replace("rod_inertia_kg_m2 = 1.5e-3", "rod_inertia_kg_m2 = 0.0"), vec!["masses.rod_inertia_kg_m2"]),
        ("crank-inertia-neg", base().replace("crankshaft_inertia_kg_m2 = 1.0", "crankshaft_inertia_kg_m2 = -1.0"), vec!["masses.crankshaft_inertia_kg_m2"]),
        ("cg-off-rod", base().replace("rod_cg_from_big_end_m = 0.040", "rod_cg_from_big_end_m = 0.2"), vec!["masses.rod_cg_from_big_end_m", "on the rod"]),
        ("cg-neg", base().replace("rod_cg_from_big_end_m = 0.040", "rod_cg_from_big_end_m = -0.01"), vec!["masses.rod_cg_from_big_end_m"]),
        ("fo-dup", base().replace("[1, 3, 4, 2]", "[1, 3, 3, 2]"), vec!["firing_order", "appears twice"]),
        ("fo-range", base().replace("[1, 3, 4, 2]", "[1, 3, 5, 2]"), vec!["firing_order", "outside 1..=4"]),
        ("fo-start", base().replace("[1, 3, 4, 2]", "[3, 1, 4, 2]"), vec!["firing_order", "begin with cylinder 1"]),
        ("fo-empty", base().replace("[1, 3, 4, 2]", "[]"), vec!["firing_order", "no cylinder"]),
        ("fo-and-phases", base().replace("firing_order = [1, 3, 4, 2]", "firing_order = [1, 3, 4, 2]\nphases_deg = [0, 540, 180, 360]"), vec!["firing_order", "not both"]),
        ("no-phasing", base().replace("firing_order = [1, 3, 4, 2]", ""), vec!["firing_order", "missing"]),
        ("phase-1", base().replace("firing_order = [1, 3, 4, 2]", "phases_deg = [10, 540, 180, 360]"), vec!["phases_deg", "cylinder 1 must have phase 0"]),
        ("phase-big", base().replace("firing_order = [1, 3, 4, 2]", "phases_deg = [0, 720, 180, 360]"), vec!["phases_deg", "outside [0, 720"]),
        ("phase-nan", base().replace("firing_order = [1, 3, 4, 2]", "phases_deg = [0, nan, 180, 360]"), vec!["phases_deg", "finite"]),
        ("strokes", base().replace("strokes = 4", "strokes = 3"), vec!["strokes", "2 or 4"]),
        ("shaft-wide", base().replace("shaft_diameter_m = 0.006", "shaft_diameter_m = 0.06"), vec!["throttle.shaft_diameter_m", "narrower"]),
        ("closed-90", base().replace("closed_angle_deg = 4.0", "closed_angle_deg = 90.0"), vec!["throttle.closed_angle_deg"]),
        ("valve-port", base().replace("inner_seat_diameter_m = 0.026", "inner_seat_diameter_m = 0.031"), vec!["valves.intake.inner_seat_diameter_m"]),
        ("valve-stem", base().replace("stem_diameter_m = 0.005\nseat_angle_deg = 45.0\n\n[valves.exhaust]", "stem_diameter_m = 0.027\nseat_angle_deg = 45.0\n\n[valves.exhaust]"), vec!["valves.intake.stem_diameter_m"]),
        ("valve-seat", base().replace("seat_angle_deg = 45.0\nEOF", "").replace("[valves.exhaust]\ncount_per_cylinder = 2\nhead_diameter_m = 0.026\ninner_seat_diameter_m = 0.022\nstem_diameter_m = 0.005\nseat_angle_deg = 45.0", "[valves.exhaust]\ncount_per_cylinder = 2\nhead_diameter_m = 0.026\ninner_seat_diameter_m = 0.022\nstem_diameter_m = 0.005\nseat_angle_deg = 0.0"), vec!["valves.exhaust.seat_angle_deg"]),
        ("valve-count", base().replace("count_per_cylinder = 2\nhead_diameter_m = 0.030", "count_per_cylinder = 0\nhead_diameter_m = 0.030"), vec!["valves.intake.count_per_cylinder"]),
        ("valve-unknown", base().replace("[valves.exhaust]", "[valves.exaust]"), vec!["unknown field `exaust`"]),
        ("crankcase-small", base().replace("crankcase_volume_tdc_m3 = 0.004", "crankcase_volume_tdc_m3 = 0.00001"), vec!["crank.crankcase_volume_tdc_m3", "too small"]),
        ("crankcase-neg", base().replace("crankcase_volume_tdc_m3 = 0.004", "crankcase_volume_tdc_m3 = -0.004"), vec!["crank.crankcase_volume_tdc_m3"]),
        ("crankcase-nan", base().replace("crankcase_volume_tdc_m3 = 0.004", "crankcase_volume_tdc_m3 = nan"), vec!["crank.crankcase_volume_tdc_m3", "finite"]),
        ("name-empty", base().replace("name = \"thesis-appendix-a\"", "name = \"  \""), vec!["name", "empty"]),
    ];
    for (name, text, needles) in cases {
        assert_ne!(text, base(), "case {name} must change the file");
        let path = engine_file(name, &text);
        let shown = path.display().to_string();
        let o = vengine(&["kinematics", "--engine", &shown, "--rpm", "3000"]);
        let mut all = needles.clone();
        all.push(&shown);
        eprintln!("case {name}");
        rejected(&o, &all);
    }
}

#[test]
fn missing_and_unreadable_files() {
    let o = vengine(&[
        "kinematics",
        "--engine",
        "no/such/engine.toml",
        "--rpm",
        "3000",
    ]);
    rejected(&o, &["no/such/engine.toml", "cannot read"]);
    let o = vengine(&["kinematics", "--engine", "examples", "--rpm", "3000"]);
    rejected(&o, &["examples", "cannot read"]);
}

#[test]
fn engine_without_masses_says_which_section() {
    let text = base();
    let start = text.find("\n[masses]").unwrap();
    let end = text.find("\n[throttle]").unwrap();
    let path = engine_file("no-masses", &format!("{}{}", &text[..start], &text[end..]));
    let o = vengine(&[
        "kinematics",
        "--engine",
        path.to_str().unwrap(),
        "--rpm",
        "3000",
    ]);
    rejected(&o, &["[masses]", "kinematics"]);
}

#[test]
fn flag_rejections() {
    for (args, needles) in [
        (vec!["kinematics", "--rpm", "-100"], vec!["--rpm"]),
        (vec!["kinematics", "--rpm", "nan"], vec!["--rpm"]),
        (vec!["kinematics", "--rpm", "inf"], vec!["--rpm"]),
        (vec!["kinematics", "--rpm", "fast"], vec!["fast"]),
        (vec!["kinematics"], vec!["--rpm"]),
        (
            vec!["kinematics", "--rpm", "3000", "--alpha", "nan"],
            vec!["--alpha"],
        ),
        (
            vec!["kinematics", "--rpm", "3000", "--step-deg", "0"],
            vec!["--step-deg"],
        ),
        (
            vec!["kinematics", "--rpm", "3000", "--step-deg", "-1"],
            vec!["--step-deg"],
        ),
        (
            vec!["kinematics", "--rpm", "3000", "--step-deg", "1e-9"],
            vec!["--step-deg", "rows"],
        ),
        (
            vec!["kinematics", "--rpm", "3000", "--step-deg", "800"],
            vec!["--step-deg"],
        ),
        (
            vec!["kinematics", "--rpm", "3000", "--cylinder", "0"],
            vec!["--cylinder"],
        ),
        (
            vec!["kinematics", "--rpm", "3000", "--cylinder", "5"],
            vec!["--cylinder", "1 to 4"],
        ),
        (
            vec!["kinematics", "--rpm", "3000", "--frobnicate"],
            vec!["--frobnicate"],
        ),
        (
            vec![
                "kinematics",
                "--rpm",
                "3000",
                "--output",
                "/no/such/dir/out.csv",
            ],
            vec!["/no/such/dir/out.csv"],
        ),
        (vec!["warp-drive"], vec!["warp-drive"]),
    ] {
        let o = vengine(&args);
        rejected(&o, &needles);
    }
}

#[test]
fn negative_alpha_is_a_value_not_a_flag() {
    let o = vengine(&[
        "kinematics",
        "--rpm",
        "100",
        "--alpha",
        "-25000",
        "--step-deg",
        "90",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o).lines().count(), 1 + 8);
}

#[test]
fn torque_table_columns_and_balance() {
    let o = vengine(&["torque", "--rpm", "6000", "--step-deg", "0.5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    assert_eq!(
        csv.lines().next().unwrap(),
        "theta_deg,cyl1_nm,cyl2_nm,cyl3_nm,cyl4_nm,total_nm"
    );
    assert_eq!(csv.lines().count(), 1 + 1440);
    let total = column(&csv, "total_nm");
    let parts: Vec<Vec<f64>> = (1..=4)
        .map(|c| column(&csv, &format!("cyl{c}_nm")))
        .collect();
    for (i, t) in total.iter().enumerate() {
        let sum: f64 = parts.iter().map(|p| p[i]).sum();
        assert!((t - sum).abs() <= 1e-12 * t.abs().max(1.0));
    }
    // At constant speed each cylinder's inertia torque averages to zero over a cycle.
    for p in &parts {
        let mean = p.iter().sum::<f64>() / p.len() as f64;
        let peak = p.iter().cloned().fold(0.0f64, |a, b| a.max(b.abs()));
        assert!(mean.abs() < 1e-9 * peak, "mean {mean} peak {peak}");
    }
}

#[test]
fn torque_needs_masses_and_valid_flags() {
    let text = base();
    let start = text.find("\n[masses]").unwrap();
    let end = text.find("\n[throttle]").unwrap();
    let path = engine_file(
        "no-masses-torque",
        &format!("{}{}", &text[..start], &text[end..]),
    );
    let o = vengine(&[
        "torque",
        "--engine",
        path.to_str().unwrap(),
        "--rpm",
        "3000",
    ]);
    rejected(&o, &["[masses]", "torque"]);
    rejected(&vengine(&["torque", "--rpm", "-5"]), &["--rpm"]);
    rejected(
        &vengine(&["torque", "--rpm", "5", "--step-deg", "0"]),
        &["--step-deg"],
    );
    rejected(
        &vengine(&["torque", "--rpm", "5", "--alpha", "inf"]),
        &["--alpha"],
    );
}

#[test]
fn urdf_command_writes_a_loadable_cranktrain() {
    let o = vengine(&["urdf"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.starts_with("<?xml"));
    let robot = vengine::urdf::urdf_rs::read_from_string(&text).unwrap();
    assert_eq!(robot.links.len(), 10);
    assert_eq!(vengine::urdf::loop_closures(&text).unwrap().len(), 4);
    let model = vengine::urdf::load_cranktrain(&text).unwrap();
    assert_eq!(model.cylinder_count(), 4);
}

#[test]
fn verify_json_has_the_contract_fields() {
    let o = vengine(&[
        "verify",
        "--engine",
        TABLE_4_1,
        "--json",
        "--revolutions",
        "0.5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["passed"], true);
    let quantities = v["quantities"].as_array().unwrap();
    assert!(quantities.len() >= 10);
    for q in quantities {
        for key in ["name", "max_abs_error", "max_rel_error", "tolerance"] {
            assert!(!q[key].is_null(), "{key} in {q}");
        }
    }
    let names: Vec<&str> = quantities
        .iter()
        .map(|q| q["name"].as_str().unwrap())
        .collect();
    for needed in [
        "piston_x",
        "piston_v",
        "piston_a",
        "rod_cg_x",
        "rod_angle",
        "rod_omega",
        "drive_torque",
        "free_crank_angle",
    ] {
        assert!(names.contains(&needed), "{needed}");
    }
}

#[test]
fn verify_exits_3_when_a_quantity_fails() {
    let o = vengine(&[
        "verify",
        "--engine",
        TABLE_4_1,
        "--steps-per-rev",
        "300",
        "--revolutions",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("FAILED"));
    assert!(stdout(&o).contains(",false"));
    // failed at an honest speed (too few steps): the speed is not blamed
    assert!(!stderr(&o).contains("speed goes from"), "{}", stderr(&o));
}

/// A verification that fails because its settings move the speed far from `--rpm` (the time
/// step is set from it) says so, and which flag (one that fails at an honest speed, above, does
/// not blame the speed).
#[test]
fn verify_says_when_its_speed_ran_away_from_the_step() {
    // one revolution at 9000 rev/min lasts 60/9000 s, over which 1e6 rad/s² adds
    // 1e6·(1/150)·30/π = 63 662 rev/min: 72 662 at the end
    for (flag, value, says) in [
        (
            "--alpha",
            "1e6",
            "the driven run's speed goes from 9000 to 72662 rev/min",
        ),
        (
            "--free-torque",
            "1e12",
            "the free run's speed goes from 9000 to about",
        ),
    ] {
        let o = vengine(&[
            "verify",
            flag,
            value,
            "--steps-per-rev",
            "200",
            "--revolutions",
            "1",
        ]);
        assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("FAILED") && e.contains(says), "{e}");
        assert!(
            e.contains(&format!(
                "give a smaller {flag} or more than --steps-per-rev 200"
            )),
            "{e}"
        );
    }
}

#[test]
fn verify_the_handwritten_urdf_and_reject_bad_ones() {
    let o = vengine(&[
        "verify",
        "--engine",
        TABLE_4_1,
        "--urdf",
        "examples/urdf/table-4-1-handwritten.urdf",
        "--revolutions",
        "0.5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // the built-in engine's analytic side against the one-cylinder URDF
    let o = vengine(&[
        "verify",
        "--urdf",
        "examples/urdf/table-4-1-handwritten.urdf",
    ]);
    rejected(&o, &["does not match", "cylinders"]);
    let broken = engine_file("broken-urdf", "<robot name=\"x\"><link name=\"a\"></robot>");
    let o = vengine(&["verify", "--urdf", broken.to_str().unwrap()]);
    rejected(&o, &["broken-urdf", "not a readable URDF"]);
    rejected(
        &vengine(&["verify", "--urdf", "no/such.urdf"]),
        &["no/such.urdf", "cannot read"],
    );
    rejected(&vengine(&["verify", "--rpm", "0"]), &["--rpm"]);
    // named by their flags, not by the library's settings
    rejected(
        &vengine(&["verify", "--steps-per-rev", "5"]),
        &["--steps-per-rev 5: must be between 100 and 10 000 000"],
    );
    rejected(
        &vengine(&["verify", "--revolutions", "nan"]),
        &["--revolutions NaN: must be in (0, 1000]"],
    );
    rejected(
        &vengine(&["verify", "--free-torque", "inf"]),
        &["--free-torque inf: must be finite"],
    );
}

#[test]
fn throttle_command_models_and_overrides() {
    let o = vengine(&[
        "throttle",
        "--bore-m",
        "0.06",
        "--shaft-m",
        "0.01",
        "--closed-deg",
        "0",
        "--step-deg",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    assert_eq!(
        csv.lines().next().unwrap(),
        "alpha_deg,area_m2,darea_dalpha_m2_rad"
    );
    let area = column(&csv, "area_m2");
    assert_eq!(area.len(), 91, "0..=90 degrees");
    assert_eq!(area[0], 0.0);
    // wide open: the bore minus the shaft, two circular segments (Eq. 6.1) worked by hand
    let theta = (0.01f64 / 0.06).acos();
    let a_max = 0.06 * 0.06 / 4.0 * 2.0 * theta - 0.5 * 0.06 * 0.01 * theta.sin();
    assert!((area[90] - a_max).abs() < 1e-15);
    // literature model 2 leaves the cells empty where it is undefined
    let o = vengine(&[
        "throttle",
        "--bore-m",
        "0.06",
        "--shaft-m",
        "0.01",
        "--closed-deg",
        "0",
        "--model",
        "literature-2",
        "--step-deg",
        "10",
    ]);
    let last = stdout(&o).lines().last().unwrap().to_string();
    assert_eq!(last, "90,,");
    // the built-in engine's [throttle]: 86° wide open
    let o = vengine(&["throttle", "--step-deg", "43"]);
    assert_eq!(stdout(&o).lines().count(), 1 + 3);
    let alpha = column(&stdout(&o), "alpha_deg");
    assert!(
        alpha[..2] == [0.0, 43.0] && (alpha[2] - 86.0).abs() < 1e-12,
        "{alpha:?}"
    );
    rejected(
        &vengine(&["throttle", "--bore-m", "0.06"]),
        &["--bore-m", "--shaft-m", "--closed-deg"],
    );
    // a geometry refused names its flag and value; a step past the plate's travel is said so
    // (it was "one cycle")
    for (shaft, closed, needles) in [
        ("0.07", "0", &["--shaft-m 0.07:", "narrower"][..]),
        (
            "0.01",
            "89.9",
            &["--step-deg 1: must not exceed the plate's travel from closed to wide open (0.100°)"],
        ),
        ("0.01", "95", &["--closed-deg 95:"]),
    ] {
        rejected(
            &vengine(&[
                "throttle",
                "--bore-m",
                "0.06",
                "--shaft-m",
                shaft,
                "--closed-deg",
                closed,
            ]),
            needles,
        );
    }
    for (bore, needle) in [
        ("0", "--bore-m 0: must be in (0, 1000] m"),
        ("nan", "--bore-m NaN: must be a finite number"),
    ] {
        rejected(
            &vengine(&[
                "throttle",
                "--bore-m",
                bore,
                "--shaft-m",
                "0.01",
                "--closed-deg",
                "5",
            ]),
            &[needle],
        );
    }
    rejected(&vengine(&["throttle", "--step-deg", "0"]), &["--step-deg"]);
    let no_throttle = engine_file("no-throttle", &std::fs::read_to_string(TABLE_4_1).unwrap());
    rejected(
        &vengine(&["throttle", "--engine", no_throttle.to_str().unwrap()]),
        &["[throttle]"],
    );
}

#[test]
fn tps_command_converts_voltages() {
    let o = vengine(&[
        "tps",
        "--closed-v",
        "0.5",
        "--wot-v",
        "4.5",
        "--voltage",
        "0.5",
        "--voltage",
        "2.5",
        "--voltage",
        "4.5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    assert_eq!(column(&csv, "tps_percent"), [0.0, 50.0, 100.0]);
    assert_eq!(column(&csv, "alpha_deg"), [0.0, 43.0, 86.0]);
    // without --voltage: 21 voltages from closed to wide open, 5% apart
    let o = vengine(&["tps", "--closed-v", "0.5", "--wot-v", "4.5"]);
    assert_eq!(stdout(&o).lines().count(), 1 + 21);
    let (volts, percent) = (
        column(&stdout(&o), "voltage_v"),
        column(&stdout(&o), "tps_percent"),
    );
    for i in 0..=20 {
        assert!(
            (volts[i] - (0.5 + 0.2 * i as f64)).abs() < 1e-12,
            "{volts:?}"
        );
        assert!((percent[i] - 5.0 * i as f64).abs() < 1e-12, "{percent:?}");
    }
    rejected(
        &vengine(&["tps", "--closed-v", "1", "--wot-v", "1"]),
        &["--closed-v", "differ"],
    );
    rejected(
        &vengine(&[
            "tps",
            "--closed-v",
            "0.5",
            "--wot-v",
            "4.5",
            "--voltage",
            "nan",
        ]),
        &["--voltage"],
    );
    // past either end of the calibration: no throttle position (it wrote 266.7% and 229°)
    for v in ["4.6", "0.4", "9"] {
        rejected(
            &vengine(&["tps", "--closed-v", "0.5", "--wot-v", "4.5", "--voltage", v]),
            &[&format!("--voltage {v}"), "outside 0–100%"],
        );
    }
    // a falling sensor (closed high): its own ends bound it
    let o = vengine(&[
        "tps",
        "--closed-v",
        "4.5",
        "--wot-v",
        "0.5",
        "--voltage",
        "0.5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    rejected(
        &vengine(&[
            "tps",
            "--closed-v",
            "4.5",
            "--wot-v",
            "0.5",
            "--voltage",
            "4.6",
        ]),
        &["outside 0–100%"],
    );
}

#[test]
fn inertia_commands_on_the_sample_data() {
    let o = vengine(&[
        "inertia",
        "effective",
        "--components",
        "examples/inertia/drive.toml",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    let total: f64 = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(3)
        .unwrap()
        .parse()
        .unwrap();
    // 0.08 + ¼·(0.0016 + 0.0015) + 0.0002 + 6.25·0.0009 + 0.35·0.021², by hand
    let by_hand = 0.08 + 0.25 * 0.0031 + 0.0002 + 6.25 * 0.0009 + 0.35 * 0.021 * 0.021;
    assert!((total - by_hand).abs() < 1e-15, "{total} vs {by_hand}");
    // and each row's share, by hand: (ω_i/ω)²·J_i, the chain's m·R²
    let shares: Vec<(String, f64)> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let (name, rest) = l.split_once(',').unwrap();
            (
                name.to_string(),
                rest.rsplit(',').next().unwrap().parse().unwrap(),
            )
        })
        .collect();
    let expected = [
        ("crankshaft", 0.08),
        ("intake camshaft", 0.0004),
        ("exhaust camshaft", 0.000375),
        ("oil pump", 0.0002),
        ("alternator", 0.005625),
        ("chain", 0.00015435),
        ("total", by_hand),
    ];
    assert_eq!(shares.len(), expected.len(), "{csv}");
    for ((name, share), (e_name, e_share)) in shares.iter().zip(expected) {
        assert!(
            name == e_name && (share - e_share).abs() < 1e-15,
            "{name} {share}"
        );
    }

    // the committed run-ups' estimate, with `flags`
    let estimate = |flags: &[&str]| {
        let mut args = vec![
            "inertia",
            "estimate",
            "--baseline",
            "examples/inertia/runup-baseline.csv",
            "--added",
            "examples/inertia/runup-added.csv",
            "--added-inertia-kg-m2",
            "0.5",
        ];
        args.extend_from_slice(flags);
        let o = vengine(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        o
    };
    let o = estimate(&["--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let mean = v["mean_inertia_kg_m2"].as_f64().unwrap();
    let spread = v["spread_kg_m2"].as_f64().unwrap();
    let n = v["bins"].as_array().unwrap().len() as f64;
    assert!(
        (mean - 0.3).abs() < 3.0 * spread / n.sqrt() + 0.002,
        "mean {mean} spread {spread}"
    );
    assert!(stderr(&o).contains("mean_inertia_kg_m2"));
    // each bin: its centre 250 rpm (the default --bin-rpm) from the next (measured 9.1e-13
    // off: the rev/min ↔ rad/s round trip, an ulp at 6000), its inertia α_a·I_a/(α_e − α_a)
    // from its own accelerations (Eq. 7.12; the same to the bit read exactly, 1e-15 for the
    // reader's ulps below), the CSV
    // the JSON's to an ulp (both write the same shortest digits; serde_json's default reader,
    // without its float_roundtrip feature, reads 134.03272848847539 as 134.0327284884754)
    let bins = v["bins"].as_array().unwrap();
    let get = |b: &serde_json::Value, k: &str| b[k].as_f64().unwrap();
    for pair in bins.windows(2) {
        let gap = get(&pair[1], "speed_rpm") - get(&pair[0], "speed_rpm");
        assert!((gap - 250.0).abs() < 1e-11, "{gap}");
    }
    for b in bins {
        let (base, added) = (
            get(b, "baseline_alpha_rad_s2"),
            get(b, "added_alpha_rad_s2"),
        );
        let by_hand = added * 0.5 / (base - added);
        assert!(
            (get(b, "inertia_kg_m2") / by_hand - 1.0).abs() < 1e-15,
            "{b}"
        );
    }
    let table = stdout(&estimate(&[]));
    for (k, name) in [
        "speed_rpm",
        "baseline_alpha_rad_s2",
        "added_alpha_rad_s2",
        "inertia_kg_m2",
    ]
    .iter()
    .enumerate()
    {
        assert_eq!(table.lines().next().unwrap().split(',').nth(k), Some(*name));
        let written = column(&table, name);
        assert_eq!(written.len(), bins.len());
        for (w, b) in written.iter().zip(bins) {
            assert!(
                (w - get(b, name)).abs() <= f64::EPSILON * w.abs(),
                "{name}: {w} vs {b}"
            );
        }
    }
}

#[test]
fn inertia_estimate_rejects_bad_logs() {
    let good = "examples/inertia/runup-baseline.csv";
    let short = engine_file("short-log", "time_s,speed_rpm\n0,1000\n0.1,1100\n");
    let backwards = engine_file(
        "backwards-log",
        &(0..20)
            .map(|i| {
                format!(
                    "{},{}\n",
                    if i == 9 { 0.0 } else { i as f64 * 0.1 },
                    2000 + 10 * i
                )
            })
            .fold("time_s,speed_rpm\n".to_string(), |a, b| a + &b),
    );
    let no_column = engine_file("no-column-log", "t,rpm\n0,1\n");
    let garbage = engine_file("garbage-log", "time_s,speed_rpm\n0,fast\n");
    let ragged = engine_file("ragged-log", "time_s,speed_rpm\n0,1,2\n");
    let fast = engine_file(
        "no-overlap-log",
        &(0..40)
            .map(|i| format!("{},{}\n", i as f64 * 0.1, 9000 + 10 * i))
            .fold("time_s,speed_rpm\n".to_string(), |a, b| a + &b),
    );
    let glitch = engine_file(
        "glitch-log",
        &(0..40)
            .map(|i| {
                format!(
                    "{},{}\n",
                    i as f64 * 0.1,
                    if i == 20 {
                        2e36
                    } else {
                        2000.0 + 10.0 * i as f64
                    }
                )
            })
            .fold("time_s,speed_rpm\n".to_string(), |a, b| a + &b),
    );
    // `inertia estimate` of the good baseline against `added`, with `flags`
    let estimate = |added: &str, flags: &[&str]| {
        let mut args = vec!["inertia", "estimate", "--baseline", good, "--added", added];
        args.extend_from_slice(flags);
        vengine(&args)
    };
    for (log, needle) in [
        (short.to_str().unwrap(), "too short"),
        (
            backwards.to_str().unwrap(),
            "backwards-log.toml: line 11: the time 0 s does not increase (the sample before is at 0.8 s)",
        ),
        (no_column.to_str().unwrap(), "no time_s column"),
        (garbage.to_str().unwrap(), "line 2: speed_rpm \"fast\""),
        (ragged.to_str().unwrap(), "line 2: 3 fields"),
        (fast.to_str().unwrap(), "share no speed range"),
        (
            glitch.to_str().unwrap(),
            "line 22: a speed of 2.000e36 rev/min is beyond 100 000 rev/min",
        ),
        ("no/such.csv", "cannot read"),
        // the same log twice: no inertia shows (it wrote inf with exit 0)
        (good, "rpm the run with the added inertia accelerates at"),
    ] {
        rejected(&estimate(log, &["--added-inertia-kg-m2", "0.5"]), &[needle]);
    }
    for bad in ["-1", "0", "inf", "NaN"] {
        rejected(
            &estimate(good, &["--added-inertia-kg-m2", bad]),
            &[&format!(
                "--added-inertia-kg-m2 {bad}: must be a positive inertia"
            )],
        );
        rejected(
            &estimate(good, &["--added-inertia-kg-m2", "0.5", "--bin-rpm", bad]),
            &[&format!("--bin-rpm {bad}: must be a positive speed")],
        );
    }
    // bins so narrow that the shared range would hold more than memory (a capacity-overflow
    // panic before; found by fuzzing a log with an outlier speed)
    rejected(
        &estimate(
            good,
            &["--added-inertia-kg-m2", "0.5", "--bin-rpm", "1e-300"],
        ),
        &["--bin-rpm 1e-300", "at most 10000"],
    );
    let bad_components = engine_file("bad-components", "crankshaft_inertia_kg_m2 = 0.1\n[[component]]\nname = \"x\"\ninertia_kg_m2 = -1.0\nspeed_ratio = 1.0\n");
    rejected(
        &vengine(&[
            "inertia",
            "effective",
            "--components",
            bad_components.to_str().unwrap(),
        ]),
        &["bad-components", "negative"],
    );
    let typo = engine_file("typo-components", "crankshaft_inertia = 0.1\n");
    rejected(
        &vengine(&[
            "inertia",
            "effective",
            "--components",
            typo.to_str().unwrap(),
        ]),
        &["typo-components", "crankshaft_inertia"],
    );
}

#[test]
fn otto_command_states_sweep_and_pv() {
    let o = vengine(&[
        "otto",
        "--compression-ratio",
        "8",
        "--properties",
        "constant",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    assert_eq!(
        csv.lines().next().unwrap(),
        "t1_k,p1_pa,t2_k,p2_pa,t3_k,p3_pa,t4_k,p4_pa,efficiency"
    );
    let eta = column(&csv, "efficiency")[0];
    assert!(
        (eta - (1.0 - 8f64.powf(-0.4))).abs() < 1e-12,
        "textbook 1 − r^(1−k)"
    );
    let o = vengine(&["otto", "--properties", "nasa", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    for key in [
        "t1_k",
        "p1_pa",
        "t2_k",
        "p2_pa",
        "t3_k",
        "p3_pa",
        "t4_k",
        "p4_pa",
        "efficiency",
    ] {
        assert!(v[key].is_number(), "{key}");
    }
    assert!(v["efficiency"].as_f64().unwrap() < 1.0 - 10f64.powf(-0.4));
    let o = vengine(&["otto", "--sweep", "--properties", "thesis"]);
    let eff = column(&stdout(&o), "efficiency");
    assert_eq!(eff.len(), 37);
    assert!(
        eff.windows(2).all(|w| w[1] > w[0]),
        "efficiency rises with r"
    );
    assert!(stderr(&o).contains("warning") && stderr(&o).contains("valid range"));
    // constant properties (γ = 1.4): the sweep every 0.5 from r = 2 to 20 at the textbook
    // 1 − r^(1−γ)
    let o = vengine(&["otto", "--sweep", "--properties", "constant"]);
    let (r, eff) = (
        column(&stdout(&o), "compression_ratio"),
        column(&stdout(&o), "efficiency"),
    );
    assert_eq!(r.len(), 37);
    for (i, (r, e)) in r.iter().zip(&eff).enumerate() {
        assert_eq!(*r, 2.0 + 0.5 * i as f64);
        assert!((e - (1.0 - r.powf(-0.4))).abs() < 1e-12, "r = {r}: {e}");
    }
    let o = vengine(&["otto", "--pv"]);
    assert_eq!(stdout(&o).lines().count(), 1 + 100 + 98 + 100 + 99);
    // and its P–v diagram: the compression and expansion isentropes p·v^γ = const, their
    // volumes spaced evenly in log v, the heat added at v2 and taken out at v1 in even steps
    // of pressure, from and to the cycle's own four states (its --json)
    let o = vengine(&["otto", "--pv", "--properties", "constant"]);
    let pv = stdout(&o);
    let (v, p) = (column(&pv, "v_m3_kg"), column(&pv, "p_pa"));
    let o = vengine(&["otto", "--json", "--properties", "constant"]);
    let state: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let at = |key: &str| state[key].as_f64().unwrap();
    let (v1, v2) = (at("v1_m3_kg"), at("v2_m3_kg"));
    let (p1, p2, p3, p4) = (at("p1_pa"), at("p2_pa"), at("p3_pa"), at("p4_pa"));
    assert_eq!(v.len(), 397);
    // (measured 2.0e-15 relative at most, the powers' rounding)
    let close = |a: f64, b: f64, what: String| {
        assert!((a / b - 1.0).abs() < 1e-14, "{what}: {a} against {b}");
    };
    for i in 0..100 {
        let f = i as f64 / 99.0;
        // compression from state 1 to 2, expansion from 3 (at v2) to 4 (at v1)
        close(v[i], v1 * (v2 / v1).powf(f), format!("compression row {i}"));
        close(
            p[i] * v[i].powf(1.4),
            p1 * v1.powf(1.4),
            format!("p·v^γ row {i}"),
        );
        let k = 198 + i;
        close(v[k], v2 * (v1 / v2).powf(f), format!("expansion row {k}"));
        close(
            p[k] * v[k].powf(1.4),
            p3 * v2.powf(1.4),
            format!("p·v^γ row {k}"),
        );
    }
    for i in 1..99 {
        let k = 99 + i;
        close(v[k], v2, format!("heat addition row {k}"));
        close(p[k], p2 + (p3 - p2) * i as f64 / 99.0, format!("row {k}"));
    }
    for i in 1..=99 {
        let k = 297 + i;
        close(v[k], v1, format!("heat rejection row {k}"));
        close(p[k], p4 + (p1 - p4) * i as f64 / 99.0, format!("row {k}"));
    }
    rejected(
        &vengine(&["otto", "--compression-ratio", "1"]),
        &["--compression-ratio 1: must be a compression ratio in (1, 1000]"],
    );
    rejected(
        &vengine(&["otto", "--t1-k", "-5"]),
        &["--t1-k -5: must be a temperature in (0, 6000] K"],
    );
    rejected(
        &vengine(&["otto", "--heat-kj-kg", "nan"]),
        &["--heat-kj-kg"],
    );
    // each setting refused at its lower bound and past its upper one
    let ratio = "a compression ratio in (1, 1000]";
    let (t1, p1, heat) = (
        "a temperature in (0, 6000] K",
        "a pressure in (0, 1e9] Pa",
        "a heat addition in (0, 1e5] kJ/kg",
    );
    for (flag, value, range) in [
        ("--compression-ratio", "1000.5", ratio),
        ("--t1-k", "0", t1),
        ("--t1-k", "6000.5", t1),
        ("--p1-pa", "0", p1),
        ("--p1-pa", "2000000000", p1),
        ("--heat-kj-kg", "0", heat),
        ("--heat-kj-kg", "100001", heat),
    ] {
        rejected(
            &vengine(&["otto", flag, value]),
            &[&format!("{flag} {value}: must be {range}")],
        );
    }
    rejected(&vengine(&["otto", "--properties", "magic"]), &["magic"]);
    // a cycle beyond its properties' valid temperatures is warned of, at either end; one
    // within them is not
    let warning = |args: &[&str]| {
        let o = vengine(&[&["otto", "--properties", "nasa"][..], args].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        stderr(&o)
    };
    assert!(!warning(&[]).contains("warning"), "{}", warning(&[]));
    for (args, spans) in [
        (&["--t1-k", "150"][..], "spans 150–"),
        (&["--heat-kj-kg", "20000"][..], "spans 300–"),
    ] {
        let said = warning(args);
        assert!(
            said.contains(spans)
                && said.contains("outside the Nasa properties' valid range 300–3500 K"),
            "{args:?}: {said}"
        );
    }
}

#[test]
fn simulate_the_thesis_scenarios() {
    let o = vengine(&[
        "simulate",
        "--scenario",
        "examples/scenarios/thesis-100nm-acceleration.toml",
        "--channels",
        "energy",
        "--every",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("time_s,theta_deg,cycle_deg,omega_rad_s,alpha_rad_s2"));
    let (theta, energy) = (column(&csv, "theta_deg"), column(&csv, "kinetic_energy_j"));
    assert_eq!(theta.len(), 20_001, "2 s at 1e-4 s, both ends");
    // work of 100 N·m equals the kinetic energy gained (RK4)
    let work = 100.0 * (theta[theta.len() - 1] - theta[0]).to_radians();
    let gained = energy[energy.len() - 1] - energy[0];
    assert!(
        (work - gained).abs() < 1e-6 * work,
        "work {work} J, energy {gained} J"
    );
    let cycle = column(&csv, "cycle_deg");
    assert!(cycle.iter().all(|c| (0.0..720.0).contains(c)));

    let o = vengine(&[
        "simulate",
        "--scenario",
        "examples/scenarios/thesis-constant-speed.toml",
        "--channels",
        "volumes,crankcase,throttle",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    let omega = column(&csv, "omega_rad_s");
    assert!(omega
        .iter()
        .all(|w| (w - 3000.0 * std::f64::consts::PI / 30.0).abs() < 1e-12));
    let area = column(&csv, "throttle_area_m2");
    assert_eq!(area[0], 0.0);
    assert!(area.windows(2).all(|w| w[1] >= w[0]));
    assert_eq!(column(&csv, "cyl4_volume_m3").len(), 2001);

    let o = vengine(&[
        "simulate",
        "--scenario",
        "examples/scenarios/dynamometer-3000rpm.toml",
        "--channels",
        "torque",
    ]);
    let omega = column(&stdout(&o), "omega_rad_s");
    let late = &omega[omega.len() - 50..];
    let mean = late.iter().sum::<f64>() / late.len() as f64;
    assert!((mean - 3000.0 * std::f64::consts::PI / 30.0).abs() < 0.02 * 314.0);
}

#[test]
fn simulate_flags_and_rejections() {
    let o = vengine(&[
        "simulate",
        "--mode",
        "speed",
        "--rpm",
        "1200",
        "--alpha",
        "100",
        "--duration-s",
        "0.01",
        "--step-s",
        "1e-3",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    assert_eq!(column(&csv, "alpha_rad_s2")[3], 100.0);
    rejected(
        &vengine(&["simulate", "--mode", "speed", "--duration-s", "1"]),
        &["--rpm"],
    );
    rejected(
        &vengine(&["simulate", "--rpm", "1000", "--duration-s", "1"]),
        &["--mode"],
    );
    rejected(
        &vengine(&["simulate", "--mode", "torque"]),
        &["--duration-s"],
    );
    rejected(
        &vengine(&[
            "simulate",
            "--mode",
            "torque",
            "--duration-s",
            "1",
            "--step-s",
            "0",
        ]),
        &["--step-s"],
    );
    rejected(
        &vengine(&["simulate", "--mode", "torque", "--duration-s", "nan"]),
        &["--duration-s"],
    );
    rejected(
        &vengine(&[
            "simulate",
            "--engine",
            TABLE_4_1,
            "--mode",
            "torque",
            "--duration-s",
            "1",
            "--channels",
            "valves",
        ]),
        &["[cams.intake]", "--channels valves"],
    );
    rejected(
        &vengine(&[
            "simulate",
            "--mode",
            "torque",
            "--duration-s",
            "1",
            "--channels",
            "throttle",
        ]),
        &["throttle"],
    );
    rejected(
        &vengine(&[
            "simulate",
            "--mode",
            "torque",
            "--duration-s",
            "1",
            "--torque-nm",
            "inf",
        ]),
        &["--torque-nm"],
    );
    let bad = engine_file(
        "bad-scenario",
        "[simulation]\nstep_s = 1e-4\nduraton_s = 2.0\n",
    );
    rejected(
        &vengine(&["simulate", "--scenario", bad.to_str().unwrap()]),
        &["bad-scenario", "duraton_s"],
    );
    let bad = engine_file(
        "bad-mode",
        "[simulation]\nduration_s = 1.0\n[crankshaft]\nmode = \"warp\"\n",
    );
    rejected(
        &vengine(&["simulate", "--scenario", bad.to_str().unwrap()]),
        &["bad-mode", "warp"],
    );
    // a scenario's own setting is named by its key, not by the flag it did not come from
    let long = engine_file(
        "long-step",
        "[simulation]\nstep_s = 0.5\nduration_s = 1.0\nrecord_every = 0\n[crankshaft]\nmode = \"torque\"\ntorque_nm = 10.0\ninitial_rpm = 1000.0\n",
    );
    rejected(
        &vengine(&["simulate", "--scenario", long.to_str().unwrap()]),
        &[
            "long-step",
            "[simulation] record_every = 0: must be at least 1",
        ],
    );
    rejected(
        &vengine(&[
            "simulate",
            "--scenario",
            long.to_str().unwrap(),
            "--every",
            "1",
        ]),
        &[
            "long-step",
            "[simulation] step_s = 0.5: must be in (0, 0.1] s",
        ],
    );
    // a runaway crankshaft stops the run with an error (regression: 10⁹ N·m wrote a million
    // rev/min, then NaN, with exit 0); the steps before it stand
    for (torque, step, needle) in [
        (
            "1e9",
            "1e-4",
            "the crankshaft reached 954649 rev/min at t = 0.0001 s",
        ),
        // 3000 rev/min is 180° in 10 ms
        (
            "100",
            "0.01",
            "--step-s 0.01: turns the crank 180.6° in a step at t = 0.01 s",
        ),
    ] {
        let o = vengine(&[
            "simulate",
            "--mode",
            "torque",
            "--torque-nm",
            torque,
            "--initial-rpm",
            if torque == "100" { "3000" } else { "500" },
            "--duration-s",
            "2",
            "--step-s",
            step,
        ]);
        let e = stderr(&o);
        assert!(!o.status.success(), "accepted: {e}");
        assert_eq!(e.trim_end().lines().count(), 1, "{e}");
        assert!(e.contains(needle) && !e.contains("panicked"), "{e}");
        assert!(
            !stdout(&o).contains("NaN") && !stdout(&o).contains("inf"),
            "{}",
            stdout(&o)
        );
    }
    // a flag of the other structure is refused, not silently unused (--rpm in torque mode
    // left the start at its default 500 rev/min)
    for (mode, flag, value, needle) in [
        ("torque", "--rpm", "3000", "its start is --initial-rpm"),
        (
            "torque",
            "--alpha",
            "10",
            "not a setting of the virtual engine",
        ),
        (
            "speed",
            "--torque-nm",
            "100",
            "not a setting of the engine sub-model",
        ),
        ("speed", "--initial-rpm", "900", "its speed is --rpm"),
    ] {
        let mut args = vec![
            "simulate",
            "--mode",
            mode,
            "--duration-s",
            "0.01",
            flag,
            value,
        ];
        if mode == "speed" {
            args.extend(["--rpm", "1000"]);
        }
        rejected(&vengine(&args), &[flag, needle]);
    }
}

#[test]
fn valve_area_command() {
    let o = vengine(&[
        "valve-area",
        "--valve",
        "intake",
        "--model",
        "curtain",
        "--max-lift-m",
        "0.01",
        "--points",
        "11",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    assert_eq!(csv.lines().next().unwrap(), "lift_m,area_m2");
    let area = column(&csv, "area_m2");
    // model 1 on the Appendix A intake (D = 30 mm): π·D·L until the port area π·D²/4 at 7.5 mm
    assert!((area[5] - std::f64::consts::PI * 0.03 * 0.005).abs() < 1e-15);
    assert!((area[10] - std::f64::consts::PI * 0.03 * 0.03 / 4.0).abs() < 1e-15);
    let o = vengine(&[
        "valve-area",
        "--valve",
        "exhaust",
        "--per-cylinder",
        "--points",
        "3",
    ]);
    let one = vengine(&["valve-area", "--valve", "exhaust", "--points", "3"]);
    let (two, single) = (
        column(&stdout(&o), "area_m2"),
        column(&stdout(&one), "area_m2"),
    );
    assert_eq!(two[2], 2.0 * single[2]);
    rejected(
        &vengine(&["valve-area", "--valve", "intake", "--points", "1"]),
        &["--points"],
    );
    for (lift, shown) in [("-1", "-1"), ("0", "0"), ("1.5", "1.5"), ("nan", "NaN")] {
        rejected(
            &vengine(&["valve-area", "--valve", "intake", "--max-lift-m", lift]),
            &[&format!("--max-lift-m {shown}: must be in (0, 1] m")],
        );
    }
    rejected(
        &vengine(&["valve-area", "--valve", "intake", "--engine", TABLE_4_1]),
        &["[valves.intake]"],
    );
}

#[test]
fn cam_build_and_solve() {
    let o = vengine(&[
        "cam",
        "solve",
        "--profile",
        "examples/cams/designed-lobe.txt",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    assert_eq!(
        csv.lines().next().unwrap(),
        "crank_deg,lift_m,velocity_m_rad,effective_radius_m,acceleration_m_rad2"
    );
    let lift = column(&csv, "lift_m");
    assert_eq!(lift.len(), 720);
    // the nose (8.5 mm above the 17.5 mm base circle) at crank 0
    assert!((lift[0] - 0.0085).abs() < 1e-9);
    assert!(lift.iter().all(|l| *l >= 0.0));
    // the lobe (70° + 4° + 70° of cam) opens the valve for about twice that in crank degrees
    let open = lift.iter().filter(|l| **l > 1e-9).count();
    assert!((open as i64 - 288).abs() <= 4, "open for {open}°");
    // clearance shortens the event
    let o = vengine(&[
        "cam",
        "solve",
        "--profile",
        "examples/cams/designed-lobe.txt",
        "--clearance-m",
        "0.0003",
    ]);
    let shorter = column(&stdout(&o), "lift_m")
        .iter()
        .filter(|l| **l > 1e-9)
        .count();
    assert!(shorter < open);
    // the thesis format: tab-delimited, mm
    let o = vengine(&[
        "cam",
        "solve",
        "--profile",
        "examples/cams/designed-lobe.txt",
        "--format",
        "thesis",
        "--step-deg",
        "360",
    ]);
    assert_eq!(stdout(&o).lines().next().unwrap(), "0\t8.500000\t0.000000");
}

#[test]
fn cam_profile_rejections() {
    for (name, text, needle) in [
        ("cam-columns", "0\t20\t1\n", "line 1: 3 columns"),
        ("cam-nan", "0\t20\n1\tnan\n", "line 2: the radius"),
        (
            "cam-negative",
            "0\t20\n1\t-20\n",
            "line 2: the radius -20 mm must be positive",
        ),
        ("cam-short", "0\t20\n1\t20\n", "at least 8"),
        (
            "cam-uneven",
            "0\t20\n1\t20\n2\t20\n4\t20\n5\t20\n6\t20\n7\t20\n8\t20\n",
            "line 4: the angle steps by 2°",
        ),
        (
            "cam-partial",
            "0\t20\n1\t20\n2\t20\n3\t20\n4\t20\n5\t20\n6\t20\n7\t20\n",
            "cover one revolution",
        ),
        (
            "cam-start",
            "5\t20\n6\t20\n7\t20\n8\t20\n9\t20\n10\t20\n11\t20\n12\t20\n",
            "start at 0",
        ),
    ] {
        let path = engine_file(name, text);
        let o = vengine(&["cam", "solve", "--profile", path.to_str().unwrap()]);
        rejected(&o, &[name, needle]);
    }
    // a cam build with each (flag, value) given in place of the base's, or added
    let cam_build = |changes: &[(&'static str, &'static str)]| {
        let mut args = vec![
            "cam",
            "build",
            "--base-diameter-m",
            "0.03",
            "--max-lift-m",
            "0.01",
            "--opening-deg",
            "60",
            "--closing-deg",
            "60",
        ];
        for &(flag, value) in changes {
            match args.iter().position(|a| *a == flag) {
                Some(i) => args[i + 1] = value,
                None => args.extend([flag, value]),
            }
        }
        vengine(&args)
    };
    rejected(
        &cam_build(&[("--opening-deg", "200"), ("--closing-deg", "200")]),
        &["--closing-deg", "revolution"],
    );
    // each refusal names its own flag and the value given (a negative dwell was named
    // --opening-deg)
    for (flag, value, needle) in [
        (
            "--base-diameter-m",
            "0",
            "--base-diameter-m 0: must be in (0, 1] m",
        ),
        ("--dwell-deg", "-5", "--dwell-deg -5: must not be negative"),
        (
            "--opening-deg",
            "0",
            "--opening-deg 0: a ramp must be longer than zero",
        ),
        (
            "--closing-deg",
            "-1",
            "--closing-deg -1: a ramp must be longer than zero",
        ),
        ("--smoothing", "0.5", "--smoothing 0.5: must be at least 1"),
    ] {
        rejected(&cam_build(&[(flag, value)]), &[needle]);
    }
    rejected(
        &vengine(&[
            "cam",
            "solve",
            "--profile",
            "examples/cams/designed-lobe.txt",
            "--clearance-m",
            "-1",
        ]),
        &["--clearance-m"],
    );
}

#[test]
fn valvetrain_and_simulated_valve_areas() {
    let o = vengine(&["valvetrain", "--rpm", "3000"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    let c1 = column(&csv, "cyl1_intake_lift_m");
    let c3 = column(&csv, "cyl3_intake_lift_m");
    assert_eq!(c1.len(), 720);
    // cylinder 3 fires 180° after cylinder 1: the same event, 180° later
    for k in 0..720 {
        assert!((c3[(k + 180) % 720] - c1[k]).abs() < 1e-12, "{k}");
    }
    // the nose: 8.5 mm lobe less 0.2 mm clearance, at 470°
    assert!((c1[470] - 0.0083).abs() < 1e-6, "{}", c1[470]);
    assert!(!stderr(&o).contains("lobe from"), "{}", stderr(&o));
    // cylinder 1's events said at zero lift and at 1 mm (to 0.1°, from 7200 samples): the
    // table's open rows (every 1°) lie between them, and the overlap is the exhaust's
    // closing less the intake's opening
    let e1 = column(&csv, "cyl1_exhaust_lift_m");
    for (label, check) in [("zero lift", 0.0), ("1 mm", 0.001)] {
        let line = stderr(&o)
            .lines()
            .find(|l| l.contains(&format!("cylinder 1 at {label}:")))
            .unwrap_or_else(|| panic!("{label}: {}", stderr(&o)))
            .to_string();
        // the five angles said, in order: IVO, IVC, EVO, EVC, overlap
        let angles: Vec<f64> = line
            .split(|c: char| !(c.is_ascii_digit() || c == '.'))
            .filter(|w| w.contains('.'))
            .map(|w| w.parse().unwrap())
            .collect();
        let [ivo, ivc, evo, evc, overlap] = angles[..] else {
            panic!("{line}");
        };
        let open = |lift: &[f64]| {
            let rows: Vec<usize> = (0..720).filter(|k| lift[*k] > check).collect();
            (rows[0] as f64, rows[rows.len() - 1] as f64)
        };
        // (both events within the cycle here: no wrap past 720°)
        let (first, last) = open(&c1);
        assert!(
            first >= ivo - 0.05 && first < ivo + 1.0 && last <= ivc + 0.05 && last > ivc - 1.0,
            "{line}: intake open rows {first}..{last}"
        );
        let (first, last) = open(&e1);
        assert!(
            first >= evo - 0.05 && first < evo + 1.0 && last <= evc + 0.05 && last > evc - 1.0,
            "{line}: exhaust open rows {first}..{last}"
        );
        assert!((overlap - (evc - ivo)).abs() < 0.11, "{line}");
    }
    // every 2°: 360 rows, each the 1° table's at its angle
    let o2 = vengine(&["valvetrain", "--rpm", "3000", "--step-deg", "2"]);
    assert!(o2.status.success(), "{}", stderr(&o2));
    let csv2 = stdout(&o2);
    let (theta2, lift2) = (
        column(&csv2, "theta_deg"),
        column(&csv2, "cyl1_intake_lift_m"),
    );
    assert_eq!(theta2.len(), 360);
    for k in 0..360 {
        assert_eq!(theta2[k], 2.0 * k as f64);
        assert!((lift2[k] - c1[2 * k]).abs() < 1e-15, "at {}°", 2 * k);
    }
    // an engine on measured lobes says where each came from and how it was placed
    let measured = vengine(&[
        "valvetrain",
        "--rpm",
        "3000",
        "--engine",
        "examples/engines/appendix-a-measured-cams.toml",
    ]);
    assert!(measured.status.success(), "{}", stderr(&measured));
    for needle in [
        "intake lobe from examples/engines/../cams/measured-lobe.txt: 3600 points",
        "above a 35.000 mm base circle, its centreline at 470.0°",
        "exhaust lobe from",
        "its centreline at 250.0°",
    ] {
        assert!(
            stderr(&measured).contains(needle),
            "{needle}: {}",
            stderr(&measured)
        );
    }
    let m1 = column(&stdout(&measured), "cyl1_intake_lift_m");
    // at the nose within half the readings' largest error (tests/cam_profiles.rs)
    assert!(
        (m1[470] - c1[470]).abs() < 3.25e-5,
        "{} against {}",
        m1[470],
        c1[470]
    );
    // the simulator's valve channel gives the same areas
    let o = vengine(&[
        "simulate",
        "--mode",
        "speed",
        "--rpm",
        "3000",
        "--duration-s",
        "0.04",
        "--step-s",
        "1e-4",
        "--channels",
        "valves",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let sim = stdout(&o);
    let theta = column(&sim, "theta_deg");
    let area = column(&sim, "cyl1_intake_area_m2");
    let vt_area = column(&csv, "cyl1_intake_area_m2");
    let mut compared = 0;
    for (t, a) in theta.iter().zip(&area) {
        let d = t.round();
        if (t - d).abs() < 1e-9 && (d as usize) < 720 {
            assert!((a - vt_area[d as usize]).abs() < 1e-12, "{t}");
            compared += 1;
        }
    }
    assert!(compared > 50, "{compared}");
    rejected(
        &vengine(&["valvetrain", "--rpm", "3000", "--engine", TABLE_4_1]),
        &["[cams.intake]"],
    );
}

#[test]
fn measured_profile_smoothing_reports_the_nose_change() {
    let o = vengine(&[
        "cam",
        "solve",
        "--profile",
        "examples/cams/measured-lobe.txt",
        "--resample",
        "3600",
        "--smooth-half-span",
        "40",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("nose lift from"), "{}", stderr(&o));
    let lift = column(&stdout(&o), "lift_m");
    // the measured lobe is the designed 8.5 mm lobe under dial-gauge noise
    let peak = lift.iter().cloned().fold(0.0, f64::max);
    assert!((peak - 0.0085).abs() < 0.0001, "peak {peak}");
    rejected(
        &vengine(&[
            "cam",
            "solve",
            "--profile",
            "examples/cams/measured-lobe.txt",
            "--smooth-half-span",
            "400",
        ]),
        &["--smooth-half-span"],
    );
    // a base diameter: positive and below the profile's largest (52.02 mm)
    for bad in ["0", "-0.035", "0.06", "nan"] {
        rejected(
            &vengine(&[
                "cam",
                "solve",
                "--profile",
                "examples/cams/measured-lobe.txt",
                "--base-diameter-m",
                bad,
            ]),
            &["--base-diameter-m", "below the profile's largest, 52.02 mm"],
        );
    }
    // measured from it, the lift is the radius less half of it: the largest radius 26.01 mm
    // less 17.5 mm at the nose, against 26.01 − 17.45 (the noisy reading's lowest) without it
    let peak = |extra: &[&str]| {
        let mut args = vec![
            "cam",
            "solve",
            "--profile",
            "examples/cams/measured-lobe.txt",
        ];
        args.extend_from_slice(extra);
        largest(&column(&succeeded(&args), "lift_m"))
    };
    let (from_base, from_lowest) = (peak(&["--base-diameter-m", "0.035"]), peak(&[]));
    assert!((from_base - (0.02601 - 0.0175)).abs() < 1e-9, "{from_base}");
    assert!(
        (from_lowest - (0.02601 - 0.01745)).abs() < 1e-9,
        "{from_lowest}"
    );
    // the degree's fault and the passes' named as theirs
    for (flags, named) in [
        (
            ["--smooth-degree", "30"],
            "--smooth-degree 30: a polynomial of degree 30",
        ),
        (
            ["--smooth-passes", "0"],
            "--smooth-passes 0: must be between 1 and 100",
        ),
    ] {
        let o = vengine(&[
            "cam",
            "solve",
            "--profile",
            "examples/cams/measured-lobe.txt",
            "--smooth-half-span",
            "10",
            flags[0],
            flags[1],
        ]);
        rejected(&o, &[named]);
    }
    rejected(
        &vengine(&[
            "cam",
            "solve",
            "--profile",
            "examples/cams/measured-lobe.txt",
            "--resample",
            "3",
        ]),
        &["--resample"],
    );
}

#[test]
fn torque_orders_and_maps() {
    let o = vengine(&["torque", "--rpm", "6000", "--orders", "--max-order", "6"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    assert_eq!(
        csv.lines().next().unwrap(),
        "series,order,amplitude_nm,phase_deg"
    );
    let totals: Vec<(f64, f64)> = csv
        .lines()
        .filter(|l| l.starts_with("total,"))
        .map(|l| {
            let f: Vec<f64> = l.split(',').skip(1).map(|x| x.parse().unwrap()).collect();
            (f[0], f[1])
        })
        .collect();
    assert_eq!(totals.len(), 13, "orders 0, 0.5, … 6");
    // past what the table's steps resolve: refused, not cut short (1° steps: 180)
    rejected(
        &vengine(&["torque", "--rpm", "6000", "--orders", "--max-order", "181"]),
        &[
            "--max-order 181: must be an order from 0 to 180",
            "--step-deg",
        ],
    );
    let all = vengine(&["torque", "--rpm", "6000", "--orders", "--max-order", "180"]);
    assert!(all.status.success(), "{}", stderr(&all));
    assert_eq!(
        stdout(&all)
            .lines()
            .filter(|l| l.starts_with("total,"))
            .count(),
        361
    );
    let second = totals.iter().find(|(o, _)| *o == 2.0).unwrap().1;
    assert!(totals
        .iter()
        .filter(|(o, _)| *o == 1.0 || *o == 3.0)
        .all(|(_, a)| *a < 1e-9 * second));
    let o = vengine(&[
        "torque",
        "--map",
        "--rpm-list",
        "1000,2000",
        "--alpha-list",
        "0,100",
        "--step-deg",
        "10",
    ]);
    let csv = stdout(&o);
    assert_eq!(
        csv.lines().next().unwrap(),
        "theta_deg,rpm,alpha_rad_s2,total_nm"
    );
    assert_eq!(csv.lines().count(), 1 + 2 * 2 * 72);
    // each row the one-speed table's total at its angle, speed and acceleration (written by
    // another path: the sum of its cylinders' columns), every 10° from 0
    let long: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let one_speed = |rpm: &str, alpha: &str| {
        let o = vengine(&["torque", "--rpm", rpm, "--alpha", alpha, "--step-deg", "10"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let t = stdout(&o);
        (column(&t, "theta_deg"), column(&t, "total_nm"))
    };
    for (block, (rpm, alpha)) in [
        ("1000", "0"),
        ("1000", "100"),
        ("2000", "0"),
        ("2000", "100"),
    ]
    .into_iter()
    .enumerate()
    {
        let (theta, total) = one_speed(rpm, alpha);
        assert_eq!(theta.len(), 72);
        // the two paths' sums in another order: measured 2.7e-15 of the amplitude apart
        let amplitude = total.iter().fold(0.0, |a: f64, t| a.max(t.abs()));
        for (k, row) in long[72 * block..72 * (block + 1)].iter().enumerate() {
            assert_eq!(row[0], 10.0 * k as f64);
            assert_eq!(
                (row[0], row[1], row[2]),
                (theta[k], rpm.parse().unwrap(), alpha.parse().unwrap())
            );
            assert!(
                (row[3] - total[k]).abs() < 2e-14 * amplitude,
                "{row:?} {}",
                total[k]
            );
        }
    }
    // more than 10 million rows (7 speeds × 2 accelerations × 720 000 steps of 0.001°) is
    // refused before any work
    rejected(
        &vengine(&[
            "torque",
            "--map",
            "--rpm-list",
            "1000,2000,3000,4000,5000,6000,7000",
            "--alpha-list",
            "0,100",
            "--step-deg",
            "0.001",
        ]),
        &["--rpm-list × --alpha-list × the cycle: more than 10000000 rows"],
    );
    let o = vengine(&[
        "torque",
        "--map",
        "--wide",
        "--rpm-list",
        "1000,2000",
        "--step-deg",
        "10",
    ]);
    let csv = stdout(&o);
    assert_eq!(
        csv.lines().next().unwrap(),
        "theta_deg,total_nm_1000rpm,total_nm_2000rpm"
    );
    // inertia torque scales with ω² at α = 0: the 2000 rpm column is 4 × the 1000 rpm one;
    // the rows every 10° from 0
    assert_eq!(csv.lines().count(), 1 + 72);
    for (k, l) in csv.lines().skip(1).enumerate() {
        let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(f[0], 10.0 * k as f64);
        assert!((f[2] - 4.0 * f[1]).abs() < 1e-9 * f[2].abs().max(1.0));
    }
    rejected(
        &vengine(&["torque", "--rpm", "1", "--map"]),
        &["--rpm-list"],
    );
    rejected(
        &vengine(&["torque", "--rpm", "1", "--map", "--rpm-list", "1000,-5"]),
        &["--rpm"],
    );
}

#[test]
fn balance_of_the_example_engines() {
    let amp = |engine: &str, args: &[&str]| {
        let mut a = vec!["balance", "--engine", engine];
        a.extend_from_slice(args);
        let o = vengine(&a);
        assert!(o.status.success(), "{}", stderr(&o));
        let csv = stdout(&o);
        if !args.contains(&"--time-series") {
            assert_eq!(
                csv.lines().next().unwrap(),
                "order,force_x_n,force_y_n,moment_x_nm,moment_y_nm"
            );
        }
        csv
    };
    let four = amp("examples/engines/appendix-a.toml", &[]);
    let fy = column(&four, "force_y_n");
    assert!(
        fy[0] < 1e-9 * fy[1],
        "inline four: primary balanced, secondary not"
    );
    let three = amp("examples/engines/inline-3.toml", &[]);
    let (f3, m3) = (column(&three, "force_y_n"), column(&three, "moment_x_nm"));
    assert!(
        f3[0] < 1e-9 * m3[0] && m3[0] > 100.0,
        "inline three: a primary rocking moment"
    );
    let six = amp("examples/engines/inline-6.toml", &[]);
    for c in ["force_x_n", "force_y_n", "moment_x_nm", "moment_y_nm"] {
        assert!(
            column(&six, c)[..4].iter().all(|v| *v < 1e-6),
            "inline six {c}"
        );
    }
    let single = amp(
        "examples/engines/table-4-1.toml",
        &["--counterweight", "0.5"],
    );
    let (x, y) = (
        column(&single, "force_x_n")[0],
        column(&single, "force_y_n")[0],
    );
    assert!(
        (x / y - 1.0).abs() < 0.05,
        "half counterweight: primary shared between x ({x}) and y ({y})"
    );
    let ts = amp("examples/engines/appendix-a.toml", &["--time-series"]);
    assert!(ts.starts_with("theta_deg,force_x_n,force_y_n,moment_x_nm,moment_y_nm"));
    // every 1° of a revolution, and its orders the table's: the amplitude of order n of
    // the 360 samples by their discrete Fourier transform, |2/N·Σ f_k·e^(−i·n·θ_k)|, that
    // of the order table's row (measured 1.3e-16 of the second order's apart)
    let (theta, ts_fy) = (column(&ts, "theta_deg"), column(&ts, "force_y_n"));
    assert_eq!(theta.len(), 360);
    for (k, t) in theta.iter().enumerate() {
        assert_eq!(*t, k as f64);
    }
    let order_amplitude = |n: f64| {
        let (re, im) = theta
            .iter()
            .zip(&ts_fy)
            .fold((0.0, 0.0), |(re, im), (t, f)| {
                let a = n * t.to_radians();
                (re + f * a.cos(), im - f * a.sin())
            });
        2.0 / 360.0 * re.hypot(im)
    };
    let orders = column(&four, "order");
    for (row, order) in orders.iter().enumerate().take(4) {
        let a = order_amplitude(*order);
        assert!(
            (a - fy[row]).abs() < 1e-15 * fy[1],
            "order {order}: {a} from the series, {} in the table",
            fy[row]
        );
    }
    // the counterweight's fraction of the rotating mass: 0 to 2 (over-balanced), no more
    for w in ["0", "2"] {
        amp("examples/engines/table-4-1.toml", &["--counterweight", w]);
    }
    for (w, shown) in [
        ("nan", "NaN"),
        ("-0.1", "-0.1"),
        ("2.5", "2.5"),
        ("inf", "inf"),
    ] {
        rejected(
            &vengine(&["balance", "--counterweight", w]),
            &[&format!(
                "--counterweight {shown}: must be a fraction in [0, 2]"
            )],
        );
    }
    rejected(&vengine(&["balance", "--pitch-m", "0"]), &["--pitch-m"]);
    // orders the table lists none of, or past what its samples resolve (regressions: an
    // empty table, or one silently cut at 720, with exit 0)
    for order in ["0", "720.5", "1e8"] {
        rejected(
            &vengine(&["balance", "--max-order", order]),
            &["--max-order", "must be an order from 1 to 720"],
        );
    }
    assert_eq!(
        amp("examples/engines/appendix-a.toml", &["--max-order", "720"])
            .lines()
            .count(),
        721
    );
    // layouts: a counterweighted 90° V-twin's primary force is gone, its secondary horizontal
    let v2 = amp(
        "examples/engines/v-twin-90.toml",
        &["--counterweight", "0.5"],
    );
    let (x, y) = (column(&v2, "force_x_n"), column(&v2, "force_y_n"));
    assert!(
        x[0] < 1e-6 && y[0] < 1e-6,
        "V-twin primary {} {}",
        x[0],
        y[0]
    );
    assert!(
        x[1] > 1000.0 && y[1] < 1e-6,
        "V-twin secondary {} {}",
        x[1],
        y[1]
    );
    let boxer = amp("examples/engines/flat-four.toml", &[]);
    for c in ["force_x_n", "force_y_n"] {
        assert!(column(&boxer, c).iter().all(|v| *v < 1e-6), "flat-four {c}");
    }
    assert!(
        column(&boxer, "moment_y_nm")[1] > 100.0,
        "flat-four rocking couple"
    );
    rejected(
        &vengine(&[
            "balance",
            "--engine",
            "examples/engines/v8-crossplane.toml",
            "--pitch-m",
            "0.1",
        ]),
        &["--pitch-m", "[[cylinder]]"],
    );
}

/// The banked examples through URDF into rapier: each verifies, the main-bearing force with it.
#[test]
fn banked_example_engines_verify() {
    for engine in ["v-twin-90", "flat-four"] {
        let file = format!("examples/engines/{engine}.toml");
        let o = vengine(&[
            "verify",
            "--engine",
            &file,
            "--rpm",
            "3000",
            "--revolutions",
            "0.5",
            "--json",
        ]);
        assert!(o.status.success(), "{engine}: {}", stderr(&o));
        let json: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        assert_eq!(json["passed"], true, "{engine}");
        let names: Vec<&str> = json["quantities"]
            .as_array()
            .unwrap()
            .iter()
            .map(|q| q["name"].as_str().unwrap())
            .collect();
        assert!(names.contains(&"main_bearing_force"), "{names:?}");
    }
}

#[test]
fn cam_time_places_the_events_and_reports_the_overlap() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-cam-time");
    std::fs::create_dir_all(&dir).unwrap();
    let csv_lift = dir.join("lobe.csv");
    let thesis_lift = dir.join("lobe.txt");
    for (path, format) in [(&csv_lift, "csv"), (&thesis_lift, "thesis")] {
        let o = vengine(&[
            "cam",
            "solve",
            "--profile",
            "examples/cams/designed-lobe.txt",
            "--format",
            format,
            "-o",
            path.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    // the solved lobe: nose at crank 0, open for 288° (see cam_build_and_solve), so it opens
    // at 576° and closes at 144°; both file formats are read alike
    let timed = |intake: &std::path::Path, exhaust: &std::path::Path| {
        vengine(&[
            "cam",
            "time",
            "--intake",
            intake.to_str().unwrap(),
            "--exhaust",
            exhaust.to_str().unwrap(),
            "--ivo-deg",
            "340",
            "--evo-deg",
            "130",
        ])
    };
    let o = timed(&csv_lift, &thesis_lift);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    assert_eq!(
        csv.lines().next().unwrap(),
        "crank_deg,intake_lift_m,exhaust_lift_m,intake_radius_m,exhaust_radius_m"
    );
    let intake = column(&csv, "intake_lift_m");
    let exhaust = column(&csv, "exhaust_lift_m");
    assert_eq!(intake.len(), 720);
    let open = intake.iter().position(|l| *l > 1e-9).unwrap();
    // the first open sample of the shifted intake is at the IVO asked for
    assert!(
        intake[339] <= 1e-9 && open == 340,
        "intake opens at {open}°"
    );
    // the lobe is symmetric: its nose (8.5 mm) sits mid-event, half the open samples after
    // the opening, and the exhaust's sits as far after its own opening
    let open_samples: Vec<usize> = (0..720).filter(|k| intake[*k] > 1e-9).collect();
    let half = open_samples.len() / 2;
    assert!((open_samples.len() as i64 - 288).abs() <= 2);
    assert!((intake[340 + half] - 0.0085).abs() < 1e-6);
    assert!((exhaust[130 + half] - 0.0085).abs() < 1e-6);
    assert!(exhaust[129] <= 1e-9 && exhaust[130] > 1e-9);
    let err = stderr(&o);
    assert!(
        err.contains("IVO 340.0°") && err.contains("EVO 130.0°"),
        "{err}"
    );
    // the exhaust's first closed sample is 130° + its open samples, so the overlap with an
    // intake opening at 340° is 130 + open − 340 degrees (about 78°), to the 0.1° print
    let lap: f64 = err
        .split("overlap ")
        .nth(1)
        .unwrap()
        .split('°')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let expected = 130.0 + open_samples.len() as f64 - 340.0;
    assert!(
        (lap - expected).abs() <= 0.11,
        "overlap {lap}° vs {expected}°"
    );

    // the same lobe solved every 2° of crank: a row every 2°, each curve's first open sample
    // at the angle asked for (sample 170 at 340°, 65 at 130°)
    let coarse = dir.join("lobe-2deg.csv");
    let o = vengine(&[
        "cam",
        "solve",
        "--profile",
        "examples/cams/designed-lobe.txt",
        "--step-deg",
        "2",
        "-o",
        coarse.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o2 = timed(&coarse, &coarse);
    assert!(o2.status.success(), "{}", stderr(&o2));
    let c2 = stdout(&o2);
    let (crank2, intake2, exhaust2) = (
        column(&c2, "crank_deg"),
        column(&c2, "intake_lift_m"),
        column(&c2, "exhaust_lift_m"),
    );
    assert_eq!(crank2.len(), 360);
    for (k, c) in crank2.iter().enumerate() {
        assert_eq!(*c, 2.0 * k as f64);
    }
    assert!(intake2[169] <= 1e-9 && intake2[170] > 1e-9, "{intake2:?}");
    assert!(exhaust2[64] <= 1e-9 && exhaust2[65] > 1e-9, "{exhaust2:?}");
    // and each closes at its first closed sample after (every 2°, wrapping round the cycle)
    let closes = |lift: &[f64], open: usize| {
        let k = (open..open + 360).find(|k| lift[k % 360] <= 1e-9).unwrap();
        2.0 * (k % 360) as f64
    };
    let err2 = stderr(&o2);
    for said in [
        "IVO 340.0°".to_string(),
        "EVO 130.0°".to_string(),
        format!("IVC {:.1}°", closes(&intake2, 170)),
        format!("EVC {:.1}°", closes(&exhaust2, 65)),
    ] {
        assert!(err2.contains(&said), "{said}: {err2}");
    }

    // a plain shift moves the curve by whole samples exactly
    let o = vengine(&[
        "cam",
        "time",
        "--intake",
        csv_lift.to_str().unwrap(),
        "--exhaust",
        csv_lift.to_str().unwrap(),
        "--intake-shift-deg",
        "10",
    ]);
    let moved = column(&stdout(&o), "intake_lift_m");
    let fixed = column(&stdout(&o), "exhaust_lift_m");
    for k in 0..720 {
        assert!((moved[(k + 10) % 720] - fixed[k]).abs() < 1e-12);
    }

    // or by the closing angles
    let o = vengine(&[
        "cam",
        "time",
        "--intake",
        csv_lift.to_str().unwrap(),
        "--exhaust",
        csv_lift.to_str().unwrap(),
        "--ivc-deg",
        "600",
        "--evc-deg",
        "380",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("IVC 600.0°") && err.contains("EVC 380.0°"),
        "{err}"
    );
    let intake = column(&stdout(&o), "intake_lift_m");
    assert!(intake[599] > 1e-9 && intake[600] <= 1e-9);
    for (flags, needle) in [
        (["--intake-shift-deg", "nan"], "--intake-shift-deg NaN"),
        (["--evc-deg", "inf"], "--evc-deg inf"),
    ] {
        let mut args = vec![
            "cam",
            "time",
            "--intake",
            csv_lift.to_str().unwrap(),
            "--exhaust",
            csv_lift.to_str().unwrap(),
        ];
        args.extend(flags);
        rejected(&vengine(&args), &[needle]);
    }
    let o = vengine(&[
        "cam",
        "time",
        "--intake",
        csv_lift.to_str().unwrap(),
        "--exhaust",
        csv_lift.to_str().unwrap(),
        "--ivo-deg",
        "340",
        "--ivc-deg",
        "600",
    ]);
    rejected(&o, &["--ivc-deg"]);

    // rejections
    let short = dir.join("short.txt");
    std::fs::write(&short, "0\t1\t17\n90\t1\t17\n180\t1\t17\n").unwrap();
    let o = vengine(&[
        "cam",
        "time",
        "--intake",
        short.to_str().unwrap(),
        "--exhaust",
        thesis_lift.to_str().unwrap(),
    ]);
    rejected(&o, &["short.txt", "points"]);
    let o = vengine(&[
        "cam",
        "time",
        "--intake",
        csv_lift.to_str().unwrap(),
        "--exhaust",
        csv_lift.to_str().unwrap(),
        "--check-lift-m",
        "-1",
    ]);
    rejected(&o, &["--check-lift-m"]);
    let o = vengine(&[
        "cam",
        "time",
        "--intake",
        csv_lift.to_str().unwrap(),
        "--exhaust",
        csv_lift.to_str().unwrap(),
        "--ivo-deg",
        "10",
        "--check-lift-m",
        "1",
    ]);
    rejected(&o, &["--ivo-deg", "never exceeds"]);
    // a lift held 1 mm off zero never seats: refused as that, not as a lift that never rises
    let held = dir.join("held.csv");
    let text = std::fs::read_to_string(&csv_lift).unwrap();
    let mut lines = text.lines();
    let mut written = format!("{}\n", lines.next().unwrap());
    for line in lines {
        let mut fields: Vec<String> = line.split(',').map(str::to_string).collect();
        fields[1] = (fields[1].parse::<f64>().unwrap() + 1e-3).to_string();
        written += &(fields.join(",") + "\n");
    }
    std::fs::write(&held, written).unwrap();
    let held = held.to_str().unwrap();
    let o = vengine(&[
        "cam",
        "time",
        "--intake",
        held,
        "--exhaust",
        held,
        "--evo-deg",
        "130",
    ]);
    rejected(&o, &["--evo-deg", "never falls back", "never seats"]);
    let o = vengine(&["cam", "time", "--intake", held, "--exhaust", held]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("IVO/IVC: the lift never falls back to the check lift 0 m"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn roller_follower_and_spring_torque() {
    let solve = |extra: &[&str]| {
        let mut args = vec![
            "cam",
            "solve",
            "--profile",
            "examples/cams/designed-lobe.txt",
            "--step-deg",
            "0.25",
        ];
        args.extend_from_slice(extra);
        succeeded(&args)
    };
    let flat = solve(&[]);
    // a row every 0.25° of crank over the 720° cycle
    let crank = column(&flat, "crank_deg");
    assert_eq!(crank.len(), 2880);
    for (k, c) in crank.iter().enumerate() {
        assert_eq!(*c, 0.25 * k as f64);
    }
    let roller = solve(&["--follower", "roller", "--roller-radius-m", "0.012"]);
    let (hf, hr) = (column(&flat, "lift_m"), column(&roller, "lift_m"));
    // both reach the nose and rest on the base circle; they differ on the flanks
    assert!((hr[0] - 0.0085).abs() < 1e-6 && (hf[0] - 0.0085).abs() < 1e-9);
    assert!(hr[1440] < 1e-9);
    assert!(hf.iter().zip(&hr).any(|(f, r)| (f - r).abs() > 1e-4));
    // virtual work: d(lift)/d(crank) = R_eff/2 (cam at half speed), for either follower:
    // the lift's fall equals the integrated effective radius. On the profile resampled to 0.1°
    // of cam, R_eff is a sawtooth within r·h/2 of the smooth one (r ≤ 40 mm, nose + roller),
    // whose trapezoid sum at 0.125° steps, out of phase with the vertices, stays small:
    // within 2 µm (0.02% of the lift; 0.9 µm measured) with the trapezoid rule's own error.
    let fine = ["--resample", "3600"];
    for extra in [
        vec![],
        vec!["--follower", "roller", "--roller-radius-m", "0.012"],
    ] {
        let csv = solve(&[&fine[..], &extra[..]].concat());
        let h = column(&csv, "lift_m");
        let r = column(&csv, "effective_radius_m");
        let v = column(&csv, "velocity_m_rad");
        let dcrank = 0.25f64.to_radians();
        let mut integral = 0.0;
        // from the nose (crank 0) down the closing flank to the base circle (closes at 144°)
        for k in 1..=600 {
            integral += 0.25 * (r[k - 1] + r[k]) * dcrank;
            assert!(
                (h[k] - h[0] - integral).abs() < 2e-6,
                "{extra:?} row {k}: lift {} vs ∫R_eff/2 {integral}",
                h[k] - h[0]
            );
            // pointwise too, within the sawtooth and the difference quotient's error
            assert!((v[k] - 0.5 * r[k]).abs() < 5e-5, "{extra:?} row {k}");
        }
    }
    // the spring's torque over the opening flank takes exactly the spring's work,
    // P·h + k·h²/2, out of the camshaft: ∫ T dφ_cam from opening to the nose (trapezoid at
    // 0.125° of cam; 1.2e-4 relative measured)
    // (either sense of rotation: the torque is in the cam's own sense, so the opening flank,
    // whichever of the profile's flanks it is, takes the work out either way)
    let (preload, rate) = (250.0, 30000.0);
    for extra in [
        vec![],
        vec!["--follower", "roller", "--roller-radius-m", "0.012"],
        vec!["--direction", "cw"],
        vec![
            "--direction",
            "cw",
            "--follower",
            "roller",
            "--roller-radius-m",
            "0.012",
        ],
    ] {
        let mut args = extra.clone();
        args.extend(["--spring-preload-n", "250", "--spring-rate-n-m", "30000"]);
        let csv = solve(&args);
        assert!(csv.starts_with(
            "crank_deg,lift_m,velocity_m_rad,effective_radius_m,acceleration_m_rad2,spring_force_n,cam_torque_nm\n"
        ));
        let torque = column(&csv, "cam_torque_nm");
        let lift = column(&csv, "lift_m");
        let dcam = (0.25f64 / 2.0).to_radians();
        // the opening flank: rows from where the lift leaves zero up to the nose (row 2880 = 720°)
        let open = (1440..2880).find(|k| lift[*k] > 0.0).unwrap();
        let work: f64 = (open - 1..2880)
            .map(|k| 0.5 * (torque[k] + torque[(k + 1) % 2880]) * dcam)
            .sum();
        let h = 0.0085;
        let expected = -(preload * h + 0.5 * rate * h * h);
        assert!(
            (work / expected - 1.0).abs() < 5e-4,
            "{extra:?}: ∫T dφ {work} vs {expected}"
        );
        // and the whole cycle gives it back
        let cycle: f64 = torque.iter().sum::<f64>() * dcam;
        assert!(cycle.abs() < 1e-3 * expected.abs(), "{cycle}");
    }
    for (args, needle) in [
        (vec!["--follower", "roller"], "--roller-radius-m"),
        (vec!["--roller-radius-m", "0.01"], "--follower roller"),
        (
            vec!["--follower", "roller", "--roller-radius-m", "-0.01"],
            "--roller-radius-m -0.01",
        ),
        (
            vec!["--follower", "roller", "--roller-radius-m", "0"],
            "--roller-radius-m 0: must be a positive radius",
        ),
        (vec!["--spring-preload-n", "-5"], "--spring-preload-n -5"),
        (vec!["--spring-preload-n", "nan"], "--spring-preload-n NaN"),
        (vec!["--spring-rate-n-m", "nan"], "--spring-rate-n-m"),
        (
            vec!["--spring-rate-n-m", "-1"],
            "--spring-rate-n-m -1: must be a finite rate ≥ 0",
        ),
        (
            vec!["--spring-rate-n-m", "1000", "--format", "thesis"],
            "--format csv",
        ),
    ] {
        let mut all = vec![
            "cam",
            "solve",
            "--profile",
            "examples/cams/designed-lobe.txt",
        ];
        all.extend(args);
        rejected(&vengine(&all), &[needle]);
    }
}

#[test]
fn valvetrain_flow_inputs() {
    let o = vengine(&["valvetrain", "--rpm", "3000", "--flow-inputs"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    let header = csv.lines().next().unwrap();
    assert!(header.contains(",total_intake_area_m2,total_exhaust_area_m2,cyl1_volume_rate_m3_s,cyl1_intake_volume_rate_m3_s,cyl1_exhaust_volume_rate_m3_s,"));
    let col = |n: &str| column(&csv, n);
    let (ti, te) = (col("total_intake_area_m2"), col("total_exhaust_area_m2"));
    // the volume rate is the time derivative of the volume `kinematics` prints: a central
    // difference of it at 1° steps, times ω
    let kin = stdout(&vengine(&["kinematics", "--rpm", "3000"]));
    let volume = column(&kin, "volume_m3");
    let omega = 3000.0 * 2.0 * std::f64::consts::PI / 60.0;
    let rate = col("cyl1_volume_rate_m3_s");
    let d = 1f64.to_radians();
    for k in 0..720 {
        let fd = (volume[(k + 1) % 720] - volume[(k + 719) % 720]) / (2.0 * d) * omega;
        assert!(
            (rate[k] - fd).abs() < 1e-4 * 0.06,
            "{k}: {} vs {fd}",
            rate[k]
        );
    }
    let mut overlap_rows = 0;
    for i in 1..=4 {
        let (ai, ae) = (
            col(&format!("cyl{i}_intake_area_m2")),
            col(&format!("cyl{i}_exhaust_area_m2")),
        );
        let rate = col(&format!("cyl{i}_volume_rate_m3_s"));
        let (ri, re) = (
            col(&format!("cyl{i}_intake_volume_rate_m3_s")),
            col(&format!("cyl{i}_exhaust_volume_rate_m3_s")),
        );
        for k in 0..720 {
            if ai[k] + ae[k] > 0.0 {
                assert!((ri[k] + re[k] - rate[k]).abs() <= 1e-12);
                // a valve that is shut takes no share
                assert!(ai[k] > 0.0 || ri[k] == 0.0);
                assert!(ae[k] > 0.0 || re[k] == 0.0);
                if ai[k] > 0.0 && ae[k] > 0.0 {
                    overlap_rows += 1;
                    assert!((ri[k] * ae[k] - re[k] * ai[k]).abs() <= 1e-12 * rate[k].abs());
                }
            } else {
                assert_eq!((ri[k], re[k]), (0.0, 0.0));
            }
        }
    }
    // the overlap (about 38° at zero lift per cylinder) splits the rate between the ports
    assert!(overlap_rows >= 4 * 30, "{overlap_rows}");
    for k in 0..720 {
        let si: f64 = (1..=4)
            .map(|i| col(&format!("cyl{i}_intake_area_m2"))[k])
            .sum();
        let se: f64 = (1..=4)
            .map(|i| col(&format!("cyl{i}_exhaust_area_m2"))[k])
            .sum();
        assert!((ti[k] - si).abs() <= 1e-15 && (te[k] - se).abs() <= 1e-15);
    }
    // four cylinders, each intake open more than 180° of 720°: some intake is always open
    assert!(ti.iter().all(|a| *a > 0.0));
}

#[test]
fn valve_lift_signal_replicates_one_valve_to_every_cylinder() {
    // the "measured" signals: cylinder 2's valves as `valvetrain` computes them, sampled every
    // 0.5° of engine angle from 100° for a cycle and a half, through a 2 mm/V sensor at 0.5 V
    let o = vengine(&["valvetrain", "--rpm", "3000", "--step-deg", "0.5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let truth = stdout(&o);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-valve-signal");
    std::fs::create_dir_all(&dir).unwrap();
    let mut paths = Vec::new();
    for valve in ["intake", "exhaust"] {
        let lift = column(&truth, &format!("cyl2_{valve}_lift_m"));
        let mut log = String::from("# a valve-lift sensor\ntheta_deg,volts,spare\n");
        for k in 200..200 + 2160 {
            let theta = k as f64 * 0.5;
            log.push_str(&format!("{theta},{},0\n", 0.5 + lift[k % 1440] / 0.002));
        }
        let path = dir.join(format!("{valve}.csv"));
        std::fs::write(&path, log).unwrap();
        paths.push(path);
    }
    let (intake, exhaust) = (paths[0].to_str().unwrap(), paths[1].to_str().unwrap());
    let base = [
        "valve-signal",
        "--intake",
        intake,
        "--exhaust",
        exhaust,
        "--intake-cylinder",
        "2",
        "--exhaust-cylinder",
        "2",
        "--gain-m-per-v",
        "0.002",
        "--offset-v",
        "0.5",
        "--step-deg",
        "0.5",
    ];
    let o = vengine(&base);
    assert!(o.status.success(), "{}", stderr(&o));
    let replicated = stdout(&o);
    assert_eq!(
        replicated.lines().next().unwrap(),
        truth.lines().next().unwrap(),
        "the same columns as valvetrain"
    );
    // every cylinder, phase-shifted from cylinder 2, matches its own valvetrain: the output
    // angles and the firing phases fall on the 0.5° samples, so replication is exact to rounding
    for i in 1..=4 {
        for c in [
            "intake_lift_m",
            "exhaust_lift_m",
            "intake_area_m2",
            "exhaust_area_m2",
        ] {
            let name = format!("cyl{i}_{c}");
            let (a, b) = (column(&replicated, &name), column(&truth, &name));
            let tol = if c.ends_with("lift_m") { 1e-15 } else { 1e-16 };
            for k in 0..1440 {
                assert!(
                    (a[k] - b[k]).abs() < tol,
                    "{name} at {}°: {} vs {}",
                    k as f64 * 0.5,
                    a[k],
                    b[k]
                );
            }
        }
    }
    // rejections: a log short of a cycle, a bad gain, a cylinder the engine lacks
    let short = dir.join("short.csv");
    std::fs::write(&short, "theta_deg,volts\n0,0.5\n100,0.6\n200,0.7\n").unwrap();
    let mut args = base.to_vec();
    args[2] = short.to_str().unwrap();
    rejected(&vengine(&args), &["short.csv", "covers", "whole cycle"]);
    let mut args = base.to_vec();
    args[10] = "0";
    rejected(&vengine(&args), &["--gain-m-per-v 0"]);
    let mut args = base.to_vec();
    args[6] = "5";
    rejected(&vengine(&args), &["--intake-cylinder 5", "1 to 4"]);
    // the last cylinder is one (found by mutation: 5 refused, 4 not tried)
    args[6] = "4";
    let o = vengine(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let backwards = dir.join("backwards.csv");
    std::fs::write(
        &backwards,
        "# a probe log\ntheta_deg,volts\n0,0.5\n\n10,0.6\n5,0.7\n",
    )
    .unwrap();
    let mut args = base.to_vec();
    args[4] = backwards.to_str().unwrap();
    // named by its line in the file (regression: no line was named)
    rejected(
        &vengine(&args),
        &["backwards.csv: line 6: theta_deg must increase (5 after 10)"],
    );
    let mut args = base.to_vec();
    let missing = dir.join("nope.csv");
    args[2] = missing.to_str().unwrap();
    rejected(&vengine(&args), &["nope.csv", "cannot read"]);
    // a gain (or a sample) that makes a lift beyond the valve head's diameter: refused, not
    // written as a lift of 10^297 m (regression)
    // the first sample off the seat, named by its line (a comment and the header first)
    let mut args = base.to_vec();
    args[10] = "1e300";
    let intake_lift = column(&truth, "cyl2_intake_lift_m");
    let first = (200..200 + 2160)
        .find(|k| 0.5 + intake_lift[k % 1440] / 0.002 > 0.5)
        .unwrap();
    rejected(
        &vengine(&args),
        &[
            &format!(
                "intake.csv: line {}: at theta_deg {:?}, ",
                first - 200 + 3,
                first as f64 * 0.5
            ),
            "beyond the valve head's",
        ],
    );
}

/// An eccentric circular cam (r_c = 20 mm, e = 4 mm, nose at cam 0) under the flat follower:
/// lift e·(1 + cos(θ/2)) against crank angle θ, so velocity −(e/2)·sin(θ/2) and acceleration
/// −(e/4)·cos(θ/2) per crank radian — the columns' difference quotients against the calculus.
#[test]
fn follower_velocity_and_acceleration_of_an_eccentric_cam() {
    let (rc, e) = (20.0f64, 4.0f64); // mm
    let mut text = String::new();
    for k in 0..36000 {
        let a = (k as f64 * 0.01).to_radians();
        let r = e * a.cos() + (rc * rc - (e * a.sin()).powi(2)).sqrt();
        text.push_str(&format!("{}\t{r:.9}\n", k as f64 * 0.01));
    }
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-eccentric");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("eccentric.txt");
    std::fs::write(&path, text).unwrap();
    let o = vengine(&["cam", "solve", "--profile", path.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    let (lift, v, a) = (
        column(&csv, "lift_m"),
        column(&csv, "velocity_m_rad"),
        column(&csv, "acceleration_m_rad2"),
    );
    let e = e * 1e-3;
    for k in 0..720 {
        let half = (k as f64).to_radians() / 2.0;
        // 0.01° cam steps: the polygon lies within 8e-11 m of the circle
        assert!((lift[k] - e * (1.0 + half.cos())).abs() < 1e-9, "{k}");
        assert!((v[k] + e / 2.0 * half.sin()).abs() < 1e-7, "{k}: {}", v[k]);
        // the second difference amplifies that 8e-11 m by 4/Δθ²: 1% of the e/4 peak
        assert!((a[k] + e / 4.0 * half.cos()).abs() < 1e-5, "{k}: {}", a[k]);
    }
}

/// The built-in engine motored through its own valvetrain: a periodic state within a few
/// cycles, the cycle's balances, a throttled engine pumping more and breathing less than an
/// open one, and the last cycle step by step over 720°.
#[test]
fn motored_built_in_engine() {
    let run = |args: &[&str]| {
        let mut a = vec!["motored"];
        a.extend_from_slice(args);
        succeeded(&a)
    };
    let open = run(&["--summary", "--rpm", "3000", "--map-pa", "100000"]);
    assert!(open.starts_with("cycle,inducted_mass_kg,exhausted_mass_kg,trapped_mass_kg,volumetric_efficiency,imep_net_pa,imep_gross_pa,pmep_pa,peak_pressure_pa,peak_pressure_deg,mass_balance,energy_balance"));
    let throttled = run(&["--summary", "--rpm", "3000", "--map-pa", "40000"]);
    let last = |csv: &str, c: &str| *column(csv, c).last().unwrap();
    for csv in [&open, &throttled] {
        let inducted = column(csv, "inducted_mass_kg");
        let n = inducted.len();
        assert_eq!(n, 8);
        assert!(((inducted[n - 1] - inducted[n - 2]) / inducted[n - 1]).abs() < 1e-6);
        assert!(
            ((last(csv, "exhausted_mass_kg") - inducted[n - 1]) / inducted[n - 1]).abs() < 1e-6
        );
        assert!(column(csv, "mass_balance").iter().all(|b| *b < 1e-13));
        // RK4 at 1440 steps: 2.6e-6 to 3.6e-6 measured
        assert!(column(csv, "energy_balance").iter().all(|b| *b < 1e-5));
    }
    assert!(last(&throttled, "volumetric_efficiency") < last(&open, "volumetric_efficiency"));
    assert!(last(&throttled, "pmep_pa") > last(&open, "pmep_pa") + 40_000.0);
    assert!(last(&throttled, "peak_pressure_pa") < last(&open, "peak_pressure_pa"));
    // without the error control the energy balance is the classical Runge–Kutta steps'
    // error: 16× smaller for half the step
    let fixed = |steps: &'static str| {
        run(&[
            "--summary",
            "--cycles",
            "2",
            "--steps-per-cycle",
            steps,
            "--tolerance",
            "inf",
        ])
    };
    let (fine, coarse) = (fixed("2880"), fixed("1440"));
    let ratio = last(&coarse, "energy_balance") / last(&fine, "energy_balance");
    assert!(ratio > 10.0 && ratio < 24.0, "{ratio}");
    // step by step: 720° in 1440 steps, ending at 720
    let steps = run(&["--cycles", "3"]);
    assert!(steps.starts_with(
        "cycle_deg,volume_m3,pressure_pa,temperature_k,mass_kg,intake_flow_kg_s,exhaust_flow_kg_s"
    ));
    let angle = column(&steps, "cycle_deg");
    assert_eq!(angle.len(), 1440);
    assert_eq!((angle[0], angle[1439]), (0.5, 720.0));
    // bad requests
    rejected(&vengine(&["motored", "--map-pa", "0"]), &["--map-pa"]);
    rejected(&vengine(&["motored", "--rpm", "0"]), &["--rpm"]);
    rejected(
        &vengine(&["motored", "--steps-per-cycle", "1001"]),
        &["--steps-per-cycle"],
    );
    rejected(
        &vengine(&["motored", "--steps-per-cycle", "68"]),
        &["--steps-per-cycle"],
    );
    for bad in ["0", "-0.00001", "nan"] {
        rejected(&vengine(&["motored", "--tolerance", bad]), &["--tolerance"]);
        rejected(
            &vengine(&[
                "map",
                "--rpm-list",
                "3000",
                "--throttle-list",
                "30",
                "--tolerance",
                bad,
            ]),
            &["--tolerance"],
        );
    }
    rejected(
        &vengine(&["motored", "--discharge-coefficient", "1.2"]),
        &["--discharge-coefficient"],
    );
    rejected(
        &vengine(&["motored", "--engine", "examples/engines/inline-3.toml"]),
        &["[cams.intake]"],
    );
    // with the valves shut no valvetrain is needed, and nothing flows
    let shut = run(&[
        "--summary",
        "--valves-shut",
        "--engine",
        "examples/engines/inline-3.toml",
        "--cycles",
        "2",
    ]);
    assert!(column(&shut, "inducted_mass_kg").iter().all(|m| *m == 0.0));
    assert!(column(&shut, "imep_net_pa").iter().all(|p| p.abs() < 1.0));
}

/// The lift-file engine with its intake cam on `tests/data/{lift}.csv`, a follower lift from
/// the `lift_file` fuzz target (open at odd places around the cycle, the flow reversing
/// through the valve), its exhaust on the measured lobe's lift.
fn fuzzed_lift_engine(lift: &str) -> PathBuf {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!(
        "{root}/examples/engines/appendix-a-lift-files.toml"
    ))
    .unwrap();
    let relative = "lift = \"../cams/measured-lobe-lift.csv\"";
    assert_eq!(text.matches(relative).count(), 2);
    let text = text
        .replacen(
            relative,
            &format!("lift = {:?}", format!("{root}/tests/data/{lift}.csv")),
            1,
        )
        .replacen(
            relative,
            &format!(
                "lift = {:?}",
                format!("{root}/examples/cams/measured-lobe-lift.csv")
            ),
            1,
        );
    engine_file(lift, &text)
}

/// A cycle whose energy balance is more than five times the tolerance (the bound the tests
/// hold every engine to) is warned of by `cycle`, `map` and `transient`, and a tighter
/// tolerance that closes it gives no warning. The fuzzed lift at 1e-3 on 72 steps: its balance
/// past the bound, and its IMEP more than 1% from a converged run's (at 1e-7), which is what
/// the warning is for.
#[test]
fn a_loose_energy_balance_is_warned_of() {
    let engine = fuzzed_lift_engine("fuzzed-intake-lift");
    let engine = engine.to_str().unwrap();
    let warning = "energy balance is out by";
    let cycle = |tolerance: &str| {
        let o = vengine(&[
            "cycle",
            "--engine",
            engine,
            "--summary",
            "--steps-per-cycle",
            "72",
            "--tolerance",
            tolerance,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let csv = stdout(&o);
        let last = |name: &str| *column(&csv, name).last().unwrap();
        (stderr(&o), last("energy_balance"), last("imep_net_pa"))
    };
    let (loose, loose_balance, loose_imep) = cycle("1e-3");
    assert!(loose_balance > 5e-3, "{loose_balance}");
    assert!(
        loose.contains(&format!(
            "vengine cycle: warning: the cycle's energy balance is out by {loose_balance:.1e} of its largest m·c_v·T, more than 5× the tolerance 1e-3"
        )),
        "{loose}"
    );
    let (tight, tight_balance, _) = cycle("1e-5");
    assert!(tight_balance < 5e-5, "{tight_balance}");
    assert!(!tight.contains(warning), "{tight}");
    let (_, converged_balance, converged_imep) = cycle("1e-7");
    assert!(converged_balance < 5e-7, "{converged_balance}");
    assert!(
        (loose_imep - converged_imep).abs() > 0.01 * converged_imep.abs(),
        "{loose_imep} against {converged_imep}"
    );
    // the map, a point at a time
    let map = |tolerance: &str| {
        let output = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("fuzzed-lift-map-{tolerance}.csv"));
        let _ = std::fs::remove_file(&output);
        let _ = std::fs::remove_file(output.with_extension("csv.run.toml"));
        let o = vengine(&[
            "map",
            "--engine",
            engine,
            "--rpm-list",
            "3000",
            "--throttle-list",
            "80",
            "--fixed-spark",
            "--steps-per-cycle",
            "72",
            "--tolerance",
            tolerance,
            "--output",
            output.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        stderr(&o)
    };
    let loose = map("1e-3");
    assert!(
        loose.contains(
            "vengine map: warning: at 3000 rev/min, 80°: the cycle's energy balance is out by"
        ),
        "{loose}"
    );
    let tight = map("1e-5");
    assert!(!tight.contains(warning), "{tight}");
    // the transient, its worst cylinder over the compared cycles: another fuzzed lift (which
    // pushes more out through the intake than it draws, so it has no steady map point) at
    // 6000 rpm, beside the mean-value model fitted to the first engine's map (the same engine
    // file but for the intake's lift: the fit gives the mean-value side only)
    let fit = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fuzzed-lift-fit.toml");
    let output = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fuzzed-lift-fit-map.csv");
    let _ = std::fs::remove_file(&output);
    let _ = std::fs::remove_file(output.with_extension("csv.run.toml"));
    succeeded(&[
        "map",
        "--engine",
        engine,
        "--rpm-list",
        "2000,3000",
        "--throttle-list",
        "10,40",
        "--output",
        output.to_str().unwrap(),
        "--fit",
        fit.to_str().unwrap(),
    ]);
    let reversing = fuzzed_lift_engine("fuzzed-reversing-intake-lift");
    let transient = |tolerance: &str| {
        let o = vengine(&[
            "transient",
            "--engine",
            reversing.to_str().unwrap(),
            "--fit",
            fit.to_str().unwrap(),
            "--rpm",
            "6000",
            "--from-deg",
            "10",
            "--to-deg",
            "80",
            "--step-at-s",
            "0.05",
            "--duration-s",
            "0.2",
            "--summary",
            "--settle-cycles",
            "3",
            "--steps-per-cycle",
            "72",
            "--tolerance",
            tolerance,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        stderr(&o)
    };
    let loose = transient("1e-3");
    let said: Vec<&str> = loose.lines().filter(|l| l.contains(warning)).collect();
    assert!(
        said.len() == 1
            && said[0].starts_with("vengine transient: warning: cylinder ")
            && said[0].contains(" of the comparison: the cycle's energy balance is out by ")
            && said[0].contains("more than 5× the tolerance 1e-3"),
        "{loose}"
    );
    let tight = transient("1e-5");
    assert!(!tight.contains(warning), "{tight}");
}

/// The built-in engine fired: fuel for the inducted air, its heat released, positive work, and
/// clear refusals of impossible combustion settings.
#[test]
fn fired_cycle_of_the_built_in_engine() {
    let o = vengine(&["cycle", "--summary", "--exhaust-k", "900", "--cycles", "5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    assert!(csv.lines().next().unwrap().ends_with(
        "mass_balance,energy_balance,fuel_mass_kg,heat_released_j,wall_heat_j,residual_fraction,ignition_delay_deg,burn_deg,exhaust_temperature_k"
    ));
    // the exhausted gas between the exhaust's 900 K and the burned charge's peak
    let exhaust = *column(&csv, "exhaust_temperature_k").last().unwrap();
    assert!(exhaust > 900.0 && exhaust < 2500.0, "{exhaust}");
    let fuel = column(&csv, "fuel_mass_kg");
    let air = column(&csv, "inducted_mass_kg");
    for (f, a) in fuel.iter().zip(&air) {
        assert!((f * 14.7 / a - 1.0).abs() < 1e-9, "{f} {a}");
    }
    let heat = *column(&csv, "heat_released_j").last().unwrap();
    let released = fuel[3] * 43.4e6 * (1.0 - (-5.0f64).exp());
    // the heat follows the fresh charge as it burns, integrated under the error control
    // (measured 4.5e-8 at its 1e-5)
    assert!((heat / released - 1.0).abs() < 1e-6, "{heat} vs {released}");
    // burned gas left from the previous cycle: a few per cent at wide-open throttle
    let residual = *column(&csv, "residual_fraction").last().unwrap();
    assert!(residual > 0.01 && residual < 0.15, "{residual}");
    assert!(*column(&csv, "imep_gross_pa").last().unwrap() > 5e5);
    assert!(stderr(&o).starts_with("vengine cycle: thesis-appendix-a: cycle 5 of 5"));
    assert!(column(&csv, "wall_heat_j").iter().all(|q| *q == 0.0));
    // walls at 450 K take a fifth of the heat, and some of the work
    let cooled = vengine(&[
        "cycle",
        "--summary",
        "--exhaust-k",
        "900",
        "--cycles",
        "5",
        "--wall-k",
        "450",
    ]);
    assert!(cooled.status.success(), "{}", stderr(&cooled));
    let cooled = stdout(&cooled);
    let lost = -*column(&cooled, "wall_heat_j").last().unwrap();
    let burned = *column(&cooled, "heat_released_j").last().unwrap();
    assert!(
        lost > 0.1 * burned && lost < 0.4 * burned,
        "{lost} of {burned}"
    );
    assert!(
        column(&cooled, "imep_net_pa").last().unwrap()
            < column(&csv, "imep_net_pa").last().unwrap()
    );
    // MBT: the search's spark gives more work than 5° either side of it
    let imep_at = |extra: &[&str]| {
        let mut a = vec![
            "cycle",
            "--summary",
            "--exhaust-k",
            "900",
            "--wall-k",
            "450",
            "--cycles",
            "4",
        ];
        a.extend_from_slice(extra);
        let o = vengine(&a);
        assert!(o.status.success(), "{}", stderr(&o));
        (
            *column(&stdout(&o), "imep_net_pa").last().unwrap(),
            stderr(&o),
        )
    };
    let (best, log) = imep_at(&["--mbt"]);
    let spark: f64 = log
        .split("MBT spark ")
        .nth(1)
        .and_then(|r| r.split('°').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no MBT line: {log}"));
    for other in [spark - 5.0, spark + 5.0] {
        let (imep, _) = imep_at(&["--spark-deg", &other.to_string()]);
        assert!(imep < best, "{other}°: {imep} ≥ {best}");
    }
    rejected(&vengine(&["cycle", "--wall-k", "0"]), &["--wall-k"]);
    rejected(&vengine(&["cycle", "--spark-deg", "500"]), &["--spark-deg"]);
    rejected(&vengine(&["cycle", "--burn-deg", "0"]), &["--burn-deg"]);
    rejected(&vengine(&["cycle", "--afr", "nan"]), &["--afr"]);
    // λ = 6/14.6 = 0.41: richer than the products are modelled for
    rejected(
        &vengine(&["cycle", "--afr", "6"]),
        &["--afr 6", "λ = 0.411"],
    );
    rejected(&vengine(&["cycle", "--fuel-hc", "0"]), &["--fuel-hc"]);
    rejected(&vengine(&["cycle", "--wiebe-a", "-1"]), &["--wiebe-a"]);
}

/// Chen–Flynn friction and brake torque, against a hand evaluation from the run's own peak
/// pressure and the stroke read off its volume trace.
#[test]
fn brake_torque_from_chen_flynn_friction() {
    let args = [
        "cycle",
        "--exhaust-k",
        "900",
        "--wall-k",
        "450",
        "--cycles",
        "3",
    ];
    let o = vengine(
        &[
            &args[..],
            &["--summary", "--chen-flynn", "40000,0.005,9000,90"],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    let last = |c: &str| *column(&csv, c).last().unwrap();
    let trace = stdout(&vengine(&args));
    let volume = column(&trace, "volume_m3");
    let (vmax, vmin) = volume
        .iter()
        .fold((0.0f64, f64::INFINITY), |(a, b), v| (a.max(*v), b.min(*v)));
    let swept = vmax - vmin; // to the 0.5° sampling of the volume's extremes
    let area = std::f64::consts::PI * 0.072f64.powi(2) / 4.0;
    let piston_speed = 2.0 * (swept / area) * 3000.0 / 60.0;
    let fmep = 40000.0
        + 0.005 * last("peak_pressure_pa")
        + 9000.0 * piston_speed
        + 90.0 * piston_speed.powi(2);
    assert!(
        (last("fmep_pa") / fmep - 1.0).abs() < 1e-6,
        "{} vs {fmep}",
        last("fmep_pa")
    );
    assert_eq!(last("bmep_pa"), last("imep_net_pa") - last("fmep_pa"));
    let torque = last("bmep_pa") * 4.0 * swept / (4.0 * std::f64::consts::PI);
    assert!(
        (last("brake_torque_nm") / torque - 1.0).abs() < 1e-6,
        "{} vs {torque}",
        last("brake_torque_nm")
    );
    rejected(
        &vengine(&["cycle", "--chen-flynn", "1,2"]),
        &["--chen-flynn"],
    );
    rejected(
        &vengine(&["cycle", "--chen-flynn", "1,2,-3,4"]),
        &["--chen-flynn"],
    );
}

/// Virtual mapping of the built-in engine: the trends a calibration engineer expects, and a
/// run that resumes from its output without recomputing finished points.
#[test]
fn map_of_the_built_in_engine_and_its_resume() {
    let base = [
        "map",
        "--rpm-list",
        "2000,4000",
        "--throttle-list",
        "10,40",
        "--cycles",
        "3",
        "--steps-per-cycle",
        "360",
    ];
    let o = vengine(&base);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    assert!(csv.starts_with("rpm,throttle_deg,torque_nm,map_pa,volumetric_efficiency,air_mass_kg_per_cycle,imep_pa,mbt_spark_deg"));
    let (map, torque, air) = (
        column(&csv, "map_pa"),
        column(&csv, "torque_nm"),
        column(&csv, "air_mass_kg_per_cycle"),
    );
    assert_eq!(map.len(), 4);
    for k in [0, 2] {
        // rows: (2000, 10), (2000, 40), (4000, 10), (4000, 40)
        assert!(map[k] < map[k + 1] && map[k + 1] < 1e5, "{map:?}");
        assert!(
            torque[k] < torque[k + 1] && air[k] < air[k + 1],
            "{torque:?} {air:?}"
        );
    }
    // part load at the higher speed draws the manifold down further
    assert!(map[2] < map[0], "{map:?}");
    // the fuel consumption on the indicated work: the fuel of four cylinders over the work of
    // a cycle, T·4π, in g/kWh; the indicated efficiency 1/(sfc·LHV) under the air-standard
    // Otto cycle's 1 − r^(1−γ) at r = 10, γ = 1.3 (0.499), and the part load's pumping costing
    // fuel: consumption falls with load
    let (fuel, sfc) = (column(&csv, "fuel_kg_per_cycle"), column(&csv, "sfc_g_kwh"));
    for k in 0..4 {
        let by_hand = 4.0 * fuel[k] / (torque[k] * 4.0 * std::f64::consts::PI) * 3.6e9;
        assert!(
            (sfc[k] / by_hand - 1.0).abs() < 1e-12,
            "{} vs {by_hand}",
            sfc[k]
        );
        // the fuel is the air's at 14.7
        assert!((fuel[k] * 14.7 / air[k] - 1.0).abs() < 1e-9);
        let efficiency = 3.6e9 / (sfc[k] * 43.4e6);
        assert!(
            efficiency > 0.2 && efficiency < 1.0 - 10f64.powf(-0.3),
            "{efficiency}"
        );
    }
    assert!(sfc[1] < sfc[0] && sfc[3] < sfc[2], "{sfc:?}");
    // with friction the consumption is the brake one, on the brake torque: higher
    let braked = vengine(&[
        "map",
        "--rpm-list",
        "2000",
        "--throttle-list",
        "40",
        "--cycles",
        "3",
        "--steps-per-cycle",
        "360",
        "--chen-flynn",
        "40000,0.005,9000,90",
    ]);
    assert!(braked.status.success(), "{}", stderr(&braked));
    let b = stdout(&braked);
    let (brake_sfc, brake_torque) = (column(&b, "sfc_g_kwh")[0], column(&b, "torque_nm")[0]);
    let by_hand = 4.0 * fuel[1] / (brake_torque * 4.0 * std::f64::consts::PI) * 3.6e9;
    assert!(
        (brake_sfc / by_hand - 1.0).abs() < 1e-12,
        "{brake_sfc} vs {by_hand}"
    );
    assert!(
        brake_torque < torque[1] && brake_sfc > sfc[1],
        "{brake_sfc} vs {}",
        sfc[1]
    );
    for s in column(&csv, "mbt_spark_deg") {
        assert!(s > 0.0 && s < 60.0, "{s}");
    }
    // resume: a second run finds every point done; a removed row is recomputed alone
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-map");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("map.csv");
    let _ = std::fs::remove_file(&path);
    let with_output = |extra: &[&str]| {
        let mut a = base.to_vec();
        a.extend_from_slice(&["--output", path.to_str().unwrap()]);
        a.extend_from_slice(extra);
        let o = vengine(&a);
        assert!(o.status.success(), "{}", stderr(&o));
        stderr(&o)
    };
    assert!(with_output(&[]).contains("4 to compute"));
    let full = std::fs::read_to_string(&path).unwrap();
    assert!(with_output(&[]).contains("0 to compute"));
    assert_eq!(std::fs::read_to_string(&path).unwrap(), full);
    let mut lines: Vec<&str> = full.lines().collect();
    let removed = lines.remove(2);
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    assert!(with_output(&[]).contains("1 to compute"));
    let again = std::fs::read_to_string(&path).unwrap();
    assert_eq!(again.lines().count(), 5);
    assert!(
        again.lines().any(|l| l == removed),
        "the recomputed row differs:\n{removed}\n{again}"
    );
    // a last row cut off mid-write (no newline: a full disk, a power loss), here half a row
    // or a whole one short of its newline, is taken off and its point computed again; it was
    // refused, or (cut within its last number) taken as done with that number short, and the
    // next row appended ran on from it (regression)
    for cut in [removed.len() / 2, removed.len()] {
        std::fs::write(&path, lines.join("\n") + "\n" + &removed[..cut]).unwrap();
        let e = with_output(&[]);
        assert!(
            e.contains("line 5: the last row was cut off mid-write") && e.contains("1 to compute"),
            "{e}"
        );
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            lines.join("\n") + "\n" + removed + "\n"
        );
    }
    // the header alone, cut off before its newline: given it, every point computed
    std::fs::write(&path, lines[0]).unwrap();
    assert!(with_output(&[]).contains("4 to compute"));
    let rows = std::fs::read_to_string(&path).unwrap();
    assert!(
        rows.starts_with(&format!("{}\n", lines[0])) && rows.lines().count() == 5,
        "{rows}"
    );
    // a row that is not one is refused naming its line
    std::fs::write(&path, lines.join("\n") + "\n1,2,3\n" + removed + "\n").unwrap();
    let mut a = base.to_vec();
    a.extend_from_slice(&["--output", path.to_str().unwrap()]);
    rejected(
        &vengine(&a),
        &["map.csv: line 5: cannot resume from the row \"1,2,3\""],
    );
    std::fs::write(&path, &again).unwrap();
    // rows of other settings are not mixed in: another tolerance or cycle count is refused,
    // naming what differs, and so is a map without the record of its settings
    let mut a = base.to_vec();
    a.extend_from_slice(&["--output", path.to_str().unwrap(), "--tolerance", "0.0001"]);
    rejected(&vengine(&a), &["conditions.tolerance", "differ"]);
    let mut a = base.to_vec();
    a[6] = "4";
    a.extend_from_slice(&["--output", path.to_str().unwrap()]);
    rejected(&vengine(&a), &["cycles"]);
    assert_eq!(std::fs::read_to_string(&path).unwrap(), again);
    let record = dir.join("map.csv.run.toml");
    let kept = std::fs::read_to_string(&record).unwrap();
    std::fs::remove_file(&record).unwrap();
    let mut a = base.to_vec();
    a.extend_from_slice(&["--output", path.to_str().unwrap()]);
    rejected(&vengine(&a), &["cannot resume", "record"]);
    std::fs::write(&record, kept).unwrap();
    // a file that is not a map is not appended to
    std::fs::write(&path, "something else\n").unwrap();
    let mut a = base.to_vec();
    a.extend_from_slice(&["--output", path.to_str().unwrap()]);
    rejected(&vengine(&a), &["not a map"]);
    rejected(
        &vengine(&["map", "--throttle-list", "0"]),
        &["--throttle-list"],
    );
    rejected(&vengine(&["map", "--rpm-list", "-5"]), &["--rpm-list"]);
    rejected(
        &vengine(&["map", "--engine", "examples/engines/inline-3.toml"]),
        &["[throttle]"],
    );
    // files written after the work, refused before it where their directory does not exist
    for (flag, file) in [
        ("--output", "/nonexistent/map.csv"),
        ("--fit", "/nonexistent/fit.toml"),
        ("--dcm", "/nonexistent/map.dcm"),
        ("--plot", "/nonexistent/map.svg"),
    ] {
        let o = vengine(&["map", flag, file]);
        rejected(&o, &[flag, "no directory /nonexistent"]);
        assert!(!stderr(&o).contains("to compute"), "{}", stderr(&o));
    }
}

/// The step table's gas torque is the gas force on the piston through the exact kinematics:
/// over a cycle its work ∮T·dθ is the cycle's indicated work IMEP·V_s (virtual work; the
/// constant crankcase pressure does none), for the fired and the motored engine.
#[test]
fn the_gas_torque_does_the_indicated_work() {
    for command in ["cycle", "motored"] {
        let args = [
            command,
            "--exhaust-k",
            "900",
            "--wall-k",
            "450",
            "--cycles",
            "3",
        ];
        let trace = vengine(&args);
        assert!(trace.status.success(), "{}", stderr(&trace));
        let trace = stdout(&trace);
        let torque = column(&trace, "gas_torque_nm");
        let volume = column(&trace, "volume_m3");
        let step = (720.0f64 / torque.len() as f64).to_radians();
        // periodic samples: the trapezoid rule is the plain sum
        let work: f64 = torque.iter().sum::<f64>() * step;
        let summary = stdout(&vengine(&[&args[..], &["--summary"]].concat()));
        let imep = *column(&summary, "imep_net_pa").last().unwrap();
        let swept = volume.iter().cloned().fold(0.0, f64::max)
            - volume.iter().cloned().fold(f64::INFINITY, f64::min);
        let indicated = imep * swept;
        assert!(
            (work - indicated).abs() < 1e-4 * indicated.abs().max(1.0) + 1e-3,
            "{command}: ∮T dθ = {work} J, IMEP·V_s = {indicated} J"
        );
    }
    rejected(
        &vengine(&["cycle", "--crankcase-pa", "-1"]),
        &["--crankcase-pa"],
    );
}

/// `map --fit` writes the mean-value engine fitted to the map's points, and `transient` runs
/// it beside the cycle-by-cycle engine through a throttle step between two of those points.
/// Checked: the fit file's surface, evaluated here from its terms, has the residual it reports
/// against η_v computed here from the map's rows (Eq. 2.5 by hand); both models start and end
/// at the map's steady manifold pressures — the mean-value one to the map's own bisection
/// (its tables hold the map's points: measured 0.8 Pa), the cycle one within 1% (its manifold
/// pulses where the map's is held; measured 0.73%); and in the cycles after the step the mean-value torque runs ahead of the cycle
/// model's, which waits for the cylinders that had already closed their intakes (the
/// induction-to-power delay a mean-value model does not have: the thesis' argument).
/// A small map with its mean-value fit in the test directory `name` (fresh): 2000 and 4000
/// rpm × 5, 10, 20, 40°, 3 cycles of 360 steps, with `extra` flags. Returns the map's and the
/// fit's paths and the run.
fn small_map(name: &str, extra: &[&str]) -> (PathBuf, PathBuf, Output) {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&dir).unwrap();
    let (map, fit) = (dir.join("map.csv"), dir.join("fit.toml"));
    let _ = std::fs::remove_file(&map);
    let args = [
        &[
            "map",
            "--rpm-list",
            "2000,4000",
            "--throttle-list",
            "5,10,20,40",
            "--cycles",
            "3",
            "--steps-per-cycle",
            "360",
            "--output",
            map.to_str().unwrap(),
            "--fit",
            fit.to_str().unwrap(),
        ][..],
        extra,
    ]
    .concat();
    let o = vengine(&args);
    (map, fit, o)
}

/// `map --dcm` writes each computed column as a characteristic map over speed × throttle:
/// every value the CSV's own at its point, to the bit, the axes sorted, and the columns this
/// map did not compute named; a rerun writes it from the output without computing; a map of
/// several sparks, or a file not named .dcm, is refused in one line.
#[test]
fn map_writes_its_tables_as_dcm_characteristic_maps() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-dcm");
    std::fs::create_dir_all(&dir).unwrap();
    let (output, dcm) = (dir.join("map.csv"), dir.join("map.dcm"));
    for old in [&output, &dir.join("map.csv.run.toml"), &dcm] {
        let _ = std::fs::remove_file(old);
    }
    let run = |extra: &[&str]| {
        let mut args = vec![
            "map",
            "--rpm-list",
            "3000,1500",
            "--throttle-list",
            "30,10,86",
            "--fixed-spark",
            "--cycles",
            "3",
            "--steps-per-cycle",
            "360",
        ];
        args.extend_from_slice(extra);
        vengine(&args)
    };
    let (out, dcm_arg) = (output.display().to_string(), dcm.display().to_string());
    let o = run(&["--output", &out, "--dcm", &dcm_arg]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(&output).unwrap();
    let maps = read_dcm(&std::fs::read_to_string(&dcm).unwrap());
    // no MBT at a fixed spark, no friction, no knock model: those are not written
    assert!(
        stderr(&o).contains(
            "not computed in this map, so not written: bmep_pa, fmep_pa, mbt_spark_deg, knock_integral, knock_onset_deg"
        ),
        "{}",
        stderr(&o)
    );
    assert_eq!(maps.len(), 15);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    for (name, (x, y, z)) in &maps {
        assert_eq!(
            (x.as_slice(), y.as_slice()),
            (&[1500.0, 3000.0][..], &[10.0, 30.0, 86.0][..])
        );
        if name == "relative_load_pct" {
            continue; // not a column: checked below
        }
        let k = header.iter().position(|h| h == name).unwrap();
        for (j, &throttle) in y.iter().enumerate() {
            for (i, &rpm) in x.iter().enumerate() {
                let row = rows
                    .iter()
                    .find(|r| r[0] == rpm && r[1] == throttle)
                    .unwrap();
                assert_eq!(
                    z[j][i].to_bits(),
                    row[k].to_bits(),
                    "{name} at {rpm}, {throttle}"
                );
            }
        }
    }
    // over speed × MAP at the pressures of the 1500 rpm points and between them: at each of
    // its points its own value (the table is exact there), midway their mean (linear in MAP),
    // and the speed-density η_v the air over the manifold's density times V_s
    let at_1500: Vec<&Vec<f64>> = {
        let mut r: Vec<&Vec<f64>> = rows.iter().filter(|r| r[0] == 1500.0).collect();
        r.sort_by(|a, b| a[3].total_cmp(&b[3]));
        r
    };
    // a rerun (nothing computed) with `flag` at the 1500 rpm points' values of a quantity and
    // midway between the first two: the axis, the run and the DCM it wrote
    let over_axis = |flag: &str, value: &dyn Fn(&Vec<f64>) -> f64, extra: &[&str]| {
        let mut axis: Vec<f64> = at_1500.iter().map(|r| value(r)).collect();
        axis.insert(1, 0.5 * (axis[0] + axis[1]));
        let axis_arg = axis
            .iter()
            .map(f64::to_string)
            .collect::<Vec<_>>()
            .join(",");
        let o = run(&[&["--output", &out, flag, &axis_arg][..], extra].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(stderr(&o).contains("0 to compute"), "{}", stderr(&o));
        let written = read_dcm(&std::fs::read_to_string(&dcm).unwrap());
        (axis, o, written)
    };
    let (axis, o, over) = over_axis("--dcm-map-axis-pa", &|r| r[3], &["--dcm", &dcm_arg]);
    assert_eq!(over.len(), 15 + 6, "{:?}", over.keys());
    let (x, y, z) = &over["torque_nm_over_map"];
    assert_eq!(
        (x.as_slice(), y.as_slice()),
        (&[1500.0, 3000.0][..], axis.as_slice())
    );
    let close = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-12;
    let torque = |r: &Vec<f64>| r[header.iter().position(|h| *h == "torque_nm").unwrap()];
    assert!(close(z[0][0], torque(at_1500[0])) && close(z[2][0], torque(at_1500[1])));
    assert!(close(z[3][0], torque(at_1500[2])));
    assert!(close(
        z[1][0],
        0.5 * (torque(at_1500[0]) + torque(at_1500[1]))
    ));
    // the offset crank's stroke, √((L+K)² − O²) − √((L−K)² − O²): K 27 mm, L 130 mm, O −5 mm
    let stroke =
        (0.157f64.powi(2) - 0.005f64.powi(2)).sqrt() - (0.103f64.powi(2) - 0.005f64.powi(2)).sqrt();
    let swept = std::f64::consts::FRAC_PI_4 * 0.072f64.powi(2) * stroke;
    let r_air = vengine::analytic::GasModel::nasa_air().gas_constant();
    let (_, _, eta) = &over["volumetric_efficiency_manifold_over_map"];
    for (j, r) in [(0, at_1500[0]), (2, at_1500[1]), (3, at_1500[2])] {
        let density = r[3] / (r_air * 300.0);
        assert!(
            close(eta[j][0], r[5] / (density * swept)),
            "{} at {}",
            eta[j][0],
            r[3]
        );
    }
    // the throttle over MAP, the map's own axis inverted: each point's angle at its MAP
    let (_, _, throttle) = &over["throttle_deg_over_map"];
    for (j, r) in [(0, at_1500[0]), (2, at_1500[1]), (3, at_1500[2])] {
        assert!(
            close(throttle[j][0], r[1]),
            "{} at {}",
            throttle[j][0],
            r[3]
        );
    }
    // the 3000 rpm points' MAPs lie elsewhere: cells beyond them are said to be extrapolated
    assert!(
        stderr(&o).contains("reaches beyond the mapped pressures"),
        "{}",
        stderr(&o)
    );
    // the relative load: the air against the swept volume's at 101325 Pa and 273.15 K, over
    // speed × throttle at every point, and the axis of tables over speed × load exact at the
    // 1500 rpm points' loads (the throttle among them, inverted) and linear between them
    let load = |r: &Vec<f64>| 100.0 * r[5] * r_air * 273.15 / (101_325.0 * swept);
    let (x, y, z) = &over["relative_load_pct"];
    for (j, &t) in y.iter().enumerate() {
        for (i, &n) in x.iter().enumerate() {
            let r = rows.iter().find(|r| r[0] == n && r[1] == t).unwrap();
            assert!(close(z[j][i], load(r)), "{} at {n}, {t}", z[j][i]);
        }
    }
    let (loads, o, over) = over_axis("--dcm-load-axis-pct", &load, &["--dcm", &dcm_arg]);
    assert_eq!(over.len(), 15 + 5, "{:?}", over.keys());
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for (name, k) in [
        ("torque_nm_over_load", column("torque_nm")),
        ("map_pa_over_load", column("map_pa")),
        ("throttle_deg_over_load", column("throttle_deg")),
        (
            "exhaust_temperature_k_over_load",
            column("exhaust_temperature_k"),
        ),
    ] {
        let (x, y, z) = &over[name];
        assert_eq!(
            (x.as_slice(), y.as_slice()),
            (&[1500.0, 3000.0][..], loads.as_slice())
        );
        for (j, r) in [(0, at_1500[0]), (2, at_1500[1]), (3, at_1500[2])] {
            assert!(close(z[j][0], r[k]), "{name}: {} at {}", z[j][0], loads[j]);
        }
        assert!(
            close(z[1][0], 0.5 * (at_1500[0][k] + at_1500[1][k])),
            "{name}"
        );
    }
    assert!(
        stderr(&o).contains("--dcm-load-axis-pct reaches beyond the mapped loads"),
        "{}",
        stderr(&o)
    );
    // over speed × torque at the 1500 rpm points' torques and midway: the throttle, MAP and
    // fuel flow (the fuel of four cylinders, 750 cycles a minute) exact at the points and
    // linear between, and the SFC from that flow at the axis' torque equal to the CSV's own
    // (from the indicated MEP), at the points; a torque axis reaching 0 leaves SFC out
    let (torques, _, over) = over_axis("--dcm-torque-axis-nm", &torque, &["--dcm", &dcm_arg]);
    let torques_arg = torques
        .iter()
        .map(f64::to_string)
        .collect::<Vec<_>>()
        .join(",");
    assert_eq!(over.len(), 15 + 7, "{:?}", over.keys());
    let fuel_flow = |r: &Vec<f64>| r[column("fuel_kg_per_cycle")] * 4.0 * 1500.0 / 2.0 * 60.0;
    for (name, value) in [
        (
            "throttle_deg_over_torque",
            &(|r: &Vec<f64>| r[1]) as &dyn Fn(&Vec<f64>) -> f64,
        ),
        ("map_pa_over_torque", &|r: &Vec<f64>| r[3]),
        ("relative_load_pct_over_torque", &load),
        ("fuel_flow_kg_h_over_torque", &fuel_flow),
        ("sfc_g_kwh_over_torque", &|r: &Vec<f64>| {
            r[column("sfc_g_kwh")]
        }),
    ] {
        let (x, y, z) = &over[name];
        assert_eq!(
            (x.as_slice(), y.as_slice()),
            (&[1500.0, 3000.0][..], torques.as_slice())
        );
        for (j, r) in [(0, at_1500[0]), (2, at_1500[1]), (3, at_1500[2])] {
            assert!(
                close(z[j][0], value(r)),
                "{name}: {} at {}",
                z[j][0],
                torques[j]
            );
        }
        if name != "sfc_g_kwh_over_torque" {
            let mean = 0.5 * (value(at_1500[0]) + value(at_1500[1]));
            assert!(close(z[1][0], mean), "{name}");
        }
    }
    let o = run(&[
        "--output",
        &out,
        "--dcm",
        &dcm_arg,
        "--dcm-torque-axis-nm",
        &format!("0,{}", torques[3]),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("leaves out sfc_g_kwh_over_torque: the torque axis reaches 0 N·m"),
        "{}",
        stderr(&o)
    );
    assert!(
        !read_dcm(&std::fs::read_to_string(&dcm).unwrap()).contains_key("sfc_g_kwh_over_torque")
    );
    // the same tables as CSV matrices in a directory, without a DCM: each the DCM's numbers
    // (the over-torque ones of the run before at the same axis), a header of the speeds, a
    // row at each value of the other axis
    let o = run(&[
        "--output",
        &out,
        "--dcm",
        &dcm_arg,
        "--dcm-torque-axis-nm",
        &torques_arg,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let with_dcm = read_dcm(&std::fs::read_to_string(&dcm).unwrap());
    let tables = dir.join("tables");
    let _ = std::fs::remove_dir_all(&tables);
    std::fs::create_dir_all(&tables).unwrap();
    let tables_arg = tables.display().to_string();
    let o = run(&[
        "--output",
        &out,
        "--tables-dir",
        &tables_arg,
        "--dcm-torque-axis-nm",
        &torques_arg,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_dir(&tables).unwrap().count(), with_dcm.len());
    for (name, (x, y, z)) in &with_dcm {
        let text = std::fs::read_to_string(tables.join(format!("{name}.csv"))).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let corner = if name.ends_with("_over_torque") {
            "torque_nm\\rpm"
        } else {
            "throttle_deg\\rpm"
        };
        assert_eq!(header[0], corner, "{name}");
        let speeds: Vec<f64> = header[1..].iter().map(|v| v.parse().unwrap()).collect();
        assert_eq!(&speeds, x, "{name}");
        for (j, line) in lines.enumerate() {
            let cells: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
            assert_eq!(cells[0].to_bits(), y[j].to_bits(), "{name}");
            for (i, v) in cells[1..].iter().enumerate() {
                assert_eq!(
                    v.to_bits(),
                    z[j][i].to_bits(),
                    "{name} at {}, {}",
                    x[i],
                    y[j]
                );
            }
        }
    }
    for (args, needles) in [
        (
            &["--dcm-torque-axis-nm", "10,20"][..],
            &["--dcm-torque-axis-nm", "--tables-dir"][..],
        ),
        (
            &["--tables-dir", "/nonexistent/tables"],
            &["--tables-dir", "no such directory"],
        ),
        (
            &["--tables-dir", &tables_arg, "--spark-list", "10,20"],
            &["--tables-dir", "one value"],
        ),
    ] {
        rejected(&run(args), needles);
    }
    // one throttle angle gives one pressure a speed: no table over MAP
    rejected(
        &vengine(&[
            "map",
            "--throttle-list",
            "20",
            "--dcm",
            "x.dcm",
            "--dcm-map-axis-pa",
            "5e4,6e4",
        ]),
        &["--dcm-map-axis-pa", "two throttle angles"],
    );
    rejected(
        &vengine(&[
            "map",
            "--throttle-list",
            "20",
            "--dcm",
            "x.dcm",
            "--dcm-load-axis-pct",
            "40,60",
        ]),
        &["--dcm-load-axis-pct", "two throttle angles"],
    );
    for args in [
        &["--dcm-map-axis-pa", "50000,40000", "--dcm", "x.dcm"][..],
        &["--dcm-map-axis-pa", "50000,1e300", "--dcm", "x.dcm"],
        &["--dcm-map-axis-pa", "50000"],
        &["--dcm-load-axis-pct", "20,10", "--dcm", "x.dcm"],
        &["--dcm-load-axis-pct", "20,nan", "--dcm", "x.dcm"],
        &["--dcm-load-axis-pct", "0,50", "--dcm", "x.dcm"],
        &["--dcm-load-axis-pct", "50,2000", "--dcm", "x.dcm"],
        &["--dcm-load-axis-pct", "50"],
        &["--dcm-torque-axis-nm", "20,10", "--dcm", "x.dcm"],
        &["--dcm-torque-axis-nm", "nan,10", "--dcm", "x.dcm"],
        &["--dcm-torque-axis-nm", "10,2e6", "--dcm", "x.dcm"],
        &["--dcm-torque-axis-nm", "10"],
    ] {
        let o = run(args);
        let e = stderr(&o);
        assert!(
            !o.status.success() && e.trim().lines().count() == 1 && e.contains("--dcm"),
            "{args:?}: {e}"
        );
    }
    // rerun: nothing computed, the same file written again from the output
    let o = run(&["--output", &out, "--dcm", &dcm_arg]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = std::fs::read_to_string(&dcm).unwrap();
    std::fs::remove_file(&dcm).unwrap();
    let o = run(&["--output", &out, "--dcm", &dcm_arg]);
    assert!(stderr(&o).contains("0 to compute"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&dcm).unwrap(), before);
    for args in [
        &["--dcm", "tables.txt"][..],
        &["--dcm", "tables.dcm", "--spark-list", "10,20"],
    ] {
        let o = run(args);
        let e = stderr(&o);
        assert!(
            !o.status.success() && e.trim().lines().count() == 1 && e.contains("--dcm"),
            "{args:?}: {e}"
        );
    }
}

/// A map point whose cylinders push more back out through the intake than they draw, even at
/// ambient MAP, is refused in one line naming the point: the built-in engine's long intake
/// closing at 100 rev/min, which wrote a negative air mass and η_v before (a regression);
/// at 150 rev/min the engine draws again. A speed or angle given twice is refused too.
#[test]
fn a_map_point_breathing_backwards_and_a_list_value_twice_are_refused() {
    // after the map's count of its points, the error
    let o = vengine(&["map", "--rpm-list", "100", "--throttle-list", "30"]);
    let e = stderr(&o);
    assert!(!o.status.success() && o.stdout.is_empty(), "{e}");
    let last = e.trim_end().lines().last().unwrap();
    assert!(
        last.starts_with("vengine: error: the point at 100 rev/min, 30°")
            && last.contains("push more back out through the intake")
            && !e.contains("panicked"),
        "{e}"
    );
    // the one cylinder at 100 rev/min and ambient MAP: the same backflow, said
    let o = vengine(&["cycle", "--rpm", "100", "--summary", "--cycles", "4"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("pushes more back out through the intake than it draws")
            && stderr(&o).contains("nothing burns"),
        "{}",
        stderr(&o)
    );
    let out = succeeded(&[
        "map",
        "--rpm-list",
        "150",
        "--throttle-list",
        "30",
        "--fixed-spark",
    ]);
    let row: Vec<f64> = out
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(row[5] > 0.0 && row[4] > 0.0, "{out}");
    for (flag, list) in [
        ("--rpm-list", "3000,2000,3000"),
        ("--throttle-list", "30,30"),
        ("--spark-list", "10,20,10"),
        ("--intake-shift-list", "0,0"),
    ] {
        rejected(&vengine(&["map", flag, list]), &[flag, "is given twice"]);
    }
}

/// A map point that does not settle in its cycles is warned of, naming it and its change: a
/// throttle so nearly shut (C_D 1e-7) that the cylinder breathes back and forth what its
/// exhaust gives it, its inducted mass next to nothing and changing by more than itself.
#[test]
fn a_map_point_that_does_not_settle_is_warned_of() {
    let o = vengine(&[
        "map",
        "--rpm-list",
        "3000",
        "--throttle-list",
        "5",
        "--throttle-cd",
        "1e-7",
        "--fixed-spark",
        "--cycles",
        "3",
        "--steps-per-cycle",
        "360",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let change = column(&stdout(&o), "convergence")[0];
    assert!(change > 1e-3, "{change}");
    assert!(
        stderr(&o).contains("warning: at 3000 rev/min, 5°: the point did not settle"),
        "{}",
        stderr(&o)
    );
    // a map fitted from its output on a rerun, which computes nothing and so warns of nothing
    // while computing, says which points the fit takes unsettled (two cycles leave more than
    // 1e-3 at 3000 rpm, not at 2000 rpm wide open)
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-unsettled");
    std::fs::create_dir_all(&dir).unwrap();
    let (output, fit) = (dir.join("map.csv"), dir.join("fit.toml"));
    for old in [&output, &dir.join("map.csv.run.toml")] {
        let _ = std::fs::remove_file(old);
    }
    let map = |fit_to: Option<&std::path::Path>| {
        let mut args = vec![
            "map".to_string(),
            "--rpm-list".into(),
            "2000,3000".into(),
            "--throttle-list".into(),
            "10,86".into(),
            "--fixed-spark".into(),
            "--cycles".into(),
            "2".into(),
            "--steps-per-cycle".into(),
            "360".into(),
            "--output".into(),
            output.display().to_string(),
        ];
        if let Some(f) = fit_to {
            args.extend(["--fit".into(), f.display().to_string()]);
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = vengine(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        stderr(&o)
    };
    assert!(map(None).contains("the point did not settle"));
    let e = map(Some(&fit));
    assert!(
        !e.contains("the point did not settle")
            && e.contains("warning: the fit takes 3 point(s) that did not settle")
            && e.contains("3000 rev/min, 86°")
            && !e.contains("2000 rev/min, 86°"),
        "{e}"
    );
    // the same point at the throttle's own C_D settles in the default 5 cycles (to 9e-6; 3
    // cycles leave 1e-3) and warns of nothing
    let settled = vengine(&["map", "--rpm-list", "4000", "--throttle-list", "5"]);
    assert!(settled.status.success(), "{}", stderr(&settled));
    assert!(column(&stdout(&settled), "convergence")[0] < 1e-4);
    assert!(
        !stderr(&settled).contains("warning"),
        "{}",
        stderr(&settled)
    );
}

#[test]
fn cycle_and_map_predict_knock_and_pull_the_spark_back_to_it() {
    // the built-in engine wide open at 3000 rpm on ON 95 knocks at a 20° spark, not at 5°
    let knock_at = |spark: &str| {
        let o = vengine(&[
            "cycle",
            "--octane",
            "95",
            "--spark-deg",
            spark,
            "--summary",
            "--cycles",
            "3",
            "--steps-per-cycle",
            "360",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let out = stdout(&o);
        (
            column(&out, "knock_integral")[2],
            column(&out, "knock_onset_deg")[2],
        )
    };
    let (early, onset) = knock_at("20");
    let (late, none) = knock_at("5");
    // ON 30 sparked at TDC autoignites in compression, and is told from knock
    let told = |octane: &str, spark: &str| {
        stderr(&vengine(&[
            "cycle",
            "--octane",
            octane,
            "--spark-deg",
            spark,
            "--cycles",
            "3",
            "--steps-per-cycle",
            "360",
        ]))
        .contains("warning: the charge autoignites before its burn starts")
    };
    assert!(told("30", "0") && !told("95", "20"));
    assert!(early > 1.0 && late < 1.0, "{early} {late}");
    // the onset after TDC, before the 50° burn's end; none where it does not knock
    assert!(
        onset > 0.0 && onset < 30.0 && none.is_nan(),
        "{onset} {none}"
    );
    // `cycle --mbt` runs at the knock-limited spark, which does not knock, just
    let o = vengine(&[
        "cycle",
        "--octane",
        "95",
        "--mbt",
        "--summary",
        "--cycles",
        "3",
        "--steps-per-cycle",
        "360",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("MBT knocks"), "{}", stderr(&o));
    let knock = column(&stdout(&o), "knock_integral")[2];
    assert!(knock < 1.0 && knock > 0.99, "{knock}");
    // without --octane, no knock columns
    let plain = vengine(&[
        "cycle",
        "--summary",
        "--cycles",
        "1",
        "--steps-per-cycle",
        "72",
    ]);
    assert!(!stdout(&plain).contains("knock"));
    // the map's spark: MBT, pulled back to the borderline where MBT knocks
    let map_with = |octane: &str, extra: &[&str]| {
        let mut args = vec![
            "map",
            "--rpm-list",
            "3000",
            "--throttle-list",
            "80",
            "--octane",
            octane,
            "--cycles",
            "3",
            "--steps-per-cycle",
            "360",
        ];
        args.extend_from_slice(extra);
        let o = vengine(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        o
    };
    let map = |octane: &str| map_with(octane, &[]);
    let o = map("95");
    let out = stdout(&o);
    let (spark, mbt) = (
        column(&out, "spark_deg")[0],
        column(&out, "mbt_spark_deg")[0],
    );
    let knock = column(&out, "knock_integral")[0];
    assert!(spark < mbt - 1.0, "spark {spark}° against MBT {mbt}°");
    assert!((knock - 1.0).abs() < 0.01, "{knock}");
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    // a knock margin of 2°: the borderline less 2°, within the searches' 0.05° each
    let o = map_with("95", &["--knock-margin-deg", "2"]);
    let out = stdout(&o);
    let kept = column(&out, "spark_deg")[0];
    assert!(
        (kept - (spark - 2.0)).abs() < 0.1,
        "{kept}° against {spark}° less 2°"
    );
    assert_eq!(column(&out, "mbt_spark_deg")[0], mbt);
    assert!(column(&out, "knock_integral")[0] < 0.9);
    // a margin wider than the borderline's advance: held at TDC, which does not knock, and
    // warned of
    let o = map_with("95", &["--knock-margin-deg", "10"]);
    assert_eq!(column(&stdout(&o), "spark_deg")[0], 0.0);
    assert!(column(&stdout(&o), "knock_integral")[0] < 1.0);
    assert!(
        stderr(&o).contains("at 3000 rev/min, 80°: the spark is held at the latest searched")
            && stderr(&o).contains("short of the 10.0° knock margin"),
        "{}",
        stderr(&o)
    );
    // and `cycle --mbt` says MBT is within the margin of knocking
    let o = vengine(&[
        "cycle",
        "--octane",
        "95",
        "--knock-margin-deg",
        "2",
        "--mbt",
        "--cycles",
        "3",
        "--steps-per-cycle",
        "360",
    ]);
    assert!(
        stderr(&o).contains("MBT knocks or within 2.0° of knocking"),
        "{}",
        stderr(&o)
    );
    // a fuel that knocks at every spark: the latest searched, and a warning naming the point
    let o = map("60");
    assert_eq!(column(&stdout(&o), "spark_deg")[0], 0.0);
    assert!(column(&stdout(&o), "knock_integral")[0] > 1.0);
    assert!(
        stderr(&o).contains(
            "warning: at 3000 rev/min, 80°: the engine knocks even at the latest spark searched"
        ),
        "{}",
        stderr(&o)
    );
    // calibrated to a borderline spark of 12°: the A printed makes the integral 1 there (it
    // goes as 1/A), and the knock-limited spark MBT's search then finds is that 12°
    let o = vengine(&[
        "cycle",
        "--octane",
        "95",
        "--spark-deg",
        "12",
        "--knock-borderline",
        "--cycles",
        "3",
        "--steps-per-cycle",
        "360",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    let constants = e
        .split("run with --knock-constants ")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .unwrap_or_else(|| panic!("{e}"))
        .to_string();
    let at = |extra: &[&str]| {
        let mut args = vec![
            "cycle",
            "--octane",
            "95",
            "--knock-constants",
            &constants,
            "--summary",
            "--cycles",
            "3",
            "--steps-per-cycle",
            "360",
        ];
        args.extend_from_slice(extra);
        let o = vengine(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        o
    };
    let knock = column(&stdout(&at(&["--spark-deg", "12"])), "knock_integral")[2];
    // measured 4e-16: the integral scales exactly as 1/A, to the sum's rounding
    assert!((knock - 1.0).abs() < 1e-14, "{knock}");
    let e = stderr(&at(&["--mbt"]));
    let limited: f64 = e
        .split("knock-limited spark ")
        .nth(1)
        .and_then(|rest| rest.split('°').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("{e}"));
    assert!((limited - 12.0).abs() <= 0.1, "{limited}° from {e}");
    // one line, non-zero exit, for a bad octane or constants
    for args in [
        &["cycle", "--octane", "0"][..],
        &["cycle", "--octane", "nan"],
        &["cycle", "--octane", "95", "--knock-constants", "17.68"],
        &[
            "cycle",
            "--octane",
            "95",
            "--knock-constants",
            "17.68,-3800",
        ],
        &["map", "--octane", "200"],
        &["cycle", "--octane", "95", "--mbt", "--cycles", "1"],
        &["cycle", "--octane", "95", "--knock-margin-deg", "-1"],
        &[
            "cycle",
            "--octane",
            "95",
            "--knock-borderline",
            "--cycles",
            "1",
        ],
        &["map", "--octane", "95", "--knock-margin-deg", "nan"],
        &["map", "--octane", "95", "--knock-margin-deg", "25"],
    ] {
        let o = vengine(args);
        assert!(!o.status.success(), "{args:?}");
        let e = stderr(&o);
        assert!(
            e.trim().lines().count() == 1
                && (e.contains("--octane")
                    || e.contains("--knock-constants")
                    || e.contains("--knock-margin-deg")
                    || e.contains("--knock-borderline")
                    || e.contains("--cycles")),
            "{args:?}: {e}"
        );
    }
}

/// `transient --summary` on `fit`: the throttle step from 10° to 20° at 2000 rpm, 0.1 s into a
/// 0.6 s window (cycles of 60 ms), with `extra` flags.
fn throttle_step(fit: &std::path::Path, extra: &[&str]) -> Output {
    throttle_step_by_step(fit, &[&["--summary"][..], extra].concat())
}

/// The same throttle step as [`throttle_step`], written step by step (no `--summary`).
fn throttle_step_by_step(fit: &std::path::Path, extra: &[&str]) -> Output {
    let args = [
        &[
            "transient",
            "--fit",
            fit.to_str().unwrap(),
            "--rpm",
            "2000",
            "--from-deg",
            "10",
            "--to-deg",
            "20",
            "--step-at-s",
            "0.1",
            "--duration-s",
            "0.6",
        ][..],
        extra,
    ]
    .concat();
    vengine(&args)
}

/// `transient --spark-map`: the cycle model follows the map's sparks (here knock-limited, on
/// ON 95, from 0.9° to 15.3°) instead of their mean. With every spark of the table the mean
/// it is the run without the flag, to the bit; with the map's own the torque and the knock
/// move the way the spark does, settled before and after the step, and after it the torque
/// lands nearer the mean-value model's, which holds the map's; a fit without a table is
/// refused in one line.
#[test]
fn a_transient_follows_the_map_s_sparks() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-spark-map");
    std::fs::create_dir_all(&dir).unwrap();
    let (map, fit) = (dir.join("map.csv"), dir.join("fit.toml"));
    let _ = std::fs::remove_file(&map);
    // the map into `map` (resumed if it is there) and its fit
    let map_into = |extra: &[&str], fit: &std::path::Path| {
        vengine(
            &[
                &[
                    "map",
                    "--rpm-list",
                    "2000,3000",
                    "--throttle-list",
                    "10,20,40",
                    "--cycles",
                    "3",
                    "--output",
                    map.to_str().unwrap(),
                    "--fit",
                    fit.to_str().unwrap(),
                ][..],
                extra,
            ]
            .concat(),
        )
    };
    let mapped = |extra: &[&str], fit: &std::path::Path| {
        let _ = std::fs::remove_file(&map);
        let o = map_into(extra, fit);
        assert!(o.status.success(), "{}", stderr(&o));
    };
    mapped(&["--octane", "95"], &fit);
    let text = std::fs::read_to_string(&fit).unwrap();
    let parsed: toml::Value = toml::from_str(&text).unwrap();
    let mean = parsed["spark_deg"].as_float().unwrap();
    assert_eq!(parsed["spark_table"].as_array().unwrap().len(), 6);
    // every spark the mean: the same run as without the flag
    let mut flat = parsed.clone();
    for q in flat["spark_table"].as_array_mut().unwrap() {
        q.as_array_mut().unwrap()[2] = toml::Value::Float(mean);
    }
    let flat_fit = dir.join("flat.toml");
    std::fs::write(&flat_fit, toml::to_string(&flat).unwrap()).unwrap();
    let plain = throttle_step(&flat_fit, &[]);
    assert!(plain.status.success(), "{}", stderr(&plain));
    assert_eq!(
        stdout(&throttle_step(&flat_fit, &["--spark-map"])),
        stdout(&plain)
    );
    // the map's own sparks: at 10° of throttle (the first cycle, settled) 12.5° against the
    // mean's 7.7°, so more torque and more knock; at 20° (the last) 2.5°, so less of both, and
    // the torque nearer the mean-value model's, which holds the map's
    let (mean_spark, followed) = (
        throttle_step(&fit, &[]),
        throttle_step(&fit, &["--spark-map"]),
    );
    assert!(followed.status.success(), "{}", stderr(&followed));
    let (a, b) = (stdout(&mean_spark), stdout(&followed));
    let last = column(&b, "cycle").len() - 1;
    let (torque_a, torque_b) = (column(&a, "torque_nm"), column(&b, "torque_nm"));
    let (knock_a, knock_b) = (
        column(&a, "knock_integral_max"),
        column(&b, "knock_integral_max"),
    );
    assert!(
        torque_b[0] > torque_a[0] && knock_b[0] > knock_a[0],
        "at 10°: {torque_b:?} {knock_b:?} against {torque_a:?} {knock_a:?}"
    );
    assert!(
        torque_b[last] < torque_a[last] && knock_b[last] < knock_a[last],
        "at 20°: {torque_b:?} {knock_b:?} against {torque_a:?} {knock_a:?}"
    );
    // the spark of each cycle is its own: the ECU asked again at the intake's closing, the
    // cycles just after the step are sparked at their own MAP and knock no more than the
    // settled engine, within 2% (measured 0.4%: 1.009 against 1.005; asked only a cycle
    // ahead, at the MAP before the step, they reached 1.77 against a settled 1.04)
    let peak = knock_b.iter().copied().fold(0.0, f64::max);
    assert!(peak < 1.02 * knock_b[last], "{knock_b:?}");
    let mean_value = column(&b, "torque_nm_mean_value")[last];
    assert!(
        (torque_b[last] - mean_value).abs() < 0.5 * (torque_a[last] - mean_value).abs(),
        "{} and {} against {mean_value}",
        torque_b[last],
        torque_a[last]
    );
    // the reduced engine's tables, the whole engine's made through the same ECU, hold its
    // sparks: settled within 1% of the cycle model's torque (measured 0.03%), every cycle
    // within 1.5% (1.23%, at 10° before the step, where the spark moves most with the load)
    let traced = throttle_step(&fit, &["--spark-map", "--traced", "6"]);
    assert!(traced.status.success(), "{}", stderr(&traced));
    let t = stdout(&traced);
    assert_eq!(column(&t, "torque_nm"), torque_b);
    let (errors, _) = traced_errors(&t);
    assert!(
        errors[last] < 0.01 && largest(&errors) < 0.015,
        "{errors:?}"
    );
    // a map at a fixed spark keeps no table. Regression: a fixed-spark map with --output
    // read its rows back as points of their own spark, so --fit found none of the run's
    // ("no point of the map fired") and a rerun computed every point again
    let fixed = dir.join("fixed.toml");
    mapped(&["--fixed-spark"], &fixed);
    let again = map_into(&["--fixed-spark"], &fixed);
    assert!(
        stderr(&again).contains("6 already in the output, 0 to compute"),
        "{}",
        stderr(&again)
    );
    rejected(
        &throttle_step(&fixed, &["--spark-map"]),
        &["--spark-map", "holds no spark table"],
    );
}

/// The reduced engine's relative errors against the cycle model, cycle by cycle, in the
/// output of a `transient --summary --traced` run: |traced/cycle − 1| of the torque
/// (`torque_nm_traced` against `torque_nm`) and of the MAP.
fn traced_errors(csv: &str) -> (Vec<f64>, Vec<f64>) {
    let errors = |name: &str| {
        let (cycle, traced) = (column(csv, name), column(csv, &format!("{name}_traced")));
        traced
            .iter()
            .zip(&cycle)
            .map(|(t, c)| (t / c - 1.0).abs())
            .collect()
    };
    (errors("torque_nm"), errors("map_pa"))
}

/// The largest of `values`.
fn largest(values: &[f64]) -> f64 {
    values.iter().copied().fold(0.0, f64::max)
}

/// The map's manifold pressure (Pa) at `rpm` and `throttle` (°), from its CSV.
fn map_pa_at(csv: &str, rpm: f64, throttle: f64) -> f64 {
    let (speeds, angles) = (column(csv, "rpm"), column(csv, "throttle_deg"));
    let k = (0..speeds.len())
        .find(|&k| speeds[k] == rpm && angles[k] == throttle)
        .unwrap();
    column(csv, "map_pa")[k]
}

/// A map too small for the fit's polynomial surfaces (two speeds × two throttles: four points
/// against the six terms their four pressures and two speeds give) still makes the mean-value
/// engine's tables: the fit is written without the surfaces, the transient runs on the
/// tables, and `--polynomial` is refused in one line naming why.
#[test]
fn a_map_too_small_for_the_polynomials_keeps_its_tables() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-small-fit");
    std::fs::create_dir_all(&dir).unwrap();
    let (map, fit) = (dir.join("map.csv"), dir.join("fit.toml"));
    let _ = std::fs::remove_file(&map);
    let o = vengine(&[
        "map",
        "--rpm-list",
        "2000,4000",
        "--throttle-list",
        "10,20",
        "--cycles",
        "3",
        "--output",
        map.to_str().unwrap(),
        "--fit",
        fit.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(
            "their tables, no polynomials: its map's 4 points are fewer than the surface's 6 terms"
        ),
        "{}",
        stderr(&o)
    );
    let text = std::fs::read_to_string(&fit).unwrap();
    assert!(!text.contains("polynomial"), "{text}");
    let file: toml::Value = toml::from_str(&text).unwrap();
    assert_eq!(
        file["volumetric_efficiency"]["points"]
            .as_array()
            .unwrap()
            .len(),
        4
    );
    let o = throttle_step(&fit, &["--settle-cycles", "5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // the tables hold the map's points: settled at 10°, the mean-value model is the map's
    let at = map_pa_at(&std::fs::read_to_string(&map).unwrap(), 2000.0, 10.0);
    let mean = column(&stdout(&o), "map_pa_mean_value")[0];
    assert!((mean - at).abs() < 2.0, "{mean} vs {at}");
    rejected(
        &throttle_step(&fit, &["--polynomial"]),
        &["no polynomial surfaces", "4 points", "6 terms"],
    );
}

/// An engine other than the built-in four, the example inline six (120° firing intervals, four
/// valves a cylinder): mapped, fitted and stepped as the four is. The fit is the six's (its
/// cylinders and displacement), and the throttle step's cycle model settles before and after
/// it within 1% of the map's quasi-steady MAP, the mean-value model on it within the search's
/// tolerance.
#[test]
fn the_inline_six_is_mapped_fitted_and_stepped() {
    let six = "examples/engines/inline-6.toml";
    let (map, fit, o) = small_map("cli-six", &["--engine", six]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("inline-6-example: 8 points"),
        "{}",
        stderr(&o)
    );
    let file: toml::Value = toml::from_str(&std::fs::read_to_string(&fit).unwrap()).unwrap();
    assert_eq!(file["cylinders"].as_integer(), Some(6));
    // 6 × π/4·B²·2K: 84 mm bore, 37.5 mm crank radius
    let displacement = 6.0 * std::f64::consts::FRAC_PI_4 * 0.084f64.powi(2) * 0.075;
    let v_d = file["displacement_m3"].as_float().unwrap();
    assert!((v_d / displacement - 1.0).abs() < 1e-12, "{v_d}");
    let csv = std::fs::read_to_string(&map).unwrap();
    let at = |a: f64| map_pa_at(&csv, 2000.0, a);
    let o = throttle_step(&fit, &["--engine", six]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = stdout(&o);
    let (cycle_map, mean_map) = (column(&t, "map_pa"), column(&t, "map_pa_mean_value"));
    assert_eq!(cycle_map.len(), 10);
    for (k, a) in [(0, 10.0), (9, 20.0)] {
        assert!(
            (mean_map[k] - at(a)).abs() < 2.0,
            "{} vs {}",
            mean_map[k],
            at(a)
        );
        assert!(
            (cycle_map[k] / at(a) - 1.0).abs() < 0.01,
            "{} vs {}",
            cycle_map[k],
            at(a)
        );
    }
}

/// The example 90° V-twin (both rods on one pin, firing 270° and 450° apart, one plenum):
/// mapped and fitted as the four is, the fit the twin's; its manifold pulses once a cylinder's
/// intake, the pressure's lows 270° and 450° apart as its firing; and the cycle model behind a
/// plenum ten times its displacement settles within 1% of the quasi-steady map's MAP, nearer
/// than behind the default plenum of twice it, where the uneven pulses move the mean.
#[test]
fn the_v_twin_is_mapped_and_its_manifold_pulses_as_it_fires() {
    let twin = "examples/engines/v-twin-90.toml";
    let (map, fit, o) = small_map("cli-twin", &["--engine", twin]);
    assert!(o.status.success(), "{}", stderr(&o));
    let file: toml::Value = toml::from_str(&std::fs::read_to_string(&fit).unwrap()).unwrap();
    assert_eq!(file["cylinders"].as_integer(), Some(2));
    // 2 × π/4·B²·2K: 94 mm bore, 35.75 mm crank radius
    let displacement = 2.0 * std::f64::consts::FRAC_PI_4 * 0.094f64.powi(2) * 0.0715;
    let v_d = file["displacement_m3"].as_float().unwrap();
    assert!((v_d / displacement - 1.0).abs() < 1e-12, "{v_d}");
    let quasi_steady = map_pa_at(&std::fs::read_to_string(&map).unwrap(), 2000.0, 10.0);
    let held = |extra: &[&str]| {
        let mut args = vec![
            "transient",
            "--engine",
            twin,
            "--fit",
            fit.to_str().unwrap(),
            "--rpm",
            "2000",
            "--from-deg",
            "10",
            "--to-deg",
            "10",
            "--duration-s",
            "0.12",
        ];
        args.extend_from_slice(extra);
        succeeded(&args)
    };
    // the step table over two cycles at 2000 rpm (12 000°/s): the lows of the manifold's
    // pressure, one a cylinder's intake stroke
    let steps = held(&[]);
    let (time, pressure) = (column(&steps, "time_s"), column(&steps, "map_pa"));
    let lows: Vec<f64> = (1..pressure.len() - 1)
        .filter(|&k| pressure[k] < pressure[k - 1] && pressure[k] <= pressure[k + 1])
        .map(|k| time[k] * 12_000.0)
        .collect();
    assert_eq!(lows.len(), 4, "{lows:?}");
    let gaps: Vec<f64> = lows.windows(2).map(|w| w[1] - w[0]).collect();
    let (short, long) = if gaps[0] < gaps[1] {
        (270.0, 450.0)
    } else {
        (450.0, 270.0)
    };
    for (gap, expected) in gaps.iter().zip([short, long, short]) {
        assert!((gap - expected).abs() < 3.0, "lows {gaps:?}° apart");
    }
    // the mean MAP against the quasi-steady map's, behind plenums of 2 and 10 L (the default
    // is twice the displacement), settled
    let mean_map = |litres: &str| {
        let t = held(&[
            "--manifold-l",
            litres,
            "--settle-cycles",
            "100",
            "--summary",
        ]);
        column(&t, "map_pa")[0]
    };
    let (small, large) = (
        (mean_map("2") / quasi_steady - 1.0).abs(),
        (mean_map("10") / quasi_steady - 1.0).abs(),
    );
    assert!(
        large < 0.01 && large < small,
        "{small} behind 2 L, {large} behind 10 L"
    );
}

/// An engine file's `[manifolds]` are the transient's defaults: its intake and exhaust volumes
/// and tailpipe give, to the bit, the run the flags give on the built-in engine, and a flag
/// overrides the file's value.
#[test]
fn the_engine_file_s_manifolds_are_the_transient_s_defaults() {
    let (_, fit, o) = small_map("cli-manifolds", &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let engine = engine_file(
        "with-manifolds",
        &format!(
            "{}\n[manifolds]\nintake_volume_m3 = 0.004\nexhaust_volume_m3 = 0.003\ntailpipe_area_m2 = 0.0012\n",
            std::fs::read_to_string("examples/engines/appendix-a.toml").unwrap()
        ),
    );
    let engine = engine.to_str().unwrap();
    let run = |extra: &[&str]| {
        let o = throttle_step(&fit, &[&["--settle-cycles", "3"][..], extra].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        stdout(&o)
    };
    let flags = ["--exhaust-l", "3", "--tailpipe-mm2", "1200"];
    let from_file = run(&["--engine", engine]);
    assert_eq!(
        from_file,
        run(&[&flags[..], &["--manifold-l", "4"]].concat())
    );
    assert!(
        from_file.lines().next().unwrap().contains(",exhaust_pa,"),
        "{from_file}"
    );
    let overridden = run(&["--engine", engine, "--manifold-l", "2"]);
    assert_ne!(overridden, from_file);
    assert_eq!(
        overridden,
        run(&[&flags[..], &["--manifold-l", "2"]].concat())
    );
}

/// `transient --summary` on `fit` at 20° of throttle, the speed ramped from 2000 rpm to `to_rpm`
/// at 5000 rpm/s over a window of `duration_s`, with `extra` flags.
fn ramped(fit: &std::path::Path, to_rpm: &str, duration_s: &str, extra: &[&str]) -> Output {
    vengine(
        &[
            &[
                "transient",
                "--fit",
                fit.to_str().unwrap(),
                "--rpm",
                "2000",
                "--from-deg",
                "20",
                "--to-deg",
                "20",
                "--ramp-to-rpm",
                to_rpm,
                "--ramp-rpm-per-s",
                "5000",
                "--duration-s",
                duration_s,
                "--summary",
            ][..],
            extra,
        ]
        .concat(),
    )
}

/// [`ramped`] to 4000 rpm over a 0.6 s window: its table.
fn ramp_sweep(fit: &std::path::Path, extra: &[&str]) -> String {
    let o = ramped(fit, "4000", "0.6", extra);
    assert!(o.status.success(), "{}", stderr(&o));
    stdout(&o)
}

#[test]
fn the_mean_value_fit_and_a_throttle_step_beside_the_cycle_model() {
    let (map, fit, o) = small_map("cli-transient", &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("mean-value engine of 8 points"),
        "{}",
        stderr(&o)
    );
    let csv = std::fs::read_to_string(&map).unwrap();
    let file: toml::Value = toml::from_str(&std::fs::read_to_string(&fit).unwrap()).unwrap();
    let number = |v: &toml::Value| {
        v.as_float()
            .unwrap_or_else(|| v.as_integer().unwrap() as f64)
    };
    let (r, t_m, v_d) = (
        number(&file["gas_constant"]),
        number(&file["manifold_temperature_k"]),
        number(&file["displacement_m3"]),
    );
    let eta = &file["volumetric_efficiency"]["polynomial"];
    let surface = |p: f64, n: f64| -> f64 {
        let terms = eta["terms"].as_array().unwrap();
        let coefficients = eta["coefficients"].as_array().unwrap();
        terms
            .iter()
            .zip(coefficients)
            .map(|(t, c)| {
                let t = t.as_array().unwrap();
                let (i, j) = (t[0].as_integer().unwrap(), t[1].as_integer().unwrap());
                number(c) * (p * 1e-5).powi(i as i32) * (n * 1e-3).powi(j as i32)
            })
            .sum()
    };
    let (rpm, map_pa, air) = (
        column(&csv, "rpm"),
        column(&csv, "map_pa"),
        column(&csv, "air_mass_kg_per_cycle"),
    );
    let squares: f64 = (0..rpm.len())
        .map(|k| {
            let by_hand = air[k] / (map_pa[k] * v_d / 4.0 / (r * t_m));
            (surface(map_pa[k], rpm[k]) - by_hand).powi(2)
        })
        .sum();
    let rms = (squares / rpm.len() as f64).sqrt();
    let reported = number(&eta["rms"]);
    assert!((rms / reported - 1.0).abs() < 1e-9, "{rms} vs {reported}");
    let o = throttle_step(&fit, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    // 10° to 20° at 2000 rpm stays within the map's pressures (5° to 40°): nothing said
    assert!(!stderr(&o).contains("mapped pressures"), "{}", stderr(&o));
    // the reduced engine beside them (its tables the whole engine's at 6 steady throttles):
    // the same cycle model's columns to the bit, its own settled within 1% of the cycle
    // model's torque and 0.2% of its MAP (measured 0.22% and 0.02%), within 1.5% of its
    // torque at every cycle (1.11%, the step's), and its speed said
    let with_traced = throttle_step(&fit, &["--traced", "6"]);
    assert!(with_traced.status.success(), "{}", stderr(&with_traced));
    assert!(
        stderr(&with_traced).contains("times faster than real time"),
        "{}",
        stderr(&with_traced)
    );
    let r = stdout(&with_traced);
    for name in ["map_pa", "torque_nm", "map_pa_mean_value", "air_mass_kg"] {
        assert_eq!(column(&r, name), column(&stdout(&o), name), "{name}");
    }
    let (torque_error, map_error) = traced_errors(&r);
    let last = torque_error.len() - 1;
    assert!(
        torque_error[last] < 0.01 && map_error[last] < 0.002 && largest(&torque_error) < 0.015,
        "{torque_error:?} {map_error:?}"
    );
    assert!(
        stderr(&with_traced).contains("6 tables of the whole engine's cycle"),
        "{}",
        stderr(&with_traced)
    );
    // from one cylinder's tables at a fixed MAP: settled within 1% and 0.2% (0.60%, 0.09%),
    // but 5.6% high in torque in the step's cycle, which misses the manifold's coupling
    let one = throttle_step(&fit, &["--traced", "6", "--traced-source", "cylinder"]);
    assert!(one.status.success(), "{}", stderr(&one));
    let (torque_error, map_error) = traced_errors(&stdout(&one));
    assert!(
        torque_error[last] < 0.01 && map_error[last] < 0.002 && largest(&torque_error) > 0.03,
        "{torque_error:?} {map_error:?}"
    );
    assert!(
        stderr(&one).contains("6 tables of the cylinder's cycle"),
        "{}",
        stderr(&one)
    );
    // into a 3 L exhaust volume, the whole engine's tables made into it: settled within 0.4%
    // (0.22%; the volume moves the cycle model's torque by 0.32%, so tables made into the
    // fixed exhaust would be 0.55% off), every cycle within 1.5% (1.11%)
    let exhausted = throttle_step(&fit, &["--traced", "6", "--exhaust-l", "3"]);
    assert!(exhausted.status.success(), "{}", stderr(&exhausted));
    let (torque_error, _) = traced_errors(&stdout(&exhausted));
    assert!(
        torque_error[last] < 0.004 && largest(&torque_error) < 0.015,
        "{torque_error:?}"
    );
    for (extra, needle) in [
        (&["--traced", "1"][..], "from 2 to 64"),
        (
            &["--traced", "6", "--crankcase-l", "1"],
            "not with --crankcase-l",
        ),
        (
            &["--traced", "6", "--traced-rpm-list", "2200,1800"],
            "strictly rising",
        ),
        (
            &[
                "--traced",
                "6",
                "--traced-rpm-list",
                "2000",
                "--free-crankshaft",
            ],
            "a moving speed needs two or more",
        ),
        (&["--traced-rpm-list", "2000"], "need --traced K"),
        (&["--traced-source", "cylinder"], "--traced-source: what the tables"),
        (
            &[
                "--traced",
                "6",
                "--traced-source",
                "cylinder",
                "--exhaust-l",
                "3",
            ],
            "one cylinder's tables run into the fixed exhaust without the spark map; not with --exhaust-l",
        ),
        (
            &["--traced", "6", "--traced-source", "cylinder", "--spark-map"],
            "not with --spark-map",
        ),
        (
            &["--traced", "6", "--wall-wetting", "0.3,0.05"],
            "not with --wall-wetting",
        ),
    ] {
        rejected(&throttle_step(&fit, extra), &["--traced", needle]);
    }
    let t = stdout(&o);
    let (cycle_map, mean_map) = (column(&t, "map_pa"), column(&t, "map_pa_mean_value"));
    let (torque, mean_torque) = (column(&t, "torque_nm"), column(&t, "torque_nm_mean_value"));
    assert_eq!(cycle_map.len(), 10);
    // what the cycle model's integrator did: a sub-step at least per step of its grid (720),
    // four evaluations of the rates at least per sub-step, accepted or rejected
    let (sub_steps, retried, evaluations) = (
        column(&t, "sub_steps"),
        column(&t, "rejected_sub_steps"),
        column(&t, "evaluations"),
    );
    for k in 0..10 {
        assert!(sub_steps[k] >= 720.0, "{sub_steps:?}");
        assert!(
            evaluations[k] >= 4.0 * (sub_steps[k] + retried[k]),
            "{evaluations:?}"
        );
    }
    let (before, after) = (map_pa_at(&csv, 2000.0, 10.0), map_pa_at(&csv, 2000.0, 20.0));
    // the tables hold the map's points: the mean-value balance is the map's, to the map's
    // 0.5 Pa search and the mean-value model's own
    for (p, map) in [(mean_map[0], before), (mean_map[9], after)] {
        assert!((p - map).abs() < 2.0, "{p} vs {map}");
    }
    for (p, map) in [(cycle_map[0], before), (cycle_map[9], after)] {
        assert!((p / map - 1.0).abs() < 0.01, "{p} vs {map}");
    }
    // the cycle model's exhausted gas, hotter after the step to the larger load (1274 K to
    // 1321 K on the built-in engine at 3000 rpm)
    let exhaust = column(&t, "exhaust_temperature_k");
    assert!(
        exhaust.iter().all(|x| x.is_finite() && *x > 900.0) && exhaust[9] > exhaust[0],
        "{exhaust:?}"
    );
    let rise = mean_torque[9] - mean_torque[0];
    assert!(rise > 10.0, "{mean_torque:?}");
    // the step falls in cycle 2 (0.06–0.12 s); in cycles 2 and 3 the cycle model lags
    for k in [1, 2] {
        assert!(
            mean_torque[k] - torque[k] > 0.1 * rise,
            "cycle {}: {} vs {}",
            k + 1,
            torque[k],
            mean_torque[k]
        );
    }
    // with port injection through a wall film (X = 0.3, τ = 0.2 s) both models' ECUs fuel
    // the speed–density air; before the step the mean-value film is settled, so all that is
    // injected arrives: λ = AFR/AFR_st = 14.7/14.60 (H/C 1.87); after it both run lean
    let o = throttle_step(&fit, &["--wall-wetting", "0.3,0.2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = stdout(&o);
    let (lambda, mean_lambda) = (column(&t, "lambda"), column(&t, "lambda_mean_value"));
    // dry air's molar mass from its composition (N2, O2, Ar, CO2 by volume), per mole of O2
    let moles = [
        (0.78084, 28.0134),
        (0.20946, 31.9988),
        (0.00934, 39.948),
        (0.00042, 44.0095),
    ];
    let total: f64 = moles.iter().map(|m| m.0).sum();
    let air: f64 = moles.iter().map(|m| m.0 * m.1).sum::<f64>() / total;
    let stoichiometric = (1.0 + 1.87 / 4.0) * air / (0.20946 / total) / (12.011 + 1.87 * 1.008);
    assert!(
        (mean_lambda[0] / (14.7 / stoichiometric) - 1.0).abs() < 1e-7, // measured 9e-9
        "{mean_lambda:?}"
    );
    for l in [&lambda, &mean_lambda] {
        let peak = l.iter().cloned().fold(0.0, f64::max);
        assert!(peak > 1.05 * l[0], "{l:?}");
    }
}

/// The reduced engine behind a fit with friction: its torque brake too, its crankshaft free
/// against the dynamometer, and its tables written to a file, run from it and refused when
/// they do not belong to the run. (Split from the throttle step's test so that the CLI
/// suite's longest test is not most of its run.)
#[test]
fn the_reduced_engine_braked_free_and_from_its_tables_file() {
    // a fit with friction: the reduced engine's torque is brake too, within 1% of the cycle
    // model's settled brake torque (measured 0.24%; the friction is 12% of it, so left out
    // the check fails)
    let (braked_map, braked_fit, made) = small_map(
        "cli-traced-friction",
        &["--chen-flynn", "40000,0.005,9000,90"],
    );
    assert!(made.status.success(), "{}", stderr(&made));
    let dir = braked_map.parent().unwrap().to_path_buf();
    let braked = throttle_step(&braked_fit, &["--traced", "6"]);
    assert!(braked.status.success(), "{}", stderr(&braked));
    let (torque_error, _) = traced_errors(&stdout(&braked));
    let last = torque_error.len() - 1;
    assert!(torque_error[last] < 0.01, "{torque_error:?}");
    // the crankshaft free against the dynamometer, the reduced engine's too, from tables at
    // 1800, 2000 and 2200 rpm: settled within 1% of the cycle model's brake torque (measured
    // 0.26%) and 0.05% of its speed (6.7e-7), its speed and dynamometer's torque written step
    // by step
    let free = throttle_step(&braked_fit, &["--traced", "6", "--free-crankshaft"]);
    assert!(free.status.success(), "{}", stderr(&free));
    let f = stdout(&free);
    let (torque_error, _) = traced_errors(&f);
    let last = torque_error.len() - 1;
    let (speed, traced_speed) = (column(&f, "speed_rpm"), column(&f, "speed_rpm_traced"));
    assert!(
        torque_error[last] < 0.01 && (traced_speed[last] / speed[last] - 1.0).abs() < 5e-4,
        "{torque_error:?} {traced_speed:?} {speed:?}"
    );
    assert!(stderr(&free).contains("at 3 speeds"), "{}", stderr(&free));
    // step by step at 20° over a cycle's window: the reduced engine's speed and dynamometer
    // torque over its last cycle, their means within 0.05% and 1% of the cycle model's
    // (measured 8e-10, the dynamometer's integrator holding both at its set speed, and 0.20%;
    // from one cylinder's tables 0.52%)
    let by_step = vengine(&[
        "transient",
        "--fit",
        braked_fit.to_str().unwrap(),
        "--rpm",
        "2000",
        "--from-deg",
        "20",
        "--to-deg",
        "20",
        "--duration-s",
        "0.06",
        "--traced",
        "6",
        "--free-crankshaft",
    ]);
    assert!(by_step.status.success(), "{}", stderr(&by_step));
    let s = stdout(&by_step);
    let last_cycle = |name: &str| {
        let c = column(&s, name);
        c[c.len() - 720..].iter().sum::<f64>() / 720.0
    };
    let (speed, traced_speed) = (last_cycle("speed_rpm"), last_cycle("speed_rpm_traced"));
    let (dyno, traced_dyno) = (
        last_cycle("dyno_torque_nm"),
        last_cycle("dyno_torque_nm_traced"),
    );
    assert!(
        (traced_speed / speed - 1.0).abs() < 5e-4 && (traced_dyno / dyno - 1.0).abs() < 0.01,
        "{traced_speed} {speed} {traced_dyno} {dyno}"
    );
    // the tables written and run from: the same reduced engine, to the bit; the file one row
    // per speed, pressure and step (3 speeds free, 6 pressures, 720 steps)
    let tables = dir.join("traced-tables.csv");
    let tables_arg = tables.to_str().unwrap();
    let written = throttle_step(
        &braked_fit,
        &[
            "--traced",
            "6",
            "--free-crankshaft",
            "--traced-tables",
            tables_arg,
        ],
    );
    assert!(written.status.success(), "{}", stderr(&written));
    assert_eq!(stdout(&written), stdout(&free));
    let file = std::fs::read_to_string(&tables).unwrap();
    assert_eq!(file.lines().count(), 1 + 3 * 6 * 720);
    assert!(file.starts_with(
        "rpm,speed_rad_s,map_pa,step,cycle_angle_deg,trapped,work_j,inducted_kg,cylinder_pa,firing_mean,conditions\n"
    ));
    // the conditions' digest, a whole number, the same in every row
    let digests: std::collections::BTreeSet<&str> = file
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap())
        .collect();
    assert_eq!(digests.len(), 1, "{digests:?}");
    let digest: u64 = digests.first().unwrap().parse().unwrap();
    assert!(digest > 0 && digest < 1 << 53, "{digest}");
    let from = throttle_step(
        &braked_fit,
        &["--free-crankshaft", "--traced-from", tables_arg],
    );
    assert!(from.status.success(), "{}", stderr(&from));
    assert_eq!(stdout(&from), stdout(&free));
    assert!(
        stderr(&from).contains("at 3 speeds from"),
        "{}",
        stderr(&from)
    );
    // refused: the file on another grid, at one speed with the crankshaft free, broken
    let one_speed = dir.join("traced-one-speed.csv");
    let held = throttle_step(
        &braked_fit,
        &[
            "--traced",
            "6",
            "--traced-tables",
            one_speed.to_str().unwrap(),
        ],
    );
    assert!(held.status.success(), "{}", stderr(&held));
    let broken = dir.join("traced-broken.csv");
    std::fs::write(&broken, file.replacen(",0,0,", ",7,0,", 1)).unwrap();
    for (extra, needle) in [
        (
            &["--traced-from", tables_arg, "--steps-per-cycle", "360"][..],
            "360",
        ),
        (
            &[
                "--traced-from",
                one_speed.to_str().unwrap(),
                "--free-crankshaft",
            ],
            "a moving speed needs two or more",
        ),
        (&["--traced-from", broken.to_str().unwrap()], "step 7"),
        // made under other conditions than the run's: a tighter tolerance, an exhaust volume
        (
            &[
                "--free-crankshaft",
                "--traced-from",
                tables_arg,
                "--tolerance",
                "1e-6",
            ][..],
            "its tables were made under other conditions than this run's (conditions",
        ),
        (
            &[
                "--free-crankshaft",
                "--traced-from",
                tables_arg,
                "--exhaust-l",
                "2",
            ][..],
            "make them for this run with --traced K --traced-tables FILE",
        ),
        (&["--traced-tables", tables_arg], "give --traced K"),
        (
            &["--traced", "6", "--traced-tables", "/nonexistent/dir/t.csv"],
            "cannot write",
        ),
    ] {
        rejected(&throttle_step(&braked_fit, extra), &["--traced-", needle]);
    }
    // a file that does not record its conditions (0: made by hand or by another tool) runs
    // unchecked, with a note, to the same figures
    let unrecorded = dir.join("traced-unrecorded.csv");
    let zeroed: Vec<String> = file
        .lines()
        .enumerate()
        .map(|(i, l)| match i {
            0 => l.to_string(),
            _ => format!("{},0", &l[..l.rfind(',').unwrap()]),
        })
        .collect();
    std::fs::write(&unrecorded, zeroed.join("\n")).unwrap();
    let unchecked = throttle_step(
        &braked_fit,
        &[
            "--free-crankshaft",
            "--traced-from",
            unrecorded.to_str().unwrap(),
        ],
    );
    assert!(unchecked.status.success(), "{}", stderr(&unchecked));
    assert_eq!(stdout(&unchecked), stdout(&free));
    assert!(
        stderr(&unchecked).contains(
            "the file does not record the conditions its tables were made under (conditions 0), so they are not checked"
        ),
        "{}",
        stderr(&unchecked)
    );
    rejected(
        &vengine(&[
            "transient",
            "--fit",
            braked_fit.to_str().unwrap(),
            "--rpm",
            "3000",
            "--free-crankshaft",
            "--traced-from",
            tables_arg,
        ]),
        &["--rpm 3000: beyond the reduced engine's tables' speeds (1800 to 2200"],
    );
}

/// The throttle step with the crankshaft free against the dynamometer, along a speed ramp,
/// beyond the map's speeds and pressures, into an exhaust volume, and the transient's
/// refusals. (Split from the throttle step's test, like the one above.)
#[test]
fn the_throttle_step_free_ramped_beyond_the_map_and_into_an_exhaust_volume() {
    let (map, fit, made) = small_map("cli-transient-free", &[]);
    assert!(made.status.success(), "{}", stderr(&made));
    let dir = map.parent().unwrap().to_path_buf();
    // the crankshaft free against the dynamometer holding 2000 rpm: the step's torque speeds
    // both models' crankshafts up before the dynamometer takes it, and at the window's end
    // it absorbs the brake torque at the set-point again
    let free = |summary: bool, gains: &str| {
        let extra = ["--free-crankshaft", "--dyno-gains", gains];
        let o = if summary {
            throttle_step(&fit, &extra)
        } else {
            throttle_step_by_step(&fit, &extra)
        };
        assert!(o.status.success(), "{}", stderr(&o));
        stdout(&o)
    };
    let t = free(true, "40,400");
    let (speed, mean_speed) = (column(&t, "speed_rpm"), column(&t, "speed_rpm_mean_value"));
    // the held step's MAP, as the throttle step's test runs it
    let held_map = column(&stdout(&throttle_step(&fit, &[])), "map_pa");
    let free_map = column(&t, "map_pa");
    assert_eq!(speed.len(), 10);
    let fastest = speed.iter().cloned().fold(0.0, f64::max);
    let mean_fastest = mean_speed.iter().cloned().fold(0.0, f64::max);
    // measured: up to 2003.2 and 2003.1 rpm, the models within 5.2e-4 of each other
    assert!(
        fastest > 2001.0 && mean_fastest > 2001.0,
        "{speed:?} {mean_speed:?}"
    );
    for k in 0..10 {
        assert!((speed[k] / 2000.0 - 1.0).abs() < 5e-3, "{speed:?}");
        assert!(
            (speed[k] / mean_speed[k] - 1.0).abs() < 2e-3,
            "{speed:?} {mean_speed:?}"
        );
        assert!(
            (free_map[k] / held_map[k] - 1.0).abs() < 0.01,
            "{free_map:?} {held_map:?}"
        );
    }
    let steps = free(false, "40,400");
    let (time, dyno) = (column(&steps, "time_s"), column(&steps, "dyno_torque_nm"));
    let last_cycle: Vec<f64> = (0..time.len())
        .filter(|&k| time[k] > time[time.len() - 1] - 0.06)
        .map(|k| dyno[k])
        .collect();
    let absorbed = -last_cycle.iter().sum::<f64>() / last_cycle.len() as f64;
    let brake = column(&t, "torque_nm")[9];
    // measured 4e-4 (the loop still settling)
    assert!(
        (absorbed / brake - 1.0).abs() < 3e-3,
        "{absorbed} vs {brake}"
    );
    // at the held speed the step table's inertia torque is `vengine torque`'s total at the
    // same engine angle (steps of 1°, the window starting on a cycle)
    let o = vengine(&[
        "transient",
        "--fit",
        fit.to_str().unwrap(),
        "--rpm",
        "2000",
        "--step-at-s",
        "0.02",
        "--duration-s",
        "0.05",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let inertia = column(&stdout(&o), "inertia_torque_nm");
    let o = vengine(&["torque", "--rpm", "2000", "--step-deg", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = stdout(&o);
    let (theta, total) = (column(&table, "theta_deg"), column(&table, "total_nm"));
    let amplitude = total.iter().cloned().fold(0.0, |a: f64, t| a.max(t.abs()));
    assert!(inertia.len() >= 720 && amplitude > 10.0, "{amplitude}");
    for (j, t) in inertia.iter().enumerate() {
        let angle = ((j + 1) % theta.len()) as f64;
        let k = theta.iter().position(|&a| a == angle).unwrap();
        assert!(
            (t - total[k]).abs() < 1e-9 * amplitude,
            "{}°: {t} vs {}",
            angle,
            total[k]
        );
    }
    // a sweep: the speed ramped from 2000 to 4000 rpm at 5000 rpm/s at 20°, both models
    // following it and holding 4000 after it; along it their torques stay together (the
    // mean-value model's tables interpolating the map between its two speeds)
    // (the reduced engine's tables one cylinder's here: the whole engine's at its 8 speeds
    // would cost the test 20 s; the held and free runs of the throttle step's test are from
    // the whole engine's)
    let t = ramp_sweep(&fit, &["--traced", "6", "--traced-source", "cylinder"]);
    let (time, speed, mean_speed) = (
        column(&t, "time_s"),
        column(&t, "speed_rpm"),
        column(&t, "speed_rpm_mean_value"),
    );
    let (torque, mean_torque) = (column(&t, "torque_nm"), column(&t, "torque_nm_mean_value"));
    let last = speed.len() - 1;
    // the window covers 0.6 s of the ramp: 0.4 s of it, then 0.2 s at 4000
    assert!((time[last] - 0.6).abs() < 0.06, "{time:?}");
    assert!((speed[last] - 4000.0).abs() < 1e-6, "{speed:?}");
    // measured: speeds within 1.4e-4 (the cycle's mean against the mean-value steps'),
    // torques within 2.5%
    for k in 0..=last {
        assert!(
            (speed[k] / mean_speed[k] - 1.0).abs() < 1e-3,
            "{speed:?} {mean_speed:?}"
        );
        assert!(
            (torque[k] / mean_torque[k] - 1.0).abs() < 0.05,
            "{torque:?} {mean_torque:?}"
        );
    }
    assert!(speed[0] < 2200.0 && speed[last / 2] > 2500.0, "{speed:?}");
    // the reduced engine along the same ramp, from tables every 286 rpm from 2000 to 4000:
    // the same speeds, its torque within 1% of the cycle model's at every cycle (measured
    // 0.67%)
    let (traced_speed, traced_torque) = (
        column(&t, "speed_rpm_traced"),
        column(&t, "torque_nm_traced"),
    );
    let worst = (0..=last)
        .map(|k| (traced_torque[k] / torque[k] - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 0.01, "{traced_torque:?} {torque:?}");
    for k in 0..=last {
        assert!(
            (traced_speed[k] / speed[k] - 1.0).abs() < 1e-9,
            "{traced_speed:?}"
        );
    }
    // the whole engine's tables (the default source) along a short ramp, 2000 to 2250 rpm
    // at 5000 rpm/s, from tables at its two ends: made at held speeds though the run ramps
    // (the tables would otherwise take the ramp from the run's settings and be refused), the
    // same speeds, the torque within 1% of the cycle model's at every cycle (measured 0.12%)
    let o = ramped(&fit, "2250", "0.2", &["--traced", "4"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("at 2 speeds"), "{}", stderr(&o));
    let t = stdout(&o);
    let (speed, traced_speed) = (column(&t, "speed_rpm"), column(&t, "speed_rpm_traced"));
    let (torque, traced_torque) = (column(&t, "torque_nm"), column(&t, "torque_nm_traced"));
    assert!(
        (speed[speed.len() - 1] - 2250.0).abs() < 1e-6 && speed.len() >= 3,
        "{speed:?}"
    );
    for k in 0..speed.len() {
        assert!(
            (traced_speed[k] / speed[k] - 1.0).abs() < 1e-9
                && (traced_torque[k] / torque[k] - 1.0).abs() < 0.01,
            "{traced_speed:?} {speed:?} {traced_torque:?} {torque:?}"
        );
    }
    // a ramp beyond the tables' speeds is refused; a free crankshaft that runs beyond them
    // (against a soft dynamometer through the step) is said: they extrapolate there
    rejected(
        &vengine(&[
            "transient",
            "--fit",
            fit.to_str().unwrap(),
            "--rpm",
            "2000",
            "--ramp-to-rpm",
            "3000",
            "--summary",
            "--traced",
            "4",
            "--traced-rpm-list",
            "2000,2500",
        ]),
        &[
            "--ramp-to-rpm 3000",
            "beyond the reduced engine's tables' speeds (2000 to 2500",
        ],
    );
    let beyond = vengine(&[
        "transient",
        "--fit",
        fit.to_str().unwrap(),
        "--rpm",
        "2000",
        "--from-deg",
        "10",
        "--to-deg",
        "30",
        "--step-at-s",
        "0.02",
        "--duration-s",
        "0.3",
        "--summary",
        "--free-crankshaft",
        "--dyno-gains",
        "0.5,0",
        "--traced",
        "4",
        "--traced-source",
        "cylinder",
        "--traced-rpm-list",
        "1990,2000",
    ]);
    assert!(beyond.status.success(), "{}", stderr(&beyond));
    assert!(
        stderr(&beyond).contains("beyond its tables' speeds (1990 to 2000)"),
        "{}",
        stderr(&beyond)
    );
    // a speed beyond the map's (2000 to 4000 rpm) is said: the mean-value tables extrapolate
    let o = vengine(&[
        "transient",
        "--fit",
        fit.to_str().unwrap(),
        "--rpm",
        "2000",
        "--ramp-to-rpm",
        "1500",
        "--duration-s",
        "0.2",
        "--summary",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("beyond the fit's map speeds (2000 to 4000)"),
        "{}",
        stderr(&o)
    );
    // a MAP below the map's lowest at the speed is said too: to 3° at 3000 rpm, between the
    // mapped speeds, where the higher of their lowest (2000 rpm's 5°, 39.6 kPa) is the bound
    let o = vengine(&[
        "transient",
        "--fit",
        fit.to_str().unwrap(),
        "--rpm",
        "3000",
        "--from-deg",
        "10",
        "--to-deg",
        "3",
        "--step-at-s",
        "0.02",
        "--duration-s",
        "0.2",
        "--summary",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("at 3000 rev/min")
            && stderr(&o).contains("beyond the fit's mapped pressures there (39.6 to"),
        "{}",
        stderr(&o)
    );
    rejected(
        &vengine(&[
            "transient",
            "--fit",
            fit.to_str().unwrap(),
            "--ramp-to-rpm",
            "4000",
            "--free-crankshaft",
        ]),
        &["--ramp-to-rpm", "--free-crankshaft"],
    );
    // an exhaust manifold volume behind a tailpipe: every cycle its mean pressure above the
    // back pressure (the tailpipe's flow needs it) and below the fixed exhaust's run's
    // torque; step by step it pulses with the blowdowns
    let exhaust = |extra: &[&str]| {
        let o = vengine(
            &[
                &[
                    "transient",
                    "--fit",
                    fit.to_str().unwrap(),
                    "--rpm",
                    "2000",
                    "--duration-s",
                    "0.12",
                    "--settle-cycles",
                    "10",
                ][..],
                extra,
            ]
            .concat(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        stdout(&o)
    };
    let volume = exhaust(&["--summary", "--exhaust-l", "3.2", "--tailpipe-mm2", "1200"]);
    let fixed = exhaust(&["--summary"]);
    let back = 105000.0; // --exhaust-pa's default
    for (p, (t, t_fixed)) in column(&volume, "exhaust_pa").iter().zip(
        column(&volume, "torque_nm")
            .iter()
            .zip(column(&fixed, "torque_nm")),
    ) {
        assert!(*p > back, "{p}");
        assert!(*t < t_fixed, "{t} vs {t_fixed}");
    }
    let steps = column(
        &exhaust(&["--exhaust-l", "3.2", "--tailpipe-mm2", "1200"]),
        "exhaust_pa",
    );
    let (low, high) = steps
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), p| (l.min(*p), h.max(*p)));
    assert!(high - low > 1000.0, "{low}–{high} Pa");
    rejected(
        &vengine(&[
            "transient",
            "--fit",
            fit.to_str().unwrap(),
            "--exhaust-l",
            "0",
        ]),
        &["--exhaust-l"],
    );
    rejected(
        &vengine(&[
            "transient",
            "--fit",
            fit.to_str().unwrap(),
            "--exhaust-l",
            "3",
            "--tailpipe-mm2=-1",
        ]),
        &["--tailpipe-mm2"],
    );
    // a tailpipe without an exhaust volume would be ignored: refused
    rejected(
        &vengine(&[
            "transient",
            "--fit",
            fit.to_str().unwrap(),
            "--tailpipe-mm2",
            "1200",
        ]),
        &["--tailpipe-mm2", "--exhaust-l"],
    );
    // a manifold too small for the mean-value model's step fails the run naming the step (it
    // failed on the orifice's bare "pressure_2 must be greater than zero")
    let o = vengine(&[
        "transient",
        "--fit",
        fit.to_str().unwrap(),
        "--manifold-l",
        "0.001",
        "--settle-cycles",
        "2",
        "--step-at-s",
        "0.01",
        "--duration-s",
        "0.05",
    ]);
    assert!(!o.status.success());
    let last = stderr(&o).lines().last().unwrap_or_default().to_string();
    assert!(
        last.contains("step") && last.contains("too long for the manifold"),
        "{}",
        stderr(&o)
    );
    rejected(
        &vengine(&[
            "transient",
            "--fit",
            fit.to_str().unwrap(),
            "--ramp-to-rpm",
            "4000",
            "--ramp-rpm-per-s",
            "0",
        ]),
        &["--ramp-rpm-per-s 0"],
    );
    rejected(
        &vengine(&[
            "transient",
            "--fit",
            fit.to_str().unwrap(),
            "--rpm",
            "3000",
            "--ramp-to-rpm",
            "3000",
        ]),
        &["--ramp-to-rpm 3000"],
    );
    for gains in ["--dyno-gains=1", "--dyno-gains=3,-2", "--dyno-gains=-1,2"] {
        rejected(
            &vengine(&[
                "transient",
                "--fit",
                fit.to_str().unwrap(),
                "--free-crankshaft",
                gains,
            ]),
            &["--dyno-gains"],
        );
    }
    // a map and the single value it replaces, given together, are refused (the single value
    // was silently unused)
    for args in [
        &["cycle", "--burn-deg", "50", "--burn-map", "1000:50"][..],
        &[
            "cycle",
            "--ignition-delay-deg",
            "5",
            "--delay-map",
            "1000:5",
        ],
    ] {
        rejected(&vengine(args), &["cannot be used with"]);
    }
    // the dynamometer's and the ramp's settings without what they set are refused, not
    // silently unused (regression: they ran a held-speed step with exit 0)
    for (flag, value, needs) in [
        ("--dyno-gains", "1,1", "--free-crankshaft"),
        ("--dyno-inertia-kg-m2", "1", "--free-crankshaft"),
        ("--dyno-max-nm", "100", "--free-crankshaft"),
        ("--ramp-rpm-per-s", "100", "--ramp-to-rpm"),
    ] {
        rejected(
            &vengine(&["transient", "--fit", fit.to_str().unwrap(), flag, value]),
            &[needs],
        );
    }
    for (flag, value) in [("--dyno-inertia-kg-m2", "-1"), ("--dyno-max-nm", "0")] {
        rejected(
            &vengine(&[
                "transient",
                "--fit",
                fit.to_str().unwrap(),
                "--free-crankshaft",
                flag,
                value,
            ]),
            &[flag],
        );
    }
    rejected(
        &vengine(&[
            "transient",
            "--fit",
            fit.to_str().unwrap(),
            "--wall-wetting",
            "1.2,0.1",
        ]),
        &["--wall-wetting"],
    );
    rejected(
        &vengine(&["transient", "--fit", fit.to_str().unwrap(), "--to-deg", "0"]),
        &["--to-deg 0"],
    );
    rejected(
        &vengine(&[
            "transient",
            "--fit",
            fit.to_str().unwrap(),
            "--step-at-s",
            "1",
            "--duration-s",
            "0.5",
        ]),
        &["--step-at-s 1"],
    );
    rejected(
        &vengine(&[
            "transient",
            "--fit",
            fit.to_str().unwrap(),
            "--manifold-l",
            "-1",
        ]),
        &["--manifold-l -1"],
    );
    rejected(
        &vengine(&[
            "transient",
            "--fit",
            fit.to_str().unwrap(),
            "--engine",
            "examples/engines/inline-3.toml",
        ]),
        &["not to this engine"],
    );
    let garbage = dir.join("garbage.toml");
    std::fs::write(&garbage, "engine = 3\n").unwrap();
    rejected(
        &vengine(&["transient", "--fit", garbage.to_str().unwrap()]),
        &["not a vengine mean-value fit"],
    );
    // a fit that is not there: why, said once (regression: the reason came twice)
    let missing = vengine(&[
        "transient",
        "--fit",
        dir.join("none.toml").to_str().unwrap(),
    ]);
    rejected(&missing, &["none.toml: cannot read: "]);
    let reason = stderr(&missing);
    let reason = reason.trim_end().rsplit(": ").next().unwrap().to_string();
    assert_eq!(
        stderr(&missing).matches(&reason).count(),
        1,
        "{}",
        stderr(&missing)
    );
    rejected(
        &vengine(&["map", "--fit", dir.join("fit.csv").to_str().unwrap()]),
        &["--fit", ".toml"],
    );
}

/// A sweep burns by the map's burn maps at each speed: a map made with the burn lasting 40° at
/// 2000 rpm and 60° at 4000, then swept from 2000 to 4000 rpm at 20°, ends with the cycle model's
/// torque within 1% of the map's at (4000 rpm, 20°) (measured 0.58%; with the burn held at
/// 2000 rpm's 40°, as before the ECU scheduled it, 1.9%).
#[test]
fn a_sweep_burns_by_the_maps_at_each_speed() {
    let (map, fit, o) = small_map("cli-sweep", &["--burn-map", "2000:40,4000:60"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(&map).unwrap();
    let (rpm, throttle, torque) = (
        column(&csv, "rpm"),
        column(&csv, "throttle_deg"),
        column(&csv, "torque_nm"),
    );
    let k = (0..rpm.len())
        .find(|&k| rpm[k] == 4000.0 && throttle[k] == 20.0)
        .unwrap();
    let t = ramp_sweep(&fit, &[]);
    let (swept, speed) = (column(&t, "torque_nm"), column(&t, "speed_rpm"));
    let last = swept.len() - 1;
    assert!((speed[last] - 4000.0).abs() < 1e-6);
    assert!(
        (swept[last] / torque[k] - 1.0).abs() < 0.01,
        "{} vs the map's {}",
        swept[last],
        torque[k]
    );
}

/// Regression: a cylinder held at the exhaust's pressure by a wide-open exhaust valve relaxes
/// faster than a step (the orifice flow's slope in Δp is unbounded as Δp vanishes), and
/// classical Runge–Kutta at 360 steps a cycle went unstable there on the built-in engine at
/// 2000 rpm: the pressure oscillated from step to step in the exhaust stroke, the inducted
/// mass came out 9% high (1.385e-4 against 1.265e-4 kg) and jumped by 0.5% between manifold
/// pressures 5 Pa apart, and the map's bisection stopped on such a jump 0.2% out of balance.
/// Stiff steps are now halved. Checked: 360 steps a cycle agree with 2880 to 1e-3, and the
/// inducted mass rises smoothly with the manifold pressure through the pressures that jumped.
#[test]
fn the_cycle_stays_stable_with_the_exhaust_wide_open_near_its_back_pressure() {
    let inducted = |map: f64, steps: usize| {
        let o = vengine(&[
            "cycle",
            "--summary",
            "--rpm",
            "2000",
            "--map-pa",
            &map.to_string(),
            "--exhaust-k",
            "900",
            "--wall-k",
            "450",
            "--spark-deg",
            "14",
            "--cycles",
            "3",
            "--steps-per-cycle",
            &steps.to_string(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        *column(&stdout(&o), "inducted_mass_kg").last().unwrap()
    };
    let (coarse, fine) = (inducted(71209.375, 360), inducted(71209.375, 2880));
    assert!((coarse / fine - 1.0).abs() < 1e-3, "{coarse} vs {fine}");
    let masses: Vec<f64> = (0..8)
        .map(|k| inducted(71199.375 + 5.0 * k as f64, 360))
        .collect();
    let steps: Vec<f64> = masses.windows(2).map(|w| w[1] - w[0]).collect();
    let mean = steps.iter().sum::<f64>() / steps.len() as f64;
    assert!(mean > 0.0, "{masses:?}");
    for d in &steps {
        assert!((d / mean - 1.0).abs() < 1.0, "{masses:?}");
    }
}

/// The gas torque drives the SIES crankshaft: `vengine cycle`'s pressure trace, given to
/// `vengine simulate` for every cylinder at its phase, makes at constant speed a mean gas
/// torque equal to the cycle's indicated torque IMEP·V_d/(4π) (virtual work, from the cycle's
/// own summary; measured 1.6e-4, the trace's and the steps' sampling); in the example scenario
/// a dynamometer holds 3000 rpm by absorbing that torque. Bad traces are refused in one line.
#[test]
fn a_pressure_trace_drives_the_simulated_crankshaft() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-gas");
    std::fs::create_dir_all(&dir).unwrap();
    let trace = dir.join("trace.csv");
    let args = ["cycle", "--exhaust-k", "900", "--wall-k", "450"];
    let o = vengine(&[&args[..], &["--output", trace.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = stdout(&vengine(&[&args[..], &["--summary"]].concat()));
    let imep = *column(&summary, "imep_net_pa").last().unwrap();
    // the displacement from the volume trace: four cylinders' swept volumes
    let volume = column(
        &stdout(&vengine(&[
            "kinematics",
            "--rpm",
            "0",
            "--step-deg",
            "0.05",
        ])),
        "volume_m3",
    );
    let swept = volume.iter().cloned().fold(0.0, f64::max)
        - volume.iter().cloned().fold(f64::INFINITY, f64::min);
    let displacement = 4.0 * swept;
    let o = vengine(&[
        "simulate",
        "--mode",
        "speed",
        "--rpm",
        "3000",
        "--duration-s",
        "0.4",
        "--channels",
        "torque",
        "--gas-trace",
        trace.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let gas = column(&stdout(&o), "gas_torque_nm");
    // ten whole cycles: every sample but the last
    let mean = gas[..gas.len() - 1].iter().sum::<f64>() / (gas.len() - 1) as f64;
    let indicated = imep * displacement / (4.0 * std::f64::consts::PI);
    assert!(
        (mean / indicated - 1.0).abs() < 1e-3,
        "{mean} vs {indicated}"
    );
    // the example: the dynamometer absorbs the gas torque at its set-point
    let o = vengine(&[
        "simulate",
        "--scenario",
        "examples/scenarios/fired-dynamometer.toml",
        "--channels",
        "torque",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    let (time, omega, dyno, gas) = (
        column(&csv, "time_s"),
        column(&csv, "omega_rad_s"),
        column(&csv, "connection_torque_nm"),
        column(&csv, "gas_torque_nm"),
    );
    let late: Vec<usize> = (0..time.len()).filter(|&k| time[k] > 1.5).collect();
    let average = |v: &[f64]| late.iter().map(|&k| v[k]).sum::<f64>() / late.len() as f64;
    assert!((average(&omega) / (3000.0 * std::f64::consts::PI / 30.0) - 1.0).abs() < 1e-3);
    assert!(
        (average(&dyno) + average(&gas)).abs() < 0.02 * average(&gas),
        "{} {}",
        average(&dyno),
        average(&gas)
    );
    // refused: a missing column, uneven angles, a pressure that is not positive
    for (name, text, needle) in [
        (
            "no-pressure",
            "cycle_deg,p\n0,1\n180,1\n360,1\n540,1\n",
            "no pressure_pa column",
        ),
        (
            "uneven",
            "cycle_deg,pressure_pa\n0,1\n100,1\n360,1\n540,1\n",
            "must step by 180",
        ),
        (
            "negative",
            "cycle_deg,pressure_pa\n0,1\n180,-1\n360,1\n540,1\n",
            "must be positive",
        ),
    ] {
        let path = dir.join(format!("{name}.csv"));
        std::fs::write(&path, text).unwrap();
        rejected(
            &vengine(&[
                "simulate",
                "--mode",
                "speed",
                "--rpm",
                "3000",
                "--duration-s",
                "0.01",
                "--gas-trace",
                path.to_str().unwrap(),
            ]),
            &[needle],
        );
    }
}

/// The map sweeps the spark and the cams' phasing too: at fixed sparks the torque peaks near
/// the MBT the search finds (unimodal in the spark), `mbt_spark_deg` is empty (NaN) and
/// `spark_deg` is the spark used; a later intake cam closes later and changes the air, and a
/// zero shift is the engine's own timing (the same row as the plain map). A fit over several
/// sparks or phasings is refused: the mean-value engine holds one.
#[test]
fn the_map_sweeps_spark_and_cam_phasing() {
    let base = [
        "map",
        "--rpm-list",
        "3000",
        "--throttle-list",
        "80",
        "--cycles",
        "3",
        "--steps-per-cycle",
        "360",
    ];
    let o = vengine(&[&base[..], &["--spark-list", "0,15,40"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    let (torque, spark) = (column(&csv, "torque_nm"), column(&csv, "spark_deg"));
    assert_eq!(spark, [0.0, 15.0, 40.0]);
    assert!(column(&csv, "mbt_spark_deg").iter().all(|s| s.is_nan()));
    assert!(torque[1] > torque[0] && torque[1] > torque[2], "{torque:?}");
    let plain = stdout(&vengine(&base));
    let mbt = column(&plain, "mbt_spark_deg")[0];
    assert!(mbt > 5.0 && mbt < 30.0, "{mbt}");
    assert_eq!(column(&plain, "spark_deg")[0], mbt);
    let o = vengine(&[&base[..], &["--intake-shift-list", "-30,0,30"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    assert_eq!(column(&csv, "intake_shift_deg"), [-30.0, 0.0, 30.0]);
    let air = column(&csv, "air_mass_kg_per_cycle");
    assert_eq!(air[1], column(&plain, "air_mass_kg_per_cycle")[0]);
    assert!((air[0] - air[1]).abs() > 1e-3 * air[1] && (air[2] - air[1]).abs() > 1e-3 * air[1]);
    rejected(
        &vengine(&[&base[..], &["--spark-list", "0,15", "--fit", "x.toml"]].concat()),
        &["--fit", "one spark"],
    );
    rejected(
        &vengine(&[&base[..], &["--intake-shift-list", "120"]].concat()),
        &["--intake-shift-list"],
    );
}

/// `--flame-speed`: the delay and duration follow each cycle's mixture. At 0.6 bar of MAP
/// the burn is slower than the given 50° and its delay stretched by the same factor; the
/// best spark in a map moves earlier as the throttle closes (with the burn fixed it does not);
/// the cycle summary reports each cycle's delay and duration; bad references are refused in
/// one line; a map point with too much residual gas for a flame misfires.
#[test]
fn the_flame_speed_scaling_follows_the_mixture() {
    let summary = |extra: &[&str]| {
        let o = vengine(&[&["cycle", "--summary", "--cycles", "3"][..], extra].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        let csv = stdout(&o);
        (
            *column(&csv, "ignition_delay_deg").last().unwrap(),
            *column(&csv, "burn_deg").last().unwrap(),
        )
    };
    assert_eq!(summary(&["--ignition-delay-deg", "5"]), (5.0, 50.0));
    let (delay, burn) = summary(&[
        "--map-pa",
        "60000",
        "--exhaust-k",
        "900",
        "--wall-k",
        "450",
        "--ignition-delay-deg",
        "5",
        "--spark-deg",
        "25",
        "--flame-speed",
        "gasoline",
    ]);
    assert!(burn > 60.0, "{burn}");
    assert!((delay / 5.0 - burn / 50.0).abs() < 1e-9, "{delay} {burn}");
    // the burn held: every point's burn the 50° and the delay given, MBT flat with load
    let o = vengine(&[
        "map",
        "--rpm-list",
        "3000",
        "--throttle-list",
        "10,80",
        "--ignition-delay-deg",
        "2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    let fixed = column(&csv, "mbt_spark_deg");
    assert_eq!(column(&csv, "ignition_delay_deg"), vec![2.0; 2]);
    assert_eq!(column(&csv, "burn_deg"), vec![50.0; 2]);
    assert!((fixed[0] - fixed[1]).abs() < 1.0, "{fixed:?}");
    // following the mixture, one map (rows: 1000 rpm at 5, 10, 80°, then 3000 rpm) with its fit
    let fit = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("flame-speed-fit.toml");
    let o = vengine(&[
        "map",
        "--rpm-list",
        "1000,3000",
        "--throttle-list",
        "5,10,80",
        "--flame-speed",
        "gasoline",
        "--fit",
        fit.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    let (torque, mbt, spark, burns) = (
        column(&csv, "torque_nm"),
        column(&csv, "mbt_spark_deg"),
        column(&csv, "spark_deg"),
        column(&csv, "burn_deg"),
    );
    assert!(mbt[4] - mbt[5] > 5.0, "{mbt:?}");
    // at the full-load reference the burn is the 50° given (to the reference's rounding:
    // measured 50.1°); at 10° of throttle longer
    assert!(
        (burns[5] / 50.0 - 1.0).abs() < 0.01 && burns[4] > 1.3 * burns[5],
        "{burns:?}"
    );
    // the built-in engine's long overlap leaves over a third of residual gas at 5° of
    // throttle: at 3000 rpm it misfires, the engine motored (negative torque), and the point
    // has no best spark; the fit's spark is the mean of the points that fired
    assert!(column(&csv, "residual_fraction")[3] > 0.3);
    assert!(
        torque[3] < 0.0 && mbt[3].is_nan() && spark[3].is_nan(),
        "{csv}"
    );
    assert!(torque[5] > 50.0 && mbt[5] > 0.0);
    let fired: Vec<f64> = spark.iter().copied().filter(|s| !s.is_nan()).collect();
    assert_eq!(fired.len(), 5);
    let mean = fired.iter().sum::<f64>() / fired.len() as f64;
    let fitted = std::fs::read_to_string(&fit).unwrap();
    assert!(
        fitted.contains(&format!("spark_deg = {:.1}", mean)),
        "{mean}: {fitted}"
    );
    assert!(fitted.contains("flame_speed = \"gasoline\""), "{fitted}");
    // at 1000 rpm and 5° the burn runs past the exhaust's opening (159° from its spark) and
    // the gas blown down takes its fuel's heat with it: a strong cycle then a weak one, the
    // point does not settle, and the map and the fit say so, naming it
    let err = stderr(&o);
    assert!(
        err.contains("warning: at 1000 rev/min, 5°: the point did not settle")
            && err.contains("the fit takes 1 point(s) that did not settle")
            && err.contains("1000 rev/min, 5° ("),
        "{err}"
    );
    // a burn too slow for the MBT search's earliest spark is sparked there, and said so
    let limit = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("slow-burn-map.csv");
    let _ = std::fs::remove_file(&limit);
    let _ = std::fs::remove_file(limit.with_extension("csv.run.toml"));
    let o = vengine(&[
        "map",
        "--rpm-list",
        "3000",
        "--throttle-list",
        "80",
        "--burn-deg",
        "160",
        "--output",
        limit.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(
            "at 3000 rev/min, 80°: the best spark is at the search's limit (the burn starting 60° before TDC, over 160°)"
        ),
        "{}",
        stderr(&o)
    );
    // and the transient's cycle model burns by it too
    let o = vengine(&[
        "transient",
        "--fit",
        fit.to_str().unwrap(),
        "--duration-s",
        "0.06",
        "--step-at-s",
        "0.02",
        "--summary",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // bad references, and a delay map, refused in one line
    for (flags, needles) in [
        (
            &["--flame-reference", "1e6,580"],
            &["--flame-reference", "three values"],
        ),
        (
            &["--flame-reference", "1e6,580,0.5"],
            &["--flame-reference", "too much burned gas"],
        ),
        (
            &["--delay-map", "1000:0,5000:5"],
            &["--flame-speed", "--delay-map"],
        ),
    ] {
        rejected(
            &vengine(&[&["cycle", "--flame-speed", "gasoline"][..], flags].concat()),
            needles,
        );
    }
}

/// The spark is an ignition delay before the burn starts, and the burn's duration and delay
/// may follow the speed: a spark 5° earlier with a 5° delay is the same cycle as the burn
/// started at the spark; a duration map read at its speed is that duration; MBT moves by the
/// delay; bad maps are refused in one line.
#[test]
fn ignition_delay_and_burn_maps() {
    let imep = |extra: &[&str]| {
        let o = vengine(&[&["cycle", "--summary", "--cycles", "3"][..], extra].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        *column(&stdout(&o), "imep_net_pa").last().unwrap()
    };
    assert_eq!(
        imep(&["--spark-deg", "25", "--ignition-delay-deg", "5"]),
        imep(&["--spark-deg", "20"])
    );
    // 3000 rpm halfway between 1000 and 5000: 50°
    assert_eq!(
        imep(&["--burn-map", "1000:40,5000:60"]),
        imep(&["--burn-deg", "50"])
    );
    assert_eq!(
        imep(&["--delay-map", "1000:0,5000:10", "--spark-deg", "25"]),
        imep(&["--spark-deg", "20"])
    );
    let mbt = |extra: &[&str]| -> f64 {
        let o = vengine(&[&["cycle", "--summary", "--cycles", "3", "--mbt"][..], extra].concat());
        let line = stderr(&o);
        let at = line.find("MBT spark ").unwrap() + "MBT spark ".len();
        line[at..].split('°').next().unwrap().parse().unwrap()
    };
    assert!((mbt(&["--ignition-delay-deg", "5"]) - mbt(&[]) - 5.0).abs() < 0.051);
    rejected(
        &vengine(&["cycle", "--burn-map", "1000:40,x"]),
        &["--burn-map", "RPM:DEG"],
    );
    rejected(
        &vengine(&["cycle", "--delay-map", "3000:5,1000:2"]),
        &["--delay-map"],
    );
    rejected(
        &vengine(&["cycle", "--ignition-delay-deg", "120"]),
        &["ignition delay 120"],
    );
}

/// The committed sample of the reduced engine's tables (`examples/traces/`, the whole
/// engine's, made from the README's fit `docs/map/mean-value.toml` on a 10° grid at 2500 and
/// 3500 rpm) reads and runs at 3000 rpm between its speeds: it stays in the file's format, is
/// said to be the whole engine's, and settles within 1% of the cycle model's torque and MAP
/// (measured 0.36% and 0.05%).
#[test]
fn the_committed_sample_of_the_tables_runs() {
    let root = env!("CARGO_MANIFEST_DIR");
    let fit = format!("{root}/docs/map/mean-value.toml");
    let sample = format!("{root}/examples/traces/built-in-2500-3500rpm-72-steps.csv");
    let o = vengine(&[
        "transient",
        "--fit",
        &fit,
        "--steps-per-cycle",
        "72",
        "--traced-from",
        &sample,
        "--summary",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("4 tables of the whole engine's cycle (49 to 95 kPa) at 2 speeds"),
        "{}",
        stderr(&o)
    );
    let (torque_error, map_error) = traced_errors(&stdout(&o));
    let last = torque_error.len() - 1;
    assert!(
        torque_error[last] < 0.01 && map_error[last] < 0.01,
        "{torque_error:?} {map_error:?}"
    );
}
