//! The cycle-by-cycle engine: every cylinder of the crank mechanism a control volume of a
//! two-component charge ([`charge_rates`]), breathing through its valves from an intake — a
//! fixed state, or a filling–emptying manifold behind a throttle (the thesis' Eq. 2.1 as a
//! full first-law volume) — into an exhaust at a fixed state or an exhaust manifold volume
//! behind a tailpipe ([`ExhaustVolume`]), fired by a Wiebe burn or
//! motored, fuelled for its inducted air or by port injection through an x–τ wall film, with
//! Woschni's wall heat, all integrated together by classical Runge–Kutta, at a held speed or
//! with the crankshaft free under the gas torque, its inertia, friction and a load
//! ([`CrankshaftDynamics`]).
//!
//! [`crate::motored_cycles`] (one cylinder at a fixed manifold state) and [`crate::breathe`]
//! (the motored engine behind its throttle) are this model with fewer parts.
//!
//! Every flow between two volumes is one orifice flow, computed once with the upstream gas's
//! state: the manifold loses exactly what a cylinder gains, and the gas that crosses carries
//! the enthalpy and burned fraction of the side it leaves. At a fixed intake state, gas a
//! cylinder pushes back into its intake port returns first with its own burned fraction (plug
//! flow; it comes back at the intake's temperature), so a residual is not lost to the
//! reservoir.

use crate::dynamics::{CylinderDynamics, ReducedInertia};
use crate::engine::{cycle_angle, Strokes};
use crate::error::AnalyticError;
use crate::flame::FlameMixture;
use crate::gas_exchange::{
    charge_port_flow, charge_rates_in, check_reservoirs, check_steps_per_cycle, ChargeFlow,
    GasState, Port, Reservoir,
};
use crate::knock::KnockModel;
use crate::masses::MassProperties;
use crate::mechanism::{CylinderState, Mechanism};
use crate::motored::{
    chen_flynn_fmep, wiebe_fraction, wiebe_hazard_and_rate, woschni_with_bore_factor, Combustion,
    CycleSummary, Fuel, MotoredStep, WallHeat, WallWetting,
};
use crate::sies::{Dynamometer, Valvetrain};
use crate::thermo::{Charge, GasModel};
use std::cell::{Cell, RefCell};
use std::f64::consts::PI;

/// What the cylinders draw from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Intake {
    /// A manifold held at a fixed state (its pressure is the MAP): a test-bed supply, or the
    /// quasi-steady map point.
    Fixed(Reservoir),
    /// A filling–emptying manifold volume fed from the ambient through the throttle (whose
    /// effective area the run is given against time), starting at `start_pressure`.
    Manifold {
        /// Manifold volume (m³), > 0.
        volume: f64,
        /// The ambient state upstream of the throttle.
        ambient: Reservoir,
        /// `Some(T)`: the manifold's gas held at T (K) — its walls exchanging whatever heat
        /// that takes, the isothermal manifold of the mean-value model's Eq. 2.1 and of a map
        /// at a fixed manifold state; `None`: adiabatic, the first law deciding its
        /// temperature (hot gas pushed back from the cylinders then heats it).
        temperature: Option<f64>,
        /// The manifold's pressure at the start (Pa, > 0; `None`: the ambient's). A run at a
        /// steady part throttle that starts near where it settles settles in fewer cycles.
        start_pressure: Option<f64>,
    },
}

/// The crankcase as a control volume (thesis Ch. 4.9): its volume falls as the pistons move
/// down, V_c = V_cTDC − π·B²/4·Σ (x_i − x_i(θ = 0)) (Eq. 4.36), it takes the gas that blows by
/// each cylinder's rings (an orifice of effective area `blow_by_area` between the cylinder and
/// the crankcase, either way) and vents through a breather to the ambient; its pressure is
/// what the pistons' undersides feel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crankcase {
    /// Crankcase volume with cylinder 1 at TDC (m³), > 0 and above the swept volumes' swing.
    pub volume_at_tdc: f64,
    /// Effective blow-by area past each cylinder's rings (m², ≥ 0).
    pub blow_by_area: f64,
    /// Effective area of the breather to the ambient (m², ≥ 0; 0 seals the crankcase).
    pub breather_area: f64,
    /// The ambient the breather vents to, and the crankcase's state at the start.
    pub ambient: Reservoir,
    /// `Some(T)`: the crankcase's gas held at T (K), its oil and walls taking whatever heat
    /// that takes (the hot blow-by otherwise heats an adiabatic crankcase without end);
    /// `None`: adiabatic.
    pub temperature: Option<f64>,
}

/// An exhaust manifold volume between the exhaust valves and the tailpipe — the filling and
/// emptying of Eq. 2.1 on the exhaust side — instead of a fixed back pressure: every
/// cylinder's exhaust flows through it, either way (a cylinder's blowdown raises the pressure
/// another's overlap sees), and it discharges through the tailpipe's effective area to
/// [`EngineSettings::exhaust`], which is also its state at the start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExhaustVolume {
    /// The manifold's volume (m³), > 0.
    pub volume: f64,
    /// Effective area of the tailpipe to the exhaust's back pressure (m², > 0).
    pub tailpipe_area: f64,
    /// `Some(T)`: the gas held at T (K), the walls taking whatever heat that takes; `None`:
    /// adiabatic.
    pub temperature: Option<f64>,
}

/// What the crankshaft drives, for [`CrankshaftDynamics`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Load {
    /// A constant torque (N·m) against the rotation: positive absorbs (a brake, a vehicle's
    /// steady road load), negative drives.
    Torque(f64),
    /// A dynamometer holding its speed set-point by its PI controller (torque limited, with
    /// its anti-windup), its rotor's inertia on the crankshaft and its integrator a state of
    /// the run, starting at its `error_integral`.
    Dynamometer(Dynamometer),
}

impl Load {
    /// The torque on the crankshaft (N·m, positive with rotation) at speed ω (rad/s), a
    /// dynamometer's integrator at `error_integral` (rad), and whether that integrates
    /// ([`Dynamometer::torque_with`]).
    ///
    /// ```
    /// use vengine_analytic::Load;
    /// // a constant 30 N·m brake loads the crankshaft with −30 N·m at any speed
    /// assert_eq!(Load::Torque(30.0).torque(250.0, 0.0), (-30.0, false));
    /// ```
    pub fn torque(&self, speed: f64, error_integral: f64) -> (f64, bool) {
        match self {
            Load::Torque(torque) => (-torque, false),
            Load::Dynamometer(d) => d.torque_with(speed, error_integral),
        }
    }

    /// The inertia it adds at the crankshaft (kg·m²): a dynamometer's rotor's, else 0.
    pub fn inertia(&self) -> f64 {
        match self {
            Load::Torque(_) => 0.0,
            Load::Dynamometer(d) => d.inertia,
        }
    }

    /// The rate of its integrator (rad/s) at speed ω (rad/s) where it integrates.
    pub fn integrator_rate(&self, speed: f64, integrating: bool) -> f64 {
        match self {
            Load::Dynamometer(d) if integrating => d.setpoint - speed,
            _ => 0.0,
        }
    }

    /// Checks it: a finite torque; a dynamometer's values finite, its inertia, gains and
    /// limit at least 0.
    pub fn validated(self) -> Result<Self, AnalyticError> {
        match self {
            Load::Torque(t) if !t.is_finite() => {
                return Err(bad("load_torque", t, "must be finite"));
            }
            Load::Dynamometer(dy) => {
                for (parameter, value, ok) in [
                    ("dynamometer_inertia", dy.inertia, dy.inertia >= 0.0),
                    ("dynamometer_setpoint", dy.setpoint, true),
                    (
                        "dynamometer_proportional",
                        dy.proportional,
                        dy.proportional >= 0.0,
                    ),
                    ("dynamometer_integral", dy.integral, dy.integral >= 0.0),
                    (
                        "dynamometer_max_torque",
                        dy.max_torque,
                        dy.max_torque >= 0.0,
                    ),
                    ("dynamometer_error_integral", dy.error_integral, true),
                ] {
                    if !(value.is_finite() && ok) {
                        return Err(bad(
                            parameter,
                            value,
                            "must be finite (inertia, gains and limit at least 0)",
                        ));
                    }
                }
            }
            Load::Torque(_) => {}
        }
        Ok(self)
    }
}

/// The crankshaft free to turn under the engine's torques: the thesis' virtual-engine
/// structure (Ch. 9), with the cycle model's own pressures. The speed and the time become
/// states of the run and the equation of motion
/// J(θ)·α + ½·J′(θ)·ω² = T_gas + T_load − T_friction
/// is integrated with the gas, J(θ) = J_crank + J_load + Σ_i J_eq(θ − ζ_i) every cylinder's
/// piston and rod ([`CylinderDynamics::reduced_inertia`]) and
/// T_gas = Σ_i (p_i − p_under)·A_p·dx_i/dθ (Eq. 4.35 through the exact kinematics), the
/// pistons' undersides at the crankcase's pressure (or, without a crankcase volume, the
/// ambient's: a fixed intake's pressure or the throttle's upstream).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrankshaftDynamics {
    /// Every cylinder's piston and rod, and the crankshaft's inertia (with its flywheel).
    pub masses: MassProperties,
    /// Chen–Flynn coefficients [A (Pa), B (–), C (Pa·s/m), D (Pa·s²/m²)] of the friction:
    /// every cylinder's FMEP = A + B·p_max + C·S̄_p + D·S̄_p² as a torque
    /// FMEP·V_d/(4π) against the rotation, S̄_p = S·ω/π at the present speed and p_max the
    /// cylinders' mean peak pressure of the cycle before (the first cycle: the ambient's);
    /// `None`: frictionless.
    pub friction: Option<[f64; 4]>,
    /// What the crankshaft drives.
    pub load: Load,
}

/// A prescribed speed ramp (the engine sub-model structure of Ch. 9 with the speed given, as
/// in a dynamometer's sweep): the speed held until the engine angle `start_angle`, then
/// changing at a constant rate until it reaches `final_speed`, held after. With θ′ the angle
/// since the ramp's start, ω(θ′) = √(ω_0² + 2·α·θ′) and t(θ′) = θ_s/ω_0 + (ω − ω_0)/α, in
/// closed form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedRamp {
    /// Engine angle from the run's start at which the ramp starts (rad, ≥ 0).
    pub start_angle: f64,
    /// The acceleration α (rad/s², finite and not 0).
    pub acceleration: f64,
    /// The speed it ends at and holds (rad/s, > 0, beyond the starting speed in the
    /// acceleration's direction).
    pub final_speed: f64,
}

impl SpeedRamp {
    /// (time (s), speed (rad/s), acceleration (rad/s²)) at engine angle θ (rad) from the start,
    /// from speed ω_0 (rad/s).
    ///
    /// ```
    /// use vengine_analytic::SpeedRamp;
    /// // from 100 rad/s at 10 rad/s² starting at 50 rad (0.5 s): 100 rad later
    /// // ω = √(100² + 2·10·100) = √12000, t = 0.5 + (√12000 − 100)/10
    /// let r = SpeedRamp { start_angle: 50.0, acceleration: 10.0, final_speed: 200.0 };
    /// let (t, w, a) = r.at(150.0, 100.0);
    /// assert!((w - 12000f64.sqrt()).abs() < 1e-12 && a == 10.0);
    /// assert!((t - (0.5 + (12000f64.sqrt() - 100.0) / 10.0)).abs() < 1e-12);
    /// ```
    pub fn at(&self, engine_angle: f64, initial_speed: f64) -> (f64, f64, f64) {
        let (w0, a) = (initial_speed, self.acceleration);
        let before = self.start_angle / w0;
        let since = engine_angle - self.start_angle;
        if since <= 0.0 {
            return (engine_angle / w0, w0, 0.0);
        }
        let w1 = self.final_speed;
        let ramp_angle = (w1 * w1 - w0 * w0) / (2.0 * a);
        if since >= ramp_angle {
            let t1 = before + (w1 - w0) / a;
            return (t1 + (since - ramp_angle) / w1, w1, 0.0);
        }
        let w = (w0 * w0 + 2.0 * a * since).sqrt();
        (before + (w - w0) / a, w, a)
    }
}

/// How the engine runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EngineSettings {
    /// Crank speed ω (rad/s), > 0: the engine's speed throughout, or with
    /// [`EngineSettings::crankshaft`] its speed at the start.
    pub speed: f64,
    /// What the cylinders draw from.
    pub intake: Intake,
    /// The exhaust's state (back pressure and temperature): what the exhaust valves see, or
    /// with [`EngineSettings::exhaust_volume`] what the tailpipe discharges to (and the
    /// volume's state at the start).
    pub exhaust: Reservoir,
    /// The exhaust manifold as a volume behind a tailpipe; `None`: the valves discharge to
    /// the fixed `exhaust`.
    pub exhaust_volume: Option<ExhaustVolume>,
    /// Discharge coefficient C_D of both valve sets, (0, 1]: effective area C_D·A.
    pub discharge_coefficient: f64,
    /// Steps per 720° cycle, a multiple of 4 and at least 72: the grid of the records, of the
    /// injections and of the intake-closing state, and the longest integration step.
    pub steps_per_cycle: usize,
    /// The integration's error control (> 0): within each step, Runge–Kutta sub-steps short
    /// enough that each one's estimated local error is at most this fraction of every
    /// volume's mass (a cylinder's at least its swept volume's mass at the intake's state),
    /// temperature and energy scale — [`DEFAULT_TOLERANCE`] is a good start;
    /// `f64::INFINITY` turns it off (classical Runge–Kutta at the steps, which a wide-open
    /// valve near its pressure balance can make unstable).
    pub tolerance: f64,
    /// Combustion in every cylinder, if the engine is fired; `None`: motored.
    pub combustion: Option<Combustion>,
    /// Heat transfer to the walls; `None`: adiabatic.
    pub wall_heat: Option<WallHeat>,
    /// The crankcase with blow-by and breather; `None`: no crankcase volume (nothing blows by).
    pub crankcase: Option<Crankcase>,
    /// The crankshaft free under the engine's torques and its load, from `speed`; `None`: the
    /// speed held at `speed` (the engine sub-model structure: a dynamometer of infinite
    /// stiffness).
    pub crankshaft: Option<CrankshaftDynamics>,
    /// The speed ramped from `speed` as prescribed (not with a free crankshaft); `None`: held.
    pub ramp: Option<SpeedRamp>,
}

/// One engine cycle (720° of the crank from a firing TDC of cylinder 1's frame).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EngineCycle {
    /// Cycle number (0-based).
    pub cycle: usize,
    /// Each cylinder's cycle (over the engine's 720°, which for a periodic state is any of
    /// its own).
    pub cylinders: Vec<CycleSummary>,
    /// Mean manifold pressure over the cycle, the MAP (Pa): its time integral, integrated with
    /// the state, over the cycle's time.
    pub manifold_pressure: f64,
    /// Lowest and highest manifold pressure at the cycle's steps (Pa).
    pub manifold_pressure_range: (f64, f64),
    /// Mass in through the throttle over the cycle (kg; 0 at a fixed intake).
    pub throttle_mass: f64,
    /// The manifold's mass change minus (throttle in − cylinders' draw), over its mass: a
    /// check, rounding (0 at a fixed intake).
    pub manifold_mass_balance: f64,
    /// Mass out through the crankcase's breather over the cycle (kg; 0 without a crankcase).
    pub breather_mass: f64,
    /// The crankcase's mass change minus (blow-by in − breather out), over its mass: a check,
    /// rounding (0 without a crankcase).
    pub crankcase_mass_balance: f64,
    /// The cycle's duration (s): 4π/ω at a held speed ([`EngineCycle::mean_speed`] is 4π over
    /// it).
    pub duration: f64,
    /// The crankshaft's speed at the cycle's end (rad/s).
    pub end_speed: f64,
    /// The load's torque on the crankshaft over the cycle, its work over 4π (N·m, positive
    /// with rotation: a dynamometer absorbing reads negative; 0 at a held speed).
    pub load_torque: f64,
    /// The friction torque over the cycle, its work over 4π (N·m, against the rotation; 0 at
    /// a held speed or without friction).
    pub friction_torque: f64,
    /// Mean exhaust pressure over the cycle (Pa): the exhaust volume's time integral over the
    /// cycle's time, or the fixed back pressure.
    pub exhaust_pressure: f64,
    /// Mass out through the tailpipe over the cycle (kg; 0 without an exhaust volume).
    pub tailpipe_mass: f64,
    /// Temperature of the gas all the cylinders' exhaust valves passed over the cycle, net of
    /// what flowed back (K; NaN if none left): as each cylinder's
    /// [`CycleSummary::exhaust_temperature`], of their gas together, what the exhaust
    /// receives.
    pub exhaust_temperature: f64,
    /// The exhaust volume's mass change minus (the cylinders' exhaust out − the tailpipe's),
    /// over its mass: a check, rounding (0 without an exhaust volume).
    pub exhaust_mass_balance: f64,
    /// What the integrator did over the cycle: its sub-steps and evaluations of the rates.
    pub solver: SolverCounts,
}

/// What the integrator did over one cycle (the cost of its accuracy): the sub-steps of the
/// error control, accepted and rejected, and the evaluations of the whole engine's rates
/// (every cylinder's, the manifold's, the crankcase's, the crankshaft's, at one state). Each
/// sub-step, accepted or rejected, costs four evaluations (three classical Runge–Kutta
/// stages and the rates at its end, which are the next sub-step's first; fewer if a stage is
/// refused); a burn's start or end within a step and a port emptied within a sub-step cost
/// more.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SolverCounts {
    /// Sub-steps taken (at least one per step of the grid).
    pub sub_steps: u64,
    /// Sub-steps rejected by the error control and retried shorter.
    pub rejected_sub_steps: u64,
    /// Evaluations of the engine's rates, completed (a stage refused as past what the gas
    /// can do is not one; its sub-step is counted rejected).
    pub evaluations: u64,
}

impl EngineCycle {
    /// The cycle's mean speed, 4π over its duration (rad/s).
    ///
    /// ```
    /// use vengine_analytic::EngineCycle;
    /// // a 40 ms cycle: 3000 rev/min, 100π rad/s
    /// let c = EngineCycle { duration: 0.04, ..Default::default() };
    /// assert!((c.mean_speed() - 100.0 * std::f64::consts::PI).abs() < 1e-12);
    /// ```
    pub fn mean_speed(&self) -> f64 {
        CYCLE / self.duration
    }
}

/// The engine after one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EngineStep<'a> {
    /// Cycle number (0-based).
    pub cycle: usize,
    /// Step within the cycle (0-based).
    pub step: usize,
    /// Time at the step's end (s).
    pub time: f64,
    /// Crankshaft speed (rad/s).
    pub speed: f64,
    /// Crankshaft acceleration (rad/s², 0 at a held speed), from the equation of motion.
    pub acceleration: f64,
    /// The gas torque on the crankshaft, Σ_i (p_i − p_under)·A_p·dx_i/dθ (N·m, Eq. 4.35; the
    /// undersides at the crankcase's pressure, or without one the ambient's).
    pub gas_torque: f64,
    /// The load's torque on the crankshaft (N·m, positive with rotation; NaN at a held
    /// speed).
    pub load_torque: f64,
    /// Manifold pressure (Pa).
    pub manifold_pressure: f64,
    /// Manifold temperature (K).
    pub manifold_temperature: f64,
    /// Burned fraction of the manifold's gas.
    pub manifold_burned_fraction: f64,
    /// The throttle's effective area at the step's end (m²; 0 at a fixed intake).
    pub throttle_area: f64,
    /// The exhaust pressure the valves see (Pa): the exhaust volume's, or the fixed back
    /// pressure.
    pub exhaust_pressure: f64,
    /// The exhaust volume's temperature (K), or the fixed exhaust's.
    pub exhaust_temperature: f64,
    /// Burned fraction of the exhaust volume's gas (of what flows back from a fixed exhaust).
    pub exhaust_burned_fraction: f64,
    /// Crankcase pressure (Pa; NaN without a crankcase).
    pub crankcase_pressure: f64,
    /// Crankcase volume (m³; NaN without a crankcase).
    pub crankcase_volume: f64,
    /// Every cylinder (cycle angle its own).
    pub cylinders: &'a [MotoredStep],
}

/// A combustion event: the energy it releases (J), the time it starts (s), its duration (rad)
/// and the energy (J) each kilogram of the cylinder's fresh charge releases as it burns — 0
/// for a fixed heat ([`Fuel::Heat`]), released on the Wiebe schedule whatever the charge does.
type Event = (f64, f64, f64, f64);

/// The engine's default error control ([`EngineSettings::tolerance`]): 1e-5, which holds the
/// built-in engine's torque and volumetric efficiency within 2e-4 of a run at 1e-7 (measured
/// at 45° throttle: 1.5e-4 at 1000 rpm, 2e-5 at 6000 rpm; docs/speed.md).
pub const DEFAULT_TOLERANCE: f64 = 1e-5;

/// No event burning.
const NO_EVENT: Event = (0.0, f64::NEG_INFINITY, 0.0, 0.0);

/// What a cylinder's rates take from its cycle so far besides its state.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Reference {
    /// Woschni's reference state at intake closing, (p (Pa), V (m³), T (K), γ), once there is
    /// one.
    woschni: Option<(f64, f64, f64, f64)>,
    /// The end gas whose autoignition the knock integral follows.
    end_gas: EndGas,
}

/// Before the first intake closing.
const NO_REFERENCE: Reference = Reference {
    woschni: None,
    end_gas: EndGas::Gone,
};

/// A cylinder's end gas, for the knock integral ([`Combustion::knock`]).
#[derive(Debug, Clone, Copy, PartialEq)]
enum EndGas {
    /// None to follow: no knock model, or the burn has ended and the intake not closed since.
    Gone,
    /// The whole charge, from intake closing until its burn starts: T_u = T.
    Charge,
    /// The gas ahead of the flame, compressed isentropically by the cylinder's pressure from
    /// its state at the burn's start (before the intake's closing too, for a burn sparked that
    /// early; kept through the closing), taken once there: the charge's gas then (fresh and
    /// residual), its s°(T₀) − R·ln p₀ (J/(kg·K)), and T₀ (K), (γ₀ − 1)/γ₀ and p₀ (Pa) for
    /// Newton's first guess, T₀·(p/p₀)^((γ₀ − 1)/γ₀).
    Unburned {
        gas: GasModel,
        entropy: f64,
        temperature: f64,
        exponent: f64,
        pressure: f64,
    },
}

/// A cylinder's integrated quantities: gas mass and temperature, the cumulative intake and
/// exhaust inflows, the enthalpy carried in, the work done, the heat released by combustion
/// and the heat from the walls, the burned gas's mass, the mass pushed back into the intake
/// port with its burned part, the cumulative blow-by out, and the enthalpy and burned mass
/// carried in through the exhaust valves (for the exhausted gas's temperature), and the knock
/// integral ∫dt/τ (the last three not under the error control, so that they change no other
/// figure).
const CYLINDER: usize = 15;

/// A cylinder's knock integral's index in its state.
const KNOCK: usize = 14;

/// The crankcase's: mass, temperature, burned mass and the cumulative breather outflow.
const CRANKCASE: usize = 4;

/// The exhaust volume's, with [`ExhaustVolume`] (else unused): mass, temperature, burned
/// mass, the cumulative tailpipe outflow and the integral of its pressure over time.
const EXHAUST: usize = 5;

/// The crankshaft's, with [`CrankshaftDynamics`] (else unused): time, speed, the
/// dynamometer's integrator, and the load's and the friction's cumulative work.
const DYNAMICS: usize = 5;

/// The manifold's: mass, temperature, burned mass, the cumulative throttle inflow and the
/// integral of its pressure over time (for the cycle's mean, not held to the steps).
const MANIFOLD: usize = 5;

/// Whether a Runge–Kutta stage's failure is the gas's — a volume's mass, temperature or
/// pressure through zero — rather than an input's (the throttle's area, a stalled crankshaft).
fn past_the_gas(e: &AnalyticError) -> bool {
    match e {
        AnalyticError::OutOfRange { parameter, .. }
        | AnalyticError::NotFinite { parameter, .. } => {
            !matches!(*parameter, "throttle_area" | "speed")
        }
        _ => false,
    }
}

fn bad(parameter: &'static str, value: f64, reason: &str) -> AnalyticError {
    AnalyticError::OutOfRange {
        parameter,
        value,
        reason: reason.to_string(),
    }
}

/// Checks a free crankshaft's friction and load (its masses are checked with the mechanism).
pub(crate) fn check_crankshaft(
    d: &CrankshaftDynamics,
) -> Result<CrankshaftDynamics, AnalyticError> {
    if let Some(k) = d.friction {
        if let Some(c) = k.iter().find(|c| !c.is_finite()) {
            return Err(bad(
                "chen_flynn",
                *c,
                "friction coefficients must be finite",
            ));
        }
    }
    d.load.validated()?;
    Ok(*d)
}

/// Checks a ramp from speed ω_0 (rad/s): its start angle at least 0, its acceleration finite
/// and not 0, its final speed positive and in the acceleration's direction.
pub(crate) fn check_ramp(r: &SpeedRamp, initial_speed: f64) -> Result<(), AnalyticError> {
    let toward = (r.final_speed - initial_speed) * r.acceleration;
    if !(r.start_angle.is_finite()
        && r.start_angle >= 0.0
        && r.acceleration.is_finite()
        && r.acceleration != 0.0
        && r.final_speed.is_finite()
        && r.final_speed > 0.0
        && toward > 0.0)
    {
        return Err(bad(
            "ramp",
            r.acceleration,
            "needs a start angle ≥ 0, a finite acceleration other than 0 and a positive final speed it leads to",
        ));
    }
    Ok(())
}

/// Checks a combustion's and the walls' settings.
pub(crate) fn check_combustion(
    combustion: &Option<Combustion>,
    wall_heat: &Option<WallHeat>,
) -> Result<(), AnalyticError> {
    if let Some(c) = combustion {
        if !(c.start.is_finite() && (0.0..4.0 * PI).contains(&c.start)) {
            return Err(bad("combustion_start", c.start, "must be in [0, 4π) rad"));
        }
        if !(c.duration > 0.0 && c.duration <= 2.0 * PI) {
            return Err(bad(
                "combustion_duration",
                c.duration,
                "must be in (0, 2π] rad",
            ));
        }
        if !(c.wiebe_a > 0.0 && c.wiebe_a.is_finite()) {
            return Err(bad("wiebe_a", c.wiebe_a, "must be positive"));
        }
        if !(c.wiebe_m >= 0.0 && c.wiebe_m.is_finite()) {
            return Err(bad("wiebe_m", c.wiebe_m, "must be at least 0"));
        }
        if let Some(f) = &c.flame_speed {
            f.check()?;
        }
        if let Some(k) = &c.knock {
            k.check()?;
        }
        match c.fuel {
            Fuel::Heat(q) if !(q > 0.0 && q.is_finite()) => {
                return Err(bad("fuel_heat", q, "must be positive"));
            }
            Fuel::AirFuelRatio {
                ratio,
                lower_heating_value,
            } if !(ratio > 0.0
                && ratio.is_finite()
                && lower_heating_value > 0.0
                && lower_heating_value.is_finite()) =>
            {
                return Err(bad(
                    "air_fuel_ratio",
                    ratio,
                    "needs a positive ratio and heating value",
                ));
            }
            Fuel::PortInjection {
                lower_heating_value,
                stoichiometric_ratio,
                wall_wetting: w,
            } => {
                for (parameter, value, ok) in [
                    (
                        "lower_heating_value",
                        lower_heating_value,
                        lower_heating_value > 0.0,
                    ),
                    (
                        "stoichiometric_ratio",
                        stoichiometric_ratio,
                        stoichiometric_ratio > 0.0,
                    ),
                    (
                        "wall_fraction",
                        w.fraction,
                        (0.0..1.0).contains(&w.fraction),
                    ),
                    ("film_time_constant", w.time_constant, w.time_constant > 0.0),
                    (
                        "injection_angle",
                        w.injection_angle,
                        (0.0..4.0 * PI).contains(&w.injection_angle),
                    ),
                ] {
                    if !(value.is_finite() && ok) {
                        return Err(bad(
                            parameter,
                            value,
                            "out of range (heating value and ratio > 0, X in [0, 1), τ > 0, angle in [0, 4π))",
                        ));
                    }
                }
            }
            _ => {}
        }
    }
    if let Some(w) = wall_heat {
        if !(w.wall_temperature.is_finite() && w.wall_temperature > 0.0) {
            return Err(bad(
                "wall_temperature",
                w.wall_temperature,
                "must be positive",
            ));
        }
    }
    Ok(())
}

/// The model's fixed parts, shared by every stage.
struct Model<'a> {
    charge: Charge,
    mechanism: &'a Mechanism,
    phases: &'a [f64],
    valves: &'a dyn Valvetrain,
    throttle: &'a dyn Fn(f64) -> f64,
    s: &'a EngineSettings,
    exhaust_burned: f64,
    swept: f64,
    /// Woschni's 3.26·B^−0.2.
    woschni_factor: f64,
    /// sin ζ_i and cos ζ_i of each cylinder's phase.
    phase_sin_cos: Vec<(f64, f64)>,
    /// Σ x_i at θ = 0, the crankcase volume's reference (m).
    pistons_at_zero: f64,
    /// Stroke over π (m/rad): the mean piston speed per unit crank speed.
    stroke_over_pi: f64,
    /// The swept volume's mass at the intake's (fixed or ambient) state (kg): the error
    /// control's floor on a cylinder's mass scale.
    charge_scale: f64,
    /// The crankshaft's dynamics with every cylinder's moving parts, if it is free.
    dynamics: Option<(CylinderDynamics, CrankshaftDynamics)>,
    /// The pistons' undersides' pressure without a crankcase volume (Pa): the intake's
    /// ambient (with one, its own pressure).
    ambient_pressure: f64,
    /// The cylinders' mean peak pressure of the cycle before (Pa), for the friction.
    friction_peak: Cell<f64>,
    /// Evaluations of the rates completed so far.
    evaluations: Cell<u64>,
    /// What the rates take from the time and speed alone, each cylinder's kinematics, valves
    /// and burn, kept from the last evaluation: a Runge–Kutta sub-step's stages come in pairs
    /// at one time (k2 and k3 at its middle, k4 and the end's rates at its end).
    time_terms: RefCell<TimeTerms>,
    /// The stepping's time tolerance (s), 1e-9 of a step: an event or a sub-step's end within
    /// it of a step's or a cut's is taken there, and a cut's valves are taken this far either
    /// side of it ([`Within`]).
    time_tolerance: f64,
    /// The combustion's knock model, if it has one, with its delay factor
    /// ([`KnockModel::delay_factor`]).
    knock: Option<(KnockModel, f64)>,
}

/// What the rates take from the time and speed alone, at the (time, speed) of `key` (their
/// bits; `None`: not yet): each cylinder's kinematics, valve flow areas and discharge
/// coefficients (either side of the time where `sided`, [`Within`]), and its burn's release
/// for the event it was taken for.
#[derive(Default)]
struct TimeTerms {
    key: Option<(u64, u64)>,
    sided: bool,
    cylinders: Vec<CylinderTimeTerms>,
}

/// Where in a sub-step the rates are taken. A valve's event on a cut (a step's end, or an
/// intake's closing, found where its area is first 0) is on one side of it for the sub-step
/// before and on the other for the one after, and the valves at the instant itself are
/// neither: area 0 or, as rounding puts the angle, a sine-shaped area's 5e-33 m² at its
/// closing, and a valve whose area jumps (the tests' square valves) has either. Woschni's
/// velocity and the knock integral switch with whether a valve is open, and a jumping area
/// takes its flow with it. So at a cut the rates take the valves (areas, discharge
/// coefficients, open or shut) as they are the stepping's time tolerance (1e-9 of a step)
/// after it for the sub-step that starts there, and before it for the one that ends there;
/// elsewhere, as they are (the adaptive stepping's own pieces fall where they fall, and a
/// valve's event on one is chance, its error one stage's).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Within {
    /// The first stage of a sub-step that starts at a cut: the valves just after it.
    Start,
    /// Any other stage: the valves at the instant.
    Middle,
    /// The last stage of a sub-step that ends at a cut: the valves just before it.
    End,
}

/// One cylinder's [`TimeTerms`].
#[derive(Clone, Copy, Default)]
struct CylinderTimeTerms {
    /// Its kinematics (at unit speed for a free crankshaft).
    state: CylinderState,
    /// Its valves just before and just after the time where the terms are sided ([`Within`]),
    /// else both at the instant.
    valves: [ValveTerms; 2],
    /// The burn whose release `burn` holds (NaNs: none yet at this time).
    event: Event,
    /// Its heat release rate (W) and hazard (1/s) ([`Model::burn`]).
    burn: (f64, f64),
}

/// One cylinder's valves at one time.
#[derive(Clone, Copy, Default)]
struct ValveTerms {
    /// Its intake and exhaust valves' flow areas (m²).
    areas: (f64, f64),
    /// Their discharge coefficients.
    discharge: (f64, f64),
}

impl ValveTerms {
    /// Whether a valve (either) is open.
    fn open(&self) -> bool {
        self.areas.0 > 0.0 || self.areas.1 > 0.0
    }
}

/// What one cylinder's rates take from the rest of the engine at one state
/// ([`Model::cylinder_rates`]).
#[derive(Clone, Copy)]
struct Surroundings {
    /// The crank speed (rad/s).
    speed: f64,
    /// Whether the intake is fixed (gas pushed back into its port returns first).
    fixed: bool,
    /// The intake the intake valves open to, and its burned fraction.
    intake: Reservoir,
    intake_burned: f64,
    /// The exhaust the exhaust valves open to, and its burned fraction.
    exhaust: Reservoir,
    exhaust_burned: f64,
    /// The crankcase's settings, temperature (K), burned fraction and pressure (Pa), if the
    /// engine has one.
    crankcase: Option<(Crankcase, f64, f64, f64)>,
    /// The pressure under the pistons (Pa).
    under: f64,
}

/// What one cylinder's rates give the rest of the engine ([`Model::cylinder_rates`]).
struct CylinderExchange {
    /// Its pressure (Pa).
    pressure: f64,
    /// The flows out of it, at its temperature and burned fraction, into the intake, the
    /// exhaust and the crankcase (kg/s, negative: into the cylinder).
    into_intake: ChargeFlow,
    into_exhaust: ChargeFlow,
    into_crankcase: ChargeFlow,
    /// With a free crankshaft, its moving parts' reduced inertia (at unit speed) and its gas
    /// torque (N·m), (p − p_under)·A·dx/dθ.
    crankshaft: Option<(ReducedInertia, f64)>,
    /// Its piston's swept volume's rate, A·dx/dt (m³/s), with a crankcase.
    crankcase_rate: f64,
}

/// The crankshaft's torques and acceleration at one state.
struct CrankshaftRates {
    /// Load torque (N·m, with rotation).
    load: f64,
    /// Friction torque (N·m, against rotation).
    friction: f64,
    /// Whether the dynamometer integrates.
    integrating: bool,
    /// α (rad/s²).
    acceleration: f64,
}

const CYCLE: f64 = 4.0 * PI;

impl Model<'_> {
    fn cylinders(&self) -> usize {
        self.phases.len()
    }

    /// Heat release rate (W) at t of `event`, and the rate (1/s) at which the fresh charge
    /// still unburned turns into burned gas: the Wiebe law's hazard
    /// ẋ_b/(1 − x_b) = ω·a·(m + 1)/Δθ·(φ/Δθ)^m, so that with no gas leaving the unburned mass
    /// follows m_u0·(1 − x_b) exactly (a fraction e^−a of it unburned at Δθ, as of the fuel's
    /// heat), and gas that leaves during the burn takes its share of the fresh with it. The
    /// heat rate is the Wiebe release's, used as it is for a fixed heat ([`Fuel::Heat`]); a
    /// fuel's is the fresh charge's conversion times its energy per kilogram (the rates), which
    /// is this release when no gas leaves. The caller passes an event only where it burns, so
    /// the angle is clamped into the burn (a stage at its very end takes the release's last
    /// value, whatever the rounding).
    fn burn(&self, t: f64, speed: f64, event: Event) -> (f64, f64) {
        let (energy, start, duration, _) = event;
        match &self.s.combustion {
            Some(c) if event != NO_EVENT => {
                // t runs with the engine angle (θ = ω_0·t), the rates are per second at ω
                let since = (self.s.speed * (t - start)).clamp(0.0, duration);
                let (hazard, rate) = wiebe_hazard_and_rate(since, duration, c.wiebe_a, c.wiebe_m);
                (energy * speed * rate, speed * hazard)
            }
            _ => (0.0, 0.0),
        }
    }

    /// Woschni's wall heat (W, into the gas) with the intake-closing reference, at crank
    /// speed ω (rad/s).
    fn wall(
        &self,
        st: &CylinderState,
        speed: f64,
        open: bool,
        temperature: f64,
        p: f64,
        reference: Reference,
    ) -> f64 {
        let Some(w) = &self.s.wall_heat else {
            return 0.0;
        };
        let mean_piston_speed = self.stroke_over_pi * speed;
        let velocity = if open {
            6.18 * mean_piston_speed
        } else {
            let combustion = match reference.woschni {
                Some((p_r, v_r, t_r, gamma)) => {
                    let motored = p_r * (v_r / st.volume).powf(gamma);
                    3.24e-3 * self.swept * t_r / (p_r * v_r) * (p - motored).max(0.0)
                }
                None => 0.0,
            };
            2.28 * mean_piston_speed + combustion
        };
        woschni_with_bore_factor(self.woschni_factor, p, temperature, velocity)
            * st.area
            * (w.wall_temperature - temperature)
    }

    /// Whether, at the time of the last evaluation at a sub-step's end, a valve opens or
    /// closes: the rates there are not the next sub-step's first ([`Within`]). Where none
    /// does they are reused, though the areas either side differ by their rate over 2e-9 of
    /// a step (and an area that jumps while open would be missed: no valvetrain here has
    /// one).
    fn valves_switch(&self) -> bool {
        let terms = self.time_terms.borrow();
        terms.sided
            && terms
                .cylinders
                .iter()
                .any(|c| c.valves[0].open() != c.valves[1].open())
    }

    /// The manifold's pressure, temperature and burned fraction as the cylinders see it.
    fn intake_state(&self, y: &[f64]) -> (Reservoir, f64) {
        match self.s.intake {
            Intake::Fixed(r) => (r, 0.0),
            Intake::Manifold { volume, .. } => {
                let x = (y[2] / y[0]).clamp(0.0, 1.0);
                let state = GasState {
                    mass: y[0],
                    temperature: y[1],
                };
                (
                    Reservoir {
                        pressure: state.pressure(&self.charge.at(x), volume),
                        temperature: y[1],
                    },
                    x,
                )
            }
        }
    }

    /// Every rate at time t: `out` gets dy/dt of the whole state `y`. A volume's burned mass is
    /// taken within [0, m]: a Runge–Kutta stage can overshoot it by rounding-sized amounts
    /// where a volume holds almost none (the manifold, as burned gas it took back returns).
    /// `within`: where in its sub-step the time is, for the valves at a cut ([`Within`]).
    #[allow(clippy::too_many_arguments)]
    fn rates(
        &self,
        t: f64,
        within: Within,
        y: &[f64],
        events: &[Event],
        references: &[Reference],
        out: &mut [f64],
        buffers: &mut FlowBuffers,
    ) -> Result<(), AnalyticError> {
        // t runs with the engine angle, θ = ω_0·t; a free crankshaft's own time and speed are
        // states
        let omega = self.s.speed;
        let dyn_at = MANIFOLD + CYLINDER * self.cylinders() + CRANKCASE + EXHAUST;
        let (speed, time) = match self.dynamics {
            Some(_) => {
                let w = y[dyn_at + 1];
                if !(w.is_finite() && w > 0.0) {
                    return Err(bad(
                        "speed",
                        w,
                        "the crankshaft stopped: the engine stalled under its load",
                    ));
                }
                (w, y[dyn_at])
            }
            None => match self.s.ramp {
                Some(r) => {
                    let (time, speed, _) = r.at(omega * t, omega);
                    (speed, time)
                }
                None => (omega, t),
            },
        };
        let free = self.dynamics.is_some();
        // a free crankshaft's kinematics at unit speed: dx/dθ, dV/dθ and the reduced inertia
        let kinematics_speed = if free { 1.0 } else { speed };
        let mut gas_torque = 0.0;
        let mut inertia = ReducedInertia {
            inertia: 0.0,
            derivative: 0.0,
        };
        let fixed = matches!(self.s.intake, Intake::Fixed(_));
        let (intake, intake_burned) = self.intake_state(y);
        let into_manifold = &mut buffers.manifold;
        into_manifold.clear();
        buffers.crankcase.clear();
        // the crankcase as the cylinders see it, and its volume's rate (summed below)
        let crank_at = MANIFOLD + CYLINDER * self.cylinders();
        let crankcase = self.s.crankcase.map(|cc| {
            let state = GasState {
                mass: y[crank_at],
                temperature: y[crank_at + 1],
            };
            let x = (y[crank_at + 2] / state.mass).clamp(0.0, 1.0);
            let volume = self.crankcase_volume(cc, t);
            // its gas, mixed once for its pressure, its flows and its first law
            let gas = self.charge.at(x);
            (cc, state, x, volume, state.pressure(&gas, volume), gas)
        });
        let mut crankcase_rate = 0.0;
        let under = crankcase.map_or(self.ambient_pressure, |c| c.4);
        // the exhaust volume as the cylinders see it (else the fixed exhaust)
        let exhaust_at = crank_at + CRANKCASE;
        buffers.exhaust.clear();
        let exhaust_volume = self.s.exhaust_volume.map(|ev| {
            let state = GasState {
                mass: y[exhaust_at],
                temperature: y[exhaust_at + 1],
            };
            let x = (y[exhaust_at + 2] / state.mass).clamp(0.0, 1.0);
            let gas = self.charge.at(x);
            (ev, state, x, state.pressure(&gas, ev.volume), gas)
        });
        let (exhaust_side, exhaust_burned) = match exhaust_volume {
            None => (self.s.exhaust, self.exhaust_burned),
            Some((_, state, x, pressure, _)) => (
                Reservoir {
                    pressure,
                    temperature: state.temperature,
                },
                x,
            ),
        };
        // the cylinders' kinematics and valves, unless this time and speed's are kept
        let mut terms = self.time_terms.borrow_mut();
        let key = (t.to_bits(), speed.to_bits());
        let sided = within != Within::Middle;
        if terms.key != Some(key) || terms.sided != sided {
            let crank = self.mechanism.crank_angle(omega * t);
            let (crank_sin, crank_cos) = crank.sin_cos();
            let cd = self.s.discharge_coefficient;
            terms.cylinders.clear();
            for i in 0..self.cylinders() {
                // sin and cos of the cylinder's crank angle ψ_0 − ζ_i, rotated from ψ_0's
                let (sin_phase, cos_phase) = self.phase_sin_cos[i];
                let state = self.mechanism.evaluate_sin_cos(
                    crank - self.phases[i],
                    crank_sin * cos_phase - crank_cos * sin_phase,
                    crank_cos * cos_phase + crank_sin * sin_phase,
                    kinematics_speed,
                    0.0,
                );
                // its valves at time t: the valvetrain's C_D(L/D) where it maps it, else the
                // run's constant
                let valves_at = |t: f64| {
                    let cycle_angle = cycle_angle(omega * t - self.phases[i], Strokes::Four);
                    ValveTerms {
                        areas: self.valves.areas(cycle_angle, speed),
                        discharge: match self.valves.discharge(cycle_angle, speed) {
                            (None, None) => (cd, cd),
                            (i, e) => (i.unwrap_or(cd), e.unwrap_or(cd)),
                        },
                    }
                };
                let valves = if sided {
                    [
                        valves_at(t - self.time_tolerance),
                        valves_at(t + self.time_tolerance),
                    ]
                } else {
                    [valves_at(t); 2]
                };
                terms.cylinders.push(CylinderTimeTerms {
                    state,
                    valves,
                    event: (f64::NAN, f64::NAN, f64::NAN, f64::NAN),
                    burn: (0.0, 0.0),
                });
            }
            terms.key = Some(key);
            terms.sided = sided;
        }
        let around = Surroundings {
            speed,
            fixed,
            intake,
            intake_burned,
            exhaust: exhaust_side,
            exhaust_burned,
            crankcase: crankcase.map(|(cc, state, x, _, p, _)| (cc, state.temperature, x, p)),
            under,
        };
        for i in 0..self.cylinders() {
            let at = MANIFOLD + CYLINDER * i;
            let exchange = self.cylinder_rates(
                t,
                within,
                &y[at..at + CYLINDER],
                events[i],
                references[i],
                &mut terms.cylinders[i],
                &around,
                &mut out[at..at + CYLINDER],
            )?;
            buffers.pressures[i] = exchange.pressure;
            if let Some((j, torque)) = exchange.crankshaft {
                inertia.inertia += j.inertia;
                inertia.derivative += j.derivative;
                gas_torque += torque;
            }
            if crankcase.is_some() {
                crankcase_rate -= exchange.crankcase_rate;
                buffers.crankcase.push(exchange.into_crankcase);
            }
            if exhaust_volume.is_some() {
                buffers.exhaust.push(exchange.into_exhaust);
            }
            if !fixed {
                into_manifold.push(exchange.into_intake);
            }
        }
        match self.s.intake {
            Intake::Fixed(r) => out[..MANIFOLD].copy_from_slice(&[0.0, 0.0, 0.0, 0.0, r.pressure]),
            Intake::Manifold {
                volume,
                ambient,
                temperature,
                ..
            } => {
                let area = (self.throttle)(time);
                if !(area.is_finite() && area >= 0.0) {
                    return Err(bad(
                        "throttle_area",
                        area,
                        "must be finite and not negative",
                    ));
                }
                let manifold_gas = self.charge.at(intake_burned);
                let throttle = charge_port_flow(
                    &self.charge,
                    &manifold_gas,
                    intake.temperature,
                    intake.pressure,
                    &Port {
                        effective_area: area,
                        reservoir: ambient,
                    },
                    0.0,
                )?;
                into_manifold.push(ChargeFlow {
                    mass_flow: throttle,
                    temperature: ambient.temperature,
                    burned_fraction: 0.0,
                });
                let state = GasState {
                    mass: y[0],
                    temperature: y[1],
                };
                let r = charge_rates_in(
                    &self.charge,
                    &manifold_gas,
                    &state,
                    burned_within(y[2], y[0]),
                    volume,
                    0.0,
                    into_manifold,
                    0.0,
                    0.0,
                    &mut [],
                )?;
                // an isothermal manifold's walls take what the first law would change
                let warming = if temperature.is_some() {
                    0.0
                } else {
                    r.temperature
                };
                out[..MANIFOLD].copy_from_slice(&[
                    r.mass,
                    warming,
                    r.burned_mass,
                    throttle,
                    intake.pressure,
                ]);
            }
        }
        if let Some((cc, state, _, volume, pressure, gas)) = crankcase {
            let (r, breather) = self.vented_rates(
                (&state, &gas, y[crank_at + 2], pressure),
                (volume, crankcase_rate),
                (cc.breather_area, cc.ambient, 0.0),
                cc.temperature.is_some(),
                &mut buffers.crankcase,
            )?;
            out[crank_at..crank_at + CRANKCASE].copy_from_slice(&[
                r.mass,
                r.temperature,
                r.burned_mass,
                -breather,
            ]);
        }
        match exhaust_volume {
            None => out[exhaust_at..exhaust_at + EXHAUST].fill(0.0),
            Some((ev, state, _, pressure, gas)) => {
                // out through the tailpipe, or back in at the back pressure's state
                let (r, tailpipe) = self.vented_rates(
                    (&state, &gas, y[exhaust_at + 2], pressure),
                    (ev.volume, 0.0),
                    (ev.tailpipe_area, self.s.exhaust, self.exhaust_burned),
                    ev.temperature.is_some(),
                    &mut buffers.exhaust,
                )?;
                out[exhaust_at..exhaust_at + EXHAUST].copy_from_slice(&[
                    r.mass,
                    r.temperature,
                    r.burned_mass,
                    -tailpipe,
                    pressure,
                ]);
            }
        }
        match &self.dynamics {
            None => {
                if self.s.ramp.is_some() {
                    // d/dt to d/dt_θ, the speed prescribed
                    let scale = omega / speed;
                    for rate in &mut out[..dyn_at] {
                        *rate *= scale;
                    }
                }
                out[dyn_at..dyn_at + DYNAMICS].fill(0.0)
            }
            Some((_, d)) => {
                let c = self.crankshaft_rates(d, y, speed, gas_torque, inertia);
                // d/dt to d/dt_θ (the angle's clock): dt/dt_θ = ω_0/ω
                let scale = omega / speed;
                for rate in &mut out[..dyn_at] {
                    *rate *= scale;
                }
                let integrator = d.load.integrator_rate(speed, c.integrating) * scale;
                out[dyn_at..dyn_at + DYNAMICS].copy_from_slice(&[
                    scale,
                    c.acceleration * scale,
                    integrator,
                    c.load * omega,
                    c.friction * omega,
                ]);
            }
        }
        self.evaluations.set(self.evaluations.get() + 1);
        Ok(())
    }

    /// One cylinder's rates at time t: `out` gets dy/dt of its state `c` (its
    /// [`CYLINDER`] entries) with the burn `event` and the intake-closing `reference`, its
    /// kinematics, valves and burn from `kept` (the burn's release taken again if kept for
    /// another event), the rest of the engine as `around` sees it, its valves at a cut on the
    /// side `within` says ([`Within`]). Returns what it gives the rest of the engine back.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn cylinder_rates(
        &self,
        t: f64,
        within: Within,
        c: &[f64],
        event: Event,
        reference: Reference,
        kept: &mut CylinderTimeTerms,
        around: &Surroundings,
        out: &mut [f64],
    ) -> Result<CylinderExchange, AnalyticError> {
        let Surroundings {
            speed,
            fixed,
            intake,
            intake_burned,
            exhaust: exhaust_side,
            exhaust_burned,
            crankcase,
            under,
        } = *around;
        let state = GasState {
            mass: c[0],
            temperature: c[1],
        };
        let x = (c[8] / c[0]).clamp(0.0, 1.0);
        // the cylinder's gas, mixed once for its pressure, its outflows and its first law
        let gas = self.charge.at(x);
        // the burn's release, unless this time's is kept for the same event
        if kept.event != event {
            kept.burn = self.burn(t, speed, event);
            kept.event = event;
        }
        let CylinderTimeTerms {
            state: st,
            valves: [before, after],
            burn: (heat, hazard),
            ..
        } = *kept;
        // its valves; at a cut, on the sub-step's side of it ([`Within`])
        let valves = if within == Within::Start {
            after
        } else {
            before
        };
        let ValveTerms {
            areas: (a_in, a_ex),
            discharge: (cd_in, cd_ex),
        } = valves;
        // whether a valve is open, for Woschni's velocity and the knock integral
        let open = valves.open();
        let p = state.pressure(&gas, st.volume);
        let (volume_rate, piston_velocity, crankshaft) = match &self.dynamics {
            None => (st.volume_rate, st.piston_velocity, None),
            Some((parts, _)) => (
                st.volume_rate * speed,
                st.piston_velocity * speed,
                Some((
                    parts.reduced_inertia_of(&st),
                    (p - under) * self.mechanism.piston_area() * st.piston_velocity,
                )),
            ),
        };
        let burning = hazard * (c[0] - c[8]).max(0.0);
        // a fuel's heat is what the fresh charge burning releases, so that gas leaving
        // during the burn (an open valve, blow-by) takes its fuel's heat with it; with
        // none leaving it is the Wiebe release (the fresh follows m_u0·(1 − x_b)), to the
        // integration's error
        let per_fresh_kg = event.3;
        let heat = if per_fresh_kg > 0.0 {
            per_fresh_kg * burning
        } else {
            heat
        };
        let wall = self.wall(&st, speed, open, state.temperature, p, reference);
        // gas pushed back into a fixed intake's port returns first (plug flow), with the
        // burned fraction it left with; a manifold volume mixes it in instead
        let returning = if !fixed {
            intake_burned
        } else if c[9] > 0.0 {
            (c[10] / c[9]).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let flow = |area: f64, reservoir: Reservoir, source: f64| {
            let port = Port {
                effective_area: area,
                reservoir,
            };
            charge_port_flow(&self.charge, &gas, state.temperature, p, &port, source)
        };
        let inflow = flow(cd_in * a_in, intake, returning)?;
        let exhaust = flow(cd_ex * a_ex, exhaust_side, exhaust_burned)?;
        // blow-by past the rings, either way, and the crankcase's volume change
        let (blow_by, crankcase_gas, crankcase_rate) = match crankcase {
            None => (0.0, (0.0, 0.0), 0.0),
            Some((cc, t_cc, x_cc, p_cc)) => {
                let port = Port {
                    effective_area: cc.blow_by_area,
                    reservoir: Reservoir {
                        pressure: p_cc,
                        temperature: t_cc,
                    },
                };
                let f = charge_port_flow(&self.charge, &gas, state.temperature, p, &port, x_cc)?;
                (
                    f,
                    (t_cc, x_cc),
                    self.mechanism.piston_area() * piston_velocity,
                )
            }
        };
        let (port, port_burned) = if !fixed {
            (0.0, 0.0)
        } else if inflow < 0.0 {
            (-inflow, -inflow * x)
        } else if c[9] > 0.0 {
            (-inflow, -inflow * returning)
        } else {
            (0.0, 0.0)
        };
        // what the intake and exhaust valves carry in (ṁ·h, ṁ·x; negative out), as the
        // first law takes them: the exhaust's for the exhausted gas's temperature
        let mut carried = [(0.0, 0.0); 2];
        let r = charge_rates_in(
            &self.charge,
            &gas,
            &state,
            burned_within(c[8], c[0]),
            st.volume,
            volume_rate,
            &[
                ChargeFlow {
                    mass_flow: inflow,
                    temperature: intake.temperature,
                    burned_fraction: returning,
                },
                ChargeFlow {
                    mass_flow: exhaust,
                    temperature: exhaust_side.temperature,
                    burned_fraction: exhaust_burned,
                },
                ChargeFlow {
                    mass_flow: blow_by,
                    temperature: crankcase_gas.0,
                    burned_fraction: crankcase_gas.1,
                },
            ],
            heat + wall,
            burning,
            &mut carried,
        )?;
        let (exhaust_enthalpy, exhaust_burned_flow) = carried[1];
        // the end gas's autoignition, while the valves are shut: the charge until the burn
        // starts, then the gas ahead of the flame until it ends
        let knock_rate = match (&self.knock, &reference.end_gas) {
            (Some((k, factor)), end_gas) if !open => match end_gas {
                EndGas::Charge if event == NO_EVENT => {
                    1.0 / k.delay_with_factor(*factor, p, state.temperature)
                }
                EndGas::Unburned {
                    gas,
                    entropy,
                    temperature,
                    exponent,
                    pressure,
                } if event != NO_EVENT => {
                    // s°(T_u) = s°(T₀) + R·ln(p/p₀)
                    let unburned = gas.temperature_at_entropy(
                        entropy + gas.gas_constant() * p.ln(),
                        temperature * (p / pressure).powf(*exponent),
                    );
                    1.0 / k.delay_with_factor(*factor, p, unburned)
                }
                _ => 0.0,
            },
            _ => 0.0,
        };
        out.copy_from_slice(&[
            r.mass,
            r.temperature,
            inflow,
            exhaust,
            r.enthalpy_flow,
            r.work,
            heat,
            wall,
            r.burned_mass,
            port,
            port_burned,
            -blow_by,
            exhaust_enthalpy,
            exhaust_burned_flow,
            knock_rate,
        ]);
        let out_of = |mass_flow: f64| ChargeFlow {
            mass_flow,
            temperature: state.temperature,
            burned_fraction: x,
        };
        Ok(CylinderExchange {
            pressure: p,
            into_intake: out_of(-inflow),
            into_exhaust: out_of(-exhaust),
            into_crankcase: out_of(-blow_by),
            crankshaft,
            crankcase_rate,
        })
    }

    /// The rates of a volume of the charge vented through one port — the crankcase through
    /// its breather, the exhaust volume through its tailpipe: the gas `(state, the charge at
    /// its burned fraction, burned mass, pressure)`, `(volume, its rate)`, the vent `(effective area, the
    /// reservoir beyond, the burned fraction of what flows back from it)`, whether the
    /// temperature is held (its rate then 0: the walls take the heat), and `flows`, the other
    /// flows in, to which the vent's is added. Returns the rates and the vent's flow in (kg/s,
    /// negative out).
    fn vented_rates(
        &self,
        (state, gas, burned_mass, pressure): (&GasState, &GasModel, f64, f64),
        (volume, volume_rate): (f64, f64),
        (vent_area, beyond, beyond_burned): (f64, Reservoir, f64),
        held: bool,
        flows: &mut Vec<ChargeFlow>,
    ) -> Result<(crate::gas_exchange::Rates, f64), AnalyticError> {
        let vent = charge_port_flow(
            &self.charge,
            gas,
            state.temperature,
            pressure,
            &Port {
                effective_area: vent_area,
                reservoir: beyond,
            },
            beyond_burned,
        )?;
        flows.push(ChargeFlow {
            mass_flow: vent,
            temperature: beyond.temperature,
            burned_fraction: beyond_burned,
        });
        let mut r = charge_rates_in(
            &self.charge,
            gas,
            state,
            burned_within(burned_mass, state.mass),
            volume,
            volume_rate,
            flows,
            0.0,
            0.0,
            &mut [],
        )?;
        if held {
            r.temperature = 0.0;
        }
        Ok((r, vent))
    }

    /// A free crankshaft's load: its torque (N·m, with rotation) at speed ω (rad/s) in state
    /// y, whether a dynamometer integrates, and the inertia it adds (kg·m²).
    fn load(&self, d: &CrankshaftDynamics, y: &[f64], speed: f64) -> (f64, bool, f64) {
        let dyn_at = MANIFOLD + CYLINDER * self.cylinders() + CRANKCASE + EXHAUST;
        let (torque, integrating) = d.load.torque(speed, y[dyn_at + 2]);
        (torque, integrating, d.load.inertia())
    }

    /// A free crankshaft's load and friction torques and its acceleration
    /// α = (T_gas + T_load − T_friction − ½·J′·ω²)/J at speed ω (rad/s) under the gas torque
    /// (N·m), with the cylinders' summed reduced inertia.
    fn crankshaft_rates(
        &self,
        d: &CrankshaftDynamics,
        y: &[f64],
        speed: f64,
        gas_torque: f64,
        cylinders: ReducedInertia,
    ) -> CrankshaftRates {
        let (load, integrating, load_inertia) = self.load(d, y, speed);
        let friction = d.friction.map_or(0.0, |k| {
            chen_flynn_fmep(k, self.friction_peak.get(), self.stroke_over_pi * speed)
                * self.swept
                * self.cylinders() as f64
                / CYCLE
        });
        let inertia = d.masses.crankshaft_inertia + load_inertia + cylinders.inertia;
        CrankshaftRates {
            load,
            friction,
            integrating,
            acceleration: (gas_torque + load
                - friction
                - 0.5 * cylinders.derivative * speed * speed)
                / inertia,
        }
    }

    /// The crankcase's volume at time t: V_cTDC − A_p·Σ (x_i − x_i(θ = 0)) (Eq. 4.36).
    fn crankcase_volume(&self, crankcase: Crankcase, t: f64) -> f64 {
        let omega = self.s.speed;
        let pistons: f64 = self
            .phases
            .iter()
            .map(|z| {
                self.mechanism
                    .piston_position(self.mechanism.crank_angle(omega * t - z))
            })
            .sum();
        crankcase.volume_at_tdc - self.mechanism.piston_area() * (pistons - self.pistons_at_zero)
    }
}

/// The flows into the manifold and the crankcase of one stage (reused buffers).
struct FlowBuffers {
    manifold: Vec<ChargeFlow>,
    crankcase: Vec<ChargeFlow>,
    exhaust: Vec<ChargeFlow>,
    /// Each cylinder's pressure (Pa) in the state last evaluated.
    pressures: Vec<f64>,
}

/// The shortest sub-step, as a fraction of a step: 1/1024.
const SHORTEST: usize = 1024;

/// The largest local error a sub-step of the shortest length may carry, as a fraction of a
/// volume's scales, whatever the tolerance: beyond it the run is refused.
const FLOOR_ERROR: f64 = 1e-3;

impl Model<'_> {
    /// The local error of a Runge–Kutta step of length h (s) from `y`, over the tolerance: the
    /// classical fourth-order step against the third-order one that replaces its last stage k4
    /// by the rates at its end k5 (y + h/6·(k1 + 2k2 + 2k3 + k5) meets the order conditions to
    /// third order, and k5 is the next step's k1), so the estimate h/6·|k4 − k5| costs no
    /// extra evaluation. Each volume's components are measured against its own scales: its
    /// mass for masses and flows (a cylinder's at least its charge scale: an error matters
    /// against the charge, not against the residual a cylinder holds at TDC), its
    /// temperature, and m·T·1 kJ/(kg·K) for energies. The manifold pressure's time integral
    /// is a quadrature of the state and is not controlled, nor are a cylinder's exhaust
    /// enthalpy and burned mass (bookkeeping for its exhaust temperature).
    fn error(&self, y: &[f64], h: f64, k4: &[f64], k5: &[f64]) -> f64 {
        let mut worst = 0.0f64;
        let mut volume = |offset: usize, scales: &[u8], floor: f64| {
            let (m, temperature) = (y[offset].max(floor), y[offset + 1]);
            for (j, kind) in scales.iter().enumerate() {
                let scale = match kind {
                    b'm' => m,
                    b't' => temperature,
                    b'e' => m * temperature * 1e3,
                    // bookkeeping outside the error control
                    _ => continue,
                };
                let e = (h / 6.0 * (k4[offset + j] - k5[offset + j])).abs() / scale;
                worst = worst.max(e);
            }
        };
        if matches!(self.s.intake, Intake::Manifold { .. }) {
            volume(0, b"mtmm", 0.0);
        }
        for i in 0..self.cylinders() {
            volume(
                MANIFOLD + CYLINDER * i,
                b"mtmmeeeemmmm___",
                self.charge_scale,
            );
        }
        if self.s.crankcase.is_some() {
            volume(MANIFOLD + CYLINDER * self.cylinders(), b"mtmm", 0.0);
        }
        if self.s.exhaust_volume.is_some() {
            volume(
                MANIFOLD + CYLINDER * self.cylinders() + CRANKCASE,
                b"mtmm",
                0.0,
            );
        }
        if self.dynamics.is_some() {
            // the speed against the starting speed
            let at = MANIFOLD + CYLINDER * self.cylinders() + CRANKCASE + EXHAUST + 1;
            worst = worst.max((h / 6.0 * (k4[at] - k5[at])).abs() / self.s.speed);
        }
        worst / self.s.tolerance
    }
}

/// A volume's burned mass (kg) held within [0, its mass]: 0 for a stage whose mass has gone
/// through zero (`clamp` would panic there), which the first law then refuses as past what
/// the gas can do, and the step is cut.
fn burned_within(burned: f64, mass: f64) -> f64 {
    burned.min(mass).max(0.0)
}

/// The temperature (K) that gas of `mass` (kg) holding `burned` (kg) of burned gas and
/// `enthalpy` (J) mixes to: its mean specific enthalpy at its mean burned fraction, by Newton's
/// method from `guess` (K); NaN for no mass.
fn mixed_temperature(charge: &Charge, mass: f64, burned: f64, enthalpy: f64, guess: f64) -> f64 {
    if mass > 0.0 {
        charge
            .at((burned / mass).clamp(0.0, 1.0))
            .temperature_from_enthalpy(enthalpy / mass, guess)
    } else {
        f64::NAN
    }
}

/// out = y + h·k, element by element.
fn along(out: &mut [f64], y: &[f64], h: f64, k: &[f64]) {
    for ((o, y), k) in out.iter_mut().zip(y).zip(k) {
        *o = y + h * k;
    }
}

/// The buffers of one Runge–Kutta step.
struct Stepper {
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    stage: Vec<f64>,
    into_manifold: FlowBuffers,
}

impl Stepper {
    /// One classical Runge–Kutta step of length h from (t, y) with first stage k1, into `out`;
    /// its last stage `end` ([`Within::End`] where it ends at a cut or a step's end, else
    /// [`Within::Middle`]).
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        model: &Model,
        t: f64,
        y: &[f64],
        h: f64,
        end: Within,
        k1: &[f64],
        events: &[Event],
        references: &[Reference],
        out: &mut [f64],
    ) -> Result<(), AnalyticError> {
        let m = &mut self.into_manifold;
        along(&mut self.stage, y, 0.5 * h, k1);
        model.rates(
            t + 0.5 * h,
            Within::Middle,
            &self.stage,
            events,
            references,
            &mut self.k2,
            m,
        )?;
        along(&mut self.stage, y, 0.5 * h, &self.k2);
        model.rates(
            t + 0.5 * h,
            Within::Middle,
            &self.stage,
            events,
            references,
            &mut self.k3,
            m,
        )?;
        along(&mut self.stage, y, h, &self.k3);
        model.rates(t + h, end, &self.stage, events, references, &mut self.k4, m)?;
        for (j, o) in out.iter_mut().enumerate() {
            *o = y[j] + h / 6.0 * (k1[j] + 2.0 * self.k2[j] + 2.0 * self.k3[j] + self.k4[j]);
        }
        Ok(())
    }
}

/// What a cylinder keeps over a cycle besides its state.
#[derive(Clone)]
struct Track {
    start: [f64; CYLINDER],
    u_start: f64,
    gross_work: f64,
    peak: (f64, f64),
    trapped: f64,
    residual: f64,
    largest_mass: f64,
    largest_energy: f64,
    fuel_mass: f64,
    /// The ignition delay and duration (rad) of the event sparked this cycle (NaN: none).
    burn: (f64, f64),
    /// Whether the intake is open: set at the start of the step by whose end it opens, cleared
    /// at its closing (the closing search of a step looks only where this is set).
    intake_was_open: bool,
    inducted_at_event: f64,
    /// The last two pressure samples (time (s), pressure (Pa)), older first.
    samples: [(f64, f64); 2],
    /// The knock integral's window, open from an intake closing to the burn's end (or the
    /// next closing): the integral at its start, the cycle angle at which it reached 1 (rad;
    /// NaN: not yet), and the last sub-step's end (time (s), integral).
    knock_window: Option<(f64, f64, (f64, f64))>,
    /// Whether the open window's onset came while its end gas was the whole charge, before
    /// the burn started.
    onset_before_burn: bool,
    /// The knock integral and onset angle of the window that ended this cycle (NaN: none),
    /// and whether that onset came before the burn started.
    knock: (f64, f64, bool),
}

impl Track {
    /// A cylinder's track before its first cycle, its intake open or not.
    fn new(intake_was_open: bool) -> Self {
        Self {
            start: [0.0; CYLINDER],
            u_start: 0.0,
            gross_work: 0.0,
            peak: (0.0, 0.0),
            trapped: f64::NAN,
            residual: f64::NAN,
            largest_mass: 0.0,
            largest_energy: 0.0,
            fuel_mass: 0.0,
            burn: (f64::NAN, f64::NAN),
            intake_was_open,
            inducted_at_event: 0.0,
            samples: [(f64::NEG_INFINITY, 0.0); 2],
            knock_window: None,
            onset_before_burn: false,
            knock: (f64::NAN, f64::NAN, false),
        }
    }

    /// Takes the pressure p (Pa) at time t (s) of a cylinder at phase ζ (rad) at speed ω
    /// (rad/s) into the cycle's peak: the highest sample, and where the sample before is the
    /// highest of three in a row and as high as the peak so far, the vertex of the parabola
    /// through the three (the samples are every sub-step's end, so the peak is not held to
    /// the step grid).
    fn sample(&mut self, t: f64, p: f64, omega: f64, phase: f64) {
        let angle = |at: f64| cycle_angle(omega * at - phase, Strokes::Four);
        let [(t0, p0), (t1, p1)] = self.samples;
        self.samples = [(t1, p1), (t, p)];
        if p > self.peak.0 {
            self.peak = (p, angle(t));
        }
        if p1 >= p0 && p1 >= p && p1 >= self.peak.0 && t0 < t1 && t1 < t {
            let (at, peak) = parabola_vertex((t0, p0), (t1, p1), (t, p));
            if peak >= self.peak.0 {
                self.peak = (peak, angle(at));
            }
        }
    }
}

/// The first instant in (lo, hi] (s) at which `open` is false, given it is at `hi`:
/// bisection to the last bit, so that the instant is where the closing is, not a step of a
/// grid (lo itself, to the last bit, where `open(lo)` is false already).
fn first_closed(open: &dyn Fn(f64) -> bool, mut lo: f64, mut hi: f64) -> f64 {
    loop {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            return hi;
        }
        if open(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
}

/// A port's fuel under the x–τ wall film: its film and vapour (kg), the clock time (s) up to
/// which the film's evaporation is counted, and the step's injection (its clock time (s) and
/// mass (kg)) while the port has not reached it.
#[derive(Clone, Copy, Default)]
struct PortFuel {
    film: f64,
    vapour: f64,
    since: f64,
    pending: Option<(f64, f64)>,
}

impl PortFuel {
    /// The port at clock time `until` (s): the film evaporated to it exactly,
    /// m_ff·(1 − e^(−Δt/τ)) into the vapour, the injection taken in at its time where that
    /// comes first (or `all`: the step's end, where a free crankshaft's injection time, taken
    /// at the step's starting speed, may fall a little past it), X of it onto the wall and the
    /// rest vapour.
    fn advance(&mut self, until: f64, wetting: &WallWetting, all: bool) {
        if let Some((at, mass)) = self.pending {
            if all || at <= until {
                self.evaporate(at.min(until), wetting.time_constant);
                self.film += wetting.fraction * mass;
                self.vapour += (1.0 - wetting.fraction) * mass;
                self.pending = None;
            }
        }
        self.evaporate(until, wetting.time_constant);
    }

    /// The film evaporated from `since` to clock time `until` (s), with time constant τ (s).
    fn evaporate(&mut self, until: f64, time_constant: f64) {
        if until > self.since {
            let left = self.film * (-(until - self.since) / time_constant).exp();
            self.vapour += self.film - left;
            self.film = left;
            self.since = until;
        }
    }
}

/// The vertex (x, y) of the parabola through three points with x0 < x1 < x2 and y1 the
/// highest; the middle point itself where the three lie on a line.
fn parabola_vertex((x0, y0): (f64, f64), (x1, y1): (f64, f64), (x2, y2): (f64, f64)) -> (f64, f64) {
    // about x1: y = y1 + slope·(x − x1) + curvature·(x − x1)², curvature the second divided
    // difference
    let s0 = (y1 - y0) / (x1 - x0);
    let s1 = (y2 - y1) / (x2 - x1);
    let curvature = (s1 - s0) / (x2 - x0);
    if curvature.is_nan() || curvature >= 0.0 {
        return (x1, y1);
    }
    // slope at x1 of the parabola: the weighted mean of the chords' slopes
    let slope = (s0 * (x2 - x1) + s1 * (x1 - x0)) / (x2 - x0);
    let dx = (-slope / (2.0 * curvature)).clamp(x0 - x1, x2 - x1);
    (x1 + dx, y1 + slope * dx + curvature * dx * dx)
}

/// The engine's fuelling (its ECU) for port injection ([`Fuel::PortInjection`]).
pub trait Fueling {
    /// The fuel (kg, ≥ 0) injected into the port of cylinder `cylinder` (0-based) at time
    /// `time` (s), the manifold then at `manifold_pressure` (Pa) and the crankshaft at
    /// `speed` (rad/s; a free crankshaft's at the start of the injection's step).
    fn injected(&self, cylinder: usize, time: f64, manifold_pressure: f64, speed: f64) -> f64;

    /// The burn of cylinder `cylinder`'s (0-based) next event at crank speed `speed` (rad/s),
    /// the manifold then at `manifold_pressure` (Pa; a fixed intake's pressure): its start
    /// (the cylinder's cycle angle, rad, in [0, 4π)) and duration (rad, in (0, 2π]) — an
    /// ECU's spark map with the combustion's delay and duration maps; `None` (the default)
    /// keeps the settings' [`Combustion`]. Asked for every cylinder at the run's start, as
    /// each of its burns starts (for the one after, placed 720° of the cylinder's own later,
    /// moved by the change in its start), and again at each of its intakes' closing for the
    /// coming burn, at the manifold pressure of the charge just trapped (moved likewise, where
    /// it still falls after that step): the spark is taken within the cycle it fires in. With
    /// [`Combustion::flame_speed`] these are the reference mixture's: the spark is its
    /// `ignition_delay` before the start.
    fn burn(&self, _cylinder: usize, _speed: f64, _manifold_pressure: f64) -> Option<(f64, f64)> {
        None
    }
}

/// [`run_engine_fueled`] without an ECU: for every fuel but port injection.
#[allow(clippy::too_many_arguments)]
pub fn run_engine(
    gas: &GasModel,
    mechanism: &Mechanism,
    phases: &[f64],
    valves: &dyn Valvetrain,
    settings: &EngineSettings,
    throttle: &dyn Fn(f64) -> f64,
    cycles: usize,
    record: impl FnMut(&EngineStep),
) -> Result<Vec<EngineCycle>, AnalyticError> {
    run_engine_fueled(
        gas, mechanism, phases, valves, settings, throttle, None, cycles, record,
    )
}

/// Runs `cycles` cycles of an engine of cylinders alike, each of `mechanism` at its phase ζ_i
/// (`phases`, rad: cylinder i's angle is θ − ζ_i), breathing through `valves` under
/// `settings`, with `gas` the fresh charge (and the burned gas the combustion's products);
/// `throttle(t)` is the throttle's effective area C_D·A_th (m²) at time t (s) for a manifold
/// volume. `record` is called after every step.
///
/// Every cylinder starts at its θ = 0 full of exhaust-state gas (burned when fired), the
/// manifold at the ambient state. For the whole engine at once, classical Runge–Kutta in
/// time: each cylinder's first law of a two-component charge ([`charge_rates`](crate::charge_rates):
/// dm/dt = ṁ_in + ṁ_ex, dm_b/dt from the flows and the burn,
/// m·c_v·dT/dt = Σ ṁ·(h − u) − p·V̇ + Q̇ − m·(u_b − u_f)·dx_b/dt) and the manifold's, with the
/// cumulative flows, enthalpy and work. A step is split where a burn starts or ends and where
/// a port's pushed-back gas runs out (the jumps in what the equations are fed), where a
/// cylinder's intake closes (found to the last bit by bisection on the angle) and at its BDCs,
/// and into sub-steps under the error control ([`EngineSettings::tolerance`]; the local error
/// of each is estimated from the rates at its end, which start the next). Each cylinder's peak
/// pressure is the vertex of the parabola through the sub-steps' ends around it.
///
/// A cylinder's gross work is its work over its compression and expansion (cycle angles
/// 540°–180°; a step is cut at a BDC within it). A cylinder's trapped mass, residual, Woschni
/// reference and knock window's start are its state at its intake's closing, the first
/// instant its intake area is zero (a closing within 1e-9 of a step of the step's end is taken
/// at the step's end).
///
/// With [`EngineSettings::crankshaft`] (or a [`SpeedRamp`], whose ω and t are known in closed
/// form instead of integrated) the independent variable is the engine angle's time
/// t_θ = θ/ω_0 (ω_0 the starting speed): every rate above is taken per second at the state's
/// speed ω and scaled by dt/dt_θ = ω_0/ω, and the real time and ω are states beside the gas's
/// (dω/dt_θ = α·ω_0/ω), so the steps, burns and injections keep their angles while the flows,
/// the valvetrain's speed maps, Woschni's piston speed and the throttle's time follow the
/// varying speed; at a held speed t_θ is the time.
///
/// With port injection, `fueling` (required then) gives each injection at the time the
/// cylinder's cycle angle reaches the injection angle (a free crankshaft's taken at its step's
/// starting speed); the wall film decays exactly,
/// m_ff·e^(−Δt/τ), into the port's vapour, which the cylinder takes in whole at its intake's
/// closing.
#[allow(clippy::too_many_arguments)]
pub fn run_engine_fueled(
    gas: &GasModel,
    mechanism: &Mechanism,
    phases: &[f64],
    valves: &dyn Valvetrain,
    settings: &EngineSettings,
    throttle: &dyn Fn(f64) -> f64,
    fueling: Option<&dyn Fueling>,
    cycles: usize,
    record: impl FnMut(&EngineStep),
) -> Result<Vec<EngineCycle>, AnalyticError> {
    run_engine_until(
        gas,
        mechanism,
        phases,
        valves,
        settings,
        throttle,
        fueling,
        cycles,
        record,
        |_| false,
    )
}

/// [`run_engine_fueled`] that stops after the first cycle at whose end `done` (given the
/// cycles so far) says so, or after `cycles`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_engine_until(
    gas: &GasModel,
    mechanism: &Mechanism,
    phases: &[f64],
    valves: &dyn Valvetrain,
    settings: &EngineSettings,
    throttle: &dyn Fn(f64) -> f64,
    fueling: Option<&dyn Fueling>,
    cycles: usize,
    mut record: impl FnMut(&EngineStep),
    mut done: impl FnMut(&[EngineCycle]) -> bool,
) -> Result<Vec<EngineCycle>, AnalyticError> {
    let s = settings;
    if !(s.speed.is_finite() && s.speed > 0.0) {
        return Err(bad("speed", s.speed, "must be a positive speed"));
    }
    if !(s.discharge_coefficient > 0.0 && s.discharge_coefficient <= 1.0) {
        return Err(bad(
            "discharge_coefficient",
            s.discharge_coefficient,
            "must be in (0, 1]",
        ));
    }
    if phases.is_empty() || phases.iter().any(|z| !z.is_finite()) {
        return Err(bad(
            "phases",
            phases.len() as f64,
            "needs one finite phase per cylinder",
        ));
    }
    check_steps_per_cycle(s.steps_per_cycle)?;
    if s.tolerance.is_nan() || s.tolerance <= 0.0 {
        return Err(bad(
            "tolerance",
            s.tolerance,
            "must be positive (infinite: no error control)",
        ));
    }
    check_combustion(&s.combustion, &s.wall_heat)?;
    if let Some(cc) = &s.crankcase {
        check_reservoirs(&[("crankcase_ambient", cc.ambient)])?;
        for (parameter, value) in [
            ("blow_by_area", cc.blow_by_area),
            ("breather_area", cc.breather_area),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(bad(parameter, value, "must be finite and not negative"));
            }
        }
        if let Some(t) = cc.temperature {
            if !(t.is_finite() && t > 0.0) {
                return Err(bad(
                    "crankcase_temperature",
                    t,
                    "must be positive and finite",
                ));
            }
        }
        let swing = mechanism.piston_area() * mechanism.stroke() * phases.len() as f64;
        if !(cc.volume_at_tdc.is_finite() && cc.volume_at_tdc > swing) {
            return Err(bad(
                "crankcase_volume",
                cc.volume_at_tdc,
                "must exceed the pistons' whole swept volume",
            ));
        }
    }
    if let Some(ev) = &s.exhaust_volume {
        for (parameter, value) in [
            ("exhaust_volume", ev.volume),
            ("tailpipe_area", ev.tailpipe_area),
            ("exhaust_volume_temperature", ev.temperature.unwrap_or(1.0)),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(bad(parameter, value, "must be positive and finite"));
            }
        }
    }
    match s.intake {
        Intake::Fixed(r) => check_reservoirs(&[("manifold", r), ("exhaust", s.exhaust)])?,
        Intake::Manifold {
            volume,
            ambient,
            temperature,
            start_pressure,
        } => {
            for (parameter, value) in [
                ("manifold_temperature", temperature),
                ("manifold_start_pressure", start_pressure),
            ] {
                if let Some(v) = value {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(bad(parameter, v, "must be positive and finite"));
                    }
                }
            }
            if !(volume.is_finite() && volume > 0.0) {
                return Err(bad(
                    "manifold_volume",
                    volume,
                    "must be positive and finite",
                ));
            }
            check_reservoirs(&[("ambient", ambient), ("exhaust", s.exhaust)])?
        }
    }
    let charge = match &s.combustion {
        Some(c) => Charge::new(gas, &c.products)?,
        None => Charge::single(gas),
    };
    // port injection: its wall film and stoichiometric ratio, and the ECU that fuels it
    type Injection<'f> = Option<(WallWetting, f64, &'f dyn Fueling)>;
    let injection: Injection = match s.combustion.map(|c| c.fuel) {
        Some(Fuel::PortInjection {
            wall_wetting,
            stoichiometric_ratio,
            ..
        }) => match fueling {
            Some(f) => Some((wall_wetting, stoichiometric_ratio, f)),
            None => {
                return Err(bad(
                    "fueling",
                    f64::NAN,
                    "port injection needs the engine's fuelling (run_engine_fueled)",
                ))
            }
        },
        _ => None,
    };
    if let Some(r) = s.ramp {
        if s.crankshaft.is_some() {
            return Err(bad(
                "ramp",
                r.acceleration,
                "a ramp prescribes the speed: a free crankshaft cannot follow one",
            ));
        }
        check_ramp(&r, s.speed)?;
    }
    let dynamics = match &s.crankshaft {
        None => None,
        Some(d) => Some((
            CylinderDynamics::new(*mechanism, d.masses)?,
            check_crankshaft(d)?,
        )),
    };
    let omega = s.speed;
    let ambient = match s.intake {
        Intake::Fixed(r) | Intake::Manifold { ambient: r, .. } => r,
    };
    let density = ambient.pressure / (gas.gas_constant() * ambient.temperature);
    let model = Model {
        charge,
        mechanism,
        phases,
        valves,
        throttle,
        s,
        // the exhaust holds burned gas when the engine fires
        exhaust_burned: if s.combustion.is_some() { 1.0 } else { 0.0 },
        swept: mechanism.swept_volume(),
        woschni_factor: 3.26 * mechanism.geometry().bore.powf(-0.2),
        phase_sin_cos: phases.iter().map(|z| z.sin_cos()).collect(),
        pistons_at_zero: phases
            .iter()
            .map(|z| mechanism.piston_position(mechanism.crank_angle(-z)))
            .sum(),
        stroke_over_pi: mechanism.stroke() / PI,
        charge_scale: density * mechanism.swept_volume(),
        dynamics,
        ambient_pressure: ambient.pressure,
        friction_peak: Cell::new(ambient.pressure),
        evaluations: Cell::new(0),
        time_terms: RefCell::new(TimeTerms::default()),
        // 1e-9·dt, dt = (4π/n)/ω as the stepping has it below
        time_tolerance: 1e-9 * (CYCLE / s.steps_per_cycle as f64 / s.speed),
        knock: s
            .combustion
            .and_then(|c| c.knock)
            .map(|k| (k, k.delay_factor())),
    };
    let knock = model.knock.is_some();
    let free = dynamics.is_some();
    let cylinders = phases.len();
    let n = s.steps_per_cycle;
    let step_angle = CYCLE / n as f64;
    let dt = step_angle / omega;
    let crank_at = MANIFOLD + CYLINDER * cylinders;
    let exhaust_at = crank_at + CRANKCASE;
    let dyn_at = exhaust_at + EXHAUST;
    let size = dyn_at + DYNAMICS;
    let fixed = matches!(s.intake, Intake::Fixed(_));
    let mut y = vec![0.0; size];
    if let Intake::Manifold {
        volume,
        ambient,
        temperature,
        start_pressure,
    } = s.intake
    {
        let t = temperature.unwrap_or(ambient.temperature);
        let p = start_pressure.unwrap_or(ambient.pressure);
        let m = GasState::at_pressure(gas, volume, p, t);
        y[..MANIFOLD].copy_from_slice(&[m.mass, m.temperature, 0.0, 0.0, 0.0]);
    }
    if let Some(cc) = s.crankcase {
        let m = GasState::at_pressure(
            gas,
            model.crankcase_volume(cc, 0.0),
            cc.ambient.pressure,
            cc.temperature.unwrap_or(cc.ambient.temperature),
        );
        y[crank_at] = m.mass;
        y[crank_at + 1] = m.temperature;
    }
    if let Some(ev) = s.exhaust_volume {
        let m = GasState::at_pressure(
            &model.charge.at(model.exhaust_burned),
            ev.volume,
            s.exhaust.pressure,
            ev.temperature.unwrap_or(s.exhaust.temperature),
        );
        y[exhaust_at] = m.mass;
        y[exhaust_at + 1] = m.temperature;
        y[exhaust_at + 2] = m.mass * model.exhaust_burned;
    }
    if let Some(d) = &s.crankshaft {
        y[dyn_at + 1] = omega;
        if let Load::Dynamometer(dy) = d.load {
            y[dyn_at + 2] = dy.error_integral;
        }
    }
    // the time and the speed in a state at engine-angle time t
    let ramped = |t: f64| s.ramp.map(|r| r.at(omega * t, omega));
    let clock = |y: &[f64], t: f64| {
        if free {
            y[dyn_at]
        } else {
            ramped(t).map_or(t, |r| r.0)
        }
    };
    let speed_of = |y: &[f64], t: f64| {
        if free {
            y[dyn_at + 1]
        } else {
            ramped(t).map_or(omega, |r| r.1)
        }
    };
    for (i, phase) in phases.iter().enumerate() {
        let v = mechanism.evaluate(-phase, omega, 0.0).volume;
        let start = GasState::at_pressure(
            &charge.at(model.exhaust_burned),
            v,
            s.exhaust.pressure,
            s.exhaust.temperature,
        );
        let c = &mut y[MANIFOLD + CYLINDER * i..MANIFOLD + CYLINDER * (i + 1)];
        c[0] = start.mass;
        c[1] = start.temperature;
        c[8] = start.mass * model.exhaust_burned;
    }
    let cylinder = |y: &[f64], i: usize| -> [f64; CYLINDER] {
        let mut c = [0.0; CYLINDER];
        c.copy_from_slice(&y[MANIFOLD + CYLINDER * i..MANIFOLD + CYLINDER * (i + 1)]);
        c
    };
    let gas_of = |c: &[f64; CYLINDER]| charge.at(c[8] / c[0]);
    // what the exhaust valves see in a state: pressure, temperature, burned fraction
    let exhaust_of = |y: &[f64]| match s.exhaust_volume {
        None => (
            s.exhaust.pressure,
            s.exhaust.temperature,
            model.exhaust_burned,
        ),
        Some(ev) => {
            let x = (y[exhaust_at + 2] / y[exhaust_at]).clamp(0.0, 1.0);
            let p = GasState {
                mass: y[exhaust_at],
                temperature: y[exhaust_at + 1],
            }
            .pressure(&model.charge.at(x), ev.volume);
            (p, y[exhaust_at + 1], x)
        }
    };
    // the crankcase's (pressure, volume) in a state
    let crankcase_of = |y: &[f64], t: f64| {
        s.crankcase.map(|cc| {
            let v = model.crankcase_volume(cc, t);
            let g = charge.at(y[crank_at + 2] / y[crank_at]);
            let p = GasState {
                mass: y[crank_at],
                temperature: y[crank_at + 1],
            }
            .pressure(&g, v);
            (p, v)
        })
    };
    // each cylinder's next burn: the engine cycle and the engine angle within it (rad) at
    // which it starts (the cycle angle at step k's start is k·720°/n − ζ_i), the start as the
    // cylinder's cycle angle and the duration (rad) — the ECU's schedule (`Fueling::burn`),
    // else the settings'. The next burn is asked for when one starts, and placed a cycle of
    // the cylinder's own later, moved by the change in its start, so that each cylinder
    // burns once per 720° of its own, whatever its start does; it is asked for again at the
    // cylinder's intake closing (below), at the MAP of the charge it burns.
    let schedule = |i: usize,
                    speed: f64,
                    manifold_pressure: f64|
     -> Result<Option<(f64, f64)>, AnalyticError> {
        let Some(c) = &s.combustion else {
            return Ok(None);
        };
        let (start, duration) = fueling
            .and_then(|ecu| ecu.burn(i, speed, manifold_pressure))
            .unwrap_or((c.start, c.duration));
        if !(start.is_finite()
            && (0.0..4.0 * PI).contains(&start)
            && duration > 0.0
            && duration <= 2.0 * PI)
        {
            return Err(bad(
                "burn",
                if start.is_finite() { duration } else { start },
                "the fuelling's burn needs a start in [0, 4π) rad and a duration in (0, 2π]",
            ));
        }
        // with the flame-speed scaling, the event is placed at its spark, the reference's
        // delay before the start, where its delay and duration are scaled to its mixture
        let spark = c
            .flame_speed
            .map_or(start, |f| (start - f.ignition_delay).rem_euclid(4.0 * PI));
        Ok(Some((spark, duration)))
    };
    let mut next_burns: Vec<Option<(usize, f64, f64, f64)>> = Vec::with_capacity(cylinders);
    for (i, z) in phases.iter().enumerate() {
        next_burns.push(
            schedule(i, omega, model.intake_state(&y).0.pressure)?.map(|(start, duration)| {
                (0, cycle_angle(start + z, Strokes::Four), start, duration)
            }),
        );
    }
    // each cylinder's step of injection, its port's film and vapour (kg), the fuel it took in
    // at its last intake closing, and the λ of its last event
    let injection_steps: Vec<Option<(usize, f64)>> = phases
        .iter()
        .map(|z| {
            injection.map(|(w, _, _)| {
                let at = cycle_angle(w.injection_angle + z, Strokes::Four);
                let step = ((at / step_angle).floor() as usize).min(n - 1);
                // the injection's time into its step (s)
                (step, (at - step as f64 * step_angle).max(0.0) / omega)
            })
        })
        .collect();
    let mut ports = vec![
        PortFuel {
            since: clock(&y, 0.0),
            ..PortFuel::default()
        };
        cylinders
    ];
    let mut inducted_fuel = vec![0.0; cylinders];
    let mut lambdas = vec![f64::NAN; cylinders];
    let mut events = vec![NO_EVENT; cylinders];
    let mut references: Vec<Reference> = vec![NO_REFERENCE; cylinders];
    let mut stepper = Stepper {
        k2: vec![0.0; size],
        k3: vec![0.0; size],
        k4: vec![0.0; size],
        stage: vec![0.0; size],
        into_manifold: FlowBuffers {
            manifold: Vec::with_capacity(cylinders + 1),
            crankcase: Vec::with_capacity(cylinders + 1),
            exhaust: Vec::with_capacity(cylinders + 1),
            pressures: vec![0.0; cylinders],
        },
    };
    let mut k1 = vec![0.0; size];
    let mut k5 = vec![0.0; size];
    let mut next = vec![0.0; size];
    let mut trial = vec![0.0; size];
    let mut sub_events = vec![NO_EVENT; cylinders];
    // the rates at the last step's end, with the events and references they used
    let mut end_rates = vec![0.0; size];
    let mut end_valid = false;
    let mut end_events = vec![NO_EVENT; cylinders];
    let mut end_references: Vec<Reference> = vec![NO_REFERENCE; cylinders];
    let mut cuts: Vec<f64> = Vec::with_capacity(2 + 5 * cylinders);
    // each cylinder's intake closing within the step (s), and its work at a piece's start (J)
    let mut closings: Vec<Option<f64>> = vec![None; cylinders];
    let mut work_before = vec![0.0; cylinders];
    let mut part = vec![0.0; size];
    let mut steps = vec![MotoredStep::default(); cylinders];
    let angle_of = |i: usize, local_step: usize| {
        cycle_angle(local_step as f64 * step_angle - phases[i], Strokes::Four)
    };
    // cylinder i's state in y at time t: its variables, gas, volume (m³) and pressure (Pa)
    let state_at = |y: &[f64], i: usize, t: f64| {
        let c = cylinder(y, i);
        let g = gas_of(&c);
        let v = mechanism.evaluate(omega * t - phases[i], omega, 0.0).volume;
        let p = GasState {
            mass: c[0],
            temperature: c[1],
        }
        .pressure(&g, v);
        (c, g, v, p)
    };
    let intake_open = |i: usize, t: f64, speed: f64| {
        let theta = omega * t - phases[i];
        valves.areas(cycle_angle(theta, Strokes::Four), speed).0 > 0.0
    };
    let mut tracks: Vec<Track> = (0..cylinders)
        .map(|i| Track::new(intake_open(i, 0.0, omega)))
        .collect();
    let mut t = 0.0;
    // the error control's next sub-step (s) and its floor
    let mut h_next = dt;
    let shortest = dt / SHORTEST as f64;
    let mut results = Vec::with_capacity(cycles);
    for cycle in 0..cycles {
        let manifold_start = [y[0], y[3], y[4]];
        let cycle_start = clock(&y, t);
        let crankshaft_start = [y[dyn_at + 3], y[dyn_at + 4]];
        let crankcase_start = [y[crank_at], y[crank_at + 3]];
        let exhaust_start = [y[exhaust_at], y[exhaust_at + 3], y[exhaust_at + 4]];
        let evaluations_at_start = model.evaluations.get();
        let mut solver = SolverCounts::default();
        let mut range = (f64::INFINITY, 0.0f64);
        for (i, track) in tracks.iter_mut().enumerate() {
            let c = cylinder(&y, i);
            let g = gas_of(&c);
            track.start = c;
            track.u_start = c[0] * g.internal_energy(c[1]);
            track.gross_work = 0.0;
            track.peak = (0.0, 0.0);
            track.trapped = f64::NAN;
            track.residual = f64::NAN;
            track.largest_mass = c[0];
            track.largest_energy = c[0] * g.cv(c[1]) * c[1];
            track.fuel_mass = 0.0;
            track.burn = (f64::NAN, f64::NAN);
            track.knock = (f64::NAN, f64::NAN, false);
        }
        for k in 0..n {
            // events starting within this step get their energy before it
            if let Some(c) = &s.combustion {
                for i in 0..cylinders {
                    let Some((in_cycle, at, start, duration)) = next_burns[i] else {
                        continue;
                    };
                    if in_cycle != cycle || k != ((at / step_angle).floor() as usize).min(n - 1) {
                        continue;
                    }
                    let cyl = cylinder(&y, i);
                    let energy = match c.fuel {
                        // released in all: the burn stops at Δθ, at x_b(Δθ)
                        Fuel::Heat(q) => {
                            q / wiebe_fraction(duration, duration, c.wiebe_a, c.wiebe_m)
                        }
                        Fuel::AirFuelRatio {
                            ratio,
                            lower_heating_value,
                        } => {
                            let fuel = (cyl[2] - tracks[i].inducted_at_event).max(0.0) / ratio;
                            tracks[i].fuel_mass = fuel;
                            fuel * lower_heating_value
                        }
                        Fuel::PortInjection {
                            lower_heating_value,
                            stoichiometric_ratio,
                            ..
                        } => {
                            // what the fresh charge's oxygen can burn of the fuel inducted
                            let fuel = inducted_fuel[i];
                            let fresh = (cyl[0] - cyl[8]).max(0.0);
                            tracks[i].fuel_mass = fuel;
                            lambdas[i] = fresh / (fuel * stoichiometric_ratio);
                            fuel.min(fresh / stoichiometric_ratio) * lower_heating_value
                        }
                    };
                    // a fuel's energy per kilogram of the fresh charge it is mixed into (no
                    // fresh charge, nothing to burn); a fixed heat's is released as given
                    let fresh = (cyl[0] - cyl[8]).max(0.0);
                    let (energy, per_fresh_kg) = match c.fuel {
                        Fuel::Heat(_) => (energy, 0.0),
                        _ if fresh > 0.0 => (energy, energy / fresh),
                        _ => (0.0, 0.0),
                    };
                    let since_step = (at - k as f64 * step_angle) / omega;
                    let (delay, duration) = match &c.flame_speed {
                        // nothing to burn (a fuel cut, no air taken in): no event, the charge
                        // keeps its composition
                        _ if energy <= 0.0 => (f64::NAN, f64::NAN),
                        None => (0.0, duration),
                        Some(f) => {
                            // the mixture the flame burns: the charge at the spark's step
                            // compressed along its isentrope to the TDC volume (the valves
                            // shut, the walls' heat left out), the state the burn's bulk
                            // meets whichever angle the spark is at; sparking earlier does
                            // not thin it
                            let g = gas_of(&cyl);
                            let v0 = mechanism.evaluate(angle_of(i, k), 1.0, 0.0).volume;
                            let v1 = mechanism.tdc_volume();
                            let gamma = g.gamma(cyl[1]);
                            let p0 = cyl[0] * g.gas_constant() * cyl[1] / v0;
                            let mixture = FlameMixture {
                                pressure: p0 * (v0 / v1).powf(gamma),
                                temperature: cyl[1] * (v0 / v1).powf(gamma - 1.0),
                                diluent_fraction: (cyl[8] / cyl[0]).clamp(0.0, 1.0),
                                equivalence_ratio: match c.fuel {
                                    Fuel::PortInjection { .. } => 1.0 / lambdas[i],
                                    _ => f.equivalence_ratio,
                                },
                            };
                            // a mixture without a flame, or one whose burn would run past
                            // the expansion's BDC (quenched by the expansion and the exhaust),
                            // misfires: nothing burns this cycle
                            let factor = f.factor(&mixture)?;
                            let (delay, duration) = (f.ignition_delay * factor, duration * factor);
                            let end = start + delay + duration;
                            let after_tdc = if start >= 2.0 * PI {
                                end - 4.0 * PI
                            } else {
                                end
                            };
                            if after_tdc.is_finite() && after_tdc <= PI {
                                (delay, duration)
                            } else {
                                (f64::NAN, f64::NAN)
                            }
                        }
                    };
                    events[i] = if duration.is_nan() {
                        NO_EVENT
                    } else {
                        (
                            energy,
                            t + since_step + delay / omega,
                            duration,
                            per_fresh_kg,
                        )
                    };
                    tracks[i].burn = (delay, duration);
                    tracks[i].inducted_at_event = cyl[2];
                    // the next burn, 720° of the cylinder's own later, moved as its start moves
                    let manifold = model.intake_state(&y).0.pressure;
                    if let Some((next, next_duration)) = schedule(i, speed_of(&y, t), manifold)? {
                        let moved = next - start;
                        let shift = moved - 4.0 * PI * (moved / (4.0 * PI)).round();
                        let later = at + shift;
                        next_burns[i] = Some(if later >= 4.0 * PI {
                            (cycle + 2, later - 4.0 * PI, next, next_duration)
                        } else if later < 0.0 {
                            (cycle, later + 4.0 * PI, next, next_duration)
                        } else {
                            (cycle + 1, later, next, next_duration)
                        });
                    }
                }
            }
            // injections within this step, at their time: the port takes each in when it
            // reaches it (below), X onto the wall, which evaporates, the rest vapour
            if let Some((_, _, ecu)) = injection {
                let (intake, _) = model.intake_state(&y);
                for i in 0..cylinders {
                    let Some((step, since)) = injection_steps[i] else {
                        continue;
                    };
                    if step != k {
                        continue;
                    }
                    // a free crankshaft's time into the step at the step's starting speed
                    let since = since * omega / speed_of(&y, t);
                    let m = ecu.injected(i, clock(&y, t) + since, intake.pressure, speed_of(&y, t));
                    if !(m.is_finite() && m >= 0.0) {
                        return Err(bad(
                            "injected_fuel",
                            m,
                            "the fuelling must inject a finite mass of at least 0",
                        ));
                    }
                    ports[i].pending = Some((clock(&y, t) + since, m));
                }
            }
            // the step, split where a burn starts or ends within it
            let t_end = (cycle * n + k + 1) as f64 * dt;
            // one tolerance for the cuts and the valves beside them: a closing snapped back to
            // a step's start is shut a tolerance after it
            let tolerance = model.time_tolerance;
            cuts.clear();
            cuts.push(t);
            for e in &events {
                if *e == NO_EVENT {
                    continue;
                }
                for cut in [e.1, e.1 + e.2 / omega] {
                    if cut > t + tolerance && cut < t_end - tolerance {
                        cuts.push(cut);
                    }
                }
            }
            cuts.push(t_end);
            // the intakes closing within this step, at the first instant their area is zero
            // (bisection on the angle, at the step's starting speed): a cut there, at whose
            // start the charge is trapped (below); a closing within the step's last
            // `tolerance` is the next step's, at its start, so that one on a step's end is
            // taken there whichever way rounding puts it
            let speed = speed_of(&y, t);
            let last = t_end - tolerance;
            for (i, track) in tracks.iter_mut().enumerate() {
                closings[i] = None;
                // the intake's area once at the step's end
                let intake_at_end = intake_open(i, last, speed);
                if track.intake_was_open && !intake_at_end {
                    let at = first_closed(&|at| intake_open(i, at, speed), t, last);
                    let at = if at < t + tolerance { t } else { at };
                    closings[i] = Some(at);
                    if at > t {
                        cuts.push(at);
                    }
                }
                // an intake that opens within the step
                if !track.intake_was_open && intake_at_end {
                    track.intake_was_open = true;
                }
                // and at its BDCs, 180° and 540°, which bound the gross work's compression
                // and expansion: a cut where one falls within the step
                let angle = cycle_angle(omega * t - phases[i], Strokes::Four);
                for bdc in [PI, 3.0 * PI] {
                    let at = t + (bdc - angle).rem_euclid(4.0 * PI) / omega;
                    if at > t + tolerance && at < last {
                        cuts.push(at);
                    }
                }
            }
            cuts.sort_by(f64::total_cmp);
            next.copy_from_slice(&y);
            for pair in cuts.windows(2) {
                let (mut a, b) = (pair[0], pair[1]);
                for (i, w) in work_before.iter_mut().enumerate() {
                    *w = next[MANIFOLD + CYLINDER * i + 5];
                }
                // an intake closing here: the trapped mass, the residual, Woschni's reference
                for i in 0..cylinders {
                    if closings[i] != Some(a) {
                        continue;
                    }
                    closings[i] = None;
                    let track = &mut tracks[i];
                    track.intake_was_open = false;
                    let (c, g, v, p) = state_at(&next, i, a);
                    track.trapped = c[0];
                    track.residual = (c[8] / c[0]).clamp(0.0, 1.0);
                    // the port's vapour goes in with the charge
                    if let Some((w, _, _)) = injection {
                        ports[i].advance(clock(&next, a), &w, false);
                    }
                    inducted_fuel[i] = std::mem::take(&mut ports[i].vapour);
                    // a burn begun before the closing keeps its end gas, taken at its start
                    let end_gas = match references[i].end_gas {
                        _ if !knock => EndGas::Gone,
                        burning @ EndGas::Unburned { .. } => burning,
                        _ => EndGas::Charge,
                    };
                    references[i] = Reference {
                        woschni: Some((p, v, c[1], g.gamma(c[1]))),
                        end_gas,
                    };
                    // a window still open (nothing burned since the last closing) ends here:
                    // its end gas was the charge through compression and expansion
                    if let Some((start, onset, _)) = track.knock_window.take() {
                        track.knock = (c[KNOCK] - start, onset, track.onset_before_burn);
                    }
                    if knock {
                        track.knock_window = Some((c[KNOCK], f64::NAN, (a, c[KNOCK])));
                        track.onset_before_burn = false;
                    }
                    // the ECU is asked again for the coming burn now that the charge is
                    // trapped, at this cycle's manifold pressure (placed a cycle ahead, it was
                    // asked at the MAP of the cycle before): moved by the change in its start,
                    // where it still falls after this step
                    if let Some((in_cycle, at, start, _)) = next_burns[i] {
                        let manifold = model.intake_state(&next).0.pressure;
                        if let Some((now, now_duration)) =
                            schedule(i, speed_of(&next, a), manifold)?
                        {
                            let moved = now - start;
                            let later = at + moved - 4.0 * PI * (moved / (4.0 * PI)).round();
                            let (new_cycle, new_at) = if later >= 4.0 * PI {
                                (in_cycle + 1, later - 4.0 * PI)
                            } else if later < 0.0 {
                                (in_cycle.wrapping_sub(1), later + 4.0 * PI)
                            } else {
                                (in_cycle, later)
                            };
                            let new_step = ((new_at / step_angle).floor() as usize).min(n - 1);
                            let ahead = new_cycle != usize::MAX
                                && (new_cycle > cycle || (new_cycle == cycle && new_step > k));
                            if ahead {
                                next_burns[i] = Some((new_cycle, new_at, now, now_duration));
                            }
                        }
                    }
                }
                for (i, e) in events.iter().enumerate() {
                    let live = *e != NO_EVENT;
                    let burning =
                        live && a >= e.1 - tolerance && b <= e.1 + e.2 / omega + tolerance;
                    sub_events[i] = if burning { *e } else { NO_EVENT };
                    // the burn starts: the end gas from here is what the flame has not reached
                    // (also where it starts before the intake closes, the end gas then the
                    // gas in the cylinder at the start, its integral counted once shut)
                    if burning && knock && !matches!(references[i].end_gas, EndGas::Unburned { .. })
                    {
                        let (c, g, _, p) = state_at(&next, i, a);
                        let gamma = g.gamma(c[1]);
                        references[i].end_gas = EndGas::Unburned {
                            gas: g,
                            entropy: g.entropy_function(c[1]) - g.gas_constant() * p.ln(),
                            temperature: c[1],
                            exponent: (gamma - 1.0) / gamma,
                            pressure: p,
                        };
                    }
                }
                // the rates at the step's start were evaluated at the end of the previous
                // step (for its record), unless the events or references changed since
                let cached =
                    a == t && end_valid && end_events == sub_events && end_references == references;
                if cached {
                    k1.copy_from_slice(&end_rates);
                } else {
                    model.rates(
                        a,
                        Within::Start,
                        &next,
                        &sub_events,
                        &references,
                        &mut k1,
                        &mut stepper.into_manifold,
                    )?;
                }
                // sub-steps of the length the error control asks for (below), carried over
                // from the last one; k1 is always the rates at (a, next) with these events
                while a < b {
                    let proposal = h_next;
                    let mut h = proposal.min(b - a);
                    let mut rejected = false;
                    // a sub-step that ends at the cut or the step's end takes the valves
                    // there on its side ([`Within`]); one within the adaptive stepping's
                    // pieces, as they are (a valve's event on such an end is chance)
                    let end_of = |h: f64| {
                        if b - (a + h) <= tolerance {
                            Within::End
                        } else {
                            Within::Middle
                        }
                    };
                    let error = loop {
                        let attempt = stepper
                            .step(
                                &model,
                                a,
                                &next,
                                h,
                                end_of(h),
                                &k1,
                                &sub_events,
                                &references,
                                &mut trial,
                            )
                            .and_then(|()| {
                                model.rates(
                                    a + h,
                                    end_of(h),
                                    &trial,
                                    &sub_events,
                                    &references,
                                    &mut k5,
                                    &mut stepper.into_manifold,
                                )
                            });
                        // a stage past what the gas can do (a mass, temperature or pressure
                        // through zero) is the step's fault until the step is the shortest
                        let error = match attempt {
                            Ok(()) => model.error(&next, h, &stepper.k4, &k5),
                            Err(e) if h <= shortest => {
                                return Err(if past_the_gas(&e) {
                                    bad(
                                        "steps_per_cycle",
                                        n as f64,
                                        &format!(
                                            "too few: even at a sub-step of 1/1024 of a step a \
                                             volume's gas goes past what it can do ({e}): a \
                                             volume too small for the flows through it? Give \
                                             more steps per cycle"
                                        ),
                                    )
                                } else {
                                    e
                                })
                            }
                            Err(_) => f64::INFINITY,
                        };
                        if error <= 1.0 {
                            break error;
                        }
                        if h <= shortest {
                            // the shortest sub-step is taken above a tolerance too tight for
                            // it (a step in the rates, rounding), but not with an error past
                            // FLOOR_ERROR of a volume's scales: the error control has failed
                            // there, and the run would go on with a number it cannot stand
                            // by. A free crankshaft slowing towards a stop does this first
                            // (its engine-angle time stretches without end)
                            if error * s.tolerance <= FLOOR_ERROR {
                                break error;
                            }
                            let speed = speed_of(&next, a);
                            if free && speed < 0.1 * omega {
                                return Err(bad(
                                    "speed",
                                    speed,
                                    "the crankshaft is stopping: the engine stalled under its \
                                     load",
                                ));
                            }
                            return Err(bad(
                                "steps_per_cycle",
                                n as f64,
                                "too few: even a sub-step of 1/1024 of a step errs by more \
                                 than 1e-3 of a volume's mass, temperature or energy (a volume \
                                 too small for the flows through it?); give more steps per cycle",
                            ));
                        }
                        rejected = true;
                        solver.rejected_sub_steps += 1;
                        h = (h * (0.9 * error.powf(-0.25)).max(0.2)).max(shortest);
                    };
                    let grown = h * (0.9 * error.max(1e-12).powf(-0.25)).clamp(0.2, 5.0);
                    h_next = if rejected || h >= proposal {
                        grown
                    } else {
                        grown.max(proposal)
                    };
                    // a port whose pushed-back gas is all drawn in within the sub-step, after
                    // which fresh charge follows (a jump in what flows in): step to where it
                    // empties (regula falsi, Illinois), then on
                    let emptied = (0..cylinders)
                        .filter(|&i| fixed && next[MANIFOLD + CYLINDER * i + 9] > 0.0)
                        .filter(|&i| trial[MANIFOLD + CYLINDER * i + 9] < 0.0)
                        .map(|i| {
                            let (before, after) = (
                                next[MANIFOLD + CYLINDER * i + 9],
                                trial[MANIFOLD + CYLINDER * i + 9],
                            );
                            (before / (before - after), i)
                        })
                        .min_by(|p, q| p.0.total_cmp(&q.0));
                    let taken = match emptied {
                        None => {
                            std::mem::swap(&mut next, &mut trial);
                            // the rates at the sub-step's end start the next (first same as
                            // last), unless a valve opens or closes there ([`Within`])
                            if end_of(h) == Within::End && model.valves_switch() {
                                model.rates(
                                    a + h,
                                    Within::Start,
                                    &next,
                                    &sub_events,
                                    &references,
                                    &mut k1,
                                    &mut stepper.into_manifold,
                                )?;
                            } else {
                                std::mem::swap(&mut k1, &mut k5);
                            }
                            h
                        }
                        Some((_, j)) => {
                            let port = MANIFOLD + CYLINDER * j + 9;
                            let (mut lo, mut hi) = (0.0, h);
                            let (mut at_lo, mut at_hi) = (next[port], trial[port]);
                            let mut cut = hi;
                            let mut side = 0;
                            for _ in 0..30 {
                                cut = lo + (hi - lo) * at_lo / (at_lo - at_hi);
                                stepper.step(
                                    &model,
                                    a,
                                    &next,
                                    cut,
                                    end_of(cut),
                                    &k1,
                                    &sub_events,
                                    &references,
                                    &mut part,
                                )?;
                                if part[port].abs() <= 1e-13 * next[port - 9] {
                                    break;
                                }
                                if part[port] > 0.0 {
                                    (lo, at_lo) = (cut, part[port]);
                                    if side == 1 {
                                        at_hi *= 0.5;
                                    }
                                    side = 1;
                                } else {
                                    (hi, at_hi) = (cut, part[port]);
                                    if side == -1 {
                                        at_lo *= 0.5;
                                    }
                                    side = -1;
                                }
                            }
                            part[port] = 0.0;
                            part[port + 1] = 0.0;
                            next.copy_from_slice(&part);
                            model.rates(
                                a + cut,
                                Within::Start,
                                &next,
                                &sub_events,
                                &references,
                                &mut k1,
                                &mut stepper.into_manifold,
                            )?;
                            cut
                        }
                    };
                    solver.sub_steps += 1;
                    a = if b - (a + taken) <= tolerance {
                        b
                    } else {
                        a + taken
                    };
                    // the peak pressures, from every sub-step's end, and where the knock
                    // integral reaches 1 (linear within the sub-step)
                    for (i, track) in tracks.iter_mut().enumerate() {
                        track.sample(a, stepper.into_manifold.pressures[i], omega, phases[i]);
                        if let Some((start, onset, last)) = &mut track.knock_window {
                            let now = next[MANIFOLD + CYLINDER * i + KNOCK] - *start;
                            let before = last.1 - *start;
                            if onset.is_nan() && now >= 1.0 && before < 1.0 {
                                let at = last.0 + (1.0 - before) / (now - before) * (a - last.0);
                                *onset = cycle_angle(omega * at - phases[i], Strokes::Four);
                                // the burn's start is a sub-step's end: the end gas is one
                                // kind over the whole sub-step
                                track.onset_before_burn =
                                    matches!(references[i].end_gas, EndGas::Charge);
                            }
                            *last = (a, now + *start);
                        }
                    }
                }
                // what rounding leaves of a port's content
                for i in 0..cylinders {
                    let port = MANIFOLD + CYLINDER * i + 9;
                    if next[port] <= 0.0 {
                        next[port] = 0.0;
                        next[port + 1] = 0.0;
                    }
                }
                // compression and expansion, [540°, 720°) and [0°, 180°): the work of the
                // pieces of steps (cut at the BDCs) whose middle lies there
                for (i, track) in tracks.iter_mut().enumerate() {
                    let middle =
                        cycle_angle(omega * 0.5 * (pair[0] + b) - phases[i], Strokes::Four);
                    if !(PI..3.0 * PI).contains(&middle) {
                        track.gross_work += next[MANIFOLD + CYLINDER * i + 5] - work_before[i];
                    }
                }
            }
            for (i, e) in events.iter_mut().enumerate() {
                if *e != NO_EVENT && t_end >= e.1 + e.2 / omega - tolerance {
                    *e = NO_EVENT; // burned out: nothing more until the next event
                                   // and no end gas left: the knock integral's window ends
                    references[i].end_gas = EndGas::Gone;
                    if let Some((start, onset, _)) = tracks[i].knock_window.take() {
                        tracks[i].knock = (
                            next[MANIFOLD + CYLINDER * i + KNOCK] - start,
                            onset,
                            tracks[i].onset_before_burn,
                        );
                    }
                }
            }
            let crankcase_ok =
                s.crankcase.is_none() || (next[crank_at] > 0.0 && next[crank_at + 1] > 0.0);
            let volumes_ok = crankcase_ok
                && (0..=cylinders).all(|v| {
                    let (m, temp) = if v == 0 {
                        (
                            if fixed { 1.0 } else { next[0] },
                            if fixed { 1.0 } else { next[1] },
                        )
                    } else {
                        let o = MANIFOLD + CYLINDER * (v - 1);
                        (next[o], next[o + 1])
                    };
                    m > 0.0 && temp > 0.0
                });
            if !volumes_ok {
                return Err(bad(
                    "steps_per_cycle",
                    n as f64,
                    "too few: a volume's mass or temperature fell to zero within a step",
                ));
            }
            std::mem::swap(&mut y, &mut next);
            t = t_end;
            // the films evaporate to the step's end, the step's injection taken in at its time
            if let Some((w, _, _)) = injection {
                let now = clock(&y, t);
                for port in &mut ports {
                    port.advance(now, &w, true);
                }
            }
            // the last sub-step's end rates, unless a burn ended with it
            if events != sub_events {
                model.rates(
                    t,
                    Within::Start,
                    &y,
                    &events,
                    &references,
                    &mut end_rates,
                    &mut stepper.into_manifold,
                )?;
            } else {
                end_rates.copy_from_slice(&k1);
            }
            end_valid = true;
            end_events.copy_from_slice(&events);
            end_references.copy_from_slice(&references);
            let crankcase = crankcase_of(&y, t);
            let exhaust = exhaust_of(&y);
            let under = crankcase.map_or(model.ambient_pressure, |c| c.0);
            let mut gas_torque = 0.0;
            for (i, track) in tracks.iter_mut().enumerate() {
                let c = cylinder(&y, i);
                let g = gas_of(&c);
                // at unit speed: the piston's travel per radian
                let unit = mechanism.evaluate(omega * t - phases[i], 1.0, 0.0);
                let v = unit.volume;
                let p = GasState {
                    mass: c[0],
                    temperature: c[1],
                }
                .pressure(&g, v);
                gas_torque += (p - under) * mechanism.piston_area() * unit.piston_velocity;
                let angle = angle_of(i, k + 1);
                track.largest_mass = track.largest_mass.max(c[0]);
                track.largest_energy = track.largest_energy.max(c[0] * g.cv(c[1]) * c[1]);
                let o = MANIFOLD + CYLINDER * i;
                steps[i] = MotoredStep {
                    cycle,
                    cycle_angle: angle,
                    volume: v,
                    pressure: p,
                    temperature: c[1],
                    mass: c[0],
                    intake_flow: end_rates[o + 2],
                    exhaust_flow: end_rates[o + 3],
                    inducted_mass: c[2] - track.start[2],
                    work: c[5] - track.start[5],
                    heat: (c[6] - track.start[6]) + (c[7] - track.start[7]),
                    burned_fraction: (c[8] / c[0]).clamp(0.0, 1.0),
                };
            }
            let (intake, intake_burned) = model.intake_state(&y);
            range = (range.0.min(intake.pressure), range.1.max(intake.pressure));
            let time = clock(&y, t);
            record(&EngineStep {
                cycle,
                step: k,
                time,
                speed: speed_of(&y, t),
                // the rates at the step's end: dω/dt_θ = α·ω_0/ω
                acceleration: if free {
                    end_rates[dyn_at + 1] * speed_of(&y, t) / omega
                } else {
                    ramped(t).map_or(0.0, |r| r.2)
                },
                gas_torque,
                load_torque: match &s.crankshaft {
                    Some(d) => model.load(d, &y, speed_of(&y, t)).0,
                    None => f64::NAN,
                },
                manifold_pressure: intake.pressure,
                manifold_temperature: intake.temperature,
                manifold_burned_fraction: intake_burned,
                throttle_area: if fixed { 0.0 } else { throttle(time) },
                exhaust_pressure: exhaust.0,
                exhaust_temperature: exhaust.1,
                exhaust_burned_fraction: exhaust.2,
                crankcase_pressure: crankcase.map_or(f64::NAN, |c| c.0),
                crankcase_volume: crankcase.map_or(f64::NAN, |c| c.1),
                cylinders: &steps,
            });
        }
        let mut summaries = Vec::with_capacity(cylinders);
        let mut drawn = 0.0;
        for (i, track) in tracks.iter().enumerate() {
            let c = cylinder(&y, i);
            let st = &track.start;
            let inducted = c[2] - st[2];
            drawn += inducted;
            let exhausted = -(c[3] - st[3]);
            let work = c[5] - st[5];
            let enthalpy = c[4] - st[4];
            let heat = c[6] - st[6];
            let wall = c[7] - st[7];
            let u_end = c[0] * gas_of(&c).internal_energy(c[1]);
            let swept = model.swept;
            let exhaust_temperature = mixed_temperature(
                &charge,
                exhausted,
                -(c[13] - st[13]),
                -(c[12] - st[12]),
                s.exhaust.temperature,
            );
            summaries.push(CycleSummary {
                cycle,
                inducted_mass: inducted,
                exhausted_mass: exhausted,
                trapped_mass: track.trapped,
                volumetric_efficiency: inducted / (density * swept),
                imep_net: work / swept,
                imep_gross: track.gross_work / swept,
                pmep: (track.gross_work - work) / swept,
                peak_pressure: track.peak.0,
                peak_pressure_angle: track.peak.1,
                mass_balance: ((c[0] - st[0]) - (inducted - exhausted - (c[11] - st[11]))).abs()
                    / track.largest_mass,
                blow_by_mass: c[11] - st[11],
                energy_balance: ((u_end - track.u_start) - (enthalpy + heat + wall - work)).abs()
                    / track.largest_energy,
                heat_released: heat,
                wall_heat: wall,
                fuel_mass: track.fuel_mass,
                residual_fraction: track.residual,
                lambda: lambdas[i],
                ignition_delay: track.burn.0,
                burn_duration: track.burn.1,
                exhaust_temperature,
                knock_integral: track.knock.0,
                knock_onset_angle: track.knock.1,
                knock_before_burn: track.knock.2,
            });
        }
        let throttle_mass = y[3] - manifold_start[1];
        let blown: f64 = tracks
            .iter()
            .enumerate()
            .map(|(i, track)| cylinder(&y, i)[11] - track.start[11])
            .sum();
        let breather_mass = y[crank_at + 3] - crankcase_start[1];
        let tailpipe_mass = y[exhaust_at + 3] - exhaust_start[1];
        let exhausted: f64 = tracks
            .iter()
            .enumerate()
            .map(|(i, track)| -(cylinder(&y, i)[3] - track.start[3]))
            .sum();
        // the cylinders' exhausted gas together: its mean enthalpy at its mean burned fraction
        let (enthalpy_out, burned_out) = tracks
            .iter()
            .enumerate()
            .map(|(i, track)| {
                let c = cylinder(&y, i);
                (-(c[12] - track.start[12]), -(c[13] - track.start[13]))
            })
            .fold((0.0, 0.0), |(h, b), (dh, db)| (h + dh, b + db));
        let exhaust_temperature = mixed_temperature(
            &charge,
            exhausted,
            burned_out,
            enthalpy_out,
            s.exhaust.temperature,
        );
        let duration = clock(&y, t) - cycle_start;
        // the friction's peak pressure for the next cycle: this one's, the cylinders' mean
        if s.crankshaft.is_some_and(|d| d.friction.is_some()) {
            let mean = tracks.iter().map(|k| k.peak.0).sum::<f64>() / cylinders as f64;
            model.friction_peak.set(mean);
            end_valid = false;
        }
        results.push(EngineCycle {
            breather_mass,
            crankcase_mass_balance: if s.crankcase.is_some() {
                ((y[crank_at] - crankcase_start[0]) - (blown - breather_mass)).abs() / y[crank_at]
            } else {
                0.0
            },
            cycle,
            cylinders: summaries,
            manifold_pressure: (y[4] - manifold_start[2]) / duration,
            duration,
            end_speed: speed_of(&y, t),
            load_torque: (y[dyn_at + 3] - crankshaft_start[0]) / CYCLE,
            friction_torque: (y[dyn_at + 4] - crankshaft_start[1]) / CYCLE,
            manifold_pressure_range: range,
            exhaust_pressure: match s.exhaust_volume {
                None => s.exhaust.pressure,
                Some(_) => (y[exhaust_at + 4] - exhaust_start[2]) / duration,
            },
            tailpipe_mass,
            exhaust_temperature,
            exhaust_mass_balance: match s.exhaust_volume {
                None => 0.0,
                Some(_) => {
                    ((y[exhaust_at] - exhaust_start[0]) - (exhausted - tailpipe_mass)).abs()
                        / y[exhaust_at]
                }
            },
            solver: SolverCounts {
                evaluations: model.evaluations.get() - evaluations_at_start,
                ..solver
            },
            throttle_mass,
            manifold_mass_balance: if fixed {
                0.0
            } else {
                ((y[0] - manifold_start[0]) - (throttle_mass - drawn)).abs() / y[0]
            },
        });
        if done(&results) {
            break;
        }
    }
    Ok(results)
}

#[cfg(test)]
mod tests {
    use super::{parabola_vertex, Track};

    /// Regression: a peak sampled a rounding error before the cycle's start read 720° (the
    /// remainder of a tiny negative angle rounds up to the cycle); it reads 0.
    #[test]
    fn a_peak_at_the_cycle_start_reads_zero_not_720() {
        let mut track = Track::new(false);
        // ω·t − ζ = −2.2e-16 rad, whose remainder by 4π rounds to 4π
        track.sample(1.0, 2e5, 1.0, 1.0 + f64::EPSILON);
        assert_eq!(track.peak, (2e5, 0.0));
    }

    /// Three points of y = 3 − 2·(x − 0.4)², unevenly spaced: the vertex is (0.4, 3) whatever
    /// the spacing; three points on a line give the middle one.
    #[test]
    fn the_parabola_vertex_is_exact_for_a_parabola() {
        let y = |x: f64| 3.0 - 2.0 * (x - 0.4) * (x - 0.4);
        for (x0, x1, x2) in [(0.0, 0.5, 1.5), (0.3, 0.45, 0.5), (-2.0, 0.1, 0.41)] {
            let (x, v) = parabola_vertex((x0, y(x0)), (x1, y(x1)), (x2, y(x2)));
            assert!(
                (x - 0.4).abs() < 1e-12 && (v - 3.0).abs() < 1e-12,
                "{x} {v}"
            );
        }
        assert_eq!(
            parabola_vertex((0.0, 1.0), (1.0, 1.0), (2.0, 1.0)),
            (1.0, 1.0)
        );
    }
}
