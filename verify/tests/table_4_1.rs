use vengine_analytic::{CrankGeometry, Cranktrain, Engine, MassProperties, Mechanism, Strokes};
use vengine_urdf::{load_cranktrain, write_cranktrain, CranktrainUrdf};
use vengine_verify::{verify, Settings};

fn table_4_1(order: &[i64]) -> Cranktrain {
    let m = Mechanism::new(CrankGeometry {
        crank_radius: 0.027,
        rod_length: 0.13,
        crank_offset: 0.0,
        pin_offset: 0.005,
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
            crankshaft_inertia: 0.08,
        },
    )
    .unwrap()
}

#[test]
fn table_4_1_verifies() {
    let train = table_4_1(&[1]);
    let urdf = write_cranktrain(&CranktrainUrdf {
        name: "t41",
        cranktrain: &train,
    });
    let mut model = load_cranktrain(&urdf).unwrap();
    let report = verify(&train, &mut model, &Settings::default()).unwrap();
    for q in &report.quantities {
        eprintln!(
            "{:24} {:12.4e} {:12.4e} {:10.1e} {}",
            q.name,
            q.max_abs_error,
            q.max_rel_error,
            q.tolerance,
            q.passed()
        );
    }
    eprintln!(
        "residual {:e} dt {:e} steps {} time {:.3}",
        report.closure_residual, report.time_step, report.steps, report.run_time
    );
    assert!(report.passed());
}

#[test]
fn appendix_a_four_cylinders_verify() {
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
    let urdf = write_cranktrain(&CranktrainUrdf {
        name: "a",
        cranktrain: &train,
    });
    let mut model = load_cranktrain(&urdf).unwrap();
    let report = verify(
        &train,
        &mut model,
        &Settings {
            rpm: 6000.0,
            alpha: 2000.0,
            ..Settings::default()
        },
    )
    .unwrap();
    for q in &report.quantities {
        eprintln!(
            "{:24} {:12.4e} {:12.4e} {:10.1e} {}",
            q.name,
            q.max_abs_error,
            q.max_rel_error,
            q.tolerance,
            q.passed()
        );
    }
    eprintln!(
        "residual {:e} dt {:e} steps {} time {:.3}",
        report.closure_residual, report.time_step, report.steps, report.run_time
    );
    assert!(report.passed());
}
