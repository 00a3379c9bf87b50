//! A measured-style cam profile: the designed lobe of `examples/cams/designed-lobe.txt` as a
//! dial indicator would read it on a degree wheel — 1° steps, 0.01 mm resolution, ±0.02 mm of
//! reading noise and a 0.05° wheel misalignment — in the thesis' tab-delimited format.
//!
//! `cargo run --example measured_profile > examples/cams/measured-lobe.txt` (the committed file
//! was made so).

use vengine::analytic::CamLobe;

fn main() {
    let lobe = CamLobe {
        base_diameter: 0.035,
        max_lift: 0.0085,
        opening_duration: 70f64.to_radians(),
        closing_duration: 70f64.to_radians(),
        nose_dwell: 4f64.to_radians(),
        smoothing: 3.0,
    }
    .validated()
    .expect("valid lobe");
    let mut state = 0x0005_DEEC_E66D_u64;
    let mut uniform = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((state >> 11) as f64) / (1u64 << 53) as f64
    };
    println!("# measured-style lobe: dial indicator, 1 deg steps, 0.01 mm resolution (examples/measured_profile.rs)");
    for deg in 0..360 {
        let a = (deg as f64 + 0.05).to_radians();
        let noise = 0.00002 * (uniform() + uniform() + uniform() - 1.5) / 0.5;
        let reading = ((lobe.radius(a) + noise) * 1e5).round() / 100.0; // mm, 0.01 mm steps
        println!("{deg}\t{reading:.2}");
    }
}
