//! Inertia torque: the reduced-inertia form against virtual power and against Newton–Euler,
//! dJ/dψ against a numerical derivative, zero mean at constant speed, gas torque by virtual
//! work.

mod common;

use common::*;
use proptest::prelude::*;
use std::f64::consts::PI;
use vengine_analytic::*;

fn masses() -> impl Strategy<Value = MassProperties> {
    (0.01f64..5.0, 0.01f64..5.0, 1e-5f64..0.05, 0.01f64..2.0).prop_map(|(p, r, i, c)| {
        MassProperties {
            piston_mass: p,
            rod_mass: r,
            rod_inertia: i,
            crankshaft_inertia: c,
        }
    })
}

/// Torque scale: the largest term any correct evaluation adds up, |J|·|α| + |J′|·ω² bounded by
/// the parts' masses times the acceleration scale times the lever K, plus the rod's inertia.
fn torque_scale(g: &CrankGeometry, m: &MassProperties, psi: f64, omega: f64, alpha: f64) -> f64 {
    let sc = scales(g, psi, omega, alpha);
    (m.piston_mass + m.rod_mass) * sc.acceleration * (g.crank_radius + g.rod_length)
        + m.rod_inertia * sc.angular_acceleration
}

proptest! {
    #![proptest_config(config(3000, concat!(env!("CARGO_MANIFEST_DIR"), "/../proptest-regressions/analytic-dynamics.txt")))]

    #[test]
    fn reduced_inertia_form_equals_virtual_power(g in geometry(), m in masses(), (theta, omega, alpha) in operating_point()) {
        prop_assume!(omega.abs() > 1.0);
        let d = CylinderDynamics::new(mechanism(g), m).unwrap();
        let state = d.mechanism().evaluate(theta, omega, alpha);
        let by_inertia = d.inertia_torque(theta, omega, alpha);
        let by_power = d.inertia_torque_from_power(&state, omega).unwrap();
        // The power form divides by ω: its round-off is the power's, over |ω|.
        let tol = tolerance(256.0, torque_scale(&g, &m, state.crank_angle, omega, alpha))
            * (1.0 + (g.crank_radius + g.rod_length) / g.crank_radius);
        prop_assert!((by_inertia - by_power).abs() <= tol, "J form {by_inertia} power form {by_power} tol {tol}");
    }

    #[test]
    fn newton_euler_torque_equals_inertia_torque(g in geometry(), m in masses(), (theta, omega, alpha) in operating_point()) {
        let d = CylinderDynamics::new(mechanism(g), m).unwrap();
        let state = d.mechanism().evaluate(theta, omega, alpha);
        let loads = d.loads(&state, 0.0);
        let t = d.inertia_torque(theta, omega, alpha);
        let root_min = g.rod_length - g.crank_radius - (g.crank_offset + g.pin_offset).abs();
        // Newton–Euler divides by the rod's axial projection (≥ L − K − |O_t|).
        let tol = tolerance(256.0, torque_scale(&g, &m, state.crank_angle, omega, alpha)) * g.rod_length / root_min;
        prop_assert!((loads.crank_torque - t).abs() <= tol, "NE {} energy {t} tol {tol}", loads.crank_torque);
    }

    /// Gas force alone: the torque is F·A(ψ) (virtual work F·dx_cyl), and the forces balance.
    #[test]
    fn gas_torque_is_virtual_work(g in geometry(), m in masses(), theta in -30.0f64..30.0, force in -1e5f64..1e5) {
        let d = CylinderDynamics::new(mechanism(g), m).unwrap();
        let state = d.mechanism().evaluate(theta, 0.0, 0.0);
        let loads = d.loads(&state, force);
        let expected = force * state.velocity_ratio;
        let root_min = g.rod_length - g.crank_radius - (g.crank_offset + g.pin_offset).abs();
        let tol = tolerance(64.0, force.abs() * (g.crank_radius + g.rod_length)) * g.rod_length / root_min;
        prop_assert!((loads.crank_torque - expected).abs() <= tol);
        // At rest the parts carry the gas force through: the crank pin takes it in y, and in x
        // the rod pushes the pin as hard as the wall pushes the piston (no net force).
        prop_assert!((loads.rod_on_crank_pin_y + force).abs() <= tolerance(64.0, force.abs()));
        prop_assert!((loads.rod_on_crank_pin_x - loads.wall_on_piston).abs() <= tolerance(64.0, force.abs() * g.rod_length / root_min));
    }

    /// dJ/dψ equals a Richardson-extrapolated central difference of J.
    #[test]
    fn reduced_inertia_derivative_is_numerical(g in geometry(), m in masses(), theta in -30.0f64..30.0) {
        let d = CylinderDynamics::new(mechanism(g), m).unwrap();
        let j = |t: f64| d.reduced_inertia(t).inertia;
        let h = 1e-3;
        let d1 = (j(theta + h) - j(theta - h)) / (2.0 * h);
        let d2 = (j(theta + h / 2.0) - j(theta - h / 2.0)) / h;
        let numeric = (4.0 * d2 - d1) / 3.0;
        let analytic = d.reduced_inertia(theta).derivative;
        // Richardson leaves O(h⁴) truncation; round-off is ε·J/h.
        let scale = j(theta).abs() + m.piston_mass * g.crank_radius.powi(2) + m.rod_mass * g.crank_radius.powi(2);
        prop_assert!((numeric - analytic).abs() <= 1e-7 * scale, "numeric {numeric} analytic {analytic}");
    }

    /// The crankshaft's acceleration under a torque is the energy balance's: along the free
    /// motion from (θ, ω), ½·J(θ′)·ω(θ′)² = ½·J(θ)·ω² + T·(θ′ − θ), so α = ω·dω/dθ′ =
    /// d(½ω²)/dθ′ at θ′ = θ, taken here by a Richardson difference of that energy's speed
    /// (J from the reduced inertia alone, not its derivative).
    #[test]
    fn crankshaft_acceleration_is_the_energy_balances(
        g in geometry(), m in masses(), theta in -30.0f64..30.0, omega in -1600.0f64..1600.0,
        torque in -500.0f64..500.0
    ) {
        let engine = Engine::from_firing_order(mechanism(g), Strokes::Four, &[1, 3, 4, 2]).unwrap();
        let train = Cranktrain::new(engine, m).unwrap();
        let energy = 0.5 * train.reduced_inertia(theta).inertia * omega * omega;
        let half_square = |t: f64| (energy + torque * (t - theta)) / train.reduced_inertia(t).inertia;
        let h = 1e-3;
        let d1 = (half_square(theta + h) - half_square(theta - h)) / (2.0 * h);
        let d2 = (half_square(theta + h / 2.0) - half_square(theta - h / 2.0)) / h;
        let numeric = (4.0 * d2 - d1) / 3.0;
        let analytic = train.acceleration(theta, omega, torque);
        // Richardson leaves O(h⁴) of the terms T/J and ½J′ω²/J (J′ ≤ 4·(m_p + m_r)·K² + I_rod
        // a cylinder for L/K ≥ 2.5, four of them); the differences' round-off is a few ε·½ω²/h.
        let j = train.reduced_inertia(theta).inertia;
        let parts = 16.0 * (m.piston_mass + m.rod_mass) * g.crank_radius.powi(2) + 4.0 * m.rod_inertia;
        let scale = (torque.abs() + parts * omega * omega) / j;
        let round_off = 64.0 * f64::EPSILON * (0.5 * omega * omega + torque.abs() * h / j) / h;
        prop_assert!(
            (numeric - analytic).abs() <= 1e-7 * scale + round_off,
            "numeric {numeric} analytic {analytic} scale {scale} round-off {round_off}"
        );
    }

    /// At constant speed the inertia torque averages to zero over a revolution (it only moves
    /// kinetic energy back and forth). The trapezoid rule is spectrally exact here.
    #[test]
    fn inertia_torque_averages_to_zero(g in geometry(), m in masses(), omega in -1600.0f64..1600.0) {
        let d = CylinderDynamics::new(mechanism(g), m).unwrap();
        let n = 720;
        let mean: f64 = (0..n).map(|i| d.inertia_torque(2.0 * PI * i as f64 / n as f64, omega, 0.0)).sum::<f64>() / n as f64;
        let peak = (0..n).map(|i| d.inertia_torque(2.0 * PI * i as f64 / n as f64, omega, 0.0).abs()).fold(0.0, f64::max);
        prop_assert!(mean.abs() <= 1e-9 * peak.max(1e-300), "mean {mean} peak {peak}");
    }
}

#[test]
fn engine_total_is_the_sum_and_crank_inertia_separate() {
    let mechanism = Mechanism::new(CrankGeometry {
        crank_radius: 0.027,
        rod_length: 0.13,
        crank_offset: 0.0,
        pin_offset: -0.005,
        bore: 0.072,
        compression_ratio: 10.0,
        rod_cg_from_big_end: 0.04,
    })
    .unwrap();
    let masses = MassProperties {
        piston_mass: 0.3,
        rod_mass: 0.4,
        rod_inertia: 1.5e-3,
        crankshaft_inertia: 1.0,
    };
    let engine = Engine::from_firing_order(mechanism, Strokes::Four, &[1, 3, 4, 2]).unwrap();
    let train = Cranktrain::new(engine, masses).unwrap();
    let omega = rpm_to_rad_s(6000.0);
    let table = train.torque_table(1f64.to_radians(), omega, 0.0).unwrap();
    assert_eq!(table.len(), 720);
    for (p, row) in table.iter().enumerate() {
        let theta = (p as f64).to_radians();
        let sum: f64 = row[..4].iter().sum();
        assert_eq!(row[4], sum);
        assert!((train.inertia_torque(theta, omega, 0.0) - sum).abs() < 1e-9);
    }
    // J_total excludes nothing and double-counts nothing: crank + Σ cylinders.
    let j = train.reduced_inertia(0.3);
    let parts: f64 = (0..4)
        .map(|i| {
            train
                .cylinder()
                .reduced_inertia(train.engine().cylinder_engine_angle(i, 0.3))
                .inertia
        })
        .sum();
    assert!((j.inertia - 1.0 - parts).abs() < 1e-15);
    // A four-cylinder inline's first order cancels: its torque repeats every 180°.
    for p in 0..180 {
        assert!((table[p][4] - table[p + 180][4]).abs() < 1e-9 * 1e3);
    }
}
