//! The reduced real-time engine (`CycleTraces`, `run_traced`): the built-in four-cylinder's
//! cylinder, through its cams at 3000 rev/min, tabulated at nine manifold pressures from 30 to
//! 102 kPa; then the whole engine run from those tables behind a 2 L manifold through a
//! throttle opening from 6e-5 to 1.2e-4 m² (C_D·A) at 0.3 s, crank degree by crank degree.
//!
//! `cargo run --release --example reduced_engine` prints one CSV row per cycle (MAP, torque,
//! air) and, on stderr, how long the tables and the run took against real time.

use std::time::Instant;
use vengine::analytic::{
    rpm_to_rad_s, run_traced, stoichiometric_air_fuel_ratio, Combustion, CycleTraces, Fuel,
    GasModel, MotoredSettings, Reservoir, TracedSettings, WallHeat, DEFAULT_TOLERANCE,
};
use vengine::engine_file::EngineFile;

fn main() -> anyhow::Result<()> {
    const WHO: &str = "the reduced_engine example";
    let file = EngineFile::builtin();
    let engine = file.engine(WHO)?;
    let valves = vengine::valvetrain::valvetrain(&file, WHO).map_err(|e| anyhow::anyhow!(e))?;
    let gas = GasModel::nasa_air();
    let speed = rpm_to_rad_s(3000.0);
    let ambient = Reservoir {
        pressure: 1e5,
        temperature: 300.0,
    };
    let cylinder = MotoredSettings {
        speed,
        manifold: ambient,
        exhaust: Reservoir {
            pressure: 1.05e5,
            temperature: 900.0,
        },
        discharge_coefficient: 0.7,
        // a record every crank degree
        steps_per_cycle: 720,
        tolerance: DEFAULT_TOLERANCE,
        combustion: Some(Combustion {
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
        }),
        wall_heat: Some(WallHeat {
            wall_temperature: 450.0,
        }),
    };
    let pressures: Vec<f64> = (0..9).map(|k| 3e4 + k as f64 * 9e3).collect();
    let made = Instant::now();
    let traces =
        CycleTraces::from_model(&gas, engine.mechanism(), &valves, &cylinder, &pressures, 5)?;
    let made = made.elapsed();
    let cycles = 15;
    let ran = Instant::now();
    let run = run_traced(
        &traces,
        engine.mechanism(),
        engine.phases(),
        &TracedSettings {
            manifold_volume: 2e-3,
            manifold_temperature: 300.0,
            ambient,
            gas: &gas,
            start_pressure: 7e4,
        },
        &|t| if t < 0.3 { 6e-5 } else { 1.2e-4 },
        cycles,
        |_| {},
    )?;
    let ran = ran.elapsed();
    println!("cycle,time_s,map_pa,torque_nm,air_mass_kg_per_cylinder");
    let cycle_time = 4.0 * std::f64::consts::PI / speed;
    for c in &run {
        println!(
            "{},{:.3},{:.0},{:.3},{:.4e}",
            c.cycle + 1,
            (c.cycle + 1) as f64 * cycle_time,
            c.manifold_pressure,
            c.torque,
            c.inducted_mass
        );
    }
    eprintln!(
        "tables at {} pressures made in {:.0} ms; {cycles} cycles run in {:.2} ms, {:.0} times faster than real time",
        pressures.len(),
        made.as_secs_f64() * 1e3,
        ran.as_secs_f64() * 1e3,
        cycles as f64 * cycle_time / ran.as_secs_f64()
    );
    Ok(())
}
