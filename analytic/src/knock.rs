//! Knock: the end gas's autoignition, by the Livengood–Wu integral of an autoignition delay
//! correlation along the unburned gas's pressure and temperature.
//!
//! The thesis names the knock limit as what holds the spark back from MBT (Ch. 3.2.2) and
//! gives it no model. The cylinders here are single-zone, so the unburned gas's state is taken
//! as in two-zone practice (Heywood, *Internal Combustion Engine Fundamentals*, 1988, §9.6):
//! until the burn starts the whole charge is the end gas; from the burn's start the end gas
//! is compressed isentropically by the cylinder's pressure from its state there, at its own
//! composition (fresh charge with the residual gas), its heat loss to the walls left out.
//! Knock is predicted where the Livengood–Wu integral ∫ dt/τ(p, T_u) from intake closing
//! reaches 1 before the burn ends (Livengood and Wu, 5th Symposium on Combustion, 1955).

use crate::error::AnalyticError;

/// One atmosphere (Pa), the correlation's pressure unit.
const ATMOSPHERE: f64 = 101_325.0;

/// An autoignition delay correlation of Douaud and Eyzat's form (SAE 780080, 1978),
/// τ = A·(ON/100)^3.402·(p/1 atm)^−1.7·exp(B/T), fitted by them to primary reference fuels
/// of octane numbers 80–100 in a CFR engine: A = 17.68 ms, B = 3800 K. An engine's own knock
/// tests recalibrate A (and B) against the spark of its knock onset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KnockModel {
    /// The fuel's octane number ON (> 0; the correlation's data span 80–100).
    pub octane_number: f64,
    /// A, the delay at 1 atm and ON 100 as T → ∞ (s, > 0): 17.68 ms.
    pub prefactor: f64,
    /// B, the apparent activation temperature (K, > 0): 3800 K.
    pub activation_temperature: f64,
    /// The knock margin (rad, 0 or more; not in the integral): how much later than the
    /// borderline of knock the knock-limited spark ([`crate::knock_limited_spark`]) is held,
    /// as an ECU calibration keeps a few degrees from it. 0 in [`KnockModel::douaud_eyzat`].
    pub spark_margin: f64,
}

impl KnockModel {
    /// Douaud and Eyzat's own correlation for a fuel of octane number `octane_number`:
    /// A = 17.68 ms, B = 3800 K.
    ///
    /// ```
    /// use vengine_analytic::KnockModel;
    /// let k = KnockModel::douaud_eyzat(95.0);
    /// assert_eq!((k.prefactor, k.activation_temperature), (17.68e-3, 3800.0));
    /// ```
    pub fn douaud_eyzat(octane_number: f64) -> Self {
        Self {
            octane_number,
            prefactor: 17.68e-3,
            activation_temperature: 3800.0,
            spark_margin: 0.0,
        }
    }

    /// The autoignition delay τ (s) of the end gas at `pressure` (Pa) and `temperature` (K):
    /// τ = A·(ON/100)^3.402·(p/101 325 Pa)^−1.7·exp(B/T) (Douaud and Eyzat 1978; Heywood
    /// Eq. 9.59).
    ///
    /// ```
    /// use vengine_analytic::KnockModel;
    /// // ON 100 at 1 atm and T = B: τ = A·e = 17.68 ms × 2.718 281 83 = 48.059 223 ms
    /// let tau = KnockModel::douaud_eyzat(100.0).autoignition_delay(101_325.0, 3800.0);
    /// assert!((tau - 48.059_223e-3).abs() < 1e-9);
    /// ```
    pub fn autoignition_delay(&self, pressure: f64, temperature: f64) -> f64 {
        self.delay_with_factor(self.delay_factor(), pressure, temperature)
    }

    /// A·(ON/100)^3.402 (s), the delay's factor that does not change along a cycle.
    pub(crate) fn delay_factor(&self) -> f64 {
        self.prefactor * (self.octane_number / 100.0).powf(3.402)
    }

    /// [`KnockModel::autoignition_delay`] with its [`KnockModel::delay_factor`] taken once.
    pub(crate) fn delay_with_factor(&self, factor: f64, pressure: f64, temperature: f64) -> f64 {
        factor
            * (pressure / ATMOSPHERE).powf(-1.7)
            * (self.activation_temperature / temperature).exp()
    }

    /// Checks the octane number and the constants: finite and positive.
    pub(crate) fn check(&self) -> Result<(), AnalyticError> {
        for (parameter, value) in [
            ("octane_number", self.octane_number),
            ("knock_prefactor", self.prefactor),
            ("knock_activation_temperature", self.activation_temperature),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(AnalyticError::OutOfRange {
                    parameter,
                    value,
                    reason: "the knock model's octane number and constants must be positive".into(),
                });
            }
        }
        if !(self.spark_margin.is_finite() && self.spark_margin >= 0.0) {
            return Err(AnalyticError::OutOfRange {
                parameter: "knock_spark_margin",
                value: self.spark_margin,
                reason: "the knock margin must be finite and 0 or more".into(),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_delay_follows_its_exponents() {
        // the correlation's exponents, by finite ratios: τ ∝ p^−1.7, ∝ ON^3.402, and
        // ln τ against 1/T of slope B
        let k = KnockModel::douaud_eyzat(90.0);
        let tau = |p: f64, t: f64| k.autoignition_delay(p, t);
        assert!(((tau(4e6, 900.0) / tau(2e6, 900.0)).log2() + 1.7).abs() < 1e-12);
        let slope = (tau(3e6, 800.0).ln() - tau(3e6, 1000.0).ln()) / (1.0 / 800.0 - 1.0 / 1000.0);
        assert!((slope - 3800.0).abs() < 1e-8);
        let higher = KnockModel::douaud_eyzat(100.0).autoignition_delay(3e6, 900.0);
        assert!(((higher / tau(3e6, 900.0)).ln() / (100f64 / 90.0).ln() - 3.402).abs() < 1e-12);
        // and its value, away from the references the ratios cancel: ON 90 at 20 atm and
        // 800 K, 17.68 ms·0.9^3.402·20^−1.7·e^4.75 = 17.68 ms·0.698 768·0.006 141 14·115.584 28
        // = 8.769 26 ms
        let tau = tau(20.0 * ATMOSPHERE, 800.0);
        assert!((tau / 8.769_26e-3 - 1.0).abs() < 1e-6, "{tau}");
    }

    #[test]
    fn bad_constants_are_refused() {
        for k in [
            KnockModel::douaud_eyzat(0.0),
            KnockModel::douaud_eyzat(f64::NAN),
            KnockModel {
                prefactor: -1.0,
                ..KnockModel::douaud_eyzat(95.0)
            },
            KnockModel {
                activation_temperature: f64::INFINITY,
                ..KnockModel::douaud_eyzat(95.0)
            },
            KnockModel {
                spark_margin: -0.01,
                ..KnockModel::douaud_eyzat(95.0)
            },
            KnockModel {
                spark_margin: f64::NAN,
                ..KnockModel::douaud_eyzat(95.0)
            },
        ] {
            assert!(k.check().is_err(), "{k:?}");
        }
        assert!(KnockModel::douaud_eyzat(95.0).check().is_ok());
    }
}
