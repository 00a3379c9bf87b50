//! Criterion benchmarks of the throttle models. `cargo bench -p vengine-analytic --bench throttle`

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use vengine_analytic::{Throttle, ThrottleGeometry, ThrottleTable};

fn throttle(c: &mut Criterion) {
    let t = Throttle::new(ThrottleGeometry {
        bore: 0.05,
        shaft_diameter: 0.006,
        closed_angle: 4f64.to_radians(),
    })
    .unwrap();
    let table = ThrottleTable::new(&t, 1001).unwrap();
    const N: usize = 1000;
    let angles: Vec<f64> = (0..N)
        .map(|i| (i as f64 * 0.7371).rem_euclid(t.wide_open_angle()))
        .collect();
    let mut g = c.benchmark_group("throttle");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("accurate_area_and_rate", |b| {
        b.iter(|| {
            let mut s = 0.0;
            for &a in &angles {
                s += t.area(black_box(a)) + t.area_rate_coefficient(black_box(a));
            }
            black_box(s)
        })
    });
    g.bench_function("accurate_area_and_rate_fused", |b| {
        b.iter(|| {
            let mut s = 0.0;
            for &a in &angles {
                let (area, rate) = t.area_and_rate_coefficient(black_box(a));
                s += area + rate;
            }
            black_box(s)
        })
    });
    g.bench_function("approximate_area_and_rate", |b| {
        b.iter(|| {
            let mut s = 0.0;
            for &a in &angles {
                s +=
                    t.approximate_area(black_box(a)) + t.approximate_rate_coefficient(black_box(a));
            }
            black_box(s)
        })
    });
    g.bench_function("table_area_and_rate", |b| {
        b.iter(|| {
            let mut s = 0.0;
            for &a in &angles {
                s += table.area(black_box(a)) + table.rate_coefficient(black_box(a));
            }
            black_box(s)
        })
    });
    g.finish();
}

criterion_group!(benches, throttle);
criterion_main!(benches);
