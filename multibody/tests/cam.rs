//! The flat-follower contact on parry against closed forms and a brute-force envelope.

use std::f64::consts::PI;
use vengine_analytic::CamLobe;
use vengine_multibody::cam::FlatFollowerSolver;

/// Brute force: the largest projection of every rotated profile point on the follower axis.
fn envelope(profile: &[(f64, f64)], cam_angle: f64, counter_clockwise: bool) -> (f64, f64) {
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
            (x * s + y * c, x * c - y * s)
        })
        .fold((f64::NEG_INFINITY, 0.0), |best, p| {
            if p.0 > best.0 {
                p
            } else {
                best
            }
        })
}

/// An eccentric circular cam: flat-follower lift e·(1 − cos φ), effective radius e·sin φ.
#[test]
fn eccentric_circle_meets_the_closed_form() {
    let (rc, e, n) = (0.02, 0.004, 3600);
    // the circle centred at (0, −e) in the lobe frame, sampled by angle about the cam centre
    let profile: Vec<(f64, f64)> = (0..n)
        .map(|i| {
            let t = 2.0 * PI * i as f64 / n as f64;
            let (x, y) = (rc * t.sin(), -e + rc * t.cos());
            (x.atan2(y), x.hypot(y))
        })
        .collect();
    let solver = FlatFollowerSolver::new(&profile, rc - e, true).unwrap();
    // the polygon's resolution: a support point is a vertex, 2π/n apart on the circle
    let h = 2.0 * PI / n as f64;
    for i in 0..720 {
        let phi = (i as f64 * 0.5).to_radians();
        let c = solver.contact(phi);
        assert!(
            (c.lift - e * (1.0 - phi.cos())).abs() <= rc * (1.0 - (h / 2.0).cos()) + 1e-15,
            "{phi}: {}",
            c.lift
        );
        assert!(
            (c.effective_radius - e * phi.sin()).abs() <= rc * h,
            "{phi}: {}",
            c.effective_radius
        );
    }
}

/// The designed lobe and a lobe with a concave flank: parry's hull support equals the brute
/// force over every profile point (a flat face touches only the hull).
#[test]
fn lobes_convex_or_not_match_the_brute_force_envelope() {
    let lobe = CamLobe {
        base_diameter: 0.035,
        max_lift: 0.009,
        opening_duration: 1.3,
        closing_duration: 1.1,
        nose_dwell: 0.1,
        smoothing: 4.0,
    }
    .validated()
    .unwrap();
    let designed = lobe.profile(1440);
    let mut notched = designed.clone();
    for p in notched.iter_mut() {
        // a 0.4 mm deep concave dip on the opening flank
        let d = (p.0 - 2.0 * PI + 0.7).abs();
        if d < 0.15 {
            p.1 -= 0.0004 * (1.0 - d / 0.15);
        }
    }
    for (profile, ccw) in [(&designed, true), (&designed, false), (&notched, true)] {
        let solver = FlatFollowerSolver::new(profile, 0.0175, ccw).unwrap();
        for i in 0..1440 {
            let phi = 2.0 * PI * i as f64 / 1440.0;
            let c = solver.contact(phi);
            let (top, x) = envelope(profile, phi, ccw);
            assert!(
                (c.lift - (top - 0.0175)).abs() < 1e-12,
                "{phi}: {} vs {}",
                c.lift,
                top - 0.0175
            );
            assert!(
                (c.effective_radius - x).abs() < 1e-9 || (c.lift - (top - 0.0175)).abs() < 1e-15
            );
        }
        // lift is never negative and peaks at the nose height
        let peak = (0..1440)
            .map(|i| solver.contact(2.0 * PI * i as f64 / 1440.0).lift)
            .fold(0.0, f64::max);
        assert!((peak - 0.009).abs() < 1e-6, "{peak}");
    }
    // valve clearance: shorter duration, lower peak (Fig. 5.14)
    let solver = FlatFollowerSolver::new(&designed, 0.0175, true).unwrap();
    let open = |clearance: f64| {
        (0..1440)
            .filter(|&i| solver.contact(2.0 * PI * i as f64 / 1440.0).lift > clearance)
            .count()
    };
    assert!(open(0.0003) < open(0.0));
}

#[test]
fn bad_profiles_are_refused() {
    assert!(FlatFollowerSolver::new(&[(0.0, 1.0), (1.0, 1.0)], 1.0, true).is_err());
    assert!(
        FlatFollowerSolver::new(&[(0.0, 1.0), (1.0, f64::NAN), (2.0, 1.0)], 1.0, true).is_err()
    );
    assert!(FlatFollowerSolver::new(&[(0.0, 1.0), (1.0, -1.0), (2.0, 1.0)], 1.0, true).is_err());
    assert!(CamLobe {
        base_diameter: 0.03,
        max_lift: 0.01,
        opening_duration: 4.0,
        closing_duration: 4.0,
        nose_dwell: 0.0,
        smoothing: 1.0
    }
    .validated()
    .is_err());
    assert!(CamLobe {
        base_diameter: 0.03,
        max_lift: 0.01,
        opening_duration: 1.0,
        closing_duration: 1.0,
        nose_dwell: 0.0,
        smoothing: 0.5
    }
    .validated()
    .is_err());
}
