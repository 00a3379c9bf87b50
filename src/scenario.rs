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
//!
//! [gas]                          # optional: the cylinders' gas torque on the crankshaft
//! trace = "fired-3000.csv"       # `vengine cycle`'s step table (cycle_deg, pressure_pa),
//! crankcase_pa = 100000.0        # relative to this file; every cylinder alike, at its phase
//! ```

use crate::logs::{read_text, INPUT_LIMIT_BYTES, LOG_LIMIT_BYTES};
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
    /// The cylinders' gas pressure.
    pub gas: Option<GasSection>,
}

/// `[gas]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GasSection {
    /// A cylinder's pressure trace: a CSV with `cycle_deg` and `pressure_pa` columns at equal
    /// steps over one cycle (what `vengine cycle` writes), relative to the scenario.
    pub trace: PathBuf,
    /// The crankcase pressure (Pa); default 1 bar.
    pub crankcase_pa: Option<f64>,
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
        let text = read_text(path, INPUT_LIMIT_BYTES)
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
        let folder = path.parent().unwrap_or(Path::new("."));
        if let Some(engine) = &s.engine {
            if engine.is_relative() {
                s.engine = Some(folder.join(engine));
            }
        }
        if let Some(gas) = s.gas.as_mut() {
            if gas.trace.is_relative() {
                gas.trace = folder.join(&gas.trace);
            }
        }
        Ok(s)
    }
}

/// Reads a cylinder's pressure trace for the gas torque: a CSV with `cycle_deg` and
/// `pressure_pa` columns (others ignored) whose angles step equally through one cycle of
/// `cycle_deg` degrees (720 for a four-stroke), in any rotation (`vengine cycle` writes the
/// step ends, from one step to 720°). Returns the pressures at 0, Δ, 2Δ, … (Pa).
pub fn read_pressure_trace(path: &Path, cycle_deg: f64) -> Result<Vec<f64>, String> {
    let shown = path.display();
    let text = read_text(path, LOG_LIMIT_BYTES)
        .map_err(|e| format!("{shown}: cannot read the pressure trace: {e}"))?;
    parse_pressure_trace(&text, &shown.to_string(), cycle_deg)
}

/// [`read_pressure_trace`] of a trace's text; `shown` names it in errors (one line each).
pub fn parse_pressure_trace(text: &str, shown: &str, cycle_deg: f64) -> Result<Vec<f64>, String> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .ok_or_else(|| format!("{shown}: empty"))?
        .split(',')
        .map(str::trim)
        .collect();
    let column = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| format!("{shown}: no {name} column"))
    };
    let (ia, ip) = (column("cycle_deg")?, column("pressure_pa")?);
    // (angle (°), pressure (Pa), its line in the file for the errors; blank lines skipped)
    let mut points = Vec::new();
    for (k, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let fields: Vec<&str> = line.split(',').collect();
        let value = |i: usize, name: &str| -> Result<f64, String> {
            fields
                .get(i)
                .and_then(|v| v.trim().parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("{shown}: line {}: {name} is not a finite number", k + 2))
        };
        points.push((value(ia, "cycle_deg")?, value(ip, "pressure_pa")?, k + 2));
    }
    let n = points.len();
    if n < 4 {
        return Err(format!("{shown}: needs at least 4 rows, has {n}"));
    }
    let step = cycle_deg / n as f64;
    for w in points.windows(2) {
        if ((w[1].0 - w[0].0) - step).abs() > 1e-6 * step {
            return Err(format!(
                "{shown}: line {}: the angles must step by {step}° through one {cycle_deg}° cycle",
                w[1].2
            ));
        }
    }
    if let Some((_, p, line)) = points.iter().find(|(_, p, _)| *p <= 0.0) {
        return Err(format!(
            "{shown}: line {line}: pressure {p} Pa: must be positive"
        ));
    }
    // rotate to start at 0°
    let first = points[0].0.rem_euclid(cycle_deg) / step;
    if (first - first.round()).abs() > 1e-6 {
        return Err(format!(
            "{shown}: the angles must fall on multiples of {step}°"
        ));
    }
    let offset = first.round() as usize % n;
    let mut pressures = vec![0.0; n];
    for (k, (_, p, _)) in points.iter().enumerate() {
        pressures[(k + offset) % n] = *p;
    }
    Ok(pressures)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scenario's engine and gas trace, when relative, are its folder's; absolute ones are
    /// kept. A key the scenario does not have is refused naming the file and its line.
    #[test]
    fn a_scenario_s_paths_are_its_folder_s_and_its_errors_name_the_line() {
        let dir = crate::scratch::ScratchDir::new("scenario-load");
        let path = dir.join("run.toml");
        std::fs::write(
            &path,
            "engine = \"engines/a.toml\"\n[simulation]\nstep_s = 1e-4\n\n[gas]\ntrace = \"p.csv\"\n",
        )
        .unwrap();
        let s = Scenario::load(&path).unwrap();
        assert_eq!(s.engine.unwrap(), dir.join("engines/a.toml"));
        assert_eq!(s.gas.unwrap().trace, dir.join("p.csv"));
        assert_eq!(s.simulation.step_s, Some(1e-4));
        let absolute = dir.join("elsewhere.toml");
        std::fs::write(
            &path,
            format!(
                "engine = {:?}\n[gas]\ntrace = {:?}\n",
                absolute.display().to_string(),
                absolute.display().to_string()
            ),
        )
        .unwrap();
        let s = Scenario::load(&path).unwrap();
        assert_eq!(s.engine.unwrap(), absolute);
        assert_eq!(s.gas.unwrap().trace, absolute);
        // an unknown key on the third line
        std::fs::write(&path, "[simulation]\nstep_s = 1e-4\nstep = 2\n").unwrap();
        let e = Scenario::load(&path).unwrap_err();
        assert!(
            e.starts_with(&format!("{}:3: unknown field `step`", path.display()))
                && !e.contains('\n'),
            "{e}"
        );
        // no file
        let e = Scenario::load(&dir.join("none.toml")).unwrap_err();
        assert!(e.contains("none.toml: cannot read the scenario: "), "{e}");
    }

    #[test]
    fn a_trace_is_rotated_to_start_at_0_whatever_its_first_row() {
        // vengine cycle's rows are the step ends, from one step to the cycle's end
        let ends = "cycle_deg,pressure_pa\n180,2\n360,3\n540,4\n720,1\n";
        assert_eq!(
            parse_pressure_trace(ends, "t", 720.0).unwrap(),
            [1.0, 2.0, 3.0, 4.0]
        );
        // from 0, the columns in another order and one more; a blank line skipped; a
        // two-stroke's 360°
        let other = "p,pressure_pa,cycle_deg\n9,1,0\n\n9,2,90\n9,3,180\n9,4,270\n";
        assert_eq!(
            parse_pressure_trace(other, "t", 360.0).unwrap(),
            [1.0, 2.0, 3.0, 4.0]
        );
        // starting halfway round, and at a whole cycle before 0
        let half = "cycle_deg,pressure_pa\n360,3\n540,4\n720,1\n900,2\n";
        assert_eq!(
            parse_pressure_trace(half, "t", 720.0).unwrap(),
            [1.0, 2.0, 3.0, 4.0]
        );
        // angles written to fewer digits: within a millionth of the step (1.8e-4° here)
        let rounded = "cycle_deg,pressure_pa\n0,1\n180.0001,2\n360,3\n539.9999,4\n";
        assert_eq!(
            parse_pressure_trace(rounded, "t", 720.0).unwrap(),
            [1.0, 2.0, 3.0, 4.0]
        );
        let before = "cycle_deg,pressure_pa\n-720,1\n-540,2\n-360,3\n-180,4\n";
        assert_eq!(
            parse_pressure_trace(before, "t", 720.0).unwrap(),
            [1.0, 2.0, 3.0, 4.0]
        );
    }

    /// Each refusal in one line naming the file and, where it is one row's, that row's line
    /// in the file, blank lines counted. Regression: the angles' and the pressures' errors
    /// counted rows, not lines (one line early after a blank line), or named none.
    #[test]
    fn a_bad_trace_is_refused_naming_its_line() {
        let refused = |text: &str| parse_pressure_trace(text, "t.csv", 720.0).unwrap_err();
        assert_eq!(refused(""), "t.csv: empty");
        assert_eq!(
            refused("cycle_deg,p\n0,1\n180,1\n360,1\n540,1\n"),
            "t.csv: no pressure_pa column"
        );
        assert_eq!(
            refused("angle,pressure_pa\n0,1\n180,1\n360,1\n540,1\n"),
            "t.csv: no cycle_deg column"
        );
        assert_eq!(
            refused("cycle_deg,pressure_pa\n0,1\n180,1\n\n360,x\n540,1\n"),
            "t.csv: line 5: pressure_pa is not a finite number"
        );
        assert_eq!(
            refused("cycle_deg,pressure_pa\n0,1\n180,1\n360,1\n540\n"),
            "t.csv: line 5: pressure_pa is not a finite number"
        );
        assert_eq!(
            refused("cycle_deg,pressure_pa\n0,1\ninf,1\n360,1\n540,1\n"),
            "t.csv: line 3: cycle_deg is not a finite number"
        );
        assert_eq!(
            refused("cycle_deg,pressure_pa\n0,1\n240,1\n480,1\n"),
            "t.csv: needs at least 4 rows, has 3"
        );
        assert_eq!(
            refused("cycle_deg,pressure_pa\n0,1\n\n180,1\n370,1\n540,1\n"),
            "t.csv: line 5: the angles must step by 180° through one 720° cycle"
        );
        assert_eq!(
            refused("cycle_deg,pressure_pa\n0,1\n\n180,-1\n360,1\n540,1\n"),
            "t.csv: line 4: pressure -1 Pa: must be positive"
        );
        assert_eq!(
            refused("cycle_deg,pressure_pa\n0,1\n180,1\n360,0\n540,1\n"),
            "t.csv: line 4: pressure 0 Pa: must be positive"
        );
        assert_eq!(
            refused("cycle_deg,pressure_pa\n0,1\n180.0002,1\n360,1\n540,1\n"),
            "t.csv: line 3: the angles must step by 180° through one 720° cycle"
        );
        assert_eq!(
            refused("cycle_deg,pressure_pa\n10,1\n190,1\n370,1\n550,1\n"),
            "t.csv: the angles must fall on multiples of 180°"
        );
    }
}
