//! Phasing, cycle angle and crankcase volume of multi-cylinder engines.

mod common;

use common::*;
use proptest::prelude::*;
use std::f64::consts::PI;
use vengine_analytic::*;

fn appendix_a() -> Mechanism {
    Mechanism::new(appendix_a_geometry()).unwrap()
}

fn degrees(phases: &[f64]) -> Vec<f64> {
    phases
        .iter()
        .map(|p| (p.to_degrees() * 1e9).round() / 1e9)
        .collect()
}

#[test]
fn firing_order_1342_gives_table_4_2() {
    let p = phases_from_firing_order(Strokes::Four, &[1, 3, 4, 2]).unwrap();
    assert_eq!(degrees(&p), [0.0, 540.0, 180.0, 360.0]);
}

#[test]
fn three_cylinders_1_2_3() {
    let p = phases_from_firing_order(Strokes::Four, &[1, 2, 3]).unwrap();
    assert_eq!(degrees(&p), [0.0, 240.0, 480.0]);
    let p = phases_from_firing_order(Strokes::Two, &[1, 3, 2]).unwrap();
    assert_eq!(degrees(&p), [0.0, 240.0, 120.0]);
}

#[test]
fn bad_firing_orders_are_rejected_with_a_reason() {
    for (order, needle) in [
        (&[][..], "names no cylinder"),
        (&[1, 2, 2][..], "appears twice"),
        (&[1, 2, 5][..], "outside 1..=3"),
        (&[0, 1][..], "outside 1..=2"),
        (&[-1, 1][..], "outside 1..=2"),
        (&[2, 1][..], "begin with cylinder 1"),
    ] {
        let err = phases_from_firing_order(Strokes::Four, order).unwrap_err();
        assert!(err.to_string().contains(needle), "{order:?}: {err}");
    }
}

#[test]
fn bad_phases_are_rejected() {
    let m = appendix_a();
    for (phases, needle) in [
        (vec![], "at least one"),
        (vec![0.0, f64::NAN], "non-finite"),
        (vec![0.0, 4.0 * PI], "outside [0, 720"),
        (vec![0.0, -0.1], "outside"),
        (vec![0.1, 0.0], "cylinder 1 must have phase 0"),
    ] {
        let err = Engine::new(m, Strokes::Four, phases).unwrap_err();
        assert!(err.to_string().contains(needle), "{err}");
    }
    assert!(Engine::new(m, Strokes::Two, vec![0.0, 2.0 * PI]).is_err());
}

proptest! {
    #![proptest_config(config(1000, concat!(env!("CARGO_MANIFEST_DIR"), "/../proptest-regressions/analytic-engine.txt")))]

    /// Each cylinder is at TDC, at rest, at the start of its own cycle when θ equals its phase;
    /// the phases are equally spaced in firing order (Eq. 4.31–4.34, corrected).
    #[test]
    fn each_cylinder_reaches_tdc_at_its_phase(
        g in geometry(), n in 1usize..13, two_stroke in any::<bool>(), seed in any::<u64>()
    ) {
        let strokes = if two_stroke { Strokes::Two } else { Strokes::Four };
        // A random firing order beginning with 1.
        let mut order: Vec<i64> = (2..=n as i64).collect();
        let mut state = seed | 1;
        for i in (1..order.len()).rev() {
            state ^= state << 13; state ^= state >> 7; state ^= state << 17;
            order.swap(i, (state % (i as u64 + 1)) as usize);
        }
        order.insert(0, 1);
        let e = Engine::from_firing_order(mechanism(g), strokes, &order).unwrap();
        let interval = strokes.cycle_angle() / n as f64;
        for (position, &cyl) in order.iter().enumerate() {
            let index = (cyl - 1) as usize;
            let phase = e.phases()[index];
            prop_assert!((phase - interval * position as f64).abs() < 1e-12);
            let s = e.evaluate_cylinder(index, phase, 100.0, 0.0);
            let tol = 64.0 * f64::EPSILON * (g.rod_length + g.crank_radius);
            prop_assert!(s.piston_position.abs() <= tol, "cyl {cyl} x {}", s.piston_position);
            prop_assert!(s.piston_velocity.abs() <= 100.0 * tol);
            prop_assert!(e.cylinder_cycle_angle(index, phase).abs() < 1e-12
                || (strokes.cycle_angle() - e.cylinder_cycle_angle(index, phase)).abs() < 1e-12);
            // ψ = φ_TDC + θ − ζ: at θ = ζ the crank is at the angle of obliquity.
            prop_assert!((e.cylinder_crank_angle(index, phase) - e.mechanism().obliquity_tdc()).abs() < 1e-12);
        }
    }

    /// The gas volumes move but their total does not: crankcase volume plus every cylinder
    /// volume is constant (Eq. 4.36 against Eq. 4.28), and the crankcase rate is the time
    /// derivative of the crankcase volume (jet).
    #[test]
    fn crankcase_and_cylinders_conserve_volume(
        g in geometry(), n in 1usize..9, theta in -30.0f64..30.0, omega in -1600.0f64..1600.0
    ) {
        let order: Vec<i64> = (1..=n as i64).collect();
        let e = Engine::from_firing_order(mechanism(g), Strokes::Four, &order).unwrap();
        let m = e.mechanism();
        let reference = 0.004;
        let mut states = vec![CylinderState::default(); n];
        e.evaluate_all(theta, omega, 0.0, &mut states);
        let cylinders: f64 = states.iter().map(|s| s.volume).sum();
        let total = e.crankcase_volume(reference, theta) + cylinders;
        let expected = reference + m.piston_area() * e.total_piston_position(0.0) + n as f64 * m.tdc_volume();
        let tol = 64.0 * f64::EPSILON * (reference + n as f64 * m.bdc_volume());
        prop_assert!((total - expected).abs() <= tol, "total {total} expected {expected}");
        let rate_sum: f64 = states.iter().map(|s| s.volume_rate).sum();
        let rate = e.crankcase_volume_rate(theta, omega);
        prop_assert!((rate + rate_sum).abs() <= 64.0 * f64::EPSILON * rate_sum.abs().max(m.piston_area() * omega.abs() * g.crank_radius));
        // jet derivative of Σ x_cyl
        let mut x_rate = 0.0;
        for &phase in e.phases() {
            let psi = m.crank_angle(theta - phase);
            let j = jet_positions(&g, Jet::seed(psi, omega, 0.0));
            x_rate += -j.pin.d1;
        }
        let sc = scales(&g, 0.0, omega, 0.0).velocity.max(scales(&g, PI / 2.0, omega, 0.0).velocity);
        prop_assert!((rate + m.piston_area() * x_rate).abs() <= m.piston_area() * 64.0 * n as f64 * f64::EPSILON * sc);
    }

    /// The cycle angle lies in [0, period) and differs from θ by whole cycles.
    #[test]
    fn cycle_angle_is_the_remainder(theta in -1e6f64..1e6, two_stroke in any::<bool>()) {
        let strokes = if two_stroke { Strokes::Two } else { Strokes::Four };
        let period = strokes.cycle_angle();
        let c = cycle_angle(theta, strokes);
        prop_assert!((0.0..period).contains(&c));
        let cycles = (theta - c) / period;
        prop_assert!((cycles - cycles.round()).abs() < 1e-9, "cycles {cycles}");
    }

    /// A cycle table row equals the per-cylinder evaluations.
    #[test]
    fn cycle_table_matches_evaluations(g in geometry(), step_deg in 0.5f64..30.0, omega in -1600.0f64..1600.0, alpha in -3e4f64..3e4) {
        let e = Engine::from_firing_order(mechanism(g), Strokes::Four, &[1, 3, 4, 2]).unwrap();
        let table = e.cycle_table(step_deg.to_radians(), omega, alpha).unwrap();
        prop_assert_eq!(table.len(), (720.0 / step_deg).ceil() as usize);
        prop_assert_eq!(table.cylinder_count(), 4);
        for p in 0..table.len() {
            let theta = table.engine_angle(p);
            prop_assert!(theta < 4.0 * PI);
            for i in 0..4 {
                let got = table.state(p, i);
                let want = e.evaluate_cylinder(i, theta, omega, alpha);
                let sc = scales(&g, want.crank_angle, omega, alpha);
                prop_assert!((got.piston_acceleration - want.piston_acceleration).abs() <= 1024.0 * f64::EPSILON * sc.acceleration);
            }
        }
    }
}

#[test]
fn crankcase_volume_is_the_reference_at_cylinder_1_tdc() {
    // Appendix A: "VcTDC = crankcase volume, Cyl-1 at TDC".
    let e = Engine::from_firing_order(appendix_a(), Strokes::Four, &[1, 2, 3]).unwrap();
    assert_eq!(e.crankcase_volume(0.004, 0.0), 0.004);
    // One revolution later cylinder 1 is again at TDC and the others are where they were.
    assert!((e.crankcase_volume(0.004, 2.0 * PI) - 0.004).abs() < 1e-17);
}

#[test]
fn cycle_angle_of_tiny_negative_angles_stays_below_the_period() {
    // Regression: f64::rem_euclid(-1e-20, 4π) rounds to exactly 4π.
    assert_eq!((-1e-20f64).rem_euclid(4.0 * PI), 4.0 * PI);
    assert_eq!(cycle_angle(-1e-20, Strokes::Four), 0.0);
    assert_eq!(cycle_angle(-1e-20, Strokes::Two), 0.0);
}

#[test]
fn cycle_table_has_720_rows_at_one_degree() {
    let e = Engine::from_firing_order(appendix_a(), Strokes::Four, &[1, 3, 4, 2]).unwrap();
    let t = e.cycle_table(1f64.to_radians(), 300.0, 0.0).unwrap();
    assert_eq!(t.len(), 720);
    let t = Engine::from_firing_order(appendix_a(), Strokes::Two, &[1, 2])
        .unwrap()
        .cycle_table(1f64.to_radians(), 300.0, 0.0)
        .unwrap();
    assert_eq!(t.len(), 360);
    assert!(e.cycle_table(0.0, 1.0, 0.0).is_err());
    assert!(e.cycle_table(f64::NAN, 1.0, 0.0).is_err());
}

#[test]
fn cylinders_1_and_4_of_a_1342_four_move_together() {
    // Thesis Ch. 4.8: V_cyl1 = V_cyl4 and V_cyl2 = V_cyl3.
    let e = Engine::from_firing_order(appendix_a(), Strokes::Four, &[1, 3, 4, 2]).unwrap();
    for i in 0..72 {
        let theta = (i as f64 * 10.0).to_radians();
        let v: Vec<f64> = (0..4)
            .map(|c| e.evaluate_cylinder(c, theta, 0.0, 0.0).volume)
            .collect();
        assert!((v[0] - v[3]).abs() < 1e-18 && (v[1] - v[2]).abs() < 1e-18);
    }
}
