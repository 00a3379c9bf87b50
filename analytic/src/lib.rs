//! # vengine-analytic
//!
//! The closed-form models of an offset spark-ignition engine (thesis "Engine modelling for
//! virtual mapping", with the corrections listed in the project's errata): the crank mechanism
//! for any number of cylinders and its inertia torque (Ch. 4), the butterfly throttle and its
//! signal chain (Ch. 6, 10), compressible orifice flow (Eq. 2.2–2.4), engine inertia and its
//! measurement (Ch. 7). Pure math: no rigid-body engine, no I/O.
//!
//! ## Conventions
//! - SI units everywhere: m, m², m³, s, rad, rad/s, rad/s², Pa, N.
//! - Crank arm angle ψ, measured from the cylinder axis, positive in the direction of rotation
//!   (clockwise in the thesis' figures). Engine angle θ = 0 at TDC of cylinder 1 before its
//!   expansion stroke; ψ = φ_TDC + θ (Eq. 4.7).
//! - Frame: origin at the crank centre, `y` along the cylinder axis towards the head, `x`
//!   across it; the crank pin is at (K·sin ψ, K·cos ψ), the piston pin on the line x = −O_t.
//! - Total offset O_t = O_c + O_p (Eq. 4.1), either sign.
//! - x_cyl is the piston's distance from TDC, positive towards BDC (Eq. 4.14).
//!
//! ## Example
//! ```
//! use vengine_analytic::{CrankGeometry, Engine, Mechanism, Strokes};
//! let geometry = CrankGeometry {
//!     crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0, pin_offset: -0.005,
//!     bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04,
//! };
//! let engine = Engine::from_firing_order(Mechanism::new(geometry)?, Strokes::Four, &[1, 3, 4, 2])?;
//! let table = engine.cycle_table(1f64.to_radians(), 9000.0 * std::f64::consts::PI / 30.0, 0.0)?;
//! assert_eq!(table.len(), 720);
//! # Ok::<(), vengine_analytic::AnalyticError>(())
//! ```
#![deny(missing_docs)]

mod cam;
mod dynamics;
mod engine;
mod engine_cycle;
mod error;
mod flame;
mod flow;
mod gas_exchange;
mod inertia;
mod knock;
mod manifold;
mod masses;
mod mean_value;
mod mechanism;
mod motored;
mod orders;
mod profile;
mod search;
pub mod sies;
mod thermo;
mod throttle;
mod traced;
mod valves;
mod valvetrain;

pub use cam::{sine_step, CamLobe};
pub use dynamics::{Cranktrain, CylinderDynamics, CylinderLoads, ReducedInertia, ShakingForces};
pub use engine::{
    cycle_angle, firing_interval, inline_placements, phases_from_firing_order, phases_from_layout,
    tdc_engine_angles, CycleTable, Engine, Placement, Strokes, DEFAULT_CYLINDER_PITCH_BORES,
};
pub use engine_cycle::{
    run_engine, run_engine_fueled, Crankcase, CrankshaftDynamics, EngineCycle, EngineSettings,
    EngineStep, ExhaustVolume, Fueling, Intake, Load, SolverCounts, SpeedRamp, DEFAULT_TOLERANCE,
};
pub use error::AnalyticError;
pub use flame::{
    air_viscosity, laminar_flame_speed, FlameMixture, FlameSpeedFuel, FlameSpeedScaling,
};
pub use flow::{
    critical_pressure_ratio, flow_function, orifice_mass_flow, DischargeCoefficient, OrificeGas,
};
pub use gas_exchange::{
    charge_port_flow, charge_rates, first_law, gas_exchange_rates, gas_exchange_rates_with_flows,
    gas_exchange_step, port_flow, ChargeFlow, GasState, Port, Rates, Reservoir,
};
pub use inertia::{
    effective_inertia, estimate_inertia, example_wot_torque, savitzky_golay, simulate_run_up,
    BinEstimate, DrivenComponent, InertiaEstimate, RunUp, MAX_BINS, MAX_RUN_UP_SPEED,
    MIN_HALF_WINDOW,
};
pub use knock::KnockModel;
pub use manifold::{breathe, BreathingCycle, BreathingSettings};
pub use masses::MassProperties;
pub use mean_value::{
    fit_surface, surface_terms, Calibration, MapTable, MeanValueCrankshaft, MeanValueEngine,
    MeanValueFuel, MeanValueSpeed, MeanValueState, Surface,
};
pub use mechanism::{
    compression_ratio_equivalence, compression_ratio_equivalence_from_rate, CrankGeometry,
    CylinderState, Mechanism,
};
pub use motored::{
    chen_flynn_fmep, knock_limited_spark, mbt_spark, motored_cycles, specific_fuel_consumption,
    steady_operating_point, wiebe_fraction, wiebe_rate, woschni_coefficient, Combustion,
    CycleSummary, Fuel, KnockLimitedSpark, MotoredSettings, MotoredStep, OperatingPoint, WallHeat,
    WallWetting,
};
pub use orders::{harmonic_orders, Order};
pub use profile::{resample_periodic, savitzky_golay_weights, smooth_periodic};
pub use thermo::{
    combustion_products, isentropic_step, otto_cycle, stoichiometric_air_fuel_ratio, Charge,
    GasModel, NasaMixture, NasaSpecies, OttoCycle, State, ARGON, CARBON_DIOXIDE, CARBON_MONOXIDE,
    DRY_AIR, HYDROGEN, NITROGEN, OXYGEN, PRODUCT_SPECIES, STANDARD_TEMPERATURE,
    THESIS_CP_COEFFICIENTS, UNIVERSAL_GAS_CONSTANT, WATER,
};
pub use throttle::{
    closed_angle_from_plate, throttle_angle_from_tps, Throttle, ThrottleGeometry, ThrottleTable,
    TpsCalibration,
};
pub use traced::{
    run_traced, run_traced_engine, CycleTraces, SpeedTraces, SteadyThrottle, TracedCycle,
    TracedEngine, TracedSettings, TracedSpeed, TracedStep, TracesIndex, SETTLED_MANIFOLD_CHANGE,
    STOP_CHANGE,
};
pub use valves::{Valve, ValveAreaModel, ValveGeometry};
pub use valvetrain::{
    effective_volume_rates, lift_events, overlap, CamValvetrain, LiftCurve, LiftDischarge,
    LiftSignal, RpmMap, ValveSet,
};

/// Converts engine speed from rev/min to rad/s: ω = N·π/30.
///
/// ```
/// assert!((vengine_analytic::rpm_to_rad_s(9000.0) - 942.4778).abs() < 1e-4);
/// ```
pub fn rpm_to_rad_s(rpm: f64) -> f64 {
    rpm * std::f64::consts::PI / 30.0
}
