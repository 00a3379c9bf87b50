//! Zero-dimensional gas exchange: a control volume of uniform gas (a cylinder, a manifold)
//! obeying the first law with variable specific heats, filled and emptied through compressible
//! orifice flows (thesis Eq. 2.2–2.4, corrected, in both directions) — the base of the
//! cycle-by-cycle engine of the thesis' Ch. 2 and 11.
//!
//! ## The model
//! State: the gas's mass m (kg) and temperature T (K) in a volume V(t) (m³) with rate V̇; the
//! pressure is p = m·R·T/V. Each [`Port`] joins the volume to a [`Reservoir`] (a fixed
//! stagnation state) through an effective area C_D·A; the flow runs from the higher pressure to
//! the lower one, choked or not, with the upstream side's γ and temperature. Mass and energy:
//!
//! - dm/dt = Σ ṁ_i (ṁ_i > 0 into the volume);
//! - d(m·u)/dt = Σ ṁ_i·h_i − p·V̇ + Q̇, with h_i the reservoir's stagnation enthalpy for an
//!   inflow and the volume's own h(T) for an outflow; so
//!   m·c_v(T)·dT/dt = Σ ṁ_i·(h_i − u(T)) − p·V̇ + Q̇ (an outflow's h − u is R·T).
//!
//! u, h and c_v come from a [`GasModel`] (constant, the thesis' polynomial, NASA air); the
//! equations hold for any of them. [`gas_exchange_step`] integrates them with the classical fourth-order
//! Runge–Kutta method.

use crate::error::AnalyticError;
use crate::flow::{orifice_mass_flow, OrificeGas};
use crate::thermo::{Charge, GasModel};

/// A fixed stagnation state on the far side of a port: an intake manifold held at its pressure,
/// an exhaust at its back pressure, the atmosphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reservoir {
    /// Stagnation pressure (Pa), > 0.
    pub pressure: f64,
    /// Stagnation temperature (K), > 0.
    pub temperature: f64,
}

/// A restriction between the control volume and a reservoir: a valve at its lift, a throttle
/// at its angle, a leak.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Port {
    /// Effective flow area C_D·A (m²), ≥ 0; zero for a closed valve.
    pub effective_area: f64,
    /// What is on the other side.
    pub reservoir: Reservoir,
}

/// The gas in the control volume.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GasState {
    /// Mass (kg), > 0.
    pub mass: f64,
    /// Temperature (K), > 0.
    pub temperature: f64,
}

impl GasState {
    /// The gas that fills `volume` (m³) at `pressure` (Pa) and `temperature` (K): m = p·V/(R·T).
    ///
    /// ```
    /// use vengine_analytic::{GasModel, GasState};
    /// // 1 L of cold-standard air at 1 bar, 300 K: 1e5·1e-3/(287.05·300) = 1.1612379e-3 kg
    /// let s = GasState::at_pressure(&GasModel::constant_air(), 1e-3, 1e5, 300.0);
    /// assert!((s.mass - 1.1612379e-3).abs() < 1e-10);
    /// ```
    pub fn at_pressure(gas: &GasModel, volume: f64, pressure: f64, temperature: f64) -> Self {
        Self {
            mass: pressure * volume / (gas.gas_constant() * temperature),
            temperature,
        }
    }

    /// Pressure p = m·R·T/V (Pa) in `volume` (m³).
    pub fn pressure(&self, gas: &GasModel, volume: f64) -> f64 {
        self.mass * gas.gas_constant() * self.temperature / volume
    }
}

/// The rates of change of a control volume and the energy flows behind them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rates {
    /// dm/dt (kg/s).
    pub mass: f64,
    /// dT/dt (K/s).
    pub temperature: f64,
    /// Σ ṁ_i·h_i, the enthalpy carried in (out, negative) by the flows (W).
    pub enthalpy_flow: f64,
    /// p·V̇, the work the gas does on the piston (W).
    pub work: f64,
    /// dm_b/dt, the burned gas's mass rate (kg/s): carried by the flows plus the burning.
    pub burned_mass: f64,
}

/// A known flow into a control volume of a two-component [`Charge`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChargeFlow {
    /// ṁ into the volume (kg/s; negative out, then carrying the volume's own gas).
    pub mass_flow: f64,
    /// The temperature of the gas it brings when ṁ > 0 (K).
    pub temperature: f64,
    /// The burned mass fraction of the gas it brings when ṁ > 0.
    pub burned_fraction: f64,
}

fn check(parameter: &'static str, value: f64, ok: bool, reason: &str) -> Result<(), AnalyticError> {
    if !value.is_finite() {
        return Err(AnalyticError::NotFinite { parameter, value });
    }
    if !ok {
        return Err(AnalyticError::OutOfRange {
            parameter,
            value,
            reason: reason.to_string(),
        });
    }
    Ok(())
}

/// Checks that every named reservoir has a positive, finite pressure and temperature.
pub(crate) fn check_reservoirs(
    reservoirs: &[(&'static str, Reservoir)],
) -> Result<(), AnalyticError> {
    for &(parameter, r) in reservoirs {
        if !(r.pressure.is_finite()
            && r.pressure > 0.0
            && r.temperature.is_finite()
            && r.temperature > 0.0)
        {
            return Err(AnalyticError::OutOfRange {
                parameter,
                value: r.pressure,
                reason: "needs a positive, finite pressure and temperature".into(),
            });
        }
    }
    Ok(())
}

/// Checks a cycle's step count: a multiple of 4 (the strokes start on steps), at least 72.
pub(crate) fn check_steps_per_cycle(steps: usize) -> Result<(), AnalyticError> {
    if steps < 72 || !steps.is_multiple_of(4) {
        return Err(AnalyticError::OutOfRange {
            parameter: "steps_per_cycle",
            value: steps as f64,
            reason: "must be a multiple of 4, at least 72".into(),
        });
    }
    Ok(())
}

/// The first law of an open control volume of variable volume: dm/dt and dT/dt of `state` in
/// `volume` V (m³, > 0) changing at `volume_rate` V̇ (m³/s), with the flows through `ports` and
/// the heat `heat` Q̇ (W, into the gas).
///
/// dm/dt = Σ ṁ_i, m·c_v·dT/dt = Σ ṁ_i·(h_i − u) − p·V̇ + Q̇ (the module's equations; the
/// orifice flows of Eq. 2.2–2.4, corrected, with γ of the upstream gas at its temperature).
///
/// ```
/// use vengine_analytic::{gas_exchange_rates, GasModel, GasState};
/// let air = GasModel::constant_air();
/// // 1 g of air at 300 K in a closed, rigid litre heated by 100 W:
/// // dT/dt = Q̇/(m·c_v) = 100/(1e-3·2.5·287.05) = 139.3485 K/s
/// let s = GasState { mass: 1e-3, temperature: 300.0 };
/// let r = gas_exchange_rates(&air, &s, 1e-3, 0.0, &[], 100.0).unwrap();
/// assert!((r.temperature - 139.3485).abs() < 1e-4);
/// assert_eq!(r.mass, 0.0);
/// ```
pub fn gas_exchange_rates(
    gas: &GasModel,
    state: &GasState,
    volume: f64,
    volume_rate: f64,
    ports: &[Port],
    heat: f64,
) -> Result<Rates, AnalyticError> {
    gas_exchange_rates_with_flows(gas, state, volume, volume_rate, ports, heat, &mut |_, _| {})
}

/// [`gas_exchange_rates`], also handing each port's mass flow (kg/s, positive into the
/// volume) to `flow(index, ṁ)` as it is computed (so a caller that accounts for the flows
/// port by port need not compute them again).
pub fn gas_exchange_rates_with_flows(
    gas: &GasModel,
    state: &GasState,
    volume: f64,
    volume_rate: f64,
    ports: &[Port],
    heat: f64,
    flow_of: &mut dyn FnMut(usize, f64),
) -> Result<Rates, AnalyticError> {
    let charge = Charge::single(gas);
    balance(
        &charge,
        gas,
        state,
        0.0,
        volume,
        volume_rate,
        heat,
        0.0,
        ports.len(),
        |i, t, p| {
            let flow = port_flow(gas, t, p, &ports[i])?;
            flow_of(i, flow);
            Ok((flow, ports[i].reservoir.temperature, 0.0))
        },
        &mut [],
    )
}

/// [`gas_exchange_rates`] with the flows already known, for volumes whose neighbours are other
/// volumes: each element of `flows` is (ṁ into the volume (kg/s), the temperature (K) of the
/// gas it brings when ṁ > 0); an outflow carries the volume's own enthalpy.
///
/// ```
/// use vengine_analytic::{first_law, GasModel, GasState};
/// let air = GasModel::constant_air();
/// // 1 g at 300 K in a rigid litre, 1 g/s flowing in at 300 K: dT/dt = ṁ·(h − u)/(m·c_v)
/// // = 1e-3·287.05·300/(1e-3·717.625) = 120 K/s (= (γ − 1)·T per second)
/// let s = GasState { mass: 1e-3, temperature: 300.0 };
/// let r = first_law(&air, &s, 1e-3, 0.0, &[(1e-3, 300.0)], 0.0).unwrap();
/// assert!((r.temperature - 120.0).abs() < 1e-9 && r.mass == 1e-3);
/// ```
pub fn first_law(
    gas: &GasModel,
    state: &GasState,
    volume: f64,
    volume_rate: f64,
    flows: &[(f64, f64)],
    heat: f64,
) -> Result<Rates, AnalyticError> {
    balance(
        &Charge::single(gas),
        gas,
        state,
        0.0,
        volume,
        volume_rate,
        heat,
        0.0,
        flows.len(),
        |i, _, _| Ok((flows[i].0, flows[i].1, 0.0)),
        &mut [],
    )
}

/// The first law of a control volume holding a two-component [`Charge`] — the module's
/// equations with the composition: the gas is `charge.at(x_b)` with x_b = m_b/m the burned
/// mass fraction of `burned_mass` m_b (kg) in `state`, and
///
/// - dm/dt = Σ ṁ_i, dm_b/dt = Σ ṁ_i·x_i + ṁ_burn (x_i the burned fraction of the gas each
///   flow carries: its source's for an inflow, the volume's for an outflow; ṁ_burn =
///   `burning` (kg/s), fresh charge turning into burned gas);
/// - m·c_v·dT/dt = Σ ṁ_i·(h_i − u) − p·V̇ + Q̇ − m·(u_b − u_f)·dx_b/dt, with
///   dx_b/dt = (dm_b/dt − x_b·dm/dt)/m: d(m·u)/dt of a mixture whose u depends on x_b.
///
/// `flows` are the known flows, `heat` Q̇ (W) includes any combustion heat.
///
/// ```
/// use vengine_analytic::{charge_rates, Charge, ChargeFlow, GasModel, GasState};
/// // constant properties, burned gas with R 10% higher at the same cp: a rigid closed litre
/// // with 1 g half burned, burning 1 g/s. Its internal energy is conserved while
/// // u_b(T) − u_f(T) = −ΔR·T, so T rises at ṁ_b·ΔR·T/(m·c_v) = 1e-3·28.7·1000/(1e-3·698.65)
/// let fresh = GasModel::Constant { cp: 1000.0, gas_constant: 287.0 };
/// let burned = GasModel::Constant { cp: 1000.0, gas_constant: 315.7 };
/// let c = Charge::new(&fresh, &burned).unwrap();
/// let s = GasState { mass: 1e-3, temperature: 1000.0 };
/// let r = charge_rates(&c, &s, 0.5e-3, 1e-3, 0.0, &[], 0.0, 1e-3).unwrap();
/// let cv = 1000.0 - 301.35;
/// assert!((r.temperature - 28.7 / (1e-3 * cv)).abs() < 1e-9);
/// assert_eq!(r.burned_mass, 1e-3);
/// ```
#[allow(clippy::too_many_arguments)]
pub fn charge_rates(
    charge: &Charge,
    state: &GasState,
    burned_mass: f64,
    volume: f64,
    volume_rate: f64,
    flows: &[ChargeFlow],
    heat: f64,
    burning: f64,
) -> Result<Rates, AnalyticError> {
    let gas = charge.at(burned_mass / state.mass);
    charge_rates_in(
        charge,
        &gas,
        state,
        burned_mass,
        volume,
        volume_rate,
        flows,
        heat,
        burning,
        &mut [],
    )
}

/// [`charge_rates`] with the volume's gas, `charge.at(x_b)`, already mixed by the caller (a
/// time loop that needs it for the pressure and the ports' flows first, and mixes it once).
/// The first `carried.len()` flows' enthalpy and burned mass carried in (ṁ·h, ṁ·x: W, kg/s;
/// negative out) are written to `carried`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn charge_rates_in(
    charge: &Charge,
    gas: &GasModel,
    state: &GasState,
    burned_mass: f64,
    volume: f64,
    volume_rate: f64,
    flows: &[ChargeFlow],
    heat: f64,
    burning: f64,
    carried: &mut [(f64, f64)],
) -> Result<Rates, AnalyticError> {
    balance(
        charge,
        gas,
        state,
        burned_mass,
        volume,
        volume_rate,
        heat,
        burning,
        flows.len(),
        |i, _, _| {
            let f = flows[i];
            Ok((f.mass_flow, f.temperature, f.burned_fraction))
        },
        carried,
    )
}

/// The module's first law over `count` flows of a two-component charge, `flow(i, T, p)`
/// giving the i-th (ṁ in, the temperature and burned fraction it brings when inflowing) for
/// the volume's temperature T and pressure p; see [`charge_rates`]. `gas` is the volume's,
/// `charge.at(x_b)`. The first `carried.len()` flows' enthalpy and burned mass carried in
/// (ṁ·h, ṁ·x: W, kg/s; negative out) are written to `carried`.
#[allow(clippy::too_many_arguments)]
fn balance(
    charge: &Charge,
    gas: &GasModel,
    state: &GasState,
    burned_mass: f64,
    volume: f64,
    volume_rate: f64,
    heat: f64,
    burning: f64,
    count: usize,
    mut flow: impl FnMut(usize, f64, f64) -> Result<(f64, f64, f64), AnalyticError>,
    carried: &mut [(f64, f64)],
) -> Result<Rates, AnalyticError> {
    check("mass", state.mass, state.mass > 0.0, "must be positive")?;
    check(
        "temperature",
        state.temperature,
        state.temperature > 0.0,
        "must be positive",
    )?;
    check("volume", volume, volume > 0.0, "must be positive")?;
    check("volume_rate", volume_rate, true, "")?;
    check("heat", heat, true, "")?;
    check(
        "burned_mass",
        burned_mass,
        burned_mass >= 0.0,
        "must not be negative",
    )?;
    check("burning", burning, true, "")?;
    let x = (burned_mass / state.mass).min(1.0);
    let r = gas.gas_constant();
    let t = state.temperature;
    let p = state.pressure(gas, volume);
    let u = gas.internal_energy(t);
    let h = u + r * t;
    let mut mass = 0.0;
    let mut burned = burning;
    let mut enthalpy_flow = 0.0;
    let mut energy = 0.0; // Σ ṁ_i·(h_i − u)
    for index in 0..count {
        let (m, t_in, x_in) = flow(index, t, p)?;
        let (h_in, x_carried) = if m > 0.0 {
            let h_in = if charge.is_uniform() {
                gas.enthalpy(t_in)
            } else {
                charge.at(x_in).enthalpy(t_in)
            };
            (h_in, x_in)
        } else {
            (h, x)
        };
        if let Some(c) = carried.get_mut(index) {
            *c = (m * h_in, m * x_carried);
        }
        mass += m;
        burned += m * x_carried;
        enthalpy_flow += m * h_in;
        energy += m * (h_in - u);
    }
    if !charge.is_uniform() {
        // m·(u_b − u_f)·dx/dt with m·dx/dt = dm_b/dt − x·dm/dt
        energy -= charge.conversion_energy(t) * (burned - x * mass);
    }
    let work = p * volume_rate;
    Ok(Rates {
        mass,
        temperature: (energy - work + heat) / (state.mass * gas.cv(t)),
        enthalpy_flow,
        work,
        burned_mass: burned,
    })
}

/// Mass flow through one port into a control volume of gas at `temperature` (K) and
/// `pressure` (Pa) (kg/s, negative out): the orifice flow of Eq. 2.2–2.4 (corrected) with
/// C_D·A the port's effective area, from the higher pressure to the lower, with γ of the
/// upstream gas at its temperature.
///
/// ```
/// use vengine_analytic::{port_flow, GasModel, Port, Reservoir};
/// let air = GasModel::constant_air();
/// let port = Port { effective_area: 1e-4, reservoir: Reservoir { pressure: 1e5, temperature: 300.0 } };
/// // into 0.3 bar: choked, as `orifice_mass_flow`'s example, 0.0233335 kg/s
/// assert!((port_flow(&air, 300.0, 0.3e5, &port).unwrap() - 0.0233335).abs() < 1e-7);
/// // out of 3 bar at 300 K into the 1 bar reservoir: negative
/// assert!(port_flow(&air, 300.0, 3e5, &port).unwrap() < 0.0);
/// ```
pub fn port_flow(
    gas: &GasModel,
    temperature: f64,
    pressure: f64,
    port: &Port,
) -> Result<f64, AnalyticError> {
    let res = port.reservoir;
    check(
        "reservoir_pressure",
        res.pressure,
        res.pressure > 0.0,
        "must be positive",
    )?;
    check(
        "reservoir_temperature",
        res.temperature,
        res.temperature > 0.0,
        "must be positive",
    )?;
    check(
        "effective_area",
        port.effective_area,
        port.effective_area >= 0.0,
        "must not be negative",
    )?;
    if port.effective_area == 0.0 {
        return Ok(0.0);
    }
    let upstream = if res.pressure >= pressure {
        res.temperature
    } else {
        temperature
    };
    let orifice = OrificeGas {
        gamma: gas.gamma(upstream),
        gas_constant: gas.gas_constant(),
    };
    orifice_mass_flow(
        1.0,
        port.effective_area,
        res.pressure,
        res.temperature,
        pressure,
        temperature,
        orifice,
    )
}

/// [`port_flow`] for a volume of a two-component [`Charge`] holding `volume_gas` (the charge
/// at its burned fraction, `charge.at(x_b)`), whose port's reservoir holds gas of burned
/// fraction `reservoir_burned_fraction`: the flow's γ is the upstream gas's, at its
/// composition.
pub fn charge_port_flow(
    charge: &Charge,
    volume_gas: &GasModel,
    temperature: f64,
    pressure: f64,
    port: &Port,
    reservoir_burned_fraction: f64,
) -> Result<f64, AnalyticError> {
    if port.effective_area == 0.0 {
        // a closed port, checked as `port_flow` checks it, without mixing its gas
        return port_flow(charge.fresh(), temperature, pressure, port);
    }
    if port.reservoir.pressure >= pressure {
        port_flow(
            &charge.at(reservoir_burned_fraction),
            temperature,
            pressure,
            port,
        )
    } else {
        port_flow(volume_gas, temperature, pressure, port)
    }
}

/// One classical Runge–Kutta step of the control volume over `step` (s) from time `time` (s):
/// `volume(t)` gives (V (m³), V̇ (m³/s)), `ports(t, state)` the ports open at t (valves at their
/// lift, in a buffer it fills), `heat(t, state)` Q̇ (W). Returns the state at `time + step`.
///
/// ```
/// use vengine_analytic::{gas_exchange_step, GasModel, GasState};
/// let air = GasModel::constant_air();
/// // a closed litre heated by 100 W for 10 ms: ΔT = 100·0.01/(1e-3·2.5·287.05) = 1.393485 K
/// let s = GasState { mass: 1e-3, temperature: 300.0 };
/// let next = gas_exchange_step(&air, &s, 0.0, 0.01, |_| (1e-3, 0.0), |_, _, _| {}, |_, _| 100.0).unwrap();
/// assert!((next.temperature - 300.0 - 1.393485).abs() < 1e-6);
/// ```
pub fn gas_exchange_step(
    gas: &GasModel,
    state: &GasState,
    time: f64,
    step: f64,
    volume: impl Fn(f64) -> (f64, f64),
    mut ports: impl FnMut(f64, &GasState, &mut Vec<Port>),
    heat: impl Fn(f64, &GasState) -> f64,
) -> Result<GasState, AnalyticError> {
    check("step", step, step > 0.0, "must be positive")?;
    let mut buffer = Vec::new();
    let too_long = |parameter: &'static str, value: f64| AnalyticError::OutOfRange {
        parameter,
        value,
        reason: "fell to zero or below within the step: the step is too long for the flow".into(),
    };
    let mut rate = |t: f64, s: &GasState| -> Result<(f64, f64), AnalyticError> {
        // a Runge–Kutta stage past an empty vessel: the step, not the state, is wrong
        if t > time && (s.mass.is_nan() || s.mass <= 0.0) {
            return Err(too_long("mass", s.mass));
        }
        if t > time && (s.temperature.is_nan() || s.temperature <= 0.0) {
            return Err(too_long("temperature", s.temperature));
        }
        let (v, dv) = volume(t);
        buffer.clear();
        ports(t, s, &mut buffer);
        let r = gas_exchange_rates(gas, s, v, dv, &buffer, heat(t, s))?;
        Ok((r.mass, r.temperature))
    };
    let at = |s: &GasState, k: (f64, f64), h: f64| GasState {
        mass: s.mass + h * k.0,
        temperature: s.temperature + h * k.1,
    };
    let k1 = rate(time, state)?;
    let k2 = rate(time + 0.5 * step, &at(state, k1, 0.5 * step))?;
    let k3 = rate(time + 0.5 * step, &at(state, k2, 0.5 * step))?;
    let k4 = rate(time + step, &at(state, k3, step))?;
    let next = GasState {
        mass: state.mass + step / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0),
        temperature: state.temperature + step / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1),
    };
    if next.mass.is_nan() || next.mass <= 0.0 {
        return Err(too_long("mass", next.mass));
    }
    if next.temperature.is_nan() || next.temperature <= 0.0 {
        return Err(too_long("temperature", next.temperature));
    }
    Ok(next)
}
