//! Shaking forces and moments: the classic balance results of inline engines.

use std::f64::consts::PI;
use vengine_analytic::*;

fn train(order: &[i64], offset: f64) -> Cranktrain {
    let m = Mechanism::new(CrankGeometry {
        crank_radius: 0.04,
        rod_length: 0.14,
        crank_offset: 0.0,
        pin_offset: offset,
        bore: 0.086,
        compression_ratio: 10.0,
        rod_cg_from_big_end: 0.04,
    })
    .unwrap();
    let e = Engine::from_firing_order(m, Strokes::Four, order).unwrap();
    Cranktrain::new(
        e,
        MassProperties {
            piston_mass: 0.45,
            rod_mass: 0.55,
            rod_inertia: 2.5e-3,
            crankshaft_inertia: 0.2,
        },
    )
    .unwrap()
}

/// (force_x, force_y, moment_x, moment_y) order amplitudes over one revolution.
fn orders(t: &Cranktrain, counterweight: f64) -> Vec<[f64; 5]> {
    let n = 1440;
    let omega = rpm_to_rad_s(6000.0);
    let series: Vec<ShakingForces> = (0..n)
        .map(|k| {
            t.shaking(
                2.0 * PI * k as f64 / n as f64,
                omega,
                0.0,
                counterweight,
                0.1,
            )
        })
        .collect();
    let take = |f: fn(&ShakingForces) -> f64| {
        harmonic_orders(&series.iter().map(f).collect::<Vec<_>>(), 1, 8.0)
    };
    let (fx, fy, mx, my) = (
        take(|s| s.force_x),
        take(|s| s.force_y),
        take(|s| s.moment_x),
        take(|s| s.moment_y),
    );
    (0..fx.len())
        .map(|i| {
            [
                fx[i].order,
                fx[i].amplitude,
                fy[i].amplitude,
                mx[i].amplitude,
                my[i].amplitude,
            ]
        })
        .collect()
}

fn at(o: &[[f64; 5]], order: f64) -> [f64; 5] {
    *o.iter().find(|r| r[0] == order).unwrap()
}

#[test]
fn inline_four_primary_balanced_secondary_not() {
    let t = train(&[1, 3, 4, 2], 0.0);
    let o = orders(&t, 0.0);
    let m_rec = 0.45 + 0.55 * 0.04 / 0.14;
    let scale = m_rec * 0.04 * rpm_to_rad_s(6000.0).powi(2);
    let first = at(&o, 1.0);
    assert!(first[1..].iter().all(|a| *a < 1e-9 * scale), "{first:?}");
    let second = at(&o, 2.0);
    // textbook: 4·m_rec·K·ω²·(K/L) in y, to first order in K/L (exact: the 2nd harmonic of the
    // piston acceleration is a little larger)
    let textbook = 4.0 * scale * 0.04 / 0.14;
    assert!(
        (second[2] / textbook - 1.0).abs() < 0.03,
        "{} vs {textbook}",
        second[2]
    );
    // a mirror-symmetric crank: no free moments at all
    assert!(o.iter().all(|r| r[3] < 1e-9 * scale && r[4] < 1e-9 * scale));
}

#[test]
fn inline_six_forces_and_moments_balanced() {
    let t = train(&[1, 5, 3, 6, 2, 4], 0.0);
    let o = orders(&t, 0.0);
    let scale = 0.6 * 0.04 * rpm_to_rad_s(6000.0).powi(2);
    for r in &o {
        if r[0] > 0.0 && (r[0] % 6.0) != 0.0 {
            assert!(
                r[1..].iter().all(|a| *a < 1e-8 * scale),
                "order {}: {r:?}",
                r[0]
            );
        }
    }
}

#[test]
fn inline_three_balanced_forces_but_a_primary_rocking_moment() {
    let t = train(&[1, 2, 3], 0.0);
    let o = orders(&t, 0.0);
    let scale = 0.6 * 0.04 * rpm_to_rad_s(6000.0).powi(2);
    let first = at(&o, 1.0);
    assert!(first[1] < 1e-9 * scale && first[2] < 1e-9 * scale);
    assert!(first[3] > 1e-3 * scale * 0.1, "primary moment {first:?}");
}

/// One cylinder with half its reciprocating mass counterweighted: the primary force is halved
/// along the cylinder and the same amount appears across it.
#[test]
fn single_cylinder_with_a_half_counterweight() {
    let t = train(&[1], 0.0);
    let bare = at(&orders(&t, 0.0), 1.0);
    let half = at(&orders(&t, 0.5), 1.0);
    assert!(
        bare[1] < 1e-9 * bare[2],
        "no counterweight: no primary across the cylinder"
    );
    assert!(
        (half[2] / bare[2] - 0.5).abs() < 1e-9,
        "{} vs {}",
        half[2],
        bare[2]
    );
    assert!((half[1] / bare[2] - 0.5).abs() < 1e-9);
    // the primary itself is m_rec·K·ω² exactly (the rod's share turns with the pin)
    let m_rec = 0.45 + 0.55 * 0.04 / 0.14;
    assert!((bare[2] - m_rec * 0.04 * rpm_to_rad_s(6000.0).powi(2)).abs() < 1e-9 * bare[2]);
}

/// Momentum balance: the free force is minus the rate of change of the moving parts' momentum,
/// checked by a central difference of the momentum computed from the kinematics.
#[test]
fn free_force_is_the_momentum_rate() {
    let t = train(&[1, 3, 4, 2], 0.004);
    let omega = 500.0;
    let m = t.cylinder().masses();
    let momentum = |theta: f64| {
        let mut p = (0.0, 0.0);
        for i in 0..4 {
            let s = t.engine().evaluate_cylinder(i, theta, omega, 0.0);
            p.0 += m.rod_mass * s.rod_cg_vx;
            p.1 += m.piston_mass * s.pin_velocity + m.rod_mass * s.rod_cg_vy;
        }
        p
    };
    for k in 0..36 {
        let theta = k as f64 * 0.1745;
        let dt = 1e-6;
        let (a, b) = (momentum(theta - omega * dt), momentum(theta + omega * dt));
        let rate = ((b.0 - a.0) / (2.0 * dt), (b.1 - a.1) / (2.0 * dt));
        // the momentum counts pistons and rods only: the counterweights of a 1-3-4-2 crank
        // (throws at 0/180/180/0°) cancel each other, so they add nothing to the force
        let f = t.shaking(theta, omega, 0.0, 0.0, 0.1);
        assert!(
            (f.force_x + rate.0).abs() < 1e-5 * (1.0 + rate.0.abs()),
            "{theta}: {} vs {}",
            f.force_x,
            -rate.0
        );
        assert!(
            (f.force_y + rate.1).abs() < 1e-5 * (1.0 + rate.1.abs()),
            "{theta}: {} vs {}",
            f.force_y,
            -rate.1
        );
    }
}
