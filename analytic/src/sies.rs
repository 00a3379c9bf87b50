//! The SIES time-domain framework (thesis Ch. 9): a fixed-step simulator of the whole engine
//! with its two crankshaft structures.
//!
//! - **Virtual engine** (Ch. 9.1, Fig. 9.2): torques and inertias come in, the crankshaft's
//!   α, ω, θ are integrated from J(θ)·α + ½·J′(θ)·ω² = T, where J(θ) = J_crank + J_connection +
//!   Σ J_eq,i(θ) carries every cylinder's piston and rod, so the speed fluctuates as it
//!   physically does.
//! - **Engine sub-model** (Fig. 9.3): the speed and acceleration are prescribed (a constant, a
//!   ramp or a table) and θ follows exactly.
//!
//! Every step evaluates the cycle angle (Ch. 9.2), every cylinder's kinematics, the crankcase
//! volume and the compression-ratio equivalence, the throttle angle and area, and the valve areas
//! when a valvetrain is connected.

use crate::dynamics::Cranktrain;
use crate::engine::cycle_angle;
use crate::error::AnalyticError;
use crate::mechanism::CylinderState;
use crate::throttle::Throttle;

/// The fastest crankshaft a virtual-engine run follows: 30 000 rev/min (rad/s), the limit of
/// every speed vengine takes. Past it (or at a speed no longer finite) [`Simulation::run`]
/// stops with an error instead of integrating a runaway.
pub const MAX_SIMULATED_SPEED: f64 = 30_000.0 * std::f64::consts::PI / 30.0;

/// The largest crank angle a virtual-engine run turns in one step (rad): 90°, where a step
/// can no longer follow the inertia torque's second order (a half-revolution period).
pub const MAX_STEP_ANGLE: f64 = std::f64::consts::FRAC_PI_2;

/// How the crankshaft's speed is prescribed in the engine sub-model structure.
#[derive(Debug, Clone, PartialEq)]
pub enum SpeedProfile {
    /// ω constant (rad/s).
    Constant(f64),
    /// ω(t) = `initial` + `acceleration`·t (rad/s, rad/s²).
    Ramp {
        /// ω at t = 0 (rad/s).
        initial: f64,
        /// α (rad/s²).
        acceleration: f64,
    },
    /// ω linear between (time (s), speed (rad/s)) points, constant beyond them.
    Table(SpeedTable),
}

/// A speed table with its integral precomputed, so each look-up is a binary search.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedTable {
    times: Vec<f64>,
    speeds: Vec<f64>,
    /// θ travelled from the first point to each point (rad)
    angles: Vec<f64>,
}

impl SpeedTable {
    /// From (time (s), speed (rad/s)) points: at least one, finite, times strictly increasing.
    pub fn new(points: &[(f64, f64)]) -> Result<Self, AnalyticError> {
        let bad = |reason: &str| AnalyticError::OutOfRange {
            parameter: "speed_table",
            value: f64::NAN,
            reason: reason.to_string(),
        };
        if points.is_empty() {
            return Err(bad("the speed table is empty"));
        }
        if points.iter().any(|(t, w)| !t.is_finite() || !w.is_finite()) {
            return Err(bad("the speed table holds a non-finite number"));
        }
        if points.windows(2).any(|p| p[1].0 <= p[0].0) {
            return Err(bad("the speed table's times must increase"));
        }
        let mut angles = vec![0.0];
        for p in points.windows(2) {
            let last = angles[angles.len() - 1];
            angles.push(last + 0.5 * (p[0].1 + p[1].1) * (p[1].0 - p[0].0));
        }
        Ok(Self {
            times: points.iter().map(|p| p.0).collect(),
            speeds: points.iter().map(|p| p.1).collect(),
            angles,
        })
    }

    /// θ from the table's first time to `t`, ω at `t` and α at `t` (constant speed outside).
    fn state(&self, t: f64) -> (f64, f64, f64) {
        let n = self.times.len();
        if t <= self.times[0] {
            return ((t - self.times[0]) * self.speeds[0], self.speeds[0], 0.0);
        }
        if t >= self.times[n - 1] {
            return (
                self.angles[n - 1] + (t - self.times[n - 1]) * self.speeds[n - 1],
                self.speeds[n - 1],
                0.0,
            );
        }
        let i = self.times.partition_point(|&x| x <= t) - 1;
        let slope = (self.speeds[i + 1] - self.speeds[i]) / (self.times[i + 1] - self.times[i]);
        let dt = t - self.times[i];
        let w = self.speeds[i] + slope * dt;
        (self.angles[i] + 0.5 * (self.speeds[i] + w) * dt, w, slope)
    }
}

impl SpeedProfile {
    /// Checks the profile's numbers are finite (a table is checked when built).
    pub fn validated(self) -> Result<Self, AnalyticError> {
        let finite = match &self {
            Self::Constant(w) => w.is_finite(),
            Self::Ramp {
                initial,
                acceleration,
            } => initial.is_finite() && acceleration.is_finite(),
            Self::Table(_) => true,
        };
        if !finite {
            return Err(AnalyticError::OutOfRange {
                parameter: "speed_profile",
                value: f64::NAN,
                reason: "the speed and acceleration must be finite".into(),
            });
        }
        Ok(self)
    }

    /// (θ travelled since t = 0 (rad), ω (rad/s), α (rad/s²)) at time t (s), exactly.
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        match self {
            Self::Constant(w) => (w * t, *w, 0.0),
            Self::Ramp {
                initial,
                acceleration,
            } => (
                initial * t + 0.5 * acceleration * t * t,
                initial + acceleration * t,
                *acceleration,
            ),
            Self::Table(table) => {
                let (angle, w, a) = table.state(t);
                (angle - table.state(0.0).0, w, a)
            }
        }
    }
}

/// What drives the crankshaft.
#[derive(Debug, Clone, PartialEq)]
pub enum Crankshaft {
    /// The virtual engine: θ, ω integrated under `torque` (N·m, constant, positive with
    /// rotation) plus the connection's torque and the gas torque ([`Simulation::gas`]), from
    /// `initial_speed` (rad/s).
    VirtualEngine {
        /// Torque applied to the crankshaft (N·m), e.g. the engine's mean indicated torque.
        torque: f64,
        /// ω at t = 0 (rad/s).
        initial_speed: f64,
    },
    /// The engine sub-model: speed prescribed.
    SubModel(SpeedProfile),
}

/// Time integrator of the virtual engine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integrator {
    /// Semi-implicit Euler (ω first, then θ with the new ω): the thesis' fixed-step scheme,
    /// first order, one evaluation per step.
    SemiImplicitEuler,
    /// Classical fourth-order Runge–Kutta, four evaluations per step.
    RungeKutta4,
}

/// A model coupled to the crankshaft (the "engine connection" of Fig. 9.3): it adds inertia
/// and a torque. A dynamometer, a clutch and gearbox, a vehicle as an effective inertia and a
/// road load are all this.
pub trait EngineConnection {
    /// Inertia it adds at the crankshaft (kg·m²).
    fn inertia(&self) -> f64;
    /// Torque it applies to the crankshaft at time t (s), crank angle θ (rad), speed ω (rad/s),
    /// positive with rotation (N·m). Called once per step (at its start) with `dt` (s), so a
    /// controller may integrate its state.
    fn torque(&mut self, time: f64, engine_angle: f64, speed: f64, dt: f64) -> f64;
}

/// A dynamometer holding a speed set-point with a PI controller, its torque limited to
/// ±`max_torque` (N·m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dynamometer {
    /// Rotor inertia (kg·m²).
    pub inertia: f64,
    /// Speed set-point (rad/s).
    pub setpoint: f64,
    /// Proportional gain (N·m per rad/s).
    pub proportional: f64,
    /// Integral gain (N·m per rad).
    pub integral: f64,
    /// Torque limit (N·m).
    pub max_torque: f64,
    /// The integrator's state (rad).
    pub error_integral: f64,
}

impl EngineConnection for Dynamometer {
    fn inertia(&self) -> f64 {
        self.inertia
    }

    fn torque(&mut self, _time: f64, _angle: f64, speed: f64, dt: f64) -> f64 {
        let error = self.setpoint - speed;
        let (torque, integrating) = self.torque_with(speed, self.error_integral + error * dt);
        // anti-windup: integrate only while not saturated
        if integrating {
            self.error_integral += error * dt;
        }
        torque
    }
}

impl Dynamometer {
    /// The torque (N·m, positive with rotation) at speed ω (rad/s) with the integrator at
    /// `error_integral` (rad): T = K_p·(ω_set − ω) + K_i·∫(ω_set − ω) dt, limited to
    /// ±`max_torque`; and whether the controller integrates there (not saturated: its
    /// anti-windup).
    ///
    /// ```
    /// use vengine_analytic::sies::Dynamometer;
    /// let d = Dynamometer { inertia: 0.1, setpoint: 300.0, proportional: 2.0, integral: 10.0,
    ///     max_torque: 100.0, error_integral: 0.0 };
    /// // 10 rad/s too fast with 1 rad of error stored: 2·(−10) + 10·1 = −10 N·m
    /// assert_eq!(d.torque_with(310.0, 1.0), (-10.0, true));
    /// // 100 rad/s too fast: −200 N·m, held at the limit, not integrating
    /// assert_eq!(d.torque_with(400.0, 0.0), (-100.0, false));
    /// ```
    pub fn torque_with(&self, speed: f64, error_integral: f64) -> (f64, bool) {
        let unclamped =
            self.proportional * (self.setpoint - speed) + self.integral * error_integral;
        let torque = unclamped.clamp(-self.max_torque, self.max_torque);
        (torque, torque == unclamped)
    }
}

/// A throttle plate angle set-point over time (α from closed, rad).
pub trait ThrottleController {
    /// The plate angle at time t (s) and engine speed ω (rad/s).
    fn angle(&mut self, time: f64, speed: f64) -> f64;
}

/// The throttle's control input (Fig. 9.16).
pub enum ThrottleInput {
    /// Held at an angle (rad from closed).
    Constant(f64),
    /// From `from` to `to` (rad) over `duration` (s) starting at `start` (s).
    Ramp {
        /// Angle before the ramp (rad).
        from: f64,
        /// Angle after it (rad).
        to: f64,
        /// Start time (s).
        start: f64,
        /// Duration (s).
        duration: f64,
    },
    /// `before` until `at` (s), then `after` (rad).
    Step {
        /// Angle before (rad).
        before: f64,
        /// Angle after (rad).
        after: f64,
        /// Switch time (s).
        at: f64,
    },
    /// Linear between (time (s), angle (rad)) points.
    Table(Vec<(f64, f64)>),
    /// A plate-controller model.
    Controller(Box<dyn ThrottleController>),
}

impl std::fmt::Debug for ThrottleInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Constant(a) => write!(f, "Constant({a})"),
            Self::Ramp {
                from,
                to,
                start,
                duration,
            } => write!(f, "Ramp({from} → {to}, {start} s, {duration} s)"),
            Self::Step { before, after, at } => write!(f, "Step({before} → {after} at {at} s)"),
            Self::Table(p) => write!(f, "Table({} points)", p.len()),
            Self::Controller(_) => write!(f, "Controller"),
        }
    }
}

impl ThrottleInput {
    #[inline]
    fn angle(&mut self, t: f64, speed: f64) -> f64 {
        match self {
            Self::Constant(a) => *a,
            Self::Ramp {
                from,
                to,
                start,
                duration,
            } => {
                if t <= *start {
                    *from
                } else if *duration <= 0.0 || t >= *start + *duration {
                    *to
                } else {
                    *from + (*to - *from) * (t - *start) / *duration
                }
            }
            Self::Step { before, after, at } => {
                if t < *at {
                    *before
                } else {
                    *after
                }
            }
            Self::Table(points) => {
                if points.is_empty() {
                    return 0.0;
                }
                if t <= points[0].0 {
                    return points[0].1;
                }
                for p in points.windows(2) {
                    if t <= p[1].0 {
                        return p[0].1 + (p[1].1 - p[0].1) * (t - p[0].0) / (p[1].0 - p[0].0);
                    }
                }
                points[points.len() - 1].1
            }
            Self::Controller(c) => c.angle(t, speed),
        }
    }
}

/// The gas pressure in every cylinder against its own cycle angle — one trace, alike for
/// every cylinder (a fired or motored cycle of the cycle-by-cycle model, `vengine cycle`'s
/// step table), at equal steps over the cycle and periodic — and the crankcase's pressure: the
/// gas torque on the crankshaft is Σ_i (p(φ_i) − p_cc)·A_p·dx_i/dθ, each cylinder's gas force
/// on its piston through the exact kinematics (Eq. 4.35; dx/dθ the piston's travel per radian
/// of crank).
#[derive(Debug, Clone, PartialEq)]
pub struct GasTorque {
    pressures: Vec<f64>,
    crankcase: f64,
}

impl GasTorque {
    /// From `pressures` (Pa) at cycle angles k·(cycle)/n, k = 0…n−1 (n ≥ 4; all finite and
    /// positive), and the crankcase pressure (Pa, finite, ≥ 0).
    ///
    /// ```
    /// use vengine_analytic::sies::GasTorque;
    /// let g = GasTorque::new(vec![1e5, 2e5, 3e5, 2e5], 1e5).unwrap();
    /// // halfway between the first two points of a 720° cycle (at 90°): 1.5 bar
    /// assert!((g.pressure(std::f64::consts::FRAC_PI_2, 4.0 * std::f64::consts::PI) - 1.5e5).abs() < 1e-9);
    /// ```
    pub fn new(pressures: Vec<f64>, crankcase: f64) -> Result<Self, AnalyticError> {
        if pressures.len() < 4 || pressures.iter().any(|p| !(p.is_finite() && *p > 0.0)) {
            return Err(AnalyticError::OutOfRange {
                parameter: "gas_pressures",
                value: pressures.len() as f64,
                reason: "needs at least 4 finite, positive pressures".into(),
            });
        }
        if !(crankcase.is_finite() && crankcase >= 0.0) {
            return Err(AnalyticError::OutOfRange {
                parameter: "crankcase_pressure",
                value: crankcase,
                reason: "must be finite and at least 0".into(),
            });
        }
        Ok(Self {
            pressures,
            crankcase,
        })
    }

    /// The cylinder pressure (Pa) at cycle angle φ (rad) of a cycle of `period` (rad): linear
    /// between the trace's points, periodic.
    pub fn pressure(&self, cycle_angle: f64, period: f64) -> f64 {
        let n = self.pressures.len();
        let x = (cycle_angle / period).rem_euclid(1.0) * n as f64;
        let k = (x.floor() as usize).min(n - 1);
        let f = x - k as f64;
        let (a, b) = (self.pressures[k], self.pressures[(k + 1) % n]);
        a + f * (b - a)
    }

    /// The crankcase pressure (Pa).
    pub fn crankcase(&self) -> f64 {
        self.crankcase
    }

    /// The gas torque on the crankshaft (N·m) at engine angle θ (rad).
    pub fn torque(&self, engine: &crate::engine::Engine, engine_angle: f64) -> f64 {
        let mechanism = engine.mechanism();
        let area = mechanism.piston_area();
        let period = engine.strokes().cycle_angle();
        (0..engine.cylinder_count())
            .map(|i| {
                let theta = engine.cylinder_engine_angle(i, engine_angle);
                let travel = mechanism.evaluate(theta, 1.0, 0.0).piston_velocity;
                (self.pressure(engine.cylinder_cycle_angle(i, engine_angle), period)
                    - self.crankcase)
                    * area
                    * travel
            })
            .sum()
    }
}

/// Valve flow areas against the cycle angle and speed: the slot the valvetrain model fills.
pub trait Valvetrain {
    /// (intake, exhaust) flow area of one cylinder (m²) at its cycle angle (rad) and the engine
    /// speed (rad/s).
    fn areas(&self, cycle_angle: f64, speed: f64) -> (f64, f64);

    /// (intake, exhaust) discharge coefficients at the valves' present lift, where the
    /// valvetrain maps them (against lift over diameter); `None` leaves the run's constant.
    fn discharge(&self, _cycle_angle: f64, _speed: f64) -> (Option<f64>, Option<f64>) {
        (None, None)
    }
}

/// One step's results.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StepRecord {
    /// Time (s).
    pub time: f64,
    /// Engine angle θ (rad, unbounded).
    pub engine_angle: f64,
    /// Cycle angle (rad, [0, 4π) or [0, 2π)).
    pub cycle_angle: f64,
    /// Crank speed ω (rad/s).
    pub speed: f64,
    /// Crank acceleration α (rad/s²).
    pub acceleration: f64,
    /// Sum of the cylinders' inertia torques (N·m).
    pub inertia_torque: f64,
    /// The connection's torque (N·m).
    pub connection_torque: f64,
    /// The gas torque (N·m; 0 without a [`GasTorque`]).
    pub gas_torque: f64,
    /// Kinetic energy of the crankshaft, connection, pistons and rods, ½·J(θ)·ω² (J).
    pub kinetic_energy: f64,
    /// Every cylinder's state.
    pub cylinders: Vec<CylinderState>,
    /// Every cylinder's compression-ratio equivalence over one step, 1 − V̇·Δt/V (Eq. 8.5).
    pub compression_ratio_equivalence: Vec<f64>,
    /// Crankcase volume (m³), when the engine gives V_cTDC.
    pub crankcase_volume: Option<f64>,
    /// Throttle angle (rad from closed) and flow area (m²), when a throttle is fitted.
    pub throttle: Option<(f64, f64)>,
    /// Every cylinder's (intake, exhaust) valve area (m²), when a valvetrain is connected.
    pub valves: Vec<(f64, f64)>,
}

/// The simulation's set-up.
pub struct Simulation {
    /// The engine and its moving parts.
    pub cranktrain: Cranktrain,
    /// Crankcase volume with cylinder 1 at TDC (m³), if known.
    pub crankcase_volume_tdc: Option<f64>,
    /// What drives the crankshaft.
    pub crankshaft: Crankshaft,
    /// Time step (s).
    pub step: f64,
    /// Integrator of the virtual engine.
    pub integrator: Integrator,
    /// The throttle and its input, if fitted.
    pub throttle: Option<(Throttle, ThrottleInput)>,
    /// The connection, if any.
    pub connection: Option<Box<dyn EngineConnection>>,
    /// The valvetrain, if any.
    pub valvetrain: Option<Box<dyn Valvetrain>>,
    /// The cylinders' gas pressure, if any: its torque is added to the crankshaft's (the
    /// virtual engine) or recorded (the engine sub-model).
    pub gas: Option<GasTorque>,
}

impl Simulation {
    /// Runs for `duration` (s), calling `record` every `every`-th step (and at t = 0).
    ///
    /// A virtual engine whose speed leaves ±[`MAX_SIMULATED_SPEED`] (or stops being finite),
    /// or that turns more than [`MAX_STEP_ANGLE`] in a step, stops the run with an error
    /// naming the time and the speed (`speed`, or `step` for the step too long for it); the
    /// steps recorded before it stand.
    pub fn run(
        &mut self,
        duration: f64,
        every: usize,
        mut record: impl FnMut(&StepRecord),
    ) -> Result<(), AnalyticError> {
        let bad = |parameter, value: f64, reason: &str| AnalyticError::OutOfRange {
            parameter,
            value,
            reason: reason.to_string(),
        };
        if !(self.step.is_finite() && self.step > 0.0 && self.step <= 0.1) {
            return Err(bad("step", self.step, "must be in (0, 0.1] s"));
        }
        if !(duration.is_finite() && duration >= 0.0 && duration / self.step <= 1e9) {
            return Err(bad(
                "duration",
                duration,
                "must be finite, ≥ 0 and at most 1e9 steps",
            ));
        }
        let steps = (duration / self.step).round() as usize;
        let every = every.max(1);
        let engine = self.cranktrain.engine().clone();
        let n = engine.cylinder_count();
        let connection_inertia = self.connection.as_ref().map_or(0.0, |c| c.inertia());
        let virtual_engine = matches!(self.crankshaft, Crankshaft::VirtualEngine { .. });
        // a virtual engine's speed past what it follows, or its step past its crank angle
        // (every step's check is two comparisons; the speed in rev/min only for the message)
        let runaway = |t: f64, omega: f64, turned: f64| -> Result<(), AnalyticError> {
            let rpm = || omega * 30.0 / std::f64::consts::PI;
            if !(omega.is_finite() && omega.abs() <= MAX_SIMULATED_SPEED) {
                return Err(bad(
                    "speed",
                    omega,
                    &format!(
                        "the crankshaft reached {:.0} rev/min at t = {t} s, beyond the \
                         ±30 000 rev/min a run follows (a torque too large for the inertia?)",
                        rpm()
                    ),
                ));
            }
            if turned.abs() > MAX_STEP_ANGLE {
                return Err(bad(
                    "step",
                    self.step,
                    &format!(
                        "turns the crank {:.1}° in a step at t = {t} s ({:.0} rev/min); at \
                         most 90° a step follows the inertia torque's second order: give a \
                         shorter step (a degree or less for accuracy)",
                        turned.to_degrees(),
                        rpm()
                    ),
                ));
            }
            Ok(())
        };
        let (mut theta, mut omega) = match &self.crankshaft {
            Crankshaft::VirtualEngine { initial_speed, .. } => (0.0, *initial_speed),
            Crankshaft::SubModel(profile) => {
                let (_, w, _) = profile.at(0.0);
                (0.0, w)
            }
        };
        if virtual_engine {
            runaway(0.0, omega, 0.0)?;
        }
        let mut rec = StepRecord {
            cylinders: vec![CylinderState::default(); n],
            compression_ratio_equivalence: vec![1.0; n],
            ..StepRecord::default()
        };
        let mechanism = *engine.mechanism();
        let parts = *self.cranktrain.cylinder();
        let crank_inertia = parts.masses().crankshaft_inertia + connection_inertia;
        // Cylinders whose phases differ by whole crank revolutions (1 and 4, 2 and 3 of an
        // inline four) share one crank throw position, hence one mechanism state: evaluate
        // each distinct position once.
        let full_turn = 2.0 * std::f64::consts::PI;
        let mut throw_phases: Vec<f64> = Vec::new();
        let throw_of: Vec<usize> = engine
            .phases()
            .iter()
            .map(|&phase| {
                let same = |p: &f64| {
                    let d = (phase - p).rem_euclid(full_turn);
                    d < 1e-12 || full_turn - d < 1e-12
                };
                match throw_phases.iter().position(same) {
                    Some(t) => t,
                    None => {
                        throw_phases.push(phase);
                        throw_phases.len() - 1
                    }
                }
            })
            .collect();
        let throws = throw_phases.len();
        let multiplicity: Vec<f64> = (0..throws)
            .map(|t| throw_of.iter().filter(|&&x| x == t).count() as f64)
            .collect();
        let mut unit = vec![CylinderState::default(); throws];
        let mut trig = vec![(0.0f64, 1.0f64); throws];
        let mut last_theta = theta;
        let piston_area = mechanism.piston_area();
        let pistons_at_zero = engine.total_piston_position(0.0);
        let mut cylinder_inertia = vec![
            crate::dynamics::ReducedInertia {
                inertia: 0.0,
                derivative: 0.0
            };
            throws
        ];
        let total_inertia = |theta: f64| {
            let j = self.cranktrain.reduced_inertia(theta);
            (j.inertia + connection_inertia, j.derivative)
        };
        let mut alpha;
        // the throttle's last (input angle, area) and (plate angle, sin, cos)
        let mut throttle_memo: Option<(f64, f64)> = None;
        let mut plate_trig: Option<(f64, f64, f64)> = None;
        let mut throttle_changes: u64 = 0;
        // the compression-ratio equivalence of each throw
        let mut throw_equivalence = vec![1.0; throws];
        let mut until_record: usize = 0;
        let strokes = engine.strokes();
        let period = strokes.cycle_angle();
        let mut cycle = 0.0;
        for k in 0..=steps {
            let t = k as f64 * self.step;
            // the connection's torque over this step
            let connection_torque = match self.connection.as_mut() {
                Some(c) => c.torque(t, theta, omega, self.step),
                None => 0.0,
            };
            // one unit-speed evaluation per cylinder gives J(θ), J′(θ) and, scaled, the states
            let (mut j, mut dj) = (crank_inertia, 0.0);
            // sin ψ and cos ψ of every cylinder advance together by the step's Δθ (one sin_cos
            // for all of them), re-anchored exactly every 64 steps so the drift stays a few ulps
            // the cycle angle likewise: advanced by Δθ and wrapped, re-anchored every 64 steps
            // (a floating-point remainder each step is a library call)
            if k % 64 == 0 {
                for (i, phase) in throw_phases.iter().enumerate() {
                    let psi = mechanism.crank_angle(theta - phase);
                    trig[i] = psi.sin_cos();
                }
                cycle = cycle_angle(theta, strokes);
            } else {
                cycle += theta - last_theta;
                if cycle >= period {
                    cycle -= period;
                } else if cycle < 0.0 {
                    cycle += period;
                }
                if !(0.0..period).contains(&cycle) {
                    cycle = cycle_angle(theta, strokes); // a step of more than a cycle
                }
                let (sd, cd) = step_sin_cos(theta - last_theta);
                for (s, c) in trig.iter_mut() {
                    let next = *s * cd + *c * sd;
                    *c = *c * cd - *s * sd;
                    *s = next;
                }
            }
            last_theta = theta;
            for (i, phase) in throw_phases.iter().enumerate() {
                let psi = mechanism.crank_angle(theta - phase);
                unit[i] = mechanism.evaluate_sin_cos(psi, trig[i].0, trig[i].1, 1.0, 0.0);
                cylinder_inertia[i] = parts.reduced_inertia_of(&unit[i]);
                j += multiplicity[i] * cylinder_inertia[i].inertia;
                dj += multiplicity[i] * cylinder_inertia[i].derivative;
            }
            // the gas torque from the throws' unit-speed travel just evaluated
            let gas_torque = match &self.gas {
                None => 0.0,
                Some(g) => {
                    let area = piston_area;
                    (0..n)
                        .map(|i| {
                            let p = g.pressure(engine.cylinder_cycle_angle(i, theta), period);
                            (p - g.crankcase) * area * unit[throw_of[i]].piston_velocity
                        })
                        .sum()
                }
            };
            alpha = match &self.crankshaft {
                Crankshaft::VirtualEngine { torque, .. } => {
                    (torque + connection_torque + gas_torque - 0.5 * dj * omega * omega) / j
                }
                Crankshaft::SubModel(profile) => profile.at(t).2,
            };
            // record the state at t
            // every `every`-th step, counted down (a run-time `%` is an integer division)
            let due = until_record == 0;
            until_record = if due { every - 1 } else { until_record - 1 };
            if due || k == steps {
                rec.time = t;
                rec.engine_angle = theta;
                rec.cycle_angle = cycle;
                rec.speed = omega;
                rec.acceleration = alpha;
                rec.connection_torque = connection_torque;
                rec.gas_torque = gas_torque;
                rec.inertia_torque = 0.0;
                for t in 0..throws {
                    let ji = cylinder_inertia[t];
                    rec.inertia_torque -= multiplicity[t]
                        * (ji.inertia * alpha + 0.5 * ji.derivative * omega * omega);
                    // Eq. 8.5, the rate form over one step (alike for a throw's cylinders)
                    throw_equivalence[t] =
                        crate::mechanism::compression_ratio_equivalence_from_rate(
                            unit[t].volume,
                            omega * unit[t].volume_rate,
                            self.step,
                        );
                }
                // each cylinder's state built in place from its throw's
                for ((state, equivalence), &t) in rec
                    .cylinders
                    .iter_mut()
                    .zip(rec.compression_ratio_equivalence.iter_mut())
                    .zip(&throw_of)
                {
                    *state = unit[t].at_speed(omega, alpha);
                    *equivalence = throw_equivalence[t];
                }
                rec.kinetic_energy = 0.5 * j * omega * omega;
                // Eq. 4.36 from the pistons just evaluated (the sum engine.crankcase_volume
                // takes, without evaluating them again)
                let swept: f64 = rec.cylinders.iter().map(|s| s.piston_position).sum();
                rec.crankcase_volume = self
                    .crankcase_volume_tdc
                    .map(|v| v - piston_area * (swept - pistons_at_zero));
                rec.throttle = self.throttle.as_mut().map(|(throttle, input)| {
                    let a = input.angle(t, omega);
                    if let Some((last, area)) = throttle_memo {
                        if last == a {
                            return (a, area); // a held input: the same area
                        }
                    }
                    // cos(θ_thC + α) by rotating the last one through the change (one
                    // Taylor series instead of a cosine), re-anchored every 64 changes
                    let plate = throttle.plate_angle(a);
                    let (s, c) = match plate_trig {
                        Some((p0, s0, c0)) if !throttle_changes.is_multiple_of(64) => {
                            let (sd, cd) = step_sin_cos(plate - p0);
                            (s0 * cd + c0 * sd, c0 * cd - s0 * sd)
                        }
                        _ => plate.sin_cos(),
                    };
                    throttle_changes += 1;
                    plate_trig = Some((plate, s, c));
                    let area = throttle.area_from_plate_cos(c);
                    throttle_memo = Some((a, area));
                    (a, area)
                });
                rec.valves.clear();
                if let Some(v) = &self.valvetrain {
                    for i in 0..n {
                        rec.valves
                            .push(v.areas(engine.cylinder_cycle_angle(i, theta), omega));
                    }
                }
                record(&rec);
            }
            if k == steps {
                break;
            }
            // advance
            match &self.crankshaft {
                Crankshaft::SubModel(profile) => {
                    let (angle, w, _) = profile.at(t + self.step);
                    theta = angle;
                    omega = w;
                }
                Crankshaft::VirtualEngine { torque, .. } => {
                    let applied = torque + connection_torque;
                    let gas = &self.gas;
                    let equation = |theta: f64, omega: f64| {
                        let (j, dj) = total_inertia(theta);
                        // the gas torque at the stage's own angle
                        let g = gas.as_ref().map_or(0.0, |g| g.torque(&engine, theta));
                        (applied + g - 0.5 * dj * omega * omega) / j
                    };
                    let h = self.step;
                    match self.integrator {
                        Integrator::SemiImplicitEuler => {
                            omega += h * alpha;
                            theta += h * omega;
                        }
                        Integrator::RungeKutta4 => {
                            let f = |th: f64, w: f64| (w, equation(th, w));
                            let k1 = (omega, alpha);
                            let k2 = f(theta + 0.5 * h * k1.0, omega + 0.5 * h * k1.1);
                            let k3 = f(theta + 0.5 * h * k2.0, omega + 0.5 * h * k2.1);
                            let k4 = f(theta + h * k3.0, omega + h * k3.1);
                            theta += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
                            omega += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
                        }
                    }
                    runaway(t + self.step, omega, theta - last_theta)?;
                }
            }
        }
        Ok(())
    }
}

/// sin and cos of a crank-angle step Δθ: their Taylor series through Δθ⁹ and Δθ¹⁰ for
/// |Δθ| < 0.1 rad (the first omitted terms, Δθ¹¹/11! and Δθ¹²/12!, are below 3e-18 of the
/// result: exact to the last bit or one ulp), `sin_cos` beyond.
fn step_sin_cos(d: f64) -> (f64, f64) {
    if d.abs() >= 0.1 {
        return d.sin_cos();
    }
    // Horner in d² with the reciprocal factorials as constants: multiplications only (a
    // division by a constant is not turned into a multiplication, and nine of them cost more
    // than the sine and cosine they replace)
    const S3: f64 = 1.0 / 6.0;
    const S5: f64 = 1.0 / 120.0;
    const S7: f64 = 1.0 / 5040.0;
    const S9: f64 = 1.0 / 362_880.0;
    const C2: f64 = 0.5;
    const C4: f64 = 1.0 / 24.0;
    const C6: f64 = 1.0 / 720.0;
    const C8: f64 = 1.0 / 40_320.0;
    const C10: f64 = 1.0 / 3_628_800.0;
    let d2 = d * d;
    let sin = d - d * d2 * (S3 - d2 * (S5 - d2 * (S7 - d2 * S9)));
    let cos = 1.0 - d2 * (C2 - d2 * (C4 - d2 * (C6 - d2 * (C8 - d2 * C10))));
    (sin, cos)
}

#[cfg(test)]
mod step_trig_tests {
    use super::step_sin_cos;

    #[test]
    fn the_series_is_sin_cos_to_rounding() {
        for k in -2000..=2000 {
            let d = k as f64 * 0.1 / 2000.0 * 0.999_999;
            let (s, c) = step_sin_cos(d);
            let (rs, rc) = d.sin_cos();
            assert!(
                (s - rs).abs() <= 2.0 * f64::EPSILON * rs.abs(),
                "{d}: {s} vs {rs}"
            );
            assert!((c - rc).abs() <= 2.0 * f64::EPSILON, "{d}: {c} vs {rc}");
        }
        assert_eq!(step_sin_cos(0.3), 0.3f64.sin_cos());
    }
}
