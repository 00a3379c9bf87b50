//! Engine → URDF.

use std::f64::consts::PI;
use std::fmt::Write;
use vengine_analytic::Cranktrain;

/// Cylinder pitch along the crankshaft of an engine that does not place its cylinders, in
/// bores (the spacing does not enter the planar dynamics).
pub const CYLINDER_PITCH_BORES: f64 = vengine_analytic::DEFAULT_CYLINDER_PITCH_BORES;

/// The inputs of [`write_cranktrain`].
#[derive(Debug, Clone, Copy)]
pub struct CranktrainUrdf<'a> {
    /// The robot name.
    pub name: &'a str,
    /// The engine with its masses.
    pub cranktrain: &'a Cranktrain,
}

fn num(v: f64) -> String {
    // Shortest round-trip form; exponents for very small or large magnitudes.
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v:?}")
    }
}

fn xyz(v: [f64; 3]) -> String {
    format!("{} {} {}", num(v[0]), num(v[1]), num(v[2]))
}

/// `s` with the characters XML 1.0 cannot hold at all replaced by U+FFFD.
fn xml_chars(s: &str) -> String {
    s.chars()
        .map(|c| match c {
            '\t' | '\n' | '\r' => c,
            c if (c as u32) < 0x20 => '\u{FFFD}',
            '\u{FFFE}' | '\u{FFFF}' => '\u{FFFD}',
            c => c,
        })
        .collect()
}

/// Text for inside an XML comment: what XML cannot hold replaced (as in [`escape`]), and no
/// "--", which ends a comment's grammar (markup characters need no escape there).
fn comment_text(s: &str) -> String {
    let mut text = xml_chars(s);
    while text.contains("--") {
        text = text.replace("--", "- -");
    }
    text
}

/// Text for an XML attribute: the markup characters escaped, and the characters XML 1.0
/// cannot hold at all (control characters other than tab, newline and carriage return; the
/// noncharacters U+FFFE and U+FFFF) replaced by U+FFFD, so that any name writes a document
/// that loads.
fn escape(s: &str) -> String {
    xml_chars(s)
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn inertial(out: &mut String, com: [f64; 3], mass: f64, diag: [f64; 3]) {
    let _ = writeln!(out, "    <inertial>");
    let _ = writeln!(out, "      <origin xyz=\"{}\" rpy=\"0 0 0\"/>", xyz(com));
    let _ = writeln!(out, "      <mass value=\"{}\"/>", num(mass));
    let _ = writeln!(
        out,
        "      <inertia ixx=\"{}\" ixy=\"0\" ixz=\"0\" iyy=\"{}\" iyz=\"0\" izz=\"{}\"/>",
        num(diag[0]),
        num(diag[1]),
        num(diag[2])
    );
    let _ = writeln!(out, "    </inertial>");
}

fn visual_box(out: &mut String, center: [f64; 3], yaw: f64, size: [f64; 3], rgba: &str) {
    let _ = writeln!(out, "    <visual>");
    let _ = writeln!(
        out,
        "      <origin xyz=\"{}\" rpy=\"0 0 {}\"/>",
        xyz(center),
        num(yaw)
    );
    let _ = writeln!(
        out,
        "      <geometry><box size=\"{}\"/></geometry>",
        xyz(size)
    );
    let _ = writeln!(
        out,
        "      <material name=\"{rgba}\"><color rgba=\"{rgba}\"/></material>"
    );
    let _ = writeln!(out, "    </visual>");
}

/// The engine's cranktrain as URDF text.
///
/// Frames (the engine frame of [`vengine_analytic::Placement`]): origin at the crank centre, y
/// up along a bank-0 cylinder towards its head, x across, z along the crankshaft; rotations in
/// the thesis' positive (clockwise) direction are about −z, so every revolute axis is
/// `0 0 -1`. Each cylinder sits at its axial position, its slider turned by its bank angle
/// (yaw −β). Links `world`, `crankshaft`, and per cylinder `rod_<i>`, `piston_<i>`; joints
/// `crank`, `big_end_<i>`, `slider_<i>`; loop joints `small_end_<i>`. At all-zero joint
/// positions the train is assembled at engine angle 0 (cylinder 1 at TDC): the crank joint's
/// coordinate is the engine angle θ, each slider's the pin's travel from its θ = 0 position
/// towards the head. Each crank pin sits at its pin angle ([`vengine_analytic::Engine::pin_angle`])
/// from cylinder 1's.
///
/// Masses: the rod's centre of mass at L_c on its axis, I_zz = rod inertia; I_xx = I_zz and
/// I_yy = I_zz/20 are assumptions (a slender rod; they do not enter the planar motion). The
/// piston assembly is a point mass on the pin (its tensor is a nominal sphere's). The
/// crankshaft's mass is not in the engine file and does not enter its motion about a fixed
/// axis; 1 kg is written.
pub fn write_cranktrain(input: &CranktrainUrdf<'_>) -> String {
    let train = input.cranktrain;
    let engine = train.engine();
    let m = engine.mechanism();
    let g = m.geometry();
    let parts = train.cylinder().masses();
    let (k, l, lc) = (g.crank_radius, g.rod_length, g.rod_cg_from_big_end);
    let offset = m.total_offset();
    let phi_tdc = m.obliquity_tdc();
    let placements = engine.placements();
    // the crank frame at θ = 0: turned clockwise so that cylinder 1's pin is on its +y
    let crank_zero = placements[0].bank_angle + phi_tdc;

    let mut out = String::new();
    let _ = writeln!(out, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        out,
        "<!-- The cranktrain of engine \"{}\", written by vengine {}.",
        comment_text(input.name),
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(out, "     Frame: origin at the crank centre, y up a bank-0 cylinder, x across, z along the crankshaft.");
    let _ = writeln!(out, "     Positive rotation (the thesis' clockwise) is about -z. All joints at zero: engine angle 0,");
    let _ = writeln!(
        out,
        "     cylinder 1 at TDC. The crank joint's coordinate is the engine angle."
    );
    let _ = writeln!(
        out,
        "     K = {} m, L = {} m, total offset O_t = {} m, L_c = {} m, phi_TDC = {} rad.",
        num(k),
        num(l),
        num(offset),
        num(lc),
        num(phi_tdc)
    );
    let _ = writeln!(out, "     Loop closures (rod small end to piston pin) are <loop_joint> elements, which standard URDF");
    let _ = writeln!(
        out,
        "     readers ignore; see the vengine-urdf documentation. -->"
    );
    let _ = writeln!(out, "<robot name=\"{}\">", escape(input.name));
    let _ = writeln!(out, "  <link name=\"world\"/>");

    // Crankshaft.
    let _ = writeln!(out, "  <link name=\"crankshaft\">");
    let j = parts.crankshaft_inertia;
    inertial(&mut out, [0.0; 3], 1.0, [j, j, j]);
    for (i, placement) in placements.iter().enumerate() {
        // crank web from the axis to the pin, at the pin's angle in the crank frame
        let pin = engine.pin_angle(i);
        let (s, c) = pin.sin_cos();
        visual_box(
            &mut out,
            [0.5 * k * s, 0.5 * k * c, placement.axial_position],
            -pin,
            [0.3 * g.bore, k, 0.1 * g.bore],
            "0.6 0.6 0.65 1",
        );
    }
    let _ = writeln!(out, "  </link>");
    let _ = writeln!(out, "  <joint name=\"crank\" type=\"continuous\">");
    let _ = writeln!(
        out,
        "    <origin xyz=\"0 0 0\" rpy=\"0 0 {}\"/>",
        num(-crank_zero)
    );
    let _ = writeln!(out, "    <parent link=\"world\"/>");
    let _ = writeln!(out, "    <child link=\"crankshaft\"/>");
    let _ = writeln!(out, "    <axis xyz=\"0 0 -1\"/>");
    let _ = writeln!(out, "  </joint>");

    let mut closures = String::new();
    for (i, placement) in placements.iter().enumerate() {
        let n = i + 1;
        let z = placement.axial_position;
        let bank = placement.bank_angle;
        let start = engine.evaluate_cylinder(i, 0.0, 0.0, 0.0);
        let tau0 = start.rod_angle;
        // Rod.
        let _ = writeln!(out, "  <link name=\"rod_{n}\">");
        let ig = parts.rod_inertia;
        inertial(
            &mut out,
            [0.0, lc, 0.0],
            parts.rod_mass,
            [ig, ig / 20.0, ig],
        );
        visual_box(
            &mut out,
            [0.0, 0.5 * l, 0.0],
            0.0,
            [0.15 * g.bore, l, 0.08 * g.bore],
            "0.35 0.45 0.8 1",
        );
        let _ = writeln!(out, "  </link>");
        // At θ = 0 the crank frame is turned clockwise by β_1 + φ_TDC and cylinder i's pin is
        // clockwise by its pin angle γ_i from the crank frame's +y; the rod, at τ_i(0) in its
        // bank, points clockwise by β_i + τ_i(0) in the engine frame, i.e. by
        // β_i + τ_i(0) − β_1 − φ_TDC from the crank frame (yaw is counter-clockwise, hence the
        // sign).
        let (s, c) = engine.pin_angle(i).sin_cos();
        let _ = writeln!(out, "  <joint name=\"big_end_{n}\" type=\"continuous\">");
        let _ = writeln!(
            out,
            "    <origin xyz=\"{}\" rpy=\"0 0 {}\"/>",
            xyz([k * s, k * c, z]),
            num(crank_zero - bank - tau0)
        );
        let _ = writeln!(out, "    <parent link=\"crankshaft\"/>");
        let _ = writeln!(out, "    <child link=\"rod_{n}\"/>");
        let _ = writeln!(out, "    <axis xyz=\"0 0 -1\"/>");
        let _ = writeln!(out, "  </joint>");
        // Piston.
        let _ = writeln!(out, "  <link name=\"piston_{n}\">");
        let mp = parts.piston_mass;
        let r2 = (0.5 * g.bore).powi(2);
        inertial(
            &mut out,
            [0.0; 3],
            mp,
            [0.4 * mp * r2, 0.4 * mp * r2, 0.4 * mp * r2],
        );
        let _ = writeln!(out, "    <visual>");
        let _ = writeln!(
            out,
            "      <origin xyz=\"{}\" rpy=\"{} 0 0\"/>",
            xyz([g.pin_offset, 0.25 * g.bore, 0.0]),
            num(PI / 2.0)
        );
        let _ = writeln!(
            out,
            "      <geometry><cylinder radius=\"{}\" length=\"{}\"/></geometry>",
            num(0.5 * g.bore),
            num(0.7 * g.bore)
        );
        let _ = writeln!(
            out,
            "      <material name=\"0.75 0.75 0.7 1\"><color rgba=\"0.75 0.75 0.7 1\"/></material>"
        );
        let _ = writeln!(out, "    </visual>");
        let _ = writeln!(out, "  </link>");
        let _ = writeln!(out, "  <joint name=\"slider_{n}\" type=\"prismatic\">");
        // the pin's θ = 0 position (−O_t, x_pin) in the bank's frame, turned into the engine's
        let (sb, cb) = bank.sin_cos();
        let (px, py) = (-offset, start.pin_position);
        let _ = writeln!(
            out,
            "    <origin xyz=\"{}\" rpy=\"0 0 {}\"/>",
            xyz([px * cb + py * sb, -px * sb + py * cb, z]),
            num(-bank)
        );
        let _ = writeln!(out, "    <parent link=\"world\"/>");
        let _ = writeln!(out, "    <child link=\"piston_{n}\"/>");
        let _ = writeln!(out, "    <axis xyz=\"0 1 0\"/>");
        let _ = writeln!(
            out,
            "    <limit lower=\"{}\" upper=\"{}\" effort=\"1e9\" velocity=\"1e3\"/>",
            num(m.pin_position_bdc() - start.pin_position),
            num(m.pin_position_tdc() - start.pin_position)
        );
        let _ = writeln!(out, "  </joint>");
        let _ = writeln!(
            closures,
            "  <loop_joint name=\"small_end_{n}\" type=\"revolute\">"
        );
        let _ = writeln!(
            closures,
            "    <link1 link=\"rod_{n}\" xyz=\"0 {} 0\" rpy=\"0 0 0\"/>",
            num(l)
        );
        let _ = writeln!(
            closures,
            "    <link2 link=\"piston_{n}\" xyz=\"0 0 0\" rpy=\"0 0 0\"/>"
        );
        let _ = writeln!(closures, "    <axis xyz=\"0 0 -1\"/>");
        let _ = writeln!(closures, "  </loop_joint>");
    }
    out.push_str(&closures);
    let _ = writeln!(out, "</robot>");
    out
}
