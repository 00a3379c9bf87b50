//! Gas properties against textbook tables and their own calculus; the isentropic step against
//! the exact relation; the Otto cycle against its closed form and its energy balance.

use vengine_analytic::*;

fn models() -> Vec<GasModel> {
    vec![
        GasModel::constant_air(),
        GasModel::Thesis,
        GasModel::nasa_air(),
    ]
}

#[test]
fn enthalpy_and_entropy_are_consistent_with_cp() {
    for gas in models() {
        for t in [250.0, 300.0, 600.0, 999.0, 1001.0, 1800.0, 3000.0] {
            let h = 1e-4 * t;
            let dh = (gas.enthalpy(t + h) - gas.enthalpy(t - h)) / (2.0 * h);
            let ds = (gas.entropy_function(t + h) - gas.entropy_function(t - h)) / (2.0 * h);
            let du = (gas.internal_energy(t + h) - gas.internal_energy(t - h)) / (2.0 * h);
            let cp = gas.cp(t);
            assert!(
                (dh - cp).abs() < 1e-6 * cp,
                "{gas:?} {t}: dh/dT {dh} cp {cp}"
            );
            assert!((ds - cp / t).abs() < 1e-6 * cp / t);
            assert!((du - gas.cv(t)).abs() < 1e-6 * cp);
            assert!((gas.gamma(t) - cp / (cp - gas.gas_constant())).abs() < 1e-15);
        }
    }
}

/// The NASA fits are continuous where their two ranges meet (a property of the published data,
/// so a typo in a coefficient shows here).
#[test]
fn nasa_species_are_continuous_at_1000_k() {
    for s in [NITROGEN, OXYGEN, ARGON, CARBON_DIOXIDE] {
        let lo = |f: fn(&NasaSpecies, f64) -> f64| f(&s, 999.999_999);
        let hi = |f: fn(&NasaSpecies, f64) -> f64| f(&s, 1000.0);
        assert!(
            (lo(NasaSpecies::cp_over_r) - hi(NasaSpecies::cp_over_r)).abs()
                < 2e-3 * hi(NasaSpecies::cp_over_r),
            "{} cp",
            s.name
        );
        assert!(
            (lo(NasaSpecies::h_over_r) - hi(NasaSpecies::h_over_r)).abs()
                < 2e-3 * 1000.0 * hi(NasaSpecies::cp_over_r),
            "{} h",
            s.name
        );
        assert!(
            (lo(NasaSpecies::s_over_r) - hi(NasaSpecies::s_over_r)).abs()
                < 2e-3 * hi(NasaSpecies::s_over_r).abs(),
            "{} s",
            s.name
        );
    }
}

/// Dry air against the ideal-gas table of Çengel & Boles (Thermodynamics, Table A-2b):
/// cp = 1.005, 1.029, 1.075, 1.142 kJ/(kg·K) at 300, 500, 700, 1000 K; R = 0.2870.
#[test]
fn nasa_air_matches_the_textbook_table() {
    let air = GasModel::nasa_air();
    assert!((air.gas_constant() - 287.0).abs() < 0.2);
    for (t, cp) in [
        (300.0, 1005.0),
        (500.0, 1029.0),
        (700.0, 1075.0),
        (1000.0, 1142.0),
    ] {
        assert!(
            (air.cp(t) - cp).abs() < 0.003 * cp,
            "{t} K: {} vs {cp}",
            air.cp(t)
        );
    }
    assert!(air.in_range(300.0) && air.in_range(3500.0) && !air.in_range(4000.0));
}

/// The thesis' Eq. 8.8: within 0.4% of NASA air from 300 to 1000 K, then high by about 2% at
/// 1500 K, 7% at 2000 K, 29% at 2500 K (the project's reading notes).
#[test]
fn the_thesis_polynomial_holds_in_its_range_only() {
    let (thesis, nasa) = (GasModel::Thesis, GasModel::nasa_air());
    let rel = |t: f64| thesis.cp(t) / nasa.cp(t) - 1.0;
    for i in 0..=70 {
        let t = 300.0 + 10.0 * i as f64;
        assert!(rel(t).abs() < 0.004, "{t} K: {}", rel(t));
    }
    for (t, expected) in [(1500.0, 0.02), (2000.0, 0.07), (2500.0, 0.29)] {
        assert!((rel(t) - expected).abs() < 0.01, "{t} K: {}", rel(t));
    }
    assert!(thesis.in_range(300.0) && !thesis.in_range(1200.0));
}

/// The thesis' stepped isentrope (k frozen at each step's start, Eq. 8.1–8.5) converges to the
/// exact variable-cp isentrope at first order in the step; with constant k it is exact.
#[test]
fn stepped_isentrope_converges_to_the_exact_one() {
    let run = |gas: &GasModel, steps: usize| {
        let (mut p, mut t) = (1e5, 300.0);
        let r = 12f64.powf(1.0 / steps as f64);
        for _ in 0..steps {
            (p, t) = isentropic_step(gas, p, t, r);
        }
        (p, t)
    };
    let air = GasModel::nasa_air();
    let exact_t = air.isentropic_temperature(300.0, 12.0);
    let exact_p = 1e5 * 12.0 * exact_t / 300.0;
    let error = |n| run(&air, n).1 - exact_t;
    let (e1, e2) = (error(100), error(200));
    assert!((e1 / e2 - 2.0).abs() < 0.05, "order: {}", e1 / e2);
    assert!(error(10_000).abs() < 1e-2);
    assert!((run(&air, 10_000).0 - exact_p).abs() < 1e-4 * exact_p);
    let cold = GasModel::constant_air();
    let (p, t) = run(&cold, 37);
    assert!((t - 300.0 * 12f64.powf(0.4)).abs() < 1e-9 && (p - 1e5 * 12f64.powf(1.4)).abs() < 1e-5);
    // the exact isentrope really is isentropic: s°(T) − R ln p constant
    let s = |t: f64, p: f64| air.entropy_function(t) - air.gas_constant() * p.ln();
    assert!((s(exact_t, exact_p) - s(300.0, 1e5)).abs() < 1e-9);
}

#[test]
fn otto_cycle_closed_form_energy_balance_and_variable_cp_loss() {
    let cold = GasModel::constant_air();
    for r in [6.0, 8.0, 10.0, 12.0, 16.0] {
        let c = otto_cycle(&cold, r, 300.0, 1e5, 1.8e6);
        assert!((c.efficiency - (1.0 - r.powf(-0.4))).abs() < 1e-12);
    }
    for gas in models() {
        let c = otto_cycle(&gas, 10.0, 300.0, 1e5, 1.8e6);
        let rgas = gas.gas_constant();
        for s in c.states {
            assert!(
                (s.pressure * s.specific_volume - rgas * s.temperature).abs()
                    < 1e-9 * s.pressure * s.specific_volume
            );
        }
        // first law: work = heat in − heat out
        let q_out = gas.internal_energy(c.states[3].temperature)
            - gas.internal_energy(c.states[0].temperature);
        assert!((c.work - (1.8e6 - q_out)).abs() < 1e-6);
        let q_in = gas.internal_energy(c.states[2].temperature)
            - gas.internal_energy(c.states[1].temperature);
        assert!((q_in - 1.8e6).abs() < 1e-6);
        // isentropes
        let s = |st: &State| gas.entropy_function(st.temperature) - rgas * st.pressure.ln();
        assert!((s(&c.states[0]) - s(&c.states[1])).abs() < 1e-8);
        assert!((s(&c.states[2]) - s(&c.states[3])).abs() < 1e-8);
    }
    // variable specific heats cost efficiency (thesis Fig. 8.5)
    let nasa = otto_cycle(&GasModel::nasa_air(), 10.0, 300.0, 1e5, 1.8e6);
    let constant = otto_cycle(&cold, 10.0, 300.0, 1e5, 1.8e6);
    assert!(
        nasa.efficiency < constant.efficiency - 0.05,
        "{} vs {}",
        nasa.efficiency,
        constant.efficiency
    );
}
