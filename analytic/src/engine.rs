//! A multi-cylinder engine: phasing, cycle angle, crankcase volume (thesis Ch. 4.8–4.9, 9.2),
//! and the layout of its cylinders (banks and positions along the crankshaft), which the thesis
//! (inline only) does not cover.
//!
//! The engine angle θ is zero at TDC of cylinder 1 before its expansion stroke. A cylinder
//! whose phase is ζ reaches that TDC at θ = ζ, so its own engine angle is θ − ζ and its crank
//! arm angle is ψ = φ_TDC + θ − ζ (Eq. 4.34, corrected: the thesis prints "+ ζ", which agrees
//! only when every phase is a multiple of 180°).

use crate::error::{finite, positive, AnalyticError};
use crate::mechanism::{CylinderState, Mechanism};
use std::f64::consts::PI;

/// Spacing of the cylinders along the crankshaft, in bores, of an engine that does not place
/// them (an inline engine from a firing order or a phase list): 1.2·B.
pub const DEFAULT_CYLINDER_PITCH_BORES: f64 = 1.2;

/// Where one cylinder sits on the engine: its bank and its position along the crankshaft.
///
/// The engine frame is the thesis' frame of a cylinder at bank angle 0: origin at the crank
/// centre, `y` up (towards that cylinder's head), `x` across, `z` along the crankshaft, with the
/// crank turning clockwise seen from +z (the thesis' positive direction). Seen from +z a bank
/// turned by a positive angle leans the way the top of the crank moves; when +z points out of
/// the engine's front and the crank turns clockwise seen from the front (most car engines),
/// +z is the front.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Bank angle β (rad): the cylinder axis's angle from the engine's `y`, positive in the
    /// direction of rotation (clockwise seen from +z, like ψ). The cylinder's own frame (where
    /// its kinematics run) is the engine frame turned by β: its axis along (sin β, cos β), its
    /// `x` along (cos β, −sin β).
    pub bank_angle: f64,
    /// Position of the cylinder's axis along the crankshaft, z (m), from any fixed origin.
    pub axial_position: f64,
}

/// Placements of an inline engine: every cylinder upright (bank 0), cylinder 1 at the front
/// (z = 0, +z pointing out of the front) and cylinder i at z = −(i − 1)·`pitch` (m).
///
/// ```
/// let p = vengine_analytic::inline_placements(3, 0.1);
/// assert_eq!(p[2].axial_position, -0.2);
/// assert!(p.iter().all(|c| c.bank_angle == 0.0));
/// ```
pub fn inline_placements(cylinders: usize, pitch: f64) -> Vec<Placement> {
    (0..cylinders)
        .map(|i| Placement {
            bank_angle: 0.0,
            axial_position: -(i as f64) * pitch,
        })
        .collect()
}

/// The engine angle (rad, in [0, 2π)) at which each cylinder's piston is at TDC, from the
/// cylinders' bank angles β and crank-pin angles γ (rad, by cylinder number): κ_i = (β_i − β_1)
/// − (γ_i − γ_1) mod 2π.
///
/// A crank-pin angle is the pin's angular position on the crankshaft, positive in the direction
/// of rotation: a pin that leads cylinder 1's by γ reaches a cylinder in cylinder 1's bank γ
/// earlier; a cylinder in a bank turned by β in the direction of rotation is reached β later.
/// (Derivation: pin i is at the engine-frame angle Φ_i = Φ_1 + γ_i − γ_1 with
/// Φ_1 = β_1 + φ_TDC + θ; cylinder i's crank angle is ψ_i = Φ_i − β_i, which is φ_TDC at TDC.)
/// Angles within 1e-9 rad of a full turn are taken as 0.
///
/// ```
/// use vengine_analytic::tdc_engine_angles;
/// let deg = |d: f64| d.to_radians();
/// // a 90° V-twin on one pin: the second bank's piston reaches TDC 90° later
/// let k = tdc_engine_angles(&[deg(-45.0), deg(45.0)], &[0.0, 0.0]);
/// assert!((k[1] - deg(90.0)).abs() < 1e-12);
/// // an inline-4 crank with pins at 0, 180, 180, 0°
/// let k = tdc_engine_angles(&[0.0; 4], &[0.0, deg(180.0), deg(180.0), 0.0]);
/// assert!((k[1] - deg(180.0)).abs() < 1e-12 && k[3] == 0.0);
/// // a bank angle summed in floating point, 0.1 + 0.2 = 0.3 + 5.6e-17, over a pin at 0.3:
/// // the same TDC as cylinder 1, exactly, either way round
/// assert_eq!(tdc_engine_angles(&[0.0, 0.1 + 0.2], &[0.0, 0.3])[1], 0.0);
/// assert_eq!(tdc_engine_angles(&[0.0, 0.3], &[0.0, 0.1 + 0.2])[1], 0.0);
/// ```
///
/// # Panics
/// If the two slices differ in length or are empty.
pub fn tdc_engine_angles(bank_angles: &[f64], pin_angles: &[f64]) -> Vec<f64> {
    assert_eq!(
        bank_angles.len(),
        pin_angles.len(),
        "one bank angle and one pin angle per cylinder"
    );
    let turn = 2.0 * PI;
    bank_angles
        .iter()
        .zip(pin_angles)
        .map(|(&bank, &pin)| {
            let k = ((bank - bank_angles[0]) - (pin - pin_angles[0])).rem_euclid(turn);
            if k > turn - 1e-9 || k < 1e-9 {
                0.0
            } else {
                k
            }
        })
        .collect()
}

/// Position in the firing order of every cylinder (by cylinder number − 1), checking that the
/// order is a permutation of 1..=n beginning with cylinder 1.
fn firing_positions(firing_order: &[i64]) -> Result<Vec<usize>, AnalyticError> {
    let n = firing_order.len();
    let invalid = |reason: String| AnalyticError::InvalidFiringOrder {
        order: firing_order.to_vec(),
        reason,
    };
    if n == 0 {
        return Err(invalid("names no cylinder".into()));
    }
    let mut position = vec![usize::MAX; n];
    for (index, &cylinder) in firing_order.iter().enumerate() {
        if cylinder < 1 || cylinder as u64 > n as u64 {
            return Err(invalid(format!(
                "cylinder {cylinder} is outside 1..={n} (the order lists {n} cylinders)"
            )));
        }
        let slot = &mut position[(cylinder - 1) as usize];
        if *slot != usize::MAX {
            return Err(invalid(format!("cylinder {cylinder} appears twice")));
        }
        *slot = index;
    }
    if firing_order[0] != 1 {
        return Err(invalid(
            "must begin with cylinder 1 (engine angle 0 is cylinder 1's TDC)".into(),
        ));
    }
    Ok(position)
}

/// Tolerance (rad) within which two firing phases count as simultaneous.
const SIMULTANEOUS: f64 = 1e-9;

/// Firing phase ζ of every cylinder (rad, by cylinder number − 1) of an engine whose layout puts
/// cylinder i's TDC at engine angle κ_i (from [`tdc_engine_angles`]) and which fires in
/// `firing_order`.
///
/// A two-stroke fires at every TDC: ζ_i = κ_i, and the firing order must list the cylinders by
/// increasing κ. A four-stroke cylinder fires at one of its two TDCs, ζ_i = κ_i or κ_i + 2π;
/// of the choices that fire the cylinders in `firing_order` (phases non-decreasing along it,
/// all below 4π), the one with the most even firing — the smallest longest interval between
/// successive firings, the wrap-around to cylinder 1's next firing included — is taken (ties:
/// the earliest phases). That is the designer's choice for the layouts in use (an even-firing
/// V8 or flat-four; a 90° V-twin's 270°–450°, a 45° V-twin's 315°–405°).
///
/// ```
/// use vengine_analytic::{phases_from_layout, tdc_engine_angles, Strokes};
/// let deg = |d: f64| d.to_radians();
/// // 90° V-twin on one pin: fires 450° after cylinder 1 (intervals 450° and 270°)
/// let k = tdc_engine_angles(&[deg(-45.0), deg(45.0)], &[0.0, 0.0]);
/// let z = phases_from_layout(Strokes::Four, &k, &[1, 2]).unwrap();
/// assert!((z[1] - deg(450.0)).abs() < 1e-12);
/// // an inline-4 crank firing 1-3-4-2: the equal phasing of Eq. 4.33
/// let k = tdc_engine_angles(&[0.0; 4], &[0.0, deg(180.0), deg(180.0), 0.0]);
/// let z = phases_from_layout(Strokes::Four, &k, &[1, 3, 4, 2]).unwrap();
/// let z: Vec<f64> = z.iter().map(|p| p.to_degrees().round()).collect();
/// assert_eq!(z, [0.0, 540.0, 180.0, 360.0]);
/// ```
pub fn phases_from_layout(
    strokes: Strokes,
    tdc_angles: &[f64],
    firing_order: &[i64],
) -> Result<Vec<f64>, AnalyticError> {
    firing_positions(firing_order)?;
    let n = firing_order.len();
    let invalid = |reason: String| AnalyticError::InvalidFiringOrder {
        order: firing_order.to_vec(),
        reason,
    };
    if tdc_angles.len() != n {
        return Err(invalid(format!(
            "lists {n} cylinders; the layout has {}",
            tdc_angles.len()
        )));
    }
    let tdc = |cylinder: i64| tdc_angles[(cylinder - 1) as usize];
    let cycle = strokes.cycle_angle();
    match strokes {
        Strokes::Two => {
            for pair in firing_order.windows(2) {
                if tdc(pair[1]) < tdc(pair[0]) - SIMULTANEOUS {
                    return Err(invalid(format!(
                        "a two-stroke fires at every TDC, so cylinder {} (TDC at {:.3}°) cannot \
                         fire after cylinder {} (TDC at {:.3}°) within one revolution",
                        pair[1],
                        tdc(pair[1]).to_degrees(),
                        pair[0],
                        tdc(pair[0]).to_degrees()
                    )));
                }
            }
            Ok(tdc_angles.to_vec())
        }
        Strokes::Four => {
            // Depth-first over the two TDCs of each cylinder in firing order, earliest first.
            struct Search<'a> {
                order: &'a [i64],
                tdc: &'a [f64],
                cycle: f64,
                current: Vec<f64>,
                best: Option<(f64, Vec<f64>)>,
            }
            fn visit(s: &mut Search<'_>, depth: usize, longest: f64) {
                if let Some((best, _)) = &s.best {
                    if longest >= *best - SIMULTANEOUS {
                        return; // cannot beat (or tie earlier than) the best found
                    }
                }
                let previous = *s.current.last().expect("cylinder 1 is placed first");
                if depth == s.order.len() {
                    let longest = longest.max(s.cycle - previous);
                    if s.best
                        .as_ref()
                        .is_none_or(|(best, _)| longest < *best - SIMULTANEOUS)
                    {
                        s.best = Some((longest, s.current.clone()));
                    }
                    return;
                }
                let k = s.tdc[(s.order[depth] - 1) as usize];
                for candidate in [k, k + 0.5 * s.cycle] {
                    if candidate >= previous - SIMULTANEOUS && candidate < s.cycle - SIMULTANEOUS {
                        let candidate = candidate.max(previous);
                        s.current.push(candidate);
                        visit(s, depth + 1, longest.max(candidate - previous));
                        s.current.pop();
                    }
                }
            }
            let mut search = Search {
                order: firing_order,
                tdc: tdc_angles,
                cycle,
                current: vec![0.0],
                best: None,
            };
            visit(&mut search, 1, 0.0);
            let Some((_, in_order)) = search.best else {
                return Err(invalid(
                    "cannot be fired by this layout: no choice of each cylinder's TDC (of its \
                     two per cycle) fires the cylinders in this order within one cycle"
                        .into(),
                ));
            };
            let mut phases = vec![0.0; n];
            for (&cylinder, &phase) in firing_order.iter().zip(&in_order) {
                phases[(cylinder - 1) as usize] = phase;
            }
            Ok(phases)
        }
    }
}

/// Strokes per engine cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Strokes {
    /// Two-stroke: one cycle per crank revolution (360°).
    Two,
    /// Four-stroke: one cycle per two crank revolutions (720°).
    Four,
}

impl Strokes {
    /// From the stroke count 2 or 4.
    ///
    /// ```
    /// use vengine_analytic::Strokes;
    /// assert_eq!(Strokes::from_count(4).unwrap(), Strokes::Four);
    /// assert!(Strokes::from_count(3).is_err());
    /// ```
    pub fn from_count(strokes: i64) -> Result<Self, AnalyticError> {
        match strokes {
            2 => Ok(Self::Two),
            4 => Ok(Self::Four),
            _ => Err(AnalyticError::InvalidStrokes { strokes }),
        }
    }

    /// The stroke count, 2 or 4.
    pub fn count(self) -> u32 {
        match self {
            Self::Two => 2,
            Self::Four => 4,
        }
    }

    /// Crank angle of one engine cycle (rad): 2π for a two-stroke, 4π for a four-stroke.
    pub fn cycle_angle(self) -> f64 {
        match self {
            Self::Two => 2.0 * PI,
            Self::Four => 4.0 * PI,
        }
    }
}

/// Equal firing interval ζ (rad) between successive cylinders in the firing order:
/// 720°/n for a four-stroke (Eq. 4.31), 360°/n for a two-stroke (Eq. 4.32, corrected: printed
/// as 4/n).
///
/// `cylinders`: n, at least 1.
///
/// ```
/// use vengine_analytic::{firing_interval, Strokes};
/// assert!((firing_interval(Strokes::Four, 4).to_degrees() - 180.0).abs() < 1e-12);
/// assert!((firing_interval(Strokes::Two, 3).to_degrees() - 120.0).abs() < 1e-12);
/// ```
pub fn firing_interval(strokes: Strokes, cylinders: usize) -> f64 {
    strokes.cycle_angle() / cylinders as f64
}

/// Phase ζ_cylN of every cylinder (rad, indexed by cylinder number − 1) from an equally spaced
/// firing order: ζ_cylN = ζ·(FO_N − 1), FO_N the position of cylinder N in the order (Eq. 4.33).
///
/// `firing_order`: cylinder numbers (1-based) in firing sequence; it must be a permutation of
/// 1..=n beginning with cylinder 1 (θ = 0 is cylinder 1's TDC).
///
/// ```
/// use vengine_analytic::{phases_from_firing_order, Strokes};
/// let phases = phases_from_firing_order(Strokes::Four, &[1, 3, 4, 2]).unwrap();
/// let degrees: Vec<f64> = phases.iter().map(|p| p.to_degrees().round()).collect();
/// assert_eq!(degrees, [0.0, 540.0, 180.0, 360.0]); // Table 4.2
/// ```
pub fn phases_from_firing_order(
    strokes: Strokes,
    firing_order: &[i64],
) -> Result<Vec<f64>, AnalyticError> {
    let position = firing_positions(firing_order)?;
    let n = firing_order.len();
    let interval = firing_interval(strokes, n);
    Ok(position.iter().map(|&p| interval * p as f64).collect())
}

/// The cycle angle (Ch. 9.2): an unbounded engine angle reduced to [0, 720°) for a
/// four-stroke or [0, 360°) for a two-stroke, zero at TDC of cylinder 1 before expansion (rad).
///
/// ```
/// use vengine_analytic::{cycle_angle, Strokes};
/// let deg = |d: f64| d.to_radians();
/// assert!((cycle_angle(deg(1000.0), Strokes::Four) - deg(280.0)).abs() < 1e-12);
/// assert!((cycle_angle(deg(-90.0), Strokes::Two) - deg(270.0)).abs() < 1e-12);
/// assert!(cycle_angle(-1e-20, Strokes::Four) < Strokes::Four.cycle_angle());
/// ```
pub fn cycle_angle(engine_angle: f64, strokes: Strokes) -> f64 {
    let period = strokes.cycle_angle();
    let reduced = engine_angle.rem_euclid(period);
    // rem_euclid rounds a tiny negative angle up to exactly `period`, outside [0, period).
    if reduced >= period {
        0.0
    } else {
        reduced
    }
}

/// An engine: one crank mechanism repeated over phased cylinders, each placed in a bank and
/// along the crankshaft.
#[derive(Debug, Clone, PartialEq)]
pub struct Engine {
    mechanism: Mechanism,
    strokes: Strokes,
    phases: Vec<f64>,
    placements: Vec<Placement>,
}

impl Engine {
    /// An inline engine of `phases.len()` cylinders with the given phases ζ (rad, by cylinder
    /// number), placed by [`inline_placements`] at a pitch of
    /// [`DEFAULT_CYLINDER_PITCH_BORES`] bores; [`Engine::with_placements`] places them otherwise.
    ///
    /// Every phase must be finite and in [0, cycle angle); cylinder 1's phase must be 0.
    pub fn new(
        mechanism: Mechanism,
        strokes: Strokes,
        phases: Vec<f64>,
    ) -> Result<Self, AnalyticError> {
        let invalid = |reason: String| AnalyticError::InvalidPhases {
            phases: phases.iter().map(|p| p.to_degrees()).collect(),
            reason,
        };
        if phases.is_empty() {
            return Err(invalid("the engine needs at least one cylinder".into()));
        }
        let period = strokes.cycle_angle();
        for (i, &phase) in phases.iter().enumerate() {
            if !phase.is_finite() {
                return Err(invalid(format!(
                    "cylinder {} has a non-finite phase",
                    i + 1
                )));
            }
            if !(0.0..period).contains(&phase) {
                return Err(invalid(format!(
                    "cylinder {} phase {}° is outside [0, {}°)",
                    i + 1,
                    phase.to_degrees(),
                    period.to_degrees()
                )));
            }
        }
        if phases[0] != 0.0 {
            return Err(invalid(
                "cylinder 1 must have phase 0 (engine angle 0 is its TDC)".into(),
            ));
        }
        let placements = inline_placements(
            phases.len(),
            DEFAULT_CYLINDER_PITCH_BORES * mechanism.geometry().bore,
        );
        Ok(Self {
            mechanism,
            strokes,
            phases,
            placements,
        })
    }

    /// The same engine with its cylinders placed in banks and along the crankshaft (one
    /// placement per cylinder, by cylinder number); bank angles and positions must be finite.
    ///
    /// The phases stay as they are, and with the bank angles they fix where each crank pin is
    /// ([`Engine::pin_angle`]); [`tdc_engine_angles`] and [`phases_from_layout`] go the other
    /// way, from pins and banks to phases.
    ///
    /// ```
    /// use vengine_analytic::*;
    /// let g = CrankGeometry { crank_radius: 0.04, rod_length: 0.14, crank_offset: 0.0,
    ///     pin_offset: 0.0, bore: 0.09, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// let deg = |d: f64| d.to_radians();
    /// // 90° V-twin, cylinder 2 firing 450° after cylinder 1
    /// let e = Engine::new(Mechanism::new(g).unwrap(), Strokes::Four, vec![0.0, deg(450.0)])
    ///     .unwrap()
    ///     .with_placements(&[Placement { bank_angle: deg(-45.0), axial_position: 0.0 },
    ///                        Placement { bank_angle: deg(45.0), axial_position: 0.02 }])
    ///     .unwrap();
    /// // ... which makes it a single-pin crank: both rods on one pin
    /// assert!(e.pin_angle(1).abs() < 1e-12);
    /// ```
    pub fn with_placements(mut self, placements: &[Placement]) -> Result<Self, AnalyticError> {
        let n = self.phases.len();
        let invalid = |reason: String| AnalyticError::InvalidPlacement { reason };
        if placements.len() != n {
            return Err(invalid(format!(
                "the engine has {n} cylinders; {} placements were given",
                placements.len()
            )));
        }
        for (i, p) in placements.iter().enumerate() {
            if !(p.bank_angle.is_finite() && p.axial_position.is_finite()) {
                return Err(invalid(format!(
                    "cylinder {} has a non-finite bank angle or position",
                    i + 1
                )));
            }
        }
        self.placements = placements.to_vec();
        Ok(self)
    }

    /// Crank-pin angle γ of cylinder `index` (0-based) relative to cylinder 1's pin, positive in
    /// the direction of rotation (rad, in [0, 2π)): γ_i = (β_i − β_1) − ζ_i mod 2π, the
    /// inverse of [`tdc_engine_angles`].
    pub fn pin_angle(&self, index: usize) -> f64 {
        let turn = 2.0 * PI;
        let g = ((self.placements[index].bank_angle - self.placements[0].bank_angle)
            - self.phases[index])
            .rem_euclid(turn);
        if g > turn - 1e-9 || g < 1e-9 {
            0.0
        } else {
            g
        }
    }

    /// Where each cylinder sits (by cylinder number − 1).
    pub fn placements(&self) -> &[Placement] {
        &self.placements
    }

    /// True when every cylinder is in one bank at angle 0 (the thesis' inline engine).
    pub fn is_upright_inline(&self) -> bool {
        self.placements.iter().all(|p| p.bank_angle == 0.0)
    }

    /// An equally phased engine from a firing order (Eq. 4.31–4.33).
    pub fn from_firing_order(
        mechanism: Mechanism,
        strokes: Strokes,
        firing_order: &[i64],
    ) -> Result<Self, AnalyticError> {
        let phases = phases_from_firing_order(strokes, firing_order)?;
        Self::new(mechanism, strokes, phases)
    }

    /// The crank mechanism shared by every cylinder.
    pub fn mechanism(&self) -> &Mechanism {
        &self.mechanism
    }

    /// Strokes per cycle.
    pub fn strokes(&self) -> Strokes {
        self.strokes
    }

    /// Number of cylinders.
    pub fn cylinder_count(&self) -> usize {
        self.phases.len()
    }

    /// Phases ζ of every cylinder (rad), indexed by cylinder number − 1.
    pub fn phases(&self) -> &[f64] {
        &self.phases
    }

    /// The engine angle of cylinder `index` (0-based), θ − ζ (rad): zero at its firing TDC.
    pub fn cylinder_engine_angle(&self, index: usize, engine_angle: f64) -> f64 {
        engine_angle - self.phases[index]
    }

    /// Crank arm angle of cylinder `index` (0-based), ψ = φ_TDC + θ − ζ (rad)
    /// (Eq. 4.34, corrected sign).
    ///
    /// ```
    /// use vengine_analytic::{CrankGeometry, Engine, Mechanism, Strokes};
    /// let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    ///     pin_offset: 0.0, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// let e = Engine::from_firing_order(Mechanism::new(g).unwrap(), Strokes::Four, &[1, 2, 3])
    ///     .unwrap();
    /// // cylinder 2 fires 240° after cylinder 1: at θ = 240° its crank angle is 0 (TDC)
    /// assert!(e.cylinder_crank_angle(1, 240f64.to_radians()).abs() < 1e-12);
    /// ```
    pub fn cylinder_crank_angle(&self, index: usize, engine_angle: f64) -> f64 {
        self.mechanism
            .crank_angle(self.cylinder_engine_angle(index, engine_angle))
    }

    /// Cycle angle of cylinder `index` (0-based): its own engine angle reduced to one cycle
    /// (rad).
    pub fn cylinder_cycle_angle(&self, index: usize, engine_angle: f64) -> f64 {
        cycle_angle(
            self.cylinder_engine_angle(index, engine_angle),
            self.strokes,
        )
    }

    /// Every quantity of cylinder `index` (0-based) at engine angle θ (rad), ω (rad/s),
    /// α (rad/s²).
    pub fn evaluate_cylinder(
        &self,
        index: usize,
        engine_angle: f64,
        omega: f64,
        alpha: f64,
    ) -> CylinderState {
        self.mechanism.evaluate(
            self.cylinder_engine_angle(index, engine_angle),
            omega,
            alpha,
        )
    }

    /// Every cylinder at one instant into `out` (one element per cylinder).
    ///
    /// # Panics
    /// If `out.len()` differs from the cylinder count.
    pub fn evaluate_all(
        &self,
        engine_angle: f64,
        omega: f64,
        alpha: f64,
        out: &mut [CylinderState],
    ) {
        assert_eq!(
            out.len(),
            self.phases.len(),
            "one output state per cylinder"
        );
        for (state, &phase) in out.iter_mut().zip(&self.phases) {
            *state = self.mechanism.evaluate(engine_angle - phase, omega, alpha);
        }
    }

    /// Sum of every piston's distance from its TDC, Σ x_cyl (m) (the x_Tcyl of Eq. 4.36).
    pub fn total_piston_position(&self, engine_angle: f64) -> f64 {
        self.phases
            .iter()
            .map(|&phase| {
                self.mechanism
                    .piston_position(self.mechanism.crank_angle(engine_angle - phase))
            })
            .sum()
    }

    /// Sum of every piston's velocity, Σ v_cyl (m/s) (the v_Tcyl of Eq. 4.37).
    pub fn total_piston_velocity(&self, engine_angle: f64, omega: f64) -> f64 {
        self.phases
            .iter()
            .map(|&phase| {
                self.mechanism
                    .piston_velocity(self.mechanism.crank_angle(engine_angle - phase), omega)
            })
            .sum()
    }

    /// Crankcase volume V_c = V_cTDC − π·B²/4·(Σ x_cyl(θ) − Σ x_cyl(0)) (m³) (Eq. 4.36,
    /// generalised).
    ///
    /// `crankcase_volume_tdc`: V_cTDC (m³), the crankcase volume with cylinder 1 at TDC
    /// (θ = 0), as Appendix A defines it. For one cylinder Σ x_cyl(0) = 0 and this is Eq. 4.36 as
    /// printed; with several, the printed form would make V_cTDC the volume with every piston at
    /// TDC at once, which no multi-cylinder engine reaches, so the pistons' displacement at
    /// θ = 0 is taken off.
    ///
    /// ```
    /// use vengine_analytic::{CrankGeometry, Engine, Mechanism, Strokes};
    /// let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    ///     pin_offset: 0.0, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// let one = Engine::from_firing_order(Mechanism::new(g).unwrap(), Strokes::Four, &[1])
    ///     .unwrap();
    /// // single cylinder, zero offset, θ = 180°: the piston is 2K = 0.054 m down, sweeping
    /// // 0.00407150·0.054 = 2.198612e-4 m³ out of the crankcase
    /// let v = one.crankcase_volume(0.004, std::f64::consts::PI);
    /// assert!((v - (0.004 - 2.198612e-4)).abs() < 1e-10);
    /// ```
    pub fn crankcase_volume(&self, crankcase_volume_tdc: f64, engine_angle: f64) -> f64 {
        crankcase_volume_tdc
            - self.mechanism.piston_area()
                * (self.total_piston_position(engine_angle) - self.total_piston_position(0.0))
    }

    /// Crankcase volume rate dV_c/dt = −π·B²/4·Σ v_cyl (m³/s) (Eq. 4.37).
    pub fn crankcase_volume_rate(&self, engine_angle: f64, omega: f64) -> f64 {
        -self.mechanism.piston_area() * self.total_piston_velocity(engine_angle, omega)
    }

    /// A table of every cylinder over one engine cycle, θ = 0, Δθ, 2Δθ, … < cycle angle, at
    /// constant ω (rad/s) and α (rad/s²). `step` is Δθ (rad) and must be positive and finite.
    ///
    /// Uses the fast uniform-step path of [`Mechanism::evaluate_uniform`] for each cylinder.
    pub fn cycle_table(
        &self,
        step: f64,
        omega: f64,
        alpha: f64,
    ) -> Result<CycleTable, AnalyticError> {
        positive("step", step)?;
        finite("omega", omega)?;
        finite("alpha", alpha)?;
        let period = self.strokes.cycle_angle();
        // Points strictly below the period; the tolerance absorbs round-off when the step
        // divides the cycle exactly (1° into 720°).
        let points = ((period / step) * (1.0 - 1e-12)).ceil() as usize;
        let points = points.max(1);
        let n = self.phases.len();
        let mut states = vec![CylinderState::default(); points * n];
        for (column, &phase) in states.chunks_mut(points).zip(&self.phases) {
            self.mechanism
                .evaluate_uniform(-phase, step, omega, alpha, column);
        }
        Ok(CycleTable {
            step,
            points,
            states,
        })
    }
}

/// Every cylinder's state at evenly spaced engine angles over one cycle.
///
/// Stored cylinder by cylinder, so each cylinder's whole cycle is one contiguous slice.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleTable {
    step: f64,
    points: usize,
    states: Vec<CylinderState>,
}

impl CycleTable {
    /// Number of engine angles in the table.
    pub fn len(&self) -> usize {
        self.points
    }

    /// True when the table holds no angle (never, for a table from [`Engine::cycle_table`]).
    pub fn is_empty(&self) -> bool {
        self.points == 0
    }

    /// Number of cylinders in the table.
    pub fn cylinder_count(&self) -> usize {
        self.states.len() / self.points.max(1)
    }

    /// The engine angle θ (rad) of row `point`: `point`·Δθ.
    pub fn engine_angle(&self, point: usize) -> f64 {
        point as f64 * self.step
    }

    /// Cylinder `index` (0-based) over the whole cycle, one state per engine angle.
    pub fn cylinder(&self, index: usize) -> &[CylinderState] {
        &self.states[index * self.points..(index + 1) * self.points]
    }

    /// The state of cylinder `index` (0-based) at row `point`.
    pub fn state(&self, point: usize, index: usize) -> &CylinderState {
        &self.states[index * self.points + point]
    }
}
