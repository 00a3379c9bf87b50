//! The SIES simulator: the energy balance of the virtual engine (the test that the dynamics
//! are right), integrator orders, the two crankshaft structures agreeing, the inputs.

mod common;

use common::appendix_a_train;
use std::f64::consts::PI;
use vengine_analytic::sies::*;
use vengine_analytic::*;

fn appendix_a() -> Cranktrain {
    appendix_a_train(&[1, 3, 4, 2])
}

fn simulation(crankshaft: Crankshaft, step: f64, integrator: Integrator) -> Simulation {
    Simulation {
        cranktrain: appendix_a(),
        crankcase_volume_tdc: Some(0.004),
        crankshaft,
        step,
        integrator,
        throttle: None,
        connection: None,
        valvetrain: None,
        gas: None,
    }
}

/// (work done by the torque, change of kinetic energy) over a run.
fn energy_balance(torque: f64, step: f64, integrator: Integrator, duration: f64) -> (f64, f64) {
    let mut sim = simulation(
        Crankshaft::VirtualEngine {
            torque,
            initial_speed: 500.0 * PI / 30.0,
        },
        step,
        integrator,
    );
    let (mut first, mut last) = (None, None);
    sim.run(duration, 1, |r| {
        if first.is_none() {
            first = Some((r.engine_angle, r.kinetic_energy));
        }
        last = Some((r.engine_angle, r.kinetic_energy));
    })
    .unwrap();
    let (first, last) = (first.unwrap(), last.unwrap());
    (torque * (last.0 - first.0), last.1 - first.1)
}

/// The thesis' second run (Fig. 9.24): a constant 100 N·m accelerates the engine from 500 rpm.
/// The work done equals the change of kinetic energy of the crankshaft, pistons and rods
/// (½·J(θ)·ω²) — to the integrator's order: RK4's error falls 16-fold when the step halves.
#[test]
fn virtual_engine_work_equals_kinetic_energy() {
    let (w1, e1) = energy_balance(100.0, 1e-4, Integrator::RungeKutta4, 1.0);
    let (w2, e2) = energy_balance(100.0, 5e-5, Integrator::RungeKutta4, 1.0);
    let (err1, err2) = ((w1 - e1).abs(), (w2 - e2).abs());
    assert!(err1 < 1e-7 * w1, "RK4 at 1e-4 s: work {w1} J, ΔE {e1} J");
    assert!(err1 / err2 > 10.0, "fourth order: {err1:e} then {err2:e}");
    // semi-implicit Euler: first order
    let (w3, e3) = energy_balance(100.0, 1e-4, Integrator::SemiImplicitEuler, 1.0);
    let (w4, e4) = energy_balance(100.0, 5e-5, Integrator::SemiImplicitEuler, 1.0);
    let ratio = (w3 - e3).abs() / (w4 - e4).abs();
    assert!((ratio - 2.0).abs() < 0.3, "first order: ratio {ratio}");
    assert!((w3 - e3).abs() < 2e-3 * w3);
}

/// Without torque the energy stays but the speed does not: it breathes with J(θ), twice per
/// revolution for an inline four.
#[test]
fn coasting_speed_fluctuates_at_constant_energy() {
    let mut sim = simulation(
        Crankshaft::VirtualEngine {
            torque: 0.0,
            initial_speed: 3000.0 * PI / 30.0,
        },
        1e-5,
        Integrator::RungeKutta4,
    );
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut e_lo, mut e_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    sim.run(0.04, 1, |r| {
        lo = lo.min(r.speed);
        hi = hi.max(r.speed);
        e_lo = e_lo.min(r.kinetic_energy);
        e_hi = e_hi.max(r.kinetic_energy);
    })
    .unwrap();
    assert!(hi - lo > 0.05, "the speed fluctuates: {lo}..{hi}");
    assert!((e_hi - e_lo) < 1e-9 * e_hi, "energy {e_lo}..{e_hi}");
}

/// The two crankshaft structures agree when they see the same speed: the virtual engine's ω(t)
/// fed as a table to the sub-model gives the same θ(t), to the table's trapezoid error.
#[test]
fn the_two_structures_agree_on_the_same_speed() {
    let mut virtual_engine = simulation(
        Crankshaft::VirtualEngine {
            torque: 100.0,
            initial_speed: 500.0 * PI / 30.0,
        },
        1e-4,
        Integrator::RungeKutta4,
    );
    let mut table = Vec::new();
    let mut thetas = Vec::new();
    virtual_engine
        .run(0.5, 1, |r| {
            table.push((r.time, r.speed));
            thetas.push(r.engine_angle);
        })
        .unwrap();
    let mut sub = simulation(
        Crankshaft::SubModel(SpeedProfile::Table(SpeedTable::new(&table).unwrap())),
        1e-4,
        Integrator::SemiImplicitEuler,
    );
    let mut i = 0;
    let mut worst: f64 = 0.0;
    sub.run(0.5, 1, |r| {
        worst = worst.max((r.engine_angle - thetas[i]).abs());
        i += 1;
    })
    .unwrap();
    assert_eq!(i, thetas.len());
    // trapezoid on ω(t): error ≈ h²/12·|α′|·t; α′ = dα/dt is of order J′/J·ω·α here
    assert!(worst < 1e-5, "θ differs by {worst} rad");
}

#[test]
fn prescribed_speeds_integrate_exactly() {
    let w = 2000.0 * PI / 30.0;
    let mut sim = simulation(
        Crankshaft::SubModel(SpeedProfile::Constant(w)),
        1e-4,
        Integrator::SemiImplicitEuler,
    );
    sim.run(0.1, 1, |r| {
        assert!((r.engine_angle - w * r.time).abs() < 1e-9);
        assert!(r.cycle_angle >= 0.0 && r.cycle_angle < 4.0 * PI);
        assert_eq!(r.acceleration, 0.0);
    })
    .unwrap();
    let mut sim = simulation(
        Crankshaft::SubModel(SpeedProfile::Ramp {
            initial: w,
            acceleration: 300.0,
        }),
        1e-4,
        Integrator::SemiImplicitEuler,
    );
    sim.run(0.1, 10, |r| {
        assert!((r.engine_angle - (w * r.time + 150.0 * r.time * r.time)).abs() < 1e-9);
        assert_eq!(r.acceleration, 300.0);
    })
    .unwrap();
    let profile =
        SpeedProfile::Table(SpeedTable::new(&[(0.0, 100.0), (1.0, 200.0), (2.0, 200.0)]).unwrap());
    // at a knot α is the slope of the segment starting there (the one the run follows next)
    assert_eq!(profile.at(1.0), (150.0, 200.0, 0.0));
    assert_eq!(profile.at(3.0).0, 150.0 + 400.0);
    assert_eq!(profile.at(0.5), (0.5 * (100.0 + 150.0) * 0.5, 150.0, 100.0));
    assert!(SpeedTable::new(&[]).is_err());
    assert!(SpeedTable::new(&[(1.0, 1.0), (0.5, 2.0)]).is_err());
    assert!(SpeedTable::new(&[(0.0, f64::NAN)]).is_err());
    assert!(SpeedProfile::Constant(f64::INFINITY).validated().is_err());
}

/// The recorded kinematics equal a direct evaluation, and the crankcase plus cylinders keep
/// their volume: on the inline four (1 and 4, 2 and 3 share a throw and are evaluated once),
/// a three-cylinder firing every 240° (three throws, at 0°, 240° and 120° of the crank) and a
/// six firing every 120°.
#[test]
fn recorded_states_are_the_engine_kinematics() {
    for order in [&[1, 3, 4, 2][..], &[1, 2, 3], &[1, 5, 3, 6, 2, 4]] {
        recorded_states_are_the_kinematics_of(order);
    }
}

fn recorded_states_are_the_kinematics_of(firing_order: &[i64]) {
    let train = appendix_a_train(firing_order);
    let mut sim = Simulation {
        cranktrain: train.clone(),
        ..simulation(
            Crankshaft::VirtualEngine {
                torque: 50.0,
                initial_speed: 200.0,
            },
            1e-4,
            Integrator::SemiImplicitEuler,
        )
    };
    let engine = train.engine().clone();
    let n = engine.cylinder_count();
    sim.run(0.05, 7, |r| {
        // the reciprocating inertia torque of all cylinders: −(J_recip·α + ½·J′·ω²), J_recip
        // without the crankshaft's 1.0
        let j = train.reduced_inertia(r.engine_angle);
        let expected =
            -((j.inertia - 1.0) * r.acceleration + 0.5 * j.derivative * r.speed * r.speed);
        assert!(
            (r.inertia_torque - expected).abs() < 1e-9 * expected.abs().max(1.0),
            "{firing_order:?}: {} vs {expected}",
            r.inertia_torque
        );
        for (i, s) in r.cylinders.iter().enumerate() {
            let direct = engine.evaluate_cylinder(i, r.engine_angle, r.speed, r.acceleration);
            assert!(
                (s.piston_acceleration - direct.piston_acceleration).abs()
                    < 1e-9 * direct.piston_acceleration.abs().max(1.0),
                "{firing_order:?}: cylinder {}",
                i + 1
            );
            assert!(
                (s.volume - direct.volume).abs() < 1e-15,
                "{firing_order:?}: cylinder {}",
                i + 1
            );
            assert!(
                (r.compression_ratio_equivalence[i] - (1.0 - s.volume_rate * 1e-4 / s.volume))
                    .abs()
                    < 1e-15
            );
        }
        let total: f64 =
            r.crankcase_volume.unwrap() + r.cylinders.iter().map(|s| s.volume).sum::<f64>();
        let at_zero = 0.004
            + engine.mechanism().piston_area() * engine.total_piston_position(0.0)
            + n as f64 * engine.mechanism().tdc_volume();
        assert!((total - at_zero).abs() < 1e-15, "{firing_order:?}");
    })
    .unwrap();
}

#[test]
fn a_dynamometer_holds_its_set_point() {
    let mut sim = simulation(
        Crankshaft::VirtualEngine {
            torque: 100.0,
            initial_speed: 1500.0 * PI / 30.0,
        },
        1e-4,
        Integrator::SemiImplicitEuler,
    );
    let setpoint = 3000.0 * PI / 30.0;
    sim.connection = Some(Box::new(Dynamometer {
        inertia: 0.5,
        setpoint,
        proportional: 20.0,
        integral: 200.0,
        max_torque: 400.0,
        error_integral: 0.0,
    }));
    let mut late = Vec::new();
    let mut torque = Vec::new();
    sim.run(5.0, 1, |r| {
        if r.time > 4.0 {
            late.push(r.speed);
            torque.push(r.connection_torque);
        }
    })
    .unwrap();
    let mean = late.iter().sum::<f64>() / late.len() as f64;
    assert!(
        (mean - setpoint).abs() < 0.01 * setpoint,
        "mean {mean} set {setpoint}"
    );
    let mean_torque = torque.iter().sum::<f64>() / torque.len() as f64;
    assert!(
        (mean_torque + 100.0).abs() < 2.0,
        "the dyno absorbs the engine's 100 N·m: {mean_torque}"
    );
}

#[test]
fn throttle_inputs_and_bad_settings() {
    let t = Throttle::new(ThrottleGeometry {
        bore: 0.05,
        shaft_diameter: 0.006,
        closed_angle: 4f64.to_radians(),
    })
    .unwrap();
    let mut sim = simulation(
        Crankshaft::SubModel(SpeedProfile::Constant(100.0)),
        1e-3,
        Integrator::SemiImplicitEuler,
    );
    sim.throttle = Some((
        t,
        ThrottleInput::Ramp {
            from: 0.0,
            to: 1.0,
            start: 0.1,
            duration: 0.2,
        },
    ));
    let mut seen = Vec::new();
    sim.run(0.4, 50, |r| seen.push((r.time, r.throttle.unwrap().0)))
        .unwrap();
    assert_eq!(seen[0].1, 0.0);
    assert!((seen[4].1 - 0.5).abs() < 1e-12, "{:?}", seen[4]);
    assert_eq!(seen.last().unwrap().1, 1.0);
    let mut step = ThrottleInput::Step {
        before: 0.1,
        after: 0.7,
        at: 0.2,
    };
    let mut table = ThrottleInput::Table(vec![(0.0, 0.0), (1.0, 1.0)]);
    let mut sim = simulation(
        Crankshaft::SubModel(SpeedProfile::Constant(100.0)),
        1e-3,
        Integrator::SemiImplicitEuler,
    );
    sim.throttle = Some((
        t,
        std::mem::replace(&mut step, ThrottleInput::Constant(0.0)),
    ));
    let mut last = 0.0;
    sim.run(0.3, 1, |r| last = r.throttle.unwrap().0).unwrap();
    assert_eq!(last, 0.7);
    sim.throttle = Some((
        t,
        std::mem::replace(&mut table, ThrottleInput::Constant(0.0)),
    ));
    sim.run(0.25, 1, |r| last = r.throttle.unwrap().0).unwrap();
    assert!((last - 0.25).abs() < 1e-12);
    let mut bad = simulation(
        Crankshaft::SubModel(SpeedProfile::Constant(100.0)),
        0.0,
        Integrator::SemiImplicitEuler,
    );
    assert!(bad.run(1.0, 1, |_| {}).is_err());
    let mut bad = simulation(
        Crankshaft::SubModel(SpeedProfile::Constant(100.0)),
        1e-4,
        Integrator::SemiImplicitEuler,
    );
    assert!(bad.run(f64::NAN, 1, |_| {}).is_err());
}

/// The simulator tracks the plate angle's cosine by rotation (and holds the area while the
/// input holds): every recorded area equals the throttle's own Eq. 6.9 at the recorded angle,
/// through ramps (small changes), a table with a steep segment (large ones), a step and holds,
/// past the wide-open stop, and over many re-anchorings.
#[test]
fn recorded_throttle_areas_are_eq_6_9_at_the_recorded_angle() {
    let t = Throttle::new(ThrottleGeometry {
        bore: 0.05,
        shaft_diameter: 0.006,
        closed_angle: 4f64.to_radians(),
    })
    .unwrap();
    let inputs = [
        ThrottleInput::Ramp {
            from: 0.0,
            to: 2.0,
            start: 0.05,
            duration: 0.3,
        },
        ThrottleInput::Table(vec![(0.0, 0.1), (0.1, 0.1), (0.1001, 1.2), (0.3, 0.4)]),
        ThrottleInput::Step {
            before: 0.2,
            after: 0.9,
            at: 0.15,
        },
    ];
    for input in inputs {
        let mut sim = simulation(
            Crankshaft::SubModel(SpeedProfile::Constant(300.0)),
            1e-4,
            Integrator::SemiImplicitEuler,
        );
        sim.throttle = Some((t, input));
        let mut worst: f64 = 0.0;
        let mut count = 0;
        sim.run(0.4, 1, |r| {
            let (angle, area) = r.throttle.unwrap();
            worst = worst.max((area - t.area(angle)).abs() / t.max_area());
            count += 1;
        })
        .unwrap();
        assert_eq!(count, 4001);
        assert!(worst < 1e-14, "{worst:e}");
    }
}

/// The recorded cycle angle (advanced with the crank and re-anchored every 64 steps) is the
/// engine angle reduced to one cycle, to rounding, when accelerating from rest and when the
/// prescribed speed runs backwards.
#[test]
fn recorded_cycle_angles_are_the_engine_angle_reduced() {
    for crankshaft in [
        Crankshaft::VirtualEngine {
            torque: 400.0,
            initial_speed: 0.0,
        },
        Crankshaft::SubModel(SpeedProfile::Constant(-500.0)),
    ] {
        let mut sim = simulation(crankshaft, 1e-4, Integrator::SemiImplicitEuler);
        let mut worst: f64 = 0.0;
        sim.run(0.5, 1, |r| {
            let direct = cycle_angle(r.engine_angle, Strokes::Four);
            let d = (r.cycle_angle - direct).abs();
            worst = worst.max(d.min(4.0 * PI - d));
            assert!(
                (0.0..4.0 * PI).contains(&r.cycle_angle),
                "{}",
                r.cycle_angle
            );
        })
        .unwrap();
        assert!(worst < 1e-12, "{worst:e}");
    }
}

/// The gas torque drives the virtual engine: with a pressure trace in every cylinder (a burn's
/// pressure rise after each firing TDC) and a constant load, the crankshaft's kinetic energy
/// grows by the work the gas does on the pistons minus the load's — the gas work computed here
/// from the cylinders' volumes alone, Σ_i ∫ (p(φ_i) − p_cc)·dV_i, not from the torque.
#[test]
fn the_gas_torque_does_the_gas_work_on_the_crankshaft() {
    let n = 720;
    // 1 bar, and a pulse peaking at 40 bar 15° after firing TDC (cycle angle 0)
    let pressures: Vec<f64> = (0..n)
        .map(|k| {
            let phi = k as f64 * 4.0 * PI / n as f64;
            let from_tdc = (phi + PI).rem_euclid(4.0 * PI) - PI;
            1e5 + 39e5 * (-((from_tdc - 15f64.to_radians()) / 0.4).powi(2)).exp()
        })
        .collect();
    let gas = GasTorque::new(pressures, 1e5).unwrap();
    let load = -20.0;
    let mut sim = simulation(
        Crankshaft::VirtualEngine {
            torque: load,
            initial_speed: 2000.0 * PI / 30.0,
        },
        2e-5,
        Integrator::RungeKutta4,
    );
    sim.gas = Some(gas.clone());
    let engine = appendix_a().engine().clone();
    let mut records: Vec<(f64, f64, Vec<f64>, f64)> = Vec::new();
    sim.run(0.12, 1, |r| {
        records.push((
            r.engine_angle,
            r.kinetic_energy,
            r.cylinders.iter().map(|c| c.volume).collect(),
            r.gas_torque,
        ));
    })
    .unwrap();
    let mut gas_work = 0.0;
    for w in records.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let mid = 0.5 * (a.0 + b.0);
        for i in 0..engine.cylinder_count() {
            let p = gas.pressure(engine.cylinder_cycle_angle(i, mid), 4.0 * PI);
            gas_work += (p - 1e5) * (b.2[i] - a.2[i]);
        }
    }
    let (first, last) = (&records[0], records.last().unwrap());
    let load_work = load * (last.0 - first.0);
    let gained = last.1 - first.1;
    assert!(gas_work > 100.0, "{gas_work}");
    assert!(
        (gained - (gas_work + load_work)).abs() < 1e-5 * gas_work,
        "ΔKE {gained} J, gas {gas_work} J, load {load_work} J"
    );
    // (measured 1.3e-6, the midpoint quadrature of the volumes)
    // the torque pulses with the firings (four a cycle) and drives the engine on average
    let mean: f64 = records.iter().map(|r| r.3).sum::<f64>() / records.len() as f64;
    assert!(mean > 0.0 && records.iter().any(|r| r.3 < 0.0), "{mean}");
}

/// A virtual engine driven past what it can follow stops with an error, its steps before it
/// standing: 10⁶ N·m on the Appendix A cranktrain passes 30 000 rev/min within a few
/// milliseconds (regression: `vengine simulate` wrote a million rev/min, then NaN, and exited
/// 0); a step that turns the crank more than 90° is refused at the step that does it; a run
/// that stays within both is untouched, to its last step.
#[test]
fn a_runaway_virtual_engine_stops_with_an_error() {
    let run = |torque: f64, initial_rpm: f64, step: f64| {
        let mut sim = simulation(
            Crankshaft::VirtualEngine {
                torque,
                initial_speed: initial_rpm * PI / 30.0,
            },
            step,
            Integrator::RungeKutta4,
        );
        let mut speeds = Vec::new();
        let result = sim.run(1.0, 1, |r| speeds.push(r.speed));
        (result, speeds)
    };
    for (torque, initial, step, parameter, needle) in [
        (1e6, 500.0, 1e-5, "speed", "beyond the ±30 000 rev/min"),
        (
            0.0,
            40_000.0,
            1e-5,
            "speed",
            "reached 40000 rev/min at t = 0 s",
        ),
        // 3000 rev/min is 18° a millisecond: 6 ms a step turn the crank 108°
        (0.0, 3000.0, 6e-3, "step", "in a step at t = 0.006 s"),
    ] {
        let (result, speeds) = run(torque, initial, step);
        let e = result.unwrap_err();
        match &e {
            AnalyticError::OutOfRange { parameter: p, .. } => assert_eq!(*p, parameter, "{e}"),
            other => panic!("{other}"),
        }
        assert!(e.to_string().contains(needle), "{e}");
        // what was recorded is finite and within the limit
        assert!(
            speeds
                .iter()
                .all(|w| w.is_finite() && w.abs() <= MAX_SIMULATED_SPEED),
            "{speeds:?}"
        );
    }
    // 4.9 ms a step at 3000 rev/min is 88.2° (coasting, the speed is at most its start's,
    // at TDC, where the reduced inertia is least): run to the end, 204 steps
    let (result, speeds) = run(0.0, 3000.0, 4.9e-3);
    result.unwrap();
    assert_eq!(speeds.len(), 205);
}
