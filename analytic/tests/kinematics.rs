//! Kinematics against computations independent of the thesis' derivations:
//! forward-mode differentiation of the position formulas, the classic zero-offset
//! slider-crank, a geometric construction, numerical extremum searches.

mod common;

use common::*;
use proptest::prelude::*;
use std::f64::consts::PI;
use vengine_analytic::*;

fn close(name: &str, got: f64, want: f64, tol: f64) -> Result<(), TestCaseError> {
    prop_assert!(
        (got - want).abs() <= tol,
        "{name}: got {got:e}, want {want:e}, |diff| {:e} > tol {tol:e}",
        (got - want).abs()
    );
    Ok(())
}

proptest! {
    #![proptest_config(config(4000, concat!(env!("CARGO_MANIFEST_DIR"), "/../proptest-regressions/analytic-kinematics.txt")))]

    /// Every velocity and acceleration equals the time derivative of the position below it,
    /// obtained by pushing the jet (ψ, ω, α) through the position formulas.
    #[test]
    fn rates_are_time_derivatives_of_positions(g in geometry(), (theta, omega, alpha) in operating_point()) {
        let m = mechanism(g);
        let state = m.evaluate(theta, omega, alpha);
        let psi = m.crank_angle(theta);
        let jets = jet_positions(&g, Jet::seed(psi, omega, alpha));
        let sc = scales(&g, psi, omega, alpha);
        let ops = 64.0;

        close("pin_position", state.pin_position, jets.pin.v, tolerance(ops, sc.position))?;
        close("pin_velocity", state.pin_velocity, jets.pin.d1, tolerance(ops, sc.velocity))?;
        close("pin_acceleration", state.pin_acceleration, jets.pin.d2, tolerance(ops, sc.acceleration))?;
        close("piston_velocity", state.piston_velocity, -jets.pin.d1, tolerance(ops, sc.velocity))?;
        close("piston_acceleration", state.piston_acceleration, -jets.pin.d2, tolerance(ops, sc.acceleration))?;
        close("rod_cg_x", state.rod_cg_x, jets.rod_cg_x.v, tolerance(ops, sc.position))?;
        close("rod_cg_y", state.rod_cg_y, jets.rod_cg_y.v, tolerance(ops, sc.position))?;
        close("rod_cg_vx", state.rod_cg_vx, jets.rod_cg_x.d1, tolerance(ops, sc.velocity))?;
        close("rod_cg_vy", state.rod_cg_vy, jets.rod_cg_y.d1, tolerance(ops, sc.velocity))?;
        close("rod_cg_ax", state.rod_cg_ax, jets.rod_cg_x.d2, tolerance(ops, sc.acceleration))?;
        close("rod_cg_ay", state.rod_cg_ay, jets.rod_cg_y.d2, tolerance(ops, sc.acceleration))?;
        close("rod_angle", state.rod_angle, jets.rod_angle.v, tolerance(ops, 1.0))?;
        close("rod_angular_velocity", state.rod_angular_velocity, jets.rod_angle.d1, tolerance(ops, sc.angular_velocity))?;
        close("rod_angular_acceleration", state.rod_angular_acceleration, jets.rod_angle.d2, tolerance(ops, sc.angular_acceleration))?;

        // Volume and area are affine in x_cyl (Eq. 4.25–4.30), so their rates follow too.
        let area_piston = PI * g.bore * g.bore / 4.0;
        let perimeter = PI * g.bore;
        close("volume_rate", state.volume_rate, -area_piston * jets.pin.d1, area_piston * tolerance(ops, sc.velocity))?;
        close("volume_acceleration", state.volume_acceleration, -area_piston * jets.pin.d2, area_piston * tolerance(ops, sc.acceleration))?;
        close("area_rate", state.area_rate, -perimeter * jets.pin.d1, perimeter * tolerance(ops, sc.velocity))?;
        close("area_acceleration", state.area_acceleration, -perimeter * jets.pin.d2, perimeter * tolerance(ops, sc.acceleration))?;
    }

    /// The per-equation methods (written as the thesis prints them, corrected) agree with the
    /// fused evaluation, which regroups the algebra.
    #[test]
    fn equation_methods_agree_with_fused_evaluation(g in geometry(), (theta, omega, alpha) in operating_point()) {
        let m = mechanism(g);
        let s = m.evaluate(theta, omega, alpha);
        let psi = m.crank_angle(theta);
        let sc = scales(&g, psi, omega, alpha);
        let ops = 64.0;
        close("pin_position", m.pin_position(psi), s.pin_position, tolerance(ops, sc.position))?;
        close("piston_position", m.piston_position(psi), s.piston_position, tolerance(ops, sc.position))?;
        close("pin_velocity", m.pin_velocity(psi, omega), s.pin_velocity, tolerance(ops, sc.velocity))?;
        close("pin_acceleration", m.pin_acceleration(psi, omega, alpha), s.pin_acceleration, tolerance(ops, sc.acceleration))?;
        close("piston_velocity", m.piston_velocity(psi, omega), s.piston_velocity, tolerance(ops, sc.velocity))?;
        close("piston_acceleration", m.piston_acceleration(psi, omega, alpha), s.piston_acceleration, tolerance(ops, sc.acceleration))?;
        close("volume", m.cylinder_volume(psi), s.volume, m.piston_area() * tolerance(ops, sc.position))?;
        close("volume_rate", m.cylinder_volume_rate(psi, omega), s.volume_rate, m.piston_area() * tolerance(ops, sc.velocity))?;
        close("volume_acceleration", m.cylinder_volume_acceleration(psi, omega, alpha), s.volume_acceleration, m.piston_area() * tolerance(ops, sc.acceleration))?;
        let perimeter = PI * g.bore;
        close("area", m.cylinder_area(psi), s.area, perimeter * tolerance(ops, sc.position + g.bore))?;
        close("area_rate", m.cylinder_area_rate(psi, omega), s.area_rate, perimeter * tolerance(ops, sc.velocity))?;
        close("area_acceleration", m.cylinder_area_acceleration(psi, omega, alpha), s.area_acceleration, perimeter * tolerance(ops, sc.acceleration))?;
        let (x, y) = m.rod_cg_position(psi);
        let (vx, vy) = m.rod_cg_velocity(psi, omega);
        let (ax, ay) = m.rod_cg_acceleration(psi, omega, alpha);
        close("rod_cg_x", x, s.rod_cg_x, tolerance(ops, sc.position))?;
        close("rod_cg_y", y, s.rod_cg_y, tolerance(ops, sc.position))?;
        close("rod_cg_vx", vx, s.rod_cg_vx, tolerance(ops, sc.velocity))?;
        close("rod_cg_vy", vy, s.rod_cg_vy, tolerance(ops, sc.velocity))?;
        close("rod_cg_ax", ax, s.rod_cg_ax, tolerance(ops, sc.acceleration))?;
        close("rod_cg_ay", ay, s.rod_cg_ay, tolerance(ops, sc.acceleration))?;
        close("rod_angle", m.rod_angle(psi), s.rod_angle, tolerance(ops, 1.0))?;
        close("rod_angular_velocity", m.rod_angular_velocity(psi, omega), s.rod_angular_velocity, tolerance(ops, sc.angular_velocity))?;
        close("rod_angular_acceleration", m.rod_angular_acceleration(psi, omega, alpha), s.rod_angular_acceleration, tolerance(ops, sc.angular_acceleration))?;
        let first = sc.velocity / omega.abs().max(f64::MIN_POSITIVE);
        close("velocity_ratio", m.velocity_ratio(psi), s.velocity_ratio, tolerance(ops, first))?;
    }

    /// A geometric construction: the rod really joins the crank pin to a point on the pin line,
    /// at length L; its centre of mass lies on it at L_c from the big end; τ is its angle.
    #[test]
    fn positions_satisfy_the_mechanism_constraints(g in geometry(), theta in -30.0f64..30.0) {
        let m = mechanism(g);
        let s = m.evaluate(theta, 0.0, 0.0);
        let psi = s.crank_angle;
        let k = g.crank_radius;
        let l = g.rod_length;
        let offset = g.crank_offset + g.pin_offset;
        let crank_pin = (k * psi.sin(), k * psi.cos());
        let piston_pin = (-offset, s.pin_position);
        let rod = (piston_pin.0 - crank_pin.0, piston_pin.1 - crank_pin.1);
        let tol = tolerance(16.0, l + k);
        close("rod length", rod.0.hypot(rod.1), l, tol)?;
        prop_assert!(rod.1 > 0.0, "the piston pin is above the crank pin");
        let t = g.rod_cg_from_big_end / l;
        close("cg x on the rod", s.rod_cg_x, crank_pin.0 + t * rod.0, tol)?;
        close("cg y on the rod", s.rod_cg_y, crank_pin.1 + t * rod.1, tol)?;
        // τ from the cylinder axis, positive with rotation (clockwise, towards +x at the top):
        // the rod leans towards −x when the crank pin is at +x.
        close("rod angle", s.rod_angle, (rod.0).atan2(rod.1), tolerance(16.0, 1.0))?;
        close("x_cyl", s.piston_position, m.pin_position_tdc() - s.pin_position, tol)?;
        prop_assert!(s.piston_position >= -tol && s.piston_position <= m.stroke() + tol);
    }

    /// φ_TDC and φ_BDC are the extremes of x_pin, found by a numerical search; the stroke is
    /// their difference and the two stroke durations fill one revolution.
    #[test]
    fn dead_centres_are_the_extremes(g in geometry()) {
        let m = mechanism(g);
        let x = |psi: f64| m.pin_position(psi);
        // Dense scan of one revolution, then golden-section refinement around the best point.
        let n = 3600;
        let grid: Vec<f64> = (0..n).map(|i| -PI + 2.0 * PI * i as f64 / n as f64).collect();
        let (mut top, mut bottom) = (grid[0], grid[0]);
        for &p in &grid {
            if x(p) > x(top) { top = p; }
            if x(p) < x(bottom) { bottom = p; }
        }
        let h = 2.0 * PI / n as f64;
        let top = golden(|p| -x(p), top - h, top + h);
        let bottom = golden(x, bottom - h, bottom + h);
        let wrap = |a: f64| (a + PI).rem_euclid(2.0 * PI) - PI;
        // Near a flat extremum x differs from its peak by ½|x''|δ²; once that is below the
        // round-off of x (allow 16 ulp) the search cannot tell: δ = √(32 ε |x| / |x''|).
        let tol_angle = |at: f64| {
            let curvature = m.acceleration_ratio(at).abs();
            (32.0 * f64::EPSILON * x(at).abs() / curvature).sqrt() + 64.0 * f64::EPSILON
        };
        close("phi_tdc", wrap(top - m.obliquity_tdc()), 0.0, tol_angle(m.obliquity_tdc()))?;
        close("phi_bdc", wrap(bottom - m.obliquity_bdc()), 0.0, tol_angle(m.obliquity_bdc()))?;
        let tol = tolerance(16.0, g.rod_length + g.crank_radius);
        close("stroke", m.stroke(), x(m.obliquity_tdc()) - x(m.obliquity_bdc()), tol)?;
        close("x_pin at TDC", m.pin_position_tdc(), x(m.obliquity_tdc()), tol)?;
        // the closed forms √((L ± K)² − O_t²) against the searched extremes themselves
        close("x_pin at the highest found", m.pin_position_tdc(), x(top), tol)?;
        close("x_pin at the lowest found", m.pin_position_bdc(), x(bottom), tol)?;
        close("durations", m.stroke_duration_down() + m.stroke_duration_up(), 2.0 * PI, 8.0 * f64::EPSILON * 2.0 * PI)?;
        // The piston is at rest at both dead centres.
        let first = g.crank_radius * (1.0 + 1.0);
        close("A at TDC", m.velocity_ratio(m.obliquity_tdc()), 0.0, tolerance(32.0, first))?;
        close("A at BDC", m.velocity_ratio(m.obliquity_bdc()), 0.0, tolerance(32.0, first))?;
    }

    /// Zero offset reduces to the classic slider-crank in its textbook form
    /// (e.g. Heywood 1988, Eq. 2.5; the acceleration differentiated once more).
    #[test]
    fn zero_offset_is_the_classic_slider_crank(
        k in 0.005f64..0.2, l_over_k in 2.5f64..6.0, (theta, omega, alpha) in operating_point()
    ) {
        let l = k * l_over_k;
        let g = CrankGeometry { crank_radius: k, rod_length: l, crank_offset: 0.0, pin_offset: 0.0,
            bore: 0.08, compression_ratio: 10.0, rod_cg_from_big_end: 0.3 * l };
        let m = mechanism(g);
        let s = m.evaluate(theta, omega, alpha);
        prop_assert_eq!(m.obliquity_tdc(), 0.0);
        prop_assert!((m.obliquity_bdc() - PI).abs() <= 4.0 * f64::EPSILON);
        close("stroke", m.stroke(), 2.0 * k, tolerance(8.0, l + k))?;
        let psi = theta;
        let (sn, cs) = psi.sin_cos();
        let w = (l * l - k * k * sn * sn).sqrt();
        let x = k * (1.0 - cs) + l - w;
        let v_per_omega = k * sn * (1.0 + k * cs / w);
        let a_per_omega2 = k * cs + k * k * (l * l * (2.0 * psi).cos() + k * k * sn.powi(4)) / w.powi(3);
        let sc = scales(&g, psi, omega, alpha);
        close("x", s.piston_position, x, tolerance(32.0, sc.position))?;
        close("v", s.piston_velocity, omega * v_per_omega, tolerance(32.0, sc.velocity))?;
        close("a", s.piston_acceleration, alpha * v_per_omega + omega * omega * a_per_omega2, tolerance(64.0, sc.acceleration))?;
        // Rod obliquity β: sin β = (K/L) sin ψ, β̇ = ω K cos ψ / (L cos β); τ = −β.
        let beta = (k / l * sn).asin();
        close("rod angle", s.rod_angle, -beta, tolerance(8.0, 1.0))?;
        close("rod omega", s.rod_angular_velocity, -omega * k * cs / (l * beta.cos()), tolerance(32.0, sc.angular_velocity))?;
        let r = lc_ratio(&g);
        close("cg x", s.rod_cg_x, (1.0 - r) * k * sn, tolerance(16.0, sc.position))?;
        close("cg y", s.rod_cg_y, k * cs + r * w, tolerance(16.0, sc.position))?;
    }

    /// Volumes: V_TDC, V_BDC and the swept volume are consistent with x_cyl; r = V_BDC/V_TDC.
    #[test]
    fn volumes_match_the_compression_ratio(g in geometry()) {
        let m = mechanism(g);
        let tdc = m.evaluate(0.0, 0.0, 0.0);
        let bdc = m.evaluate(m.stroke_duration_down(), 0.0, 0.0);
        let tol = m.piston_area() * tolerance(32.0, g.rod_length + g.crank_radius);
        close("V at TDC", tdc.volume, m.tdc_volume(), tol)?;
        close("V at BDC", bdc.volume, m.bdc_volume(), tol)?;
        close("swept", m.bdc_volume() - m.tdc_volume(), m.swept_volume(), tol)?;
        let r = m.bdc_volume() / m.tdc_volume();
        close("r", r, g.compression_ratio, 32.0 * f64::EPSILON * r)?;
        // The area at TDC is the two bore discs plus the liner of the clearance height.
        let expected_area = 2.0 * m.piston_area() + PI * g.bore * m.chamber_height();
        // x_cyl at TDC is a difference of two ≈ (L + K) numbers: its round-off, times the
        // bore's perimeter, is part of the scale.
        let scale = expected_area + PI * g.bore * (g.rod_length + g.crank_radius);
        close("A at TDC", tdc.area, expected_area, tolerance(32.0, scale))?;
    }

    /// A unit-speed evaluation taken to (ω, α) equals the direct evaluation (every rate is
    /// linear in ω, α and ω²), which the simulator relies on.
    #[test]
    fn unit_speed_states_scale_exactly(g in geometry(), (theta, omega, alpha) in operating_point()) {
        let m = mechanism(g);
        let direct = m.evaluate(theta, omega, alpha);
        let scaled = m.evaluate(theta, 1.0, 0.0).at_speed(omega, alpha);
        let sc = scales(&g, direct.crank_angle, omega, alpha);
        close("x", scaled.piston_position, direct.piston_position, 0.0)?;
        close("v", scaled.piston_velocity, direct.piston_velocity, tolerance(8.0, sc.velocity))?;
        close("a", scaled.piston_acceleration, direct.piston_acceleration, tolerance(8.0, sc.acceleration))?;
        close("cg ay", scaled.rod_cg_ay, direct.rod_cg_ay, tolerance(8.0, sc.acceleration))?;
        close("rod alpha", scaled.rod_angular_acceleration, direct.rod_angular_acceleration, tolerance(8.0, sc.angular_acceleration))?;
        close("dV", scaled.volume_rate, direct.volume_rate, m.piston_area() * tolerance(8.0, sc.velocity))?;
    }

    /// The uniform-step fast path agrees with single evaluations.
    #[test]
    fn uniform_path_matches_single_evaluations(
        g in geometry(), (theta, omega, alpha) in operating_point(), step in 1e-4f64..0.2
    ) {
        let m = mechanism(g);
        let mut out = vec![CylinderState::default(); 53];
        m.evaluate_uniform(theta, step, omega, alpha, &mut out);
        for (i, got) in out.iter().enumerate() {
            let want = m.evaluate(theta + i as f64 * step, omega, alpha);
            let sc = scales(&g, want.crank_angle, omega, alpha);
            // 16 rotation steps between anchors: ≤ 16·2 ε drift in sin and cos.
            let ops = 64.0 * 16.0;
            close("x", got.piston_position, want.piston_position, tolerance(ops, sc.position))?;
            close("v", got.piston_velocity, want.piston_velocity, tolerance(ops, sc.velocity))?;
            close("a", got.piston_acceleration, want.piston_acceleration, tolerance(ops, sc.acceleration))?;
            close("rod alpha", got.rod_angular_acceleration, want.rod_angular_acceleration, tolerance(ops, sc.angular_acceleration))?;
            close("cg ay", got.rod_cg_ay, want.rod_cg_ay, tolerance(ops, sc.acceleration))?;
            // every other field too: ψ itself (its own rounding only), the positions and rates
            close("psi", got.crank_angle, want.crank_angle, tolerance(8.0, want.crank_angle.abs() + PI))?;
            close("pin x", got.pin_position, want.pin_position, tolerance(ops, sc.position))?;
            close("V", got.volume, want.volume, m.piston_area() * tolerance(ops, sc.position))?;
            close("rod angle", got.rod_angle, want.rod_angle, tolerance(ops, 1.0))?;
            close("rod omega", got.rod_angular_velocity, want.rod_angular_velocity, tolerance(ops, sc.angular_velocity))?;
            close("cg x", got.rod_cg_x, want.rod_cg_x, tolerance(ops, sc.position))?;
            close("cg vx", got.rod_cg_vx, want.rod_cg_vx, tolerance(ops, sc.velocity))?;
        }
    }
}

fn lc_ratio(g: &CrankGeometry) -> f64 {
    g.rod_cg_from_big_end / g.rod_length
}

/// Golden-section minimisation of `f` on [a, b] to machine resolution.
fn golden(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..200 {
        let c = b - ratio * (b - a);
        let d = a + ratio * (b - a);
        if f(c) < f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    (a + b) / 2.0
}

/// The thesis' validation mechanism (Table 4.1) at 9000 rpm: the stroke is the offset stroke,
/// not 2K, and the strokes last 179.04° and 180.96°.
#[test]
fn table_4_1_offset_stroke() {
    let g = CrankGeometry {
        crank_radius: 0.027,
        rod_length: 0.13,
        crank_offset: 0.0,
        pin_offset: 0.005,
        bore: 0.072,
        compression_ratio: 10.0,
        rod_cg_from_big_end: 0.04,
    };
    let m = Mechanism::new(g).unwrap();
    // √(0.157² − 0.005²) − √(0.103² − 0.005²), worked by hand
    let by_hand = (0.157f64 * 0.157 - 0.000025).sqrt() - (0.103f64 * 0.103 - 0.000025).sqrt();
    assert!((m.stroke() - by_hand).abs() < 1e-15);
    assert!((m.stroke() - 0.0540418).abs() < 1e-7);
    assert!(
        (m.stroke() - 2.0 * 0.027).abs() > 1e-5,
        "the offset changes the stroke"
    );
    assert!((m.stroke_duration_down().to_degrees() - 179.0426).abs() < 1e-4);
}

/// The compression-ratio equivalence in rate form converges to the exact ratio at second order
/// (Eq. 8.5 against Eq. 8.3).
#[test]
fn compression_ratio_equivalence_rate_form_is_second_order() {
    let g = CrankGeometry {
        crank_radius: 0.027,
        rod_length: 0.13,
        crank_offset: 0.0,
        pin_offset: -0.005,
        bore: 0.072,
        compression_ratio: 10.0,
        rod_cg_from_big_end: 0.04,
    };
    let m = Mechanism::new(g).unwrap();
    let omega = rpm_to_rad_s(3000.0);
    for theta_deg in [30.0f64, 100.0, 250.0, 320.0] {
        let theta = theta_deg.to_radians();
        let now = m.evaluate(theta, omega, 0.0);
        let error = |dt: f64| {
            let before = m.evaluate(theta - omega * dt, omega, 0.0);
            let exact = compression_ratio_equivalence(before.volume, now.volume);
            let rate = compression_ratio_equivalence_from_rate(now.volume, now.volume_rate, dt);
            exact - rate
        };
        // Leading error term: ½·V̈·Δt²/V.
        for dt in [1e-4, 5e-5, 2.5e-5] {
            let leading = 0.5 * now.volume_acceleration * dt * dt / now.volume;
            let e = error(dt);
            assert!(
                (e - leading).abs() < 0.05 * leading.abs(),
                "θ {theta_deg}° dt {dt}: error {e:e} vs leading term {leading:e}"
            );
        }
        let ratio = error(1e-4) / error(5e-5);
        assert!((ratio - 4.0).abs() < 0.2, "second order: ratio {ratio}");
    }
}
