//! Mechanism::new on arbitrary numbers: an error, or a mechanism whose every output is finite.

mod common;

use common::config;
use proptest::num::f64::ANY;
use proptest::prelude::*;
use vengine_analytic::*;

proptest! {
    #![proptest_config(config(5000, concat!(env!("CARGO_MANIFEST_DIR"), "/../proptest-regressions/analytic-validation.txt")))]

    #[test]
    fn arbitrary_numbers_are_rejected_or_give_finite_kinematics(
        k in prop_oneof![ANY, 1e-7f64..2e3], l in prop_oneof![ANY, 1e-7f64..2e3],
        oc in prop_oneof![ANY, -2e3f64..2e3], op in prop_oneof![ANY, -2e3f64..2e3],
        bore in prop_oneof![ANY, 1e-7f64..2e3], r in prop_oneof![ANY, 0.0f64..2e3],
        lc in prop_oneof![ANY, -1.0f64..2e3], theta in -100.0f64..100.0,
    ) {
        let g = CrankGeometry { crank_radius: k, rod_length: l, crank_offset: oc, pin_offset: op,
            bore, compression_ratio: r, rod_cg_from_big_end: lc };
        if let Ok(m) = Mechanism::new(g) {
            let s = m.evaluate(theta, 1000.0, 1000.0);
            for v in [m.stroke(), m.tdc_volume(), m.bdc_volume(), m.obliquity_tdc(), m.obliquity_bdc(),
                s.piston_position, s.piston_velocity, s.piston_acceleration, s.volume, s.area,
                s.rod_cg_ay, s.rod_angle, s.rod_angular_acceleration] {
                prop_assert!(v.is_finite(), "{g:?} gives {v}");
            }
            prop_assert!(m.stroke() > 0.0);
        }
    }
}
