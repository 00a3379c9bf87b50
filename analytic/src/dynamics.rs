//! Inertia torque, reduced inertia and joint forces of the cranktrain (thesis Ch. 4 kinematics,
//! Ch. 11 "inertial torque" made real).
//!
//! Signs: torques are positive in the direction of rotation (clockwise in the thesis' figures,
//! the direction ψ grows); forces are in the thesis frame (x across the cylinder, y along it
//! towards the head). The piston assembly is a point mass on the pin line, the rod a rigid
//! body with its centre of mass on its axis at L_c from the big end. No gravity, no friction.

use crate::engine::Engine;
use crate::error::{finite, positive, AnalyticError};
use crate::masses::MassProperties;
use crate::mechanism::{CylinderState, Mechanism};

/// Reduced (equivalent) inertia of one cylinder's piston and rod about the crank axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReducedInertia {
    /// J_eq(ψ) = m_p·A² + m_r·(x_G′² + y_G′²) + I_G·τ′² (kg·m²), primes d/dψ.
    pub inertia: f64,
    /// dJ_eq/dψ (kg·m²/rad).
    pub derivative: f64,
}

/// Forces and torque of one cylinder at one instant (Newton–Euler on piston and rod).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CylinderLoads {
    /// Force of the rod on the piston at the pin, x (N).
    pub rod_on_piston_x: f64,
    /// Force of the rod on the piston at the pin, y (N).
    pub rod_on_piston_y: f64,
    /// Side (thrust) force of the cylinder wall on the piston, along x (N).
    pub wall_on_piston: f64,
    /// Force of the rod on the crank pin, x (N).
    pub rod_on_crank_pin_x: f64,
    /// Force of the rod on the crank pin, y (N).
    pub rod_on_crank_pin_y: f64,
    /// Torque this cylinder exerts on the crankshaft, inertia and gas together (N·m), positive
    /// in the direction of rotation.
    pub crank_torque: f64,
}

/// One cylinder's moving parts: the mechanism with its masses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderDynamics {
    mechanism: Mechanism,
    masses: MassProperties,
}

impl CylinderDynamics {
    /// Pairs a mechanism with validated mass properties.
    pub fn new(mechanism: Mechanism, masses: MassProperties) -> Result<Self, AnalyticError> {
        Ok(Self {
            mechanism,
            masses: masses.validated()?,
        })
    }

    /// The mechanism.
    pub fn mechanism(&self) -> &Mechanism {
        &self.mechanism
    }

    /// The mass properties.
    pub fn masses(&self) -> &MassProperties {
        &self.masses
    }

    /// Reduced inertia J_eq and dJ_eq/dψ at engine angle θ (rad) (kinetic energy
    /// ½·J_eq·ω² of the piston and rod).
    ///
    /// J_eq(ψ) = m_p·A(ψ)² + m_r·(x_G′² + y_G′²) + I_G·A_τ(ψ)², with A of Eq. 4.11,
    /// x_G′ = (1 − L_c/L)·K·cos ψ (Eq. 4.40), y_G′ = −A_G (Eq. 4.44), A_τ of Eq. 4.50.
    ///
    /// ```
    /// use vengine_analytic::{CrankGeometry, CylinderDynamics, MassProperties, Mechanism};
    /// let g = CrankGeometry { crank_radius: 0.05, rod_length: 0.2, crank_offset: 0.0,
    ///     pin_offset: 0.0, bore: 0.08, compression_ratio: 10.0, rod_cg_from_big_end: 0.0 };
    /// let m = MassProperties { piston_mass: 1.0, rod_mass: 2.0, rod_inertia: 0.01,
    ///     crankshaft_inertia: 1.0 };
    /// let d = CylinderDynamics::new(Mechanism::new(g).unwrap(), m).unwrap();
    /// // At ψ = 90° with zero offset the piston's velocity ratio is K and the rod's angular
    /// // ratio is 0; with the rod's centre of mass at the big end it moves with the crank pin,
    /// // also at K: J = 1·0.05² + 2·0.05² = 0.0075 kg·m².
    /// let j = d.reduced_inertia(std::f64::consts::FRAC_PI_2);
    /// assert!((j.inertia - 0.0075).abs() < 1e-15);
    /// ```
    pub fn reduced_inertia(&self, engine_angle: f64) -> ReducedInertia {
        // With ω = 1, α = 0 the "velocities" are d/dψ and the "accelerations" d²/dψ².
        self.reduced_inertia_of(&self.mechanism.evaluate(engine_angle, 1.0, 0.0))
    }

    /// [`CylinderDynamics::reduced_inertia`] from a state evaluated at ω = 1, α = 0.
    pub fn reduced_inertia_of(&self, unit: &CylinderState) -> ReducedInertia {
        let s = unit;
        let m = &self.masses;
        let inertia = m.piston_mass * s.pin_velocity * s.pin_velocity
            + m.rod_mass * (s.rod_cg_vx * s.rod_cg_vx + s.rod_cg_vy * s.rod_cg_vy)
            + m.rod_inertia * s.rod_angular_velocity * s.rod_angular_velocity;
        let half_derivative = m.piston_mass * s.pin_velocity * s.pin_acceleration
            + m.rod_mass * (s.rod_cg_vx * s.rod_cg_ax + s.rod_cg_vy * s.rod_cg_ay)
            + m.rod_inertia * s.rod_angular_velocity * s.rod_angular_acceleration;
        ReducedInertia {
            inertia,
            derivative: 2.0 * half_derivative,
        }
    }

    /// Inertia torque of the piston and rod on the crankshaft, T = −(J_eq·α + ½·J_eq′·ω²)
    /// (N·m), at engine angle θ (rad), speed ω (rad/s), acceleration α (rad/s²).
    ///
    /// From the kinetic energy E = ½·J_eq(ψ)·ω²: the crank delivers dE/dt = ω·(J_eq·α +
    /// ½·J_eq′·ω²) to the parts, so they load it with the negative of that over ω. At constant
    /// speed it averages to zero over a revolution.
    ///
    /// ```
    /// use vengine_analytic::{CrankGeometry, CylinderDynamics, MassProperties, Mechanism};
    /// let g = CrankGeometry { crank_radius: 0.05, rod_length: 0.2, crank_offset: 0.0,
    ///     pin_offset: 0.0, bore: 0.08, compression_ratio: 10.0, rod_cg_from_big_end: 0.0 };
    /// let m = MassProperties { piston_mass: 1.0, rod_mass: 2.0, rod_inertia: 0.01,
    ///     crankshaft_inertia: 1.0 };
    /// let d = CylinderDynamics::new(Mechanism::new(g).unwrap(), m).unwrap();
    /// // At TDC the piston is at rest and the rod (CG at the big end) turns with the crank
    /// // pin: J_eq = 2·K² + I_G·(K/L)², and J_eq′ = 0 by symmetry, so T = −J_eq·α.
    /// let j = 2.0 * 0.05f64.powi(2) + 0.01 * (0.05f64 / 0.2).powi(2);
    /// assert!((d.inertia_torque(0.0, 300.0, 100.0) + j * 100.0).abs() < 1e-12);
    /// ```
    pub fn inertia_torque(&self, engine_angle: f64, omega: f64, alpha: f64) -> f64 {
        let j = self.reduced_inertia(engine_angle);
        -(j.inertia * alpha + 0.5 * j.derivative * omega * omega)
    }

    /// Inertia torque by virtual power, T·ω = −(m_p·a_p·v_p + m_r·a_G·v_G + I_G·α_τ·ω_τ)
    /// (N·m), from a state evaluated at the same (θ, ω, α). `None` when ω = 0, where the
    /// power balance says nothing about the torque.
    pub fn inertia_torque_from_power(&self, state: &CylinderState, omega: f64) -> Option<f64> {
        if omega == 0.0 {
            return None;
        }
        let m = &self.masses;
        let power = m.piston_mass * state.pin_acceleration * state.pin_velocity
            + m.rod_mass * (state.rod_cg_ax * state.rod_cg_vx + state.rod_cg_ay * state.rod_cg_vy)
            + m.rod_inertia * state.rod_angular_acceleration * state.rod_angular_velocity;
        Some(-power / omega)
    }

    /// Forces on the piston, the rod ends and the crank pin, and the torque on the crankshaft,
    /// by Newton–Euler on the piston and the rod (N, N·m).
    ///
    /// `state`: this cylinder evaluated at (θ, ω, α); `gas_force`: the gas force on the piston
    /// towards the crank, (P_cyl − P_case)·π·B²/4 (N) (Eq. 4.35); zero for the inertia loads
    /// alone. Piston: m_p·a_pin = F_y − F_gas, 0 = F_x + N. Rod: m_r·a_G = F_crank − F,
    /// I_G·α about G from both end forces (solved for F_x). Torque: the rod's force on the
    /// crank pin times its lever about the crank centre.
    ///
    /// ```
    /// use vengine_analytic::{CrankGeometry, CylinderDynamics, MassProperties, Mechanism};
    /// let g = CrankGeometry { crank_radius: 0.05, rod_length: 0.2, crank_offset: 0.0,
    ///     pin_offset: 0.0, bore: 0.08, compression_ratio: 10.0, rod_cg_from_big_end: 0.05 };
    /// let m = MassProperties { piston_mass: 1.0, rod_mass: 2.0, rod_inertia: 0.01,
    ///     crankshaft_inertia: 1.0 };
    /// let d = CylinderDynamics::new(Mechanism::new(g).unwrap(), m).unwrap();
    /// // At rest, 1000 N of gas force with the crank at 90° (ψ = 90°, zero offset): the rod
    /// // leans by asin(K/L), the crank pin sees the full 1000 N down, so T = K·1000 = 50 N·m,
    /// // and the wall pushes back with 1000·tan(asin(0.25)) = 258.2 N.
    /// let psi = std::f64::consts::FRAC_PI_2;
    /// let state = d.mechanism().evaluate(psi, 0.0, 0.0);
    /// let loads = d.loads(&state, 1000.0);
    /// assert!((loads.crank_torque - 50.0).abs() < 1e-9);
    /// assert!((loads.wall_on_piston - 1000.0 * 0.25 / (1.0f64 - 0.0625).sqrt()).abs() < 1e-9);
    /// ```
    pub fn loads(&self, state: &CylinderState, gas_force: f64) -> CylinderLoads {
        let m = &self.masses;
        let g = self.mechanism.geometry();
        let k = g.crank_radius;
        let offset = self.mechanism.total_offset();
        let (s, c) = state.crank_angle.sin_cos();
        let crank_pin = (k * s, k * c);
        let piston_pin = (-offset, state.pin_position);
        let rod = (piston_pin.0 - crank_pin.0, piston_pin.1 - crank_pin.1);
        let lever = (crank_pin.0 - state.rod_cg_x, crank_pin.1 - state.rod_cg_y);
        let cross = |a: (f64, f64), b: (f64, f64)| a.0 * b.1 - a.1 * b.0;
        // Piston along y.
        let fy = m.piston_mass * state.pin_acceleration + gas_force;
        // Rod moment about G (counter-clockwise positive; τ is clockwise, hence −α_τ):
        // cross(rod, F) = m_r·cross(P − G, a_G) + I_G·α_τ.
        let moment = m.rod_mass * cross(lever, (state.rod_cg_ax, state.rod_cg_ay))
            + m.rod_inertia * state.rod_angular_acceleration;
        let fx = (rod.0 * fy - moment) / rod.1;
        // Crank pin on the rod: F_crank = m_r·a_G + F.
        let crank_on_rod = (
            m.rod_mass * state.rod_cg_ax + fx,
            m.rod_mass * state.rod_cg_ay + fy,
        );
        CylinderLoads {
            rod_on_piston_x: fx,
            rod_on_piston_y: fy,
            wall_on_piston: -fx,
            rod_on_crank_pin_x: -crank_on_rod.0,
            rod_on_crank_pin_y: -crank_on_rod.1,
            // Clockwise torque of −F_crank at the crank pin: −cross(P, −F_crank).
            crank_torque: cross(crank_pin, crank_on_rod),
        }
    }
}

/// The whole cranktrain: the phased cylinders, their moving parts, and the crankshaft.
#[derive(Debug, Clone, PartialEq)]
pub struct Cranktrain {
    engine: Engine,
    cylinder: CylinderDynamics,
}

impl Cranktrain {
    /// An engine whose every cylinder has the given mass properties.
    pub fn new(engine: Engine, masses: MassProperties) -> Result<Self, AnalyticError> {
        let cylinder = CylinderDynamics::new(*engine.mechanism(), masses)?;
        Ok(Self { engine, cylinder })
    }

    /// The engine (mechanism and phasing).
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// One cylinder's dynamics (every cylinder is alike; phase them with the engine angle).
    pub fn cylinder(&self) -> &CylinderDynamics {
        &self.cylinder
    }

    /// Inertia torque of cylinder `index` (0-based) at engine angle θ (rad), ω, α (N·m).
    pub fn cylinder_inertia_torque(
        &self,
        index: usize,
        engine_angle: f64,
        omega: f64,
        alpha: f64,
    ) -> f64 {
        self.cylinder.inertia_torque(
            self.engine.cylinder_engine_angle(index, engine_angle),
            omega,
            alpha,
        )
    }

    /// Sum of every cylinder's inertia torque (N·m); the crankshaft's own inertia is not in it.
    pub fn inertia_torque(&self, engine_angle: f64, omega: f64, alpha: f64) -> f64 {
        (0..self.engine.cylinder_count())
            .map(|i| self.cylinder_inertia_torque(i, engine_angle, omega, alpha))
            .sum()
    }

    /// Total reduced inertia about the crank axis, J(θ) = J_crank + Σ J_eq,i, and dJ/dθ.
    pub fn reduced_inertia(&self, engine_angle: f64) -> ReducedInertia {
        let mut total = ReducedInertia {
            inertia: self.cylinder.masses.crankshaft_inertia,
            derivative: 0.0,
        };
        for i in 0..self.engine.cylinder_count() {
            let j = self
                .cylinder
                .reduced_inertia(self.engine.cylinder_engine_angle(i, engine_angle));
            total.inertia += j.inertia;
            total.derivative += j.derivative;
        }
        total
    }

    /// Crankshaft acceleration under an applied torque (N·m) at (θ, ω): the equation of motion
    /// J(θ)·α + ½·J′(θ)·ω² = T solved for α (rad/s²).
    pub fn acceleration(&self, engine_angle: f64, omega: f64, applied_torque: f64) -> f64 {
        let j = self.reduced_inertia(engine_angle);
        (applied_torque - 0.5 * j.derivative * omega * omega) / j.inertia
    }

    /// Inertia torque of every cylinder and the total over one cycle, θ = 0, Δθ, … (rad).
    ///
    /// Returns one row per angle: `[cylinder 1, …, cylinder n, total]` (N·m).
    pub fn torque_table(
        &self,
        step: f64,
        omega: f64,
        alpha: f64,
    ) -> Result<Vec<Vec<f64>>, AnalyticError> {
        positive("step", step)?;
        finite("omega", omega)?;
        finite("alpha", alpha)?;
        let period = self.engine.strokes().cycle_angle();
        let points = (((period / step) * (1.0 - 1e-12)).ceil() as usize).max(1);
        let n = self.engine.cylinder_count();
        Ok((0..points)
            .map(|p| {
                let theta = p as f64 * step;
                let mut row: Vec<f64> = (0..n)
                    .map(|i| self.cylinder_inertia_torque(i, theta, omega, alpha))
                    .collect();
                row.push(row.iter().sum());
                row
            })
            .collect())
    }
}

/// The free inertial force and moments the moving parts put on the engine block, in the engine
/// frame (see [`crate::Placement`]: `y` up along a bank-0 cylinder, `x` across, `z` along the
/// crankshaft).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ShakingForces {
    /// Force across the engine, x (N).
    pub force_x: f64,
    /// Force up the engine, y (N).
    pub force_y: f64,
    /// Moment about the x axis (N·m), about the middle of the crankshaft (the mean of the
    /// cylinders' axial positions): the pitching couple.
    pub moment_x: f64,
    /// Moment about the y axis (N·m), about the same point: the yawing couple.
    pub moment_y: f64,
}

impl Cranktrain {
    /// The free forces and moments on the block at (θ, ω, α): F = −Σ (m_p·a_p + m_r·a_G +
    /// m_cw·a_cw) over the cylinders, each cylinder's turned from its own frame into the engine
    /// frame by its bank angle β (x′ = (cos β, −sin β), y′ = (sin β, cos β)), and
    /// M = Σ r_i × F_i with r_i = (z_i − z̄)·ẑ, z_i the cylinder's axial position and z̄ their
    /// mean.
    ///
    /// The crank's counterweight for each cylinder is a point mass at radius K opposite its
    /// pin, m_cw = m_r·(1 − L_c/L) + `counterweight`·m_rec with m_rec = m_p + m_r·L_c/L: it
    /// always balances the rod's rotating share, and balances the fraction `counterweight` of
    /// the reciprocating mass (0: none, 0.5: the classic single-cylinder half). The crank throws
    /// are otherwise balanced on their own.
    ///
    /// ```
    /// use vengine_analytic::*;
    /// let g = CrankGeometry { crank_radius: 0.05, rod_length: 0.2, crank_offset: 0.0,
    ///     pin_offset: 0.0, bore: 0.08, compression_ratio: 10.0, rod_cg_from_big_end: 0.05 };
    /// let e = Engine::from_firing_order(Mechanism::new(g).unwrap(), Strokes::Four, &[1]).unwrap();
    /// let t = Cranktrain::new(e, MassProperties { piston_mass: 1.0, rod_mass: 1.0,
    ///     rod_inertia: 0.003, crankshaft_inertia: 0.1 }).unwrap();
    /// // at TDC, 100 rad/s, no counterweight: only the reciprocating mass m_p + m_r·L_c/L = 1.25 kg
    /// // shakes, F_y = −1.25·a_pin = 1.25·K·ω²·(1 + K/L) = 1.25·0.05·1e4·1.25 = 781.25 N
    /// let f = t.shaking(0.0, 100.0, 0.0, 0.0);
    /// assert!((f.force_y - 781.25).abs() < 1e-9 && f.force_x.abs() < 1e-9);
    /// ```
    pub fn shaking(
        &self,
        engine_angle: f64,
        omega: f64,
        alpha: f64,
        counterweight: f64,
    ) -> ShakingForces {
        let m = self.cylinder.masses();
        let g = self.engine.mechanism().geometry();
        let lambda = g.rod_cg_from_big_end / g.rod_length;
        let reciprocating = m.piston_mass + m.rod_mass * lambda;
        let cw = m.rod_mass * (1.0 - lambda) + counterweight * reciprocating;
        let k = g.crank_radius;
        let placements = self.engine.placements();
        let middle =
            placements.iter().map(|p| p.axial_position).sum::<f64>() / placements.len() as f64;
        let mut out = ShakingForces::default();
        for (i, placement) in placements.iter().enumerate() {
            let s = self.engine.evaluate_cylinder(i, engine_angle, omega, alpha);
            let (sn, cs) = s.crank_angle.sin_cos();
            // counterweight at −K·(sin ψ, cos ψ): its acceleration is minus the crank pin's
            let (pin_ax, pin_ay) = (
                k * (alpha * cs - omega * omega * sn),
                k * (-alpha * sn - omega * omega * cs),
            );
            // in the cylinder's own frame
            let fx = -(m.rod_mass * s.rod_cg_ax - cw * pin_ax);
            let fy = -(m.piston_mass * s.pin_acceleration + m.rod_mass * s.rod_cg_ay - cw * pin_ay);
            let (sb, cb) = placement.bank_angle.sin_cos();
            let (fx, fy) = (fx * cb + fy * sb, -fx * sb + fy * cb);
            let z = placement.axial_position - middle;
            out.force_x += fx;
            out.force_y += fy;
            // r × F with r = z·ẑ: M = (−z·F_y, z·F_x, 0)
            out.moment_x -= z * fy;
            out.moment_y += z * fx;
        }
        out
    }
}
