//! The variable valvetrain: maps, phasing, rocker ratio, clearance, timing and overlap.

mod common;

use common::config;
use proptest::prelude::*;
use std::f64::consts::PI;
use vengine_analytic::*;

fn set(phasing: RpmMap, ratio: RpmMap, clearance: f64) -> ValveSet {
    // a cosine bump of 8 mm lasting 240 crank degrees, reference at its peak
    let n = 7200;
    let lift: Vec<f64> = (0..n)
        .map(|k| {
            let a = 4.0 * PI * k as f64 / n as f64;
            let a = if a > 2.0 * PI { a - 4.0 * PI } else { a };
            let half = 120f64.to_radians();
            if a.abs() < half {
                0.004 * (1.0 + (PI * a / half).cos())
            } else {
                0.0
            }
        })
        .collect();
    ValveSet {
        curve: LiftCurve::new(lift, 4.0 * PI).unwrap(),
        peak_angle: 470f64.to_radians(),
        clearance,
        rocker_ratio: ratio,
        phasing,
        valve: Valve::new(ValveGeometry {
            head_diameter: 0.03,
            inner_seat_diameter: 0.026,
            stem_diameter: 0.005,
            seat_angle: 45f64.to_radians(),
        })
        .unwrap(),
        count: 2,
        model: ValveAreaModel::Restriction,
        discharge: None,
    }
}

#[test]
fn timing_phasing_ratio_and_clearance() {
    let plain = set(RpmMap::constant(0.0), RpmMap::constant(1.0), 0.0);
    let (open, close) = plain.timing(0.0, 300.0, 7200).unwrap();
    assert!(
        (open.to_degrees() - 350.0).abs() < 0.15 && (close.to_degrees() - 590.0).abs() < 0.15,
        "{open} {close}"
    );
    assert!((plain.lift(470f64.to_radians(), 300.0) - 0.008).abs() < 1e-12);
    assert_eq!(
        plain.area(470f64.to_radians(), 300.0),
        2.0 * plain.valve.port_area(ValveAreaModel::Restriction)
    );
    // a 20° advance above 3000 rpm (rad/s 314.16) moves the whole event 20° earlier
    let speeds = vec![0.0, 314.0, 314.2, 10_000.0];
    let phased = set(
        RpmMap::new(
            speeds.clone(),
            vec![0.0, 0.0, 20f64.to_radians(), 20f64.to_radians()],
        )
        .unwrap(),
        RpmMap::constant(1.0),
        0.0,
    );
    let (o1, c1) = phased.timing(0.0, 100.0, 7200).unwrap();
    let (o2, c2) = phased.timing(0.0, 500.0, 7200).unwrap();
    assert!(
        ((o1 - o2).to_degrees() - 20.0).abs() < 0.15
            && ((c1 - c2).to_degrees() - 20.0).abs() < 0.15
    );
    // the rocker ratio scales the valve lift; clearance shortens and lowers the event
    let rocked = set(
        RpmMap::constant(0.0),
        RpmMap::new(speeds, vec![0.5, 0.5, 1.0, 1.0]).unwrap(),
        0.0,
    );
    assert!((rocked.lift(470f64.to_radians(), 100.0) - 0.004).abs() < 1e-12);
    let loose = set(RpmMap::constant(0.0), RpmMap::constant(1.0), 0.0005);
    let (o3, c3) = loose.timing(0.0, 300.0, 7200).unwrap();
    assert!(o3 > open && c3 < close);
    assert!((loose.lift(470f64.to_radians(), 300.0) - 0.0075).abs() < 1e-12);
    // overlap of two events, and maps refuse bad input
    let ov = overlap(
        (340f64.to_radians(), 600f64.to_radians()),
        (120f64.to_radians(), 380f64.to_radians()),
        4.0 * PI,
    );
    assert!((ov.to_degrees() - 40.0).abs() < 0.2);
    assert!(RpmMap::new(vec![1.0, 0.5], vec![0.0, 0.0]).is_err());
    assert!(RpmMap::new(vec![1.0], vec![f64::NAN]).is_err());
    assert!(LiftCurve::new(vec![0.0; 3], 4.0 * PI).is_err());
}

/// A lift curve is periodic and linear between its samples: at any angle, whole cycles either
/// way, it is the interpolation of the two samples around the angle's place in its own cycle,
/// computed here from the samples alone.
#[test]
fn a_lift_curve_wraps_and_interpolates() {
    let lift: Vec<f64> = (0..8).map(|k| (k * k) as f64 * 1e-4).collect();
    let cycle = 4.0 * PI;
    let curve = LiftCurve::new(lift.clone(), cycle).unwrap();
    let step = cycle / 8.0;
    for k in -3i32..=3 {
        for (index, fraction) in [(0usize, 0.0), (2, 0.25), (5, 0.5), (7, 0.75), (7, 0.999)] {
            let angle = k as f64 * cycle + (index as f64 + fraction) * step;
            let expected = lift[index] + fraction * (lift[(index + 1) % 8] - lift[index]);
            let got = curve.at(angle);
            assert!(
                (got - expected).abs() < 1e-15,
                "{k} {index} {fraction}: {got} {expected}"
            );
        }
    }
}

/// C_D against lift over diameter: the table interpolates linearly and holds its ends, a set
/// reports the table's value at its own lift over its head diameter, and a cylinder breathing
/// through valves mapped at one C_D everywhere is, to the bit, the cylinder at that constant;
/// a rising map lies between its end values' constants.
#[test]
fn discharge_mapped_against_lift_over_diameter() {
    let table = LiftDischarge::new(&[(0.0, 0.3), (0.1, 0.5), (0.25, 0.7)]).unwrap();
    for (l, c) in [
        (0.0, 0.3),
        (0.05, 0.4),
        (0.1, 0.5),
        (0.175, 0.6),
        (0.25, 0.7),
    ] {
        assert!((table.at(l) - c).abs() < 1e-15, "{l}");
    }
    assert_eq!((table.at(-1.0), table.at(9.0)), (0.3, 0.7));
    for bad in [
        vec![(0.0, 0.5)],
        vec![(0.1, 0.5), (0.1, 0.6)],
        vec![(0.0, 0.5), (0.1, 1.2)],
        vec![(-0.1, 0.5), (0.1, 0.6)],
        vec![(0.0, f64::NAN), (0.1, 0.6)],
    ] {
        assert!(LiftDischarge::new(&bad).is_err(), "{bad:?}");
    }
    let mut mapped = set(RpmMap::constant(0.0), RpmMap::constant(1.0), 0.0);
    mapped.discharge = Some(table.clone());
    for deg in [400.0, 430.0, 470.0, 520.0] {
        let a = f64::to_radians(deg);
        let by_hand = table.at(mapped.lift(a, 300.0) / 0.03);
        assert_eq!(mapped.discharge_coefficient(a, 300.0), Some(by_hand));
    }
    // a cylinder through these valves (the intake mapped, the exhaust likewise)
    let m = Mechanism::new(CrankGeometry {
        crank_radius: 0.04,
        rod_length: 0.14,
        crank_offset: 0.0,
        pin_offset: 0.0,
        bore: 0.08,
        compression_ratio: 10.0,
        rod_cg_from_big_end: 0.04,
    })
    .unwrap();
    let mut exhaust = set(RpmMap::constant(0.0), RpmMap::constant(1.0), 0.0);
    exhaust.peak_angle = 250f64.to_radians();
    let valvetrain = |table: Option<LiftDischarge>| CamValvetrain {
        intake: ValveSet {
            discharge: table.clone(),
            ..set(RpmMap::constant(0.0), RpmMap::constant(1.0), 0.0)
        },
        exhaust: ValveSet {
            discharge: table,
            ..exhaust.clone()
        },
    };
    let inducted = |v: &CamValvetrain, cd: f64| {
        let s = MotoredSettings {
            speed: rpm_to_rad_s(3000.0),
            manifold: Reservoir {
                pressure: 0.9e5,
                temperature: 300.0,
            },
            exhaust: Reservoir {
                pressure: 1.05e5,
                temperature: 300.0,
            },
            discharge_coefficient: cd,
            steps_per_cycle: 720,
            tolerance: DEFAULT_TOLERANCE,
            combustion: None,
            wall_heat: None,
        };
        motored_cycles(&GasModel::nasa_air(), &m, v, &s, 3, |_| {}).unwrap()[2].inducted_mass
    };
    let flat = LiftDischarge::new(&[(0.0, 0.7), (1.0, 0.7)]).unwrap();
    assert_eq!(
        inducted(&valvetrain(Some(flat)), 0.2),
        inducted(&valvetrain(None), 0.7)
    );
    let rising = inducted(&valvetrain(Some(table)), 0.7);
    let (low, high) = (
        inducted(&valvetrain(None), 0.3),
        inducted(&valvetrain(None), 0.7),
    );
    assert!(low < rising && rising < high, "{low} {rising} {high}");
}

/// A raised-cosine hump of `height` (m) centred on sample `centre` of `n`, `half_width` samples
/// either side of it to zero lift, at sample `k` (periodic).
fn hump(k: usize, n: usize, centre: usize, half_width: usize, height: f64) -> f64 {
    let d = (k as isize - centre as isize).rem_euclid(n as isize);
    let d = d.min(n as isize - d) as f64;
    if d < half_width as f64 {
        0.5 * height * (1.0 + (PI * d / half_width as f64).cos())
    } else {
        0.0
    }
}

#[test]
fn lift_events_time_the_highest_event_not_a_second_one() {
    // a 3 mm event over samples 10–30 and a 1 mm one wrapping round the end, 95–5 (of 100):
    // the old scan (the last opening, the last closing) paired the small event's opening (95)
    // with the large one's closing (30)
    let n = 100;
    let lift: Vec<f64> = (0..n)
        .map(|k| hump(k, n, 20, 10, 3e-3) + hump(k, n, 0, 5, 1e-3))
        .collect();
    // the main hump is above zero lift at samples 11..=29, the small at 96..=99, 0..=4
    assert_eq!(lift_events(&lift, 0.0), Some((11, 30)));
    // above the small event's peak, the same event at its own crossings: cos(π d/10) > 1/3
    // for d ≤ 3, so samples 17..=23
    assert_eq!(lift_events(&lift, 2e-3), Some((17, 24)));
    // a lift that never falls back to the check lift never seats
    let lifted: Vec<f64> = lift.iter().map(|l| l + 0.5e-3).collect();
    assert_eq!(lift_events(&lifted, 0.1e-3), None);
    assert_eq!(lift_events(&lift, 3e-3), None);
    // a NaN sample is closed: not the peak, and an event's end
    let mut gapped = lift.clone();
    gapped[25] = f64::NAN;
    assert_eq!(lift_events(&gapped, 0.0), Some((11, 25)));
    assert_eq!(lift_events(&[f64::NAN; 8], 0.0), None);
    assert_eq!(lift_events(&[], 0.0), None);
}

proptest! {
    #![proptest_config(config(500, concat!(env!("CARGO_MANIFEST_DIR"), "/../proptest-regressions/analytic-valvetrain.txt")))]

    /// On a curve of two separate humps, the events are the higher hump's, read off the set of
    /// its own samples above the check lift (the hump alone, without the other): its first
    /// such sample and the one after its last.
    #[test]
    fn lift_events_are_the_higher_humps_crossings(
        n in 64usize..2000,
        centre_fraction in 0.0..1.0f64,
        width_fraction in 0.02..0.2f64,
        second_width_fraction in 0.01..0.1f64,
        second_height in 0.0..0.95f64,
        check_fraction in 0.0..0.99f64,
    ) {
        let centre = (centre_fraction * n as f64) as usize % n;
        let half_width = ((width_fraction * n as f64) as usize).max(2);
        let second_half_width = ((second_width_fraction * n as f64) as usize).max(1);
        // the second hump opposite the first: they never overlap (the widths sum below n/2)
        let second_centre = (centre + n / 2) % n;
        let height = 8e-3;
        let main = |k: usize| hump(k, n, centre, half_width, height);
        let lift: Vec<f64> = (0..n)
            .map(|k| main(k) + hump(k, n, second_centre, second_half_width, second_height * height))
            .collect();
        let check = check_fraction * height;
        // the main hump's samples above the check lift, in order round the cycle from its start
        let start = (centre + n - half_width) % n;
        let above: Vec<usize> = (0..2 * half_width)
            .map(|d| (start + d) % n)
            .filter(|&k| main(k) > check)
            .collect();
        prop_assume!(!above.is_empty());
        let expected = (above[0], (above[above.len() - 1] + 1) % n);
        prop_assert_eq!(lift_events(&lift, check), Some(expected));
    }
}
