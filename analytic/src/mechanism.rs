//! One cylinder's offset crank mechanism (thesis Chapter 4).
//!
//! Frame and signs (the thesis' conventions): the crank centre is the origin, `y` runs along
//! the cylinder axis towards the cylinder head, `x` runs across it. The crank arm angle ψ is
//! measured from the `y` axis, positive in the direction of rotation (clockwise in the thesis'
//! figures), so the crank-pin centre is at `(K·sin ψ, K·cos ψ)`. The piston-pin centre moves on
//! the line `x = −O_t` where `O_t = O_c + O_p` is the total offset (Eq. 4.1). The engine angle
//! θ is zero at the cylinder's TDC: ψ = φ_TDC + θ (Eq. 4.7).
//!
//! Every function below takes SI units (m, rad, rad/s, rad/s², Pa) and returns SI units.

use crate::error::{finite, length, non_negative, AnalyticError, MAX_LENGTH};
use std::f64::consts::PI;

/// The geometry of one cylinder's crank mechanism, as given by the user.
///
/// All lengths in metres. Validate it with [`Mechanism::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrankGeometry {
    /// Crank arm radius K (m): crank centre to crank-pin centre.
    pub crank_radius: f64,
    /// Connecting rod length L (m): crank-pin centre to piston-pin centre.
    pub rod_length: f64,
    /// Crankshaft offset O_c (m): crank centre off the cylinder axis (Fig. 4.1).
    pub crank_offset: f64,
    /// Piston pin offset O_p (m): piston pin off the cylinder axis (Fig. 4.1).
    pub pin_offset: f64,
    /// Cylinder bore B (m).
    pub bore: f64,
    /// Geometric compression ratio r = V_BDC / V_TDC (dimensionless, > 1).
    pub compression_ratio: f64,
    /// Rod centre-of-mass distance L_c (m) from the crank-pin (big-end) centre along the rod.
    pub rod_cg_from_big_end: f64,
}

/// Every kinematic quantity of one cylinder at one instant, from one evaluation.
///
/// Produced by [`Mechanism::evaluate`]; the field documentation names the thesis equation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CylinderState {
    /// Crank arm angle ψ = φ_TDC + θ (rad), not wrapped (Eq. 4.7).
    pub crank_angle: f64,
    /// Piston-pin distance from the crank centre along the cylinder axis, x_pin (m) (Eq. 4.8).
    pub pin_position: f64,
    /// dx_pin/dt (m/s) (Eq. 4.9).
    pub pin_velocity: f64,
    /// d²x_pin/dt² (m/s²) (Eq. 4.10, with Eq. 4.13 corrected).
    pub pin_acceleration: f64,
    /// Piston distance from TDC, positive towards BDC, x_cyl (m) (Eq. 4.14–4.15).
    pub piston_position: f64,
    /// dx_cyl/dt (m/s) (Eq. 4.16, corrected to ω·A).
    pub piston_velocity: f64,
    /// d²x_cyl/dt² (m/s²) (Eq. 4.17).
    pub piston_acceleration: f64,
    /// A(ψ) = −dx_pin/dψ = dx_cyl/dψ (m/rad) (Eq. 4.11).
    pub velocity_ratio: f64,
    /// B(ψ) + C(ψ) = dA/dψ (m/rad²) (Eq. 4.12–4.13, corrected).
    pub acceleration_ratio: f64,
    /// Cylinder volume V_cyl (m³) (Eq. 4.28).
    pub volume: f64,
    /// dV_cyl/dt (m³/s) (Eq. 4.29).
    pub volume_rate: f64,
    /// d²V_cyl/dt² (m³/s²) (Eq. 4.30).
    pub volume_acceleration: f64,
    /// Cylinder surface area A_cyl (m²) (Eq. 4.25).
    pub area: f64,
    /// dA_cyl/dt (m²/s) (Eq. 4.26).
    pub area_rate: f64,
    /// d²A_cyl/dt² (m²/s²) (Eq. 4.27).
    pub area_acceleration: f64,
    /// Rod centre of mass, x (m) (Eq. 4.38).
    pub rod_cg_x: f64,
    /// Rod centre of mass, y (m) (Eq. 4.39).
    pub rod_cg_y: f64,
    /// Rod centre-of-mass velocity, x (m/s) (Eq. 4.40).
    pub rod_cg_vx: f64,
    /// Rod centre-of-mass velocity, y (m/s) (Eq. 4.41).
    pub rod_cg_vy: f64,
    /// Rod centre-of-mass acceleration, x (m/s²) (Eq. 4.42).
    pub rod_cg_ax: f64,
    /// Rod centre-of-mass acceleration, y (m/s²) (Eq. 4.43–4.46, corrected).
    pub rod_cg_ay: f64,
    /// Rod angle τ (rad) from the cylinder axis (Eq. 4.47).
    pub rod_angle: f64,
    /// Rod angular velocity ω_τ (rad/s) (Eq. 4.48).
    pub rod_angular_velocity: f64,
    /// Rod angular acceleration α_τ (rad/s²) (Eq. 4.49, B_τ derived).
    pub rod_angular_acceleration: f64,
}

impl CylinderState {
    /// This state, evaluated at unit speed and no acceleration (ω = 1, α = 0, so its
    /// velocities are d/dψ and its accelerations d²/dψ²), taken to speed ω (rad/s) and
    /// acceleration α (rad/s²): velocities ×ω, accelerations α·(d/dψ) + ω²·(d²/dψ²), positions
    /// unchanged. Exact, since every rate is linear in ω, α and ω².
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.005, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// let m = Mechanism::new(g).unwrap();
    /// let direct = m.evaluate(1.0, 300.0, 50.0);
    /// let scaled = m.evaluate(1.0, 1.0, 0.0).at_speed(300.0, 50.0);
    /// assert!((direct.piston_acceleration - scaled.piston_acceleration).abs() < 1e-9);
    /// ```
    pub fn at_speed(&self, omega: f64, alpha: f64) -> CylinderState {
        let w2 = omega * omega;
        let rate = |first: f64| omega * first;
        let accel = |first: f64, second: f64| alpha * first + w2 * second;
        CylinderState {
            pin_velocity: rate(self.pin_velocity),
            pin_acceleration: accel(self.pin_velocity, self.pin_acceleration),
            piston_velocity: rate(self.piston_velocity),
            piston_acceleration: accel(self.piston_velocity, self.piston_acceleration),
            volume_rate: rate(self.volume_rate),
            volume_acceleration: accel(self.volume_rate, self.volume_acceleration),
            area_rate: rate(self.area_rate),
            area_acceleration: accel(self.area_rate, self.area_acceleration),
            rod_cg_vx: rate(self.rod_cg_vx),
            rod_cg_vy: rate(self.rod_cg_vy),
            rod_cg_ax: accel(self.rod_cg_vx, self.rod_cg_ax),
            rod_cg_ay: accel(self.rod_cg_vy, self.rod_cg_ay),
            rod_angular_velocity: rate(self.rod_angular_velocity),
            rod_angular_acceleration: accel(
                self.rod_angular_velocity,
                self.rod_angular_acceleration,
            ),
            ..*self
        }
    }
}

/// A validated crank mechanism with its derived constants computed once.
///
/// Build it with [`Mechanism::new`]; evaluate every quantity at once with
/// [`Mechanism::evaluate`], or each equation on its own with the methods named after it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mechanism {
    geometry: CrankGeometry,
    /// K
    k: f64,
    /// L
    l: f64,
    /// L²
    l2: f64,
    /// 1/L
    inverse_l: f64,
    /// O_t
    offset: f64,
    /// L_c / L
    cg_ratio: f64,
    /// K²
    k2: f64,
    /// K²·L²
    k2l2: f64,
    phi_tdc: f64,
    phi_bdc: f64,
    pin_tdc: f64,
    pin_bdc: f64,
    /// π·B²/4
    piston_area: f64,
    /// π·B
    bore_perimeter: f64,
    clearance_volume: f64,
    /// π·B·(h_TDC + B/2)
    area_at_tdc: f64,
}

impl Mechanism {
    /// Validates a geometry and precomputes the mechanism's constants.
    ///
    /// Rejected: any non-finite value; K, L, B outside [1e-6, 1e3] m or offsets beyond ±1e3 m
    /// (no engine; the bound keeps every product of lengths finite); r ≤ 1 or r > 1000;
    /// L ≤ K + |O_t| (the rod could not reach the pin line at every crank angle: the mechanism
    /// would lock); L_c outside [0, L].
    ///
    /// ```
    /// use vengine_analytic::{CrankGeometry, Mechanism};
    /// let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    ///     pin_offset: 0.005, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// assert!(Mechanism::new(g).is_ok());
    /// let locked = CrankGeometry { rod_length: 0.03, ..g };
    /// assert!(Mechanism::new(locked).is_err());
    /// ```
    pub fn new(geometry: CrankGeometry) -> Result<Self, AnalyticError> {
        let k = length("crank_radius", geometry.crank_radius)?;
        let l = length("rod_length", geometry.rod_length)?;
        let oc = finite("crank_offset", geometry.crank_offset)?;
        let op = finite("pin_offset", geometry.pin_offset)?;
        for (parameter, value) in [("crank_offset", oc), ("pin_offset", op)] {
            if value.abs() > MAX_LENGTH {
                return Err(AnalyticError::OutOfRange {
                    parameter,
                    value,
                    reason: format!("must be within ±{MAX_LENGTH} m"),
                });
            }
        }
        let bore = length("bore", geometry.bore)?;
        let r = finite("compression_ratio", geometry.compression_ratio)?;
        let lc = non_negative("rod_cg_from_big_end", geometry.rod_cg_from_big_end)?;
        let offset = oc + op;
        if !offset.is_finite() {
            return Err(AnalyticError::NotFinite {
                parameter: "pin_offset",
                value: offset,
            });
        }
        if r <= 1.0 {
            return Err(AnalyticError::OutOfRange {
                parameter: "compression_ratio",
                value: r,
                reason: "must be greater than 1 (V_BDC / V_TDC)".into(),
            });
        }
        if r > 1000.0 {
            return Err(AnalyticError::OutOfRange {
                parameter: "compression_ratio",
                value: r,
                reason: "must not exceed 1000".into(),
            });
        }
        // The margin keeps the square root of Eq. 4.8 well away from zero in floating point.
        if l <= (k + offset.abs()) * (1.0 + 1e-9) {
            return Err(AnalyticError::OutOfRange {
                parameter: "rod_length",
                value: l,
                reason: format!(
                    "must exceed crank_radius + |total offset| = {} m, or the mechanism locks",
                    k + offset.abs()
                ),
            });
        }
        if lc > l {
            return Err(AnalyticError::OutOfRange {
                parameter: "rod_cg_from_big_end",
                value: lc,
                reason: format!("must lie on the rod, between 0 and rod_length = {l} m"),
            });
        }
        let phi_tdc = -(offset / (l + k)).asin();
        let phi_bdc = PI - (offset / (l - k)).asin();
        let pin_tdc = ((l + k) * (l + k) - offset * offset).sqrt();
        let pin_bdc = ((l - k) * (l - k) - offset * offset).sqrt();
        let stroke = pin_tdc - pin_bdc;
        let piston_area = PI * bore * bore / 4.0;
        let chamber_height = stroke / (r - 1.0);
        Ok(Self {
            geometry,
            k,
            l,
            l2: l * l,
            inverse_l: 1.0 / l,
            offset,
            cg_ratio: lc / l,
            k2: k * k,
            k2l2: k * k * l * l,
            phi_tdc,
            phi_bdc,
            pin_tdc,
            pin_bdc,
            piston_area,
            bore_perimeter: PI * bore,
            clearance_volume: piston_area * chamber_height,
            area_at_tdc: PI * bore * (chamber_height + bore / 2.0),
        })
    }

    /// The geometry this mechanism was built from.
    pub fn geometry(&self) -> &CrankGeometry {
        &self.geometry
    }

    /// Total offset O_t = O_c + O_p (m) (Eq. 4.1).
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.002,
    /// #     pin_offset: -0.007, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// let m = Mechanism::new(g).unwrap(); // O_c = 0.002, O_p = -0.007
    /// assert!((m.total_offset() - (-0.005)).abs() < 1e-15);
    /// ```
    pub fn total_offset(&self) -> f64 {
        self.offset
    }

    /// Angle of obliquity at TDC, φ_TDC = −asin(O_t / (L + K)) (rad) (Eq. 4.2).
    ///
    /// The crank arm angle at which the piston is at top dead centre.
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.005, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // Table 4.1: K = 0.027, L = 0.13, O_t = 0.005 m → −asin(0.005/0.157) = −1.8250°
    /// let m = Mechanism::new(g).unwrap();
    /// assert!((m.obliquity_tdc().to_degrees() - (-1.825015)).abs() < 1e-6);
    /// ```
    pub fn obliquity_tdc(&self) -> f64 {
        self.phi_tdc
    }

    /// Angle of obliquity at BDC, φ_BDC = π − asin(O_t / (L − K)) (rad) (Eq. 4.3).
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.005, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // Table 4.1: 180° − asin(0.005/0.103) = 177.2176°
    /// let m = Mechanism::new(g).unwrap();
    /// assert!((m.obliquity_bdc().to_degrees() - 177.217558).abs() < 1e-6);
    /// ```
    pub fn obliquity_bdc(&self) -> f64 {
        self.phi_bdc
    }

    /// Piston stroke with offset, S = √((L+K)² − O_t²) − √((L−K)² − O_t²) (m) (Eq. 4.4).
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.005, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // √(0.157² − 0.005²) − √(0.103² − 0.005²) = 0.1569204 − 0.1028786 = 0.0540418 m, not 2K
    /// let m = Mechanism::new(g).unwrap();
    /// assert!((m.stroke() - 0.0540418).abs() < 1e-7);
    /// ```
    pub fn stroke(&self) -> f64 {
        self.pin_tdc - self.pin_bdc
    }

    /// Piston-pin position at TDC, Xp_TDC = √((L+K)² − O_t²) (m) (Eq. 4.4).
    pub fn pin_position_tdc(&self) -> f64 {
        self.pin_tdc
    }

    /// Piston-pin position at BDC, Xp_BDC = √((L−K)² − O_t²) (m) (Eq. 4.4).
    pub fn pin_position_bdc(&self) -> f64 {
        self.pin_bdc
    }

    /// Crank angle of the TDC → BDC stroke (intake, expansion), φ_BDC − φ_TDC (rad) (Eq. 4.5).
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.005, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // 177.2176° − (−1.8250°) = 179.0426°
    /// let m = Mechanism::new(g).unwrap();
    /// assert!((m.stroke_duration_down().to_degrees() - 179.042573).abs() < 1e-6);
    /// ```
    pub fn stroke_duration_down(&self) -> f64 {
        self.phi_bdc - self.phi_tdc
    }

    /// Crank angle of the BDC → TDC stroke (compression, exhaust), 2π − φ_BDC + φ_TDC (rad)
    /// (Eq. 4.6).
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.005, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // 360° − 179.0426° = 180.9574°
    /// let m = Mechanism::new(g).unwrap();
    /// assert!((m.stroke_duration_up().to_degrees() - 180.957427).abs() < 1e-6);
    /// ```
    pub fn stroke_duration_up(&self) -> f64 {
        2.0 * PI - self.phi_bdc + self.phi_tdc
    }

    /// Crank arm angle from the engine angle, ψ = φ_TDC + θ (rad) (Eq. 4.7).
    ///
    /// `engine_angle`: θ (rad), zero at this cylinder's TDC.
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.0, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // zero offset: φ_TDC = 0, so ψ = θ
    /// let m = Mechanism::new(g).unwrap();
    /// assert_eq!(m.crank_angle(1.25), 1.25);
    /// ```
    pub fn crank_angle(&self, engine_angle: f64) -> f64 {
        self.phi_tdc + engine_angle
    }

    /// Swept volume V_swept = π·B²/4·S (m³) (Eq. 4.18).
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.0, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // zero offset: S = 2K = 0.054 m; π·0.072²/4·0.054 = 0.00407150·0.054 = 2.198612e-4 m³
    /// let m = Mechanism::new(g).unwrap();
    /// assert!((m.swept_volume() - 2.198612e-4).abs() < 1e-10);
    /// ```
    pub fn swept_volume(&self) -> f64 {
        self.piston_area * self.stroke()
    }

    /// Clearance (TDC) volume V_TDC = π·B²·S / (4r − 4) (m³) (Eq. 4.20).
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.0, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // 2.198612e-4 / 9 = 2.442902e-5 m³
    /// let m = Mechanism::new(g).unwrap();
    /// assert!((m.tdc_volume() - 2.442902e-5).abs() < 1e-11);
    /// ```
    pub fn tdc_volume(&self) -> f64 {
        self.clearance_volume
    }

    /// BDC volume V_BDC = π·B²·S·r / (4r − 4) (m³) (Eq. 4.21).
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.0, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // 10 · 2.442902e-5 = 2.442902e-4 m³
    /// let m = Mechanism::new(g).unwrap();
    /// assert!((m.bdc_volume() - 2.442902e-4).abs() < 1e-10);
    /// ```
    pub fn bdc_volume(&self) -> f64 {
        self.clearance_volume * self.geometry.compression_ratio
    }

    /// Piston crown area π·B²/4 (m²), the area pressure acts on (Eq. 4.18, 4.35).
    pub fn piston_area(&self) -> f64 {
        self.piston_area
    }

    /// Effective combustion-chamber height at TDC, h_TDC = S / (r − 1) (m) (Eq. 4.22).
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.0, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // 0.054 / 9 = 0.006 m
    /// let m = Mechanism::new(g).unwrap();
    /// assert!((m.chamber_height() - 0.006).abs() < 1e-15);
    /// ```
    pub fn chamber_height(&self) -> f64 {
        self.stroke() / (self.geometry.compression_ratio - 1.0)
    }

    /// Piston-pin position x_pin(ψ) = K·cos ψ + √(L² − (K·sin ψ + O_t)²) (m) (Eq. 4.8).
    ///
    /// `crank_angle`: ψ (rad).
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.005, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // ψ = 90°: 0 + √(0.13² − 0.032²) = √0.015876 = 0.126 m
    /// let m = Mechanism::new(g).unwrap();
    /// assert!((m.pin_position(std::f64::consts::FRAC_PI_2) - 0.126).abs() < 1e-15);
    /// ```
    pub fn pin_position(&self, crank_angle: f64) -> f64 {
        let (s, c) = crank_angle.sin_cos();
        let u = self.k * s + self.offset;
        self.k * c + (self.l2 - u * u).sqrt()
    }

    /// A(ψ) = K·sin ψ + (K²·sin ψ·cos ψ + O_t·K·cos ψ) / √(L² − (K·sin ψ + O_t)²) (m/rad)
    /// (Eq. 4.11): the piston velocity per unit crank speed, A = −dx_pin/dψ.
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.005, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // ψ = 90°: cos ψ = 0, so A = K = 0.027 m/rad
    /// let m = Mechanism::new(g).unwrap();
    /// assert!((m.velocity_ratio(std::f64::consts::FRAC_PI_2) - 0.027).abs() < 1e-15);
    /// ```
    pub fn velocity_ratio(&self, crank_angle: f64) -> f64 {
        let (s, c) = crank_angle.sin_cos();
        let k = self.k;
        let root = self.root(s);
        k * s + (k * k * s * c + self.offset * k * c) / root
    }

    /// B(ψ) = K·cos ψ + (K²·cos²ψ − K²·sin²ψ − O_t·K·sin ψ) / √(L² − (K·sin ψ + O_t)²)
    /// (m/rad²) (Eq. 4.12).
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.005, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // ψ = 90°: (−K² − O_t·K) / 0.126 = −(0.000729 + 0.000135)/0.126 = −0.0068571 m/rad²
    /// let m = Mechanism::new(g).unwrap();
    /// let b = m.acceleration_ratio_b(std::f64::consts::FRAC_PI_2);
    /// assert!((b - (-0.000864 / 0.126)).abs() < 1e-15);
    /// ```
    pub fn acceleration_ratio_b(&self, crank_angle: f64) -> f64 {
        let (s, c) = crank_angle.sin_cos();
        let k = self.k;
        k * c + (k * k * c * c - k * k * s * s - self.offset * k * s) / self.root(s)
    }

    /// C(ψ) = (K⁴·sin²ψ·cos²ψ + 2K³·O_t·sin ψ·cos²ψ + K²·O_t²·cos²ψ) / (L² − (K·sin ψ + O_t)²)^{3/2}
    /// (m/rad²) (Eq. 4.13, corrected: the printed last term has K³ for K²).
    ///
    /// Equivalently K²·cos²ψ·(K·sin ψ + O_t)² / S^{3/2} with S = L² − (K·sin ψ + O_t)².
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.005, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // ψ = 0: K²·O_t² / (L² − O_t²)^{3/2} = 0.000729·0.000025 / 0.016875^{1.5}
    /// let m = Mechanism::new(g).unwrap();
    /// let expected = 0.000729 * 0.000025 / 0.016875f64.powf(1.5);
    /// assert!((m.acceleration_ratio_c(0.0) - expected).abs() < 1e-17);
    /// ```
    pub fn acceleration_ratio_c(&self, crank_angle: f64) -> f64 {
        let (s, c) = crank_angle.sin_cos();
        let (k, o) = (self.k, self.offset);
        let q = self.l2 - (k * s + o) * (k * s + o);
        (k.powi(4) * s * s * c * c + 2.0 * k.powi(3) * o * s * c * c + k * k * o * o * c * c)
            / (q * q.sqrt())
    }

    /// dA/dψ = B(ψ) + C(ψ) (m/rad²) (Eq. 4.10, 4.12–4.13 corrected).
    pub fn acceleration_ratio(&self, crank_angle: f64) -> f64 {
        self.acceleration_ratio_b(crank_angle) + self.acceleration_ratio_c(crank_angle)
    }

    /// Piston-pin velocity v_pin = −ω·A(ψ) (m/s) (Eq. 4.9).
    ///
    /// `crank_angle`: ψ (rad); `omega`: crankshaft speed ω (rad/s).
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.005, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // ψ = 90°, ω = 100 rad/s: −100 · 0.027 = −2.7 m/s (the pin moves towards the crank)
    /// let m = Mechanism::new(g).unwrap();
    /// assert!((m.pin_velocity(std::f64::consts::FRAC_PI_2, 100.0) + 2.7).abs() < 1e-13);
    /// ```
    pub fn pin_velocity(&self, crank_angle: f64, omega: f64) -> f64 {
        -omega * self.velocity_ratio(crank_angle)
    }

    /// Piston-pin acceleration a_pin = −α·A(ψ) − ω²·[B(ψ) + C(ψ)] (m/s²) (Eq. 4.10).
    ///
    /// `alpha`: crankshaft angular acceleration α (rad/s²).
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.005, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // ψ = 90°, ω = 0, α = 10 rad/s²: −10 · 0.027 = −0.27 m/s²
    /// let m = Mechanism::new(g).unwrap();
    /// assert!((m.pin_acceleration(std::f64::consts::FRAC_PI_2, 0.0, 10.0) + 0.27).abs() < 1e-14);
    /// ```
    pub fn pin_acceleration(&self, crank_angle: f64, omega: f64, alpha: f64) -> f64 {
        -alpha * self.velocity_ratio(crank_angle)
            - omega * omega * self.acceleration_ratio(crank_angle)
    }

    /// Piston distance from TDC, x_cyl = Xp_TDC − x_pin(ψ) (m), positive towards BDC
    /// (Eq. 4.14–4.15).
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.0, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // zero offset, ψ = 180°: x_cyl = (L + K) − (L − K) = 2K = 0.054 m
    /// let m = Mechanism::new(g).unwrap();
    /// assert!((m.piston_position(std::f64::consts::PI) - 0.054).abs() < 1e-15);
    /// ```
    pub fn piston_position(&self, crank_angle: f64) -> f64 {
        self.pin_tdc - self.pin_position(crank_angle)
    }

    /// Piston velocity v_cyl = ω·A(ψ) (m/s) (Eq. 4.16, corrected: printed as ω·B(ψ)).
    pub fn piston_velocity(&self, crank_angle: f64, omega: f64) -> f64 {
        omega * self.velocity_ratio(crank_angle)
    }

    /// Piston acceleration a_cyl = α·A(ψ) + ω²·[B(ψ) + C(ψ)] (m/s²) (Eq. 4.17).
    pub fn piston_acceleration(&self, crank_angle: f64, omega: f64, alpha: f64) -> f64 {
        -self.pin_acceleration(crank_angle, omega, alpha)
    }

    /// Cylinder surface area A_cyl = π·B·(S/(r−1) + B/2 + x_cyl) (m²) (Eq. 4.25).
    ///
    /// Head and piston crown as flat discs of the bore, plus the liner wetted by the gas.
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.0, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // zero offset, at TDC: π·0.072·(0.006 + 0.036) = 9.50004e-3 m²
    /// let m = Mechanism::new(g).unwrap();
    /// assert!((m.cylinder_area(0.0) - std::f64::consts::PI * 0.072 * 0.042).abs() < 1e-15);
    /// ```
    pub fn cylinder_area(&self, crank_angle: f64) -> f64 {
        self.area_at_tdc + self.bore_perimeter * self.piston_position(crank_angle)
    }

    /// dA_cyl/dt = π·B·v_cyl (m²/s) (Eq. 4.26).
    pub fn cylinder_area_rate(&self, crank_angle: f64, omega: f64) -> f64 {
        self.bore_perimeter * self.piston_velocity(crank_angle, omega)
    }

    /// d²A_cyl/dt² = π·B·a_cyl (m²/s²) (Eq. 4.27).
    pub fn cylinder_area_acceleration(&self, crank_angle: f64, omega: f64, alpha: f64) -> f64 {
        self.bore_perimeter * self.piston_acceleration(crank_angle, omega, alpha)
    }

    /// Cylinder volume V_cyl = π·B²/4·(S/(r−1) + x_cyl) (m³) (Eq. 4.28).
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.005, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// let m = Mechanism::new(g).unwrap();
    /// // at TDC the volume is V_TDC, at BDC it is r·V_TDC
    /// assert!((m.cylinder_volume(m.obliquity_tdc()) - m.tdc_volume()).abs() < 1e-18);
    /// assert!((m.cylinder_volume(m.obliquity_bdc()) / m.tdc_volume() - 10.0).abs() < 1e-12);
    /// ```
    pub fn cylinder_volume(&self, crank_angle: f64) -> f64 {
        self.clearance_volume + self.piston_area * self.piston_position(crank_angle)
    }

    /// dV_cyl/dt = π·B²/4·v_cyl (m³/s) (Eq. 4.29).
    pub fn cylinder_volume_rate(&self, crank_angle: f64, omega: f64) -> f64 {
        self.piston_area * self.piston_velocity(crank_angle, omega)
    }

    /// d²V_cyl/dt² = π·B²/4·a_cyl (m³/s²) (Eq. 4.30).
    pub fn cylinder_volume_acceleration(&self, crank_angle: f64, omega: f64, alpha: f64) -> f64 {
        self.piston_area * self.piston_acceleration(crank_angle, omega, alpha)
    }

    /// Gas force on the piston, F_p = (P_cyl − P_case)·π·B²/4 (N), positive towards BDC
    /// (Eq. 4.35).
    ///
    /// `cylinder_pressure`, `crankcase_pressure`: absolute pressures (Pa).
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.0, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // 1 MPa over 0.1 MPa on a 72 mm bore: 0.9e6 · 0.00407150 m² = 3664.354 N
    /// let m = Mechanism::new(g).unwrap();
    /// assert!((m.piston_force(1.0e6, 1.0e5) - 3664.354).abs() < 1e-3);
    /// ```
    pub fn piston_force(&self, cylinder_pressure: f64, crankcase_pressure: f64) -> f64 {
        (cylinder_pressure - crankcase_pressure) * self.piston_area
    }

    /// Rod centre-of-mass position (x_G, y_G) (m) (Eq. 4.38–4.39):
    /// x_G = K·sin ψ − (L_c/L)·(K·sin ψ + O_t), y_G = K·cos ψ + (L_c/L)·√(L² − (K·sin ψ + O_t)²).
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.005, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.065 };
    /// // L_c = L/2 at ψ = 90°: x = 0.027 − 0.5·0.032 = 0.011, y = 0.5·0.126 = 0.063
    /// let m = Mechanism::new(g).unwrap();
    /// let (x, y) = m.rod_cg_position(std::f64::consts::FRAC_PI_2);
    /// assert!((x - 0.011).abs() < 1e-15 && (y - 0.063).abs() < 1e-15);
    /// ```
    pub fn rod_cg_position(&self, crank_angle: f64) -> (f64, f64) {
        let (s, c) = crank_angle.sin_cos();
        let u = self.k * s + self.offset;
        (
            self.k * s - self.cg_ratio * u,
            self.k * c + self.cg_ratio * self.root(s),
        )
    }

    /// Rod centre-of-mass velocity (m/s) (Eq. 4.40–4.41):
    /// v_x = ω·(1 − L_c/L)·K·cos ψ, v_y = −ω·A_G(ψ) with
    /// A_G = K·sin ψ + (L_c/L)·(K²·sin ψ·cos ψ + O_t·K·cos ψ)/√(L² − (K·sin ψ + O_t)²) (Eq. 4.44).
    pub fn rod_cg_velocity(&self, crank_angle: f64, omega: f64) -> (f64, f64) {
        let (s, c) = crank_angle.sin_cos();
        let (k, o, lambda) = (self.k, self.offset, self.cg_ratio);
        let a_g = k * s + lambda * (k * k * s * c + o * k * c) / self.root(s);
        (omega * (1.0 - lambda) * k * c, -omega * a_g)
    }

    /// Rod centre-of-mass acceleration (m/s²) (Eq. 4.42–4.46, corrected):
    /// a_x = (α·K·cos ψ − ω²·K·sin ψ)·(1 − L_c/L), a_y = −α·A_G − ω²·(B_G + C_G), with
    /// B_G = K·cos ψ + (L_c/L)·(K²cos²ψ − K²sin²ψ − O_t·K·sin ψ)/√S and
    /// C_G = (L_c/L)·K²·cos²ψ·(K·sin ψ + O_t)²/S^{3/2} (Eq. 4.46 corrected: the printed last term
    /// lacks K²), S = L² − (K·sin ψ + O_t)².
    pub fn rod_cg_acceleration(&self, crank_angle: f64, omega: f64, alpha: f64) -> (f64, f64) {
        let (s, c) = crank_angle.sin_cos();
        let (k, o, lambda) = (self.k, self.offset, self.cg_ratio);
        let u = k * s + o;
        let q = self.l2 - u * u;
        let root = q.sqrt();
        let a_g = k * s + lambda * (k * k * s * c + o * k * c) / root;
        let b_g = k * c + lambda * (k * k * c * c - k * k * s * s - o * k * s) / root;
        let c_g = lambda * k * k * c * c * u * u / (q * root);
        (
            (alpha * k * c - omega * omega * k * s) * (1.0 - lambda),
            -alpha * a_g - omega * omega * (b_g + c_g),
        )
    }

    /// Rod angle τ = −asin((K·sin ψ + O_t)/L) (rad) (Eq. 4.47), from the cylinder axis, positive
    /// in the direction of crank rotation.
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.03, rod_length: 0.12, crank_offset: 0.0,
    /// #     pin_offset: 0.03, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // K = 0.03, O_t = 0.03, L = 0.12 at ψ = 90°: −asin(0.06/0.12) = −30°
    /// let m = Mechanism::new(g).unwrap();
    /// assert!((m.rod_angle(std::f64::consts::FRAC_PI_2).to_degrees() + 30.0).abs() < 1e-12);
    /// ```
    pub fn rod_angle(&self, crank_angle: f64) -> f64 {
        -((self.k * crank_angle.sin() + self.offset) / self.l).asin()
    }

    /// A_τ(ψ) = K·cos ψ / (L·√(1 − (K·sin ψ + O_t)²/L²)) (dimensionless) (Eq. 4.50):
    /// the rod's angular speed per unit crank speed, A_τ = −dτ/dψ.
    pub fn rod_velocity_ratio(&self, crank_angle: f64) -> f64 {
        let (s, c) = crank_angle.sin_cos();
        let u = (self.k * s + self.offset) / self.l;
        self.k * c / (self.l * (1.0 - u * u).sqrt())
    }

    /// B_τ(ψ) = dA_τ/dψ = −K·sin ψ/√S + K²·cos²ψ·(K·sin ψ + O_t)/S^{3/2}, S = L² − (K·sin ψ + O_t)²
    /// (dimensionless) — derived here; the thesis leaves B_τ of Eq. 4.49 undefined.
    pub fn rod_acceleration_ratio(&self, crank_angle: f64) -> f64 {
        let (s, c) = crank_angle.sin_cos();
        let k = self.k;
        let u = k * s + self.offset;
        let q = self.l2 - u * u;
        let root = q.sqrt();
        -k * s / root + k * k * c * c * u / (q * root)
    }

    /// Rod angular velocity ω_τ = −ω·A_τ(ψ) (rad/s) (Eq. 4.48).
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.0, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// // zero offset, at TDC: ω_τ = −ω·K/L = −100·0.027/0.13 = −20.769 rad/s
    /// let m = Mechanism::new(g).unwrap();
    /// assert!((m.rod_angular_velocity(0.0, 100.0) + 2.7 / 0.13).abs() < 1e-12);
    /// ```
    pub fn rod_angular_velocity(&self, crank_angle: f64, omega: f64) -> f64 {
        -omega * self.rod_velocity_ratio(crank_angle)
    }

    /// Rod angular acceleration α_τ = −α·A_τ(ψ) − ω²·B_τ(ψ) (rad/s²) (Eq. 4.49, B_τ derived).
    pub fn rod_angular_acceleration(&self, crank_angle: f64, omega: f64, alpha: f64) -> f64 {
        -alpha * self.rod_velocity_ratio(crank_angle)
            - omega * omega * self.rod_acceleration_ratio(crank_angle)
    }

    /// √(L² − (K·sin ψ + O_t)²), the rod's projection on the cylinder axis (m).
    #[inline]
    fn root(&self, sin_psi: f64) -> f64 {
        let u = self.k * sin_psi + self.offset;
        (self.l2 - u * u).sqrt()
    }

    /// Every quantity of [`CylinderState`] at engine angle θ, speed ω and acceleration α.
    ///
    /// `engine_angle`: θ (rad), zero at this cylinder's TDC; `omega`: ω (rad/s);
    /// `alpha`: α (rad/s²). The shared terms (sin ψ, cos ψ, the root of Eq. 4.8 and its
    /// reciprocal) are computed once; one `sin_cos`, one `sqrt`, one division and one `asin`.
    ///
    /// ```
    /// # use vengine_analytic::{CrankGeometry, Mechanism};
    /// # let g = CrankGeometry { crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0,
    /// #     pin_offset: 0.005, bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04 };
    /// let m = Mechanism::new(g).unwrap();
    /// let s = m.evaluate(0.0, 942.4778, 0.0); // θ = 0 is TDC
    /// assert!(s.piston_position.abs() < 1e-16 && s.piston_velocity.abs() < 1e-12);
    /// ```
    #[inline]
    pub fn evaluate(&self, engine_angle: f64, omega: f64, alpha: f64) -> CylinderState {
        let psi = self.phi_tdc + engine_angle;
        let (s, c) = psi.sin_cos();
        self.evaluate_sin_cos(psi, s, c, omega, alpha)
    }

    /// [`Mechanism::evaluate`] from a known crank angle ψ and its sine and cosine.
    #[inline(always)]
    pub(crate) fn evaluate_sin_cos(
        &self,
        psi: f64,
        s: f64,
        c: f64,
        omega: f64,
        alpha: f64,
    ) -> CylinderState {
        let k = self.k;
        let lambda = self.cg_ratio;
        let omega2 = omega * omega;
        let ks = k * s;
        let kc = k * c;
        let u = ks + self.offset;
        let q = self.l2 - u * u;
        let root = q.sqrt();
        let inv = 1.0 / root;
        let inv_q = inv * inv;
        // A = K s + K c u / root            (Eq. 4.11)
        // B + C = K c + (K² c² L²/q − K s u) / root   (Eq. 4.12 + 4.13 corrected, combined)
        // A_τ = K c / root, B_τ = (K² c² u / q − K s) / root
        let kcu_inv = kc * u * inv;
        let velocity_ratio = ks + kcu_inv;
        let bc_tail = (self.k2l2 * c * c * inv_q - ks * u) * inv;
        let acceleration_ratio = kc + bc_tail;
        let rod_velocity_ratio = kc * inv;
        let rod_acceleration_ratio = (self.k2 * c * c * u * inv_q - ks) * inv;

        let pin_position = kc + root;
        let piston_position = self.pin_tdc - pin_position;
        let piston_velocity = omega * velocity_ratio;
        let piston_acceleration = alpha * velocity_ratio + omega2 * acceleration_ratio;

        // Rod centre of mass: A_G = K s + λ K c u / root, B_G + C_G = K c + λ·bc_tail
        let a_g = ks + lambda * kcu_inv;
        let bc_g = kc + lambda * bc_tail;
        let one_minus = 1.0 - lambda;

        CylinderState {
            crank_angle: psi,
            pin_position,
            pin_velocity: -piston_velocity,
            pin_acceleration: -piston_acceleration,
            piston_position,
            piston_velocity,
            piston_acceleration,
            velocity_ratio,
            acceleration_ratio,
            volume: self.clearance_volume + self.piston_area * piston_position,
            volume_rate: self.piston_area * piston_velocity,
            volume_acceleration: self.piston_area * piston_acceleration,
            area: self.area_at_tdc + self.bore_perimeter * piston_position,
            area_rate: self.bore_perimeter * piston_velocity,
            area_acceleration: self.bore_perimeter * piston_acceleration,
            rod_cg_x: ks - lambda * u,
            rod_cg_y: kc + lambda * root,
            rod_cg_vx: omega * one_minus * kc,
            rod_cg_vy: -omega * a_g,
            rod_cg_ax: one_minus * (alpha * kc - omega2 * ks),
            rod_cg_ay: -alpha * a_g - omega2 * bc_g,
            rod_angle: -(u * self.inverse_l).asin(),
            rod_angular_velocity: -omega * rod_velocity_ratio,
            rod_angular_acceleration: -alpha * rod_velocity_ratio - omega2 * rod_acceleration_ratio,
        }
    }

    /// Evaluates θ₀, θ₀ + Δθ, θ₀ + 2Δθ, … into `out` (one state per element), at constant ω, α.
    ///
    /// The fast path for tables and sweeps: sin ψ and cos ψ advance by the exact rotation
    /// through Δθ and are re-anchored on a direct `sin_cos` every 16 points, so the drift stays
    /// a few ulps. Agrees with [`Mechanism::evaluate`] to ~1e-14 relative.
    pub fn evaluate_uniform(
        &self,
        start_angle: f64,
        step: f64,
        omega: f64,
        alpha: f64,
        out: &mut [CylinderState],
    ) {
        const ANCHOR: usize = 16;
        let (step_s, step_c) = step.sin_cos();
        for (block_index, block) in out.chunks_mut(ANCHOR).enumerate() {
            let first = block_index * ANCHOR;
            let psi0 = self.phi_tdc + start_angle + first as f64 * step;
            let (mut s, mut c) = psi0.sin_cos();
            for (j, state) in block.iter_mut().enumerate() {
                let psi = self.phi_tdc + start_angle + (first + j) as f64 * step;
                *state = self.evaluate_sin_cos(psi, s, c, omega, alpha);
                let next_s = s * step_c + c * step_s;
                c = c * step_c - s * step_s;
                s = next_s;
            }
        }
    }
}

/// Compression-ratio equivalence r_equ = V₀ / V_new (dimensionless) (Eq. 8.3), exact.
///
/// `previous_volume`: V₀ at the start of the step (m³); `new_volume`: V_new at its end (m³).
/// The isentropic step is then P_new = P₀·r_equ^k, T_new = T₀·r_equ^(k−1) (Eq. 8.1–8.2).
///
/// ```
/// use vengine_analytic::compression_ratio_equivalence;
/// assert_eq!(compression_ratio_equivalence(2.0e-4, 1.6e-4), 1.25);
/// ```
pub fn compression_ratio_equivalence(previous_volume: f64, new_volume: f64) -> f64 {
    previous_volume / new_volume
}

/// Compression-ratio equivalence in rate form, r_equ = 1 − (dV/dt)·Δt / V_new (Eq. 8.4–8.5).
///
/// `new_volume`: V_new (m³); `volume_rate`: dV/dt at the new point (m³/s); `time_step`: Δt (s).
/// It reconstructs V₀ = V_new − (dV/dt)·Δt, so its error against the exact form is
/// ½·(d²V/dt²)·Δt² / V_new: second order in the step.
///
/// ```
/// use vengine_analytic::compression_ratio_equivalence_from_rate;
/// // V_new = 1.6e-4 m³ shrinking at 0.4 m³/s over 1e-4 s: 1 + 0.4e-4/1.6e-4 = 1.25
/// assert!((compression_ratio_equivalence_from_rate(1.6e-4, -0.4, 1e-4) - 1.25).abs() < 1e-12);
/// ```
pub fn compression_ratio_equivalence_from_rate(
    new_volume: f64,
    volume_rate: f64,
    time_step: f64,
) -> f64 {
    1.0 - volume_rate * time_step / new_volume
}
