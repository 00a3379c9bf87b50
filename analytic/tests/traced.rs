//! The reduced real-time engine (`CycleTraces`, `run_traced`) against the full model whose
//! cycles it tabulates: the tables are that model's settled cycle step by step; a vast
//! manifold holds each cylinder's own cycle; through a throttle step the reduced engine
//! follows the full four-cylinder model (its figures measured against it).

mod common;

use std::f64::consts::PI;
use vengine_analytic::sies::Valvetrain;
use vengine_analytic::*;

use common::{appendix_a_four as four, traced_settings};

/// The built-in cylinder's settings (fired, 3000 rpm, walls at 450 K) on `steps` a cycle.
fn settings(steps: usize) -> MotoredSettings {
    let mut s = common::built_in_cylinder_settings(1e5, common::gasoline_burn());
    s.steps_per_cycle = steps;
    s
}

fn traces(pressures: &[f64], steps: usize) -> CycleTraces {
    common::built_in_traces(3000.0, pressures, steps)
}

/// Each trace is the model's last cycle at its pressure, step by step: its steps' work sums
/// to the cycle's net work (IMEP·V_s) and their intake to the cycle's inducted mass, to
/// rounding, and its pressures are the records'; the intake's closing and the exhaust's
/// opening are the grid steps about the valves' own events, found here on a 0.01° scan.
#[test]
fn the_traces_are_the_model_cycle_step_by_step() {
    let t = traces(&[5e4, 9e4], 720);
    let swept = four().mechanism().swept_volume();
    for (j, &p) in t.pressures.iter().enumerate() {
        let mut s = settings(720);
        s.manifold.pressure = p;
        let mut recorded = Vec::new();
        let run = motored_cycles(
            &GasModel::nasa_air(),
            four().mechanism(),
            &common::built_in_valvetrain(),
            &s,
            4,
            |st| {
                if st.cycle == 3 {
                    recorded.push(st.pressure)
                }
            },
        )
        .unwrap();
        let last = run.last().unwrap();
        let work: f64 = t.work[j].iter().sum();
        let inducted: f64 = t.inducted[j].iter().sum();
        assert!(
            (work / (last.imep_net * swept) - 1.0).abs() < 1e-12,
            "{work} vs {}",
            last.imep_net * swept
        );
        assert!(
            (inducted / last.inducted_mass - 1.0).abs() < 1e-12,
            "{inducted} vs {}",
            last.inducted_mass
        );
        assert_eq!(recorded.len(), 720);
        assert_eq!(recorded, t.cylinder_pressure[j]);
        // and read back at the tabulated pressure, and halfway to the next
        for k in [0, 359, 719] {
            assert_eq!(t.pressure_at(t.pressures[j], k), t.cylinder_pressure[j][k]);
            if j + 1 < t.pressures.len() {
                let half = 0.5 * (t.pressures[j] + t.pressures[j + 1]);
                let mean = 0.5 * (t.cylinder_pressure[j][k] + t.cylinder_pressure[j + 1][k]);
                assert!((t.pressure_at(half, k) / mean - 1.0).abs() < 1e-12);
            }
        }
        // no intake while trapped
        for k in (0..720).filter(|&k| t.trapped(k)) {
            assert_eq!(t.inducted[j][k], 0.0, "step {k}");
        }
    }
    let valves = common::built_in_valvetrain();
    let speed = settings(720).speed;
    let scan: Vec<(f64, (f64, f64))> = (0..72_000)
        .map(|k| {
            let a = (k as f64 * 0.01).to_radians();
            (a.to_degrees(), valves.areas(a, speed))
        })
        .collect();
    let closes = scan
        .windows(2)
        .find(|w| w[0].1 .0 > 0.0 && w[1].1 .0 == 0.0)
        .unwrap()[1]
        .0;
    let opens = scan
        .windows(2)
        .find(|w| w[0].1 .1 == 0.0 && w[1].1 .1 > 0.0)
        .unwrap()[1]
        .0;
    assert_eq!(t.closing_step as f64, closes.ceil(), "{closes}");
    assert_eq!(t.opening_step as f64, opens.floor(), "{opens}");
}

/// Behind a manifold of 10⁹ m³ with the throttle shut, the manifold holds its pressure (the
/// engine draws 0.9 g a cycle: 8e-8 Pa) and each cycle's torque is the four cylinders'
/// net work over 4π, 4·IMEP·V_s/(4π), of the one-cylinder model at that pressure:
/// every cylinder at its own phase runs its whole cycle; and the steps' gas torques sum to
/// it.
#[test]
fn a_vast_manifold_holds_each_cylinders_own_cycle() {
    let t = traces(&[5e4, 9e4], 720);
    let engine = four();
    let gas = GasModel::nasa_air();
    let mut steps = Vec::new();
    let run = run_traced(
        &t,
        engine.mechanism(),
        engine.phases(),
        &traced_settings(&gas, 1e9, 9e4),
        &|_| 0.0,
        3,
        |st| steps.push(*st),
    )
    .unwrap();
    let work: f64 = t.work[1].iter().sum();
    let expected = 4.0 * work / (4.0 * PI);
    for c in &run {
        assert!(
            (c.torque / expected - 1.0).abs() < 1e-10,
            "{} vs {expected}",
            c.torque
        );
        assert!((c.manifold_pressure / 9e4 - 1.0).abs() < 1e-10);
        let inducted: f64 = t.inducted[1].iter().sum();
        assert!((c.inducted_mass / inducted - 1.0).abs() < 1e-10);
        let h = 4.0 * PI / 720.0;
        let summed: f64 = steps
            .iter()
            .filter(|s| s.cycle == c.cycle)
            .map(|s| s.gas_torque * h)
            .sum();
        assert!((summed / (4.0 * PI) / c.torque - 1.0).abs() < 1e-12);
    }
}

/// Through a throttle step (C_D·A_th 6e-5 to 1.2e-4 m² at 0.3 s, the 1.8 L manifold of the
/// cycle tests, 3000 rpm, fired at 20° before TDC) the reduced engine, tabulated at 30–102
/// kPa every 9 kPa, follows the full four-cylinder model cycle by cycle. Measured: its torque
/// within 4.0% of the full model's and its MAP within 1.1% over the step (the first cycles
/// after it, whose residual the full model carries from the lighter load before), settled
/// 0.66% and 0.25% (the full model's pulsating manifold against the tables' steady one;
/// tabulated every 2.25 kPa instead, 0.61%, so not the tables' interpolation); crank angle by
/// crank angle over a settled cycle, its gas torque within 1% (RMS) of the torque's spread
/// about its mean; its peak pressure within 1% (0.67%). Over a settled cycle the throttle
/// feeds what the cylinders take in (3e-5).
#[test]
fn the_traced_engine_follows_the_full_model_through_a_throttle_step() {
    let pressures: Vec<f64> = (0..9).map(|k| 3e4 + k as f64 * 9e3).collect();
    let t = traces(&pressures, 720);
    let engine = four();
    let full_settings = common::fired_settings(3000.0, 720, DEFAULT_TOLERANCE);
    let throttle = |time: f64| if time < 0.3 { 6e-5 } else { 1.2e-4 };
    let mut full_torque = Vec::new();
    let full = common::run_four_through_cams(&full_settings, &throttle, None, 14, |st| {
        if st.cycle == 13 {
            full_torque.push(st.gas_torque)
        }
    })
    .unwrap();
    let gas = GasModel::nasa_air();
    let (mut flows, mut traced_torque) = (Vec::new(), Vec::new());
    let traced = run_traced(
        &t,
        engine.mechanism(),
        engine.phases(),
        &traced_settings(&gas, 1.8e-3, 1e5),
        &throttle,
        14,
        |st| {
            if st.cycle == 13 {
                flows.push(st.throttle_flow);
                traced_torque.push(st.gas_torque);
            }
        },
    )
    .unwrap();
    let swept = engine.mechanism().swept_volume();
    let (mut worst_torque, mut worst_map) = (0.0f64, 0.0f64);
    // from the second cycle: both start from the ambient, the full model's cylinders full of
    // exhaust-state gas
    for (f, r) in full.iter().zip(&traced).skip(1) {
        let torque: f64 = f.cylinders.iter().map(|c| c.imep_net * swept).sum::<f64>() / (4.0 * PI);
        let (dt, dp) = (
            (r.torque / torque - 1.0).abs(),
            (r.manifold_pressure / f.manifold_pressure - 1.0).abs(),
        );
        if f.cycle >= 12 {
            assert!(
                dt < 0.008 && dp < 0.004,
                "settled, cycle {}: {dt}, {dp}",
                f.cycle
            );
        }
        (worst_torque, worst_map) = (worst_torque.max(dt), worst_map.max(dp));
    }
    assert!(
        worst_torque < 0.05 && worst_map < 0.015,
        "{worst_torque}, {worst_map}"
    );
    // the settled cycle's peak pressure, the cylinders' mean: the tables' at the steps' ends
    // against the full model's from its sub-steps; measured 0.67% above, as the torque
    let full_peak = full[13]
        .cylinders
        .iter()
        .map(|c| c.peak_pressure)
        .sum::<f64>()
        / 4.0;
    let peak = traced[13].peak_pressure;
    assert!(
        (peak / full_peak - 1.0).abs() < 0.01,
        "{peak} vs {full_peak}"
    );
    // the step's effect: the torque rose by a third, in both
    let (before, after) = (traced[6].torque, traced[13].torque);
    assert!(after / before > 1.3, "{before} → {after}");
    // crank angle by crank angle over the settled cycle: the traced step's mean against the
    // full model's mean of its step's ends
    let n = full_torque.len();
    let mean = full_torque.iter().sum::<f64>() / n as f64;
    let spread = (full_torque.iter().map(|t| (t - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
    let rms = ((0..n)
        .map(|k| {
            let before = if k == 0 {
                full_torque[n - 1]
            } else {
                full_torque[k - 1]
            };
            (traced_torque[k] - 0.5 * (before + full_torque[k])).powi(2)
        })
        .sum::<f64>()
        / n as f64)
        .sqrt();
    // measured 0.97% of the torque's spread (0.87 N·m against 89.9)
    assert!(rms < 0.02 * spread, "{rms} against {spread}");
    let dt = 4.0 * PI / 720.0 / t.speed;
    let fed: f64 = flows.iter().sum::<f64>() * dt;
    let taken = 4.0 * traced[13].inducted_mass;
    // measured 3.0e-5: the flows recorded at the steps' ends against the linearised law each
    // step took, and the manifold still settling by a few pascals a cycle
    assert!((fed / taken - 1.0).abs() < 2e-4, "{fed} vs {taken}");
}

/// Refused in one error, never a panic: a phase off the traces' grid, an empty manifold,
/// broken tables (rows of unequal length, a step off the cycle, a NaN, pressures falling), one
/// pressure or falling ones to tabulate at.
#[test]
fn what_the_reduced_engine_cannot_run_is_refused() {
    let t = traces(&[5e4, 9e4], 144);
    let engine = four();
    let gas = GasModel::nasa_air();
    let off = [0.0, 1f64.to_radians()];
    assert!(matches!(
        run_traced(
            &t,
            engine.mechanism(),
            &off,
            &traced_settings(&gas, 1e-3, 9e4),
            &|_| 0.0,
            1,
            |_| {}
        ),
        Err(AnalyticError::InvalidPhases { .. })
    ));
    assert!(run_traced(
        &t,
        engine.mechanism(),
        engine.phases(),
        &traced_settings(&gas, 0.0, 9e4),
        &|_| 0.0,
        1,
        |_| {}
    )
    .is_err());
    // tables of unequal rows, a step off the cycle, a value not a number
    for broken in [
        CycleTraces {
            work: vec![t.work[0].clone(), t.work[1][..100].to_vec()],
            ..t.clone()
        },
        CycleTraces {
            closing_step: 144,
            ..t.clone()
        },
        CycleTraces {
            inducted: vec![vec![f64::NAN; 144], t.inducted[1].clone()],
            ..t.clone()
        },
        CycleTraces {
            pressures: vec![9e4, 5e4],
            ..t.clone()
        },
    ] {
        assert!(matches!(
            run_traced(
                &broken,
                engine.mechanism(),
                engine.phases(),
                &traced_settings(&gas, 1e-3, 9e4),
                &|_| 0.0,
                1,
                |_| {}
            ),
            Err(AnalyticError::OutOfRange { .. })
        ));
    }
    assert!(CycleTraces::from_model(
        &gas,
        engine.mechanism(),
        &common::built_in_valvetrain(),
        &settings(144),
        &[5e4],
        4
    )
    .is_err());
    assert!(CycleTraces::from_model(
        &gas,
        engine.mechanism(),
        &common::built_in_valvetrain(),
        &settings(144),
        &[5e4, 4e4],
        4
    )
    .is_err());
}

proptest::proptest! {
    #![proptest_config(common::config(64, "../proptest-regressions/analytic-traced.txt"))]

    /// Over random tables (random work and intake at every step and pressure), any number of
    /// cylinders at random phases on the grid, behind a manifold too vast to move sitting at one
    /// of the tabulated pressures: each cycle's torque is the cylinders' summed work of that
    /// pressure's table over 4π, and its intake a cylinder that table's sum, whatever the phases
    /// and the trapped window (the ambient's work on the undersides nets to nothing).
    #[test]
    fn every_cylinder_runs_its_whole_tabulated_cycle(
        steps in 4usize..40,
        cylinders in 1usize..9,
        seed in proptest::collection::vec(-1.0f64..1.0, 200),
        phase_steps in proptest::collection::vec(0usize..1000, 8),
        at in 0usize..3,
        window in (0usize..1000, 0usize..1000),
    ) {
        let pressures = vec![4e4, 7e4, 1e5];
        let table = |shift: usize, scale: f64| -> Vec<Vec<f64>> {
            (0..3)
                .map(|j| {
                    (0..steps)
                        .map(|k| scale * seed[(k * 7 + j * 13 + shift) % seed.len()])
                        .collect()
                })
                .collect()
        };
        let traces = CycleTraces {
            speed: 300.0,
            pressures: pressures.clone(),
            work: table(0, 5.0),
            inducted: table(3, 1e-4),
            cylinder_pressure: vec![vec![1e5; steps]; 3],
            closing_step: window.0 % steps,
            opening_step: window.1 % steps,
            index: TracesIndex::Instantaneous,
        };
        let h = 4.0 * PI / steps as f64;
        let phases: Vec<f64> = phase_steps[..cylinders]
            .iter()
            .map(|&k| (k % steps) as f64 * h)
            .collect();
        let m = Mechanism::new(common::appendix_a_geometry()).unwrap();
        let gas = GasModel::nasa_air();
        let run = run_traced(
            &traces,
            &m,
            &phases,
            &traced_settings(&gas, 1e12, pressures[at]),
            &|_| 0.0,
            2,
            |_| {},
        )
        .unwrap();
        let work: f64 = traces.work[at].iter().sum();
        let inducted: f64 = traces.inducted[at].iter().sum();
        for c in &run {
            let expected = cylinders as f64 * work / (4.0 * PI);
            let scale = 5.0 * steps as f64 * cylinders as f64;
            proptest::prop_assert!((c.torque - expected).abs() < 1e-9 * scale, "{} vs {expected}", c.torque);
            proptest::prop_assert!((c.inducted_mass - inducted).abs() < 1e-12 * steps as f64);
        }
    }
}

/// The manifold's implicit step: behind a throttle wide open (5e-3 m² of effective area into
/// the 1.8 L manifold) the throttle's flow has the orifice law's unbounded slope near no
/// pressure drop, where an explicit step of the manifold's filling rings about the ambient;
/// linearised about each step's start, the settled cycle's pressure stays within 0.1% of the
/// ambient (its spread measured 2.7e-4 of it, the tables' pulsation, their backflow at the
/// overlaps lifting it 0.6 Pa over the ambient; with the slope left out, 5.5%, from 97.0 to
/// 102.5 kPa).
#[test]
fn a_throttle_wide_open_holds_the_manifold_at_the_ambient_without_ringing() {
    let pressures: Vec<f64> = (0..5).map(|k| 6e4 + k as f64 * 1e4).collect();
    let t = common::built_in_traces(3000.0, &pressures, 144);
    let engine = four();
    let gas = GasModel::nasa_air();
    let mut steps = Vec::new();
    let settings = traced_settings(&gas, 1.8e-3, 9e4);
    let run = run_traced(
        &t,
        engine.mechanism(),
        engine.phases(),
        &settings,
        &|_| 5e-3,
        6,
        |st| steps.push(*st),
    )
    .unwrap();
    let ambient = settings.ambient.pressure;
    let last = run.last().unwrap();
    let settled: Vec<f64> = steps
        .iter()
        .filter(|s| s.cycle == last.cycle)
        .map(|s| s.manifold_pressure)
        .collect();
    let (low, high) = settled
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), &p| (l.min(p), h.max(p)));
    assert!(
        high < 1.001 * ambient && low > 0.999 * ambient,
        "{low} {high} about {ambient}"
    );
}
