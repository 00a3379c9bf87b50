//! Any lobe, built from the bytes rather than parsed (a profile file's evenly stepped angles
//! are hard for byte mutation to keep): 8 to ~2000 radii spanning 0.1 mm to 100 m and a roller
//! from 1/64 to 4 times the base radius, solved on both followers and checked as the
//! `cam_profile` target checks them (`lobe_checks`).
#![no_main]

use libfuzzer_sys::fuzz_target;
mod lobe_checks;

fuzz_target!(|data: &[u8]| {
    let Some((&roller, rest)) = data.split_first() else {
        return;
    };
    let radii: Vec<f64> = rest
        .chunks_exact(2)
        .take(2000)
        .map(|b| 10f64.powf(-4.0 + 6.0 * f64::from(u16::from_le_bytes([b[0], b[1]])) / 65535.0))
        .collect();
    if radii.len() < 8 {
        return;
    }
    let n = radii.len();
    let profile: Vec<(f64, f64)> = radii
        .iter()
        .enumerate()
        .map(|(k, &r)| (2.0 * std::f64::consts::PI * k as f64 / n as f64, r))
        .collect();
    let base = radii.iter().copied().fold(f64::INFINITY, f64::min);
    // a roller from 1/64 of the base radius to 4 times it
    let roller_radius = base * 2f64.powf(-6.0 + 8.0 * f64::from(roller) / 255.0);
    lobe_checks::check(&profile, roller_radius, roller % 2 == 0);
});
