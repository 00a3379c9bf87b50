//! A cam profile file, any bytes: a one-line error naming the file, or a lobe the flat and the
//! roller follower solve as `vengine cam solve` does, each contact checked against the
//! profile's points directly (`lobe_checks`): the flat face on the turned lobe's highest
//! point, the roller no lower than any point's cap and no higher than the farthest allows.
#![no_main]

use libfuzzer_sys::fuzz_target;
mod lobe_checks;

fuzz_target!(|data: &[u8]| {
    let path = std::env::temp_dir().join(format!("vengine-fuzz-cam-{}.txt", std::process::id()));
    std::fs::write(&path, data).unwrap();
    let profile = match vengine::logs::read_cam_profile(&path) {
        Ok(p) => p,
        Err(e) => {
            assert!(!e.contains('\n'), "two lines: {e}");
            return;
        }
    };
    assert!(profile
        .iter()
        .all(|(a, r)| a.is_finite() && r.is_finite() && *r > 0.0));
    let base = profile.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    // both followers on profiles up to 4000 points (a lobe file's 3600 and then some)
    if profile.len() <= 4000 {
        lobe_checks::check(&profile, 0.3 * base, true);
    }
});
