//! A rigid-body tree with loop closures, in rapier3d-f64: the general part of the model.
//!
//! Links are rigid bodies without colliders; the tree is one reduced-coordinate rapier
//! multibody rooted at a fixed link; loop closures are impulse joints. Joint frames follow URDF:
//! a joint's frame is `origin` in its parent's frame, its axis is given in that frame, and the
//! child link's frame coincides with the joint frame at zero joint position.

use crate::error::MultibodyError;
use rapier3d_f64::na::{Isometry3, Matrix3, Point3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;

/// Mass, centre of mass and inertia tensor of a link, in the link's frame (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkInertia {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub center_of_mass: Vector3<f64>,
    /// Inertia tensor about the centre of mass, axes parallel to the link frame (kg·m²).
    pub inertia: Matrix3<f64>,
}

/// The kind of a tree joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis, unlimited (URDF `continuous`).
    Continuous,
    /// Rotation about the axis (URDF `revolute`; limits are not modelled).
    Revolute,
    /// Translation along the axis (URDF `prismatic`; limits are not modelled).
    Prismatic,
    /// No relative motion (URDF `fixed`).
    Fixed,
}

/// Index of a link in a [`ModelBuilder`] / [`Model`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LinkId(pub usize);

#[derive(Debug, Clone)]
struct LinkSpec {
    name: String,
    inertia: Option<LinkInertia>,
}

#[derive(Debug, Clone)]
struct JointSpec {
    name: String,
    kind: JointKind,
    parent: LinkId,
    child: LinkId,
    origin: Isometry3<f64>,
    axis: Vector3<f64>,
}

#[derive(Debug, Clone)]
struct ClosureSpec {
    name: String,
    link1: LinkId,
    frame1: Isometry3<f64>,
    link2: LinkId,
    frame2: Isometry3<f64>,
    axis: Vector3<f64>,
}

/// Collects links, joints and loop closures, then builds a [`Model`].
#[derive(Debug, Clone, Default)]
pub struct ModelBuilder {
    links: Vec<LinkSpec>,
    joints: Vec<JointSpec>,
    closures: Vec<ClosureSpec>,
}

/// A tree joint of a built model.
#[derive(Debug, Clone)]
pub struct JointInfo {
    /// Its name.
    pub name: String,
    /// Its kind.
    pub kind: JointKind,
    /// The parent link.
    pub parent: LinkId,
    /// The child link.
    pub child: LinkId,
    /// Index of its degree of freedom in the multibody's generalized coordinates (None for
    /// fixed joints).
    pub dof: Option<usize>,
    /// The rapier frame of the joint on the parent (x along the joint axis).
    pub frame1: Pose,
    /// The rapier frame of the joint on the child (x along the joint axis).
    pub frame2: Pose,
}

/// A loop closure of a built model.
#[derive(Debug, Clone)]
pub struct ClosureInfo {
    /// Its name.
    pub name: String,
    /// The impulse joint carrying it.
    pub handle: ImpulseJointHandle,
    /// First link and the closure point's frame in it.
    pub link1: LinkId,
    /// Frame of the closure on link 1.
    pub frame1: Isometry3<f64>,
    /// Second link.
    pub link2: LinkId,
    /// Frame of the closure on link 2.
    pub frame2: Isometry3<f64>,
}

/// A built rapier model: the world, and the names of its parts.
pub struct Model {
    /// The rapier world (no gravity, no colliders, nothing sleeps).
    pub world: PhysicsWorld,
    link_names: Vec<String>,
    link_handles: Vec<RigidBodyHandle>,
    joints: Vec<JointInfo>,
    closures: Vec<ClosureInfo>,
    multibody: Option<MultibodyIndex>,
}

impl std::fmt::Debug for Model {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Model")
            .field("links", &self.link_names)
            .field(
                "joints",
                &self.joints.iter().map(|j| &j.name).collect::<Vec<_>>(),
            )
            .field(
                "closures",
                &self.closures.iter().map(|c| &c.name).collect::<Vec<_>>(),
            )
            .finish()
    }
}

pub(crate) fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        Vector::new(t.x, t.y, t.z),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w).normalize(),
    )
}

pub(crate) fn from_vector(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// A rotation taking the x axis onto `axis` (unit), deterministic for every direction.
fn x_onto(axis: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        // axis = −x: half a turn about z.
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    })
}

fn finite_iso(iso: &Isometry3<f64>) -> bool {
    iso.translation.vector.iter().all(|v| v.is_finite())
        && iso
            .rotation
            .quaternion()
            .coords
            .iter()
            .all(|v| v.is_finite())
}

impl ModelBuilder {
    /// An empty model.
    pub fn new() -> Self {
        Self::default()
    }

    fn check_new_name(&self, name: &str, what: &'static str) -> Result<(), MultibodyError> {
        let taken = match what {
            "link" => self.links.iter().any(|l| l.name == name),
            "joint" => self.joints.iter().any(|j| j.name == name),
            _ => self.closures.iter().any(|c| c.name == name),
        };
        if taken {
            return Err(MultibodyError::Duplicate {
                what,
                name: name.to_string(),
            });
        }
        Ok(())
    }

    /// Adds a link. `inertia` None makes it massless, which only a fixed root may be.
    pub fn add_link(
        &mut self,
        name: &str,
        inertia: Option<LinkInertia>,
    ) -> Result<LinkId, MultibodyError> {
        self.check_new_name(name, "link")?;
        if let Some(i) = &inertia {
            let bad = |reason: String| MultibodyError::Inertia {
                link: name.to_string(),
                reason,
            };
            if !(i.mass.is_finite() && i.mass > 0.0) {
                return Err(bad(format!("mass {} must be finite and positive", i.mass)));
            }
            if !i.center_of_mass.iter().all(|v| v.is_finite())
                || !i.inertia.iter().all(|v| v.is_finite())
            {
                return Err(bad("centre of mass and inertia must be finite".into()));
            }
            if (i.inertia - i.inertia.transpose()).abs().max() > 1e-12 * i.inertia.abs().max() {
                return Err(bad("the inertia tensor must be symmetric".into()));
            }
            let eigen = i.inertia.symmetric_eigenvalues();
            let (mut a, mut b, mut c) = (eigen[0], eigen[1], eigen[2]);
            if a > b {
                std::mem::swap(&mut a, &mut b);
            }
            if b > c {
                std::mem::swap(&mut b, &mut c);
            }
            if a > b {
                std::mem::swap(&mut a, &mut b);
            }
            if a <= 0.0 {
                return Err(bad(format!(
                    "the inertia tensor must be positive definite (principal moments {a:e}, {b:e}, {c:e})"
                )));
            }
            if a + b < c * (1.0 - 1e-9) {
                return Err(bad(format!(
                    "principal moments {a:e}, {b:e}, {c:e} break the triangle inequality (no rigid body has them)"
                )));
            }
        }
        self.links.push(LinkSpec {
            name: name.to_string(),
            inertia,
        });
        Ok(LinkId(self.links.len() - 1))
    }

    /// Adds a tree joint: `origin` is the joint frame in the parent's frame, `axis` the joint
    /// axis in that frame (ignored for fixed joints).
    pub fn add_joint(
        &mut self,
        name: &str,
        kind: JointKind,
        parent: LinkId,
        child: LinkId,
        origin: Isometry3<f64>,
        axis: Vector3<f64>,
    ) -> Result<(), MultibodyError> {
        self.check_new_name(name, "joint")?;
        self.check_link(parent, name)?;
        self.check_link(child, name)?;
        if parent == child {
            return Err(MultibodyError::Topology {
                reason: format!(
                    "joint {name} joins link {} to itself",
                    self.links[child.0].name
                ),
            });
        }
        if !finite_iso(&origin) {
            return Err(MultibodyError::Joint {
                joint: name.to_string(),
                reason: "origin must be finite".into(),
            });
        }
        let axis = unit_axis(axis, name, kind != JointKind::Fixed)?;
        self.joints.push(JointSpec {
            name: name.to_string(),
            kind,
            parent,
            child,
            origin,
            axis,
        });
        Ok(())
    }

    /// Adds a revolute loop closure: the frames `frame1` on `link1` and `frame2` on `link2`
    /// stay coincident except for rotation about `axis` (in frame 1).
    ///
    /// Only the two translation rows normal to the axis are imposed: the tree already holds
    /// the mechanism in its plane, and adding the axial and tilt rows would over-constrain it.
    pub fn add_loop_closure(
        &mut self,
        name: &str,
        link1: LinkId,
        frame1: Isometry3<f64>,
        link2: LinkId,
        frame2: Isometry3<f64>,
        axis: Vector3<f64>,
    ) -> Result<(), MultibodyError> {
        self.check_new_name(name, "loop closure")?;
        self.check_link(link1, name)?;
        self.check_link(link2, name)?;
        if !finite_iso(&frame1) || !finite_iso(&frame2) {
            return Err(MultibodyError::Joint {
                joint: name.to_string(),
                reason: "closure frames must be finite".into(),
            });
        }
        let axis = unit_axis(axis, name, true)?;
        self.closures.push(ClosureSpec {
            name: name.to_string(),
            link1,
            frame1,
            link2,
            frame2,
            axis,
        });
        Ok(())
    }

    /// Looks a link up by name.
    pub fn link_id(&self, name: &str) -> Option<LinkId> {
        self.links.iter().position(|l| l.name == name).map(LinkId)
    }

    fn check_link(&self, id: LinkId, joint: &str) -> Result<(), MultibodyError> {
        if id.0 < self.links.len() {
            Ok(())
        } else {
            Err(MultibodyError::Joint {
                joint: joint.to_string(),
                reason: format!("refers to link index {} of {}", id.0, self.links.len()),
            })
        }
    }

    /// Builds the rapier world: the root (the one link that is no joint's child) is fixed,
    /// every other link a dynamic body in one multibody, joint damping zeroed, the solver set
    /// by [`precise_step`].
    pub fn build(self) -> Result<Model, MultibodyError> {
        let n = self.links.len();
        if n == 0 {
            return Err(MultibodyError::Topology {
                reason: "the model has no link".into(),
            });
        }
        let mut parent_of: Vec<Option<usize>> = vec![None; n];
        for (j, joint) in self.joints.iter().enumerate() {
            if let Some(other) = parent_of[joint.child.0] {
                return Err(MultibodyError::Topology {
                    reason: format!(
                        "link {} is the child of two joints ({} and {}); use a loop closure",
                        self.links[joint.child.0].name, self.joints[other].name, joint.name
                    ),
                });
            }
            parent_of[joint.child.0] = Some(j);
        }
        let roots: Vec<usize> = (0..n).filter(|&i| parent_of[i].is_none()).collect();
        if roots.len() != 1 {
            let names: Vec<&str> = roots.iter().map(|&i| self.links[i].name.as_str()).collect();
            return Err(MultibodyError::Topology {
                reason: format!("the tree needs exactly one root link, found {names:?}"),
            });
        }
        let root = roots[0];
        // Order joints root-outwards and detect cycles.
        let mut order = Vec::with_capacity(self.joints.len());
        let mut reached = vec![false; n];
        reached[root] = true;
        let mut frontier = vec![root];
        while let Some(link) = frontier.pop() {
            for (j, joint) in self.joints.iter().enumerate() {
                if joint.parent.0 == link && !reached[joint.child.0] {
                    reached[joint.child.0] = true;
                    order.push(j);
                    frontier.push(joint.child.0);
                }
            }
        }
        if let Some(orphan) = (0..n).find(|&i| !reached[i]) {
            return Err(MultibodyError::Topology {
                reason: format!(
                    "link {} is not connected to the root {} (the joints form a cycle)",
                    self.links[orphan].name, self.links[root].name
                ),
            });
        }
        for (i, link) in self.links.iter().enumerate() {
            if i != root && link.inertia.is_none() {
                return Err(MultibodyError::Inertia {
                    link: link.name.clone(),
                    reason: "a moving link needs a mass and an inertia".into(),
                });
            }
        }

        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        precise_step(&mut world.integration_parameters);
        let mut handles = Vec::with_capacity(n);
        for (i, link) in self.links.iter().enumerate() {
            let body = if i == root {
                RigidBodyBuilder::fixed()
            } else {
                let inertia = link.inertia.expect("checked above");
                let c = inertia.center_of_mass;
                let m = inertia.inertia;
                let matrix = Matrix::from_cols_array(&[
                    m[(0, 0)],
                    m[(1, 0)],
                    m[(2, 0)],
                    m[(0, 1)],
                    m[(1, 1)],
                    m[(2, 1)],
                    m[(0, 2)],
                    m[(1, 2)],
                    m[(2, 2)],
                ]);
                RigidBodyBuilder::dynamic()
                    .can_sleep(false)
                    .additional_mass_properties(MassProperties::with_inertia_matrix(
                        Vector::new(c.x, c.y, c.z),
                        inertia.mass,
                        matrix,
                    ))
            };
            let handle = world.insert_body(body);
            // rapier folds the additional mass properties in at the first step; do it now so
            // the model is complete before it ever steps.
            let colliders = &world.colliders;
            world.bodies[handle].recompute_mass_properties_from_colliders(colliders);
            handles.push(handle);
        }

        let mut infos: Vec<JointInfo> = Vec::with_capacity(self.joints.len());
        for &j in &order {
            let spec = &self.joints[j];
            let align = x_onto(&spec.axis);
            let frame1 = to_pose(&(spec.origin * Isometry3::from_parts(Default::default(), align)));
            let frame2 = to_pose(&Isometry3::from_parts(Default::default(), align));
            let locked = match spec.kind {
                JointKind::Continuous | JointKind::Revolute => JointAxesMask::LOCKED_REVOLUTE_AXES,
                JointKind::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
                JointKind::Fixed => JointAxesMask::LOCKED_FIXED_AXES,
            };
            let joint = GenericJointBuilder::new(locked)
                .local_frame1(frame1)
                .local_frame2(frame2)
                .build();
            world
                .insert_multibody_joint(handles[spec.parent.0], handles[spec.child.0], joint)
                .ok_or_else(|| MultibodyError::Topology {
                    reason: format!("rapier refused joint {} (not a tree)", spec.name),
                })?;
            infos.push(JointInfo {
                name: spec.name.clone(),
                kind: spec.kind,
                parent: spec.parent,
                child: spec.child,
                dof: None,
                frame1,
                frame2,
            });
        }

        // The multibody's root becomes fixed on this first forward kinematics; only then are
        // the degrees of freedom final.
        let multibody = if self.joints.is_empty() {
            None
        } else {
            let link = *world
                .multibody_joints
                .rigid_body_link(handles[self.joints[order[0]].child.0])
                .expect("joint inserted");
            let mb = world
                .multibody_joints
                .get_multibody_mut(link.multibody)
                .expect("multibody exists");
            mb.forward_kinematics(&world.bodies, true);
            mb.update_rigid_bodies(&mut world.bodies, true);
            // rapier gives every multibody DOF a default damping of 0.1: a physical model
            // has none.
            mb.damping_mut().fill(0.0);
            Some(link.multibody)
        };
        if let Some(index) = multibody {
            for info in &mut infos {
                if info.kind == JointKind::Fixed {
                    continue;
                }
                let link = world
                    .multibody_joints
                    .rigid_body_link(handles[info.child.0])
                    .expect("joint inserted");
                let mb = world.multibody_joints.get_multibody(index).expect("exists");
                info.dof = Some(mb.link(link.id).expect("link exists").assembly_id());
            }
        }

        let mut closures = Vec::with_capacity(self.closures.len());
        for spec in &self.closures {
            let align = x_onto(&spec.axis);
            let frame1 = spec.frame1 * Isometry3::from_parts(Default::default(), align);
            let frame2 = spec.frame2 * Isometry3::from_parts(Default::default(), align);
            let joint = GenericJointBuilder::new(JointAxesMask::LIN_Y | JointAxesMask::LIN_Z)
                .local_frame1(to_pose(&frame1))
                .local_frame2(to_pose(&frame2))
                .softness(SpringCoefficients::new(1.0e8, 1.0))
                .build();
            let handle =
                world.insert_impulse_joint(handles[spec.link1.0], handles[spec.link2.0], joint);
            closures.push(ClosureInfo {
                name: spec.name.clone(),
                handle,
                link1: spec.link1,
                frame1: spec.frame1,
                link2: spec.link2,
                frame2: spec.frame2,
            });
        }

        Ok(Model {
            world,
            link_names: self.links.into_iter().map(|l| l.name).collect(),
            link_handles: handles,
            joints: infos,
            closures,
            multibody,
        })
    }
}

/// Rapier's solver reduced to symplectic Euler: one substep, one biased Gauss–Seidel pass, no
/// unbiased stabilization pass, no caps on corrective or body speeds. See
/// [`crate::cranktrain`] for what the step's positions, velocities and impulses then mean.
pub fn precise_step(params: &mut IntegrationParameters) {
    params.num_solver_iterations = 1;
    params.num_internal_pgs_iterations = 1;
    params.num_internal_stabilization_iterations = 0;
    params.normalized_allowed_linear_error = 0.0;
    params.normalized_max_corrective_velocity = f64::MAX;
    params.normalized_max_linear_velocity = f64::MAX;
}

fn unit_axis(
    axis: Vector3<f64>,
    joint: &str,
    needed: bool,
) -> Result<Vector3<f64>, MultibodyError> {
    let norm = axis.norm();
    if !needed {
        return Ok(Vector3::x());
    }
    if !norm.is_finite() || norm < 1e-12 {
        return Err(MultibodyError::Joint {
            joint: joint.to_string(),
            reason: format!("axis ({}, {}, {}) has no direction", axis.x, axis.y, axis.z),
        });
    }
    Ok(axis / norm)
}

impl Model {
    /// Number of links.
    pub fn link_count(&self) -> usize {
        self.link_names.len()
    }

    /// A link by name.
    pub fn link(&self, name: &str) -> Option<LinkId> {
        self.link_names.iter().position(|n| n == name).map(LinkId)
    }

    /// The name of a link.
    pub fn link_name(&self, id: LinkId) -> &str {
        &self.link_names[id.0]
    }

    /// The rapier body of a link.
    pub fn body(&self, id: LinkId) -> &RigidBody {
        &self.world.bodies[self.link_handles[id.0]]
    }

    /// The rapier handle of a link.
    pub fn body_handle(&self, id: LinkId) -> RigidBodyHandle {
        self.link_handles[id.0]
    }

    /// The tree joints.
    pub fn joints(&self) -> &[JointInfo] {
        &self.joints
    }

    /// A tree joint by name.
    pub fn joint(&self, name: &str) -> Option<&JointInfo> {
        self.joints.iter().find(|j| j.name == name)
    }

    /// The loop closures.
    pub fn closures(&self) -> &[ClosureInfo] {
        &self.closures
    }

    fn multibody(&self) -> Option<&Multibody> {
        self.multibody
            .and_then(|i| self.world.multibody_joints.get_multibody(i))
    }

    fn dof_of(&self, joint: &str) -> Result<usize, MultibodyError> {
        let info = self.joint(joint).ok_or_else(|| MultibodyError::Missing {
            what: "joint",
            name: joint.to_string(),
        })?;
        info.dof.ok_or_else(|| MultibodyError::Joint {
            joint: joint.to_string(),
            reason: "a fixed joint has no coordinate".into(),
        })
    }

    /// Joint coordinate (rad or m): the angle about, or the travel along, the joint axis.
    pub fn joint_position(&self, joint: &str) -> Result<f64, MultibodyError> {
        let info = self.joint(joint).ok_or_else(|| MultibodyError::Missing {
            what: "joint",
            name: joint.to_string(),
        })?;
        let mb = self.multibody().ok_or_else(|| MultibodyError::Missing {
            what: "joint",
            name: joint.to_string(),
        })?;
        let link = self
            .world
            .multibody_joints
            .rigid_body_link(self.link_handles[info.child.0])
            .expect("joint inserted");
        let coords = mb.link(link.id).expect("link exists").joint().coords();
        Ok(match info.kind {
            JointKind::Prismatic => coords[0],
            JointKind::Continuous | JointKind::Revolute => coords[3],
            JointKind::Fixed => 0.0,
        })
    }

    /// Joint velocity (rad/s or m/s), the multibody's generalized velocity of that joint.
    pub fn joint_velocity(&self, joint: &str) -> Result<f64, MultibodyError> {
        let dof = self.dof_of(joint)?;
        Ok(self.multibody().expect("has joints").generalized_velocity()[dof])
    }

    /// Sets joint coordinates and velocities (`(joint, position, velocity)`), then updates
    /// every link's pose and velocity by forward kinematics.
    pub fn set_joint_states(&mut self, states: &[(&str, f64, f64)]) -> Result<(), MultibodyError> {
        let Some(index) = self.multibody else {
            return Ok(());
        };
        let mut targets = Vec::with_capacity(states.len());
        for &(name, q, qd) in states {
            if !q.is_finite() || !qd.is_finite() {
                return Err(MultibodyError::Joint {
                    joint: name.to_string(),
                    reason: format!("state ({q}, {qd}) must be finite"),
                });
            }
            let dof = self.dof_of(name)?;
            targets.push((dof, q - self.joint_position(name)?, qd));
        }
        let mb = self
            .world
            .multibody_joints
            .get_multibody_mut(index)
            .expect("exists");
        let mut displacement = vec![0.0; mb.ndofs()];
        for &(dof, dq, qd) in &targets {
            displacement[dof] = dq;
            mb.generalized_velocity_mut()[dof] = qd;
        }
        mb.apply_displacements(&displacement);
        mb.forward_kinematics(&self.world.bodies, false);
        mb.update_rigid_bodies(&mut self.world.bodies, true);
        Ok(())
    }

    /// The largest distance between the two frames of any loop closure, in the plane normal to
    /// its axis (m): the loop-closure residual.
    pub fn closure_residual(&self) -> f64 {
        self.closures
            .iter()
            .map(|c| {
                let p1 = self
                    .body(c.link1)
                    .position()
                    .transform_point(to_point(&c.frame1));
                let p2 = self
                    .body(c.link2)
                    .position()
                    .transform_point(to_point(&c.frame2));
                let d = p2 - p1;
                // planar: ignore the component along the crank axis (world z for vengine's
                // models, and the closure axis in general)
                let joint = self.world.impulse_joints.get(c.handle).expect("exists");
                let axis_world = self
                    .body(c.link1)
                    .position()
                    .transform_vector(joint.data.local_frame1.rotation * Vector::X);
                (d - axis_world * d.dot(axis_world)).length()
            })
            .fold(0.0, f64::max)
    }

    /// A link's moment of inertia about the world axis `axis` (unit) through its centre of
    /// mass, in its current orientation (kg·m²).
    pub fn inertia_about(&self, id: LinkId, axis: Vector3<f64>) -> f64 {
        let rb = self.body(id);
        let props = &rb.mass_properties().local_mprops;
        let local = props.reconstruct_inertia_matrix();
        let r = rb.rotation();
        let a = Vector::new(axis.x, axis.y, axis.z);
        let a_local = r.inverse() * a;
        a_local.dot(local * a_local)
    }

    /// A link's mass (kg); zero for a fixed link.
    pub fn mass(&self, id: LinkId) -> f64 {
        let rb = self.body(id);
        if rb.is_dynamic() {
            rb.mass_properties().local_mprops.mass()
        } else {
            0.0
        }
    }

    /// A link's centre of mass in the world frame (m).
    ///
    /// Computed from the link's pose (rapier's cached world centre of mass is refreshed only
    /// when it steps).
    pub fn center_of_mass(&self, id: LinkId) -> Vector3<f64> {
        let rb = self.body(id);
        from_vector(
            rb.position()
                .transform_point(rb.mass_properties().local_mprops.local_com),
        )
    }

    /// Steps the world once.
    pub fn step(&mut self) {
        self.world.step();
    }
}

fn to_point(iso: &Isometry3<f64>) -> Vector {
    let p: Point3<f64> = iso.translation.vector.into();
    Vector::new(p.x, p.y, p.z)
}
