//! An engine file, any bytes: a one-line error naming the file, or an engine on which what
//! the commands compute is finite — kinematics of every cylinder, the inertia torque table,
//! the valvetrain's areas, the throttle's, and the URDF written from it loads back.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vengine::analytic::sies::Valvetrain;
use vengine::engine_file::EngineFile;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let file = match EngineFile::parse(text, "fuzz.toml") {
        Ok(file) => file,
        Err(e) => {
            let message = e.to_string();
            assert!(!message.contains('\n'), "two lines: {message}");
            assert!(message.starts_with("fuzz.toml"), "unnamed: {message}");
            return;
        }
    };
    let omega = 3000.0 * std::f64::consts::PI / 30.0;
    if let Ok(engine) = file.engine("fuzz") {
        for k in 0..8 {
            let angle = k as f64 * 0.9;
            for i in 0..engine.cylinder_count() {
                let s = engine.evaluate_cylinder(i, angle, omega, 100.0);
                for v in [
                    s.piston_position,
                    s.piston_velocity,
                    s.piston_acceleration,
                    s.rod_angle,
                    s.volume,
                    s.volume_rate,
                    s.area,
                ] {
                    assert!(v.is_finite(), "cylinder {i} at {angle}: {s:?}");
                }
                assert!(s.volume > 0.0, "cylinder {i} at {angle}: {s:?}");
            }
        }
    }
    if let Ok(train) = file.cranktrain("fuzz") {
        match train.torque_table(10f64.to_radians(), omega, 100.0) {
            Ok(rows) => assert!(rows.iter().flatten().all(|t| t.is_finite())),
            Err(e) => assert!(!e.to_string().contains('\n')),
        }
        let urdf = vengine::urdf::write_cranktrain(&vengine::urdf::CranktrainUrdf {
            name: &file.name,
            cranktrain: &train,
        });
        if let Err(e) = vengine::urdf::load_cranktrain(&urdf) {
            panic!("the URDF written from a valid engine does not load: {e}");
        }
    }
    if let Ok(valvetrain) = vengine::valvetrain::valvetrain(&file, "fuzz") {
        for k in 0..72 {
            let angle = (k as f64 * 10.0).to_radians();
            let (a_in, a_ex) = valvetrain.areas(angle, omega);
            assert!(a_in.is_finite() && a_in >= 0.0 && a_ex.is_finite() && a_ex >= 0.0);
        }
    }
    if let Ok(throttle) = file.throttle_model("fuzz") {
        for k in 0..=18 {
            let area = throttle.area((k as f64 * 5.0).to_radians());
            assert!(area.is_finite() && area >= 0.0, "throttle area {area}");
        }
    }
});
