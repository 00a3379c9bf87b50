//! Shared test helpers: random geometries and a second-order forward-mode jet.
#![allow(dead_code)]

use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use std::f64::consts::PI;
use vengine_analytic::{CrankGeometry, Cranktrain, Engine, MassProperties, Mechanism, Strokes};

/// Random valid geometry over the whole space the project claims: L/K 2.5–6, |O_t| ≤ 0.3 K,
/// any bore, r 6–16, L_c anywhere on the rod.
pub fn geometry() -> impl Strategy<Value = CrankGeometry> {
    (
        0.005f64..0.2,
        2.5f64..6.0,
        -0.3f64..0.3,
        0.0f64..1.0,
        0.01f64..1.0,
        6.0f64..16.0,
        0.0f64..=1.0,
    )
        .prop_map(|(k, l_over_k, offset_over_k, crank_share, bore, r, cg)| {
            let l = k * l_over_k;
            let offset = offset_over_k * k;
            CrankGeometry {
                crank_radius: k,
                rod_length: l,
                crank_offset: offset * crank_share,
                pin_offset: offset * (1.0 - crank_share),
                bore,
                compression_ratio: r,
                rod_cg_from_big_end: cg * l,
            }
        })
}

/// Random operating point: θ over several cycles either side of zero, ω up to ±15 000 rpm,
/// α up to ±30 000 rad/s² (the thesis' Mercury marine example).
pub fn operating_point() -> impl Strategy<Value = (f64, f64, f64)> {
    (-30.0f64..30.0, -1600.0f64..1600.0, -30000.0f64..30000.0)
}

pub fn mechanism(g: CrankGeometry) -> Mechanism {
    Mechanism::new(g).expect("strategy makes valid geometries")
}

/// Truncated Taylor jet (value, first, second derivative) with respect to time.
///
/// Seeding the crank angle with (ψ, ω, α) and pushing it through a *position* formula gives
/// that quantity's velocity and acceleration by the chain rule alone, independent of the
/// thesis' derived A, B, C expressions.
#[derive(Debug, Clone, Copy)]
pub struct Jet {
    pub v: f64,
    pub d1: f64,
    pub d2: f64,
}

impl Jet {
    pub fn constant(v: f64) -> Self {
        Self {
            v,
            d1: 0.0,
            d2: 0.0,
        }
    }
    pub fn seed(v: f64, d1: f64, d2: f64) -> Self {
        Self { v, d1, d2 }
    }
    pub fn sin(self) -> Self {
        let (s, c) = self.v.sin_cos();
        Self {
            v: s,
            d1: c * self.d1,
            d2: c * self.d2 - s * self.d1 * self.d1,
        }
    }
    pub fn cos(self) -> Self {
        let (s, c) = self.v.sin_cos();
        Self {
            v: c,
            d1: -s * self.d1,
            d2: -s * self.d2 - c * self.d1 * self.d1,
        }
    }
    pub fn sqrt(self) -> Self {
        let g = self.v.sqrt();
        Self {
            v: g,
            d1: self.d1 / (2.0 * g),
            d2: self.d2 / (2.0 * g) - self.d1 * self.d1 / (4.0 * g * g * g),
        }
    }
    pub fn asin(self) -> Self {
        let w = 1.0 - self.v * self.v;
        let r = w.sqrt();
        Self {
            v: self.v.asin(),
            d1: self.d1 / r,
            d2: self.d2 / r + self.v * self.d1 * self.d1 / (w * r),
        }
    }
    pub fn scale(self, k: f64) -> Self {
        Self {
            v: self.v * k,
            d1: self.d1 * k,
            d2: self.d2 * k,
        }
    }
}

impl std::ops::Add for Jet {
    type Output = Jet;
    fn add(self, o: Jet) -> Jet {
        Jet {
            v: self.v + o.v,
            d1: self.d1 + o.d1,
            d2: self.d2 + o.d2,
        }
    }
}

impl std::ops::Sub for Jet {
    type Output = Jet;
    fn sub(self, o: Jet) -> Jet {
        Jet {
            v: self.v - o.v,
            d1: self.d1 - o.d1,
            d2: self.d2 - o.d2,
        }
    }
}

impl std::ops::Mul for Jet {
    type Output = Jet;
    fn mul(self, o: Jet) -> Jet {
        Jet {
            v: self.v * o.v,
            d1: self.d1 * o.v + self.v * o.d1,
            d2: self.d2 * o.v + 2.0 * self.d1 * o.d1 + self.v * o.d2,
        }
    }
}

/// The position formulas of the thesis, written directly (Eq. 4.8, 4.38, 4.39, 4.47), on jets.
pub struct JetPositions {
    pub pin: Jet,
    pub rod_cg_x: Jet,
    pub rod_cg_y: Jet,
    pub rod_angle: Jet,
}

pub fn jet_positions(g: &CrankGeometry, psi: Jet) -> JetPositions {
    let k = g.crank_radius;
    let l = g.rod_length;
    let o = g.crank_offset + g.pin_offset;
    let lambda = g.rod_cg_from_big_end / l;
    let s = psi.sin();
    let c = psi.cos();
    let u = s.scale(k) + Jet::constant(o);
    let root = (Jet::constant(l * l) - u * u).sqrt();
    JetPositions {
        pin: c.scale(k) + root,
        rod_cg_x: s.scale(k) - u.scale(lambda),
        rod_cg_y: c.scale(k) + root.scale(lambda),
        rod_angle: u.scale(1.0 / l).asin().scale(-1.0),
    }
}

/// Magnitude scales of the terms that make up each kinematic quantity: the round-off of any
/// correct evaluation is a small multiple of f64::EPSILON times these.
pub struct Scales {
    /// m: position terms
    pub position: f64,
    /// m/s: velocity terms
    pub velocity: f64,
    /// m/s²: acceleration terms
    pub acceleration: f64,
    /// rad/s: rod angular velocity terms
    pub angular_velocity: f64,
    /// rad/s²: rod angular acceleration terms
    pub angular_acceleration: f64,
}

pub fn scales(g: &CrankGeometry, psi: f64, omega: f64, alpha: f64) -> Scales {
    let k = g.crank_radius;
    let l = g.rod_length;
    let o = (g.crank_offset + g.pin_offset).abs();
    let u = k * psi.sin().abs() + o;
    let root = (l * l - u * u).sqrt();
    // |dx/dψ| terms ≤ K + K·u/root; |d²x/dψ²| terms ≤ K + K²L²/root³ + K·u/root.
    let first = k + k * u / root;
    let second = k + k * k * l * l / root.powi(3) + k * u / root;
    let first_angle = k / root;
    let second_angle = k / root + k * k * u / root.powi(3);
    Scales {
        position: l + k,
        velocity: omega.abs() * first,
        acceleration: alpha.abs() * first + omega * omega * second,
        angular_velocity: omega.abs() * first_angle,
        angular_acceleration: alpha.abs() * first_angle + omega * omega * second_angle,
    }
}

/// Round-off allowance: `ops` floating-point operations' worth of relative error on `scale`
/// (plus the crank angle's own rounding, |ψ|·ε, which moves every quantity by ≈ its rate).
pub fn tolerance(ops: f64, scale: f64) -> f64 {
    ops * f64::EPSILON * scale
}

/// Proptest configuration: `cases` cases, failures persisted under the workspace's committed
/// `proptest-regressions/` directory (replayed first on every run).
///
/// `VENGINE_PROPTEST_SCALE` (a positive number, default 1) multiplies every case count, for
/// long validation runs: `VENGINE_PROPTEST_SCALE=50 cargo test --release`.
pub fn config(cases: u32, file: &'static str) -> ProptestConfig {
    let scale = std::env::var("VENGINE_PROPTEST_SCALE")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s > 0.0)
        .unwrap_or(1.0);
    ProptestConfig {
        cases: ((cases as f64 * scale).ceil() as u32).max(1),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(file))),
        ..ProptestConfig::default()
    }
}

/// The thesis' Appendix A engine geometry (the built-in engine's crank mechanism).
pub fn appendix_a_geometry() -> CrankGeometry {
    CrankGeometry {
        crank_radius: 0.027,
        rod_length: 0.13,
        crank_offset: 0.0,
        pin_offset: -0.005,
        bore: 0.072,
        compression_ratio: 10.0,
        rod_cg_from_big_end: 0.04,
    }
}

/// The Appendix A mechanism as a four-stroke cranktrain with the given firing order and the
/// test masses (piston 0.3 kg, rod 0.4 kg and 1.5e-3 kg·m², crankshaft 1.0 kg·m²).
pub fn appendix_a_train(firing_order: &[i64]) -> Cranktrain {
    let m = Mechanism::new(appendix_a_geometry()).unwrap();
    let e = Engine::from_firing_order(m, Strokes::Four, firing_order).unwrap();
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

/// Valve areas between opening and closing (rad): A·sin²(π·(φ − open)/(close − open)), or
/// the whole A at once (`square`, an idealised valve).
pub struct SineValves {
    pub intake: (f64, f64),
    pub exhaust: (f64, f64),
    pub area: f64,
    pub square: bool,
}

impl SineValves {
    /// The random-engine tests' valves for a bore B (m): intake open 350–590°, exhaust
    /// 130–370° (20° of overlap), each of 0.08·B² at its widest, sine-shaped.
    pub fn for_bore(bore: f64) -> Self {
        Self {
            intake: (350f64.to_radians(), 590f64.to_radians()),
            exhaust: (130f64.to_radians(), 370f64.to_radians()),
            area: 0.08 * bore * bore,
            square: false,
        }
    }

    fn shape(&self, angle: f64, (open, close): (f64, f64)) -> f64 {
        if angle > open && angle < close {
            if self.square {
                self.area
            } else {
                self.area * (PI * (angle - open) / (close - open)).sin().powi(2)
            }
        } else {
            0.0
        }
    }
}

impl vengine_analytic::sies::Valvetrain for SineValves {
    fn areas(&self, cycle_angle: f64, _speed: f64) -> (f64, f64) {
        (
            self.shape(cycle_angle, self.intake),
            self.shape(cycle_angle, self.exhaust),
        )
    }
}

/// Intake from TDC to BDC (360°–540°), exhaust from BDC to TDC (180°–360°).
pub fn valves(area: f64) -> SineValves {
    SineValves {
        intake: (2.0 * PI, 3.0 * PI),
        exhaust: (PI, 2.0 * PI),
        area,
        square: false,
    }
}

/// The same events, the valves opening and closing at once.
pub fn square_valves(area: f64) -> SineValves {
    SineValves {
        square: true,
        ..valves(area)
    }
}

/// The built-in engine's valvetrain (examples/engines/appendix-a.toml) as the CLI builds it:
/// the designed lobes (8.5 mm on a 35 mm base circle, 70 + 4 + 70 cam degrees, smoothing 3)
/// under direct-acting flat followers, whose lift is the profile's support function along the
/// follower's axis, sampled 7200 times a cycle; intake peak at 470°, exhaust at 250°;
/// clearances 0.20 and 0.25 mm; two valves a set, the restriction area model.
pub fn built_in_valvetrain() -> vengine_analytic::CamValvetrain {
    use vengine_analytic::*;
    let lobe = CamLobe {
        base_diameter: 0.035,
        max_lift: 0.0085,
        opening_duration: 70f64.to_radians(),
        closing_duration: 70f64.to_radians(),
        nose_dwell: 4f64.to_radians(),
        smoothing: 3.0,
    }
    .validated()
    .expect("the built-in lobe");
    let profile = lobe.profile(3600);
    let base = 0.5 * lobe.base_diameter;
    let n = 7200;
    // cam angle = crank angle / 2, the nose at cam angle 0
    let lift: Vec<f64> = (0..n)
        .map(|k| {
            let cam = 0.5 * 4.0 * PI * k as f64 / n as f64;
            let reach = profile
                .iter()
                .map(|(a, r)| r * (a - cam).cos())
                .fold(f64::NEG_INFINITY, f64::max);
            (reach - base).max(0.0)
        })
        .collect();
    let set = |peak_deg: f64, clearance: f64, head: f64, seat: f64| ValveSet {
        curve: LiftCurve::new(lift.clone(), 4.0 * PI).expect("a lift curve"),
        peak_angle: peak_deg.to_radians(),
        clearance,
        rocker_ratio: RpmMap::constant(1.0),
        phasing: RpmMap::constant(0.0),
        valve: Valve::new(ValveGeometry {
            head_diameter: head,
            inner_seat_diameter: seat,
            stem_diameter: 0.005,
            seat_angle: 45f64.to_radians(),
        })
        .expect("a valve"),
        count: 2,
        model: ValveAreaModel::Restriction,
        discharge: None,
    };
    CamValvetrain {
        intake: set(470.0, 0.0002, 0.030, 0.026),
        exhaust: set(250.0, 0.00025, 0.026, 0.022),
    }
}

/// One cylinder of the Appendix A engine through the [`built_in_valvetrain`] at 3000 rpm, from
/// a manifold at `manifold_pa` and 300 K into 1.05 bar, 900 K, discharge coefficient 0.7,
/// walls at 450 K, burning `combustion`, on a 1° grid at the default tolerance.
pub fn built_in_cylinder_settings(
    manifold_pa: f64,
    combustion: vengine_analytic::Combustion,
) -> vengine_analytic::MotoredSettings {
    use vengine_analytic::*;
    MotoredSettings {
        speed: rpm_to_rad_s(3000.0),
        manifold: Reservoir {
            pressure: manifold_pa,
            temperature: 300.0,
        },
        exhaust: Reservoir {
            pressure: 1.05e5,
            temperature: 900.0,
        },
        discharge_coefficient: 0.7,
        steps_per_cycle: 720,
        tolerance: DEFAULT_TOLERANCE,
        combustion: Some(combustion),
        wall_heat: Some(WallHeat {
            wall_temperature: 450.0,
        }),
    }
}

/// `cycles` cycles of one cylinder of the Appendix A engine through the
/// [`built_in_valvetrain`] with `settings`, NASA air as its working gas: their summaries and
/// every step's record.
pub fn run_built_in_cylinder(
    settings: &vengine_analytic::MotoredSettings,
    cycles: usize,
) -> (
    Vec<vengine_analytic::CycleSummary>,
    Vec<vengine_analytic::MotoredStep>,
) {
    use vengine_analytic::*;
    let m = Mechanism::new(appendix_a_geometry()).unwrap();
    let mut steps = Vec::new();
    let summaries = motored_cycles(
        &GasModel::nasa_air(),
        &m,
        &built_in_valvetrain(),
        settings,
        cycles,
        |st| steps.push(*st),
    )
    .unwrap();
    (summaries, steps)
}

/// The fired engine's burn in the tests and benches: a Wiebe release (a = 5, m = 2) over 50°
/// from 20° before firing TDC, gasoline (H/C 1.87, 43.4 MJ/kg) at an air–fuel ratio of 14.7,
/// burned to its own products.
pub fn gasoline_burn() -> vengine_analytic::Combustion {
    use vengine_analytic::*;
    Combustion {
        start: 700f64.to_radians(),
        duration: 50f64.to_radians(),
        wiebe_a: 5.0,
        wiebe_m: 2.0,
        fuel: Fuel::AirFuelRatio {
            ratio: 14.7,
            lower_heating_value: 43.4e6,
        },
        products: GasModel::burned_gas(1.87, 14.7 / stoichiometric_air_fuel_ratio(1.87))
            .expect("gasoline's products"),
        flame_speed: None,
        knock: None,
    }
}

/// The fired engine's settings in the cycle tests: at `speed_rpm` behind a 1.8 L manifold at
/// 300 K drawing from 1 bar, 300 K, into a 1.05 bar, 900 K exhaust, discharge coefficient
/// 0.7, the [`gasoline_burn`], walls at 450 K, the crankshaft held and no ramp.
pub fn fired_settings(
    speed_rpm: f64,
    steps_per_cycle: usize,
    tolerance: f64,
) -> vengine_analytic::EngineSettings {
    use vengine_analytic::*;
    EngineSettings {
        speed: rpm_to_rad_s(speed_rpm),
        intake: Intake::Manifold {
            volume: 1.8e-3,
            ambient: Reservoir {
                pressure: 1e5,
                temperature: 300.0,
            },
            temperature: Some(300.0),
            start_pressure: None,
        },
        exhaust: Reservoir {
            pressure: 1.05e5,
            temperature: 900.0,
        },
        discharge_coefficient: 0.7,
        steps_per_cycle,
        tolerance,
        combustion: Some(gasoline_burn()),
        wall_heat: Some(WallHeat {
            wall_temperature: 450.0,
        }),
        crankcase: None,
        crankshaft: None,
        ramp: None,
        exhaust_volume: None,
    }
}

/// The built-in cylinder's cycle (fired by the [`gasoline_burn`], walls at 450 K, as
/// [`built_in_cylinder_settings`]) at `rpm` on `steps` a cycle, tabulated at `pressures` from
/// the last of 4 cycles: the reduced engine's tables of one cylinder.
pub fn built_in_traces(rpm: f64, pressures: &[f64], steps: usize) -> vengine_analytic::CycleTraces {
    use vengine_analytic::*;
    let mut s = built_in_cylinder_settings(1e5, gasoline_burn());
    s.steps_per_cycle = steps;
    s.speed = rpm_to_rad_s(rpm);
    CycleTraces::from_model(
        &GasModel::nasa_air(),
        appendix_a_four().mechanism(),
        &built_in_valvetrain(),
        &s,
        pressures,
        4,
    )
    .unwrap()
}

/// The Appendix A four-cylinder, firing 1-3-4-2.
pub fn appendix_a_four() -> Engine {
    let m = Mechanism::new(appendix_a_geometry()).unwrap();
    Engine::from_firing_order(m, Strokes::Four, &[1, 3, 4, 2]).unwrap()
}

/// The reduced engine's manifold of `volume` (m³) at 300 K from `start` (Pa), drawing from
/// 1 bar and 300 K through the throttle.
pub fn traced_settings(
    gas: &vengine_analytic::GasModel,
    volume: f64,
    start: f64,
) -> vengine_analytic::TracedSettings<'_> {
    vengine_analytic::TracedSettings {
        manifold_volume: volume,
        manifold_temperature: 300.0,
        ambient: vengine_analytic::Reservoir {
            pressure: 1e5,
            temperature: 300.0,
        },
        gas,
        start_pressure: start,
    }
}

/// `cycles` cycles of the Appendix A four-cylinder (firing 1-3-4-2) through the
/// [`built_in_valvetrain`] under `settings`, behind the throttle's effective area
/// `throttle(t)` (m²), fuelled by `ecu` if given, NASA air the fresh charge, `record` called
/// after every step.
pub fn run_four_through_cams(
    settings: &vengine_analytic::EngineSettings,
    throttle: &dyn Fn(f64) -> f64,
    ecu: Option<&dyn vengine_analytic::Fueling>,
    cycles: usize,
    record: impl FnMut(&vengine_analytic::EngineStep),
) -> Result<Vec<vengine_analytic::EngineCycle>, vengine_analytic::AnalyticError> {
    let engine = appendix_a_four();
    vengine_analytic::run_engine_fueled(
        &vengine_analytic::GasModel::nasa_air(),
        engine.mechanism(),
        engine.phases(),
        &built_in_valvetrain(),
        settings,
        throttle,
        ecu,
        cycles,
        record,
    )
}

/// A sealed crankcase's trace of (volume (m³), pressure (Pa)) against the exact variable-cp
/// isentrope of air from 1 bar and 300 K at `volume_at_tdc`: the largest relative deviation of
/// its pressure, and the swing of its volume (m³).
pub fn crankcase_off_its_isentrope(trace: &[(f64, f64)], volume_at_tdc: f64) -> (f64, f64) {
    let gas = vengine_analytic::GasModel::nasa_air();
    let mass = 1e5 * volume_at_tdc / (gas.gas_constant() * 300.0);
    let worst = trace.iter().fold(0.0f64, |worst, &(volume, pressure)| {
        let t = gas.isentropic_temperature(300.0, volume_at_tdc / volume);
        let exact = mass * gas.gas_constant() * t / volume;
        worst.max((pressure / exact - 1.0).abs())
    });
    let swing = trace.iter().map(|t| t.0).fold(0.0, f64::max)
        - trace.iter().map(|t| t.0).fold(f64::INFINITY, f64::min);
    (worst, swing)
}
