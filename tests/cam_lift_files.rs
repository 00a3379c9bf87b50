//! Follower lift curves in the engine file (`[cams.*] lift = "FILE"`, a cam card): the same
//! valvetrain as the lobes they were solved from, timed by their centreline, a drawn lobe that
//! makes them under a flat face (checked on parry's contact), and every wrong key or file
//! refused with the key and the reason.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use vengine::engine_file::{EngineFile, LobeShape};
use vengine_multibody::cam::FlatFollowerSolver;

#[path = "support/cams.rs"]
mod cams;
#[path = "../fuzz/fuzz_targets/cycle_checks.rs"]
mod cycle_checks;
use cams::{builtin_with_cams, parse_in};

/// A fresh directory for one test's files.
fn scratch(test: &str) -> PathBuf {
    cams::scratch("cam-lift-files", test)
}

/// A lift file in `cam solve`'s columns: `lift(k)` at crank angle `k·720°/n`.
fn write_lift(path: &Path, n: usize, lift: impl Fn(usize) -> f64) {
    let mut text = String::from("crank_deg,lift_m,effective_radius_m\n");
    for k in 0..n {
        text.push_str(&format!(
            "{},{:e},0\n",
            k as f64 * 720.0 / n as f64,
            lift(k)
        ));
    }
    std::fs::write(path, text).unwrap();
}

/// The built-in engine's own follower lift, written out at its 0.1° samples with the nose
/// moved to 123.4° and read back as a lift file, gives the built-in valvetrain: its
/// centreline is found at the nose (the lobe is symmetric) and the samples land on the
/// engine's own, so every valve lift agrees to rounding, at two speeds.
#[test]
fn the_designed_lobes_lift_read_back_gives_the_designed_valvetrain() {
    let dir = scratch("designed");
    let builtin = EngineFile::builtin();
    let designed = vengine::valvetrain::valvetrain(&builtin, "the test").unwrap();
    let samples = vengine::valvetrain::LIFT_SAMPLES;
    let step = 4.0 * PI / samples as f64;
    let follower = |k: usize| designed.intake.curve.at(step * k as f64);
    write_lift(&dir.join("lift.csv"), samples, |k| {
        follower((k + samples - 1234) % samples)
    });
    let file = parse_in(&dir, &builtin_with_cams("lift = \"lift.csv\"")).unwrap();
    let cam = file.intake_cam.as_ref().unwrap();
    let LobeShape::Lift { centre, .. } = cam.shape else {
        panic!("{:?}", cam.shape)
    };
    assert!((centre - 1234.0 * step).abs() < 1e-9, "centre {centre}");
    let read = vengine::valvetrain::valvetrain(&file, "the test").unwrap();
    for k in 0..samples {
        let theta = step * k as f64;
        for omega in [100.0, 600.0] {
            let (a, b) = (
                read.intake.lift(theta, omega),
                designed.intake.lift(theta, omega),
            );
            assert!((a - b).abs() < 1e-12, "{k}: {a} against {b}");
        }
    }
    // the valve-head and clearance checks see the curve's own peak
    let peak = builtin.intake_cam.unwrap().shape.max_lift();
    assert!((cam.shape.max_lift() - peak).abs() < 1e-15);
}

/// The lobe drawn for a lift curve makes it: parry's flat-face contact on the drawn outline
/// (720 points) gives the curve back at the outline's own angles, either way round, for the
/// measured sample's lift and a lobe of the built-in design. The outline's support in each of
/// its directions is the curve by construction (p·u = h whatever the slope h′), so this checks
/// that parry finds that point, i.e. that the outline is convex: to 1e-15 m (measured 2e-17 m).
/// Midway between its angles the drawn polygon's contact is within the sag of the largest
/// radius of curvature over its step (measured 2026-12-24: 0.62 of it, 1.8e-6 m on the sample
/// and 1.2e-6 m on the design).
#[test]
fn the_drawn_lobe_makes_the_lift_under_a_flat_face() {
    let dir = scratch("drawn");
    let builtin = EngineFile::builtin();
    let designed = vengine::valvetrain::valvetrain(&builtin, "the test").unwrap();
    let samples = vengine::valvetrain::LIFT_SAMPLES;
    let step = 4.0 * PI / samples as f64;
    write_lift(&dir.join("designed.csv"), samples, |k| {
        designed.intake.curve.at(step * k as f64)
    });
    let sample = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/cams/measured-lobe-lift.csv");
    for file in [sample.display().to_string(), "designed.csv".into()] {
        for direction in ["ccw", "cw"] {
            let text = builtin_with_cams(&format!("lift = {file:?}\ndirection = \"{direction}\""));
            let engine = parse_in(&dir, &text).unwrap();
            let shape = &engine.intake_cam.as_ref().unwrap().shape;
            let outline = shape.outline(720);
            let base = shape.base_radius();
            assert!(base >= 2.0 * shape.max_lift(), "{base}");
            let solver = FlatFollowerSolver::new(&outline, base, direction == "ccw").unwrap();
            let worst = |offset: f64| {
                (0..720)
                    .map(|k| {
                        let phi = 2.0 * PI * (k as f64 + offset) / 720.0;
                        (solver.contact(phi).lift - shape.given_lift(phi).unwrap()).abs()
                    })
                    .fold(0.0, f64::max)
            };
            let on = worst(0.0);
            assert!(on < 1e-15, "{file} {direction}: {on}");
            // midway between two of the outline's directions a polygon's support departs from
            // the curve by about the sag of the largest radius of curvature ρ = h + h″ over
            // the step δ, ρ·δ²/8 (h″ by central differences at δ), and by the tangent slips
            // of its vertices where h′ is estimated at δ
            let delta = 2.0 * PI / 720.0;
            let h = |phi: f64| base + shape.given_lift(phi).unwrap();
            let rho = (0..720)
                .map(|k| {
                    let phi = delta * k as f64;
                    h(phi) + (h(phi + delta) - 2.0 * h(phi) + h(phi - delta)) / (delta * delta)
                })
                .fold(0.0, f64::max);
            let sag = rho * delta * delta / 8.0;
            let between = worst(0.5);
            assert!(
                between <= sag,
                "{file} {direction}: {between} against {sag}"
            );
        }
    }
}

/// Every key a lift file makes meaningless is refused beside it, and a file that is not a
/// lobe's lift, or one the valve would never seat on, is refused naming `lift`.
#[test]
fn wrong_lift_keys_and_files_are_refused_naming_them() {
    let dir = scratch("refused");
    let lobe = |k: usize| {
        let x = (k as f64 - 3600.0) / 600.0;
        if x.abs() < 1.0 {
            0.008 * (1.0 - x * x).powi(3)
        } else {
            0.0
        }
    };
    write_lift(&dir.join("lift.csv"), 7200, lobe);
    write_lift(&dir.join("proud.csv"), 7200, |k| lobe(k) + 0.0005);
    write_lift(&dir.join("flat.csv"), 7200, |_| 0.0);
    std::fs::write(
        dir.join("short.csv"),
        "crank_deg,lift_m,effective_radius_m\n0,0,0\n",
    )
    .unwrap();
    let refused = |keys: &str, key: &str, needle: &str| {
        let e = parse_in(&dir, &builtin_with_cams(keys)).unwrap_err();
        assert!(
            e.contains(key) && e.contains(needle) && !e.contains('\n'),
            "{keys}: {e}"
        );
    };
    let l = "lift = \"lift.csv\"";
    assert!(parse_in(&dir, &builtin_with_cams(l)).is_ok());
    for (extra, key) in [
        ("profile = \"lobe.txt\"", "profile"),
        ("base_diameter_m = 0.035", "base_diameter_m"),
        ("max_lift_m = 0.008", "max_lift_m"),
        ("opening_deg = 70.0", "opening_deg"),
        ("closing_deg = 70.0", "closing_deg"),
        ("dwell_deg = 1.0", "dwell_deg"),
        ("smoothing = 1.0", "smoothing"),
        ("resample = 720", "resample"),
        ("smooth_half_span = 4", "smooth_half_span"),
        ("smooth_degree = 2", "smooth_degree"),
        ("smooth_passes = 1", "smooth_passes"),
        ("follower = \"roller\"\nroller_radius_m = 0.01", "follower"),
    ] {
        refused(
            &format!("{l}\n{extra}"),
            &format!("cams.intake.{key}"),
            "does not apply beside lift = \"lift.csv\": a lift file is the follower's lift itself",
        );
    }
    // a roller's radius alone is refused before (it needs a roller)
    refused(
        &format!("{l}\nroller_radius_m = 0.01"),
        "cams.intake.roller_radius_m",
        "needs follower",
    );
    refused(
        "lift = \"absent.csv\"",
        "cams.intake.lift",
        "absent.csv: cannot read the lift file",
    );
    refused(
        "lift = \"short.csv\"",
        "cams.intake.lift",
        "1 points do not describe a lift curve",
    );
    refused(
        "lift = \"flat.csv\"",
        "cams.intake.lift",
        "flat.csv: the lift never rises and falls back through half its peak",
    );
    // 0.5 mm proud everywhere, past the 0.2 mm clearance
    refused(
        "lift = \"proud.csv\"",
        "cams.intake.lift",
        "proud.csv: the lift is never below 0.5000 mm, more than the 0.0002 m clearance: the valve would never seat",
    );
    // the clearance and valve-head checks on the curve's own 8 mm
    let e = parse_in(
        &dir,
        &builtin_with_cams(l).replace("clearance_m = 0.0002", "clearance_m = 0.0081"),
    )
    .unwrap_err();
    assert!(
        e.contains("cams.intake.clearance_m") && e.contains("below the lobe's lift (0.008"),
        "{e}"
    );
    let e = parse_in(
        &dir,
        &builtin_with_cams(&format!("{l}\nrocker_ratio = 4.0")),
    )
    .unwrap_err();
    assert!(
        e.contains("cams.intake.lift") && e.contains("more than the 0.03 m valve head is wide"),
        "{e}"
    );
}

/// The centreline of an asymmetric lift: its half-lift crossings, found on the valvetrain's
/// lift curve, sit equally either side of peak_crank_deg — to 1e-5° (measured 4.7e-6°): the
/// engine finds them on the file's straight-line curve, this test on the valvetrain's
/// samples of it, which are the file's read between its samples.
#[test]
fn an_asymmetric_lift_is_centred_on_its_half_lift_crossings() {
    let dir = scratch("asymmetric");
    // a fast opening (300 samples, 30°) and a slow closing (900 samples, 90°), its peak at
    // sample 2000
    let lift = |k: usize| {
        let d = k as f64 - 2000.0;
        let x = if d < 0.0 { d / 300.0 } else { d / 900.0 };
        if x.abs() < 1.0 {
            0.009 * (1.0 - x * x).powi(2)
        } else {
            0.0
        }
    };
    write_lift(&dir.join("lift.csv"), 7200, lift);
    let file = parse_in(&dir, &builtin_with_cams("lift = \"lift.csv\"")).unwrap();
    let v = vengine::valvetrain::valvetrain(&file, "the test").unwrap();
    let peak = file.intake_cam.as_ref().unwrap().peak_angle.to_degrees();
    let at = |deg: f64| v.intake.curve.at((deg - peak).to_radians()) - 0.0045;
    // walk out from the peak to the half-lift crossings, then bisect
    let cross = |direction: f64| {
        let mut inner = peak + direction * 20.0;
        let mut outer = inner;
        while at(outer) > 0.0 {
            inner = outer;
            outer += direction * 0.1;
        }
        for _ in 0..60 {
            let mid = 0.5 * (inner + outer);
            if at(mid) > 0.0 {
                inner = mid;
            } else {
                outer = mid;
            }
        }
        0.5 * (inner + outer)
    };
    let (opening, closing) = (cross(-1.0), cross(1.0));
    assert!(
        ((peak - opening) - (closing - peak)).abs() < 1e-5,
        "{opening}° and {closing}° about {peak}°"
    );
    // and the curve is the file's: the peak 9 mm, (1 − x²)² of the half-widths 30° and 90°
    // (the half-lift crossings at 1 − 1/√2 of them: 8.79° before and 26.36° after the peak)
    let half_width = |w: f64| w * (1.0 - 0.5f64.sqrt()).sqrt();
    assert!(((closing - opening) - (half_width(30.0) + half_width(90.0))).abs() < 1e-3);
}

/// The sample engine on `cam solve`'s lift of the measured lobe (`--base-diameter-m 0.035`, the
/// same preparation) runs the measured-cams engine's valvetrain: every valve lift within twice
/// the file's straight-line interpolation error, max|L″|·h²/8 at its 0.5° step (L″ its own
/// acceleration column) — once in the lift itself, once through the centreline found between
/// its samples (measured 2026-12-24: 2.3e-6 m at 0.1° steps against the bound's 2.7e-6 m).
#[test]
fn the_lift_file_sample_runs_the_measured_cams_valvetrain() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let load = |name: &str| {
        let file = EngineFile::load(&root.join("examples/engines").join(name)).unwrap();
        vengine::valvetrain::valvetrain(&file, "the test").unwrap()
    };
    let lifts = load("appendix-a-lift-files.toml");
    let profiles = load("appendix-a-measured-cams.toml");
    let columns = vengine::logs::read_csv_columns(
        &root.join("examples/cams/measured-lobe-lift.csv"),
        &["acceleration_m_rad2"],
    )
    .unwrap();
    let largest = columns[0].iter().fold(0.0f64, |m, a| m.max(a.abs()));
    let bound = 2.0 * largest * 0.5f64.to_radians().powi(2) / 8.0;
    let mut worst: f64 = 0.0;
    for k in 0..7200 {
        let theta = 4.0 * PI * k as f64 / 7200.0;
        for (a, b) in [
            (&lifts.intake, &profiles.intake),
            (&lifts.exhaust, &profiles.exhaust),
        ] {
            worst = worst.max((a.lift(theta, 300.0) - b.lift(theta, 300.0)).abs());
        }
    }
    assert!(worst < bound, "{worst} against {bound}");
}

/// A lift curve the fuzzing found (fuzz/fuzz_targets/lift_file.rs; its samples of the 8.66 mm
/// scale, 241 over the cycle): one of its Runge–Kutta stages took a cylinder's mass through
/// zero, where the burned mass was clamped into [0, a negative mass] and the run panicked
/// ("min > max") instead of cutting the step. Fired by the fuzz target's own
/// `fire_one_cycle` (four cylinders behind a 1.8 L manifold, 3000 rpm, 72 steps, 1e-3), it
/// runs and passes its checks or refuses in one line.
#[test]
fn a_stage_through_zero_mass_cuts_the_step_instead_of_panicking() {
    const SAMPLES: [u16; 241] = [
        64318, 64284, 64258, 64192, 64087, 63945, 63789, 63622, 63419, 63178, 62898, 62576, 62208,
        61794, 61333, 60828, 60285, 59705, 59086, 58425, 57724, 56987, 56217, 55406, 54553, 53706,
        11462, 16066, 11709, 64185, 42677, 11696, 36779, 53414, 65442, 6301, 7576, 8339, 3725,
        58760, 46211, 27774, 2168, 34930, 60525, 12647, 22625, 25435, 25685, 40527, 55370, 5444,
        15934, 20793, 22834, 28460, 41511, 4641, 38172, 2326, 31761, 28940, 52744, 46341, 60932,
        1026, 33025, 41216, 55040, 22016, 6656, 11520, 16128, 16640, 12800, 1280, 11008, 13568,
        12288, 20992, 23040, 18432, 14848, 27904, 33024, 29952, 18688, 14592, 4096, 0, 768, 0, 0,
        0, 0, 0, 0, 5888, 5120, 0, 0, 0, 0, 0, 0, 0, 0, 1280, 5376, 1792, 0, 0, 0, 0, 0, 0, 0, 768,
        1024, 0, 0, 0, 7424, 19200, 22784, 18176, 7168, 0, 8960, 25088, 35328, 37888, 32256, 18944,
        0, 0, 0, 0, 0, 0, 0, 65023, 65535, 0, 0, 0, 0, 50, 99, 153, 177, 171, 134, 86, 74, 45, 44,
        34, 35, 20, 0, 0, 0, 6, 105, 414, 786, 1166, 1529, 2312, 3309, 4505, 5898, 7280, 8717,
        10201, 11676, 14643, 17500, 7134, 16037, 19090, 20627, 22146, 23644, 25122, 26587, 28051,
        29511, 30955, 32380, 33782, 35165, 36537, 37889, 39208, 40491, 41740, 42953, 44131, 45279,
        46413, 47531, 48623, 49691, 50729, 51730, 52691, 53611, 54491, 55338, 56161, 56955, 57708,
        0, 0, 0, 50, 99, 153, 131, 62258, 62651, 63004, 63315, 63489, 0, 0, 2, 30813, 63802, 63980,
        64119, 64224, 64295, 30583, 30583, 30583, 30583, 10491, 18171,
    ];
    let dir = scratch("zero-mass-stage");
    let path = dir.join("fuzzed-lift.csv");
    let scale = 1e-3 * 10f64.powf((f64::from(158u8) - 128.0) / 32.0);
    write_lift(&path, SAMPLES.len(), |k| {
        scale * f64::from(SAMPLES[k]) / 65535.0
    });
    let text = include_str!("../examples/engines/appendix-a-lift-files.toml").replacen(
        "lift = \"../cams/measured-lobe-lift.csv\"",
        &format!("lift = {:?}", path.display().to_string()),
        1,
    );
    let file = EngineFile::parse(&text, "examples/engines/fuzzed.toml").unwrap();
    // the fuzz target's own run and checks (balances, finite figures, the burn's end)
    cycle_checks::fire_one_cycle(&file, false);
}
