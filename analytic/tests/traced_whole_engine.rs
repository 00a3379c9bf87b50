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

/// Each point's tables are the full model's cycle there at which its run stops, run on its own
/// (the first over which its mean MAP and its cylinders' inducted mass moved by at most
/// [`STOP_CHANGE`] of themselves): over each
/// cylinder's own cycle its steps' work sums to the cylinders' mean net work (IMEP·V_s) and
/// their intake to the mean inducted mass, to 1e-14 (measured 2.2e-16); each step's pressure is the
/// cylinders' mean at that step of their own cycles, found here from their recorded cycle
/// angles (the tables' from their phases); the pressure each is indexed by is the last cycle's mean MAP; the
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
    // each cylinder's own step from its recorded cycle angle, the step's end
    let own = |angle: f64| ((angle / h).round() as usize + steps - 1) % steps;
    let mut stops = vec![];
    for (j, p) in pts.iter().enumerate() {
        let mut pressures = vec![vec![0.0; steps]; 20];
        let run = common::run_four_through_cams(
            &full_settings(steps, Some(p.start_pressure)),
            &|_| p.throttle_area,
            None,
            20,
            |st| {
                for c in st.cylinders {
                    pressures[st.cycle][own(c.cycle_angle)] += c.pressure / 4.0;
                }
            },
        )
        .unwrap();
        // the tables stop at the first cycle over which the mean MAP and the cylinders'
        // inducted mass moved by at most STOP_CHANGE of themselves, else at the 20th
        let inducted = |c: &EngineCycle| c.cylinders.iter().map(|c| c.inducted_mass).sum::<f64>();
        let stop = (1..20)
            .find(|&c| {
                (run[c].manifold_pressure / run[c - 1].manifold_pressure - 1.0).abs() <= STOP_CHANGE
                    && (inducted(&run[c]) / inducted(&run[c - 1]) - 1.0).abs() <= STOP_CHANGE
            })
            .unwrap_or(19);
        stops.push(stop);
        let (last, pressure) = (&run[stop], &pressures[stop]);
        assert_eq!(t.pressures[j], last.manifold_pressure);
        let work: f64 = t.work[j].iter().sum();
        let net = last.cylinders.iter().map(|c| c.imep_net).sum::<f64>() / 4.0 * swept;
        assert!((work / net - 1.0).abs() < 1e-14, "{work} vs {net}");
        let inducted: f64 = t.inducted[j].iter().sum();
        let taken = last.cylinders.iter().map(|c| c.inducted_mass).sum::<f64>() / 4.0;
        assert!(
            (inducted / taken - 1.0).abs() < 1e-14,
            "{inducted} vs {taken}"
        );
        for (k, (tabulated, recorded)) in t.cylinder_pressure[j].iter().zip(pressure).enumerate() {
            assert!(
                (tabulated / recorded - 1.0).abs() < 1e-14,
                "step {k}: {tabulated} vs {recorded}"
            );
        }
    }
    // some points stop before the 20 cycles
    assert!(stops.iter().any(|&c| c < 19), "{stops:?}");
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
/// load, where the tables' points lie widest apart, 89.6 and 99.0 kPa; within 0.017% below
/// it) and its MAP within 0.1% (0.073%); at the lightest, one cylinder's tables at a fixed
/// MAP are 3.8% high in torque and 1.7% in MAP. Through the throttle step of `traced.rs`
/// (60 → 120 mm² at 0.3 s, from the ambient): within 1.2% in torque (0.81%, the manifold
/// pulling down from the ambient) and MAP (0.83%) from the second cycle; within 0.8% in the
/// three cycles of the step (torque 0.49%, MAP 0.58%; one cylinder's tables: 4.0% and
/// 1.05%); settled, within 5e-4 (1.8e-4) and 1e-4 (5.3e-5). (Measured with the points
/// stopped once settled; when each ran its 24 cycles, the same but 0.022%, 2.2e-4 and
/// 5.7e-5.) (Read at the firing interval's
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

/// The pressures a step reads the tables at, worked out from the steps' records: tables
/// whose work is linear in the pressure, c·p at every step, give away the pressure each
/// cylinder read them at. For `index`, over `n` steps a cycle, cylinders at `offsets` (their
/// cycle steps at engine step 0), the charge trapped from `closing` to `opening` and a
/// throttle of `area` (m²) behind a 1 L manifold from 70 kPa: the largest relative difference
/// from the reads worked out here, and how far the manifold's pressure and the trend moved
/// the reads from the window's plain mean. With m steps of the firing interval (n/N for N
/// cylinders evenly spaced, else n) and p̄ the mean of the manifold's pressures at the starts
/// of the last m (the start's where there were fewer): a step not trapped reads
/// p̄ + (p_k − p_k−m)·(m − 1)/(2m), a charge trapped at its intake's closing p̄ of that step
/// (the start's pressure for one trapped from the start); [`TracesIndex::Instantaneous`]
/// reads the present pressure for both.
fn reads(
    index: TracesIndex,
    n: usize,
    offsets: &[usize],
    (closing, opening): (usize, usize),
    area: f64,
) -> (f64, f64, f64) {
    let c = 1e-4;
    let row = |p: f64| vec![c * p; n];
    // intake over the quarter of the steps before the closing, the cylinder's intake stroke
    // of the grid: 0.08 g a cycle among the cylinders, which a 1 L manifold at 300 K feels as
    // 7 kPa
    let stroke = n.div_ceil(4);
    let intake = |k: usize| {
        if (k + n - closing) % n >= n - stroke {
            8e-5 / (stroke * offsets.len()) as f64
        } else {
            0.0
        }
    };
    let tables = CycleTraces {
        speed: 300.0,
        pressures: vec![5e4, 1e5],
        work: vec![row(5e4), row(1e5)],
        inducted: vec![(0..n).map(intake).collect(); 2],
        cylinder_pressure: vec![vec![1e5; n]; 2],
        closing_step: closing,
        opening_step: opening,
        index,
    };
    let m = Mechanism::new(common::appendix_a_geometry()).unwrap();
    let h = 4.0 * PI / n as f64;
    let volume = |k: usize| m.evaluate(k as f64 * h, 1.0, 0.0).volume;
    let phases: Vec<f64> = offsets.iter().map(|&o| -(o as f64) * h).collect();
    let gas = GasModel::nasa_air();
    let start = 7e4;
    let mut steps = Vec::new();
    run_traced(
        &tables,
        &m,
        &phases,
        &traced_settings(&gas, 1e-3, start),
        &|_| area,
        3,
        |st| steps.push(*st),
    )
    .unwrap();
    // the window: the firing interval where the cylinders are evenly spaced
    let cylinders = offsets.len();
    let mut sorted = offsets.to_vec();
    sorted.sort_unstable();
    let even = n.is_multiple_of(cylinders)
        && (cylinders == 1
            || (0..cylinders)
                .all(|i| (sorted[(i + 1) % cylinders] + n - sorted[i]) % n == n / cylinders));
    let w = match index {
        TracesIndex::Instantaneous => 1,
        TracesIndex::FiringMean if even => n / cylinders,
        TracesIndex::FiringMean => n,
    } as isize;
    let at = |k: isize| {
        if k <= 0 {
            start
        } else {
            steps[k as usize - 1].manifold_pressure
        }
    };
    let trapped = |j: usize| {
        if closing <= opening {
            (closing..opening).contains(&j)
        } else {
            j >= closing || j < opening
        }
    };
    let mut trapped_at = vec![start; cylinders];
    let (mut worst, mut moved, mut trend) = (0.0f64, 0.0f64, 0.0f64);
    for (k, st) in steps.iter().enumerate() {
        let k = k as isize;
        let mean = (0..w).map(|i| at(k - i)).sum::<f64>() / w as f64;
        let carried = mean + (at(k) - at(k - w)) * (w - 1) as f64 / (2 * w) as f64;
        let own: Vec<usize> = offsets.iter().map(|o| (k as usize + o) % n).collect();
        let mut expected = 0.0;
        for (i, &j) in own.iter().enumerate() {
            if j == closing {
                trapped_at[i] = mean;
            }
            expected += c * if trapped(j) { trapped_at[i] } else { carried };
            expected -= 1e5 * (volume(j + 1) - volume(j));
        }
        let work = st.gas_torque * h;
        worst = worst.max((work - expected).abs() / (c * start * cylinders as f64));
        moved = moved.max((at(k) / mean - 1.0).abs());
        trend = trend.max((carried / mean - 1.0).abs());
    }
    (worst, moved, trend)
}

/// The reads of the firing interval's mean on the built-in engine's layout: four cylinders
/// evenly spaced (a window of n/4), two unevenly (the cycle's n), and the instantaneous
/// pressure; the manifold's pressure moves enough (more than 1e-3 of the window's mean, and
/// the trend as much) for the reads to tell apart.
#[test]
fn the_firing_mean_is_the_last_firing_intervals_mean_manifold_pressure() {
    for (index, offsets) in [
        (TracesIndex::FiringMean, vec![0, 4, 2, 6]),
        (TracesIndex::FiringMean, vec![0, 1]),
        (TracesIndex::Instantaneous, vec![0, 4]),
    ] {
        let (worst, moved, trend) = reads(index, 8, &offsets, (1, 2), 2e-5);
        assert!(worst < 1e-12, "{index:?} {offsets:?}: {worst}");
        if index == TracesIndex::FiringMean {
            assert!(
                moved > 1e-3 && trend > 1e-3,
                "{offsets:?}: {moved}, {trend}"
            );
        }
    }
}

proptest::proptest! {
    #![proptest_config(common::config(48, "../proptest-regressions/analytic-traced-whole.txt"))]

    /// Over random grids, any number of cylinders at random phases on them (evenly spaced or
    /// not), any trapped window and throttle, both indices: every step's reads are those
    /// worked out on their own, to 1e-12 of the work (measured at most 1.7e-15 over 300 cases).
    #[test]
    fn every_step_reads_the_tables_where_its_index_says(
        steps in 4usize..48,
        cylinders in 1usize..7,
        phase_steps in proptest::collection::vec(0usize..1000, 6),
        even in proptest::bool::ANY,
        window in (0usize..1000, 0usize..1000),
        area in 1e-6f64..2e-4,
        firing_mean in proptest::bool::ANY,
    ) {
        let offsets: Vec<usize> = if even && steps % cylinders == 0 {
            let first = phase_steps[0] % steps;
            (0..cylinders).map(|i| (first + i * steps / cylinders) % steps).collect()
        } else {
            phase_steps[..cylinders].iter().map(|k| k % steps).collect()
        };
        let (closing, opening) = (window.0 % steps, window.1 % steps);
        proptest::prop_assume!(closing != opening);
        let index = if firing_mean {
            TracesIndex::FiringMean
        } else {
            TracesIndex::Instantaneous
        };
        let (worst, _, _) = reads(index, steps, &offsets, (closing, opening), area);
        proptest::prop_assert!(worst < 1e-12, "{index:?} {offsets:?}: {worst}");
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
