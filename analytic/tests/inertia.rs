//! Engine inertia: the kinetic-energy reflection, the Savitzky–Golay derivative and its noise,
//! and the thesis' simulated two-run experiment, without and with noise.

use std::f64::consts::PI;
use vengine_analytic::*;

/// A deterministic Gaussian generator (xorshift64* and Box–Muller) for repeatable noise.
struct Noise(u64);
impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn gauss(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
    }
}

#[test]
fn reflected_inertia_balances_kinetic_energy() {
    // A crank at ω drives a cam at ω/2 and a pump at 3ω: ½·J_eff·ω² must equal the sum of
    // every part's ½·J·ω_i².
    let parts = [
        DrivenComponent {
            name: "cam".into(),
            inertia: 0.01,
            speed_ratio: 0.5,
        },
        DrivenComponent {
            name: "pump".into(),
            inertia: 0.002,
            speed_ratio: -3.0,
        },
    ];
    let omega: f64 = 420.0;
    let j = effective_inertia(0.2, &parts, 0.5, 0.03).unwrap();
    let energy = 0.5 * 0.2 * omega * omega
        + 0.5 * 0.01 * (0.5 * omega).powi(2)
        + 0.5 * 0.002 * (3.0 * omega).powi(2)
        + 0.5 * 0.5 * (0.03 * omega).powi(2);
    assert!((0.5 * j * omega * omega - energy).abs() < 1e-12 * energy);
    // the thesis' 2·(J_int + J_exh) would make camshafts count 8 times too much
    assert!(effective_inertia(-1.0, &[], 0.0, 0.0).is_err());
    assert!(effective_inertia(1.0, &[], f64::NAN, 0.0).is_err());
}

#[test]
fn savitzky_golay_is_exact_for_low_degree_polynomials_on_uneven_steps() {
    let time: Vec<f64> = (0..60)
        .map(|i| i as f64 * 0.01 + 0.003 * (i as f64 * 1.7).sin())
        .collect();
    let values: Vec<f64> = time.iter().map(|t| 3.0 - 2.0 * t + 5.0 * t * t).collect();
    let (smooth, slope) = savitzky_golay(&time, &values, 4, 2);
    for (i, t) in time.iter().enumerate() {
        assert!((smooth[i] - values[i]).abs() < 1e-10);
        assert!((slope[i] - (-2.0 + 10.0 * t)).abs() < 1e-8, "{i}");
    }
}

#[test]
fn derivative_noise_follows_the_stated_formula() {
    // slope noise of an n-point fit: σ·√(12/(n(n²−1)))/Δt
    let (dt, sigma, w) = (0.01, 0.5, 7usize);
    let n = (2 * w + 1) as f64;
    let predicted = sigma * (12.0 / (n * (n * n - 1.0))).sqrt() / dt;
    let mut noise = Noise(0x9E37_79B9_7F4A_7C15);
    let time: Vec<f64> = (0..4000).map(|i| i as f64 * dt).collect();
    let values: Vec<f64> = time
        .iter()
        .map(|t| 100.0 + 30.0 * t + sigma * noise.gauss())
        .collect();
    let (_, slope) = savitzky_golay(&time, &values, w, 2);
    let inner = &slope[w..slope.len() - w];
    let mean = inner.iter().sum::<f64>() / inner.len() as f64;
    let sd = (inner.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / inner.len() as f64).sqrt();
    assert!((mean - 30.0).abs() < 0.2, "mean slope {mean}");
    assert!(
        (sd / predicted - 1.0).abs() < 0.1,
        "measured {sd} predicted {predicted}"
    );
}

fn rpm(v: f64) -> f64 {
    v * PI / 30.0
}

fn runs(period: f64) -> (RunUp, RunUp) {
    let (tb, wb) = simulate_run_up(0.3, example_wot_torque, rpm(2000.0), rpm(7000.0), period);
    let (ta, wa) = simulate_run_up(0.8, example_wot_torque, rpm(2000.0), rpm(7000.0), period);
    (RunUp::new(tb, wb).unwrap(), RunUp::new(ta, wa).unwrap())
}

/// The thesis' simulated experiment (Ch. 7.4): I_e = 0.3, I_a = 0.5 kg·m², a WOT torque curve,
/// 2000–7000 rpm, logged at 1 kHz. Without noise every bin gives 0.3: the only error left is the
/// smoothing derivative's bias, which over a 21-sample (20 ms) window is below 1e-5 of the
/// acceleration, amplified by α_e/(α_e − α_a) ≈ 1.6 in the estimate.
#[test]
fn simulated_experiment_recovers_the_engine_inertia() {
    let (base, added) = runs(0.001);
    let e = estimate_inertia(&base, &added, 0.5, rpm(250.0), 10).unwrap();
    assert!(e.bins.len() >= 15);
    for b in &e.bins {
        assert!(
            (b.inertia - 0.3).abs() < 0.3 * 1.6e-5,
            "{} rpm: {}",
            b.speed * 30.0 / PI,
            b.inertia
        );
    }
    assert!((e.mean - 0.3).abs() < 0.3 * 1.6e-5 && e.spread < 0.3 * 1.6e-5);
}

/// Logged at 100 Hz with 3 rpm of noise: the noisy estimate's mean differs from the noiseless
/// one (same logs, same settings: the same smoothing bias) by no more than the noise explains,
/// 3·spread/√bins, and both recover 0.3 to within 1%.
#[test]
fn noisy_experiment_recovers_the_engine_inertia_within_its_spread() {
    let (clean_base, clean_added) = runs(0.01);
    let mut noise = Noise(42);
    let mut noisy = |run: &RunUp| {
        let w = run
            .speed()
            .iter()
            .map(|v| v + rpm(3.0) * noise.gauss())
            .collect();
        RunUp::new(run.time().to_vec(), w).unwrap()
    };
    let (base, added) = (noisy(&clean_base), noisy(&clean_added));
    let clean = estimate_inertia(&clean_base, &clean_added, 0.5, rpm(250.0), 15).unwrap();
    let e = estimate_inertia(&base, &added, 0.5, rpm(250.0), 15).unwrap();
    let n = e.bins.len() as f64;
    assert!(e.spread > 0.0);
    assert!(
        (e.mean - clean.mean).abs() < 3.0 * e.spread / n.sqrt(),
        "noisy {} clean {} spread {} over {n} bins",
        e.mean,
        clean.mean,
        e.spread
    );
    assert!((clean.mean - 0.3).abs() < 0.003 && (e.mean - 0.3).abs() < 0.003);
}

#[test]
fn bad_logs_are_rejected_with_a_reason() {
    let err = RunUp::new(vec![0.0, 1.0], vec![1.0, 2.0]).unwrap_err();
    assert!(err.to_string().contains("too short"), "{err}");
    let t: Vec<f64> = (0..20).map(|i| i as f64).collect();
    let mut back = t.clone();
    back[7] = 3.0;
    let err = RunUp::new(back, vec![1.0; 20]).unwrap_err();
    assert!(
        err.to_string()
            == "run_up sample 8: the time 3 s does not increase (the sample before is at 6 s)",
        "{err}"
    );
    let mut nan = vec![1.0; 20];
    nan[4] = f64::NAN;
    assert_eq!(
        RunUp::new(t.clone(), nan).unwrap_err().to_string(),
        "run_up sample 5: the speed is not a finite number"
    );
    let mut inf = t.clone();
    inf[11] = f64::INFINITY;
    assert_eq!(
        RunUp::new(inf.clone(), vec![1.0; 20])
            .unwrap_err()
            .to_string(),
        "run_up sample 12: the time is not a finite number"
    );
    // the first bad sample, whichever of the two is bad in it
    let mut late = vec![1.0; 20];
    late[15] = f64::NAN;
    assert_eq!(
        RunUp::new(inf.clone(), late).unwrap_err().to_string(),
        "run_up sample 12: the time is not a finite number"
    );
    let mut early = vec![1.0; 20];
    early[3] = f64::NEG_INFINITY;
    assert_eq!(
        RunUp::new(inf, early).unwrap_err().to_string(),
        "run_up sample 4: the speed is not a finite number"
    );
    // no common speed range
    let slow = RunUp::new(t.clone(), t.iter().map(|x| 100.0 + x).collect()).unwrap();
    let fast = RunUp::new(t.clone(), t.iter().map(|x| 500.0 + x).collect()).unwrap();
    let err = estimate_inertia(&slow, &fast, 0.5, 1.0, 3).unwrap_err();
    assert!(err.to_string().contains("share no speed range"), "{err}");
    assert!(estimate_inertia(&slow, &slow, 0.0, 1.0, 3).is_err());
    // regression: the same log twice (the vengine CLI wrote an inertia of inf with exit 0), or
    // the two swapped (a negative inertia), where the added inertia does not slow the run
    let (baseline, added) = runs(1e-3);
    for (b, a) in [(&baseline, &baseline), (&added, &baseline)] {
        let err = estimate_inertia(b, a, 0.5, rpm(250.0), 10)
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("added = ") && err.contains("rpm the run with the added inertia"),
            "{err}"
        );
    }
    // a coast-down (both decelerating under the same 60 N·m of drag, the heavier less) is as
    // good as a run-up: ω = ω_0 − 60/I·t, logged at 1 kHz from 7000 to 2000 rpm
    let coast = |inertia: f64| {
        let rate = 60.0 / inertia;
        let n = ((rpm(7000.0) - rpm(2000.0)) / rate / 1e-3) as usize;
        let time: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        let speed = time.iter().map(|t| rpm(7000.0) - rate * t).collect();
        RunUp::new(time, speed).unwrap()
    };
    let e = estimate_inertia(&coast(0.3), &coast(0.8), 0.5, rpm(250.0), 10).unwrap();
    assert!(
        e.bins.len() >= 15 && (e.mean - 0.3).abs() < 1e-9,
        "{}",
        e.mean
    );
    assert!(estimate_inertia(&slow, &slow, 0.5, 1.0, 1).is_err());
}

/// A log with an outlier speed (a sample of 2e36 rpm, as a damaged log had it), or bins far
/// narrower than anything a log resolves, would split the shared speed range into more bins
/// than there is memory: refused, naming the bin width and the range. Regression (found by
/// the `logs` fuzz target): `Vec::with_capacity` panicked with a capacity overflow.
#[test]
fn more_bins_than_the_limit_are_refused() {
    let (baseline, added) = runs(1e-3);
    // the simulated runs hold 2000–7000 rpm: 10 000 bins of 0.5 rpm, just within the limit
    assert!(estimate_inertia(&baseline, &added, 0.5, rpm(0.5), 10).is_ok());
    for (run, bin) in [(&baseline, rpm(1e-300)), (&baseline, rpm(0.4))] {
        let err = estimate_inertia(run, &added, 0.5, bin, 10)
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("bin_width = ") && err.contains("at most 10000"),
            "{err}"
        );
    }
    // a sample past 100 000 rpm is refused by the log itself, naming it (the fuzzers' 2e36
    // rpm, which had asked the estimate for 10³⁵ bins)
    let mut speed = baseline.speed().to_vec();
    let middle = speed.len() / 2;
    for glitch in [2e36, -1.0001e5] {
        speed[middle] = rpm(glitch);
        let err = RunUp::new(baseline.time().to_vec(), speed.clone())
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with(&format!("run_up sample {}: a speed of", middle + 1))
                && err.contains("beyond 100 000 rev/min"),
            "{err}"
        );
    }
    speed[middle] = rpm(9.9999e4);
    assert!(RunUp::new(baseline.time().to_vec(), speed).is_ok());
}
