//! Simulation scenarios (TOML) for `vengine simulate`.
//!
//! ```toml
//! engine = "../engines/appendix-a.toml"   # optional, relative to this file; default built-in
//!
//! [simulation]
//! step_s = 1e-4                  # Appendix A's fixed step
//! duration_s = 2.0
//! integrator = "euler"           # or "rk4"
//! record_every = 10              # write every 10th step
//!
//! [crankshaft]
//! mode = "torque"                # virtual engine: torque_nm and initial_rpm
//! torque_nm = 100.0
//! initial_rpm = 500.0
//! # mode = "speed"               # engine sub-model: rpm, optionally alpha_rad_s2 (a ramp),
//! # rpm = 3000.0                 # or table_time_s with table_rpm
//!
//! [throttle]                     # optional; needs the engine's [throttle]
//! input = "ramp"                 # constant (angle_deg), ramp (from_deg, to_deg, start_s,
//! from_deg = 0.0                 # ramp_s), step (before_deg, after_deg, at_s), table
//! to_deg = 86.0                  # (table_time_s, table_deg)
//! start_s = 0.0
//! ramp_s = 2.0
//!
//! [dynamometer]                  # optional engine connection: a PI speed controller
//! inertia_kg_m2 = 0.5
//! setpoint_rpm = 3000.0
//! kp_nm_s_rad = 20.0
//! ki_nm_rad = 200.0
//! max_torque_nm = 400.0
//! ```

use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
/// A scenario file as written.
pub struct Scenario {
    /// Engine file, relative to the scenario.
    pub engine: Option<PathBuf>,
    /// Step, duration, integrator, decimation.
    #[serde(default)]
    pub simulation: SimulationSection,
    /// The crankshaft structure.
    pub crankshaft: Option<CrankshaftSection>,
    /// The throttle input.
    pub throttle: Option<ThrottleSection>,
    /// A dynamometer on the crankshaft.
    pub dynamometer: Option<DynamometerSection>,
}

/// `[simulation]`.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SimulationSection {
    /// Time step (s).
    pub step_s: Option<f64>,
    /// Duration (s).
    pub duration_s: Option<f64>,
    /// "euler" or "rk4".
    pub integrator: Option<String>,
    /// Record every N-th step.
    pub record_every: Option<usize>,
}

/// `[crankshaft]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrankshaftSection {
    /// "torque" (virtual engine) or "speed" (engine sub-model).
    pub mode: String,
    /// Torque mode: applied torque (N·m).
    pub torque_nm: Option<f64>,
    /// Torque mode: speed at t = 0 (rpm).
    pub initial_rpm: Option<f64>,
    /// Speed mode: the speed (rpm), constant or at t = 0 of a ramp.
    pub rpm: Option<f64>,
    /// Speed mode: ramp acceleration (rad/s²).
    pub alpha_rad_s2: Option<f64>,
    /// Speed mode: table times (s).
    pub table_time_s: Option<Vec<f64>>,
    /// Speed mode: table speeds (rpm).
    pub table_rpm: Option<Vec<f64>>,
}

/// `[throttle]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrottleSection {
    /// constant | ramp | step | table.
    pub input: String,
    /// constant: angle from closed (deg).
    pub angle_deg: Option<f64>,
    /// ramp: start angle (deg).
    pub from_deg: Option<f64>,
    /// ramp: end angle (deg).
    pub to_deg: Option<f64>,
    /// ramp: start time (s).
    pub start_s: Option<f64>,
    /// ramp: duration (s).
    pub ramp_s: Option<f64>,
    /// step: angle before (deg).
    pub before_deg: Option<f64>,
    /// step: angle after (deg).
    pub after_deg: Option<f64>,
    /// step: time (s).
    pub at_s: Option<f64>,
    /// table: times (s).
    pub table_time_s: Option<Vec<f64>>,
    /// table: angles (deg).
    pub table_deg: Option<Vec<f64>>,
}

/// `[dynamometer]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamometerSection {
    /// Rotor inertia (kg·m²).
    pub inertia_kg_m2: f64,
    /// Speed set-point (rpm).
    pub setpoint_rpm: f64,
    /// Proportional gain (N·m per rad/s).
    pub kp_nm_s_rad: f64,
    /// Integral gain (N·m per rad).
    pub ki_nm_rad: f64,
    /// Torque limit (N·m).
    pub max_torque_nm: f64,
}

impl Scenario {
    /// Reads a scenario file; a relative `engine` path is resolved against the file's folder.
    pub fn load(path: &Path) -> Result<Self, String> {
        let shown = path.display();
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{shown}: cannot read the scenario: {e}"))?;
        let mut s: Scenario = toml::from_str(&text).map_err(|e| {
            let line = e
                .span()
                .map(|sp| text[..sp.start.min(text.len())].matches('\n').count() + 1)
                .unwrap_or(1);
            format!(
                "{shown}:{line}: {}",
                e.message().lines().next().unwrap_or("invalid TOML")
            )
        })?;
        if let Some(engine) = &s.engine {
            if engine.is_relative() {
                s.engine = Some(path.parent().unwrap_or(Path::new(".")).join(engine));
            }
        }
        Ok(s)
    }
}
