//! The cranktrain in a rapier [`Model`]: its parts, its two simulation modes and its record.
//!
//! ## Roles (the naming convention of `vengine-urdf`)
//! For cylinders 1..=n: a link `crankshaft` on a revolute/continuous joint `crank` to the fixed
//! root; links `rod_<i>` on joints `big_end_<i>` to the crankshaft; links `piston_<i>` on
//! prismatic joints `slider_<i>` to the root; loop closures `small_end_<i>` joining `rod_<i>`
//! (first frame, the small-end centre) to `piston_<i>` (second frame, the pin centre).
//!
//! World frame (the engine frame): origin at the crank centre, z along the crankshaft. Crank
//! and big-end axes must be parallel to z, the sliders normal to it. Each cylinder's bank is the
//! direction of its slider that points from the crank centre towards its piston (its head), at
//! the clockwise angle β from the world's +y; everything recorded for a cylinder is in its own
//! frame (the thesis' frame turned by β: y along the bank, x across), so a V or flat engine's
//! cylinders each compare with the one-cylinder equations. The crank arm angle ψ of cylinder 1
//! is measured in its frame from its axis, clockwise seen from +z (the thesis' positive
//! direction), whatever the joints' own zero and sign.
//!
//! ## How rapier is used, and why
//! The step is rapier's soft-constraint solver reduced to one substep, one biased
//! Gauss–Seidel pass and no unbiased "stabilization" pass (`num_solver_iterations = 1`,
//! `num_internal_pgs_iterations = 1`, `num_internal_stabilization_iterations = 0`). The
//! stabilization pass re-projects velocities after the position update and mixes its
//! correction impulses into the joint impulses; without it the step is symplectic Euler with
//! velocity-level constraints, whose meaning is clean and measured here:
//! - positions after a step are those at its end, t_{n+1};
//! - generalized velocities after a step are (q_{n+1} − q_n)/Δt: central differences at the
//!   midpoint t_{n+½} (second order). Rapier refreshes a body's Cartesian velocity from them
//!   only at the start of the next step, so after a step `RigidBody::linvel` holds the previous
//!   step's; the rods' Cartesian velocities recorded here are therefore the central
//!   differences of their positions over the step, also at t_{n+½};
//! - the drive motor's impulse over a step, divided by Δt, is the drive torque at the step's
//!   start configuration t_n.
//!
//! The crank is driven at a prescribed speed by a motor-only impulse joint in parallel with
//! the crank joint (rapier's multibody joint motors write no impulse back), its target speed
//! set each step to ω(t_{n+½}) so the crank angle integrates exactly for a constant
//! acceleration. Loop closures impose only the two translation rows normal to the hinge.

use crate::error::MultibodyError;
use crate::model::{JointKind, LinkId, Model};
use rapier3d_f64::na::{Isometry3, Vector3};
use rapier3d_f64::prelude::*;

/// How the crankshaft moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    /// Prescribed motion: ω(t) = `initial_speed` + `acceleration`·t (rad/s, rad/s²); the drive
    /// torque is read back.
    Speed {
        /// ω at t = 0 (rad/s).
        initial_speed: f64,
        /// α, constant (rad/s²).
        acceleration: f64,
    },
    /// Free crankshaft under a constant applied torque (N·m, positive with rotation).
    Torque {
        /// The applied torque (N·m).
        torque: f64,
    },
}

/// One piston after a step, in its cylinder's frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PistonSample {
    /// Piston-pin distance from the crank centre along the cylinder, x_pin (m), at t_{n+1}.
    pub position: f64,
    /// Its velocity (m/s), at t_{n+½}.
    pub velocity: f64,
    /// Force of the rod on the piston at the pin, across the cylinder (its x) (N), at t_n: the
    /// loop closure's impulse over the step divided by Δt.
    pub pin_force_x: f64,
    /// The same, along the cylinder (its y) (N).
    pub pin_force_y: f64,
}

/// One rod after a step, in its cylinder's frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RodSample {
    /// Centre of mass, x (m), at t_{n+1}.
    pub cg_x: f64,
    /// Centre of mass, y (m), at t_{n+1}.
    pub cg_y: f64,
    /// Centre-of-mass velocity, x (m/s), at t_{n+½}.
    pub cg_vx: f64,
    /// Centre-of-mass velocity, y (m/s), at t_{n+½}.
    pub cg_vy: f64,
    /// Rod angle τ from the cylinder axis, clockwise positive (rad), at t_{n+1}.
    pub angle: f64,
    /// Rod angular velocity, clockwise positive (rad/s), at t_{n+½}.
    pub angular_velocity: f64,
}

/// The whole cranktrain after one step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Sample {
    /// Time at the end of the step, t_{n+1} (s).
    pub time: f64,
    /// Crank arm angle ψ of cylinder 1 (rad, unwrapped), at t_{n+1}.
    pub crank_angle: f64,
    /// Crankshaft speed (rad/s), at t_{n+½}.
    pub crank_speed: f64,
    /// Drive torque on the crankshaft, positive with rotation (N·m), at t_n; `None` in
    /// torque mode.
    pub drive_torque: Option<f64>,
    /// Every piston, by cylinder.
    pub pistons: Vec<PistonSample>,
    /// Every rod, by cylinder.
    pub rods: Vec<RodSample>,
    /// Largest loop-closure gap (m), at t_{n+1}.
    pub closure_residual: f64,
    /// Kinetic energy of every moving link (J), from each link's motion over the step
    /// (planar: its centre of mass's translation and its rotation about z), at t_{n+½}.
    pub kinetic_energy: f64,
    /// Force of the crankshaft on the block through its main bearings, world (x, y) (N), at
    /// the step's start t_n: Σ −(m_r·a_G + F_pin) over the cylinders, each rod's
    /// centre-of-mass acceleration a_G from its velocities over this step and the previous
    /// one (central, at t_n) and F_pin the loop closure's force on the piston (the crankshaft's
    /// own centre of mass is on its axis). `None` for a run's first step (no previous one).
    pub main_bearing_force: Option<(f64, f64)>,
}

/// The state of one cylinder to start a run from (positions and velocities in the world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderStart {
    /// Rod angle τ, clockwise positive (rad).
    pub rod_angle: f64,
    /// Rod angular velocity (rad/s).
    pub rod_angular_velocity: f64,
    /// Piston-pin position x_pin (m).
    pub pin_position: f64,
    /// Piston-pin velocity (m/s).
    pub pin_velocity: f64,
}

#[derive(Debug, Clone)]
struct Cylinder {
    closure: ImpulseJointHandle,
    rod: LinkId,
    piston: LinkId,
    big_end: String,
    slider: String,
    /// big-end and small-end centres in the rod's frame
    big_end_local: Vector3<f64>,
    small_end_local: Vector3<f64>,
    pin_local: Vector3<f64>,
    /// joint coordinate → world: τ = rod_angle_zero + crank_sign·q_crank + big_end_sign·q
    rod_angle_zero: f64,
    big_end_sign: f64,
    /// x_pin = pin_zero + slider_sign·q
    pin_zero: f64,
    slider_sign: f64,
    /// bank angle β (clockwise from world +y) and its sine and cosine
    bank: f64,
    bank_sin: f64,
    bank_cos: f64,
}

impl Cylinder {
    /// A world (x, y) vector in this cylinder's frame.
    fn to_bank(&self, v: Vector3<f64>) -> (f64, f64) {
        (
            v.x * self.bank_cos - v.y * self.bank_sin,
            v.x * self.bank_sin + v.y * self.bank_cos,
        )
    }
}

/// A rapier cranktrain ready to run.
#[derive(Debug)]
pub struct CranktrainModel {
    model: Model,
    crankshaft: LinkId,
    crank_joint: String,
    crank_sign: f64,
    crank_angle_zero: f64,
    cylinders: Vec<Cylinder>,
    drive: Option<ImpulseJointHandle>,
    time: f64,
}

fn world_axis(model: &Model, joint: &str) -> Result<Vector3<f64>, MultibodyError> {
    let info = model
        .joint(joint)
        .ok_or_else(|| MultibodyError::NotACranktrain {
            reason: format!("it has no joint named {joint}"),
        })?;
    let parent_pose = model.body(info.parent).position();
    let axis = parent_pose.transform_vector(info.frame1.rotation * Vector::X);
    Ok(Vector3::new(axis.x, axis.y, axis.z))
}

fn sign_along(axis: Vector3<f64>, along: Vector3<f64>, joint: &str) -> Result<f64, MultibodyError> {
    let d = axis.dot(&along);
    if (d.abs() - 1.0).abs() > 1e-9 {
        return Err(MultibodyError::NotACranktrain {
            reason: format!(
                "joint {joint} axis ({:.4}, {:.4}, {:.4}) must be parallel to ({}, {}, {})",
                axis.x, axis.y, axis.z, along.x, along.y, along.z
            ),
        });
    }
    Ok(d.signum())
}

fn point_world(model: &Model, link: LinkId, local: &Vector3<f64>) -> Vector3<f64> {
    let p = model
        .body(link)
        .position()
        .transform_point(Vector::new(local.x, local.y, local.z));
    Vector3::new(p.x, p.y, p.z)
}

/// Clockwise angle of `v` from +y (rad), in (−π, π].
fn clockwise_from_y(v: Vector3<f64>) -> f64 {
    v.x.atan2(v.y)
}

impl CranktrainModel {
    /// Finds the cranktrain's parts in `model` (see the module's naming convention) and
    /// prepares the solver settings. Every joint must be at zero (as built).
    pub fn from_model(mut model: Model) -> Result<Self, MultibodyError> {
        let not = |reason: String| MultibodyError::NotACranktrain { reason };
        let link = |model: &Model, name: &str| {
            model
                .link(name)
                .ok_or_else(|| not(format!("it has no link named {name}")))
        };
        let crankshaft = link(&model, "crankshaft")?;
        let crank = model
            .joint("crank")
            .ok_or_else(|| not("it has no joint named crank".into()))?
            .clone();
        if crank.child != crankshaft
            || !matches!(crank.kind, JointKind::Continuous | JointKind::Revolute)
        {
            return Err(not("joint crank must turn link crankshaft".into()));
        }
        let z = Vector3::z();
        // ψ grows clockwise seen from +z, i.e. about −z.
        let crank_sign = -sign_along(world_axis(&model, "crank")?, z, "crank")?;

        let mut cylinders = Vec::new();
        let mut slider_axes = Vec::new();
        for i in 1.. {
            let rod_name = format!("rod_{i}");
            if model.link(&rod_name).is_none() {
                break;
            }
            let rod = link(&model, &rod_name)?;
            let piston = link(&model, &format!("piston_{i}"))?;
            let big_end = format!("big_end_{i}");
            let slider = format!("slider_{i}");
            let b = model
                .joint(&big_end)
                .ok_or_else(|| not(format!("it has no joint named {big_end}")))?
                .clone();
            if b.parent != crankshaft
                || b.child != rod
                || !matches!(b.kind, JointKind::Continuous | JointKind::Revolute)
            {
                return Err(not(format!(
                    "joint {big_end} must hinge {rod_name} on the crankshaft"
                )));
            }
            let s = model
                .joint(&slider)
                .ok_or_else(|| not(format!("it has no joint named {slider}")))?
                .clone();
            if s.child != piston
                || s.kind != JointKind::Prismatic
                || !model.body(s.parent).is_fixed()
            {
                return Err(not(format!(
                    "joint {slider} must slide piston_{i} on the fixed root"
                )));
            }
            let closure_name = format!("small_end_{i}");
            let closure = model
                .closures()
                .iter()
                .find(|c| c.name == closure_name)
                .ok_or_else(|| not(format!("it has no loop closure named {closure_name}")))?
                .clone();
            if closure.link1 != rod || closure.link2 != piston {
                return Err(not(format!(
                    "loop closure {closure_name} must join {rod_name} (first) to piston_{i} (second)"
                )));
            }
            let big_end_sign = -sign_along(world_axis(&model, &big_end)?, z, &big_end)?;
            let slider_axis = world_axis(&model, &slider)?;
            if slider_axis.dot(&z).abs() > 1e-9 {
                return Err(not(format!(
                    "joint {slider} axis ({:.4}, {:.4}, {:.4}) must be normal to the crank axis z",
                    slider_axis.x, slider_axis.y, slider_axis.z
                )));
            }
            // The big-end centre is the joint frame's origin on the rod.
            let f2 = b.frame2.translation;
            let big_end_local = Vector3::new(f2.x, f2.y, f2.z);
            let small_end_local: Vector3<f64> = closure.frame1.translation.vector;
            let pin_local: Vector3<f64> = closure.frame2.translation.vector;
            cylinders.push(Cylinder {
                closure: closure.handle,
                rod,
                piston,
                big_end,
                slider,
                big_end_local,
                small_end_local,
                pin_local,
                rod_angle_zero: 0.0,
                big_end_sign,
                pin_zero: 0.0,
                slider_sign: 1.0,
                bank: 0.0,
                bank_sin: 0.0,
                bank_cos: 1.0,
            });
            slider_axes.push(slider_axis);
        }
        if cylinders.is_empty() {
            return Err(not("it has no rod_1".into()));
        }
        // Measure the zero configuration (all joints at 0, as built): each bank points along
        // its slider from the crank centre towards the piston pin, or, when the zero
        // configuration leaves the pin level with the crank centre (a slider whose coordinate
        // is the pin's distance from it), towards the rod's small end.
        for (c, axis) in cylinders.iter_mut().zip(&slider_axes) {
            let planar = |p: Vector3<f64>| axis.dot(&Vector3::new(p.x, p.y, 0.0));
            let pin = planar(point_world(&model, c.piston, &c.pin_local));
            let small_end = planar(point_world(&model, c.rod, &c.small_end_local));
            let along = if pin.abs() > 1e-9 { pin } else { small_end };
            if along.abs() <= 1e-9 {
                return Err(not(format!(
                    "{}: at zero joint positions neither the piston pin nor the rod's small end \
                     is off the crank centre along the slider, so the cylinder's head side is \
                     unknown",
                    c.slider
                )));
            }
            let head = axis * along.signum();
            c.slider_sign = along.signum();
            c.bank = clockwise_from_y(head);
            (c.bank_sin, c.bank_cos) = c.bank.sin_cos();
        }
        let pin1 = point_world(&model, cylinders[0].rod, &cylinders[0].big_end_local);
        let crank_angle_zero = clockwise_from_y(pin1) - cylinders[0].bank;
        for c in &mut cylinders {
            let a = point_world(&model, c.rod, &c.big_end_local);
            let b = point_world(&model, c.rod, &c.small_end_local);
            c.rod_angle_zero = clockwise_from_y(b - a) - c.bank;
            c.pin_zero = c.to_bank(point_world(&model, c.piston, &c.pin_local)).1;
        }

        model.world.integration_parameters.dt = 1e-6;

        Ok(Self {
            crankshaft,
            crank_joint: crank.name.clone(),
            crank_sign,
            crank_angle_zero,
            cylinders,
            model,
            drive: None,
            time: 0.0,
        })
    }

    /// Number of cylinders.
    pub fn cylinder_count(&self) -> usize {
        self.cylinders.len()
    }

    /// Bank angle β of every cylinder (rad, clockwise from the world's +y), as the model's
    /// sliders place them.
    pub fn bank_angles(&self) -> Vec<f64> {
        self.cylinders.iter().map(|c| c.bank).collect()
    }

    /// The underlying model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Crank arm angle ψ of cylinder 1 (rad) as seen in the world.
    pub fn crank_angle(&self) -> Result<f64, MultibodyError> {
        Ok(self.crank_angle_zero
            + self.crank_sign * self.model.joint_position(&self.crank_joint)?)
    }

    /// Puts the cranktrain in a state: ψ of cylinder 1 (rad), crank speed (rad/s), and each
    /// cylinder's rod and piston. Time restarts at zero.
    pub fn set_state(
        &mut self,
        crank_angle: f64,
        crank_speed: f64,
        cylinders: &[CylinderStart],
    ) -> Result<(), MultibodyError> {
        if cylinders.len() != self.cylinders.len() {
            return Err(MultibodyError::Setting {
                setting: "initial state",
                reason: format!(
                    "gives {} cylinders, the model has {}",
                    cylinders.len(),
                    self.cylinders.len()
                ),
            });
        }
        let qc = (crank_angle - self.crank_angle_zero) * self.crank_sign;
        let qcd = crank_speed * self.crank_sign;
        let mut states: Vec<(String, f64, f64)> = vec![(self.crank_joint.clone(), qc, qcd)];
        for (c, start) in self.cylinders.iter().zip(cylinders) {
            // τ = τ0 + ψ-part + big-end part; both turn about z.
            let relative =
                start.rod_angle - c.rod_angle_zero - (crank_angle - self.crank_angle_zero);
            let relative_rate = start.rod_angular_velocity - crank_speed;
            states.push((
                c.big_end.clone(),
                relative * c.big_end_sign,
                relative_rate * c.big_end_sign,
            ));
            states.push((
                c.slider.clone(),
                (start.pin_position - c.pin_zero) * c.slider_sign,
                start.pin_velocity * c.slider_sign,
            ));
        }
        let refs: Vec<(&str, f64, f64)> = states
            .iter()
            .map(|(n, q, v)| (n.as_str(), *q, *v))
            .collect();
        self.model.set_joint_states(&refs)?;
        self.time = 0.0;
        Ok(())
    }

    fn ensure_drive(&mut self) -> ImpulseJointHandle {
        if let Some(h) = self.drive {
            return h;
        }
        let info = self
            .model
            .joint(&self.crank_joint)
            .expect("checked")
            .clone();
        let joint = GenericJointBuilder::new(JointAxesMask::empty())
            .local_frame1(info.frame1)
            .local_frame2(info.frame2)
            .motor_velocity(JointAxis::AngX, 0.0, 1.0e12)
            .motor_max_force(JointAxis::AngX, f64::MAX)
            .build();
        let h = self.model.world.insert_impulse_joint(
            self.model.body_handle(info.parent),
            self.model.body_handle(self.crankshaft),
            joint,
        );
        self.drive = Some(h);
        h
    }

    /// Runs `steps` steps of `time_step` seconds under `drive`, calling `record` after each.
    pub fn run(
        &mut self,
        drive: Drive,
        time_step: f64,
        steps: usize,
        mut record: impl FnMut(&Sample),
    ) -> Result<(), MultibodyError> {
        if !(time_step.is_finite() && time_step > 0.0) {
            return Err(MultibodyError::Setting {
                setting: "time_step",
                reason: format!("{time_step} s must be a positive number"),
            });
        }
        self.model.world.integration_parameters.dt = time_step;
        let crank_handle = self.model.body_handle(self.crankshaft);
        // A torque applied by an earlier free run persists on the body in rapier: clear it.
        self.model.world.bodies[crank_handle].reset_torques(true);
        let drive_handle = match drive {
            Drive::Speed { .. } => Some(self.ensure_drive()),
            Drive::Torque { .. } => {
                if let Some(h) = self.drive.take() {
                    self.model.world.remove_impulse_joint(h);
                }
                None
            }
        };
        match drive {
            Drive::Speed {
                initial_speed,
                acceleration,
            } if !(initial_speed.is_finite() && acceleration.is_finite()) => {
                return Err(MultibodyError::Setting {
                    setting: "drive",
                    reason: "speed and acceleration must be finite".into(),
                })
            }
            Drive::Torque { torque } => {
                if !torque.is_finite() {
                    return Err(MultibodyError::Setting {
                        setting: "drive",
                        reason: "torque must be finite".into(),
                    });
                }
                // ψ grows clockwise seen from +z: a torque turning ψ positively points to −z.
                self.model.world.bodies[crank_handle]
                    .add_torque(Vector::new(0.0, 0.0, -torque), true);
            }
            _ => {}
        }
        let mut sample = Sample {
            pistons: vec![PistonSample::default(); self.cylinders.len()],
            rods: vec![RodSample::default(); self.cylinders.len()],
            ..Sample::default()
        };
        // A zero-length step applies the user changes (new joints, the state just set) to
        // rapier's islands and constraint graph without moving anything; otherwise the first
        // real step runs before the loop closures take part.
        self.model.world.integration_parameters.dt = 0.0;
        self.model.step();
        self.model.world.integration_parameters.dt = time_step;
        let mut previous = self.snapshot()?;
        let mut previous_velocities: Option<Vec<Vector3<f64>>> = None;
        // Mass and moment of inertia about z of every moving link: constant, since every link
        // turns about z only.
        let link_inertias: Vec<(f64, f64)> = (0..self.model.link_count())
            .map(LinkId)
            .filter(|&id| self.model.body(id).is_dynamic())
            .map(|id| {
                (
                    self.model.mass(id),
                    self.model.inertia_about(id, Vector3::z()),
                )
            })
            .collect();
        for _ in 0..steps {
            if let (
                Some(h),
                Drive::Speed {
                    initial_speed,
                    acceleration,
                },
            ) = (drive_handle, drive)
            {
                let target = initial_speed + acceleration * (self.time + 0.5 * time_step);
                let joint = self
                    .model
                    .world
                    .impulse_joints
                    .get_mut(h, true)
                    .expect("drive exists");
                joint
                    .data
                    .set_motor_velocity(JointAxis::AngX, target * self.crank_sign, 1.0e12);
            }
            // The step solves its constraints with one Gauss–Seidel pass, which is exact once
            // the joint impulses are warm; the first step of a run has none, so it iterates to
            // convergence instead.
            let first = self.time == 0.0;
            if first {
                self.model
                    .world
                    .integration_parameters
                    .num_internal_pgs_iterations = 64;
            }
            self.model.step();
            if first {
                self.model
                    .world
                    .integration_parameters
                    .num_internal_pgs_iterations = 1;
            }
            self.time += time_step;
            let now = self.snapshot()?;
            let rate = |a: f64, b: f64| (b - a) / time_step;
            sample.time = self.time;
            sample.crank_angle = now.crank_angle;
            sample.crank_speed = self.crank_sign * self.model.joint_velocity(&self.crank_joint)?;
            sample.drive_torque = drive_handle.map(|h| {
                let joint = self
                    .model
                    .world
                    .impulse_joints
                    .get(h)
                    .expect("drive exists");
                // The motor's impulse acts on the first body (the root); the crankshaft gets
                // its opposite.
                -joint.data.motors[JointAxis::AngX as usize].impulse / time_step * self.crank_sign
            });
            // Kinetic energy of every moving link from its motion over the step (centre of
            // mass and rotation about z, both central differences at t_{n+½}).
            let mut energy = 0.0;
            for ((l, p), &(mass, inertia_z)) in
                now.links.iter().zip(&previous.links).zip(&link_inertias)
            {
                let v = (l.cg - p.cg) / time_step;
                let w = wrap_angle(l.angle - p.angle) / time_step;
                energy += 0.5 * mass * v.norm_squared() + 0.5 * inertia_z * w * w;
            }
            let mut bearing = (0.0, 0.0);
            let mut velocities = Vec::with_capacity(self.cylinders.len());
            for (i, c) in self.cylinders.iter().enumerate() {
                let (p0, p1) = (&previous.cylinders[i], &now.cylinders[i]);
                let piston = &mut sample.pistons[i];
                piston.position = p1.pin;
                let world_force = self.pin_force(c, time_step);
                (piston.pin_force_x, piston.pin_force_y) =
                    c.to_bank(Vector3::new(world_force.0, world_force.1, 0.0));
                piston.velocity = self.model.joint_velocity(&c.slider)? * c.slider_sign;
                let velocity = (p1.cg - p0.cg) / time_step;
                if let Some(before) = &previous_velocities {
                    let before: &Vector3<f64> = &before[i];
                    let a = (velocity - before) / time_step;
                    let m = self.model.mass(c.rod);
                    bearing.0 -= m * a.x + world_force.0;
                    bearing.1 -= m * a.y + world_force.1;
                }
                velocities.push(velocity);
                let rod = &mut sample.rods[i];
                (rod.cg_x, rod.cg_y) = c.to_bank(p1.cg);
                (rod.cg_vx, rod.cg_vy) = c.to_bank(velocity);
                rod.angle = p1.rod_angle;
                rod.angular_velocity = rate(p0.rod_angle, p1.rod_angle);
            }
            sample.main_bearing_force = previous_velocities.as_ref().map(|_| bearing);
            previous_velocities = Some(velocities);
            sample.kinetic_energy = energy;
            sample.closure_residual = self.model.closure_residual();
            previous = now;
            record(&sample);
        }
        Ok(())
    }

    /// The loop closure's force on the piston (world x, y) from its impulse over the last step.
    fn pin_force(&self, c: &Cylinder, time_step: f64) -> (f64, f64) {
        let joint = self
            .model
            .world
            .impulse_joints
            .get(c.closure)
            .expect("closure exists");
        // The impulses are expressed in the closure's frame on the first body (the rod),
        // rows y and z (normal to the hinge axis x); they act on the second body (the piston)
        // with a negative sign, as the drive motor's.
        let frame = self.model.body(c.rod).rotation() * joint.data.local_frame1.rotation;
        let impulse = frame * Vector::new(0.0, joint.impulses[1], joint.impulses[2]);
        (-impulse.x / time_step, -impulse.y / time_step)
    }

    fn snapshot(&self) -> Result<Snapshot, MultibodyError> {
        let links = (0..self.model.link_count())
            .map(LinkId)
            .filter(|&id| self.model.body(id).is_dynamic())
            .map(|id| {
                let x = *self.model.body(id).rotation() * Vector::X;
                LinkSnapshot {
                    cg: self.model.center_of_mass(id),
                    angle: x.y.atan2(x.x),
                }
            })
            .collect();
        Ok(Snapshot {
            links,
            crank_angle: self.crank_angle()?,
            cylinders: self
                .cylinders
                .iter()
                .map(|c| {
                    let a = point_world(&self.model, c.rod, &c.big_end_local);
                    let b = point_world(&self.model, c.rod, &c.small_end_local);
                    CylinderSnapshot {
                        pin: c
                            .to_bank(point_world(&self.model, c.piston, &c.pin_local))
                            .1,
                        cg: self.model.center_of_mass(c.rod),
                        rod_angle: clockwise_from_y(b - a) - c.bank,
                    }
                })
                .collect(),
        })
    }
}

struct CylinderSnapshot {
    pin: f64,
    cg: Vector3<f64>,
    rod_angle: f64,
}

struct LinkSnapshot {
    cg: Vector3<f64>,
    /// rotation about z (counter-clockwise), from the link's x axis
    angle: f64,
}

/// An angle difference reduced to (−π, π].
fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::PI;
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w <= -PI {
        w + 2.0 * PI
    } else {
        w
    }
}

struct Snapshot {
    links: Vec<LinkSnapshot>,
    #[allow(dead_code)]
    crank_angle: f64,
    cylinders: Vec<CylinderSnapshot>,
}

/// The pose of a frame given as translation and roll-pitch-yaw (URDF's convention: fixed
/// axes x, y, z in that order), for building models by hand.
pub fn pose_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Vector3::new(xyz[0], xyz[1], xyz[2]).into(),
        rapier3d_f64::na::UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}
