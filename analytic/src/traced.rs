//! A reduced engine for real-time use: the full model's own cycles as tables.
//!
//! The whole engine's cycle-by-cycle model ([`crate::run_engine`]) resolves every cylinder's
//! gas exchange, and that costs it (see docs/speed.md). A hardware-in-the-loop or
//! powertrain model asks less of it: the crank-angle-resolved torque, the manifold's filling
//! and the crankshaft's speed. [`CycleTraces`] tabulates the one-cylinder model's settled
//! cycle against the manifold pressure it breathes (the work the gas does on the piston and
//! the mass it takes in, over each step of the cycle), and [`run_traced`] runs a whole engine
//! from those tables: each cylinder at its phase, the manifold filled through the throttle and
//! emptied by the cylinders' tabulated intake, the charge trapped at its intake's closing at
//! the pressure of that moment. Its cost is a table lookup per cylinder and step.
//!
//! With the tables at several speeds ([`SpeedTraces`]), [`run_traced_engine`] runs it along a
//! speed ramp or with its crankshaft free ([`TracedSpeed`]), and [`TracedEngine`] one step at
//! a time, for a real-time loop that sets the throttle and the load at every step.
//!
//! The tables can be one cylinder's, breathing from a manifold held at each pressure
//! ([`CycleTraces::from_model`], quick to make), or the whole engine's behind its own
//! manifold at steady throttles ([`CycleTraces::from_engine`]): these hold the manifold's
//! coupling between the cylinders (its pulsation, the gas one cylinder's overlap pushes back
//! for the next), which one cylinder's miss most at light load (there they put the torque
//! several per cent high), and the reduced engine reads them at the firing interval's mean
//! manifold pressure ([`TracesIndex`]).
//!
//! What it leaves out, against the full model: the cylinders' breathing is quasi-steady (each
//! step's intake and work are those of a settled cycle at the pressure and speed of the
//! moment, so the residual's memory of the cycle before and, with one cylinder's tables, the
//! manifold's pulsation within a cycle are not fed back), and between the tabulated pressures
//! and speeds the tables are linear.

use crate::dynamics::CylinderDynamics;
use crate::engine_cycle::{
    run_engine_until, CrankshaftDynamics, EngineSettings, Fueling, Intake, Load, SpeedRamp,
};
use crate::gas_exchange::{port_flow, Port, Reservoir};
use crate::motored::{chen_flynn_fmep, motored_cycles, MotoredSettings};
use crate::sies::Valvetrain;
use crate::thermo::GasModel;
use crate::{AnalyticError, Mechanism};
use std::f64::consts::PI;

/// A cylinder's settled cycle at a held speed, against the manifold pressure: over each step
/// k of the cycle (from cycle angle k·4π/n to (k+1)·4π/n, 0 at firing TDC) the work the gas
/// does on the piston, the net mass it takes in through the intake and its pressure at the
/// step's end. One cylinder's against the manifold pressure it breathed
/// ([`CycleTraces::from_model`]), or the whole engine's cylinders' mean against the settled
/// cycle's mean manifold pressure ([`CycleTraces::from_engine`]), as [`CycleTraces::index`]
/// says.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleTraces {
    /// Crank speed ω the cycles were run at (rad/s).
    pub speed: f64,
    /// The manifold pressures (Pa), strictly rising, at least two: those the cylinder
    /// breathed, or the whole engine's cycle-mean ones.
    pub pressures: Vec<f64>,
    /// At each pressure, the work ∫p·dV over each step (J), n steps.
    pub work: Vec<Vec<f64>>,
    /// At each pressure, the net mass in through the intake over each step (kg), n steps.
    pub inducted: Vec<Vec<f64>>,
    /// At each pressure, the cylinder pressure at each step's end (Pa), n steps.
    pub cylinder_pressure: Vec<Vec<f64>>,
    /// The step in which the intake closes: the first with no intake area at its start after
    /// the intake's open ones. From it until [`CycleTraces::opening_step`] the cylinder's work
    /// follows the pressure its charge was trapped at.
    pub closing_step: usize,
    /// The first step with exhaust area at its end: the charge's release.
    pub opening_step: usize,
    /// The manifold pressure the tables are indexed by, and so the one the reduced engine
    /// reads them at.
    pub index: TracesIndex,
}

/// The manifold pressure a reduced engine's tables are indexed by, and so the one
/// [`TracedEngine`] looks them up at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TracesIndex {
    /// The manifold's pressure at each step's start: tables of one cylinder breathing from a
    /// manifold held at each pressure ([`CycleTraces::from_model`]).
    #[default]
    Instantaneous,
    /// The mean p̄ of the manifold's pressures at the starts of the last firing interval's m
    /// steps (m = n/N for N cylinders evenly spaced over the n of the cycle, else the whole
    /// cycle's n), the present step's included (the start's where there were fewer): tables
    /// of the whole engine behind its manifold against its settled cycle's mean pressure
    /// ([`CycleTraces::from_engine`]). Through the mean the lookup does not see the pulsation
    /// the cylinders make, which the tables hold already. A charge trapped at a step is
    /// looked up at p̄ (which, lagging the present pressure by half the window, stands for
    /// the pressures its intake drew at); every other step at p̄ carried along its trend by
    /// half the window, p̄ + (p_k − p_k−m)·(m − 1)/(2m): the present pressure exactly along a
    /// linear ramp, p̄ at a periodic steady state.
    FiringMean,
}

/// A steady throttle to tabulate the whole engine at ([`CycleTraces::from_engine`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyThrottle {
    /// The throttle's effective area C_D·A_th (m², > 0).
    pub throttle_area: f64,
    /// The manifold's pressure the run starts from (Pa, > 0): near where it settles, it
    /// settles in fewer cycles ([`CycleTraces::throttle_area_at`] gives an area for a pressure).
    pub start_pressure: f64,
}

/// The largest change of a point's cycle-mean manifold pressure over its last cycle, as a
/// fraction of itself, at which [`CycleTraces::from_engine`] takes the point as settled.
pub const SETTLED_MANIFOLD_CHANGE: f64 = 1e-4;

/// The change of a point's cycle-mean manifold pressure and of its cylinders' inducted mass
/// over a cycle, each as a fraction of itself, at which [`CycleTraces::from_engine`] stops
/// running it: a tenth of [`SETTLED_MANIFOLD_CHANGE`], so that a point stopped there is
/// settled with room to spare. The inducted mass too, because the MAP can stand still while
/// the charge still moves (near full load at 1000 rpm, stopped on the MAP alone, the tables'
/// torque settled 0.23% low).
pub const STOP_CHANGE: f64 = 1e-5;

/// Refuses a list of manifold pressures to tabulate at that is not two or more, positive,
/// finite and strictly rising.
fn check_pressures(pressures: &[f64]) -> Result<(), AnalyticError> {
    if pressures.len() < 2
        || pressures.iter().any(|p| !(p.is_finite() && *p > 0.0))
        || pressures.windows(2).any(|w| w[0] >= w[1])
    {
        return Err(AnalyticError::OutOfRange {
            parameter: "pressures",
            value: pressures.first().copied().unwrap_or(f64::NAN),
            reason: "needs two or more positive finite manifold pressures, strictly rising".into(),
        });
    }
    Ok(())
}

/// The step in which the intake closes (the first with no intake area at its start after
/// the intake's open ones) and the first step with exhaust area at its end, on a grid of `n`
/// steps a cycle at speed ω (rad/s).
fn valve_events(
    valves: &dyn Valvetrain,
    n: usize,
    speed: f64,
) -> Result<(usize, usize), AnalyticError> {
    let h = 4.0 * PI / n as f64;
    let open = |k: usize, which: usize| {
        let (a_in, a_ex) = valves.areas((k % n) as f64 * h, speed);
        [a_in, a_ex][which] > 0.0
    };
    let closing_step = (1..=n).find(|&k| open(k - 1, 0) && !open(k, 0));
    let opening_step = (1..=n).find(|&k| !open(k, 1) && open(k + 1, 1));
    let (Some(closing_step), Some(opening_step)) = (closing_step, opening_step) else {
        return Err(AnalyticError::OutOfRange {
            parameter: "valves",
            value: f64::NAN,
            reason: "the intake must close and the exhaust open within the cycle".into(),
        });
    };
    Ok((closing_step % n, opening_step % n))
}

/// Each cylinder's cycle step at engine step 0, −ζ_i/h on a grid of `n` steps a cycle of
/// h = 4π/n. Errors where a phase is not a whole number of steps (to 1e-6 of one).
fn grid_offsets(phases: &[f64], n: usize) -> Result<Vec<usize>, AnalyticError> {
    let h = 4.0 * PI / n as f64;
    phases
        .iter()
        .map(|&z| {
            let k = (-z / h).rem_euclid(n as f64);
            let whole = k.round();
            if (k - whole).abs() > 1e-6 {
                Err(AnalyticError::InvalidPhases {
                    phases: phases.iter().map(|p| p.to_degrees()).collect(),
                    reason: format!("each must be a whole number of the traces' {n} steps a cycle"),
                })
            } else {
                Ok(whole as usize % n)
            }
        })
        .collect()
}

/// Where a pressure lies in [`CycleTraces::pressures`]: the two tabulated pressures about it
/// (the end pair beyond them) and its fraction of the way from the first to the second.
#[derive(Debug, Clone, Copy)]
struct Between {
    low: usize,
    fraction: f64,
}

impl CycleTraces {
    /// The traces of the one-cylinder model ([`motored_cycles`]) under `settings` with its
    /// manifold at each of `pressures` (Pa, strictly rising, at least two; its temperature the
    /// settings'): the last of `cycles` cycles (at least 2) of each, on the settings' step grid.
    /// The intake's closing and the exhaust's opening are read off `valves` on that grid.
    ///
    /// Errors where a pressure is not positive and finite or the list not rising, where the
    /// model fails, and where the valves do not both open and close within the cycle.
    pub fn from_model(
        gas: &GasModel,
        mechanism: &Mechanism,
        valves: &dyn Valvetrain,
        settings: &MotoredSettings,
        pressures: &[f64],
        cycles: usize,
    ) -> Result<Self, AnalyticError> {
        check_pressures(pressures)?;
        if cycles < 2 {
            return Err(AnalyticError::OutOfRange {
                parameter: "cycles",
                value: cycles as f64,
                reason: "the traces are of a settled cycle: at least 2".into(),
            });
        }
        let n = settings.steps_per_cycle;
        let (mut work, mut inducted, mut cylinder_pressure) = (vec![], vec![], vec![]);
        for &p in pressures {
            let mut s = *settings;
            s.manifold.pressure = p;
            let (mut w, mut m, mut q) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            let (mut last_work, mut last_inducted) = (0.0, 0.0);
            motored_cycles(gas, mechanism, valves, &s, cycles, |step| {
                if step.cycle + 1 != cycles {
                    return;
                }
                // the step ending at (k+1)·4π/n; the cycle's integrals start again at 0
                let k = ((step.cycle_angle / (4.0 * PI) * n as f64).round() as usize + n - 1) % n;
                if k == 0 {
                    (last_work, last_inducted) = (0.0, 0.0);
                }
                w[k] = step.work - last_work;
                m[k] = step.inducted_mass - last_inducted;
                q[k] = step.pressure;
                (last_work, last_inducted) = (step.work, step.inducted_mass);
            })?;
            work.push(w);
            inducted.push(m);
            cylinder_pressure.push(q);
        }
        let (closing_step, opening_step) = valve_events(valves, n, settings.speed)?;
        Ok(Self {
            speed: settings.speed,
            pressures: pressures.to_vec(),
            work,
            inducted,
            cylinder_pressure,
            closing_step,
            opening_step,
            index: TracesIndex::Instantaneous,
        })
    }

    /// The traces of the whole engine ([`run_engine_fueled`](crate::run_engine_fueled)): its
    /// cylinders, each of `mechanism` at its phase (`phases`, rad), through `valves` under
    /// `settings` (the intake a manifold, the speed held: no crankshaft, no ramp; the
    /// manifold's start is each point's), fuelled by `ecu` where given, at each of `points` a
    /// steady throttle, each until its cycle-mean manifold pressure and its cylinders' inducted
    /// mass move by no more than [`STOP_CHANGE`] of themselves over a cycle, or for `cycles`
    /// cycles (at least 2) if that comes first: over the last cycle, the cylinders' mean of
    /// each one's work, intake and pressure over each step of its own cycle, against that
    /// cycle's mean manifold pressure ([`TracesIndex::FiringMean`]).
    ///
    /// So the tables hold what one cylinder's at a fixed manifold pressure
    /// ([`CycleTraces::from_model`]) leave out: the manifold's pulsation, the gas one
    /// cylinder's overlap pushes back into it for the next one's intake, an ECU's spark and
    /// fuel at the load. A point is settled where its cycle-mean manifold pressure moved by
    /// no more than [`SETTLED_MANIFOLD_CHANGE`] of itself over the last cycle.
    ///
    /// Errors where a point's area or start is not positive and finite or the areas do not
    /// rise strictly, where the settings' intake is fixed or their speed free or ramped, where
    /// there are no cylinders or a phase is not a whole number of the steps, where the model
    /// fails, where a point has not settled or the points' pressures do not rise
    /// with their areas, and where the valves do not both open and close within the cycle.
    #[allow(clippy::too_many_arguments)]
    pub fn from_engine(
        gas: &GasModel,
        mechanism: &Mechanism,
        phases: &[f64],
        valves: &dyn Valvetrain,
        settings: &EngineSettings,
        ecu: Option<&dyn Fueling>,
        points: &[SteadyThrottle],
        cycles: usize,
    ) -> Result<Self, AnalyticError> {
        let refuse = |parameter: &'static str, value: f64, reason: &str| {
            Err(AnalyticError::OutOfRange {
                parameter,
                value,
                reason: reason.into(),
            })
        };
        if cycles < 2 {
            return refuse(
                "cycles",
                cycles as f64,
                "the traces are of a settled cycle: at least 2",
            );
        }
        if points.len() < 2 {
            return refuse(
                "points",
                points.len() as f64,
                "needs two or more steady throttles",
            );
        }
        for p in points {
            for (parameter, value) in [
                ("throttle_area", p.throttle_area),
                ("start_pressure", p.start_pressure),
            ] {
                if !(value.is_finite() && value > 0.0) {
                    return refuse(parameter, value, "must be positive and finite");
                }
            }
        }
        if let Some(w) = points
            .windows(2)
            .find(|w| w[0].throttle_area >= w[1].throttle_area)
        {
            return refuse(
                "throttle_area",
                w[1].throttle_area,
                "the points' throttle areas must rise strictly",
            );
        }
        let Intake::Manifold {
            volume,
            ambient,
            temperature,
            ..
        } = settings.intake
        else {
            return refuse(
                "intake",
                f64::NAN,
                "the whole engine's traces are of its cylinders behind their manifold, not at a fixed intake",
            );
        };
        if settings.crankshaft.is_some() || settings.ramp.is_some() {
            return refuse(
                "speed",
                settings.speed,
                "the traces are at a held speed: no free crankshaft, no ramp",
            );
        }
        let n = settings.steps_per_cycle;
        let cylinders = phases.len();
        // each cylinder's steps of its own cycle on the grid, so that their mean is of the
        // same steps: its own step at the engine's step k is k + its offset
        if cylinders == 0 {
            return refuse("phases", 0.0, "needs one cylinder or more");
        }
        let offsets = grid_offsets(phases, n)?;
        let (mut work, mut inducted, mut cylinder_pressure, mut pressures) =
            (vec![], vec![], vec![], vec![]);
        for point in points {
            let s = EngineSettings {
                intake: Intake::Manifold {
                    volume,
                    ambient,
                    temperature,
                    start_pressure: Some(point.start_pressure),
                },
                ..*settings
            };
            let (mut w, mut m, mut q) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            let mut last = vec![(0.0, 0.0); cylinders];
            let area = point.throttle_area;
            let run = run_engine_until(
                gas,
                mechanism,
                phases,
                valves,
                &s,
                &|_| area,
                ecu,
                cycles,
                |step| {
                    // each cycle's traces in place of the cycle before's: the last are kept
                    if step.step == 0 {
                        w.fill(0.0);
                        m.fill(0.0);
                        q.fill(0.0);
                    }
                    // the cylinders' integrals start again at the engine's step 0
                    for (i, c) in step.cylinders.iter().enumerate() {
                        if step.step == 0 {
                            last[i] = (0.0, 0.0);
                        }
                        let k = (step.step + offsets[i]) % n;
                        w[k] += c.work - last[i].0;
                        m[k] += c.inducted_mass - last[i].1;
                        q[k] += c.pressure;
                        last[i] = (c.work, c.inducted_mass);
                    }
                },
                |run| match run {
                    [.., before, end] => {
                        let inducted = |c: &crate::EngineCycle| {
                            c.cylinders.iter().map(|c| c.inducted_mass).sum::<f64>()
                        };
                        (end.manifold_pressure / before.manifold_pressure - 1.0).abs()
                            <= STOP_CHANGE
                            && (inducted(end) / inducted(before) - 1.0).abs() <= STOP_CHANGE
                    }
                    _ => false,
                },
            )?;
            let (end, before) = (&run[run.len() - 1], &run[run.len() - 2]);
            let change = end.manifold_pressure / before.manifold_pressure - 1.0;
            if change.is_nan() || change.abs() > SETTLED_MANIFOLD_CHANGE {
                return refuse(
                    "cycles",
                    cycles as f64,
                    &format!(
                        "the engine at a throttle area of {area:e} m² has not settled: its mean manifold pressure moved by {change:.1e} of itself over the last cycle (at most {SETTLED_MANIFOLD_CHANGE:e}); run more cycles or start nearer"
                    ),
                );
            }
            let mean = |v: Vec<f64>| v.into_iter().map(|x| x / cylinders as f64).collect();
            work.push(mean(w));
            inducted.push(mean(m));
            cylinder_pressure.push(mean(q));
            pressures.push(end.manifold_pressure);
        }
        if let Some(k) = (1..pressures.len()).find(|&k| pressures[k] <= pressures[k - 1]) {
            return refuse(
                "throttle_area",
                points[k].throttle_area,
                "the engine's manifold pressure must rise with the throttle's area",
            );
        }
        let (closing_step, opening_step) = valve_events(valves, n, settings.speed)?;
        Ok(Self {
            speed: settings.speed,
            pressures,
            work,
            inducted,
            cylinder_pressure,
            closing_step,
            opening_step,
            index: TracesIndex::FiringMean,
        })
    }

    /// The throttle's effective area C_D·A_th (m²) at which an engine of `cylinders` of these
    /// cylinders, at the tables' speed, settles with its manifold at `pressure` (Pa, positive
    /// and below the ambient's): where the throttle's flow from the ambient of `settings` at
    /// the manifold's temperature, linear in the area, feeds what the cylinders take in,
    /// A·ṁ_th(1 m², p) = N·Σ_k Δm_k(p)·ω/(4π). A start for [`CycleTraces::from_engine`]'s
    /// points.
    ///
    /// Errors where the pressure is not positive and below the ambient's or the cylinders
    /// take nothing in there.
    ///
    /// ```
    /// use vengine_analytic::*;
    /// // cylinders that take in 0.2 g a cycle at 4π/ω = 40 ms: four of them draw 20 g/s, and
    /// // the orifice law at 0.5 bar from 1 bar, 300 K gives 234 kg/s per m²
    /// let t = CycleTraces {
    ///     speed: 100.0 * std::f64::consts::PI,
    ///     pressures: vec![4e4, 8e4],
    ///     work: vec![vec![0.0; 2]; 2],
    ///     inducted: vec![vec![2e-4, 0.0]; 2],
    ///     cylinder_pressure: vec![vec![0.0; 2]; 2],
    ///     closing_step: 1,
    ///     opening_step: 0,
    ///     index: TracesIndex::Instantaneous,
    /// };
    /// let air = GasModel::nasa_air();
    /// let ambient = Reservoir { pressure: 1e5, temperature: 300.0 };
    /// let settings = TracedSettings {
    ///     manifold_volume: 1e-3, manifold_temperature: 300.0, ambient, gas: &air,
    ///     start_pressure: 5e4,
    /// };
    /// let area = t.throttle_area_at(5e4, &settings, 4)?;
    /// let unit = port_flow(&air, 300.0, 5e4, &Port { effective_area: 1.0, reservoir: ambient })?;
    /// assert!((area * unit - 0.02).abs() < 1e-15);
    /// assert!((unit - 234.0).abs() < 1.0);
    /// # Ok::<(), AnalyticError>(())
    /// ```
    pub fn throttle_area_at(
        &self,
        pressure: f64,
        settings: &TracedSettings,
        cylinders: usize,
    ) -> Result<f64, AnalyticError> {
        let ambient = settings.ambient.pressure;
        if !(pressure.is_finite() && pressure > 0.0 && pressure < ambient) {
            return Err(AnalyticError::OutOfRange {
                parameter: "pressure",
                value: pressure,
                reason: format!("a throttled manifold's pressure lies in (0, {ambient}) Pa"),
            });
        }
        let at = self.between(pressure);
        let cycle: f64 = (0..self.steps())
            .map(|k| Self::value(&self.inducted, at, k))
            .sum();
        let drawn = cylinders as f64 * cycle * self.speed / (4.0 * PI);
        let unit = port_flow(
            settings.gas,
            settings.manifold_temperature,
            pressure,
            &Port {
                effective_area: 1.0,
                reservoir: settings.ambient,
            },
        )?;
        if !(drawn > 0.0 && unit > 0.0) {
            return Err(AnalyticError::OutOfRange {
                parameter: "pressure",
                value: pressure,
                reason: "the cylinders take nothing in there".into(),
            });
        }
        Ok(drawn / unit)
    }

    /// Steps per cycle.
    pub fn steps(&self) -> usize {
        self.work.first().map_or(0, Vec::len)
    }

    /// Checks the tables can be run: a positive finite speed; two or more positive finite
    /// pressures, strictly rising; at each, a finite value within ±1e15 at each of the same
    /// number of steps (at least 4) in every table (so that a cycle's sums stay finite); the
    /// closing and opening steps within the cycle.
    pub fn check(&self) -> Result<(), AnalyticError> {
        let refuse = |parameter: &'static str, value: f64, reason: &str| {
            Err(AnalyticError::OutOfRange {
                parameter,
                value,
                reason: reason.into(),
            })
        };
        if !(self.speed.is_finite() && self.speed > 0.0) {
            return refuse("speed", self.speed, "must be positive and finite");
        }
        check_pressures(&self.pressures)?;
        let p = &self.pressures;
        let n = self.steps();
        for (parameter, table) in [
            ("work", &self.work),
            ("inducted", &self.inducted),
            ("cylinder_pressure", &self.cylinder_pressure),
        ] {
            if table.len() != p.len() || table.iter().any(|row| row.len() != n) || n < 4 {
                return refuse(
                    parameter,
                    table.len() as f64,
                    "needs a row of the same steps (at least 4) at each pressure",
                );
            }
            if let Some(v) = table
                .iter()
                .flatten()
                .find(|v| !(v.is_finite() && v.abs() <= 1e15))
            {
                return refuse(
                    parameter,
                    *v,
                    "every value must be finite and within ±1e15 (no engine's work, mass or pressure comes near)",
                );
            }
        }
        for (parameter, step) in [
            ("closing_step", self.closing_step),
            ("opening_step", self.opening_step),
        ] {
            if step >= n {
                return refuse(parameter, step as f64, "must be a step of the cycle");
            }
        }
        Ok(())
    }

    fn between(&self, pressure: f64) -> Between {
        let p = &self.pressures;
        let k = p.partition_point(|&q| q < pressure).clamp(1, p.len() - 1);
        Between {
            low: k - 1,
            fraction: (pressure - p[k - 1]) / (p[k] - p[k - 1]),
        }
    }

    fn value(table: &[Vec<f64>], at: Between, step: usize) -> f64 {
        let (a, b) = (table[at.low][step], table[at.low + 1][step]);
        a + at.fraction * (b - a)
    }

    /// The work over cycle step `step` (below [`CycleTraces::steps`], else a panic) at
    /// manifold pressure `pressure` (J): linear in the pressure between the tabulated ones,
    /// along the end segments beyond them.
    ///
    /// ```
    /// use vengine_analytic::{CycleTraces, TracesIndex};
    /// let t = CycleTraces {
    ///     speed: 314.0,
    ///     pressures: vec![4e4, 8e4],
    ///     work: vec![vec![1.0, 2.0], vec![3.0, 6.0]],
    ///     inducted: vec![vec![0.0; 2], vec![0.0; 2]],
    ///     cylinder_pressure: vec![vec![0.0; 2], vec![0.0; 2]],
    ///     closing_step: 1,
    ///     opening_step: 0,
    ///     index: TracesIndex::Instantaneous,
    /// };
    /// // a quarter of the way from 40 to 80 kPa: 2 + (6 − 2)/4 = 3 J
    /// assert_eq!(t.work_at(5e4, 1), 3.0);
    /// // beyond: 100 kPa along the segment, 2 + 4·1.5 = 8 J
    /// assert_eq!(t.work_at(1e5, 1), 8.0);
    /// ```
    pub fn work_at(&self, pressure: f64, step: usize) -> f64 {
        Self::value(&self.work, self.between(pressure), step)
    }

    /// The net intake mass over cycle step `step` at manifold pressure `pressure` (kg), as
    /// [`CycleTraces::work_at`].
    pub fn inducted_at(&self, pressure: f64, step: usize) -> f64 {
        Self::value(&self.inducted, self.between(pressure), step)
    }

    /// The cylinder pressure at the end of cycle step `step` at manifold pressure `pressure`
    /// (Pa), as [`CycleTraces::work_at`].
    pub fn pressure_at(&self, pressure: f64, step: usize) -> f64 {
        Self::value(&self.cylinder_pressure, self.between(pressure), step)
    }

    /// Whether cycle step `step` lies where the charge is trapped: from the intake's closing
    /// to the exhaust's opening (through the cycle's end).
    pub fn trapped(&self, step: usize) -> bool {
        let (c, o) = (self.closing_step, self.opening_step);
        if c <= o {
            (c..o).contains(&step)
        } else {
            step >= c || step < o
        }
    }
}

/// What [`run_traced`] runs the engine's cylinders into.
#[derive(Debug, Clone, Copy)]
pub struct TracedSettings<'a> {
    /// The intake manifold's volume (m³), > 0.
    pub manifold_volume: f64,
    /// Its temperature (K), held (isothermal, as the full model's manifold at a temperature).
    pub manifold_temperature: f64,
    /// The ambient the throttle draws from.
    pub ambient: Reservoir,
    /// The air, for the manifold's gas constant and the throttle's flow.
    pub gas: &'a GasModel,
    /// The manifold's pressure at the start (Pa), > 0.
    pub start_pressure: f64,
}

/// One step of [`run_traced`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TracedStep {
    /// Cycle number (0-based).
    pub cycle: usize,
    /// Step within the cycle (0-based; the step ends at (step + 1)·4π/n of engine angle).
    pub step: usize,
    /// Time at the step's end (s).
    pub time: f64,
    /// The manifold pressure at the step's end (Pa).
    pub manifold_pressure: f64,
    /// The gas torque on the crankshaft over the step (N·m): Σ_i (W_i − p_a·ΔV_i)/Δθ, each
    /// cylinder's work less the ambient's on the piston's underside, over the step's angle.
    pub gas_torque: f64,
    /// The throttle's mass flow at the step's end (kg/s).
    pub throttle_flow: f64,
    /// The crankshaft's speed at the step's end (rad/s).
    pub speed: f64,
    /// The load's torque on a free crankshaft over the step (N·m, positive with rotation: a
    /// dynamometer absorbing reads negative); NaN where the speed is held or ramped.
    pub load_torque: f64,
}

/// One cycle of [`run_traced`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TracedCycle {
    /// Cycle number (0-based).
    pub cycle: usize,
    /// The manifold pressure's mean over the cycle's steps (Pa).
    pub manifold_pressure: f64,
    /// The gas torque's mean over the cycle (N·m): the cylinders' net work over 4π.
    pub torque: f64,
    /// The air taken in a cylinder over the cycle, the cylinders' mean (kg).
    pub inducted_mass: f64,
    /// The cylinders' mean of each one's highest pressure over the cycle's trapped steps (Pa):
    /// its tabulated pressure at the pressure its charge was trapped at, at the steps' ends.
    pub peak_pressure: f64,
    /// The cycle's duration (s): 4π/ω at a held speed.
    pub duration: f64,
    /// The crankshaft's speed at the cycle's end (rad/s).
    pub end_speed: f64,
    /// A free crankshaft's load torque over the cycle, its work over 4π (N·m, positive with
    /// rotation; 0 where the speed is held or ramped).
    pub load_torque: f64,
    /// A free crankshaft's friction torque over the cycle, its work over 4π (N·m, against the
    /// rotation; 0 where the speed is held or ramped, or without friction).
    pub friction_torque: f64,
}

impl TracedCycle {
    /// The cycle's mean speed, 4π over its duration (rad/s).
    ///
    /// ```
    /// use vengine_analytic::TracedCycle;
    /// // a 20 ms cycle: 6000 rev/min, 200π rad/s
    /// let c = TracedCycle { duration: 0.02, ..Default::default() };
    /// assert!((c.mean_speed() - 200.0 * std::f64::consts::PI).abs() < 1e-12);
    /// ```
    pub fn mean_speed(&self) -> f64 {
        4.0 * PI / self.duration
    }
}

/// The one-cylinder model's settled cycles at several speeds, each a [`CycleTraces`], for a
/// reduced engine whose speed moves: along a ramp, or with its crankshaft free
/// ([`run_traced_engine`]). Between the tabulated speeds the tables are linear in the speed,
/// as they are in the pressure.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedTraces {
    traces: Vec<CycleTraces>,
}

impl SpeedTraces {
    /// The tables at strictly rising speeds, each passing [`CycleTraces::check`], all on the
    /// same steps with the same intake closing, exhaust opening and [`TracesIndex`] (each may
    /// have manifold pressures of its own).
    ///
    /// Errors where there are none, where one fails its check, where the speeds do not rise
    /// and where the steps, the valves' events or the index differ.
    ///
    /// ```
    /// use vengine_analytic::{CycleTraces, SpeedTraces, TracesIndex};
    /// let at = |speed: f64| CycleTraces {
    ///     speed,
    ///     pressures: vec![4e4, 8e4],
    ///     work: vec![vec![1.0, 2.0, 3.0, 4.0]; 2],
    ///     inducted: vec![vec![0.0; 4]; 2],
    ///     cylinder_pressure: vec![vec![1e5; 4]; 2],
    ///     closing_step: 2,
    ///     opening_step: 0,
    ///     index: TracesIndex::Instantaneous,
    /// };
    /// let t = SpeedTraces::new(vec![at(200.0), at(400.0)]).unwrap();
    /// assert_eq!(t.speeds(), vec![200.0, 400.0]);
    /// assert!(SpeedTraces::new(vec![at(400.0), at(200.0)]).is_err());
    /// ```
    pub fn new(traces: Vec<CycleTraces>) -> Result<Self, AnalyticError> {
        let refuse = |parameter: &'static str, value: f64, reason: &str| {
            Err(AnalyticError::OutOfRange {
                parameter,
                value,
                reason: reason.into(),
            })
        };
        let Some(first) = traces.first() else {
            return refuse("traces", 0.0, "needs the tables at one speed or more");
        };
        for t in &traces {
            t.check()?;
            if t.steps() != first.steps()
                || t.closing_step != first.closing_step
                || t.opening_step != first.opening_step
                || t.index != first.index
            {
                return refuse(
                    "traces",
                    t.speed,
                    "every speed's tables need the same steps, intake closing, exhaust opening and index",
                );
            }
        }
        if let Some(w) = traces.windows(2).find(|w| w[0].speed >= w[1].speed) {
            return refuse("speed", w[1].speed, "the tables' speeds must rise strictly");
        }
        Ok(Self { traces })
    }

    /// The tables, at rising speeds.
    pub fn traces(&self) -> &[CycleTraces] {
        &self.traces
    }

    /// Their speeds (rad/s), rising.
    pub fn speeds(&self) -> Vec<f64> {
        self.traces.iter().map(|t| t.speed).collect()
    }
}

/// Where a state lies in the tables at several speeds: the first of the two speeds about its
/// speed (the end pair beyond them), its fraction of the way to the second, and where its
/// pressure lies in each of the two.
#[derive(Debug, Clone, Copy)]
struct Lookup {
    table: usize,
    fraction: f64,
    low: Between,
    high: Between,
}

/// Tables the reduced engine runs from: at one speed ([`CycleTraces`]) or at several (a slice
/// of them), each with its own way to find where a state lies in them, so that the run at one
/// speed pays for no speed lookup.
trait Tables {
    /// Where speed ω (rad/s) and manifold pressure (Pa) lie in the tables.
    fn at(&self, speed: f64, pressure: f64) -> Lookup;
    /// The value of the table `pick` chooses at `at` and cycle step `step`.
    fn value(&self, at: &Lookup, pick: fn(&CycleTraces) -> &[Vec<f64>], step: usize) -> f64;
}

impl Tables for CycleTraces {
    /// The pressure alone: one speed's tables hold at every speed.
    #[inline]
    fn at(&self, _speed: f64, pressure: f64) -> Lookup {
        let at = self.between(pressure);
        Lookup {
            table: 0,
            fraction: 0.0,
            low: at,
            high: at,
        }
    }

    #[inline]
    fn value(&self, at: &Lookup, pick: fn(&CycleTraces) -> &[Vec<f64>], step: usize) -> f64 {
        CycleTraces::value(pick(self), at.low, step)
    }
}

impl Tables for [CycleTraces] {
    /// Bilinear: the two speeds about ω (the end pair beyond them), and the pressure in each.
    #[inline]
    fn at(&self, speed: f64, pressure: f64) -> Lookup {
        let k = self
            .partition_point(|t| t.speed < speed)
            .clamp(1, self.len() - 1);
        let (a, b) = (&self[k - 1], &self[k]);
        Lookup {
            table: k - 1,
            fraction: (speed - a.speed) / (b.speed - a.speed),
            low: a.between(pressure),
            high: b.between(pressure),
        }
    }

    #[inline]
    fn value(&self, at: &Lookup, pick: fn(&CycleTraces) -> &[Vec<f64>], step: usize) -> f64 {
        let a = CycleTraces::value(pick(&self[at.table]), at.low, step);
        let b = CycleTraces::value(pick(&self[at.table + 1]), at.high, step);
        a + at.fraction * (b - a)
    }
}

/// The tables a [`TracedEngine`] runs from: one speed's, or several speeds'.
#[derive(Debug, Clone, Copy)]
enum TableSet<'a> {
    One(&'a CycleTraces),
    Several(&'a [CycleTraces]),
}

impl<'a> TableSet<'a> {
    /// The first speed's tables: the steps and the valves' events all share.
    fn first(self) -> &'a CycleTraces {
        match self {
            TableSet::One(t) => t,
            TableSet::Several(t) => &t[0],
        }
    }

    /// [`Tables::at`], off the step's hot path.
    fn at(self, speed: f64, pressure: f64) -> Lookup {
        match self {
            TableSet::One(t) => t.at(speed, pressure),
            TableSet::Several(t) => t.at(speed, pressure),
        }
    }
}

/// The tables [`Tables::value`] picks from.
fn work_of(t: &CycleTraces) -> &[Vec<f64>] {
    &t.work
}

fn inducted_of(t: &CycleTraces) -> &[Vec<f64>] {
    &t.inducted
}

fn pressure_of(t: &CycleTraces) -> &[Vec<f64>] {
    &t.cylinder_pressure
}

/// How the reduced engine's speed runs, for [`run_traced_engine`]: the two crankshaft
/// structures of the thesis' SIES framework (Ch. 9), the speed given or the crankshaft free.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TracedSpeed {
    /// Held at ω (rad/s, > 0) throughout: the engine sub-model structure, a dynamometer of
    /// infinite stiffness.
    Held(f64),
    /// From ω_0 (rad/s, > 0) along a prescribed ramp, its speed and time in closed form
    /// ([`SpeedRamp::at`]).
    Ramp(f64, SpeedRamp),
    /// From ω_0 (rad/s, > 0), the crankshaft free under the gas torque, its moving parts'
    /// J(θ), its friction and its load: the virtual-engine structure.
    Free(f64, CrankshaftDynamics),
}

impl TracedSpeed {
    fn initial(&self) -> f64 {
        match *self {
            TracedSpeed::Held(w) | TracedSpeed::Ramp(w, _) | TracedSpeed::Free(w, _) => w,
        }
    }
}

/// Runs `cycles` cycles of an engine whose cylinders, each of `mechanism` at its phase
/// (`phases`, rad, each a whole number of the traces' steps: cylinder i's cycle angle is
/// θ − ζ_i), do what `traces` tabulate, at the traces' speed; `throttle(t)` is the throttle's
/// effective area C_D·A_th (m²) at time t (s). `record` is called after every step.
/// [`run_traced_engine`] with the tables at that one speed, held.
///
/// Over each step of Δθ = 4π/n, Δt = Δθ/ω: each cylinder's intake Δm_i and work W_i are the
/// traces' at its cycle step, the work at the pressure its charge was trapped at (the
/// manifold's when it entered [`CycleTraces::closing_step`]) while trapped and at the
/// manifold's otherwise, the intake at the manifold's — the manifold's pressure as the
/// tables' [`TracesIndex`] reads it: at the step's start, or from the mean over the last
/// firing interval's starts; the manifold, isothermal,
/// V·dp/dt = R·T·(ṁ_th − Σṁ_i), steps by implicit Euler in the throttle's flow (its law
/// linearised about the step's start, so a throttle wide open stays stable at the orifice
/// law's infinite slope near no pressure drop): p' = p + R·T/V·(ṁ_th(p)·Δt +
/// ṁ_th'(p)·(p' − p)·Δt − ΣΔm_i).
///
/// The manifold's equation is the mean-value model's filling (Eq. 2.1) with the cylinders'
/// draw their tabulated intake instead of the speed-density estimate (Eq. 2.5).
///
/// Errors where the tables do not pass [`CycleTraces::check`], where a phase is not a whole
/// number of steps, where the settings are out of range, and where the manifold's pressure
/// leaves (0, ∞) or the throttle's flow fails.
///
/// ```
/// use vengine_analytic::*;
/// // one cylinder whose cycle of four 180° steps does 1, 2, 3 and 4 J of work and takes in
/// // 0.1 g over its second step, at every MAP; the throttle shut, a manifold too vast to move
/// let traces = CycleTraces {
///     speed: 314.159,
///     pressures: vec![5e4, 1e5],
///     work: vec![vec![1.0, 2.0, 3.0, 4.0]; 2],
///     inducted: vec![vec![0.0, 1e-4, 0.0, 0.0]; 2],
///     cylinder_pressure: vec![vec![1e5; 4]; 2],
///     closing_step: 2,
///     opening_step: 0,
///     index: TracesIndex::Instantaneous,
/// };
/// let mechanism = Mechanism::new(CrankGeometry {
///     crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0, pin_offset: 0.0,
///     bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04,
/// })?;
/// let air = GasModel::nasa_air();
/// let ambient = Reservoir { pressure: 1e5, temperature: 300.0 };
/// let settings = TracedSettings {
///     manifold_volume: 1e9, manifold_temperature: 300.0, ambient, gas: &air,
///     start_pressure: 7e4,
/// };
/// let run = run_traced(&traces, &mechanism, &[0.0], &settings, &|_| 0.0, 2, |_| {})?;
/// // the cycle's 10 J over 4π: 0.796 N·m (the ambient's work on the underside nets to 0)
/// assert!((run[1].torque - 10.0 / (4.0 * std::f64::consts::PI)).abs() < 1e-12);
/// assert!((run[1].inducted_mass - 1e-4).abs() < 1e-18);
/// # Ok::<(), AnalyticError>(())
/// ```
pub fn run_traced(
    traces: &CycleTraces,
    mechanism: &Mechanism,
    phases: &[f64],
    settings: &TracedSettings,
    throttle: &dyn Fn(f64) -> f64,
    cycles: usize,
    record: impl FnMut(&TracedStep),
) -> Result<Vec<TracedCycle>, AnalyticError> {
    traces.check()?;
    let engine = TracedEngine::with_tables(
        TableSet::One(traces),
        mechanism,
        phases,
        settings,
        &TracedSpeed::Held(traces.speed),
    )?;
    engine.run(throttle, cycles, record)
}

/// Runs `cycles` cycles of the reduced engine of [`run_traced`] with its speed as `speed`
/// has it: held, ramped or free. Each step's work and intake are the tables' at the speed of
/// the step's start and the manifold's pressure, bilinear between the tabulated speeds and
/// pressures (along the end segments beyond them); a trapped charge's work follows the speed
/// and the pressure of its trapping. Δt is the step's own: Δθ/ω held; from [`SpeedRamp::at`]
/// ramped; free, 2·Δθ/(ω_k + ω_k+1), ω linear in time over the step.
///
/// Free, the crankshaft's kinetic energy ½·J(θ)·ω² gains each step's work,
/// ½·J(θ_k+1)·ω_k+1² = ½·J(θ_k)·ω_k² + Σ_i (W_i − p_a·ΔV_i) + (T_load − T_f)·Δθ: the equation
/// of motion J(θ)·α + ½·J′(θ)·ω² = T (as [`CrankshaftDynamics`] has it) integrated over the
/// step's angle, d(½·J·ω²)/dθ = T, exactly for the tabulated gas work; J(θ) = J_crank +
/// J_load + Σ_i J_eq(θ − ζ_i) ([`crate::CylinderDynamics::reduced_inertia`]); the load's and
/// the friction's torques taken at the step's start (friction: every cylinder's Chen–Flynn
/// FMEP at the cylinders' mean peak pressure of the cycle before, the ambient's in the first,
/// and the mean piston speed S·ω/π, as a torque FMEP·V_d/(4π)); a dynamometer's integrator
/// stepped by its rate at the step's start.
///
/// Errors as [`run_traced`]; where the tables are at one speed and `speed` is not held at it
/// (a moving speed needs tables at two or more); where a speed, a ramp or a crankshaft's
/// friction, load or masses are out of range; and where a free crankshaft stops (the engine
/// stalled under its load).
///
/// ```
/// use vengine_analytic::*;
/// // a cylinder that does no work behind a vast manifold, the crankshaft free against a
/// // constant 10 N·m brake: it loses 10 N·m × 4π of kinetic energy a cycle, so with the
/// // crankshaft's 1 kg·m² and the piston and rod's J(θ) back at θ = 0 after the cycle,
/// // ω_1² = ω_0² − 2·10·4π/J(0)
/// let at = |speed: f64| CycleTraces {
///     speed,
///     pressures: vec![5e4, 1e5],
///     work: vec![vec![0.0; 8]; 2],
///     inducted: vec![vec![0.0; 8]; 2],
///     cylinder_pressure: vec![vec![1e5; 8]; 2],
///     closing_step: 4,
///     opening_step: 7,
///     index: TracesIndex::Instantaneous,
/// };
/// let traces = SpeedTraces::new(vec![at(200.0), at(400.0)])?;
/// let geometry = CrankGeometry {
///     crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0, pin_offset: 0.0,
///     bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04,
/// };
/// let mechanism = Mechanism::new(geometry)?;
/// let masses = MassProperties { piston_mass: 0.3, rod_mass: 0.4, rod_inertia: 1.5e-3,
///     crankshaft_inertia: 1.0 };
/// let air = GasModel::nasa_air();
/// let ambient = Reservoir { pressure: 1e5, temperature: 300.0 };
/// let settings = TracedSettings {
///     manifold_volume: 1e9, manifold_temperature: 300.0, ambient, gas: &air,
///     start_pressure: 7e4,
/// };
/// let free = TracedSpeed::Free(300.0, CrankshaftDynamics {
///     masses, friction: None, load: Load::Torque(10.0),
/// });
/// let run = run_traced_engine(&traces, &mechanism, &[0.0], &settings, &free, &|_| 0.0, 1, |_| {})?;
/// let j = 1.0 + CylinderDynamics::new(mechanism, masses)?.reduced_inertia(0.0).inertia;
/// let expected = (300.0f64.powi(2) - 2.0 * 10.0 * 4.0 * std::f64::consts::PI / j).sqrt();
/// assert!((run[0].end_speed - expected).abs() < 1e-9);
/// assert!((run[0].load_torque + 10.0).abs() < 1e-12);
/// # Ok::<(), AnalyticError>(())
/// ```
#[allow(clippy::too_many_arguments)]
pub fn run_traced_engine(
    traces: &SpeedTraces,
    mechanism: &Mechanism,
    phases: &[f64],
    settings: &TracedSettings,
    speed: &TracedSpeed,
    throttle: &dyn Fn(f64) -> f64,
    cycles: usize,
    record: impl FnMut(&TracedStep),
) -> Result<Vec<TracedCycle>, AnalyticError> {
    TracedEngine::new(traces, mechanism, phases, settings, speed)?.run(throttle, cycles, record)
}

/// The crankshaft's state through a free run: its inertia at each step of the cycle, its
/// friction's reference (the mean peak pressure of the cycle before) and its dynamometer's
/// integrator.
#[derive(Debug, Clone)]
struct FreeCrankshaft {
    dynamics: CrankshaftDynamics,
    /// J(θ) at each step's start over the cycle (kg·m²): the crankshaft and every piston and
    /// rod (the load's own is added at each step, as [`TracedEngine::set_load`] may change it).
    inertia: Vec<f64>,
    /// Chen–Flynn's FMEP as a torque per pascal of FMEP: every cylinder's V_d/(4π) (m³/rad).
    friction_scale: f64,
    /// S/π (m/rad): the mean piston speed per unit crank speed.
    stroke_over_pi: f64,
    error_integral: f64,
}

/// How a [`TracedEngine`]'s speed runs: [`TracedSpeed`] with a free crankshaft's state.
#[derive(Debug, Clone)]
enum Motion {
    Held(f64),
    Ramp(f64, SpeedRamp),
    Free(FreeCrankshaft),
}

/// What a cycle has summed so far.
#[derive(Debug, Clone, Default)]
struct CycleSums {
    pressure: f64,
    work: f64,
    inducted: f64,
    load_work: f64,
    friction_work: f64,
    start_time: f64,
    /// Each cylinder's highest trapped pressure so far (Pa).
    peaks: Vec<f64>,
}

/// The reduced engine of [`run_traced_engine`] one step at a time, for a real-time loop: a
/// hardware-in-the-loop rig or a powertrain model that sets the throttle (and a free
/// crankshaft's load, or a held speed) at every step and reads the engine back.
///
/// Each [`TracedEngine::step`] advances the engine by one step of its tables (4π/n of crank
/// angle) exactly as [`run_traced_engine`] does, which is this loop.
///
/// ```
/// use vengine_analytic::*;
/// // one cylinder that does 1, 2, 3 and 4 J over its four steps, behind a vast manifold
/// let at = |speed: f64| CycleTraces {
///     speed,
///     pressures: vec![5e4, 1e5],
///     work: vec![vec![1.0, 2.0, 3.0, 4.0]; 2],
///     inducted: vec![vec![0.0; 4]; 2],
///     cylinder_pressure: vec![vec![1e5; 4]; 2],
///     closing_step: 2,
///     opening_step: 0,
///     index: TracesIndex::Instantaneous,
/// };
/// let traces = SpeedTraces::new(vec![at(300.0)])?;
/// let mechanism = Mechanism::new(CrankGeometry {
///     crank_radius: 0.027, rod_length: 0.13, crank_offset: 0.0, pin_offset: 0.0,
///     bore: 0.072, compression_ratio: 10.0, rod_cg_from_big_end: 0.04,
/// })?;
/// let air = GasModel::nasa_air();
/// let settings = TracedSettings {
///     manifold_volume: 1e9, manifold_temperature: 300.0,
///     ambient: Reservoir { pressure: 1e5, temperature: 300.0 }, gas: &air,
///     start_pressure: 7e4,
/// };
/// let mut engine =
///     TracedEngine::new(&traces, &mechanism, &[0.0], &settings, &TracedSpeed::Held(300.0))?;
/// let mut summary = None;
/// for _ in 0..4 {
///     let (step, cycle) = engine.step(0.0)?;
///     // each step's 180° at 300 rad/s
///     assert_eq!(step.speed, 300.0);
///     summary = cycle.or(summary);
/// }
/// // the cycle's 10 J over 4π, done after its fourth step; 4π/300 s of it
/// let cycle = summary.unwrap();
/// assert!((cycle.torque - 10.0 / (4.0 * std::f64::consts::PI)).abs() < 1e-12);
/// assert!((engine.time() - 4.0 * std::f64::consts::PI / 300.0).abs() < 1e-15);
/// # Ok::<(), AnalyticError>(())
/// ```
#[derive(Debug, Clone)]
pub struct TracedEngine<'a> {
    tables: TableSet<'a>,
    settings: TracedSettings<'a>,
    motion: Motion,
    /// Each cylinder's cycle step at engine step 0.
    offsets: Vec<usize>,
    /// The ambient's work on the piston's underside over each cycle step: p_a·ΔV (J).
    underside: Vec<f64>,
    /// R·T/V of the manifold (Pa/kg).
    stiffness: f64,
    /// Steps a cycle and each one's angle (rad).
    steps: usize,
    angle: f64,
    pressure: f64,
    omega: f64,
    time: f64,
    /// The throttle's flow at the manifold's pressure (kg/s) and the area it was found with.
    flow: f64,
    flow_area: f64,
    /// Where the speed and the pressure each cylinder's charge was trapped at lie in the tables.
    trapped_at: Vec<Lookup>,
    /// Where the last step's speed and pressure at its start lay in the tables.
    last_at: Lookup,
    /// The friction's peak pressure: the cycle before's mean, the ambient's in the first (Pa).
    friction_peak: f64,
    /// Steps taken.
    taken: usize,
    sums: CycleSums,
    /// The manifold's pressures at the last steps' starts the tables are read at the mean of
    /// (one: the present's, for [`TracesIndex::Instantaneous`]), a ring, and their sum.
    window: Vec<f64>,
    window_sum: f64,
}

impl<'a> TracedEngine<'a> {
    /// The engine whose cylinders, each of `mechanism` at its phase (`phases`, rad, each a
    /// whole number of the tables' steps), do what `traces` tabulate, behind the manifold of
    /// `settings`, its speed as `speed` has it, at the start of its first step.
    ///
    /// Errors as [`run_traced_engine`]: a phase off the grid, settings out of range, tables at
    /// one speed with a speed other than theirs held, a ramp, a crankshaft's friction, load or
    /// masses out of range.
    pub fn new(
        traces: &'a SpeedTraces,
        mechanism: &Mechanism,
        phases: &[f64],
        settings: &TracedSettings<'a>,
        speed: &TracedSpeed,
    ) -> Result<Self, AnalyticError> {
        let tables = match traces.traces.as_slice() {
            [one] => TableSet::One(one),
            several => TableSet::Several(several),
        };
        Self::with_tables(tables, mechanism, phases, settings, speed)
    }

    fn with_tables(
        tables: TableSet<'a>,
        mechanism: &Mechanism,
        phases: &[f64],
        settings: &TracedSettings<'a>,
        speed: &TracedSpeed,
    ) -> Result<Self, AnalyticError> {
        let first = tables.first();
        let count = match tables {
            TableSet::One(_) => 1,
            TableSet::Several(t) => t.len(),
        };
        let n = first.steps();
        let h = 4.0 * PI / n as f64;
        let s = *settings;
        let omega0 = speed.initial();
        for (parameter, value, ok) in [
            (
                "manifold_volume",
                s.manifold_volume,
                s.manifold_volume > 0.0,
            ),
            (
                "manifold_temperature",
                s.manifold_temperature,
                s.manifold_temperature > 0.0,
            ),
            ("start_pressure", s.start_pressure, s.start_pressure > 0.0),
            ("speed", omega0, omega0 > 0.0),
        ] {
            if !(value.is_finite() && ok) {
                return Err(AnalyticError::OutOfRange {
                    parameter,
                    value,
                    reason: "must be positive and finite".into(),
                });
            }
        }
        if count == 1 {
            let held =
                matches!(speed, TracedSpeed::Held(w) if (w / first.speed - 1.0).abs() < 1e-12);
            if !held {
                return Err(AnalyticError::OutOfRange {
                    parameter: "speed",
                    value: omega0,
                    reason: format!(
                        "tables at one speed ({} rad/s) run only held at it: a speed of its own or a moving one needs tables at two or more speeds",
                        first.speed
                    ),
                });
            }
        }
        if let TracedSpeed::Ramp(w, r) = speed {
            crate::engine_cycle::check_ramp(r, *w)?;
        }
        let offsets = grid_offsets(phases, n)?;
        let motion = match speed {
            TracedSpeed::Held(w) => Motion::Held(*w),
            TracedSpeed::Ramp(w, r) => Motion::Ramp(*w, *r),
            TracedSpeed::Free(_, d) => {
                let d = crate::engine_cycle::check_crankshaft(d)?;
                let parts = CylinderDynamics::new(*mechanism, d.masses)?;
                let inertia = (0..n)
                    .map(|k| {
                        d.masses.crankshaft_inertia
                            + phases
                                .iter()
                                .map(|z| parts.reduced_inertia(k as f64 * h - z).inertia)
                                .sum::<f64>()
                    })
                    .collect();
                Motion::Free(FreeCrankshaft {
                    dynamics: d,
                    inertia,
                    friction_scale: mechanism.swept_volume() * phases.len() as f64 / (4.0 * PI),
                    stroke_over_pi: mechanism.stroke() / PI,
                    error_integral: match d.load {
                        Load::Dynamometer(dy) => dy.error_integral,
                        Load::Torque(_) => 0.0,
                    },
                })
            }
        };
        // the firing interval's steps: n/N for N cylinders evenly spaced, else the cycle's
        let window = match first.index {
            TracesIndex::Instantaneous => 1,
            TracesIndex::FiringMean => {
                let cylinders = offsets.len();
                let mut sorted = offsets.clone();
                sorted.sort_unstable();
                let even = n.is_multiple_of(cylinders)
                    && (0..cylinders).all(|i| {
                        (sorted[(i + 1) % cylinders] + n - sorted[i]) % n == n / cylinders
                            || cylinders == 1
                    });
                if even {
                    n / cylinders
                } else {
                    n
                }
            }
        };
        let volumes: Vec<f64> = (0..=n)
            .map(|k| mechanism.evaluate(k as f64 * h, 1.0, 0.0).volume)
            .collect();
        let underside = volumes
            .windows(2)
            .map(|v| s.ambient.pressure * (v[1] - v[0]))
            .collect();
        let trapped = tables.at(omega0, s.start_pressure);
        Ok(Self {
            tables,
            settings: s,
            motion,
            offsets,
            underside,
            stiffness: s.gas.gas_constant() * s.manifold_temperature / s.manifold_volume,
            steps: n,
            angle: h,
            pressure: s.start_pressure,
            omega: omega0,
            time: 0.0,
            flow: f64::NAN,
            flow_area: f64::NAN,
            trapped_at: vec![trapped; phases.len()],
            last_at: trapped,
            friction_peak: s.ambient.pressure,
            taken: 0,
            sums: CycleSums {
                peaks: vec![0.0; phases.len()],
                ..CycleSums::default()
            },
            window: vec![s.start_pressure; window],
            window_sum: s.start_pressure * window as f64,
        })
    }

    /// The time at the next step's start (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The crankshaft's speed at the next step's start (rad/s).
    pub fn speed(&self) -> f64 {
        self.omega
    }

    /// The manifold's pressure at the next step's start (Pa).
    pub fn manifold_pressure(&self) -> f64 {
        self.pressure
    }

    /// The engine angle at the next step's start (rad from the start, cylinder 1's firing TDC
    /// at 0).
    pub fn engine_angle(&self) -> f64 {
        self.taken as f64 * self.angle
    }

    /// Cylinder `cylinder`'s pressure (Pa, 0-based index of the phases) at the end of the last
    /// step: the tables' at its cycle step, at the speed and pressure of its trapping where
    /// its charge is trapped, else at the step's start's (the manifold's as the tables' index
    /// reads it); the ambient's before the first step.
    /// An index beyond the cylinders is a panic.
    pub fn cylinder_pressure(&self, cylinder: usize) -> f64 {
        let Some(last) = self.taken.checked_sub(1) else {
            return self.settings.ambient.pressure;
        };
        let j = (last % self.steps + self.offsets[cylinder]) % self.steps;
        let at = if self.tables.first().trapped(j) {
            &self.trapped_at[cylinder]
        } else {
            &self.last_at
        };
        match self.tables {
            TableSet::One(t) => t.value(at, pressure_of, j),
            TableSet::Several(t) => t.value(at, pressure_of, j),
        }
    }

    /// Sets a free crankshaft's load from the next step on (a vehicle model's road load, a
    /// dynamometer of other gains). The speed carries on, a new load's rotor turning with the
    /// crankshaft; a dynamometer's integrator carries on from the present one's where the load
    /// was a dynamometer, else starts at the new one's `error_integral`. Errors where the
    /// crankshaft is not free or the load is out of range.
    pub fn set_load(&mut self, load: Load) -> Result<(), AnalyticError> {
        let Motion::Free(free) = &mut self.motion else {
            return Err(AnalyticError::OutOfRange {
                parameter: "load",
                value: f64::NAN,
                reason: "only a free crankshaft has a load; this one's speed is held or ramped"
                    .into(),
            });
        };
        let load = load.validated()?;
        if let (Load::Torque(_), Load::Dynamometer(d)) = (free.dynamics.load, load) {
            free.error_integral = d.error_integral;
        }
        free.dynamics.load = load;
        Ok(())
    }

    /// Sets a held speed ω (rad/s, > 0, finite) from the next step on: a speed the caller's
    /// own model gives. Errors where the speed is ramped or free, where it is out of range, and
    /// where the tables are at one speed (they hold only at it).
    pub fn set_speed(&mut self, speed: f64) -> Result<(), AnalyticError> {
        let refuse = |reason: &str| {
            Err(AnalyticError::OutOfRange {
                parameter: "speed",
                value: speed,
                reason: reason.into(),
            })
        };
        if !matches!(self.motion, Motion::Held(_)) {
            return refuse("only a held speed can be set; this one is ramped or free");
        }
        if !(speed.is_finite() && speed > 0.0) {
            return refuse("must be positive and finite");
        }
        if matches!(self.tables, TableSet::One(_)) && speed != self.omega {
            return refuse("tables at one speed run only held at it");
        }
        self.motion = Motion::Held(speed);
        self.omega = speed;
        Ok(())
    }

    /// Advances the engine one step of its tables behind the throttle's effective area C_D·A_th
    /// (m², ≥ 0) over the step: the step's record, and the cycle's summary where the step ends
    /// one.
    ///
    /// Errors where the area is negative or not finite, where the manifold's pressure leaves
    /// (0, ∞), where the throttle's flow fails and where a free crankshaft stops.
    pub fn step(
        &mut self,
        throttle_area: f64,
    ) -> Result<(TracedStep, Option<TracedCycle>), AnalyticError> {
        if !(throttle_area.is_finite() && throttle_area >= 0.0) {
            return Err(AnalyticError::OutOfRange {
                parameter: "throttle_area",
                value: throttle_area,
                reason: "must be finite and at least 0".into(),
            });
        }
        match self.tables {
            TableSet::One(t) => self.advance(t, throttle_area),
            TableSet::Several(t) => self.advance(t, throttle_area),
        }
    }

    /// Runs `cycles` cycles from here, `throttle(t)` the area at each step's start time.
    fn run(
        mut self,
        throttle: &dyn Fn(f64) -> f64,
        cycles: usize,
        mut record: impl FnMut(&TracedStep),
    ) -> Result<Vec<TracedCycle>, AnalyticError> {
        let mut summaries = Vec::with_capacity(cycles);
        for _ in 0..cycles * self.steps {
            let (step, cycle) = self.step(throttle(self.time))?;
            record(&step);
            summaries.extend(cycle);
        }
        Ok(summaries)
    }

    fn advance<T: Tables + ?Sized>(
        &mut self,
        tables: &T,
        area: f64,
    ) -> Result<(TracedStep, Option<TracedCycle>), AnalyticError> {
        let (n, h) = (self.steps, self.angle);
        let (cycle, k) = (self.taken / n, self.taken % n);
        let s = self.settings;
        let flow = |p: f64| {
            port_flow(
                s.gas,
                s.manifold_temperature,
                p,
                &Port {
                    effective_area: area,
                    reservoir: s.ambient,
                },
            )
        };
        let (mut work, mut inducted) = (0.0, 0.0);
        // the pressures the tables are read at: the present one; or the firing interval's
        // mean p̄ for a charge trapped now, and p̄ carried along its trend by half the window,
        // p̄ + (p_k − p_k−m)·(m − 1)/(2m), for the rest (the sum summed afresh once a round,
        // so that its rounding does not build up)
        let m = self.window.len();
        let (read_at, mean) = if m == 1 {
            (self.pressure, self.pressure)
        } else {
            let slot = self.taken % m;
            let gone = self.window[slot];
            self.window_sum += self.pressure - gone;
            self.window[slot] = self.pressure;
            if slot + 1 == m {
                self.window_sum = self.window.iter().sum();
            }
            let mean = self.window_sum / m as f64;
            let trend = (self.pressure - gone) * (m - 1) as f64 / (2 * m) as f64;
            (mean + trend, mean)
        };
        // where those pressures and the speed lie in the tables, once for the step
        let here = tables.at(self.omega, read_at);
        self.last_at = here;
        let first = self.tables.first();
        for (i, &offset) in self.offsets.iter().enumerate() {
            let j = (k + offset) % n;
            if j == first.closing_step {
                self.trapped_at[i] = if m == 1 {
                    here
                } else {
                    tables.at(self.omega, mean)
                };
            }
            let at = if first.trapped(j) {
                let peak = tables.value(&self.trapped_at[i], pressure_of, j);
                self.sums.peaks[i] = self.sums.peaks[i].max(peak);
                self.trapped_at[i]
            } else {
                here
            };
            work += tables.value(&at, work_of, j) - self.underside[j];
            inducted += tables.value(&here, inducted_of, j);
        }
        // the speed and the time at the step's end
        let omega = self.omega;
        let (next_omega, dt, next_time, load_torque) = match &mut self.motion {
            Motion::Held(w) => (*w, h / *w, self.time + h / *w, f64::NAN),
            Motion::Ramp(w, r) => {
                let (t, w1, _) = r.at((self.taken + 1) as f64 * h, *w);
                (w1, t - self.time, t, f64::NAN)
            }
            Motion::Free(c) => {
                let d = &c.dynamics;
                let (load, integrating) = d.load.torque(omega, c.error_integral);
                let friction = d.friction.map_or(0.0, |coefficients| {
                    chen_flynn_fmep(coefficients, self.friction_peak, c.stroke_over_pi * omega)
                        * c.friction_scale
                });
                let load_inertia = d.load.inertia();
                let energy = 0.5 * (c.inertia[k] + load_inertia) * omega * omega
                    + work
                    + (load - friction) * h;
                if !(energy.is_finite() && energy > 0.0) {
                    return Err(AnalyticError::OutOfRange {
                        parameter: "speed",
                        value: omega,
                        reason: format!(
                            "the crankshaft stopped at cycle {cycle}, step {k}: the engine stalled under its load"
                        ),
                    });
                }
                let w1 = (2.0 * energy / (c.inertia[(k + 1) % n] + load_inertia)).sqrt();
                let dt = 2.0 * h / (omega + w1);
                c.error_integral += d.load.integrator_rate(omega, integrating) * dt;
                self.sums.load_work += load * h;
                self.sums.friction_work += friction * h;
                (w1, dt, self.time + dt, load)
            }
        };
        // implicit Euler, the throttle's law linearised about the step's start (its area the
        // step's own)
        if area != self.flow_area {
            self.flow = flow(self.pressure)?;
            self.flow_area = area;
        }
        let (p, stiffness) = (self.pressure, self.stiffness);
        let dp = 1e-6 * p;
        let slope = (flow(p + dp)? - self.flow) / dp;
        let next = p + stiffness * (self.flow * dt - inducted) / (1.0 - stiffness * slope * dt);
        if !(next.is_finite() && next > 0.0) {
            return Err(AnalyticError::OutOfRange {
                parameter: "manifold_pressure",
                value: next,
                reason: format!(
                    "left (0, ∞) at cycle {cycle}, step {k}: a manifold too small for its step, or a throttle that cannot feed the cylinders"
                ),
            });
        }
        self.pressure = next;
        self.flow = flow(next)?;
        self.sums.pressure += next;
        self.sums.work += work;
        self.sums.inducted += inducted;
        (self.omega, self.time) = (next_omega, next_time);
        self.taken += 1;
        let step = TracedStep {
            cycle,
            step: k,
            time: next_time,
            manifold_pressure: next,
            gas_torque: work / h,
            throttle_flow: self.flow,
            speed: next_omega,
            load_torque,
        };
        if k + 1 < n {
            return Ok((step, None));
        }
        let cylinders = self.offsets.len() as f64;
        let sums = &mut self.sums;
        let peak_pressure = sums.peaks.iter().sum::<f64>() / cylinders;
        self.friction_peak = peak_pressure;
        let summary = TracedCycle {
            cycle,
            manifold_pressure: sums.pressure / n as f64,
            torque: sums.work / (4.0 * PI),
            inducted_mass: sums.inducted / cylinders,
            peak_pressure,
            duration: next_time - sums.start_time,
            end_speed: next_omega,
            load_torque: sums.load_work / (4.0 * PI),
            friction_torque: sums.friction_work / (4.0 * PI),
        };
        // the next cycle's sums, its peaks' vector kept
        sums.peaks.fill(0.0);
        let peaks = std::mem::take(&mut sums.peaks);
        *sums = CycleSums {
            peaks,
            start_time: next_time,
            ..CycleSums::default()
        };
        Ok((step, Some(summary)))
    }
}
