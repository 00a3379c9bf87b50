//! The URDF writer and loader: what standard readers see, loop closures, the loader's
//! geometry on a hand-written file, and every rejection path.

use vengine_analytic::{CrankGeometry, Cranktrain, Engine, MassProperties, Mechanism, Strokes};
use vengine_multibody::na::Vector3;
use vengine_urdf::*;

fn appendix_a() -> Cranktrain {
    with_firing_order(&[1, 3, 4, 2])
}

/// The appendix A cylinder in an engine of this firing order (four-stroke, evenly fired).
fn with_firing_order(order: &[i64]) -> Cranktrain {
    let m = Mechanism::new(CrankGeometry {
        crank_radius: 0.027,
        rod_length: 0.13,
        crank_offset: 0.0,
        pin_offset: -0.005,
        bore: 0.072,
        compression_ratio: 10.0,
        rod_cg_from_big_end: 0.04,
    })
    .unwrap();
    let e = Engine::from_firing_order(m, Strokes::Four, order).unwrap();
    Cranktrain::new(
        e,
        MassProperties {
            piston_mass: 0.3,
            rod_mass: 0.4,
            rod_inertia: 1.5e-3,
            crankshaft_inertia: 1.0,
        },
    )
    .unwrap()
}

fn written() -> String {
    write_cranktrain(&CranktrainUrdf {
        name: "appendix-a",
        cranktrain: &appendix_a(),
    })
}

#[test]
fn standard_readers_see_a_tree_and_ignore_the_closures() {
    let robot = urdf_rs::read_from_string(&written()).unwrap();
    assert_eq!(robot.name, "appendix-a");
    // world, crankshaft, 4 rods, 4 pistons; crank, 4 big ends, 4 sliders
    assert_eq!(robot.links.len(), 10);
    assert_eq!(robot.joints.len(), 9);
    let crank = robot.joints.iter().find(|j| j.name == "crank").unwrap();
    assert_eq!(crank.axis.xyz.0, [0.0, 0.0, -1.0]);
    let rod = robot.links.iter().find(|l| l.name == "rod_3").unwrap();
    assert_eq!(rod.inertial.mass.value, 0.4);
    assert_eq!(rod.inertial.origin.xyz.0, [0.0, 0.04, 0.0]);
    assert_eq!(rod.inertial.inertia.izz, 1.5e-3);
    // the slender rod's assumed tensor about its other axes, as write_cranktrain documents
    assert_eq!(rod.inertial.inertia.ixx, 1.5e-3);
    assert_eq!(rod.inertial.inertia.iyy, 1.5e-3 / 20.0);
    // and urdf-rs writes it back without the closures (they are not URDF)
    let again = urdf_rs::write_to_string(&robot).unwrap();
    assert!(!again.contains("loop_joint"));
}

/// Any name writes a document that loads: markup characters escaped, and what XML 1.0 cannot
/// hold (an escape character, U+FFFE) replaced by U+FFFD, and "--" broken up in the header
/// comment (it ends a comment's grammar). Regressions (found by the `engine_file` fuzz
/// target): an engine named with TOML's `\e` escape, and one named `v8-cro&splane--example`,
/// wrote URDF that neither urdf-rs nor `vengine verify` could read.
#[test]
fn any_name_writes_a_loadable_document() {
    let name = "a\u{1b}b & <c> \"d\"\u{FFFE}\te--f---g";
    let text = write_cranktrain(&CranktrainUrdf {
        name,
        cranktrain: &appendix_a(),
    });
    let robot = urdf_rs::read_from_string(&text).unwrap();
    assert_eq!(robot.name, "a\u{FFFD}b & <c> \"d\"\u{FFFD}\te--f---g");
    assert_eq!(load_cranktrain(&text).unwrap().cylinder_count(), 4);
}

#[test]
fn loop_closures_are_read_back() {
    let closures = loop_closures(&written()).unwrap();
    assert_eq!(closures.len(), 4);
    for (i, c) in closures.iter().enumerate() {
        assert_eq!(c.name, format!("small_end_{}", i + 1));
        assert_eq!(c.link1, format!("rod_{}", i + 1));
        assert_eq!(c.link2, format!("piston_{}", i + 1));
        assert_eq!(c.frame1.translation.vector, Vector3::new(0.0, 0.13, 0.0));
        assert_eq!(c.axis, Vector3::new(0.0, 0.0, -1.0));
    }
}

/// At all-zero joint positions the written train is assembled at engine angle 0: every loop
/// closes, and each pin sits where the analytic kinematics put it.
#[test]
fn zero_configuration_is_assembled_at_tdc_of_cylinder_1() {
    let train = appendix_a();
    let model = load_model(&written()).unwrap();
    assert!(
        model.closure_residual() < 1e-15,
        "gap {}",
        model.closure_residual()
    );
    for i in 0..4 {
        let piston = model.link(&format!("piston_{}", i + 1)).unwrap();
        let y = model.body(piston).position().translation.y;
        let expected = train
            .engine()
            .evaluate_cylinder(i, 0.0, 0.0, 0.0)
            .pin_position;
        assert!((y - expected).abs() < 1e-15);
    }
}

/// The drawing is the mechanism: at engine angle 0, in an inline four and three, each crank web's box runs from the crank
/// axis to its pin, each rod's box from that pin to its piston's (a geometric construction on
/// the loaded model's poses, independent of how the writer placed them), every box as long as
/// the part it draws (K, L), and each piston's cylinder drawn a bore across.
#[test]
fn the_visuals_draw_the_parts_where_they_are() {
    use vengine_multibody::rapier::math::Vector;
    // an inline three's pins at 120° too (an inline four's at 0° and 180° hide a web turned
    // the wrong way)
    for order in [&[1, 3, 4, 2][..], &[1, 2, 3]] {
        let train = with_firing_order(order);
        let g = *train.engine().mechanism().geometry();
        let text = write_cranktrain(&CranktrainUrdf {
            name: "train",
            cranktrain: &train,
        });
        let robot = urdf_rs::read_from_string(&text).unwrap();
        let model = load_model(&text).unwrap();
        // a box's two ends along its own y axis, in the world, and its length
        let ends = |link: &str, visual: &urdf_rs::Visual| {
            let urdf_rs::Geometry::Box { size } = &visual.geometry else {
                panic!("{link}: not a box")
            };
            let (c, yaw) = (visual.origin.xyz.0, visual.origin.rpy.0[2]);
            assert_eq!(&visual.origin.rpy.0[..2], &[0.0, 0.0]);
            let half = 0.5 * size.0[1];
            let pose = model.body(model.link(link).unwrap()).position();
            let at = |sign: f64| {
                let p = pose.transform_point(Vector::new(
                    c[0] - sign * half * yaw.sin(),
                    c[1] + sign * half * yaw.cos(),
                    c[2],
                ));
                Vector3::new(p.x, p.y, p.z)
            };
            (at(-1.0), at(1.0), size.0[1])
        };
        let link = |name: &str| robot.links.iter().find(|l| l.name == name).unwrap();
        let webs = &link("crankshaft").visual;
        assert_eq!(webs.len(), order.len());
        for (i, web) in webs.iter().enumerate() {
            let n = i + 1;
            let (axis_end, pin, web) = ends("crankshaft", web);
            let rods = &link(&format!("rod_{n}")).visual;
            assert_eq!(rods.len(), 1);
            let (big_end, small_end, rod) = ends(&format!("rod_{n}"), &rods[0]);
            let piston = model
                .body(model.link(&format!("piston_{n}")).unwrap())
                .position();
            let piston = Vector3::new(
                piston.translation.x,
                piston.translation.y,
                piston.translation.z,
            );
            let z = train.engine().placements()[i].axial_position;
            assert!(
                (axis_end - Vector3::new(0.0, 0.0, z)).norm() < 1e-15,
                "web {n} {axis_end}"
            );
            assert!(
                (pin - big_end).norm() < 1e-15,
                "cylinder {n}: web {pin}, rod {big_end}"
            );
            assert!(
                (small_end - piston).norm() < 1e-15,
                "cylinder {n}: rod {small_end}, pin {piston}"
            );
            assert_eq!((web, rod), (g.crank_radius, g.rod_length));
            let bore = &link(&format!("piston_{n}")).visual;
            let urdf_rs::Geometry::Cylinder { radius, .. } = bore[0].geometry else {
                panic!("piston {n}: not a cylinder")
            };
            assert_eq!(radius, 0.5 * g.bore);
        }
    }
}

/// The header comment names the engine (its "--" broken up, which would end the comment)
/// and its dimensions, read back to the bit.
#[test]
fn the_header_says_what_engine_it_is() {
    let text = write_cranktrain(&CranktrainUrdf {
        name: "v--8",
        cranktrain: &appendix_a(),
    });
    let comment = &text[text.find("<!--").unwrap() + 4..text.find("-->").unwrap()];
    assert!(!comment.contains("--"), "{comment}");
    assert!(comment.contains("engine \"v- -8\""), "{comment}");
    let value = |symbol: &str| -> f64 {
        let from = comment.find(&format!("{symbol} = ")).unwrap() + symbol.len() + 3;
        comment[from..].split(' ').next().unwrap().parse().unwrap()
    };
    assert_eq!(value("K"), 0.027);
    assert_eq!(value("L"), 0.13);
    assert_eq!(value("O_t"), -0.005);
    assert_eq!(value("L_c"), 0.04);
}

/// The inertial origin's rpy is honoured: a tensor given in a frame turned 90° about z is the
/// rod's tensor with x and y swapped.
#[test]
fn inertial_rpy_rotates_the_tensor() {
    let urdf = r#"<robot name="r">
      <link name="g"/>
      <link name="bar"><inertial><origin xyz="0.1 0 0" rpy="0 0 1.5707963267948966"/>
        <mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="3" iyz="0" izz="3.5"/></inertial></link>
      <joint name="j" type="revolute"><parent link="g"/><child link="bar"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    </robot>"#;
    let model = load_model(urdf).unwrap();
    let bar = model.link("bar").unwrap();
    let about_x = model.inertia_about(bar, Vector3::x());
    let about_y = model.inertia_about(bar, Vector3::y());
    let about_z = model.inertia_about(bar, Vector3::z());
    assert!(
        (about_x - 3.0).abs() < 1e-12 && (about_y - 1.0).abs() < 1e-12,
        "{about_x} {about_y}"
    );
    assert!((about_z - 3.5).abs() < 1e-12);
    assert!((model.center_of_mass(bar) - Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-15);
}

#[test]
fn the_handwritten_urdf_loads_as_a_cranktrain() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/urdf/table-4-1-handwritten.urdf"
    ))
    .unwrap();
    let train = load_cranktrain(&text).unwrap();
    assert_eq!(train.cylinder_count(), 1);
    let model = train.model();
    assert!(model.joint("flywheel_mount").is_some());
    assert_eq!(model.closures().len(), 1);
}

fn rejected(urdf: &str, needle: &str) {
    let err = load_model(urdf).unwrap_err().to_string();
    assert!(err.contains(needle), "'{needle}' not in: {err}");
    assert!(!err.contains('\n'), "one line: {err}");
}

#[test]
fn rejections_name_what_and_why() {
    let head = r#"<robot name="r"><link name="g"/>
      <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#;
    let joint = r#"<joint name="j" type="continuous"><parent link="g"/><child link="a"/><axis xyz="0 0 1"/></joint>"#;
    rejected("<robot", "not a readable URDF");
    rejected(
        &format!(
            r#"{head}<joint name="j" type="floating"><parent link="g"/><child link="a"/></joint></robot>"#
        ),
        "type floating is not supported",
    );
    rejected(
        &format!(
            r#"{head}<joint name="j" type="continuous"><parent link="g"/><child link="zz"/></joint></robot>"#
        ),
        "zz",
    );
    rejected(
        &format!(
            r#"{head}{joint}<loop_joint name="c" type="revolute"><link1 link="a" xyz="0 0 0" rpy="0 0 0"/><link2 link="nope" xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/></loop_joint></robot>"#
        ),
        "loop_joint c refers to link nope",
    );
    rejected(
        &format!(
            r#"{head}{joint}<loop_joint name="c" type="spherical"><link1 link="a"/><link2 link="g"/><axis xyz="0 0 1"/></loop_joint></robot>"#
        ),
        "type spherical is not supported",
    );
    rejected(
        &format!(
            r#"{head}{joint}<loop_joint name="c" type="revolute"><link1 link="a"/><link2 link="g"/></loop_joint></robot>"#
        ),
        "needs an <axis",
    );
    rejected(
        &format!(
            r#"{head}{joint}<loop_joint name="c" type="revolute"><link1 link="a" xyz="0 x 0"/><link2 link="g"/><axis xyz="0 0 1"/></loop_joint></robot>"#
        ),
        "x is not a finite number",
    );
    rejected(
        &format!(
            r#"{head}{joint}<loop_joint name="c" type="revolute"><link1 link="a" xyz="0 0"/><link2 link="g"/><axis xyz="0 0 1"/></loop_joint></robot>"#
        ),
        "needs three numbers",
    );
    rejected(
        &format!(
            r#"{head}{joint}<loop_joint name="c" type="revolute"><link2 link="g"/><axis xyz="0 0 1"/></loop_joint></robot>"#
        ),
        "needs a <link1",
    );
    rejected(
        &format!(r#"{head}{joint}<loop_joint name="c" type="revolute"/></robot>"#),
        "is empty",
    );
    rejected(
        &format!(
            r#"{head}{joint}<loop_joint name="c" type="revolute"><link1 link="a"/><link2 link="g"/><axis xyz="0 0 0"/></loop_joint></robot>"#
        ),
        "axis has no direction",
    );
    rejected(
        &format!(
            r#"{head}<joint name="j" type="continuous"><origin xyz="nan 0 0"/><parent link="g"/><child link="a"/><axis xyz="0 0 1"/></joint></robot>"#
        ),
        "finite",
    );
    // each pose's numbers alone: the loader names the element (the model builder's own check,
    // behind it, would name only the rapier body)
    let link = |origin: &str| {
        format!(
            r#"<robot name="r"><link name="g"/><link name="a"><inertial><origin {origin}/><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>{joint}</robot>"#
        )
    };
    for origin in [r#"xyz="0 inf 0""#, r#"rpy="0 0 nan""#] {
        rejected(&link(origin), "link a: inertial origin must be finite");
    }
    for (origin, axis) in [
        (r#"xyz="0 0 -inf""#, "0 0 1"),
        (r#"rpy="nan 0 0""#, "0 0 1"),
        ("", "0 nan 1"),
    ] {
        rejected(
            &format!(
                r#"{head}<joint name="j" type="continuous"><origin {origin}/><parent link="g"/><child link="a"/><axis xyz="{axis}"/></joint></robot>"#
            ),
            "joint j: origin and axis must be finite",
        );
    }
    // a moving link without mass
    rejected(
        r#"<robot name="r"><link name="g"/><link name="a"/><joint name="j" type="continuous"><parent link="g"/><child link="a"/><axis xyz="0 0 1"/></joint></robot>"#,
        "link a: a moving link needs a mass",
    );
    // not a cranktrain
    let err = load_cranktrain(&format!("{head}{joint}</robot>"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("not a vengine cranktrain"), "{err}");
}

/// A URDF that loads but is not a cranktrain is refused, each of the structure's conditions
/// alone: the crank joint fixed, or turning a link other than the crankshaft; its axis off the
/// crankshaft's; a big end fixed, or hung off another link.
#[test]
fn a_urdf_not_shaped_as_a_cranktrain_is_refused() {
    let text = written();
    let refused = |urdf: String, needle: &str| {
        let e = load_cranktrain(&urdf).unwrap_err().to_string();
        assert!(
            e.contains(needle) && !e.contains('\n'),
            "'{needle}' not in: {e}"
        );
    };
    let once = |from: &str, to: &str| {
        assert_eq!(text.matches(from).count(), 1, "{from}");
        text.replace(from, to)
    };
    assert!(load_cranktrain(&text).is_ok());
    refused(
        once(
            r#"<joint name="crank" type="continuous">"#,
            r#"<joint name="crank" type="fixed">"#,
        ),
        "joint crank must turn link crankshaft",
    );
    // a flywheel between the crank joint and the crankshaft
    let flywheel = r#"<link name="flywheel"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="flywheel_mount" type="fixed"><parent link="flywheel"/><child link="crankshaft"/></joint>
  <link name="world"/>"#;
    let crank_child = "    <parent link=\"world\"/>\n    <child link=\"crankshaft\"/>";
    refused(
        once(
            crank_child,
            "    <parent link=\"world\"/>\n    <child link=\"flywheel\"/>",
        )
        .replace("<link name=\"world\"/>", flywheel),
        "joint crank must turn link crankshaft",
    );
    // the crank's axis tilted off the crankshaft's z by 0.1 rad: in the world its z stays
    // −1/√1.01 and its y, 0.1/√1.01 turned by the crank frame's small yaw, rounds to 0.0995
    let tilted = {
        let at = text.find(r#"<joint name="crank""#).unwrap();
        let axis = at + text[at..].find(r#"<axis xyz="0 0 -1"/>"#).unwrap();
        format!(
            "{}<axis xyz=\"0 0.1 -1\"/>{}",
            &text[..axis],
            &text[axis + 21..]
        )
    };
    refused(tilted, "0.0995, -0.9950) must be parallel to (0, 0, 1)");
    refused(
        once(
            r#"<joint name="big_end_2" type="continuous">"#,
            r#"<joint name="big_end_2" type="fixed">"#,
        ),
        "joint big_end_2 must hinge rod_2 on the crankshaft",
    );
    // big end 2 hung off a counterweight fixed to the crankshaft instead of the crankshaft
    let at = text.find(r#"<joint name="big_end_2""#).unwrap();
    let parent = at + text[at..].find(r#"<parent link="crankshaft"/>"#).unwrap();
    let counterweight = r#"<link name="counterweight"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="counterweight_mount" type="fixed"><parent link="crankshaft"/><child link="counterweight"/></joint>
  "#;
    let hung = format!(
        "{}{counterweight}{}<parent link=\"counterweight\"/>{}",
        &text[..at],
        &text[at..parent],
        &text[parent + r#"<parent link="crankshaft"/>"#.len()..]
    );
    refused(hung, "joint big_end_2 must hinge rod_2 on the crankshaft");
    // within one element (the first after `element`), `from` replaced by `to`
    let within = |element: &str, from: &str, to: &str| {
        let at = text.find(element).unwrap();
        let here = at + text[at..].find(from).unwrap();
        format!("{}{to}{}", &text[..here], &text[here + from.len()..])
    };
    let slider = r#"<joint name="slider_2""#;
    refused(
        within(slider, r#"type="prismatic""#, r#"type="revolute""#),
        "joint slider_2 must slide piston_2 on the fixed root",
    );
    refused(
        within(
            slider,
            r#"<parent link="world"/>"#,
            r#"<parent link="crankshaft"/>"#,
        ),
        "joint slider_2 must slide piston_2 on the fixed root",
    );
    refused(
        within(slider, r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 1 0.1"/>"#),
        "joint slider_2 axis (0.0000, 0.9950, 0.0995) must be normal to the crank axis z",
    );
    // the loop closure from rod 2 to piston 3
    refused(
        within(
            r#"<loop_joint name="small_end_2""#,
            r#"link="piston_2""#,
            r#"link="piston_3""#,
        ),
        "loop closure small_end_2 must join rod_2 (first) to piston_2 (second)",
    );
}
