//! The flat- and roller-follower contacts on parry against closed forms and brute-force
//! envelopes.

use std::f64::consts::PI;
use vengine_analytic::CamLobe;
use vengine_multibody::cam::{FlatFollowerSolver, RollerFollowerSolver};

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

/// An eccentric circular cam of radius `rc` (m): the circle centred at (0, −e) in the lobe
/// frame, `n` points evenly around it, as (angle about the cam centre, radius).
fn eccentric(rc: f64, e: f64, n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let t = 2.0 * PI * i as f64 / n as f64;
            let (x, y) = (rc * t.sin(), -e + rc * t.cos());
            (x.atan2(y), x.hypot(y))
        })
        .collect()
}

/// An eccentric circular cam: flat-follower lift e·(1 − cos φ), effective radius e·sin φ.
#[test]
fn eccentric_circle_meets_the_closed_form() {
    let (rc, e, n) = (0.02, 0.004, 3600);
    let profile = eccentric(rc, e, n);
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

/// A lobe profile: (cam angle (rad), radius (m)) points.
type Profile = Vec<(f64, f64)>;

/// A designed lobe of `points` profile points, and the same lobe with a 0.4 mm deep concave
/// dip on its opening flank.
fn lobes(points: usize) -> (Profile, Profile) {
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
    let designed = lobe.profile(points);
    let mut notched = designed.clone();
    for p in notched.iter_mut() {
        let d = (p.0 - 2.0 * PI + 0.7).abs();
        if d < 0.15 {
            p.1 -= 0.0004 * (1.0 - d / 0.15);
        }
    }
    (designed, notched)
}

/// The designed lobe and a lobe with a concave flank: parry's hull support equals the brute
/// force over every profile point (a flat face touches only the hull).
#[test]
fn lobes_convex_or_not_match_the_brute_force_envelope() {
    let (designed, notched) = lobes(1440);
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

/// An eccentric circle centred `e` from the cam centre towards the outline angle ψ + π
/// (`eccentric` is ψ = 0). Its flat-face lift is e·(1 − cos(s_r·φ − ψ)), its lift under a
/// roller −e·cos(β − ψ) + √((r_c + r_f)² − e²·sin²(β − ψ)) − (r_c − e) − r_f with β = s_r·φ:
/// both even about β − ψ = π, so the centreline is at φ = s_r·(ψ + π) for either follower.
#[test]
fn an_eccentric_circles_centreline_is_opposite_its_offset() {
    let (rc, e, n) = (0.02, 0.004, 3600);
    for psi in [0.0f64, 0.3, 2.0, 4.5, 6.0] {
        let profile: Profile = (0..n)
            .map(|i| {
                let t = 2.0 * PI * i as f64 / n as f64;
                let (x, y) = (rc * t.sin() - e * psi.sin(), rc * t.cos() - e * psi.cos());
                (x.atan2(y), x.hypot(y))
            })
            .collect();
        for ccw in [true, false] {
            let s = if ccw { 1.0 } else { -1.0 };
            let expected = (s * (psi + PI)).rem_euclid(2.0 * PI);
            let flat = FlatFollowerSolver::new(&profile, rc - e, ccw).unwrap();
            let small = RollerFollowerSolver::new(&profile, 0.004, rc - e, ccw).unwrap();
            let large = RollerFollowerSolver::new(&profile, 0.012, rc - e, ccw).unwrap();
            for (follower, found) in [
                ("flat", flat.lobe_centreline().unwrap()),
                ("4 mm roller", small.lobe_centreline().unwrap()),
                ("12 mm roller", large.lobe_centreline().unwrap()),
            ] {
                // the circle is a 3600-gon: its support wavers by the sag, rc·(1 − cos(π/n)),
                // about 1.5e-8 m against a flank slope of about e at half lift, so the
                // crossings by 1.5e-8/0.004 < 4e-6 rad (measured: at most 8.8e-7, the 4 mm
                // roller at ψ = 6)
                let gap = (found - expected + PI).rem_euclid(2.0 * PI) - PI;
                assert!(
                    gap.abs() < 4e-6,
                    "{follower}, ψ {psi}, ccw {ccw}: {found} against {expected}"
                );
            }
        }
    }
}

/// A square lobe (vertices at radius R on the diagonals) under a roller of radius r_f: turned
/// by β from a flat top, the top edge lies at R/√2 from the centre with its normal at β, so
/// while the roller touches it inside the edge its centre is on the axis at
/// (R/√2 + r_f)/cos β (the capsule's offset line, not an end cap).
#[test]
fn a_roller_on_a_square_lobes_edge_sits_at_the_offset_lines_height() {
    let (r, rf) = (0.02, 0.01);
    let square: Profile = (0..4)
        .map(|i| (PI / 4.0 + PI / 2.0 * i as f64, r))
        .collect();
    let base = r / 2f64.sqrt();
    for ccw in [true, false] {
        let solver = RollerFollowerSolver::new(&square, rf, base, ccw).unwrap();
        for beta_deg in [-20.0f64, -7.0, 3.0, 11.0, 25.0] {
            let beta = beta_deg.to_radians();
            // the foot of the perpendicular from the centre to the edge is (y_c·sin β·cos β,
            // ...) along it: within the edge's half length R/√2 for these angles
            let centre = (base + rf) / beta.cos();
            assert!((centre * beta.sin()).abs() < base);
            let phi = if ccw { beta } else { -beta };
            let lift = solver.contact(phi).lift;
            let expected = centre - base - rf;
            assert!(
                (lift - expected).abs() < 1e-15,
                "ccw {ccw}, β {beta_deg}°: {lift} vs {expected}"
            );
        }
    }
}

/// A profile with every point written twice (a reader's or a digitiser's repeat, a closing
/// point equal to the first) outlines the same lobe: a roller on it has the same lift, to
/// rounding, and a finite effective radius of the same value, whichever of the segments (some
/// of them now of zero length) the search finds it on.
#[test]
fn repeated_points_give_the_same_roller_contact() {
    let (designed, _) = lobes(720);
    let repeated: Profile = designed.iter().flat_map(|&p| [p, p]).collect();
    for ccw in [true, false] {
        let once = RollerFollowerSolver::new(&designed, 0.008, 0.0175, ccw).unwrap();
        let twice = RollerFollowerSolver::new(&repeated, 0.008, 0.0175, ccw).unwrap();
        for i in 0..1440 {
            let phi = 2.0 * PI * i as f64 / 1440.0;
            let (a, b) = (once.contact(phi), twice.contact(phi));
            assert!(
                (a.lift - b.lift).abs() < 1e-15,
                "ccw {ccw}, φ {phi}: {} vs {}",
                a.lift,
                b.lift
            );
            assert!(
                b.effective_radius.is_finite()
                    && (a.effective_radius - b.effective_radius).abs() < 1e-12,
                "ccw {ccw}, φ {phi}: {} vs {}",
                a.effective_radius,
                b.effective_radius
            );
        }
    }
}

/// The fewest points that outline a lobe, three (a triangle on the cam centre, vertices at
/// radius R): a flat face meets its highest vertex, R·max cos(a_i − s_r·φ) from the centre
/// (the brute-force envelope), resting on an edge at R/2; two points are refused.
#[test]
fn a_triangle_is_the_smallest_lobe_and_two_points_are_refused() {
    let r = 0.02;
    let triangle: Profile = (0..3).map(|i| (2.0 * PI * i as f64 / 3.0, r)).collect();
    for ccw in [true, false] {
        let solver = FlatFollowerSolver::new(&triangle, 0.5 * r, ccw).unwrap();
        for i in 0..360 {
            let phi = 2.0 * PI * i as f64 / 360.0;
            let expected = envelope(&triangle, phi, ccw).0 - 0.5 * r;
            let lift = solver.contact(phi).lift;
            assert!(
                (lift - expected).abs() < 1e-15,
                "ccw {ccw}, φ {phi}: {lift} vs {expected}"
            );
        }
        // the face flat on the edge opposite a vertex, at φ = π from it
        assert!(solver.contact(PI).lift.abs() < 1e-15);
    }
    for (follower, refused) in [
        (
            "flat",
            FlatFollowerSolver::new(&triangle[..2], 0.5 * r, true).err(),
        ),
        (
            "roller",
            RollerFollowerSolver::new(&triangle[..2], 0.005, 0.5 * r, true).err(),
        ),
    ] {
        let message = refused.expect(follower).to_string();
        assert!(
            message.contains("2 points cannot outline a lobe"),
            "{follower}: {message}"
        );
    }
}

/// A round lobe (a circle on the cam centre, its radius the base circle's) lifts nothing: its
/// centreline is refused as undefined for that reason, by either follower, not as a lift that
/// never falls to half its (zero) peak.
#[test]
fn a_round_lobes_centreline_is_refused_for_having_no_lift() {
    let (rc, n) = (0.02, 720);
    let profile: Profile = (0..n)
        .map(|i| (2.0 * PI * i as f64 / n as f64, rc))
        .collect();
    for ccw in [true, false] {
        let flat = FlatFollowerSolver::new(&profile, rc, ccw).unwrap();
        let roller = RollerFollowerSolver::new(&profile, 0.006, rc, ccw).unwrap();
        for (follower, refused) in [
            ("flat", flat.lobe_centreline()),
            ("roller", roller.lobe_centreline()),
        ] {
            let message = refused.expect_err(follower).to_string();
            assert!(
                message.contains("the lobe has no lift"),
                "{follower}, ccw {ccw}: {message}"
            );
        }
    }
}

/// An asymmetric lobe (its opening ramp longer than its closing one, so its nose is not its
/// centreline), turned to any angle: the centreline is the midpoint of the brute-force
/// envelope's half-lift crossings.
#[test]
fn an_asymmetric_lobes_centreline_is_midway_between_its_half_lift_flanks() {
    let (designed, _) = lobes(1440);
    let half = 0.5 * 0.009;
    for turn in [0.0, 1.0, 3.5] {
        let profile: Profile = designed.iter().map(|&(a, r)| (a - turn, r)).collect();
        for ccw in [true, false] {
            let found = FlatFollowerSolver::new(&profile, 0.0175, ccw)
                .unwrap()
                .lobe_centreline()
                .unwrap();
            let lift = |phi: f64| envelope(&profile, phi, ccw).0 - 0.0175;
            // the crossings from a fine scan of the envelope, refined by bisection
            let scan: Vec<f64> = (0..7200)
                .map(|k| lift(2.0 * PI * k as f64 / 7200.0))
                .collect();
            let mut crossings = Vec::new();
            for k in 0..7200 {
                let (a, b) = (scan[k], scan[(k + 1) % 7200]);
                if (a < half) != (b < half) {
                    let (mut lo, mut hi) = (
                        2.0 * PI * k as f64 / 7200.0,
                        2.0 * PI * (k + 1) as f64 / 7200.0,
                    );
                    for _ in 0..60 {
                        let mid = 0.5 * (lo + hi);
                        if (lift(mid) < half) == (a < half) {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    crossings.push((0.5 * (lo + hi), a < half));
                }
            }
            assert_eq!(crossings.len(), 2, "one lobe, two flanks: {crossings:?}");
            let up = crossings.iter().find(|c| c.1).unwrap().0;
            let down = crossings.iter().find(|c| !c.1).unwrap().0;
            let expected = (up + 0.5 * (down - up).rem_euclid(2.0 * PI)).rem_euclid(2.0 * PI);
            let gap = (found - expected + PI).rem_euclid(2.0 * PI) - PI;
            assert!(
                gap.abs() < 1e-9,
                "turn {turn}, ccw {ccw}: {found} against {expected}"
            );
            // and the nose is not there, the lobe being asymmetric: the nose, at outline angle
            // −turn, meets the follower at s_r·φ = −turn (1.06° of cam from the centreline,
            // measured: a fifth of the ramps' 0.2 rad difference)
            let s = if ccw { 1.0 } else { -1.0 };
            let nose_gap = (-s * turn - expected + PI).rem_euclid(2.0 * PI) - PI;
            assert!(
                nose_gap.abs() > 0.01,
                "turn {turn}, ccw {ccw}: nose {nose_gap}"
            );
        }
    }
}

/// The roller's peak lift is the outline's farthest radius less the base radius, as the
/// centreline takes it: no scanned lift exceeds it, and the best of a fine scan comes within
/// the scan's own resolution of it (the asymmetric lobe, 4 and 12 mm rollers).
#[test]
fn a_rollers_peak_lift_is_the_farthest_radius_less_the_base() {
    let (designed, _) = lobes(1440);
    let farthest = designed.iter().map(|p| p.1).fold(0.0, f64::max);
    for rf in [0.004, 0.012] {
        let solver = RollerFollowerSolver::new(&designed, rf, 0.0175, true).unwrap();
        let best = (0..20_000)
            .map(|k| solver.contact(2.0 * PI * k as f64 / 20_000.0).lift)
            .fold(f64::NEG_INFINITY, f64::max);
        let exact = farthest - 0.0175;
        // the nose dwell (0.1 rad) holds the lift within the profile's own 1440-gon sag of the
        // peak, and the scan lands inside it
        assert!(
            best <= exact + 1e-15 && best > exact - 1e-7,
            "{rf}: {best} against {exact}"
        );
    }
}

/// Lift measured from a base circle the whole lobe lies inside: no lift, no centreline.
#[test]
fn a_lobe_inside_its_base_circle_has_no_centreline() {
    let profile = eccentric(0.02, 0.004, 360);
    for base in [0.03, 0.05] {
        let solver = FlatFollowerSolver::new(&profile, base, true).unwrap();
        let e = solver.lobe_centreline().unwrap_err().to_string();
        assert!(e.contains("no lift"), "{e}");
    }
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

/// An eccentric circular cam (circle radius r_c, centre e off the cam axis) under an in-line
/// roller of radius r_f: the roller centre sits r_c + r_f from the circle's centre, so
/// y_c = −e·cos β + √((r_c + r_f)² − e²·sin²β), and R_eff = dy_c/dβ = e·sin β − e²·sin β·cos β /
/// √((r_c + r_f)² − e²·sin²β).
#[test]
fn roller_on_an_eccentric_circle_meets_the_closed_form() {
    let (rc, e, n) = (0.02, 0.004, 3600);
    let profile = eccentric(rc, e, n);
    // the inscribed polygon lies inside the circle by at most r_c·(1 − cos(h/2))
    let sag = rc * (1.0 - (PI / n as f64).cos());
    for (rf, ccw) in [(0.005, true), (0.015, false)] {
        let solver = RollerFollowerSolver::new(&profile, rf, rc - e, ccw).unwrap();
        for i in 0..720 {
            let phi = (i as f64 * 0.5).to_radians();
            let beta = if ccw { phi } else { -phi };
            let (s, c) = beta.sin_cos();
            let root = ((rc + rf).powi(2) - (e * s).powi(2)).sqrt();
            let lift = -e * c + root - (rc - e) - rf;
            let contact = solver.contact(phi);
            // the radial sag, seen along the follower axis at the pressure angle
            let axial_sag = sag / (1.0 - (e / (rc + rf)).powi(2)).sqrt();
            assert!(
                (contact.lift - lift).abs() <= axial_sag + 1e-12,
                "r_f {rf}, φ {phi}: {} vs {lift}",
                contact.lift
            );
            let arm = e * s - e * e * s * c / root;
            // a chord's normal is the circle's at the chord's middle, so the polygon's contact
            // normal is within h/2 of the true one: |ΔR_eff| ≲ y_c·(h/2)/n_y², n_y > 0.98 here
            let h = 2.0 * PI / n as f64;
            assert!(
                (contact.effective_radius - arm).abs() <= (rc + rf + e) * h,
                "r_f {rf}, φ {phi}: R_eff {} vs {arm}",
                contact.effective_radius
            );
        }
    }
}

/// Brute force for a roller: the highest roller centre over every point of the outline,
/// each segment subdivided finely, y + √(r_f² − x²) for points within r_f of the axis.
fn roller_envelope(profile: &[(f64, f64)], rf: f64, cam_angle: f64, ccw: bool) -> f64 {
    roller_envelope_spaced(profile, rf, cam_angle, ccw, f64::INFINITY)
}

/// [`roller_envelope`] with each segment cut into 64 pieces or pieces no longer than
/// `spacing` (m), whichever are more: the sampled points' sag below the exact envelope is at
/// most (spacing/2)²/(2·r_f).
fn roller_envelope_spaced(
    profile: &[(f64, f64)],
    rf: f64,
    cam_angle: f64,
    ccw: bool,
    spacing: f64,
) -> f64 {
    let beta = if ccw { cam_angle } else { -cam_angle };
    let (s, c) = beta.sin_cos();
    let world: Vec<(f64, f64)> = profile
        .iter()
        .map(|&(a, r)| {
            let (x, y) = (r * a.sin(), r * a.cos());
            (x * c - y * s, x * s + y * c)
        })
        .collect();
    let mut best = f64::NEG_INFINITY;
    for k in 0..world.len() {
        let (p, q) = (world[k], world[(k + 1) % world.len()]);
        let pieces = ((q.0 - p.0).hypot(q.1 - p.1) / spacing).ceil().max(64.0) as usize;
        for j in 0..pieces {
            let t = j as f64 / pieces as f64;
            let (x, y) = (p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1));
            if x.abs() < rf {
                best = best.max(y + (rf * rf - x * x).sqrt());
            }
        }
    }
    best
}

/// A roller rides the designed lobe and, where it fits, into a concave dip, matching the
/// brute-force envelope; its lift's slope against the lobe's turn is the effective radius
/// (virtual work), checked by a central difference.
#[test]
fn roller_on_convex_and_concave_lobes_matches_the_brute_force_envelope() {
    let (designed, notched) = lobes(720);
    let flat = FlatFollowerSolver::new(&notched, 0.0175, true).unwrap();
    let mut below_hull = 0;
    for (profile, rf, ccw) in [
        (&designed, 0.008, true),
        (&notched, 0.002, true),
        (&notched, 0.010, false),
    ] {
        let solver = RollerFollowerSolver::new(profile, rf, 0.0175, ccw).unwrap();
        for i in 0..360 {
            let phi = 2.0 * PI * i as f64 / 360.0;
            let c = solver.contact(phi);
            let brute = roller_envelope(profile, rf, phi, ccw) - 0.0175 - rf;
            // the subdivided brute force is a lower bound within its sampling sag
            assert!(
                c.lift >= brute - 1e-10 && c.lift - brute < 1e-8,
                "r_f {rf}, φ {phi}: {} vs {brute}",
                c.lift
            );
            let d = 1e-5;
            let slope = (solver.contact(phi + d).lift - solver.contact(phi - d).lift) / (2.0 * d);
            let slope = if ccw { slope } else { -slope };
            assert!(
                (slope - c.effective_radius).abs() < 2e-4 * 0.009 + 1e-3 * c.effective_radius.abs(),
                "r_f {rf}, φ {phi}: dh/dβ {slope} vs R_eff {}",
                c.effective_radius
            );
            if rf == 0.002 && flat.contact(phi).lift > c.lift + 1e-5 {
                below_hull += 1;
            }
        }
    }
    // the small roller drops into the dip that a flat face bridges
    assert!(below_hull > 0);
}

/// A damaged lobe file (angle in degrees, radius in mm, whitespace between; `#` lines and
/// a header skipped) as (rad, m) points.
fn damaged_profile(text: &str) -> Profile {
    text.lines()
        .filter(|l| l.starts_with(|c: char| c.is_ascii_digit()))
        .map(|line| {
            let mut fields = line.split_whitespace().map(|f| f.parse::<f64>().unwrap());
            let (deg, mm) = (fields.next().unwrap(), fields.next().unwrap());
            (deg.to_radians(), mm * 1e-3)
        })
        .collect()
}

/// A roller over two damaged lobes, as the `cam_profile` fuzz target made them from the
/// committed profiles (tests/data/damaged-lobe*.txt): the first the designed lobe with
/// one-point spikes (17.6 → 34.6 mm at 62°, 17.5 → 31.5 mm at 158°) and a shifted stretch,
/// the second the measured lobe with spikes to 79.9 mm and one radius of 0.15 mm (so its base
/// radius, and a roller of 0.3 of it, 44 µm, 600 times smaller than the lobe). The roller's
/// lift is the brute-force envelope's at every angle. Regressions: (1) the refinement after
/// parry's shape cast moved the roller along the axis by the gap over the contact normal's
/// vertical part, which on a spike's near-vertical flank is tiny, so it jumped clear of the
/// lobe — an 86 mm lift at 60° from the first lobe, whose radii span 17.1–34.6 mm, which
/// `cam solve --follower roller --roller-radius-m 0.00513` wrote out as a number like any
/// other; (2) the cast itself passed the 44 µm roller through the second lobe's top, to a lift
/// of −25.6 mm where the envelope is +17.3 mm.
#[test]
fn roller_over_damaged_lobes_matches_the_brute_force_envelope() {
    for text in [
        include_str!("data/damaged-lobe.txt"),
        include_str!("data/damaged-lobe-2.txt"),
    ] {
        let damaged = damaged_profile(text);
        let base = damaged.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        for (rf, ccw) in [
            (0.3 * base, false),
            (0.3 * base, true),
            (0.002, false),
            (0.00513, true),
        ] {
            let solver = RollerFollowerSolver::new(&damaged, rf, base, ccw).unwrap();
            for i in 0..72 {
                let phi = 2.0 * PI * i as f64 / 72.0;
                let c = solver.contact(phi);
                // sampled every micrometre or r_f/200 if finer: below the exact envelope by
                // at most (spacing/2)²/(2·r_f·n_y), under 1e-7 m for contact normals steeper
                // than n_y = 0.003 on any of these rollers
                let spacing = (rf / 200.0).min(1e-6);
                let brute = roller_envelope_spaced(&damaged, rf, phi, ccw, spacing) - base - rf;
                assert!(
                    c.lift >= brute - 1e-10 && c.lift - brute < 1e-7,
                    "base {base}, r_f {rf}, ccw {ccw}, φ {phi}: {} vs {brute}",
                    c.lift
                );
            }
        }
    }
}

#[test]
fn bad_rollers_are_refused() {
    let circle: Vec<(f64, f64)> = (0..36).map(|i| (i as f64 * 0.1745, 0.02)).collect();
    for rf in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        assert!(RollerFollowerSolver::new(&circle, rf, 0.02, true).is_err());
    }
    assert!(RollerFollowerSolver::new(&circle[..2], 0.01, 0.02, true).is_err());
}

mod random_eccentric_cams {
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::{Config, FileFailurePersistence};

    fn config() -> Config {
        let scale = std::env::var("VENGINE_PROPTEST_SCALE")
            .ok()
            .and_then(|s| s.parse::<f64>().ok())
            .filter(|s| s.is_finite() && *s > 0.0)
            .unwrap_or(1.0);
        Config {
            cases: ((24.0 * scale).ceil() as u32).max(1),
            failure_persistence: Some(Box::new(FileFailurePersistence::Direct(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../proptest-regressions/multibody-cam.txt"
            )))),
            ..Config::default()
        }
    }

    proptest! {
        #![proptest_config(config())]

        /// Over the space of eccentric cams and rollers, both followers meet the closed forms
        /// to the polygon's resolution: flat e·(1 − cos β), roller
        /// −e·cos β + √((r_c + r_f)² − e²·sin²β) − (r_c − e) − r_f.
        #[test]
        fn both_followers_meet_the_closed_forms(
            rc in 0.010f64..0.030,
            e_frac in 0.02f64..0.4,
            rf in 0.002f64..0.020,
            ccw in any::<bool>(),
            angles in proptest::collection::vec(0.0f64..(2.0 * PI), 8),
        ) {
            let e = e_frac * rc;
            let n = 3600;
            let profile = eccentric(rc, e, n);
            let sag = rc * (1.0 - (PI / n as f64).cos());
            let h = 2.0 * PI / n as f64;
            let flat = FlatFollowerSolver::new(&profile, rc - e, ccw).unwrap();
            let roller = RollerFollowerSolver::new(&profile, rf, rc - e, ccw).unwrap();
            for phi in angles {
                let beta = if ccw { phi } else { -phi };
                let (s, c) = beta.sin_cos();
                let f = flat.contact(phi);
                prop_assert!(
                    (f.lift - e * (1.0 - c)).abs() <= sag + 1e-15,
                    "flat lift {} against {}, sag {sag:e}", f.lift, e * (1.0 - c)
                );
                let root = ((rc + rf).powi(2) - (e * s).powi(2)).sqrt();
                let r = roller.contact(phi);
                // the polygon's radial sag moves the roller centre along the follower axis by
                // sag / cos(pressure angle), sin(pressure angle) ≤ e/(r_c + r_f)
                let axial_sag = sag / (1.0 - (e / (rc + rf)).powi(2)).sqrt();
                prop_assert!(
                    (r.lift - (-e * c + root - (rc - e) - rf)).abs() <= axial_sag + 1e-10,
                    "roller lift {}", r.lift
                );
                let arm = e * s - e * e * s * c / root;
                // the pressure angle stays under asin(0.4·r_c/(r_c + r_f)) < 24°: n_y > 0.9
                prop_assert!((r.effective_radius - arm).abs() <= 1.3 * (rc + rf + e) * h);
            }
        }
    }
}
