//! The reduced engine's tables file (`transient --traced-from`), any bytes: a one-line error,
//! or tables the reduced engine runs on — held at their first speed and, at two or more
//! speeds, with the crankshaft free — to finite figures or a one-line error (a manifold driven
//! out of (0, ∞), a stalled crankshaft).
#![no_main]

use libfuzzer_sys::fuzz_target;
use vengine::analytic::*;

fuzz_target!(|data: &[u8]| {
    let path = std::env::temp_dir().join(format!("vengine-fuzz-traces-{}.csv", std::process::id()));
    std::fs::write(&path, data).unwrap();
    let one_line = |e: &str| assert!(!e.contains('\n'), "two lines: {e}");
    let traces = match vengine::traces_file::read(&path) {
        Ok(t) => t.traces,
        Err(e) => return one_line(&e),
    };
    let steps = traces.traces()[0].steps();
    let mechanism = Mechanism::new(CrankGeometry {
        crank_radius: 0.027,
        rod_length: 0.13,
        crank_offset: 0.0,
        pin_offset: -0.005,
        bore: 0.072,
        compression_ratio: 10.0,
        rod_cg_from_big_end: 0.04,
    })
    .unwrap();
    // four cylinders where the grid has them, else one
    let phases: Vec<f64> = if steps % 4 == 0 {
        (0..4).map(|i| i as f64 * std::f64::consts::PI).collect()
    } else {
        vec![0.0]
    };
    let air = GasModel::nasa_air();
    let settings = TracedSettings {
        manifold_volume: 2e-3,
        manifold_temperature: 300.0,
        ambient: Reservoir {
            pressure: 1e5,
            temperature: 300.0,
        },
        gas: &air,
        start_pressure: 7e4,
    };
    let first = traces.traces()[0].speed;
    let mut speeds = vec![TracedSpeed::Held(first)];
    if traces.traces().len() > 1 {
        speeds.push(TracedSpeed::Free(
            first,
            CrankshaftDynamics {
                masses: MassProperties {
                    piston_mass: 0.3,
                    rod_mass: 0.4,
                    rod_inertia: 1.5e-3,
                    crankshaft_inertia: 1.0,
                },
                friction: Some([5e4, 4e-3, 1e3, 20.0]),
                load: Load::Torque(20.0),
            },
        ));
    }
    for speed in &speeds {
        match run_traced_engine(
            &traces,
            &mechanism,
            &phases,
            &settings,
            speed,
            &|t| if t < 0.01 { 5e-5 } else { 1e-4 },
            2,
            |st| {
                assert!(
                    st.manifold_pressure.is_finite()
                        && st.manifold_pressure > 0.0
                        && st.gas_torque.is_finite()
                        && st.time.is_finite()
                        && st.speed.is_finite()
                        && st.speed > 0.0,
                    "{st:?}"
                );
            },
        ) {
            Ok(run) => {
                for c in &run {
                    assert!(
                        c.torque.is_finite()
                            && c.inducted_mass.is_finite()
                            && c.peak_pressure.is_finite()
                            && c.duration > 0.0,
                        "{c:?}"
                    );
                }
            }
            Err(e) => one_line(&e.to_string()),
        }
    }
});
