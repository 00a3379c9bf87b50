//! The variable valvetrain: maps, phasing, rocker ratio, clearance, timing and overlap.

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
