//! The mean-value model against closed forms: its manifold, fed by a choked throttle at a
//! constant η_v, fills along the exact exponential of a linear system, and the surface fit
//! recovers polynomials and refuses what cannot determine one.

use vengine_analytic::*;

fn engine(eta: f64) -> MeanValueEngine {
    MeanValueEngine {
        displacement: 1.6e-3,
        manifold_volume: 3e-3,
        manifold_temperature: 300.0,
        gas: OrificeGas::AIR,
        volumetric_efficiency: Calibration::Polynomial(Surface {
            terms: vec![(0, 0)],
            coefficients: vec![eta],
        }),
        torque: Calibration::Table(
            MapTable::new(&[
                (0.0, 1000.0, 0.0),
                (1e5, 1000.0, 100.0),
                (0.0, 5000.0, 0.0),
                (1e5, 5000.0, 100.0),
            ])
            .unwrap(),
        ),
    }
}

/// With the throttle choked its flow is the constant closed form ṁ = C_D·A·p₀/√(R·T₀)·Ψ*, and
/// the draw is k·p with k = η_v·V_d·N/(120·R·T_m): dp/dt = (ṁ − k·p)·R·T_m/V_m, whose solution
/// is p_ss + (p₀ − p_ss)·e^(−t/τ), p_ss = ṁ/k, τ = V_m/(k·R·T_m) = 120·V_m/(η_v·V_d·N).
#[test]
fn a_choked_throttle_fills_the_manifold_exponentially() {
    let e = engine(0.8);
    let (rpm, area) = (3000.0, 2e-5);
    let ambient = (1e5f64, 300.0f64);
    let gamma: f64 = 1.4;
    let psi = (2.0 / (gamma + 1.0)).powf((gamma + 1.0) / (2.0 * (gamma - 1.0))) * gamma.sqrt();
    let choked = area * ambient.0 / (287.05 * ambient.1).sqrt() * psi;
    let k = 0.8 * 1.6e-3 * rpm / (120.0 * 287.05 * 300.0);
    let steady = choked / k;
    let tau = 120.0 * 3e-3 / (0.8 * 1.6e-3 * rpm);
    assert!(steady < 0.5 * ambient.0, "{steady}: must stay choked");
    let start = 0.2e5;
    let run = e
        .run(rpm, ambient, &|_| area, start, 1.0, 1e-4, None)
        .unwrap();
    for s in &run {
        let exact = steady + (start - steady) * (-s.time / tau).exp();
        assert!(
            (s.manifold_pressure - exact).abs() < 1e-7 * exact,
            "{s:?} {exact}"
        );
        assert!((s.throttle_flow / choked - 1.0).abs() < 1e-12);
        assert!((s.torque - 100.0 * s.manifold_pressure * 1e-5).abs() < 1e-9);
    }
    // and the end is the steady state the flows balance at
    let last = run.last().unwrap();
    assert!((last.cylinder_flow / last.throttle_flow - 1.0).abs() < 1e-3);
}

#[test]
fn the_fit_uses_the_terms_the_points_span() {
    // one speed: a quadratic in pressure alone
    let pts: Vec<(f64, f64, f64)> = [0.2e5, 0.5e5, 0.8e5, 1.0e5]
        .iter()
        .map(|&p| {
            (
                p,
                3000.0,
                0.3 + 0.5 * p * 1e-5 - 0.1 * (p * 1e-5f64).powi(2),
            )
        })
        .collect();
    let (s, rms) = fit_surface(&pts).unwrap();
    assert_eq!(s.terms, vec![(0, 0), (1, 0), (2, 0), (-1, 0)]);
    assert!(rms < 1e-12);
    // a noisy plane: the residual is the noise's
    let mut noisy = Vec::new();
    for (i, p) in [0.3e5, 0.6e5, 0.9e5].iter().enumerate() {
        for (j, n) in [1000.0, 3000.0, 5000.0].iter().enumerate() {
            let noise = if (i + j) % 2 == 0 { 1e-3 } else { -1e-3 };
            noisy.push((*p, *n, 0.5 + 0.2 * p * 1e-5 + noise));
        }
    }
    let (_, rms) = fit_surface(&noisy).unwrap();
    assert!(rms > 1e-4 && rms < 1e-3, "{rms}");
    // two pressures make a line
    assert_eq!(
        fit_surface(&pts[..2]).unwrap().0.terms,
        vec![(0, 0), (1, 0)]
    );
    // refused: points that leave a term undetermined to rounding — at one speed, three
    // pressures of which two a millionth apart (told apart by surface_terms, so a quadratic,
    // but its curvature rests on a 0.05 Pa difference: the normal equations' last pivot is
    // 1e-15 of its column, where the map's fits keep 2e-4) — and the same 1% apart, fitted
    let near = |gap: f64| {
        [0.5e5, 0.5e5 * (1.0 + gap), 0.6e5, 0.6e5].map(|p| {
            (
                p,
                2000.0,
                0.3 + 0.5 * p * 1e-5 - 0.1 * (p * 1e-5f64).powi(2),
            )
        })
    };
    let refused = fit_surface(&near(1e-6)).unwrap_err().to_string();
    assert!(refused.contains("singular"), "{refused}");
    let (s, rms) = fit_surface(&near(1e-2)).unwrap();
    assert_eq!(s.terms, vec![(0, 0), (1, 0), (2, 0)]);
    assert!(
        rms < 1e-12 && (s.coefficients[2] + 0.1).abs() < 1e-6,
        "{s:?}"
    );
    // refused: no points, a non-finite one
    assert!(fit_surface(&[]).is_err());
    assert!(fit_surface(&[(f64::NAN, 1.0, 1.0)]).is_err());
}

/// A map table interpolates linearly in pressure along each speed's curve and linearly in
/// speed between curves, and extends the end segments: so a bilinear z = a + b·p + c·N + d·p·N
/// comes back exactly everywhere — inside, beyond the pressures and beyond the speeds (held at
/// the end speeds' curves there) — from curves each with its own pressures.
#[test]
fn a_map_table_is_exact_for_bilinear_maps() {
    let z = |p: f64, n: f64| 0.3 + 0.4 * p * 1e-5 + 2e-5 * n + 1e-10 * p * n;
    let mut points = Vec::new();
    for (n, pressures) in [
        (1000.0, vec![0.2e5, 0.5e5, 1.0e5]),
        (2500.0, vec![0.3e5, 0.9e5]),
        (6000.0, vec![0.15e5, 0.4e5, 0.6e5, 0.95e5]),
    ] {
        for p in pressures {
            points.push((p, n, z(p, n)));
        }
    }
    let table = MapTable::new(&points).unwrap();
    for &(p, n, v) in &points {
        assert_eq!(table.at(p, n), v);
    }
    for p in [0.05e5, 0.33e5, 0.77e5, 1.2e5] {
        for n in [1000.0, 1700.0, 4321.0, 6000.0] {
            assert!((table.at(p, n) - z(p, n)).abs() < 1e-12, "{p} {n}");
        }
        // beyond the speeds: the end curves
        assert!((table.at(p, 500.0) - z(p, 1000.0)).abs() < 1e-12);
        assert!((table.at(p, 8000.0) - z(p, 6000.0)).abs() < 1e-12);
    }
    assert!(MapTable::new(&[(0.5e5, 1000.0, 1.0)]).is_err());
    assert!(MapTable::new(&[(0.5e5, 1000.0, 1.0), (0.5e5, 1000.0, 2.0)]).is_err());
    assert!(MapTable::new(&[(f64::NAN, 1000.0, 1.0), (0.6e5, 1000.0, 2.0)]).is_err());
    assert!(MapTable::new(&[]).is_err());
}

/// The mean-value wall film against its closed form: with a choked throttle stepped at t = 0
/// the manifold relaxes as p(t) = p₂ + (p₁ − p₂)·e^(−t/τ_m) (above), the injection follows the
/// estimated air k·p/AFR, and dm_ff/dt = X·k·p/AFR − m_ff/τ_f is linear with exponential
/// forcing: m_ff = A + B·e^(−t/τ_m) + C·e^(−t/τ_f), A = X·k·p₂·τ_f/AFR,
/// B = X·k·(p₁ − p₂)/AFR/(1/τ_f − 1/τ_m), C = m_ff(0) − A − B; and the fuel delivered is what
/// is injected less what stays on the wall.
#[test]
fn the_mean_value_film_follows_its_closed_form() {
    let e = engine(0.8);
    let rpm = 3000.0;
    let ambient = (1e5f64, 300.0f64);
    let gamma: f64 = 1.4;
    let psi = (2.0 / (gamma + 1.0)).powf((gamma + 1.0) / (2.0 * (gamma - 1.0))) * gamma.sqrt();
    let (a1, a2) = (1e-5, 2e-5);
    let choked = |a: f64| a * ambient.0 / (287.05 * ambient.1).sqrt() * psi;
    let k = 0.8 * 1.6e-3 * rpm / (120.0 * 287.05 * 300.0);
    let (p1, p2) = (choked(a1) / k, choked(a2) / k);
    let tau_m = 120.0 * 3e-3 / (0.8 * 1.6e-3 * rpm);
    let fuel = MeanValueFuel {
        target_ratio: 14.7,
        wall_fraction: 0.3,
        time_constant: 0.25,
    };
    let run = e
        .run(rpm, ambient, &|_| a2, p1, 1.0, 1e-4, Some(fuel))
        .unwrap();
    let (x, tau_f, afr) = (0.3, 0.25, 14.7);
    let a = x * k * p2 * tau_f / afr;
    let b = x * k * (p1 - p2) / afr / (1.0 / tau_f - 1.0 / tau_m);
    let film0 = x * k * p1 / afr * tau_f;
    let c = film0 - a - b;
    let mut delivered = 0.0;
    let mut injected = 0.0;
    for (i, s) in run.iter().enumerate() {
        let t = s.time;
        let exact = a + b * (-t / tau_m).exp() + c * (-t / tau_f).exp();
        assert!(
            (s.film / exact - 1.0).abs() < 1e-7,
            "{t}: {} vs {exact}",
            s.film
        );
        if i > 0 {
            let prev = &run[i - 1];
            delivered += 0.5 * (s.fuel_flow + prev.fuel_flow) * 1e-4;
            injected += 0.5 * (s.cylinder_flow + prev.cylinder_flow) / afr * 1e-4;
        }
    }
    let kept = run.last().unwrap().film - film0;
    assert!(
        ((injected - delivered) / kept - 1.0).abs() < 1e-4,
        "{injected} {delivered} {kept}"
    );
    // the film lags the air: the first instants after the step arrive lean
    let early = &run[200];
    assert!(
        early.fuel_flow * afr < 0.99 * early.cylinder_flow,
        "{early:?}"
    );
}

/// The crankshaft free (`run_with_speed`, `MeanValueSpeed::Free`): with the throttle choked the steady manifold
/// pressure is p_ss = ṁ/k(N), k ∝ N, so this engine's torque 100 N·m·p/bar falls as 1/N and a
/// constant load T_L holds it where 100·p_ss(N)/1e5 = T_L: from 3000 rev/min a load 6/5 of the
/// torque there settles it at 2500; a dynamometer holding 3000 absorbs the torque there.
#[test]
fn a_free_mean_value_crankshaft_settles_where_its_torque_meets_the_load() {
    let e = engine(0.8);
    let area = 2e-5;
    let ambient = (1e5f64, 300.0f64);
    let gamma: f64 = 1.4;
    let psi = (2.0 / (gamma + 1.0)).powf((gamma + 1.0) / (2.0 * (gamma - 1.0))) * gamma.sqrt();
    let choked = area * ambient.0 / (287.05 * ambient.1).sqrt() * psi;
    let steady = |rpm: f64| choked / (0.8 * 1.6e-3 * rpm / (120.0 * 287.05 * 300.0));
    let torque = |rpm: f64| 100.0 * steady(rpm) * 1e-5;
    let load = torque(3000.0) * 3000.0 / 2500.0;
    // near 2500 the speed settles as e^(−t·(T/ω)/J), T/ω = 0.054 N·m·s: 0.37 s
    let crankshaft = MeanValueCrankshaft {
        inertia: 0.02,
        load: Load::Torque(load),
    };
    // from `rpm` at its steady manifold pressure for `duration` seconds
    let free = |rpm: f64, crankshaft: MeanValueCrankshaft, duration: f64| {
        e.run_with_speed(
            MeanValueSpeed::Free(rpm, crankshaft),
            ambient,
            &|_| area,
            steady(rpm),
            duration,
            1e-4,
            None,
        )
    };
    let run = free(3000.0, crankshaft, 8.0).unwrap();
    assert!((run[0].speed_rpm - 3000.0).abs() < 1e-9, "{:?}", run[0]);
    let last = run.last().unwrap();
    assert!((last.speed_rpm / 2500.0 - 1.0).abs() < 1e-6, "{last:?}");
    assert!((last.manifold_pressure / steady(2500.0) - 1.0).abs() < 1e-6);
    assert!((last.load_torque + load).abs() < 1e-12);
    let setpoint = 3000.0 * std::f64::consts::PI / 30.0;
    let dynamometer = sies::Dynamometer {
        inertia: 0.3,
        setpoint,
        proportional: 40.0,
        integral: 400.0,
        max_torque: 500.0,
        error_integral: 0.0,
    };
    let dynamometer = MeanValueCrankshaft {
        inertia: 0.2,
        load: Load::Dynamometer(dynamometer),
    };
    let run = free(2000.0, dynamometer, 4.0).unwrap();
    let last = run.last().unwrap();
    assert!((last.speed_rpm / 3000.0 - 1.0).abs() < 1e-6, "{last:?}");
    assert!(
        (last.load_torque / -torque(3000.0) - 1.0).abs() < 1e-6,
        "{last:?}"
    );
    // a load too large stalls it, with an error
    let too_large = MeanValueCrankshaft {
        inertia: 0.2,
        load: Load::Torque(500.0),
    };
    let e2 = free(1000.0, too_large, 2.0).unwrap_err().to_string();
    assert!(e2.contains("stalled"), "{e2}");
}

/// A prescribed speed (`MeanValueSpeed::Prescribed`) follows its function: held constant it is
/// the held run to the bit; ramped linearly, each state's speed is the ramp's at its time and
/// the cylinders' draw Eq. 2.5 at that speed; a speed that is not positive stops the run.
#[test]
fn a_prescribed_mean_value_speed_follows_its_function() {
    let e = engine(0.8);
    let ambient = (1e5, 300.0);
    let held = e
        .run(3000.0, ambient, &|_| 2e-5, 0.4e5, 0.2, 1e-4, None)
        .unwrap();
    // the run from 0.4 bar for 0.2 s in steps of 0.1 ms, the speed `speed(t)`
    let prescribed_by = |speed: &dyn Fn(f64) -> f64| {
        e.run_with_speed(
            MeanValueSpeed::Prescribed(speed),
            ambient,
            &|_| 2e-5,
            0.4e5,
            0.2,
            1e-4,
            None,
        )
    };
    let prescribed = prescribed_by(&|_| 3000.0).unwrap();
    // (field by field: a held run's load torque is NaN)
    assert_eq!(held.len(), prescribed.len());
    for (a, b) in held.iter().zip(&prescribed) {
        assert_eq!(
            (a.manifold_pressure, a.cylinder_flow, a.torque, a.speed_rpm),
            (b.manifold_pressure, b.cylinder_flow, b.torque, b.speed_rpm)
        );
    }
    let ramp = |t: f64| 2000.0 + 5000.0 * t;
    let run = prescribed_by(&ramp).unwrap();
    for s in &run {
        assert!((s.speed_rpm - ramp(s.time)).abs() < 1e-9, "{s:?}");
        assert!(
            (s.cylinder_flow / e.cylinder_flow(s.manifold_pressure, ramp(s.time)) - 1.0).abs()
                < 1e-12
        );
    }
    let stopping = |t: f64| 1000.0 - 10000.0 * t;
    let e2 = prescribed_by(&stopping).unwrap_err().to_string();
    assert!(e2.contains("prescribed speed"), "{e2}");
}

/// Regression: a step too long for a small manifold (1 mL: τ = 120·V_m/(η_v·V_d·N) = 31 µs at
/// 3000 rev/min, so classical Runge–Kutta is unstable beyond 2.8·τ = 87 µs) drove its
/// pressure through zero and failed with the orifice's "pressure_2 must be greater than
/// zero"; it is refused naming the step, and a step within the limit runs to the closed-form
/// steady pressure p_ss = ṁ/k.
#[test]
fn a_step_too_long_for_the_manifold_is_refused_naming_the_step() {
    let e = MeanValueEngine {
        manifold_volume: 1e-6,
        ..engine(0.8)
    };
    let run = |step: f64| {
        e.run_with_speed(
            MeanValueSpeed::Held(3000.0),
            (1e5, 300.0),
            &|_| 2e-5,
            0.5e5,
            2e-3,
            step,
            None,
        )
    };
    let refused = run(2e-4).unwrap_err().to_string();
    assert!(
        refused.contains("step") && refused.contains("too long for the manifold"),
        "{refused}"
    );
    let gamma: f64 = 1.4;
    let psi = (2.0 / (gamma + 1.0)).powf((gamma + 1.0) / (2.0 * (gamma - 1.0))) * gamma.sqrt();
    let choked = 2e-5 * 1e5 / (287.05 * 300.0f64).sqrt() * psi;
    let k = 0.8 * 1.6e-3 * 3000.0 / (120.0 * 287.05 * 300.0);
    let last = *run(1e-5).unwrap().last().unwrap();
    assert!(
        (last.manifold_pressure / (choked / k) - 1.0).abs() < 1e-9,
        "{last:?}"
    );
}

/// What a mean-value run cannot start from is refused in one error naming it, rather than run
/// on a negative or infinite speed, a crankshaft without inertia, a film that is not one or a
/// step that is not a step; and each check lets the valid run beside it through.
#[test]
fn what_the_mean_value_engine_cannot_run_is_refused() {
    let e = engine(0.8);
    let fuel = MeanValueFuel {
        target_ratio: 14.7,
        wall_fraction: 0.3,
        time_constant: 0.2,
    };
    let run = |speed: MeanValueSpeed, fuel: Option<MeanValueFuel>, duration: f64, step: f64| {
        e.run_with_speed(speed, (1e5, 300.0), &|_| 1e-4, 0.5e5, duration, step, fuel)
            .map_err(|e| e.to_string())
    };
    let crankshaft = |inertia: f64| MeanValueCrankshaft {
        inertia,
        load: Load::Torque(-20.0),
    };
    assert!(run(MeanValueSpeed::Held(3000.0), Some(fuel), 0.01, 1e-3).is_ok());
    assert!(run(
        MeanValueSpeed::Free(3000.0, crankshaft(0.3)),
        None,
        0.01,
        1e-3
    )
    .is_ok());
    let refused =
        |speed: MeanValueSpeed, fuel: Option<MeanValueFuel>, d: f64, h: f64, what: &str| {
            let e = run(speed, fuel, d, h).unwrap_err();
            assert!(e.contains(what), "{e}");
        };
    for n in [-3000.0, 0.0, f64::INFINITY, f64::NAN] {
        refused(MeanValueSpeed::Held(n), None, 0.01, 1e-3, "positive speed");
        refused(
            MeanValueSpeed::Free(n, crankshaft(0.3)),
            None,
            0.01,
            1e-3,
            "positive speed",
        );
    }
    for j in [-0.3, 0.0, f64::INFINITY, f64::NAN] {
        refused(
            MeanValueSpeed::Free(3000.0, crankshaft(j)),
            None,
            0.01,
            1e-3,
            "inertia",
        );
    }
    for bad in [
        MeanValueFuel {
            target_ratio: 0.0,
            ..fuel
        },
        MeanValueFuel {
            target_ratio: f64::INFINITY,
            ..fuel
        },
        MeanValueFuel {
            wall_fraction: 1.0,
            ..fuel
        },
        MeanValueFuel {
            wall_fraction: -0.1,
            ..fuel
        },
        MeanValueFuel {
            time_constant: 0.0,
            ..fuel
        },
        MeanValueFuel {
            time_constant: f64::INFINITY,
            ..fuel
        },
    ] {
        refused(MeanValueSpeed::Held(3000.0), Some(bad), 0.01, 1e-3, "fuel");
    }
    for (d, h) in [
        (0.01, 0.0),
        (0.01, -1e-3),
        (0.01, f64::INFINITY),
        (-0.01, 1e-3),
        (f64::NAN, 1e-3),
    ] {
        refused(MeanValueSpeed::Held(3000.0), None, d, h, "step");
    }
}

/// The run is classical Runge–Kutta with each stage at its own time: with a ramped speed and a
/// throttle opening in time (rates that depend on t), halving the step divides the manifold
/// pressure's error (against a run of steps 16 times shorter than the coarse one's) by
/// 2⁴ = 16; a stage taken at the wrong time leaves first or second order, 2 or 4 (measured
/// 16.1, and 2.1 with the second stage half a step early).
#[test]
fn the_mean_value_run_converges_at_fourth_order_with_rates_in_time() {
    let e = engine(0.8);
    let ramp = |t: f64| 2000.0 + 5000.0 * t;
    let pressure_at_end = |step: f64| {
        let run = e
            .run_with_speed(
                MeanValueSpeed::Prescribed(&ramp),
                (1e5, 300.0),
                &|t| 2e-5 * (1.0 + 4.0 * t),
                0.4e5,
                0.2,
                step,
                None,
            )
            .unwrap();
        run.last().unwrap().manifold_pressure
    };
    let reference = pressure_at_end(1.25e-4);
    let (coarse, fine) = (
        pressure_at_end(2e-3) - reference,
        pressure_at_end(1e-3) - reference,
    );
    let ratio = coarse / fine;
    assert!(ratio > 12.0 && ratio < 20.0, "{coarse} {fine}: {ratio}");
}
