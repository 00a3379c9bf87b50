//! URDF → rapier.

use crate::UrdfError;
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;
use vengine_multibody::cranktrain::{pose_xyz_rpy, CranktrainModel};
use vengine_multibody::model::{JointKind, LinkInertia, Model, ModelBuilder};
use vengine_multibody::na::{Isometry3, Matrix3, UnitQuaternion, Vector3};

/// A loop closure read from a `<loop_joint>` element.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopClosure {
    /// Its name.
    pub name: String,
    /// The first link.
    pub link1: String,
    /// The closure frame on the first link.
    pub frame1: Isometry3<f64>,
    /// The second link.
    pub link2: String,
    /// The closure frame on the second link.
    pub frame2: Isometry3<f64>,
    /// The hinge axis, in frame 1.
    pub axis: Vector3<f64>,
}

fn attribute(e: &BytesStart<'_>, key: &str) -> Result<Option<String>, UrdfError> {
    for a in e.attributes() {
        let a = a.map_err(|err| UrdfError::Parse {
            reason: err.to_string(),
        })?;
        if a.key.as_ref() == key.as_bytes() {
            let v = a.unescape_value().map_err(|err| UrdfError::Parse {
                reason: err.to_string(),
            })?;
            return Ok(Some(v.into_owned()));
        }
    }
    Ok(None)
}

fn triple(text: Option<String>, what: &str, name: &str) -> Result<[f64; 3], UrdfError> {
    let Some(text) = text else {
        return Ok([0.0; 3]);
    };
    let values: Vec<&str> = text.split_whitespace().collect();
    let bad = |reason: String| UrdfError::LoopJoint {
        name: name.to_string(),
        reason,
    };
    if values.len() != 3 {
        return Err(bad(format!("{what}=\"{text}\" needs three numbers")));
    }
    let mut out = [0.0; 3];
    for (o, v) in out.iter_mut().zip(values) {
        *o = v
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| bad(format!("{what}=\"{text}\": {v} is not a finite number")))?;
    }
    Ok(out)
}

/// Reads every `<loop_joint>` element of a URDF document (vengine's loop-closure convention).
pub fn loop_closures(urdf: &str) -> Result<Vec<LoopClosure>, UrdfError> {
    #[derive(Default)]
    struct Partial {
        name: String,
        kind: Option<String>,
        link1: Option<(String, Isometry3<f64>)>,
        link2: Option<(String, Isometry3<f64>)>,
        axis: Option<Vector3<f64>>,
    }
    let mut reader = Reader::from_str(urdf);
    let mut out = Vec::new();
    let mut current: Option<Partial> = None;
    loop {
        let event = reader.read_event().map_err(|e| UrdfError::Parse {
            reason: format!("at byte {}: {e}", reader.error_position()),
        })?;
        match event {
            Event::Eof => break,
            Event::Empty(e) if e.name().as_ref() == b"loop_joint" => {
                let name = attribute(&e, "name")?.unwrap_or_else(|| "?".into());
                return Err(UrdfError::LoopJoint {
                    name,
                    reason: "is empty: it needs <link1>, <link2> and <axis>".into(),
                });
            }
            Event::Start(e) if e.name().as_ref() == b"loop_joint" => {
                if current.is_some() {
                    return Err(UrdfError::LoopJoint {
                        name: "?".into(),
                        reason: "loop_joint elements cannot nest".into(),
                    });
                }
                let name = attribute(&e, "name")?.unwrap_or_else(|| "?".into());
                current = Some(Partial {
                    kind: attribute(&e, "type")?,
                    name,
                    ..Partial::default()
                });
            }
            Event::Start(e) | Event::Empty(e) if current.is_some() => {
                let p = current.as_mut().expect("checked");
                match e.name().as_ref() {
                    tag @ (b"link1" | b"link2") => {
                        let link = attribute(&e, "link")?.ok_or_else(|| UrdfError::LoopJoint {
                            name: p.name.clone(),
                            reason: format!(
                                "<{}> needs a link attribute",
                                String::from_utf8_lossy(tag)
                            ),
                        })?;
                        let pose = pose_xyz_rpy(
                            triple(attribute(&e, "xyz")?, "xyz", &p.name)?,
                            triple(attribute(&e, "rpy")?, "rpy", &p.name)?,
                        );
                        if tag == b"link1" {
                            p.link1 = Some((link, pose));
                        } else {
                            p.link2 = Some((link, pose));
                        }
                    }
                    b"axis" => {
                        let a = triple(attribute(&e, "xyz")?, "xyz", &p.name)?;
                        p.axis = Some(Vector3::new(a[0], a[1], a[2]));
                    }
                    _ => {}
                }
            }
            Event::End(e) if e.name().as_ref() == b"loop_joint" => {
                let p = current.take().ok_or_else(|| UrdfError::Parse {
                    reason: "</loop_joint> without <loop_joint>".into(),
                })?;
                out.push(finish(p.name, p.kind, p.link1, p.link2, p.axis)?);
            }
            _ => {}
        }
    }
    if let Some(p) = current {
        return Err(UrdfError::LoopJoint {
            name: p.name,
            reason: "is not closed".into(),
        });
    }
    Ok(out)
}

fn finish(
    name: String,
    kind: Option<String>,
    link1: Option<(String, Isometry3<f64>)>,
    link2: Option<(String, Isometry3<f64>)>,
    axis: Option<Vector3<f64>>,
) -> Result<LoopClosure, UrdfError> {
    let bad = |reason: &str| UrdfError::LoopJoint {
        name: name.clone(),
        reason: reason.to_string(),
    };
    match kind.as_deref() {
        Some("revolute") => {}
        Some(other) => return Err(bad(&format!("type {other} is not supported (revolute is)"))),
        None => return Err(bad("needs type=\"revolute\"")),
    }
    let (l1, f1) = link1.ok_or_else(|| bad("needs a <link1 link=... xyz=... rpy=.../>"))?;
    let (l2, f2) = link2.ok_or_else(|| bad("needs a <link2 link=... xyz=... rpy=.../>"))?;
    let axis = axis.ok_or_else(|| bad("needs an <axis xyz=.../>"))?;
    if axis.norm() < 1e-12 {
        return Err(bad("axis has no direction"));
    }
    Ok(LoopClosure {
        name,
        link1: l1,
        frame1: f1,
        link2: l2,
        frame2: f2,
        axis,
    })
}

fn finite_all(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

/// Builds the rapier model of a URDF document: links, tree joints and loop closures.
pub fn load_model(urdf: &str) -> Result<Model, UrdfError> {
    let closures = loop_closures(urdf)?;
    let robot = urdf_rs::read_from_string(urdf).map_err(|e| UrdfError::Parse {
        reason: e
            .to_string()
            .lines()
            .next()
            .unwrap_or("invalid URDF")
            .to_string(),
    })?;
    let mut builder = ModelBuilder::new();
    for link in &robot.links {
        let i = &link.inertial;
        let origin = &i.origin;
        if !finite_all(&origin.xyz.0) || !finite_all(&origin.rpy.0) {
            return Err(UrdfError::Value {
                element: "link",
                name: link.name.clone(),
                reason: "inertial origin must be finite".into(),
            });
        }
        let inertia = if i.mass.value == 0.0 {
            None
        } else {
            let t = &i.inertia;
            let local = Matrix3::new(
                t.ixx, t.ixy, t.ixz, //
                t.ixy, t.iyy, t.iyz, //
                t.ixz, t.iyz, t.izz,
            );
            let rpy = origin.rpy.0;
            let r = UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]).to_rotation_matrix();
            let in_link = r.matrix() * local * r.matrix().transpose();
            Some(LinkInertia {
                mass: i.mass.value,
                center_of_mass: Vector3::new(origin.xyz.0[0], origin.xyz.0[1], origin.xyz.0[2]),
                inertia: (in_link + in_link.transpose()) * 0.5,
            })
        };
        builder.add_link(&link.name, inertia)?;
    }
    for joint in &robot.joints {
        let kind = match joint.joint_type {
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            urdf_rs::JointType::Revolute => JointKind::Revolute,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            ref other => {
                return Err(UrdfError::UnsupportedJoint {
                    joint: joint.name.clone(),
                    kind: format!("{other:?}").to_lowercase(),
                })
            }
        };
        let find = |link: &str| {
            builder.link_id(link).ok_or_else(|| UrdfError::UnknownLink {
                element: "joint",
                name: joint.name.clone(),
                link: link.to_string(),
            })
        };
        let parent = find(&joint.parent.link)?;
        let child = find(&joint.child.link)?;
        let o = &joint.origin;
        if !finite_all(&o.xyz.0) || !finite_all(&o.rpy.0) || !finite_all(&joint.axis.xyz.0) {
            return Err(UrdfError::Value {
                element: "joint",
                name: joint.name.clone(),
                reason: "origin and axis must be finite".into(),
            });
        }
        let a = joint.axis.xyz.0;
        builder.add_joint(
            &joint.name,
            kind,
            parent,
            child,
            pose_xyz_rpy(o.xyz.0, o.rpy.0),
            Vector3::new(a[0], a[1], a[2]),
        )?;
    }
    for c in &closures {
        let find = |link: &str| {
            builder.link_id(link).ok_or_else(|| UrdfError::UnknownLink {
                element: "loop_joint",
                name: c.name.clone(),
                link: link.to_string(),
            })
        };
        let (l1, l2) = (find(&c.link1)?, find(&c.link2)?);
        builder.add_loop_closure(&c.name, l1, c.frame1, l2, c.frame2, c.axis)?;
    }
    Ok(builder.build()?)
}

/// Builds the rapier cranktrain of a URDF document that follows vengine's naming convention.
pub fn load_cranktrain(urdf: &str) -> Result<CranktrainModel, UrdfError> {
    Ok(CranktrainModel::from_model(load_model(urdf)?)?)
}
