//! The rapier model on textbook cases, and every rejection path of the builder.

use vengine_multibody::cranktrain::pose_xyz_rpy;
use vengine_multibody::model::{JointKind, LinkId, LinkInertia, ModelBuilder};
use vengine_multibody::na::{
    Isometry3, Matrix3, Quaternion, Translation3, UnitQuaternion, Vector3,
};
use vengine_multibody::MultibodyError;

fn inertia(mass: f64, diag: [f64; 3]) -> Option<LinkInertia> {
    Some(LinkInertia {
        mass,
        center_of_mass: Vector3::zeros(),
        inertia: Matrix3::from_diagonal(&Vector3::new(diag[0], diag[1], diag[2])),
    })
}

/// A lone flywheel on a revolute joint, driven by a constant torque: θ = ω₀t + ½(T/J)t²
/// exactly (symplectic Euler is exact for constant acceleration at half-step velocities).
#[test]
fn flywheel_under_constant_torque_is_uniformly_accelerated() {
    let mut b = ModelBuilder::new();
    let ground = b.add_link("ground", None).unwrap();
    let wheel = b.add_link("wheel", inertia(3.0, [0.3, 0.3, 0.5])).unwrap();
    b.add_joint(
        "axle",
        JointKind::Continuous,
        ground,
        wheel,
        pose_xyz_rpy([0.0; 3], [0.0; 3]),
        Vector3::z(),
    )
    .unwrap();
    let mut model = b.build().unwrap();
    let handle = model.body_handle(wheel);
    model.world.integration_parameters.dt = 1e-3;
    model.world.bodies[handle].add_torque(rapier3d_f64::prelude::Vector::new(0.0, 0.0, 2.0), true);
    let alpha = 2.0 / 0.5;
    let mut theta = 0.0;
    for n in 1..=1000 {
        model.step();
        // symplectic Euler: ω_n = α·n·dt, θ_n = Σ ω_k·dt = α·dt²·n(n+1)/2
        let t = n as f64 * 1e-3;
        let expected = alpha * 1e-6 * (n * (n + 1)) as f64 / 2.0;
        theta = model.joint_position("axle").unwrap();
        assert!(
            (theta - expected).abs() < 1e-12 * expected.max(1.0),
            "step {n}: {theta} vs {expected}"
        );
        let omega = model.joint_velocity("axle").unwrap();
        assert!((omega - alpha * t).abs() < 1e-12 * (alpha * t));
    }
    // and against the continuous solution, to first order in dt
    assert!((theta - 0.5 * alpha * 1.0).abs() < alpha * 1e-3);
}

#[test]
fn builder_rejections_name_the_part() {
    let unit = pose_xyz_rpy([0.0; 3], [0.0; 3]);
    // duplicate link
    let mut b = ModelBuilder::new();
    b.add_link("a", None).unwrap();
    assert!(matches!(
        b.add_link("a", None),
        Err(MultibodyError::Duplicate { .. })
    ));
    // bad inertia: not positive definite, triangle inequality, NaN, non-symmetric, zero mass
    for (mass, m, needle) in [
        (
            1.0,
            Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 0.0)),
            "positive definite",
        ),
        (
            1.0,
            Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 3.0)),
            "triangle",
        ),
        (
            1.0,
            Matrix3::from_diagonal(&Vector3::new(f64::NAN, 1.0, 1.0)),
            "finite",
        ),
        (
            1.0,
            Matrix3::new(1.0, 0.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
            "symmetric",
        ),
        (0.0, Matrix3::identity(), "mass"),
        (-1.0, Matrix3::identity(), "mass"),
    ] {
        let mut b = ModelBuilder::new();
        let err = b
            .add_link(
                "bad",
                Some(LinkInertia {
                    mass,
                    center_of_mass: Vector3::zeros(),
                    inertia: m,
                }),
            )
            .unwrap_err();
        assert!(
            err.to_string().contains(needle) && err.to_string().contains("bad"),
            "{err}"
        );
    }
    // duplicate joint and loop-closure names (each kind its own namespace, as in URDF: a
    // joint may share a link's name)
    let mut b = ModelBuilder::new();
    let g = b.add_link("g", None).unwrap();
    let w = b.add_link("w", inertia(1.0, [1.0, 1.0, 1.0])).unwrap();
    let v = b.add_link("v", inertia(1.0, [1.0, 1.0, 1.0])).unwrap();
    b.add_joint("w", JointKind::Revolute, g, w, unit, Vector3::z())
        .unwrap();
    let err = b
        .add_joint("w", JointKind::Revolute, g, v, unit, Vector3::z())
        .unwrap_err();
    assert_eq!(err.to_string(), "two joints are named w");
    b.add_loop_closure("w", w, unit, v, unit, Vector3::z())
        .unwrap();
    let err = b
        .add_loop_closure("w", w, unit, v, unit, Vector3::z())
        .unwrap_err();
    assert_eq!(err.to_string(), "two loop closures are named w");
    // a link index the builder did not give
    let err = b
        .add_joint("x", JointKind::Revolute, g, LinkId(9), unit, Vector3::z())
        .unwrap_err();
    assert_eq!(err.to_string(), "joint x: refers to link index 9 of 3");
    let err = b
        .add_loop_closure("y", LinkId(3), unit, v, unit, Vector3::z())
        .unwrap_err();
    assert_eq!(err.to_string(), "joint y: refers to link index 3 of 3");
    // a joint origin or closure frame not finite, in its translation or its rotation
    let nan_rotation = Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::new_unchecked(Quaternion::new(f64::NAN, 0.0, 0.0, 0.0)),
    );
    let far = Isometry3::translation(0.0, f64::INFINITY, 0.0);
    for bad in [nan_rotation, far] {
        let err = b
            .add_joint("o", JointKind::Revolute, w, v, bad, Vector3::z())
            .unwrap_err();
        assert_eq!(err.to_string(), "joint o: origin must be finite");
        for (frame1, frame2) in [(bad, unit), (unit, bad)] {
            let err = b
                .add_loop_closure("f", w, frame1, v, frame2, Vector3::z())
                .unwrap_err();
            assert_eq!(err.to_string(), "joint f: closure frames must be finite");
        }
    }
    // the principal moments checked in any order they come, and the symmetry against the
    // tensor's own scale (a crank's 1e-4 kg·m² or a flywheel's 1e3)
    let refused = |m: Matrix3<f64>| {
        ModelBuilder::new()
            .add_link(
                "l",
                Some(LinkInertia {
                    mass: 1.0,
                    center_of_mass: Vector3::zeros(),
                    inertia: m,
                }),
            )
            .err()
            .map(|e| e.to_string())
    };
    for diag in [[3.0, 1.0, 1.0], [1.0, 3.0, 1.0], [1.0, 1.0, 3.0]] {
        let err = refused(Matrix3::from_diagonal(&Vector3::from(diag))).unwrap();
        assert!(err.contains("triangle"), "{diag:?}: {err}");
    }
    for diag in [
        [0.0, 1.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, 1.0, 0.0],
        [1.0, -1.0, 1.0],
    ] {
        let err = refused(Matrix3::from_diagonal(&Vector3::from(diag))).unwrap();
        assert!(err.contains("positive definite"), "{diag:?}: {err}");
    }
    let mut small = Matrix3::from_diagonal(&Vector3::new(1e-4, 1e-4, 1e-4));
    small[(0, 1)] = 1e-10;
    assert!(refused(small).unwrap().contains("symmetric"));
    let mut large = Matrix3::from_diagonal(&Vector3::new(1e3, 1e3, 1e3));
    large[(0, 1)] = 1e-10;
    assert_eq!(refused(large), None);
    // zero axis
    let mut b = ModelBuilder::new();
    let g = b.add_link("g", None).unwrap();
    let w = b.add_link("w", inertia(1.0, [1.0, 1.0, 1.0])).unwrap();
    let err = b
        .add_joint("j", JointKind::Revolute, g, w, unit, Vector3::zeros())
        .unwrap_err();
    assert!(err.to_string().contains("no direction"), "{err}");
    // a joint to itself
    let err = b
        .add_joint("k", JointKind::Revolute, w, w, unit, Vector3::z())
        .unwrap_err();
    assert!(err.to_string().contains("itself"), "{err}");
    // two roots
    let mut b = ModelBuilder::new();
    b.add_link("g1", None).unwrap();
    b.add_link("g2", None).unwrap();
    let err = b.build().unwrap_err();
    assert!(err.to_string().contains("exactly one root"), "{err}");
    // a link with two parents
    let mut b = ModelBuilder::new();
    let g = b.add_link("g", None).unwrap();
    let a = b.add_link("a", inertia(1.0, [1.0, 1.0, 1.0])).unwrap();
    let c = b.add_link("c", inertia(1.0, [1.0, 1.0, 1.0])).unwrap();
    b.add_joint("ga", JointKind::Revolute, g, a, unit, Vector3::z())
        .unwrap();
    b.add_joint("gc", JointKind::Revolute, g, c, unit, Vector3::z())
        .unwrap();
    b.add_joint("ac", JointKind::Revolute, a, c, unit, Vector3::z())
        .unwrap();
    let err = b.build().unwrap_err();
    assert!(err.to_string().contains("child of two joints"), "{err}");
    // a massless moving link
    let mut b = ModelBuilder::new();
    let g = b.add_link("g", None).unwrap();
    let a = b.add_link("ghost", None).unwrap();
    let c = b.add_link("c", inertia(1.0, [1.0, 1.0, 1.0])).unwrap();
    b.add_joint("ga", JointKind::Revolute, g, a, unit, Vector3::z())
        .unwrap();
    b.add_joint("ac", JointKind::Revolute, a, c, unit, Vector3::z())
        .unwrap();
    let err = b.build().unwrap_err();
    assert!(err.to_string().contains("ghost"), "{err}");
    // a cycle detached from the root
    let mut b = ModelBuilder::new();
    b.add_link("g", None).unwrap();
    let a = b.add_link("a", inertia(1.0, [1.0, 1.0, 1.0])).unwrap();
    let c = b.add_link("c", inertia(1.0, [1.0, 1.0, 1.0])).unwrap();
    b.add_joint("ac", JointKind::Revolute, a, c, unit, Vector3::z())
        .unwrap();
    b.add_joint("ca", JointKind::Revolute, c, a, unit, Vector3::z())
        .unwrap();
    let err = b.build().unwrap_err();
    assert!(err.to_string().contains("root"), "{err}");
    // the model has no cranktrain
    let mut b = ModelBuilder::new();
    b.add_link("g", None).unwrap();
    let err =
        vengine_multibody::cranktrain::CranktrainModel::from_model(b.build().unwrap()).unwrap_err();
    assert!(err.to_string().contains("crankshaft"), "{err}");
}

/// A parallelogram four-bar (crank and rocker of 0.1 m, base and coupler of 0.3 m) built about
/// `axis` (unit) with the loop closed at the coupler's far end: its joint origins are the
/// z-axis layout turned by the rotation taking z onto `axis` (translations only, so each
/// joint's axis is given as `axis` itself in its frame). Returns the model with the crank and
/// rocker turning at `omega` (rad/s) and the coupler not turning. The closure's frame on the
/// rocker lies 5 cm along the axis from the coupler's.
fn parallelogram_about(axis: Vector3<f64>, omega: f64) -> vengine_multibody::model::Model {
    let turn = UnitQuaternion::rotation_between(&Vector3::z(), &axis)
        .unwrap_or_else(UnitQuaternion::identity);
    let at = |x: f64, y: f64| {
        Isometry3::from_parts(
            (turn * Vector3::new(x, y, 0.0)).into(),
            UnitQuaternion::identity(),
        )
    };
    let mut b = ModelBuilder::new();
    let ground = b.add_link("ground", None).unwrap();
    let crank = b
        .add_link("crank", inertia(0.5, [2e-3, 3e-3, 4e-3]))
        .unwrap();
    let coupler = b
        .add_link("coupler", inertia(1.5, [5e-3, 6e-3, 7e-3]))
        .unwrap();
    let rocker = b
        .add_link("rocker", inertia(0.7, [3e-3, 4e-3, 5e-3]))
        .unwrap();
    b.add_joint(
        "crank",
        JointKind::Continuous,
        ground,
        crank,
        at(0.0, 0.0),
        axis,
    )
    .unwrap();
    b.add_joint(
        "coupler",
        JointKind::Continuous,
        crank,
        coupler,
        at(0.0, 0.1),
        axis,
    )
    .unwrap();
    b.add_joint(
        "rocker",
        JointKind::Continuous,
        ground,
        rocker,
        at(0.3, 0.0),
        axis,
    )
    .unwrap();
    // the rocker's frame 5 cm along the axis from the coupler's: the closure holds the plane
    // normal to its axis only
    let beside = Isometry3::translation(0.05 * axis.x, 0.05 * axis.y, 0.05 * axis.z) * at(0.0, 0.1);
    b.add_loop_closure("loop", coupler, at(0.3, 0.0), rocker, beside, axis)
        .unwrap();
    let mut model = b.build().unwrap();
    model
        .set_joint_states(&[
            ("crank", 0.0, omega),
            ("coupler", 0.0, -omega),
            ("rocker", 0.0, omega),
        ])
        .unwrap();
    model
}

/// The built model's names, joints and closures read back as the builder was given them, and
/// a joint state that is not finite is refused, naming the joint.
#[test]
fn a_built_four_bar_reads_back_as_given() {
    let model = &mut parallelogram_about(Vector3::z(), 2.0);
    assert_eq!(model.link_count(), 4);
    for (k, name) in ["ground", "crank", "coupler", "rocker"].iter().enumerate() {
        assert_eq!(model.link(name), Some(LinkId(k)));
        assert_eq!(model.link_name(LinkId(k)), *name);
    }
    // (in the tree's order, which need not be the builder's)
    let mut joints: Vec<(&str, usize, usize)> = model
        .joints()
        .iter()
        .map(|j| (j.name.as_str(), j.parent.0, j.child.0))
        .collect();
    joints.sort();
    assert_eq!(
        joints,
        [("coupler", 1, 2), ("crank", 0, 1), ("rocker", 0, 3)]
    );
    assert!(model
        .joints()
        .iter()
        .all(|j| j.kind == JointKind::Continuous && j.dof.is_some()));
    let closures: Vec<(&str, usize, usize)> = model
        .closures()
        .iter()
        .map(|c| (c.name.as_str(), c.link1.0, c.link2.0))
        .collect();
    assert_eq!(closures, [("loop", 2, 3)]);
    // closed at the start, whatever lies between the frames along the axis
    assert!(
        model.closure_residual() < 1e-15,
        "{}",
        model.closure_residual()
    );
    for (q, qd) in [(0.0, f64::NAN), (f64::INFINITY, 0.0)] {
        let err = model.set_joint_states(&[("rocker", q, qd)]).unwrap_err();
        assert_eq!(
            err.to_string(),
            format!("joint rocker: state ({q}, {qd}) must be finite")
        );
    }
}

/// A loop closure about x, y or an oblique axis holds its loop as about z: a parallelogram
/// four-bar under a constant torque T on its crank, whose effective inertia is the same at
/// every angle (the coupler translates on a circle: J = J_crank + J_rocker + m_coupler·L²),
/// turns its crank and rocker alike at α = T/J from ω₀, θ_n = ω₀·n·dt + α·dt²·n(n+1)/2 under
/// symplectic Euler, and its coupler not at all (the closure's constrained directions are
/// those normal to its axis, however the axis lies to the frames' x). Measured at dt = 1e-4 s
/// over 300 steps about z, x and (1, 0, 1)/√2: the crank within 1.3e-13 rad of θ_n and the
/// rocker within 8.1e-13 of it, held to 1e-11; the coupler's turn grows to 6.4e-7 rad and the
/// closure's residual to 1.9e-7 m (the soft closure under the load it carries), held to 1e-6
/// and 5e-7. (About (0.3, −0.5, 0.8) normalised the rocker falls 1.2e-6 rad behind the crank
/// in the first step; with the closure's frame turned so that its two constrained rows lie
/// along the four-bar's sides, 9e-19. `precise_step`'s one Gauss–Seidel pass solves the rows
/// in turn, exact where they do not couple, as on the axes above. Not a cold start: a first
/// step of 64 passes, as the cranktrain takes, leaves the rocker 1.5e-16 behind after it, yet
/// over 300 steps the lag still reaches 3.1e-6, as with one pass: the rows couple at every
/// step. Left: the cranktrain's closures are about z.)
#[test]
fn a_loop_closure_holds_about_axes_other_than_z() {
    let (omega, torque, crank_length) = (20.0, 5.0, 0.1f64);
    for axis in [
        Vector3::z(),
        Vector3::x(),
        Vector3::y(),
        Vector3::new(1.0, 0.0, 1.0).normalize(),
    ] {
        let mut model = parallelogram_about(axis, omega);
        let about = |name: &str| {
            let id = model.link(name).unwrap();
            model.inertia_about(id, axis)
        };
        let coupler_mass = model.mass(model.link("coupler").unwrap());
        let inertia = about("crank") + about("rocker") + coupler_mass * crank_length.powi(2);
        let alpha = torque / inertia;
        let crank = model.body_handle(model.link("crank").unwrap());
        let t = torque * axis;
        model.world.bodies[crank]
            .add_torque(rapier3d_f64::prelude::Vector::new(t.x, t.y, t.z), true);
        let dt = 1e-4;
        model.world.integration_parameters.dt = dt;
        for n in 1..=300 {
            model.step();
            let expected = omega * n as f64 * dt + alpha * dt * dt * (n * (n + 1)) as f64 / 2.0;
            let crank = model.joint_position("crank").unwrap();
            let rocker = model.joint_position("rocker").unwrap();
            let coupler = model.joint_position("coupler").unwrap();
            assert!(
                (crank - expected).abs() < 1e-11 && (rocker - crank).abs() < 1e-11,
                "{axis:?} step {n}: crank {crank}, rocker {rocker}, expected {expected}"
            );
            assert!(
                (coupler + crank).abs() < 1e-6,
                "{axis:?} step {n}: coupler {coupler}"
            );
        }
        assert!(model.closure_residual() < 5e-7, "{axis:?}");
    }
}
