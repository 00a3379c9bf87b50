//! The files the engine-cycle commands read besides the engine file — the mean-value fit
//! (`map --fit`, `transient --fit`) and a cylinder's pressure trace (`simulate --gas-trace`) —
//! fuzzed by property: any text, and the committed examples damaged, parse to a checked value
//! or are refused in one line, never a panic.

use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use vengine::mean_value_file::FitFile;
use vengine::scenario::parse_pressure_trace;

const FIT: &str = include_str!("../docs/map/mean-value.toml");
const TRACE: &str = include_str!("../examples/scenarios/fired-3000rpm-wot.csv");

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/proptest-regressions/inputs.txt"
        )))),
        ..ProptestConfig::default()
    }
}

/// A fit built in code, not read, with a table of too few points: the mean-value engine is
/// refused with an error, not a panic (a regression: it was an `expect`).
#[test]
fn a_fit_with_a_bad_table_is_refused() {
    let mut fit = FitFile::parse(FIT, "mean-value.toml").unwrap();
    fit.torque_nm.points.truncate(1);
    assert!(fit.engine(1e-3, false).is_err());
    // its polynomial still makes one
    assert!(fit.engine(1e-3, true).is_ok());
}

/// A fit file whose table has a speed at a single pressure is refused naming the file first,
/// then the map and the speed, on one line. Regression (found by the `fit_file` fuzz target):
/// the message read "cannot fit the map's volumetric_efficiency: FILE: points = 1000.5: …",
/// the file in the middle and the speed called "points".
#[test]
fn a_fit_file_with_a_speed_at_one_pressure_is_refused_naming_it() {
    let mut fit = FitFile::parse(FIT, "mean-value.toml").unwrap();
    let lone = fit.volumetric_efficiency.points[0];
    fit.volumetric_efficiency.points[0] = [1000.5, lone[1], lone[2]];
    let e = FitFile::parse(&fit.to_toml(), "damaged.toml")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "damaged.toml: volumetric_efficiency.points: speed_rpm = 1000.5: the table needs at \
         least two distinct pressures at each speed"
    );
}

/// The fit's error control, which the transient repeats: a fit written before it was kept
/// reads as the default, 1e-5; one that is not positive is refused naming the key, not left
/// for the transient to report as a `--tolerance` the user never gave.
#[test]
fn a_fit_s_tolerance_defaults_to_1e_5_and_must_be_positive() {
    let fit = FitFile::parse(FIT, "mean-value.toml").unwrap();
    let text = fit.to_toml();
    let line = text
        .lines()
        .find(|l| l.starts_with("tolerance = "))
        .expect("the fit keeps its tolerance");
    let old = text.replace(&format!("{line}\n"), "");
    assert!(!old.contains("tolerance"));
    assert_eq!(
        FitFile::parse(&old, "old.toml")
            .unwrap()
            .conditions
            .tolerance,
        1e-5
    );
    for (value, shown) in [("0.0", "0"), ("-1e-5", "-0.00001"), ("nan", "NaN")] {
        let bad = text.replace(line, &format!("tolerance = {value}"));
        assert_eq!(
            FitFile::parse(&bad, "bad.toml").unwrap_err().to_string(),
            format!(
                "bad.toml: conditions.tolerance = {shown}: must be positive (inf: fixed steps)"
            )
        );
    }
    let fixed = text.replace(line, "tolerance = inf");
    assert_eq!(
        FitFile::parse(&fixed, "fixed.toml")
            .unwrap()
            .conditions
            .tolerance,
        f64::INFINITY
    );
}

/// Each of the fit's positive quantities is refused at 0, below it, at an infinity and at NaN,
/// naming its key, and γ outside (1, 2), one rule at a time (found by mutation: the tests
/// refused values that broke both halves of a rule at once).
#[test]
fn each_of_a_fit_s_quantities_is_refused_alone_naming_its_key() {
    let fit = FitFile::parse(FIT, "mean-value.toml").unwrap();
    let refused = |set: &dyn Fn(&mut FitFile)| {
        let mut bad = fit.clone();
        set(&mut bad);
        FitFile::parse(&bad.to_toml(), "bad.toml").map(|_| ())
    };
    type Field = fn(&mut FitFile) -> &mut f64;
    let positive: [(&str, Field); 10] = [
        ("displacement_m3", |f| &mut f.displacement_m3),
        ("manifold_temperature_k", |f| &mut f.manifold_temperature_k),
        ("gas_constant", |f| &mut f.gas_constant),
        ("conditions.ambient_pa", |f| &mut f.conditions.ambient_pa),
        ("conditions.ambient_k", |f| &mut f.conditions.ambient_k),
        ("conditions.exhaust_pa", |f| &mut f.conditions.exhaust_pa),
        ("conditions.exhaust_k", |f| &mut f.conditions.exhaust_k),
        ("conditions.wall_k", |f| &mut f.conditions.wall_k),
        ("conditions.throttle_cd", |f| &mut f.conditions.throttle_cd),
        ("conditions.valve_cd", |f| &mut f.conditions.valve_cd),
    ];
    for (key, field) in positive {
        for value in [0.0, -1.0, f64::INFINITY, f64::NAN] {
            let e = refused(&|f| *field(f) = value).unwrap_err().to_string();
            assert!(
                e.starts_with(&format!("bad.toml: {key} = "))
                    && e.ends_with(": must be positive and finite"),
                "{key} = {value}: {e}"
            );
        }
    }
    for gamma in [1.0, 2.0, 0.5, 2.5, f64::INFINITY, f64::NAN] {
        let e = refused(&|f| f.gamma = gamma).unwrap_err().to_string();
        assert!(
            e.starts_with("bad.toml: gamma = ") && e.ends_with(": must be in (1, 2)"),
            "{gamma}: {e}"
        );
    }
    assert!(refused(&|f| f.gamma = 1.999).is_ok());
}

/// Each rule of a fitted surface refused alone, for either map, naming it (a surface of no
/// terms; fewer coefficients than terms; a coefficient that is not finite; a power of p below
/// -1 or above 4, of N above 4), and a table too small named by its map's key (found by
/// mutation).
#[test]
fn each_rule_of_a_fit_s_surfaces_is_refused_alone() {
    let fit = FitFile::parse(FIT, "mean-value.toml").unwrap();
    type Map = fn(&mut FitFile) -> &mut vengine::mean_value_file::MapFit;
    let maps: [(&str, Map); 2] = [
        ("volumetric_efficiency", |f| &mut f.volumetric_efficiency),
        ("torque_nm", |f| &mut f.torque_nm),
    ];
    for (key, map) in maps {
        let parse = |f: &FitFile| FitFile::parse(&f.to_toml(), "bad.toml").map(|_| ());
        type Damage = fn(&mut vengine::mean_value_file::SurfaceFit);
        let damages: [(Damage, usize); 7] = [
            (
                |s| {
                    s.terms.clear();
                    s.coefficients.clear()
                },
                0,
            ),
            (
                |s| {
                    s.coefficients.pop();
                },
                7,
            ),
            (|s| s.coefficients[3] = f64::INFINITY, 7),
            (|s| s.terms[6] = [-2, 0], 7),
            (|s| s.terms[5] = [5, 0], 7),
            (|s| s.terms[2] = [0, 5], 7),
            (|s| s.terms[2] = [0, -1], 7),
        ];
        for (k, (damage, terms)) in damages.into_iter().enumerate() {
            let mut bad = fit.clone();
            damage(map(&mut bad).polynomial.as_mut().unwrap());
            assert_eq!(
                parse(&bad).unwrap_err().to_string(),
                format!(
                    "bad.toml: {key} = {terms}: needs as many finite coefficients as terms, \
                     powers from -1 (of p) or 0 to 4"
                ),
                "{key}, damage {k}"
            );
        }
        // the powers' ends are taken
        let mut ends = fit.clone();
        let s = map(&mut ends).polynomial.as_mut().unwrap();
        s.terms[5] = [4, 0];
        s.terms[2] = [0, 4];
        assert!(parse(&ends).is_ok(), "{key}");
        // a table of one point
        let mut lone = fit.clone();
        map(&mut lone).points.truncate(1);
        let e = parse(&lone).unwrap_err().to_string();
        assert!(e.starts_with(&format!("bad.toml: {key}.points: ")), "{e}");
    }
}

/// The committed fit keeps the map's searched sparks as its spark table, one per point (every
/// point of the default map fires), each the map's own; a spark past 90° of TDC, or a table a
/// speed of which has one pressure, is refused naming the key, on one line.
#[test]
fn a_fit_keeps_its_map_s_sparks_and_refuses_bad_ones() {
    let fit = FitFile::parse(FIT, "mean-value.toml").unwrap();
    let sparks = fit
        .spark_table
        .clone()
        .expect("the default map searches MBT");
    assert_eq!(sparks.len(), fit.points);
    let map = include_str!("../docs/map/map.csv");
    for q in &sparks {
        let row = map
            .lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .map(|v| v.parse::<f64>().unwrap())
                    .collect::<Vec<_>>()
            })
            .find(|r| r[0] == q[0] && r[3] == q[1])
            .expect("the point is the map's");
        assert_eq!(row[14], q[2]);
    }
    // the parser's error for the fit with one value of its spark table changed
    let refusal = |point: usize, column: usize, value: f64| {
        let mut bad = fit.clone();
        bad.spark_table.as_mut().unwrap()[point][column] = value;
        FitFile::parse(&bad.to_toml(), "bad.toml")
            .unwrap_err()
            .to_string()
    };
    assert_eq!(
        refusal(3, 2, 120.0),
        "bad.toml: spark_table = 120: a spark must be within 90° of TDC"
    );
    let e = refusal(0, 0, 1000.5);
    assert!(
        e.starts_with("bad.toml: spark_table: speed_rpm = 1000.5:") && !e.contains('\n'),
        "{e}"
    );
    // a fit written before the table still reads, without one
    let mut old = fit;
    old.spark_table = None;
    assert!(FitFile::parse(&old.to_toml(), "old.toml")
        .unwrap()
        .spark_table
        .is_none());
}

#[test]
fn the_committed_examples_parse() {
    let fit = FitFile::parse(FIT, "mean-value.toml").unwrap();
    assert_eq!(fit.engine, "thesis-appendix-a");
    assert_eq!(fit.points, fit.volumetric_efficiency.points.len());
    let trace = parse_pressure_trace(TRACE, "trace.csv", 720.0).unwrap();
    assert_eq!(trace.len(), 720);
    // rotated to start at 0°: the file's last row (720°) comes first
    let last: f64 = TRACE
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(trace[0], last);
}

/// `at` in the text replaced by `c`, after cutting it to `cut` characters.
fn damaged(text: &str, cut: usize, at: usize, c: char) -> String {
    let mut t: String = text.chars().take(cut).collect();
    if at < t.chars().count() {
        t = t
            .chars()
            .enumerate()
            .map(|(i, x)| if i == at { c } else { x })
            .collect();
    }
    t
}

proptest! {
    #![proptest_config(config(512))]

    #[test]
    fn arbitrary_text_is_no_fit_and_no_trace(text in "\\PC{0,300}") {
        if let Err(e) = FitFile::parse(&text, "noise.toml") {
            prop_assert!(!e.to_string().contains('\n'), "{e}");
        }
        if let Err(e) = parse_pressure_trace(&text, "noise.csv", 720.0) {
            prop_assert!(!e.contains('\n'), "{e}");
        }
    }

    #[test]
    fn a_damaged_fit_never_panics(cut in 0usize..6000, at in 0usize..6000, c in any::<char>()) {
        let text = damaged(FIT, cut, at, c);
        match FitFile::parse(&text, "damaged.toml") {
            Err(e) => prop_assert!(!e.to_string().contains('\n'), "{e}"),
            // what parses is usable: its tables and surfaces evaluate
            Ok(fit) => {
                let e = fit.engine(1e-3, false);
                prop_assert!(e.is_ok(), "{e:?}");
                let v = e.unwrap().volumetric_efficiency.at(0.5e5, 3000.0);
                prop_assert!(!v.is_nan() || fit.points == 0);
            }
        }
    }

    #[test]
    fn a_damaged_trace_never_panics(cut in 0usize..20000, at in 0usize..20000, c in any::<char>()) {
        let text = damaged(TRACE, cut, at, c);
        match parse_pressure_trace(&text, "damaged.csv", 720.0) {
            Err(e) => prop_assert!(!e.contains('\n'), "{e}"),
            Ok(p) => prop_assert!(p.iter().all(|v| v.is_finite() && *v > 0.0)),
        }
    }
}

/// Every reader stops at its limit: given an endless device (which an engine file, a scenario
/// or a map run can name as a path) each is refused in one line saying the file is too long,
/// instead of reading until memory runs out.
#[test]
fn every_reader_refuses_an_endless_file() {
    use std::path::Path;
    let zero = Path::new("/dev/zero");
    if !zero.exists() {
        return;
    }
    let refusals = [
        vengine::engine_file::EngineFile::load(zero)
            .unwrap_err()
            .to_string(),
        vengine::scenario::Scenario::load(zero).unwrap_err(),
        vengine::scenario::read_pressure_trace(zero, 720.0).unwrap_err(),
        FitFile::read(zero).unwrap_err().to_string(),
        vengine::mean_value_file::MapRun::read(zero).unwrap_err(),
        vengine::logs::read_cam_profile(zero).unwrap_err(),
        vengine::logs::read_lift_file(zero).unwrap_err(),
        vengine::logs::read_run_up(zero).unwrap_err(),
        vengine::logs::read_components(zero).unwrap_err(),
        vengine::logs::read_csv_columns(zero, &["time_s"]).unwrap_err(),
        vengine::traces_file::read(zero).unwrap_err(),
    ];
    for (reader, e) in refusals.iter().enumerate() {
        assert!(e.starts_with("/dev/zero"), "reader {reader}: {e}");
        assert!(
            e.ends_with("longer than 64 MiB") || e.ends_with("longer than 1024 MiB"),
            "reader {reader}: {e}"
        );
        assert!(!e.contains('\n'), "reader {reader}: {e}");
    }
}
