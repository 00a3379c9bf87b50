//! A mean-value fit file (`vengine map --fit`), any bytes: a one-line error naming the file,
//! or a fit whose spark table (if any) interpolates to finite sparks and whose engine (tables
//! and polynomial surfaces) runs a throttle transient to finite states with a positive
//! manifold pressure, or stops with a one-line error.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vengine::analytic::MeanValueSpeed;
use vengine::mean_value_file::FitFile;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let fit = match FitFile::parse(text, "fuzz.toml") {
        Ok(fit) => fit,
        Err(e) => {
            let message = e.to_string();
            assert!(!message.contains('\n'), "two lines: {message}");
            assert!(message.starts_with("fuzz.toml"), "unnamed: {message}");
            return;
        }
    };
    // a spark table the parser took makes a table, finite at its own points
    if let Some(points) = &fit.spark_table {
        let table = vengine::mean_value_file::spark_table(points).expect("checked by the parser");
        for q in points {
            let spark = table.at(q[1], q[0]);
            assert!(spark.is_finite(), "{spark} at {q:?}");
        }
    }
    for polynomial in [false, true] {
        let engine = match fit.engine(1.8e-3, polynomial) {
            Ok(engine) => engine,
            Err(e) => {
                assert!(!e.to_string().contains('\n'));
                continue;
            }
        };
        let throttle = |t: f64| if t < 0.02 { 2e-5 } else { 2e-4 };
        match engine.run_with_speed(
            MeanValueSpeed::Held(3000.0),
            (1e5, 300.0),
            &throttle,
            0.5e5,
            0.05,
            1e-4,
            None,
        ) {
            Ok(states) => {
                for s in &states {
                    assert!(
                        s.manifold_pressure.is_finite() && s.manifold_pressure > 0.0,
                        "{s:?}"
                    );
                    assert!(s.torque.is_finite() && s.cylinder_flow.is_finite(), "{s:?}");
                }
            }
            Err(e) => assert!(!e.to_string().contains('\n')),
        }
    }
});
