//! A motored cylinder breathing through its valves: the control volume of
//! [`gas_exchange_rates`](crate::gas_exchange_rates) in one cylinder of the crank mechanism,
//! between an intake manifold and an exhaust held at fixed states, cycle after cycle, with the
//! per-cycle quantities a calibration engineer reads (inducted and trapped mass, volumetric
//! efficiency, IMEP gross and net, pumping loss, peak pressure) and the cycle's mass and energy
//! balances. No fuel, no combustion, no wall heat yet: the engine turned by a dynamometer.

use crate::error::AnalyticError;
use crate::gas_exchange::{gas_exchange_rates, port_flow, GasState, Port, Reservoir};
use crate::mechanism::Mechanism;
use crate::sies::Valvetrain;
use crate::thermo::GasModel;
use std::f64::consts::PI;

/// How the motored cylinder runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotoredSettings {
    /// Crank speed ω (rad/s), > 0.
    pub speed: f64,
    /// The intake manifold's state (its pressure is the MAP).
    pub manifold: Reservoir,
    /// The exhaust's state (back pressure and temperature).
    pub exhaust: Reservoir,
    /// Discharge coefficient C_D of both valve sets, (0, 1]: effective area C_D·A.
    pub discharge_coefficient: f64,
    /// Runge–Kutta steps per 720° cycle, a multiple of 4 and at least 360.
    pub steps_per_cycle: usize,
}

/// The cylinder after one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotoredStep {
    /// Cycle number (0-based).
    pub cycle: usize,
    /// Cycle angle at the step's end (rad, [0, 4π); 0 is firing TDC).
    pub cycle_angle: f64,
    /// Cylinder volume (m³).
    pub volume: f64,
    /// Cylinder pressure (Pa).
    pub pressure: f64,
    /// Gas temperature (K).
    pub temperature: f64,
    /// Gas mass (kg).
    pub mass: f64,
    /// Flow in through the intake valves (kg/s; negative: back into the manifold).
    pub intake_flow: f64,
    /// Flow in through the exhaust valves (kg/s; negative: out to the exhaust, as usual).
    pub exhaust_flow: f64,
}

/// One cycle's results.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CycleSummary {
    /// Cycle number (0-based).
    pub cycle: usize,
    /// Net mass in through the intake valves over the cycle (kg).
    pub inducted_mass: f64,
    /// Net mass out through the exhaust valves over the cycle (kg).
    pub exhausted_mass: f64,
    /// Mass in the cylinder when the intake valves close (kg); NaN if they never close.
    pub trapped_mass: f64,
    /// Inducted mass over the manifold density times the swept volume.
    pub volumetric_efficiency: f64,
    /// Net indicated mean effective pressure, ∮p·dV / V_s over 720° (Pa).
    pub imep_net: f64,
    /// Gross IMEP, over compression and expansion only (cycle angles 540°–720°–180°) (Pa).
    pub imep_gross: f64,
    /// Pumping mean effective pressure, gross − net (Pa; positive is a loss).
    pub pmep: f64,
    /// Peak cylinder pressure (Pa).
    pub peak_pressure: f64,
    /// Cycle angle of the peak (rad).
    pub peak_pressure_angle: f64,
    /// Cylinder mass change minus the net inflow, over the largest mass (a check; rounding).
    pub mass_balance: f64,
    /// Internal-energy change minus (enthalpy in − work), over the largest m·c_v·T (a check;
    /// the integrator's error).
    pub energy_balance: f64,
}

/// The integrated quantities: gas mass and temperature, then the cumulative intake and exhaust
/// inflows, the enthalpy carried in and the work done.
type Vector = [f64; 6];

fn axpy(y: &Vector, h: f64, k: &Vector) -> Vector {
    let mut out = *y;
    for (o, k) in out.iter_mut().zip(k) {
        *o += h * k;
    }
    out
}

/// Runs `cycles` motored cycles of one cylinder of `mechanism` (its volume, rate and stroke)
/// breathing through `valves` (geometric flow areas against cycle angle and speed) under
/// `settings`, with `gas` as the working fluid throughout, calling `record` after every step.
///
/// The cylinder starts at firing TDC full of exhaust-state gas. Per step: the module's first
/// law, dm/dt = ṁ_in + ṁ_ex, m·c_v·dT/dt = Σ ṁ·(h − u) − p·V̇, by classical Runge–Kutta in
/// time at constant speed, together with the cumulative flows, enthalpy and work.
pub fn motored_cycles(
    gas: &GasModel,
    mechanism: &Mechanism,
    valves: &dyn Valvetrain,
    settings: &MotoredSettings,
    cycles: usize,
    mut record: impl FnMut(&MotoredStep),
) -> Result<Vec<CycleSummary>, AnalyticError> {
    let bad = |parameter: &'static str, value: f64, reason: &str| AnalyticError::OutOfRange {
        parameter,
        value,
        reason: reason.to_string(),
    };
    let s = settings;
    if !(s.speed.is_finite() && s.speed > 0.0) {
        return Err(bad("speed", s.speed, "must be a positive speed"));
    }
    if !(s.discharge_coefficient > 0.0 && s.discharge_coefficient <= 1.0) {
        return Err(bad(
            "discharge_coefficient",
            s.discharge_coefficient,
            "must be in (0, 1]",
        ));
    }
    if s.steps_per_cycle < 360 || !s.steps_per_cycle.is_multiple_of(4) {
        return Err(bad(
            "steps_per_cycle",
            s.steps_per_cycle as f64,
            "must be a multiple of 4, at least 360",
        ));
    }
    for (parameter, r) in [("manifold", s.manifold), ("exhaust", s.exhaust)] {
        if !(r.pressure.is_finite()
            && r.pressure > 0.0
            && r.temperature.is_finite()
            && r.temperature > 0.0)
        {
            return Err(bad(
                parameter,
                r.pressure,
                "needs a positive, finite pressure and temperature",
            ));
        }
    }
    let cycle_length = 4.0 * PI;
    let n = s.steps_per_cycle;
    let dt = cycle_length / s.speed / n as f64;
    let omega = s.speed;
    let cd = s.discharge_coefficient;
    let swept = mechanism.swept_volume();
    let manifold_density = s.manifold.pressure / (gas.gas_constant() * s.manifold.temperature);
    let volume_at = |t: f64| {
        let st = mechanism.evaluate(omega * t, omega, 0.0);
        (st.volume, st.volume_rate)
    };
    let ports_at = |t: f64| {
        let angle = (omega * t).rem_euclid(cycle_length);
        let (a_in, a_ex) = valves.areas(angle, omega);
        [
            Port {
                effective_area: cd * a_in,
                reservoir: s.manifold,
            },
            Port {
                effective_area: cd * a_ex,
                reservoir: s.exhaust,
            },
        ]
    };
    let rates = |t: f64, y: &Vector| -> Result<Vector, AnalyticError> {
        let state = GasState {
            mass: y[0],
            temperature: y[1],
        };
        let (v, dv) = volume_at(t);
        let ports = ports_at(t);
        let r = gas_exchange_rates(gas, &state, v, dv, &ports, 0.0)?;
        let p = state.pressure(gas, v);
        let inflow = port_flow(gas, state.temperature, p, &ports[0])?;
        let exhaust = port_flow(gas, state.temperature, p, &ports[1])?;
        Ok([
            r.mass,
            r.temperature,
            inflow,
            exhaust,
            r.enthalpy_flow,
            r.work,
        ])
    };
    let (v0, _) = volume_at(0.0);
    let start = GasState::at_pressure(gas, v0, s.exhaust.pressure, s.exhaust.temperature);
    let mut y: Vector = [start.mass, start.temperature, 0.0, 0.0, 0.0, 0.0];
    let mut t = 0.0;
    let mut summaries = Vec::with_capacity(cycles);
    for cycle in 0..cycles {
        let y_start = y;
        let u_start = y[0] * gas.internal_energy(y[1]);
        let mut gross_work = 0.0;
        let mut peak = (0.0f64, 0.0f64);
        let mut trapped = f64::NAN;
        let mut largest_mass: f64 = y[0];
        let mut largest_energy: f64 = y[0] * gas.cv(y[1]) * y[1];
        let mut intake_was_open = ports_at(t)[0].effective_area > 0.0;
        for k in 0..n {
            let k1 = rates(t, &y)?;
            let k2 = rates(t + 0.5 * dt, &axpy(&y, 0.5 * dt, &k1))?;
            let k3 = rates(t + 0.5 * dt, &axpy(&y, 0.5 * dt, &k2))?;
            let k4 = rates(t + dt, &axpy(&y, dt, &k3))?;
            let mut next = y;
            for (i, value) in next.iter_mut().enumerate() {
                *value += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            if next[0].is_nan() || next[0] <= 0.0 || next[1].is_nan() || next[1] <= 0.0 {
                return Err(bad(
                    "steps_per_cycle",
                    n as f64,
                    "too few: the cylinder's mass or temperature fell to zero within a step",
                ));
            }
            // compression and expansion: the steps starting in [540°, 720°) or [0°, 180°)
            let quarter = k / (n / 4);
            if quarter == 0 || quarter == 3 {
                gross_work += next[5] - y[5];
            }
            y = next;
            t = (cycle * n + k + 1) as f64 * dt;
            let (v, _) = volume_at(t);
            let state = GasState {
                mass: y[0],
                temperature: y[1],
            };
            let p = state.pressure(gas, v);
            let angle = (omega * t).rem_euclid(cycle_length);
            let ports = ports_at(t);
            let intake_open = ports[0].effective_area > 0.0;
            if intake_was_open && !intake_open {
                trapped = y[0];
            }
            intake_was_open = intake_open;
            if p > peak.0 {
                peak = (p, angle);
            }
            largest_mass = largest_mass.max(y[0]);
            largest_energy = largest_energy.max(y[0] * gas.cv(y[1]) * y[1]);
            record(&MotoredStep {
                cycle,
                cycle_angle: angle,
                volume: v,
                pressure: p,
                temperature: y[1],
                mass: y[0],
                intake_flow: port_flow(gas, y[1], p, &ports[0])?,
                exhaust_flow: port_flow(gas, y[1], p, &ports[1])?,
            });
        }
        let inducted = y[2] - y_start[2];
        let exhausted = -(y[3] - y_start[3]);
        let work = y[5] - y_start[5];
        let enthalpy = y[4] - y_start[4];
        let u_end = y[0] * gas.internal_energy(y[1]);
        summaries.push(CycleSummary {
            cycle,
            inducted_mass: inducted,
            exhausted_mass: exhausted,
            trapped_mass: trapped,
            volumetric_efficiency: inducted / (manifold_density * swept),
            imep_net: work / swept,
            imep_gross: gross_work / swept,
            pmep: (gross_work - work) / swept,
            peak_pressure: peak.0,
            peak_pressure_angle: peak.1,
            mass_balance: ((y[0] - y_start[0]) - (inducted - exhausted)).abs() / largest_mass,
            energy_balance: ((u_end - u_start) - (enthalpy - work)).abs() / largest_energy,
        });
    }
    Ok(summaries)
}
