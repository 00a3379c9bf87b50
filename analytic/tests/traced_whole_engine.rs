//! The reduced engine from the whole engine's tables (`CycleTraces::from_engine`): the tables
//! are the four cylinders' settled cycle behind their manifold, step by step; the reduced
//! engine reads them at the firing interval's mean manifold pressure; from them it holds the
//! full model's figures at every load, the light ones included, where one cylinder's tables at
//! a fixed manifold pressure miss the manifold's coupling (their figures measured against the
//! full model).

mod common;

use std::f64::consts::PI;
use vengine_analytic::*;

use common::{appendix_a_four as four, traced_settings};

const RPM: f64 = 3000.0;

/// The points at which the four cylinders settle about `targets` (Pa) by one cylinder's
/// tables, each starting there.
fn points(one: &CycleTraces, targets: &[f64]) -> Vec<SteadyThrottle> {
    let gas = GasModel::nasa_air();
    let s = traced_settings(&gas, 1.8e-3, 1e5);
    targets
        .iter()
        .map(|&p| SteadyThrottle {
            throttle_area: one.throttle_area_at(p, &s, 4).unwrap(),
            start_pressure: p,
        })
        .collect()
}

/// The full model's settings: the four cylinders behind the 1.8 L manifold at 3000 rpm on
/// `steps` a cycle, its manifold starting at `start` (Pa) where given.
fn full_settings(steps: usize, start: Option<f64>) -> EngineSettings {
    let mut s = common::fired_settings(RPM, steps, DEFAULT_TOLERANCE);
    if let Intake::Manifold { start_pressure, .. } = &mut s.intake {
        *start_pressure = start;
    }
    s
}

fn whole(
    settings: &EngineSettings,
    points: &[SteadyThrottle],
    cycles: usize,
) -> Result<CycleTraces, AnalyticError> {
    let e = four();
    CycleTraces::from_engine(
        &GasModel::nasa_air(),
        e.mechanism(),
        e.phases(),
        &common::built_in_valvetrain(),
        settings,
        None,
        points,
        cycles,
    )
}

/// The full model's gas torque over a cycle: its cylinders' net work over 4π.
fn torque_of(c: &EngineCycle) -> f64 {
    let swept = four().mechanism().swept_volume();
    c.cylinders.iter().map(|c| c.imep_net * swept).sum::<f64>() / (4.0 * PI)
}

/// Each point's tables are the full model's last cycle there, run on its own: over each
/// cylinder's own cycle its steps' work sums to the cylinders' mean net work (IMEP·V_s) and
/// their intake to the mean inducted mass, to rounding; each step's pressure is the
/// cylinders' mean at that step of their own cycles, found here from their phases (not their
/// recorded cycle angles); the pressure each is indexed by is the last cycle's mean MAP; the
/// valves' events are those one cylinder's tables find. A point not settled is refused.
#[test]
fn the_tables_are_the_engines_cylinders_settled_cycle_step_by_step() {
    let steps = 144;
    let one = common::built_in_traces(RPM, &[2e4, 6e4, 1e5], steps);
    let pts = points(&one, &[3e4, 6e4, 9e4]);
    let settings = full_settings(steps, None);
    let t = whole(&settings, &pts, 20).unwrap();
    assert_eq!(t.index, TracesIndex::FiringMean);
    assert_eq!(t.speed, settings.speed);
    assert_eq!(
        (t.closing_step, t.opening_step),
        (one.closing_step, one.opening_step)
    );
    let e = four();
    let swept = e.mechanism().swept_volume();
    let h = 4.0 * PI / steps as f64;
    // cylinder i's own step at engine step k: k − ζ_i/h
    let offsets: Vec<usize> = e
        .phases()
        .iter()
        .map(|z| ((-z / h).rem_euclid(steps as f64)).round() as usize % steps)
        .collect();
    for (j, p) in pts.iter().enumerate() {
        let mut pressure = vec![0.0; steps];
        let run = common::run_four_through_cams(
            &full_settings(steps, Some(p.start_pressure)),
            &|_| p.throttle_area,
            None,
            20,
            |st| {
                if st.cycle == 19 {
                    for (i, c) in st.cylinders.iter().enumerate() {
                        pressure[(st.step + offsets[i]) % steps] += c.pressure / 4.0;
                    }
                }
            },
        )
        .unwrap();
        let last = &run[19];
        assert_eq!(t.pressures[j], last.manifold_pressure);
        let work: f64 = t.work[j].iter().sum();
        let net = last.cylinders.iter().map(|c| c.imep_net).sum::<f64>() / 4.0 * swept;
        assert!((work / net - 1.0).abs() < 1e-12, "{work} vs {net}");
        let inducted: f64 = t.inducted[j].iter().sum();
        let taken = last.cylinders.iter().map(|c| c.inducted_mass).sum::<f64>() / 4.0;
        assert!(
            (inducted / taken - 1.0).abs() < 1e-12,
            "{inducted} vs {taken}"
        );
        for (k, (tabulated, recorded)) in t.cylinder_pressure[j].iter().zip(&pressure).enumerate() {
            assert!(
                (tabulated / recorded - 1.0).abs() < 1e-14,
                "step {k}: {tabulated} vs {recorded}"
            );
        }
    }
    // from the ambient, two cycles do not settle a part throttle
    let shut = [pts[0], pts[1]].map(|p| SteadyThrottle {
        start_pressure: 1e5,
        ..p
    });
    let e = whole(&settings, &shut, 2).unwrap_err().to_string();
    assert!(e.contains("has not settled"), "{e}");
}

/// At five steady throttles between the tables' points, settled, the reduced engine from the
/// whole engine's tables holds the full model's torque within 0.3% (measured 0.21% near full
/// load, where the tables' points lie widest apart, 89.6 and 99.0 kPa; within 0.022% below
/// it) and its MAP within 0.1% (0.073%); at the lightest, one cylinder's tables at a fixed
/// MAP are 3.8% high in torque and 1.7% in MAP. Through the throttle step of `traced.rs`
/// (60 → 120 mm² at 0.3 s, from the ambient): within 1.2% in torque (0.81%, the manifold
/// pulling down from the ambient) and MAP (0.83%) from the second cycle; within 0.8% in the
/// three cycles of the step (torque 0.49%, MAP 0.58%; one cylinder's tables: 4.0% and
/// 1.05%); settled, within 5e-4 (2.2e-4) and 1e-4 (5.7e-5). (Read at the firing interval's
/// plain mean everywhere, not carried along its trend, the errors were about twice these:
/// 1.76% and 1.65% from the second cycle, 0.93% and 1.08% through the step.)
#[test]
fn from_the_whole_engines_tables_the_reduced_engine_holds_the_full_models_figures() {
    let steps = 720;
    let one = common::built_in_traces(
        RPM,
        &(0..9).map(|k| 2e4 + k as f64 * 1e4).collect::<Vec<_>>(),
        steps,
    );
    let targets: Vec<f64> = (0..9).map(|k| 2.4e4 + k as f64 * 9.4e3).collect();
    let t = whole(&full_settings(steps, None), &points(&one, &targets), 24).unwrap();
    let gas = GasModel::nasa_air();
    let e = four();
    let reduced = |tables: &CycleTraces, throttle: &dyn Fn(f64) -> f64, start: f64, cycles| {
        run_traced(
            tables,
            e.mechanism(),
            e.phases(),
            &traced_settings(&gas, 1.8e-3, start),
            throttle,
            cycles,
            |_| {},
        )
        .unwrap()
    };
    let error = |a: f64, b: f64| (a / b - 1.0).abs();
    // both from about where they settle (a start, not a figure checked)
    for (k, (area, start)) in [
        (2e-5, 3e4),
        (3.2e-5, 4.3e4),
        (5e-5, 6e4),
        (1.2e-4, 8.8e4),
        (3e-4, 9.8e4),
    ]
    .into_iter()
    .enumerate()
    {
        let full = common::run_four_through_cams(
            &full_settings(steps, Some(start)),
            &|_| area,
            None,
            24,
            |_| {},
        )
        .unwrap();
        let f = &full[23];
        let r = &reduced(&t, &|_| area, start, 24)[23];
        let (dt, dp) = (
            error(r.torque, torque_of(f)),
            error(r.manifold_pressure, f.manifold_pressure),
        );
        assert!(dt < 3e-3 && dp < 1e-3, "{area:e} m²: {dt}, {dp}");
        if k == 0 {
            let o = &reduced(&one, &|_| area, start, 24)[23];
            let (ot, op) = (
                error(o.torque, torque_of(f)),
                error(o.manifold_pressure, f.manifold_pressure),
            );
            assert!(ot > 0.03 && op > 0.015, "one cylinder's: {ot}, {op}");
        }
    }
    let throttle = |time: f64| if time < 0.3 { 6e-5 } else { 1.2e-4 };
    let full =
        common::run_four_through_cams(&full_settings(steps, None), &throttle, None, 14, |_| {})
            .unwrap();
    let r = reduced(&t, &throttle, 1e5, 14);
    for (f, c) in full.iter().zip(&r).skip(1) {
        let (dt, dp) = (
            error(c.torque, torque_of(f)),
            error(c.manifold_pressure, f.manifold_pressure),
        );
        let (torque, map) = match f.cycle {
            7..=9 => (0.008, 0.008),
            12.. => (5e-4, 1e-4),
            _ => (0.012, 0.012),
        };
        assert!(dt < torque && dp < map, "cycle {}: {dt}, {dp}", f.cycle);
    }
}

/// The firing interval's mean, the lookup of [`TracesIndex::FiringMean`], worked out here from
/// the steps' records: tables whose work is linear in the pressure, c·p, give away the
/// pressure each step read them at. Over m steps (n/N for N cylinders evenly spaced, n for
/// others) with p̄ the mean of the manifold's pressures at the starts of the last m (the
/// start's where there were fewer): a step not trapped reads p̄ + (p_k − p_k−m)·(m − 1)/(2m),
/// a charge trapped at its step p̄; [`TracesIndex::Instantaneous`] reads the present
/// pressure for both.
#[test]
fn the_firing_mean_is_the_last_firing_intervals_mean_manifold_pressure() {
    let n = 8;
    let c = 1e-4;
    // work c·p at every step, the charge trapped over step 1 alone; intake over steps 4 to 6
    let row = |p: f64| vec![c * p; n];
    let intake = |k: usize| if (4..7).contains(&k) { 2e-5 } else { 0.0 };
    let tables = |index| CycleTraces {
        speed: 300.0,
        pressures: vec![5e4, 1e5],
        work: vec![row(5e4), row(1e5)],
        inducted: vec![(0..n).map(intake).collect(); 2],
        cylinder_pressure: vec![vec![1e5; n]; 2],
        closing_step: 1,
        opening_step: 2,
        index,
    };
    let m = Mechanism::new(common::appendix_a_geometry()).unwrap();
    let h = 4.0 * PI / n as f64;
    let volume = |k: usize| m.evaluate(k as f64 * h, 1.0, 0.0).volume;
    let gas = GasModel::nasa_air();
    let start = 7e4;
    for (phases, index, window) in [
        (vec![0.0, 2.0 * PI], TracesIndex::FiringMean, n / 2),
        (vec![0.0, h], TracesIndex::FiringMean, n),
        (vec![0.0, 2.0 * PI], TracesIndex::Instantaneous, 1),
    ] {
        let mut steps = Vec::new();
        run_traced(
            &tables(index),
            &m,
            &phases,
            &traced_settings(&gas, 1e-3, start),
            &|_| 2e-5,
            3,
            |st| steps.push(*st),
        )
        .unwrap();
        let offsets: Vec<usize> = phases
            .iter()
            .map(|z| ((-z / h).rem_euclid(n as f64)).round() as usize % n)
            .collect();
        // the manifold's pressure at each step's start, the start's before the first
        let at = |k: isize| {
            if k <= 0 {
                start
            } else {
                steps[k as usize - 1].manifold_pressure
            }
        };
        let (mut moved, mut trend) = (0.0f64, 0.0f64);
        for (k, st) in steps.iter().enumerate() {
            let k = k as isize;
            let w = window as isize;
            let mean = (0..w).map(|i| at(k - i)).sum::<f64>() / w as f64;
            let carried = mean + (at(k) - at(k - w)) * (w - 1) as f64 / (2 * w) as f64;
            let own: Vec<usize> = offsets.iter().map(|o| (k as usize + o) % n).collect();
            let underside: f64 = own.iter().map(|&j| 1e5 * (volume(j + 1) - volume(j))).sum();
            // each cylinder's read: its trapping's where it is trapped (here, at the step it
            // closed in), else the carried mean
            let expected: f64 = own
                .iter()
                .map(|&j| if j == 1 { c * mean } else { c * carried })
                .sum();
            let work = st.gas_torque * h + underside;
            assert!(
                (work / expected - 1.0).abs() < 1e-9,
                "{index:?}, window {window}, step {k}: {work} vs {expected}"
            );
            moved = moved.max((at(k) / mean - 1.0).abs());
            trend = trend.max((carried / mean - 1.0).abs());
        }
        // the pressure moved enough for the reads to tell apart
        if window > 1 {
            assert!(moved > 1e-3 && trend > 1e-3, "{moved}, {trend}");
        }
    }
}

/// Refused in one error, never a panic: fewer than two points or cycles, an area or start
/// not positive and finite, areas not rising, a fixed intake, a free or ramped speed, a
/// cylinder off the grid or none; and a
/// throttle area asked for at the ambient's pressure or above.
#[test]
fn what_the_whole_engines_tables_cannot_be_made_from_is_refused() {
    let steps = 72;
    let ok = [
        SteadyThrottle {
            throttle_area: 3e-5,
            start_pressure: 4e4,
        },
        SteadyThrottle {
            throttle_area: 6e-5,
            start_pressure: 7e4,
        },
    ];
    let settings = full_settings(steps, None);
    let with = |i: usize, f: fn(&mut SteadyThrottle)| {
        let mut p = ok;
        f(&mut p[i]);
        p
    };
    let mut fixed = settings;
    fixed.intake = Intake::Fixed(Reservoir {
        pressure: 5e4,
        temperature: 300.0,
    });
    let mut ramped = settings;
    ramped.ramp = Some(SpeedRamp {
        start_angle: 0.0,
        acceleration: 100.0,
        final_speed: 400.0,
    });
    for (name, s, pts, cycles, needle) in [
        ("one point", &settings, ok[..1].to_vec(), 4, "two or more"),
        ("one cycle", &settings, ok.to_vec(), 1, "at least 2"),
        (
            "area",
            &settings,
            with(0, |p| p.throttle_area = -1.0).to_vec(),
            4,
            "throttle_area",
        ),
        (
            "start",
            &settings,
            with(1, |p| p.start_pressure = f64::NAN).to_vec(),
            4,
            "start_pressure",
        ),
        (
            "falling",
            &settings,
            vec![ok[1], ok[0]],
            4,
            "must rise strictly",
        ),
        ("fixed", &fixed, ok.to_vec(), 4, "not at a fixed intake"),
        (
            "ramped",
            &ramped,
            ok.to_vec(),
            4,
            "no free crankshaft, no ramp",
        ),
    ] {
        let e = whole(s, &pts, cycles).unwrap_err().to_string();
        assert!(e.contains(needle), "{name}: {e}");
    }
    // a cylinder off the grid (72 steps of 10°: 5° is half of one), or none
    let e = four();
    for (phases, needle) in [
        (vec![0.0, 5f64.to_radians()], "whole number"),
        (vec![], "one cylinder or more"),
    ] {
        let made = CycleTraces::from_engine(
            &GasModel::nasa_air(),
            e.mechanism(),
            &phases,
            &common::built_in_valvetrain(),
            &settings,
            None,
            &ok,
            4,
        );
        let e = made.unwrap_err().to_string();
        assert!(e.contains(needle), "{phases:?}: {e}");
    }
    let one = common::built_in_traces(RPM, &[2e4, 1e5], steps);
    let gas = GasModel::nasa_air();
    let s = traced_settings(&gas, 1.8e-3, 1e5);
    for p in [1e5, 2e5, 0.0, f64::NAN] {
        let e = one.throttle_area_at(p, &s, 4).unwrap_err().to_string();
        assert!(e.contains("a throttled manifold's pressure"), "{p}: {e}");
    }
}
