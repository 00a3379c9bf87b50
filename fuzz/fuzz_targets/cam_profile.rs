//! A cam profile file, any bytes: a one-line error naming the file, or a lobe the flat and the
//! roller follower solve to a lift at every angle (or report no contact), as `vengine cam
//! solve` does.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vengine::multibody::cam::{FlatFollowerSolver, RollerFollowerSolver};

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
    let top = profile.iter().map(|p| p.1).fold(0.0, f64::max);
    // a follower touching the lobe is no farther out than its farthest point, nor is the
    // flat face's contact point farther across the axis
    let slack = 1e-9 * top;
    let angles = (0..36).map(|k| k as f64 * 10f64.to_radians());
    match FlatFollowerSolver::new(&profile, base, true) {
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
    // the roller's composite shape cast costs ~0.2 ms a contact: a few angles
    if profile.len() <= 2000 {
        match RollerFollowerSolver::new(&profile, 0.3 * base, base, false) {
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
    }
});
