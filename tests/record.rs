//! The Rerun recordings as a user makes them: `animate`, `verify --rrd`, `simulate --rrd` and
//! `transient --rrd` write `.rrd` files on the built-in engine and the examples, read back
//! they hold the run's own numbers, and bad requests are refused in one line. (`.ci/run` then
//! opens the files with the official `rerun` tool of the same version.)

use std::path::PathBuf;
use std::process::{Command, Output};

fn vengine(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vengine"))
        .args(args)
        .output()
        .expect("the vengine binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("recordings");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    let _ = std::fs::remove_file(&path);
    path
}

/// An RRD file: Rerun's stream header (the `RRF2` magic) and more than `min_bytes` of data.
fn check_rrd(path: &PathBuf, min_bytes: u64) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        bytes.starts_with(b"RRF2"),
        "{}: not an RRD stream",
        path.display()
    );
    assert!(
        bytes.len() as u64 > min_bytes,
        "{}: only {} bytes",
        path.display(),
        bytes.len()
    );
}

#[test]
fn animate_records_the_builtin_engine_and_every_example() {
    let path = scratch("builtin.rrd");
    let o = vengine(&[
        "animate",
        "--rrd",
        path.to_str().unwrap(),
        "--revolutions",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("361 frames"), "{}", stderr(&o));
    check_rrd(&path, 50_000);
    for engine in [
        "appendix-a",
        "table-4-1",
        "inline-3",
        "inline-6",
        "v-twin-90",
        "flat-four",
        "v8-crossplane",
    ] {
        let path = scratch(&format!("{engine}.rrd"));
        let file = format!("examples/engines/{engine}.toml");
        let o = vengine(&[
            "animate",
            "--engine",
            &file,
            "--rpm",
            "6000",
            "--revolutions",
            "0.5",
            "--step-deg",
            "5",
            "--rrd",
            path.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{engine}: {}", stderr(&o));
        check_rrd(&path, 10_000);
    }
}

#[test]
fn bad_recording_requests_are_refused_in_one_line() {
    let txt = scratch("x.txt");
    let rrd = scratch("bad.rrd");
    let rrd = rrd.to_str().unwrap();
    for (args, needle) in [
        (vec!["animate"], "--rrd"),
        (vec!["animate", "--rrd", txt.to_str().unwrap()], ".rrd"),
        (
            vec!["animate", "--rrd", "/nonexistent/dir/a.rrd"],
            "cannot create",
        ),
        (vec!["animate", "--rrd", rrd, "--rpm", "0"], "--rpm"),
        (vec!["animate", "--rrd", rrd, "--rpm", "nan"], "--rpm"),
        (
            vec!["animate", "--rrd", rrd, "--revolutions", "-1"],
            "--revolutions",
        ),
        (
            vec!["animate", "--rrd", rrd, "--step-deg", "0"],
            "--step-deg",
        ),
        (vec!["animate", "--rrd", rrd, "--pitch-m", "0"], "--pitch-m"),
        (
            vec!["animate", "--rrd", rrd, "--spawn"],
            "cannot be used with",
        ),
        (vec!["verify", "--rrd", txt.to_str().unwrap()], ".rrd"),
        (
            vec![
                "transient",
                "--fit",
                concat!(env!("CARGO_MANIFEST_DIR"), "/docs/map/mean-value.toml"),
                "--rrd",
                txt.to_str().unwrap(),
            ],
            ".rrd",
        ),
        (
            vec![
                "simulate",
                "--mode",
                "speed",
                "--rpm",
                "1000",
                "--duration-s",
                "0.1",
                "--rrd",
                "r.csv",
            ],
            ".rrd",
        ),
    ] {
        let o = vengine(&args);
        assert!(!o.status.success(), "{args:?} succeeded");
        let e = stderr(&o);
        assert!(e.contains(needle), "{args:?}: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    assert!(!txt.exists());
}

/// A table's column by name.
fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let index = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    lines
        .map(|l| l.split(',').nth(index).unwrap().parse::<f64>().unwrap())
        .collect()
}

fn stdout_of(args: &[&str]) -> String {
    let o = vengine(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    String::from_utf8(o.stdout).unwrap()
}

fn read(path: &std::path::Path) -> vengine_record::RecordedValues {
    vengine_record::RecordedValues::read(path).unwrap()
}

/// `animate`'s recording of the built-in engine read back: its curves are the tables the
/// other commands write at the same speed, at every step of its two revolutions (the
/// torque's per cylinder and total, each cylinder's kinematics in the curves' units, its
/// valve lifts in mm), its steps 1° apart at θ/ω.
#[test]
fn the_animation_s_curves_are_the_commands_tables() {
    let path = scratch("tables.rrd");
    let o = vengine(&["animate", "--rrd", path.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = read(&path);
    let omega = 3000.0 * std::f64::consts::PI / 30.0;
    let torque = stdout_of(&["torque", "--rpm", "3000"]);
    let valves = stdout_of(&["valvetrain", "--rpm", "3000"]);
    // a table's row at engine angle k° (the tables cover one cycle, 720°: 720 is 0 again)
    let at = |table: &[f64], k: usize| table[k % table.len()];
    // the same numbers by two paths (sums in other orders): measured 4.2e-15 of the curve's
    // amplitude apart at most
    let same = |a: f64, b: f64, amplitude: f64, what: &str| {
        assert!(
            (a - b).abs() <= 2e-14 * amplitude,
            "{what}: {a} recorded, {b} in the table"
        );
    };
    let amplitude = |table: &[f64]| table.iter().fold(0.0, |a: f64, v| a.max(v.abs()));
    let curve = |name: &str| {
        let samples = &r.scalars[name];
        assert_eq!(samples.len(), 721, "{name}: two revolutions at 1°");
        for (k, s) in samples.iter().enumerate() {
            assert_eq!(s.crank_angle, k as i64, "{name}");
            let t = (k as f64).to_radians() / omega;
            assert!((s.time_ns as f64 - t * 1e9).abs() <= 1.0, "{name} at {k}°");
        }
        samples.iter().map(|s| s.value).collect::<Vec<f64>>()
    };
    let total = curve("plots/inertia_torque_nm/total");
    let table_total = column(&torque, "total_nm");
    for (k, v) in total.iter().enumerate() {
        let a = amplitude(&table_total);
        same(*v, at(&table_total, k), a, &format!("total torque at {k}°"));
    }
    for c in 1..=4 {
        let kinematics = stdout_of(&["kinematics", "--rpm", "3000", "--cylinder", &c.to_string()]);
        for (entity, table, scale) in [
            (
                "inertia_torque_nm",
                column(&torque, &format!("cyl{c}_nm")),
                1.0,
            ),
            ("piston_position_m", column(&kinematics, "x_m"), 1.0),
            ("piston_velocity_m_s", column(&kinematics, "v_m_s"), 1.0),
            (
                "piston_acceleration_m_s2",
                column(&kinematics, "a_m_s2"),
                1.0,
            ),
            ("cylinder_volume_cm3", column(&kinematics, "volume_m3"), 1e6),
            (
                "rod_angle_deg",
                column(&kinematics, "rod_angle_rad"),
                180.0 / std::f64::consts::PI,
            ),
            (
                "valve_lift_mm/intake",
                column(&valves, &format!("cyl{c}_intake_lift_m")),
                1e3,
            ),
            (
                "valve_lift_mm/exhaust",
                column(&valves, &format!("cyl{c}_exhaust_lift_m")),
                1e3,
            ),
        ] {
            let name = format!("plots/{entity}/cylinder_{c}");
            let a = amplitude(&table) * scale;
            for (k, v) in curve(&name).iter().enumerate() {
                same(*v, at(&table, k) * scale, a, &format!("{name} at {k}°"));
            }
        }
    }
}

/// `simulate --rrd` and `transient --rrd` read back: each recorded curve of the run is the
/// column its table writes at the same step's time (the speed, acceleration, MAP, torques of
/// both models, the inertia torque at the step's own speed and acceleration).
#[test]
fn a_run_s_recorded_curves_are_its_table_s() {
    // the recorded steps, each by its time, against the table's rows at that time (the
    // table's time_s to the nanosecond); the same numbers (measured equal, the table's
    // shortest round-trip digits read back exactly), bound to a few ulp
    let compare = |r: &vengine_record::RecordedValues, table: &str, pairs: &[(&str, &str, f64)]| {
        let time = column(table, "time_s");
        for &(entity, name, scale) in pairs {
            let values = column(table, name);
            let samples = &r.scalars[entity];
            assert!(samples.len() > 100, "{entity}: {} steps", samples.len());
            let mut row = 0;
            for s in samples {
                while row < time.len() && (time[row] * 1e9 - s.time_ns as f64).abs() > 1.0 {
                    row += 1;
                }
                assert!(row < time.len(), "{entity}: no row at {} ns", s.time_ns);
                let v = values[row] * scale;
                assert!(
                    (s.value - v).abs() <= 1e-15 * v.abs(),
                    "{entity} at {} s: {} recorded, {v} in the table",
                    time[row],
                    s.value
                );
            }
        }
    };
    let path = scratch("simulate-table.rrd");
    let table = stdout_of(&[
        "simulate",
        "--mode",
        "torque",
        "--torque-nm",
        "100",
        "--initial-rpm",
        "1000",
        "--duration-s",
        "0.05",
        "--rrd",
        path.to_str().unwrap(),
    ]);
    check_rrd(&path, 20_000);
    compare(
        &read(&path),
        &table,
        &[
            ("plots/crankshaft/omega_rad_s", "omega_rad_s", 1.0),
            ("plots/crankshaft/alpha_rad_s2", "alpha_rad_s2", 1.0),
        ],
    );
    let path = scratch("transient-table.rrd");
    let fit = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/map/mean-value.toml");
    let table = stdout_of(&[
        "transient",
        "--fit",
        fit,
        "--free-crankshaft",
        "--settle-cycles",
        "2",
        "--step-at-s",
        "0.02",
        "--duration-s",
        "0.05",
        "--rrd",
        path.to_str().unwrap(),
    ]);
    check_rrd(&path, 200_000);
    compare(
        &read(&path),
        &table,
        &[
            ("plots/manifold_pressure_bar/cycle_model", "map_pa", 1e-5),
            (
                "plots/manifold_pressure_bar/mean_value",
                "map_pa_mean_value",
                1e-5,
            ),
            ("plots/crankshaft_torque_nm/gas", "gas_torque_nm", 1.0),
            (
                "plots/crankshaft_torque_nm/dynamometer",
                "dyno_torque_nm",
                1.0,
            ),
            (
                "plots/crankshaft_torque_nm/mean_value",
                "torque_nm_mean_value",
                1.0,
            ),
            ("plots/speed_rpm/cycle_model", "speed_rpm", 1.0),
            ("plots/speed_rpm/mean_value", "speed_rpm_mean_value", 1.0),
            ("plots/inertia_torque_nm/total", "inertia_torque_nm", 1.0),
        ],
    );
}

/// `verify --rrd` read back: each quantity's recorded error, as a fraction of its tolerance,
/// reaches over both runs the largest the report states (no step's error lost between
/// frames), above 1 exactly for the quantities that fail, under its own run only; and the
/// rapier bodies' piston pins follow the analytic ghost's to within the report's largest
/// position error.
#[test]
fn the_verification_s_recorded_errors_are_its_report_s() {
    let path = scratch("verify-report.rrd");
    let o = vengine(&[
        "verify",
        "--rpm",
        "3000",
        "--revolutions",
        "0.25",
        "--steps-per-rev",
        "4000",
        "--json",
        "--rrd",
        path.to_str().unwrap(),
    ]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    check_rrd(&path, 20_000);
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let r = read(&path);
    let quantities = report["quantities"].as_array().unwrap();
    assert!(quantities.len() > 10);
    for q in quantities {
        let name = q["name"].as_str().unwrap();
        let tolerance = q["tolerance"].as_f64().unwrap();
        let stated = q["max_rel_error"].as_f64().unwrap() / tolerance;
        let recorded = ["driven", "free"]
            .iter()
            .filter_map(|phase| r.scalar(&format!("errors/{phase}/{name}")))
            .flatten()
            .fold(0.0, f64::max);
        // measured 2e-16 apart at most (the division by the tolerance in either order)
        assert!(
            (recorded - stated).abs() <= 1e-15 * stated,
            "{name}: {recorded} recorded, {stated} in the report"
        );
        assert_eq!(recorded > 1.0, !q["passed"].as_bool().unwrap(), "{name}");
        // each quantity is compared in one of the runs (the driven run's kinematics and
        // forces, the free run's angle, speed and energy), and drawn under that run only
        let phases: Vec<_> = ["driven", "free"]
            .into_iter()
            .filter(|phase| r.scalars.contains_key(&format!("errors/{phase}/{name}")))
            .collect();
        assert_eq!(phases.len(), 1, "{name} drawn under {phases:?}");
    }
    // the driven run's frames (up to its last error's time): each cylinder's rapier piston
    // where the ghost's is, to the report's largest piston position error and the f32
    // rounding of positions of ~0.1 m (an ulp 7.5e-9 m)
    let driven_end = r.scalars["errors/driven/piston_x"]
        .iter()
        .map(|s| s.time_ns)
        .max()
        .unwrap();
    let piston_x = quantities.iter().find(|q| q["name"] == "piston_x").unwrap()["max_abs_error"]
        .as_f64()
        .unwrap();
    for c in 1..=4 {
        let piston = |root: &str| &r.translations[&format!("{root}/cylinder_{c}/piston")];
        let (rapier, ghost) = (piston("engine/rapier"), piston("engine/analytic"));
        assert_eq!(rapier.len(), ghost.len());
        let mut driven = 0;
        for (a, b) in rapier.iter().zip(ghost) {
            assert_eq!(a.time_ns, b.time_ns);
            if a.time_ns <= driven_end {
                driven += 1;
                let apart = (a.value[1] - b.value[1]).abs();
                assert!(
                    apart <= piston_x + 1.5e-8,
                    "cylinder {c} at {} ns: {apart} m apart, the report's largest {piston_x}",
                    a.time_ns
                );
                assert_eq!(a.value[0], b.value[0], "the pistons on their bore's axis");
            }
        }
        assert!(driven > 50, "{driven} driven frames");
        // every frame said, each with its bodies
        assert!(
            stderr(&o).contains(&format!("recorded {} frames of both runs", rapier.len())),
            "{} frames read back: {}",
            rapier.len(),
            stderr(&o)
        );
    }
}
