//! The engine's valvetrain from its engine file: designed lobes solved on parry into follower
//! lift curves, timed, scaled and turned into valve flow areas.

use crate::engine_file::{CamSection, EngineFile, ValveSection};
use vengine_analytic::{
    CamValvetrain, LiftCurve, LiftDischarge, Valve, ValveAreaModel, ValveGeometry, ValveSet,
};
use vengine_multibody::cam::FlatFollowerSolver;

/// Crank-angle samples of each follower lift curve over the 720° cycle (0.1°).
pub const LIFT_SAMPLES: usize = 7200;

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
    let base = 0.5 * cam.lobe.base_diameter;
    let solver = FlatFollowerSolver::new(&cam.lobe.profile(3600), base, true)
        .map_err(|e| format!("{what}: {e}"))?;
    // cam angle = crank angle / 2 (Eq. 5.8); the lobe's nose is at cam angle 0
    let lift: Vec<f64> = (0..LIFT_SAMPLES)
        .map(|k| {
            solver
                .contact(0.5 * 4.0 * std::f64::consts::PI * k as f64 / LIFT_SAMPLES as f64)
                .lift
                .max(0.0)
        })
        .collect();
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
