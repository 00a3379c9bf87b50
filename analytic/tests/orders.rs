//! Torque orders against a direct evaluation of the Fourier integral, and the inline four's
//! cancellation of every odd order.

mod common;

use common::appendix_a_train;
use std::f64::consts::PI;
use vengine_analytic::*;

fn train(order: &[i64]) -> Cranktrain {
    appendix_a_train(order)
}

#[test]
fn orders_equal_the_fourier_integral() {
    let t = train(&[1]);
    let omega = rpm_to_rad_s(6000.0);
    let n = 720;
    let samples: Vec<f64> = (0..n)
        .map(|k| t.inertia_torque(4.0 * PI * k as f64 / n as f64, omega, 0.0))
        .collect();
    let orders = harmonic_orders(&samples, 2, 6.0);
    // the integral (1/π)∫₀^{2π}… per revolution, by a fine trapezoid rule (spectrally exact for
    // a smooth periodic integrand), independent of the FFT
    let fine = 20_000;
    for o in orders
        .iter()
        .filter(|o| o.order >= 1.0 && o.order.fract() == 0.0)
    {
        let (mut a, mut b) = (0.0, 0.0);
        for k in 0..fine {
            let theta = 2.0 * PI * k as f64 / fine as f64;
            let torque = t.inertia_torque(theta, omega, 0.0);
            a += torque * (o.order * theta).cos();
            b += torque * (o.order * theta).sin();
        }
        let (a, b) = (2.0 * a / fine as f64, 2.0 * b / fine as f64);
        let amplitude = a.hypot(b);
        assert!(
            (o.amplitude - amplitude).abs() < 1e-9 * amplitude.max(1.0),
            "order {}: {} vs {amplitude}",
            o.order,
            o.amplitude
        );
        if amplitude > 1e-6 {
            // A·cos(kθ + φ) = A cos φ cos kθ − A sin φ sin kθ
            let phase = (-b).atan2(a);
            let d = (o.phase - phase + PI).rem_euclid(2.0 * PI) - PI;
            assert!(
                d.abs() < 1e-9,
                "order {} phase {} vs {phase}",
                o.order,
                o.phase
            );
        }
    }
    // at constant speed the inertia torque has no mean
    assert!(orders[0].amplitude < 1e-9);
}

#[test]
fn an_inline_four_cancels_every_odd_order() {
    let t = train(&[1, 3, 4, 2]);
    let omega = rpm_to_rad_s(6000.0);
    let n = 720;
    let total: Vec<f64> = (0..n)
        .map(|k| t.inertia_torque(4.0 * PI * k as f64 / n as f64, omega, 0.0))
        .collect();
    let orders = harmonic_orders(&total, 2, 8.0);
    let peak = orders.iter().map(|o| o.amplitude).fold(0.0, f64::max);
    for o in &orders {
        if (o.order / 2.0).fract() != 0.0 {
            assert!(
                o.amplitude < 1e-12 * peak,
                "order {}: {}",
                o.order,
                o.amplitude
            );
        }
    }
    let second = orders.iter().find(|o| o.order == 2.0).unwrap();
    assert_eq!(second.amplitude, peak, "the second order dominates");
}
