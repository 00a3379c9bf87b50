//! The engine breathing through its throttle: an intake manifold as a filling–emptying control
//! volume (the thesis' Eq. 2.1, here a full first-law volume with variable properties) fed
//! from the ambient through the throttle and drawn on by every cylinder through its intake
//! valves, each cylinder a control volume of [`crate::gas_exchange_rates`] exhausting into a
//! fixed back pressure. Motored (no fuel, no combustion, no wall heat), at constant speed: the
//! motored case of [`crate::run_engine`], which adds combustion, walls and a moving throttle.
//!
//! Every flow between two volumes is one orifice flow, computed once from either side with
//! the upstream gas's state: the manifold loses exactly what a cylinder gains, and the gas
//! that crosses carries the enthalpy of the side it leaves.

use crate::engine::Engine;
use crate::engine_cycle::{run_engine, EngineSettings, Intake};
use crate::error::AnalyticError;
use crate::gas_exchange::Reservoir;
use crate::sies::Valvetrain;
use crate::thermo::GasModel;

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
    /// Steps per 720° cycle, a multiple of 4 and at least 72 (as
    /// [`EngineSettings::steps_per_cycle`]).
    pub steps_per_cycle: usize,
    /// The integration's error control, > 0 (as [`EngineSettings::tolerance`]).
    pub tolerance: f64,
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
    let run = run_engine(
        gas,
        engine.mechanism(),
        engine.phases(),
        valves,
        &EngineSettings {
            speed: s.speed,
            intake: Intake::Manifold {
                volume: s.manifold_volume,
                ambient: s.ambient,
                temperature: None,
                start_pressure: None,
            },
            exhaust: s.exhaust,
            discharge_coefficient: s.discharge_coefficient,
            steps_per_cycle: s.steps_per_cycle,
            tolerance: s.tolerance,
            combustion: None,
            wall_heat: None,
            crankcase: None,
            crankshaft: None,
            ramp: None,
            exhaust_volume: None,
        },
        &|_| s.throttle_area,
        cycles,
        |step| record(step.cycle, step.step, step.manifold_pressure),
    )?;
    let ambient_density = s.ambient.pressure / (gas.gas_constant() * s.ambient.temperature);
    let swept = engine.mechanism().swept_volume() * engine.cylinder_count() as f64;
    Ok(run
        .into_iter()
        .map(|c| {
            let inducted: Vec<f64> = c.cylinders.iter().map(|s| s.inducted_mass).collect();
            BreathingCycle {
                cycle: c.cycle,
                manifold_pressure: c.manifold_pressure,
                manifold_pressure_range: c.manifold_pressure_range,
                throttle_mass: c.throttle_mass,
                volumetric_efficiency: inducted.iter().sum::<f64>() / (ambient_density * swept),
                manifold_mass_balance: c.manifold_mass_balance,
                inducted_mass: inducted,
            }
        })
        .collect())
}
