//! The cranktrain drawn to the engine's dimensions: static bodies logged once, a transform per
//! body per step.
//!
//! Frame (as the analytic crate's): origin at the crank centre of each cylinder, y along the
//! cylinder axis towards the head, x across it, z along the crankshaft. The crank pin is at
//! (K·sin ψ, K·cos ψ), the piston pin on the line x = −O_t, the bore centred on x = −O_c. A
//! rotation by a clockwise-positive angle a (as ψ and the rod angle τ are) is a rotation about
//! +z by −a; the viewer looks down −z, so the crank turns clockwise as in the thesis' figures.

use crate::error::RecordError;
use crate::rerun::{
    Boxes3D, Capsules3D, Color, Cylinders3D, FillMode, LineStrips3D, RecordingStream,
    RotationAxisAngle, Transform3D,
};
use vengine_analytic::{Cranktrain, CylinderState, ValveSet};

/// Where one cylinder's moving bodies are: enough to place the crank, the rod and the piston.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderPose {
    /// Crank arm angle ψ from the cylinder axis, clockwise positive (rad).
    pub crank_angle: f64,
    /// Piston-pin distance from the crank centre along the cylinder axis, x_pin (m).
    pub pin_position: f64,
    /// Rod centre of mass (x, y) in the cylinder's frame (m).
    pub rod_cg: (f64, f64),
    /// Rod angle τ from the cylinder axis, clockwise positive (rad).
    pub rod_angle: f64,
}

impl From<&CylinderState> for CylinderPose {
    fn from(s: &CylinderState) -> Self {
        CylinderPose {
            crank_angle: s.crank_angle,
            pin_position: s.pin_position,
            rod_cg: (s.rod_cg_x, s.rod_cg_y),
            rod_angle: s.rod_angle,
        }
    }
}

/// The frames of one cylinder's moving bodies in the cylinder's frame: each body's static
/// geometry (logged once by [`Scene::log_static`]) is drawn in its frame.
///
/// - crank: rotated clockwise by `crank_rotation` about the crank centre; its pin is at local
///   (0, K);
/// - rod: origin at `rod_origin`, rotated clockwise by `rod_rotation`; the big end is at local
///   (0, −L_c), the small end at (0, L − L_c);
/// - piston: origin at `piston_origin` (on the cylinder axis, at the pin's height); its pin is
///   at local (−O_p, 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyFrames {
    /// Crank rotation, clockwise (rad).
    pub crank_rotation: f64,
    /// Rod frame origin (m).
    pub rod_origin: (f64, f64),
    /// Rod rotation, clockwise (rad).
    pub rod_rotation: f64,
    /// Piston frame origin (m).
    pub piston_origin: (f64, f64),
}

impl BodyFrames {
    /// Maps local point `p` of a body rotated clockwise by `rotation` with origin `origin`
    /// into the cylinder's frame.
    pub fn place(origin: (f64, f64), rotation: f64, p: (f64, f64)) -> (f64, f64) {
        let (s, c) = rotation.sin_cos();
        // clockwise rotation: (x, y) → (x·cos a + y·sin a, −x·sin a + y·cos a)
        (origin.0 + p.0 * c + p.1 * s, origin.1 - p.0 * s + p.1 * c)
    }
}

/// How a drawing of the mechanism looks: its entity root and its colours.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Style {
    /// Entity path the drawing lives under ("engine", "engine/analytic", …).
    pub root: &'static str,
    /// Colour of the moving bodies, `None` for each body's own colour.
    pub tint: Option<[u8; 4]>,
    /// Whether to draw the bore, axis and offset line (only once when two drawings overlay).
    pub frame: bool,
}

/// The rapier bodies of a verification run, in their own colours.
pub const RAPIER: Style = Style {
    root: "engine/rapier",
    tint: None,
    frame: true,
};

/// The analytic mechanism overlaid on the rapier bodies, as a translucent green ghost.
pub const ANALYTIC_GHOST: Style = Style {
    root: "engine/analytic",
    tint: Some([40, 220, 120, 90]),
    frame: false,
};

/// The engine on its own (`vengine animate`, `vengine simulate --rrd`).
pub const ENGINE: Style = Style {
    root: "engine",
    tint: None,
    frame: true,
};

/// The follower a lobe drives, as drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DrawnFollower {
    /// A flat-faced (bucket) tappet, its face the base circle's width.
    Flat,
    /// A roller of this radius (m) in its carrier.
    Roller(f64),
}

/// Where a valve set's moving parts are drawn at one moment, in the cylinder's frame (m,
/// rad): see [`Scene::valve_pose`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValvePose {
    /// Across the bore (x) of the valve, follower and cam centre.
    pub x: f64,
    /// The valve head's face (y): the head's height less the valve lift.
    pub valve: f64,
    /// The follower's bottom (y), over the valve stem's end: it moves with the follower lift.
    pub follower: f64,
    /// The follower's contact reference (y): the flat face, or the roller's centre.
    pub contact: f64,
    /// The cam's centre (y).
    pub cam_centre: f64,
    /// The lobe's turn, clockwise on screen ([`ValveDrawing::drawn_cam_turn`]).
    pub cam_turn: f64,
}

/// One valve set to draw: its lift law and its lobe's profile.
#[derive(Debug, Clone)]
pub struct ValveDrawing {
    /// The valve set (lift against cycle angle, rocker ratio, phasing, valve).
    pub set: ValveSet,
    /// The lobe's polar profile: (cam angle (rad), radius (m)), the nose at angle 0.
    pub lobe_profile: Vec<(f64, f64)>,
    /// The base circle's radius (m), which the follower lift is measured from.
    pub base_radius: f64,
    /// The follower, as its lift was solved.
    pub follower: DrawnFollower,
    /// The cam's sense of rotation seen from the follower, as its lift was solved: drawn
    /// with the follower below the cam, that frame mirrored, counter-clockwise turns clockwise
    /// on screen.
    pub counter_clockwise: bool,
}

impl ValveDrawing {
    /// How far the lobe is drawn turned clockwise on screen (rad) at a cylinder's cycle angle
    /// and the engine speed (rad/s): the cam angle (cycle angle − peak angle + phasing)/2, the
    /// nose on the follower at peak lift (Eq. 5.8). The lift was solved with the follower above
    /// the cam; it is drawn below, that frame mirrored, so a counter-clockwise cam turns
    /// clockwise on screen and a clockwise one the other way.
    pub fn drawn_cam_turn(&self, cycle_angle: f64, speed: f64) -> f64 {
        let cam = 0.5 * (cycle_angle - self.set.peak_angle + self.set.phasing.at(speed));
        if self.counter_clockwise {
            cam
        } else {
            -cam
        }
    }
}

/// Everything needed to draw an engine's cranktrain.
#[derive(Debug, Clone)]
pub struct Scene {
    train: Cranktrain,
    intake: Option<ValveDrawing>,
    exhaust: Option<ValveDrawing>,
    dims: Dimensions,
}

/// Drawing sizes derived from the geometry (m). The piston's crown height and skirt, the pin
/// and journal radii and the web thickness are not engine data; they are proportions of the
/// bore and crank radius, chosen to look like an engine, and do not enter any computation.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Dimensions {
    crank_pin_radius: f64,
    web_thickness: f64,
    rod_radius: f64,
    piston_crown: f64,
    piston_skirt: f64,
    piston_radius: f64,
    wrist_pin_radius: f64,
    head: f64,
    liner_bottom: f64,
}

fn rgba(c: [u8; 4]) -> Color {
    Color::from_unmultiplied_rgba(c[0], c[1], c[2], c[3])
}

fn p3(x: f64, y: f64, z: f64) -> [f32; 3] {
    [x as f32, y as f32, z as f32]
}

/// Rotation about +z by the clockwise-positive angle `clockwise` (rad).
fn clockwise(clockwise: f64) -> RotationAxisAngle {
    RotationAxisAngle::new(
        [0.0, 0.0, 1.0],
        crate::rerun::Angle::from_radians(-clockwise as f32),
    )
}

/// A body's rotation taking its local +z (where Rerun puts a capsule's and a cylinder's axis)
/// onto +y.
fn z_to_y() -> RotationAxisAngle {
    RotationAxisAngle::new(
        [1.0, 0.0, 0.0],
        crate::rerun::Angle::from_radians(-std::f32::consts::FRAC_PI_2),
    )
}

/// The follower's body height (m) under a valve of head diameter `head_diameter` (m): the
/// bucket's height, or the roller's centre above its carrier's foot.
fn follower_body(head_diameter: f64) -> f64 {
    0.5 * head_diameter
}

const CRANK: [u8; 4] = [150, 150, 165, 255];
const ROD: [u8; 4] = [70, 110, 200, 255];
const PISTON: [u8; 4] = [205, 125, 60, 255];
const BORE: [u8; 4] = [110, 110, 110, 255];
const AXIS: [u8; 4] = [170, 170, 170, 160];
const OFFSET: [u8; 4] = [235, 160, 0, 255];
const INTAKE: [u8; 4] = [60, 160, 230, 255];
const EXHAUST: [u8; 4] = [220, 70, 60, 255];

impl Scene {
    /// A scene of `train`, each cylinder drawn where the engine places it (its bank angle and
    /// its position along the crankshaft, [`vengine_analytic::Placement`]), and the valve sets
    /// to draw, if any.
    pub fn new(
        train: Cranktrain,
        intake: Option<ValveDrawing>,
        exhaust: Option<ValveDrawing>,
    ) -> Result<Self, RecordError> {
        for (name, v) in [("intake", &intake), ("exhaust", &exhaust)] {
            if let Some(v) = v {
                if v.lobe_profile.len() < 3
                    || v.lobe_profile
                        .iter()
                        .any(|&(a, r)| !(a.is_finite() && r.is_finite() && r > 0.0))
                {
                    return Err(RecordError::Scene {
                        reason: format!(
                            "the {name} lobe profile needs at least 3 points of positive radius"
                        ),
                    });
                }
                let roller = match v.follower {
                    DrawnFollower::Flat => 1.0,
                    DrawnFollower::Roller(r) => r,
                };
                let positive = |x: f64| x.is_finite() && x > 0.0;
                if !(positive(v.base_radius) && positive(roller)) {
                    return Err(RecordError::Scene {
                        reason: format!(
                            "the {name} lobe's base radius and roller radius must be positive"
                        ),
                    });
                }
            }
        }
        let m = train.engine().mechanism();
        let g = *m.geometry();
        let bore = g.bore;
        let k = g.crank_radius;
        let piston_crown = 0.3 * bore;
        let piston_skirt = 0.35 * bore;
        let head = m.pin_position_tdc() + piston_crown + m.chamber_height();
        let dims = Dimensions {
            crank_pin_radius: (0.3 * k).min(0.12 * bore),
            web_thickness: 0.12 * bore,
            rod_radius: 0.05 * bore,
            piston_crown,
            piston_skirt,
            piston_radius: 0.49 * bore,
            wrist_pin_radius: 0.1 * bore,
            head,
            liner_bottom: m.pin_position_bdc() - piston_skirt - 0.05 * bore,
        };
        Ok(Scene {
            train,
            intake,
            exhaust,
            dims,
        })
    }

    /// The cranktrain drawn.
    pub fn train(&self) -> &Cranktrain {
        &self.train
    }

    /// The valve sets drawn, intake and exhaust.
    pub fn valves(&self) -> (Option<&ValveDrawing>, Option<&ValveDrawing>) {
        (self.intake.as_ref(), self.exhaust.as_ref())
    }

    /// Position of cylinder `index` (0-based) along the crankshaft (m).
    pub fn cylinder_z(&self, index: usize) -> f64 {
        self.train.engine().placements()[index].axial_position
    }

    /// Bank angle of cylinder `index` (0-based) (rad, clockwise from the engine's +y).
    pub fn cylinder_bank(&self, index: usize) -> f64 {
        self.train.engine().placements()[index].bank_angle
    }

    /// The analytic pose of cylinder `index` at engine angle θ (rad).
    pub fn analytic_pose(&self, index: usize, engine_angle: f64) -> CylinderPose {
        let s = self
            .train
            .engine()
            .evaluate_cylinder(index, engine_angle, 1.0, 0.0);
        CylinderPose::from(&s)
    }

    fn cylinder_path(style: &Style, index: usize) -> String {
        format!("{}/cylinder_{}", style.root, index + 1)
    }

    /// Logs the static parts (bodies in their own frames, bore, axis, offset line, each
    /// cylinder's place on the crankshaft) under `style.root`.
    pub fn log_static(&self, rec: &RecordingStream, style: &Style) -> Result<(), RecordError> {
        let g = *self.train.engine().mechanism().geometry();
        let m = self.train.engine().mechanism();
        let d = &self.dims;
        let tint = |own: [u8; 4]| rgba(style.tint.unwrap_or(own));
        let fill = FillMode::Solid;
        for i in 0..self.train.engine().cylinder_count() {
            let path = Self::cylinder_path(style, i);
            let log = |sub: &str, what: &dyn crate::rerun::AsComponents| {
                rec.log_static(format!("{path}/{sub}"), what)
                    .map_err(|e| RecordError::rerun(format!("log {path}/{sub}"), e))
            };
            // the cylinder's own frame: along the crankshaft, turned by its bank angle
            rec.log_static(
                path.clone(),
                &Transform3D::from_translation_rotation(
                    p3(0.0, 0.0, self.cylinder_z(i)),
                    clockwise(self.cylinder_bank(i)),
                ),
            )
            .map_err(|e| RecordError::rerun(format!("log {path}"), e))?;
            if style.frame {
                let wall = -g.crank_offset;
                let r = 0.5 * g.bore;
                log(
                    "bore",
                    &LineStrips3D::new([
                        vec![
                            p3(wall - r, d.liner_bottom, 0.0),
                            p3(wall - r, d.head, 0.0),
                            p3(wall + r, d.head, 0.0),
                            p3(wall + r, d.liner_bottom, 0.0),
                        ],
                        vec![
                            p3(0.0, -g.crank_radius - 0.05 * g.bore, 0.0),
                            p3(0.0, g.crank_radius + 0.05 * g.bore, 0.0),
                        ],
                    ])
                    .with_colors([rgba(BORE)])
                    .with_radii([(0.004 * g.bore) as f32]),
                )?;
                log(
                    "axis",
                    &LineStrips3D::new([vec![
                        p3(wall, -g.crank_radius, 0.0),
                        p3(wall, d.head, 0.0),
                    ]])
                    .with_colors([rgba(AXIS)])
                    .with_radii([(0.002 * g.bore) as f32]),
                )?;
                let pin_line = -m.total_offset();
                log(
                    "offset_line",
                    &LineStrips3D::new([vec![
                        p3(pin_line, m.pin_position_bdc() - 0.1 * g.bore, 0.0),
                        p3(pin_line, m.pin_position_tdc() + 0.1 * g.bore, 0.0),
                    ]])
                    .with_colors([rgba(OFFSET)])
                    .with_radii([(0.003 * g.bore) as f32]),
                )?;
            }
            // crank: journal, web to the pin, and the pin, in the crank's frame (pin on +y)
            let k = g.crank_radius;
            let w = 2.4 * d.crank_pin_radius;
            log(
                "crank/web",
                &Boxes3D::from_centers_and_half_sizes(
                    [p3(0.0, 0.5 * k, -0.5 * d.web_thickness - 0.2 * g.bore)],
                    [p3(0.5 * w, 0.5 * k + 0.5 * w, 0.5 * d.web_thickness)],
                )
                .with_colors([tint(CRANK)])
                .with_fill_mode(fill),
            )?;
            log(
                "crank/pin",
                &Cylinders3D::from_lengths_and_radii(
                    [(0.4 * g.bore) as f32],
                    [d.crank_pin_radius as f32],
                )
                .with_centers([p3(0.0, k, 0.0)])
                .with_colors([tint(CRANK)]),
            )?;
            log(
                "crank/journal",
                &Cylinders3D::from_lengths_and_radii(
                    [(0.25 * g.bore) as f32],
                    [(1.1 * d.crank_pin_radius) as f32],
                )
                .with_centers([p3(0.0, 0.0, -0.2 * g.bore - d.web_thickness)])
                .with_colors([tint(CRANK)]),
            )?;
            // rod: in its own frame, the centre of mass at the origin, +y towards the small end
            let lc = g.rod_cg_from_big_end;
            log(
                "rod/body",
                &Capsules3D::from_lengths_and_radii([g.rod_length as f32], [d.rod_radius as f32])
                    .with_translations([p3(0.0, -lc, 0.0)])
                    .with_rotation_axis_angles([z_to_y()])
                    .with_colors([tint(ROD)]),
            )?;
            // piston: in its own frame, on the cylinder axis at the pin's height
            log(
                "piston/body",
                &Cylinders3D::from_lengths_and_radii(
                    [(d.piston_crown + d.piston_skirt) as f32],
                    [d.piston_radius as f32],
                )
                .with_centers([p3(0.0, 0.5 * (d.piston_crown - d.piston_skirt), 0.0)])
                .with_rotation_axis_angles([z_to_y()])
                .with_colors([tint(PISTON)]),
            )?;
            log(
                "piston/pin",
                &Cylinders3D::from_lengths_and_radii(
                    [(0.8 * g.bore) as f32],
                    [d.wrist_pin_radius as f32],
                )
                .with_centers([p3(-g.pin_offset, 0.0, 0.0)])
                .with_colors([tint(CRANK)]),
            )?;
            for (name, valve, colour) in [
                ("intake", &self.intake, INTAKE),
                ("exhaust", &self.exhaust, EXHAUST),
            ] {
                let Some(v) = valve else { continue };
                let gv = v.set.valve.geometry();
                let stem = 2.5 * gv.head_diameter;
                log(
                    &format!("{name}_valve/head"),
                    &Cylinders3D::from_lengths_and_radii(
                        [(0.08 * gv.head_diameter) as f32],
                        [(0.5 * gv.head_diameter) as f32],
                    )
                    .with_rotation_axis_angles([z_to_y()])
                    .with_colors([tint(colour)]),
                )?;
                log(
                    &format!("{name}_valve/stem"),
                    &Cylinders3D::from_lengths_and_radii(
                        [stem as f32],
                        [(0.5 * gv.stem_diameter) as f32],
                    )
                    .with_centers([p3(0.0, 0.5 * stem, 0.0)])
                    .with_rotation_axis_angles([z_to_y()])
                    .with_colors([tint(colour)]),
                )?;
                // lobe outline, nose at cam angle 0 pointing down at the follower
                let outline: Vec<[f32; 3]> = v
                    .lobe_profile
                    .iter()
                    .chain(v.lobe_profile.first())
                    .map(|&(a, r)| p3(r * a.sin(), -r * a.cos(), 0.0))
                    .collect();
                log(
                    &format!("{name}_cam/lobe"),
                    &LineStrips3D::new([outline])
                        .with_colors([tint(colour)])
                        .with_radii([(0.004 * g.bore) as f32]),
                )?;
                // the follower, its bottom at its frame's origin
                let body = follower_body(gv.head_diameter);
                match v.follower {
                    DrawnFollower::Flat => log(
                        &format!("{name}_follower/bucket"),
                        &Cylinders3D::from_lengths_and_radii([body as f32], [v.base_radius as f32])
                            .with_centers([p3(0.0, 0.5 * body, 0.0)])
                            .with_rotation_axis_angles([z_to_y()])
                            .with_colors([tint(CRANK)]),
                    )?,
                    DrawnFollower::Roller(r) => {
                        log(
                            &format!("{name}_follower/carrier"),
                            &Boxes3D::from_centers_and_sizes(
                                [p3(0.0, 0.5 * body, 0.0)],
                                [p3(0.6 * gv.head_diameter, body, 0.3 * gv.head_diameter)],
                            )
                            .with_colors([tint(CRANK)]),
                        )?;
                        log(
                            &format!("{name}_follower/roller"),
                            &Cylinders3D::from_lengths_and_radii(
                                [(0.25 * gv.head_diameter) as f32],
                                [r as f32],
                            )
                            .with_centers([p3(0.0, body, 0.0)])
                            .with_colors([tint(CRANK)]),
                        )?;
                    }
                }
            }
        }
        Ok(())
    }

    /// Where a valve set's parts are drawn at a cylinder's cycle angle (rad) and the engine
    /// speed ω (rad/s). The valve, a stem 2.5 head diameters long, sits a quarter bore off the
    /// axis (intake to −x, exhaust to +x) and drops by the valve lift; the follower sits on the
    /// stem's end, the clearance above it, and drops by the follower lift; the cam's centre is
    /// the base radius (and a roller's radius) above the follower's contact at rest. So the
    /// lobe touches the follower at every angle, and with a rocker ratio of 1 the follower
    /// meets the stem once the clearance is taken up (a ratio other than 1 would need the
    /// rocker, which is not drawn).
    pub fn valve_pose(&self, exhaust: bool, v: &ValveDrawing, cycle: f64, omega: f64) -> ValvePose {
        let g = self.train.engine().mechanism().geometry();
        let side = if exhaust { 1.0 } else { -1.0 };
        let head_diameter = v.set.valve.geometry().head_diameter;
        let stem_end = self.dims.head + 2.5 * head_diameter;
        let follower = stem_end + v.set.clearance - v.set.follower_lift(cycle, omega);
        let contact = follower + follower_body(head_diameter);
        let above = match v.follower {
            DrawnFollower::Flat => v.base_radius,
            DrawnFollower::Roller(r) => v.base_radius + r,
        };
        let at_rest = stem_end + v.set.clearance + follower_body(head_diameter);
        ValvePose {
            x: -g.crank_offset + side * 0.25 * g.bore,
            valve: self.dims.head - v.set.lift(cycle, omega),
            follower,
            contact,
            cam_centre: at_rest + above,
            cam_turn: v.drawn_cam_turn(cycle, omega),
        }
    }

    /// Where the moving bodies' frames are for `pose`, in the cylinder's frame (m, rad).
    pub fn body_frames(&self, pose: &CylinderPose) -> BodyFrames {
        let g = self.train.engine().mechanism().geometry();
        BodyFrames {
            crank_rotation: pose.crank_angle,
            rod_origin: pose.rod_cg,
            rod_rotation: pose.rod_angle,
            piston_origin: (-g.crank_offset, pose.pin_position),
        }
    }

    /// Logs cylinder `index`'s moving bodies at `pose`, under `style.root`, at the recording's
    /// current time. With valves drawn, also their lift and the cams' rotation at engine angle
    /// θ (rad) and speed ω (rad/s).
    pub fn log_pose(
        &self,
        rec: &RecordingStream,
        style: &Style,
        index: usize,
        pose: &CylinderPose,
        engine_angle: f64,
        omega: f64,
    ) -> Result<(), RecordError> {
        let f = self.body_frames(pose);
        let path = Self::cylinder_path(style, index);
        let log = |sub: &str, t: Transform3D| {
            rec.log(format!("{path}/{sub}"), &t)
                .map_err(|e| RecordError::rerun(format!("log {path}/{sub}"), e))
        };
        log(
            "crank",
            Transform3D::from_rotation(clockwise(f.crank_rotation)),
        )?;
        log(
            "rod",
            Transform3D::from_translation_rotation(
                p3(f.rod_origin.0, f.rod_origin.1, 0.0),
                clockwise(f.rod_rotation),
            ),
        )?;
        log(
            "piston",
            Transform3D::from_translation(p3(f.piston_origin.0, f.piston_origin.1, 0.0)),
        )?;
        let cycle = self
            .train
            .engine()
            .cylinder_cycle_angle(index, engine_angle);
        for (name, valve, exhaust) in [
            ("intake", &self.intake, false),
            ("exhaust", &self.exhaust, true),
        ] {
            let Some(v) = valve else { continue };
            let at = self.valve_pose(exhaust, v, cycle, omega);
            log(
                &format!("{name}_valve"),
                Transform3D::from_translation(p3(at.x, at.valve, 0.0)),
            )?;
            log(
                &format!("{name}_follower"),
                Transform3D::from_translation(p3(at.x, at.follower, 0.0)),
            )?;
            log(
                &format!("{name}_cam"),
                Transform3D::from_translation_rotation(
                    p3(at.x, at.cam_centre, 0.0),
                    clockwise(at.cam_turn),
                ),
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use vengine_analytic::{CrankGeometry, Engine, MassProperties, Mechanism, Strokes};

    /// A four-cylinder 1-3-4-2 scene of 27 mm crank radius and 72 mm bore with these offsets
    /// and rod length (m), without valves.
    pub(crate) fn scene(crank_offset: f64, pin_offset: f64, rod_length: f64) -> Scene {
        let g = CrankGeometry {
            crank_radius: 0.027,
            rod_length,
            crank_offset,
            pin_offset,
            bore: 0.072,
            compression_ratio: 10.0,
            rod_cg_from_big_end: 0.04,
        };
        let engine =
            Engine::from_firing_order(Mechanism::new(g).unwrap(), Strokes::Four, &[1, 3, 4, 2])
                .unwrap();
        let masses = MassProperties {
            piston_mass: 0.3,
            rod_mass: 0.4,
            rod_inertia: 1.5e-3,
            crankshaft_inertia: 0.08,
        };
        Scene::new(Cranktrain::new(engine, masses).unwrap(), None, None).unwrap()
    }

    /// An asymmetric lobe (opening over 1.4 rad, closing over 0.9, 9 mm on a 35 mm base
    /// circle) as 720 outline points, and its base radius (m).
    fn asymmetric_lobe() -> (Vec<(f64, f64)>, f64) {
        let lobe = vengine_analytic::CamLobe {
            base_diameter: 0.035,
            max_lift: 0.009,
            opening_duration: 1.4,
            closing_duration: 0.9,
            nose_dwell: 0.0,
            smoothing: 2.0,
        }
        .validated()
        .unwrap();
        (lobe.profile(720), 0.0175)
    }

    /// A set of one 30 mm valve on the follower lift `curve` over the 720° cycle (its sample
    /// 0 at 470°), with `clearance` (m) and a constant `phasing` (crank rad), rocker ratio 1.
    fn valve_set(curve: Vec<f64>, clearance: f64, phasing: f64) -> ValveSet {
        use vengine_analytic::{LiftCurve, RpmMap, Valve, ValveAreaModel, ValveGeometry};
        ValveSet {
            curve: LiftCurve::new(curve, 4.0 * std::f64::consts::PI).unwrap(),
            peak_angle: 470f64.to_radians(),
            clearance,
            rocker_ratio: RpmMap::constant(1.0),
            phasing: RpmMap::constant(phasing),
            valve: Valve::new(ValveGeometry {
                head_diameter: 0.03,
                inner_seat_diameter: 0.026,
                stem_diameter: 0.006,
                seat_angle: 45f64.to_radians(),
            })
            .unwrap(),
            count: 1,
            model: ValveAreaModel::Restriction,
            discharge: None,
        }
    }

    /// A base or roller radius that is not positive is refused, naming the lobe.
    #[test]
    fn a_follower_without_size_is_refused() {
        let train = scene(0.0, 0.0, 0.13).train().clone();
        let drawing = |base_radius, follower| ValveDrawing {
            set: valve_set(vec![0.0; 8], 0.0, 0.0),
            lobe_profile: vec![(0.0, 0.02), (2.0, 0.02), (4.0, 0.02)],
            base_radius,
            follower,
            counter_clockwise: true,
        };
        for (base, follower) in [
            (0.0, DrawnFollower::Flat),
            (f64::NAN, DrawnFollower::Flat),
            (0.02, DrawnFollower::Roller(0.0)),
            (0.02, DrawnFollower::Roller(f64::INFINITY)),
        ] {
            let e = Scene::new(train.clone(), None, Some(drawing(base, follower)))
                .err()
                .unwrap_or_else(|| panic!("{base} {follower:?} accepted"))
                .to_string();
            assert!(
                e.contains("the exhaust lobe's base radius and roller radius"),
                "{e}"
            );
        }
        assert!(Scene::new(
            train,
            Some(drawing(0.02, DrawnFollower::Roller(0.01))),
            None
        )
        .is_ok());
    }

    /// The drawn follower touches the drawn lobe, at every angle, either way round, for a flat
    /// face and a roller whose lifts parry solved: the lobe's outline placed as logged (about
    /// the cam centre, turned clockwise by the cam turn), its lowest point is the flat face;
    /// its nearest point to the roller's centre (over its edges, a construction of the
    /// test's own) is the roller's radius away. And the follower meets the valve stem's end
    /// once the clearance is taken up (rocker ratio 1), never below it. To 1e-15 m: the drawing
    /// places the same polygon parry solved on (measured 2026-12-24: 5.6e-17 m flat, 9.0e-17 m
    /// roller).
    #[test]
    fn the_drawn_follower_touches_the_drawn_lobe() {
        use std::f64::consts::PI;
        use vengine_multibody::cam::{FlatFollowerSolver, RollerFollowerSolver};
        let (outline, base) = asymmetric_lobe();
        let samples = 1440;
        let step = 4.0 * PI / samples as f64;
        for follower in [DrawnFollower::Flat, DrawnFollower::Roller(0.012)] {
            for ccw in [true, false] {
                let contact: Box<dyn Fn(f64) -> f64> = match follower {
                    DrawnFollower::Flat => {
                        let s = FlatFollowerSolver::new(&outline, base, ccw).unwrap();
                        Box::new(move |phi| s.contact(phi).lift)
                    }
                    DrawnFollower::Roller(r) => {
                        let s = RollerFollowerSolver::new(&outline, r, base, ccw).unwrap();
                        Box::new(move |phi| s.contact(phi).lift)
                    }
                };
                // unclamped: on the base circle the polygon's edges sit up to 1.7e-7 m inside
                // it, which the engine's curves round up to 0
                let curve: Vec<f64> = (0..samples)
                    .map(|k| contact(0.5 * step * k as f64))
                    .collect();
                let drawing = ValveDrawing {
                    // the phasing a whole number of the curve's steps, so every angle below is
                    // a sample
                    set: valve_set(curve, 0.0002, 10.0 * step),
                    lobe_profile: outline.clone(),
                    base_radius: base,
                    follower,
                    counter_clockwise: ccw,
                };
                let train = scene(0.0, 0.0, 0.13).train().clone();
                let drawn = Scene::new(train, Some(drawing.clone()), None).unwrap();
                for k in (0..samples).step_by(7) {
                    let cycle = step * k as f64;
                    let at = drawn.valve_pose(false, &drawing, cycle, 300.0);
                    let (s, c) = at.cam_turn.sin_cos();
                    let lobe: Vec<(f64, f64)> = outline
                        .iter()
                        .map(|&(a, r)| {
                            let (x, y) = (r * a.sin(), -r * a.cos());
                            (at.x + x * c + y * s, at.cam_centre - x * s + y * c)
                        })
                        .collect();
                    let what = format!("{follower:?}, ccw {ccw}, sample {k}");
                    match follower {
                        DrawnFollower::Flat => {
                            let lowest = lobe.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
                            assert!((lowest - at.contact).abs() < 1e-15, "{what}");
                        }
                        DrawnFollower::Roller(r) => {
                            let centre = (at.x, at.contact);
                            let nearest = (0..lobe.len())
                                .map(|i| {
                                    let (a, b) = (lobe[i], lobe[(i + 1) % lobe.len()]);
                                    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
                                    let t = (((centre.0 - a.0) * dx + (centre.1 - a.1) * dy)
                                        / (dx * dx + dy * dy))
                                        .clamp(0.0, 1.0);
                                    (centre.0 - a.0 - t * dx).hypot(centre.1 - a.1 - t * dy)
                                })
                                .fold(f64::INFINITY, f64::min);
                            assert!((nearest - r).abs() < 1e-15, "{what}: {nearest}");
                        }
                    }
                    // the follower on the stem's end (2.5 head diameters above the valve's
                    // face) once the clearance is taken up, the clearance's gap before
                    let stem_end = at.valve + 2.5 * 0.03;
                    let gap = at.follower - stem_end;
                    let lift = drawing.set.follower_lift(cycle, 300.0);
                    if lift >= 0.0002 {
                        assert!(gap.abs() < 1e-15, "{what}: gap {gap}");
                    } else {
                        assert!((gap - (0.0002 - lift)).abs() < 1e-15, "{what}: gap {gap}");
                    }
                }
            }
        }
    }

    /// The drawn lobe touches its drawn follower: with the lobe's outline drawn as
    /// (r·sin a, −r·cos a) about the cam centre and turned clockwise by `drawn_cam_turn`, its
    /// lowest point lies the base radius plus the follower lift below the centre, the lift
    /// being the flat face's by brute force in the solver's frame (follower above, the lobe
    /// turned by s_r·φ counter-clockwise), for an asymmetric lobe turning either way.
    #[test]
    fn the_drawn_lobe_touches_the_follower_either_way_round() {
        let (outline, base) = asymmetric_lobe();
        for ccw in [true, false] {
            let s_r = if ccw { 1.0 } else { -1.0 };
            // the solver's frame: follower along +y, the lobe turned by β = s_r·φ
            let lift = |phi: f64| {
                let (s, c) = (s_r * phi).sin_cos();
                outline
                    .iter()
                    .map(|&(a, r)| {
                        let (x, y) = (r * a.sin(), r * a.cos());
                        x * s + y * c
                    })
                    .fold(f64::NEG_INFINITY, f64::max)
                    - base
            };
            let samples: Vec<f64> = (0..1440)
                .map(|k| lift(0.5 * 4.0 * std::f64::consts::PI * k as f64 / 1440.0))
                .collect();
            let drawing = ValveDrawing {
                set: valve_set(samples, 0.0, 0.0),
                lobe_profile: outline.clone(),
                base_radius: base,
                follower: DrawnFollower::Flat,
                counter_clockwise: ccw,
            };
            for k in 0..144 {
                let cycle = (k as f64 * 5.0).to_radians();
                let turn = drawing.drawn_cam_turn(cycle, 300.0);
                // clockwise on screen by `turn`: (x, y) → (x cos t + y sin t, −x sin t + y cos t)
                let (s, c) = turn.sin_cos();
                let lowest = outline
                    .iter()
                    .map(|&(a, r)| {
                        let (x, y) = (r * a.sin(), -r * a.cos());
                        -x * s + y * c
                    })
                    .fold(f64::INFINITY, f64::min);
                let follower = drawing.set.curve.at(cycle - drawing.set.peak_angle);
                assert!(
                    (-lowest - (base + follower)).abs() < 1e-12,
                    "ccw {ccw}, {}°: drawn {} against {}",
                    k * 5,
                    -lowest,
                    base + follower
                );
            }
        }
    }

    fn close(a: (f64, f64), b: (f64, f64)) -> f64 {
        (a.0 - b.0).hypot(a.1 - b.1)
    }

    /// The drawn bodies join where the mechanism's joints are: the rod's big end on the crank
    /// pin, its small end on the piston pin, the piston pin on the offset line x = −O_t, the
    /// crank pin on the circle of radius K. A sign slip in any frame (rod angle, centre of
    /// mass, offsets, rotation sense) pulls a joint apart by millimetres.
    #[test]
    fn drawn_bodies_meet_at_the_joints_for_every_offset_and_angle() {
        for (oc, op, l) in [
            (0.0, 0.0, 0.13),
            (0.0, -0.005, 0.13),
            (0.008, 0.004, 0.09),
            (-0.012, 0.0, 0.06),
        ] {
            let s = scene(oc, op, l);
            let g = *s.train().engine().mechanism().geometry();
            let lc = g.rod_cg_from_big_end;
            for cyl in 0..4 {
                for k in 0..720 {
                    let theta = (k as f64).to_radians();
                    let pose = s.analytic_pose(cyl, theta);
                    let f = s.body_frames(&pose);
                    let crank_pin =
                        BodyFrames::place((0.0, 0.0), f.crank_rotation, (0.0, g.crank_radius));
                    let psi = pose.crank_angle;
                    assert!(
                        close(
                            crank_pin,
                            (g.crank_radius * psi.sin(), g.crank_radius * psi.cos())
                        ) < 1e-15
                    );
                    let big_end = BodyFrames::place(f.rod_origin, f.rod_rotation, (0.0, -lc));
                    let small_end = BodyFrames::place(f.rod_origin, f.rod_rotation, (0.0, l - lc));
                    let piston_pin = (f.piston_origin.0 - g.pin_offset, f.piston_origin.1);
                    assert!(
                        close(big_end, crank_pin) < 1e-12,
                        "big end off the crank pin: {oc} {op} {l} θ={k}°"
                    );
                    assert!(
                        close(small_end, piston_pin) < 1e-12,
                        "small end off the piston pin: {oc} {op} {l} θ={k}°"
                    );
                    assert!((piston_pin.0 + oc + op).abs() < 1e-15);
                }
            }
        }
    }

    #[test]
    fn a_quarter_turn_clockwise_takes_the_pin_from_top_to_the_right() {
        let p = BodyFrames::place((0.0, 0.0), std::f64::consts::FRAC_PI_2, (0.0, 1.0));
        assert!(close(p, (1.0, 0.0)) < 1e-15);
        let q = BodyFrames::place((1.0, 2.0), 0.0, (0.5, -0.5));
        assert_eq!(q, (1.5, 1.5));
    }

    /// A 90° V-twin with both rods on one pin: each cylinder's drawn crank pin, turned from its
    /// bank's frame into the engine's, lands on the same point, at every angle.
    #[test]
    fn banked_cylinders_on_one_pin_draw_one_pin() {
        use vengine_analytic::Placement;
        let g = CrankGeometry {
            crank_radius: 0.04,
            rod_length: 0.14,
            crank_offset: 0.0,
            pin_offset: 0.002,
            bore: 0.09,
            compression_ratio: 10.0,
            rod_cg_from_big_end: 0.04,
        };
        let engine = Engine::new(
            Mechanism::new(g).unwrap(),
            Strokes::Four,
            vec![0.0, 450f64.to_radians()],
        )
        .unwrap()
        .with_placements(&[
            Placement {
                bank_angle: (-45f64).to_radians(),
                axial_position: 0.0,
            },
            Placement {
                bank_angle: 45f64.to_radians(),
                axial_position: -0.03,
            },
        ])
        .unwrap();
        let masses = MassProperties {
            piston_mass: 0.3,
            rod_mass: 0.4,
            rod_inertia: 1.5e-3,
            crankshaft_inertia: 0.08,
        };
        let s = Scene::new(Cranktrain::new(engine, masses).unwrap(), None, None).unwrap();
        for k in 0..360 {
            let theta = (k as f64).to_radians();
            let pins: Vec<(f64, f64)> = (0..2)
                .map(|i| {
                    let f = s.body_frames(&s.analytic_pose(i, theta));
                    let own = BodyFrames::place((0.0, 0.0), f.crank_rotation, (0.0, 0.04));
                    BodyFrames::place((0.0, 0.0), s.cylinder_bank(i), own)
                })
                .collect();
            assert!(close(pins[0], pins[1]) < 1e-15, "θ = {k}°: {pins:?}");
        }
        assert_eq!(s.cylinder_z(1), -0.03);
    }
}
