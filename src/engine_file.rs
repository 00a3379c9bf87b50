//! The engine file (TOML), as `shared/interfaces.md` defines it, and its validation.
//!
//! Parsing is strict: unknown keys are errors (they are typos), every value is checked for
//! physical sense, and every message names the file, the key and the reason.

use crate::logs::{read_text, INPUT_LIMIT_BYTES};
use serde::Deserialize;
use std::f64::consts::PI;
use std::path::Path;
use thiserror::Error;
use vengine_analytic::{
    phases_from_firing_order, phases_from_layout, tdc_engine_angles, AnalyticError, CrankGeometry,
    Cranktrain, Engine, MassProperties, Mechanism, Placement, Strokes,
};

/// The thesis' Appendix A engine with documented assumed masses: the engine used when no
/// `--engine` is given. Identical to `examples/engines/appendix-a.toml`.
pub const BUILTIN_ENGINE_TOML: &str = include_str!("../examples/engines/appendix-a.toml");

/// Name shown for the built-in engine in messages.
pub const BUILTIN_ENGINE_SOURCE: &str = "<built-in appendix-a engine>";

/// Why an engine file was rejected.
#[derive(Debug, Error)]
pub enum EngineFileError {
    /// The file could not be read.
    #[error("{path}: cannot read the engine file: {error}")]
    Read {
        /// The file.
        path: String,
        /// The I/O error (part of the message, not a separate cause).
        error: std::io::Error,
    },
    /// The file is not valid TOML, or has a key of the wrong type, a missing key or an unknown
    /// key.
    #[error("{path}:{line}:{column}: {reason}")]
    Syntax {
        /// The file.
        path: String,
        /// 1-based line of the offending text.
        line: usize,
        /// 1-based column of the offending text.
        column: usize,
        /// The parser's reason, naming the key.
        reason: String,
    },
    /// A value makes no physical sense.
    #[error("{path}: {key}: {reason}")]
    Invalid {
        /// The file.
        path: String,
        /// The key, with its section (`crank.rod_length_m`).
        key: String,
        /// Why.
        reason: String,
    },
    /// A command needs a section the file does not have.
    #[error("{path}: {needed_by} needs the [{section}] section, which the file does not have")]
    MissingSection {
        /// The file.
        path: String,
        /// The section name.
        section: &'static str,
        /// What needs it.
        needed_by: String,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEngine {
    name: Option<String>,
    strokes: i64,
    firing_order: Option<Vec<i64>>,
    phases_deg: Option<Vec<f64>>,
    crank: RawCrank,
    cylinder: Option<Vec<RawCylinder>>,
    masses: Option<RawMasses>,
    throttle: Option<RawThrottle>,
    valves: Option<RawValves>,
    cams: Option<RawCams>,
    manifolds: Option<RawManifolds>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawManifolds {
    intake_volume_m3: Option<f64>,
    exhaust_volume_m3: Option<f64>,
    tailpipe_area_m2: Option<f64>,
}

/// The `[manifolds]` section, validated (SI units): the volumes the whole engine's cycle
/// model (`vengine transient`) breathes through when no flag gives them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManifoldsSection {
    /// The intake manifold's volume, plenum and runners (m³), if given.
    pub intake_volume: Option<f64>,
    /// The exhaust manifold's volume (m³), if given, with its tailpipe's effective area
    /// (m², if given).
    pub exhaust: Option<(f64, Option<f64>)>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCylinder {
    #[serde(default)]
    bank_deg: f64,
    pin_deg: Option<f64>,
    z_m: f64,
    phase_deg: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCams {
    intake: Option<RawCam>,
    exhaust: Option<RawCam>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCam {
    base_diameter_m: Option<f64>,
    max_lift_m: Option<f64>,
    opening_deg: Option<f64>,
    closing_deg: Option<f64>,
    dwell_deg: Option<f64>,
    smoothing: Option<f64>,
    profile: Option<String>,
    lift: Option<String>,
    resample: Option<usize>,
    smooth_half_span: Option<usize>,
    smooth_degree: Option<usize>,
    smooth_passes: Option<usize>,
    #[serde(default)]
    direction: RawDirection,
    #[serde(default)]
    follower: RawFollower,
    roller_radius_m: Option<f64>,
    peak_crank_deg: f64,
    #[serde(default)]
    clearance_m: f64,
    #[serde(default = "one")]
    rocker_ratio: f64,
    phasing_rpm: Option<Vec<f64>>,
    phasing_deg: Option<Vec<f64>>,
    rocker_rpm: Option<Vec<f64>>,
    rocker_ratio_map: Option<Vec<f64>>,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
enum RawDirection {
    #[default]
    Ccw,
    Cw,
}

#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
enum RawFollower {
    #[default]
    Flat,
    Roller,
}

/// The follower a lobe drives (Ch. 5.2; the roller beyond the thesis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Follower {
    /// A flat face (the thesis' follower): it touches the lobe's convex hull.
    Flat,
    /// An in-line roller of this radius (m).
    Roller(f64),
}

/// A camshaft's lobe: designed, or a profile read from a file.
#[derive(Debug, Clone, PartialEq)]
pub enum LobeShape {
    /// A designed lobe (Eq. 5.3–5.6), its nose at cam angle 0.
    Designed(vengine_analytic::CamLobe),
    /// A lobe profile read from a file (`cam solve`'s format), resampled and smoothed as the
    /// section asks, then turned so that its centreline (the midpoint of its flanks at half
    /// its peak lift) is at cam angle 0.
    Profile {
        /// The file, as resolved against the engine file's directory.
        path: String,
        /// (cam angle (rad), radius (m)) points around the lobe.
        points: Vec<(f64, f64)>,
        /// The base circle's radius, lift measured from it (m): half the section's
        /// `base_diameter_m`, else the profile's smallest radius.
        base_radius: f64,
    },
    /// A follower lift curve read from a lift file (`cam time`'s format: the thesis' contact
    /// solver's output or `cam solve`'s CSV), over the 720° cycle, used as it is.
    Lift {
        /// The file, as resolved against the engine file's directory.
        path: String,
        /// The follower's lift (m) at the file's evenly stepped crank angles from 0 to 720°,
        /// read between them by straight lines.
        curve: vengine_analytic::LiftCurve,
        /// The crank angle of the curve's centreline in the file (rad): the midpoint of its
        /// flanks at half its peak lift.
        centre: f64,
        /// The base circle of the lobe drawn for it (m): one on which a flat face makes this
        /// lift with a convex lobe (see [`lift_drawing_base`]).
        base_radius: f64,
        /// The drawn lobe's sense of rotation.
        counter_clockwise: bool,
    },
}

impl LobeShape {
    /// (cam angle (rad), radius (m)) points around the lobe: `points` of a designed lobe, a
    /// profile's own.
    pub fn outline(&self, points: usize) -> Vec<(f64, f64)> {
        match self {
            Self::Designed(lobe) => lobe.profile(points),
            Self::Profile { points, .. } => points.clone(),
            Self::Lift {
                curve,
                centre,
                base_radius,
                counter_clockwise,
                ..
            } => lift_outline(curve, *centre, *base_radius, *counter_clockwise, points),
        }
    }

    /// The follower's lift (m) at cam angle `cam_angle` (rad) from the lobe's centreline, for
    /// a lobe given as its lift curve (`None` for a lobe whose lift is solved from its shape).
    pub fn given_lift(&self, cam_angle: f64) -> Option<f64> {
        match self {
            Self::Lift { curve, centre, .. } => Some(curve.at(centre + 2.0 * cam_angle)),
            _ => None,
        }
    }

    /// The base-circle radius lift is measured from (m).
    pub fn base_radius(&self) -> f64 {
        match self {
            Self::Designed(lobe) => 0.5 * lobe.base_diameter,
            Self::Profile { base_radius, .. } | Self::Lift { base_radius, .. } => *base_radius,
        }
    }

    /// The follower's peak lift (m): the largest radius less the base radius.
    pub fn max_lift(&self) -> f64 {
        match self {
            Self::Designed(lobe) => lobe.max_lift,
            Self::Profile {
                points,
                base_radius,
                ..
            } => points.iter().map(|p| p.1).fold(0.0, f64::max) - base_radius,
            Self::Lift { curve, .. } => curve.samples().iter().cloned().fold(0.0, f64::max),
        }
    }
}

/// The centreline of a lift curve sampled evenly over the 720° cycle: the crank angle (rad)
/// midway between its flanks where each crosses half its peak lift, each crossing between
/// two samples by a straight line (the degree wheel's equal-lift construction). `None` if the
/// curve never falls to half its peak or has no lift.
fn lift_centreline(lift: &[f64]) -> Option<f64> {
    let n = lift.len();
    let (top, peak) = lift
        .iter()
        .enumerate()
        .fold((0, f64::NEG_INFINITY), |best, (k, &l)| {
            if l > best.1 {
                (k, l)
            } else {
                best
            }
        });
    if peak <= 0.0 {
        return None;
    }
    let half = 0.5 * peak;
    let step = 4.0 * PI / n as f64;
    // from the peak, the last sample at or above half lift each way, and the crossing beyond it
    let crossing = |direction: isize| -> Option<f64> {
        (1..n as isize).find_map(|d| {
            let k = (top as isize + direction * d).rem_euclid(n as isize) as usize;
            let inner = (top as isize + direction * (d - 1)).rem_euclid(n as isize) as usize;
            (lift[k] < half).then(|| {
                let t = (lift[inner] - half) / (lift[inner] - lift[k]);
                (top as f64 + direction as f64 * (d as f64 - 1.0 + t)) * step
            })
        })
    };
    let (opening, closing) = (crossing(-1)?, crossing(1)?);
    Some((0.5 * (opening + closing)).rem_euclid(4.0 * PI))
}

/// The base circle (m) of the lobe drawn for a lift curve: twice its peak lift, or more where a
/// flat face needs it to make the curve with a convex lobe. A flat face's lobe has the radius of
/// curvature h + h″ at the contact (h = base + lift, against cam angle), which must not be
/// negative; so the base is at least the largest −(lift + lift″) at the drawing's 0.5° of cam
/// angle, and a tenth of the peak more.
pub fn lift_drawing_base(curve: &vengine_analytic::LiftCurve, centre: f64) -> f64 {
    let peak = curve.samples().iter().cloned().fold(0.0, f64::max);
    let d = PI / 360.0;
    let at = |phi: f64| curve.at(centre + 2.0 * phi);
    let needed = (0..720)
        .map(|k| {
            let phi = k as f64 * d;
            let curvature = (at(phi + d) - 2.0 * at(phi) + at(phi - d)) / (d * d);
            -(at(phi) + curvature)
        })
        .fold(0.0, f64::max);
    (2.0 * peak).max(needed + 0.1 * peak)
}

/// The lobe drawn for a lift curve: the outline on which a flat face makes it, the envelope of
/// the face's lines, `p(β) = h(β)·u(β) + h′(β)·u′(β)` with `u(β) = (sin β, cos β)` the face's
/// normal, `h(β) = base + lift(s_r·β)` its distance from the cam centre (s_r = ±1 the sense of
/// rotation; the flat-follower solver's frame) and h′ by central differences at the outline's
/// step. As (cam angle, radius) points, `points` of them, in order round the lobe.
fn lift_outline(
    curve: &vengine_analytic::LiftCurve,
    centre: f64,
    base_radius: f64,
    counter_clockwise: bool,
    points: usize,
) -> Vec<(f64, f64)> {
    let s_r = if counter_clockwise { 1.0 } else { -1.0 };
    let d = 2.0 * PI / points as f64;
    let h = |beta: f64| base_radius + curve.at(centre + 2.0 * s_r * beta);
    (0..points)
        .map(|k| {
            let beta = k as f64 * d;
            let slope = (h(beta + d) - h(beta - d)) / (2.0 * d);
            let (s, c) = beta.sin_cos();
            let (x, y) = (h(beta) * s + slope * c, h(beta) * c - slope * s);
            (x.atan2(y).rem_euclid(2.0 * PI), x.hypot(y))
        })
        .collect()
}

/// One camshaft's lobe and timing, validated (SI units, radians).
#[derive(Debug, Clone, PartialEq)]
pub struct CamSection {
    /// The lobe.
    pub shape: LobeShape,
    /// The lobe's sense of rotation seen from the follower: counter-clockwise (the default).
    pub counter_clockwise: bool,
    /// The follower it drives.
    pub follower: Follower,
    /// Crank angle of peak lift in cylinder 1's cycle (rad, 0 = firing TDC); for a profile,
    /// of its centreline.
    pub peak_angle: f64,
    /// Follower-to-valve clearance (m).
    pub clearance: f64,
    /// Rocker ratio against speed.
    pub rocker_ratio: vengine_analytic::RpmMap,
    /// Cam phasing against speed (crank rad, positive advances).
    pub phasing: vengine_analytic::RpmMap,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCrank {
    crank_radius_m: f64,
    rod_length_m: f64,
    crank_offset_m: f64,
    pin_offset_m: f64,
    bore_m: f64,
    compression_ratio: f64,
    crankcase_volume_tdc_m3: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMasses {
    piston_kg: f64,
    rod_kg: f64,
    rod_cg_from_big_end_m: f64,
    rod_inertia_kg_m2: f64,
    crankshaft_inertia_kg_m2: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawThrottle {
    bore_m: f64,
    shaft_diameter_m: f64,
    closed_angle_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawValves {
    intake: Option<RawValve>,
    exhaust: Option<RawValve>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawValve {
    count_per_cylinder: i64,
    head_diameter_m: f64,
    inner_seat_diameter_m: f64,
    stem_diameter_m: f64,
    seat_angle_deg: f64,
    /// (L/D, C_D) points, optional.
    discharge: Option<Vec<[f64; 2]>>,
}

/// The crank section, validated (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrankSection {
    /// K (m).
    pub crank_radius: f64,
    /// L (m).
    pub rod_length: f64,
    /// O_c (m).
    pub crank_offset: f64,
    /// O_p (m).
    pub pin_offset: f64,
    /// B (m).
    pub bore: f64,
    /// r.
    pub compression_ratio: f64,
    /// V_cTDC (m³), crankcase volume with cylinder 1 at TDC.
    pub crankcase_volume_tdc: Option<f64>,
}

/// The masses section, validated (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassesSection {
    /// Piston, pin, rings, clips, and the rod, crankshaft inertias.
    pub properties: MassProperties,
    /// L_c (m).
    pub rod_cg_from_big_end: f64,
}

/// The throttle section, validated (SI units, radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrottleSection {
    /// Throttle bore D_th (m).
    pub bore: f64,
    /// Throttle shaft diameter D_sh (m).
    pub shaft_diameter: f64,
    /// Plate angle when closed, θ_thC (rad).
    pub closed_angle: f64,
}

/// One valve set (intake or exhaust), validated (SI units, radians).
#[derive(Debug, Clone, PartialEq)]
pub struct ValveSection {
    /// Valves of this kind per cylinder.
    pub count_per_cylinder: u32,
    /// Head diameter D (m).
    pub head_diameter: f64,
    /// Inner seat (port) diameter D_i (m).
    pub inner_seat_diameter: f64,
    /// Stem diameter d (m).
    pub stem_diameter: f64,
    /// Seat angle (rad).
    pub seat_angle: f64,
    /// The discharge coefficient against lift over head diameter, (L/D, C_D) points (the
    /// `discharge` key), if the file maps it.
    pub discharge: Option<Vec<(f64, f64)>>,
}

/// An engine file, parsed and validated.
#[derive(Debug, Clone, PartialEq)]
pub struct EngineFile {
    /// Where it came from (a path, or [`BUILTIN_ENGINE_SOURCE`]).
    pub source: String,
    /// The engine's name.
    pub name: String,
    /// Strokes per cycle.
    pub strokes: Strokes,
    /// The firing order, when the file gives one.
    pub firing_order: Option<Vec<i64>>,
    /// Phase of every cylinder (rad), by cylinder number − 1.
    pub phases: Vec<f64>,
    /// Where every cylinder sits, from the `[[cylinder]]` table; `None` for an inline engine
    /// described by `firing_order` or `phases_deg` alone (upright, 1.2 bores apart).
    pub placements: Option<Vec<Placement>>,
    /// `[crank]`.
    pub crank: CrankSection,
    /// `[masses]`, if present.
    pub masses: Option<MassesSection>,
    /// `[throttle]`, if present.
    pub throttle: Option<ThrottleSection>,
    /// `[valves.intake]`, if present.
    pub intake_valves: Option<ValveSection>,
    /// `[valves.exhaust]`, if present.
    pub exhaust_valves: Option<ValveSection>,
    /// `[cams.intake]`, if present.
    pub intake_cam: Option<CamSection>,
    /// `[cams.exhaust]`, if present.
    pub exhaust_cam: Option<CamSection>,
    /// `[manifolds]`, if present.
    pub manifolds: Option<ManifoldsSection>,
}

impl EngineFile {
    /// Reads and validates the engine file at `path`.
    pub fn load(path: &Path) -> Result<Self, EngineFileError> {
        let shown = path.display().to_string();
        let text = read_text(path, INPUT_LIMIT_BYTES).map_err(|error| EngineFileError::Read {
            path: shown.clone(),
            error,
        })?;
        Self::parse(&text, &shown)
    }

    /// The built-in engine (thesis Appendix A, assumed masses).
    pub fn builtin() -> Self {
        Self::parse(BUILTIN_ENGINE_TOML, BUILTIN_ENGINE_SOURCE)
            .expect("the built-in engine file is valid (tested)")
    }

    /// Parses and validates engine-file text; `source` names it in messages.
    pub fn parse(text: &str, source: &str) -> Result<Self, EngineFileError> {
        let raw: RawEngine = toml::from_str(text).map_err(|e| syntax_error(text, source, &e))?;
        let invalid = |key: &str, reason: String| EngineFileError::Invalid {
            path: source.to_string(),
            key: key.to_string(),
            reason,
        };
        let strokes = Strokes::from_count(raw.strokes)
            .map_err(|_| invalid("strokes", format!("is {}; it must be 2 or 4", raw.strokes)))?;

        let c = &raw.crank;
        for (key, value) in [
            ("crank.crank_radius_m", c.crank_radius_m),
            ("crank.rod_length_m", c.rod_length_m),
            ("crank.crank_offset_m", c.crank_offset_m),
            ("crank.pin_offset_m", c.pin_offset_m),
            ("crank.bore_m", c.bore_m),
            ("crank.compression_ratio", c.compression_ratio),
        ] {
            if !value.is_finite() {
                return Err(invalid(
                    key,
                    format!("must be a finite number, got {value}"),
                ));
            }
        }
        let crank = CrankSection {
            crank_radius: c.crank_radius_m,
            rod_length: c.rod_length_m,
            crank_offset: c.crank_offset_m,
            pin_offset: c.pin_offset_m,
            bore: c.bore_m,
            compression_ratio: c.compression_ratio,
            crankcase_volume_tdc: c.crankcase_volume_tdc_m3,
        };

        let masses = match &raw.masses {
            None => None,
            Some(m) => {
                let properties = MassProperties {
                    piston_mass: m.piston_kg,
                    rod_mass: m.rod_kg,
                    rod_inertia: m.rod_inertia_kg_m2,
                    crankshaft_inertia: m.crankshaft_inertia_kg_m2,
                }
                .validated()
                .map_err(|e| analytic_to_file(source, e))?;
                Some(MassesSection {
                    properties,
                    rod_cg_from_big_end: m.rod_cg_from_big_end_m,
                })
            }
        };

        // Geometry check (with the rod CG when the masses give it, else at the big end).
        let geometry = geometry_of(&crank, masses.map_or(0.0, |m| m.rod_cg_from_big_end));
        let mechanism = Mechanism::new(geometry).map_err(|e| analytic_to_file(source, e))?;

        let (firing_order, phases, placements) = match &raw.cylinder {
            None => {
                let (order, phases) =
                    phases_of(strokes, &raw.firing_order, &raw.phases_deg, source)?;
                (order, phases, None)
            }
            Some(table) => {
                let (order, phases, placements) = layout_of(strokes, &raw, table, source)?;
                (order, phases, Some(placements))
            }
        };
        // Phase rules (cylinder 1 at 0, all within one cycle) live in Engine::new.
        let mut engine = Engine::new(mechanism, strokes, phases.clone()).map_err(|e| {
            let key = match (&raw.cylinder, &firing_order) {
                (Some(_), None) => "cylinder.phase_deg",
                (_, Some(_)) => "firing_order",
                (None, None) => "phases_deg",
            };
            invalid(key, strip_analytic_prefix(&e))
        })?;
        if let Some(p) = &placements {
            engine = engine
                .with_placements(p)
                .map_err(|e| invalid("cylinder", strip_analytic_prefix(&e)))?;
        }

        if let Some(v) = crank.crankcase_volume_tdc {
            check_crankcase(&engine, v).map_err(|r| invalid("crank.crankcase_volume_tdc_m3", r))?;
        }

        let throttle = match &raw.throttle {
            None => None,
            Some(t) => Some(validate_throttle(t).map_err(|(k, r)| invalid(k, r))?),
        };
        let manifolds = match &raw.manifolds {
            None => None,
            Some(m) => {
                // the flags' ranges: (0, 1000] litres, a tailpipe of (0, 100000] mm²
                for (key, value, most) in [
                    ("manifolds.intake_volume_m3", m.intake_volume_m3, 1.0),
                    ("manifolds.exhaust_volume_m3", m.exhaust_volume_m3, 1.0),
                    ("manifolds.tailpipe_area_m2", m.tailpipe_area_m2, 0.1),
                ] {
                    if let Some(v) = value {
                        if !(v.is_finite() && v > 0.0 && v <= most) {
                            return Err(invalid(key, format!("is {v}; it must be in (0, {most}]")));
                        }
                    }
                }
                if m.tailpipe_area_m2.is_some() && m.exhaust_volume_m3.is_none() {
                    return Err(invalid(
                        "manifolds.tailpipe_area_m2",
                        "is the exhaust volume's outlet: it needs manifolds.exhaust_volume_m3"
                            .into(),
                    ));
                }
                Some(ManifoldsSection {
                    intake_volume: m.intake_volume_m3,
                    exhaust: m.exhaust_volume_m3.map(|v| (v, m.tailpipe_area_m2)),
                })
            }
        };
        let (intake_valves, exhaust_valves) = match &raw.valves {
            None => (None, None),
            Some(v) => (
                match &v.intake {
                    None => None,
                    Some(x) => {
                        Some(validate_valve(x, "valves.intake").map_err(|(k, r)| invalid(&k, r))?)
                    }
                },
                match &v.exhaust {
                    None => None,
                    Some(x) => {
                        Some(validate_valve(x, "valves.exhaust").map_err(|(k, r)| invalid(&k, r))?)
                    }
                },
            ),
        };
        // the valve heads must fit in the cylinder head: their areas together under the bore's
        // (necessary, not sufficient, for circles to pack into a circle)
        let heads: Vec<(&str, &ValveSection)> =
            [("intake", &intake_valves), ("exhaust", &exhaust_valves)]
                .into_iter()
                .filter_map(|(name, v)| v.as_ref().map(|v| (name, v)))
                .collect();
        let covered: f64 = heads
            .iter()
            .map(|(_, v)| f64::from(v.count_per_cylinder) * v.head_diameter.powi(2))
            .sum();
        if let Some((name, _)) = heads.last().filter(|_| covered >= c.bore_m.powi(2)) {
            let listed: Vec<String> = heads
                .iter()
                .map(|(n, v)| format!("{} × {} m {n}", v.count_per_cylinder, v.head_diameter))
                .collect();
            return Err(invalid(
                &format!("valves.{name}.head_diameter_m"),
                format!(
                    "{} valve heads cover {:.0}% of the {} m bore's area: they do not fit in the cylinder head",
                    listed.join(" and "),
                    100.0 * covered / c.bore_m.powi(2),
                    c.bore_m
                ),
            ));
        }

        let (intake_cam, exhaust_cam) = match &raw.cams {
            None => (None, None),
            Some(c) => (
                match &c.intake {
                    None => None,
                    Some(x) => Some(
                        validate_cam(x, "cams.intake", source).map_err(|(k, r)| invalid(&k, r))?,
                    ),
                },
                match &c.exhaust {
                    None => None,
                    Some(x) => Some(
                        validate_cam(x, "cams.exhaust", source).map_err(|(k, r)| invalid(&k, r))?,
                    ),
                },
            ),
        };

        // a lobe must not lift its valve further than the valve is wide (a lift in mm where
        // metres are meant, a rocker ratio too large)
        for (name, cam, valves) in [
            ("intake", &intake_cam, &intake_valves),
            ("exhaust", &exhaust_cam, &exhaust_valves),
        ] {
            if let (Some(cam), Some(valves)) = (cam, valves) {
                let lobe = cam.shape.max_lift();
                let rocker = cam.rocker_ratio.largest();
                let lift = rocker * (lobe - cam.clearance);
                if lift > valves.head_diameter {
                    let key = match cam.shape {
                        LobeShape::Designed(_) => "max_lift_m",
                        LobeShape::Profile { .. } => "profile",
                        LobeShape::Lift { .. } => "lift",
                    };
                    return Err(invalid(
                        &format!("cams.{name}.{key}"),
                        format!(
                            "opens the valve {:.2} mm (rocker ratio {rocker} × (lobe lift {:.3} mm − clearance {:.3} mm)), more than the {} m valve head is wide: no valve lifts that far (L/D is 0.25–0.35 at full lift)",
                            lift * 1e3,
                            lobe * 1e3,
                            cam.clearance * 1e3,
                            valves.head_diameter
                        ),
                    ));
                }
            }
        }

        let name = match raw.name {
            Some(n) if n.trim().is_empty() => {
                return Err(invalid("name", "must not be empty".into()))
            }
            Some(n) => {
                // the name goes into URDF (XML cannot hold most control characters), CSV and
                // plot titles
                if let Some(c) = n.chars().find(|c| c.is_control()) {
                    return Err(invalid(
                        "name",
                        format!(
                            "holds the control character U+{:04X}; a name is printable text",
                            c as u32
                        ),
                    ));
                }
                n
            }
            None => Path::new(source)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "engine".into()),
        };

        Ok(Self {
            source: source.to_string(),
            name,
            strokes,
            firing_order,
            phases,
            placements,
            crank,
            masses,
            throttle,
            intake_valves,
            exhaust_valves,
            intake_cam,
            exhaust_cam,
            manifolds,
        })
    }

    /// The `[masses]` section, or an error naming the command that needs it.
    pub fn require_masses(&self, needed_by: &str) -> Result<&MassesSection, EngineFileError> {
        self.masses
            .as_ref()
            .ok_or_else(|| EngineFileError::MissingSection {
                path: self.source.clone(),
                section: "masses",
                needed_by: needed_by.to_string(),
            })
    }

    /// The butterfly throttle of the `[throttle]` section (which `needed_by` requires).
    pub fn throttle_model(
        &self,
        needed_by: &str,
    ) -> Result<vengine_analytic::Throttle, EngineFileError> {
        let t = self
            .throttle
            .as_ref()
            .ok_or_else(|| EngineFileError::MissingSection {
                path: self.source.clone(),
                section: "throttle",
                needed_by: needed_by.to_string(),
            })?;
        vengine_analytic::Throttle::new(vengine_analytic::ThrottleGeometry {
            bore: t.bore,
            shaft_diameter: t.shaft_diameter,
            closed_angle: t.closed_angle,
        })
        .map_err(|e| analytic_to_file(&self.source, e))
    }

    /// The crank geometry with the rod centre of mass from `[masses]` (which `needed_by`
    /// requires).
    pub fn geometry(&self, needed_by: &str) -> Result<CrankGeometry, EngineFileError> {
        let masses = self.require_masses(needed_by)?;
        Ok(geometry_of(&self.crank, masses.rod_cg_from_big_end))
    }

    /// The validated multi-cylinder engine (needs `[masses]` for the rod centre of mass).
    pub fn engine(&self, needed_by: &str) -> Result<Engine, EngineFileError> {
        let geometry = self.geometry(needed_by)?;
        let mechanism = Mechanism::new(geometry).map_err(|e| analytic_to_file(&self.source, e))?;
        let engine = Engine::new(mechanism, self.strokes, self.phases.clone())
            .map_err(|e| analytic_to_file(&self.source, e))?;
        match &self.placements {
            None => Ok(engine),
            Some(p) => engine
                .with_placements(p)
                .map_err(|e| analytic_to_file(&self.source, e)),
        }
    }

    /// The engine with its moving parts' masses (needs `[masses]`).
    pub fn cranktrain(&self, needed_by: &str) -> Result<Cranktrain, EngineFileError> {
        let engine = self.engine(needed_by)?;
        let masses = self.require_masses(needed_by)?;
        Cranktrain::new(engine, masses.properties).map_err(|e| analytic_to_file(&self.source, e))
    }

    /// [`EngineFile::cranktrain`] with an inline engine's cylinders `pitch` (m) apart along
    /// the crankshaft instead of 1.2 bores, when `pitch` is given (`--pitch-m`). Refused for an
    /// engine whose `[[cylinder]]` table places its cylinders, and for a pitch outside
    /// (0, 10] m.
    pub fn cranktrain_with_pitch(
        &self,
        needed_by: &str,
        pitch: Option<f64>,
    ) -> Result<Cranktrain, String> {
        let train = self.cranktrain(needed_by).map_err(|e| e.to_string())?;
        let Some(pitch) = pitch else {
            return Ok(train);
        };
        if self.placements.is_some() {
            return Err(format!(
                "--pitch-m: {} places its cylinders in a [[cylinder]] table (z_m); the pitch \
                 applies only to an inline engine without one",
                self.source
            ));
        }
        if !(pitch.is_finite() && pitch > 0.0 && pitch <= 10.0) {
            return Err(format!("--pitch-m {pitch}: must be in (0, 10] m"));
        }
        let n = train.engine().cylinder_count();
        let engine = train
            .engine()
            .clone()
            .with_placements(&vengine_analytic::inline_placements(n, pitch))
            .map_err(|e| e.to_string())?;
        Cranktrain::new(engine, *train.cylinder().masses()).map_err(|e| e.to_string())
    }

    /// Number of cylinders.
    pub fn cylinder_count(&self) -> usize {
        self.phases.len()
    }
}

/// The phases of an inline engine from `firing_order` or `phases_deg` (one of them).
fn phases_of(
    strokes: Strokes,
    firing_order: &Option<Vec<i64>>,
    phases_deg: &Option<Vec<f64>>,
    source: &str,
) -> Result<(Option<Vec<i64>>, Vec<f64>), EngineFileError> {
    let invalid = |key: &str, reason: String| EngineFileError::Invalid {
        path: source.to_string(),
        key: key.to_string(),
        reason,
    };
    match (firing_order, phases_deg) {
        (Some(_), Some(_)) => Err(invalid(
            "firing_order",
            "give either firing_order or phases_deg, not both".into(),
        )),
        (None, None) => Err(invalid(
            "firing_order",
            "missing: give firing_order (e.g. [1, 3, 4, 2]) or phases_deg".into(),
        )),
        (Some(order), None) => {
            let phases = phases_from_firing_order(strokes, order)
                .map_err(|e| analytic_to_file(source, e))?;
            Ok((Some(order.clone()), phases))
        }
        (None, Some(degrees)) => {
            if let Some(bad) = degrees.iter().find(|d| !d.is_finite()) {
                return Err(invalid(
                    "phases_deg",
                    format!("{bad} is not a finite angle"),
                ));
            }
            Ok((None, degrees.iter().map(|d| d.to_radians()).collect()))
        }
    }
}

/// What a `[[cylinder]]` table gives: the firing order (when the file has one), the phases and
/// the placements.
type Layout = (Option<Vec<i64>>, Vec<f64>, Vec<Placement>);

/// The phases and placements of an engine described by a `[[cylinder]]` table.
///
/// Each entry places one cylinder (bank angle, axial position) and gives its crank-pin angle,
/// its firing phase, or both. Phases come from the entries' `phase_deg`, else from the pins,
/// the banks and `firing_order` ([`phases_from_layout`]); when both pins and phases are given
/// they must agree.
fn layout_of(
    strokes: Strokes,
    raw: &RawEngine,
    table: &[RawCylinder],
    source: &str,
) -> Result<Layout, EngineFileError> {
    let invalid = |key: String, reason: String| EngineFileError::Invalid {
        path: source.to_string(),
        key,
        reason,
    };
    let n = table.len();
    if n == 0 {
        return Err(invalid(
            "cylinder".into(),
            "the [[cylinder]] table is empty; list every cylinder, or leave it out".into(),
        ));
    }
    if raw.phases_deg.is_some() {
        return Err(invalid(
            "phases_deg".into(),
            "with a [[cylinder]] table give each cylinder's phase_deg instead".into(),
        ));
    }
    if let Some(order) = &raw.firing_order {
        if order.len() != n {
            return Err(invalid(
                "firing_order".into(),
                format!(
                    "lists {} cylinders; the [[cylinder]] table has {n}",
                    order.len()
                ),
            ));
        }
    }
    let mut placements = Vec::with_capacity(n);
    for (i, c) in table.iter().enumerate() {
        let key = |k: &str| format!("cylinder[{}].{k}", i + 1);
        for (k, v) in [
            ("bank_deg", Some(c.bank_deg)),
            ("pin_deg", c.pin_deg),
            ("z_m", Some(c.z_m)),
            ("phase_deg", c.phase_deg),
        ] {
            if let Some(v) = v {
                if !v.is_finite() {
                    return Err(invalid(key(k), format!("{v} is not a finite number")));
                }
            }
        }
        if !(-360.0..=360.0).contains(&c.bank_deg) {
            return Err(invalid(
                key("bank_deg"),
                format!("{}° is outside [−360°, 360°]", c.bank_deg),
            ));
        }
        if c.z_m.abs() > 10.0 {
            return Err(invalid(
                key("z_m"),
                format!("{} m is more than 10 m from the origin", c.z_m),
            ));
        }
        placements.push(Placement {
            bank_angle: c.bank_deg.to_radians(),
            axial_position: c.z_m,
        });
    }
    let all_or_none = |name: &str, given: &dyn Fn(&RawCylinder) -> bool| {
        let count = table.iter().filter(|c| given(c)).count();
        if count != 0 && count != n {
            let missing = table.iter().position(|c| !given(c)).expect("some lack it") + 1;
            return Err(invalid(
                format!("cylinder[{missing}].{name}"),
                format!("missing: give {name} for every cylinder or for none"),
            ));
        }
        Ok(count == n)
    };
    let pins_given = all_or_none("pin_deg", &|c| c.pin_deg.is_some())?;
    let phases_given = all_or_none("phase_deg", &|c| c.phase_deg.is_some())?;
    let banks: Vec<f64> = placements.iter().map(|p| p.bank_angle).collect();
    let tdc = pins_given.then(|| {
        let pins: Vec<f64> = table
            .iter()
            .map(|c| c.pin_deg.unwrap_or(0.0).to_radians())
            .collect();
        tdc_engine_angles(&banks, &pins)
    });
    let phases: Vec<f64> = match (phases_given, &tdc, &raw.firing_order) {
        (true, _, Some(_)) => {
            return Err(invalid(
                "firing_order".into(),
                "give either firing_order or each cylinder's phase_deg, not both".into(),
            ))
        }
        (true, _, None) => table
            .iter()
            .map(|c| c.phase_deg.unwrap_or(0.0).to_radians())
            .collect(),
        (false, None, _) => {
            return Err(invalid(
                "cylinder[1].pin_deg".into(),
                "missing: give each cylinder's pin_deg (with firing_order) or phase_deg".into(),
            ))
        }
        (false, Some(tdc), Some(order)) => phases_from_layout(strokes, tdc, order)
            .map_err(|e| invalid("firing_order".into(), strip_analytic_prefix(&e)))?,
        (false, Some(tdc), None) => match strokes {
            Strokes::Two => tdc.clone(),
            Strokes::Four => {
                return Err(invalid(
                    "firing_order".into(),
                    "missing: a four-stroke cylinder fires at one of its two TDCs; give \
                     firing_order (or each cylinder's phase_deg) to say which"
                        .into(),
                ))
            }
        },
    };
    if let (true, Some(tdc)) = (phases_given, &tdc) {
        let turn = 2.0 * PI;
        for (i, (&phase, &k)) in phases.iter().zip(tdc).enumerate() {
            let d = (phase - k).rem_euclid(turn);
            if d.min(turn - d) > 1e-9 {
                return Err(invalid(
                    format!("cylinder[{}].phase_deg", i + 1),
                    format!(
                        "{}° disagrees with the bank and pin angles, which put this \
                         cylinder's TDC at {}° (mod 360°)",
                        phase.to_degrees(),
                        round_deg(k.to_degrees())
                    ),
                ));
            }
        }
    }
    Ok((raw.firing_order.clone(), phases, placements))
}

/// An angle in degrees rounded to 1e-9° for messages.
fn round_deg(d: f64) -> f64 {
    (d * 1e9).round() / 1e9
}

fn geometry_of(crank: &CrankSection, rod_cg_from_big_end: f64) -> CrankGeometry {
    CrankGeometry {
        crank_radius: crank.crank_radius,
        rod_length: crank.rod_length,
        crank_offset: crank.crank_offset,
        pin_offset: crank.pin_offset,
        bore: crank.bore,
        compression_ratio: crank.compression_ratio,
        rod_cg_from_big_end,
    }
}

/// The engine-file key of an analytic parameter name.
fn key_of(parameter: &str) -> &'static str {
    match parameter {
        "crank_radius" => "crank.crank_radius_m",
        "rod_length" => "crank.rod_length_m",
        "crank_offset" => "crank.crank_offset_m",
        "pin_offset" => "crank.pin_offset_m",
        "bore" => "crank.bore_m",
        "compression_ratio" => "crank.compression_ratio",
        "rod_cg_from_big_end" => "masses.rod_cg_from_big_end_m",
        "piston_mass" => "masses.piston_kg",
        "rod_mass" => "masses.rod_kg",
        "rod_inertia" => "masses.rod_inertia_kg_m2",
        "crankshaft_inertia" => "masses.crankshaft_inertia_kg_m2",
        _ => "engine",
    }
}

fn strip_analytic_prefix(e: &AnalyticError) -> String {
    match e {
        AnalyticError::InvalidFiringOrder { order, reason } => format!("{order:?} {reason}"),
        AnalyticError::InvalidPhases { reason, .. } => reason.clone(),
        AnalyticError::InvalidPlacement { reason } => reason.clone(),
        other => other.to_string(),
    }
}

fn analytic_to_file(source: &str, e: AnalyticError) -> EngineFileError {
    let (key, reason) = match &e {
        AnalyticError::NotFinite { parameter, value } => (
            key_of(parameter).to_string(),
            format!("must be a finite number, got {value}"),
        ),
        AnalyticError::OutOfRange {
            parameter,
            value,
            reason,
        } => (key_of(parameter).to_string(), format!("{value}: {reason}")),
        AnalyticError::InvalidFiringOrder { .. } => {
            ("firing_order".into(), strip_analytic_prefix(&e))
        }
        AnalyticError::InvalidPhases { .. } => ("phases_deg".into(), strip_analytic_prefix(&e)),
        AnalyticError::InvalidPlacement { reason } => ("cylinder".into(), reason.clone()),
        AnalyticError::InvalidStrokes { strokes } => {
            ("strokes".into(), format!("is {strokes}; it must be 2 or 4"))
        }
        // a sampled series (a run-up) is no engine file's
        AnalyticError::InvalidSample {
            series,
            sample,
            reason,
        } => (series.to_string(), format!("sample {sample}: {reason}")),
    };
    EngineFileError::Invalid {
        path: source.to_string(),
        key,
        reason,
    }
}

fn syntax_error(text: &str, source: &str, e: &toml::de::Error) -> EngineFileError {
    let (line, column) = match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            (line, column)
        }
        None => (1, 1),
    };
    // toml's message is multi-line with a source excerpt; keep the reason, on one line.
    let reason = e
        .message()
        .lines()
        .next()
        .unwrap_or("invalid TOML")
        .trim()
        .to_string();
    EngineFileError::Syntax {
        path: source.to_string(),
        line,
        column,
        reason,
    }
}

fn check_crankcase(engine: &Engine, volume: f64) -> Result<(), String> {
    if !volume.is_finite() {
        return Err(format!("must be a finite number, got {volume}"));
    }
    if volume <= 0.0 || volume > 1e6 {
        return Err(format!(
            "{volume}: must be greater than zero and at most 1e6 m³"
        ));
    }
    // The pistons sweep volume out of the crankcase; it must stay positive over the cycle.
    let samples = 7200;
    let period = engine.strokes().cycle_angle();
    let (mut smallest, mut at) = (f64::INFINITY, 0.0);
    for i in 0..samples {
        let theta = period * i as f64 / samples as f64;
        let v = engine.crankcase_volume(volume, theta);
        if v < smallest {
            smallest = v;
            at = theta;
        }
    }
    if smallest <= 0.0 {
        return Err(format!(
            "{volume} m³ is too small: the pistons would sweep the crankcase volume to {smallest:.3e} m³ at engine angle {:.1}°",
            at.to_degrees()
        ));
    }
    Ok(())
}

type KeyReason = (&'static str, String);

fn validate_throttle(t: &RawThrottle) -> Result<ThrottleSection, KeyReason> {
    positive_key("throttle.bore_m", t.bore_m)?;
    if t.bore_m > 1e3 {
        return Err((
            "throttle.bore_m",
            format!("{}: must not exceed 1000 m", t.bore_m),
        ));
    }
    finite_key("throttle.shaft_diameter_m", t.shaft_diameter_m)?;
    if t.shaft_diameter_m < 0.0 {
        return Err((
            "throttle.shaft_diameter_m",
            format!("{}: must not be negative", t.shaft_diameter_m),
        ));
    }
    if t.shaft_diameter_m >= t.bore_m {
        return Err((
            "throttle.shaft_diameter_m",
            format!(
                "{} m: the shaft must be narrower than the throttle bore ({} m)",
                t.shaft_diameter_m, t.bore_m
            ),
        ));
    }
    finite_key("throttle.closed_angle_deg", t.closed_angle_deg)?;
    if !(0.0..90.0).contains(&t.closed_angle_deg) {
        return Err((
            "throttle.closed_angle_deg",
            format!("{}: must be in [0, 90) degrees", t.closed_angle_deg),
        ));
    }
    Ok(ThrottleSection {
        bore: t.bore_m,
        shaft_diameter: t.shaft_diameter_m,
        closed_angle: t.closed_angle_deg * PI / 180.0,
    })
}

fn validate_valve(v: &RawValve, section: &str) -> Result<ValveSection, (String, String)> {
    let key = |k: &str| format!("{section}.{k}");
    let wrap = |(k, r): KeyReason| (key(k), r);
    if v.count_per_cylinder < 1 || v.count_per_cylinder > 16 {
        return Err((
            key("count_per_cylinder"),
            format!("{}: must be between 1 and 16", v.count_per_cylinder),
        ));
    }
    positive_key("head_diameter_m", v.head_diameter_m).map_err(wrap)?;
    if v.head_diameter_m > 1e3 {
        return Err((
            key("head_diameter_m"),
            format!("{}: must not exceed 1000 m", v.head_diameter_m),
        ));
    }
    positive_key("inner_seat_diameter_m", v.inner_seat_diameter_m).map_err(wrap)?;
    finite_key("stem_diameter_m", v.stem_diameter_m).map_err(wrap)?;
    finite_key("seat_angle_deg", v.seat_angle_deg).map_err(wrap)?;
    if v.inner_seat_diameter_m >= v.head_diameter_m {
        return Err((
            key("inner_seat_diameter_m"),
            format!(
                "{} m: the inner seat (port) diameter must be smaller than the head diameter ({} m)",
                v.inner_seat_diameter_m, v.head_diameter_m
            ),
        ));
    }
    if v.stem_diameter_m < 0.0 || v.stem_diameter_m >= v.inner_seat_diameter_m {
        return Err((
            key("stem_diameter_m"),
            format!(
                "{} m: the stem must be at least 0 and narrower than the port ({} m)",
                v.stem_diameter_m, v.inner_seat_diameter_m
            ),
        ));
    }
    if !(v.seat_angle_deg > 0.0 && v.seat_angle_deg < 90.0) {
        return Err((
            key("seat_angle_deg"),
            format!("{}: must be between 0 and 90 degrees", v.seat_angle_deg),
        ));
    }
    let discharge = match &v.discharge {
        None => None,
        Some(points) => {
            let points: Vec<(f64, f64)> = points.iter().map(|p| (p[0], p[1])).collect();
            if let Err(e) = vengine_analytic::LiftDischarge::new(&points) {
                let reason = match e {
                    vengine_analytic::AnalyticError::OutOfRange { reason, .. } => reason,
                    other => other.to_string(),
                };
                return Err((key("discharge"), format!("[[L/D, C_D], …]: {reason}")));
            }
            Some(points)
        }
    };
    Ok(ValveSection {
        count_per_cylinder: v.count_per_cylinder as u32,
        head_diameter: v.head_diameter_m,
        inner_seat_diameter: v.inner_seat_diameter_m,
        stem_diameter: v.stem_diameter_m,
        seat_angle: v.seat_angle_deg * PI / 180.0,
        discharge,
    })
}

fn finite_key(key: &'static str, value: f64) -> Result<(), KeyReason> {
    if value.is_finite() {
        Ok(())
    } else {
        Err((key, format!("must be a finite number, got {value}")))
    }
}

fn positive_key(key: &'static str, value: f64) -> Result<(), KeyReason> {
    finite_key(key, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err((key, format!("{value}: must be greater than zero")))
    }
}

/// A file an engine file names, `file`, as read from the engine file `source`'s directory (an
/// absolute path as it is).
fn named_file(source: &str, file: &str) -> std::path::PathBuf {
    Path::new(source)
        .parent()
        .unwrap_or(Path::new(""))
        .join(file)
}

/// A `[cams.*]` section's lobe given as a lift file (`lift = "FILE"`): read, checked and
/// centred. `key` names a key of the section in errors.
fn lift_lobe(
    c: &RawCam,
    file: &str,
    source: &str,
    counter_clockwise: bool,
    key: &dyn Fn(&str) -> String,
) -> Result<LobeShape, (String, String)> {
    let beside = [
        ("profile", c.profile.is_some()),
        ("base_diameter_m", c.base_diameter_m.is_some()),
        ("max_lift_m", c.max_lift_m.is_some()),
        ("opening_deg", c.opening_deg.is_some()),
        ("closing_deg", c.closing_deg.is_some()),
        ("dwell_deg", c.dwell_deg.is_some()),
        ("smoothing", c.smoothing.is_some()),
        ("resample", c.resample.is_some()),
        ("smooth_half_span", c.smooth_half_span.is_some()),
        ("smooth_degree", c.smooth_degree.is_some()),
        ("smooth_passes", c.smooth_passes.is_some()),
        ("follower", matches!(c.follower, RawFollower::Roller)),
        ("roller_radius_m", c.roller_radius_m.is_some()),
    ];
    if let Some((k, _)) = beside.iter().find(|(_, given)| *given) {
        return Err((
            key(k),
            format!(
                "does not apply beside lift = {file:?}: a lift file is the follower's lift itself, its lobe and follower already solved"
            ),
        ));
    }
    let path = named_file(source, file);
    let read = crate::logs::read_lift_file(&path).map_err(|e| (key("lift"), e))?;
    let shown = path.display().to_string();
    let lift = read.lift;
    let centre = lift_centreline(&lift).ok_or_else(|| {
        (
            key("lift"),
            format!("{shown}: the lift never rises and falls back through half its peak: not a lobe's lift"),
        )
    })?;
    let curve = vengine_analytic::LiftCurve::new(lift, 4.0 * PI)
        .map_err(|e| (key("lift"), format!("{shown}: {e}")))?;
    let lowest = curve
        .samples()
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    if lowest > c.clearance_m.max(0.0) {
        return Err((
            key("lift"),
            format!(
                "{shown}: the lift is never below {:.4} mm, more than the {} m clearance: the valve would never seat",
                lowest * 1e3,
                c.clearance_m
            ),
        ));
    }
    let base_radius = lift_drawing_base(&curve, centre);
    Ok(LobeShape::Lift {
        path: shown,
        curve,
        centre,
        base_radius,
        counter_clockwise,
    })
}

fn validate_cam(c: &RawCam, section: &str, source: &str) -> Result<CamSection, (String, String)> {
    use crate::valvetrain::{ConditioningStep, ProfileConditioning};
    use vengine_analytic::{AnalyticError, CamLobe, RpmMap};
    let key = |k: &str| format!("{section}.{k}");
    let counter_clockwise = matches!(c.direction, RawDirection::Ccw);
    let follower = match (c.follower, c.roller_radius_m) {
        (RawFollower::Flat, None) => Follower::Flat,
        (RawFollower::Flat, Some(_)) => {
            return Err((
                key("roller_radius_m"),
                "needs follower = \"roller\" (the follower is a flat face)".into(),
            ))
        }
        (RawFollower::Roller, None) => {
            return Err((
                key("roller_radius_m"),
                "missing: follower = \"roller\" needs the roller's radius".into(),
            ))
        }
        (RawFollower::Roller, Some(r)) if r.is_finite() && r > 0.0 => Follower::Roller(r),
        (RawFollower::Roller, Some(r)) => {
            return Err((
                key("roller_radius_m"),
                format!("{r}: must be a positive radius"),
            ))
        }
    };
    let design = [
        ("base_diameter_m", c.base_diameter_m),
        ("max_lift_m", c.max_lift_m),
        ("opening_deg", c.opening_deg),
        ("closing_deg", c.closing_deg),
        ("dwell_deg", c.dwell_deg),
        ("smoothing", c.smoothing),
    ];
    let preparation = [
        ("resample", c.resample),
        ("smooth_half_span", c.smooth_half_span),
        ("smooth_degree", c.smooth_degree),
        ("smooth_passes", c.smooth_passes),
    ];
    let shape = if let Some(file) = &c.lift {
        lift_lobe(c, file, source, counter_clockwise, &key)?
    } else {
        match &c.profile {
            Some(file) => {
                if let Some((k, _)) = design[1..].iter().find(|(_, v)| v.is_some()) {
                    return Err((
                    key(k),
                    format!(
                        "is a designed lobe's key, beside profile = {file:?}: give the lobe's profile or its design, not both"
                    ),
                ));
                }
                let path = named_file(source, file);
                let mut points =
                    crate::logs::read_cam_profile(&path).map_err(|e| (key("profile"), e))?;
                let defaults = ProfileConditioning::default();
                let conditioning = ProfileConditioning {
                    resample: c.resample,
                    smooth_half_span: c.smooth_half_span.unwrap_or(defaults.smooth_half_span),
                    smooth_degree: c.smooth_degree.unwrap_or(defaults.smooth_degree),
                    smooth_passes: c.smooth_passes.unwrap_or(defaults.smooth_passes),
                };
                if conditioning.smooth_half_span == 0 {
                    for (k, v) in &preparation[2..] {
                        if v.is_some() {
                            return Err((
                            key(k),
                            "needs smooth_half_span of at least 1 (without it nothing is smoothed)"
                                .into(),
                        ));
                        }
                    }
                }
                crate::valvetrain::condition_profile(&mut points, &conditioning).map_err(
                    |(step, reason)| match step {
                        ConditioningStep::Resample => (
                            key("resample"),
                            format!("{}: {reason}", c.resample.unwrap_or(0)),
                        ),
                        ConditioningStep::SmoothHalfSpan => (key("smooth_half_span"), reason),
                        ConditioningStep::SmoothDegree => (key("smooth_degree"), reason),
                        ConditioningStep::SmoothPasses => (key("smooth_passes"), reason),
                    },
                )?;
                let smallest = points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
                let base_radius = match c.base_diameter_m {
                    None => smallest,
                    Some(d) if d.is_finite() && d > 0.0 => 0.5 * d,
                    Some(d) => {
                        return Err((
                            key("base_diameter_m"),
                            format!("{d}: must be a positive diameter"),
                        ))
                    }
                };
                // the valve must seat on the base circle: the profile's lowest point no further
                // above it than the clearance takes up
                if smallest - base_radius > c.clearance_m.max(0.0) {
                    return Err((
                    key("base_diameter_m"),
                    format!(
                        "{}: the profile's smallest radius, {} mm, is {:.4} mm above the base circle, more than the {} m clearance: the valve would never seat",
                        2.0 * base_radius,
                        smallest * 1e3,
                        (smallest - base_radius) * 1e3,
                        c.clearance_m
                    ),
                ));
                }
                let points = crate::valvetrain::centred_profile(
                    &points,
                    base_radius,
                    follower,
                    counter_clockwise,
                )
                .map_err(|e| (key("profile"), format!("{}: {e}", path.display())))?;
                // and where the follower itself rests: off the smallest radius if the base is
                // not round there
                let resting = crate::valvetrain::lowest_lift(
                    &points,
                    base_radius,
                    follower,
                    counter_clockwise,
                )
                .map_err(|e| (key("profile"), format!("{}: {e}", path.display())))?;
                if resting > c.clearance_m.max(0.0) {
                    return Err((
                    key("profile"),
                    format!(
                        "{}: the follower rests {:.4} mm above the base circle at its lowest (the base is not round where the profile is lowest), more than the {} m clearance: the valve would never seat",
                        path.display(),
                        resting * 1e3,
                        c.clearance_m
                    ),
                ));
                }
                LobeShape::Profile {
                    path: path.display().to_string(),
                    points,
                    base_radius,
                }
            }
            None => {
                if let Some((k, _)) = preparation.iter().find(|(_, v)| v.is_some()) {
                    return Err((
                    key(k),
                    "prepares a lobe profile: it needs profile = \"FILE\" (a designed lobe is smooth as it is)".into(),
                ));
                }
                if let Some((k, _)) = design[..4].iter().find(|(_, v)| v.is_none()) {
                    return Err((
                    key(k),
                    "missing: a designed lobe needs base_diameter_m, max_lift_m, opening_deg and closing_deg (or give the lobe's profile = \"FILE\" instead)".into(),
                ));
                }
                let lobe = CamLobe {
                    base_diameter: c.base_diameter_m.unwrap_or_default(),
                    max_lift: c.max_lift_m.unwrap_or_default(),
                    opening_duration: c.opening_deg.unwrap_or_default().to_radians(),
                    closing_duration: c.closing_deg.unwrap_or_default().to_radians(),
                    nose_dwell: c.dwell_deg.unwrap_or(0.0).to_radians(),
                    smoothing: c.smoothing.unwrap_or(1.0),
                }
                .validated()
                .map_err(|e| match e {
                    AnalyticError::OutOfRange {
                        parameter, reason, ..
                    } => (key(cam_key(parameter)), reason),
                    AnalyticError::NotFinite { parameter, value } => (
                        key(cam_key(parameter)),
                        format!("must be a finite number, got {value}"),
                    ),
                    other => (key("base_diameter_m"), other.to_string()),
                })?;
                LobeShape::Designed(lobe)
            }
        }
    };
    for (k, v) in [
        ("peak_crank_deg", c.peak_crank_deg),
        ("clearance_m", c.clearance_m),
        ("rocker_ratio", c.rocker_ratio),
    ] {
        if !v.is_finite() {
            return Err((key(k), format!("must be a finite number, got {v}")));
        }
    }
    if !(0.0..720.0).contains(&c.peak_crank_deg) {
        return Err((
            key("peak_crank_deg"),
            format!("{}: must be in [0, 720) degrees", c.peak_crank_deg),
        ));
    }
    if c.clearance_m < 0.0 || c.clearance_m >= shape.max_lift() {
        return Err((
            key("clearance_m"),
            format!(
                "{}: must be at least 0 and below the lobe's lift ({} m)",
                c.clearance_m,
                shape.max_lift()
            ),
        ));
    }
    if !(c.rocker_ratio > 0.0 && c.rocker_ratio <= 5.0) {
        return Err((
            key("rocker_ratio"),
            format!("{}: must be in (0, 5]", c.rocker_ratio),
        ));
    }
    let rpm = |v: &[f64]| {
        v.iter()
            .map(|n| n * std::f64::consts::PI / 30.0)
            .collect::<Vec<_>>()
    };
    let map = |speeds: &Option<Vec<f64>>,
               values: &Option<Vec<f64>>,
               sk: &str,
               vk: &str,
               convert: fn(f64) -> f64|
     -> Result<Option<RpmMap>, (String, String)> {
        match (speeds, values) {
            (None, None) => Ok(None),
            (Some(s), Some(v)) => RpmMap::new(rpm(s), v.iter().map(|x| convert(*x)).collect())
                .map(Some)
                .map_err(|e| {
                    (
                        key(sk),
                        e.to_string()
                            .trim_start_matches("rpm_map = NaN: ")
                            .to_string(),
                    )
                }),
            _ => Err((key(vk), format!("give both {sk} and {vk}, or neither"))),
        }
    };
    let phasing = map(
        &c.phasing_rpm,
        &c.phasing_deg,
        "phasing_rpm",
        "phasing_deg",
        f64::to_radians,
    )?
    .unwrap_or_else(|| RpmMap::constant(0.0));
    if let Some(bad) = c
        .rocker_ratio_map
        .iter()
        .flatten()
        .find(|r| !(**r > 0.0 && **r <= 5.0))
    {
        return Err((
            key("rocker_ratio_map"),
            format!("holds {bad}: each ratio must be in (0, 5]"),
        ));
    }
    let rocker = map(
        &c.rocker_rpm,
        &c.rocker_ratio_map,
        "rocker_rpm",
        "rocker_ratio_map",
        |x| x,
    )?
    .unwrap_or_else(|| RpmMap::constant(c.rocker_ratio));
    Ok(CamSection {
        shape,
        counter_clockwise,
        follower,
        peak_angle: c.peak_crank_deg.to_radians(),
        clearance: c.clearance_m,
        rocker_ratio: rocker,
        phasing,
    })
}

fn cam_key(parameter: &str) -> &'static str {
    match parameter {
        "base_diameter" => "base_diameter_m",
        "max_lift" => "max_lift_m",
        "opening_duration" => "opening_deg",
        "closing_duration" => "closing_deg",
        "nose_dwell" => "dwell_deg",
        _ => "smoothing",
    }
}
