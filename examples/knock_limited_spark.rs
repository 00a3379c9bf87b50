//! The knock-limited spark (`knock_limited_spark`): one cylinder of the built-in engine through
//! its cams wide open (1 bar of manifold pressure, walls at 450 K) from 1000 to 6000 rev/min,
//! on fuels of octane 95 and 98 by Douaud and Eyzat's autoignition delay. At low speed the end
//! gas has the time to autoignite and the spark must come back from MBT, less so as the speed
//! rises and with the better fuel; the torque given up is the knock's cost.
//!
//! `cargo run --example knock_limited_spark` prints one CSV row per speed and fuel: MBT and
//! its knock integral, the knock-limited spark and its net IMEP against MBT's.

use vengine::analytic::{
    knock_limited_spark, rpm_to_rad_s, stoichiometric_air_fuel_ratio, Combustion, Fuel, GasModel,
    KnockModel, Mechanism, MotoredSettings, Reservoir, WallHeat, DEFAULT_TOLERANCE,
};
use vengine::engine_file::EngineFile;

fn main() -> anyhow::Result<()> {
    const WHO: &str = "the knock_limited_spark example";
    let file = EngineFile::builtin();
    let mechanism: Mechanism = *file.engine(WHO)?.mechanism();
    let valves = vengine::valvetrain::valvetrain(&file, WHO).map_err(|e| anyhow::anyhow!(e))?;
    let gas = GasModel::nasa_air();
    let burn = |octane: f64| -> anyhow::Result<Combustion> {
        Ok(Combustion {
            // 20° before firing TDC, over 50° (the search moves the start)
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
            knock: Some(KnockModel::douaud_eyzat(octane)),
        })
    };
    println!(
        "rpm,octane,mbt_deg,knock_integral_at_mbt,spark_deg,knock_integral,imep_pa,imep_at_mbt_pa"
    );
    for rpm in [1000.0, 2000.0, 3000.0, 4000.0, 5000.0, 6000.0] {
        for octane in [95.0, 98.0] {
            let settings = MotoredSettings {
                speed: rpm_to_rad_s(rpm),
                manifold: Reservoir {
                    pressure: 1e5,
                    temperature: 300.0,
                },
                exhaust: Reservoir {
                    pressure: 1.05e5,
                    temperature: 900.0,
                },
                discharge_coefficient: 0.7,
                steps_per_cycle: 144,
                tolerance: DEFAULT_TOLERANCE,
                combustion: Some(burn(octane)?),
                wall_heat: Some(WallHeat {
                    wall_temperature: 450.0,
                }),
            };
            // sparks from TDC to 60° before it, the last of 5 cycles
            let range = (0.0, 60f64.to_radians());
            let limited = knock_limited_spark(&gas, &mechanism, &valves, &settings, 5, range)?;
            let at_mbt = limited.mbt_cycle;
            println!(
                "{rpm:.0},{octane:.0},{:.2},{:.3},{:.2},{:.3},{:.0},{:.0}",
                limited.mbt_before_tdc.to_degrees(),
                at_mbt.knock_integral,
                limited.spark_before_tdc.to_degrees(),
                limited.cycle.knock_integral,
                limited.cycle.imep_net,
                at_mbt.imep_net
            );
        }
    }
    Ok(())
}
