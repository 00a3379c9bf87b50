//! The knock integral (`Combustion::knock`) against quadratures of the cycle's own trace: an
//! adiabatic charge that releases no heat knocks along its recorded pressure and temperature
//! (so the end gas's isentrope from the burn's start meets the first law's); a fired cycle's
//! end gas follows the isentrope integrated here in its differential form along the recorded
//! pressure, and reaches 1 where that quadrature does; the bookkeeping changes no other figure;
//! and knock grows with spark advance and falls with octane, as on a test bed.

mod common;

use std::f64::consts::PI;
use vengine_analytic::*;

const STEPS: usize = 1440;

/// One cylinder of the Appendix A engine through the built-in cams at 3000 rpm from 1 bar,
/// 300 K into 1.05 bar, 900 K on a 0.5° grid, burning `combustion` (its start and end on the
/// grid), with walls at 450 K or none.
fn settings(combustion: Combustion, walls: bool) -> MotoredSettings {
    let mut s = common::built_in_cylinder_settings(1e5, combustion);
    s.steps_per_cycle = STEPS;
    s.tolerance = 1e-7;
    if !walls {
        s.wall_heat = None;
    }
    s
}

/// The tests' gasoline burn at ON 95 (Douaud and Eyzat's constants), sparked `spark_deg`
/// before firing TDC.
fn knocking_burn(spark_deg: f64, octane: f64) -> Combustion {
    Combustion {
        knock: Some(KnockModel::douaud_eyzat(octane)),
        ..common::gasoline_burn()
    }
    .started_before_tdc(spark_deg.to_radians())
}

/// The knocking burn's timing and knock model with a micro-joule released into air, so that
/// the single-zone charge is its own end gas, compressed and expanded isentropically: over
/// `duration_deg` from 20° before TDC.
fn releasing_no_heat(duration_deg: f64) -> Combustion {
    Combustion {
        fuel: Fuel::Heat(1e-6),
        products: GasModel::nasa_air(),
        duration: duration_deg.to_radians(),
        ..knocking_burn(20.0, 95.0)
    }
}

/// Three cycles of the built-in cylinder: their summaries and every step's record.
fn run(s: &MotoredSettings) -> (Vec<CycleSummary>, Vec<MotoredStep>) {
    common::run_built_in_cylinder(s, 3)
}

/// The records of the last cycle's window (global step indices): from the first step end of
/// the second cycle's compression with both valves shut to the burn's end `end_deg` (a cycle
/// angle of the third cycle).
fn window(steps: &[MotoredStep], end_deg: f64) -> std::ops::RangeInclusive<usize> {
    let first = (STEPS..2 * STEPS)
        .find(|&k| {
            steps[k].cycle_angle > std::f64::consts::PI * 3.0
                && steps[k].intake_flow == 0.0
                && steps[k].exhaust_flow == 0.0
        })
        .expect("the intake closes");
    let last = 2 * STEPS + (end_deg / (720.0 / STEPS as f64)).round() as usize - 1;
    first..=last
}

/// The built-in intake's closing at 3000 rpm (cycle angle, rad): the first angle without
/// area after its peak, by bisection on the area.
fn intake_closing() -> f64 {
    use vengine_analytic::sies::Valvetrain;
    let valves = common::built_in_valvetrain();
    let speed = rpm_to_rad_s(3000.0);
    let (mut open, mut shut) = (470f64.to_radians(), 720f64.to_radians());
    for _ in 0..60 {
        let mid = 0.5 * (open + shut);
        if valves.areas(mid, speed).0 > 0.0 {
            open = mid;
        } else {
            shut = mid;
        }
    }
    shut
}

/// The end gas's temperature (K) compressed isentropically from (`p0` (Pa), `t0` (K)) to
/// `p` (Pa): dT/d(ln p) = R·T/cp(T) for `gas`, by classical Runge–Kutta in 200 steps of ln p
/// (the differential form, apart from the model's s°(T) route).
fn isentrope(gas: &GasModel, p0: f64, t0: f64, p: f64) -> f64 {
    let n = 200;
    let h = (p / p0).ln() / n as f64;
    let f = |t: f64| gas.gas_constant() * t / gas.cp(t);
    let mut t = t0;
    for _ in 0..n {
        let k1 = f(t);
        let k2 = f(t + 0.5 * h * k1);
        let k3 = f(t + 0.5 * h * k2);
        let k4 = f(t + h * k3);
        t += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    t
}

/// The knock integral from the intake's closing (the window's start, [`intake_closing`]) to
/// the first of `records` (which is the first
/// step's end after it): 1/τ at that record over the time between, by the rectangle (the
/// piece is 7.8e-8 of the adiabatic test's window, so the rule's error, a part of that, stays
/// inside the test's 3e-8).
fn before_first(
    knock: &KnockModel,
    steps: &[MotoredStep],
    records: &std::ops::RangeInclusive<usize>,
    unburned: impl Fn(usize) -> f64,
) -> f64 {
    let speed = rpm_to_rad_s(3000.0);
    let shut = intake_closing();
    let first = *records.start();
    let gap = (steps[first].cycle_angle - shut) / speed;
    assert!(
        gap >= 0.0 && gap < 720f64.to_radians() / STEPS as f64 / speed,
        "the window's first record is the first step's end after the closing: {gap} s"
    );
    gap / knock.autoignition_delay(steps[first].pressure, unburned(first))
}

/// The quadrature of 1/τ over `records` (a step's time apart) with the end gas's temperature
/// `unburned(k)` at record k, by Simpson's rule (the 3/8 rule on the first three intervals if
/// they are odd in number), and the fractional index at which the trapezoids' running sum
/// reaches 1.
fn quadrature(
    knock: &KnockModel,
    steps: &[MotoredStep],
    records: std::ops::RangeInclusive<usize>,
    dt: f64,
    unburned: impl Fn(usize) -> f64,
) -> (f64, Option<f64>) {
    let f: Vec<f64> = records
        .clone()
        .map(|k| 1.0 / knock.autoignition_delay(steps[k].pressure, unburned(k)))
        .collect();
    let intervals = f.len() - 1;
    let (mut sum, mut from) = (0.0, 0);
    if intervals % 2 == 1 {
        sum += 3.0 * dt / 8.0 * (f[0] + 3.0 * f[1] + 3.0 * f[2] + f[3]);
        from = 3;
    }
    for j in (from..intervals).step_by(2) {
        sum += dt / 3.0 * (f[j] + 4.0 * f[j + 1] + f[j + 2]);
    }
    let mut running = 0.0;
    let mut onset = None;
    for j in 0..intervals {
        let piece = 0.5 * dt * (f[j] + f[j + 1]);
        if onset.is_none() && running + piece >= 1.0 {
            onset = Some((records.start() + j) as f64 + (1.0 - running) / piece);
        }
        running += piece;
    }
    (sum, onset)
}

#[test]
fn an_adiabatic_charge_that_releases_no_heat_knocks_along_its_own_trace() {
    // the burned gas is the air itself and the release a micro-joule: through the burn the
    // single-zone charge is the end gas, compressed and expanded isentropically by the first
    // law, while the knock integral takes the end gas along the exact isentrope from the
    // burn's start
    let burn = releasing_no_heat(50.0);
    let (summaries, steps) = run(&settings(burn, false));
    let dt = 720f64.to_radians() / STEPS as f64 / rpm_to_rad_s(3000.0);
    let knock = burn.knock.unwrap();
    let records = window(&steps, 30.0);
    let (sum, _) = quadrature(&knock, &steps, records.clone(), dt, |k| {
        steps[k].temperature
    });
    let sum = sum + before_first(&knock, &steps, &records, |k| steps[k].temperature);
    let integral = summaries[2].knock_integral;
    // measured: 8.4e-9 of 0.118, with the piece from the closing to the first record (without
    // it 7.8e-8; on a 1° grid, before the window started at the closing itself, 2.5e-8; the
    // trapezoids alone 7.4e-6, 3.0e-5: their second order)
    assert!(
        (integral - sum).abs() < 3e-8 * sum,
        "{integral} against {sum}"
    );
    assert!(sum > 0.1, "a window with next to nothing in it: {sum}");
}

#[test]
fn a_fired_end_gas_follows_its_isentrope_and_knocks_where_the_quadrature_does() {
    let burn = knocking_burn(20.0, 95.0);
    let (summaries, steps) = run(&settings(burn, true));
    let dt = 720f64.to_radians() / STEPS as f64 / rpm_to_rad_s(3000.0);
    let records = window(&steps, 30.0);
    // the burn starts at 700°, the end of the third cycle's 1400th step
    let spark = STEPS + STEPS * 700 / 720 - 1;
    assert!((steps[spark].cycle_angle.to_degrees() - 700.0).abs() < 1e-9);
    let charge = Charge::new(&GasModel::nasa_air(), &burn.products).unwrap();
    let unburned_gas = charge.at(steps[spark].burned_fraction);
    // the end gas's isentrope from the burn's start to each record's pressure
    let isentrope = |p: f64| {
        let (p0, t0) = (steps[spark].pressure, steps[spark].temperature);
        isentrope(&unburned_gas, p0, t0, p)
    };
    let knock = burn.knock.unwrap();
    let (sum, onset) = quadrature(&knock, &steps, records, dt, |k| {
        if k <= spark {
            steps[k].temperature
        } else {
            isentrope(steps[k].pressure)
        }
    });
    let integral = summaries[2].knock_integral;
    // measured: 7.1e-7 of 2.33 (6.0e-7 on a 1° grid; 7.1e-7 still at a 1e-9 tolerance: not
    // the states' error but the NASA data's: the test integrates cp/T, the model solves
    // s°(T_u), and the data's two ranges' s° do not meet ∫cp/T exactly at 1000 K, which the
    // end gas crosses, moving T_u some 4e-4 K above it; with the data's own s° the sum agrees
    // to 8.0e-8; the trapezoids alone 2.8e-5, 1.1e-4)
    assert!(
        (integral - sum).abs() < 2e-6 * sum,
        "{integral} against {sum}"
    );
    assert!(sum > 1.0, "the test's burn is meant to knock: {sum}");
    // where the sum reaches 1, within 1e-3° (measured 3.4e-4°, the trapezoids' own error on
    // the 0.5° records: the model's onset is linear within its sub-step; found a sub-step
    // late and extrapolated back, it was 1.9e-3° off, within the half-degree this once asked)
    let onset = onset.unwrap();
    let step_deg = 720.0 / STEPS as f64;
    let expected = (onset + 1.0) * step_deg % 720.0;
    let found = summaries[2].knock_onset_angle.to_degrees();
    assert!(
        (found - expected).abs() < 1e-3,
        "onset at {found}° against {expected}°"
    );
    // the end gas ahead of the flame is hotter than the charge was at the spark, cooler than
    // the burning mixture's mean
    let at = (onset.round() as usize).max(spark + 1);
    let tu = isentrope(steps[at].pressure);
    assert!(steps[spark].temperature < tu && tu < steps[at].temperature);
}

#[test]
fn the_knock_bookkeeping_changes_no_other_figure() {
    let with = knocking_burn(20.0, 95.0);
    let without = Combustion {
        knock: None,
        ..with
    };
    let mut s = settings(with, true);
    s.steps_per_cycle = 360;
    s.tolerance = DEFAULT_TOLERANCE;
    let (a, steps_a) = run(&s);
    s.combustion = Some(without);
    let (b, steps_b) = run(&s);
    let blank = |mut c: CycleSummary| {
        c.knock_integral = 0.0;
        c.knock_onset_angle = 0.0;
        format!("{c:?}")
    };
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(blank(*x), blank(*y));
        assert!(y.knock_integral.is_nan() && y.knock_onset_angle.is_nan());
    }
    assert_eq!(format!("{steps_a:?}"), format!("{steps_b:?}"));
    assert!(a[2].knock_integral > 0.0);
}

#[test]
fn knock_grows_with_spark_advance_and_falls_with_octane() {
    let integral = |spark: f64, octane: f64| {
        let mut s = settings(knocking_burn(spark, octane), true);
        s.steps_per_cycle = 360;
        s.tolerance = DEFAULT_TOLERANCE;
        run(&s).0[2].knock_integral
    };
    let sparks = [5.0, 15.0, 25.0, 35.0];
    let by_spark: Vec<f64> = sparks.iter().map(|&a| integral(a, 95.0)).collect();
    assert!(
        by_spark.windows(2).all(|w| w[0] < w[1]),
        "by spark {sparks:?}: {by_spark:?}"
    );
    let octanes = [85.0, 95.0, 105.0];
    let by_octane: Vec<f64> = octanes.iter().map(|&o| integral(25.0, o)).collect();
    assert!(
        by_octane.windows(2).all(|w| w[0] > w[1]),
        "by octane {octanes:?}: {by_octane:?}"
    );
}

/// The tests' knocking burn at `octane` on a 2° grid at the default tolerance.
fn coarse(octane: f64) -> MotoredSettings {
    let mut s = settings(knocking_burn(20.0, octane), true);
    s.steps_per_cycle = 360;
    s.tolerance = DEFAULT_TOLERANCE;
    s
}

#[test]
fn the_knock_limited_spark_is_the_borderline_where_mbt_knocks() {
    let m = Mechanism::new(common::appendix_a_geometry()).unwrap();
    let (gas, valves) = (GasModel::nasa_air(), common::built_in_valvetrain());
    let range = (0.0, 60f64.to_radians());
    let knock_at = |s: &MotoredSettings, spark: f64| {
        let mut s = *s;
        s.combustion = s.combustion.map(|c| c.started_before_tdc(spark));
        motored_cycles(&gas, &m, &valves, &s, 3, |_| {}).unwrap()[2].knock_integral
    };
    // ON 95 knocks at MBT: the spark goes back to where the integral is 1, within 0.05°
    let s = coarse(95.0);
    let limited = knock_limited_spark(&gas, &m, &valves, &s, 3, range).unwrap();
    let (mbt, _) = mbt_spark(&gas, &m, &valves, &s, 3, range).unwrap();
    assert_eq!(limited.mbt_before_tdc, mbt);
    assert!(knock_at(&s, mbt) > 1.0);
    let spark = limited.spark_before_tdc;
    let margin = 0.06f64.to_radians();
    assert!(
        spark < mbt && knock_at(&s, spark - margin) < 1.0 && knock_at(&s, spark + margin) > 1.0,
        "borderline {}° against MBT {}°",
        spark.to_degrees(),
        mbt.to_degrees()
    );
    // a spark that does not knock, within 0.05° of one that does: I falls 0.095 a degree
    // from MBT to the borderline, so within 0.005 (measured 4.1e-4 short of 1)
    let knock = limited.cycle.knock_integral;
    assert!(knock < 1.0 && knock > 0.995, "{knock}");
    // a fuel that does not knock at MBT keeps it
    let s = coarse(130.0);
    let limited = knock_limited_spark(&gas, &m, &valves, &s, 3, range).unwrap();
    assert!(limited.cycle.knock_integral < 1.0);
    assert_eq!(limited.spark_before_tdc, limited.mbt_before_tdc);
    assert_eq!(
        limited.spark_before_tdc,
        mbt_spark(&gas, &m, &valves, &s, 3, range).unwrap().0
    );
    // one that knocks at every spark of the range gets its latest, and says so
    let s = coarse(50.0);
    let limited = knock_limited_spark(&gas, &m, &valves, &s, 3, range).unwrap();
    assert_eq!(limited.spark_before_tdc, 0.0);
    assert!(limited.cycle.knock_integral > 1.0);
    // no knock model, or too few cycles for a window: refused
    let mut plain = coarse(95.0);
    plain.combustion = Some(common::gasoline_burn());
    assert!(knock_limited_spark(&gas, &m, &valves, &plain, 3, range).is_err());
    assert!(knock_limited_spark(&gas, &m, &valves, &coarse(95.0), 1, range).is_err());
}

/// Compression autoignition told from knock: with ON 30 sparked at TDC the built-in cylinder's
/// charge reaches an integral of 1 before TDC, before its burn starts, and says so; with ON 95
/// sparked at 20° the end gas knocks after the burn started, and that is knock.
#[test]
fn compression_autoignition_is_told_from_knock() {
    let after_tdc = |angle: f64| (angle + PI).rem_euclid(4.0 * PI) - PI;
    for (octane, spark_deg, before) in [(30.0, 0.0f64, true), (95.0, 20.0, false)] {
        let mut s = coarse(octane);
        s.combustion = s
            .combustion
            .map(|c| c.started_before_tdc(spark_deg.to_radians()));
        let c = run(&s).0[2];
        let onset = after_tdc(c.knock_onset_angle);
        assert!(c.knock_integral > 1.0, "{c:?}");
        assert_eq!(c.knock_before_burn, before, "{c:?}");
        // the tests' burn has no ignition delay: it starts at the spark
        assert_eq!(
            onset < -spark_deg.to_radians(),
            before,
            "onset {}°",
            onset.to_degrees()
        );
    }
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    /// A random geometry's cylinder through sine valves (an area of 8% of the bore's square,
    /// 20° of overlap) at `piston_speed` (m/s) on a 2.5° grid at 1e-6, burning the tests'
    /// knocking burn at `octane` with the correlation's A scaled by 10^`prefactor_exponent`
    /// and a knock margin of `margin_deg`, with walls or none; from 1 bar.
    fn random_cylinder(
        g: CrankGeometry,
        piston_speed: f64,
        octane: f64,
        prefactor_exponent: f64,
        margin_deg: f64,
        walls: bool,
    ) -> (Mechanism, common::SineValves, MotoredSettings) {
        let m = common::mechanism(g);
        let v = common::SineValves::for_bore(g.bore);
        let mut burn = knocking_burn(20.0, octane);
        burn.knock = burn.knock.map(|k| KnockModel {
            prefactor: k.prefactor * 10f64.powf(prefactor_exponent),
            spark_margin: margin_deg.to_radians(),
            ..k
        });
        let mut s = settings(burn, walls);
        s.speed = rpm_to_rad_s(piston_speed * 30.0 / (2.0 * m.stroke()));
        s.steps_per_cycle = 144;
        s.tolerance = 1e-6;
        (m, v, s)
    }

    const REGRESSIONS: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../proptest-regressions/analytic-knock.txt"
    );

    proptest! {
        #![proptest_config(common::config(16, REGRESSIONS))]

        /// Over the whole space of geometries, speeds, manifold pressures from throttled to
        /// boosted, octane numbers and the correlation's prefactor, with walls or none: the
        /// knock-limited spark is MBT where MBT's cycle does not knock, the range's latest
        /// spark where even that one knocks, and otherwise a spark that does not knock with
        /// one that does, by the test's own run, 0.06° earlier (the search's 0.05° and a
        /// margin); every window has a finite integral of at least 0, and its onset, where it
        /// has one, comes after the intake's closing and by the burn's end.
        #[test]
        fn the_knock_limited_spark_brackets_the_borderline(
            g in common::geometry(),
            piston_speed in 4.0f64..20.0,
            manifold_pa in 4e4f64..2e5,
            octane in 70.0f64..110.0,
            prefactor_exponent in -0.5f64..1.5,
            walls in any::<bool>(),
            margin_deg in prop_oneof![Just(0.0), 0.0f64..3.0],
        ) {
            // the correlation's A from a third to thirty times Douaud and Eyzat's
            let (m, v, mut s) =
                random_cylinder(g, piston_speed, octane, prefactor_exponent, margin_deg, walls);
            let margin = margin_deg.to_radians();
            s.manifold.pressure = manifold_pa;
            let gas = GasModel::nasa_air();
            let range = (0.0, 60f64.to_radians());
            let limited = knock_limited_spark(&gas, &m, &v, &s, 3, range);
            prop_assert!(limited.is_ok(), "{limited:?}");
            let limited = limited.unwrap();
            let knock_at = |spark: f64| {
                let mut s = s;
                s.combustion = s.combustion.map(|c| c.started_before_tdc(spark));
                motored_cycles(&gas, &m, &v, &s, 3, |_| {}).unwrap()[2]
            };
            let (spark, mbt) = (limited.spark_before_tdc, limited.mbt_before_tdc);
            let c = limited.cycle;
            prop_assert!(c.knock_integral.is_finite() && c.knock_integral >= 0.0, "{c:?}");
            if c.knock_onset_angle.is_finite() {
                // from intake closing (590°, the valves' own) to the burn's end, 50° after
                // the spark: before the spark it is the charge autoigniting in compression
                let after_tdc = (c.knock_onset_angle + PI).rem_euclid(4.0 * PI) - PI;
                prop_assert!(
                    after_tdc >= -130f64.to_radians() && after_tdc <= 50f64.to_radians() - spark + 1e-9,
                    "onset {}° after TDC, sparked {}° before",
                    after_tdc.to_degrees(),
                    spark.to_degrees()
                );
                // told apart by the onset's angle against the burn's start (the spark here:
                // no ignition delay), away from a tie
                if (after_tdc + spark).abs() > 1e-6 {
                    prop_assert_eq!(c.knock_before_burn, after_tdc < -spark, "{:?}", c);
                }
            } else {
                prop_assert!(!c.knock_before_burn);
            }
            prop_assert!(spark <= mbt, "{limited:?}");
            // the cycle is the spark's own; the knock is judged the margin earlier
            if margin > 0.0 {
                // (by their text: λ is NaN without a fuel given)
                prop_assert_eq!(format!("{c:?}"), format!("{:?}", knock_at(spark)));
            }
            let judged = if margin > 0.0 { knock_at(spark + margin) } else { c };
            let bracket = 0.06f64.to_radians();
            if spark == mbt {
                prop_assert!(judged.knock_integral < 1.0, "{judged:?}");
            } else if judged.knock_integral >= 1.0 {
                // knocking even at the range's latest spark
                prop_assert!(spark == range.0, "{limited:?}");
            } else {
                // a spark that does not knock the margin earlier, 0.06° short of one that does
                let earlier = knock_at(spark + margin + bracket).knock_integral;
                prop_assert!(
                    earlier > 1.0,
                    "at {}° (MBT {}°, margin {margin_deg}°): {} there and {earlier} 0.06° earlier",
                    spark.to_degrees(),
                    mbt.to_degrees(),
                    judged.knock_integral
                );
            }
        }

        /// A knock-limited operating point behind a throttle does not knock at the manifold
        /// pressure it settles at (the spark is found at the pressure before, which the spark's
        /// move shifts): over random geometries, speeds, throttle areas and octane numbers its
        /// last cycle's integral is below 1 unless its spark is the range's latest, and where
        /// the spark is not MBT one 0.06° earlier knocks at that pressure; with a knock margin,
        /// the same of the spark the margin earlier.
        #[test]
        fn a_knock_limited_operating_point_does_not_knock_at_its_own_pressure(
            g in common::geometry(),
            piston_speed in 4.0f64..20.0,
            throttle_exponent in -3.0f64..-0.5,
            octane in 80.0f64..105.0,
            prefactor_exponent in 0.0f64..1.5,
            margin_deg in prop_oneof![Just(0.0), 0.0f64..3.0],
        ) {
            // the correlation's A from once to thirty times Douaud and Eyzat's
            let (m, v, s) =
                random_cylinder(g, piston_speed, octane, prefactor_exponent, margin_deg, true);
            let margin = margin_deg.to_radians();
            let gas = GasModel::nasa_air();
            let range = (0.0, 60f64.to_radians());
            let ambient = s.manifold;
            // from a throttle nearly shut to one wider than the valves
            let area = 10f64.powf(throttle_exponent) * g.bore * g.bore;
            let point = steady_operating_point(&gas, &m, &v, &s, area, ambient, 1, 3, Some(range));
            prop_assert!(point.is_ok(), "{point:?}");
            let point = point.unwrap();
            let spark = point.spark_before_tdc;
            // the last cycle at the point's own pressure sparked `advance` earlier
            let knock_at = |advance: f64| {
                let mut at = s;
                at.manifold.pressure = point.manifold_pressure;
                at.combustion = at.combustion.map(|c| c.started_before_tdc(spark + advance));
                motored_cycles(&gas, &m, &v, &at, 3, |_| {}).unwrap()[2].knock_integral
            };
            let judged = if margin > 0.0 { knock_at(margin) } else { point.cycle.knock_integral };
            if spark != range.0 {
                prop_assert!(judged < 1.0, "{judged} {margin_deg}° earlier than {point:?}");
            }
            if spark != range.0 && spark != point.mbt_before_tdc {
                let earlier = knock_at(margin + 0.06f64.to_radians());
                prop_assert!(earlier > 1.0, "{earlier} {margin_deg}° + 0.06° earlier than {point:?}");
            }
        }
    }
}

/// The knock integral counts only while both valves are shut: a burn that runs on past the
/// exhaust's opening (20° before TDC for 200°, to 180° after it) ends its window at that
/// opening, not at its own end. An adiabatic charge releasing no heat (its recorded
/// temperature the end gas's), against the quadrature from the intake's closing to the
/// exhaust's opening (found here by bisection on the built-in exhaust's area): Simpson's rule
/// on the records, the rectangle from the closing to the first and from the last to the
/// opening.
#[test]
fn the_knock_integral_stops_where_the_exhaust_opens() {
    use vengine_analytic::sies::Valvetrain;
    let burn = releasing_no_heat(200.0);
    let (summaries, steps) = run(&settings(burn, false));
    let speed = rpm_to_rad_s(3000.0);
    let dt = 720f64.to_radians() / STEPS as f64 / speed;
    let knock = burn.knock.unwrap();
    // the exhaust's opening: the first angle with an area, between TDC and its peak at 250°
    let valves = common::built_in_valvetrain();
    let (mut shut, mut open) = (0.0, 250f64.to_radians());
    for _ in 0..60 {
        let mid = 0.5 * (shut + open);
        if valves.areas(mid, speed).1 > 0.0 {
            open = mid;
        } else {
            shut = mid;
        }
    }
    let step_deg = 720.0 / STEPS as f64;
    let last_deg = (open.to_degrees() / step_deg).floor() * step_deg;
    let records = window(&steps, last_deg);
    let last = *records.end();
    assert!((steps[last].cycle_angle.to_degrees() - last_deg).abs() < 1e-9);
    assert!(steps[last + 1].exhaust_flow != 0.0 && steps[last].exhaust_flow == 0.0);
    let temperature = |k: usize| steps[k].temperature;
    let (sum, _) = quadrature(&knock, &steps, records.clone(), dt, temperature);
    let after_last = (open - steps[last].cycle_angle)
        / speed
        / knock.autoignition_delay(steps[last].pressure, steps[last].temperature);
    let sum = sum + before_first(&knock, &steps, &records, temperature) + after_last;
    // what the rest of the burn, with the exhaust open, would have added
    let burn_end = 2 * STEPS + (180.0 / step_deg) as usize - 1;
    assert!((steps[burn_end].cycle_angle.to_degrees() - 180.0).abs() < 1e-9);
    let (beyond, _) = quadrature(&knock, &steps, last..=burn_end, dt, temperature);
    let integral = summaries[2].knock_integral;
    // measured 3.8e-8 of 0.121, where the burn's 59° after the opening (at 121.3°) would add
    // 2.2e-5
    assert!(
        (integral - sum).abs() < 1e-7 * sum,
        "{integral} against {sum}"
    );
    assert!(beyond > 1e-5 * sum, "{beyond} of {sum}");
}

/// A burn that ends within a step ends the knock integral's window there, not at the step's
/// end: the adiabatic charge that releases no heat, its burn 50.25° long so that it ends
/// halfway through the step from 30° to 30.5° after TDC, against the quadrature to the record
/// at 30° and Simpson's rule on to 30.25°.
#[test]
fn the_knock_window_ends_with_a_burn_that_ends_within_a_step() {
    let burn = releasing_no_heat(50.25);
    let (summaries, steps) = run(&settings(burn, false));
    let speed = rpm_to_rad_s(3000.0);
    let dt = 720f64.to_radians() / STEPS as f64 / speed;
    let knock = burn.knock.unwrap();
    let records = window(&steps, 30.0);
    let last = *records.end();
    let temperature = |k: usize| steps[k].temperature;
    let (sum, _) = quadrature(&knock, &steps, records.clone(), dt, temperature);
    let rate = |k: usize| 1.0 / knock.autoignition_delay(steps[k].pressure, steps[k].temperature);
    // Simpson's rule over the half step, the rate at its middle and end extrapolated by the
    // parabola through the last three records
    let (r0, r1, r2) = (rate(last), rate(last - 1), rate(last - 2));
    let middle = 1.40625 * r0 - 0.5625 * r1 + 0.15625 * r2;
    let end = 1.875 * r0 - 1.25 * r1 + 0.375 * r2;
    let half = 0.5 * dt / 6.0 * (r0 + 4.0 * middle + end);
    let sum = sum + before_first(&knock, &steps, &records, temperature) + half;
    let integral = summaries[2].knock_integral;
    // measured 2.6e-8 of 0.119 (4.4e-7 with a trapezoid over the half step, 1.1e-5 with a
    // rectangle: the quadrature's error, not the model's); the half step past the burn's end
    // would add 6.9e-4
    assert!(half > 1e-4 * sum, "{half} of {sum}");
    assert!(
        (integral - sum).abs() < 1e-7 * sum,
        "{integral} against {sum}"
    );
}

/// A burn sparked before the intake closes (10° before, for as long as to end 30° after TDC)
/// counts its knock integral from the closing, its end gas compressed isentropically from the
/// cylinder's state at the burn's start: the fired burn with walls, against the quadrature
/// along the isentrope from the record at the spark (by classical Runge–Kutta in ln p, as for
/// the fired end gas in the test above). Before, the end gas of a burn already begun was taken
/// at the closing, the burning charge's mean state: 9.51 against 9.17, 3.7% high.
#[test]
fn a_burn_begun_before_the_intake_closes_counts_from_the_closing() {
    let speed = rpm_to_rad_s(3000.0);
    let shut = intake_closing();
    let step_deg = 720.0 / STEPS as f64;
    let start_deg = ((shut.to_degrees() - 10.0) / step_deg).floor() * step_deg;
    let burn = Combustion {
        start: start_deg.to_radians(),
        duration: (750.0 - start_deg).to_radians(),
        ..knocking_burn(20.0, 95.0)
    };
    let (summaries, steps) = run(&settings(burn, true));
    let dt = 720f64.to_radians() / STEPS as f64 / speed;
    let knock = burn.knock.unwrap();
    let records = window(&steps, 30.0);
    // the burn starts at the end of the second cycle's step `spark`, the intake still open
    let spark = STEPS + (start_deg / step_deg).round() as usize - 1;
    assert!((steps[spark].cycle_angle.to_degrees() - start_deg).abs() < 1e-9);
    assert!(steps[spark].intake_flow != 0.0 && spark < *records.start());
    let charge = Charge::new(&GasModel::nasa_air(), &burn.products).unwrap();
    // the end gas's isentrope from record `from` to pressure `p`
    let isentrope = |from: usize, p: f64| {
        let gas = charge.at(steps[from].burned_fraction);
        isentrope(&gas, steps[from].pressure, steps[from].temperature, p)
    };
    let from_spark = |k: usize| isentrope(spark, steps[k].pressure);
    let (sum, _) = quadrature(&knock, &steps, records.clone(), dt, from_spark);
    let sum = sum + before_first(&knock, &steps, &records, from_spark);
    let integral = summaries[2].knock_integral;
    // measured: 1.1e-6 of 9.17, the same at a 1e-9 tolerance and on a 0.25° grid: the NASA
    // data's s° against the test's ∫cp/T across 1000 K, as for the burn sparked with the
    // valves shut (T_u 3.9e-4 K apart at 1122 K, 3.6e-9 K at 943 K; with the data's own s°
    // the sum agrees to 3.3e-9)
    assert!(
        (integral - sum).abs() < 2e-6 * sum,
        "{integral} against {sum}"
    );
    assert!(sum > 0.05, "a window with next to nothing in it: {sum}");
    // an end gas taken at the closing instead (the burning charge's state at the first record
    // after it) is hotter: measured 3.9% more, which the test tells apart
    let first = *records.start();
    let from_closing = |k: usize| isentrope(first, steps[k].pressure);
    let (later, _) = quadrature(&knock, &steps, records.clone(), dt, from_closing);
    assert!(later > 1.02 * sum, "{later} against {sum}");
}
