//! The designed cam lobe of thesis Ch. 5.1.4 (Eq. 5.3–5.6).
//!
//! Construction (the thesis gives the step functions, not the lobe; see its reading notes):
//! the lobe is symmetric or not about its nose at cam angle 0; the lift rises over an opening
//! ramp of `opening_duration`, holds `nose_dwell` at H_max, and falls over a closing ramp of
//! `closing_duration`; elsewhere it is the base circle. On a ramp, with f the sine step of
//! Eq. 5.3 running from 0 to 1 towards the nose (1 − Eq. 5.4 is the same step),
//! H = H_max·f·u^(f−1) (Eq. 5.5; u = 1 is a plain cosine ramp, larger u sharpens the nose);
//! the radius is R = D_b/2 + H (Eq. 5.6). Angles are cam angles in radians.

use crate::error::{finite, AnalyticError};
use std::f64::consts::PI;

/// A designed lobe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CamLobe {
    /// Base-circle diameter D_b (m).
    pub base_diameter: f64,
    /// Maximum lobe height H_max (m).
    pub max_lift: f64,
    /// Opening ramp duration θ_d (cam rad).
    pub opening_duration: f64,
    /// Closing ramp duration (cam rad).
    pub closing_duration: f64,
    /// Dwell at full lift around the nose (cam rad).
    pub nose_dwell: f64,
    /// Smoothing factor u (≥ 1).
    pub smoothing: f64,
}

/// The sine step of Eq. 5.3: (sin(π·(θ − θ_s)/θ_d − π/2) + 1)/2, clamped to [0, 1] outside
/// the ramp.
///
/// ```
/// use vengine_analytic::sine_step;
/// assert_eq!(sine_step(0.0, 0.0, 1.0), 0.0);
/// assert!((sine_step(0.5, 0.0, 1.0) - 0.5).abs() < 1e-15);
/// assert_eq!(sine_step(2.0, 0.0, 1.0), 1.0);
/// ```
pub fn sine_step(angle: f64, start: f64, duration: f64) -> f64 {
    let x = ((angle - start) / duration).clamp(0.0, 1.0);
    ((PI * x - PI / 2.0).sin() + 1.0) / 2.0
}

impl CamLobe {
    /// Validates: finite; D_b > 0; H_max > 0; ramps > 0; the lobe (ramps and dwell) within one
    /// revolution; u ≥ 1.
    pub fn validated(self) -> Result<Self, AnalyticError> {
        for (p, v) in [
            ("base_diameter", self.base_diameter),
            ("max_lift", self.max_lift),
            ("opening_duration", self.opening_duration),
            ("closing_duration", self.closing_duration),
            ("nose_dwell", self.nose_dwell),
            ("smoothing", self.smoothing),
        ] {
            finite(p, v)?;
        }
        let bad = |parameter, value, reason: &str| AnalyticError::OutOfRange {
            parameter,
            value,
            reason: reason.to_string(),
        };
        if !(self.base_diameter > 0.0 && self.base_diameter <= 1.0) {
            return Err(bad(
                "base_diameter",
                self.base_diameter,
                "must be in (0, 1] m",
            ));
        }
        if !(self.max_lift > 0.0 && self.max_lift <= self.base_diameter) {
            return Err(bad(
                "max_lift",
                self.max_lift,
                "must be positive and at most the base diameter",
            ));
        }
        for (parameter, ramp) in [
            ("opening_duration", self.opening_duration),
            ("closing_duration", self.closing_duration),
        ] {
            if ramp <= 0.0 {
                return Err(bad(parameter, ramp, "a ramp must be longer than zero"));
            }
        }
        if self.nose_dwell < 0.0 {
            return Err(bad("nose_dwell", self.nose_dwell, "must not be negative"));
        }
        if self.opening_duration + self.closing_duration + self.nose_dwell > 2.0 * PI {
            return Err(bad(
                "closing_duration",
                self.closing_duration,
                "the lobe must fit in one revolution",
            ));
        }
        if self.smoothing < 1.0 {
            return Err(bad("smoothing", self.smoothing, "must be at least 1"));
        }
        Ok(self)
    }

    /// Lobe height H (m) at cam angle θ (rad), nose at 0 (Eq. 5.3–5.5).
    ///
    /// ```
    /// use vengine_analytic::CamLobe;
    /// let lobe = CamLobe { base_diameter: 0.035, max_lift: 0.008, opening_duration: 1.2,
    ///     closing_duration: 1.2, nose_dwell: 0.0, smoothing: 1.0 }.validated().unwrap();
    /// assert_eq!(lobe.height(0.0), 0.008);
    /// // half way up the opening ramp, u = 1: H_max/2
    /// assert!((lobe.height(-0.6) - 0.004).abs() < 1e-15);
    /// assert_eq!(lobe.height(3.0), 0.0);
    /// ```
    pub fn height(&self, angle: f64) -> f64 {
        let a = (angle + PI).rem_euclid(2.0 * PI) - PI; // (−π, π]
        let half = 0.5 * self.nose_dwell;
        let f = if a.abs() <= half {
            1.0
        } else if a < 0.0 {
            sine_step(a, -half - self.opening_duration, self.opening_duration)
        } else {
            sine_step(-a, -half - self.closing_duration, self.closing_duration)
        };
        if f <= 0.0 {
            return 0.0;
        }
        self.max_lift * f * self.smoothing.powf(f - 1.0)
    }

    /// Lobe radius R = D_b/2 + H (m) at cam angle θ (rad) (Eq. 5.6).
    pub fn radius(&self, angle: f64) -> f64 {
        0.5 * self.base_diameter + self.height(angle)
    }

    /// The profile sampled at `points` evenly spaced cam angles over one revolution from 0:
    /// (angle (rad), radius (m)).
    pub fn profile(&self, points: usize) -> Vec<(f64, f64)> {
        (0..points)
            .map(|i| {
                let a = 2.0 * PI * i as f64 / points as f64;
                (a, self.radius(a))
            })
            .collect()
    }
}
