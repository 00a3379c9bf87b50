//! A URDF document, any bytes: an error, or a cranktrain rapier steps under a driven speed
//! and a free torque without panicking, its crank angle finite.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vengine::multibody::cranktrain::Drive;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(mut model) = vengine::urdf::load_cranktrain(text) else {
        return;
    };
    let drive = Drive::Speed {
        initial_speed: 300.0,
        acceleration: 0.0,
    };
    if model.run(drive, 1e-4, 5, |_| {}).is_ok() {
        if let Ok(angle) = model.crank_angle() {
            assert!(angle.is_finite(), "crank angle {angle}");
        }
    }
    let _ = model.run(Drive::Torque { torque: 10.0 }, 1e-4, 5, |_| {});
});
