//! The burn's scaling with the mixture it burns (`Combustion::flame_speed`): the cycle burns
//! exactly the Wiebe law of the scaled delay and duration, from the mixture its own trace
//! shows at the spark compressed to TDC; at part load, with more residual gas in thinner
//! charge, the burn is slower and the spark of best torque moves earlier, as it does on a test
//! bed and does not with the burn fixed; and a mixture with too much residual gas for a flame
//! misfires.

mod common;

use vengine_analytic::*;

/// One cylinder of the Appendix A engine through the built-in cams at 3000 rpm from a manifold
/// at `manifold_pa` into 1.05 bar, 900 K, walls at 450 K, a 1° grid: the tests' gasoline burn
/// (Wiebe a = 5, m = 2, over 50° from 700°), with the scaling if given.
fn settings(manifold_pa: f64, flame_speed: Option<FlameSpeedScaling>) -> MotoredSettings {
    common::built_in_cylinder_settings(
        manifold_pa,
        Combustion {
            flame_speed,
            ..common::gasoline_burn()
        },
    )
}

/// The scaling of a burn whose 10° delay and 50° duration hold at the full-load reference.
fn scaling() -> FlameSpeedScaling {
    FlameSpeedScaling {
        fuel: FlameSpeedFuel::GASOLINE,
        reference: FlameSpeedScaling::FULL_LOAD,
        ignition_delay: 10f64.to_radians(),
        equivalence_ratio: 1.0,
    }
}

#[test]
fn the_cycle_burns_the_wiebe_law_of_its_mixture() {
    let f = scaling();
    // the start of 700° is the reference's burn start; the spark is 10° before it, at 690°,
    // on the 1° grid, so the record there holds the charge the spark's step starts from
    let (summaries, steps) = common::run_built_in_cylinder(&settings(0.6e5, Some(f)), 3);
    // the event sparked in cycle 1 burns on into cycle 2: its records (each at its step's
    // end, a cycle's last at 720° read as 0°), their angles unwrapped
    let four_pi = 4.0 * std::f64::consts::PI;
    let burn: Vec<(f64, &MotoredStep)> = steps
        .iter()
        .filter_map(|s| {
            let degrees = s.cycle_angle.to_degrees();
            match s.cycle {
                1 if degrees > 689.5 => Some((s.cycle_angle, s)),
                1 if degrees < 1e-6 => Some((four_pi, s)),
                2 if degrees > 1e-6 && degrees < 300.0 => Some((s.cycle_angle + four_pi, s)),
                _ => None,
            }
        })
        .collect();
    let last = &summaries[1];
    let spark = burn
        .iter()
        .find(|(a, _)| (a.to_degrees() - 690.0).abs() < 1e-6)
        .expect("a record at 690°")
        .1;
    // carried along its isentrope from the spark's volume to TDC's
    let m = Mechanism::new(common::appendix_a_geometry()).unwrap();
    let charge = Charge::new(&GasModel::nasa_air(), &common::gasoline_burn().products).unwrap();
    let gamma = charge.at(spark.burned_fraction).gamma(spark.temperature);
    let ratio = spark.volume / m.tdc_volume();
    let mixture = FlameMixture {
        pressure: spark.pressure * ratio.powf(gamma),
        temperature: spark.temperature * ratio.powf(gamma - 1.0),
        diluent_fraction: spark.burned_fraction,
        equivalence_ratio: 1.0,
    };
    let factor = f.factor(&mixture).unwrap();
    // part load: thinner and more diluted than the reference, so slower
    assert!(factor > 1.2, "{factor}");
    assert!((last.ignition_delay / (10f64.to_radians() * factor) - 1.0).abs() < 1e-9);
    assert!((last.burn_duration / (50f64.to_radians() * factor) - 1.0).abs() < 1e-9);
    // the burned fraction follows x_0 + (1 − x_0)·x_b(θ − θ_s) from the scaled start θ_s over
    // the scaled duration, the valves shut (the integration's error only: measured 1.3e-7 at
    // the default tolerance of 1e-5)
    let x0 = spark.burned_fraction;
    let start = 690f64.to_radians() + last.ignition_delay;
    let mut checked = 0;
    for (angle, s) in &burn {
        if *angle > start + last.burn_duration {
            continue;
        }
        let since = (angle - start).max(0.0);
        let expected = x0 + (1.0 - x0) * wiebe_fraction(since, last.burn_duration, 5.0, 2.0);
        assert!(
            (s.burned_fraction - expected).abs() < 1e-6,
            "{}°: {} against {expected}",
            angle.to_degrees(),
            s.burned_fraction
        );
        checked += 1;
    }
    assert!(checked > 60, "{checked}");
    assert!(last.mass_balance < 1e-12 && last.energy_balance < 5.0 * DEFAULT_TOLERANCE);
}

#[test]
fn at_part_load_the_best_spark_moves_earlier() {
    let m = Mechanism::new(common::appendix_a_geometry()).unwrap();
    let mbt = |manifold_pa: f64, f: Option<FlameSpeedScaling>| {
        let (spark, _) = mbt_spark(
            &GasModel::nasa_air(),
            &m,
            &common::built_in_valvetrain(),
            &settings(manifold_pa, f),
            3,
            (0.0, 60f64.to_radians()),
        )
        .unwrap();
        spark.to_degrees()
    };
    let fixed = mbt(0.5e5, None) - mbt(1.0e5, None);
    let scaled = mbt(0.5e5, Some(scaling())) - mbt(1.0e5, Some(scaling()));
    eprintln!("MBT advance from 1 to 0.5 bar: fixed burn {fixed:.2}°, scaled {scaled:.2}°");
    assert!(fixed.abs() < 2.0, "{fixed}");
    assert!(scaled > 5.0, "{scaled}");
}

#[test]
fn too_much_residual_gas_for_a_flame_misfires() {
    let m = Mechanism::new(common::appendix_a_geometry()).unwrap();
    // throttled hard against a high back pressure: over 40% burned gas at every spark
    let mut s = settings(0.25e5, Some(scaling()));
    s.exhaust.pressure = 1.6e5;
    let (summaries, steps) = common::run_built_in_cylinder(&s, 3);
    for c in &summaries {
        assert!(c.residual_fraction > 0.39, "{}", c.residual_fraction);
        assert!(c.burn_duration.is_nan() && c.ignition_delay.is_nan());
        // nothing burns: no heat released, the burned fraction held through the spark and
        // TDC, and the loop's work negative
        assert_eq!(c.heat_released, 0.0);
        assert!(c.imep_net < 0.0);
        // and the cycle still balances its mass to rounding, its energy to the tolerance
        assert!(c.mass_balance < 1e-12, "{}", c.mass_balance);
        assert!(
            c.energy_balance < 5.0 * DEFAULT_TOLERANCE,
            "{}",
            c.energy_balance
        );
    }
    let held: Vec<f64> = steps
        .iter()
        .filter(|st| st.cycle == 2 && (600f64..719.0).contains(&st.cycle_angle.to_degrees()))
        .map(|st| st.burned_fraction)
        .collect();
    assert!(held.windows(2).all(|w| w[0] == w[1]), "{held:?}");
    // the same engine unthrottled burns
    let mut open = settings(1e5, Some(scaling()));
    open.exhaust.pressure = 1.05e5;
    let (summaries, _) = common::run_built_in_cylinder(&open, 3);
    assert!(summaries[2].burn_duration > 0.0 && summaries[2].heat_released > 0.0);
    // a reference without a flame is refused before the run
    let mut bad = scaling();
    bad.reference.diluent_fraction = 0.5;
    let e = motored_cycles(
        &GasModel::nasa_air(),
        &m,
        &common::built_in_valvetrain(),
        &settings(1e5, Some(bad)),
        1,
        |_| {},
    )
    .unwrap_err();
    assert!(e.to_string().contains("too much burned gas"), "{e}");
}

mod over_the_mixtures {
    use super::*;
    use proptest::prelude::*;

    const REGRESSIONS: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../proptest-regressions/analytic-flame-speed.txt"
    );

    fn mixture() -> impl Strategy<Value = FlameMixture> {
        (2e5..5e6f64, 400.0..900.0f64, 0.0..0.35f64, 0.7..1.5f64).prop_map(
            |(pressure, temperature, diluent_fraction, equivalence_ratio)| FlameMixture {
                pressure,
                temperature,
                diluent_fraction,
                equivalence_ratio,
            },
        )
    }

    proptest! {
        #![proptest_config(common::config(256, REGRESSIONS))]

        /// Against its reference, any mixture's factor has the logarithmic slopes the closed
        /// forms give: in pressure −⅓ − ⅔·β (ν ∝ 1/p, S_L ∝ p^β), in temperature
        /// ⅓·(1 + d ln μ/d ln T) − ⅔·α with Sutherland's d ln μ/d ln T = 3/2 − T/(T + S), and in
        /// the burned fraction ⅔·2.06·0.77·x^0.77/(1 − 2.06·x^0.77) (central differences of
        /// h = 1e-5: to 1e-9 in p and T, 1e-7 in x, whose slope curves most; measured 4e-11 and
        /// 1.3e-8 over 20 000 draws); so the burn is slower with more residual, at lower
        /// pressure and at lower temperature, over the whole range (φ 0.7–1.5).
        #[test]
        fn the_factor_has_the_slopes_of_its_closed_forms(m in mixture(), r in mixture()) {
            let scaling = FlameSpeedScaling {
                fuel: FlameSpeedFuel::ISOOCTANE,
                reference: r,
                ignition_delay: 0.0,
                equivalence_ratio: 1.0,
            };
            let ln_f = |m: FlameMixture| scaling.factor(&m).unwrap().ln();
            let h: f64 = 1e-5;
            let slope = |up: FlameMixture, down: FlameMixture| {
                (ln_f(up) - ln_f(down)) / ((1.0 + h) / (1.0 - h)).ln()
            };
            let phi = m.equivalence_ratio;
            let (alpha, beta) = (2.18 - 0.8 * (phi - 1.0), -0.16 + 0.22 * (phi - 1.0));
            let in_pressure = slope(
                FlameMixture { pressure: m.pressure * (1.0 + h), ..m },
                FlameMixture { pressure: m.pressure * (1.0 - h), ..m },
            );
            prop_assert!((in_pressure - (-1.0 / 3.0 - 2.0 / 3.0 * beta)).abs() < 1e-9);
            prop_assert!(in_pressure < 0.0);
            let t = m.temperature;
            let in_temperature = slope(
                FlameMixture { temperature: t * (1.0 + h), ..m },
                FlameMixture { temperature: t * (1.0 - h), ..m },
            );
            let viscous = 1.5 - t / (t + 111.0);
            prop_assert!(
                (in_temperature - ((1.0 + viscous) / 3.0 - 2.0 / 3.0 * alpha)).abs() < 1e-9,
                "{in_temperature}"
            );
            prop_assert!(in_temperature < 0.0);
            let x = m.diluent_fraction.max(0.01);
            let at = FlameMixture { diluent_fraction: x, ..m };
            let in_residual = slope(
                FlameMixture { diluent_fraction: x * (1.0 + h), ..at },
                FlameMixture { diluent_fraction: x * (1.0 - h), ..at },
            );
            let d = 2.06 * x.powf(0.77);
            prop_assert!((in_residual - 2.0 / 3.0 * 0.77 * d / (1.0 - d)).abs() < 1e-7);
            prop_assert!(in_residual > 0.0);
        }
    }
}
