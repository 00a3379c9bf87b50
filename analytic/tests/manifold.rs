//! The four-cylinder engine breathing through a throttle into its manifold: the manifold
//! settles where the throttle's flow equals the cylinders' draw — with a choked throttle, the
//! closed-form choked flow whatever the engine does — it conserves mass exactly, and with the
//! throttle wide open and a large manifold each cylinder breathes as from a fixed reservoir.

mod common;

use common::{valves, SineValves};
use vengine_analytic::*;

fn engine() -> Engine {
    let m = Mechanism::new(common::appendix_a_geometry()).unwrap();
    Engine::from_firing_order(m, Strokes::Four, &[1, 3, 4, 2]).unwrap()
}

fn settings(throttle_area: f64, manifold_volume: f64) -> BreathingSettings {
    BreathingSettings {
        speed: rpm_to_rad_s(3000.0),
        ambient: Reservoir {
            pressure: 1e5,
            temperature: 300.0,
        },
        throttle_area,
        manifold_volume,
        exhaust: Reservoir {
            pressure: 1.05e5,
            temperature: 300.0,
        },
        discharge_coefficient: 0.7,
        steps_per_cycle: 1440,
        tolerance: DEFAULT_TOLERANCE,
    }
}

/// A small throttle chokes: the air it passes is C_D·A·p₀/√(R·T₀)·√γ·(2/(γ+1))^((γ+1)/(2(γ−1)))
/// per second, independent of the manifold; in the periodic state the cylinders draw exactly
/// that, and the MAP settles low enough to keep it choked.
#[test]
fn a_choked_throttle_sets_the_engine_air_flow() {
    let gas = GasModel::nasa_air();
    let s = settings(1.5e-5, 0.5e-3);
    let cycles = breathe(&gas, &engine(), &valves(4e-4), &s, 40, |_, _, _| {}).unwrap();
    let last = cycles.last().unwrap();
    let g = gas.gamma(300.0);
    let choked = 1.5e-5 * 1e5 / (gas.gas_constant() * 300.0).sqrt()
        * g.sqrt()
        * (2.0 / (g + 1.0)).powf((g + 1.0) / (2.0 * (g - 1.0)));
    let cycle_time = 4.0 * std::f64::consts::PI / s.speed;
    let critical = (2.0 / (g + 1.0)).powf(g / (g - 1.0));
    assert!(
        last.manifold_pressure_range.1 < critical * 1e5,
        "the throttle unchokes: {:?}",
        last.manifold_pressure_range
    );
    assert!(
        (last.throttle_mass / (choked * cycle_time) - 1.0).abs() < 1e-9,
        "{} vs {}",
        last.throttle_mass,
        choked * cycle_time
    );
    let drawn: f64 = last.inducted_mass.iter().sum();
    assert!(
        (drawn / last.throttle_mass - 1.0).abs() < 1e-6,
        "{drawn} vs {}",
        last.throttle_mass
    );
    // the four cylinders, alike and evenly phased, draw alike
    for m in &last.inducted_mass {
        assert!(
            (m / (drawn / 4.0) - 1.0).abs() < 1e-6,
            "{:?}",
            last.inducted_mass
        );
    }
    for c in &cycles {
        assert!(c.manifold_mass_balance < 1e-12, "{c:?}");
    }
}

/// With the throttle wide open into a manifold large enough not to pulse, each cylinder
/// breathes as the motored cylinder does from a fixed reservoir at the manifold's pressure.
#[test]
fn a_wide_open_throttle_and_a_large_manifold_are_a_fixed_reservoir() {
    let gas = GasModel::nasa_air();
    let s = settings(5e-3, 0.05);
    let v = valves(4e-4);
    let cycles = breathe(&gas, &engine(), &v, &s, 6, |_, _, _| {}).unwrap();
    let last = cycles.last().unwrap();
    let (lo, hi) = last.manifold_pressure_range;
    assert!(hi - lo < 0.005 * last.manifold_pressure, "{lo} … {hi}");
    let fixed = motored_cycles(
        &gas,
        &Mechanism::new(common::appendix_a_geometry()).unwrap(),
        &v,
        &MotoredSettings {
            speed: s.speed,
            manifold: Reservoir {
                pressure: last.manifold_pressure,
                temperature: 300.0,
            },
            exhaust: s.exhaust,
            discharge_coefficient: 0.7,
            steps_per_cycle: 1440,
            tolerance: DEFAULT_TOLERANCE,
            combustion: None,
            wall_heat: None,
        },
        6,
        |_| {},
    )
    .unwrap();
    let reference = fixed.last().unwrap().inducted_mass;
    for m in &last.inducted_mass {
        assert!((m / reference - 1.0).abs() < 0.01, "{m} vs {reference}");
    }
}

#[test]
fn bad_settings_are_refused() {
    let gas = GasModel::nasa_air();
    let e = engine();
    let v = valves(4e-4);
    let run = |s: BreathingSettings| breathe(&gas, &e, &v, &s, 1, |_, _, _| {});
    let param = |r: Result<Vec<BreathingCycle>, AnalyticError>| match r.unwrap_err() {
        AnalyticError::OutOfRange { parameter, .. } => parameter,
        other => panic!("{other}"),
    };
    assert_eq!(param(run(settings(0.0, 1e-3))), "throttle_area");
    assert_eq!(param(run(settings(1e-5, -1.0))), "manifold_volume");
    assert_eq!(
        param(run(BreathingSettings {
            steps_per_cycle: 68,
            tolerance: DEFAULT_TOLERANCE,
            ..settings(1e-5, 1e-3)
        })),
        "steps_per_cycle"
    );
    for tolerance in [0.0, -1e-4, f64::NAN, f64::NEG_INFINITY] {
        assert_eq!(
            param(run(BreathingSettings {
                tolerance,
                ..settings(1e-5, 1e-3)
            })),
            "tolerance"
        );
    }
}

fn fired(manifold_volume: f64) -> EngineSettings {
    let mut s = common::fired_settings(3000.0, 720, DEFAULT_TOLERANCE);
    s.intake = Intake::Manifold {
        volume: manifold_volume,
        ambient: Reservoir {
            pressure: 1e5,
            temperature: 300.0,
        },
        temperature: None,
        start_pressure: None,
    };
    s
}

/// The fired engine behind its throttle, the throttle opened in a step: every cycle closes the
/// manifold's mass balance to rounding and each cylinder's energy balance to the integrator's
/// error, each event burns its own cylinder's air at the ratio, the throttle passes what the
/// cylinders draw once settled — and the state it settles to after the step is the one the
/// engine reaches with the throttle at its new area from the start (the periodic state does
/// not remember the path).
#[test]
fn the_fired_engine_settles_after_a_throttle_step_where_it_would_anyway() {
    let gas = GasModel::nasa_air();
    let e = engine();
    let v = valves(4e-4);
    let s = fired(1.5e-3);
    let (small, large) = (4e-5, 1.2e-4);
    let cycle_time = 4.0 * std::f64::consts::PI / s.speed;
    let run = |area: &dyn Fn(f64) -> f64, cycles: usize| {
        run_engine(
            &gas,
            e.mechanism(),
            e.phases(),
            &v,
            &s,
            area,
            cycles,
            |_| {},
        )
        .unwrap()
    };
    let stepped = run(&|t| if t < 4.0 * cycle_time { small } else { large }, 30);
    let direct = run(&|_| large, 30);
    for c in stepped.iter().chain(&direct) {
        assert!(c.manifold_mass_balance < 1e-12, "{c:?}");
        for cyl in &c.cylinders {
            assert!(cyl.energy_balance < 1e-6, "{cyl:?}");
            assert!(cyl.mass_balance < 1e-12, "{cyl:?}");
        }
    }
    // the throttle step raises the MAP; each cylinder burns its own inducted air at 14.7
    assert!(stepped[6].manifold_pressure > 1.2 * stepped[3].manifold_pressure);
    for c in &stepped[1..] {
        for cyl in &c.cylinders {
            assert!(cyl.fuel_mass > 0.0);
        }
    }
    let (a, b) = (stepped.last().unwrap(), direct.last().unwrap());
    // settled geometrically (by about 1.6× a cycle): 26 cycles after the step the two agree
    // to 1e-6 (measured 9.8e-7 in the inducted masses, 4e-8 in the MAP)
    let drawn: f64 = a.cylinders.iter().map(|c| c.inducted_mass).sum();
    assert!((a.throttle_mass / drawn - 1.0).abs() < 1e-5, "{a:?}");
    for (x, y) in a.cylinders.iter().zip(&b.cylinders) {
        assert!(
            (x.inducted_mass / y.inducted_mass - 1.0).abs() < 3e-6,
            "{x:?} {y:?}"
        );
        assert!((x.imep_net / y.imep_net - 1.0).abs() < 3e-6, "{x:?} {y:?}");
    }
    assert!((a.manifold_pressure / b.manifold_pressure - 1.0).abs() < 1e-6);
}

/// An ECU that injects one mass per event until `switch` (s), another after.
struct Stepped {
    before: f64,
    after: f64,
    switch: f64,
}

impl Fueling for Stepped {
    fn injected(&self, _cylinder: usize, time: f64, _manifold_pressure: f64, _speed: f64) -> f64 {
        if time < self.switch {
            self.before
        } else {
            self.after
        }
    }
}

/// `cycles` cycles of the four through `valves` under `settings`, fuelled by the wall-film
/// tests' ECU: 7 mg an injection until 5.5 cycles, 10 mg after.
fn stepped_run(
    valves: &SineValves,
    settings: &EngineSettings,
    cycles: usize,
) -> (Stepped, Vec<EngineCycle>) {
    let e = engine();
    let ecu = Stepped {
        before: 7e-6,
        after: 1.0e-5,
        switch: 5.5 * 4.0 * std::f64::consts::PI / settings.speed,
    };
    let run = run_engine_fueled(
        &GasModel::nasa_air(),
        e.mechanism(),
        e.phases(),
        valves,
        settings,
        &|_| 0.0,
        Some(&ecu),
        cycles,
        |_| {},
    )
    .unwrap();
    (ecu, run)
}

/// The port-injected engine of the wall-film tests: valves whose intake closes at 539.5°,
/// within a step (steps of 1°), and the [`fired`] engine drawing from a fixed 0.8 bar, 300 K
/// intake, gasoline (43.4 MJ/kg, H/C 1.87) injected at 180.5° (within its step: the film
/// evaporates for 359° into what is taken in at the closing) through a film of wall fraction X
/// and time constant τ (s).
fn port_injected(fraction: f64, time_constant: f64) -> (SineValves, EngineSettings) {
    let v = SineValves {
        intake: (360f64.to_radians(), 539.5f64.to_radians()),
        ..valves(4e-4)
    };
    let mut s = fired(1.5e-3);
    s.intake = Intake::Fixed(Reservoir {
        pressure: 0.8e5,
        temperature: 300.0,
    });
    if let Some(c) = s.combustion.as_mut() {
        c.fuel = Fuel::PortInjection {
            lower_heating_value: 43.4e6,
            stoichiometric_ratio: stoichiometric_air_fuel_ratio(1.87),
            wall_wetting: WallWetting {
                fraction,
                time_constant,
                injection_angle: 180.5f64.to_radians(),
            },
        };
    }
    (v, s)
}

/// Port injection through the x–τ wall film: the fuel each event burns follows the film's own
/// recurrence, derived here from Eq. 2.6–2.8 alone. With the film F at intake closing, an
/// injection m a time Δ before it and cycles T apart: F_k = F_{k−1}·e^(−T/τ) + X·m_k·e^(−Δ/τ),
/// and what the cylinder takes in is m_k + F_{k−1} − F_k (what is injected and not left on
/// the wall). So a step up in injection arrives lean at first and settles geometrically by
/// e^(−T/τ) a cycle; λ follows; in the settled state all that is injected burns.
#[test]
fn port_injection_through_the_wall_film_follows_the_x_tau_recurrence() {
    let gas = GasModel::nasa_air();
    let e = engine();
    let (x, tau) = (0.4, 0.05);
    let (v, s) = port_injected(x, tau);
    let stoichiometric = stoichiometric_air_fuel_ratio(1.87);
    let cycle_time = 4.0 * std::f64::consts::PI / s.speed;
    let (ecu, run) = stepped_run(&v, &s, 16);
    let (a, b) = (
        (-cycle_time / tau).exp(),
        (-(359f64.to_radians() / s.speed) / tau).exp(),
    );
    let mut film = 0.0;
    for (k, c) in run.iter().enumerate() {
        let m = if (k as f64 + 0.25) * cycle_time < ecu.switch {
            ecu.before
        } else {
            ecu.after
        };
        let next = film * a + x * m * b;
        let expected = m + film - next;
        film = next;
        let cyl = &c.cylinders[0];
        assert!(
            (cyl.fuel_mass / expected - 1.0).abs() < 1e-9,
            "cycle {k}: {} vs {expected}",
            cyl.fuel_mass
        );
        let fresh = cyl.trapped_mass * (1.0 - cyl.residual_fraction);
        assert!((cyl.lambda / (fresh / (expected * stoichiometric)) - 1.0).abs() < 1e-6);
    }
    // the step arrives lean, then settles to all of what is injected
    let (first, last) = (&run[6].cylinders[0], &run[15].cylinders[0]);
    assert!(first.fuel_mass < 0.95 * ecu.after, "{first:?}");
    assert!((last.fuel_mass / ecu.after - 1.0).abs() < 1e-3, "{last:?}");
    // without the ECU the run is refused
    assert!(run_engine(&gas, e.mechanism(), e.phases(), &v, &s, &|_| 0.0, 1, |_| {}).is_err());
}

/// An injection in the same step as its cylinder's intake closing (539.5°, steps of 1°) goes
/// in with the charge being trapped only if it comes before the closing: at 539.2° it does
/// (0.3° of evaporation), at 539.8° it waits for the next closing (719.7°). The recurrence of
/// the test above, with the injection that precedes each closing: F_k = F_{k−1}·e^(−T/τ) +
/// X·m′_k·e^(−Δ/τ), taken in m′_k + F_{k−1} − F_k, where m′_k is cycle k's injection before the
/// closing and cycle k − 1's after it (none before the first).
#[test]
fn an_injection_in_the_closing_s_step_goes_in_by_its_time() {
    let (x, tau) = (0.4, 0.05);
    for (angle, lead, after) in [(539.2f64, 0.3f64, false), (539.8, 719.7, true)] {
        let (v, mut s) = port_injected(x, tau);
        if let Some(c) = s.combustion.as_mut() {
            if let Fuel::PortInjection { wall_wetting, .. } = &mut c.fuel {
                wall_wetting.injection_angle = angle.to_radians();
            }
        }
        let cycle_time = 4.0 * std::f64::consts::PI / s.speed;
        let (ecu, run) = stepped_run(&v, &s, 10);
        let (a, b) = (
            (-cycle_time / tau).exp(),
            (-(lead.to_radians() / s.speed) / tau).exp(),
        );
        let injected = |k: usize| {
            if (k as f64 + angle / 720.0) * cycle_time < ecu.switch {
                ecu.before
            } else {
                ecu.after
            }
        };
        let mut film = 0.0;
        for (k, c) in run.iter().enumerate() {
            let m = match (after, k) {
                (false, _) => injected(k),
                (true, 0) => 0.0,
                (true, _) => injected(k - 1),
            };
            let next = film * a + x * m * b;
            let expected = m + film - next;
            film = next;
            let got = c.cylinders[0].fuel_mass;
            assert!(
                (got - expected).abs() <= 1e-9 * expected.max(1e-12),
                "at {angle}°, cycle {k}: {got} vs {expected}"
            );
        }
    }
}

/// A fuel cut burns nothing: with no film (X = 0) and the injector shut, each event has no
/// fuel, and the charge keeps its composition through what would be the burn (a regression
/// test: the Wiebe hazard of an event without fuel turned the fresh charge into burned gas,
/// releasing no heat, so the cycles after a cut read a residual that was fresh air).
#[test]
fn a_fuel_cut_burns_nothing() {
    let gas = GasModel::nasa_air();
    let e = engine();
    let (v, s) = port_injected(0.0, 0.05);
    let cycle_time = 4.0 * std::f64::consts::PI / s.speed;
    let ecu = Stepped {
        before: 7e-6,
        after: 0.0,
        switch: 2.5 * cycle_time,
    };
    // cylinder 1's burned fraction while its valves are shut, from intake closing (539.5°)
    // to exhaust opening (130° of the next cycle), by the cycle the spark falls in: its
    // angle unwrapped from the step's end (1° steps)
    let mut closed: Vec<Vec<f64>> = vec![Vec::new(); 6];
    let run = run_engine_fueled(
        &gas,
        e.mechanism(),
        e.phases(),
        &v,
        &s,
        &|_| 0.0,
        Some(&ecu),
        6,
        |st| {
            let angle = 720.0 * st.cycle as f64 + (st.step + 1) as f64;
            let period = ((angle - 545.0) / 720.0).floor();
            if period >= 0.0 && angle - 720.0 * period <= 545.0 + 300.0 {
                closed[period as usize].push(st.cylinders[0].burned_fraction);
            }
        },
    )
    .unwrap();
    // fired before the cut: the charge burns
    assert!(run[1].cylinders[0].heat_released > 0.0);
    // the last fuel is injected in cycle 2 (at 2.25 cycles), burned by its spark at 700°:
    // cycle 4 holds the burns of cycles 3 and 4, neither with fuel
    let c = &run[4].cylinders[0];
    assert_eq!((c.fuel_mass, c.heat_released), (0.0, 0.0));
    assert!(c.burn_duration.is_nan());
    // the valves shut from 545° to 125° after TDC: no flow, and now no burn, so no change
    for (k, x) in closed.iter().enumerate().take(5).skip(3) {
        let (lo, hi) = x
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(l, h), v| (l.min(*v), h.max(*v)));
        assert!(hi - lo < 1e-12, "cycle {k}: burned fraction {lo}..{hi}");
    }
}

fn with_crankcase(
    blow_by_area: f64,
    breather_area: f64,
    temperature: Option<f64>,
) -> EngineSettings {
    let mut s = fired(1.5e-3);
    s.crankcase = Some(Crankcase {
        volume_at_tdc: 3e-3,
        blow_by_area,
        breather_area,
        ambient: Reservoir {
            pressure: 1e5,
            temperature: 300.0,
        },
        temperature,
    });
    s
}

/// The crankcase (Eq. 4.36): sealed and without blow-by, its gas is compressed and expanded
/// by the pistons' undersides along the exact variable-cp isentrope of its volume (one
/// cylinder, so the volume swings by the whole stroke); with blow-by and a breather (the
/// crankcase held at its oil's 360 K) every cycle closes the crankcase's mass balance, the
/// cylinders' too, and once settled the breather passes what blows by.
#[test]
fn the_crankcase_breathes_what_blows_by() {
    let gas = GasModel::nasa_air();
    let v = valves(4e-4);
    let m = Mechanism::new(common::appendix_a_geometry()).unwrap();
    let sealed = with_crankcase(0.0, 0.0, None);
    let mut trace = Vec::new();
    run_engine(&gas, &m, &[0.0], &v, &sealed, &|_| 8e-5, 2, |st| {
        trace.push((st.crankcase_volume, st.crankcase_pressure))
    })
    .unwrap();
    let (worst, swing) = common::crankcase_off_its_isentrope(&trace, 3e-3);
    assert!(worst < 1e-9, "{worst}");
    assert!((swing / m.swept_volume() - 1.0).abs() < 1e-3, "{swing}");
    // four cylinders blowing by into a vented crankcase
    let e = engine();
    let leaky = with_crankcase(0.2e-6, 20e-6, Some(360.0));
    let run = run_engine(
        &gas,
        e.mechanism(),
        e.phases(),
        &v,
        &leaky,
        &|_| 8e-5,
        12,
        |_| {},
    )
    .unwrap();
    for c in &run {
        assert!(c.crankcase_mass_balance < 1e-12, "{c:?}");
        for cyl in &c.cylinders {
            assert!(
                cyl.mass_balance < 1e-12 && cyl.energy_balance < 1e-6,
                "{cyl:?}"
            );
            assert!(cyl.blow_by_mass > 0.0);
        }
    }
    let last = run.last().unwrap();
    let blown: f64 = last.cylinders.iter().map(|c| c.blow_by_mass).sum();
    // settled by the 12th cycle to 6.8e-4 (the crankcase fills and empties slowly)
    assert!(
        (last.breather_mass / blown - 1.0).abs() < 1e-3,
        "{blown} vs {}",
        last.breather_mass
    );
}

/// A manifold far too small for its flows (1 mL behind the throttle of the four-cylinder
/// engine, its filling time some 30 µs) still runs: the error control resolves it in short
/// sub-steps (tens of thousands a cycle) with every balance
/// closed, never at the shortest sub-step past its error.
#[test]
fn a_tiny_manifold_is_resolved_by_the_error_control() {
    let run = common::run_four_through_cams(&fired(1e-6), &|_| 8e-5, None, 2, |_| {}).unwrap();
    for c in &run {
        assert!(c.solver.sub_steps > 10_000, "{:?}", c.solver);
        assert!(
            c.manifold_mass_balance < 1e-10,
            "{}",
            c.manifold_mass_balance
        );
        for cyl in &c.cylinders {
            assert!(cyl.mass_balance < 1e-12, "{cyl:?}");
            assert!(cyl.energy_balance < 5.0 * DEFAULT_TOLERANCE, "{cyl:?}");
        }
    }
}

/// The manifold's start pressure: started at 40 kPa behind a throttle that settles it near
/// 39 kPa, the engine's first cycle's mean MAP is within 10% of the settled one (measured
/// 6.8% above: the cylinders start full of exhaust-state gas; from the ambient, more than 30%
/// above it), and after 40 cycles both runs agree within 5e-7 (1.3e-7; the
/// periodic state does not remember its start); a start not positive and finite is refused
/// by its name.
#[test]
fn the_manifold_starts_at_its_start_pressure() {
    let with_start = |start: Option<f64>| {
        let mut s = common::fired_settings(3000.0, 144, DEFAULT_TOLERANCE);
        if let Intake::Manifold { start_pressure, .. } = &mut s.intake {
            *start_pressure = start;
        }
        s
    };
    let run = |start: Option<f64>, cycles: usize| {
        common::run_four_through_cams(&with_start(start), &|_| 2.8e-5, None, cycles, |_| {})
    };
    let (started, ambient) = (run(Some(4e4), 40).unwrap(), run(None, 40).unwrap());
    let settled = ambient[39].manifold_pressure;
    assert!(
        (started[39].manifold_pressure / settled - 1.0).abs() < 5e-7,
        "{} vs {settled}",
        started[39].manifold_pressure
    );
    assert!(
        (started[0].manifold_pressure / settled - 1.0).abs() < 0.1,
        "{} vs {settled}",
        started[0].manifold_pressure
    );
    assert!(ambient[0].manifold_pressure / settled > 1.3);
    for bad in [0.0, -1e4, f64::NAN, f64::INFINITY] {
        match run(Some(bad), 1).unwrap_err() {
            AnalyticError::OutOfRange { parameter, .. } => {
                assert_eq!(parameter, "manifold_start_pressure")
            }
            other => panic!("{other}"),
        }
    }
}

/// `cycles` cycles of cylinders of the Appendix A mechanism at `phases` (rad) through `valves`,
/// fired at 3000 rpm from a fixed 0.6 bar, 300 K intake on 144 steps (5°) at `tolerance`:
/// cylinders that cannot interact (the intake and the exhaust both fixed reservoirs).
fn apart(phases: &[f64], valves: &SineValves, tolerance: f64, cycles: usize) -> Vec<EngineCycle> {
    let s = EngineSettings {
        intake: Intake::Fixed(Reservoir {
            pressure: 0.6e5,
            temperature: 300.0,
        }),
        ..common::fired_settings(3000.0, 144, tolerance)
    };
    let e = engine();
    run_engine(
        &GasModel::nasa_air(),
        e.mechanism(),
        phases,
        valves,
        &s,
        &|_| 0.0,
        cycles,
        |_| {},
    )
    .unwrap()
}

/// The largest relative difference between any cylinder's net IMEP, gross IMEP, trapped mass
/// and residual fraction in a cycle and the first cylinder's.
fn spread(cycle: &EngineCycle) -> [f64; 4] {
    let figures = |c: &CycleSummary| {
        [
            c.imep_net,
            c.imep_gross,
            c.trapped_mass,
            c.residual_fraction,
        ]
    };
    let first = figures(&cycle.cylinders[0]);
    let mut largest = [0.0f64; 4];
    for c in &cycle.cylinders {
        for ((l, x), y) in largest.iter_mut().zip(figures(c)).zip(first) {
            *l = l.max((x / y - 1.0).abs());
        }
    }
    largest
}

/// Cylinders alike that do not interact settle to one cycle whatever their phases: an inline
/// three (240° apart), an odd-firing V-twin (270°), the inline four and a pair 187.3° apart
/// (off the 5° grid). Each cylinder's crank angle is θ − ζ_i in every rate (the three's and
/// the twin's phases are where a wrong rotation shows; the four's sines all vanish); its
/// charge is trapped at its intake's closing, not at the step's end after it: these valves
/// close on a step's end (590°), where rounding once put the record there or a step later,
/// cylinder by cylinder and cycle by cycle (cylinders then differed by 6e-6 in IMEP at any
/// tolerance); and its gross work runs from its own BDC to BDC, not over the steps that start
/// between them (off the grid, the pair's gross IMEP then differed by 2.4e-5). Measured at
/// 1e-11 after 12 cycles: IMEP within 1.5e-7, gross IMEP 1.4e-7, trapped mass 6.3e-8, residual
/// 1.7e-6 (a small fraction of the mass: the differences' own amplifier).
#[test]
fn alike_cylinders_at_any_phase_settle_to_one_cycle() {
    let four = engine();
    let valves = SineValves::for_bore(0.072);
    for phases in [
        vec![0.0, 240f64.to_radians(), 480f64.to_radians()],
        vec![0.0, 270f64.to_radians()],
        four.phases().to_vec(),
        vec![0.0, 187.3f64.to_radians()],
    ] {
        let run = apart(&phases, &valves, 1e-11, 12);
        let [imep, gross, trapped, residual] = spread(run.last().unwrap());
        assert!(
            imep < 1e-6 && gross < 1e-6 && trapped < 1e-6 && residual < 1e-5,
            "{phases:?}: IMEP {imep:e}, gross {gross:e}, trapped mass {trapped:e}, residual \
             {residual:e}"
        );
    }
}

/// The charge trapped, and the cycle it makes, do not jump as the intake's closing crosses a
/// step's end: closings at 590° (a step's end) and 1e-6° either side give one cylinder's
/// figures within the integration's own noise at 1e-11 (measured: IMEP 2.5e-7, trapped mass
/// 5.3e-9, residual 1.0e-7), where the record's step once flipped by a 6e-6 jump in IMEP.
#[test]
fn the_trapped_charge_does_not_jump_where_the_intake_closes_on_a_step() {
    let figures: Vec<[f64; 3]> = [-1e-6, 0.0, 1e-6]
        .iter()
        .map(|delta: &f64| {
            let base = SineValves::for_bore(0.072);
            let valves = SineValves {
                intake: (base.intake.0, base.intake.1 + delta.to_radians()),
                ..base
            };
            let c = apart(&[0.0], &valves, 1e-11, 6)[5].cylinders[0];
            [c.imep_net, c.trapped_mass, c.residual_fraction]
        })
        .collect();
    for f in &figures[1..] {
        for ((x, y), bound) in f.iter().zip(&figures[0]).zip([1e-6, 5e-8, 1e-6]) {
            assert!((x / y - 1.0).abs() < bound, "{figures:?}");
        }
    }
}

/// Each step's record counts from its cycle's start: at a cycle's last step the work, the heat
/// (released and through the walls) and the inducted mass of every cylinder are the cycle's
/// own (its net IMEP times the swept volume, its heat released plus its wall heat, its
/// inducted mass), the fired four through the built-in cams, walls at 450 K.
#[test]
fn the_step_records_add_up_to_the_cycle() {
    let s = common::fired_settings(3000.0, 144, DEFAULT_TOLERANCE);
    let mut last = Vec::new();
    let run = common::run_four_through_cams(&s, &|_| 8e-5, None, 3, |st| {
        if st.step == 143 {
            last.push(st.cylinders.to_vec());
        }
    })
    .unwrap();
    let swept = engine().mechanism().swept_volume();
    for (cycle, steps) in run.iter().zip(&last) {
        for (c, st) in cycle.cylinders.iter().zip(steps) {
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1e-300);
            assert!(close(st.work, c.imep_net * swept), "{st:?} {c:?}");
            assert!(
                close(st.heat, c.heat_released + c.wall_heat),
                "{st:?} {c:?}"
            );
            assert!(close(st.inducted_mass, c.inducted_mass), "{st:?} {c:?}");
            // the walls take heat from the burned gas: a loss, a large part of the release
            assert!(c.wall_heat < -0.05 * c.heat_released, "{c:?}");
        }
    }
}
