//! Criterion benchmarks of the valvetrain: solving a lobe profile on parry, and evaluating the
//! built-in engine's whole valvetrain at one crank angle (what the time-domain simulator does
//! every step). `cargo bench -p vengine --bench valvetrain`

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::f64::consts::PI;
use std::hint::black_box;
use vengine::analytic::sies::Valvetrain;
use vengine::analytic::CamLobe;
use vengine::engine_file::EngineFile;
use vengine::multibody::cam::{FlatFollowerSolver, RollerFollowerSolver};

fn lobe() -> Vec<(f64, f64)> {
    CamLobe {
        base_diameter: 0.035,
        max_lift: 0.0085,
        opening_duration: 70f64.to_radians(),
        closing_duration: 70f64.to_radians(),
        nose_dwell: 4f64.to_radians(),
        smoothing: 3.0,
    }
    .validated()
    .expect("a valid lobe")
    .profile(3600)
}

fn solve(c: &mut Criterion) {
    let profile = lobe();
    let mut g = c.benchmark_group("cam_solve_3600_point_profile");
    g.sample_size(20);
    // what `vengine cam solve` does: build the solver, then 720 crank-degree steps
    g.bench_function("flat_follower_build_and_720_contacts", |b| {
        b.iter(|| {
            let s = FlatFollowerSolver::new(black_box(&profile), 0.0175, true).unwrap();
            (0..720)
                .map(|k| s.contact((k as f64 * 0.5).to_radians()).lift)
                .sum::<f64>()
        })
    });
    g.bench_function("roller_follower_build_and_720_contacts", |b| {
        b.iter(|| {
            let s = RollerFollowerSolver::new(black_box(&profile), 0.012, 0.0175, true).unwrap();
            (0..720)
                .map(|k| s.contact((k as f64 * 0.5).to_radians()).lift)
                .sum::<f64>()
        })
    });
    g.finish();
    let flat = FlatFollowerSolver::new(&profile, 0.0175, true).unwrap();
    let roller = RollerFollowerSolver::new(&profile, 0.012, 0.0175, true).unwrap();
    let mut g = c.benchmark_group("cam_contact_one_angle");
    g.bench_function("flat", |b| {
        let mut a = 0.0;
        b.iter(|| {
            a = (a + 0.0123) % (2.0 * PI);
            flat.contact(black_box(a)).lift
        })
    });
    g.bench_function("roller", |b| {
        let mut a = 0.0;
        b.iter(|| {
            a = (a + 0.0123) % (2.0 * PI);
            roller.contact(black_box(a)).lift
        })
    });
    g.finish();
}

fn evaluate(c: &mut Criterion) {
    let file = EngineFile::builtin();
    let engine = file.engine("bench").unwrap();
    let train = vengine::valvetrain::valvetrain(&file, "bench").unwrap();
    const N: usize = 1000;
    let angles: Vec<f64> = (0..N).map(|i| i as f64 * 0.7371).collect();
    let cylinders = engine.cylinder_count();
    let mut g = c.benchmark_group("valvetrain");
    g.throughput(Throughput::Elements(N as u64));
    // every cylinder's intake and exhaust flow area at one engine angle, 1000 angles
    g.bench_function("four_cylinder_areas_at_one_angle", |b| {
        b.iter(|| {
            let mut s = 0.0;
            for &theta in &angles {
                for i in 0..cylinders {
                    let (a, e) =
                        train.areas(engine.cylinder_cycle_angle(i, black_box(theta)), 314.0);
                    s += a + e;
                }
            }
            black_box(s)
        })
    });
    g.finish();
}

criterion_group!(benches, solve, evaluate);
criterion_main!(benches);
