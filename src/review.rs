//! The Rerun recordings of the command line: `vengine animate`, `vengine verify --rrd` and
//! `vengine simulate --rrd`, drawn by `vengine-record` from an engine file.

use crate::engine_file::EngineFile;
use std::collections::BTreeMap;
use vengine_analytic::Cranktrain;
use vengine_record::rerun::{self, RecordingStream};
use vengine_record::{
    log_mechanism_series, log_scene_static, set_step, CylinderPose, DrawnFollower, RecordError,
    Scene, ValveDrawing, ANALYTIC_GHOST, ENGINE, RAPIER,
};
use vengine_verify::{Observation, Phase, Report};

/// The error views of a verification recording, as (origin, title): each quantity's error as
/// a fraction of its tolerance, one view per run. Above 1 the quantity fails.
pub const VERIFY_ERROR_VIEWS: [(&str, &str); 2] = [
    ("errors/driven", "Driven run: error / tolerance"),
    ("errors/free", "Free run: error / tolerance"),
];

/// Points on each drawn cam lobe's outline.
const LOBE_OUTLINE_POINTS: usize = 360;

/// The scene of an engine file: its cranktrain (needs `[masses]`), placed by its `[[cylinder]]`
/// table or, for an inline engine, `pitch` (m; default 1.2 bores) apart, and its valves and cam lobes when the file has all of
/// `[cams.intake]`, `[cams.exhaust]`, `[valves.intake]` and `[valves.exhaust]`. `needed_by`
/// names the command in errors.
pub fn scene(file: &EngineFile, pitch: Option<f64>, needed_by: &str) -> Result<Scene, String> {
    let train = file.cranktrain_with_pitch(needed_by, pitch)?;
    let has_valvetrain = file.intake_cam.is_some()
        && file.exhaust_cam.is_some()
        && file.intake_valves.is_some()
        && file.exhaust_valves.is_some();
    let (intake, exhaust) = if has_valvetrain {
        let valvetrain = crate::valvetrain::valvetrain(file, needed_by)?;
        let drawing = |set, cam: &Option<crate::engine_file::CamSection>| {
            let cam = cam.as_ref().expect("a valvetrain has both cams");
            ValveDrawing {
                set,
                lobe_profile: cam.shape.outline(LOBE_OUTLINE_POINTS),
                base_radius: cam.shape.base_radius(),
                follower: match cam.follower {
                    crate::engine_file::Follower::Flat => DrawnFollower::Flat,
                    crate::engine_file::Follower::Roller(r) => DrawnFollower::Roller(r),
                },
                counter_clockwise: cam.counter_clockwise,
            }
        };
        (
            Some(drawing(valvetrain.intake, &file.intake_cam)),
            Some(drawing(valvetrain.exhaust, &file.exhaust_cam)),
        )
    } else {
        (None, None)
    };
    Scene::new(train, intake, exhaust).map_err(|e| e.to_string())
}

/// The analytic poses of every cylinder at engine angle θ (rad).
fn analytic_poses(scene: &Scene, engine_angle: f64) -> Vec<CylinderPose> {
    (0..scene.train().engine().cylinder_count())
        .map(|i| scene.analytic_pose(i, engine_angle))
        .collect()
}

/// One recorded frame of a verification run.
#[derive(Debug, Clone)]
struct VerifyFrame {
    phase: Phase,
    time: f64,
    engine_angle: f64,
    analytic_engine_angle: f64,
    omega: f64,
    rapier: Vec<CylinderPose>,
    /// Largest error of each quantity since the previous frame.
    errors: Vec<(&'static str, f64)>,
}

/// Collects a verification run's frames for its recording: about `frames_per_revolution`
/// frames a revolution of each phase, from its first step to its last, each with the largest
/// error of every quantity over the steps since the previous frame (so a spike between
/// frames is not lost, nor one after the last). Only the last attempt is kept, the one the
/// report is of.
#[derive(Debug, Clone)]
pub struct VerifyRecorder {
    train: Cranktrain,
    frames_per_revolution: usize,
    per_revolution: usize,
    step: usize,
    pending: BTreeMap<&'static str, f64>,
    frames: Vec<VerifyFrame>,
    /// The phase's latest step where it was not kept as a frame: its last frame if the phase
    /// ends there (its errors those still pending).
    tail: Option<VerifyFrame>,
}

impl VerifyRecorder {
    /// A recorder for `train`'s verification, `frames_per_revolution` frames a revolution.
    pub fn new(train: Cranktrain, frames_per_revolution: usize) -> Self {
        VerifyRecorder {
            train,
            frames_per_revolution: frames_per_revolution.max(1),
            per_revolution: 0,
            step: 0,
            pending: BTreeMap::new(),
            frames: Vec::new(),
            tail: None,
        }
    }

    /// Frames kept so far (of the current attempt), the phase's latest step with them.
    pub fn frame_count(&self) -> usize {
        self.frames.len() + usize::from(self.tail.is_some())
    }

    /// The frames of the current attempt: those kept, and the latest step where it was not one
    /// with the errors since the last.
    fn all_frames(&self) -> impl Iterator<Item = VerifyFrame> + '_ {
        let tail = self.tail.clone().map(|mut t| {
            t.errors = self.pending.iter().map(|(&n, &e)| (n, e)).collect();
            t
        });
        self.frames.iter().cloned().chain(tail)
    }

    /// Takes one compared step (pass it as `verify_observed`'s observer).
    pub fn observe(&mut self, o: &Observation<'_>) {
        if o.per_revolution != self.per_revolution {
            // a refinement: a new attempt replaces the last
            self.per_revolution = o.per_revolution;
            self.frames.clear();
            self.pending.clear();
            self.tail = None;
            self.step = 0;
        }
        // a new phase (the free run after the driven): the last one's latest step closes it
        // with the errors since its last frame, and the new one's first step is a frame
        let last_phase = self.tail.as_ref().or(self.frames.last()).map(|f| f.phase);
        if last_phase.is_some_and(|p| p != o.phase) {
            if let Some(mut t) = self.tail.take() {
                t.errors = std::mem::take(&mut self.pending).into_iter().collect();
                self.frames.push(t);
            }
            self.step = 0;
        }
        for &(name, e) in o.errors {
            let slot = self.pending.entry(name).or_insert(0.0);
            if e.is_finite() {
                *slot = slot.max(e);
            } else {
                *slot = f64::NAN;
            }
        }
        let stride = (o.per_revolution / self.frames_per_revolution).max(1);
        let keep = self.step.is_multiple_of(stride);
        self.step += 1;
        let engine = self.train.engine();
        let m = engine.mechanism();
        let rapier = (0..engine.cylinder_count())
            .map(|i| CylinderPose {
                crank_angle: m.crank_angle(engine.cylinder_engine_angle(i, o.engine_angle)),
                pin_position: o.sample.pistons[i].position,
                rod_cg: (o.sample.rods[i].cg_x, o.sample.rods[i].cg_y),
                rod_angle: o.sample.rods[i].angle,
            })
            .collect();
        let mut frame = VerifyFrame {
            phase: o.phase,
            time: o.time,
            engine_angle: o.engine_angle,
            analytic_engine_angle: o.analytic_engine_angle,
            omega: o.sample.crank_speed,
            rapier,
            errors: vec![],
        };
        if keep {
            frame.errors = std::mem::take(&mut self.pending).into_iter().collect();
            self.frames.push(frame);
            self.tail = None;
        } else {
            self.tail = Some(frame);
        }
    }

    /// Logs the kept frames: the rapier bodies (`engine/rapier`), the analytic mechanism as a
    /// ghost at the same instant (`engine/analytic`), and the error of each quantity as a
    /// fraction of its tolerance, error / (scale · tolerance) from `report`
    /// (`errors/<phase>/<quantity>`, 1 is the limit). The free run follows the driven run on every timeline:
    /// `time`, `crank_angle` (rapier's engine angle in whole degrees, the free run's added to
    /// the driven run's last) and `frame` (the frame's number).
    pub fn log(
        &self,
        rec: &RecordingStream,
        scene: &Scene,
        report: &Report,
    ) -> Result<(), RecordError> {
        let limits: BTreeMap<&str, f64> = report
            .quantities
            .iter()
            .map(|q| (q.name.as_str(), q.scale * q.tolerance))
            .collect();
        log_scene_static(rec, scene, &RAPIER)?;
        scene.log_static(rec, &ANALYTIC_GHOST)?;
        let driven_end = self
            .all_frames()
            .filter(|f| f.phase == Phase::Driven)
            .map(|f| f.time)
            .fold(0.0, f64::max);
        let driven_angle = self
            .all_frames()
            .filter(|f| f.phase == Phase::Driven)
            .map(|f| f.engine_angle)
            .fold(0.0, f64::max);
        for (k, f) in self.all_frames().enumerate() {
            let (time, angle) = match f.phase {
                Phase::Driven => (f.time, f.engine_angle),
                Phase::Free => (driven_end + f.time, driven_angle + f.engine_angle),
            };
            set_step(rec, angle.to_degrees().round() as i64, time);
            rec.set_time_sequence("frame", k as i64);
            let ghost = analytic_poses(scene, f.analytic_engine_angle);
            for (i, (rapier, ghost)) in f.rapier.iter().zip(&ghost).enumerate() {
                scene.log_pose(rec, &RAPIER, i, rapier, f.engine_angle, f.omega)?;
                let ghost_angle = f.analytic_engine_angle;
                scene.log_pose(rec, &ANALYTIC_GHOST, i, ghost, ghost_angle, f.omega)?;
            }
            let phase = match f.phase {
                Phase::Driven => "driven",
                Phase::Free => "free",
            };
            for (name, e) in &f.errors {
                let Some(limit) = limits.get(name) else {
                    continue;
                };
                let path = format!("errors/{phase}/{name}");
                rec.log(path.as_str(), &rerun::Scalars::single(*e / limit))
                    .map_err(|e| RecordError::Rerun {
                        action: format!("log {path}"),
                        reason: e.to_string(),
                    })?;
            }
            log_mechanism_series(rec, scene, f.engine_angle, f.omega, 0.0)?;
        }
        rec.flush_blocking().map_err(|e| RecordError::Rerun {
            action: "flush the recording".into(),
            reason: e.to_string(),
        })
    }
}

/// The extra views of a simulation recording, as (origin, title).
pub const SIMULATION_VIEWS: [(&str, &str); 1] =
    [("plots/crankshaft", "Crankshaft ω (rad/s), α (rad/s²)")];

/// One step of a simulated run to record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulatedStep {
    /// Time (s).
    pub time: f64,
    /// Engine angle θ (rad), counting on over revolutions.
    pub engine_angle: f64,
    /// Crank speed ω (rad/s).
    pub omega: f64,
    /// Crank acceleration α (rad/s²).
    pub alpha: f64,
}

/// Sets one step's time and logs the cranktrain at engine angle θ (rad) with the mechanism's
/// curves at ω (rad/s) and α (rad/s²).
fn log_engine_at(
    rec: &RecordingStream,
    scene: &Scene,
    time: f64,
    engine_angle: f64,
    omega: f64,
    alpha: f64,
) -> Result<(), RecordError> {
    set_step(rec, engine_angle.to_degrees().round() as i64, time);
    for i in 0..scene.train().engine().cylinder_count() {
        let pose = scene.analytic_pose(i, engine_angle);
        scene.log_pose(rec, &ENGINE, i, &pose, engine_angle, omega)?;
    }
    log_mechanism_series(rec, scene, engine_angle, omega, alpha)
}

/// Logs a simulated run: the engine drawn at every step's angle, the mechanism's curves at the
/// step's ω and α, and the run's `plots/crankshaft/{omega_rad_s,alpha_rad_s2}`. The
/// `crank_angle` timeline is the step's engine angle rounded to whole degrees (steps closer
/// than a degree share a value, the later one shown), `time` the simulated time.
pub fn log_simulation(
    rec: &RecordingStream,
    scene: &Scene,
    steps: &[SimulatedStep],
) -> Result<(), RecordError> {
    log_scene_static(rec, scene, &ENGINE)?;
    for s in steps {
        log_engine_at(rec, scene, s.time, s.engine_angle, s.omega, s.alpha)?;
        for (path, v) in [
            ("plots/crankshaft/omega_rad_s", s.omega),
            ("plots/crankshaft/alpha_rad_s2", s.alpha),
        ] {
            rec.log(path, &rerun::Scalars::single(v))
                .map_err(|e| RecordError::Rerun {
                    action: format!("log {path}"),
                    reason: e.to_string(),
                })?;
        }
    }
    rec.flush_blocking().map_err(|e| RecordError::Rerun {
        action: "flush the recording".into(),
        reason: e.to_string(),
    })
}

/// The extra views of an engine-run recording (`vengine transient --rrd`), as (origin, title).
pub const ENGINE_RUN_VIEWS: [(&str, &str); 4] = [
    ("plots/cylinder_pressure_bar", "Cylinder pressure (bar)"),
    (
        "plots/manifold_pressure_bar",
        "MAP (bar): cycle and mean-value models",
    ),
    ("plots/crankshaft_torque_nm", "Crankshaft torques (N·m)"),
    (
        "plots/speed_rpm",
        "Speed (rev/min): cycle and mean-value models",
    ),
];

/// One recorded step of a run of the cycle-by-cycle engine beside the mean-value model.
#[derive(Debug, Clone, PartialEq)]
pub struct EngineRunStep {
    /// Time (s).
    pub time: f64,
    /// Engine angle θ (rad), counting on over revolutions.
    pub engine_angle: f64,
    /// Crank speed ω (rad/s).
    pub omega: f64,
    /// Crank acceleration α (rad/s²).
    pub alpha: f64,
    /// Each cylinder's pressure (Pa).
    pub pressures: Vec<f64>,
    /// The cycle model's manifold pressure (Pa).
    pub manifold_pressure: f64,
    /// The mean-value model's (Pa).
    pub mean_value_manifold_pressure: f64,
    /// The cylinders' gas torque on the crankshaft (N·m).
    pub gas_torque: f64,
    /// The mean-value model's torque (N·m).
    pub mean_value_torque: f64,
    /// The load's torque on the crankshaft (N·m; NaN at a held speed, not logged).
    pub load_torque: f64,
    /// The mean-value model's speed (rev/min).
    pub mean_value_speed_rpm: f64,
    /// The exhaust manifold volume's pressure (Pa; NaN at a fixed exhaust, not logged).
    pub exhaust_pressure: f64,
    /// The reduced engine's manifold pressure (Pa), gas torque (N·m) and speed (rev/min) at
    /// the same step of the cycle (`transient --traced`; NaN without it, not logged).
    pub reduced: [f64; 3],
}

/// Logs a run of the engine: the cranktrain drawn at every step's angle with its curves (the
/// inertia torque at the step's ω and α), and under [`ENGINE_RUN_VIEWS`] the cylinders'
/// pressures (with an exhaust volume's, what they blow down into), both models' MAP, the gas,
/// dynamometer and mean-value torques, and both speeds, with the reduced engine's MAP, gas
/// torque and speed beside them where the run has it. The timelines as in
/// [`log_simulation`].
pub fn log_engine_run(
    rec: &RecordingStream,
    scene: &Scene,
    steps: &[EngineRunStep],
) -> Result<(), RecordError> {
    log_scene_static(rec, scene, &ENGINE)?;
    let n = scene.train().engine().cylinder_count();
    let named = |path: &str, name: &str| {
        rec.log_static(path, &rerun::SeriesLines::new().with_names([name]))
            .map_err(|e| RecordError::Rerun {
                action: format!("log {path}"),
                reason: e.to_string(),
            })
    };
    for i in 1..=n {
        named(
            &format!("plots/cylinder_pressure_bar/cylinder_{i}"),
            &format!("cylinder {i}"),
        )?;
    }
    for (path, name) in [
        ("plots/manifold_pressure_bar/cycle_model", "cycle model"),
        ("plots/manifold_pressure_bar/mean_value", "mean-value model"),
        ("plots/crankshaft_torque_nm/gas", "gas"),
        ("plots/crankshaft_torque_nm/dynamometer", "dynamometer"),
        ("plots/crankshaft_torque_nm/mean_value", "mean-value model"),
        ("plots/speed_rpm/cycle_model", "cycle model"),
        ("plots/speed_rpm/mean_value", "mean-value model"),
    ] {
        named(path, name)?;
    }
    if steps.iter().any(|s| !s.exhaust_pressure.is_nan()) {
        named("plots/cylinder_pressure_bar/exhaust", "exhaust volume")?;
    }
    let reduced = [
        ("plots/manifold_pressure_bar/reduced", 1e-5),
        ("plots/crankshaft_torque_nm/reduced_gas", 1.0),
        ("plots/speed_rpm/reduced", 1.0),
    ];
    if steps.iter().any(|s| !s.reduced[0].is_nan()) {
        for (path, name) in reduced.iter().map(|r| r.0).zip([
            "reduced engine",
            "reduced engine's gas",
            "reduced engine",
        ]) {
            named(path, name)?;
        }
    }
    let log = |path: String, v: f64| {
        rec.log(path.as_str(), &rerun::Scalars::single(v))
            .map_err(|e| RecordError::Rerun {
                action: format!("log {path}"),
                reason: e.to_string(),
            })
    };
    let to_rpm = 30.0 / std::f64::consts::PI;
    for s in steps {
        log_engine_at(rec, scene, s.time, s.engine_angle, s.omega, s.alpha)?;
        for (i, p) in s.pressures.iter().enumerate() {
            log(
                format!("plots/cylinder_pressure_bar/cylinder_{}", i + 1),
                p * 1e-5,
            )?;
        }
        let mut series = vec![
            (
                "plots/manifold_pressure_bar/cycle_model",
                s.manifold_pressure * 1e-5,
            ),
            (
                "plots/manifold_pressure_bar/mean_value",
                s.mean_value_manifold_pressure * 1e-5,
            ),
            ("plots/crankshaft_torque_nm/gas", s.gas_torque),
            ("plots/crankshaft_torque_nm/mean_value", s.mean_value_torque),
            ("plots/speed_rpm/cycle_model", s.omega * to_rpm),
            ("plots/speed_rpm/mean_value", s.mean_value_speed_rpm),
        ];
        if !s.load_torque.is_nan() {
            series.push(("plots/crankshaft_torque_nm/dynamometer", s.load_torque));
        }
        if !s.exhaust_pressure.is_nan() {
            series.push((
                "plots/cylinder_pressure_bar/exhaust",
                s.exhaust_pressure * 1e-5,
            ));
        }
        for ((path, scale), v) in reduced.iter().zip(s.reduced) {
            if !v.is_nan() {
                series.push((path, v * scale));
            }
        }
        for (path, v) in series {
            log(path.to_string(), v)?;
        }
    }
    rec.flush_blocking().map_err(|e| RecordError::Rerun {
        action: "flush the recording".into(),
        reason: e.to_string(),
    })
}
