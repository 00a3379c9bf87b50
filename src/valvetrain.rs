//! The engine's valvetrain from its engine file: designed lobes or lobe profiles solved on
//! parry into follower lift curves, timed, scaled and turned into valve flow areas.

use crate::engine_file::{CamSection, EngineFile, Follower, LobeShape, ValveSection};
use vengine_analytic::{
    CamValvetrain, LiftCurve, LiftDischarge, Valve, ValveAreaModel, ValveGeometry, ValveSet,
};
use vengine_multibody::cam::{FlatFollowerSolver, RollerFollowerSolver};

/// Crank-angle samples of each follower lift curve over the 720° cycle (0.1°).
pub const LIFT_SAMPLES: usize = 7200;

/// How a cam profile is prepared before its contact is solved (thesis Ch. 5.1.3): resampled,
/// then smoothed. The same steps for `vengine cam solve`'s flags and an engine file's
/// `[cams.*]` keys.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ProfileConditioning {
    /// Resample to this many points (periodic monotone cubic, PCHIP) first.
    pub resample: Option<usize>,
    /// Savitzky–Golay smoothing of the radius: samples each side (0: none).
    pub smooth_half_span: usize,
    /// Savitzky–Golay polynomial degree.
    pub smooth_degree: usize,
    /// Savitzky–Golay passes.
    pub smooth_passes: usize,
}

impl Default for ProfileConditioning {
    fn default() -> Self {
        Self {
            resample: None,
            smooth_half_span: 0,
            smooth_degree: 2,
            smooth_passes: 1,
        }
    }
}

/// Which step of [`ProfileConditioning`] refused a profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConditioningStep {
    /// The resampling (its point count).
    Resample,
    /// The smoothing's half span.
    SmoothHalfSpan,
    /// The smoothing's polynomial degree.
    SmoothDegree,
    /// The smoothing's passes.
    SmoothPasses,
}

/// The nose lift (largest less smallest radius, m) of a profile of (angle, radius) points.
pub fn nose_lift(profile: &[(f64, f64)]) -> f64 {
    let lo = profile.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
    profile.iter().map(|x| x.1).fold(0.0, f64::max) - lo
}

/// Resamples and smooths a profile of (angle (rad), radius (m)) points evenly stepped from 0
/// over one revolution, as `conditioning` says; `Err` names the step and why.
pub fn condition_profile(
    profile: &mut Vec<(f64, f64)>,
    conditioning: &ProfileConditioning,
) -> Result<(), (ConditioningStep, String)> {
    if let Some(n) = conditioning.resample {
        if !(8..=1_000_000).contains(&n) {
            return Err((
                ConditioningStep::Resample,
                "must be between 8 and 1 000 000 points".into(),
            ));
        }
        let radii: Vec<f64> = profile.iter().map(|p| p.1).collect();
        let r = vengine_analytic::resample_periodic(&radii, n)
            .map_err(|e| (ConditioningStep::Resample, e.to_string()))?;
        *profile = r
            .into_iter()
            .enumerate()
            .map(|(k, v)| (2.0 * std::f64::consts::PI * k as f64 / n as f64, v))
            .collect();
    }
    if conditioning.smooth_half_span > 0 {
        let (half_span, degree, passes) = (
            conditioning.smooth_half_span,
            conditioning.smooth_degree,
            conditioning.smooth_passes,
        );
        let points = profile.len();
        // a window past a quarter of the revolution smooths the lobe away (and costs
        // points × window × passes multiply-adds)
        if 4 * (2 * half_span + 1) > points {
            return Err((
                ConditioningStep::SmoothHalfSpan,
                format!(
                    "{half_span}: a window of {} samples is more than a quarter of the profile's {points} (at most {} samples a side): it would smooth the lobe away",
                    2 * half_span + 1,
                    (points / 4).saturating_sub(1) / 2
                ),
            ));
        }
        if degree >= 2 * half_span {
            return Err((
                ConditioningStep::SmoothDegree,
                format!(
                    "{degree}: a polynomial of degree {degree} needs a window of more than {} samples (smooth half span {half_span} gives {})",
                    degree + 1,
                    2 * half_span + 1
                ),
            ));
        }
        if !(1..=100).contains(&passes) {
            return Err((
                ConditioningStep::SmoothPasses,
                format!("{passes}: must be between 1 and 100 passes"),
            ));
        }
        let radii: Vec<f64> = profile.iter().map(|p| p.1).collect();
        let s = vengine_analytic::smooth_periodic(
            &radii,
            conditioning.smooth_half_span,
            conditioning.smooth_degree,
            conditioning.smooth_passes,
        )
        .map_err(|e| {
            (
                ConditioningStep::SmoothHalfSpan,
                e.to_string()
                    .trim_start_matches("smoothing = NaN: ")
                    .to_string(),
            )
        })?;
        for (p, v) in profile.iter_mut().zip(s) {
            p.1 = v;
        }
    }
    Ok(())
}

/// A lobe profile turned so that its centreline as `follower` sees it (the midpoint of its
/// flanks at half its peak lift above `base_radius` (m),
/// [`FlatFollowerSolver::lobe_centreline`]) sits at cam angle 0,
/// where a designed lobe has its nose: the same profile with every angle less s_r·φ_c (rad,
/// wrapped into [0, 2π)), s_r = ±1 the sense of rotation. A flat follower on the
/// turned profile at cam angle φ meets what it met on the original at φ + φ_c.
pub fn centred_profile(
    profile: &[(f64, f64)],
    base_radius: f64,
    follower: Follower,
    counter_clockwise: bool,
) -> Result<Vec<(f64, f64)>, String> {
    let centre = match follower {
        Follower::Flat => FlatFollowerSolver::new(profile, base_radius, counter_clockwise)
            .and_then(|s| s.lobe_centreline()),
        Follower::Roller(r) => {
            RollerFollowerSolver::new(profile, r, base_radius, counter_clockwise)
                .and_then(|s| s.lobe_centreline())
        }
    }
    .map_err(|e| e.to_string())?;
    let turn = if counter_clockwise { centre } else { -centre };
    // the points keep their order round the lobe (only the angles move), which is all the
    // solvers and the drawing need of an outline
    let turned = profile
        .iter()
        .map(|&(a, r)| ((a - turn).rem_euclid(std::f64::consts::TAU), r))
        .collect();
    Ok(turned)
}

/// The lowest lift (m) `follower` takes on a lobe `profile` of (angle (rad), radius (m))
/// points above `base_radius` (m), over 1440 cam angles (0.25°): where it rests on the base
/// circle. A profile whose smallest radius is on the base circle can still hold a flat face
/// off it, where the base is not round (a dent the face bridges); the valve then never
/// seats if this is more than the clearance.
pub fn lowest_lift(
    profile: &[(f64, f64)],
    base_radius: f64,
    follower: Follower,
    counter_clockwise: bool,
) -> Result<f64, String> {
    let contact = follower_lift(profile, base_radius, follower, counter_clockwise)?;
    Ok((0..1440)
        .map(|k| contact(std::f64::consts::TAU * k as f64 / 1440.0))
        .fold(f64::INFINITY, f64::min))
}

/// The follower's lift (m) against cam angle (rad) on a lobe outline of (angle (rad),
/// radius (m)) points, solved by parry for a flat face or a roller.
fn follower_lift(
    outline: &[(f64, f64)],
    base_radius: f64,
    follower: Follower,
    counter_clockwise: bool,
) -> Result<Box<dyn Fn(f64) -> f64>, String> {
    Ok(match follower {
        Follower::Flat => {
            let solver = FlatFollowerSolver::new(outline, base_radius, counter_clockwise)
                .map_err(|e| e.to_string())?;
            Box::new(move |phi| solver.contact(phi).lift)
        }
        Follower::Roller(r) => {
            let solver = RollerFollowerSolver::new(outline, r, base_radius, counter_clockwise)
                .map_err(|e| e.to_string())?;
            Box::new(move |phi| solver.contact(phi).lift)
        }
    })
}

/// The valve of a `[valves.*]` section; `what` names it in errors.
pub fn valve(valves: &ValveSection, what: &str) -> Result<Valve, String> {
    Valve::new(ValveGeometry {
        head_diameter: valves.head_diameter,
        inner_seat_diameter: valves.inner_seat_diameter,
        stem_diameter: valves.stem_diameter,
        seat_angle: valves.seat_angle,
    })
    .map_err(|e| format!("{what}: {e}"))
}

fn valve_set(cam: &CamSection, valves: &ValveSection, what: &str) -> Result<ValveSet, String> {
    let contact: Box<dyn Fn(f64) -> f64> = if let LobeShape::Lift { .. } = cam.shape {
        // a lift file: the follower's lift as given
        let shape = cam.shape.clone();
        Box::new(move |phi| shape.given_lift(phi).expect("a lift lobe"))
    } else {
        let base = cam.shape.base_radius();
        let outline = cam.shape.outline(3600);
        follower_lift(&outline, base, cam.follower, cam.counter_clockwise)
            .map_err(|e| format!("{what}: {e}"))?
    };
    // cam angle = crank angle / 2 (Eq. 5.8); the lobe's nose (a profile's centreline) is at
    // cam angle 0
    let mut lift: Vec<f64> = (0..LIFT_SAMPLES)
        .map(|k| contact(0.5 * 4.0 * std::f64::consts::PI * k as f64 / LIFT_SAMPLES as f64))
        .collect();
    if lift.iter().any(|l| !l.is_finite()) {
        return Err(format!(
            "{what}: the follower found no contact at some cam angle (the lobe must surround the cam centre)"
        ));
    }
    for l in lift.iter_mut() {
        *l = l.max(0.0);
    }
    let curve =
        LiftCurve::new(lift, 4.0 * std::f64::consts::PI).map_err(|e| format!("{what}: {e}"))?;
    let valve = valve(valves, what)?;
    Ok(ValveSet {
        curve,
        peak_angle: cam.peak_angle,
        clearance: cam.clearance,
        rocker_ratio: cam.rocker_ratio.clone(),
        phasing: cam.phasing.clone(),
        valve,
        count: valves.count_per_cylinder,
        model: ValveAreaModel::Restriction,
        discharge: match &valves.discharge {
            None => None,
            Some(points) => Some(LiftDischarge::new(points).map_err(|e| format!("{what}: {e}"))?),
        },
    })
}

/// The engine's valvetrain; needs `[cams.intake]`, `[cams.exhaust]`, `[valves.intake]` and
/// `[valves.exhaust]` (the restriction area model, Ch. 5.4.3).
pub fn valvetrain(file: &EngineFile, needed_by: &str) -> Result<CamValvetrain, String> {
    let need = |present: bool, section: &str| {
        if present {
            Ok(())
        } else {
            Err(format!(
                "{}: {needed_by} needs the [{section}] section, which the file does not have",
                file.source
            ))
        }
    };
    need(file.intake_cam.is_some(), "cams.intake")?;
    need(file.exhaust_cam.is_some(), "cams.exhaust")?;
    need(file.intake_valves.is_some(), "valves.intake")?;
    need(file.exhaust_valves.is_some(), "valves.exhaust")?;
    Ok(CamValvetrain {
        intake: valve_set(
            file.intake_cam.as_ref().expect("checked"),
            file.intake_valves.as_ref().expect("checked"),
            "intake",
        )?,
        exhaust: valve_set(
            file.exhaust_cam.as_ref().expect("checked"),
            file.exhaust_valves.as_ref().expect("checked"),
            "exhaust",
        )?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nose_lift_is_the_largest_radius_less_the_smallest() {
        // radii 5/256, 3/128 and 1/64 m (exact in binary), the smallest last: 3/128 − 1/64 =
        // 1/128 m
        let profile = [(0.0, 0.01953125), (2.0, 0.0234375), (4.0, 0.015625)];
        assert_eq!(nose_lift(&profile), 0.0078125);
    }

    /// A 20 mm base circle with two 5 mm cosine-squared lobes 90° wide, at 0° and 180°, in
    /// `points` points from 0°.
    fn lobe(points: usize) -> Vec<(f64, f64)> {
        (0..points)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / points as f64;
                let lobe = (2.0 * a).cos().max(0.0).powi(2);
                (a, 0.02 + 0.005 * lobe)
            })
            .collect()
    }

    #[test]
    fn a_smoothing_window_of_a_quarter_of_the_profile_is_the_widest_taken() {
        // 36 points: a window of 9 (4 a side) is a quarter, 11 (5 a side) more
        let smoothing = |half_span| ProfileConditioning {
            resample: None,
            smooth_half_span: half_span,
            smooth_degree: 2,
            smooth_passes: 1,
        };
        let mut profile = lobe(36);
        assert!(condition_profile(&mut profile, &smoothing(4)).is_ok());
        let (step, why) = condition_profile(&mut lobe(36), &smoothing(5)).unwrap_err();
        assert_eq!(step, ConditioningStep::SmoothHalfSpan);
        assert!(why.contains("at most 4 samples a side"), "{why}");
        // the degree needs more samples than its terms: 7 in a window of 9, not 8
        let degree = |d| ProfileConditioning {
            smooth_degree: d,
            ..smoothing(4)
        };
        assert!(condition_profile(&mut lobe(36), &degree(7)).is_ok());
        let (step, _) = condition_profile(&mut lobe(36), &degree(8)).unwrap_err();
        assert_eq!(step, ConditioningStep::SmoothDegree);
        // passes from 1 to 100
        let passes = |n| ProfileConditioning {
            smooth_passes: n,
            ..smoothing(4)
        };
        for n in [1, 100] {
            assert!(condition_profile(&mut lobe(36), &passes(n)).is_ok(), "{n}");
        }
        for n in [0, 101] {
            let (step, _) = condition_profile(&mut lobe(36), &passes(n)).unwrap_err();
            assert_eq!(step, ConditioningStep::SmoothPasses, "{n}");
        }
    }

    #[test]
    fn a_profile_is_resampled_to_8_to_a_million_points_evenly_from_0() {
        let resample = |n| ProfileConditioning {
            resample: Some(n),
            smooth_half_span: 0,
            ..ProfileConditioning::default()
        };
        for n in [7, 1_000_001] {
            let (step, _) = condition_profile(&mut lobe(36), &resample(n)).unwrap_err();
            assert_eq!(step, ConditioningStep::Resample, "{n}");
        }
        let mut profile = lobe(36);
        condition_profile(&mut profile, &resample(8)).unwrap();
        assert_eq!(profile.len(), 8);
        for (k, &(a, r)) in profile.iter().enumerate() {
            // every 45°; the resampling passes through the points it keeps (0°, 90°, ...:
            // every ninth of the 36), the lobe's 25 mm at 0° and 180°, the base's 20 mm at
            // 90° and 270°
            assert_eq!(a, std::f64::consts::TAU * k as f64 / 8.0);
            if k % 2 == 0 {
                let expected = if k % 4 == 0 { 0.025 } else { 0.02 };
                assert!((r - expected).abs() < 1e-15, "{k}: {r}");
            }
        }
    }
}
