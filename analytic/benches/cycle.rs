//! The cycle-by-cycle engine: one fired cycle (breathing through its valves, Wiebe burn,
//! Woschni walls) of the Appendix A cylinder at 3000 rpm, 1440 Runge–Kutta steps per cycle
//! (0.5°, the step its tests converge at); one map point; ten cycles of the whole
//! four-cylinder engine behind its throttle, through the test valves and through the built-in
//! engine's cams. `cargo bench -p vengine-analytic --bench cycle`

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use vengine_analytic::*;

// the tests' fixtures: the Appendix A geometry and the sine-shaped valves
#[path = "../tests/common/mod.rs"]
mod common;

fn cycle(c: &mut Criterion) {
    let m = Mechanism::new(common::appendix_a_geometry()).unwrap();
    // sin² valve areas: intake 350°–590°, exhaust 130°–370° (an overlap of 20°)
    let valves = common::SineValves {
        intake: (350f64.to_radians(), 590f64.to_radians()),
        exhaust: (130f64.to_radians(), 370f64.to_radians()),
        area: 4e-4,
        square: false,
    };
    let gas = GasModel::nasa_air();
    let settings = MotoredSettings {
        speed: rpm_to_rad_s(3000.0),
        manifold: Reservoir {
            pressure: 1e5,
            temperature: 300.0,
        },
        exhaust: Reservoir {
            pressure: 1.05e5,
            temperature: 900.0,
        },
        discharge_coefficient: 0.7,
        steps_per_cycle: 1440,
        tolerance: DEFAULT_TOLERANCE,
        combustion: Some(common::gasoline_burn()),
        wall_heat: Some(WallHeat {
            wall_temperature: 450.0,
        }),
    };
    let mut g = c.benchmark_group("fired_cylinder");
    const CYCLES: usize = 10;
    g.throughput(Throughput::Elements(CYCLES as u64));
    g.bench_function("ten_cycles_1440_steps", |b| {
        b.iter(|| {
            let s = motored_cycles(&gas, &m, &valves, &settings, CYCLES, |_| {}).unwrap();
            black_box(s.last().unwrap().imep_net)
        })
    });
    g.finish();
    // one map point: the manifold pressure solved by bisection, MBT searched, solved again
    let mut g = c.benchmark_group("map_point");
    g.sample_size(10);
    let mut coarse = settings;
    coarse.steps_per_cycle = 144;
    let ambient = Reservoir {
        pressure: 1e5,
        temperature: 300.0,
    };
    // through the test valves, and through the built-in engine's cams (its long overlap costs
    // the sub-steps most): a map's point at 3000 rpm and 20° of throttle (C_D·A 8e-5 m²)
    let built_in_cams = common::built_in_valvetrain();
    for (name, valvetrain) in [
        ("mbt_5_cycles_144_steps", &valves as &dyn sies::Valvetrain),
        ("mbt_5_cycles_144_steps_built_in_cams", &built_in_cams),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let p = steady_operating_point(
                    &gas,
                    &m,
                    valvetrain,
                    &coarse,
                    8e-5,
                    ambient,
                    4,
                    5,
                    Some((0.0, 60f64.to_radians())),
                )
                .unwrap();
                black_box(p.manifold_pressure)
            })
        });
    }
    g.finish();
    // the whole four-cylinder engine behind its throttle and manifold, every cylinder fired,
    // records every 5° (144 steps a cycle), sub-steps at the default error control: through
    // the test valves, and through the built-in engine's cams (their long overlap at TDC is
    // where the sub-steps shorten most)
    let mut g = c.benchmark_group("four_cylinder_engine");
    g.sample_size(10);
    let engine = Engine::from_firing_order(m, Strokes::Four, &[1, 3, 4, 2]).unwrap();
    let four = EngineSettings {
        speed: settings.speed,
        intake: Intake::Manifold {
            volume: 1.8e-3,
            ambient,
            temperature: Some(300.0),
            start_pressure: None,
        },
        exhaust: settings.exhaust,
        discharge_coefficient: settings.discharge_coefficient,
        steps_per_cycle: 144,
        tolerance: DEFAULT_TOLERANCE,
        combustion: settings.combustion,
        wall_heat: settings.wall_heat,
        crankcase: None,
        crankshaft: None,
        ramp: None,
        exhaust_volume: None,
    };
    g.throughput(Throughput::Elements(CYCLES as u64));
    let cams = built_in_cams.clone();
    // and through the cams into a 3.2 L exhaust volume behind 12 cm² of tailpipe
    let into_volume = EngineSettings {
        exhaust_volume: Some(ExhaustVolume {
            volume: 3.2e-3,
            tailpipe_area: 12e-4,
            temperature: None,
        }),
        ..four
    };
    // and at looser tolerances, docs/speed.md's rows of what the error control's tolerance buys
    let tolerance_1e4 = EngineSettings {
        tolerance: 1e-4,
        ..four
    };
    let tolerance_1e3 = EngineSettings {
        tolerance: 1e-3,
        ..four
    };
    for (name, valvetrain, settings) in [
        (
            "ten_cycles_144_steps",
            &valves as &dyn sies::Valvetrain,
            &four,
        ),
        (
            "ten_cycles_144_steps_tolerance_1e-4",
            &valves as &dyn sies::Valvetrain,
            &tolerance_1e4,
        ),
        (
            "ten_cycles_144_steps_tolerance_1e-3",
            &valves as &dyn sies::Valvetrain,
            &tolerance_1e3,
        ),
        ("ten_cycles_144_steps_built_in_cams", &cams, &four),
        (
            "ten_cycles_144_steps_built_in_cams_tolerance_1e-4",
            &cams,
            &tolerance_1e4,
        ),
        (
            "ten_cycles_144_steps_built_in_cams_tolerance_1e-3",
            &cams,
            &tolerance_1e3,
        ),
        (
            "ten_cycles_144_steps_built_in_cams_exhaust_volume",
            &cams,
            &into_volume,
        ),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let r = run_engine(
                    &gas,
                    engine.mechanism(),
                    engine.phases(),
                    valvetrain,
                    settings,
                    &|_| 8e-5,
                    CYCLES,
                    |_| {},
                )
                .unwrap();
                black_box(r.last().unwrap().manifold_pressure)
            })
        });
    }
    // the same through the test valves with the crankshaft free against a dynamometer
    // holding the speed (the built-in engine's assumed masses)
    let free = EngineSettings {
        crankshaft: Some(CrankshaftDynamics {
            masses: MassProperties {
                piston_mass: 0.3,
                rod_mass: 0.4,
                rod_inertia: 1.5e-3,
                crankshaft_inertia: 1.0,
            },
            friction: Some([0.4e5, 0.005, 0.09e5, 0.0009e5]),
            load: Load::Dynamometer(sies::Dynamometer {
                inertia: 0.5,
                setpoint: four.speed,
                proportional: 40.0,
                integral: 400.0,
                max_torque: 1000.0,
                error_integral: 0.0,
            }),
        }),
        ..four
    };
    g.bench_function("ten_cycles_144_steps_free_crankshaft", |b| {
        b.iter(|| {
            let r = run_engine(
                &gas,
                engine.mechanism(),
                engine.phases(),
                &valves,
                &free,
                &|_| 8e-5,
                CYCLES,
                |_| {},
            )
            .unwrap();
            black_box(r.last().unwrap().manifold_pressure)
        })
    });
    g.finish();
    // the reduced real-time engine from the built-in cylinder's tabulated cycles (9 pressures,
    // 30–102 kPa, 720 steps a cycle): ten cycles of the four cylinders behind the 1.8 L
    // manifold, and the tables' making (a one-off)
    let mut g = c.benchmark_group("traced_engine");
    let cylinder = {
        let mut s = common::built_in_cylinder_settings(1e5, common::gasoline_burn());
        s.steps_per_cycle = 720;
        s
    };
    let pressures: Vec<f64> = (0..9).map(|k| 3e4 + k as f64 * 9e3).collect();
    let make = || {
        CycleTraces::from_model(
            &gas,
            engine.mechanism(),
            &built_in_cams,
            &cylinder,
            &pressures,
            4,
        )
        .unwrap()
    };
    let traces = make();
    let manifold = TracedSettings {
        manifold_volume: 1.8e-3,
        manifold_temperature: 300.0,
        ambient,
        gas: &gas,
        start_pressure: 7e4,
    };
    g.throughput(Throughput::Elements(CYCLES as u64));
    // and the same tables read at the firing interval's mean manifold pressure, as the whole
    // engine's are: what that lookup costs
    let firing_mean = CycleTraces {
        index: TracesIndex::FiringMean,
        ..traces.clone()
    };
    for (name, tables) in [
        ("ten_cycles_720_steps", &traces),
        ("ten_cycles_720_steps_firing_mean", &firing_mean),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let r = run_traced(
                    tables,
                    engine.mechanism(),
                    engine.phases(),
                    &manifold,
                    &|_| 8e-5,
                    CYCLES,
                    |_| {},
                )
                .unwrap();
                black_box(r.last().unwrap().torque)
            })
        });
    }
    // the same engine with its crankshaft free against a dynamometer (PI 40 N·m per rad/s
    // and 400 N·m per rad, 0.5 kg·m²) from tables at 2500, 3000 and 3500 rpm
    let at = |rpm: f64| {
        let mut s = cylinder;
        s.speed = rpm_to_rad_s(rpm);
        CycleTraces::from_model(&gas, engine.mechanism(), &built_in_cams, &s, &pressures, 4)
            .unwrap()
    };
    let speeds = SpeedTraces::new(vec![at(2500.0), at(3000.0), at(3500.0)]).unwrap();
    let free = TracedSpeed::Free(
        rpm_to_rad_s(3000.0),
        CrankshaftDynamics {
            masses: MassProperties {
                piston_mass: 0.3,
                rod_mass: 0.4,
                rod_inertia: 1.5e-3,
                crankshaft_inertia: 1.0,
            },
            friction: Some([5e4, 4e-3, 1e3, 20.0]),
            load: Load::Dynamometer(sies::Dynamometer {
                inertia: 0.5,
                setpoint: rpm_to_rad_s(3000.0),
                proportional: 40.0,
                integral: 400.0,
                max_torque: 1000.0,
                error_integral: -0.1,
            }),
        },
    );
    g.bench_function("ten_cycles_720_steps_free_crankshaft", |b| {
        b.iter(|| {
            let r = run_traced_engine(
                &speeds,
                engine.mechanism(),
                engine.phases(),
                &manifold,
                &free,
                &|_| 8e-5,
                CYCLES,
                |_| {},
            )
            .unwrap();
            black_box(r.last().unwrap().end_speed)
        })
    });
    g.sample_size(10);
    g.throughput(Throughput::Elements(1));
    g.bench_function("tables_9_pressures_720_steps", |b| {
        b.iter(|| black_box(make().work[0][0]))
    });
    g.finish();
}

criterion_group!(benches, cycle);
criterion_main!(benches);
