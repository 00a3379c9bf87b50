//! The throttle against an independent geometric construction, numerical derivatives and
//! limits; the literature models; the table's bound; the TPS chain; orifice flow against the
//! sonic and incompressible limits.

mod common;

use common::config;
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};
use vengine_analytic::*;

fn throttle() -> impl Strategy<Value = Throttle> {
    (0.02f64..0.12, 0.0f64..0.35, 0.0f64..25.0).prop_map(|(bore, shaft, closed)| {
        Throttle::new(ThrottleGeometry {
            bore,
            shaft_diameter: shaft * bore,
            closed_angle: closed.to_radians(),
        })
        .unwrap()
    })
}

fn table_6_1() -> [Throttle; 3] {
    let t = |shaft: f64, closed: f64| {
        Throttle::new(ThrottleGeometry {
            bore: 0.06,
            shaft_diameter: shaft,
            closed_angle: closed.to_radians(),
        })
        .unwrap()
    };
    [t(0.01, 0.0), t(0.02, 0.0), t(0.01, 15.0)]
}

proptest! {
    #![proptest_config(config(2000, concat!(env!("CARGO_MANIFEST_DIR"), "/../proptest-regressions/analytic-throttle.txt")))]

    /// Eq. 6.1–6.9 equal the bore minus the projected plate and shaft, integrated (the thesis'
    /// CAD check, Fig. 6.5).
    #[test]
    fn area_equals_the_geometric_construction(t in throttle(), frac in 0.0f64..=1.0) {
        let alpha = frac * t.wide_open_angle();
        let exact = t.area(alpha);
        let built = t.area_by_construction(alpha);
        prop_assert!((exact - built).abs() <= 1e-12 * t.max_area(), "{exact} vs {built}");
    }

    /// C_th is the derivative of A_th (Richardson central difference), and the printed
    /// Eq. 6.11 equals the simpler form wherever it is defined.
    #[test]
    fn rate_is_the_derivative_of_the_area(t in throttle(), frac in 0.001f64..0.999) {
        let alpha = frac * t.wide_open_angle();
        let h = 1e-4;
        prop_assume!((alpha - t.hidden_angle()).abs() > 20.0 * h);
        let d1 = (t.area(alpha + h) - t.area(alpha - h)) / (2.0 * h);
        let d2 = (t.area(alpha + h / 2.0) - t.area(alpha - h / 2.0)) / h;
        let numeric = (4.0 * d2 - d1) / 3.0;
        let c = t.area_rate_coefficient(alpha);
        let scale = t.geometry().bore * t.plate_diameter();
        prop_assert!((numeric - c).abs() <= 1e-7 * scale, "numeric {numeric} C {c}");
        if let Some(printed) = t.area_rate_coefficient_printed(alpha) {
            prop_assert!((printed - c).abs() <= 1e-12 * scale, "printed {printed} simple {c}");
        } else {
            prop_assert!(alpha >= t.hidden_angle());
        }
        prop_assert!((t.area_rate(alpha, 3.0) - 3.0 * c).abs() <= 1e-15 * scale);
        let (fused_area, fused_rate) = t.area_and_rate_coefficient(alpha);
        prop_assert!((fused_area - t.area(alpha)).abs() <= 1e-15 * t.max_area());
        prop_assert!((fused_rate - c).abs() <= 1e-14 * scale);
    }

    /// Literature model 2 is the accurate model until the plate hides, then undefined.
    #[test]
    fn literature_model_2_holds_until_the_plate_hides(t in throttle(), frac in 0.0f64..=1.0) {
        let alpha = frac * t.wide_open_angle();
        match t.literature_area_2(alpha) {
            Some(a) => prop_assert!((a - t.area(alpha)).abs() <= 1e-11 * t.max_area()),
            None => prop_assert!(alpha > t.hidden_angle() - 1e-12),
        }
    }

    /// The table never differs from the model by more than its stated bound.
    #[test]
    fn table_stays_within_its_bound(t in throttle(), points in 10usize..400, frac in 0.0f64..=1.0) {
        let table = ThrottleTable::new(&t, points).unwrap();
        let alpha = frac * t.wide_open_angle();
        prop_assert!((table.area(alpha) - t.area(alpha)).abs() <= table.area_error_bound() * (1.0 + 1e-9) + 1e-18);
    }
}

#[test]
fn limits_and_continuity() {
    for t in table_6_1() {
        assert_eq!(t.area(0.0), 0.0, "closed");
        assert_eq!(t.area(t.wide_open_angle()), t.max_area(), "wide open");
        assert_eq!(t.area(-0.1), 0.0);
        assert_eq!(t.area(3.0), t.max_area());
        // continuous through the point where the plate hides behind the shaft
        let h = t.hidden_angle();
        assert!((t.area(h - 1e-9) - t.max_area()).abs() < 1e-12 * t.max_area());
        assert!(
            t.area_rate_coefficient(h - 1e-12).abs()
                < 1e-4 * t.geometry().bore * t.plate_diameter()
        );
        assert_eq!(t.area_rate_coefficient(h + 1e-9), 0.0);
        // monotone
        let mut last = -1.0;
        for i in 0..=900 {
            let a = t.area(i as f64 / 900.0 * t.wide_open_angle());
            assert!(a >= last);
            last = a;
        }
    }
    // Eq. 6.3 round trip
    let t = &table_6_1()[2];
    assert!((closed_angle_from_plate(0.06, t.plate_diameter()) - 15f64.to_radians()).abs() < 1e-12);
}

/// Without a shaft the open area is the bore minus the plate's ellipse, πD²/4·(1 − cos(θ_C+α)/cos θ_C),
/// and the approximation (Eq. 6.12) is exact: the shaft is its only error.
#[test]
fn no_shaft_is_the_textbook_ellipse_and_the_approximation_is_exact() {
    for closed in [0.0f64, 10.0, 20.0] {
        let t = Throttle::new(ThrottleGeometry {
            bore: 0.05,
            shaft_diameter: 0.0,
            closed_angle: closed.to_radians(),
        })
        .unwrap();
        for i in 0..=30 {
            let alpha = i as f64 / 30.0 * t.wide_open_angle();
            let c = closed.to_radians();
            let ellipse = PI * 0.05 * 0.05 / 4.0 * (1.0 - (c + alpha).cos() / c.cos());
            assert!((t.area(alpha) - ellipse).abs() < 1e-15, "{closed} {alpha}");
            assert!((t.approximate_area(alpha) - ellipse).abs() < 1e-15);
        }
    }
}

/// Literature model 1 (a circular-plate formula) departs from the accurate model from the start
/// and is undefined past its maximum-area point (thesis Fig. 6.1).
#[test]
fn literature_model_1_departs_from_the_start() {
    let t = &table_6_1()[0];
    let a10 = 10f64.to_radians();
    let m1 = t.literature_area_1(a10).unwrap();
    assert!((m1 - t.area(a10)).abs() > 1e-4 * t.area(a10));
    assert!(t.literature_area_1(t.wide_open_angle()).is_none());
}

/// Literature model 1's own limits: closed (α = 0) its area is zero whatever the shaft (the
/// bracket's a·√(1 − a²) and asin a cancel), and with no shaft it is the textbook ellipse
/// πD²/4·(1 − cos ψ/cos ψ₀), which the accurate model is there.
#[test]
fn literature_model_1_is_closed_at_zero_and_the_ellipse_without_a_shaft() {
    for t in &table_6_1() {
        let closed = t.literature_area_1(0.0).unwrap();
        assert!(closed.abs() < 1e-15, "{closed}");
    }
    for closed_deg in [0.0f64, 15.0] {
        let t = Throttle::new(ThrottleGeometry {
            bore: 0.06,
            shaft_diameter: 0.0,
            closed_angle: closed_deg.to_radians(),
        })
        .unwrap();
        for i in 0..30 {
            let alpha = i as f64 / 30.0 * t.wide_open_angle();
            let m1 = t.literature_area_1(alpha).unwrap();
            assert!(
                (m1 - t.area(alpha)).abs() < 1e-15,
                "{closed_deg}° at {alpha}"
            );
        }
    }
}

/// The approximate rate coefficient (Eq. 6.14–6.15) is the derivative of the approximate area
/// (Eq. 6.12), by central differences, wherever that area is below A_max, and zero once the
/// plate hides.
#[test]
fn approximate_rate_coefficient_is_the_approximate_areas_derivative() {
    for t in &table_6_1() {
        let h = 1e-6;
        let scale = PI * 0.06 * t.plate_diameter() / 4.0;
        let mut compared = 0;
        for i in 1..200 {
            let alpha = i as f64 / 200.0 * t.wide_open_angle();
            if t.approximate_area(alpha + h) >= t.max_area() {
                continue;
            }
            let numeric =
                (t.approximate_area(alpha + h) - t.approximate_area(alpha - h)) / (2.0 * h);
            let coefficient = t.approximate_rate_coefficient(alpha);
            assert!(
                (numeric - coefficient).abs() < 1e-7 * scale,
                "{alpha}: {numeric} against {coefficient}"
            );
            compared += 1;
        }
        assert!(compared > 100, "{compared}");
        assert_eq!(t.approximate_rate_coefficient(t.hidden_angle() + 1e-3), 0.0);
    }
}

#[test]
fn bad_throttles_are_rejected() {
    for (bore, shaft, closed) in [
        (0.0, 0.0, 0.0),
        (-0.05, 0.0, 0.0),
        (0.05, 0.05, 0.0),
        (0.05, -0.01, 0.0),
        (0.05, 0.01, FRAC_PI_2),
        (f64::NAN, 0.0, 0.0),
    ] {
        assert!(Throttle::new(ThrottleGeometry {
            bore,
            shaft_diameter: shaft,
            closed_angle: closed
        })
        .is_err());
    }
    let t = &table_6_1()[0];
    assert!(ThrottleTable::new(t, 1).is_err());
}

#[test]
fn tps_chain_from_voltage_to_area() {
    let tps = TpsCalibration::new(0.5, 4.5, false).unwrap();
    assert_eq!(tps.percent(0.5), 0.0);
    assert_eq!(tps.percent(4.5), 100.0);
    // inverted sensors work too
    let inv = TpsCalibration::new(4.5, 0.5, false).unwrap();
    assert!((inv.percent(1.5) - 75.0).abs() < 1e-12);
    assert!(TpsCalibration::new(1.0, 1.0, false).is_err());
    let t = &table_6_1()[2];
    let closed = t.geometry().closed_angle;
    assert_eq!(throttle_angle_from_tps(0.0, closed), 0.0);
    assert!((throttle_angle_from_tps(100.0, closed) - t.wide_open_angle()).abs() < 1e-15);
    assert_eq!(
        t.area(throttle_angle_from_tps(tps.percent(0.5), closed)),
        0.0
    );
    assert_eq!(
        t.area(throttle_angle_from_tps(tps.percent(4.5), closed)),
        t.max_area()
    );
}

#[test]
fn orifice_flow_meets_the_sonic_and_incompressible_limits() {
    let gas = OrificeGas::AIR;
    let g = gas.gamma;
    // continuity at the critical ratio, and the unchoked branch peaks there
    let rc = critical_pressure_ratio(g);
    let unchoked =
        |r: f64| r.powf(1.0 / g) * (2.0 * g / (g - 1.0) * (1.0 - r.powf((g - 1.0) / g))).sqrt();
    assert!((unchoked(rc) - flow_function(rc, g)).abs() < 1e-15);
    assert!(unchoked(rc + 1e-4) < unchoked(rc) && unchoked(rc - 1e-4) < unchoked(rc));
    // choked: ρ*·a*·A at sonic conditions, built from the isentropic relations
    let (p0, t0, a) = (2e5, 320.0, 3e-4);
    let t_star = t0 * 2.0 / (g + 1.0);
    let p_star = p0 * rc;
    let sonic = p_star / (gas.gas_constant * t_star) * (g * gas.gas_constant * t_star).sqrt() * a;
    let m = orifice_mass_flow(1.0, a, p0, t0, 0.5e5, 300.0, gas).unwrap();
    assert!((m - sonic).abs() < 1e-12 * sonic, "{m} vs {sonic}");
    // small pressure drop: Bernoulli, C_D·A·√(2ρΔp)
    let dp = 1.0;
    let rho = p0 / (gas.gas_constant * t0);
    let m = orifice_mass_flow(0.8, a, p0, t0, p0 - dp, t0, gas).unwrap();
    let bernoulli = 0.8 * a * (2.0 * rho * dp).sqrt();
    assert!(
        (m - bernoulli).abs() < 1e-5 * bernoulli,
        "{m} vs {bernoulli}"
    );
    // reverse flow takes the other side's temperature
    let back = orifice_mass_flow(1.0, a, 0.9e5, 300.0, 1e5, 400.0, gas).unwrap();
    let forward = orifice_mass_flow(1.0, a, 1e5, 400.0, 0.9e5, 300.0, gas).unwrap();
    assert!(back < 0.0 && (back + forward).abs() < 1e-18);
    for bad in [
        orifice_mass_flow(1.1, a, p0, t0, p0, t0, gas),
        orifice_mass_flow(1.0, -a, p0, t0, p0, t0, gas),
        orifice_mass_flow(1.0, a, 0.0, t0, p0, t0, gas),
        orifice_mass_flow(1.0, a, p0, f64::NAN, p0, t0, gas),
        orifice_mass_flow(
            1.0,
            a,
            p0,
            t0,
            p0,
            t0,
            OrificeGas {
                gamma: 1.0,
                gas_constant: 287.0,
            },
        ),
    ] {
        assert!(bad.is_err());
    }
}

#[test]
fn discharge_map_is_bilinear_and_clamped() {
    let map = DischargeCoefficient::Map {
        angles: vec![0.0, 1.0],
        ratios: vec![0.2, 1.0],
        values: vec![vec![0.6, 0.7], vec![0.8, 0.9]],
    }
    .validated()
    .unwrap();
    assert_eq!(map.at(0.0, 0.2), 0.6);
    assert_eq!(map.at(1.0, 1.0), 0.9);
    assert!((map.at(0.5, 0.6) - 0.75).abs() < 1e-15);
    assert_eq!(map.at(-5.0, 0.0), 0.6);
    assert_eq!(map.at(5.0, 5.0), 0.9);
    assert_eq!(DischargeCoefficient::Constant(0.7).at(3.0, 0.1), 0.7);
    assert!(DischargeCoefficient::Constant(1.5).validated().is_err());
    assert!(DischargeCoefficient::Map {
        angles: vec![1.0, 0.0],
        ratios: vec![0.5],
        values: vec![vec![0.5], vec![0.5]]
    }
    .validated()
    .is_err());
    assert!(DischargeCoefficient::Map {
        angles: vec![0.0],
        ratios: vec![0.5],
        values: vec![vec![1.2]]
    }
    .validated()
    .is_err());
}
