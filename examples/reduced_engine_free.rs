//! The reduced real-time engine with its crankshaft free (`SpeedTraces`, `run_traced_engine`,
//! `TracedSpeed::Free`): the built-in four-cylinder's cylinder, through its cams, tabulated at
//! nine manifold pressures from 30 to 102 kPa and at every 250 rev/min from 2500 to 4000;
//! then the whole engine run from those tables behind a 2 L manifold, its crankshaft (the
//! engine file's masses: every piston's and rod's J(θ) on the crankshaft's 1 kg·m²) turning
//! against a constant 40 N·m brake with Chen–Flynn friction (ASSUMED coefficients), through a
//! throttle opening from 6e-5 to 1.2e-4 m² (C_D·A) at 0.3 s. After the opening its brake
//! torque exceeds the load's and the engine speeds up (from 3000 to about 3370 rev/min over
//! the 2.3 s). This is the virtual-engine structure of the thesis' SIES framework (Ch. 9) at a
//! table lookup per cylinder and crank degree.
//!
//! `cargo run --release --example reduced_engine_free` prints one CSV row per cycle (time,
//! speed, MAP, gas and friction torque) and, on stderr, how long the tables and the run took
//! against real time.

use std::time::Instant;
use vengine::analytic::{
    rpm_to_rad_s, run_traced_engine, stoichiometric_air_fuel_ratio, Combustion, CrankshaftDynamics,
    CycleTraces, Fuel, GasModel, Load, MotoredSettings, Reservoir, SpeedTraces, TracedSettings,
    TracedSpeed, WallHeat, DEFAULT_TOLERANCE,
};
use vengine::engine_file::EngineFile;

fn main() -> anyhow::Result<()> {
    const WHO: &str = "the reduced_engine_free example";
    let file = EngineFile::builtin();
    let engine = file.engine(WHO)?;
    let train = file.cranktrain(WHO)?;
    let valves = vengine::valvetrain::valvetrain(&file, WHO).map_err(|e| anyhow::anyhow!(e))?;
    let gas = GasModel::nasa_air();
    let ambient = Reservoir {
        pressure: 1e5,
        temperature: 300.0,
    };
    let cylinder = |rpm: f64| -> anyhow::Result<MotoredSettings> {
        Ok(MotoredSettings {
            speed: rpm_to_rad_s(rpm),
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
        })
    };
    let pressures: Vec<f64> = (0..9).map(|k| 3e4 + k as f64 * 9e3).collect();
    let speeds: Vec<f64> = (0..7).map(|k| 2500.0 + 250.0 * k as f64).collect();
    let made = Instant::now();
    let traces = SpeedTraces::new(
        speeds
            .iter()
            .map(|&rpm| {
                Ok(CycleTraces::from_model(
                    &gas,
                    engine.mechanism(),
                    &valves,
                    &cylinder(rpm)?,
                    &pressures,
                    5,
                )?)
            })
            .collect::<anyhow::Result<Vec<_>>>()?,
    )?;
    let made = made.elapsed();
    let free = TracedSpeed::Free(
        rpm_to_rad_s(3000.0),
        CrankshaftDynamics {
            masses: *train.cylinder().masses(),
            // ASSUMED: FMEP = 0.5 bar + 0.004·p_max + 1000 Pa·s/m·S̄_p + 20 Pa·s²/m²·S̄_p²
            friction: Some([5e4, 4e-3, 1e3, 20.0]),
            load: Load::Torque(40.0),
        },
    );
    let cycles = 60;
    let ran = Instant::now();
    let run = run_traced_engine(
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
        &free,
        &|t| if t < 0.3 { 6e-5 } else { 1.2e-4 },
        cycles,
        |_| {},
    )?;
    let ran = ran.elapsed();
    println!("cycle,time_s,speed_rpm,map_pa,gas_torque_nm,friction_torque_nm");
    let mut time = 0.0;
    for c in &run {
        time += c.duration;
        println!(
            "{},{:.3},{:.1},{:.0},{:.3},{:.3}",
            c.cycle + 1,
            time,
            c.mean_speed() * 30.0 / std::f64::consts::PI,
            c.manifold_pressure,
            c.torque,
            c.friction_torque
        );
    }
    eprintln!(
        "tables at {} pressures and {} speeds made in {:.0} ms; {cycles} cycles ({time:.2} s) run in {:.2} ms, {:.0} times faster than real time",
        pressures.len(),
        speeds.len(),
        made.as_secs_f64() * 1e3,
        ran.as_secs_f64() * 1e3,
        time / ran.as_secs_f64()
    );
    Ok(())
}
