//! One fired cycle of an engine file's engine through the cycle-by-cycle model, checked: an
//! engine that loads with its cams and valves is fired for one cycle behind a manifold (3000
//! rpm, 72 steps, tolerance 1e-3), with the burn fixed or (`flame`) following the mixture, and
//! either refuses in one line or closes every cylinder's mass balance to rounding and its
//! energy balance within five times the tolerance (the bound the library's property tests
//! hold over random geometries) or, past it, converging: run again at a tolerance a hundred
//! times tighter, at least ten times smaller; every figure finite (the exhausted gas's
//! temperature wherever gas left, the knock integral of ON 95 wherever a window ended), each
//! burn done by the expansion's BDC or (scaled, or without fuel) none.

use vengine::analytic::*;
use vengine::engine_file::EngineFile;

/// Fires `file`'s engine for one cycle and checks it (panics on a failed check).
pub fn fire_one_cycle(file: &EngineFile, flame: bool) {
    let (Ok(engine), Ok(valves)) = (
        file.engine("fuzz"),
        vengine::valvetrain::valvetrain(file, "fuzz"),
    ) else {
        return;
    };
    if engine.strokes() != Strokes::Four || engine.cylinder_count() > 12 {
        return;
    }
    let settings = EngineSettings {
        speed: rpm_to_rad_s(3000.0),
        intake: Intake::Manifold {
            volume: 1.8e-3,
            ambient: Reservoir {
                pressure: 1e5,
                temperature: 300.0,
            },
            temperature: Some(300.0),
            start_pressure: None,
        },
        exhaust: Reservoir {
            pressure: 1.05e5,
            temperature: 900.0,
        },
        discharge_coefficient: 0.7,
        steps_per_cycle: 72,
        tolerance: 1e-3,
        combustion: Some(Combustion {
            start: 700f64.to_radians(),
            duration: 50f64.to_radians(),
            wiebe_a: 5.0,
            wiebe_m: 2.0,
            fuel: Fuel::AirFuelRatio {
                ratio: 14.7,
                lower_heating_value: 43.4e6,
            },
            products: GasModel::burned_gas(1.87, 14.7 / stoichiometric_air_fuel_ratio(1.87))
                .unwrap(),
            flame_speed: (flame).then_some(FlameSpeedScaling {
                fuel: FlameSpeedFuel::GASOLINE,
                reference: FlameSpeedScaling::FULL_LOAD,
                ignition_delay: 5f64.to_radians(),
                equivalence_ratio: 1.0,
            }),
            knock: Some(KnockModel::douaud_eyzat(95.0)),
        }),
        wall_heat: Some(WallHeat {
            wall_temperature: 450.0,
        }),
        crankcase: None,
        crankshaft: None,
        ramp: None,
        exhaust_volume: None,
    };
    let gas = GasModel::nasa_air();
    let run = |settings: &EngineSettings| {
        run_engine(
            &gas,
            engine.mechanism(),
            engine.phases(),
            &valves,
            settings,
            &|_| 3e-4,
            1,
            |_| {},
        )
    };
    match run(&settings) {
        Ok(cycles) => {
            // the energy balance within five times the tolerance, or, where an extreme valve
            // schedule's local errors add up past it (the error control bounds each
            // sub-step's, not the cycle's: one such engine stays 12–15 times its tolerance
            // from 1e-3 to 1e-8), converging: at a tolerance a hundred times tighter at least
            // ten times smaller. A defect of the model (heat put into gas that had left, 17%
            // out) would not shrink with the tolerance.
            let worst = |cycles: &[EngineCycle]| {
                cycles
                    .iter()
                    .flat_map(|c| &c.cylinders)
                    .map(|cyl| cyl.energy_balance)
                    .fold(
                        0.0f64,
                        |w, b| if b.is_nan() { f64::INFINITY } else { w.max(b) },
                    )
            };
            let loose = worst(&cycles);
            assert!(loose.is_finite(), "energy balance NaN: {cycles:?}");
            if loose >= 5.0 * settings.tolerance {
                let tight = EngineSettings {
                    tolerance: settings.tolerance / 100.0,
                    ..settings
                };
                let again = run(&tight).expect("the same engine at a tighter tolerance");
                assert!(
                    worst(&again) < 0.1 * loose,
                    "energy balance {loose:e} at {:e}, {:e} at {:e}: {again:?}",
                    settings.tolerance,
                    worst(&again),
                    tight.tolerance
                );
            }
            for c in &cycles {
                assert!(
                    c.manifold_pressure.is_finite() && c.manifold_pressure > 0.0,
                    "{c:?}"
                );
                assert!(c.manifold_mass_balance.abs() < 1e-9, "{c:?}");
                for cyl in &c.cylinders {
                    assert!(
                        cyl.imep_net.is_finite() && cyl.peak_pressure.is_finite(),
                        "{cyl:?}"
                    );
                    assert!(cyl.mass_balance.abs() < 1e-9, "{cyl:?}");
                    // the exhausted gas has a temperature wherever gas left
                    assert!(
                        cyl.exhausted_mass <= 0.0
                            || (cyl.exhaust_temperature.is_finite()
                                && cyl.exhaust_temperature > 0.0),
                        "{cyl:?}"
                    );
                    // a knock integral where a window ended, and its onset in the cycle
                    assert!(
                        cyl.knock_integral.is_nan()
                            || (cyl.knock_integral.is_finite() && cyl.knock_integral >= 0.0),
                        "{cyl:?}"
                    );
                    assert!(
                        cyl.knock_onset_angle.is_nan()
                            || (0.0..4.0 * std::f64::consts::PI).contains(&cyl.knock_onset_angle),
                        "{cyl:?}"
                    );
                    // autoignition before the burn only where there was an onset
                    assert!(
                        !cyl.knock_before_burn || cyl.knock_onset_angle.is_finite(),
                        "{cyl:?}"
                    );
                    // sparked at most 25° before TDC (20° with the burn fixed, 25° with the
                    // scaling's 5° delay): a burn done by BDC, or (scaled, or without fuel)
                    // none
                    let end = cyl.ignition_delay + cyl.burn_duration;
                    assert!(
                        (cyl.burn_duration > 0.0 && end <= 205f64.to_radians() + 1e-9)
                            || (cyl.burn_duration.is_nan() && (flame || cyl.fuel_mass == 0.0)),
                        "{cyl:?}"
                    );
                }
            }
        }
        Err(e) => assert!(!e.to_string().contains('\n'), "two lines: {e}"),
    }
}
