//! The engine breathing through its throttle: an intake manifold as a filling–emptying control
//! volume (the thesis' Eq. 2.1, here a full first-law volume with variable properties) fed
//! from the ambient through the throttle and drawn on by every cylinder through its intake
//! valves, each cylinder a control volume of [`gas_exchange_rates`] exhausting into a fixed
//! back pressure. Motored (no fuel, no combustion, no wall heat), at constant speed.
//!
//! Every flow between two volumes is one orifice flow, computed once from either side with
//! the upstream gas's state: the manifold loses exactly what a cylinder gains, and the gas
//! that crosses carries the enthalpy of the side it leaves.

use crate::engine::Engine;
use crate::error::AnalyticError;
use crate::gas_exchange::{
    check_reservoirs, check_steps_per_cycle, first_law, port_flow, GasState, Port, Reservoir,
};
use crate::sies::Valvetrain;
use crate::thermo::GasModel;
use std::f64::consts::PI;

/// out = y + h·k, element by element.
fn along(out: &mut [f64], y: &[f64], h: f64, k: &[f64]) {
    for ((o, y), k) in out.iter_mut().zip(y).zip(k) {
        *o = y + h * k;
    }
}

/// How the engine breathes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BreathingSettings {
    /// Crank speed ω (rad/s), > 0.
    pub speed: f64,
    /// The ambient state upstream of the throttle.
    pub ambient: Reservoir,
    /// The throttle's effective flow area C_D·A_th (m²), > 0 (the throttle held still).
    pub throttle_area: f64,
    /// Intake manifold volume (m³), > 0.
    pub manifold_volume: f64,
    /// The exhaust's state (back pressure and temperature).
    pub exhaust: Reservoir,
    /// Discharge coefficient of the valves, (0, 1].
    pub discharge_coefficient: f64,
    /// Runge–Kutta steps per 720° cycle, a multiple of 4 and at least 360.
    pub steps_per_cycle: usize,
}

/// One cycle of the breathing engine.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BreathingCycle {
    /// Cycle number (0-based).
    pub cycle: usize,
    /// Mean manifold pressure over the cycle, the MAP (Pa).
    pub manifold_pressure: f64,
    /// Lowest and highest manifold pressure in the cycle (Pa).
    pub manifold_pressure_range: (f64, f64),
    /// Mass in through the throttle over the cycle (kg).
    pub throttle_mass: f64,
    /// Net mass into each cylinder through its intake valves over the cycle (kg).
    pub inducted_mass: Vec<f64>,
    /// Σ inducted over the ambient density times the engine's swept volume.
    pub volumetric_efficiency: f64,
    /// The manifold's mass change minus (throttle in − cylinders' draw), over its mass: a check,
    /// rounding.
    pub manifold_mass_balance: f64,
}

/// Runs `cycles` cycles of `engine` (its mechanism and phases) breathing through `valves`
/// under `settings`, with `gas` throughout. The manifold starts at the ambient state, every
/// cylinder at the exhaust state in its volume at θ = 0. `record(cycle, step, manifold
/// pressure (Pa))` is called after each step.
pub fn breathe(
    gas: &GasModel,
    engine: &Engine,
    valves: &dyn Valvetrain,
    settings: &BreathingSettings,
    cycles: usize,
    mut record: impl FnMut(usize, usize, f64),
) -> Result<Vec<BreathingCycle>, AnalyticError> {
    let bad = |parameter: &'static str, value: f64, reason: &str| AnalyticError::OutOfRange {
        parameter,
        value,
        reason: reason.to_string(),
    };
    let s = settings;
    for (parameter, value) in [
        ("speed", s.speed),
        ("throttle_area", s.throttle_area),
        ("manifold_volume", s.manifold_volume),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(bad(parameter, value, "must be positive and finite"));
        }
    }
    if !(s.discharge_coefficient > 0.0 && s.discharge_coefficient <= 1.0) {
        return Err(bad(
            "discharge_coefficient",
            s.discharge_coefficient,
            "must be in (0, 1]",
        ));
    }
    check_steps_per_cycle(s.steps_per_cycle)?;
    check_reservoirs(&[("ambient", s.ambient), ("exhaust", s.exhaust)])?;
    let n = engine.cylinder_count();
    let mechanism = engine.mechanism();
    let omega = s.speed;
    let cycle_length = 4.0 * PI;
    let dt = cycle_length / omega / s.steps_per_cycle as f64;
    let cd = s.discharge_coefficient;
    // the state: manifold (m, T), each cylinder's (m, T), the cumulative throttle inflow and
    // each cylinder's cumulative intake inflow
    let size = 2 + 2 * n + 1 + n;
    let throttle_index = 2 + 2 * n;
    let intake_index = throttle_index + 1;
    let throttle = Port {
        effective_area: s.throttle_area,
        reservoir: s.ambient,
    };
    // one stage: each valve's flow computed once, from the cylinder's side, and used for the
    // cylinder, for the manifold (negated; the gas carries the enthalpy of the side it leaves)
    // and for the intake counter; `into_manifold` is the stage's reused buffer of the
    // manifold's (ṁ in, temperature it brings)
    let rates = |t: f64,
                 y: &[f64],
                 out: &mut [f64],
                 into_manifold: &mut Vec<(f64, f64)>|
     -> Result<(), AnalyticError> {
        let manifold = GasState {
            mass: y[0],
            temperature: y[1],
        };
        let p_m = manifold.pressure(gas, s.manifold_volume);
        let manifold_as_reservoir = Reservoir {
            pressure: p_m,
            temperature: manifold.temperature,
        };
        into_manifold.clear();
        let throttle_flow = port_flow(gas, manifold.temperature, p_m, &throttle)?;
        out[throttle_index] = throttle_flow;
        into_manifold.push((throttle_flow, s.ambient.temperature));
        for i in 0..n {
            let cylinder = GasState {
                mass: y[2 + 2 * i],
                temperature: y[3 + 2 * i],
            };
            let theta = engine.cylinder_engine_angle(i, omega * t);
            let state = mechanism.evaluate(theta, omega, 0.0);
            let angle = theta.rem_euclid(cycle_length);
            let (a_in, a_ex) = valves.areas(angle, omega);
            let p_c = cylinder.pressure(gas, state.volume);
            let intake = port_flow(
                gas,
                cylinder.temperature,
                p_c,
                &Port {
                    effective_area: cd * a_in,
                    reservoir: manifold_as_reservoir,
                },
            )?;
            let exhaust = port_flow(
                gas,
                cylinder.temperature,
                p_c,
                &Port {
                    effective_area: cd * a_ex,
                    reservoir: s.exhaust,
                },
            )?;
            let r = first_law(
                gas,
                &cylinder,
                state.volume,
                state.volume_rate,
                &[
                    (intake, manifold.temperature),
                    (exhaust, s.exhaust.temperature),
                ],
                0.0,
            )?;
            out[2 + 2 * i] = r.mass;
            out[3 + 2 * i] = r.temperature;
            out[intake_index + i] = intake;
            into_manifold.push((-intake, cylinder.temperature));
        }
        let r = first_law(gas, &manifold, s.manifold_volume, 0.0, into_manifold, 0.0)?;
        out[0] = r.mass;
        out[1] = r.temperature;
        Ok(())
    };
    let mut y = vec![0.0; size];
    let m0 = GasState::at_pressure(
        gas,
        s.manifold_volume,
        s.ambient.pressure,
        s.ambient.temperature,
    );
    y[0] = m0.mass;
    y[1] = m0.temperature;
    for i in 0..n {
        let v = mechanism
            .evaluate(engine.cylinder_engine_angle(i, 0.0), omega, 0.0)
            .volume;
        let c = GasState::at_pressure(gas, v, s.exhaust.pressure, s.exhaust.temperature);
        y[2 + 2 * i] = c.mass;
        y[3 + 2 * i] = c.temperature;
    }
    let ambient_density = s.ambient.pressure / (gas.gas_constant() * s.ambient.temperature);
    let swept = mechanism.swept_volume() * n as f64;
    let (mut k1, mut k2, mut k3, mut k4) = (
        vec![0.0; size],
        vec![0.0; size],
        vec![0.0; size],
        vec![0.0; size],
    );
    let mut stage = vec![0.0; size];
    let mut into_manifold: Vec<(f64, f64)> = Vec::with_capacity(n + 1);
    let mut results = Vec::with_capacity(cycles);
    let mut t = 0.0;
    for cycle in 0..cycles {
        // the flow counters restart each cycle, so their rounding is the cycle's own
        for counter in &mut y[throttle_index..] {
            *counter = 0.0;
        }
        let start = y.clone();
        let mut pressure_sum = 0.0;
        let mut range = (f64::INFINITY, 0.0f64);
        for step in 0..s.steps_per_cycle {
            rates(t, &y, &mut k1, &mut into_manifold)?;
            along(&mut stage, &y, 0.5 * dt, &k1);
            rates(t + 0.5 * dt, &stage, &mut k2, &mut into_manifold)?;
            along(&mut stage, &y, 0.5 * dt, &k2);
            rates(t + 0.5 * dt, &stage, &mut k3, &mut into_manifold)?;
            along(&mut stage, &y, dt, &k3);
            rates(t + dt, &stage, &mut k4, &mut into_manifold)?;
            for (j, v) in y.iter_mut().enumerate() {
                *v += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
            if (0..=n).any(|v| {
                let (m, temp) = (y[2 * v], y[2 * v + 1]);
                m.is_nan() || m <= 0.0 || temp.is_nan() || temp <= 0.0
            }) {
                return Err(bad(
                    "steps_per_cycle",
                    s.steps_per_cycle as f64,
                    "too few: a volume's mass or temperature fell to zero within a step",
                ));
            }
            t = (cycle * s.steps_per_cycle + step + 1) as f64 * dt;
            let p_m = GasState {
                mass: y[0],
                temperature: y[1],
            }
            .pressure(gas, s.manifold_volume);
            pressure_sum += p_m;
            range = (range.0.min(p_m), range.1.max(p_m));
            record(cycle, step, p_m);
        }
        let throttle_mass = y[throttle_index] - start[throttle_index];
        let inducted: Vec<f64> = (0..n)
            .map(|i| y[intake_index + i] - start[intake_index + i])
            .collect();
        let drawn: f64 = inducted.iter().sum();
        results.push(BreathingCycle {
            cycle,
            manifold_pressure: pressure_sum / s.steps_per_cycle as f64,
            manifold_pressure_range: range,
            throttle_mass,
            volumetric_efficiency: drawn / (ambient_density * swept),
            manifold_mass_balance: ((y[0] - start[0]) - (throttle_mass - drawn)).abs() / y[0],
            inducted_mass: inducted,
        });
    }
    Ok(results)
}
