//! Valve flow areas: the restriction model against a vector construction of its sections,
//! continuity at its regime switch and at the port limit, the maximum effective lifts.

mod common;

use common::config;
use proptest::prelude::*;
use vengine_analytic::*;

fn valve() -> impl Strategy<Value = Valve> {
    (0.015f64..0.06, 0.6f64..0.95, 0.05f64..0.3, 20.0f64..60.0).prop_map(|(d, di, stem, angle)| {
        Valve::new(ValveGeometry {
            head_diameter: d,
            inner_seat_diameter: di * d,
            stem_diameter: stem * di * d,
            seat_angle: angle.to_radians(),
        })
        .unwrap()
    })
}

const MODELS: [ValveAreaModel; 3] = [
    ValveAreaModel::Curtain,
    ValveAreaModel::Gap,
    ValveAreaModel::Restriction,
];

proptest! {
    #![proptest_config(config(2000, concat!(env!("CARGO_MANIFEST_DIR"), "/../proptest-regressions/analytic-valves.txt")))]

    /// Eq. 5.17–5.19 equal the frustum sections built from the seat geometry.
    #[test]
    fn restriction_area_equals_the_construction(v in valve(), frac in 0.0f64..1.5) {
        let lift = frac * v.max_effective_lift(ValveAreaModel::Restriction);
        let by_formula = v.area(ValveAreaModel::Restriction, lift);
        let built = v.restriction_area_by_construction(lift);
        prop_assert!((by_formula - built).abs() <= 1e-12 * v.port_area(ValveAreaModel::Restriction), "{by_formula} vs {built}");
    }

    /// Every model is continuous and non-decreasing in lift, reaches its port area exactly at
    /// its maximum effective lift and stays there.
    #[test]
    fn areas_are_continuous_and_saturate_at_the_max_effective_lift(v in valve()) {
        for model in MODELS {
            let lmax = v.max_effective_lift(model);
            let port = v.port_area(model);
            prop_assert!((v.curtain_area(model, lmax) - port).abs() <= 1e-12 * port, "{model:?}");
            prop_assert!(v.area(model, 0.999 * lmax) < port);
            prop_assert_eq!(v.area(model, 1.5 * lmax), port);
            let mut last = 0.0;
            for i in 0..=400 {
                let a = v.area(model, 1.2 * lmax * i as f64 / 400.0);
                prop_assert!(a >= last);
                last = a;
            }
        }
        // the restriction model is continuous at its regime switch L_s
        let ls = v.regime_switch_lift();
        let below = v.curtain_area(ValveAreaModel::Restriction, ls * (1.0 - 1e-12));
        let above = v.curtain_area(ValveAreaModel::Restriction, ls * (1.0 + 1e-12));
        prop_assert!((below - above).abs() <= 1e-9 * below);
    }
}

#[test]
fn appendix_a_valves_and_the_simple_models() {
    let intake = Valve::new(ValveGeometry {
        head_diameter: 0.030,
        inner_seat_diameter: 0.026,
        stem_diameter: 0.005,
        seat_angle: 45f64.to_radians(),
    })
    .unwrap();
    // model 1: L_max = D/4 = 7.5 mm; model 2 (Eq. 5.15) = D_i²/(2·cos θ·(D + D_i)) worked by hand
    assert!((intake.max_effective_lift(ValveAreaModel::Curtain) - 0.0075).abs() < 1e-15);
    let gap = 0.026f64.powi(2) / (2.0 * 45f64.to_radians().cos() * 0.056);
    assert!((intake.max_effective_lift(ValveAreaModel::Gap) - gap).abs() < 1e-15);
    // L_s for a 2 mm seat at 45°: 0.002/(sin·cos) = 4 mm
    assert!((intake.regime_switch_lift() - 0.004).abs() < 1e-15);
    assert!(intake.area(ValveAreaModel::Restriction, -0.001) == 0.0);
    for bad in [
        ValveGeometry {
            head_diameter: 0.03,
            inner_seat_diameter: 0.031,
            stem_diameter: 0.005,
            seat_angle: 0.7,
        },
        ValveGeometry {
            head_diameter: 0.03,
            inner_seat_diameter: 0.026,
            stem_diameter: 0.027,
            seat_angle: 0.7,
        },
        ValveGeometry {
            head_diameter: 0.03,
            inner_seat_diameter: 0.026,
            stem_diameter: 0.005,
            seat_angle: 0.0,
        },
        ValveGeometry {
            head_diameter: f64::NAN,
            inner_seat_diameter: 0.026,
            stem_diameter: 0.005,
            seat_angle: 0.7,
        },
    ] {
        assert!(Valve::new(bad).is_err());
    }
}
