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

/// The isentrope in pressure (s° against R·ln p, Newton on cp/T) meets the one in volume (s° −
/// R·ln T against R·ln r, Newton on cv/T) through the ideal gas law, p₁/p₀ = r·T₁/T₀, for every
/// data set, from cold air to burned gas hot enough to knock.
#[test]
fn the_isentrope_in_pressure_meets_the_one_in_volume() {
    let mut gases = models();
    gases.push(GasModel::burned_gas(1.87, 1.0).unwrap());
    for gas in &gases {
        for (t0, r) in [(300.0, 12.0), (350.0, 3.0), (700.0, 1.5), (900.0, 0.5)] {
            let t1 = gas.isentropic_temperature(t0, r);
            let by_pressure = gas.isentropic_temperature_at_pressure(t0, r * t1 / t0);
            assert!(
                // measured up to 1.0e-15: both Newton solves end at a step of 1e-13
                (by_pressure - t1).abs() < 1e-12 * t1,
                "{gas:?} from {t0} K by {r}: {by_pressure} against {t1}"
            );
        }
    }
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

mod common;

/// Atoms per mole of products: (fuel carbon, H, O, N, Ar), with the air's own CO₂ carbon
/// removed by its ratio to the N₂ (from `DRY_AIR`, not from the products' code).
fn atoms(x: &[f64; 7]) -> (f64, f64, f64, f64, f64) {
    let [co2, h2o, co, h2, o2, n2, ar] = *x;
    let air_carbon = n2 * DRY_AIR[3].1 / DRY_AIR[0].1;
    let fuel_carbon = co2 + co - air_carbon;
    let oxygen = 2.0 * co2 + co + h2o + 2.0 * o2 - 2.0 * air_carbon;
    (fuel_carbon, 2.0 * h2o + 2.0 * h2, oxygen, 2.0 * n2, ar)
}

mod products {
    use super::*;
    use proptest::prelude::*;

    const REGRESSIONS: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../proptest-regressions/analytic-products.txt"
    );

    proptest! {
        #![proptest_config(common::config(256, REGRESSIONS))]

        /// The products conserve every element of fuel and air: H/C is the fuel's, the oxygen
        /// over what complete combustion needs is λ, N₂ and Ar keep the air's ratio; lean
        /// products hold no CO or H₂, rich ones no O₂ and obey the water–gas shift K = 3.5.
        #[test]
        fn combustion_products_balance_the_atoms(y in 1.0f64..4.0, lambda in 0.6f64..3.0) {
            let x = combustion_products(y, lambda).unwrap();
            prop_assert!((x.iter().sum::<f64>() - 1.0).abs() < 1e-14);
            prop_assert!(x.iter().all(|v| *v >= 0.0));
            let (c, h, o, n, ar) = atoms(&x);
            prop_assert!((h / c - y).abs() < 1e-9 * y, "H/C {}", h / c);
            let needed = 2.0 * c * (1.0 + y / 4.0);
            prop_assert!((o / needed - lambda).abs() < 1e-9, "λ {}", o / needed);
            let air_n_per_ar = 2.0 * DRY_AIR[0].1 / DRY_AIR[2].1;
            prop_assert!((n / ar / air_n_per_ar - 1.0).abs() < 1e-12);
            let [co2, h2o, co, h2, o2, _, _] = x;
            if lambda >= 1.0 {
                prop_assert!(co == 0.0 && h2 == 0.0);
            } else {
                prop_assert!(o2 == 0.0);
                let k = co * h2o / ((co2 - n * 0.5 * DRY_AIR[3].1 / DRY_AIR[0].1) * h2);
                prop_assert!((k / 3.5 - 1.0).abs() < 1e-8, "K {k}");
            }
        }

        /// The mixture held as one polynomial per unit mass is the mass-weighted sum of its
        /// species, computed species by species: cp, h and s° at any temperature.
        #[test]
        fn a_mixture_is_the_sum_of_its_species(
            y in 1.0f64..4.0, lambda in 0.6f64..3.0, t in 300.0f64..3000.0,
        ) {
            let x = combustion_products(y, lambda).unwrap();
            let gas = GasModel::burned_gas(y, lambda).unwrap();
            let molar: f64 = PRODUCT_SPECIES.iter().zip(x).map(|(s, x)| x * s.molar_mass).sum();
            let per_mass = |f: &dyn Fn(&NasaSpecies) -> f64| -> f64 {
                PRODUCT_SPECIES
                    .iter()
                    .zip(x)
                    .map(|(s, x)| x * s.molar_mass / molar * UNIVERSAL_GAS_CONSTANT / s.molar_mass * f(s))
                    .sum()
            };
            prop_assert!((gas.gas_constant() - UNIVERSAL_GAS_CONSTANT / molar).abs() < 1e-9);
            let cp = per_mass(&|s| s.cp_over_r(t));
            prop_assert!((gas.cp(t) / cp - 1.0).abs() < 1e-12);
            let h = per_mass(&|s| s.h_over_r(t));
            prop_assert!((gas.enthalpy(t) - h).abs() < 1e-9 * h.abs().max(1e6));
            let s0 = per_mass(&|s| s.s_over_r(t));
            prop_assert!((gas.entropy_function(t) - s0).abs() < 1e-9 * s0.abs());
        }
    }
}

/// A two-component charge: its properties are linear in the burned fraction, its enthalpies
/// sensible, and turning fresh gas into burned gas in a closed rigid vessel without heat keeps
/// the internal energy (the first law's composition term, integrated, against u_b(T) = u_f(T₀)
/// solved directly).
#[test]
fn a_charge_blends_linearly_and_burns_at_constant_internal_energy() {
    let fresh = GasModel::nasa_air();
    let burned = GasModel::burned_gas(1.87, 1.0).unwrap();
    let c = Charge::new(&fresh, &burned).unwrap();
    // linear in the burned fraction, and sensible at 298.15 K
    for t in [300.0, 900.0, 1800.0, 2600.0] {
        let (f, b, m) = (c.at(0.0), c.at(1.0), c.at(0.3));
        assert!((m.cp(t) - (0.7 * f.cp(t) + 0.3 * b.cp(t))).abs() < 1e-9);
        assert!(
            (m.gas_constant() - (0.7 * f.gas_constant() + 0.3 * b.gas_constant())).abs() < 1e-9
        );
        // differences of h are the data's own
        assert!(
            ((b.enthalpy(t) - b.enthalpy(400.0)) - (burned.enthalpy(t) - burned.enthalpy(400.0)))
                .abs()
                < 1e-6
        );
        assert!(
            (c.conversion_energy(t) - (b.internal_energy(t) - f.internal_energy(t))).abs() < 1e-9
        );
    }
    assert!(c.at(1.0).enthalpy(STANDARD_TEMPERATURE).abs() < 1e-9);
    // a closed rigid litre of fresh gas at 2000 K turned wholly into burned gas over 1 ms
    // without heat: u is conserved, so the end temperature solves u_b(T) = u_f(2000 K)
    let mut s = GasState {
        mass: 1e-3,
        temperature: 2000.0,
    };
    let mut burned_mass = 0.0;
    let (n, span) = (1000, 1e-3);
    let dt = span / n as f64;
    let rate = |s: &GasState, mb: f64| {
        let r = charge_rates(&c, s, mb, 1e-3, 0.0, &[], 0.0, 1e-3 / span).unwrap();
        (r.temperature, r.burned_mass)
    };
    for _ in 0..n {
        let k1 = rate(&s, burned_mass);
        let at = |k: (f64, f64), h: f64| {
            (
                GasState {
                    temperature: s.temperature + h * k.0,
                    ..s
                },
                burned_mass + h * k.1,
            )
        };
        let (s2, b2) = at(k1, 0.5 * dt);
        let k2 = rate(&s2, b2);
        let (s3, b3) = at(k2, 0.5 * dt);
        let k3 = rate(&s3, b3);
        let (s4, b4) = at(k3, dt);
        let k4 = rate(&s4, b4);
        s.temperature += dt / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        burned_mass += dt / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
    }
    let target = c
        .at(1.0)
        .temperature_from_internal_energy(c.at(0.0).internal_energy(2000.0), 2000.0);
    assert!((burned_mass - 1e-3).abs() < 1e-15);
    assert!(
        (s.temperature - target).abs() < 1e-6,
        "{} {target}",
        s.temperature
    );
    // products of a real fuel at these temperatures differ from air: the test is not empty
    assert!((target - 2000.0).abs() > 10.0, "{target}");
}

#[test]
fn charges_of_different_kinds_are_refused() {
    let e = Charge::new(
        &GasModel::constant_air(),
        &GasModel::burned_gas(1.87, 1.0).unwrap(),
    );
    assert!(e.is_err());
    assert!(combustion_products(1.87, 0.3).is_err());
    assert!(combustion_products(-1.0, 1.0).is_err());
    assert!(combustion_products(1.87, f64::NAN).is_err());
}
