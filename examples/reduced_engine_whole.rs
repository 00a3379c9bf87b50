//! The reduced real-time engine from the whole engine's tables (`CycleTraces::from_engine`):
//! the built-in four-cylinder through its cams at 3000 rev/min, behind a 2 L manifold, run to
//! its settled cycle at nine steady throttles (where one cylinder's tables have it settle at 24
//! to 99 kPa); then the reduced engine run from those tables and the full cycle-by-cycle model
//! side by side through a throttle opening from 2.5e-5 to 6e-5 m² (C_D·A) at 0.3 s, from a
//! light load where one cylinder's tables at a fixed MAP miss the manifold's coupling (the
//! reduced engine from those beside them), each from 36 kPa.
//!
//! `cargo run --release --example reduced_engine_whole` prints one CSV row per cycle (MAP and
//! torque of the full model, of the reduced engine from the whole engine's tables and from one
//! cylinder's) and, on stderr, how long the tables and the runs took against real time.

use std::time::Instant;
use vengine::analytic::{
    rpm_to_rad_s, run_engine, run_traced, stoichiometric_air_fuel_ratio, Combustion, CycleTraces,
    EngineSettings, Fuel, GasModel, Intake, MotoredSettings, Reservoir, SteadyThrottle,
    TracedSettings, WallHeat, DEFAULT_TOLERANCE,
};
use vengine::engine_file::EngineFile;

fn main() -> anyhow::Result<()> {
    const WHO: &str = "the reduced_engine_whole example";
    let file = EngineFile::builtin();
    let engine = file.engine(WHO)?;
    let valves = vengine::valvetrain::valvetrain(&file, WHO).map_err(|e| anyhow::anyhow!(e))?;
    let gas = GasModel::nasa_air();
    let speed = rpm_to_rad_s(3000.0);
    let ambient = Reservoir {
        pressure: 1e5,
        temperature: 300.0,
    };
    let exhaust = Reservoir {
        pressure: 1.05e5,
        temperature: 900.0,
    };
    let combustion = Combustion {
        // 20° before firing TDC, over 50°
        start: 700f64.to_radians(),
        duration: 50f64.to_radians(),
        wiebe_a: 5.0,
        wiebe_m: 2.0,
        fuel: Fuel::AirFuelRatio {
            ratio: 14.7,
            lower_heating_value: 43.4e6,
        },
        products: GasModel::burned_gas(1.87, 14.7 / stoichiometric_air_fuel_ratio(1.87))?,
        flame_speed: None,
        knock: None,
    };
    let wall_heat = Some(WallHeat {
        wall_temperature: 450.0,
    });
    // one cylinder's tables, quick to make: where they have the engine settle places the
    // whole engine's points
    let cylinder = MotoredSettings {
        speed,
        manifold: ambient,
        exhaust,
        discharge_coefficient: 0.7,
        // a record every crank degree
        steps_per_cycle: 720,
        tolerance: DEFAULT_TOLERANCE,
        combustion: Some(combustion),
        wall_heat,
    };
    let pressures: Vec<f64> = (0..9).map(|k| 2e4 + k as f64 * 1e4).collect();
    let one = CycleTraces::from_model(&gas, engine.mechanism(), &valves, &cylinder, &pressures, 5)?;
    let manifold = |start: f64| TracedSettings {
        manifold_volume: 2e-3,
        manifold_temperature: 300.0,
        ambient,
        gas: &gas,
        start_pressure: start,
    };
    let cylinders = engine.phases().len();
    let points = (0..9)
        .map(|k| {
            let p = 2.4e4 + k as f64 * 9.4e3;
            Ok(SteadyThrottle {
                throttle_area: one.throttle_area_at(p, &manifold(p), cylinders)?,
                start_pressure: p,
            })
        })
        .collect::<Result<Vec<_>, vengine::analytic::AnalyticError>>()?;
    let full = EngineSettings {
        speed,
        intake: Intake::Manifold {
            volume: 2e-3,
            ambient,
            temperature: Some(300.0),
            // near where the throttle before the opening settles it
            start_pressure: Some(3.6e4),
        },
        exhaust,
        discharge_coefficient: 0.7,
        steps_per_cycle: 720,
        tolerance: DEFAULT_TOLERANCE,
        combustion: Some(combustion),
        wall_heat,
        crankcase: None,
        crankshaft: None,
        ramp: None,
        exhaust_volume: None,
    };
    let made = Instant::now();
    let whole = CycleTraces::from_engine(
        &gas,
        engine.mechanism(),
        engine.phases(),
        &valves,
        &full,
        None,
        &points,
        24,
    )?;
    let made = made.elapsed();
    let throttle = |t: f64| if t < 0.3 { 2.5e-5 } else { 6e-5 };
    let cycles = 16;
    let ran = Instant::now();
    let reduced = run_traced(
        &whole,
        engine.mechanism(),
        engine.phases(),
        &manifold(3.6e4),
        &throttle,
        cycles,
        |_| {},
    )?;
    let ran = ran.elapsed();
    let from_one = run_traced(
        &one,
        engine.mechanism(),
        engine.phases(),
        &manifold(3.6e4),
        &throttle,
        cycles,
        |_| {},
    )?;
    let full_ran = Instant::now();
    let cycle_model = run_engine(
        &gas,
        engine.mechanism(),
        engine.phases(),
        &valves,
        &full,
        &throttle,
        cycles,
        |_| {},
    )?;
    let full_ran = full_ran.elapsed();
    let swept = engine.mechanism().swept_volume();
    println!("cycle,time_s,map_pa,torque_nm,map_pa_reduced,torque_nm_reduced,map_pa_one_cylinder,torque_nm_one_cylinder");
    let cycle_time = 4.0 * std::f64::consts::PI / speed;
    for ((f, r), o) in cycle_model.iter().zip(&reduced).zip(&from_one) {
        let torque = f.cylinders.iter().map(|c| c.imep_net * swept).sum::<f64>()
            / (4.0 * std::f64::consts::PI);
        println!(
            "{},{:.3},{:.0},{:.3},{:.0},{:.3},{:.0},{:.3}",
            f.cycle + 1,
            (f.cycle + 1) as f64 * cycle_time,
            f.manifold_pressure,
            torque,
            r.manifold_pressure,
            r.torque,
            o.manifold_pressure,
            o.torque
        );
    }
    let real = cycles as f64 * cycle_time;
    eprintln!(
        "the whole engine's tables at {} throttles made in {:.2} s; {cycles} cycles of the reduced engine run in {:.2} ms ({:.0} times faster than real time), of the full model in {:.0} ms ({:.1} times)",
        points.len(),
        made.as_secs_f64(),
        ran.as_secs_f64() * 1e3,
        real / ran.as_secs_f64(),
        full_ran.as_secs_f64() * 1e3,
        real / full_ran.as_secs_f64()
    );
    Ok(())
}
