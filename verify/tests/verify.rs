//! The rapier model against the analytic equations: the project's targets on the thesis'
//! mechanisms, a hand-written URDF, runs that must fail, and random engines.

use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use vengine_analytic::{CrankGeometry, Cranktrain, Engine, MassProperties, Mechanism, Strokes};
use vengine_urdf::{load_cranktrain, write_cranktrain, CranktrainUrdf};
use vengine_verify::{verify, verify_observed, Phase, Report, Settings, VerifyError};

fn train(geometry: CrankGeometry, order: &[i64], masses: MassProperties) -> Cranktrain {
    let e =
        Engine::from_firing_order(Mechanism::new(geometry).unwrap(), Strokes::Four, order).unwrap();
    Cranktrain::new(e, masses).unwrap()
}

fn table_4_1_geometry() -> CrankGeometry {
    CrankGeometry {
        crank_radius: 0.027,
        rod_length: 0.13,
        crank_offset: 0.0,
        pin_offset: 0.005,
        bore: 0.072,
        compression_ratio: 10.0,
        rod_cg_from_big_end: 0.04,
    }
}

fn table_4_1_masses() -> MassProperties {
    MassProperties {
        piston_mass: 0.3,
        rod_mass: 0.4,
        rod_inertia: 1.5e-3,
        crankshaft_inertia: 0.08,
    }
}

/// The rapier model of `train`, through the URDF vengine writes for it.
fn model_of(train: &Cranktrain) -> vengine_multibody::cranktrain::CranktrainModel {
    load_cranktrain(&write_cranktrain(&CranktrainUrdf {
        name: "test",
        cranktrain: train,
    }))
    .unwrap()
}

fn run(train: &Cranktrain, urdf: Option<&str>, settings: &Settings) -> Result<Report, VerifyError> {
    let mut model = match urdf {
        Some(text) => load_cranktrain(text).unwrap(),
        None => model_of(train),
    };
    verify(train, &mut model, settings)
}

fn show(report: &Report) -> String {
    report
        .quantities
        .iter()
        .map(|q| {
            format!(
                "{} {:.3e}/{:.0e} {}",
                q.name,
                q.max_rel_error,
                q.tolerance,
                q.passed()
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

fn quantity<'a>(report: &'a Report, name: &str) -> &'a vengine_verify::Quantity {
    report.quantities.iter().find(|q| q.name == name).unwrap()
}

/// The thesis' ADAMS validation case (Table 4.1, 9000 rpm): every quantity within 1e-4 of its
/// peak, the drive torque included, positions within 1e-7 of the stroke.
#[test]
fn table_4_1_meets_the_targets() {
    let t = train(table_4_1_geometry(), &[1], table_4_1_masses());
    let report = run(&t, None, &Settings::default()).unwrap();
    assert!(report.passed(), "{}", show(&report));
    assert!(quantity(&report, "drive_torque").max_rel_error < 1e-4);
    assert!(quantity(&report, "piston_x").max_rel_error < 1e-7);
    assert!(report.closure_residual < 1e-7 * 0.054);
}

/// The same mechanism from a URDF written by hand with other frames, signs and zeros.
#[test]
fn the_handwritten_urdf_verifies() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/urdf/table-4-1-handwritten.urdf"
    ))
    .unwrap();
    let t = train(table_4_1_geometry(), &[1], table_4_1_masses());
    let report = run(
        &t,
        Some(&text),
        &Settings {
            revolutions: 1.0,
            ..Settings::default()
        },
    )
    .unwrap();
    assert!(report.passed(), "{}", show(&report));
}

/// Four cylinders, accelerating: the phasing and the J_crank·α part of the drive torque.
#[test]
fn appendix_a_accelerating_verifies() {
    let mut g = table_4_1_geometry();
    g.pin_offset = -0.005;
    let t = train(
        g,
        &[1, 3, 4, 2],
        MassProperties {
            crankshaft_inertia: 1.0,
            ..table_4_1_masses()
        },
    );
    let settings = Settings {
        rpm: 3000.0,
        alpha: 5000.0,
        revolutions: 1.0,
        ..Settings::default()
    };
    let report = run(&t, None, &settings).unwrap();
    assert!(report.passed(), "{}", show(&report));
}

/// Too coarse a step fails: the comparison can fail.
#[test]
fn a_coarse_step_fails() {
    let t = train(table_4_1_geometry(), &[1], table_4_1_masses());
    let report = run(
        &t,
        None,
        &Settings {
            steps_per_revolution: Some(400),
            revolutions: 1.0,
            ..Settings::default()
        },
    )
    .unwrap();
    assert!(!report.passed(), "{}", show(&report));
    assert!(!quantity(&report, "piston_x").passed());
}

/// A wrong analytic side fails where it is wrong: 1% more piston mass shows in the torque and
/// nowhere in the kinematics.
#[test]
fn a_wrong_mass_fails_the_torque_only() {
    let t = train(table_4_1_geometry(), &[1], table_4_1_masses());
    let urdf = write_cranktrain(&CranktrainUrdf {
        name: "x",
        cranktrain: &t,
    });
    let wrong = train(
        table_4_1_geometry(),
        &[1],
        MassProperties {
            piston_mass: 0.303,
            ..table_4_1_masses()
        },
    );
    let report = run(
        &wrong,
        Some(&urdf),
        &Settings {
            revolutions: 1.0,
            ..Settings::default()
        },
    )
    .unwrap();
    assert!(
        !quantity(&report, "drive_torque").passed(),
        "{}",
        show(&report)
    );
    assert!(quantity(&report, "piston_x").passed() && quantity(&report, "rod_omega").passed());
}

/// A URDF of another geometry is refused before running.
#[test]
fn a_mismatched_geometry_is_refused() {
    let t = train(table_4_1_geometry(), &[1], table_4_1_masses());
    let mut other = table_4_1_geometry();
    other.rod_length = 0.14;
    let o = train(other, &[1], table_4_1_masses());
    let urdf = write_cranktrain(&CranktrainUrdf {
        name: "o",
        cranktrain: &o,
    });
    let err = run(&t, Some(&urdf), &Settings::default()).unwrap_err();
    assert!(err.to_string().contains("does not match"), "{err}");
    let four = train(table_4_1_geometry(), &[1, 3, 4, 2], table_4_1_masses());
    let err = run(
        &four,
        Some(&write_cranktrain(&CranktrainUrdf {
            name: "t",
            cranktrain: &t,
        })),
        &Settings::default(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("cylinders"), "{err}");
}

#[test]
fn bad_settings_are_refused() {
    let t = train(table_4_1_geometry(), &[1], table_4_1_masses());
    for s in [
        Settings {
            rpm: 0.0,
            ..Settings::default()
        },
        Settings {
            rpm: f64::NAN,
            ..Settings::default()
        },
        Settings {
            alpha: f64::INFINITY,
            ..Settings::default()
        },
        Settings {
            revolutions: -1.0,
            ..Settings::default()
        },
        Settings {
            steps_per_revolution: Some(10),
            ..Settings::default()
        },
        Settings {
            free_torque: f64::NAN,
            ..Settings::default()
        },
    ] {
        assert!(
            matches!(run(&t, None, &s), Err(VerifyError::Setting { .. })),
            "{s:?}"
        );
    }
}

fn cases() -> u32 {
    let scale = std::env::var("VENGINE_PROPTEST_SCALE")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s > 0.0)
        .unwrap_or(1.0);
    ((3.0 * scale).ceil() as u32).max(1)
}

proptest! {
    // Each case is two simulations: 3 cases by default; VENGINE_PROPTEST_SCALE multiplies it.
    #![proptest_config(ProptestConfig {
        cases: cases(),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(concat!(
            env!("CARGO_MANIFEST_DIR"), "/../proptest-regressions/verify-random-engines.txt")))),
        ..ProptestConfig::default()
    })]

    /// Random geometry (L/K 2.5–6, |O_t| ≤ 0.3 K, L_c anywhere on the rod), masses, speed and
    /// acceleration, one or two cylinders: rapier and the equations agree within the targets.
    #[test]
    fn random_engines_agree(
        k in 0.01f64..0.08, l_over_k in 2.5f64..6.0, offset in -0.3f64..0.3, cg in 0.05f64..0.95,
        piston in 0.05f64..2.0, rod in 0.05f64..2.0, rod_inertia_scale in 0.3f64..1.5,
        crank in 0.02f64..2.0, rpm in 500.0f64..12000.0, alpha in -3000.0f64..3000.0,
        two in any::<bool>(),
    ) {
        let l = k * l_over_k;
        let g = CrankGeometry { crank_radius: k, rod_length: l, crank_offset: 0.0,
            pin_offset: offset * k, bore: 2.5 * k, compression_ratio: 10.0,
            rod_cg_from_big_end: cg * l };
        // a rod's inertia about its centre: of the order of m·L²/12, scaled
        let masses = MassProperties { piston_mass: piston, rod_mass: rod,
            rod_inertia: rod * l * l / 12.0 * rod_inertia_scale, crankshaft_inertia: crank };
        let order: &[i64] = if two { &[1, 2] } else { &[1] };
        let t = train(g, order, masses);
        let report = run(&t, None, &Settings { rpm, alpha, revolutions: 1.0, ..Settings::default() }).unwrap();
        prop_assert!(report.passed(), "{}", show(&report));
    }
}

/// Regression: a free run's applied torque stayed on the crankshaft body in rapier and
/// polluted the next driven run's drive torque (found when the automatic step refinement ran
/// a second attempt on the same model).
#[test]
fn a_model_verifies_twice_in_a_row() {
    let t = train(table_4_1_geometry(), &[1], table_4_1_masses());
    let mut model = model_of(&t);
    let settings = Settings {
        revolutions: 0.5,
        free_torque: 50.0,
        ..Settings::default()
    };
    for _ in 0..2 {
        let report = verify(&t, &mut model, &settings).unwrap();
        assert!(report.passed(), "{}", show(&report));
    }
}

/// An engine of the Table 4.1 mechanism laid out in banks: phases from the pins, banks and
/// firing order, as the engine file does.
fn layout_train(banks_deg: &[f64], pins_deg: &[f64], z: &[f64], order: &[i64]) -> Cranktrain {
    use vengine_analytic::{phases_from_layout, tdc_engine_angles, Placement};
    let banks: Vec<f64> = banks_deg.iter().map(|d| d.to_radians()).collect();
    let pins: Vec<f64> = pins_deg.iter().map(|d| d.to_radians()).collect();
    let phases =
        phases_from_layout(Strokes::Four, &tdc_engine_angles(&banks, &pins), order).unwrap();
    let placements: Vec<Placement> = banks
        .iter()
        .zip(z)
        .map(|(&bank_angle, &axial_position)| Placement {
            bank_angle,
            axial_position,
        })
        .collect();
    let e = Engine::new(
        Mechanism::new(table_4_1_geometry()).unwrap(),
        Strokes::Four,
        phases,
    )
    .unwrap()
    .with_placements(&placements)
    .unwrap();
    Cranktrain::new(e, table_4_1_masses()).unwrap()
}

/// V, boxer and crossplane layouts through URDF into rapier: every cylinder in its own bank's
/// frame, and the force the crankshaft puts on the block through its main bearings (rapier:
/// its rods' accelerations and loop-closure forces, turned into the engine frame) against the
/// analytic Newton–Euler crank-pin forces summed over the banks.
#[test]
fn banked_layouts_verify_with_their_main_bearing_forces() {
    let settings = Settings {
        rpm: 6000.0,
        revolutions: 1.0,
        ..Settings::default()
    };
    let layouts: [(&str, Cranktrain); 3] = [
        (
            "90° V-twin, one pin",
            layout_train(&[-45.0, 45.0], &[0.0, 0.0], &[0.0, -0.02], &[1, 2]),
        ),
        (
            "boxer twin",
            layout_train(&[90.0, -90.0], &[0.0, 180.0], &[0.0, -0.07], &[1, 2]),
        ),
        (
            "60° V6, six pins, even firing",
            layout_train(
                &[30.0, -30.0, 30.0, -30.0, 30.0, -30.0],
                &[0.0, 180.0, 120.0, 300.0, 240.0, 60.0],
                &[0.0, -0.03, -0.09, -0.12, -0.18, -0.21],
                &[1, 2, 3, 4, 5, 6],
            ),
        ),
    ];
    for (name, t) in &layouts {
        let report = run(t, None, &settings).unwrap();
        assert!(report.passed(), "{name}: {}", show(&report));
        let bearing = quantity(&report, "main_bearing_force");
        assert!(bearing.max_rel_error < 1e-4, "{name}: {}", show(&report));
        assert!(
            bearing.scale > 100.0,
            "{name}: the bearing force is not trivial"
        );
    }
}

/// A model whose sliders lean the wrong way is refused: the rapier bodies must sit in the
/// engine's banks.
#[test]
fn a_model_in_the_wrong_banks_is_refused() {
    let v = layout_train(&[-45.0, 45.0], &[0.0, 0.0], &[0.0, -0.02], &[1, 2]);
    let upright = layout_train(&[0.0, 0.0], &[0.0, -90.0], &[0.0, -0.02], &[1, 2]);
    let urdf = write_cranktrain(&CranktrainUrdf {
        name: "upright",
        cranktrain: &upright,
    });
    let err = run(&v, Some(&urdf), &Settings::default()).unwrap_err();
    assert!(err.to_string().contains("bank angle"), "{err}");
}

/// What `verify_observed` shows step by step is what the report sums up: over the reported
/// attempt's steps, each quantity's largest per-step error is its `max_abs_error`, to the bit,
/// the driven run's and the free run's alike, and every step is seen once.
#[test]
fn the_observed_steps_add_up_to_the_report() {
    let t = train(table_4_1_geometry(), &[1], table_4_1_masses());
    let mut model = model_of(&t);
    let settings = Settings {
        revolutions: 1.0,
        ..Settings::default()
    };
    let mut largest: std::collections::BTreeMap<&'static str, f64> = Default::default();
    let mut steps = [0usize; 2];
    let mut last_time = [f64::NEG_INFINITY; 2];
    let report = verify_observed(&t, &mut model, &settings, &mut |o| {
        let run = match o.phase {
            Phase::Driven => 0,
            Phase::Free => 1,
        };
        assert!(
            o.time > last_time[run],
            "{} after {}",
            o.time,
            last_time[run]
        );
        last_time[run] = o.time;
        steps[run] += 1;
        for &(name, e) in o.errors {
            assert!(e >= 0.0, "{name}: {e}");
            let m = largest.entry(name).or_insert(0.0);
            *m = m.max(e);
        }
    })
    .unwrap();
    assert!(report.passed(), "{}", show(&report));
    assert_eq!(report.attempts.len(), 1, "{:?}", report.attempts);
    assert_eq!(steps, [report.steps, report.steps]);
    assert_eq!(largest.len(), report.quantities.len());
    for q in &report.quantities {
        assert_eq!(largest[q.name.as_str()], q.max_abs_error, "{}", q.name);
    }
}
