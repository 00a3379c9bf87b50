//! Criterion benchmarks of the crank-mechanism core.
//!
//! `cargo bench -p vengine-analytic` — figures are quoted in the README and docs/speed.md.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use vengine_analytic::{CrankGeometry, CylinderState, Engine, Mechanism, Strokes};

fn mechanism() -> Mechanism {
    Mechanism::new(CrankGeometry {
        crank_radius: 0.027,
        rod_length: 0.13,
        crank_offset: 0.0,
        pin_offset: -0.005,
        bore: 0.072,
        compression_ratio: 10.0,
        rod_cg_from_big_end: 0.04,
    })
    .unwrap()
}

fn single(c: &mut Criterion) {
    let m = mechanism();
    let mut group = c.benchmark_group("cylinder");
    const N: usize = 1000;
    group.throughput(Throughput::Elements(N as u64));
    // Scattered angles: one full evaluation per point, results consumed.
    let angles: Vec<f64> = (0..N)
        .map(|i| (i as f64 * 0.7371).rem_euclid(12.566))
        .collect();
    group.bench_function("evaluate", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &theta in &angles {
                let s = m.evaluate(black_box(theta), 942.0, 100.0);
                acc += s.piston_acceleration + s.rod_angle + s.rod_cg_ay + s.volume_rate;
            }
            black_box(acc)
        })
    });
    let mut out = vec![CylinderState::default(); N];
    group.bench_function("evaluate_uniform", |b| {
        b.iter(|| {
            m.evaluate_uniform(black_box(0.1), 0.0174533, 942.0, 100.0, &mut out);
            black_box(&out);
        })
    });
    group.finish();
}

fn table(c: &mut Criterion) {
    let e = Engine::from_firing_order(mechanism(), Strokes::Four, &[1, 3, 4, 2]).unwrap();
    let mut group = c.benchmark_group("cycle_table");
    group.throughput(Throughput::Elements(720 * 4));
    group.bench_with_input(
        BenchmarkId::new("four_cylinders", "720 points"),
        &e,
        |b, e| {
            b.iter(|| {
                black_box(
                    e.cycle_table(black_box(1f64.to_radians()), 942.0, 0.0)
                        .unwrap(),
                )
            })
        },
    );
    group.finish();
}

criterion_group!(benches, single, table);
criterion_main!(benches);
