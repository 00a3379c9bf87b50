//! Any lobe, built from the bytes rather than parsed (a profile file's evenly stepped angles
//! are hard for byte mutation to keep): 8 to ~2000 radii spanning 0.1 mm to 100 m, solved on
//! the flat and the roller follower as `vengine cam solve` does — an error on one line, or a
//! lift no higher than the lobe's farthest point (or no contact).
#![no_main]

use libfuzzer_sys::fuzz_target;
use vengine::multibody::cam::{FlatFollowerSolver, RollerFollowerSolver};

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
    let top = radii.iter().copied().fold(0.0, f64::max);
    let slack = 1e-9 * top;
    let angles = (0..36).map(|k| k as f64 * 10f64.to_radians());
    match FlatFollowerSolver::new(&profile, base, roller % 2 == 0) {
        Ok(solver) => {
            for a in angles.clone() {
                let c = solver.contact(a);
                if c.lift.is_finite() {
                    assert!(c.lift <= top - base + slack, "lift {c:?} beyond {top}");
                    assert!(
                        c.effective_radius.abs() <= top + slack,
                        "{c:?} beyond {top}"
                    );
                }
            }
        }
        Err(e) => assert!(!e.to_string().contains('\n')),
    }
    // a roller from 1/64 of the base radius to 4 times it
    let roller_radius = base * 2f64.powf(-6.0 + 8.0 * f64::from(roller) / 255.0);
    match RollerFollowerSolver::new(&profile, roller_radius, base, roller % 2 == 1) {
        Ok(solver) => {
            for a in angles.step_by(6) {
                let c = solver.contact(a);
                if c.lift.is_finite() {
                    assert!(c.lift <= top - base + slack, "lift {c:?} beyond {top}");
                }
            }
        }
        Err(e) => assert!(!e.to_string().contains('\n')),
    }
});
