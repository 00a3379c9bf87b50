//! The variable valvetrain (thesis Ch. 5.3, 9.4): follower lift over the cycle, phased and
//! scaled by rpm maps, into valve lift and flow area for every cylinder.

use crate::error::AnalyticError;
use crate::sies::Valvetrain;
use crate::valves::{Valve, ValveAreaModel};

/// A 1-D map against engine speed: linear between points, constant beyond (the thesis'
/// `[rpm; value]` maps of Appendix A).
#[derive(Debug, Clone, PartialEq)]
pub struct RpmMap {
    speeds: Vec<f64>,
    values: Vec<f64>,
}

impl RpmMap {
    /// A constant.
    pub fn constant(value: f64) -> Self {
        Self {
            speeds: vec![0.0],
            values: vec![value],
        }
    }

    /// From speeds (rad/s, strictly increasing) and values, the same length, all finite.
    pub fn new(speeds: Vec<f64>, values: Vec<f64>) -> Result<Self, AnalyticError> {
        let bad = |reason: &str| AnalyticError::OutOfRange {
            parameter: "rpm_map",
            value: f64::NAN,
            reason: reason.to_string(),
        };
        if speeds.is_empty() || speeds.len() != values.len() {
            return Err(bad("needs as many values as speeds, at least one"));
        }
        if speeds.iter().chain(&values).any(|v| !v.is_finite()) {
            return Err(bad("holds a non-finite number"));
        }
        if speeds.windows(2).any(|w| w[1] <= w[0]) {
            return Err(bad("its speeds must increase"));
        }
        Ok(Self { speeds, values })
    }

    /// The value at speed ω (rad/s).
    pub fn at(&self, speed: f64) -> f64 {
        let n = self.speeds.len();
        if speed <= self.speeds[0] {
            return self.values[0];
        }
        if speed >= self.speeds[n - 1] {
            return self.values[n - 1];
        }
        let i = self.speeds.partition_point(|&s| s <= speed) - 1;
        let t = (speed - self.speeds[i]) / (self.speeds[i + 1] - self.speeds[i]);
        self.values[i] + t * (self.values[i + 1] - self.values[i])
    }
}

/// A follower lift curve over one engine cycle, evenly sampled in crank angle (periodic,
/// linearly interpolated). Sample 0 is the curve's reference angle — the lobe's nose for a
/// designed lobe — which [`ValveSet::peak_angle`] places in the cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct LiftCurve {
    lift: Vec<f64>,
    step: f64,
    cycle: f64,
}

impl LiftCurve {
    /// From lifts (m) at crank angles k·`cycle`/n from the reference, k = 0..n.
    pub fn new(lift: Vec<f64>, cycle: f64) -> Result<Self, AnalyticError> {
        if lift.len() < 4
            || lift.iter().any(|l| !l.is_finite())
            || !(cycle.is_finite() && cycle > 0.0)
        {
            return Err(AnalyticError::OutOfRange {
                parameter: "lift_curve",
                value: f64::NAN,
                reason: "needs at least 4 finite lifts over a positive cycle".into(),
            });
        }
        let step = cycle / lift.len() as f64;
        Ok(Self { lift, step, cycle })
    }

    /// Follower lift (m) at crank angle `angle` (rad) from the reference.
    pub fn at(&self, angle: f64) -> f64 {
        let x = angle.rem_euclid(self.cycle) / self.step;
        let i = (x.floor() as usize).min(self.lift.len() - 1);
        let t = x - i as f64;
        let j = (i + 1) % self.lift.len();
        self.lift[i] + t * (self.lift[j] - self.lift[i])
    }
}

/// One valve set (intake or exhaust) of every cylinder.
#[derive(Debug, Clone, PartialEq)]
pub struct ValveSet {
    /// The follower lift curve, its reference (sample 0) at `peak_angle`.
    pub curve: LiftCurve,
    /// Crank angle of peak lift in the cylinder's own cycle (rad; 0 is its firing TDC).
    pub peak_angle: f64,
    /// Clearance between follower and valve (m).
    pub clearance: f64,
    /// Rocker ratio against speed (valve lift over follower lift).
    pub rocker_ratio: RpmMap,
    /// Cam phasing against speed (crank rad; positive advances the event).
    pub phasing: RpmMap,
    /// The valve.
    pub valve: Valve,
    /// Valves of this set per cylinder.
    pub count: u32,
    /// Flow-area model.
    pub model: ValveAreaModel,
}

impl ValveSet {
    /// Valve lift (m) at a cylinder's cycle angle (rad) and the engine speed (rad/s):
    /// rocker ratio × (follower lift − clearance), never negative.
    pub fn lift(&self, cycle_angle: f64, speed: f64) -> f64 {
        let follower = self
            .curve
            .at(cycle_angle - self.peak_angle + self.phasing.at(speed));
        self.rocker_ratio.at(speed) * (follower - self.clearance).max(0.0)
    }

    /// The cylinder's flow area through this set (m²): count × one valve's area at the lift.
    pub fn area(&self, cycle_angle: f64, speed: f64) -> f64 {
        self.count as f64 * self.valve.area(self.model, self.lift(cycle_angle, speed))
    }

    /// Opening and closing crank angles (rad, in [0, cycle)) at which the valve lift crosses
    /// `check_lift` (m) at speed ω, scanned at `resolution` points (the thesis' timing
    /// application reads IVO/IVC/EVO/EVC this way). `None` if it never exceeds it.
    pub fn timing(&self, check_lift: f64, speed: f64, resolution: usize) -> Option<(f64, f64)> {
        let cycle = self.curve.cycle;
        let n = resolution.max(16);
        let at = |k: usize| self.lift(cycle * k as f64 / n as f64, speed) > check_lift;
        let (mut open, mut close) = (None, None);
        for k in 0..n {
            let (now, next) = (at(k), at((k + 1) % n));
            if !now && next {
                open = Some(cycle * (k + 1) as f64 / n as f64);
            }
            if now && !next {
                close = Some(cycle * (k + 1) as f64 / n as f64);
            }
        }
        open.zip(close).map(|(o, c)| (o % cycle, c % cycle))
    }
}

/// The engine's valvetrain: an intake and an exhaust set, phased per cylinder by the engine.
#[derive(Debug, Clone, PartialEq)]
pub struct CamValvetrain {
    /// Intake valves.
    pub intake: ValveSet,
    /// Exhaust valves.
    pub exhaust: ValveSet,
}

impl Valvetrain for CamValvetrain {
    fn areas(&self, cycle_angle: f64, speed: f64) -> (f64, f64) {
        (
            self.intake.area(cycle_angle, speed),
            self.exhaust.area(cycle_angle, speed),
        )
    }
}

/// Crank angles (rad) during which both of two events are open, over one cycle `cycle`, from
/// their (open, close) angles.
pub fn overlap(first: (f64, f64), second: (f64, f64), cycle: f64) -> f64 {
    let n = 7200;
    let inside = |x: f64, (o, c): (f64, f64)| {
        if o <= c {
            x >= o && x < c
        } else {
            x >= o || x < c
        }
    };
    (0..n)
        .filter(|&k| {
            let x = cycle * (k as f64 + 0.5) / n as f64;
            inside(x, first) && inside(x, second)
        })
        .count() as f64
        * cycle
        / n as f64
}

/// Intake and exhaust effective cylinder volume rates of change (m³/s): the cylinder's volume
/// rate shared between the ports in proportion to their open valve areas.
///
/// `volume_rate`: dV_cyl/dt (m³/s); `intake_area`, `exhaust_area`: the open flow areas A_int,
/// A_exh (m², ≥ 0). Returns (dV_int/dt, dV_exh/dt) with
///
/// dV_int/dt = dV_cyl/dt · A_int / (A_int + A_exh) (Eq. 11.1),
/// dV_exh/dt = dV_cyl/dt · A_exh / (A_int + A_exh) (Eq. 11.2),
///
/// and (0, 0) while both valves are shut (the equations' 0/0: no port sees the piston).
/// The two always add up to dV_cyl/dt while a valve is open.
///
/// ```
/// use vengine_analytic::effective_volume_rates;
/// // overlap with the intake three times as open as the exhaust: ¾ and ¼ of the rate
/// let (i, e) = effective_volume_rates(-0.004, 3e-4, 1e-4);
/// assert!((i + 0.003).abs() < 1e-15 && (e + 0.001).abs() < 1e-15);
/// assert_eq!(effective_volume_rates(0.004, 0.0, 0.0), (0.0, 0.0));
/// ```
pub fn effective_volume_rates(volume_rate: f64, intake_area: f64, exhaust_area: f64) -> (f64, f64) {
    let total = intake_area + exhaust_area;
    if total > 0.0 {
        let share = intake_area / total;
        (volume_rate * share, volume_rate * (1.0 - share))
    } else {
        (0.0, 0.0)
    }
}

#[cfg(test)]
mod flow_input_tests {
    use super::effective_volume_rates;
    use proptest::prelude::*;

    proptest! {
        /// The shares add to the cylinder's rate, each has its sign, and the ratio of the
        /// shares is the ratio of the areas.
        #[test]
        fn shares_add_up_and_follow_the_areas(
            rate in -0.05f64..0.05,
            a in 0.0f64..1e-3,
            b in 0.0f64..1e-3,
        ) {
            let (i, e) = effective_volume_rates(rate, a, b);
            if a + b > 0.0 {
                prop_assert!((i + e - rate).abs() <= 1e-15 * (1.0 + rate.abs()));
                prop_assert!((i * b - e * a).abs() <= 1e-12 * rate.abs() * (a + b));
                prop_assert!(i * rate >= 0.0 && e * rate >= 0.0);
            } else {
                prop_assert_eq!((i, e), (0.0, 0.0));
            }
        }
    }

    #[test]
    fn one_valve_open_takes_all_of_it() {
        assert_eq!(effective_volume_rates(0.01, 2e-4, 0.0), (0.01, 0.0));
        assert_eq!(effective_volume_rates(0.01, 0.0, 2e-4), (0.0, 0.01));
    }
}
