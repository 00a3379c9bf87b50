//! The mean-value engine fitted to a map: what `vengine map --fit FILE` writes and
//! `vengine transient --fit FILE` reads (TOML), with the conditions the map was made at, so
//! that the transient runs the cycle-by-cycle model of the same engine beside it.
//!
//! ```toml
//! engine = "thesis-appendix-a"
//! cylinders = 4
//! displacement_m3 = 0.0012
//! manifold_temperature_k = 300.0
//! gas_constant = 287.06
//! gamma = 1.4
//! points = 24
//! torque = "indicated"            # or "brake", with chen_flynn = [A, B, C, D]
//! spark_deg = 15.5                # the map's mean MBT (or its fixed spark)
//! [conditions]                    # the map's own flags
//! ambient_pa = 100000.0
//! ...
//! [volumetric_efficiency]         # η_v(p_m, N) of Eq. 2.5, against the manifold's density
//! points = [[1000.0, 67363.2, 0.6017], ...]   # the map's own: rpm, MAP (Pa), value
//! [volumetric_efficiency.polynomial]          # and its least-squares surface (none where
//!                                             # the map has fewer points than its terms)
//! terms = [[0, 0], [0, 1], [0, 2], [1, 0], [1, 1], [2, 0], [-1, 0]]  # of p/1 bar, N/1000 rpm
//! coefficients = [...]
//! rms = 0.02
//! [torque_nm]
//! ...
//! ```

use crate::analytic::{
    fit_surface, surface_terms, Calibration, MapTable, MeanValueEngine, OrificeGas, Surface,
};
use crate::logs::{read_text, INPUT_LIMIT_BYTES};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The fit file's errors.
#[derive(Debug, thiserror::Error)]
pub enum FitError {
    /// The file cannot be read.
    #[error("{path}: cannot read: {reason}")]
    Read {
        /// The file.
        path: String,
        /// Why (in the message, not a `source`: the error's one line says it once).
        reason: std::io::Error,
    },
    /// The file is not a fit file.
    #[error("{path}: not a vengine mean-value fit: {message}")]
    Parse {
        /// The file.
        path: String,
        /// What is wrong, as the TOML reader says it.
        message: String,
    },
    /// A value is out of its range.
    #[error("{path}: {key} = {value}: {reason}")]
    Invalid {
        /// The file.
        path: String,
        /// The key.
        key: &'static str,
        /// Its value.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// A map's table in the file cannot be interpolated.
    #[error("{path}: {key}: {reason}")]
    Table {
        /// The file.
        path: String,
        /// The map's points' key.
        key: &'static str,
        /// Why.
        reason: String,
    },
    /// The map cannot determine a fit.
    #[error("cannot fit the map's {what}: {reason}")]
    Fit {
        /// Which surface.
        what: &'static str,
        /// Why.
        reason: String,
    },
}

/// One map of the mean-value engine: the map's points (its table) and their least-squares
/// surface.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapFit {
    /// The points, (rev/min, MAP (Pa), value).
    pub points: Vec<[f64; 3]>,
    /// Their surface: none where the map has fewer points than the surface's terms
    /// ([`surface_terms`]) or points that leave one undetermined (pressures too close
    /// together), whose tables still make the mean-value engine.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polynomial: Option<SurfaceFit>,
}

impl MapFit {
    /// Why the map has no surface, for a message: "its map's N points are fewer than the
    /// surface's T terms", or "… leave one of the surface's T terms undetermined".
    pub fn why_no_surface(&self) -> String {
        let points = self.triples();
        let terms = surface_terms(&points).len();
        if points.len() < terms {
            format!(
                "its map's {} points are fewer than the surface's {terms} terms",
                points.len()
            )
        } else {
            format!(
                "its map's {} points leave one of the surface's {terms} terms undetermined \
                 (manifold pressures too close together)",
                points.len()
            )
        }
    }

    /// The points as the analytic crate takes them, (p (Pa), N (rev/min), z).
    fn triples(&self) -> Vec<(f64, f64, f64)> {
        self.points.iter().map(|q| (q[1], q[0], q[2])).collect()
    }

    /// The map as a table.
    pub fn table(&self) -> Result<MapTable, crate::analytic::AnalyticError> {
        MapTable::new(&self.triples())
    }
}

/// One fitted surface.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurfaceFit {
    /// Powers (i, j) of p/1 bar (from −1) and N/1000 rpm.
    pub terms: Vec<[i32; 2]>,
    /// Their coefficients.
    pub coefficients: Vec<f64>,
    /// Root-mean-square residual over the map's points.
    pub rms: f64,
}

impl SurfaceFit {
    /// The surface.
    pub fn surface(&self) -> Surface {
        Surface {
            terms: self.terms.iter().map(|t| (t[0], t[1] as u32)).collect(),
            coefficients: self.coefficients.clone(),
        }
    }
}

/// The conditions the map was made at (its flags), which the transient's cycle model repeats.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Conditions {
    /// Ambient pressure (Pa).
    pub ambient_pa: f64,
    /// Ambient and manifold temperature (K).
    pub ambient_k: f64,
    /// Exhaust back pressure (Pa).
    pub exhaust_pa: f64,
    /// Exhaust temperature (K).
    pub exhaust_k: f64,
    /// Wall temperature (K).
    pub wall_k: f64,
    /// Valve discharge coefficient.
    pub valve_cd: f64,
    /// Throttle discharge coefficient.
    pub throttle_cd: f64,
    /// Burn duration (°).
    pub burn_deg: f64,
    /// Ignition delay (°).
    #[serde(default)]
    pub ignition_delay_deg: f64,
    /// Burn duration against speed, RPM:DEG pairs, if the map had one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub burn_map: Option<Vec<String>>,
    /// Ignition delay against speed, RPM:DEG pairs, if the map had one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay_map: Option<Vec<String>>,
    /// Wiebe a.
    pub wiebe_a: f64,
    /// Wiebe m.
    pub wiebe_m: f64,
    /// Air–fuel ratio.
    pub afr: f64,
    /// Lower heating value (MJ/kg).
    pub lhv_mj_kg: f64,
    /// Fuel H/C.
    pub fuel_hc: f64,
    /// The fuel of the flame-speed scaling of the burn (`--flame-speed`), if the map had it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flame_speed: Option<String>,
    /// Its reference mixture (`--flame-reference`: Pa, K, burned fraction), if given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flame_reference: Option<Vec<f64>>,
    /// The knock model's octane number (`--octane`), if the map had one: its spark is then
    /// knock-limited.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub octane: Option<f64>,
    /// The knock model's A (ms) and B (K) (`--knock-constants`), if given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub knock_constants: Option<Vec<f64>>,
    /// The knock-limited spark's margin (°, `--knock-margin-deg`), if given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub knock_margin_deg: Option<f64>,
    /// Steps per cycle.
    pub steps_per_cycle: usize,
    /// The Runge–Kutta error control (files before it: the default).
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
}

fn default_tolerance() -> f64 {
    crate::analytic::DEFAULT_TOLERANCE
}

/// The fit file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitFile {
    /// The engine's name (its file's `name`).
    pub engine: String,
    /// Number of cylinders.
    pub cylinders: usize,
    /// Displacement V_d, all cylinders (m³).
    pub displacement_m3: f64,
    /// Manifold temperature T_m (K).
    pub manifold_temperature_k: f64,
    /// The charge's gas constant (J/(kg·K)).
    pub gas_constant: f64,
    /// The charge's γ for the throttle's orifice flow.
    pub gamma: f64,
    /// Map points fitted.
    pub points: usize,
    /// "indicated" or "brake".
    pub torque: String,
    /// Chen–Flynn coefficients when the torque is brake torque.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chen_flynn: Option<[f64; 4]>,
    /// The spark the transient's cycle model runs at (° before TDC): the mean of the map's.
    pub spark_deg: f64,
    /// The map's own sparks, (rev/min, MAP (Pa), ° before TDC), where the map searched them
    /// (MBT or knock-limited) and they make a table: the spark map `transient --spark-map`
    /// follows. None for a map at a fixed spark or a spark list, and in fits made before it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spark_table: Option<Vec<[f64; 3]>>,
    /// The map's conditions.
    pub conditions: Conditions,
    /// η_v(p_m, N) against the manifold's density (Eq. 2.5).
    pub volumetric_efficiency: MapFit,
    /// Torque (N·m).
    pub torque_nm: MapFit,
}

/// One map row as the fit needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapPoint {
    /// Speed (rev/min).
    pub rpm: f64,
    /// Manifold pressure (Pa).
    pub map_pa: f64,
    /// Air per cylinder and cycle (kg).
    pub air_mass_kg_per_cycle: f64,
    /// Torque (N·m).
    pub torque_nm: f64,
    /// The spark used (° before TDC).
    pub spark_deg: f64,
    /// Whether the map searched it (MBT, or knock-limited) rather than being given it.
    pub spark_searched: bool,
}

/// A fit's spark map as a table of (MAP, rev/min) from its points (rev/min, MAP (Pa), °).
pub fn spark_table(points: &[[f64; 3]]) -> Result<MapTable, crate::analytic::AnalyticError> {
    MapTable::new(
        &points
            .iter()
            .map(|q| (q[1], q[0], q[2]))
            .collect::<Vec<_>>(),
    )
}

/// What the fit is made for, besides the points.
#[derive(Debug, Clone, PartialEq)]
pub struct FitContext {
    /// Engine name.
    pub engine: String,
    /// Cylinders.
    pub cylinders: usize,
    /// Displacement of one cylinder (m³).
    pub swept_volume: f64,
    /// The charge's gas constant (J/(kg·K)).
    pub gas_constant: f64,
    /// The charge's γ at the manifold temperature (the throttle's orifice flow).
    pub gamma: f64,
    /// Chen–Flynn coefficients if the map's torque is brake torque.
    pub chen_flynn: Option<[f64; 4]>,
    /// The map's conditions.
    pub conditions: Conditions,
}

/// One map's fit from its points (p (Pa), N (rev/min), z): its table, and its surface where
/// the points determine one. A map too small for the surface keeps its tables alone, and so
/// does one whose points leave a term undetermined (the only refusal left to
/// [`fit_surface`] once the table has taken the points as finite and they are as many as the
/// terms); [`MapFit::why_no_surface`] says which.
fn map_fit(what: &'static str, pts: &[(f64, f64, f64)]) -> Result<MapFit, FitError> {
    let refuse = |e: crate::analytic::AnalyticError| FitError::Fit {
        what,
        reason: e.to_string(),
    };
    MapTable::new(pts).map_err(refuse)?;
    let polynomial = if pts.len() >= surface_terms(pts).len() {
        fit_surface(pts).ok().map(|(s, rms)| SurfaceFit {
            terms: s.terms.iter().map(|&(i, j)| [i, j as i32]).collect(),
            coefficients: s.coefficients,
            rms,
        })
    } else {
        None
    };
    Ok(MapFit {
        points: pts.iter().map(|&(p, n, z)| [n, p, z]).collect(),
        polynomial,
    })
}

/// Fits the mean-value engine to a map's points: η_v = m_air/(p_m·V_s/(R·T_m)) per point
/// (Eq. 2.5 per cylinder and cycle, against the manifold's density) and the torque, each a
/// least-squares surface in (p_m, N).
pub fn fit_map(points: &[MapPoint], context: &FitContext) -> Result<FitFile, FitError> {
    let c = &context.conditions;
    let t_m = c.ambient_k;
    let eta: Vec<(f64, f64, f64)> = points
        .iter()
        .map(|p| {
            let density = p.map_pa / (context.gas_constant * t_m);
            (
                p.map_pa,
                p.rpm,
                p.air_mass_kg_per_cycle / (density * context.swept_volume),
            )
        })
        .collect();
    let torque: Vec<(f64, f64, f64)> = points
        .iter()
        .map(|p| (p.map_pa, p.rpm, p.torque_nm))
        .collect();
    // the mean of the points that fired (a misfiring point has no spark: NaN)
    let fired: Vec<f64> = points
        .iter()
        .map(|p| p.spark_deg)
        .filter(|s| !s.is_nan())
        .collect();
    if fired.is_empty() {
        return Err(FitError::Fit {
            what: "spark",
            reason: "no point of the map fired (every one misfired)".into(),
        });
    }
    let spark = fired.iter().sum::<f64>() / fired.len() as f64;
    // the sparks searched, as a table where they make one (a misfiring point has none)
    let sparks: Vec<[f64; 3]> = points
        .iter()
        .filter(|p| p.spark_searched && !p.spark_deg.is_nan())
        .map(|p| [p.rpm, p.map_pa, p.spark_deg])
        .collect();
    let spark_table = (!sparks.is_empty() && spark_table(&sparks).is_ok()).then_some(sparks);
    Ok(FitFile {
        engine: context.engine.clone(),
        cylinders: context.cylinders,
        displacement_m3: context.swept_volume * context.cylinders as f64,
        manifold_temperature_k: t_m,
        gas_constant: context.gas_constant,
        gamma: context.gamma,
        points: points.len(),
        torque: if context.chen_flynn.is_some() {
            "brake".into()
        } else {
            "indicated".into()
        },
        chen_flynn: context.chen_flynn,
        spark_deg: (spark * 10.0).round() / 10.0,
        spark_table,
        conditions: c.clone(),
        volumetric_efficiency: map_fit("volumetric efficiency", &eta)?,
        torque_nm: map_fit("torque", &torque)?,
    })
}

impl FitFile {
    /// The file as TOML text, with a comment saying what it is.
    pub fn to_toml(&self) -> String {
        format!(
            "# vengine mean-value engine (thesis Eq. 2.1, 2.2-2.4, 2.5) fitted to a map of {}\n{}",
            self.engine,
            toml::to_string(self).expect("a fit serialises")
        )
    }

    /// Reads and checks a fit file.
    pub fn read(path: &Path) -> Result<Self, FitError> {
        let name = path.display().to_string();
        let text = read_text(path, INPUT_LIMIT_BYTES).map_err(|reason| FitError::Read {
            path: name.clone(),
            reason,
        })?;
        Self::parse(&text, &name)
    }

    /// Parses and checks a fit file's text; `name` names it in errors (one line each).
    pub fn parse(text: &str, name: &str) -> Result<Self, FitError> {
        let name = name.to_string();
        let file: FitFile = toml::from_str(text).map_err(|e| FitError::Parse {
            path: name.clone(),
            message: e
                .message()
                .lines()
                .next()
                .unwrap_or("invalid TOML")
                .to_string(),
        })?;
        let invalid = |key: &'static str, value: f64, reason: &'static str| FitError::Invalid {
            path: name.clone(),
            key,
            value,
            reason,
        };
        let c = &file.conditions;
        for (key, value) in [
            ("displacement_m3", file.displacement_m3),
            ("manifold_temperature_k", file.manifold_temperature_k),
            ("gas_constant", file.gas_constant),
            ("conditions.ambient_pa", c.ambient_pa),
            ("conditions.ambient_k", c.ambient_k),
            ("conditions.exhaust_pa", c.exhaust_pa),
            ("conditions.exhaust_k", c.exhaust_k),
            ("conditions.wall_k", c.wall_k),
            ("conditions.throttle_cd", c.throttle_cd),
            ("conditions.valve_cd", c.valve_cd),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(invalid(key, value, "must be positive and finite"));
            }
        }
        // the transient repeats the map's error control: inf is fixed steps
        if c.tolerance.is_nan() || c.tolerance <= 0.0 {
            return Err(invalid(
                "conditions.tolerance",
                c.tolerance,
                "must be positive (inf: fixed steps)",
            ));
        }
        if !(file.gamma.is_finite() && file.gamma > 1.0 && file.gamma < 2.0) {
            return Err(invalid("gamma", file.gamma, "must be in (1, 2)"));
        }
        if file.cylinders == 0 {
            return Err(invalid("cylinders", 0.0, "must be at least 1"));
        }
        for (key, m) in [
            ("volumetric_efficiency", &file.volumetric_efficiency),
            ("torque_nm", &file.torque_nm),
        ] {
            if let Err(e) = m.table() {
                return Err(FitError::Table {
                    path: name.clone(),
                    key: match key {
                        "torque_nm" => "torque_nm.points",
                        _ => "volumetric_efficiency.points",
                    },
                    reason: e.to_string(),
                });
            }
            let Some(s) = &m.polynomial else {
                continue;
            };
            if s.terms.is_empty()
                || s.terms.len() != s.coefficients.len()
                || s.coefficients.iter().any(|c| !c.is_finite())
                || s.terms
                    .iter()
                    .any(|t| !(-1..=4).contains(&t[0]) || !(0..=4).contains(&t[1]))
            {
                return Err(invalid(
                    key,
                    s.terms.len() as f64,
                    "needs as many finite coefficients as terms, powers from -1 (of p) or 0 to 4",
                ));
            }
        }
        if let Some(sparks) = &file.spark_table {
            if let Some(q) = sparks.iter().find(|q| !(-90.0..=90.0).contains(&q[2])) {
                return Err(invalid(
                    "spark_table",
                    q[2],
                    "a spark must be within 90° of TDC",
                ));
            }
            if let Err(e) = spark_table(sparks) {
                return Err(FitError::Table {
                    path: name.clone(),
                    key: "spark_table",
                    reason: e.to_string(),
                });
            }
        }
        match (file.torque.as_str(), file.chen_flynn) {
            ("indicated", None) | ("brake", Some(_)) => {}
            _ => {
                return Err(invalid(
                    "torque",
                    f64::NAN,
                    "must be \"indicated\", or \"brake\" with chen_flynn",
                ))
            }
        }
        Ok(file)
    }

    /// The mean-value engine of the fit with a manifold of `manifold_volume` (m³): with the
    /// map's tables, or (`polynomial`) with their least-squares surfaces. A fit read by
    /// [`FitFile::parse`] has tables that make one; a fit built otherwise may not (the error
    /// names the table's points).
    pub fn engine(
        &self,
        manifold_volume: f64,
        polynomial: bool,
    ) -> Result<MeanValueEngine, crate::analytic::AnalyticError> {
        let calibration = |m: &MapFit| {
            Ok(match (polynomial, &m.polynomial) {
                (true, Some(s)) => Calibration::Polynomial(s.surface()),
                (true, None) => {
                    return Err(crate::analytic::AnalyticError::OutOfRange {
                        parameter: "polynomial",
                        value: m.points.len() as f64,
                        reason: format!(
                            "the fit holds no polynomial surfaces: {}; use its tables \
                             (without --polynomial) or map more points",
                            m.why_no_surface()
                        ),
                    })
                }
                (false, _) => Calibration::Table(m.table()?),
            })
        };
        Ok(MeanValueEngine {
            displacement: self.displacement_m3,
            manifold_volume,
            manifold_temperature: self.manifold_temperature_k,
            gas: OrificeGas {
                gamma: self.gamma,
                gas_constant: self.gas_constant,
            },
            volumetric_efficiency: calibration(&self.volumetric_efficiency)?,
            torque: calibration(&self.torque_nm)?,
        })
    }
}

/// What a map's rows were computed with, kept beside its `--output` (as `<output>.run.toml`)
/// so that a resumed map adds rows only of the same engine and conditions: a row made at
/// another tolerance, burn or ambient would otherwise sit silently beside the new ones.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapRun {
    /// The engine's name.
    pub engine: String,
    /// FNV-1a 64-bit digest of the engine file's text (the built-in engine's own text when
    /// none is given), in hex: an edited engine file is another engine.
    pub engine_digest: String,
    /// Cycles run per point.
    pub cycles: usize,
    /// Whether the spark was held at the given one (no MBT search).
    pub fixed_spark: bool,
    /// The Chen–Flynn coefficients, if given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chen_flynn: Option<[f64; 4]>,
    /// The map's conditions.
    pub conditions: Conditions,
}

impl MapRun {
    /// The record's file for a map written to `output`: `<output>.run.toml`.
    pub fn path_for(output: &Path) -> std::path::PathBuf {
        let mut name = output.as_os_str().to_owned();
        name.push(".run.toml");
        name.into()
    }

    /// FNV-1a 64-bit digest of `text`, in hex.
    ///
    /// ```
    /// // the FNV-1a offset basis for the empty text, and the published digest of "a"
    /// assert_eq!(vengine::mean_value_file::MapRun::digest(""), "cbf29ce484222325");
    /// assert_eq!(vengine::mean_value_file::MapRun::digest("a"), "af63dc4c8601ec8c");
    /// ```
    pub fn digest(text: &str) -> String {
        let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
        for byte in text.bytes() {
            hash ^= u64::from(byte);
            hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        }
        format!("{hash:016x}")
    }

    /// The record as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a map run is plain data")
    }

    /// The keys (dotted, `conditions.afr`) whose values differ between two records, or that
    /// only one of them has.
    pub fn differences(&self, other: &Self) -> Vec<String> {
        fn flat(prefix: &str, v: &toml::Value, out: &mut Vec<(String, String)>) {
            match v {
                toml::Value::Table(t) => {
                    for (k, v) in t {
                        let key = if prefix.is_empty() {
                            k.clone()
                        } else {
                            format!("{prefix}.{k}")
                        };
                        flat(&key, v, out);
                    }
                }
                other => out.push((prefix.to_string(), other.to_string())),
            }
        }
        let table = |r: &Self| {
            let mut out = Vec::new();
            flat(
                "",
                &toml::Value::try_from(r).expect("a map run is plain data"),
                &mut out,
            );
            out
        };
        let (a, b) = (table(self), table(other));
        let mut keys: Vec<String> = a
            .iter()
            .filter(|e| !b.contains(e))
            .chain(b.iter().filter(|e| !a.contains(e)))
            .map(|e| e.0.clone())
            .collect();
        keys.sort();
        keys.dedup();
        keys
    }

    /// Reads a record, or says in one line why it cannot.
    pub fn read(path: &Path) -> Result<Self, String> {
        let text = read_text(path, INPUT_LIMIT_BYTES)
            .map_err(|e| format!("{}: cannot read it: {e}", path.display()))?;
        toml::from_str(&text)
            .map_err(|e| format!("{}: not a map run record: {}", path.display(), e.message()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A map's run record: its digest FNV-1a's (the published 64-bit vector for "foobar",
    /// 85944171f73967e8), its file beside the output, written and read back whole, and the
    /// keys two records differ in, dotted, each once, including one only one of them has.
    #[test]
    fn a_map_run_record_reads_back_and_names_what_differs() {
        assert_eq!(MapRun::digest("foobar"), "85944171f73967e8");
        assert_eq!(
            MapRun::path_for(Path::new("maps/map.csv")),
            Path::new("maps/map.csv.run.toml")
        );
        let conditions = FitFile::parse(include_str!("../docs/map/mean-value.toml"), "fit")
            .unwrap()
            .conditions;
        let run = MapRun {
            engine: "thesis-appendix-a".into(),
            engine_digest: MapRun::digest("an engine file"),
            cycles: 5,
            fixed_spark: false,
            chen_flynn: None,
            conditions,
        };
        let dir = crate::scratch::ScratchDir::new("map-run-record");
        let path = MapRun::path_for(&dir.join("map.csv"));
        std::fs::write(&path, run.to_toml()).unwrap();
        assert_eq!(MapRun::read(&path).unwrap(), run);
        assert!(run.differences(&run.clone()).is_empty());
        let mut other = run.clone();
        other.cycles = 6;
        other.conditions.afr = 13.0;
        other.conditions.octane = Some(95.0);
        other.chen_flynn = Some([1e5, 0.005, 400.0, 0.1]);
        assert_eq!(
            run.differences(&other),
            [
                "chen_flynn",
                "conditions.afr",
                "conditions.octane",
                "cycles"
            ]
        );
        assert_eq!(other.differences(&run), run.differences(&other));
        // not a record: one line naming the file
        std::fs::write(&path, "engine = 3").unwrap();
        let e = MapRun::read(&path).unwrap_err();
        assert!(
            e.starts_with(&format!("{}: not a map run record: ", path.display()))
                && !e.contains('\n'),
            "{e}"
        );
    }

    /// Four points of a 2 L four, R·T_m = 287·300 = 86 100 J/kg: at 86 100 Pa the manifold
    /// holds 1 kg/m³, at 43 050 Pa 0.5, so η_v = m_air/(ρ·V_s) with V_s = 0.5 L is 0.8, 0.7,
    /// 0.9, 0.8 for 0.4, 0.175, 0.45, 0.2 g a cycle. The spark the transient runs at is the
    /// mean of the points that fired (10, 20 and 15.04°: 15.0133, to 0.1°), its table the
    /// sparks the map searched and fired (the first two; the third misfired, the fourth was
    /// given).
    #[test]
    fn a_fit_takes_each_point_s_volumetric_efficiency_against_the_manifold_s_density() {
        let conditions = FitFile::parse(include_str!("../docs/map/mean-value.toml"), "fit")
            .unwrap()
            .conditions;
        let context = |chen_flynn| FitContext {
            engine: "four".into(),
            cylinders: 4,
            swept_volume: 0.5e-3,
            gas_constant: 287.0,
            gamma: 1.4,
            chen_flynn,
            conditions: Conditions {
                ambient_k: 300.0,
                ..conditions.clone()
            },
        };
        let point = |rpm, map_pa, grams: f64, torque_nm, spark_deg, spark_searched| MapPoint {
            rpm,
            map_pa,
            air_mass_kg_per_cycle: grams * 1e-3,
            torque_nm,
            spark_deg,
            spark_searched,
        };
        let points = [
            point(1000.0, 86_100.0, 0.4, 50.0, 10.0, true),
            point(1000.0, 43_050.0, 0.175, 20.0, 20.0, true),
            point(2000.0, 86_100.0, 0.45, 60.0, f64::NAN, true),
            point(2000.0, 43_050.0, 0.2, 25.0, 15.04, false),
        ];
        let fit = fit_map(&points, &context(None)).unwrap();
        let expected = [0.8, 0.7, 0.9, 0.8];
        for (k, (q, p)) in fit
            .volumetric_efficiency
            .points
            .iter()
            .zip(&points)
            .enumerate()
        {
            assert_eq!((q[0], q[1]), (p.rpm, p.map_pa), "{k}");
            assert!((q[2] - expected[k]).abs() < 1e-15, "{k}: {}", q[2]);
        }
        let torques: Vec<[f64; 3]> = points
            .iter()
            .map(|p| [p.rpm, p.map_pa, p.torque_nm])
            .collect();
        assert_eq!(fit.torque_nm.points, torques);
        assert_eq!(fit.spark_deg, 15.0);
        assert_eq!(
            fit.spark_table,
            Some(vec![[1000.0, 86_100.0, 10.0], [1000.0, 43_050.0, 20.0]])
        );
        assert_eq!((fit.points, fit.cylinders), (4, 4));
        assert!((fit.displacement_m3 - 2e-3).abs() < 1e-18);
        assert_eq!(fit.manifold_temperature_k, 300.0);
        assert_eq!(fit.torque, "indicated");
        // brake torque with its friction's coefficients
        let brake = fit_map(&points, &context(Some([1e5, 0.005, 400.0, 0.1]))).unwrap();
        assert_eq!(brake.torque, "brake");
        // one searched spark makes no table (a speed needs two pressures): none is kept
        let lone = [
            points[0],
            MapPoint {
                spark_searched: false,
                ..points[1]
            },
            points[2],
            points[3],
        ];
        assert_eq!(fit_map(&lone, &context(None)).unwrap().spark_table, None);
        // a map no point of which fired has no spark to run at
        let misfired = points.map(|p| MapPoint {
            spark_deg: f64::NAN,
            ..p
        });
        assert_eq!(
            fit_map(&misfired, &context(None)).unwrap_err().to_string(),
            "cannot fit the map's spark: no point of the map fired (every one misfired)"
        );
    }

    /// A map's surface where its points determine one; where they are too few or leave a
    /// term undetermined, its tables alone, and the reason says which.
    #[test]
    fn a_map_keeps_its_tables_alone_where_its_points_determine_no_surface() {
        // one speed, four throttles' pressures: the four terms 1, P, P², 1/P
        let at = |pressures: [f64; 4]| {
            pressures.map(|p| (p, 3000.0, 0.2 + 0.6 * p * 1e-5 + 0.05 * 1e5 / p))
        };
        let spread = map_fit("torque", &at([0.3e5, 0.5e5, 0.8e5, 0.99e5])).unwrap();
        let surface = spread.polynomial.as_ref().unwrap();
        assert_eq!(surface.terms, vec![[0, 0], [1, 0], [2, 0], [-1, 0]]);
        assert!(surface.rms < 1e-12);
        // the two widest throttles a tenth of a pascal apart at wide-open throttle: the
        // table holds them, the surface's curvature would rest on that difference (its last
        // pivot 1.3e-14 of its column; at 1 Pa apart, 1.3e-12, it is fitted)
        let close = map_fit("torque", &at([0.3e5, 0.5e5, 99_000.0, 99_000.1])).unwrap();
        assert!(close.polynomial.is_none());
        let pascal = map_fit("torque", &at([0.3e5, 0.5e5, 99_000.0, 99_001.0])).unwrap();
        assert!(pascal.polynomial.is_some());
        assert_eq!(
            close.table().unwrap().at(99_000.0, 3000.0),
            at([99_000.0; 4])[0].2
        );
        assert_eq!(
            close.why_no_surface(),
            "its map's 4 points leave one of the surface's 4 terms undetermined (manifold \
             pressures too close together)"
        );
        let few = map_fit("torque", &at([0.3e5, 0.5e5, 0.8e5, 0.99e5])[..3]).unwrap();
        assert!(few.polynomial.is_some());
        let two_speeds = [
            (0.3e5, 1000.0, 1.0),
            (0.5e5, 1000.0, 2.0),
            (0.4e5, 3000.0, 1.5),
            (0.6e5, 3000.0, 2.5),
        ];
        let too_few = map_fit("torque", &two_speeds).unwrap();
        assert!(too_few.polynomial.is_none());
        assert_eq!(
            too_few.why_no_surface(),
            "its map's 4 points are fewer than the surface's 6 terms"
        );
    }
}
