//! The burn's dependence on the mixture: the laminar flame speed of Metghalchi and Keck with
//! the dilution law of Rhodes and Keck, the air's viscosity by Sutherland's law, and the scaling
//! of the Wiebe burn's duration and ignition delay with them.
//!
//! The thesis' SIES framework gives the burn no model; the issue asks for its delay and duration
//! "from maps or correlations". A map against speed alone (`--burn-map`) cannot see load,
//! residual gas or mixture strength, so the spark of best torque barely moves across a map's
//! load range. The scaling here makes the given delay and duration hold at a stated reference
//! mixture and stretches them elsewhere by the characteristic burn time of the turbulent
//! entrainment model (Blizard and Keck; Tabaczynski): the eddies of the Taylor microscale λ_T
//! burn up in τ_b = λ_T/S_L, and with λ_T ∝ (ν·L/u′)^½ and the turbulence u′ set by the speed and
//! geometry, the flame's development time goes as τ_b^⅔·(L/u′)^⅓ ∝ ν^⅓·S_L^−⅔ at a given speed.
//! Both the delay and the duration are scaled by that factor.

use crate::error::AnalyticError;

/// One atmosphere (Pa), the flame-speed correlation's reference pressure.
const ATMOSPHERE: f64 = 101_325.0;
/// The flame-speed correlation's reference temperature (K).
const ROOM: f64 = 298.0;

fn bad(parameter: &'static str, value: f64, reason: impl Into<String>) -> AnalyticError {
    AnalyticError::OutOfRange {
        parameter,
        value,
        reason: reason.into(),
    }
}

/// A fuel's coefficients in Metghalchi and Keck's laminar flame speed at 298 K and 1 atm,
/// S_L0 = B_m + B_φ·(φ − φ_m)² (Combustion and Flame 48, 1982; Heywood, *Internal Combustion
/// Engine Fundamentals*, 1988, Table 9.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlameSpeedFuel {
    /// φ_m, the equivalence ratio of the fastest flame.
    pub peak_equivalence_ratio: f64,
    /// B_m, the fastest flame's speed (m/s), > 0.
    pub peak_speed: f64,
    /// B_φ (m/s), < 0: how fast the speed falls away from φ_m.
    pub curvature: f64,
}

impl FlameSpeedFuel {
    /// Gasoline (the reference fuel RMFD-303, indolene): φ_m = 1.13, B_m = 27.58 cm/s,
    /// B_φ = −78.34 cm/s.
    pub const GASOLINE: Self = Self {
        peak_equivalence_ratio: 1.13,
        peak_speed: 0.2758,
        curvature: -0.7834,
    };
    /// Isooctane: φ_m = 1.13, B_m = 26.32 cm/s, B_φ = −84.72 cm/s.
    pub const ISOOCTANE: Self = Self {
        peak_equivalence_ratio: 1.13,
        peak_speed: 0.2632,
        curvature: -0.8472,
    };
    /// Propane: φ_m = 1.08, B_m = 34.22 cm/s, B_φ = −138.65 cm/s.
    pub const PROPANE: Self = Self {
        peak_equivalence_ratio: 1.08,
        peak_speed: 0.3422,
        curvature: -1.3865,
    };
    /// Methanol: φ_m = 1.11, B_m = 36.92 cm/s, B_φ = −140.51 cm/s.
    pub const METHANOL: Self = Self {
        peak_equivalence_ratio: 1.11,
        peak_speed: 0.3692,
        curvature: -1.4051,
    };
}

/// The unburned mixture a flame runs into: its state and make-up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlameMixture {
    /// Pressure (Pa), > 0.
    pub pressure: f64,
    /// Temperature of the unburned gas (K), > 0.
    pub temperature: f64,
    /// Mass fraction of burned gas in it (residual and recirculated), in [0, 1).
    pub diluent_fraction: f64,
    /// Fuel–air equivalence ratio φ = 1/λ, > 0.
    pub equivalence_ratio: f64,
}

impl FlameMixture {
    fn check(&self) -> Result<(), AnalyticError> {
        if !(self.pressure.is_finite() && self.pressure > 0.0) {
            return Err(bad("flame_pressure", self.pressure, "must be positive"));
        }
        if !(self.temperature.is_finite() && self.temperature > 0.0) {
            return Err(bad(
                "flame_temperature",
                self.temperature,
                "must be positive",
            ));
        }
        if !(0.0..1.0).contains(&self.diluent_fraction) {
            return Err(bad(
                "diluent_fraction",
                self.diluent_fraction,
                "must be in [0, 1)",
            ));
        }
        if !(self.equivalence_ratio.is_finite() && self.equivalence_ratio > 0.0) {
            return Err(bad(
                "equivalence_ratio",
                self.equivalence_ratio,
                "must be positive",
            ));
        }
        Ok(())
    }
}

/// The laminar flame speed S_L (m/s) of `fuel` into `mixture`.
///
/// S_L = S_L0(φ)·(T_u/298 K)^α·(p/1 atm)^β·(1 − 2.06·x_d^0.77), with S_L0 = B_m + B_φ·(φ −
/// φ_m)², α = 2.18 − 0.8·(φ − 1) and β = −0.16 + 0.22·(φ − 1) (Metghalchi and Keck 1982; the
/// dilution factor of Rhodes and Keck, SAE 850047, 1985; both as Heywood 1988 gives them in
/// ch. 9).
/// Measured for φ 0.8–1.5, 0.4–50 atm, 298–700 K and diluent fractions to about 0.2; beyond,
/// it is extrapolated.
///
/// # Errors
/// A state that is not physical, or a mixture the correlation gives no flame (S_L ≤ 0): too
/// lean or rich for S_L0, or diluted past the factor's zero at x_d ≈ 0.39.
///
/// ```
/// use vengine_analytic::{laminar_flame_speed, FlameMixture, FlameSpeedFuel};
/// // gasoline, stoichiometric, 298 K and 1 atm, no diluent: 0.2758 − 0.7834·0.13² m/s
/// let room = FlameMixture {
///     pressure: 101_325.0,
///     temperature: 298.0,
///     diluent_fraction: 0.0,
///     equivalence_ratio: 1.0,
/// };
/// let s = laminar_flame_speed(&FlameSpeedFuel::GASOLINE, &room).unwrap();
/// assert!((s - 0.262_560_54).abs() < 1e-9);
/// // a fifth of it burned gas: times 1 − 2.06·0.2^0.77 = 0.403 432
/// let diluted = FlameMixture { diluent_fraction: 0.2, ..room };
/// let d = laminar_flame_speed(&FlameSpeedFuel::GASOLINE, &diluted).unwrap();
/// assert!((d / s - 0.403_431_5).abs() < 1e-6);
/// ```
pub fn laminar_flame_speed(
    fuel: &FlameSpeedFuel,
    mixture: &FlameMixture,
) -> Result<f64, AnalyticError> {
    match flame(fuel, mixture)? {
        Flame::Speed(s) => Ok(s),
        Flame::TooLeanOrRich => Err(bad(
            "equivalence_ratio",
            mixture.equivalence_ratio,
            "too lean or too rich for a flame: the laminar flame speed's S_L0 = B_m + B_φ·(φ − φ_m)² is not positive",
        )),
        Flame::TooDiluted => Err(bad(
            "diluent_fraction",
            mixture.diluent_fraction,
            "too much burned gas for a flame: the dilution factor 1 − 2.06·x^0.77 reaches 0 at x = 0.39",
        )),
    }
}

/// What the correlation gives a mixture.
enum Flame {
    /// A flame at this speed (m/s), > 0.
    Speed(f64),
    /// S_L0 ≤ 0.
    TooLeanOrRich,
    /// The dilution factor ≤ 0.
    TooDiluted,
}

fn flame(fuel: &FlameSpeedFuel, mixture: &FlameMixture) -> Result<Flame, AnalyticError> {
    mixture.check()?;
    let phi = mixture.equivalence_ratio;
    let at_room = fuel.peak_speed + fuel.curvature * (phi - fuel.peak_equivalence_ratio).powi(2);
    if at_room.is_nan() || at_room <= 0.0 {
        return Ok(Flame::TooLeanOrRich);
    }
    let dilution = 1.0 - 2.06 * mixture.diluent_fraction.powf(0.77);
    if dilution.is_nan() || dilution <= 0.0 {
        return Ok(Flame::TooDiluted);
    }
    let alpha = 2.18 - 0.8 * (phi - 1.0);
    let beta = -0.16 + 0.22 * (phi - 1.0);
    Ok(Flame::Speed(
        at_room
            * (mixture.temperature / ROOM).powf(alpha)
            * (mixture.pressure / ATMOSPHERE).powf(beta)
            * dilution,
    ))
}

/// The dynamic viscosity of air μ (Pa·s) at `temperature` (K), by Sutherland's law:
/// μ = μ_0·(T/T_0)^{3/2}·(T_0 + S)/(T + S), μ_0 = 1.716e-5 Pa·s, T_0 = 273 K, S = 111 K
/// (White, *Viscous Fluid Flow*, Table 1-2).
///
/// ```
/// use vengine_analytic::air_viscosity;
/// // at T_0 the law returns μ_0
/// assert!((air_viscosity(273.0) - 1.716e-5).abs() < 1e-20);
/// // at 4·T_0: μ_0·8·384/1203
/// assert!((air_viscosity(1092.0) / 1.716e-5 - 8.0 * 384.0 / 1203.0).abs() < 1e-12);
/// ```
pub fn air_viscosity(temperature: f64) -> f64 {
    const MU0: f64 = 1.716e-5;
    const T0: f64 = 273.0;
    const S: f64 = 111.0;
    MU0 * (temperature / T0).powf(1.5) * (T0 + S) / (temperature + S)
}

/// The scaling of a Wiebe burn's ignition delay and duration with the mixture it burns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlameSpeedScaling {
    /// The fuel's flame-speed coefficients.
    pub fuel: FlameSpeedFuel,
    /// The mixture at which the given delay and duration hold (unscaled).
    pub reference: FlameMixture,
    /// The ignition delay at the reference (rad, ≥ 0): the [`crate::Combustion`]'s start is
    /// the spark this much earlier, so that the delay can be scaled.
    pub ignition_delay: f64,
    /// The run's equivalence ratio φ = 1/λ, > 0, for a fixed heat or air–fuel ratio (port
    /// injection takes each event's own λ).
    pub equivalence_ratio: f64,
}

impl FlameSpeedScaling {
    /// The unburned mixture at TDC at full load, which [`FlameSpeedScaling::reference`]
    /// defaults to in the command line: 2.1 MPa, 780 K, 7% residual gas, stoichiometric — the
    /// built-in engine's (Appendix A, compression ratio 10) at wide-open throttle and 3000 rpm,
    /// its state 20° before TDC as `vengine cycle` computes it (1.43 MPa, 709 K, 7.1%)
    /// carried along the isentrope to the TDC volume (2.09 MPa, 783 K), rounded. ASSUMED: an
    /// engine's burn maps are taken to be its full-load ones.
    pub const FULL_LOAD: FlameMixture = FlameMixture {
        pressure: 2.1e6,
        temperature: 780.0,
        diluent_fraction: 0.07,
        equivalence_ratio: 1.0,
    };

    /// Checks the scaling's own values.
    pub(crate) fn check(&self) -> Result<(), AnalyticError> {
        let f = &self.fuel;
        if !(f.peak_speed.is_finite() && f.peak_speed > 0.0) {
            return Err(bad("flame_peak_speed", f.peak_speed, "must be positive"));
        }
        if !(f.curvature.is_finite() && f.curvature < 0.0) {
            return Err(bad("flame_curvature", f.curvature, "must be negative"));
        }
        if !(f.peak_equivalence_ratio.is_finite() && f.peak_equivalence_ratio > 0.0) {
            return Err(bad(
                "flame_peak_equivalence_ratio",
                f.peak_equivalence_ratio,
                "must be positive",
            ));
        }
        if !(self.ignition_delay.is_finite()
            && (0.0..=std::f64::consts::PI).contains(&self.ignition_delay))
        {
            return Err(bad(
                "ignition_delay",
                self.ignition_delay,
                "must be in [0, π] rad",
            ));
        }
        if !(self.equivalence_ratio.is_finite() && self.equivalence_ratio > 0.0) {
            return Err(bad(
                "equivalence_ratio",
                self.equivalence_ratio,
                "must be positive",
            ));
        }
        laminar_flame_speed(&self.fuel, &self.reference).map(|_| ())
    }

    /// The factor on the delay and the duration for a burn of `mixture` (the engine cycle
    /// passes each cycle's charge at its spark compressed along its isentrope to the TDC
    /// volume, so that the factor follows the load, not the spark's timing):
    /// (ν/ν_ref)^⅓·(S_L,ref/S_L)^⅔, with ν = μ(T)·R·T/p the kinematic viscosity (the gas
    /// constant taken equal for both mixtures) and S_L [`laminar_flame_speed`].
    ///
    /// Infinite for a mixture the correlation gives no flame (too lean, too rich or too
    /// diluted): it cannot burn, and the cycle misfires.
    ///
    /// # Errors
    /// A mixture state that is not physical; a reference without a flame.
    ///
    /// ```
    /// use vengine_analytic::{FlameMixture, FlameSpeedFuel, FlameSpeedScaling};
    /// let scaling = FlameSpeedScaling {
    ///     fuel: FlameSpeedFuel::GASOLINE,
    ///     reference: FlameSpeedScaling::FULL_LOAD,
    ///     ignition_delay: 0.0,
    ///     equivalence_ratio: 1.0,
    /// };
    /// // at the reference: 1
    /// assert!((scaling.factor(&FlameSpeedScaling::FULL_LOAD).unwrap() - 1.0).abs() < 1e-15);
    /// // half the pressure, stoichiometric: ν doubles and S_L rises by 2^0.16, so the factor is
    /// // 2^⅓·2^(−0.16·⅔) = 2^0.226 667
    /// let half = FlameMixture { pressure: 1.05e6, ..FlameSpeedScaling::FULL_LOAD };
    /// assert!((scaling.factor(&half).unwrap() - 2f64.powf(0.226_666_666_666_7)).abs() < 1e-12);
    /// ```
    pub fn factor(&self, mixture: &FlameMixture) -> Result<f64, AnalyticError> {
        let reference = laminar_flame_speed(&self.fuel, &self.reference)?;
        let Flame::Speed(speed) = flame(&self.fuel, mixture)? else {
            return Ok(f64::INFINITY);
        };
        let r = &self.reference;
        let viscosity = air_viscosity(mixture.temperature) * mixture.temperature / mixture.pressure;
        let viscosity_reference = air_viscosity(r.temperature) * r.temperature / r.pressure;
        Ok((viscosity / viscosity_reference).cbrt() * (reference / speed).powf(2.0 / 3.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ROOM_MIXTURE: FlameMixture = FlameMixture {
        pressure: ATMOSPHERE,
        temperature: ROOM,
        diluent_fraction: 0.0,
        equivalence_ratio: 1.0,
    };

    #[test]
    fn sutherland_matches_the_tabulated_viscosity_of_air() {
        // Incropera and DeWitt, Fundamentals of Heat and Mass Transfer, Table A.4 (μ·10⁷ N·s/m²);
        // Sutherland's law departs from it by 1.9% at 800 K
        for (t, tabulated) in [
            (300.0, 184.6e-7),
            (400.0, 230.1e-7),
            (500.0, 270.1e-7),
            (600.0, 305.8e-7),
            (800.0, 369.8e-7),
        ] {
            let mu = air_viscosity(t);
            assert!(
                (mu / tabulated - 1.0).abs() < 0.02,
                "{t} K: {mu} against {tabulated}"
            );
        }
    }

    #[test]
    fn the_flame_is_fastest_at_its_peak_equivalence_ratio() {
        let fuel = FlameSpeedFuel::GASOLINE;
        let at = |phi: f64| {
            laminar_flame_speed(
                &fuel,
                &FlameMixture {
                    equivalence_ratio: phi,
                    ..ROOM_MIXTURE
                },
            )
            .unwrap()
        };
        // at room conditions α and β do not enter: S_L0 alone, a parabola topping at φ_m
        assert!((at(1.13) - 0.2758).abs() < 1e-15);
        let h = 1e-4;
        let slope = (at(1.13 + h) - at(1.13 - h)) / (2.0 * h);
        assert!(slope.abs() < 1e-9, "{slope}");
        assert!(at(0.9) < at(1.0) && at(1.4) < at(1.2));
    }

    #[test]
    fn temperature_and_pressure_enter_as_powers() {
        // the exponents recovered by numerical logarithmic derivatives
        let fuel = FlameSpeedFuel::ISOOCTANE;
        for phi in [0.8, 1.0, 1.3] {
            let base = FlameMixture {
                pressure: 8e5,
                temperature: 550.0,
                diluent_fraction: 0.1,
                equivalence_ratio: phi,
            };
            let s = |m: FlameMixture| laminar_flame_speed(&fuel, &m).unwrap().ln();
            let h = 1e-6;
            let alpha = (s(FlameMixture {
                temperature: base.temperature * (1.0 + h),
                ..base
            }) - s(FlameMixture {
                temperature: base.temperature * (1.0 - h),
                ..base
            })) / ((1.0 + h) / (1.0 - h)).ln();
            let beta = (s(FlameMixture {
                pressure: base.pressure * (1.0 + h),
                ..base
            }) - s(FlameMixture {
                pressure: base.pressure * (1.0 - h),
                ..base
            })) / ((1.0 + h) / (1.0 - h)).ln();
            // a power law's logarithmic slope is exact but for rounding (measured 2.5e-10)
            assert!((alpha - (2.18 - 0.8 * (phi - 1.0))).abs() < 1e-8, "{alpha}");
            assert!((beta - (-0.16 + 0.22 * (phi - 1.0))).abs() < 1e-8, "{beta}");
        }
    }

    #[test]
    fn no_flame_is_refused_naming_why() {
        let fuel = FlameSpeedFuel::GASOLINE;
        let too_diluted = FlameMixture {
            diluent_fraction: 0.41,
            ..ROOM_MIXTURE
        };
        let e = laminar_flame_speed(&fuel, &too_diluted).unwrap_err();
        assert!(e
            .to_string()
            .starts_with("diluent_fraction = 0.41: too much burned gas"));
        // just short of the zero it still burns, slowly
        let x0 = (1.0f64 / 2.06).powf(1.0 / 0.77);
        assert!((x0 - 0.3912).abs() < 1e-4);
        let slow = FlameMixture {
            diluent_fraction: x0 - 1e-3,
            ..ROOM_MIXTURE
        };
        assert!(laminar_flame_speed(&fuel, &slow).unwrap() < 0.01);
        let too_lean = FlameMixture {
            equivalence_ratio: 0.5,
            ..ROOM_MIXTURE
        };
        let e = laminar_flame_speed(&fuel, &too_lean).unwrap_err();
        assert!(e
            .to_string()
            .starts_with("equivalence_ratio = 0.5: too lean or too rich"));
        for m in [
            FlameMixture {
                pressure: 0.0,
                ..ROOM_MIXTURE
            },
            FlameMixture {
                temperature: f64::NAN,
                ..ROOM_MIXTURE
            },
            FlameMixture {
                diluent_fraction: -0.1,
                ..ROOM_MIXTURE
            },
        ] {
            assert!(laminar_flame_speed(&fuel, &m).is_err());
        }
    }

    /// Each state the correlation cannot be given is refused naming its value, each check
    /// holding on its own (a finite value on the wrong side of its bound as well as a NaN or an
    /// infinity); and the built-in fuels pass the scaling's checks.
    #[test]
    fn values_out_of_their_range_are_refused_naming_them() {
        let fuel = FlameSpeedFuel::GASOLINE;
        let mixture = |f: fn(&mut FlameMixture)| {
            let mut m = ROOM_MIXTURE;
            f(&mut m);
            laminar_flame_speed(&fuel, &m).unwrap_err().to_string()
        };
        for (e, name) in [
            (mixture(|m| m.pressure = -1e5), "flame_pressure"),
            (mixture(|m| m.pressure = f64::INFINITY), "flame_pressure"),
            (mixture(|m| m.temperature = -300.0), "flame_temperature"),
            (
                mixture(|m| m.temperature = f64::INFINITY),
                "flame_temperature",
            ),
            (mixture(|m| m.diluent_fraction = 1.0), "diluent_fraction"),
            (mixture(|m| m.equivalence_ratio = -1.0), "equivalence_ratio"),
            (
                mixture(|m| m.equivalence_ratio = f64::INFINITY),
                "equivalence_ratio",
            ),
        ] {
            assert!(e.starts_with(name), "{e}");
        }
        let scaling = FlameSpeedScaling {
            fuel,
            reference: FlameSpeedScaling::FULL_LOAD,
            ignition_delay: 0.1,
            equivalence_ratio: 1.0,
        };
        for f in [
            FlameSpeedFuel::GASOLINE,
            FlameSpeedFuel::ISOOCTANE,
            FlameSpeedFuel::PROPANE,
            FlameSpeedFuel::METHANOL,
        ] {
            assert!(
                FlameSpeedScaling { fuel: f, ..scaling }.check().is_ok(),
                "{f:?}"
            );
        }
        let refused = |f: fn(&mut FlameSpeedScaling)| {
            let mut s = scaling;
            f(&mut s);
            s.check().unwrap_err().to_string()
        };
        for (e, name) in [
            (refused(|s| s.fuel.peak_speed = -0.3), "flame_peak_speed"),
            (
                refused(|s| s.fuel.peak_speed = f64::INFINITY),
                "flame_peak_speed",
            ),
            (refused(|s| s.fuel.curvature = 0.0), "flame_curvature"),
            (
                refused(|s| s.fuel.curvature = f64::NEG_INFINITY),
                "flame_curvature",
            ),
            (
                refused(|s| s.fuel.peak_equivalence_ratio = -1.1),
                "flame_peak_equivalence_ratio",
            ),
            (
                refused(|s| s.fuel.peak_equivalence_ratio = f64::INFINITY),
                "flame_peak_equivalence_ratio",
            ),
            (refused(|s| s.ignition_delay = -0.1), "ignition_delay"),
            (refused(|s| s.ignition_delay = 3.2), "ignition_delay"),
            (refused(|s| s.equivalence_ratio = 0.0), "equivalence_ratio"),
            (
                refused(|s| s.equivalence_ratio = f64::INFINITY),
                "equivalence_ratio",
            ),
        ] {
            assert!(e.starts_with(name), "{e}");
        }
    }

    #[test]
    fn more_residual_or_less_density_slows_the_burn() {
        let scaling = FlameSpeedScaling {
            fuel: FlameSpeedFuel::GASOLINE,
            reference: FlameSpeedScaling::FULL_LOAD,
            ignition_delay: 0.0,
            equivalence_ratio: 1.0,
        };
        let r = FlameSpeedScaling::FULL_LOAD;
        let f = |m: FlameMixture| scaling.factor(&m).unwrap();
        let part_load = FlameMixture {
            pressure: 1.05e6,
            diluent_fraction: 0.2,
            ..r
        };
        assert!(f(part_load) > 1.5, "{}", f(part_load));
        // the factor, worked out by hand: ν·2 (half the pressure), S_L·2^0.16·(0.403432/0.734177)
        let dilution = |x: f64| 1.0 - 2.06 * f64::powf(x, 0.77);
        let by_hand = 2f64.cbrt()
            * (1.0 / (2f64.powf(0.16) * dilution(0.2) / dilution(0.07))).powf(2.0 / 3.0);
        assert!((f(part_load) / by_hand - 1.0).abs() < 1e-12);
        assert!(
            f(FlameMixture {
                diluent_fraction: 0.15,
                ..r
            }) > 1.0
        );
        assert!(
            f(FlameMixture {
                temperature: 850.0,
                ..r
            }) < 1.0
        );
        // no flame: an infinite factor (a misfire), not an error
        assert_eq!(
            f(FlameMixture {
                diluent_fraction: 0.45,
                ..r
            }),
            f64::INFINITY
        );
        assert_eq!(
            f(FlameMixture {
                equivalence_ratio: 2.0,
                ..r
            }),
            f64::INFINITY
        );
        assert!(scaling
            .factor(&FlameMixture {
                pressure: -1.0,
                ..r
            })
            .is_err());
    }
}
