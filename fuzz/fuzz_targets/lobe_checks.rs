//! What a follower's contact on a lobe must satisfy, checked against the profile's points
//! directly (not through parry): a flat face rests on the highest point of the turned lobe,
//! and a roller's centre is no lower than any point's cap y + √(r² − x²) nor, from above, than
//! the lobe's farthest point allows.

use vengine::multibody::cam::{FlatFollowerSolver, RollerFollowerSolver};

/// The profile's points in the world at cam angle φ, turned by β = ±φ.
fn turned(profile: &[(f64, f64)], cam_angle: f64, counter_clockwise: bool) -> Vec<(f64, f64)> {
    let beta = if counter_clockwise {
        cam_angle
    } else {
        -cam_angle
    };
    let (s, c) = beta.sin_cos();
    profile
        .iter()
        .map(|&(a, r)| {
            let (x, y) = (r * a.sin(), r * a.cos());
            (x * c - y * s, x * s + y * c)
        })
        .collect()
}

/// Both followers on `profile` at 36 cam angles (the roller, of `roller_radius`, at 6).
pub fn check(profile: &[(f64, f64)], roller_radius: f64, counter_clockwise: bool) {
    let base = profile.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let top = profile.iter().map(|p| p.1).fold(0.0, f64::max);
    let slack = 1e-9 * top;
    let angles = (0..36).map(|k| k as f64 * 10f64.to_radians());
    match FlatFollowerSolver::new(profile, base, counter_clockwise) {
        Ok(solver) => {
            for a in angles.clone() {
                let c = solver.contact(a);
                let highest = turned(profile, a, counter_clockwise)
                    .iter()
                    .map(|p| p.1)
                    .fold(f64::NEG_INFINITY, f64::max);
                assert!(
                    (c.lift - (highest - base)).abs() <= slack,
                    "flat at {a}: {c:?}, the highest point {highest}"
                );
                assert!(
                    c.effective_radius.abs() <= top + slack,
                    "{c:?} beyond {top}"
                );
            }
        }
        Err(e) => assert!(!e.to_string().contains('\n')),
    }
    match RollerFollowerSolver::new(profile, roller_radius, base, !counter_clockwise) {
        Ok(solver) => {
            let r = roller_radius;
            for a in angles.step_by(6) {
                let c = solver.contact(a);
                if !c.lift.is_finite() {
                    continue;
                }
                assert!(
                    c.lift <= top - base + slack,
                    "roller at {a}: {c:?} beyond {top}"
                );
                let lowest_centre = turned(profile, a, !counter_clockwise)
                    .iter()
                    .filter(|p| p.0.abs() <= r)
                    .map(|p| p.1 + (r * r - p.0 * p.0).sqrt())
                    .fold(f64::NEG_INFINITY, f64::max);
                assert!(
                    c.lift + base + r >= lowest_centre - slack,
                    "roller at {a}: {c:?} below a point's cap {lowest_centre}"
                );
            }
        }
        Err(e) => assert!(!e.to_string().contains('\n')),
    }
}
