//! # vengine-verify
//!
//! The analytic equations (`vengine-analytic`) against the rapier multibody model
//! (`vengine-multibody`, built from URDF by `vengine-urdf`), point by point: the check the
//! thesis made with MSC ADAMS (Ch. 4.4), extended to velocities, accelerations, the rod and the
//! inertia torque, and to a free crankshaft.
//!
//! ## What is compared, and when
//! Rapier's step (see `vengine_multibody::cranktrain`) gives positions at the end of a step,
//! velocities at its midpoint and the drive torque at its start; each is compared with the
//! analytic value at rapier's own crank angle at that instant:
//! - driven mode (crank at a prescribed ω(t) = ω₀ + α·t): piston position, velocity and
//!   acceleration (the central difference of rapier's midpoint velocities, at the step's
//!   start); rod centre-of-mass position and velocity; rod angle and angular velocity; the drive
//!   torque against J_crank·α − (inertia torque of every cylinder); the rod's force on the
//!   piston pin; and the force of the crankshaft on the block through its main bearings
//!   (rapier: −Σ (m_r·a_G + F_pin), the rods' accelerations from their velocities and the
//!   loop-closure forces, in the engine frame; analytic: the Newton–Euler crank-pin forces
//!   turned from each cylinder's bank into the engine frame and summed), relative to the largest
//!   sum of the cylinders' crank-pin force magnitudes, since a balanced layout's bearing force
//!   is near zero. Every cylinder is compared in its own bank's frame;
//! - free mode (crank under a constant torque T): rapier's θ(t) and ω(t) against the equation
//!   of motion J(θ)·θ″ + ½·J′(θ)·θ′² = T integrated by classical Runge–Kutta with a step far
//!   below rapier's; and the work–energy balance E(t) − E(0) = T·(θ(t) − θ(0)).
//!
//! ## Tolerances
//! Every quantity must agree within 1e-4 of its peak over the run, and positions (piston pin,
//! rod centre of mass) within 1e-7 of the stroke: the project's targets. They are not tuned to
//! the results: rapier's errors are first or second order in the crank angle per step, and the
//! default step (`STEPS_PER_REVOLUTION`) is chosen so the measured errors sit below the targets
//! with margin; the report states both.
#![deny(missing_docs)]

use std::f64::consts::PI;
use std::time::Instant;
use thiserror::Error;
use vengine_analytic::{Cranktrain, CylinderState};
use vengine_multibody::cranktrain::{CranktrainModel, CylinderStart, Drive, Sample};
use vengine_multibody::MultibodyError;

pub use vengine_analytic as analytic;
pub use vengine_multibody as multibody;
pub use vengine_urdf as urdf;

/// Default steps per crank revolution: 16 000, i.e. 3.9e-4 rad (0.0225°) per step, a 0.42 µs
/// step at 9000 rpm. Rapier's position error (the loop-closure gap) falls with the square of the
/// step: at 13 333 steps it measured 6.8e-8 of the stroke on the Table 4.1 mechanism, too close
/// to the 1e-7 target.
pub const STEPS_PER_REVOLUTION: usize = 16_000;

/// Doublings of the step count the automatic mode may make.
///
/// Rapier's constrained step is second order in positions (the loop closures are corrected
/// at every step) but first order in the dynamics: the position-correction momentum it carries
/// varies along the cycle, which shows in the drive torque and the free crank's motion. The
/// constant depends on the engine (rod ratio, mass distribution): for the thesis' mechanism
/// the default step leaves the torque an order of magnitude inside the target, for a
/// big-end-light rod at L/K = 2.5 only just. Halving the step halves a discretisation error;
/// an error in the equations does not shrink, so refining cannot make a wrong equation pass.
pub const MAX_REFINEMENTS: usize = 3;

/// Relative tolerance of every quantity against its peak.
pub const RELATIVE_TOLERANCE: f64 = 1e-4;

/// Tolerance of positions, as a fraction of the stroke.
pub const POSITION_TOLERANCE_OF_STROKE: f64 = 1e-7;

/// Why a verification could not run.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum VerifyError {
    /// A setting is unusable.
    #[error("{setting} = {value}: {reason}")]
    Setting {
        /// The setting (the [`Settings`] field's name).
        setting: &'static str,
        /// Its value.
        value: f64,
        /// Why.
        reason: String,
    },
    /// The rapier model does not match the analytic engine.
    #[error("the multibody model does not match the engine: {reason}")]
    Mismatch {
        /// Why.
        reason: String,
    },
    /// The rapier model failed.
    #[error(transparent)]
    Multibody(#[from] MultibodyError),
}

/// How to run a verification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Crank speed at the start (rev/min).
    pub rpm: f64,
    /// Crank acceleration in driven mode (rad/s²).
    pub alpha: f64,
    /// Revolutions to simulate in each mode.
    pub revolutions: f64,
    /// Steps per revolution (sets the time step from the speed). `None`: automatic — start at
    /// [`STEPS_PER_REVOLUTION`] and double, up to [`MAX_REFINEMENTS`] times, while any quantity
    /// misses its tolerance.
    pub steps_per_revolution: Option<usize>,
    /// Torque applied to the free crankshaft (N·m).
    pub free_torque: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            rpm: 9000.0,
            alpha: 0.0,
            revolutions: 2.0,
            steps_per_revolution: None,
            free_torque: 20.0,
        }
    }
}

/// One compared quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    /// Its name (`piston_x`, `drive_torque`, …).
    pub name: String,
    /// Largest absolute difference over the run, in the quantity's SI unit.
    pub max_abs_error: f64,
    /// That difference over the quantity's reference scale (its peak, or the stroke for
    /// positions).
    pub max_rel_error: f64,
    /// The reference scale.
    pub scale: f64,
    /// The relative tolerance.
    pub tolerance: f64,
}

impl Quantity {
    /// Whether it is within tolerance (a NaN never is).
    pub fn passed(&self) -> bool {
        self.max_rel_error <= self.tolerance
    }
}

/// The outcome of a verification.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Every compared quantity.
    pub quantities: Vec<Quantity>,
    /// Largest loop-closure gap in either run (m).
    pub closure_residual: f64,
    /// The time step used (s).
    pub time_step: f64,
    /// Steps in each run.
    pub steps: usize,
    /// Steps per revolution of every attempt, in order (the last is the one reported).
    pub attempts: Vec<usize>,
    /// Wall-clock time of both runs (s).
    pub run_time: f64,
}

impl Report {
    /// True when every quantity passed.
    pub fn passed(&self) -> bool {
        self.quantities.iter().all(Quantity::passed)
    }
}

#[derive(Default)]
struct Tracker {
    max_error: f64,
    peak: f64,
    /// Largest error since the last [`Tracker::take_step`].
    step_error: f64,
}

impl Tracker {
    fn add(&mut self, rapier: f64, analytic: f64) {
        let e = (rapier - analytic).abs();
        self.step_error = self.step_error.max(e);
        // NaN poisons the maximum on purpose.
        self.max_error = if e.is_nan() || self.max_error.is_nan() {
            f64::NAN
        } else {
            self.max_error.max(e)
        };
        self.peak = self.peak.max(analytic.abs());
    }

    /// A vector quantity: the error is the norm of the difference, the peak the largest norm.
    fn add_vector(&mut self, rapier: (f64, f64), analytic: (f64, f64)) {
        let e = (rapier.0 - analytic.0).hypot(rapier.1 - analytic.1);
        self.step_error = self.step_error.max(e);
        self.max_error = if e.is_nan() || self.max_error.is_nan() {
            f64::NAN
        } else {
            self.max_error.max(e)
        };
        self.peak = self.peak.max(analytic.0.hypot(analytic.1));
    }

    /// The largest error added since the previous call, and a fresh start.
    fn take_step(&mut self) -> f64 {
        std::mem::take(&mut self.step_error)
    }

    fn finish(&self, name: &str, scale: Option<f64>, tolerance: f64) -> Quantity {
        let scale = scale.unwrap_or(self.peak);
        Quantity {
            name: name.to_string(),
            max_abs_error: self.max_error,
            max_rel_error: self.max_error / scale,
            scale,
            tolerance,
        }
    }
}

fn starts(train: &Cranktrain, engine_angle: f64, omega: f64) -> Vec<CylinderStart> {
    staggered_starts(train, engine_angle, omega, engine_angle)
}

/// Positions at `engine_angle`, velocities at `velocity_angle` with speed `omega`.
fn staggered_starts(
    train: &Cranktrain,
    engine_angle: f64,
    omega: f64,
    velocity_angle: f64,
) -> Vec<CylinderStart> {
    (0..train.engine().cylinder_count())
        .map(|i| {
            let p = train
                .engine()
                .evaluate_cylinder(i, engine_angle, omega, 0.0);
            let v = train
                .engine()
                .evaluate_cylinder(i, velocity_angle, omega, 0.0);
            CylinderStart {
                rod_angle: p.rod_angle,
                rod_angular_velocity: v.rod_angular_velocity,
                pin_position: p.pin_position,
                pin_velocity: v.pin_velocity,
            }
        })
        .collect()
}

/// Steps run before t = 0 and not compared: the solver's start-up. Rapier's step imposes
/// the constraints at the step's start configuration and corrects the resulting position error
/// at the next step; until that correction is established (two or three steps) the first
/// velocities lag. Starting `LEAD_IN_STEPS` steps early puts the transient before the
/// comparison.
pub const LEAD_IN_STEPS: usize = 32;

/// Starts a run `LEAD_IN_STEPS` steps before engine angle 0 on the prescribed motion
/// θ(t) = ω₀·t + ½·α·t², positions at that angle and velocities at t − Δt/2 (symplectic Euler
/// keeps its velocities at half steps), then steps through the lead-in. Returns the drive for
/// the rest of the run (its time origin is the start of the lead-in).
fn start_run(
    train: &Cranktrain,
    model: &mut CranktrainModel,
    omega0: f64,
    alpha: f64,
    torque: Option<f64>,
    dt: f64,
) -> Result<Drive, VerifyError> {
    let phi = train.engine().mechanism().obliquity_tdc();
    let t_start = -(LEAD_IN_STEPS as f64) * dt;
    let at = |t: f64| (omega0 * t + 0.5 * alpha * t * t, omega0 + alpha * t);
    let (theta, _) = at(t_start);
    let (theta_v, omega_v) = at(t_start - 0.5 * dt);
    model.set_state(
        phi + theta,
        omega_v,
        &staggered_starts(train, theta, omega_v, theta_v),
    )?;
    let drive = match torque {
        Some(torque) => Drive::Torque { torque },
        None => Drive::Speed {
            initial_speed: omega0 + alpha * t_start,
            acceleration: alpha,
        },
    };
    model.run(drive, dt, LEAD_IN_STEPS, |_| {})?;
    Ok(drive)
}

/// Checks that the rapier model has the analytic engine's geometry (closure residual of the
/// analytic configuration, pin positions).
fn check_match(train: &Cranktrain, model: &mut CranktrainModel) -> Result<(), VerifyError> {
    let n = train.engine().cylinder_count();
    if model.cylinder_count() != n {
        return Err(VerifyError::Mismatch {
            reason: format!(
                "the model has {} cylinders, the engine {n}",
                model.cylinder_count()
            ),
        });
    }
    for (i, (model_bank, placement)) in model
        .bank_angles()
        .iter()
        .zip(train.engine().placements())
        .enumerate()
    {
        let d = (model_bank - placement.bank_angle).rem_euclid(2.0 * PI);
        if d.min(2.0 * PI - d) > 1e-9 {
            return Err(VerifyError::Mismatch {
                reason: format!(
                    "cylinder {}'s slider is at bank angle {:.6}°, the engine's at {:.6}°",
                    i + 1,
                    model_bank.to_degrees(),
                    placement.bank_angle.to_degrees()
                ),
            });
        }
    }
    let m = train.engine().mechanism();
    for angle in [0.0, 1.0, 2.5] {
        let psi = m.crank_angle(angle);
        model.set_state(psi, 0.0, &starts(train, angle, 0.0))?;
        let gap = model.model().closure_residual();
        if gap.is_nan() || gap > 1e-9 * m.stroke() {
            return Err(VerifyError::Mismatch {
                reason: format!(
                    "put in the analytic configuration at engine angle {angle} rad, its loop closures gap by {gap:e} m (wrong crank radius, rod length, offset or phasing?)"
                ),
            });
        }
    }
    Ok(())
}

/// The two runs of a verification.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// The crank at a prescribed speed ω(t) = ω₀ + α·t.
    Driven,
    /// The crank free under a constant torque.
    Free,
}

/// One compared step, as [`verify_observed`] reports it.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// Which run.
    pub phase: Phase,
    /// Steps per revolution of the attempt this step belongs to (an automatic refinement
    /// starts a new attempt; only the last attempt is the reported one).
    pub per_revolution: usize,
    /// Time since the start of the compared run, after the lead-in (s).
    pub time: f64,
    /// Rapier's engine angle θ at the end of the step (rad).
    pub engine_angle: f64,
    /// The engine angle the analytic side is at: θ itself when driven, the reference
    /// integration of the equation of motion when free (rad).
    pub analytic_engine_angle: f64,
    /// Rapier's bodies after the step.
    pub sample: &'a Sample,
    /// This step's absolute error of each compared quantity (the largest over the cylinders),
    /// named as in [`Report::quantities`], in the quantity's own unit.
    pub errors: &'a [(&'static str, f64)],
}

/// Runs both modes and compares. `model` must have the engine's geometry and masses.
pub fn verify(
    train: &Cranktrain,
    model: &mut CranktrainModel,
    settings: &Settings,
) -> Result<Report, VerifyError> {
    verify_observed(train, model, settings, &mut |_| {})
}

/// [`verify`], calling `observer` after every compared step of every attempt: for reviewing a
/// run (the `vengine verify --rrd` recording).
pub fn verify_observed(
    train: &Cranktrain,
    model: &mut CranktrainModel,
    settings: &Settings,
    observer: &mut dyn FnMut(&Observation<'_>),
) -> Result<Report, VerifyError> {
    let bad = |setting: &'static str, value: f64, reason: &str| VerifyError::Setting {
        setting,
        value,
        reason: reason.to_string(),
    };
    if !(settings.rpm.is_finite() && settings.rpm > 0.0) {
        return Err(bad("rpm", settings.rpm, "must be a positive speed"));
    }
    if !settings.alpha.is_finite() {
        return Err(bad("alpha", settings.alpha, "must be finite"));
    }
    if !(settings.revolutions.is_finite()
        && settings.revolutions > 0.0
        && settings.revolutions <= 1000.0)
    {
        return Err(bad(
            "revolutions",
            settings.revolutions,
            "must be in (0, 1000]",
        ));
    }
    if let Some(steps) = settings.steps_per_revolution {
        if !(100..=10_000_000).contains(&steps) {
            return Err(bad(
                "steps_per_revolution",
                steps as f64,
                "must be between 100 and 10 000 000",
            ));
        }
    }
    if !settings.free_torque.is_finite() {
        return Err(bad("free_torque", settings.free_torque, "must be finite"));
    }
    check_match(train, model)?;
    let started = Instant::now();
    let mut attempts = Vec::new();
    let mut per_revolution = settings
        .steps_per_revolution
        .unwrap_or(STEPS_PER_REVOLUTION);
    loop {
        attempts.push(per_revolution);
        let mut report = run_once(train, model, settings, per_revolution, observer)?;
        let again = settings.steps_per_revolution.is_none()
            && !report.passed()
            && attempts.len() <= MAX_REFINEMENTS;
        if !again {
            report.attempts = attempts;
            report.run_time = started.elapsed().as_secs_f64();
            return Ok(report);
        }
        per_revolution *= 2;
    }
}

/// One pair of runs (driven, free) at `per_revolution` steps per revolution.
fn run_once(
    train: &Cranktrain,
    model: &mut CranktrainModel,
    settings: &Settings,
    per_revolution: usize,
    observer: &mut dyn FnMut(&Observation<'_>),
) -> Result<Report, VerifyError> {
    let omega0 = settings.rpm * PI / 30.0;
    let dt = 2.0 * PI / omega0 / per_revolution as f64;
    let steps = (settings.revolutions * per_revolution as f64).round() as usize;
    let engine = train.engine();
    let mech = engine.mechanism();
    let phi = mech.obliquity_tdc();
    let stroke = mech.stroke();
    let n = engine.cylinder_count();
    let masses = *train.cylinder().masses();

    // ---- Driven mode ----
    let alpha = settings.alpha;
    let drive = start_run(train, model, omega0, alpha, None, dt)?;
    let lead = LEAD_IN_STEPS as f64 * dt;
    let mut piston_x = Tracker::default();
    let mut piston_v = Tracker::default();
    let mut piston_a = Tracker::default();
    let mut cg_x = Tracker::default();
    let mut cg_y = Tracker::default();
    let mut cg_vx = Tracker::default();
    let mut cg_vy = Tracker::default();
    let mut rod_angle = Tracker::default();
    let mut rod_omega = Tracker::default();
    let mut torque = Tracker::default();
    let mut pin_force = Tracker::default();
    let mut bearing_force = Tracker::default();
    // its scale: the largest sum of the cylinders' crank-pin force magnitudes (a balanced
    // layout's bearing force is near zero, its own peak no scale at all)
    let mut bearing_scale: f64 = 0.0;
    let mut crank_angle = Tracker::default();
    let mut residual: f64 = 0.0;
    let mut prev_theta = 0.0; // engine angle at the start of the step
    let mut prev_v: Option<Vec<f64>> = None;
    let mut states = vec![CylinderState::default(); n];
    let mut mid = vec![CylinderState::default(); n];
    let mut start = vec![CylinderState::default(); n];
    model.run(drive, dt, steps, |s: &Sample| {
        let t1 = s.time - lead;
        let t0 = t1 - dt;
        let theta1 = s.crank_angle - phi;
        let omega_end = omega0 + alpha * t1;
        let omega_mid = omega0 + alpha * (t1 - 0.5 * dt);
        let omega_start = omega0 + alpha * t0;
        engine.evaluate_all(theta1, omega_end, alpha, &mut states);
        engine.evaluate_all(0.5 * (prev_theta + theta1), omega_mid, alpha, &mut mid);
        engine.evaluate_all(prev_theta, omega_start, alpha, &mut start);
        crank_angle.add(theta1, omega0 * t1 + 0.5 * alpha * t1 * t1);
        let mut bearing = (0.0, 0.0);
        let mut bearing_sum = 0.0;
        for c in 0..n {
            let (p, r) = (&s.pistons[c], &s.rods[c]);
            piston_x.add(p.position, states[c].pin_position);
            cg_x.add(r.cg_x, states[c].rod_cg_x);
            cg_y.add(r.cg_y, states[c].rod_cg_y);
            rod_angle.add(r.angle, states[c].rod_angle);
            piston_v.add(p.velocity, mid[c].pin_velocity);
            cg_vx.add(r.cg_vx, mid[c].rod_cg_vx);
            cg_vy.add(r.cg_vy, mid[c].rod_cg_vy);
            rod_omega.add(r.angular_velocity, mid[c].rod_angular_velocity);
            if let Some(prev) = &prev_v {
                piston_a.add((p.velocity - prev[c]) / dt, start[c].pin_acceleration);
            }
            // Newton–Euler pin force (no gas) at the step's start, like the drive torque.
            let loads = train.cylinder().loads(&start[c], 0.0);
            pin_force.add_vector(
                (p.pin_force_x, p.pin_force_y),
                (loads.rod_on_piston_x, loads.rod_on_piston_y),
            );
            // the rod's force on the crank pin, turned from the cylinder's bank into the
            // engine frame: what the main bearings pass to the block
            let (sb, cb) = engine.placements()[c].bank_angle.sin_cos();
            let (fx, fy) = (loads.rod_on_crank_pin_x, loads.rod_on_crank_pin_y);
            bearing_sum += fx.hypot(fy);
            bearing.0 += fx * cb + fy * sb;
            bearing.1 += -fx * sb + fy * cb;
        }
        if let Some(rapier) = s.main_bearing_force {
            bearing_force.add_vector(rapier, bearing);
            bearing_scale = bearing_scale.max(bearing_sum);
        }
        if let Some(t) = s.drive_torque {
            let needed = masses.crankshaft_inertia * alpha
                - train.inertia_torque(prev_theta, omega_start, alpha);
            torque.add(t, needed);
        }
        residual = residual.max(s.closure_residual);
        prev_v = Some(s.pistons.iter().map(|p| p.velocity).collect());
        prev_theta = theta1;
        let errors = [
            ("piston_x", piston_x.take_step()),
            ("piston_v", piston_v.take_step()),
            ("piston_a", piston_a.take_step()),
            ("rod_cg_x", cg_x.take_step()),
            ("rod_cg_y", cg_y.take_step()),
            ("rod_cg_vx", cg_vx.take_step()),
            ("rod_cg_vy", cg_vy.take_step()),
            ("rod_angle", rod_angle.take_step()),
            ("rod_omega", rod_omega.take_step()),
            ("drive_torque", torque.take_step()),
            ("pin_force", pin_force.take_step()),
            ("main_bearing_force", bearing_force.take_step()),
            ("driven_crank_angle", crank_angle.take_step()),
        ];
        observer(&Observation {
            phase: Phase::Driven,
            per_revolution,
            time: t1,
            engine_angle: theta1,
            analytic_engine_angle: theta1,
            sample: s,
            errors: &errors,
        });
    })?;

    // ---- Free mode ----
    let applied = settings.free_torque;
    let drive = start_run(train, model, omega0, 0.0, Some(applied), dt)?;
    let mut free_theta = Tracker::default();
    let mut free_omega = Tracker::default();
    let mut energy = Tracker::default();
    // Reference: RK4 on (θ, ω) with 16 substeps per rapier step, from the lead-in's start.
    let sub = 16;
    let h = dt / sub as f64;
    let f = |theta: f64, omega: f64| train.acceleration(theta, omega, applied);
    let advance = |y: &mut (f64, f64), count: usize| {
        for _ in 0..count {
            let (th, om) = *y;
            let k1 = (om, f(th, om));
            let k2 = (
                om + 0.5 * h * k1.1,
                f(th + 0.5 * h * k1.0, om + 0.5 * h * k1.1),
            );
            let k3 = (
                om + 0.5 * h * k2.1,
                f(th + 0.5 * h * k2.0, om + 0.5 * h * k2.1),
            );
            let k4 = (om + h * k3.1, f(th + h * k3.0, om + h * k3.1));
            y.0 += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            y.1 += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        }
    };
    // Rapier's state at the lead-in's start is θ = −ω₀·lead with ω₀ at its half step before;
    // the reference starts from the same θ with ω taken to the same instant by a half Euler
    // step (error O(Δt²)), and is advanced through the lead-in too.
    // rapier's ω₀ belongs to half a step before its θ: bring it to the same instant.
    let theta_start = -omega0 * lead;
    let mut y = (theta_start, omega0 + 0.5 * dt * f(theta_start, omega0));
    advance(&mut y, sub * LEAD_IN_STEPS);
    let mut last_theta = 0.0;
    model.run(drive, dt, steps, |s: &Sample| {
        advance(&mut y, sub / 2);
        let omega_mid = y.1;
        advance(&mut y, sub - sub / 2);
        let theta = s.crank_angle - phi;
        free_theta.add(theta, y.0);
        free_omega.add(s.crank_speed, omega_mid);
        // Kinetic energy of rapier's bodies (midpoint velocities) against ½·J(θ)·ω² at the
        // midpoint angle with rapier's crank speed: a check of the reduced inertia J(θ).
        let mid_theta = 0.5 * (theta + last_theta);
        last_theta = theta;
        let j = train.reduced_inertia(mid_theta).inertia;
        energy.add(s.kinetic_energy, 0.5 * j * s.crank_speed * s.crank_speed);
        residual = residual.max(s.closure_residual);
        let errors = [
            ("free_crank_angle", free_theta.take_step()),
            ("free_crank_speed", free_omega.take_step()),
            ("kinetic_energy", energy.take_step()),
        ];
        observer(&Observation {
            phase: Phase::Free,
            per_revolution,
            time: s.time - lead,
            engine_angle: theta,
            analytic_engine_angle: y.0,
            sample: s,
            errors: &errors,
        });
    })?;

    let tol = RELATIVE_TOLERANCE;
    let pos = Some(stroke);
    let ptol = POSITION_TOLERANCE_OF_STROKE;
    let quantities = vec![
        piston_x.finish("piston_x", pos, ptol),
        piston_v.finish("piston_v", None, tol),
        piston_a.finish("piston_a", None, tol),
        cg_x.finish("rod_cg_x", pos, ptol),
        cg_y.finish("rod_cg_y", pos, ptol),
        cg_vx.finish("rod_cg_vx", None, tol),
        cg_vy.finish("rod_cg_vy", None, tol),
        rod_angle.finish("rod_angle", None, tol),
        rod_omega.finish("rod_omega", None, tol),
        torque.finish("drive_torque", None, tol),
        pin_force.finish("pin_force", None, tol),
        bearing_force.finish("main_bearing_force", Some(bearing_scale), tol),
        crank_angle.finish("driven_crank_angle", None, tol),
        free_theta.finish("free_crank_angle", None, tol),
        free_omega.finish("free_crank_speed", None, tol),
        energy.finish("kinetic_energy", None, tol),
    ];
    Ok(Report {
        quantities,
        closure_residual: residual,
        time_step: dt,
        steps,
        attempts: vec![per_revolution],
        run_time: 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A comparison that meets a NaN anywhere fails, whatever came before or after it; a
    /// finite one reports its largest difference over the reference's peak.
    #[test]
    fn a_nan_anywhere_fails_the_quantity() {
        for vector in [false, true] {
            let add = |t: &mut Tracker, rapier: f64, analytic: f64| {
                if vector {
                    t.add_vector((rapier, 0.0), (analytic, 0.0));
                } else {
                    t.add(rapier, analytic);
                }
            };
            // the NaN after finite differences, and before them
            let mut late = Tracker::default();
            add(&mut late, 1.0, 1.5);
            add(&mut late, f64::NAN, 2.0);
            let mut early = Tracker::default();
            add(&mut early, f64::NAN, 2.0);
            add(&mut early, 1.0, 1.5);
            for t in [late, early] {
                let q = t.finish("x", None, 1.0);
                assert!(q.max_abs_error.is_nan() && !q.passed(), "{vector}: {q:?}");
            }
            // finite: 0.5 off a peak of 2, against tolerances either side of 0.25
            let mut t = Tracker::default();
            add(&mut t, 1.0, 1.5);
            add(&mut t, -2.0, -2.0);
            let q = t.finish("x", None, 0.25);
            assert_eq!(
                (q.max_abs_error, q.scale, q.max_rel_error),
                (0.5, 2.0, 0.25)
            );
            assert!(q.passed());
            assert!(!t.finish("x", None, 0.2499).passed());
            assert_eq!(t.finish("x", Some(5.0), 0.1).max_rel_error, 0.1);
        }
    }
}
