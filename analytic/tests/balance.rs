//! Shaking forces and moments: the classic balance results of inline, V, flat and boxer layouts,
//! and the momentum balance over any layout.

mod common;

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
    let e = Engine::from_firing_order(m, Strokes::Four, order)
        .unwrap()
        .with_placements(&inline_placements(order.len(), 0.1))
        .unwrap();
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
        .map(|k| t.shaking(2.0 * PI * k as f64 / n as f64, omega, 0.0, counterweight))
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
                r[1..].iter().all(|a| *a < 1e-10 * scale),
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
        let f = t.shaking(theta, omega, 0.0, 0.0);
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

// ---- Layouts beyond inline: banks, pins, positions along the crankshaft ----

fn layout(
    banks_deg: &[f64],
    pins_deg: &[f64],
    z: &[f64],
    order: &[i64],
    offset: f64,
) -> Cranktrain {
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
    let banks: Vec<f64> = banks_deg.iter().map(|d| d.to_radians()).collect();
    let pins: Vec<f64> = pins_deg.iter().map(|d| d.to_radians()).collect();
    let tdc = tdc_engine_angles(&banks, &pins);
    let phases = phases_from_layout(Strokes::Four, &tdc, order).unwrap();
    let placements: Vec<Placement> = banks
        .iter()
        .zip(z)
        .map(|(&bank_angle, &axial_position)| Placement {
            bank_angle,
            axial_position,
        })
        .collect();
    let e = Engine::new(m, Strokes::Four, phases)
        .unwrap()
        .with_placements(&placements)
        .unwrap();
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

/// m_rec·K·ω² of the test parts at 6000 rpm: the primary force of one cylinder.
fn primary_scale() -> f64 {
    (0.45 + 0.55 * 0.04 / 0.14) * 0.04 * rpm_to_rad_s(6000.0).powi(2)
}

/// Firing intervals (deg) along the firing order, the wrap-around included.
fn intervals(t: &Cranktrain, order: &[i64]) -> Vec<f64> {
    let p = t.engine().phases();
    let mut v: Vec<f64> = order
        .windows(2)
        .map(|w| (p[(w[1] - 1) as usize] - p[(w[0] - 1) as usize]).to_degrees())
        .collect();
    v.push(720.0 - p[(order[order.len() - 1] - 1) as usize].to_degrees());
    v.iter().map(|d| (d * 1e6).round() / 1e6).collect()
}

/// 90° V-twin on one pin: the primary force is a vector of constant length m_rec·K·ω² turning
/// with the pin, so a counterweight of one reciprocating mass (half per cylinder) removes it;
/// the secondary is horizontal, √2 times one cylinder's.
#[test]
fn ninety_degree_v_twin() {
    let order = [1, 2];
    let t = layout(&[-45.0, 45.0], &[0.0, 0.0], &[0.0, -0.02], &order, 0.0);
    assert_eq!(intervals(&t, &order), [450.0, 270.0]);
    let scale = primary_scale();
    let bare = at(&orders(&t, 0.0), 1.0);
    assert!((bare[1] / scale - 1.0).abs() < 1e-9, "{bare:?}");
    assert!((bare[2] / scale - 1.0).abs() < 1e-9, "{bare:?}");
    let balanced = at(&orders(&t, 0.5), 1.0);
    assert!(
        balanced[1] < 1e-9 * scale && balanced[2] < 1e-9 * scale,
        "{balanced:?}"
    );
    // one upright cylinder's secondary, from its own engine
    let single = at(&orders(&train(&[1], 0.0), 0.0), 2.0)[2];
    let second = at(&orders(&t, 0.0), 2.0);
    assert!(second[2] < 1e-9 * scale, "{second:?}");
    assert!((second[1] / (2f64.sqrt() * single) - 1.0).abs() < 1e-9);
}

/// A 90° V8, odd cylinders in the bank at +45°, cylinders 2k−1 and 2k side by side on throw
/// k (at `throws`, degrees), throws 0.11 m apart.
fn v8(throws: [f64; 4], order: &[i64]) -> Cranktrain {
    let banks: Vec<f64> = (1..=8)
        .map(|i| if i % 2 == 1 { 45.0 } else { -45.0 })
        .collect();
    let pins: Vec<f64> = (0..8).map(|i| throws[i / 2]).collect();
    let z: Vec<f64> = (0..8).map(|i| -0.11 * (i / 2) as f64).collect();
    layout(&banks, &pins, &z, order, 0.0)
}

/// Crossplane V8 (pins 0-90-270-180°, firing 1-8-4-3-6-5-7-2, odd cylinders in the bank turned
/// with the rotation): even firing, no primary or secondary free force, no secondary moment;
/// the primary couple is there without counterweights and gone with half a reciprocating mass
/// per cylinder (a full one per throw). Its 4th order is not balanced: in each 90° pair the two
/// cylinders' 4th-order forces are in phase and add vertically, and 4ψ is alike on all four
/// throws: 8·cos 45° times one cylinder's.
#[test]
fn crossplane_v8() {
    let order = [1, 8, 4, 3, 6, 5, 7, 2];
    let t = v8([0.0, 90.0, 270.0, 180.0], &order);
    assert!(intervals(&t, &order).iter().all(|&d| d == 90.0));
    let scale = primary_scale();
    for cw in [0.0, 0.5] {
        let o = orders(&t, cw);
        for order in [1.0, 2.0] {
            let r = at(&o, order);
            assert!(r[1] < 1e-10 * scale && r[2] < 1e-10 * scale, "{cw}: {r:?}");
        }
        let second = at(&o, 2.0);
        assert!(
            second[3] < 1e-10 * scale && second[4] < 1e-10 * scale,
            "{second:?}"
        );
        let fourth = at(&o, 4.0);
        let single = at(&orders(&train(&[1], 0.0), 0.0), 4.0)[2];
        assert!(fourth[1] < 1e-10 * scale, "{fourth:?}");
        assert!((fourth[2] / (8.0 * 0.5f64.sqrt() * single) - 1.0).abs() < 1e-9);
    }
    let bare = at(&orders(&t, 0.0), 1.0);
    assert!(
        bare[3].hypot(bare[4]) > 0.01 * scale,
        "primary couple {bare:?}"
    );
    let balanced = at(&orders(&t, 0.5), 1.0);
    assert!(
        balanced[3] < 1e-10 * scale && balanced[4] < 1e-10 * scale,
        "{balanced:?}"
    );
}

/// Flatplane V8 (two inline-4 banks at 90°, pins 0-180-180-0°, an even firing order of that
/// layout): primary balanced, a horizontal secondary force.
#[test]
fn flatplane_v8() {
    let order = [1, 4, 3, 2, 7, 6, 5, 8];
    let t = v8([0.0, 180.0, 180.0, 0.0], &order);
    assert!(intervals(&t, &order).iter().all(|&d| d == 90.0));
    let scale = primary_scale();
    let o = orders(&t, 0.0);
    let first = at(&o, 1.0);
    assert!(first[1..].iter().all(|a| *a < 1e-10 * scale), "{first:?}");
    let second = at(&o, 2.0);
    assert!(second[2] < 1e-10 * scale, "vertical secondary {second:?}");
    // each bank's secondary is four cylinders' in phase, along its axis; the two banks' cancel
    // vertically and add horizontally: 4·√2 times one cylinder's
    let single = at(&orders(&train(&[1], 0.0), 0.0), 2.0)[2];
    assert!((second[1] / (4.0 * 2f64.sqrt() * single) - 1.0).abs() < 1e-9);
}

/// Flat-four boxer (1-3 in one bank, 2-4 opposite, pins 0-180-180-0°, firing 1-3-2-4): even
/// firing, no free force of any order, no primary couple, a secondary rocking couple from the
/// opposed cylinders' offset along the crankshaft.
#[test]
fn flat_four_boxer() {
    let order = [1, 3, 2, 4];
    let t = layout(
        &[90.0, -90.0, 90.0, -90.0],
        &[0.0, 180.0, 180.0, 0.0],
        &[0.0, -0.05, -0.11, -0.16],
        &order,
        0.0,
    );
    assert_eq!(intervals(&t, &order), [180.0; 4]);
    let scale = primary_scale();
    let o = orders(&t, 0.0);
    for r in o.iter().filter(|r| r[0] > 0.0) {
        assert!(r[1] < 1e-10 * scale && r[2] < 1e-10 * scale, "{r:?}");
    }
    let first = at(&o, 1.0);
    assert!(
        first[3] < 1e-10 * scale && first[4] < 1e-10 * scale,
        "{first:?}"
    );
    // the couple of the pairs (1,2) and (3,4): each pair's secondary forces are equal and
    // opposite... in the bank's x direction at ±90°, i.e. engine x, 0.05 m apart, and the two
    // pairs' act in antiphase 0.11 m apart: |M_y| = 2·0.05·(one cylinder's secondary)
    let single = at(&orders(&train(&[1], 0.0), 0.0), 2.0)[2];
    let second = at(&o, 2.0);
    assert!(second[3] < 1e-10 * scale, "{second:?}");
    assert!(
        (second[4] / (2.0 * 0.05 * single) - 1.0).abs() < 1e-9,
        "{} vs {}",
        second[4],
        2.0 * 0.05 * single
    );
}

/// Boxer twin (BMW): opposed, pins 180° apart, offset along the crank: forces balanced, a
/// primary couple m_rec·K·ω²·Δz.
#[test]
fn boxer_twin() {
    let order = [1, 2];
    let t = layout(&[90.0, -90.0], &[0.0, 180.0], &[0.0, -0.07], &order, 0.0);
    assert_eq!(intervals(&t, &order), [360.0, 360.0]);
    let scale = primary_scale();
    let o = orders(&t, 0.0);
    for r in o.iter().filter(|r| r[0] > 0.0) {
        assert!(r[1] < 1e-10 * scale && r[2] < 1e-10 * scale, "{r:?}");
    }
    let first = at(&o, 1.0);
    assert!((first[4] / (scale * 0.07) - 1.0).abs() < 1e-9, "{first:?}");
}

mod layout_properties {
    use super::*;
    use proptest::prelude::*;

    const LAYOUT_REGRESSIONS: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../proptest-regressions/analytic-layouts.txt"
    );

    /// Engine-frame positions of every moving mass of a layout at engine angle θ, each with its
    /// mass: pistons, rods' centres of mass and counterweights, from the positions alone (the
    /// mechanism's pin position, the rod centre of mass, the pin's angle) rotated by the bank.
    fn masses_at(t: &Cranktrain, cw: f64, theta: f64) -> Vec<(f64, [f64; 3])> {
        let e = t.engine();
        let m = t.cylinder().masses();
        let g = e.mechanism().geometry();
        let lambda = g.rod_cg_from_big_end / g.rod_length;
        let m_cw = m.rod_mass * (1.0 - lambda) + cw * (m.piston_mass + m.rod_mass * lambda);
        let mut out = Vec::new();
        for (i, p) in e.placements().iter().enumerate() {
            let s = e.evaluate_cylinder(i, theta, 0.0, 0.0);
            let (sb, cb) = p.bank_angle.sin_cos();
            let turn = |x: f64, y: f64| [x * cb + y * sb, -x * sb + y * cb, p.axial_position];
            let (sp, cp) = s.crank_angle.sin_cos();
            out.push((
                m.piston_mass,
                turn(-e.mechanism().total_offset(), s.pin_position),
            ));
            out.push((m.rod_mass, turn(s.rod_cg_x, s.rod_cg_y)));
            out.push((m_cw, turn(-g.crank_radius * sp, -g.crank_radius * cp)));
        }
        out
    }

    proptest! {
        #![proptest_config(common::config(64, LAYOUT_REGRESSIONS))]

        /// Free force = −dP/dt and free moments = −dH/dt about the crank's middle, with
        /// P and H from the masses' positions by central differences at constant speed, for
        /// any layout (banks, pins, positions, offset, counterweight).
        #[test]
        fn free_forces_and_moments_are_momentum_rates(
            cylinders in proptest::collection::vec(
                (-180.0f64..180.0, 0.0f64..360.0, -0.6f64..0.6), 1..7),
            offset in -0.01f64..0.01,
            cw in 0.0f64..1.0,
            theta in 0.0f64..12.6,
        ) {
            let banks: Vec<f64> = cylinders.iter().map(|c| c.0).collect();
            let pins: Vec<f64> = cylinders.iter().map(|c| c.1).collect();
            let z: Vec<f64> = cylinders.iter().map(|c| c.2).collect();
            // a two-stroke-like phasing (every TDC fires) keeps any layout valid
            let m = Mechanism::new(CrankGeometry {
                crank_radius: 0.04, rod_length: 0.14, crank_offset: 0.0, pin_offset: offset,
                bore: 0.086, compression_ratio: 10.0, rod_cg_from_big_end: 0.04,
            }).unwrap();
            let rad: Vec<f64> = banks.iter().map(|d| d.to_radians()).collect();
            let tdc = tdc_engine_angles(&rad, &pins.iter().map(|d| d.to_radians()).collect::<Vec<_>>());
            let placements: Vec<Placement> = rad.iter().zip(&z)
                .map(|(&bank_angle, &axial_position)| Placement { bank_angle, axial_position })
                .collect();
            let e = Engine::new(m, Strokes::Two, tdc).unwrap().with_placements(&placements).unwrap();
            let t = Cranktrain::new(e, MassProperties { piston_mass: 0.45, rod_mass: 0.55,
                rod_inertia: 2.5e-3, crankshaft_inertia: 0.2 }).unwrap();
            // the engine's built pins agree with the ones given
            for (i, &pin) in pins.iter().enumerate() {
                let d = (t.engine().pin_angle(i) - (pin - pins[0]).to_radians())
                    .rem_euclid(2.0 * PI);
                prop_assert!(d.min(2.0 * PI - d) < 1e-9);
            }
            let omega = 400.0;
            let h = 1e-4;
            let middle = z.iter().sum::<f64>() / z.len() as f64;
            let (a, b, c) = (masses_at(&t, cw, theta - h), masses_at(&t, cw, theta),
                masses_at(&t, cw, theta + h));
            // second differences of Σ m·r and of Σ m·(z − z̄)·r: d²/dt² = ω²·d²/dθ²
            let mut rate = [0.0f64; 4];
            for ((ma, ra), ((_, rb), (_, rc))) in a.iter().zip(b.iter().zip(&c)) {
                let acc = |k: usize| omega * omega * (ra[k] - 2.0 * rb[k] + rc[k]) / (h * h);
                let arm = rb[2] - middle;
                rate[0] += ma * acc(0);
                rate[1] += ma * acc(1);
                // H_x = −Σ m·z·v_y, H_y = Σ m·z·v_x (v_z = 0)
                rate[2] -= ma * arm * acc(1);
                rate[3] += ma * arm * acc(0);
            }
            let f = t.shaking(theta, omega, 0.0, cw);
            let scale = 1.0 * 0.04 * omega * omega * z.len() as f64;
            let got = [f.force_x, f.force_y, f.moment_x, f.moment_y];
            for k in 0..4 {
                prop_assert!((got[k] + rate[k]).abs() < 2e-5 * scale,
                    "component {k}: {} vs {}", got[k], -rate[k]);
            }
        }
    }
}
