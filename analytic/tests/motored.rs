//! The motored cylinder breathing through its valves, against its limits: a periodic state
//! whose cycles balance mass and energy; the quasi-static engine (pumping work (p_i − p_e)·V_s,
//! volumetric efficiency 1, no gross work); closed valves giving the exact isentrope and a
//! cycle that returns to its start.

mod common;

use common::{square_valves, valves, SineValves};
use std::f64::consts::PI;
use vengine_analytic::*;

fn settings(rpm: f64, manifold_pa: f64, exhaust_pa: f64) -> MotoredSettings {
    MotoredSettings {
        speed: rpm_to_rad_s(rpm),
        manifold: Reservoir {
            pressure: manifold_pa,
            temperature: 300.0,
        },
        exhaust: Reservoir {
            pressure: exhaust_pa,
            temperature: 300.0,
        },
        discharge_coefficient: 0.7,
        steps_per_cycle: 1440,
        tolerance: DEFAULT_TOLERANCE,
        combustion: None,
        wall_heat: None,
    }
}

/// Gasoline at 14.7, 43.4 MJ/kg, a Wiebe burn with a = 5, m = 2 from `start` (cycle angle, rad)
/// over `duration` (rad).
fn gasoline(start: f64, duration: f64) -> Combustion {
    Combustion {
        start,
        duration,
        wiebe_a: 5.0,
        wiebe_m: 2.0,
        fuel: Fuel::AirFuelRatio {
            ratio: 14.7,
            lower_heating_value: 43.4e6,
        },
        products: GasModel::burned_gas(1.87, 14.7 / stoichiometric_air_fuel_ratio(1.87)).unwrap(),
        flame_speed: None,
        knock: None,
    }
}

fn mechanism() -> Mechanism {
    Mechanism::new(common::appendix_a_geometry()).unwrap()
}

fn run(
    valves: &SineValves,
    settings: &MotoredSettings,
    cycles: usize,
) -> (Vec<CycleSummary>, Vec<MotoredStep>) {
    let mut steps = Vec::new();
    let summaries = motored_cycles(
        &GasModel::nasa_air(),
        &mechanism(),
        valves,
        settings,
        cycles,
        |s| steps.push(*s),
    )
    .unwrap();
    (summaries, steps)
}

/// A throttled engine at 3000 rpm settles to a periodic state: what comes in goes out, and
/// every cycle closes its mass balance (to rounding) and its energy balance ΔU = H_in − W
/// (to the integrator's error, fourth order in the step).
#[test]
fn a_throttled_engine_settles_with_balanced_cycles() {
    let v = valves(4e-4);
    let (cycles, _) = run(&v, &settings(3000.0, 0.5e5, 1.05e5), 8);
    let last = cycles.last().unwrap();
    assert!(
        ((last.inducted_mass - last.exhausted_mass) / last.inducted_mass).abs() < 1e-5,
        "{last:?}"
    );
    for c in &cycles {
        assert!(c.mass_balance < 1e-13, "{c:?}");
        assert!(c.energy_balance < 1e-7, "{c:?}");
    }
    // throttled: it pumps (a loss), trapped mass less than a manifold-density cylinder
    assert!(last.pmep > 0.3e5, "{last:?}");
    assert!(last.volumetric_efficiency > 0.3 && last.volumetric_efficiency < 1.0);
    assert!(last.trapped_mass > 0.0);
    // without the error control, the energy balance converges at the fourth order of the
    // classical Runge–Kutta steps
    let mut fine = settings(3000.0, 0.5e5, 1.05e5);
    fine.tolerance = f64::INFINITY;
    let coarse = MotoredSettings {
        steps_per_cycle: 720,
        ..fine
    };
    let (c, _) = run(&v, &coarse, 2);
    let (f, _) = run(&v, &fine, 2);
    let ratio = c[1].energy_balance / f[1].energy_balance;
    assert!(ratio > 10.0 && ratio < 24.0, "{ratio}");
}

/// Turned slowly, the cylinder's pressure follows the manifold's while the intake is open and
/// the exhaust's while the exhaust is: the pumping loop's work is (p_i − p_e)·V_s, compression
/// and expansion cancel, and the cylinder fills with manifold-density gas (η_v = 1).
#[test]
fn the_quasi_static_engine_pumps_the_pressure_difference() {
    let (p_i, p_e) = (0.4e5, 1.0e5);
    // small valves and short steps keep the flow's time constant (V/(C_D·A·c), 1 ms at TDC)
    // above the step (0.35 ms at 60 rpm); the mean intake velocity is ~6 m/s, a pressure drop
    // far below Δp
    let slow = |p_i: f64, p_e: f64| MotoredSettings {
        steps_per_cycle: 5760,
        tolerance: DEFAULT_TOLERANCE,
        ..settings(60.0, p_i, p_e)
    };
    let (cycles, _) = run(&square_valves(1e-4), &slow(p_i, p_e), 4);
    let last = cycles.last().unwrap();
    let dp = p_e - p_i;
    assert!((last.imep_net / (p_i - p_e) - 1.0).abs() < 0.01, "{last:?}");
    assert!(last.imep_gross.abs() < 1e-3 * dp, "{last:?}");
    assert!((last.pmep / dp - 1.0).abs() < 0.01, "{last:?}");
    let (cycles, _) = run(&square_valves(1e-4), &slow(1e5, 1e5), 4);
    let wot = cycles.last().unwrap();
    assert!((wot.volumetric_efficiency - 1.0).abs() < 0.01, "{wot:?}");
}

/// With the valves shut the cylinder compresses and expands its gas reversibly: the exact
/// variable-cp isentrope at every step, and the state at the end of a cycle is the start's.
#[test]
fn with_the_valves_shut_the_cycle_is_reversible() {
    let shut = valves(0.0);
    let s = settings(3000.0, 1e5, 1e5);
    let (cycles, steps) = run(&shut, &s, 2);
    let gas = GasModel::nasa_air();
    let m = mechanism();
    let v0 = m.evaluate(0.0, 1.0, 0.0).volume;
    let mut worst: f64 = 0.0;
    for st in &steps {
        let exact = gas.isentropic_temperature(300.0, v0 / st.volume);
        worst = worst.max((st.temperature / exact - 1.0).abs());
    }
    assert!(worst < 1e-9, "{worst:e}");
    let end = steps.last().unwrap();
    assert!(
        (end.temperature / 300.0 - 1.0).abs() < 1e-9 && (end.pressure / 1e5 - 1.0).abs() < 1e-9
    );
    for c in &cycles {
        assert_eq!(c.inducted_mass, 0.0);
        assert!(c.imep_net.abs() < 1e-6 * c.peak_pressure, "{c:?}");
        assert!(c.trapped_mass.is_nan());
    }
    // the peak is at TDC (cycle angle 0 or 360°), at the isentropic pressure of the full
    // compression from BDC
    let peak = cycles[1].peak_pressure_angle.to_degrees();
    assert!(
        peak.abs() < 0.6 || (peak - 360.0).abs() < 0.6 || (peak - 720.0).abs() < 0.6,
        "{peak}"
    );
}

#[test]
fn bad_settings_are_refused() {
    let v = valves(4e-4);
    let gas = GasModel::nasa_air();
    let m = mechanism();
    let try_run = |s: MotoredSettings| motored_cycles(&gas, &m, &v, &s, 1, |_| {});
    let base = settings(3000.0, 0.5e5, 1e5);
    let param = |e: AnalyticError| match e {
        AnalyticError::OutOfRange { parameter, .. } => parameter,
        other => panic!("{other}"),
    };
    assert_eq!(
        param(try_run(MotoredSettings { speed: 0.0, ..base }).unwrap_err()),
        "speed"
    );
    assert_eq!(
        param(
            try_run(MotoredSettings {
                discharge_coefficient: 1.5,
                ..base
            })
            .unwrap_err()
        ),
        "discharge_coefficient"
    );
    assert_eq!(
        param(
            try_run(MotoredSettings {
                steps_per_cycle: 1001,
                tolerance: DEFAULT_TOLERANCE,
                ..base
            })
            .unwrap_err()
        ),
        "steps_per_cycle"
    );
    let mut bad = base;
    bad.manifold.pressure = -1.0;
    assert_eq!(param(try_run(bad).unwrap_err()), "manifold");
}

// ---- Combustion ----

/// The Wiebe rate is the derivative of the fraction: Simpson's rule over the burn gives the
/// fraction burned, for several shapes; m = 0 is the plain exponential.
#[test]
fn the_wiebe_rate_integrates_to_the_fraction() {
    let d = 40f64.to_radians();
    for (a, m) in [(5.0, 2.0), (6.9, 3.0), (3.0, 0.0)] {
        let n = 2000;
        let h = d / n as f64;
        let mut sum = 0.0;
        for k in 0..=n {
            let w = if k == 0 || k == n {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            sum += w * wiebe_rate(k as f64 * h, d, a, m);
        }
        let integral = sum * h / 3.0;
        assert!(
            (integral - wiebe_fraction(d, d, a, m)).abs() < 1e-9,
            "{a} {m}"
        );
    }
    // a fractional form factor (m = 1.5: the rate's derivative is singular at the start)
    // still converges, at Simpson's reduced order h^2.5
    let simpson = |n: usize| {
        let h = d / n as f64;
        let sum: f64 = (0..=n)
            .map(|k| {
                let w = if k == 0 || k == n {
                    1.0
                } else if k % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * wiebe_rate(k as f64 * h, d, 6.9, 1.5)
            })
            .sum();
        (sum * h / 3.0 - wiebe_fraction(d, d, 6.9, 1.5)).abs()
    };
    assert!(simpson(8000) < simpson(2000) / 20.0 && simpson(8000) < 1e-8);
    let x = wiebe_fraction(0.3 * d, d, 3.0, 0.0);
    assert!((x - (1.0 - (-0.9f64).exp())).abs() < 1e-15);
    assert_eq!(wiebe_rate(-0.1, d, 5.0, 2.0), 0.0);
    assert_eq!(wiebe_rate(d + 0.1, d, 5.0, 2.0), 0.0);
}

/// Heat released in a closed cylinder over a short burn centred on TDC: the gross work over the
/// heat is the ideal Otto cycle's efficiency at the mechanism's own compression ratio, as
/// `otto_cycle` solves it from states (isentropes through the entropy function, heat at
/// constant volume through u(T)) — for constant and for NASA properties — and a longer burn
/// falls short of it.
#[test]
fn a_short_burn_at_tdc_is_the_ideal_otto_cycle() {
    let m = mechanism();
    for (gas, exhaust_k) in [
        (GasModel::constant_air(), 300.0),
        (GasModel::nasa_air(), 800.0),
    ] {
        let deficit = |burn_deg: f64| {
            let duration = burn_deg.to_radians();
            let mut s = settings(3000.0, 1e5, 1e5);
            s.exhaust.temperature = exhaust_k;
            s.steps_per_cycle = 14400;
            // about 1 MJ per kilogram of the trapped gas
            let trapped =
                GasState::at_pressure(&gas, m.evaluate(0.0, 1.0, 0.0).volume, 1e5, exhaust_k).mass;
            let q = 1.0e6 * trapped;
            s.combustion = Some(Combustion {
                start: 4.0 * PI - 0.5 * duration,
                duration,
                wiebe_a: 6.9,
                wiebe_m: 2.0,
                fuel: Fuel::Heat(q),
                products: gas,
                flame_speed: None,
                knock: None,
            });
            let mut steps = Vec::new();
            motored_cycles(&gas, &m, &valves(0.0), &s, 2, |st| steps.push(*st)).unwrap();
            let n = s.steps_per_cycle;
            // from BDC before firing TDC (540° of cycle 0) to BDC after it (180° of cycle 1)
            let bdc = steps[3 * n / 4 - 1];
            let end0 = steps[n - 1];
            let after = steps[n + n / 4 - 1];
            let work = (end0.work - bdc.work) + after.work;
            let released = (end0.heat - bdc.heat) + after.heat;
            // RK4 integrates the release like Simpson's rule, 20 steps over the 1° burn; the
            // jump where the release is cut at Δθ falls on a split step
            // (measured 1.9e-7 for the 1° burn; it was 1e-3 before the split)
            assert!((released / q - 1.0).abs() < 1e-6, "{released} vs {q}");
            let r = bdc.volume / m.evaluate(0.0, 1.0, 0.0).volume;
            let ideal = otto_cycle(&gas, r, bdc.temperature, bdc.pressure, q / trapped);
            ideal.efficiency - work / released
        };
        let short = deficit(1.0);
        let long = deficit(8.0);
        assert!(short.abs() < 1e-4, "{gas:?}: {short:e}");
        assert!(long > 10.0 * short.abs(), "{gas:?}: {short:e} {long:e}");
    }
}

/// Gas that leaves during the burn takes its fuel's heat with it (a regression: the fuzzing of
/// lift files found a cylinder whose intake stood open through its burn heated to 7700 K, the
/// whole charge's heat released into the quarter of it left). With the exhaust opening at
/// 10° after TDC, mid-burn, and only outflow while it burns, the fresh charge goes as
/// m_u = m_u0·e^−H·m/m0 (H the Wiebe hazard's integral: the burn takes its share, the outflow
/// its share m_u/m of what leaves), so the heat released is E·∫ẋ_b·m/m0 dθ with E the fuel's
/// heating value, summed here by the trapezoid rule over the recorded 0.5° steps. The same
/// cylinder with its exhaust opening after the burn releases E·x_b(Δθ).
#[test]
fn gas_leaving_during_the_burn_takes_its_fuels_heat() {
    let (start, duration) = (700f64.to_radians(), 50f64.to_radians());
    let leaking = SineValves {
        intake: (2.0 * PI, 3.0 * PI),
        exhaust: (10f64.to_radians(), 2.0 * PI),
        area: 1e-4,
        square: true,
    };
    let mut s = settings(3000.0, 1e5, 1.05e5);
    s.exhaust.temperature = 900.0;
    s.combustion = Some(gasoline(start, duration));
    let x_b = |angle: f64| {
        let since = ((angle - start).rem_euclid(4.0 * PI)).min(duration);
        wiebe_fraction(since, duration, 5.0, 2.0)
    };
    let head = x_b(0.0);
    let lhv = 43.4e6;
    // the heat the last of six cycles released on `n` steps a cycle against E·∫ẋ_b·m/m0 dθ:
    // its error, the cycle and the one before, and the steps
    let released = |n: usize| {
        let s = MotoredSettings {
            steps_per_cycle: n,
            ..s
        };
        let (fired, steps) = run(&leaking, &s, 6);
        let (c, prev) = (fired[5], fired[4]);
        // the mass at a cycle's burn start (the valves shut from the intake's closing to 10°)
        let mass_at_start = |cycle: usize| {
            let at = cycle * n + (n as f64 * start / (4.0 * PI)).round() as usize - 1;
            assert!((steps[at].cycle_angle - start).abs() < 1e-9);
            assert!(steps[at - 10..at]
                .iter()
                .all(|st| st.mass == steps[at].mass));
            steps[at].mass
        };
        // the cycle holds the end of the previous cycle's event, from 0° to 30°, where gas
        // leaves from 10°, and the start of its own, from 700° to 720°, shut
        let m0 = mass_at_start(4);
        let mut tail = 0.0;
        for k in 0..n / 24 {
            let (a, b) = (&steps[5 * n + k - 1], &steps[5 * n + k]);
            let from = if k == 0 { 0.0 } else { a.cycle_angle };
            assert!(
                b.exhaust_flow <= 0.0,
                "nothing flows back in while it burns: {b:?}"
            );
            tail += (x_b(b.cycle_angle) - x_b(from)) * 0.5 * (a.mass + b.mass) / m0;
        }
        assert!((x_b(steps[5 * n + n / 24 - 1].cycle_angle) - x_b(start + duration)).abs() < 1e-12);
        // this cycle's own event, from 700° to 720°, burns shut at its start's mass
        mass_at_start(5);
        let expected = prev.fuel_mass * lhv * tail + c.fuel_mass * lhv * head;
        ((c.heat_released / expected - 1.0).abs(), c, prev, steps)
    };
    let n = s.steps_per_cycle;
    let (error, c, prev, steps) = released(n);
    let energy = prev.fuel_mass * lhv;
    // the trapezoid rule on the blowdown's 0.5° steps, second order: measured 4.1e-6, and
    // 1.0e-6 on 0.25° steps. A regression: until 2026-12-25 2.7e-5 and 1.5e-5, first order,
    // as the first stage of the step after the exhaust's opening at 10° (on a step's end)
    // took the square valve shut, whose area jumps there ([`Within`] in engine_cycle.rs)
    assert!(error < 1e-5, "{} : {error:e}", c.heat_released);
    let (finer, _, _, _) = released(2 * n);
    assert!(finer < error / 3.0, "{error:e} then {finer:e}");
    // a good part of the charge left unburned: the old release (E·x_b(Δθ)) is far off
    assert!(
        c.heat_released < 0.9 * energy * x_b(start + duration),
        "{c:?}"
    );
    assert!(c.energy_balance < 5.0 * s.tolerance, "{c:?}");
    // the same cylinder with its exhaust shut until after the burn releases E·x_b(Δθ) (each
    // event's own share of the cycle), to the integration's error as the closed burn of
    // a_fired_engine_burns_its_inducted_air (measured 4.3e-8), and is no cooler
    let (shut_cycles, shut) = run(&square_valves(1e-4), &s, 6);
    let (c_shut, prev_shut) = (shut_cycles[5], shut_cycles[4]);
    let whole = x_b(start + duration);
    let closed = lhv * (prev_shut.fuel_mass * (whole - head) + c_shut.fuel_mass * head);
    assert!(
        (c_shut.heat_released / closed - 1.0).abs() < 1e-6,
        "{} vs {closed}",
        c_shut.heat_released
    );
    let hottest = |steps: &[MotoredStep]| {
        steps[5 * n..]
            .iter()
            .map(|st| st.temperature)
            .fold(0.0, f64::max)
    };
    assert!(
        hottest(&steps) <= hottest(&shut),
        "{} vs {}",
        hottest(&steps),
        hottest(&shut)
    );
}

/// A fired engine at full load: the fuel of each event is the air inducted before it over the
/// air–fuel ratio, the heat it releases is that fuel's heating value times the fraction burned
/// (1 − e^−a), the cycle closes its energy balance with the heat in it, and it makes work.
#[test]
fn a_fired_engine_burns_its_inducted_air() {
    let v = valves(4e-4);
    let mut s = settings(3000.0, 1e5, 1.05e5);
    s.exhaust.temperature = 900.0;
    s.combustion = Some(gasoline(700f64.to_radians(), 50f64.to_radians()));
    let (fired, steps) = run(&v, &s, 8);
    let (motored, _) = run(&v, &settings(3000.0, 1e5, 1.05e5), 8);
    let (c, prev) = (fired[7], fired[6]);
    assert!(
        (c.fuel_mass * 14.7 / c.inducted_mass - 1.0).abs() < 1e-9,
        "{c:?}"
    );
    // in the periodic state a cycle holds the end of one event and the start of the next
    let released = prev.fuel_mass * 43.4e6 * (1.0 - (-5.0f64).exp());
    // the heat follows the fresh charge as it burns, integrated under the error control
    // (measured 4.3e-8 at its 1e-5; 3.4e-10 while the release was a quadrature of the Wiebe
    // law alone, before gas leaving during the burn took its fuel's heat with it)
    assert!(
        (c.heat_released / released - 1.0).abs() < 1e-6,
        "{} vs {released}",
        c.heat_released
    );
    assert!(c.energy_balance < 1e-6, "{c:?}");
    assert!(c.imep_gross > 5e5, "{c:?}");
    assert!(c.peak_pressure > 2.0 * motored[7].peak_pressure, "{c:?}");
    let peak_deg = c.peak_pressure_angle.to_degrees();
    assert!(peak_deg > 0.0 && peak_deg < 40.0, "peak at {peak_deg}°");
    assert!(steps.iter().all(|s| s.temperature < 4000.0));
}

/// Every cycle fires once, wherever the spark falls against the steps: on a step boundary or
/// between two. Regression: the start was detected by comparing angles reduced from two
/// differently rounded times, and for some sparks (10° and 30° before TDC at 1440 steps) whole
/// cycles went unfired while the next burned two cycles' fuel.
#[test]
fn every_cycle_fires_once_wherever_the_spark_falls() {
    let v = valves(4e-4);
    for spark_deg in [680.0, 690.0, 695.3, 700.0, 710.0, 719.75] {
        let mut s = settings(3000.0, 1e5, 1.05e5);
        s.exhaust.temperature = 900.0;
        s.combustion = Some(gasoline(f64::to_radians(spark_deg), 50f64.to_radians()));
        let (cycles, _) = run(&v, &s, 5);
        for c in &cycles {
            assert!(
                (c.fuel_mass * 14.7 / c.inducted_mass - 1.0).abs() < 1e-9,
                "spark {spark_deg}°, cycle {}: {c:?}",
                c.cycle
            );
        }
    }
}

/// A closed cylinder exchanging heat with walls at one temperature cannot make work in a
/// cycle (Kelvin–Planck): turned to its periodic state, its loop work is negative whatever the
/// walls' temperature, and equals the heat it exchanges (ΔU = 0 over a periodic cycle).
#[test]
fn a_closed_cylinder_with_walls_cannot_make_work() {
    let shut = valves(0.0);
    for wall in [300.0, 600.0, 1200.0] {
        let mut s = settings(3000.0, 1e5, 1e5);
        s.wall_heat = Some(WallHeat {
            wall_temperature: wall,
        });
        let (cycles, steps) = run(&shut, &s, 60);
        let last = cycles.last().unwrap();
        let n = s.steps_per_cycle;
        let (start, end) = (steps[steps.len() - n - 1], steps[steps.len() - 1]);
        assert!(
            (end.temperature - start.temperature).abs() < 1e-3,
            "{wall} K: not periodic ({} → {} K)",
            start.temperature,
            end.temperature
        );
        let work = last.imep_net * mechanism().swept_volume();
        assert!(work < -1e-3, "{wall} K: {work} J");
        assert!(
            ((last.wall_heat - work) / work).abs() < 1e-3,
            "{wall} K: {last:?}"
        );
        assert!(last.energy_balance < 1e-6);
    }
}

/// Fired with walls at 450 K the cylinder loses a typical share of its fuel's heat (Heywood:
/// 15–35% at full load) and makes correspondingly less work than adiabatic.
#[test]
fn walls_take_heat_from_the_fired_cylinder() {
    let v = valves(4e-4);
    let fired = |wall: Option<WallHeat>| {
        let mut s = settings(3000.0, 1e5, 1.05e5);
        s.exhaust.temperature = 900.0;
        s.wall_heat = wall;
        s.combustion = Some(gasoline(700f64.to_radians(), 50f64.to_radians()));
        *run(&v, &s, 6).0.last().unwrap()
    };
    let adiabatic = fired(None);
    let cooled = fired(Some(WallHeat {
        wall_temperature: 450.0,
    }));
    assert_eq!(adiabatic.wall_heat, 0.0);
    let share = -cooled.wall_heat / cooled.heat_released;
    assert!(share > 0.15 && share < 0.35, "{share}");
    assert!(
        cooled.imep_gross < adiabatic.imep_gross && cooled.peak_pressure < adiabatic.peak_pressure
    );
    assert!(cooled.energy_balance < 1e-5, "{cooled:?}");
}

/// MBT is a maximum of IMEP against spark — 3° either side gives less — and a longer burn
/// needs more advance (the textbook trend).
#[test]
fn mbt_spark_is_the_imep_maximum_and_advances_with_burn_duration() {
    let v = valves(4e-4);
    let base = |burn_deg: f64| {
        let mut s = settings(3000.0, 1e5, 1.05e5);
        s.exhaust.temperature = 900.0;
        s.steps_per_cycle = 720;
        s.wall_heat = Some(WallHeat {
            wall_temperature: 450.0,
        });
        s.combustion = Some(gasoline(700f64.to_radians(), burn_deg.to_radians()));
        s
    };
    let gas = GasModel::nasa_air();
    let m = mechanism();
    let range = (0.0, 60f64.to_radians());
    let (spark, best) = mbt_spark(&gas, &m, &v, &base(40.0), 4, range).unwrap();
    let at = |before_tdc: f64| {
        let mut s = base(40.0);
        if let Some(c) = s.combustion.as_mut() {
            c.start = 4.0 * PI - before_tdc;
        }
        motored_cycles(&gas, &m, &v, &s, 4, |_| {})
            .unwrap()
            .last()
            .unwrap()
            .imep_net
    };
    let step = 3f64.to_radians();
    assert!(
        at(spark - step) < best && at(spark + step) < best,
        "MBT {}°",
        spark.to_degrees()
    );
    assert!(spark > 0.0 && spark < range.1, "{}", spark.to_degrees());
    let (longer, _) = mbt_spark(&gas, &m, &v, &base(70.0), 4, range).unwrap();
    assert!(
        longer > spark + 3f64.to_radians(),
        "{} → {}",
        spark.to_degrees(),
        longer.to_degrees()
    );
    assert!(mbt_spark(&gas, &m, &v, &settings(3000.0, 1e5, 1e5), 2, range).is_err());
}

/// A steady operating point behind a throttle: at the solved manifold pressure the throttle's
/// flow is what the four cylinders draw; opening the throttle raises the pressure and the air,
/// and a throttle far wider than the engine needs leaves only a small drop below ambient.
#[test]
fn a_steady_point_balances_the_throttle_and_the_cylinders() {
    let v = valves(4e-4);
    let gas = GasModel::nasa_air();
    let m = mechanism();
    let mut s = settings(3000.0, 1e5, 1.05e5);
    s.steps_per_cycle = 720;
    s.exhaust.temperature = 900.0;
    s.combustion = Some(gasoline(700f64.to_radians(), 50f64.to_radians()));
    let ambient = Reservoir {
        pressure: 1e5,
        temperature: 300.0,
    };
    let point =
        |area: f64| steady_operating_point(&gas, &m, &v, &s, area, ambient, 4, 5, None).unwrap();
    let (small, large) = (point(5e-5), point(1.5e-4));
    let cycle_time = 4.0 * PI / s.speed;
    for (area, p) in [(5e-5, &small), (1.5e-4, &large)] {
        let flow = port_flow(
            &gas,
            300.0,
            p.manifold_pressure,
            &Port {
                effective_area: area,
                reservoir: ambient,
            },
        )
        .unwrap();
        let drawn = 4.0 * p.cycle.inducted_mass / cycle_time;
        // the search stops within 0.5 Pa: a flow mismatch of at most ~0.5 Pa/(p or
        // 2·(p₀ − p)), 1e-5 to 3.5e-5 here (measured 1.4e-6 and 4.6e-6); 5 cycles converge to
        // ~1e-6
        assert!((flow / drawn - 1.0).abs() < 1e-4, "{flow} vs {drawn}");
        assert!(p.manifold_pressure < 1e5 && p.convergence < 1e-5, "{p:?}");
    }
    assert!(large.manifold_pressure > small.manifold_pressure);
    assert!(large.cycle.inducted_mass > small.cycle.inducted_mass);
    assert!(large.cycle.imep_net > small.cycle.imep_net);
    let open = point(1e-2);
    assert!(
        open.manifold_pressure < 1e5 && open.manifold_pressure > 0.999e5,
        "{open:?}"
    );
}

/// The residual fraction by bookkeeping: with the valves not overlapping, the cylinder holds
/// the same burned mass when the intake opens as when it closes: what it pushes back into the
/// intake port returns first, and only fresh charge follows — so the residual fraction is
/// that burned mass over the trapped mass. And the burn leaves exactly e^−a of the fresh
/// charge it started with unburned (the Wiebe hazard integrated). Boosted (no backflow) and throttled (backflow into the
/// port at opening, all of it drawn back). A higher back pressure leaves more residual, and
/// throttling more still.
#[test]
fn the_residual_fraction_is_the_mass_left_when_the_intake_opens() {
    let v = valves(4e-4);
    let residual = |manifold_pa: f64, exhaust_pa: f64, backflow: bool| {
        let mut s = settings(3000.0, manifold_pa, exhaust_pa);
        s.exhaust.temperature = 900.0;
        s.combustion = Some(gasoline(700f64.to_radians(), 50f64.to_radians()));
        let (cycles, steps) = run(&v, &s, 4);
        let n = s.steps_per_cycle;
        let last = cycles.last().unwrap();
        let cycle = &steps[3 * n..];
        // the burn (700°–750°, valves shut) leaves e^−a of the fresh charge it started with:
        // its hazard ẋ_b/(1 − x_b) integrates to a (to RK4's quadrature: measured 3.6e-6)
        let (start, end) = (steps[2 * n + 1399], steps[3 * n + 59]);
        assert!((start.cycle_angle - 700f64.to_radians()).abs() < 1e-9);
        let unburned = (1.0 - start.burned_fraction) * (-5.0f64).exp();
        assert!(
            ((1.0 - end.burned_fraction) / unburned - 1.0).abs() < 1e-5,
            "{start:?} {end:?}"
        );
        // the step ending at 360°: exhaust just closed, intake about to open
        let at_opening = cycle[n / 2 - 1];
        assert!((at_opening.cycle_angle - 2.0 * PI).abs() < 1e-9);
        let intake = &cycle[n / 2..3 * n / 4];
        let reversed = intake.iter().take_while(|st| st.intake_flow < 0.0).count();
        assert_eq!(reversed > 0, backflow, "{reversed}");
        // after the push-back the flow runs one way only, to the valve's closing
        assert!(intake[reversed..].iter().all(|st| st.intake_flow >= 0.0));
        let expected = at_opening.mass * at_opening.burned_fraction / last.trapped_mass;
        assert!(
            (last.residual_fraction / expected - 1.0).abs() < 1e-8,
            "{} {expected}",
            last.residual_fraction
        );
        last.residual_fraction
    };
    let low = residual(2.0e5, 1.0e5, false);
    let high = residual(2.0e5, 1.25e5, false);
    let throttled = residual(0.5e5, 1.0e5, true);
    assert!(low > 0.01 && low < 0.2, "{low}");
    assert!(high > low * 1.1, "{low} {high}");
    assert!(throttled > 2.0 * low, "{low} {throttled}");
    // a motored engine has none
    let (cycles, _) = run(&v, &settings(3000.0, 1e5, 1e5), 2);
    assert_eq!(cycles[1].residual_fraction, 0.0);
}

/// The exhaust temperature by trapezoids over the recorded steps of the last of `cycles`
/// cycles: the exhaust flow's mass, burned mass and enthalpy (the cylinder's gas going out,
/// the exhaust's at its state coming back, burned when `burned_back`), and the temperature of
/// their mean enthalpy at their mean burned fraction.
fn exhaust_temperature_by_trapezoids(
    charge: &Charge,
    settings: &MotoredSettings,
    steps: &[MotoredStep],
    cycles: usize,
    burned_back: f64,
) -> f64 {
    let n = settings.steps_per_cycle;
    let dt = 4.0 * PI / settings.speed / n as f64;
    let flows = |st: &MotoredStep| {
        let m = st.exhaust_flow;
        if m < 0.0 {
            let gas = charge.at(st.burned_fraction);
            (m, m * st.burned_fraction, m * gas.enthalpy(st.temperature))
        } else {
            let gas = charge.at(burned_back);
            (
                m,
                m * burned_back,
                m * gas.enthalpy(settings.exhaust.temperature),
            )
        }
    };
    let last = &steps[(cycles - 1) * n - 1..cycles * n];
    let (mut mass, mut burned, mut enthalpy) = (0.0, 0.0, 0.0);
    for pair in last.windows(2) {
        let (a, b) = (flows(&pair[0]), flows(&pair[1]));
        mass -= 0.5 * dt * (a.0 + b.0);
        burned -= 0.5 * dt * (a.1 + b.1);
        enthalpy -= 0.5 * dt * (a.2 + b.2);
    }
    charge
        .at(burned / mass)
        .temperature_from_enthalpy(enthalpy / mass, 1000.0)
}

/// The exhausted gas's temperature (`CycleSummary::exhaust_temperature`, integrated with the
/// state) against the exhaust flow's mass, burned mass and enthalpy summed by trapezoids over
/// the recorded steps: the fired cylinder with walls, throttled, through valves that overlap
/// (so gas comes back from the exhaust too), converging as h² (a quarter of the difference at twice the
/// steps); between the exhaust's 900 K back-flow and the cycle's hottest gas, and hotter at
/// full load than throttled.
#[test]
fn the_exhaust_temperature_is_the_exhausted_gas_mean_enthalpy() {
    // 40° of overlap about TDC
    let v = SineValves {
        intake: (340f64.to_radians(), 580f64.to_radians()),
        exhaust: (140f64.to_radians(), 380f64.to_radians()),
        area: 4e-4,
        square: false,
    };
    let fired = |manifold: f64, steps: usize| {
        let mut s = settings(3000.0, manifold, 1.05e5);
        s.steps_per_cycle = steps;
        s.exhaust.temperature = 900.0;
        s.wall_heat = Some(WallHeat {
            wall_temperature: 450.0,
        });
        s.combustion = Some(gasoline(700f64.to_radians(), 50f64.to_radians()));
        s
    };
    let mut differences = Vec::new();
    for steps in [720, 1440] {
        let s = fired(0.6e5, steps);
        let (cycles, records) = run(&v, &s, 4);
        let charge = Charge::new(&GasModel::nasa_air(), &s.combustion.unwrap().products).unwrap();
        let by_hand = exhaust_temperature_by_trapezoids(&charge, &s, &records, 4, 1.0);
        let model = cycles[3].exhaust_temperature;
        // gas did come back from the exhaust in the overlap
        assert!(records[3 * steps..].iter().any(|st| st.exhaust_flow > 0.0));
        // between the exhaust's back-flow and the cycle's hottest gas
        let hottest = records[3 * steps..]
            .iter()
            .map(|st| st.temperature)
            .fold(0.0, f64::max);
        assert!(model > 900.0 && model < hottest, "{model} {hottest}");
        differences.push((model - by_hand).abs());
    }
    // measured 1.4e-2 K at 720 steps, 5.7e-4 K at 1440
    assert!(differences[1] < 2e-3, "{differences:?} K");
    assert!(differences[1] < 0.25 * differences[0], "{differences:?}");
    let (throttled, _) = run(&v, &fired(0.6e5, 720), 4);
    let (open, _) = run(&v, &fired(1e5, 720), 4);
    // the throttled charge, diluted by more residual, burns cooler: 1287 K against 1298 K
    assert!(open[3].exhaust_temperature > throttled[3].exhaust_temperature);
}

/// The exhaust temperature against the cycle's first law: a motored adiabatic cylinder,
/// boosted and its intake closing at BDC so that nothing flows back into the intake, in its
/// periodic state passes out through its exhaust what it took in, H_in = m_in·h(T_in), less
/// the work it did: m_ex·h(T_ex) = H_in − W (ΔU over the cycle ~1e-7 of it; measured 2e-4 K
/// apart). Boosted, the cylinder does work on the piston, so the air leaves colder than the
/// intake's 300 K.
#[test]
fn the_exhaust_temperature_closes_the_motored_cycle() {
    // 20° of overlap after TDC, so that the exhaust still open keeps the cylinder from being
    // compressed above the intake before it opens
    let v = SineValves {
        intake: (360f64.to_radians(), 540f64.to_radians()),
        exhaust: (180f64.to_radians(), 380f64.to_radians()),
        area: 4e-4,
        square: false,
    };
    let s = settings(3000.0, 2.0e5, 1.0e5);
    let (cycles, records) = run(&v, &s, 6);
    let last = &cycles[5];
    assert!(records[5 * 1440..].iter().all(|st| st.intake_flow >= 0.0));
    let air = GasModel::nasa_air();
    let work = last.imep_net * mechanism().swept_volume();
    let out = (last.inducted_mass * air.enthalpy(300.0) - work) / last.exhausted_mass;
    let by_first_law = air.temperature_from_enthalpy(out, 300.0);
    assert!(
        (last.exhaust_temperature - by_first_law).abs() < 1e-3,
        "{} vs {by_first_law}",
        last.exhaust_temperature
    );
    // the boosted cylinder is an air motor: it did work on the piston and let the air out
    // colder than it came (289.2 K)
    assert!(
        last.imep_net > 0.0 && last.exhaust_temperature < 295.0,
        "{last:?}"
    );
}

mod random_engines {
    use super::*;
    use proptest::prelude::*;

    const REGRESSIONS: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../proptest-regressions/analytic-engine-cycles.txt"
    );

    proptest! {
        #![proptest_config(common::config(24, REGRESSIONS))]

        /// Over the whole space of geometries, fired (its burn fixed or following the mixture)
        /// or motored, throttled or boosted, at
        /// mean piston speeds of 3–20 m/s, with valves sized to the bore, on any grid from
        /// 72 to 720 steps a cycle at any tolerance from 1e-6 to 1e-3: the cycle either runs
        /// or refuses its settings in an error (never a panic or a NaN), and every cycle that
        /// runs closes its mass balance to rounding and its energy balance within a few times
        /// the error control's tolerance, with a positive trapped mass and a residual
        /// fraction in [0, 1].
        #[test]
        fn any_engine_closes_its_balances(
            g in common::geometry(),
            piston_speed in 3.0f64..20.0,
            manifold in 0.3e5f64..1.5e5,
            fired in any::<bool>(),
            flame in any::<bool>(),
            walls in any::<bool>(),
            grid in prop::sample::select(vec![72usize, 144, 360, 720]),
            tolerance_exponent in -6.0f64..-3.0,
        ) {
            let m = common::mechanism(g);
            let rpm = piston_speed * 30.0 / (2.0 * m.stroke());
            let v = SineValves::for_bore(g.bore);
            let mut s = settings(rpm, manifold, 1.05e5);
            s.steps_per_cycle = grid;
            s.tolerance = 10f64.powf(tolerance_exponent);
            s.exhaust.temperature = 900.0;
            if fired {
                let mut c = gasoline(700f64.to_radians(), 50f64.to_radians());
                if flame {
                    // the burn following the mixture: it burns or misfires, either balanced
                    c.flame_speed = Some(FlameSpeedScaling {
                        fuel: FlameSpeedFuel::GASOLINE,
                        reference: FlameSpeedScaling::FULL_LOAD,
                        ignition_delay: 5f64.to_radians(),
                        equivalence_ratio: 1.0,
                    });
                }
                s.combustion = Some(c);
            }
            if walls {
                s.wall_heat = Some(WallHeat { wall_temperature: 450.0 });
            }
            match motored_cycles(&GasModel::nasa_air(), &m, &v, &s, 3, |_| {}) {
                Err(e) => {
                    // a refusal names what and why; it must not come from a valid engine's
                    // ordinary cycle, which is all this strategy makes
                    prop_assert!(false, "refused: {e}");
                }
                Ok(cycles) => {
                    for c in &cycles {
                        prop_assert!(c.mass_balance < 1e-12, "{c:?}");
                        // the cycle adds up its sub-steps' local errors: measured up to 2.5
                        // times the tolerance over 1000 random engines
                        prop_assert!(c.energy_balance < 5.0 * s.tolerance, "{c:?}");
                        prop_assert!(c.trapped_mass > 0.0, "{c:?}");
                        prop_assert!((0.0..=1.0).contains(&c.residual_fraction), "{c:?}");
                        prop_assert!(c.imep_net.is_finite() && c.peak_pressure.is_finite());
                        // the exhausted gas has a temperature wherever gas left
                        prop_assert!(
                            c.exhausted_mass <= 0.0
                                || (c.exhaust_temperature.is_finite()
                                    && c.exhaust_temperature > 0.0),
                            "{c:?}"
                        );
                        if fired {
                            // a burn, or with the flame speed possibly a misfire, ending by
                            // the expansion's BDC (sparked 25° before TDC)
                            let burn = c.ignition_delay + c.burn_duration;
                            prop_assert!(
                                (c.burn_duration > 0.0 && burn <= 205f64.to_radians() + 1e-9)
                                    || (flame && c.burn_duration.is_nan()),
                                "{c:?}"
                            );
                        }
                    }
                }
            }
        }
    }

    proptest! {
        #![proptest_config(common::config(12, REGRESSIONS))]

        /// Over the whole space of geometries, speeds, throttles from choked to wide open for
        /// one to eight cylinders, fired at a fixed spark or at MBT, or motored: the operating
        /// point's search returns a pressure where the throttle's flow crosses the cylinders'
        /// draw within its 0.5 Pa, the crossing checked by runs of the cycles either side of
        /// it, 1 Pa away; and MBT is the vertex of the parabola through the IMEP there and
        /// 0.5° either side (where the search's range leaves room). Held at a tolerance of
        /// 1e-9: the IMEP's integration error must stay far below its drop 0.5° from MBT, which
        /// on a small fast engine is a few 1e-5 of it (see
        /// `a_flat_mbt_is_found_on_a_small_fast_engine`); the draw's, far below a pascal's
        /// change of it (≥ 1e-5 of it).
        #[test]
        fn any_operating_point_balances_its_throttle(
            g in common::geometry(),
            piston_speed in 3.0f64..20.0,
            throttle_exponent in -2.7f64..0.0,
            cylinders in 1usize..=8,
            fired in any::<bool>(),
            mbt in any::<bool>(),
        ) {
            operating_point_balances_its_throttle(g, piston_speed, throttle_exponent, cylinders, fired, mbt)?;
        }
    }

    fn operating_point_balances_its_throttle(
        g: CrankGeometry,
        piston_speed: f64,
        throttle_exponent: f64,
        cylinders: usize,
        fired: bool,
        mbt: bool,
    ) -> Result<(), TestCaseError> {
        let m = common::mechanism(g);
        let rpm = piston_speed * 30.0 / (2.0 * m.stroke());
        let v = SineValves::for_bore(g.bore);
        let mut s = settings(rpm, 1e5, 1.05e5);
        s.steps_per_cycle = 144;
        s.tolerance = 1e-9;
        s.exhaust.temperature = 900.0;
        if fired {
            s.combustion = Some(gasoline(700f64.to_radians(), 50f64.to_radians()));
        }
        let ambient = Reservoir {
            pressure: 1e5,
            temperature: 300.0,
        };
        let area = 10f64.powf(throttle_exponent) * g.bore * g.bore;
        let range = (0.0, 60f64.to_radians());
        let searched = fired && mbt;
        let point = steady_operating_point(
            &GasModel::nasa_air(),
            &m,
            &v,
            &s,
            area,
            ambient,
            cylinders,
            3,
            searched.then_some(range),
        );
        prop_assert!(point.is_ok(), "{point:?}");
        let point = point.unwrap();
        let p = point.manifold_pressure;
        prop_assert!(p > 1e2 && p < 1e5, "{point:?}");
        // the throttle's flow less the draw, from runs of the cycles the test makes
        let mut at_point = s;
        if let Some(c) = s.combustion {
            at_point.combustion = Some(c.started_before_tdc(point.spark_before_tdc));
        }
        let run = |p: f64, s: &MotoredSettings| {
            let mut s = *s;
            s.manifold = Reservoir {
                pressure: p,
                temperature: 300.0,
            };
            *motored_cycles(&GasModel::nasa_air(), &m, &v, &s, 3, |_| {})
                .unwrap()
                .last()
                .unwrap()
        };
        let excess = |p: f64| {
            let port = Port {
                effective_area: area,
                reservoir: ambient,
            };
            port_flow(&GasModel::nasa_air(), 300.0, p, &port).unwrap()
                - cylinders as f64 * run(p, &at_point).inducted_mass * s.speed / (4.0 * PI)
        };
        let (below, above) = (excess(p - 1.0), excess((p + 1.0).min(1e5)));
        prop_assert!(below >= 0.0 && above <= 0.0, "{below} {above} at {point:?}");
        if searched
            && point.spark_before_tdc > 1f64.to_radians()
            && point.spark_before_tdc < range.1 - 1f64.to_radians()
        {
            let imep = |before_tdc: f64| {
                let mut s = at_point;
                s.combustion = s.combustion.map(|c| c.started_before_tdc(before_tdc));
                run(p, &s).imep_net
            };
            // the parabola through the spark and 0.5° either side: its vertex, MBT as
            // the test finds it, within the search's 0.05° and as much again for the
            // curve's skew (its vertex from 1° either side moved by up to 0.023°)
            let (best, step) = (point.cycle.imep_net, 0.5f64.to_radians());
            let x = point.spark_before_tdc;
            let (earlier, later) = (imep(x + step), imep(x - step));
            prop_assert!(earlier < best && later < best, "{earlier} {later} {best}");
            let vertex = step * (earlier - later) / (2.0 * (2.0 * best - earlier - later));
            prop_assert!(
                vertex.abs() < 0.1f64.to_radians(),
                "MBT {}°, the parabola's {}° from it",
                x.to_degrees(),
                vertex.to_degrees()
            );
        }
        Ok(())
    }

    /// A regression, found by the property at a tolerance of 1e-7 (2026-12-21): on a 10 mm
    /// bore at 24 000 rpm, throttled to 27 kPa, the IMEP falls only 7 Pa of its 151 kPa
    /// 0.5° from MBT, and its integration error at 1e-7 was 5 Pa (3.5e-5; 0.07 Pa at 1e-9),
    /// so the parabola through ±0.5° put its vertex 0.11° from the search's MBT while a
    /// 0.02° scan of the same runs peaked where the search did (to 0.0002°): it measured the
    /// runs' noise, not the search. At 1e-9 the vertex is 0.003° from it.
    #[test]
    fn a_flat_mbt_is_found_on_a_small_fast_engine() {
        let g = CrankGeometry {
            crank_radius: 0.005,
            rod_length: 0.02777781420479869,
            crank_offset: -0.0,
            pin_offset: -0.0005359084160203192,
            bore: 0.01,
            compression_ratio: 6.3702182923053305,
            rod_cg_from_big_end: 0.0,
        };
        operating_point_balances_its_throttle(
            g,
            16.062402744087596,
            -2.552980102470339,
            2,
            true,
            true,
        )
        .unwrap();
    }
}

/// The walls' heat at every step is Woschni's, Q̇ = h·A·(T_w − T) with
/// h = 3.26·B^−0.2·p^0.8·T^−0.55·w^0.8 (p in kPa) written out here, its velocity
/// w = C₁·S̄_p + C₂·(V_s·T_r/(p_r·V_r))·max(p − p_r·(V_r/V)^γ(T_r), 0) taken by the valves:
/// C₁ = 6.18 and no C₂ term while a valve is open; C₁ = 2.28 and C₂ = 3.24e-3 with the state at
/// the last intake closing while both are shut; C₁ = 2.28 alone in a cylinder whose valves never
/// open (it has no intake closing). The heat the run integrates over each step against the
/// trapezoid of that rate at the records, whose error over a step is third order in it:
/// measured 6.2e-5 and 5.5e-5 of the largest step's heat at 1440 steps a cycle, held to 2e-4,
/// and 8 times less at 2880, held to 4 times. (6.18 for 2.28 alone would be 2.2 times the
/// heat.) The test valves' events all fall on steps' ends, and a step that starts or ends at
/// one is checked with the valves as they are within it, its side of the event. A regression:
/// until 2026-12-25 the run's rates at a sub-step's ends took the valves as they were at the
/// instant, where the area is 0 or, as rounding puts the angle, 5e-33 m², so every step at
/// an event took the wrong side's velocity in its first or last stage: 9% too little heat in
/// the steps after the exhaust's opening at 180°, either side of 360° (where the exhaust
/// closes as the intake opens, both areas 0) and before the intake's closing at 540°, or 20%
/// too much after it, where rounding left it open: 2.5e-2 of the largest step's heat, first
/// order in the step (half at 2880).
#[test]
fn the_walls_heat_is_woschnis_with_the_valves_velocity() {
    use vengine_analytic::sies::Valvetrain;
    let m = mechanism();
    let gas = GasModel::nasa_air();
    let bore = common::appendix_a_geometry().bore;
    let wall = 450.0;
    let check = |v: &SineValves, steps: usize| {
        let mut s = settings(3000.0, 1e5, 1e5);
        s.steps_per_cycle = steps;
        s.wall_heat = Some(WallHeat {
            wall_temperature: wall,
        });
        let n = s.steps_per_cycle;
        let omega = s.speed;
        let dt = 4.0 * PI / n as f64 / omega;
        let mean_piston_speed = m.stroke() * omega / PI;
        let (_, records) = run(v, &s, 3);
        let open = |angle: f64| {
            let (intake, exhaust) = v.areas(angle, omega);
            intake > 0.0 || exhaust > 0.0
        };
        // the state at intake closing (540°, on a step's end), as (p, V, T)
        let closing = |cycle: usize| {
            let r = &records[cycle * n + n * 3 / 4 - 1];
            assert!((r.cycle_angle - v.intake.1).abs() < 1e-9);
            (r.pressure, r.volume, r.temperature)
        };
        // the rate at record k with the valves as they are at `within`, the middle of the step
        // it ends or starts: at an event on a step's end, the side of it that step is on
        let rate = |k: usize, within: f64| {
            let r = &records[k];
            let mut velocity = if open(within) { 6.18 } else { 2.28 } * mean_piston_speed;
            if v.area > 0.0 && !open(within) {
                // the closing this cycle's at 540° or the last cycle's
                let cycle = if within >= v.intake.1 {
                    r.cycle
                } else {
                    r.cycle - 1
                };
                let (p_r, v_r, t_r) = closing(cycle);
                let motored = p_r * (v_r / r.volume).powf(gas.gamma(t_r));
                velocity += 3.24e-3 * m.swept_volume() * t_r / (p_r * v_r)
                    * (r.pressure - motored).max(0.0);
            }
            let h = 3.26
                * bore.powf(-0.2)
                * (r.pressure / 1e3).powf(0.8)
                * r.temperature.powf(-0.55)
                * velocity.powf(0.8);
            h * m.evaluate(r.cycle_angle, omega, 0.0).area * (wall - r.temperature)
        };
        // every step of the last two cycles but the first of each (the heat restarts there),
        // the steps that start or end at a valve's event among them
        let (mut worst, mut scale) = (0.0f64, 0.0f64);
        for k in n + 1..3 * n {
            let (a, b) = (&records[k - 1], &records[k]);
            if b.cycle != a.cycle {
                continue;
            }
            let middle = a.cycle_angle + 2.0 * PI / n as f64;
            let by_trapezoid = 0.5 * (rate(k - 1, middle) + rate(k, middle)) * dt;
            worst = worst.max((b.heat - a.heat - by_trapezoid).abs());
            scale = scale.max(by_trapezoid.abs());
        }
        (worst, scale)
    };
    for v in [valves(0.0), valves(4e-4)] {
        let (coarse, scale) = check(&v, 1440);
        let (fine, _) = check(&v, 2880);
        let area = v.area;
        assert!(coarse < 2e-4 * scale, "{area}: {coarse} of {scale}");
        assert!(fine < 0.25 * coarse, "{area}: {coarse} then {fine}");
    }
}
