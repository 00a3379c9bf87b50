//! The cycle model with its crankshaft free (`EngineSettings::crankshaft`, the thesis' virtual
//! engine driven by the model's own pressures): the kinetic energy of the crankshaft and of
//! every piston and rod, from the cranktrain's reduced inertia (an implementation apart from
//! the run's), equals at every step the gas work the cylinders' first laws integrated as
//! p·dV, less the pistons' undersides' and the load's; a crankshaft too heavy to move gives
//! the held-speed run; a dynamometer settles at its set-point absorbing the brake torque;
//! the time is the integral of dθ/ω; a load the engine cannot carry stalls it with an error.

mod common;

use std::f64::consts::PI;
use vengine_analytic::sies::Dynamometer;
use vengine_analytic::*;

/// The ambient pressure of `common::fired_settings` (Pa), under the pistons.
const AMBIENT: f64 = 1e5;

fn settings(
    speed_rpm: f64,
    tolerance: f64,
    crankshaft: Option<CrankshaftDynamics>,
) -> EngineSettings {
    EngineSettings {
        crankshaft,
        ..common::fired_settings(speed_rpm, 360, tolerance)
    }
}

fn free(masses: MassProperties, friction: Option<[f64; 4]>, load: Load) -> CrankshaftDynamics {
    CrankshaftDynamics {
        masses,
        friction,
        load,
    }
}

/// Runs the Appendix A four-cylinder through the built-in cams at 8e-5 m² of throttle,
/// keeping every step's (engine angle from the start (rad), speed, the cylinders' volumes and
/// their work since the cycle's start, time, gas torque).
#[allow(clippy::type_complexity)]
fn run(
    s: &EngineSettings,
    cycles: usize,
) -> Result<
    (
        Vec<EngineCycle>,
        Vec<(f64, f64, [f64; 4], [f64; 4], f64, f64)>,
    ),
    AnalyticError,
> {
    let step_angle = 4.0 * PI / s.steps_per_cycle as f64;
    let mut steps = Vec::new();
    let cycles = common::run_four_through_cams(s, &|_| 8e-5, None, cycles, |st| {
        let k = st.cycle * s.steps_per_cycle + st.step + 1;
        let mut volumes = [0.0; 4];
        let mut work = [0.0; 4];
        for (i, c) in st.cylinders.iter().enumerate() {
            volumes[i] = c.volume;
            work[i] = c.work;
        }
        steps.push((
            k as f64 * step_angle,
            st.speed,
            volumes,
            work,
            st.time,
            st.gas_torque,
        ));
    })?;
    Ok((cycles, steps))
}

fn masses() -> MassProperties {
    *common::appendix_a_train(&[1, 3, 4, 2]).cylinder().masses()
}

#[test]
fn the_kinetic_energy_is_the_gas_work_less_the_load_at_every_step() {
    let load = 40.0;
    let s = settings(3000.0, 1e-7, Some(free(masses(), None, Load::Torque(load))));
    let train = common::appendix_a_train(&[1, 3, 4, 2]);
    let kinetic =
        |angle: f64, speed: f64| 0.5 * train.reduced_inertia(angle).inertia * speed * speed;
    let (cycles, steps) = run(&s, 3).unwrap();
    let n = s.steps_per_cycle;
    let phases = train.engine().phases();
    let m = train.engine().mechanism();
    // the cycle's start: the energy, the volumes (the first: the start's own)
    let mut worst = 0.0f64;
    let mut largest = 0.0f64;
    for c in 0..3 {
        let (start_angle, start_speed, start_volumes) = if c == 0 {
            let v: Vec<f64> = phases
                .iter()
                .map(|z| m.evaluate(-z, 1.0, 0.0).volume)
                .collect();
            (0.0, s.speed, [v[0], v[1], v[2], v[3]])
        } else {
            let p = &steps[c * n - 1];
            (p.0, p.1, p.2)
        };
        let e0 = kinetic(start_angle, start_speed);
        for st in &steps[c * n..(c + 1) * n] {
            let gained = kinetic(st.0, st.1) - e0;
            let gas: f64 = st.3.iter().sum::<f64>()
                - AMBIENT * (0..4).map(|i| st.2[i] - start_volumes[i]).sum::<f64>();
            let residual = gained - (gas - load * (st.0 - start_angle));
            worst = worst.max(residual.abs());
            largest = largest.max(gained.abs());
        }
    }
    // the speed moved (the load is below the engine's torque): the balance is not trivial
    assert!(
        cycles[2].end_speed > s.speed + 1.0,
        "{}",
        cycles[2].end_speed
    );
    eprintln!("{worst} J of {largest} J");
    assert!(largest > 100.0, "{largest}");
    assert!(worst < 1e-10 * largest, "{worst} J of {largest} J");
}

/// A sealed crankcase under a free crankshaft (no blow-by, no breather): its gas follows the
/// exact variable-cp isentrope of its volume at every step, as behind a held speed
/// (`manifold.rs`), while the crankshaft speeds up under a light load; the pistons'
/// undersides sweep it at the crankshaft's own speed (a mutant that scaled their speed wrongly
/// with the crankshaft free went unseen: no test had both).
#[test]
fn a_sealed_crankcase_follows_its_isentrope_under_a_free_crankshaft() {
    let mut s = settings(3000.0, 1e-7, Some(free(masses(), None, Load::Torque(10.0))));
    let v0 = 3e-3;
    s.crankcase = Some(Crankcase {
        volume_at_tdc: v0,
        blow_by_area: 0.0,
        breather_area: 0.0,
        ambient: Reservoir {
            pressure: 1e5,
            temperature: 300.0,
        },
        temperature: None,
    });
    let mut trace = Vec::new();
    let cycles = common::run_four_through_cams(&s, &|_| 8e-5, None, 2, |st| {
        trace.push((st.crankcase_volume, st.crankcase_pressure))
    })
    .unwrap();
    assert!(
        cycles[1].end_speed > s.speed + 1.0,
        "{}",
        cycles[1].end_speed
    );
    // the four pistons' sum swings the volume by second-order terms only, yet it swings
    let (worst, swing) = common::crankcase_off_its_isentrope(&trace, v0);
    // measured 7.1e-13 over a swing of 4.6e-5 m³
    assert!(swing > 1e-5, "{swing}");
    assert!(worst < 1e-11, "{worst}");
}

/// The crankshaft's own equation at every step: what the crank pins pass to it — the gas
/// torque and the pistons' and rods' inertia torque at the recorded (θ, ω, α), from the
/// cranktrain (T = −(J_eq·α + ½·J_eq′·ω²) per cylinder) — with the load's accelerates the
/// crankshaft's own inertia alone: T_gas + T_inertia + T_load = J_crank·α.
#[test]
fn the_recorded_acceleration_balances_the_crankshaft() {
    let load = 60.0;
    let s = settings(3000.0, 1e-7, Some(free(masses(), None, Load::Torque(load))));
    let train = common::appendix_a_train(&[1, 3, 4, 2]);
    let step_angle = 4.0 * PI / s.steps_per_cycle as f64;
    let (mut worst, mut largest) = (0.0f64, 0.0f64);
    common::run_four_through_cams(&s, &|_| 8e-5, None, 2, |st| {
        let angle = (st.cycle * s.steps_per_cycle + st.step + 1) as f64 * step_angle;
        let inertia = train.inertia_torque(angle, st.speed, st.acceleration);
        let crankshaft = masses().crankshaft_inertia * st.acceleration;
        worst = worst.max((st.gas_torque + inertia - load - crankshaft).abs());
        largest = largest.max(st.gas_torque.abs());
    })
    .unwrap();
    assert!(largest > 100.0, "{largest}");
    assert!(worst < 1e-12 * largest, "{worst} N·m of {largest}");
}

#[test]
fn a_crankshaft_too_heavy_to_move_gives_the_held_speed_run() {
    let heavy = MassProperties {
        crankshaft_inertia: 1e6,
        ..masses()
    };
    // the knock integral too, whose rate is per second of the crankshaft's own time
    let knocking = |crankshaft| EngineSettings {
        combustion: Some(Combustion {
            knock: Some(KnockModel::douaud_eyzat(95.0)),
            ..common::gasoline_burn()
        }),
        ..settings(3000.0, 1e-7, crankshaft)
    };
    let held = run(&knocking(None), 3).unwrap().0;
    let (moved, steps) = run(&knocking(Some(free(heavy, None, Load::Torque(0.0)))), 3).unwrap();
    let speed = rpm_to_rad_s(3000.0);
    let drift = steps
        .iter()
        .map(|s| (s.1 / speed - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(drift < 1e-7, "{drift}");
    let (a, b) = (&held[2], &moved[2]);
    let mut worst = (b.manifold_pressure / a.manifold_pressure - 1.0).abs();
    for (x, y) in a.cylinders.iter().zip(&b.cylinders) {
        for (u, v) in [
            (x.imep_net, y.imep_net),
            (x.volumetric_efficiency, y.volumetric_efficiency),
            (x.peak_pressure, y.peak_pressure),
            (x.knock_integral, y.knock_integral),
        ] {
            worst = worst.max((v / u - 1.0).abs());
        }
        assert!(x.knock_integral > 0.1, "{x:?}");
    }
    assert!(worst < 1e-7, "{worst}");
    assert!(
        (b.duration * speed / (4.0 * PI) - 1.0).abs() < 1e-6,
        "{}",
        b.duration
    );
    eprintln!("drift {drift}, figures {worst}");
}

#[test]
fn a_dynamometer_settles_at_its_set_point_absorbing_the_brake_torque() {
    let setpoint = rpm_to_rad_s(3000.0);
    let friction = [0.4e5, 0.005, 0.09e5, 0.0009e5];
    let dynamometer = Dynamometer {
        inertia: 0.5,
        setpoint,
        proportional: 40.0,
        integral: 400.0,
        max_torque: 400.0,
        error_integral: 0.0,
    };
    let s = settings(
        2700.0,
        1e-6,
        Some(free(
            masses(),
            Some(friction),
            Load::Dynamometer(dynamometer),
        )),
    );
    let (cycles, _) = run(&s, 20).unwrap();
    let swept = Mechanism::new(common::appendix_a_geometry())
        .unwrap()
        .swept_volume();
    let train = common::appendix_a_train(&[1, 3, 4, 2]);
    let inertia = train.reduced_inertia(0.0).inertia + dynamometer.inertia;
    let mut start = s.speed;
    let mut worst = 0.0f64;
    for c in &cycles {
        // over each cycle: the indicated work, less the friction's, plus the load's, is the
        // kinetic energy gained (the cycle ends where it starts, so J is the same)
        let indicated: f64 = c.cylinders.iter().map(|k| k.imep_net * swept).sum();
        let work = indicated + 4.0 * PI * (c.load_torque - c.friction_torque);
        let gained = 0.5 * inertia * (c.end_speed.powi(2) - start.powi(2));
        worst = worst.max((work - gained).abs() / indicated.abs());
        start = c.end_speed;
    }
    assert!(worst < 1e-7, "{worst}");
    let last = cycles.last().unwrap();
    let brake = last
        .cylinders
        .iter()
        .map(|k| k.imep_net * swept)
        .sum::<f64>()
        / (4.0 * PI)
        - last.friction_torque;
    // settled: the speed at the set-point, the dynamometer absorbing the brake torque
    assert!(
        (last.mean_speed() / setpoint - 1.0).abs() < 1e-5,
        "{}",
        last.mean_speed()
    );
    assert!(
        (-last.load_torque / brake - 1.0).abs() < 2e-3,
        "{} {brake}",
        last.load_torque
    );
    // the friction, from the cycle before's mean peak at about this speed
    let before = &cycles[cycles.len() - 2];
    let peak = before
        .cylinders
        .iter()
        .map(|k| k.peak_pressure)
        .sum::<f64>()
        / 4.0;
    let stroke = 2.0 * common::appendix_a_geometry().crank_radius;
    let expected =
        chen_flynn_fmep(friction, peak, stroke * last.mean_speed() / PI) * swept * 4.0 / (4.0 * PI);
    assert!(
        (last.friction_torque / expected - 1.0).abs() < 1e-3,
        "{} {expected}",
        last.friction_torque
    );
    eprintln!(
        "balance {worst}, speed {}, load {} brake {brake}, friction {} {expected}",
        last.mean_speed(),
        last.load_torque,
        last.friction_torque
    );
}

#[test]
fn the_time_is_the_integral_of_the_angle_over_the_speed() {
    let s = settings(
        2000.0,
        1e-7,
        Some(free(masses(), None, Load::Torque(-20.0))),
    );
    let (cycles, steps) = run(&s, 2).unwrap();
    let mut time = 0.0;
    let (mut angle, mut speed) = (0.0, s.speed);
    let mut worst = 0.0f64;
    for st in &steps {
        time += 0.5 * (st.0 - angle) * (1.0 / speed + 1.0 / st.1);
        (angle, speed) = (st.0, st.1);
        worst = worst.max((st.4 / time - 1.0).abs());
    }
    assert!(
        cycles[1].end_speed > s.speed * 1.02,
        "{}",
        cycles[1].end_speed
    );
    assert!(worst < 1e-6, "{worst}");
    let total: f64 = cycles.iter().map(|c| c.duration).sum();
    assert!((total / steps.last().unwrap().4 - 1.0).abs() < 1e-12);
    eprintln!("time {worst}");
}

/// A load the engine cannot carry stalls it with an error: at a tight tolerance the speed goes
/// through zero in a stage, at a loose one the error control fails at the shortest sub-step
/// as the engine-angle time stretches first — a stall either way, not a call for more steps.
#[test]
fn a_load_the_engine_cannot_carry_stalls_it_with_an_error() {
    for (tolerance, how) in [(1e-5, "stopped"), (1e-3, "stopping")] {
        let s = settings(
            1000.0,
            tolerance,
            Some(free(masses(), None, Load::Torque(1000.0))),
        );
        let e = run(&s, 2).unwrap_err().to_string();
        assert!(
            e.contains("speed") && e.contains("stalled") && e.contains(how),
            "{e}"
        );
    }
}

#[test]
fn bad_crankshaft_settings_are_refused() {
    let dynamometer = Dynamometer {
        inertia: 0.5,
        setpoint: 300.0,
        proportional: -5.0,
        integral: 60.0,
        max_torque: 400.0,
        error_integral: 0.0,
    };
    for (d, name) in [
        (
            free(masses(), None, Load::Dynamometer(dynamometer)),
            "dynamometer_proportional",
        ),
        (free(masses(), None, Load::Torque(f64::NAN)), "load_torque"),
        (
            free(
                masses(),
                Some([0.4e5, f64::INFINITY, 0.0, 0.0]),
                Load::Torque(0.0),
            ),
            "chen_flynn",
        ),
        (
            free(
                MassProperties {
                    crankshaft_inertia: 0.0,
                    ..masses()
                },
                None,
                Load::Torque(0.0),
            ),
            "crankshaft_inertia",
        ),
    ] {
        let e = run(&settings(3000.0, 1e-5, Some(d)), 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains(name), "{e}");
    }
}

mod random_engines {
    use super::*;
    use proptest::prelude::*;

    const REGRESSIONS: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../proptest-regressions/analytic-free-crankshaft.txt"
    );

    /// What [`energy_balance`] found: the largest |kinetic energy gained − (gas work − load
    /// work)| at any step since its cycle's start (J), the kinetic energy at the start (J),
    /// and the least speed over the speed at the start.
    struct Balance {
        worst: f64,
        energy: f64,
        least_speed: f64,
    }

    /// Runs two cycles of an inline four of geometry `g` at `piston_speed` (m/s) from a fixed
    /// intake at `manifold` (Pa), fired or motored, under `load_share` of the torque 10 bar
    /// would give, on `grid` steps at `tolerance`, its moving parts' masses scaled to the bore
    /// and its crankshaft heavy enough that two cycles change the kinetic energy by at most a
    /// tenth — and, with `flywheel`, at least ten times the swing of the pistons' and rods'
    /// reduced inertia — and balances at every step the kinetic energy of the crankshaft,
    /// pistons and rods (from the cranktrain, an implementation apart from the run's) against
    /// the cylinders' p·dV work less the undersides' and the load's.
    #[allow(clippy::too_many_arguments)]
    fn energy_balance(
        g: CrankGeometry,
        piston_speed: f64,
        manifold: f64,
        fired: bool,
        load_share: f64,
        grid: usize,
        tolerance: f64,
        flywheel: bool,
    ) -> Result<Balance, AnalyticError> {
        let m = common::mechanism(g);
        let engine = Engine::from_firing_order(m, Strokes::Four, &[1, 3, 4, 2]).unwrap();
        let omega = piston_speed * PI / m.stroke();
        let scale = (g.bore / 0.072).powi(3);
        let rod_mass = 0.4 * scale;
        let torque_scale = 10e5 * 4.0 * m.swept_volume() / (4.0 * PI);
        let mut masses = MassProperties {
            piston_mass: 0.3 * scale,
            rod_mass,
            rod_inertia: rod_mass * (0.3 * g.rod_length).powi(2),
            crankshaft_inertia: 20.0 * torque_scale * 8.0 * PI / (omega * omega),
        };
        if flywheel {
            // the swing over a revolution (the inline four's reduced inertia repeats every
            // half turn), sampled each degree: the crankshaft's own share cancels in it
            let train = Cranktrain::new(engine.clone(), masses)?;
            let (least, most) = (0..360)
                .map(|d| train.reduced_inertia(f64::from(d).to_radians()).inertia)
                .fold((f64::INFINITY, 0.0f64), |(l, h), j| (l.min(j), h.max(j)));
            masses.crankshaft_inertia = masses.crankshaft_inertia.max(10.0 * (most - least));
        }
        let load = load_share * torque_scale;
        let valves = common::SineValves::for_bore(g.bore);
        // the tests' fired engine (its exhaust, valves' discharge and walls, on this grid at
        // this tolerance) at its own speed, from a fixed intake, its crankshaft free
        let s = EngineSettings {
            speed: omega,
            intake: Intake::Fixed(Reservoir {
                pressure: manifold,
                temperature: 300.0,
            }),
            combustion: fired.then(common::gasoline_burn),
            crankshaft: Some(free(masses, None, Load::Torque(load))),
            ..common::fired_settings(3000.0, grid, tolerance)
        };
        let train = Cranktrain::new(engine.clone(), masses)?;
        let kinetic =
            |angle: f64, speed: f64| 0.5 * train.reduced_inertia(angle).inertia * speed * speed;
        let step_angle = 4.0 * PI / grid as f64;
        let start: Vec<f64> = engine
            .phases()
            .iter()
            .map(|z| m.evaluate(-z, 1.0, 0.0).volume)
            .collect();
        let mut origin = (0.0, omega, start);
        let mut worst = 0.0f64;
        let mut least_speed = f64::INFINITY;
        run_engine(
            &GasModel::nasa_air(),
            engine.mechanism(),
            engine.phases(),
            &valves,
            &s,
            &|_| 0.0,
            2,
            |st| {
                let angle = (st.cycle * grid + st.step + 1) as f64 * step_angle;
                let gained = kinetic(angle, st.speed) - kinetic(origin.0, origin.1);
                let gas: f64 = st.cylinders.iter().map(|c| c.work).sum::<f64>()
                    - manifold
                        * st.cylinders
                            .iter()
                            .zip(&origin.2)
                            .map(|(c, v)| c.volume - v)
                            .sum::<f64>();
                let residual = gained - (gas - load * (angle - origin.0));
                worst = worst.max(residual.abs());
                least_speed = least_speed.min(st.speed / omega);
                if st.step + 1 == grid {
                    origin = (
                        angle,
                        st.speed,
                        st.cylinders.iter().map(|c| c.volume).collect(),
                    );
                }
            },
        )?;
        Ok(Balance {
            worst,
            energy: kinetic(0.0, omega),
            least_speed,
        })
    }

    proptest! {
        #![proptest_config(common::config(32, REGRESSIONS))]

        /// Over the whole space of geometries, any inline four at mean piston speeds of
        /// 3–20 m/s, throttled or boosted, fired or motored, under any load within ±the torque
        /// 10 bar would give, with its moving parts' masses scaled to the bore and a
        /// crankshaft heavy enough that two cycles change the kinetic energy by at most a
        /// tenth and that the pistons' and rods' reduced inertia swings by at most a tenth
        /// of the crankshaft's own (a flywheel, as on any engine: the speed varies within a
        /// cycle by a few per cent): at every step the kinetic energy of the crankshaft, pistons and
        /// rods is the cylinders' p·dV work less the undersides' and the load's, within
        /// the error control's tolerance of the kinetic energy.
        #[test]
        fn any_free_engine_balances_its_kinetic_energy(
            g in common::geometry(),
            piston_speed in 3.0f64..20.0,
            manifold in 0.3e5f64..1.5e5,
            fired in any::<bool>(),
            load_share in -1.0f64..1.0,
            grid in prop::sample::select(vec![144usize, 360]),
        ) {
            let tolerance = 1e-6;
            let b = energy_balance(g, piston_speed, manifold, fired, load_share, grid, tolerance, true)
                .map_err(|e| TestCaseError::fail(format!("refused: {e}")))?;
            // the speed's error control bounds the kinetic energy's drift: measured up to
            // 0.13 of the tolerance over 1500 random engines, at most 7e-5 of the work (at
            // 1e-8 up to 0.33 of that tolerance, on 360 steps, whose sub-steps at 1e-6 the
            // grid rather than the tolerance held); without the flywheel see the test below
            prop_assert!(
                b.worst <= 3.0 * tolerance * b.energy,
                "{} J of {} J, the speed down to {} of the start",
                b.worst,
                b.energy,
                b.least_speed
            );
        }
    }

    /// Regression (a case of the property above before it gave every engine a flywheel): a
    /// pancake engine, its bore 93 strokes and its rod 2.5 cranks, whose 646 kg pistons on a
    /// crankshaft sized for its torque alone halve its speed twice a revolution. Its kinetic
    /// energy drifts from the work a little on every sub-step, always the same way (a loss:
    /// Runge–Kutta's on an oscillation), so over a cycle the drift adds up to 7.5 times the
    /// tolerance of the kinetic energy on 144 steps, 0.2 times on 360: within what the error
    /// control promises (each sub-step's local error), past what the property above bounds.
    /// The balance itself holds: the drift is the integrator's, falling with the tolerance
    /// (measured: 7.47, 5.83, 6.91 times the tolerance at 1e-6, 1e-7, 1e-8), where a term
    /// missing from the crankshaft's equation would stay.
    #[test]
    fn without_a_flywheel_the_drift_is_the_integrators_and_falls_with_the_tolerance() {
        let g = CrankGeometry {
            crank_radius: 0.005,
            rod_length: 0.0125,
            crank_offset: 0.0,
            pin_offset: 0.0,
            bore: 0.9308931785461775,
            compression_ratio: 6.0,
            rod_cg_from_big_end: 0.011413615338656872,
        };
        let balance = |tolerance| {
            energy_balance(
                g,
                17.762543463614243,
                3e4,
                false,
                0.0,
                144,
                tolerance,
                false,
            )
            .unwrap()
        };
        let (loose, tight) = (balance(1e-6), balance(1e-8));
        // the case is the one it is meant to be: the speed halves
        assert!(loose.least_speed < 0.55, "{}", loose.least_speed);
        // a hundredth of the tolerance, about a hundredth of the drift (measured 1/108)
        assert!(
            tight.worst <= loose.worst / 30.0,
            "{} J at 1e-8 against {} J at 1e-6",
            tight.worst,
            loose.worst
        );
        // and at the tighter tolerance, a small part of the kinetic energy
        assert!(
            tight.worst <= 1e-6 * tight.energy,
            "{} J of {} J",
            tight.worst,
            tight.energy
        );
    }
}

mod prescribed_ramp {
    use super::*;

    /// Cylinder 1's (volumetric efficiency, net IMEP, knock integral on ON 95) of cycle
    /// `cycle`, and that cycle's mean speed, at a fixed intake of 0.6 bar through the cams, the
    /// speed held or ramped.
    fn figures(speed: f64, ramp: Option<SpeedRamp>, cycles: usize) -> ((f64, f64, f64), f64) {
        let mut s = settings(3000.0, 1e-7, None);
        s.combustion = Some(Combustion {
            knock: Some(KnockModel::douaud_eyzat(95.0)),
            ..common::gasoline_burn()
        });
        s.speed = speed;
        s.intake = Intake::Fixed(Reservoir {
            pressure: 0.6e5,
            temperature: 300.0,
        });
        s.ramp = ramp;
        let (run, _) = run(&s, cycles).unwrap();
        let c = &run[cycles - 1];
        (
            (
                c.cylinders[0].volumetric_efficiency,
                c.cylinders[0].imep_net,
                c.cylinders[0].knock_integral,
            ),
            c.mean_speed(),
        )
    }

    /// A slow ramp tends to the held speed: the ramped cycle's figures against a run held at
    /// that cycle's mean speed differ in proportion to the acceleration (the quasi-steady
    /// limit, first order: a fourfold slower ramp, a fourfold smaller difference).
    #[test]
    fn a_slow_ramp_tends_to_the_held_speed() {
        let start = rpm_to_rad_s(2000.0);
        let difference = |acceleration: f64| {
            let ramp = SpeedRamp {
                start_angle: 4.0 * 4.0 * PI,
                acceleration,
                final_speed: 2.0 * start,
            };
            let (ramped, mean) = figures(start, Some(ramp), 8);
            let (held, _) = figures(mean, None, 6);
            // the knock integral's rate is per second of the ramp's own clock
            (
                (ramped.0 / held.0 - 1.0)
                    .abs()
                    .max((ramped.1 / held.1 - 1.0).abs())
                    .max((ramped.2 / held.2 - 1.0).abs()),
                mean,
            )
        };
        let (fast, fast_speed) = difference(40.0);
        let (slow, _) = difference(10.0);
        // the ramp moved the speed: 4 cycles at 40 rad/s² from 209 rad/s
        assert!(fast_speed > start + 5.0, "{fast_speed}");
        // measured 4.1e-3 and 1.1e-3, a ratio of 3.7 (the knock integral's within them: with
        // its rate taken per second of the angle's clock instead of the ramp's, 3.2e-2)
        let ratio = fast / slow;
        assert!((3.0..5.5).contains(&ratio), "{fast} {slow}");
        assert!(fast < 6e-3, "{fast}");
    }

    /// The recorded time is ∫dθ/ω of the recorded speeds, the speed reaches the final speed
    /// and holds it there with no acceleration, and the cycles' durations add up to the time.
    #[test]
    fn a_ramp_keeps_its_time_and_ends_at_its_final_speed() {
        let start = rpm_to_rad_s(2000.0);
        let ramp = SpeedRamp {
            start_angle: 2.0 * PI,
            acceleration: -300.0,
            final_speed: 0.8 * start,
        };
        let mut s = settings(2000.0, 1e-6, None);
        s.ramp = Some(ramp);
        let mut records = Vec::new();
        common::run_four_through_cams(&s, &|_| 8e-5, None, 3, |st| {
            records.push((st.time, st.speed, st.acceleration))
        })
        .unwrap();
        let step = 4.0 * PI / s.steps_per_cycle as f64;
        let (mut time, mut speed, mut worst) = (0.0, start, 0.0f64);
        for r in &records {
            time += 0.5 * step * (1.0 / speed + 1.0 / r.1);
            speed = r.1;
            worst = worst.max((r.0 / time - 1.0).abs());
        }
        // trapezoids over 1440 steps: measured 1.9e-8
        assert!(worst < 1e-7, "{worst}");
        let last = records.last().unwrap();
        assert_eq!((last.1, last.2), (0.8 * start, 0.0));
        assert!(records.iter().any(|r| r.2 == -300.0));
    }

    #[test]
    fn bad_ramps_are_refused() {
        let start = rpm_to_rad_s(3000.0);
        let ramp = |acceleration: f64, final_speed: f64| SpeedRamp {
            start_angle: 0.0,
            acceleration,
            final_speed,
        };
        for (r, crankshaft) in [
            (ramp(0.0, 2.0 * start), None),
            (ramp(100.0, 0.5 * start), None),
            (ramp(-100.0, -1.0), None),
            (ramp(f64::NAN, 2.0 * start), None),
            (
                ramp(100.0, 2.0 * start),
                Some(free(masses(), None, Load::Torque(0.0))),
            ),
        ] {
            let mut s = settings(3000.0, 1e-5, crankshaft);
            s.ramp = Some(r);
            let e = run(&s, 1).unwrap_err().to_string();
            assert!(e.contains("ramp"), "{e}");
        }
    }
}

mod burn_schedule {
    use super::*;

    /// An ECU that schedules every burn (`Fueling::burn`): a fixed one, or one that follows
    /// the speed.
    struct Schedule(fn(f64) -> (f64, f64));

    impl Fueling for Schedule {
        fn injected(&self, _: usize, _: f64, _: f64, _: f64) -> f64 {
            0.0
        }
        fn burn(&self, _cylinder: usize, speed: f64, _manifold: f64) -> Option<(f64, f64)> {
            Some((self.0)(speed))
        }
    }

    /// `count` cycles of the Appendix A four-cylinder through the built-in cams at 8e-5 m² of
    /// throttle, fuelled by `ecu`.
    fn cycles(
        s: &EngineSettings,
        ecu: Option<&dyn Fueling>,
        count: usize,
    ) -> Result<Vec<EngineCycle>, AnalyticError> {
        common::run_four_through_cams(s, &|_| 8e-5, ecu, count, |_| {})
    }

    /// A schedule that gives the settings' own burn runs exactly as without one; one that
    /// gives another burn runs exactly as the settings with that burn; one whose start crosses
    /// the cylinder's cycle boundary skips no burn; a burn out of range is refused.
    #[test]
    fn the_ecu_schedules_every_burn() {
        let s = settings(3000.0, 1e-6, None);
        let plain = cycles(&s, None, 3).unwrap();
        let own = cycles(
            &s,
            Some(&Schedule(|_| (700f64.to_radians(), 50f64.to_radians()))),
            3,
        )
        .unwrap();
        // (compared as printed: λ is NaN without port injection, and NaN ≠ NaN)
        let same = |a: &[EngineCycle], b: &[EngineCycle]| format!("{a:?}") == format!("{b:?}");
        assert!(same(&plain, &own));
        let other = |_: f64| (690f64.to_radians(), 40f64.to_radians());
        let scheduled = cycles(&s, Some(&Schedule(other)), 3).unwrap();
        let mut moved = s;
        if let Some(c) = moved.combustion.as_mut() {
            (c.start, c.duration) = other(0.0);
        }
        assert!(same(&scheduled, &cycles(&moved, None, 3).unwrap()));
        assert!(scheduled[2].cylinders[0].imep_net != plain[2].cylinders[0].imep_net);
        // a start that moves back across the cylinder's cycle boundary as the speed falls,
        // from 1° to 719° (of cylinder 1, firing TDC): still one burn per cycle of its own,
        // none skipped (each engine cycle after the first releases a full burn's heat)
        let mut ramped = s;
        ramped.ramp = Some(SpeedRamp {
            start_angle: 4.0 * PI,
            acceleration: -200.0,
            final_speed: rpm_to_rad_s(2700.0),
        });
        let crossing = |speed: f64| {
            let share = ((rpm_to_rad_s(3000.0) - speed) / rpm_to_rad_s(300.0)).clamp(0.0, 1.0);
            let start = (1.0 - 2.0 * share).rem_euclid(720.0);
            (start.to_radians(), 50f64.to_radians())
        };
        let run = cycles(&ramped, Some(&Schedule(crossing)), 6).unwrap();
        let heats: Vec<f64> = run.iter().map(|c| c.cylinders[0].heat_released).collect();
        assert!(
            run[5].end_speed < rpm_to_rad_s(2750.0),
            "{}",
            run[5].end_speed
        );
        for h in &heats[1..] {
            assert!(*h > 0.7 * heats[1], "{heats:?}");
        }
        let bad = cycles(&s, Some(&Schedule(|_| (700f64.to_radians(), 0.0))), 3)
            .unwrap_err()
            .to_string();
        assert!(bad.contains("burn"), "{bad}");
    }

    /// An ECU that keeps the settings' burn and notes the manifold pressure each schedule
    /// request sees.
    struct Listening(std::cell::RefCell<Vec<f64>>);

    impl Fueling for Listening {
        fn injected(&self, _: usize, _: f64, _: f64, _: f64) -> f64 {
            0.0
        }
        fn burn(&self, _cylinder: usize, _speed: f64, manifold: f64) -> Option<(f64, f64)> {
            self.0.borrow_mut().push(manifold);
            None
        }
    }

    /// An ECU whose burn lasts longer the lower the manifold's pressure (40° at 1 bar, 20° more
    /// a bar less), noting each cylinder's asks: (cylinder, the duration it gave).
    struct ByPressure(std::cell::RefCell<Vec<(usize, f64)>>);

    impl Fueling for ByPressure {
        fn injected(&self, _: usize, _: f64, _: f64, _: f64) -> f64 {
            0.0
        }
        fn burn(&self, cylinder: usize, _speed: f64, manifold: f64) -> Option<(f64, f64)> {
            let duration = (40.0 + 20.0 * (1.0 - manifold / 1e5)).to_radians();
            self.0.borrow_mut().push((cylinder, duration));
            Some((700f64.to_radians(), duration))
        }
    }

    /// The burn a cylinder makes is the one the ECU gave at its intake's closing, for the
    /// charge just trapped, not the one it gave when the burn before started: cylinder 1
    /// (sparked at 700°, closing near 600° of the same engine cycle) asks first at the run's
    /// start, then in each cycle at its closing and at its burn's start; its burn in cycle k
    /// lasts what the closing's ask of cycle k gave, as the manifold empties cycle by cycle.
    #[test]
    fn a_burn_is_the_one_asked_for_at_its_intake_closing() {
        let s = settings(3000.0, 1e-5, None);
        let ecu = ByPressure(Default::default());
        let run = cycles(&s, Some(&ecu), 4).unwrap();
        let asked: Vec<f64> = ecu
            .0
            .into_inner()
            .into_iter()
            .filter(|a| a.0 == 0)
            .map(|a| a.1)
            .collect();
        assert_eq!(asked.len(), 1 + 2 * 4, "{asked:?}");
        for (k, cycle) in run.iter().enumerate() {
            let (at_closing, at_burn_before) = (asked[1 + 2 * k], asked[2 * k]);
            let made = cycle.cylinders[0].burn_duration;
            assert_eq!(made, at_closing, "cycle {k}: {asked:?}");
            // the asks differ: the test tells them apart
            assert!((at_closing - at_burn_before).abs() > 1e-6, "{asked:?}");
        }
    }

    /// An ECU that answers its asks in turn: for each cylinder, the run's start's and each
    /// burn's start's first angle (°), each intake closing's second.
    struct Alternating(std::cell::RefCell<Vec<usize>>, f64, f64);

    impl Fueling for Alternating {
        fn injected(&self, _: usize, _: f64, _: f64, _: f64) -> f64 {
            0.0
        }
        fn burn(&self, cylinder: usize, _speed: f64, _manifold: f64) -> Option<(f64, f64)> {
            let mut asks = self.0.borrow_mut();
            asks[cylinder] += 1;
            // the first ask is the start's, then a closing's and a burn's in turn
            let at_closing = asks[cylinder].is_multiple_of(2);
            let start = if at_closing { self.2 } else { self.1 };
            Some((f64::to_radians(start), 50f64.to_radians()))
        }
    }

    /// A burn moved at its intake's closing across the cylinder's cycle boundary, either way
    /// (from 719°, asked when the burn before started, to 1°, asked at the closing: into the
    /// engine cycle after, 2° later, not 718° earlier nor dropped; and from 1° back to 719°,
    /// into the engine cycle before) follows it: once the first closings have spoken, every
    /// cycle is the one an ECU answering the closing's angle throughout makes. (The ECU tells
    /// its asks apart by their order only; cylinder 1 starts at 0°, so its burn at 1° comes
    /// before its first closing and turns the order round: in the second case it is left out.)
    #[test]
    fn a_burn_moved_at_its_closing_across_the_cycle_boundary_follows_it() {
        // behind a fixed intake, so that one cylinder's burn does not reach the others'
        let s = EngineSettings {
            intake: Intake::Fixed(Reservoir {
                pressure: 0.6e5,
                temperature: 300.0,
            }),
            ..settings(3000.0, 1e-6, None)
        };
        let steady = |deg: f64| {
            let ecu = Alternating(std::cell::RefCell::new(vec![0; 4]), deg, deg);
            cycles(&s, Some(&ecu), 5).unwrap()
        };
        for (asked, at_closing) in [(719.0, 1.0), (1.0, 719.0)] {
            let ecu = Alternating(std::cell::RefCell::new(vec![0; 4]), asked, at_closing);
            let moved = cycles(&s, Some(&ecu), 5).unwrap();
            let held = steady(at_closing);
            let first = usize::from(asked == 1.0);
            for (a, b) in moved[2..].iter().zip(&held[2..]) {
                for (x, y) in a.cylinders.iter().zip(&b.cylinders).skip(first) {
                    // to the tolerance: the sub-steps are the whole engine's, and cylinder
                    // 1's burns differ between the runs in the second case (measured 1.5e-8)
                    assert!(
                        (x.imep_net / y.imep_net - 1.0).abs() < 1e-6
                            && (x.heat_released / y.heat_released - 1.0).abs() < 1e-6,
                        "{asked}° then {at_closing}°, cycle {}: {x:?} against {y:?}",
                        a.cycle
                    );
                }
            }
        }
    }

    /// The ECU is told the manifold's pressure when it schedules a burn (a spark map's load
    /// axis): at the run's start the manifold's first state (ambient), then at each burn's
    /// start (for the burn a cycle later) a step's record, to the bit, and at each intake's
    /// closing (for the coming burn, at that cycle's charge) the manifold's at the closing,
    /// within its step: between two steps' records, and none of them (the built-in cams
    /// close off the step grid).
    #[test]
    fn the_ecu_schedules_at_the_manifold_pressure_of_the_time() {
        let s = settings(3000.0, 1e-5, None);
        let ecu = Listening(Default::default());
        let mut recorded = Vec::new();
        common::run_four_through_cams(&s, &|_| 8e-5, Some(&ecu), 3, |st| {
            recorded.push(st.manifold_pressure)
        })
        .unwrap();
        let heard = ecu.0.into_inner();
        // four at the start, one a burn and one an intake closing: four cylinders over three
        // cycles, the first of each cylinder's burns scheduled at the start
        assert!(heard.len() >= 4 + 4 * 2 * 2, "{heard:?}");
        let ambient = match s.intake {
            Intake::Manifold { ambient, .. } => ambient.pressure,
            Intake::Fixed(r) => r.pressure,
        };
        assert!(
            heard[..4]
                .iter()
                .all(|&p| (p - ambient).abs() < 1e-12 * ambient),
            "{heard:?}"
        );
        let mut within_steps = 0;
        for p in &heard[4..] {
            if recorded.contains(p) {
                continue;
            }
            assert!(
                recorded
                    .windows(2)
                    .any(|w| w[0].min(w[1]) <= *p && *p <= w[0].max(w[1])),
                "{p} Pa is no step's manifold pressure nor between two steps'"
            );
            within_steps += 1;
        }
        // one closing a cylinder a cycle, each heard once
        assert_eq!(within_steps, 4 * 3, "{heard:?}");
        // the manifold empties from ambient towards its throttled state: the last cycle's differ
        let last_cycle = &heard[heard.len() - 8..];
        assert!(last_cycle.iter().all(|&p| p < 0.95 * ambient), "{heard:?}");
    }
}
