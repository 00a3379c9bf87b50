//! The engine cycle's error control (`EngineSettings::tolerance`): against a reference run
//! at a far tighter tolerance on a finer grid, the whole fired four-cylinder engine's figures
//! are within a small multiple of the tolerance and converge as it tightens; a coarse grid of
//! records keeps the peak pressure, which comes from the sub-steps, not from the grid; the MAP
//! is the manifold pressure's mean over the cycle.

mod common;

use vengine_analytic::*;

fn settings(steps_per_cycle: usize, tolerance: f64) -> EngineSettings {
    common::fired_settings(3000.0, steps_per_cycle, tolerance)
}

/// The last of four cycles of the built-in engine's cams on the Appendix A four-cylinder:
/// cylinder 1's net IMEP, volumetric efficiency, peak pressure, the MAP, the peak's angle
/// (rad), and the mean of the manifold pressures recorded at the cycle's steps (Pa).
fn figures(steps_per_cycle: usize, tolerance: f64) -> ([f64; 4], f64, f64) {
    let mut recorded = Vec::new();
    let run = common::run_four_through_cams(
        &settings(steps_per_cycle, tolerance),
        &|_| 8e-5,
        None,
        4,
        |st| {
            if st.cycle == 3 {
                recorded.push(st.manifold_pressure);
            }
        },
    )
    .unwrap();
    let last = run.last().unwrap();
    let c = &last.cylinders[0];
    (
        [
            c.imep_net,
            c.volumetric_efficiency,
            c.peak_pressure,
            last.manifold_pressure,
        ],
        c.peak_pressure_angle,
        recorded.iter().sum::<f64>() / recorded.len() as f64,
    )
}

fn largest_difference(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x / y - 1.0).abs())
        .fold(0.0, f64::max)
}

#[test]
fn the_figures_follow_the_tolerance_and_converge() {
    let (reference, _, _) = figures(1440, 1e-9);
    let errors: Vec<f64> = [1e-3, 1e-4, 1e-6]
        .iter()
        .map(|&tolerance| largest_difference(&figures(144, tolerance).0, &reference))
        .collect();
    // the error is of the tolerance's order: a few times it at most (measured 1.25 and 1.34
    // times)
    assert!(errors[0] < 5e-3, "{errors:?}");
    assert!(errors[1] < 5e-4, "{errors:?}");
    // and falls about as the tolerance does: a hundredfold tighter, at least twentyfold
    // smaller (measured 240-fold; 43-fold while the charge was trapped at the step's end
    // after the intake's closing)
    assert!(errors[2] < errors[1] / 20.0, "{errors:?}");
}

#[test]
fn a_coarse_grid_keeps_the_peak_pressure() {
    // at one tolerance, so that the difference is the grid's: at 1e-7 the tolerance's own
    // error in the peak is some 1e-6 on either grid (measured 9e-7 on 1440 steps, 1.1e-6 on
    // 72, against 1440 at 1e-10)
    let (fine, fine_angle, _) = figures(1440, 1e-9);
    let (coarse, coarse_angle, _) = figures(72, 1e-9);
    // every 10° a step, yet the peak within 1e-6 and its angle within 1e-4° (measured 4.0e-7
    // and 4.0e-6°)
    assert!(
        (coarse[2] / fine[2] - 1.0).abs() < 1e-6,
        "{}",
        coarse[2] / fine[2] - 1.0
    );
    assert!((coarse_angle - fine_angle).to_degrees().abs() < 1e-4);
}

/// The cycle's MAP is the manifold pressure's time integral over the cycle's time: on a fine
/// grid it is the mean of the pressures recorded at the steps (the periodic trapezoid rule).
#[test]
fn the_map_is_the_manifold_pressures_mean() {
    let (f, _, sampled) = figures(1440, 1e-9);
    // measured 2.7e-6
    assert!((f[3] / sampled - 1.0).abs() < 1e-5);
}

/// The solver's counts (`EngineCycle::solver`) are what it did, counted apart from it: its
/// evaluations of the rates are the throttle's calls less one per recorded step (each
/// evaluation asks the throttle its area once, each step's record once more); each sub-step,
/// accepted or rejected, costs four evaluations (at least: no stage is refused here); every
/// step of the grid takes one
/// sub-step at least; and a tolerance a hundredfold tighter takes more than twice the
/// sub-steps (a fourth-order method's local error goes as h⁵, its estimate's as h⁴: about
/// 100^(1/4) = 3.2 times; measured 2.6 through the built-in cams, whose 144-step grid bounds
/// the loose run's sub-steps from below).
#[test]
fn the_solver_counts_what_it_did() {
    let counted = |tolerance: f64| {
        let calls = std::cell::Cell::new(0u64);
        let throttle = |_: f64| {
            calls.set(calls.get() + 1);
            8e-5
        };
        let run =
            common::run_four_through_cams(&settings(144, tolerance), &throttle, None, 3, |_| {})
                .unwrap();
        (run, calls.get())
    };
    let (loose, calls) = counted(1e-4);
    let evaluations: u64 = loose.iter().map(|c| c.solver.evaluations).sum();
    assert_eq!(evaluations, calls - 3 * 144);
    for c in &loose {
        let s = c.solver;
        assert!(s.sub_steps >= 144, "{s:?}");
        assert!(
            s.evaluations >= 4 * (s.sub_steps + s.rejected_sub_steps),
            "{s:?}"
        );
    }
    let (tight, _) = counted(1e-6);
    let (a, b) = (loose[2].solver, tight[2].solver);
    eprintln!("1e-4: {a:?}, 1e-6: {b:?}");
    assert!(b.sub_steps > 2 * a.sub_steps, "{a:?} {b:?}");
}
