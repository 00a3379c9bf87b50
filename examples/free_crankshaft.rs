//! The built-in four-cylinder engine, fired behind its throttle, turning its own crankshaft
//! against a dynamometer: the cycle-by-cycle model drives the crankshaft's equation of motion
//! J(θ)·α + ½·J′(θ)·ω² = T_gas + T_dyno − T_friction (`EngineSettings::crankshaft`), from
//! 2500 rev/min towards the dynamometer's 3000 rev/min set-point.
//!
//! `cargo run --example free_crankshaft` prints one CSV row per engine cycle: its mean speed,
//! the four cylinders' indicated torque, the dynamometer's and the friction's, and the kinetic
//! energy the crankshaft gained (their balance, from the cranktrain's inertia).

use std::f64::consts::PI;
use vengine::analytic::sies::Dynamometer;
use vengine::analytic::{
    rpm_to_rad_s, run_engine, stoichiometric_air_fuel_ratio, Combustion, CrankshaftDynamics,
    EngineSettings, Fuel, GasModel, Intake, Load, Reservoir, WallHeat, DEFAULT_TOLERANCE,
};
use vengine::engine_file::EngineFile;

fn main() -> anyhow::Result<()> {
    let file = EngineFile::builtin();
    let train = file.cranktrain("the free_crankshaft example")?;
    let engine = train.engine();
    let valves = vengine::valvetrain::valvetrain(&file, "the free_crankshaft example")
        .map_err(|e| anyhow::anyhow!(e))?;
    let throttle = file.throttle_model("the free_crankshaft example")?;
    // 20° open, with the map's throttle discharge coefficient
    let area = 0.8 * throttle.area(20f64.to_radians());
    let ambient = Reservoir {
        pressure: 1e5,
        temperature: 300.0,
    };
    let lambda = 1.0;
    let dynamometer = Dynamometer {
        inertia: 0.5,
        setpoint: rpm_to_rad_s(3000.0),
        proportional: 40.0,
        integral: 400.0,
        max_torque: 1000.0,
        error_integral: 0.0,
    };
    let settings = EngineSettings {
        speed: rpm_to_rad_s(2500.0),
        intake: Intake::Manifold {
            volume: 2.0 * engine.mechanism().swept_volume() * 4.0,
            ambient,
            temperature: Some(300.0),
            start_pressure: None,
        },
        exhaust: Reservoir {
            pressure: 1.05e5,
            temperature: 900.0,
        },
        discharge_coefficient: 0.7,
        steps_per_cycle: 144,
        tolerance: DEFAULT_TOLERANCE,
        combustion: Some(Combustion {
            // the burn from 20° before firing TDC over 50°
            start: 700f64.to_radians(),
            duration: 50f64.to_radians(),
            wiebe_a: 5.0,
            wiebe_m: 2.0,
            fuel: Fuel::AirFuelRatio {
                ratio: lambda * stoichiometric_air_fuel_ratio(1.87),
                lower_heating_value: 43.4e6,
            },
            products: GasModel::burned_gas(1.87, lambda)?,
            flame_speed: None,
            knock: None,
        }),
        wall_heat: Some(WallHeat {
            wall_temperature: 450.0,
        }),
        crankcase: None,
        crankshaft: Some(CrankshaftDynamics {
            masses: *train.cylinder().masses(),
            // Chen–Flynn A, B, C, D (Pa, –, Pa·s/m, Pa·s²/m²)
            friction: Some([0.4e5, 0.005, 0.09e5, 0.0009e5]),
            load: Load::Dynamometer(dynamometer),
        }),
        ramp: None,
        exhaust_volume: None,
    };
    let cycles = run_engine(
        &GasModel::nasa_air(),
        engine.mechanism(),
        engine.phases(),
        &valves,
        &settings,
        &|_| area,
        20,
        |_| {},
    )?;
    // every cycle ends where it starts (θ a multiple of 4π), so J is the same at both ends
    let inertia = train.reduced_inertia(0.0).inertia + dynamometer.inertia;
    let swept = engine.mechanism().swept_volume();
    println!("cycle,mean_rpm,indicated_nm,dyno_nm,friction_nm,kinetic_energy_gained_j,balance_j");
    let mut start = settings.speed;
    for c in &cycles {
        let indicated: f64 =
            c.cylinders.iter().map(|k| k.imep_net * swept).sum::<f64>() / (4.0 * PI);
        let gained = 0.5 * inertia * (c.end_speed.powi(2) - start.powi(2));
        let work = 4.0 * PI * (indicated + c.load_torque - c.friction_torque);
        println!(
            "{},{:.2},{:.3},{:.3},{:.3},{:.3},{:.2e}",
            c.cycle + 1,
            c.mean_speed() * 30.0 / PI,
            indicated,
            c.load_torque,
            c.friction_torque,
            gained,
            work - gained
        );
        start = c.end_speed;
    }
    Ok(())
}
