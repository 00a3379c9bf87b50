//! Lobe profiles and followers in the engine file (`[cams.*] profile = "FILE"`, `follower =
//! "roller"`): the same valvetrain as the designed lobe they were written from, timed by their
//! centreline, the roller's contact, and every wrong key or file refused with the key and the
//! reason.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use vengine::analytic::{CamLobe, ValveSet};
use vengine::engine_file::{EngineFile, LobeShape, BUILTIN_ENGINE_TOML};

#[path = "support/cams.rs"]
mod cams;
use cams::{builtin_with_cams, parse_in};

/// A fresh directory for one test's files.
fn scratch(test: &str) -> PathBuf {
    cams::scratch("cam-profiles", test)
}

/// A designed lobe's profile in `cam solve`'s format (degrees, mm), to 15 significant digits.
fn write_profile(path: &Path, lobe: &CamLobe, points: usize) {
    let mut text = String::from("cam_deg,radius_mm\n");
    for (a, r) in lobe.profile(points) {
        text.push_str(&format!("{:.12},{:.12}\n", a.to_degrees(), r * 1e3));
    }
    std::fs::write(path, text).unwrap();
}

/// The built-in engine's lobe (both camshafts carry it).
fn builtin_lobe() -> CamLobe {
    match &EngineFile::builtin().intake_cam.unwrap().shape {
        LobeShape::Designed(lobe) => *lobe,
        other => panic!("the built-in lobe is designed: {other:?}"),
    }
}

fn valve_sets(file: &EngineFile) -> (ValveSet, ValveSet) {
    let v = vengine::valvetrain::valvetrain(file, "the test").unwrap();
    (v.intake, v.exhaust)
}

/// The designed lobe written out at the engine's own 3600 points and read back as a profile
/// gives the designed lobe's valvetrain: the profile is symmetric about its nose, so its
/// centreline is the nose, and the same points go to parry. Read at every 0.1° and at two
/// speeds (the phasing and rocker maps act alike on both).
#[test]
fn a_profile_of_the_designed_lobe_gives_the_designed_valvetrain() {
    let dir = scratch("designed");
    write_profile(&dir.join("lobe.txt"), &builtin_lobe(), 3600);
    let file = parse_in(&dir, &builtin_with_cams("profile = \"lobe.txt\"")).unwrap();
    assert!(matches!(
        file.intake_cam.as_ref().unwrap().shape,
        LobeShape::Profile { .. }
    ));
    let (intake, exhaust) = valve_sets(&file);
    let (designed_intake, designed_exhaust) = valve_sets(&EngineFile::builtin());
    let mut worst: f64 = 0.0;
    for k in 0..7200 {
        let angle = (k as f64 * 0.1).to_radians();
        for speed in [1000.0 * PI / 30.0, 6000.0 * PI / 30.0] {
            worst = worst
                .max((intake.lift(angle, speed) - designed_intake.lift(angle, speed)).abs())
                .max((exhaust.lift(angle, speed) - designed_exhaust.lift(angle, speed)).abs());
        }
    }
    // the file's 12 decimals of a millimetre, and the centreline's bisection (to rounding) on
    // a flank of 1.2e-2 m/rad: 1e-15 m each (measured: 4.8e-16 m at worst)
    assert!(worst < 1e-14, "{worst:e} m");
    // and the lift is there: the nose at 470° crank, 8.3 mm less the clearance
    let nose = designed_intake.lift(470f64.to_radians(), 300.0);
    assert!((nose - (0.0085 - 0.0002)).abs() < 1e-6, "{nose}");
}

/// `follower = "roller"` drives the lobe with vengine_multibody's roller solver: the engine's
/// lift curve is that solver's contact, sample by sample (0.1° of crank, cam angle = crank
/// angle / 2), and not the flat face's.
#[test]
fn a_roller_follower_in_the_engine_file_is_the_roller_contact() {
    use vengine::multibody::cam::{FlatFollowerSolver, RollerFollowerSolver};
    let file = EngineFile::parse(
        &BUILTIN_ENGINE_TOML.replace(
            "peak_crank_deg = 470.0",
            "peak_crank_deg = 470.0\nfollower = \"roller\"\nroller_radius_m = 0.01",
        ),
        "roller.toml",
    )
    .unwrap();
    let (intake, _) = valve_sets(&file);
    let lobe = builtin_lobe();
    let roller = RollerFollowerSolver::new(&lobe.profile(3600), 0.01, 0.0175, true).unwrap();
    let flat = FlatFollowerSolver::new(&lobe.profile(3600), 0.0175, true).unwrap();
    let mut apart: f64 = 0.0;
    for k in 0..7200 {
        let crank = (k as f64 * 0.1).to_radians();
        let expected = roller.contact(0.5 * crank).lift.max(0.0);
        let got = intake.curve.at(crank);
        assert!(
            (got - expected).abs() < 1e-15,
            "{k}: {got} against {expected}"
        );
        apart = apart.max((got - flat.contact(0.5 * crank).lift.max(0.0)).abs());
    }
    assert!(apart > 1e-4, "{apart}");
}

/// The crank angles (rad) where a valve set's lift crosses `level` on its way up and down,
/// scanned at 0.01° and refined by bisection.
fn crossings(set: &ValveSet, level: f64) -> (f64, f64) {
    let lift = |deg: f64| set.lift(deg.to_radians(), 300.0);
    let refine = |mut below: f64, mut above: f64| {
        for _ in 0..50 {
            let mid = 0.5 * (below + above);
            if lift(mid) < level {
                below = mid;
            } else {
                above = mid;
            }
        }
        0.5 * (below + above)
    };
    let (mut up, mut down) = (None, None);
    for k in 0..72_000 {
        let (a, b) = (k as f64 * 0.01, (k + 1) as f64 * 0.01);
        match (lift(a) < level, lift(b) < level) {
            (true, false) => up = Some(refine(a, b)),
            (false, true) => down = Some(refine(b, a)),
            _ => {}
        }
    }
    (up.unwrap().to_radians(), down.unwrap().to_radians())
}

/// An asymmetric lobe (80 cam degrees up, 55 down) as a profile: the valve's lift at half its
/// peak is crossed equally either side of `peak_crank_deg`; turning the cam the other way
/// mirrors the lift curve about that angle (the ramps swap); and the nose is not at the
/// centreline.
#[test]
fn an_asymmetric_profile_is_timed_by_its_centreline() {
    let dir = scratch("asymmetric");
    let lobe = CamLobe {
        base_diameter: 0.035,
        max_lift: 0.009,
        opening_duration: 80f64.to_radians(),
        closing_duration: 55f64.to_radians(),
        nose_dwell: 0.0,
        smoothing: 2.0,
    }
    .validated()
    .unwrap();
    write_profile(&dir.join("lobe.txt"), &lobe, 7200);
    let mut sets = Vec::new();
    for (direction, follower) in [
        ("ccw", ""),
        ("cw", ""),
        ("ccw", "\nfollower = \"roller\"\nroller_radius_m = 0.008"),
    ] {
        let file = parse_in(
            &dir,
            &builtin_with_cams(&format!(
                "profile = \"lobe.txt\"\ndirection = \"{direction}\"{follower}"
            ))
            .replace("clearance_m = 0.00025", "clearance_m = 0.0")
            .replace("clearance_m = 0.0002", "clearance_m = 0.0"),
        )
        .unwrap();
        let (intake, _) = valve_sets(&file);
        let (up, down) = crossings(&intake, 0.0045);
        let centre = 0.5 * (up + down);
        // 470° by construction, to the lift curve's 0.1° samples (linear between them): a
        // flank's curvature moves each crossing by under 1e-5°, alike on both sides
        assert!(
            (centre.to_degrees() - 470.0).abs() < 1e-4,
            "{direction}{follower}: centreline at {}°",
            centre.to_degrees()
        );
        sets.push((intake, up, down));
    }
    // the roller's event is not the flat face's: a roller rides into the flanks' curvature, so
    // its half-lift crossings lie elsewhere (its centring is its own)
    assert!(
        (sets[2].1 - sets[0].1).abs() > 1e-3,
        "{} {}",
        sets[2].1,
        sets[0].1
    );
    let ((ccw, ccw_up, ccw_down), (cw, cw_up, cw_down)) = (&sets[0], &sets[1]);
    // the other sense of rotation runs the lobe backwards: each flank's half-lift crossing
    // mirrored about the centreline
    let centre = 470f64.to_radians();
    assert!(((centre - ccw_up) - (cw_down - centre)).abs() < 1e-6);
    assert!(((ccw_down - centre) - (centre - cw_up)).abs() < 1e-6);
    for k in 0..400 {
        let x = (k as f64 * 0.5).to_radians();
        let (a, b) = (ccw.lift(centre + x, 300.0), cw.lift(centre - x, 300.0));
        assert!((a - b).abs() < 2e-9, "{}°: {a} against {b}", x.to_degrees());
    }
    // the lobe is asymmetric about its centreline, 100° either side (else the checks above
    // would hold for the nose too)
    let d = 100f64.to_radians();
    let (before, after) = (ccw.lift(centre - d, 300.0), ccw.lift(centre + d, 300.0));
    assert!((before - after).abs() > 1e-4, "{before} against {after}"); // 0.31 mm measured
}

/// The largest difference of two engine files' valve lifts (m), both valve sets, every 0.1°.
fn worst_lift_difference(a: &EngineFile, b: &EngineFile) -> f64 {
    let ((ai, ae), (bi, be)) = (valve_sets(a), valve_sets(b));
    (0..7200)
        .map(|k| {
            let angle = (k as f64 * 0.1).to_radians();
            (ai.lift(angle, 300.0) - bi.lift(angle, 300.0))
                .abs()
                .max((ae.lift(angle, 300.0) - be.lift(angle, 300.0)).abs())
        })
        .fold(0.0, f64::max)
}

/// The sample engine with measured cams (examples/engines/appendix-a-measured-cams.toml: the
/// built-in lobe read on a dial indicator at 1° steps to 0.01 mm, the readings taken 0.05° late
/// with noise of three uniform draws, up to ±0.06 mm, examples/measured_profile.rs) against
/// the built-in engine's designed lobes. Resampled alone (PCHIP through the readings, no
/// overshoot), its lift stays within the readings' own largest error, 0.065 mm (the noise
/// and half the 0.01 mm resolution); smoothed as the sample is, within half of that and
/// closer than unsmoothed (measured: 0.050 mm resampled alone, 0.026 mm smoothed).
#[test]
fn the_measured_cams_sample_is_close_to_the_designed_lobe() {
    let sample = "examples/engines/appendix-a-measured-cams.toml";
    let smoothed = EngineFile::load(sample.as_ref()).unwrap_or_else(|e| panic!("{e}"));
    let lobe = std::fs::canonicalize("examples/cams/measured-lobe.txt").unwrap();
    let text = std::fs::read_to_string(sample)
        .unwrap()
        .replace("smooth_half_span = 40\n", "")
        .replace("../cams/measured-lobe.txt", &lobe.display().to_string());
    let resampled = parse_in(&scratch("resampled"), &text).unwrap();
    let builtin = EngineFile::builtin();
    let (raw, fine) = (
        worst_lift_difference(&resampled, &builtin),
        worst_lift_difference(&smoothed, &builtin),
    );
    assert!(raw < 6.5e-5, "resampled alone: {raw:e} m");
    assert!(
        fine < 0.5 * 6.5e-5 && fine < raw,
        "smoothed: {fine:e} m, resampled alone {raw:e} m"
    );
}

fn refused(dir: &Path, cams: &str, key: &str, needle: &str) {
    let e = parse_in(dir, &builtin_with_cams(cams)).unwrap_err();
    assert!(
        e.contains(key) && e.contains(needle) && !e.contains('\n'),
        "{e}"
    );
}

#[test]
fn wrong_profile_keys_and_files_are_refused_naming_them() {
    let dir = scratch("refused");
    write_profile(&dir.join("lobe.txt"), &builtin_lobe(), 360);
    std::fs::write(dir.join("three.txt"), "0 20\n120 21\n240 20\n").unwrap();
    std::fs::write(dir.join("text.txt"), "0 20\n1 twenty\n").unwrap();
    let p = "profile = \"lobe.txt\"";
    // a design beside the profile, or half a design
    refused(
        &dir,
        &format!("{p}\nmax_lift_m = 0.0085"),
        "cams.intake.max_lift_m",
        "not both",
    );
    refused(
        &dir,
        "base_diameter_m = 0.035\nopening_deg = 70.0\nclosing_deg = 70.0",
        "cams.intake.max_lift_m",
        "missing",
    );
    // preparation keys without a profile, or smoothing settings without a span
    refused(
        &dir,
        "resample = 3600\nbase_diameter_m = 0.035\nmax_lift_m = 0.0085\nopening_deg = 70.0\nclosing_deg = 70.0",
        "cams.intake.resample",
        "needs profile",
    );
    refused(
        &dir,
        &format!("{p}\nsmooth_degree = 3"),
        "cams.intake.smooth_degree",
        "smooth_half_span",
    );
    // the files
    refused(
        &dir,
        "profile = \"absent.txt\"",
        "cams.intake.profile",
        "absent.txt: cannot read the profile",
    );
    // a device that never ends: read to the limit, not until memory runs out
    if Path::new("/dev/zero").exists() {
        refused(
            &dir,
            "profile = \"/dev/zero\"",
            "cams.intake.profile",
            "/dev/zero: cannot read the profile: longer than 64 MiB",
        );
    }
    refused(
        &dir,
        "profile = \"three.txt\"",
        "cams.intake.profile",
        "3 points do not describe a lobe",
    );
    refused(
        &dir,
        "profile = \"text.txt\"",
        "cams.intake.profile",
        "line 2: the radius \"twenty\" is not a finite number",
    );
    // the preparation's own bounds
    refused(
        &dir,
        &format!("{p}\nresample = 4"),
        "cams.intake.resample",
        "4: must be between 8 and 1 000 000 points",
    );
    // the smoothing window at most a quarter of the 360 points (89 samples, 44 a side)
    refused(
        &dir,
        &format!("{p}\nsmooth_half_span = 400"),
        "cams.intake.smooth_half_span",
        "400: a window of 801 samples is more than a quarter of the profile's 360 (at most 44 samples a side)",
    );
    refused(
        &dir,
        &format!("{p}\nsmooth_half_span = 45"),
        "cams.intake.smooth_half_span",
        "a window of 91 samples",
    );
    assert!(parse_in(
        &dir,
        &builtin_with_cams(&format!("{p}\nsmooth_half_span = 44"))
    )
    .is_ok());
    // the degree below the window's 2·half span + 1 samples, named as the degree's fault
    refused(
        &dir,
        &format!("{p}\nsmooth_half_span = 10\nsmooth_degree = 30"),
        "cams.intake.smooth_degree",
        "30: a polynomial of degree 30 needs a window of more than 31 samples (smooth half span 10 gives 21)",
    );
    refused(
        &dir,
        &format!("{p}\nsmooth_half_span = 10\nsmooth_degree = 20"),
        "cams.intake.smooth_degree",
        "needs a window of more than 21 samples",
    );
    let top = format!("{p}\nsmooth_half_span = 10\nsmooth_degree = 19");
    assert!(parse_in(&dir, &builtin_with_cams(&top)).is_ok());
    // passes from 1 to 100
    for passes in [0, 101] {
        refused(
            &dir,
            &format!("{p}\nsmooth_half_span = 3\nsmooth_passes = {passes}"),
            "cams.intake.smooth_passes",
            &format!("{passes}: must be between 1 and 100 passes"),
        );
    }
    for passes in [1, 100] {
        let keys = format!("{p}\nsmooth_half_span = 3\nsmooth_passes = {passes}");
        assert!(
            parse_in(&dir, &builtin_with_cams(&keys)).is_ok(),
            "{passes}"
        );
    }
    // the base circle: a diameter, and one the valve seats on (the profile's smallest radius,
    // 17.5 mm, at most the 0.2 mm clearance above it)
    for bad in ["-0.035", "0"] {
        refused(
            &dir,
            &format!("{p}\nbase_diameter_m = {bad}"),
            "cams.intake.base_diameter_m",
            &format!("{bad}: must be a positive diameter"),
        );
    }
    refused(
        &dir,
        &format!("{p}\nbase_diameter_m = 0.0345"),
        "cams.intake.base_diameter_m",
        "is 0.2500 mm above the base circle, more than the 0.0002 m clearance: the valve would never seat",
    );
    let seated = parse_in(
        &dir,
        &builtin_with_cams(&format!("{p}\nbase_diameter_m = 0.0347")),
    )
    .unwrap();
    assert_eq!(seated.intake_cam.unwrap().shape.base_radius(), 0.01735);
    // a base that is not round: the whole reading 0.4 mm proud of the 17.5 mm base circle but
    // for one point opposite the nose that touches it. The smallest radius is on the base
    // circle, but the follower bridges the dent, resting on its neighbours 1° either side: a
    // flat face at 17.9·cos 1° − 17.5 = 0.3973 mm, a 12 mm roller (its centre 12 mm from
    // both) at 17.9·cos 1° + √(12² − (17.9·sin 1°)²) − 29.5 = 0.3932 mm. With 0.2 mm of
    // clearance the valve never seats
    let dented: String = builtin_lobe()
        .profile(360)
        .iter()
        .enumerate()
        .map(|(k, (a, r))| {
            let r = if k == 180 { *r } else { r + 0.0004 };
            format!("{} {}\n", a.to_degrees(), r * 1e3)
        })
        .collect();
    std::fs::write(dir.join("dented.txt"), dented).unwrap();
    let dent = "profile = \"dented.txt\"\nbase_diameter_m = 0.035";
    for (follower, rests) in [
        ("", "0.3973"),
        ("\nfollower = \"roller\"\nroller_radius_m = 0.012", "0.3932"),
    ] {
        let e = parse_in(&dir, &builtin_with_cams(&format!("{dent}{follower}"))).unwrap_err();
        assert!(
            e.contains("cams.intake.profile")
                && e.contains(&format!(
                    "dented.txt: the follower rests {rests} mm above the base circle"
                ))
                && e.contains("more than the 0.0002 m clearance: the valve would never seat"),
            "{follower}: {e}"
        );
    }
    // with the clearance to take it up, it seats
    let taken_up = builtin_with_cams(dent).replace("clearance_m = 0.0002", "clearance_m = 0.0004");
    assert!(parse_in(&dir, &taken_up).is_ok());
    // the clearance against the profile's own lift (8.5 mm)
    let e = parse_in(
        &dir,
        &builtin_with_cams(p).replace("clearance_m = 0.0002", "clearance_m = 0.009"),
    )
    .unwrap_err();
    assert!(
        e.contains("cams.intake.clearance_m") && e.contains("below the lobe's lift (0.0085"),
        "{e}"
    );
    // a profile in micrometres read as millimetres: a valve lifted metres
    let lobe = builtin_lobe();
    let micrometres: String = lobe
        .profile(360)
        .iter()
        .map(|(a, r)| format!("{} {}\n", a.to_degrees(), r * 1e6))
        .collect();
    std::fs::write(dir.join("micrometres.txt"), micrometres).unwrap();
    refused(
        &dir,
        "profile = \"micrometres.txt\"",
        "cams.intake.profile",
        "more than the 0.03 m valve head is wide",
    );
    // the follower: a roller needs a radius, a flat face has none
    refused(
        &dir,
        &format!("{p}\nfollower = \"roller\""),
        "cams.intake.roller_radius_m",
        "missing: follower = \"roller\" needs the roller's radius",
    );
    refused(
        &dir,
        &format!("{p}\nroller_radius_m = 0.01"),
        "cams.intake.roller_radius_m",
        "needs follower = \"roller\"",
    );
    refused(
        &dir,
        &format!("{p}\nfollower = \"roller\"\nroller_radius_m = -0.01"),
        "cams.intake.roller_radius_m",
        "-0.01: must be a positive radius",
    );
    let e = parse_in(
        &dir,
        &builtin_with_cams(&format!("{p}\nfollower = \"tappet\"")),
    )
    .unwrap_err();
    assert!(
        e.contains("unknown variant `tappet`, expected `flat` or `roller`"),
        "{e}"
    );
    // a sense of rotation that is neither
    let e = parse_in(
        &dir,
        &builtin_with_cams(&format!("{p}\ndirection = \"left\"")),
    )
    .unwrap_err();
    assert!(
        e.contains("unknown variant `left`, expected `ccw` or `cw`"),
        "{e}"
    );
}

mod any_profile {
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::FileFailurePersistence;

    fn config() -> ProptestConfig {
        ProptestConfig {
            cases: 24,
            failure_persistence: Some(Box::new(FileFailurePersistence::Direct(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/proptest-regressions/cam-profiles.txt"
            )))),
            ..ProptestConfig::default()
        }
    }

    proptest! {
        #![proptest_config(config())]

        /// Any lobe profile — a designed lobe of any proportions with reading noise and spikes,
        /// at any resolution — with any preparation, base circle, clearance and follower (flat,
        /// or a roller of 2–20 mm), named from the
        /// built-in engine: either refused with one line naming a `[cams.*]` key, or a
        /// valvetrain whose every lift is finite, seated or open, never past the valve head's
        /// diameter, and whose follower reaches half its peak equally either side of
        /// `peak_crank_deg` (470°).
        #[test]
        fn any_profile_is_refused_or_a_sound_valvetrain(
            max_lift in 0.002f64..0.03,
            opening_deg in 30.0f64..110.0,
            closing_deg in 30.0f64..110.0,
            points in 36usize..2000,
            noise in 0.0f64..2e-4,
            spikes in proptest::collection::vec((0.0f64..1.0, -2e-3f64..2e-3), 0..3),
            resample in proptest::option::of(8usize..5000),
            smooth in proptest::option::of((1usize..60, 1usize..5, 1usize..3)),
            base_offset in proptest::option::of(-3e-4f64..3e-4),
            clearance in 0.0f64..5e-4,
            roller in proptest::option::of(0.002f64..0.02),
            seed in any::<u64>(),
        ) {
            let lobe = CamLobe {
                base_diameter: 0.035,
                max_lift,
                opening_duration: opening_deg.to_radians(),
                closing_duration: closing_deg.to_radians(),
                nose_dwell: 0.0,
                smoothing: 2.0,
            }
            .validated();
            prop_assume!(lobe.is_ok());
            let lobe = lobe.unwrap();
            let mut state = seed | 1;
            let mut uniform = || {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f64 / (1u64 << 53) as f64
            };
            let mut profile = lobe.profile(points);
            for p in profile.iter_mut() {
                p.1 += noise * (2.0 * uniform() - 1.0);
            }
            for (at, height) in &spikes {
                let k = ((at * points as f64) as usize).min(points - 1);
                profile[k].1 = (profile[k].1 + height).max(1e-3);
            }
            let dir = scratch(&format!("any-{seed}"));
            let text: String = profile
                .iter()
                .map(|(a, r)| format!("{} {}\n", a.to_degrees(), r * 1e3))
                .collect();
            std::fs::write(dir.join("lobe.txt"), text).unwrap();
            let mut keys = String::from("profile = \"lobe.txt\"");
            if let Some(n) = resample {
                keys.push_str(&format!("\nresample = {n}"));
            }
            if let Some((span, degree, passes)) = smooth {
                keys.push_str(&format!(
                    "\nsmooth_half_span = {span}\nsmooth_degree = {degree}\nsmooth_passes = {passes}"
                ));
            }
            if let Some(r) = roller {
                keys.push_str(&format!("\nfollower = \"roller\"\nroller_radius_m = {r}"));
            }
            if let Some(offset) = base_offset {
                keys.push_str(&format!("\nbase_diameter_m = {}", 0.035 + 2.0 * offset));
            }
            let text = builtin_with_cams(&keys)
                .replace("clearance_m = 0.00025", &format!("clearance_m = {clearance}"))
                .replace("clearance_m = 0.0002", &format!("clearance_m = {clearance}"));
            match parse_in(&dir, &text) {
                Err(e) => {
                    prop_assert!(!e.contains('\n'), "{e}");
                    prop_assert!(e.contains(": cams."), "{e}");
                }
                Ok(file) => {
                    let (intake, exhaust) = valve_sets(&file);
                    for set in [&intake, &exhaust] {
                        let head = set.valve.geometry().head_diameter;
                        for k in 0..1440 {
                            let lift = set.lift((k as f64 * 0.5).to_radians(), 300.0);
                            prop_assert!(lift.is_finite() && (0.0..=head).contains(&lift), "{k}: {lift}");
                        }
                    }
                    // the follower's own lift, clearance and rocker aside
                    let follower = |deg: f64| {
                        intake.curve.at((deg - 470.0).to_radians())
                    };
                    let peak = (0..7200)
                        .map(|k| follower(k as f64 * 0.1))
                        .fold(f64::NEG_INFINITY, f64::max);
                    // the half-lift crossings nearest 470° either side, on the curve's samples
                    let half = 0.5 * match &file.intake_cam.as_ref().unwrap().shape {
                        LobeShape::Profile { .. } => file.intake_cam.as_ref().unwrap().shape.max_lift(),
                        other => panic!("{other:?}"),
                    };
                    prop_assert!(peak <= 2.0 * half + 1e-12);
                    let walk = |sign: f64| {
                        (0..7200)
                            .map(|k| 470.0 + sign * k as f64 * 0.1)
                            .find(|&deg| follower(deg) < half)
                            .unwrap()
                    };
                    let (before, after) = (walk(-1.0), walk(1.0));
                    // both found within 0.1° of the true crossings (the scan's step), and
                    // the centring to the lift curve's 0.1° samples: symmetric to 0.25°
                    prop_assert!(
                        ((470.0 - before) - (after - 470.0)).abs() <= 0.25,
                        "half lift {before}° and {after}°"
                    );
                }
            }
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
}
