//! The reduced engine with its speed moving (`SpeedTraces`, `run_traced_engine`): a free
//! crankshaft's speed is its equation of motion's, integrated here on its own; held between
//! the tabulated speeds it is the tables at that speed; ramped and free through a throttle
//! step it follows the full four-cylinder model.

mod common;

use std::f64::consts::PI;
use vengine_analytic::*;

use common::{appendix_a_four as four, traced_settings};

fn speed_traces(rpms: &[f64], pressures: &[f64], steps: usize) -> SpeedTraces {
    SpeedTraces::new(
        rpms.iter()
            .map(|&n| common::built_in_traces(n, pressures, steps))
            .collect(),
    )
    .unwrap()
}

/// The test masses of `common::appendix_a_train` with a crankshaft of `crankshaft_inertia`.
fn masses(crankshaft_inertia: f64) -> MassProperties {
    MassProperties {
        piston_mass: 0.3,
        rod_mass: 0.4,
        rod_inertia: 1.5e-3,
        crankshaft_inertia,
    }
}

/// ω and t at the ends of the steps of Δθ = `h`, from ω_0 at θ = 0, by integrating the
/// equation of motion J(θ)·α + ½·J′(θ)·ω² = T (`Cranktrain::acceleration`, its analytic J′)
/// in the crank angle, dω/dθ = α/ω and dt/dθ = 1/ω, by classical Runge–Kutta, `sub`
/// sub-steps a step, the torque over step k `torques[k]`.
fn integrated(
    train: &Cranktrain,
    omega0: f64,
    torques: &[f64],
    h: f64,
    sub: usize,
) -> Vec<(f64, f64)> {
    let rates = |theta: f64, omega: f64, torque: f64| {
        (
            train.acceleration(theta, omega, torque) / omega,
            1.0 / omega,
        )
    };
    let (mut omega, mut time) = (omega0, 0.0);
    let mut out = Vec::with_capacity(torques.len());
    let dh = h / sub as f64;
    for (k, &torque) in torques.iter().enumerate() {
        for j in 0..sub {
            let theta = k as f64 * h + j as f64 * dh;
            let k1 = rates(theta, omega, torque);
            let k2 = rates(theta + 0.5 * dh, omega + 0.5 * dh * k1.0, torque);
            let k3 = rates(theta + 0.5 * dh, omega + 0.5 * dh * k2.0, torque);
            let k4 = rates(theta + dh, omega + dh * k3.0, torque);
            omega += dh / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            time += dh / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        }
        out.push((omega, time));
    }
    out
}

/// The free crankshaft's speed is its equation of motion's. The built-in cylinder tabulated
/// at 2500 and 3500 rpm, four cylinders behind the 1.8 L manifold and a throttle of 8e-5 m²,
/// the crankshaft (0.2 kg·m² with every piston's and rod's J(θ)) free from 3000 rpm against a
/// dynamometer of 0.1 kg·m² (PI 2 N·m per rad/s and 20 N·m per rad) with Chen–Flynn
/// friction: at every step's end its speed is within 1e-12 of the equation of motion
/// integrated on its own in the crank angle under the step's recorded gas and load torques
/// less the friction at the step's start; the time, whose steps the run takes as
/// 2·Δθ/(ω_k + ω_k+1), each step's within 5e-6 and the run's end within 3e-8 (measured
/// 2.7e-6 and 7.6e-9; the speed 8e-15); each cycle's friction torque its steps' friction
/// work over 4π, to rounding. The speed moved by 8 rad/s.
#[test]
fn a_free_crankshaft_turns_as_its_equation_of_motion() {
    let pressures = [3e4, 5e4, 7e4, 9e4];
    let traces = speed_traces(&[2500.0, 3500.0], &pressures, 144);
    let engine = four();
    let gas = GasModel::nasa_air();
    let friction = [5e4, 4e-3, 1e3, 20.0];
    let dynamometer = sies::Dynamometer {
        inertia: 0.1,
        setpoint: rpm_to_rad_s(3000.0),
        proportional: 2.0,
        integral: 20.0,
        max_torque: 1000.0,
        error_integral: -1.5,
    };
    let crankshaft = CrankshaftDynamics {
        masses: masses(0.2),
        friction: Some(friction),
        load: Load::Dynamometer(dynamometer),
    };
    let omega0 = rpm_to_rad_s(3000.0);
    let mut steps = Vec::new();
    let run = run_traced_engine(
        &traces,
        engine.mechanism(),
        engine.phases(),
        &traced_settings(&gas, 1.8e-3, 6e4),
        &TracedSpeed::Free(omega0, crankshaft),
        &|t| if t < 0.05 { 8e-5 } else { 1.6e-4 },
        6,
        |st| steps.push(*st),
    )
    .unwrap();
    let h = 4.0 * PI / 144.0;
    let stroke_over_pi = engine.mechanism().stroke() / PI;
    let swept = engine.mechanism().swept_volume();
    // each step's torque: the recorded gas and load torques less the friction at the step's
    // start, at the cycle before's mean peak pressure (the ambient's in the first)
    let friction_at = |i: usize, st: &TracedStep| {
        let omega = if i == 0 { omega0 } else { steps[i - 1].speed };
        let peak = if st.cycle == 0 {
            1e5
        } else {
            run[st.cycle - 1].peak_pressure
        };
        chen_flynn_fmep(friction, peak, stroke_over_pi * omega) * 4.0 * swept / (4.0 * PI)
    };
    let torques: Vec<f64> = steps
        .iter()
        .enumerate()
        .map(|(i, st)| st.gas_torque + st.load_torque - friction_at(i, st))
        .collect();
    // each cycle's friction torque: its steps' friction work over the cycle's 4π
    for c in &run {
        let work: f64 = steps
            .iter()
            .enumerate()
            .filter(|(_, st)| st.cycle == c.cycle)
            .map(|(i, st)| friction_at(i, st) * h)
            .sum();
        assert!(
            (c.friction_torque / (work / (4.0 * PI)) - 1.0).abs() < 1e-12,
            "{c:?}"
        );
    }
    // the equation's crankshaft: the dynamometer's rotor on the crankshaft's inertia
    let train = Cranktrain::new(engine.clone(), masses(0.2 + 0.1)).unwrap();
    let reference = integrated(&train, omega0, &torques, h, 64);
    let (mut worst_speed, mut worst_step) = (0.0f64, 0.0f64);
    let (mut before, mut reference_before) = (0.0, 0.0);
    for (st, &(omega, time)) in steps.iter().zip(&reference) {
        worst_speed = worst_speed.max((st.speed / omega - 1.0).abs());
        worst_step = worst_step.max(((st.time - before) / (time - reference_before) - 1.0).abs());
        (before, reference_before) = (st.time, time);
    }
    let end = (steps.last().unwrap().time / reference.last().unwrap().1 - 1.0).abs();
    assert!(worst_speed < 1e-12, "{worst_speed}");
    assert!(worst_step < 5e-6 && end < 3e-8, "{worst_step}, {end}");
    // the speed moved: the step in the throttle ran it up against the soft dynamometer
    let (low, high) = steps.iter().fold((f64::INFINITY, 0.0f64), |(l, u), st| {
        (l.min(st.speed), u.max(st.speed))
    });
    assert!(high - low > 5.0, "{low}–{high} rad/s");
}

/// `cycles` cycles of the full four-cylinder model under `full_settings` through the built-in
/// cams, and of the reduced engine from `traces` with its speed as `speed` has it, both behind
/// the 1.8 L manifold through `throttle` (C_D·A_th, m², at time t), the reduced engine's
/// manifold from the ambient's pressure as the full model's.
fn both(
    traces: &SpeedTraces,
    full_settings: &EngineSettings,
    speed: &TracedSpeed,
    throttle: &dyn Fn(f64) -> f64,
    cycles: usize,
) -> (Vec<EngineCycle>, Vec<TracedCycle>) {
    let full =
        common::run_four_through_cams(full_settings, throttle, None, cycles, |_| {}).unwrap();
    let engine = four();
    let gas = GasModel::nasa_air();
    let traced = run_traced_engine(
        traces,
        engine.mechanism(),
        engine.phases(),
        &traced_settings(&gas, 1.8e-3, 1e5),
        speed,
        throttle,
        cycles,
        |_| {},
    )
    .unwrap();
    (full, traced)
}

/// The full model's cycles beside the reduced engine's, a row a cycle: [cycle, the full
/// model's torque, the reduced engine's, the full model's MAP, the reduced engine's, the full
/// model's mean speed, the reduced engine's], the full model's torque its cylinders' net work
/// over 4π.
fn compare(full: &[EngineCycle], traced: &[TracedCycle]) -> Vec<[f64; 7]> {
    let swept = four().mechanism().swept_volume();
    full.iter()
        .zip(traced)
        .map(|(f, r)| {
            let torque: f64 =
                f.cylinders.iter().map(|c| c.imep_net * swept).sum::<f64>() / (4.0 * PI);
            [
                f.cycle as f64,
                torque,
                r.torque,
                f.manifold_pressure,
                r.manifold_pressure,
                f.mean_speed(),
                r.mean_speed(),
            ]
        })
        .collect()
}

/// Along a speed ramp (3000 to 3600 rpm at 3000 rpm/s from the third cycle, the throttle at
/// 1e-4 m², the 1.8 L manifold) the reduced engine, tabulated at 3000, 3300 and 3600 rpm
/// (30–102 kPa every 9 kPa), follows the full four-cylinder model cycle by cycle on the
/// same speeds and times (the ramp's closed form): measured, its torque within 0.86% of the
/// full model's and its MAP within 0.47% over the ramp and after it (from the second cycle:
/// both start from the ambient, the full model's cylinders full of exhaust-state gas); the
/// torque falls as the speed rises in both.
#[test]
fn the_traced_engine_follows_the_full_model_along_a_ramp() {
    let pressures: Vec<f64> = (0..9).map(|k| 3e4 + k as f64 * 9e3).collect();
    let traces = speed_traces(&[3000.0, 3300.0, 3600.0], &pressures, 720);
    let ramp = SpeedRamp {
        start_angle: 2.0 * 4.0 * PI,
        acceleration: rpm_to_rad_s(3000.0),
        final_speed: rpm_to_rad_s(3600.0),
    };
    let mut full_settings = common::fired_settings(3000.0, 720, DEFAULT_TOLERANCE);
    full_settings.ramp = Some(ramp);
    let speed = TracedSpeed::Ramp(rpm_to_rad_s(3000.0), ramp);
    let (full, traced) = both(&traces, &full_settings, &speed, &|_| 1e-4, 14);
    let rows = compare(&full, &traced);
    for row in &rows[1..] {
        let (dt, dp) = ((row[2] / row[1] - 1.0).abs(), (row[4] / row[3] - 1.0).abs());
        assert!(dt < 0.012 && dp < 0.006, "cycle {}: {dt}, {dp}", row[0]);
        // the same speeds: the ramp's closed form in both
        assert!((row[6] / row[5] - 1.0).abs() < 1e-12, "{row:?}");
    }
    assert!(rows[13][5] > 1.19 * rows[0][5], "{rows:?}");
    assert!(rows[13][2] < 0.93 * rows[1][2], "{rows:?}");
}

/// The crankshaft free (0.1 kg·m² with every piston's and rod's J(θ), Chen–Flynn friction)
/// against a dynamometer holding 3000 rpm (PI 5 N·m per rad/s and 50 N·m per rad, primed to
/// absorb 45 N·m), through a throttle step from 6e-5 to 1.4e-4 m² at 0.2 s: the reduced
/// engine, tabulated at 2500, 3000 and 3500 rpm, follows the full model's speed, torque,
/// MAP and dynamometer torque. Measured: the speed within 0.46% from the fourth cycle (both
/// start from the ambient and the full model's first cycles burn its exhaust-filled
/// cylinders' charge) and within 0.088% from the cycle after the step's; the torque within
/// 4.2% in that cycle, 0.62% settled (four cycles on), the MAP 0.21%, the
/// dynamometer's torque 0.60%.
#[test]
fn the_free_traced_engine_follows_the_full_model_through_a_throttle_step() {
    let pressures: Vec<f64> = (0..9).map(|k| 3e4 + k as f64 * 9e3).collect();
    let traces = speed_traces(&[2500.0, 3000.0, 3500.0], &pressures, 720);
    let dynamometer = sies::Dynamometer {
        inertia: 0.0,
        setpoint: rpm_to_rad_s(3000.0),
        proportional: 5.0,
        integral: 50.0,
        max_torque: 1000.0,
        error_integral: -45.0 / 50.0,
    };
    let crankshaft = CrankshaftDynamics {
        masses: masses(0.1),
        friction: Some([5e4, 4e-3, 1e3, 20.0]),
        load: Load::Dynamometer(dynamometer),
    };
    let mut full_settings = common::fired_settings(3000.0, 720, DEFAULT_TOLERANCE);
    full_settings.crankshaft = Some(crankshaft);
    let throttle = |t: f64| if t < 0.2 { 6e-5 } else { 1.4e-4 };
    let speed = TracedSpeed::Free(rpm_to_rad_s(3000.0), crankshaft);
    let (full, traced) = both(&traces, &full_settings, &speed, &throttle, 16);
    let rows = compare(&full, &traced);
    // the step's cycle: the first whose time spans 0.2 s
    let step = full
        .iter()
        .scan(0.0, |t, c| {
            *t += c.duration;
            Some(*t)
        })
        .position(|t| t > 0.2)
        .unwrap();
    assert_eq!(step, 4);
    for (row, (f, r)) in rows.iter().zip(full.iter().zip(&traced)).skip(3) {
        let cycle = row[0] as usize;
        let speed = (row[6] / row[5] - 1.0).abs();
        let torque = (row[2] / row[1] - 1.0).abs();
        assert!(
            speed < if cycle > step { 1e-3 } else { 6e-3 },
            "cycle {cycle}: speed {speed}"
        );
        assert!(torque < 0.05, "cycle {cycle}: torque {torque}");
        if cycle >= step + 4 {
            let map = (row[4] / row[3] - 1.0).abs();
            let load = (r.load_torque / f.load_torque - 1.0).abs();
            assert!(
                torque < 0.008 && map < 0.003 && load < 0.008,
                "settled, cycle {cycle}: {torque}, {map}, {load}"
            );
        }
    }
    // the step moved the speed: up by more than 2.5 rad/s over the step's cycle three cycles
    // on, in both (2.9 and 3.5)
    assert!(rows[step + 3][5] - rows[step][5] > 2.5, "{rows:?}");
    assert!(rows[step + 3][6] - rows[step][6] > 2.5, "{rows:?}");
}

/// Held at 3000 rpm between tables at 2500 and 3500 rpm, the reduced engine runs within 1.5%
/// of the tables made at 3000 rpm (their torque and MAP over a settled cycle behind the
/// throttle of 1e-4 m²; measured 0.36% and 0.09%); held at a tabulated speed of several it is that
/// speed's tables alone, to rounding, and between the second and third of three speeds the
/// two's alone (a lookup that found the pair from the first speed's side read 2500 and 3000
/// there, 0.5% off).
#[test]
fn between_the_tabulated_speeds_the_tables_are_linear() {
    let pressures: Vec<f64> = (0..5).map(|k| 4e4 + k as f64 * 1.5e4).collect();
    let (low, mid, high) = (
        common::built_in_traces(2500.0, &pressures, 144),
        common::built_in_traces(3000.0, &pressures, 144),
        common::built_in_traces(3500.0, &pressures, 144),
    );
    let engine = four();
    let gas = GasModel::nasa_air();
    // `cycles` cycles held at `rpm`
    let held = |traces: &SpeedTraces, rpm: f64, cycles: usize| {
        run_traced_engine(
            traces,
            engine.mechanism(),
            engine.phases(),
            &traced_settings(&gas, 1.8e-3, 8e4),
            &TracedSpeed::Held(rpm_to_rad_s(rpm)),
            &|_| 1e-4,
            cycles,
            |_| {},
        )
        .unwrap()
    };
    let run = |traces: &SpeedTraces| held(traces, 3000.0, 8);
    let between = run(&SpeedTraces::new(vec![low.clone(), high.clone()]).unwrap())[7];
    let direct = run(&SpeedTraces::new(vec![mid.clone()]).unwrap())[7];
    let (dt, dp) = (
        (between.torque / direct.torque - 1.0).abs(),
        (between.manifold_pressure / direct.manifold_pressure - 1.0).abs(),
    );
    assert!(dt < 0.015 && dp < 0.015, "{dt}, {dp}");
    let among = run(&SpeedTraces::new(vec![low.clone(), mid.clone(), high.clone()]).unwrap());
    let alone = run_traced(
        &mid,
        engine.mechanism(),
        engine.phases(),
        &traced_settings(&gas, 1.8e-3, 8e4),
        &|_| 1e-4,
        8,
        |_| {},
    )
    .unwrap();
    for (a, b) in among.iter().zip(&alone) {
        assert!((a.torque / b.torque - 1.0).abs() < 1e-12, "{a:?} vs {b:?}");
        assert!((a.manifold_pressure / b.manifold_pressure - 1.0).abs() < 1e-12);
        assert!((a.duration / b.duration - 1.0).abs() < 1e-12);
    }
    // between the second and third of three speeds, the tables of those two alone
    let at_3250 = |traces: &SpeedTraces| held(traces, 3250.0, 3);
    let three = at_3250(&SpeedTraces::new(vec![low, mid.clone(), high.clone()]).unwrap());
    let pair = at_3250(&SpeedTraces::new(vec![mid, high]).unwrap());
    for (a, b) in three.iter().zip(&pair) {
        assert!((a.torque / b.torque - 1.0).abs() < 1e-12, "{a:?} vs {b:?}");
        assert!((a.manifold_pressure / b.manifold_pressure - 1.0).abs() < 1e-12);
    }
}

/// Refused in one error, never a panic: tables at no speed, at falling speeds, on other
/// steps, of other indices; a moving or another speed through tables at one; a ramp that leads nowhere; a
/// crankshaft's load not finite; a load the engine cannot turn (it stalls).
#[test]
fn what_the_moving_reduced_engine_cannot_run_is_refused() {
    let pressures = [5e4, 9e4];
    let (a, b) = (
        common::built_in_traces(2500.0, &pressures, 144),
        common::built_in_traces(3500.0, &pressures, 144),
    );
    assert!(SpeedTraces::new(vec![]).is_err());
    assert!(SpeedTraces::new(vec![b.clone(), a.clone()]).is_err());
    assert!(SpeedTraces::new(vec![
        a.clone(),
        common::built_in_traces(3500.0, &pressures, 72)
    ])
    .is_err());
    // one speed's tables read at the pressure of the moment, the other's at the firing mean
    let other_index = CycleTraces {
        index: TracesIndex::FiringMean,
        ..b.clone()
    };
    let e = SpeedTraces::new(vec![a.clone(), other_index]).unwrap_err();
    assert!(e.to_string().contains("and index"), "{e}");
    let engine = four();
    let gas = GasModel::nasa_air();
    let crankshaft = |load: Load| CrankshaftDynamics {
        masses: masses(0.1),
        friction: None,
        load,
    };
    let ramp = |final_rpm: f64| SpeedRamp {
        start_angle: 0.0,
        acceleration: 100.0,
        final_speed: rpm_to_rad_s(final_rpm),
    };
    let w = rpm_to_rad_s(3000.0);
    let one = SpeedTraces::new(vec![a.clone()]).unwrap();
    let two = SpeedTraces::new(vec![a, b]).unwrap();
    for (traces, speed) in [
        (&one, TracedSpeed::Held(w)),
        (&one, TracedSpeed::Ramp(w, ramp(3500.0))),
        (&one, TracedSpeed::Free(w, crankshaft(Load::Torque(0.0)))),
        (&two, TracedSpeed::Held(0.0)),
        (&two, TracedSpeed::Ramp(w, ramp(2800.0))),
        (
            &two,
            TracedSpeed::Free(w, crankshaft(Load::Torque(f64::NAN))),
        ),
        (&two, TracedSpeed::Free(w, crankshaft(Load::Torque(5e3)))),
    ] {
        let run = run_traced_engine(
            traces,
            engine.mechanism(),
            engine.phases(),
            &traced_settings(&gas, 1.8e-3, 8e4),
            &speed,
            &|_| 1e-4,
            4,
            |_| {},
        );
        assert!(
            matches!(run, Err(AnalyticError::OutOfRange { .. })),
            "{speed:?}: {run:?}"
        );
    }
}

proptest::proptest! {
    #![proptest_config(common::config(48, "../proptest-regressions/analytic-traced-speed.txt"))]

    /// Over the whole space of geometries, any masses, 1–6 cylinders at random phases on the
    /// grid, random tables at two speeds about the start's and a random dynamometer and
    /// Chen–Flynn friction: the free crankshaft's speed at every step's end is the equation
    /// of motion's, integrated here on its own (`Cranktrain::acceleration`, its analytic J′,
    /// by RK4 in the crank angle, 256 sub-steps a step) under the run's recorded gas and load
    /// torques less the friction at the step's start, to 1e-9. The start's kinetic energy is
    /// ten times what the ambient's work on the undersides, the tables' work, the load and the
    /// friction (scaled to at most 1 MPa of FMEP) can take in a cycle, so the crankshaft never
    /// stalls.
    #[test]
    fn a_free_crankshaft_turns_as_its_equation_of_motion_over_any_geometry(
        g in common::geometry(),
        steps in 8usize..40,
        cylinders in 1usize..7,
        phase_steps in proptest::collection::vec(0usize..1000, 6),
        seed in proptest::collection::vec(-1.0f64..1.0, 97),
        (piston, rod, rod_inertia, crank) in (0.05f64..5.0, 0.05f64..5.0, 1e-4f64..0.05, 0.01f64..10.0),
        (kp, ki, limit, integral) in (0.0f64..50.0, 0.0f64..500.0, 1.0f64..500.0, -2.0f64..2.0),
        friction in (0.0f64..1e5, 0.0f64..0.01, 0.0f64..2e3, 0.0f64..100.0),
    ) {
        let m = Mechanism::new(g).unwrap();
        let h = 4.0 * PI / steps as f64;
        let mut phases: Vec<f64> = phase_steps[..cylinders]
            .iter()
            .map(|&k| (k % steps) as f64 * h)
            .collect();
        phases[0] = 0.0;
        let masses = MassProperties {
            piston_mass: piston,
            rod_mass: rod,
            rod_inertia,
            crankshaft_inertia: crank,
        };
        let work_scale = 0.01 * m.swept_volume() * 1e5;
        let table = |shift: usize, scale: f64, offset: f64| -> Vec<Vec<f64>> {
            (0..2)
                .map(|j| {
                    (0..steps)
                        .map(|k| offset + scale * seed[(k * 7 + j * 13 + shift) % seed.len()])
                        .collect()
                })
                .collect()
        };
        // the start: kinetic energy ten times what a cycle can take
        let budget = cylinders as f64 * (1e5 * m.swept_volume() + work_scale * steps as f64)
            + (limit + cylinders as f64 * 1e6 * m.swept_volume()) * 4.0 * PI;
        let parts = CylinderDynamics::new(m, masses).unwrap();
        let j0 = crank + phases.iter().map(|z| parts.reduced_inertia(-z).inertia).sum::<f64>();
        let omega0 = (2.0 * 10.0 * budget / j0).sqrt();
        // the friction scaled to at most 1 MPa of FMEP at the tables' top speed and highest
        // peak (3 MPa), within the budget's allowance: the speed terms of a large, fast engine
        // can otherwise take more than any start's energy (their work grows as ω², as the
        // energy does; found failing at a 0.94 m bore, the start at 74 000 rad/s)
        let top = chen_flynn_fmep(
            [friction.0, friction.1, friction.2, friction.3],
            3e6,
            m.stroke() / PI * 1.2 * omega0,
        );
        let share = (1e6 / top).min(1.0);
        let friction = [
            friction.0 * share,
            friction.1 * share,
            friction.2 * share,
            friction.3 * share,
        ];
        let at = |speed: f64, shift: usize| CycleTraces {
            speed,
            pressures: vec![5e4, 1e5],
            work: table(shift, work_scale, 0.0),
            inducted: vec![vec![0.0; steps]; 2],
            cylinder_pressure: table(shift + 5, 1e6, 2e6),
            closing_step: steps / 2,
            opening_step: steps - 1,
            index: TracesIndex::Instantaneous,
        };
        let traces = SpeedTraces::new(vec![at(0.8 * omega0, 0), at(1.2 * omega0, 3)]).unwrap();
        let dynamometer = sies::Dynamometer {
            inertia: 0.0,
            setpoint: omega0,
            proportional: kp,
            integral: ki,
            max_torque: limit,
            error_integral: integral,
        };
        let crankshaft = CrankshaftDynamics {
            masses,
            friction: Some(friction),
            load: Load::Dynamometer(dynamometer),
        };
        let gas = GasModel::nasa_air();
        let mut recorded = Vec::new();
        let run = run_traced_engine(
            &traces,
            &m,
            &phases,
            &traced_settings(&gas, 1e12, 7e4),
            &TracedSpeed::Free(omega0, crankshaft),
            &|_| 0.0,
            2,
            |st| recorded.push(*st),
        )
        .unwrap();
        let stroke_over_pi = m.stroke() / PI;
        let torques: Vec<f64> = recorded
            .iter()
            .enumerate()
            .map(|(i, st)| {
                let omega = if i == 0 { omega0 } else { recorded[i - 1].speed };
                let peak = if st.cycle == 0 { 1e5 } else { run[st.cycle - 1].peak_pressure };
                let fmep = chen_flynn_fmep(friction, peak, stroke_over_pi * omega);
                st.gas_torque + st.load_torque
                    - fmep * cylinders as f64 * m.swept_volume() / (4.0 * PI)
            })
            .collect();
        let engine = Engine::new(m, Strokes::Four, phases.clone()).unwrap();
        let train = Cranktrain::new(engine, masses).unwrap();
        let reference = integrated(&train, omega0, &torques, h, 256);
        for (st, (omega, _)) in recorded.iter().zip(&reference) {
            proptest::prop_assert!(
                (st.speed / omega - 1.0).abs() < 1e-9,
                "{} vs {omega}",
                st.speed
            );
        }
    }
}

/// The engine stepped by its caller, a real-time loop's way: an idle-speed-style controller
/// sets the throttle at every step (PI on the speed) to hold 3000 rpm against a 40 N·m brake
/// that it does not know, from 2800 rpm; the crankshaft free (0.2 kg·m², the pistons' and rods'
/// J(θ)). The loop holds the speed: over the last 20 of 60 cycles its mean within 0.1% of
/// the set-point (measured 0.019%), each cycle's within 0.3% (0.22%: the loop still swings),
/// and the gas torque's mean within 1% of the brake's (0.52%). Stepping with a dynamometer
/// set as the load at every step is `run_traced_engine` against it, to the bit (the
/// integrator carries on); what cannot be set is refused.
#[test]
fn a_caller_s_controller_holds_the_speed_through_the_stepped_engine() {
    let pressures: Vec<f64> = (0..6).map(|k| 3e4 + k as f64 * 1.4e4).collect();
    let traces = speed_traces(&[2500.0, 3000.0, 3500.0], &pressures, 144);
    let engine = four();
    let gas = GasModel::nasa_air();
    let settings = traced_settings(&gas, 1.8e-3, 7e4);
    let crankshaft = CrankshaftDynamics {
        masses: masses(0.2),
        friction: None,
        load: Load::Torque(40.0),
    };
    let free = TracedSpeed::Free(rpm_to_rad_s(2800.0), crankshaft);
    let mut stepped = TracedEngine::new(
        &traces,
        engine.mechanism(),
        engine.phases(),
        &settings,
        &free,
    )
    .unwrap();
    let target = rpm_to_rad_s(3000.0);
    let (kp, ki) = (1.5e-5, 5e-5);
    let mut integral = 0.0;
    let mut cycles = Vec::new();
    while cycles.len() < 60 {
        let error = target - stepped.speed();
        integral += error * 4.0 * PI / 144.0 / stepped.speed();
        let area = (8e-5 + kp * error + ki * integral).clamp(0.0, 5e-4);
        let (_, cycle) = stepped.step(area).unwrap();
        cycles.extend(cycle);
    }
    // over the last 20 cycles: the speed's mean at the set-point, the gas torque's the brake's
    // (the crankshaft's energy back where it was)
    let window = &cycles[cycles.len() - 20..];
    let speed = window.iter().map(|c| c.mean_speed()).sum::<f64>() / 20.0;
    let torque = window.iter().map(|c| c.torque).sum::<f64>() / 20.0;
    let swing = window
        .iter()
        .map(|c| (c.mean_speed() / target - 1.0).abs())
        .fold(0.0, f64::max);
    assert!((speed / target - 1.0).abs() < 1e-3, "{speed}");
    assert!((torque / 40.0 - 1.0).abs() < 0.01, "{torque}");
    assert!(swing < 3e-3, "{swing}");
    // stepping with a load set at every step is the run with it: a dynamometer set again
    // and again keeps its integrator's state (taking the set one's error_integral each step
    // would fail this)
    let dynamometer = Load::Dynamometer(sies::Dynamometer {
        inertia: 0.1,
        setpoint: target,
        proportional: 2.0,
        integral: 20.0,
        max_torque: 1000.0,
        error_integral: -1.5,
    });
    let against = TracedSpeed::Free(
        rpm_to_rad_s(2800.0),
        CrankshaftDynamics {
            load: dynamometer,
            ..crankshaft
        },
    );
    let mut again = TracedEngine::new(
        &traces,
        engine.mechanism(),
        engine.phases(),
        &settings,
        &against,
    )
    .unwrap();
    let mut records = Vec::new();
    for _ in 0..3 * 144 {
        again.set_load(dynamometer).unwrap();
        records.push(again.step(1e-4).unwrap().0);
    }
    let mut ran = Vec::new();
    run_traced_engine(
        &traces,
        engine.mechanism(),
        engine.phases(),
        &settings,
        &against,
        &|_| 1e-4,
        3,
        |st| ran.push(*st),
    )
    .unwrap();
    assert_eq!(records, ran);
    // refused: a load on a held speed, a speed set on a free crankshaft, a throttle area below 0
    let w = rpm_to_rad_s(3000.0);
    let mut held = TracedEngine::new(
        &traces,
        engine.mechanism(),
        engine.phases(),
        &settings,
        &TracedSpeed::Held(w),
    )
    .unwrap();
    assert!(held.set_load(Load::Torque(1.0)).is_err());
    assert!(held.set_speed(-1.0).is_err());
    // a held speed set by the caller: the next step at it, its time Δθ/ω
    let before = held.time();
    held.set_speed(1.1 * w).unwrap();
    let (st, _) = held.step(1e-4).unwrap();
    assert_eq!(st.speed, 1.1 * w);
    assert!((st.time - before - 4.0 * PI / 144.0 / (1.1 * w)).abs() < 1e-15);
    assert!(again.set_speed(w).is_err());
    assert!(again.set_load(Load::Torque(f64::INFINITY)).is_err());
    assert!(again.step(-1e-4).is_err());
}

/// Each cylinder's pressure crank degree by crank degree (`TracedEngine::cylinder_pressure`)
/// against the full four-cylinder model's at the same steps' ends, over a settled cycle at
/// 3000 rpm behind the throttle of 1e-4 m² (tables at 9 pressures, 30–102 kPa): within 0.5%
/// of the peak pressure RMS, every cylinder (measured 0.17% of 50 bar); and each cylinder's
/// peak at the full model's step, within one (1°; measured the same step, each cylinder at
/// its own phase).
#[test]
fn each_cylinder_s_pressure_follows_the_full_model_s() {
    let pressures: Vec<f64> = (0..9).map(|k| 3e4 + k as f64 * 9e3).collect();
    let traces = SpeedTraces::new(vec![common::built_in_traces(3000.0, &pressures, 720)]).unwrap();
    let full_settings = common::fired_settings(3000.0, 720, DEFAULT_TOLERANCE);
    let mut full = vec![Vec::new(); 4];
    common::run_four_through_cams(&full_settings, &|_| 1e-4, None, 12, |st| {
        if st.cycle == 11 {
            for (i, c) in st.cylinders.iter().enumerate() {
                full[i].push(c.pressure);
            }
        }
    })
    .unwrap();
    let engine = four();
    let gas = GasModel::nasa_air();
    let settings = traced_settings(&gas, 1.8e-3, 1e5);
    let mut stepped = TracedEngine::new(
        &traces,
        engine.mechanism(),
        engine.phases(),
        &settings,
        &TracedSpeed::Held(rpm_to_rad_s(3000.0)),
    )
    .unwrap();
    let mut reduced = vec![Vec::new(); 4];
    for k in 0..12 * 720 {
        stepped.step(1e-4).unwrap();
        if k >= 11 * 720 {
            for (i, r) in reduced.iter_mut().enumerate() {
                r.push(stepped.cylinder_pressure(i));
            }
        }
    }
    let argmax = |v: &[f64]| (0..v.len()).max_by(|&a, &b| v[a].total_cmp(&v[b])).unwrap();
    for (i, (f, r)) in full.iter().zip(&reduced).enumerate() {
        let peak = f.iter().cloned().fold(0.0, f64::max);
        let rms = (f.iter().zip(r).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / 720.0).sqrt();
        assert!(rms < 0.005 * peak, "cylinder {i}: {rms} against {peak}");
        assert!(argmax(f).abs_diff(argmax(r)) <= 1, "cylinder {i}");
    }
}
