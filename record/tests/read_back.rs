//! A cranktrain animation read back from its `.rrd` file, as the viewer will load it: the
//! values under each entity at each step, checked against constructions that do not use the
//! analytic crate's kinematics or torque. The drawing's own tests check its frames in f64
//! before logging; these check what reaches the file (the entity each value goes to, the
//! timelines, the rotation sense of the logged transforms, the units of the curves, the
//! torque's sign), to the f32 precision Rerun stores transforms in.

use std::collections::BTreeSet;
use std::f64::consts::PI;
use vengine_analytic::{
    CrankGeometry, Cranktrain, Engine, MassProperties, Mechanism, Placement, Strokes,
};
use vengine_record::{
    animate, blueprint, open, AnimationOptions, RecordedValues, Sample, Scene, Sink,
};

/// An offset crank (crank offset 8 mm, pin offset 4 mm) so that every sign the offsets carry
/// shows, on a four-cylinder 1-3-4-2 engine (its banks placed in `recorded`).
const GEOMETRY: CrankGeometry = CrankGeometry {
    crank_radius: 0.027,
    rod_length: 0.11,
    crank_offset: 0.008,
    pin_offset: 0.004,
    bore: 0.072,
    compression_ratio: 10.0,
    rod_cg_from_big_end: 0.04,
};

const MASSES: MassProperties = MassProperties {
    piston_mass: 0.3,
    rod_mass: 0.4,
    rod_inertia: 1.5e-3,
    crankshaft_inertia: 0.08,
};

const RPM: f64 = 3000.0;

/// The values of samples.
fn values<T: Copy>(samples: &[Sample<T>]) -> Vec<T> {
    samples.iter().map(|s| s.value).collect()
}

/// The derivative of samples `y` a step `h` apart at their interior point `k` (two points in
/// from either end), by the five-point stencil (error of order h⁴).
fn derivative(y: &[f64], k: usize, h: f64) -> f64 {
    (y[k - 2] - 8.0 * y[k - 1] + 8.0 * y[k + 1] - y[k + 2]) / (12.0 * h)
}

fn largest(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a: f64, x| a.max(x.abs()))
}

/// The animation of one revolution at 1° steps, written by `open` and `animate` as the
/// command line does to a file of its own (`name`: the tests run at once), and read back.
fn recorded(name: &str) -> (Scene, RecordedValues, usize) {
    // two banks 60° apart (a V4), 90 mm apart along the crankshaft: every frame's place shows
    let placements: Vec<Placement> = (0..4)
        .map(|i| Placement {
            bank_angle: if i % 2 == 0 { -PI / 6.0 } else { PI / 6.0 },
            axial_position: -0.09 * i as f64,
        })
        .collect();
    let engine = Engine::from_firing_order(
        Mechanism::new(GEOMETRY).unwrap(),
        Strokes::Four,
        &[1, 3, 4, 2],
    )
    .unwrap()
    .with_placements(&placements)
    .unwrap();
    let scene = Scene::new(Cranktrain::new(engine, MASSES).unwrap(), None, None).unwrap();
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join(format!("read-back-{name}.rrd"));
    let _ = std::fs::remove_file(&path);
    let rec = open(
        "vengine-test",
        "read back",
        &Sink::File(path.clone()),
        blueprint(false, &[]),
    )
    .unwrap();
    let options = AnimationOptions {
        rpm: RPM,
        revolutions: 1.0,
        step_deg: 1,
    };
    let summary = animate(&rec, &scene, &options).unwrap();
    drop(rec);
    (scene, RecordedValues::read(&path).unwrap(), summary.frames)
}

/// Each step is on both timelines (its angle in whole degrees, its time θ/ω), every
/// cylinder's bodies and curves are there at every step, and the bodies' shapes and the
/// curves' names once, static.
#[test]
fn every_step_is_on_both_timelines_with_every_body_and_curve() {
    let (_, r, frames) = recorded("timelines");
    assert_eq!(frames, 361);
    let omega = RPM * PI / 30.0;
    let mut entities = 0;
    fn steps<T>(t: &[Sample<T>]) -> Vec<(i64, i64)> {
        t.iter().map(|s| (s.crank_angle, s.time_ns)).collect()
    }
    let tracks = (r.scalars.iter().map(|(e, t)| (e, steps(t))))
        .chain(r.translations.iter().map(|(e, t)| (e, steps(t))))
        .chain(r.rotations.iter().map(|(e, t)| (e, steps(t))));
    for (entity, steps) in tracks {
        entities += 1;
        assert_eq!(steps.len(), 361, "{entity}");
        for (k, (angle, time)) in steps.into_iter().enumerate() {
            assert_eq!(angle, k as i64, "{entity}");
            // θ/ω in whole nanoseconds (Rerun's duration), to the nanosecond
            let expected = (k as f64).to_radians() / omega * 1e9;
            assert!(
                (time as f64 - expected).abs() <= 1.0,
                "{entity} at {k}°: {time} ns"
            );
        }
    }
    for c in 1..=4 {
        for body in ["crank", "rod", "piston"] {
            let path = format!("engine/cylinder_{c}/{body}");
            assert!(
                r.translations.contains_key(&path) || r.rotations.contains_key(&path),
                "{path}"
            );
        }
        for (series, _) in vengine_record::SERIES {
            assert!(r
                .scalars
                .contains_key(&format!("plots/{series}/cylinder_{c}")));
        }
    }
    assert!(r.scalars.contains_key("plots/inertia_torque_nm/total"));
    // 4 cylinders × (6 curves, the crank's rotation, the rod's translation and rotation, the
    // piston's translation), and the total
    assert_eq!(entities, 4 * 10 + 1);
    // static: the recording's properties, the engine's view coordinates, each cylinder's place
    // and its drawn bodies, and every curve's name
    let mut expected: BTreeSet<String> = ["__properties", "engine"].map(String::from).into();
    for c in 1..=4 {
        expected.insert(format!("engine/cylinder_{c}"));
        for part in [
            "axis",
            "bore",
            "offset_line",
            "crank/journal",
            "crank/pin",
            "crank/web",
            "rod/body",
            "piston/body",
            "piston/pin",
        ] {
            expected.insert(format!("engine/cylinder_{c}/{part}"));
        }
    }
    expected.extend(r.scalars.keys().cloned());
    assert_eq!(r.statics.keys().cloned().collect::<BTreeSet<_>>(), expected);
}

/// The logged bodies join where the mechanism does: from each cylinder's logged crank
/// rotation its pin K·(sin ψ, cos ψ) (the crank turning clockwise, 1° a step), the logged rod
/// reaching it from its centre of mass at its logged angle, its small end on the logged
/// piston's pin, on the offset line x = −(O_c + O_t). And the curves are those bodies': the
/// piston's position from TDC is √((L + K)² − O²) less its pin's height; the rod angle the
/// rod's from the cylinder axis (°); the volume the clearance, V_s/(ε − 1), and the bore's
/// area times the position (cm³), with V_s the bore's area times the offset stroke
/// √((L + K)² − O²) − √((L − K)² − O²); the velocity and the acceleration the position's
/// derivatives in time.
#[test]
fn the_logged_bodies_join_and_the_curves_are_theirs() {
    let (_, r, _) = recorded("bodies");
    let g = GEOMETRY;
    let (k_r, l, lc) = (g.crank_radius, g.rod_length, g.rod_cg_from_big_end);
    let offset = g.crank_offset + g.pin_offset;
    let tdc_height = ((l + k_r).powi(2) - offset.powi(2)).sqrt();
    let area = PI / 4.0 * g.bore * g.bore;
    let stroke = tdc_height - ((l - k_r).powi(2) - offset.powi(2)).sqrt();
    let clearance = area * stroke / (g.compression_ratio - 1.0);
    let dt = 1f64.to_radians() / (RPM * PI / 30.0);
    // f32 positions of up to ~0.15 m (an ulp 1.5e-8 m): measured 1.3e-8 m at most
    let f32_slack = 5e-8;
    for c in 1..=4 {
        let body = |name: &str| format!("engine/cylinder_{c}/{name}");
        let crank: Vec<f64> = values(&r.rotations[&body("crank")]);
        let rod_at: Vec<[f64; 3]> = values(&r.translations[&body("rod")]);
        let rod_turn: Vec<f64> = values(&r.rotations[&body("rod")]);
        let piston: Vec<[f64; 3]> = values(&r.translations[&body("piston")]);
        let series = |name: &str| r.scalar(&format!("plots/{name}/cylinder_{c}")).unwrap();
        let position = series("piston_position_m");
        let velocity = series("piston_velocity_m_s");
        let acceleration = series("piston_acceleration_m_s2");
        let (rod_angle, volume) = (series("rod_angle_deg"), series("cylinder_volume_cm3"));
        for k in 0..361 {
            // clockwise positive, logged as a rotation about +z by its negative
            let psi = -crank[k];
            if k > 0 {
                let turned = (psi - -crank[k - 1]).rem_euclid(2.0 * PI);
                // two f32 angles of up to 4π (an ulp 9.5e-7): measured 8.5e-7
                assert!(
                    (turned - 1f64.to_radians()).abs() < 2e-6,
                    "cylinder {c} at {k}°"
                );
            }
            let crank_pin = (k_r * psi.sin(), k_r * psi.cos());
            let tau = -rod_turn[k];
            // the rod's axis, big end to small end, at τ clockwise from the cylinder's
            let axis = (tau.sin(), tau.cos());
            let big_end = (rod_at[k][0] - lc * axis.0, rod_at[k][1] - lc * axis.1);
            let small_end = (big_end.0 + l * axis.0, big_end.1 + l * axis.1);
            let piston_pin = (piston[k][0] - g.pin_offset, piston[k][1]);
            let apart = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).hypot(a.1 - b.1);
            assert!(
                apart(big_end, crank_pin) < f32_slack,
                "cylinder {c} at {k}°"
            );
            assert!(
                apart(small_end, piston_pin) < f32_slack,
                "cylinder {c} at {k}°"
            );
            assert!((piston_pin.0 + offset).abs() < f32_slack);
            assert_eq!((rod_at[k][2], piston[k][2]), (0.0, 0.0));
            // the curves from the bodies
            let x = tdc_height - piston_pin.1;
            assert!((position[k] - x).abs() < f32_slack, "cylinder {c} at {k}°");
            let tau_from_pins = (piston_pin.0 - crank_pin.0).atan2(piston_pin.1 - crank_pin.1);
            // the pins' f32 positions over the rod's 0.11 m: measured 6.3e-6°
            assert!(
                (rod_angle[k] - tau_from_pins.to_degrees()).abs() < 3e-5,
                "cylinder {c} at {k}°: {} against {}",
                rod_angle[k],
                tau_from_pins.to_degrees()
            );
            let v = (clearance + area * position[k]) * 1e6;
            // measured 2.9e-16 of it
            assert!((volume[k] - v).abs() < 1e-14 * v, "cylinder {c} at {k}°");
        }
        // the derivatives in time, from the logged curve itself (f64): the stencil's error
        // (h⁴) measured 9.2e-9 and 1.5e-8 of the peaks
        let (top_v, top_a) = (largest(&velocity), largest(&acceleration));
        for k in 2..359 {
            let dv = derivative(&position, k, dt) - velocity[k];
            let da = derivative(&velocity, k, dt) - acceleration[k];
            assert!(dv.abs() < 1e-7 * top_v, "cylinder {c} at {k}°: {dv}");
            assert!(da.abs() < 1e-7 * top_a, "cylinder {c} at {k}°: {da}");
        }
    }
}

/// The torque curves balance the parts' energy: at a constant speed the work of each
/// cylinder's logged inertia torque from one step to another, ∫T dθ (Simpson's rule over
/// pairs of steps), is the loss of E, the kinetic energy of its piston and rod (½·m_p·v_p² +
/// ½·m_r·|v_G|² + ½·I_G·τ̇²), every velocity differentiated from the logged bodies'
/// positions and angles; and the total is the cylinders' sum.
#[test]
fn the_logged_torque_balances_the_logged_bodies_energy() {
    let (_, r, _) = recorded("energy");
    let m = MASSES;
    let omega = RPM * PI / 30.0;
    let h = 1f64.to_radians();
    let dt = h / omega;
    let mut sum = vec![0.0; 361];
    for c in 1..=4 {
        let body = |name: &str| format!("engine/cylinder_{c}/{name}");
        let rod_at: Vec<[f64; 3]> = values(&r.translations[&body("rod")]);
        let rod_turn: Vec<f64> = values(&r.rotations[&body("rod")]);
        let piston: Vec<[f64; 3]> = values(&r.translations[&body("piston")]);
        let torque = r
            .scalar(&format!("plots/inertia_torque_nm/cylinder_{c}"))
            .unwrap();
        let coordinate = |v: &[[f64; 3]], i: usize| v.iter().map(|p| p[i]).collect::<Vec<_>>();
        let (piston_y, rod_x, rod_y) = (
            coordinate(&piston, 1),
            coordinate(&rod_at, 0),
            coordinate(&rod_at, 1),
        );
        let energy = |k: usize| {
            let vp = derivative(&piston_y, k, dt);
            let (vx, vy) = (derivative(&rod_x, k, dt), derivative(&rod_y, k, dt));
            let spin = derivative(&rod_turn, k, dt);
            0.5 * m.piston_mass * vp * vp
                + 0.5 * m.rod_mass * (vx * vx + vy * vy)
                + 0.5 * m.rod_inertia * spin * spin
        };
        // from step 2 (the stencil's first) to each even step up to 358
        let e0 = energy(2);
        let (mut work, mut swing, mut worst) = (0.0, 0.0f64, 0.0f64);
        for k in (4..=358).step_by(2) {
            work += h / 3.0 * (torque[k - 2] + 4.0 * torque[k - 1] + torque[k]);
            let gained = energy(k) - e0;
            swing = swing.max(gained.abs());
            worst = worst.max((gained + work).abs());
        }
        // measured 1.8e-5 of the energy's swing (3.1e-4 J of 17.1 J), the f32 positions'
        // rounding differentiated
        assert!(
            worst < 1e-4 * swing,
            "cylinder {c}: {worst} J of a swing of {swing} J"
        );
        for (s, t) in sum.iter_mut().zip(&torque) {
            *s += t;
        }
    }
    let total = r.scalar("plots/inertia_torque_nm/total").unwrap();
    let top = largest(&total);
    for (k, (t, s)) in total.iter().zip(&sum).enumerate() {
        assert!((t - s).abs() < 1e-14 * top, "at {k}°: {t} against {s}");
    }
}

/// The static drawing is the engine's: each cylinder's frame placed at its axial position and
/// turned by its bank angle, its bore's walls a bore apart about the bore's axis at x = −O_c,
/// the axis on it, and the offset line at x = −(O_c + O_t) spanning the piston pin's travel,
/// √((L − K)² − O²) to √((L + K)² − O²), with a tenth of the bore beyond each end.
#[test]
fn the_static_drawing_is_the_engine_s() {
    let (scene, r, _) = recorded("static");
    let g = GEOMETRY;
    let offset = g.crank_offset + g.pin_offset;
    let pin_tdc = ((g.rod_length + g.crank_radius).powi(2) - offset.powi(2)).sqrt();
    let pin_bdc = ((g.rod_length - g.crank_radius).powi(2) - offset.powi(2)).sqrt();
    // f32 coordinates of up to ~0.2 m
    let slack = 5e-8;
    let placements = scene.train().engine().placements();
    for c in 1..=4 {
        let path = |part: &str| format!("engine/cylinder_{c}{part}");
        let frame = &r.statics[&path("")];
        let placement = placements[c - 1];
        let z = frame.translation.expect("the cylinder's place")[2];
        assert!(
            (z - placement.axial_position).abs() < slack,
            "cylinder {c}: z {z}"
        );
        let turn = frame.rotation.expect("the cylinder's bank");
        assert!(
            (turn + placement.bank_angle).abs() < 1e-7,
            "cylinder {c}: {turn}"
        );
        let xs = |part: &str| -> Vec<f64> {
            r.statics[&path(part)].line_strips[0]
                .iter()
                .map(|p| p[0])
                .collect()
        };
        let walls = xs("/bore");
        let (left, right) = (walls[0], walls[walls.len() - 1]);
        assert!(
            (right - left - g.bore).abs() < slack,
            "cylinder {c}: {walls:?}"
        );
        assert!((0.5 * (left + right) + g.crank_offset).abs() < slack);
        for x in xs("/axis") {
            assert!(
                (x + g.crank_offset).abs() < slack,
                "cylinder {c}: axis at {x}"
            );
        }
        let line = &r.statics[&path("/offset_line")].line_strips[0];
        assert_eq!(line.len(), 2);
        for p in line {
            assert!((p[0] + offset).abs() < slack, "cylinder {c}: {line:?}");
        }
        assert!(
            (line[0][1] - (pin_bdc - 0.1 * g.bore)).abs() < slack,
            "{line:?}"
        );
        assert!(
            (line[1][1] - (pin_tdc + 0.1 * g.bore)).abs() < slack,
            "{line:?}"
        );
    }
}
