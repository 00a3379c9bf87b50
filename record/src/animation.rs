//! Opening a recording, the default blueprint, and the cranktrain animation.

use crate::drawing::{Scene, Style, ENGINE};
use crate::error::RecordError;
use crate::rerun::blueprint::{
    Blueprint, Grid, Horizontal, Spatial3DView, TimePanel, TimeSeriesView,
};
use crate::rerun::{
    RecordingStream, RecordingStreamBuilder, Scalars, SeriesLines, ViewCoordinates,
};
use std::path::PathBuf;

/// Where a recording goes.
#[derive(Debug, Clone, PartialEq)]
pub enum Sink {
    /// An `.rrd` file.
    File(PathBuf),
    /// A Rerun viewer started from the `rerun` executable on the PATH.
    Spawn,
    /// A running viewer or server at a `rerun+http://…/proxy` address.
    Connect(String),
}

/// The curves every cranktrain recording has, as (entity under `plots/`, title): one series per
/// cylinder, `cylinder_n`, and for the torque also `total`. The unit is in the name.
pub const SERIES: [(&str, &str); 6] = [
    ("piston_position_m", "Piston position from TDC x_cyl (m)"),
    ("piston_velocity_m_s", "Piston velocity (m/s)"),
    ("piston_acceleration_m_s2", "Piston acceleration (m/s²)"),
    ("rod_angle_deg", "Rod angle τ (°)"),
    ("cylinder_volume_cm3", "Cylinder volume (cm³)"),
    (
        "inertia_torque_nm",
        "Inertia torque on the crankshaft (N·m)",
    ),
];

/// The valve-lift curves of an engine with a valvetrain: `plots/valve_lift_mm/{intake,exhaust}/
/// cylinder_n`.
pub const VALVE_SERIES: (&str, &str) = ("valve_lift_mm", "Valve lift (mm)");

/// Opens a recording named `name` of application `application` into `sink`, with `blueprint`
/// as its active layout.
pub fn open(
    application: &'static str,
    name: &str,
    sink: &Sink,
    blueprint: Blueprint,
) -> Result<RecordingStream, RecordError> {
    let builder = RecordingStreamBuilder::new(application)
        .recording_name(name)
        .with_blueprint(blueprint);
    match sink {
        Sink::File(path) => builder
            .save(path)
            .map_err(|e| RecordError::rerun(format!("save to {}", path.display()), e)),
        Sink::Spawn => builder
            .spawn()
            .map_err(|e| RecordError::rerun("spawn a viewer (is `rerun` on the PATH?)", e)),
        Sink::Connect(address) => builder
            .connect_grpc_opts(address.clone())
            .map_err(|e| RecordError::rerun(format!("connect to {address}"), e)),
    }
}

/// The default layout: the 3D view of `engine` on the left, a grid of the curves under `plots`
/// (and any extra `(origin, title)` time-series views) on the right, the time panel on the
/// `crank_angle` timeline.
pub fn blueprint(with_valves: bool, extra: &[(&str, &str)]) -> Blueprint {
    let mut plots: Vec<TimeSeriesView> = SERIES
        .iter()
        .map(|&(entity, title)| TimeSeriesView::new(title).with_origin(format!("plots/{entity}")))
        .collect();
    if with_valves {
        plots.push(
            TimeSeriesView::new(VALVE_SERIES.1).with_origin(format!("plots/{}", VALVE_SERIES.0)),
        );
    }
    plots.extend(
        extra
            .iter()
            .map(|&(origin, title)| TimeSeriesView::new(title).with_origin(origin)),
    );
    let grid = Grid::new(plots.into_iter().map(Into::into)).with_grid_columns(2);
    Blueprint::new(
        Horizontal::new([
            Spatial3DView::new("Cranktrain")
                .with_origin("engine")
                .into(),
            grid.into(),
        ])
        .with_column_shares([1.0, 1.2]),
    )
    .with_time_panel(TimePanel::new().with_timeline("crank_angle"))
}

/// Sets the recording's time for the next logs: engine angle `crank_angle_deg` (whole degrees,
/// counting on over revolutions) on the `crank_angle` timeline, `time_s` (s) on `time`.
pub fn set_step(rec: &RecordingStream, crank_angle_deg: i64, time_s: f64) {
    rec.set_time_sequence("crank_angle", crank_angle_deg);
    rec.set_duration_secs("time", time_s);
}

fn log_scalar(rec: &RecordingStream, path: String, value: f64) -> Result<(), RecordError> {
    rec.log(path.as_str(), &Scalars::single(value))
        .map_err(|e| RecordError::rerun(format!("log {path}"), e))
}

/// Logs the static parts of a scene drawn in `style`, the view coordinates (y up) of `engine`,
/// and names the curves of [`SERIES`].
pub fn log_scene_static(
    rec: &RecordingStream,
    scene: &Scene,
    style: &Style,
) -> Result<(), RecordError> {
    rec.log_static("engine", &ViewCoordinates::RIGHT_HAND_Y_UP())
        .map_err(|e| RecordError::rerun("log engine", e))?;
    scene.log_static(rec, style)?;
    let n = scene.train().engine().cylinder_count();
    let named = |path: String, name: String| {
        rec.log_static(path.as_str(), &SeriesLines::new().with_names([name]))
            .map_err(|e| RecordError::rerun(format!("log {path}"), e))
    };
    for (entity, _) in SERIES {
        for i in 1..=n {
            named(
                format!("plots/{entity}/cylinder_{i}"),
                format!("cylinder {i}"),
            )?;
        }
    }
    named("plots/inertia_torque_nm/total".into(), "total".into())?;
    let (intake, exhaust) = scene.valves();
    for (set, present) in [("intake", intake.is_some()), ("exhaust", exhaust.is_some())] {
        if present {
            for i in 1..=n {
                named(
                    format!("plots/{}/{set}/cylinder_{i}", VALVE_SERIES.0),
                    format!("{set} {i}"),
                )?;
            }
        }
    }
    Ok(())
}

/// Logs the curves of [`SERIES`] (and the valve lifts) at engine angle θ (rad), speed ω
/// (rad/s) and acceleration α (rad/s²), from the analytic equations.
pub fn log_mechanism_series(
    rec: &RecordingStream,
    scene: &Scene,
    engine_angle: f64,
    omega: f64,
    alpha: f64,
) -> Result<(), RecordError> {
    let train = scene.train();
    let engine = train.engine();
    let mut total = 0.0;
    for i in 0..engine.cylinder_count() {
        let s = engine.evaluate_cylinder(i, engine_angle, omega, alpha);
        let torque = train.cylinder_inertia_torque(i, engine_angle, omega, alpha);
        total += torque;
        let c = i + 1;
        let values = [
            s.piston_position,
            s.piston_velocity,
            s.piston_acceleration,
            s.rod_angle.to_degrees(),
            s.volume * 1e6,
            torque,
        ];
        for ((entity, _), value) in SERIES.iter().zip(values) {
            log_scalar(rec, format!("plots/{entity}/cylinder_{c}"), value)?;
        }
        let cycle = engine.cylinder_cycle_angle(i, engine_angle);
        let (intake, exhaust) = scene.valves();
        for (set, v) in [("intake", intake), ("exhaust", exhaust)] {
            if let Some(v) = v {
                log_scalar(
                    rec,
                    format!("plots/{}/{set}/cylinder_{c}", VALVE_SERIES.0),
                    v.set.lift(cycle, omega) * 1e3,
                )?;
            }
        }
    }
    log_scalar(rec, "plots/inertia_torque_nm/total".into(), total)
}

/// What to animate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnimationOptions {
    /// Constant engine speed (rev/min).
    pub rpm: f64,
    /// Crankshaft revolutions to record.
    pub revolutions: f64,
    /// Engine-angle step between frames (whole degrees).
    pub step_deg: u32,
}

/// What an animation recorded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnimationSummary {
    /// Frames recorded (steps + 1, both ends included).
    pub frames: usize,
    /// Recorded time span (s).
    pub duration_s: f64,
}

/// Records the scene turning at constant speed: every `step_deg` of engine angle from 0 over
/// `revolutions`, the bodies' transforms and the curves, on the `crank_angle` and `time`
/// timelines.
pub fn animate(
    rec: &RecordingStream,
    scene: &Scene,
    options: &AnimationOptions,
) -> Result<AnimationSummary, RecordError> {
    let bad = |setting, reason| Err(RecordError::Setting { setting, reason });
    if !(options.rpm.is_finite() && options.rpm > 0.0 && options.rpm <= 100_000.0) {
        return bad(
            "rpm",
            format!("{} must be in (0, 100000] rev/min", options.rpm),
        );
    }
    if !(options.revolutions.is_finite()
        && options.revolutions > 0.0
        && options.revolutions <= 1000.0)
    {
        return bad(
            "revolutions",
            format!("{} must be in (0, 1000]", options.revolutions),
        );
    }
    if !(1..=90).contains(&options.step_deg) {
        return bad(
            "step_deg",
            format!(
                "{}° must be a whole number of degrees in [1, 90]",
                options.step_deg
            ),
        );
    }
    let omega = vengine_analytic::rpm_to_rad_s(options.rpm);
    let steps = (options.revolutions * 360.0 / options.step_deg as f64).round() as i64;
    let steps = steps.max(1);
    log_scene_static(rec, scene, &ENGINE)?;
    let n = scene.train().engine().cylinder_count();
    let mut last_time = 0.0;
    for k in 0..=steps {
        let deg = k * options.step_deg as i64;
        let angle = (deg as f64).to_radians();
        let time = angle / omega;
        last_time = time;
        set_step(rec, deg, time);
        for i in 0..n {
            let pose = scene.analytic_pose(i, angle);
            scene.log_pose(rec, &ENGINE, i, &pose, angle, omega)?;
        }
        log_mechanism_series(rec, scene, angle, omega, 0.0)?;
    }
    rec.flush_blocking()
        .map_err(|e| RecordError::rerun("flush the recording", e))?;
    Ok(AnimationSummary {
        frames: steps as usize + 1,
        duration_s: last_time,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::RecordError;

    /// Each setting is refused outside its range, naming it and the range, and taken at its
    /// bounds; a span shorter than a step records one step (two frames).
    #[test]
    fn animation_settings_are_refused_outside_their_ranges() {
        let (rec, _storage) = RecordingStreamBuilder::new("vengine-test")
            .memory()
            .unwrap();
        let s = crate::drawing::tests::scene(0.0, 0.0, 0.13);
        let run = |rpm, revolutions, step_deg| {
            animate(
                &rec,
                &s,
                &AnimationOptions {
                    rpm,
                    revolutions,
                    step_deg,
                },
            )
        };
        let rpm = "must be in (0, 100000] rev/min";
        let revolutions = "must be in (0, 1000]";
        let step = "must be a whole number of degrees in [1, 90]";
        for (options, setting, reason) in [
            ((0.0, 1.0, 1), "rpm", format!("0 {rpm}")),
            ((-3000.0, 1.0, 1), "rpm", format!("-3000 {rpm}")),
            ((100_000.5, 1.0, 1), "rpm", format!("100000.5 {rpm}")),
            ((f64::NAN, 1.0, 1), "rpm", format!("NaN {rpm}")),
            ((f64::INFINITY, 1.0, 1), "rpm", format!("inf {rpm}")),
            ((3000.0, 0.0, 1), "revolutions", format!("0 {revolutions}")),
            (
                (3000.0, -1.0, 1),
                "revolutions",
                format!("-1 {revolutions}"),
            ),
            (
                (3000.0, 1000.5, 1),
                "revolutions",
                format!("1000.5 {revolutions}"),
            ),
            (
                (3000.0, f64::NAN, 1),
                "revolutions",
                format!("NaN {revolutions}"),
            ),
            ((3000.0, 1.0, 0), "step_deg", format!("0° {step}")),
            ((3000.0, 1.0, 91), "step_deg", format!("91° {step}")),
        ] {
            match run(options.0, options.1, options.2) {
                Err(RecordError::Setting {
                    setting: named,
                    reason: why,
                }) => assert_eq!((named, why), (setting, reason), "{options:?}"),
                other => panic!("{options:?}: {other:?}"),
            }
        }
        // at the bounds: 100 000 rev/min for 0.01 revolutions (3.6°, 4 steps of 1°), 1000
        // revolutions at 90° (4000 steps); the spans θ/ω (measured equal: bound a few ulp)
        let omega = 100_000.0 * std::f64::consts::PI / 30.0;
        let fast = run(100_000.0, 0.01, 1).unwrap();
        assert_eq!(fast.frames, 5);
        let span = 4f64.to_radians() / omega;
        assert!((fast.duration_s - span).abs() <= 4.0 * f64::EPSILON * span);
        let long = run(3000.0, 1000.0, 90).unwrap();
        assert_eq!(long.frames, 4001);
        assert!((long.duration_s - 20.0).abs() <= 4.0 * f64::EPSILON * 20.0);
        // 0.001 revolutions (0.36°) is less than the 1° step: one step all the same
        let short = run(3000.0, 0.001, 1).unwrap();
        assert_eq!(short.frames, 2);
    }
}
