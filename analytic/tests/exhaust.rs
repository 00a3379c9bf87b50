//! The exhaust manifold as a volume behind a tailpipe (`EngineSettings::exhaust_volume`): the
//! fired four-cylinder engine through the built-in cams closes the volume's mass balance every
//! cycle, settles where the tailpipe passes what the cylinders exhaust, and the tailpipe's
//! outflow integrated with the state is the orifice law's on the recorded exhaust states, and
//! its gas mixes to the temperature the cylinders' exhausted gas does (the energy the
//! adiabatic volume passes on); a
//! volume so large and a tailpipe so wide that its pressure stays at the back pressure gives
//! the fixed exhaust's run; bad volumes are refused, and so, in one line, is a volume too small
//! for its flows; and over the whole space of geometries, volumes and tailpipes every cycle
//! balances (a property test).

mod common;

use vengine_analytic::*;

/// 3.2 L, about 3.6 times the test four-cylinder's 0.88 L (72 mm bore, 54 mm stroke), behind
/// a tailpipe of 12 cm² effective.
const VOLUME: f64 = 3.2e-3;
const TAILPIPE: f64 = 12e-4;

fn settings(exhaust_volume: Option<ExhaustVolume>, tolerance: f64) -> EngineSettings {
    EngineSettings {
        exhaust_volume,
        ..common::fired_settings(3000.0, 720, tolerance)
    }
}

/// `cycles` cycles of the Appendix A four-cylinder through the built-in cams at 8e-5 m² of
/// throttle, each recorded step's (time, exhaust pressure, temperature, burned fraction) to
/// `record`.
fn try_run(
    s: &EngineSettings,
    cycles: usize,
    mut record: impl FnMut([f64; 4]),
) -> Result<Vec<EngineCycle>, AnalyticError> {
    common::run_four_through_cams(s, &|_| 8e-5, None, cycles, |st| {
        record([
            st.time,
            st.exhaust_pressure,
            st.exhaust_temperature,
            st.exhaust_burned_fraction,
        ])
    })
}

/// [`try_run`]'s cycles and records, which must run.
fn run(s: &EngineSettings, cycles: usize) -> (Vec<EngineCycle>, Vec<[f64; 4]>) {
    let mut steps = Vec::new();
    let run = try_run(s, cycles, |st| steps.push(st)).unwrap();
    (run, steps)
}

#[test]
fn the_exhaust_volume_balances_settles_and_discharges_by_the_orifice_law() {
    let s = settings(
        Some(ExhaustVolume {
            volume: VOLUME,
            tailpipe_area: TAILPIPE,
            temperature: None,
        }),
        1e-6,
    );
    let cycles = 12;
    let (run, steps) = run(&s, cycles);
    for c in &run {
        assert!(c.exhaust_mass_balance < 1e-12, "{}", c.exhaust_mass_balance);
        for cyl in &c.cylinders {
            assert!(cyl.mass_balance < 1e-12, "{}", cyl.mass_balance);
            assert!(
                cyl.energy_balance < 5.0 * s.tolerance,
                "{}",
                cyl.energy_balance
            );
        }
    }
    // settling (the volume warming from the exhaust's 900 K to what the cylinders blow
    // down): the tailpipe passes ever closer to what the cylinders exhaust, net
    let unsettled: Vec<f64> = run
        .iter()
        .map(|c| {
            let exhausted: f64 = c.cylinders.iter().map(|c| c.exhausted_mass).sum();
            (c.tailpipe_mass / exhausted - 1.0).abs()
        })
        .collect();
    eprintln!("tailpipe over exhausted − 1, by cycle: {unsettled:?}");
    // measured 1.4e-4 after twelve cycles, halving each: 64-fold over the last six
    assert!(unsettled[cycles - 1] < 3e-4, "{unsettled:?}");
    assert!(unsettled[cycles - 1] < unsettled[5] / 32.0, "{unsettled:?}");
    // the flow needs the volume above the back pressure: on the cycle's mean, at least what
    // the mean flow needs steadily, ṁ²/(2ρA²) (Δp ∝ ṁ² averages above the mean flow's while
    // the flow runs out, as here but for brief dips), and it pulses with the blowdowns
    let last = run.last().unwrap();
    let back = s.exhaust.pressure;
    let n = s.steps_per_cycle;
    let window = &steps[(cycles - 1) * n..];
    let mean_temperature = window.iter().map(|st| st[2]).sum::<f64>() / n as f64;
    let mean_flow = last.tailpipe_mass / last.duration;
    let density = back / (common::gasoline_burn().products.gas_constant() * mean_temperature);
    let steady = mean_flow * mean_flow / (2.0 * density * TAILPIPE * TAILPIPE);
    let (low, high) = window.iter().fold((f64::INFINITY, 0.0f64), |(l, h), st| {
        (l.min(st[1]), h.max(st[1]))
    });
    eprintln!(
        "mean {} Pa over {back} (steadily {steady} Pa), {low}–{high} Pa",
        last.exhaust_pressure
    );
    assert!(
        last.exhaust_pressure - back > steady,
        "{}",
        last.exhaust_pressure
    );
    assert!(high - low > steady, "{low}–{high} Pa");
    // the tailpipe's outflow over the last cycle, by trapezoids over the recorded states
    // through the orifice law (Eq. 2.2–2.4, the exhaust gas's γ at its temperature), against
    // the state's integral: the trapezoids' error, which falls as the step's square (measured
    // 1.5e-3, 5.1e-4 and 1.4e-4 on grids of 360, 720 and 1440 steps)
    let charge = Charge::new(&GasModel::nasa_air(), &common::gasoline_burn().products).unwrap();
    let flow = |st: &[f64; 4]| {
        // the upstream side's gas at its temperature: the volume's, or flowing back the
        // burned gas beyond the tailpipe
        let (gas, upstream) = if st[1] >= back {
            (charge.at(st[3]), st[2])
        } else {
            (charge.at(1.0), s.exhaust.temperature)
        };
        orifice_mass_flow(
            1.0,
            TAILPIPE,
            st[1],
            st[2],
            back,
            s.exhaust.temperature,
            OrificeGas {
                gamma: gas.gamma(upstream),
                gas_constant: gas.gas_constant(),
            },
        )
        .unwrap()
    };
    // and what that flow carries: the volume's gas going out, the burned gas beyond coming
    // back, its enthalpy and burned mass
    let carried = |st: &[f64; 4]| {
        let m = flow(st);
        let (x, temperature) = if m >= 0.0 {
            (st[3], st[2])
        } else {
            (1.0, s.exhaust.temperature)
        };
        (m * charge.at(x).enthalpy(temperature), m * x)
    };
    let previous = &steps[(cycles - 1) * n - 1];
    let (mut integral, mut enthalpy, mut burned) = (0.0, 0.0, 0.0);
    let mut before = previous;
    for st in window {
        let dt = 0.5 * (st[0] - before[0]);
        integral += dt * (flow(before) + flow(st));
        let (a, b) = (carried(before), carried(st));
        enthalpy += dt * (a.0 + b.0);
        burned += dt * (a.1 + b.1);
        before = st;
    }
    let difference = integral / last.tailpipe_mass - 1.0;
    eprintln!("tailpipe by the orifice law over the records: {difference:e}");
    assert!(difference.abs() < 1e-3, "{difference}");
    // the adiabatic volume, settled, passes on through its tailpipe the energy the cylinders
    // gave it: the tailpipe's gas mixes to the temperature the cylinders' exhausted gas does
    // (the engine's exhaust temperature, integrated with the state), to the trapezoids' error
    // and the volume's settling (measured 0.11 K apart, at 1257 K)
    let tailpipe_temperature = charge
        .at(burned / integral)
        .temperature_from_enthalpy(enthalpy / integral, 1000.0);
    eprintln!(
        "exhaust temperature {} K, the tailpipe's {tailpipe_temperature} K",
        last.exhaust_temperature
    );
    assert!(
        (last.exhaust_temperature - tailpipe_temperature).abs() < 0.5,
        "{} vs {tailpipe_temperature}",
        last.exhaust_temperature
    );
    // and lies between the cylinders' own
    let (coolest, hottest) = last
        .cylinders
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), c| {
            (l.min(c.exhaust_temperature), h.max(c.exhaust_temperature))
        });
    assert!(
        coolest <= last.exhaust_temperature && last.exhaust_temperature <= hottest,
        "{coolest} ≤ {} ≤ {hottest}",
        last.exhaust_temperature
    );
}

#[test]
fn a_vast_exhaust_volume_is_the_fixed_exhaust() {
    // at a tolerance tight enough that the runs' own errors (their sub-steps differ) stay
    // below what is compared
    let (fixed, _) = run(&settings(None, 1e-8), 3);
    // 10 m³ held at the exhaust's temperature behind 1 m²: the tailpipe passes even a
    // blowdown's peak flow, 0.1 kg/s, at ṁ²/(2ρA²) = 0.01 Pa
    let vast = settings(
        Some(ExhaustVolume {
            volume: 10.0,
            tailpipe_area: 1.0,
            temperature: Some(900.0),
        }),
        1e-8,
    );
    let (run, steps) = run(&vast, 3);
    let back = vast.exhaust.pressure;
    let swing = steps
        .iter()
        .map(|st| (st[1] / back - 1.0).abs())
        .fold(0.0, f64::max);
    let (a, b) = (&fixed[2], &run[2]);
    let mut worst = (b.manifold_pressure / a.manifold_pressure - 1.0).abs();
    for (x, y) in a.cylinders.iter().zip(&b.cylinders) {
        for (u, v) in [
            (x.imep_net, y.imep_net),
            (x.volumetric_efficiency, y.volumetric_efficiency),
            (x.residual_fraction, y.residual_fraction),
        ] {
            worst = worst.max((v / u - 1.0).abs());
        }
    }
    let diluted = 1.0 - steps.last().unwrap()[3];
    eprintln!(
        "pressure within {swing:e} of the back pressure, figures within {worst:e}, \
         burned fraction {diluted:e} below 1"
    );
    // measured 5.4e-8 (0.006 Pa), within the blowdown peak's estimate of 1.2e-7
    assert!(swing < 3e-7, "{swing}");
    // what remains is the fresh charge the overlaps blow through, which dilutes the volume's
    // burned gas by 2.7e-6 over the three cycles (a fixed exhaust flows back burned gas
    // only): measured 3.9e-6, the residual fraction's
    assert!(worst < 1e-5, "{worst}");
}

#[test]
fn bad_exhaust_volumes_are_refused() {
    let good = ExhaustVolume {
        volume: VOLUME,
        tailpipe_area: TAILPIPE,
        temperature: None,
    };
    for (bad, name) in [
        (
            ExhaustVolume {
                volume: 0.0,
                ..good
            },
            "exhaust_volume",
        ),
        (
            ExhaustVolume {
                tailpipe_area: f64::NAN,
                ..good
            },
            "tailpipe_area",
        ),
        (
            ExhaustVolume {
                temperature: Some(-1.0),
                ..good
            },
            "exhaust_volume_temperature",
        ),
    ] {
        let e = try_run(&settings(Some(bad), 1e-6), 1, |_| {})
            .unwrap_err()
            .to_string();
        assert!(e.contains(name), "{e}");
    }
}

/// Regression: a millilitre of exhaust volume behind a tenth of a square metre of tailpipe
/// (its time constant V/(A·c) some 2e-8 s, below the shortest sub-step) ran on for minutes
/// at the shortest sub-step, whatever its error; the error control's failure there is now
/// refused at once, in one line.
#[test]
fn a_volume_too_small_for_its_tailpipe_is_refused() {
    let s = settings(
        Some(ExhaustVolume {
            volume: 1e-6,
            tailpipe_area: 0.1,
            temperature: None,
        }),
        1e-5,
    );
    let e = try_run(&s, 1, |_| {}).unwrap_err().to_string();
    assert!(
        e.contains("steps_per_cycle") && e.contains("too few"),
        "{e}"
    );
    assert!(!e.contains('\n'), "{e}");
}

mod any_engine {
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    const REGRESSIONS: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../proptest-regressions/analytic-exhaust-volume.txt"
    );

    proptest! {
        #![proptest_config(common::config(32, REGRESSIONS))]

        /// Over the whole space of geometries, any inline four at mean piston speeds of
        /// 3–20 m/s, throttled or boosted, fired or motored, into an exhaust volume of a fifth
        /// to ten times its displacement behind a tailpipe from a hundredth to the whole of the
        /// bore's square, adiabatic or held at 700 K: the run goes through, every cycle closes
        /// the volume's and every cylinder's mass balance to rounding and every cylinder's
        /// energy balance within the error control's tolerance. (Not that its mean pressure
        /// stays above the back pressure: a brief strong inflow against a long mild outflow can
        /// put the mean below it, as a random case showed — a 10 mm bore on a 375 mm stroke at
        /// 3 m/s, 104.2 kPa against 105, kept in the regressions file.)
        #[test]
        fn any_exhaust_volume_balances(
            g in common::geometry(),
            piston_speed in 3.0f64..20.0,
            manifold in 0.3e5f64..1.5e5,
            fired in any::<bool>(),
            volume_share in 0.2f64..10.0,
            tailpipe_share in 0.01f64..1.0,
            held in any::<bool>(),
        ) {
            let m = common::mechanism(g);
            let engine = Engine::from_firing_order(m, Strokes::Four, &[1, 3, 4, 2]).unwrap();
            let omega = piston_speed * PI / m.stroke();
            let valves = common::SineValves::for_bore(g.bore);
            let s = EngineSettings {
                speed: omega,
                intake: Intake::Fixed(Reservoir { pressure: manifold, temperature: 300.0 }),
                combustion: fired.then(common::gasoline_burn),
                exhaust_volume: Some(ExhaustVolume {
                    volume: volume_share * 4.0 * m.swept_volume(),
                    tailpipe_area: tailpipe_share * g.bore * g.bore,
                    temperature: held.then_some(700.0),
                }),
                ..common::fired_settings(3000.0, 144, 1e-6)
            };
            let run = run_engine(
                &GasModel::nasa_air(),
                engine.mechanism(),
                engine.phases(),
                &valves,
                &s,
                &|_| 0.0,
                3,
                |_| {},
            )
            .map_err(|e| TestCaseError::fail(format!("refused: {e}")))?;
            for c in &run {
                prop_assert!(c.exhaust_mass_balance < 1e-12, "{}", c.exhaust_mass_balance);
                for cyl in &c.cylinders {
                    prop_assert!(cyl.mass_balance < 1e-12, "{cyl:?}");
                    prop_assert!(cyl.energy_balance < 5.0 * s.tolerance, "{cyl:?}");
                }
            }
        }
    }
}

/// With the error control off (fixed steps, a tolerance of ∞) a stage that takes a volume's
/// gas past zero still shortens the step; at the shortest sub-step the run is refused naming
/// the steps per cycle, the gas's own failure inside (before, the bare "reservoir_pressure
/// must be positive" of an orifice).
#[test]
fn a_volume_past_its_gas_at_fixed_steps_names_the_steps() {
    let s = settings(
        Some(ExhaustVolume {
            volume: 1e-6,
            tailpipe_area: 0.1,
            temperature: None,
        }),
        f64::INFINITY,
    );
    let e = try_run(&s, 1, |_| {}).unwrap_err().to_string();
    assert!(
        e.contains("steps_per_cycle") && e.contains("goes past what it can do"),
        "{e}"
    );
    assert!(!e.contains('\n'), "{e}");
}
