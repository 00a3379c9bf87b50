//! The mean-value engine model of the thesis' Ch. 2.3, fitted to maps the cycle-by-cycle model
//! made: the intake manifold as a filling–emptying volume (Eq. 2.1),
//! dp_m/dt = (ṁ_th − ṁ_cyl)·R·T_m/V_m, the throttle an isentropic orifice (Eq. 2.2–2.4,
//! corrected), the cylinders' draw the speed–density equation (Eq. 2.5),
//! ṁ_cyl = η_v(p_m, N)·p_m·V_d/(R·T_m)·N/120, and the torque a map T(p_m, N). η_v and T are
//! the map's own tables ([`MapTable`], as an ECU holds them) or least-squares polynomial
//! surfaces in (p_m, N) ([`Surface`]): what a calibration engineer would load into a
//! mean-value model from a test bed.

use crate::engine_cycle::Load;
use crate::error::AnalyticError;
use crate::flow::{orifice_mass_flow, OrificeGas};
use std::f64::consts::PI;

/// A polynomial in manifold pressure p (Pa) and speed N (rev/min) of degree up to 2 in each,
/// with a 1/p term, z = Σ c_ij·P^i·S^j over its terms (i, j), with P = p/1e5 and S = N/1000
/// for conditioning.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    /// The terms' powers (i of P, from −1; j of S).
    pub terms: Vec<(i32, u32)>,
    /// Their coefficients.
    pub coefficients: Vec<f64>,
}

impl Surface {
    /// The value at p (Pa), N (rev/min).
    ///
    /// ```
    /// use vengine_analytic::Surface;
    /// // z = 0.5 + 0.2·P + 0.1·P·S at 0.5 bar, 2000 rpm: 0.5 + 0.1 + 0.1 = 0.7
    /// let s = Surface { terms: vec![(0, 0), (1, 0), (1, 1)], coefficients: vec![0.5, 0.2, 0.1] };
    /// assert!((s.at(0.5e5, 2000.0) - 0.7).abs() < 1e-15);
    /// ```
    pub fn at(&self, pressure: f64, speed_rpm: f64) -> f64 {
        let (p, n) = (pressure * 1e-5, speed_rpm * 1e-3);
        self.terms
            .iter()
            .zip(&self.coefficients)
            .map(|(&(i, j), c)| c * p.powi(i) * n.powi(j as i32))
            .sum()
    }
}

/// The terms (i, j) of the [`Surface`] that [`fit_surface`] fits to points (p (Pa), N
/// (rev/min), z): the powers of P up to the points' distinct pressures less one, of S up to
/// their distinct speeds less one, at most 2 in all, and P^−1 where they span four pressures
/// or more. A fit needs at least as many points as terms.
///
/// ```
/// use vengine_analytic::surface_terms;
/// // two speeds, four pressures: 1, S, P, P·S, P², 1/P
/// let pts = [(0.3e5, 1e3, 0.0), (0.5e5, 1e3, 0.0), (0.7e5, 3e3, 0.0), (0.9e5, 3e3, 0.0)];
/// assert_eq!(surface_terms(&pts), vec![(0, 0), (0, 1), (1, 0), (1, 1), (2, 0), (-1, 0)]);
/// ```
pub fn surface_terms(points: &[(f64, f64, f64)]) -> Vec<(i32, u32)> {
    let distinct = |f: &dyn Fn(&(f64, f64, f64)) -> f64| {
        let mut v: Vec<f64> = points.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        v.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs().max(1.0));
        v.len()
    };
    let (np, nn) = (distinct(&|q| q.0), distinct(&|q| q.1));
    let (dp, dn) = ((np.max(1) - 1).min(2) as u32, (nn.max(1) - 1).min(2) as u32);
    let mut terms: Vec<(i32, u32)> = (0..=dp)
        .flat_map(|i| (0..=dn).map(move |j| (i as i32, j)))
        .filter(|(i, j)| *i as u32 + j <= 2)
        .collect();
    if np >= 4 {
        terms.push((-1, 0));
    }
    terms
}

/// Fits a [`Surface`] to points (p (Pa), N (rev/min), z) by least squares: the full quadratic
/// in (P, S) where the points span at least three pressures and three speeds, fewer terms
/// where they span fewer (one speed: a quadratic in P alone, valid at that speed), and a 1/P
/// term where they span four pressures or more (for η_v: the residual gas's share, which grows
/// as the manifold pressure falls below the exhaust's, goes as p_e/p_m; on the built-in
/// engine's map it takes the fit's residual from 0.020 to 0.009). Returns the surface and the
/// root-mean-square residual.
///
/// ```
/// use vengine_analytic::fit_surface;
/// // points on z = 1 + 2·P − 0.5·S² are fitted exactly
/// let mut pts = Vec::new();
/// for p in [0.3e5, 0.6e5, 0.9e5] {
///     for n in [1000.0, 3000.0, 5000.0] {
///         pts.push((p, n, 1.0 + 2.0 * p * 1e-5 - 0.5 * (n * 1e-3f64).powi(2)));
///     }
/// }
/// let (s, rms) = fit_surface(&pts).unwrap();
/// assert!(rms < 1e-12 && (s.at(0.45e5, 2000.0) - (1.0 + 0.9 - 2.0)).abs() < 1e-10);
/// ```
pub fn fit_surface(points: &[(f64, f64, f64)]) -> Result<(Surface, f64), AnalyticError> {
    if points
        .iter()
        .any(|(p, n, z)| !(p.is_finite() && n.is_finite() && z.is_finite()))
    {
        return Err(AnalyticError::OutOfRange {
            parameter: "points",
            value: f64::NAN,
            reason: "every point must be finite".into(),
        });
    }
    let terms = surface_terms(points);
    let k = terms.len();
    if points.len() < k {
        return Err(AnalyticError::OutOfRange {
            parameter: "points",
            value: points.len() as f64,
            reason: format!("too few for the {k} terms of the surface"),
        });
    }
    // normal equations AᵀA·c = Aᵀz, solved by Gaussian elimination with partial pivoting
    let row = |&(p, n, _): &(f64, f64, f64)| -> Vec<f64> {
        let (p, n) = (p * 1e-5, n * 1e-3);
        terms
            .iter()
            .map(|&(i, j)| p.powi(i) * n.powi(j as i32))
            .collect()
    };
    let mut m = vec![vec![0.0; k + 1]; k];
    for q in points {
        let r = row(q);
        for a in 0..k {
            for b in 0..k {
                m[a][b] += r[a] * r[b];
            }
            m[a][k] += r[a] * q.2;
        }
    }
    // each column's largest entry before elimination: a column that is a combination of the
    // earlier ones is eliminated to its rounding below the diagonal, whatever rows were
    // swapped, so its largest remaining entry against this scale tells a singular fit (the
    // built-in engine's map keeps 2.4e-4 of it at least; pressures a millionth apart, 1e-15)
    let scale: Vec<f64> = (0..k)
        .map(|col| m.iter().map(|row| row[col].abs()).fold(0.0, f64::max))
        .collect();
    for col in 0..k {
        let pivot = (col..k)
            .max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))
            .expect("rows");
        let largest = m[pivot][col].abs();
        // (NaN where squares of huge values overflowed)
        if largest <= 1e-12 * scale[col] || largest.is_nan() {
            return Err(AnalyticError::OutOfRange {
                parameter: "points",
                value: points.len() as f64,
                reason: "do not determine the surface (singular fit)".into(),
            });
        }
        m.swap(col, pivot);
        let pivot_row = m[col].clone();
        for (r, row) in m.iter_mut().enumerate() {
            if r != col {
                let f = row[col] / pivot_row[col];
                for (x, p) in row.iter_mut().zip(&pivot_row).skip(col) {
                    *x -= f * p;
                }
            }
        }
    }
    let coefficients: Vec<f64> = (0..k).map(|i| m[i][k] / m[i][i]).collect();
    let surface = Surface {
        terms,
        coefficients,
    };
    let rms = (points
        .iter()
        .map(|&(p, n, z)| (surface.at(p, n) - z).powi(2))
        .sum::<f64>()
        / points.len() as f64)
        .sqrt();
    Ok((surface, rms))
}

/// A map as the calibration tables of an ECU hold it: at each of its speeds a curve of z
/// against manifold pressure, linear between its points (and along its end segments beyond
/// them); between speeds linear in speed, beyond the first and last speed their curve.
/// Exact at every mapped point.
#[derive(Debug, Clone, PartialEq)]
pub struct MapTable {
    /// The speeds (rev/min), rising.
    pub speeds: Vec<f64>,
    /// At each speed, (p (Pa), z) with p rising, at least two points.
    pub curves: Vec<Vec<(f64, f64)>>,
}

impl MapTable {
    /// The table of points (p (Pa), N (rev/min), z): grouped by speed, each curve sorted by
    /// pressure. Refused: non-finite points, a speed with fewer than two distinct pressures.
    ///
    /// ```
    /// use vengine_analytic::MapTable;
    /// let t = MapTable::new(&[(0.4e5, 1000.0, 0.6), (0.8e5, 1000.0, 0.8),
    ///                         (0.4e5, 3000.0, 0.7), (0.8e5, 3000.0, 0.9)]).unwrap();
    /// // halfway in both: the mean of the four corners, 0.75
    /// assert!((t.at(0.6e5, 2000.0) - 0.75).abs() < 1e-15);
    /// assert_eq!(t.at(0.8e5, 3000.0), 0.9);
    /// ```
    pub fn new(points: &[(f64, f64, f64)]) -> Result<Self, AnalyticError> {
        let refuse = |value: f64, reason: &str| AnalyticError::OutOfRange {
            parameter: "points",
            value,
            reason: reason.into(),
        };
        if points
            .iter()
            .any(|(p, n, z)| !(p.is_finite() && n.is_finite() && z.is_finite()))
        {
            return Err(refuse(f64::NAN, "every point must be finite"));
        }
        let mut speeds: Vec<f64> = points.iter().map(|q| q.1).collect();
        speeds.sort_by(f64::total_cmp);
        speeds.dedup();
        if speeds.is_empty() {
            return Err(refuse(0.0, "a table needs points"));
        }
        let mut curves = Vec::with_capacity(speeds.len());
        for &n in &speeds {
            let mut curve: Vec<(f64, f64)> = points
                .iter()
                .filter(|q| q.1 == n)
                .map(|q| (q.0, q.2))
                .collect();
            curve.sort_by(|a, b| a.0.total_cmp(&b.0));
            curve.dedup_by(|a, b| a.0 == b.0);
            if curve.len() < 2 {
                return Err(AnalyticError::OutOfRange {
                    parameter: "speed_rpm",
                    value: n,
                    reason: "the table needs at least two distinct pressures at each speed".into(),
                });
            }
            curves.push(curve);
        }
        Ok(Self { speeds, curves })
    }

    fn curve_at(curve: &[(f64, f64)], p: f64) -> f64 {
        let k = curve.partition_point(|q| q.0 < p).clamp(1, curve.len() - 1);
        let ((p0, z0), (p1, z1)) = (curve[k - 1], curve[k]);
        z0 + (z1 - z0) * (p - p0) / (p1 - p0)
    }

    /// The value at p (Pa), N (rev/min).
    pub fn at(&self, pressure: f64, speed_rpm: f64) -> f64 {
        let s = &self.speeds;
        if s.len() == 1 || speed_rpm <= s[0] {
            return Self::curve_at(&self.curves[0], pressure);
        }
        if speed_rpm >= s[s.len() - 1] {
            return Self::curve_at(&self.curves[s.len() - 1], pressure);
        }
        let k = s.partition_point(|&n| n < speed_rpm).clamp(1, s.len() - 1);
        let f = (speed_rpm - s[k - 1]) / (s[k] - s[k - 1]);
        let (a, b) = (
            Self::curve_at(&self.curves[k - 1], pressure),
            Self::curve_at(&self.curves[k], pressure),
        );
        a + f * (b - a)
    }
}

/// How a mean-value engine holds one of its maps.
#[derive(Debug, Clone, PartialEq)]
pub enum Calibration {
    /// A least-squares polynomial surface.
    Polynomial(Surface),
    /// The map's points themselves, interpolated.
    Table(MapTable),
}

impl Calibration {
    /// The value at p (Pa), N (rev/min).
    pub fn at(&self, pressure: f64, speed_rpm: f64) -> f64 {
        match self {
            Self::Polynomial(s) => s.at(pressure, speed_rpm),
            Self::Table(t) => t.at(pressure, speed_rpm),
        }
    }
}

/// A mean-value engine (Ch. 2.3) at its fitted maps.
#[derive(Debug, Clone, PartialEq)]
pub struct MeanValueEngine {
    /// Engine displacement V_d, all cylinders (m³), > 0.
    pub displacement: f64,
    /// Manifold volume V_m (m³), > 0.
    pub manifold_volume: f64,
    /// Manifold temperature T_m (K), held (the model is isothermal), > 0.
    pub manifold_temperature: f64,
    /// The charge's gas constant R (J/(kg·K)) and ratio of specific heats γ.
    pub gas: OrificeGas,
    /// η_v(p_m, N) against the manifold's density (Eq. 2.5).
    pub volumetric_efficiency: Calibration,
    /// Torque T(p_m, N) (N·m).
    pub torque: Calibration,
}

/// One instant of a mean-value run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanValueState {
    /// Time (s).
    pub time: f64,
    /// Manifold pressure (Pa).
    pub manifold_pressure: f64,
    /// Throttle flow (kg/s).
    pub throttle_flow: f64,
    /// The cylinders' draw, Eq. 2.5 (kg/s).
    pub cylinder_flow: f64,
    /// Torque (N·m).
    pub torque: f64,
    /// The port wall's fuel film m_ff (kg; 0 without one).
    pub film: f64,
    /// The fuel reaching the cylinders, ṁ_f = (1 − X)·ṁ_fi + m_ff/τ (kg/s; 0 without a film).
    pub fuel_flow: f64,
    /// Engine speed (rev/min).
    pub speed_rpm: f64,
    /// The load's torque on the crankshaft (N·m, positive with rotation; NaN at a held speed).
    pub load_torque: f64,
}

/// How a mean-value run's speed goes.
#[derive(Clone, Copy)]
pub enum MeanValueSpeed<'a> {
    /// Held at N (rev/min).
    Held(f64),
    /// Prescribed: N(t) (rev/min) at time t (s), positive.
    Prescribed(&'a dyn Fn(f64) -> f64),
    /// Free from N (rev/min) under the crankshaft's torque balance.
    Free(f64, MeanValueCrankshaft),
}

/// The mean-value engine's crankshaft free under its torque map: J·dω/dt = T(p_m, N) + T_load
/// (the mean-value model's rotational dynamics, its torque the cycle's mean, so its inertia
/// the cycle's mean too).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanValueCrankshaft {
    /// The engine's inertia at the crankshaft (kg·m², > 0): the crankshaft's with the cycle's
    /// mean of the pistons' and rods' reduced inertia; a dynamometer adds its rotor's.
    pub inertia: f64,
    /// What the crankshaft drives.
    pub load: Load,
}

/// The fuel of a mean-value engine: injection for the air the speed–density equation
/// estimates, ṁ_fi = ṁ_cyl/AFR, through the x–τ wall film (Eq. 2.6–2.8, corrected):
/// dm_ff/dt = X·ṁ_fi − m_ff/τ, ṁ_f = (1 − X)·ṁ_fi + m_ff/τ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanValueFuel {
    /// The air–fuel ratio the injection aims at, > 0.
    pub target_ratio: f64,
    /// X, in [0, 1).
    pub wall_fraction: f64,
    /// τ (s), > 0.
    pub time_constant: f64,
}

impl MeanValueEngine {
    /// The cylinders' draw ṁ_cyl = η_v·p_m·V_d/(R·T_m)·N/120 (kg/s) at p_m (Pa), N (rev/min)
    /// (Eq. 2.5).
    pub fn cylinder_flow(&self, pressure: f64, speed_rpm: f64) -> f64 {
        self.volumetric_efficiency.at(pressure, speed_rpm) * pressure * self.displacement
            / (self.gas.gas_constant * self.manifold_temperature)
            * speed_rpm
            / 120.0
    }

    /// dp_m/dt = (ṁ_th − ṁ_cyl)·R·T_m/V_m (Pa/s) (Eq. 2.1) with the throttle's effective
    /// area `throttle_area` (m²) from `ambient` (p (Pa), T (K)); returns it with the flows.
    pub fn pressure_rate(
        &self,
        pressure: f64,
        speed_rpm: f64,
        throttle_area: f64,
        ambient: (f64, f64),
    ) -> Result<(f64, f64, f64), AnalyticError> {
        let throttle = if throttle_area == 0.0 {
            0.0
        } else {
            orifice_mass_flow(
                1.0,
                throttle_area,
                ambient.0,
                ambient.1,
                pressure,
                self.manifold_temperature,
                self.gas,
            )?
        };
        let cylinders = self.cylinder_flow(pressure, speed_rpm);
        Ok((
            (throttle - cylinders) * self.gas.gas_constant * self.manifold_temperature
                / self.manifold_volume,
            throttle,
            cylinders,
        ))
    }

    /// Runs the model at constant speed N (rev/min) from manifold pressure `start` (Pa) for
    /// `duration` (s) in steps of `step` (s) (classical Runge–Kutta), the throttle's effective
    /// area `throttle(t)` (m²) and the ambient (p, T) upstream: one state per step, the first
    /// at t = 0. With `fuel` the wall film runs beside the manifold from its steady state at
    /// `start`, m_ff = X·ṁ_fi·τ.
    #[allow(clippy::too_many_arguments)]
    pub fn run(
        &self,
        speed_rpm: f64,
        ambient: (f64, f64),
        throttle: &dyn Fn(f64) -> f64,
        start: f64,
        duration: f64,
        step: f64,
        fuel: Option<MeanValueFuel>,
    ) -> Result<Vec<MeanValueState>, AnalyticError> {
        self.run_with_speed(
            MeanValueSpeed::Held(speed_rpm),
            ambient,
            throttle,
            start,
            duration,
            step,
            fuel,
        )
    }

    /// [`MeanValueEngine::run`] at a held, prescribed or free speed: free, the crankshaft
    /// turns under its torque balance from its starting speed (the speed and a dynamometer's
    /// integrator are then states beside the manifold's; a speed that falls to zero stops the
    /// run with an error, as does a prescribed speed that is not positive).
    ///
    /// ```
    /// use vengine_analytic::*;
    /// // a torque map of 50 N·m everywhere against a 20 N·m load on 0.3 kg·m²: the speed
    /// // rises by 30/0.3 = 100 rad/s², 10 rad/s in 0.1 s (Runge–Kutta exact for a line)
    /// let constant = |z: f64| Calibration::Polynomial(Surface { terms: vec![(0, 0)], coefficients: vec![z] });
    /// let engine = MeanValueEngine { displacement: 1.6e-3, manifold_volume: 3e-3,
    ///     manifold_temperature: 300.0, gas: OrificeGas { gas_constant: 287.0, gamma: 1.4 },
    ///     volumetric_efficiency: constant(0.8), torque: constant(50.0) };
    /// let crankshaft = MeanValueCrankshaft { inertia: 0.3, load: Load::Torque(20.0) };
    /// let run = engine.run_with_speed(MeanValueSpeed::Free(3000.0, crankshaft), (1e5, 300.0),
    ///     &|_| 1e-4, 0.5e5, 0.1, 1e-3, None).unwrap();
    /// let gained = (run[100].speed_rpm - 3000.0) * std::f64::consts::PI / 30.0;
    /// assert!((gained - 10.0).abs() < 1e-9);
    /// ```
    #[allow(clippy::too_many_arguments)]
    pub fn run_with_speed(
        &self,
        speed: MeanValueSpeed,
        ambient: (f64, f64),
        throttle: &dyn Fn(f64) -> f64,
        start: f64,
        duration: f64,
        step: f64,
        fuel: Option<MeanValueFuel>,
    ) -> Result<Vec<MeanValueState>, AnalyticError> {
        let (speed_rpm, crankshaft, prescribed) = match speed {
            MeanValueSpeed::Held(n) => (n, None, None),
            MeanValueSpeed::Prescribed(f) => (f(0.0), None, Some(f)),
            MeanValueSpeed::Free(n, c) => (n, Some(c), None),
        };
        if !(speed_rpm.is_finite() && speed_rpm > 0.0) {
            return Err(AnalyticError::OutOfRange {
                parameter: "speed",
                value: speed_rpm,
                reason: "must be a positive speed".into(),
            });
        }
        if let Some(c) = crankshaft {
            if !(c.inertia.is_finite() && c.inertia > 0.0) {
                return Err(AnalyticError::OutOfRange {
                    parameter: "inertia",
                    value: c.inertia,
                    reason: "must be positive".into(),
                });
            }
            c.load.validated()?;
        }
        if let Some(f) = fuel {
            if !(f.target_ratio > 0.0
                && f.target_ratio.is_finite()
                && (0.0..1.0).contains(&f.wall_fraction)
                && f.time_constant > 0.0
                && f.time_constant.is_finite())
            {
                return Err(AnalyticError::OutOfRange {
                    parameter: "fuel",
                    value: f.wall_fraction,
                    reason: "needs a positive ratio, X in [0, 1) and τ > 0".into(),
                });
            }
        }
        if !(step > 0.0 && duration >= 0.0 && step.is_finite() && duration.is_finite()) {
            return Err(AnalyticError::OutOfRange {
                parameter: "step",
                value: step,
                reason: "needs a positive step and a duration of at least 0".into(),
            });
        }
        // the state: p_m, m_ff, ω (rad/s), a dynamometer's integrator (rad)
        type State = [f64; 4];
        // dy/dt with the flows (throttle, cylinders, fuel) and the load's torque at (t, y)
        let rate = |t: f64, y: &State| {
            let [p, film, omega, integral] = *y;
            let rpm = match crankshaft {
                None => match prescribed {
                    None => speed_rpm,
                    Some(f) => {
                        let n = f(t);
                        if !(n.is_finite() && n > 0.0) {
                            return Err(AnalyticError::OutOfRange {
                                parameter: "speed",
                                value: n,
                                reason: "a prescribed speed must be finite and positive".into(),
                            });
                        }
                        n
                    }
                },
                Some(_) if omega.is_finite() && omega > 0.0 => omega * 30.0 / PI,
                Some(_) => {
                    return Err(AnalyticError::OutOfRange {
                        parameter: "speed",
                        value: omega,
                        reason: "the crankshaft stopped: the engine stalled under its load".into(),
                    })
                }
            };
            let (dp, th, cyl) = self.pressure_rate(p, rpm, throttle(t), ambient)?;
            let (dfilm, fuel) = match fuel {
                None => (0.0, 0.0),
                Some(f) => {
                    let injected = cyl / f.target_ratio;
                    (
                        f.wall_fraction * injected - film / f.time_constant,
                        (1.0 - f.wall_fraction) * injected + film / f.time_constant,
                    )
                }
            };
            let (domega, dintegral, load) = match crankshaft {
                None => (0.0, 0.0, f64::NAN),
                Some(c) => {
                    let (load, integrating) = c.load.torque(omega, integral);
                    (
                        (self.torque.at(p, rpm) + load) / (c.inertia + c.load.inertia()),
                        c.load.integrator_rate(omega, integrating),
                        load,
                    )
                }
            };
            Ok::<_, AnalyticError>(([dp, dfilm, domega, dintegral], th, cyl, fuel, load, rpm))
        };
        let state = |t: f64, y: &State| -> Result<MeanValueState, AnalyticError> {
            let (_, th, cyl, fuel, load, rpm) = rate(t, y)?;
            Ok(MeanValueState {
                time: t,
                manifold_pressure: y[0],
                throttle_flow: th,
                cylinder_flow: cyl,
                torque: self.torque.at(y[0], rpm),
                film: y[1],
                fuel_flow: fuel,
                speed_rpm: rpm,
                load_torque: load,
            })
        };
        let along = |y: &State, h: f64, k: &State| -> State {
            [
                y[0] + h * k[0],
                y[1] + h * k[1],
                y[2] + h * k[2],
                y[3] + h * k[3],
            ]
        };
        let steps = (duration / step).round() as usize;
        let mut out = Vec::with_capacity(steps + 1);
        let film = match fuel {
            None => 0.0,
            Some(f) => {
                f.wall_fraction * self.cylinder_flow(start, speed_rpm) / f.target_ratio
                    * f.time_constant
            }
        };
        let integral = match crankshaft.map(|c| c.load) {
            Some(Load::Dynamometer(d)) => d.error_integral,
            _ => 0.0,
        };
        let mut y: State = [start, film, speed_rpm * PI / 30.0, integral];
        out.push(state(0.0, &y)?);
        // a stage's manifold pressure through zero is the step's fault: too long for the
        // manifold's filling and emptying (explicit Runge–Kutta beyond its stability)
        let manifold_volume = self.manifold_volume;
        let past = |y: &State, e: AnalyticError| {
            if y[0].is_finite() && y[0] > 0.0 {
                e
            } else {
                AnalyticError::OutOfRange {
                    parameter: "step",
                    value: step,
                    reason: format!(
                        "too long for the manifold of {manifold_volume:e} m³: its pressure went \
                         through zero within a step (a shorter step or a larger manifold)"
                    ),
                }
            }
        };
        let stage = |t: f64, y: &State| rate(t, y).map(|r| r.0).map_err(|e| past(y, e));
        for k in 0..steps {
            let t = k as f64 * step;
            let k1 = stage(t, &y)?;
            let k2 = stage(t + 0.5 * step, &along(&y, 0.5 * step, &k1))?;
            let k3 = stage(t + 0.5 * step, &along(&y, 0.5 * step, &k2))?;
            let k4 = stage(t + step, &along(&y, step, &k3))?;
            for j in 0..4 {
                y[j] += step / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
            out.push(state((k + 1) as f64 * step, &y).map_err(|e| past(&y, e))?);
        }
        Ok(out)
    }
}
