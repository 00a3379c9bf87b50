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
                // against a heavier run of the same log: its speed's rise scaled by 0.6, as
                // I_a = 0.1 on I_e = 0.15 would give (the log against itself is refused: no
                // inertia shows)
                let start = r.speed()[0];
                let heavier = vengine::analytic::RunUp::new(
                    r.time().to_vec(),
                    r.speed().iter().map(|w| start + 0.6 * (w - start)).collect(),
                )
                .expect("a log scaled towards its start is a log");
                match vengine::analytic::estimate_inertia(&r, &heavier, 0.1, 10.0, 3) {
                    Ok(e) => assert!(
                        e.mean.is_finite() && e.bins.iter().all(|b| b.inertia > 0.0),
                        "{e:?}"
                    ),
                    Err(e) => one_line(&e.to_string()),
                }
                if let Err(e) = vengine::analytic::estimate_inertia(&r, &r, 0.1, 10.0, 3) {
                    one_line(&e.to_string());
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
