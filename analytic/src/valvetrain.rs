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

    /// The largest value the map takes at any speed (the largest of its points: it is linear
    /// between them and constant beyond).
    ///
    /// ```
    /// use vengine_analytic::RpmMap;
    /// let m = RpmMap::new(vec![100.0, 300.0, 500.0], vec![0.5, 1.2, 0.7]).unwrap();
    /// assert_eq!(m.largest(), 1.2);
    /// assert_eq!(RpmMap::constant(-3.0).largest(), -3.0);
    /// ```
    pub fn largest(&self) -> f64 {
        self.values
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The value at speed ω (rad/s): linear between the two speeds around it, the end value
    /// beyond the ends.
    ///
    /// ```
    /// use vengine_analytic::RpmMap;
    /// // 10° of advance at 100 rad/s to 30° at 300: at 250 rad/s, 10 + 20·150/200 = 25°
    /// let m = RpmMap::new(vec![100.0, 300.0, 500.0], vec![10.0, 30.0, 30.0]).unwrap();
    /// assert!((m.at(250.0) - 25.0).abs() < 1e-12);
    /// assert_eq!((m.at(50.0), m.at(400.0), m.at(900.0)), (10.0, 30.0, 30.0));
    /// ```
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

    /// The lifts (m) it was made from, at crank angles k·cycle/n from the reference.
    pub fn samples(&self) -> &[f64] {
        &self.lift
    }

    /// Follower lift (m) at crank angle `angle` (rad) from the reference.
    pub fn at(&self, angle: f64) -> f64 {
        // the sample interval by whole samples, wrapped in integers (no floating remainder)
        let x = angle / self.step;
        let below = x.floor();
        let t = x - below;
        let n = self.lift.len() as i64;
        // the angle is within a cycle or so of the reference: wrap by adding or taking n
        let mut i = below as i64;
        if i < 0 {
            i += n;
        } else if i >= n {
            i -= n;
        }
        let i = if (0..n).contains(&i) {
            i
        } else {
            i.rem_euclid(n)
        } as usize;
        let j = if i + 1 == self.lift.len() { 0 } else { i + 1 };
        self.lift[i] + t * (self.lift[j] - self.lift[i])
    }
}

/// A valve's discharge coefficient against its lift over its head diameter, L/D (the way flow
/// benches report it, e.g. Heywood, Internal Combustion Engine Fundamentals, fig. 6-13):
/// linear between the points, held at the end values beyond them.
#[derive(Debug, Clone, PartialEq)]
pub struct LiftDischarge {
    points: Vec<(f64, f64)>,
}

impl LiftDischarge {
    /// From (L/D, C_D) points: at least two, L/D finite, ≥ 0 and strictly increasing, C_D in
    /// (0, 1].
    ///
    /// ```
    /// use vengine_analytic::LiftDischarge;
    /// let d = LiftDischarge::new(&[(0.0, 0.2), (0.1, 0.6), (0.3, 0.7)]).unwrap();
    /// // halfway between the first two points: 0.4; beyond the last: 0.7
    /// assert!((d.at(0.05) - 0.4).abs() < 1e-15 && d.at(0.5) == 0.7);
    /// ```
    pub fn new(points: &[(f64, f64)]) -> Result<Self, AnalyticError> {
        let bad = |reason: &str| AnalyticError::OutOfRange {
            parameter: "discharge",
            value: points.len() as f64,
            reason: reason.to_string(),
        };
        if points.len() < 2 {
            return Err(bad("needs at least two (L/D, C_D) points"));
        }
        if points
            .iter()
            .any(|(l, c)| !(l.is_finite() && *l >= 0.0 && c.is_finite() && *c > 0.0 && *c <= 1.0))
        {
            return Err(bad("needs L/D finite and at least 0, C_D in (0, 1]"));
        }
        if points.windows(2).any(|w| w[1].0 <= w[0].0) {
            return Err(bad("needs L/D strictly increasing"));
        }
        Ok(Self {
            points: points.to_vec(),
        })
    }

    /// C_D at lift over diameter `l_over_d`.
    pub fn at(&self, l_over_d: f64) -> f64 {
        let p = &self.points;
        let k = p.partition_point(|q| q.0 < l_over_d);
        if k == 0 {
            return p[0].1;
        }
        if k == p.len() {
            return p[p.len() - 1].1;
        }
        let ((l0, c0), (l1, c1)) = (p[k - 1], p[k]);
        c0 + (c1 - c0) * (l_over_d - l0) / (l1 - l0)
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
    /// The discharge coefficient against L/D, if mapped (else the run's constant applies).
    pub discharge: Option<LiftDischarge>,
}

impl ValveSet {
    /// The follower's lift (m) at a cylinder's cycle angle (rad) and the engine speed
    /// (rad/s): the lift curve read at the cycle angle less the peak's, advanced by the
    /// phasing, `curve(θ − θ_peak + φ(ω))` (Eq. 5.8 with the cam phaser).
    pub fn follower_lift(&self, cycle_angle: f64, speed: f64) -> f64 {
        self.curve
            .at(cycle_angle - self.peak_angle + self.phasing.at(speed))
    }

    /// Valve lift (m) at a cylinder's cycle angle (rad) and the engine speed (rad/s):
    /// rocker ratio × (follower lift − clearance), never negative.
    pub fn lift(&self, cycle_angle: f64, speed: f64) -> f64 {
        let follower = self.follower_lift(cycle_angle, speed);
        self.rocker_ratio.at(speed) * (follower - self.clearance).max(0.0)
    }

    /// The cylinder's flow area through this set (m²): count × one valve's area at the lift.
    pub fn area(&self, cycle_angle: f64, speed: f64) -> f64 {
        let lift = self.lift(cycle_angle, speed);
        if lift <= 0.0 {
            // seated (every area model's is 0 there)
            return 0.0;
        }
        self.count as f64 * self.valve.area(self.model, lift)
    }

    /// The discharge coefficient at the present lift, C_D(L/D) with D the head diameter, if
    /// mapped.
    pub fn discharge_coefficient(&self, cycle_angle: f64, speed: f64) -> Option<f64> {
        self.discharge
            .as_ref()
            .map(|d| d.at(self.lift(cycle_angle, speed) / self.valve.geometry().head_diameter))
    }

    /// Opening and closing crank angles (rad, in [0, cycle)) at which the valve lift crosses
    /// `check_lift` (m) at speed ω, scanned at `resolution` points (the thesis' timing
    /// application reads IVO/IVC/EVO/EVC this way), of the event around the highest lift (see
    /// [`lift_events`]). `None` if it never exceeds it, or never falls back to it.
    pub fn timing(&self, check_lift: f64, speed: f64, resolution: usize) -> Option<(f64, f64)> {
        let cycle = self.curve.cycle;
        let n = resolution.max(16);
        let lifts: Vec<f64> = (0..n)
            .map(|k| self.lift(cycle * k as f64 / n as f64, speed))
            .collect();
        lift_events(&lifts, check_lift)
            .map(|(o, c)| (cycle * o as f64 / n as f64, cycle * c as f64 / n as f64))
    }
}

/// Opening and closing of a periodic, evenly sampled lift curve at `check_lift` (m), of the
/// lift event that holds its highest sample: the index of the first sample above the check lift
/// after one at or below it, walking back from the peak, and of the first at or below it
/// walking on from the peak. A second lobe's event (a secondary lift, a valve's bounce) is
/// not this one's opening or closing. `None` if the lift never rises above the check lift, or
/// never falls back to it (a valve that never seats). A NaN sample counts as closed.
///
/// ```
/// use vengine_analytic::lift_events;
/// let lift = [0.0, 0.0, 1e-3, 2e-3, 1e-3, 0.0];
/// assert_eq!(lift_events(&lift, 0.0), Some((2, 5)));
/// assert_eq!(lift_events(&lift, 1.5e-3), Some((3, 4)));
/// assert_eq!(lift_events(&lift, 5e-3), None);
/// // a small second event wrapping round the cycle's end is not the main one's opening
/// let two = [0.5e-3, 0.0, 1e-3, 3e-3, 1e-3, 0.0, 0.5e-3];
/// assert_eq!(lift_events(&two, 0.0), Some((2, 5)));
/// ```
pub fn lift_events(lifts: &[f64], check_lift: f64) -> Option<(usize, usize)> {
    let n = lifts.len();
    // a NaN sample counts as closed, as a lift not above the check lift
    let closed = |k: usize| lifts[k].is_nan() || lifts[k] <= check_lift;
    let peak = (0..n)
        .filter(|&k| !lifts[k].is_nan())
        .max_by(|&a, &b| lifts[a].total_cmp(&lifts[b]))?;
    if closed(peak) {
        return None;
    }
    // the first closed sample from the peak, each way
    let seated = |direction: isize| {
        (1..n as isize)
            .map(|d| (peak as isize + direction * d).rem_euclid(n as isize) as usize)
            .find(|&k| closed(k))
    };
    let (before, after) = (seated(-1)?, seated(1)?);
    Some(((before + 1) % n, after))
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

    fn discharge(&self, cycle_angle: f64, speed: f64) -> (Option<f64>, Option<f64>) {
        (
            self.intake.discharge_coefficient(cycle_angle, speed),
            self.exhaust.discharge_coefficient(cycle_angle, speed),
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

/// The EngMap "valve lift signal" model (thesis Ch. 10.4.2): one valve's measured lift,
/// streamed in as it is sampled, stands for every cylinder's valve of that kind — all valves
/// are assumed to follow the same motion, so cylinder i's lift at its own cycle angle c is the
/// measured valve's lift when *its* cycle angle was c (the phase shift of the signal).
///
/// The stream is resampled onto `resolution` evenly spaced bins over one cycle by linear
/// interpolation between consecutive samples, so samples need not fall on the bins; a bin holds
/// the latest cycle's value. A jump backwards or of more than half a cycle between samples
/// (a gap in the log) is not bridged.
#[derive(Debug, Clone, PartialEq)]
pub struct LiftSignal {
    bins: Vec<f64>,
    seen: Vec<bool>,
    cycle: f64,
    last: Option<(f64, f64)>,
}

impl LiftSignal {
    /// An empty signal over a cycle of `cycle` rad (4π four-stroke), `resolution` bins (≥ 16).
    pub fn new(resolution: usize, cycle: f64) -> Result<Self, AnalyticError> {
        if resolution < 16 || !(cycle.is_finite() && cycle > 0.0) {
            return Err(AnalyticError::OutOfRange {
                parameter: "lift_signal",
                value: resolution as f64,
                reason: "needs at least 16 bins over a positive cycle".into(),
            });
        }
        Ok(Self {
            bins: vec![0.0; resolution],
            seen: vec![false; resolution],
            cycle,
            last: None,
        })
    }

    fn step(&self) -> f64 {
        self.cycle / self.bins.len() as f64
    }

    /// Records the measured valve's lift (m) at its unbounded engine angle (rad, increasing
    /// as the engine turns; the cycle angle is taken modulo the cycle).
    pub fn record(&mut self, engine_angle: f64, lift: f64) {
        if !(engine_angle.is_finite() && lift.is_finite()) {
            self.last = None;
            return;
        }
        let step = self.step();
        if let Some((a0, l0)) = self.last {
            let span = engine_angle - a0;
            if span > 0.0 && span <= 0.5 * self.cycle {
                // every bin angle in (a0, a1], by one criterion (the floor of angle/step) so
                // that consecutive spans neither skip nor repeat a bin
                let first = (a0 / step).floor() as i64 + 1;
                let last = (engine_angle / step).floor() as i64;
                for k in first..=last {
                    let t = ((k as f64 * step - a0) / span).clamp(0.0, 1.0);
                    let index = k.rem_euclid(self.bins.len() as i64) as usize;
                    self.bins[index] = l0 + t * (lift - l0);
                    self.seen[index] = true;
                }
            }
        }
        self.last = Some((engine_angle, lift));
    }

    /// The fraction of the cycle's bins recorded so far (1 once a whole cycle has streamed in).
    pub fn coverage(&self) -> f64 {
        self.seen.iter().filter(|s| **s).count() as f64 / self.bins.len() as f64
    }

    /// The lift (m) at cycle angle `cycle_angle` (rad) of the measured valve — hence of any
    /// cylinder's valve at its own cycle angle — linearly interpolated between bins; `None`
    /// where the signal has not covered it yet.
    ///
    /// ```
    /// use vengine_analytic::LiftSignal;
    /// let cycle = 4.0 * std::f64::consts::PI;
    /// let mut s = LiftSignal::new(720, cycle).unwrap();
    /// // a lift ramp sampled every 0.7° over a cycle and a bit: 1 mm per radian of cycle angle
    /// for k in 0..1100 {
    ///     let a = (k as f64 * 0.7).to_radians();
    ///     s.record(a, 1e-3 * a.rem_euclid(cycle));
    /// }
    /// assert_eq!(s.coverage(), 1.0);
    /// // 1 rad into the cycle: 1 mm (between bins, the ramp is linear)
    /// assert!((s.lift(1.0).unwrap() - 1e-3).abs() < 1e-12);
    /// ```
    pub fn lift(&self, cycle_angle: f64) -> Option<f64> {
        let n = self.bins.len();
        let x = cycle_angle.rem_euclid(self.cycle) / self.step();
        let i = (x.floor() as usize).min(n - 1);
        let j = (i + 1) % n;
        if !(self.seen[i] && self.seen[j]) {
            return None;
        }
        let t = x - i as f64;
        Some(self.bins[i] + t * (self.bins[j] - self.bins[i]))
    }
}

#[cfg(test)]
mod lift_signal_tests {
    use super::LiftSignal;
    use std::f64::consts::PI;

    /// A smooth periodic lift sampled at an angle step unrelated to the bins is recovered at
    /// any cycle angle to the interpolation's accuracy, h²/8·max|l''|.
    #[test]
    fn resampled_signal_matches_the_source() {
        let cycle = 4.0 * PI;
        let source = |a: f64| 4e-3 * (1.0 - (a * 2.0 * PI / cycle).cos());
        let mut s = LiftSignal::new(1440, cycle).unwrap();
        let start = 100.0; // an unbounded engine angle well into the run
        let mut a = start;
        while a < start + 1.2 * cycle {
            s.record(a, source(a));
            a += 0.0031;
        }
        assert_eq!(s.coverage(), 1.0);
        let h = cycle / 1440.0;
        // l'' ≤ 4 mm·(2π/cycle)² = 4 mm·0.25; linear interpolation twice (samples, bins)
        let bound = 2.0 * (0.0031f64.max(h)).powi(2) / 8.0 * 4e-3 * 0.25 + 1e-15;
        for k in 0..1000 {
            let c = cycle * k as f64 / 1000.0 + 0.001;
            assert!((s.lift(c).unwrap() - source(c)).abs() <= bound, "{c}");
        }
        // an angle a rounding short of the cycle's start, which the remainder rounds to the
        // cycle's end (one bin past the last), reads the start
        assert_eq!((-1e-18f64).rem_euclid(cycle), cycle);
        assert!((s.lift(-1e-18).unwrap() - s.lift(0.0).unwrap()).abs() < 1e-18);
    }

    /// Regression: deciding "bin angle ≤ sample angle" by a multiplication in one span and by a
    /// floor of a division in the next skipped a bin now and then (99.9% coverage after a
    /// cycle and a half of 0.5° samples from −440°).
    #[test]
    fn no_bin_is_skipped_by_rounding() {
        let cycle = 4.0 * PI;
        let mut s = LiftSignal::new(7200, cycle).unwrap();
        for k in 200..2360 {
            s.record((k as f64 * 0.5 - 540.0).to_radians(), 1e-3);
        }
        assert_eq!(s.coverage(), 1.0);
    }

    #[test]
    fn gaps_and_partial_cycles_are_not_invented() {
        let cycle = 4.0 * PI;
        let mut s = LiftSignal::new(720, cycle).unwrap();
        s.record(0.0, 1e-3);
        s.record(1.0, 1e-3);
        // a jump of more than half a cycle is a gap: nothing filled beyond 1 rad
        s.record(8.0, 2e-3);
        assert!(s.lift(0.5).is_some());
        assert!(s.lift(4.0).is_none());
        assert!(s.coverage() < 0.1);
        // backwards is not bridged either
        s.record(7.0, 5e-3);
        assert!(s.lift(7.5).is_none());
        assert!(LiftSignal::new(8, cycle).is_err());
        assert!(LiftSignal::new(720, 0.0).is_err());
    }
}
