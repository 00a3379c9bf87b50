//! The zero-dimensional control volume against results that do not come from its equations: the
//! exact variable-cp isentrope (the entropy function), the energy balance of filling, the
//! isentropic expansion of the gas left in an emptying vessel, the closed-form choked flow.

mod common;

use std::f64::consts::PI;
use vengine_analytic::*;

/// Compression in a closed cylinder of the Appendix A engine from BDC to TDC at 3000 rpm:
/// (largest relative temperature error against the exact isentrope, largest relative
/// pressure error against p₀·(V₀/V)·T/T₀), for `steps` Runge–Kutta steps.
fn closed_compression(gas: &GasModel, steps: usize) -> (f64, f64) {
    let m = Mechanism::new(common::appendix_a_geometry()).unwrap();
    let omega = rpm_to_rad_s(3000.0);
    let theta0 = -PI;
    let duration = PI / omega;
    let dt = duration / steps as f64;
    let volume = |t: f64| {
        let s = m.evaluate(theta0 + omega * t, omega, 0.0);
        (s.volume, s.volume_rate)
    };
    let (v0, _) = volume(0.0);
    let (p0, t0) = (1e5, 320.0);
    let mut state = GasState::at_pressure(gas, v0, p0, t0);
    let mass = state.mass;
    let (mut worst_t, mut worst_p) = (0.0f64, 0.0f64);
    for k in 0..steps {
        state = gas_exchange_step(
            gas,
            &state,
            k as f64 * dt,
            dt,
            volume,
            |_, _, _| {},
            |_, _| 0.0,
        )
        .unwrap();
        let (v, _) = volume((k + 1) as f64 * dt);
        let exact = gas.isentropic_temperature(t0, v0 / v);
        worst_t = worst_t.max((state.temperature / exact - 1.0).abs());
        let p = state.pressure(gas, v);
        worst_p = worst_p.max((p / (p0 * v0 / v * state.temperature / t0) - 1.0).abs());
        assert_eq!(state.mass, mass, "a closed cylinder keeps its mass");
    }
    (worst_t, worst_p)
}

/// With the valves shut the first law is the isentrope: for every property model the
/// integrated temperature follows s°(T) − R·ln T = s°(T₀) − R·ln T₀ + R·ln(V₀/V) (solved by
/// Newton on the entropy function, not integrated), with RK4's fourth-order error: 16× smaller
/// for twice the steps.
#[test]
fn a_closed_cylinder_follows_the_exact_isentrope() {
    for gas in [
        GasModel::constant_air(),
        GasModel::Thesis,
        GasModel::nasa_air(),
    ] {
        let (coarse, p_coarse) = closed_compression(&gas, 180);
        let (fine, p_fine) = closed_compression(&gas, 360);
        assert!(fine < 1e-9, "{gas:?}: {fine:e}");
        assert!(
            (coarse / fine) > 12.0 && (coarse / fine) < 20.0,
            "{gas:?}: {coarse:e} → {fine:e} is not fourth order"
        );
        // the gas law itself is exact at every step
        assert!(
            p_coarse < 1e-14 && p_fine < 1e-14,
            "{p_coarse:e} {p_fine:e}"
        );
    }
    // and the textbook limit: constant k = 1.4 to TDC gives T₀·r^0.4 over the true volume ratio
    let m = Mechanism::new(common::appendix_a_geometry()).unwrap();
    let r = m.evaluate(-PI, 1.0, 0.0).volume / m.evaluate(0.0, 1.0, 0.0).volume;
    let t = GasModel::constant_air().isentropic_temperature(320.0, r);
    assert!((t / (320.0 * r.powf(0.4)) - 1.0).abs() < 1e-12);
}

/// Fills a litre from `start` out of `reservoir` through 20 mm² for `duration` (s) in steps of
/// `dt`: (largest error of the energy balance m·u(T) = m₀·u(T₀) + (m − m₀)·h(T_res), as a
/// fraction of m·c_v·T, while the vessel is below 99% of the reservoir's pressure, the final
/// state, the last state below 99%). Closer in, the
/// flow's √(1 − p/p_res) law makes Runge–Kutta stages overshoot the reservoir's pressure and
/// flow back out at the vessel's enthalpy, which the balance (inflow only) does not count.
fn fill(
    gas: &GasModel,
    start: GasState,
    reservoir: Reservoir,
    dt: f64,
    duration: f64,
) -> (f64, GasState, GasState) {
    let volume = 1e-3;
    let u0 = start.mass * gas.internal_energy(start.temperature);
    let h_res = gas.enthalpy(reservoir.temperature);
    let mut s = start;
    let mut last_below = start;
    let mut worst: f64 = 0.0;
    for k in 0..(duration / dt).round() as usize {
        s = gas_exchange_step(
            gas,
            &s,
            k as f64 * dt,
            dt,
            |_| (volume, 0.0),
            |_, _, ports| {
                ports.push(Port {
                    effective_area: 2e-5,
                    reservoir,
                })
            },
            |_, _| 0.0,
        )
        .unwrap();
        if s.pressure(gas, volume) < 0.99 * reservoir.pressure {
            last_below = s;
            let balance = u0 + (s.mass - start.mass) * h_res;
            let energy = s.mass * gas.internal_energy(s.temperature);
            // as a temperature error relative to T (u's zero is the data's reference, so the
            // energies themselves pass through zero)
            let t = s.temperature;
            worst = worst.max((energy - balance).abs() / (s.mass * gas.cv(t) * t));
        }
    }
    (worst, s, last_below)
}

/// Filling an adiabatic rigid vessel from a reservoir: whatever the flow law, the energy in
/// the vessel is what it had plus the reservoir's enthalpy per kilogram let in,
/// m·u(T) = m₀·u(T₀) + (m − m₀)·h(T_res), at every instant, to RK4's error; the filling stops at the reservoir's pressure, hotter than the reservoir
/// (T → γ·T_res from vacuum with constant properties).
#[test]
fn filling_a_vessel_closes_the_energy_balance() {
    let gas = GasModel::nasa_air();
    let reservoir = Reservoir {
        pressure: 1e5,
        temperature: 350.0,
    };
    let start = GasState::at_pressure(&gas, 1e-3, 5e3, 300.0);
    let (coarse, _, _) = fill(&gas, start, reservoir, 2e-4, 0.4);
    let (fine, s, _) = fill(&gas, start, reservoir, 1e-4, 0.4);
    // RK4's fourth-order error: 16× smaller at half the step
    assert!(
        fine < 1e-12 && coarse / fine > 10.0,
        "energy balance {coarse:e} → {fine:e}"
    );
    let p = s.pressure(&gas, 1e-3);
    assert!(
        (p / reservoir.pressure - 1.0).abs() < 1e-6,
        "ends at {p} Pa"
    );
    assert!(
        s.temperature > 1.3 * reservoir.temperature,
        "{} K",
        s.temperature
    );
    // with constant properties the balance is the textbook mixing rule: from x = m₀/m of the
    // gas at T₀, T = x·T₀ + (1 − x)·γ·T_res (γ·T_res from vacuum)
    let air = GasModel::constant_air();
    let start = GasState::at_pressure(&air, 1e-3, 1e3, 300.0);
    let (_, _, s) = fill(&air, start, reservoir, 1e-4, 0.4);
    let x = start.mass / s.mass;
    let expected = x * 300.0 + (1.0 - x) * 1.4 * 350.0;
    assert!(
        (s.temperature / expected - 1.0).abs() < 1e-9,
        "{} vs {expected}",
        s.temperature
    );
    assert!(x < 0.03, "nearly from vacuum: {x}");
}

/// Emptying an adiabatic vessel: the gas that stays behind has expanded reversibly, so
/// s°(T) − R·ln p stays at its start while the outflow runs choked, then subsonic (checked down
/// to 1% above the outside pressure, where the stages start to overshoot, as in filling).
#[test]
fn the_gas_left_in_an_emptying_vessel_follows_its_isentrope() {
    let gas = GasModel::nasa_air();
    let volume = 2e-3;
    let outside = Reservoir {
        pressure: 1e5,
        temperature: 300.0,
    };
    let start = GasState::at_pressure(&gas, volume, 8e5, 900.0);
    let entropy = |s: &GasState| {
        gas.entropy_function(s.temperature) - gas.gas_constant() * s.pressure(&gas, volume).ln()
    };
    let s0 = entropy(&start);
    let mut s = start;
    let dt = 5e-5;
    let mut worst: f64 = 0.0;
    for k in 0..2000 {
        s = gas_exchange_step(
            &gas,
            &s,
            k as f64 * dt,
            dt,
            |_| (volume, 0.0),
            |_, _, ports| {
                ports.push(Port {
                    effective_area: 2e-4,
                    reservoir: outside,
                })
            },
            |_, _| 0.0,
        )
        .unwrap();
        if s.pressure(&gas, volume) > 1.01 * outside.pressure {
            worst = worst.max((entropy(&s) - s0).abs() / gas.gas_constant());
        }
    }
    assert!(worst < 1e-9, "entropy drift {worst:e} R");
    let p = s.pressure(&gas, volume);
    assert!((p / outside.pressure - 1.0).abs() < 1e-3, "ends at {p} Pa");
    assert!(s.temperature < 600.0, "{} K", s.temperature);
}

/// Into a near-vacuum the inflow is choked: ṁ = C_D·A·p₀/√(R·T₀)·√γ·(2/(γ+1))^((γ+1)/(2(γ−1)))
/// with γ of the reservoir gas, and it carries the reservoir's enthalpy.
#[test]
fn a_choked_inflow_is_the_closed_form() {
    let gas = GasModel::nasa_air();
    let reservoir = Reservoir {
        pressure: 2e5,
        temperature: 400.0,
    };
    let s = GasState::at_pressure(&gas, 1e-3, 1e3, 300.0);
    let area = 3e-6;
    let r = gas_exchange_rates(
        &gas,
        &s,
        1e-3,
        0.0,
        &[Port {
            effective_area: area,
            reservoir,
        }],
        0.0,
    )
    .unwrap();
    let g = gas.gamma(400.0);
    let choked = area * 2e5 / (gas.gas_constant() * 400.0).sqrt()
        * g.sqrt()
        * (2.0 / (g + 1.0)).powf((g + 1.0) / (2.0 * (g - 1.0)));
    assert!(
        (r.mass / choked - 1.0).abs() < 1e-12,
        "{} vs {choked}",
        r.mass
    );
    assert!((r.enthalpy_flow / (r.mass * gas.enthalpy(400.0)) - 1.0).abs() < 1e-12);
    // a closed port and a rigid volume change nothing
    let still = gas_exchange_rates(
        &gas,
        &s,
        1e-3,
        0.0,
        &[Port {
            effective_area: 0.0,
            reservoir,
        }],
        0.0,
    )
    .unwrap();
    assert_eq!((still.mass, still.temperature), (0.0, 0.0));
}

#[test]
fn impossible_states_and_ports_are_refused() {
    let gas = GasModel::nasa_air();
    let s = GasState {
        mass: 1e-3,
        temperature: 300.0,
    };
    let port = |area: f64, p: f64, t: f64| Port {
        effective_area: area,
        reservoir: Reservoir {
            pressure: p,
            temperature: t,
        },
    };
    let name = |e: AnalyticError| match e {
        AnalyticError::NotFinite { parameter, .. }
        | AnalyticError::OutOfRange { parameter, .. } => parameter,
        other => panic!("{other}"),
    };
    let rates =
        |s: &GasState, v: f64, ports: &[Port]| gas_exchange_rates(&gas, s, v, 0.0, ports, 0.0);
    assert_eq!(name(rates(&s, 0.0, &[]).unwrap_err()), "volume");
    assert_eq!(
        name(rates(&GasState { mass: -1.0, ..s }, 1e-3, &[]).unwrap_err()),
        "mass"
    );
    assert_eq!(
        name(
            rates(
                &GasState {
                    temperature: f64::NAN,
                    ..s
                },
                1e-3,
                &[]
            )
            .unwrap_err()
        ),
        "temperature"
    );
    // the bounds themselves: no gas, or gas at absolute zero, has no state to balance
    assert_eq!(
        name(rates(&GasState { mass: 0.0, ..s }, 1e-3, &[]).unwrap_err()),
        "mass"
    );
    assert_eq!(
        name(
            rates(
                &GasState {
                    temperature: 0.0,
                    ..s
                },
                1e-3,
                &[]
            )
            .unwrap_err()
        ),
        "temperature"
    );
    assert_eq!(
        name(rates(&s, 1e-3, &[port(-1e-6, 1e5, 300.0)]).unwrap_err()),
        "effective_area"
    );
    assert_eq!(
        name(rates(&s, 1e-3, &[port(1e-6, 0.0, 300.0)]).unwrap_err()),
        "reservoir_pressure"
    );
    assert_eq!(
        name(rates(&s, 1e-3, &[port(1e-6, 1e5, -5.0)]).unwrap_err()),
        "reservoir_temperature"
    );
    // a step so long that the vessel would empty past zero is refused, not returned
    let err = gas_exchange_step(
        &gas,
        &s,
        0.0,
        10.0,
        |_| (1e-3, 0.0),
        |_, _, ports| ports.push(port(1e-4, 1e3, 300.0)),
        |_, _| 0.0,
    )
    .unwrap_err();
    assert!(err.to_string().contains("step is too long"), "{err}");
}
