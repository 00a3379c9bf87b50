//! A multi-cylinder inline engine: phasing, cycle angle, crankcase volume (thesis Ch. 4.8–4.9,
//! 9.2).
//!
//! The engine angle θ is zero at TDC of cylinder 1 before its expansion stroke. A cylinder
//! whose phase is ζ reaches that TDC at θ = ζ, so its own engine angle is θ − ζ and its crank
//! arm angle is ψ = φ_TDC + θ − ζ (Eq. 4.34, corrected: the thesis prints "+ ζ", which agrees
//! only when every phase is a multiple of 180°).

use crate::error::{finite, positive, AnalyticError};
use crate::mechanism::{CylinderState, Mechanism};
use std::f64::consts::PI;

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

/// An inline engine: one crank mechanism repeated over phased cylinders.
#[derive(Debug, Clone, PartialEq)]
pub struct Engine {
    mechanism: Mechanism,
    strokes: Strokes,
    phases: Vec<f64>,
}

impl Engine {
    /// An engine of `phases.len()` cylinders with the given phases ζ (rad, by cylinder number).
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
        Ok(Self {
            mechanism,
            strokes,
            phases,
        })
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
