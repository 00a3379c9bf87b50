//! The SIES framework's real-time factor: the Appendix A four-cylinder at a 1e-4 s step, every
//! step's kinematics, crankcase volume, compression-ratio equivalence and throttle recorded.
//! `cargo bench -p vengine-analytic --bench sies`

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use vengine_analytic::sies::*;
use vengine_analytic::*;

fn simulation(integrator: Integrator) -> Simulation {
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
    let e = Engine::from_firing_order(m, Strokes::Four, &[1, 3, 4, 2]).unwrap();
    let train = Cranktrain::new(
        e,
        MassProperties {
            piston_mass: 0.3,
            rod_mass: 0.4,
            rod_inertia: 1.5e-3,
            crankshaft_inertia: 1.0,
        },
    )
    .unwrap();
    let throttle = Throttle::new(ThrottleGeometry {
        bore: 0.05,
        shaft_diameter: 0.006,
        closed_angle: 4f64.to_radians(),
    })
    .unwrap();
    Simulation {
        cranktrain: train,
        crankcase_volume_tdc: Some(0.004),
        crankshaft: Crankshaft::VirtualEngine {
            torque: 100.0,
            initial_speed: 300.0,
        },
        step: 1e-4,
        integrator,
        throttle: Some((
            throttle,
            ThrottleInput::Ramp {
                from: 0.0,
                to: 1.0,
                start: 0.0,
                duration: 1.0,
            },
        )),
        connection: None,
        gas: None,
        valvetrain: None,
    }
}

fn framework(c: &mut Criterion) {
    let mut g = c.benchmark_group("sies_four_cylinders");
    const STEPS: usize = 10_000; // one simulated second at 1e-4 s
    g.throughput(Throughput::Elements(STEPS as u64));
    for (name, integrator) in [
        ("euler", Integrator::SemiImplicitEuler),
        ("rk4", Integrator::RungeKutta4),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut sim = simulation(integrator);
                let mut acc = 0.0;
                sim.run(STEPS as f64 * 1e-4, 1, |r| {
                    acc +=
                        r.cylinders[0].volume + r.crankcase_volume.unwrap() + r.throttle.unwrap().1;
                })
                .unwrap();
                black_box(acc)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, framework);
criterion_main!(benches);
