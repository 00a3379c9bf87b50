//! The other files the commands read, any bytes (the first byte picks the reader): run-up
//! logs, drive component files, follower lift files, cylinder pressure traces and simulation
//! scenarios. Each is a one-line error or data the next step can use (finite numbers).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let path = std::env::temp_dir().join(format!("vengine-fuzz-log-{}.txt", std::process::id()));
    std::fs::write(&path, rest).unwrap();
    let one_line = |e: &str| assert!(!e.contains('\n'), "two lines: {e}");
    match which % 5 {
        0 => match vengine::logs::read_run_up(&path) {
            Ok(r) => {
                assert!(r.time().iter().chain(r.speed()).all(|v| v.is_finite()));
                let estimate = vengine::analytic::estimate_inertia(&r, &r, 0.1, 10.0, 3)
                    .map_err(|e| e.to_string());
                if let Err(e) = estimate {
                    one_line(&e);
                }
            }
            Err(e) => one_line(&e),
        },
        1 => match vengine::logs::read_components(&path) {
            Ok(c) => assert!(c.crankshaft_inertia.is_finite()),
            Err(e) => one_line(&e),
        },
        2 => match vengine::logs::read_lift_file(&path) {
            Ok(l) => assert!(l.lift.iter().chain(&l.crank_deg).all(|v| v.is_finite())),
            Err(e) => one_line(&e),
        },
        3 => match std::str::from_utf8(rest) {
            Ok(text) => match vengine::scenario::parse_pressure_trace(text, "fuzz.csv", 720.0) {
                Ok(p) => assert!(p.iter().all(|v| v.is_finite())),
                Err(e) => one_line(&e),
            },
            Err(_) => {}
        },
        _ => {
            if let Err(e) = vengine::scenario::Scenario::load(&path) {
                one_line(&e);
            }
        }
    }
});
