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

#[cfg(test)]
mod tests {
    use super::*;

    /// An asymmetric lobe — a 1.2 rad opening ramp, a 0.8 rad closing ramp, 0.2 rad of dwell,
    /// u = 3 — against its construction worked out by hand: the sine step is (1 − cos πx)/2,
    /// so f = ½ halfway along a ramp and f = (1 − cos(π/4))/2 a quarter along, and H = H_max·f·u^(f−1).
    #[test]
    fn the_lobe_follows_its_construction() {
        let lobe = CamLobe {
            base_diameter: 0.035,
            max_lift: 0.008,
            opening_duration: 1.2,
            closing_duration: 0.8,
            nose_dwell: 0.2,
            smoothing: 3.0,
        }
        .validated()
        .unwrap();
        let on_ramp = |f: f64| 0.008 * f * 3f64.powf(f - 1.0);
        // the dwell, both sides of the nose
        for a in [-0.1, -0.05, 0.0, 0.07, 0.1] {
            assert_eq!(lobe.height(a), 0.008, "{a}");
        }
        // halfway up the opening ramp (−0.1 − 0.6) and down the closing one (0.1 + 0.4):
        // 0.008·½·3^(−½) = 2.309 401 1 mm
        assert!((on_ramp(0.5) - 2.309_401_1e-3).abs() < 1e-10);
        for a in [-0.7, 0.5] {
            assert!((lobe.height(a) - on_ramp(0.5)).abs() < 1e-15, "{a}");
        }
        // a quarter of the closing ramp from its foot (0.9 − 0.2) and of the opening ramp from
        // its foot (−1.3 + 0.3)
        let quarter = (1.0 - (PI / 4.0).cos()) / 2.0;
        assert!((sine_step(0.25, 0.0, 1.0) - quarter).abs() < 1e-15);
        assert!((sine_step(1.0 / 3.0, 0.0, 1.0) - 0.25).abs() < 1e-15);
        for a in [0.7, -1.0] {
            assert!((lobe.height(a) - on_ramp(quarter)).abs() < 1e-15, "{a}");
        }
        // the base circle beyond the ramps' feet, and around the back
        for a in [0.9, 0.95, -1.3, -1.35, 2.0, PI, -PI] {
            assert_eq!(lobe.height(a), 0.0, "{a}");
        }
        // one revolution is one period, either way
        for a in [-0.7, 0.5, 0.7, 0.05] {
            for turns in [-2.0, 1.0, 3.0] {
                let b = a + 2.0 * PI * turns;
                assert!(
                    (lobe.height(b) - lobe.height(a)).abs() < 1e-12,
                    "{a} {turns}"
                );
            }
        }
        // R = D_b/2 + H, and the profile samples it at 2πk/n
        assert_eq!(lobe.radius(0.0), 0.0175 + 0.008);
        assert_eq!(lobe.radius(2.0), 0.0175);
        let profile = lobe.profile(8);
        assert_eq!(profile.len(), 8);
        for (k, &(a, r)) in profile.iter().enumerate() {
            assert!((a - PI * k as f64 / 4.0).abs() < 1e-15, "{k}");
            assert_eq!(r, lobe.radius(a));
        }
    }

    /// Each of the lobe's bounds refuses a value just past it, names it, and lets the bound
    /// itself through.
    #[test]
    fn a_lobe_past_its_bounds_is_refused_naming_the_value() {
        let lobe = CamLobe {
            base_diameter: 0.035,
            max_lift: 0.008,
            opening_duration: 1.2,
            closing_duration: 1.2,
            nose_dwell: 0.0,
            smoothing: 1.0,
        };
        let refused = |l: CamLobe, name: &str| {
            let e = l.validated().unwrap_err().to_string();
            assert!(e.starts_with(name), "{e}");
        };
        let with = |f: fn(&mut CamLobe)| {
            let mut l = lobe;
            f(&mut l);
            l
        };
        refused(with(|l| l.base_diameter = 0.0), "base_diameter");
        refused(with(|l| l.base_diameter = 1.0001), "base_diameter");
        assert!(with(|l| {
            l.base_diameter = 1.0;
            l.max_lift = 1.0;
        })
        .validated()
        .is_ok());
        refused(with(|l| l.max_lift = 0.0), "max_lift");
        refused(with(|l| l.max_lift = 0.0351), "max_lift");
        assert!(with(|l| l.max_lift = 0.035).validated().is_ok());
        refused(with(|l| l.opening_duration = 0.0), "opening_duration");
        refused(with(|l| l.closing_duration = -0.1), "closing_duration");
        refused(with(|l| l.nose_dwell = -1e-9), "nose_dwell");
        // the ramps and the dwell within one revolution: exactly one (π + π) is let through
        assert!(with(|l| {
            l.opening_duration = PI;
            l.closing_duration = PI;
        })
        .validated()
        .is_ok());
        refused(
            with(|l| {
                l.opening_duration = 3.0;
                l.closing_duration = 3.0;
                l.nose_dwell = 0.5;
            }),
            "closing_duration",
        );
        refused(with(|l| l.smoothing = 0.99), "smoothing");
        refused(with(|l| l.smoothing = f64::NAN), "smoothing");
        refused(with(|l| l.max_lift = f64::INFINITY), "max_lift");
    }
}
