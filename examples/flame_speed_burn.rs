//! The burn following the mixture (`Combustion::flame_speed`): one cylinder of the built-in
//! engine through its cams at 3000 rev/min, fired at MBT from manifold pressures of 0.4 to
//! 1 bar. With the burn held at 50° the best spark hardly moves; scaled by the laminar flame
//! speed and the viscosity of each cycle's mixture (Metghalchi–Keck, with the Rhodes–Keck
//! dilution law), the burn lengthens as the residual gas rises and the charge thins, and the
//! best spark moves earlier, as it does on a test bed.
//!
//! `cargo run --example flame_speed_burn` prints one CSV row per manifold pressure: the
//! residual gas fraction, MBT and the net IMEP with the burn fixed, then the burn's duration,
//! MBT and the net IMEP with it scaled.

use vengine::analytic::{
    mbt_spark, motored_cycles, rpm_to_rad_s, stoichiometric_air_fuel_ratio, Combustion,
    FlameSpeedFuel, FlameSpeedScaling, Fuel, GasModel, Mechanism, MotoredSettings, Reservoir,
    WallHeat, DEFAULT_TOLERANCE,
};
use vengine::engine_file::EngineFile;

fn main() -> anyhow::Result<()> {
    const WHO: &str = "the flame_speed_burn example";
    let file = EngineFile::builtin();
    let mechanism: Mechanism = *file.engine(WHO)?.mechanism();
    let valves = vengine::valvetrain::valvetrain(&file, WHO).map_err(|e| anyhow::anyhow!(e))?;
    let gas = GasModel::nasa_air();
    let burn = Combustion {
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
    // the delay and duration given hold at the built-in engine's full-load mixture
    let scaled = Combustion {
        flame_speed: Some(FlameSpeedScaling {
            fuel: FlameSpeedFuel::GASOLINE,
            reference: FlameSpeedScaling::FULL_LOAD,
            ignition_delay: 0.0,
            equivalence_ratio: stoichiometric_air_fuel_ratio(1.87) / 14.7,
        }),
        ..burn
    };
    let settings = |manifold_pa: f64, combustion: Combustion| MotoredSettings {
        speed: rpm_to_rad_s(3000.0),
        manifold: Reservoir {
            pressure: manifold_pa,
            temperature: 300.0,
        },
        exhaust: Reservoir {
            pressure: 1.05e5,
            temperature: 900.0,
        },
        discharge_coefficient: 0.7,
        steps_per_cycle: 144,
        tolerance: DEFAULT_TOLERANCE,
        combustion: Some(combustion),
        wall_heat: Some(WallHeat {
            wall_temperature: 450.0,
        }),
    };
    // MBT over 0–60° before TDC on the last of 5 cycles, and that cycle at it
    let at_mbt = |s: MotoredSettings| -> anyhow::Result<(f64, vengine::analytic::CycleSummary)> {
        let (spark, _) = mbt_spark(&gas, &mechanism, &valves, &s, 5, (0.0, 60f64.to_radians()))?;
        let run = motored_cycles(
            &gas,
            &mechanism,
            &valves,
            &MotoredSettings {
                combustion: s.combustion.map(|c| c.started_before_tdc(spark)),
                ..s
            },
            5,
            |_| {},
        )?;
        Ok((spark.to_degrees(), *run.last().expect("five cycles")))
    };
    println!("map_pa,residual_fraction,mbt_fixed_deg,imep_fixed_pa,burn_scaled_deg,mbt_scaled_deg,imep_scaled_pa");
    for map in [0.4e5, 0.5e5, 0.6e5, 0.7e5, 0.8e5, 0.9e5, 1.0e5] {
        let (mbt_fixed, fixed) = at_mbt(settings(map, burn))?;
        let (mbt_scaled, with_it) = at_mbt(settings(map, scaled))?;
        println!(
            "{map:.0},{:.4},{mbt_fixed:.1},{:.0},{:.1},{mbt_scaled:.1},{:.0}",
            fixed.residual_fraction,
            fixed.imep_net,
            with_it.burn_duration.to_degrees(),
            with_it.imep_net
        );
    }
    Ok(())
}
