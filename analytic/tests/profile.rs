//! Profile processing: Savitzky–Golay keeps polynomials and cuts noise by its predicted
//! factor; PCHIP keeps the data and their monotony.

use vengine_analytic::*;

#[test]
fn savitzky_golay_keeps_local_polynomials_and_cuts_noise_as_predicted() {
    let n = 400;
    let cubic: Vec<f64> = (0..n)
        .map(|k| {
            let x = k as f64 / n as f64;
            1.0 + 2.0 * x - 3.0 * x * x + 0.5 * x * x * x
        })
        .collect();
    let s = smooth_periodic(&cubic, 6, 3, 2).unwrap();
    for k in 20..n - 20 {
        assert!((s[k] - cubic[k]).abs() < 1e-12, "{k}");
    }
    // white noise: variance falls by Σw² per pass; the tabulated quadratic 9-point weights
    // (Savitzky & Golay 1964) are (−21, 14, 39, 54, 59, 54, 39, 14, −21)/231
    let mut state = 12345u64;
    let mut noise = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % 1_000_000) as f64 / 1_000_000.0 - 0.5
    };
    let v: Vec<f64> = (0..200_000).map(|_| noise()).collect();
    let var = |x: &[f64]| x.iter().map(|a| a * a).sum::<f64>() / x.len() as f64;
    let one = smooth_periodic(&v, 4, 2, 1).unwrap();
    let table = [-21.0, 14.0, 39.0, 54.0, 59.0, 54.0, 39.0, 14.0, -21.0];
    let predicted: f64 = table.iter().map(|w: &f64| (w / 231.0).powi(2)).sum();
    let ratio = var(&one) / var(&v);
    assert!(
        (ratio - predicted).abs() < 0.01,
        "variance ratio {ratio}, predicted {predicted}"
    );
    // and the weights themselves: an impulse comes out as the table
    let mut impulse = vec![0.0; 40];
    impulse[20] = 1.0;
    let response = smooth_periodic(&impulse, 4, 2, 1).unwrap();
    for (j, w) in table.iter().enumerate() {
        assert!((response[24 - j] - w / 231.0).abs() < 1e-14, "{j}");
    }
    assert!(smooth_periodic(&v[..5], 4, 2, 1).is_err());
    assert!(smooth_periodic(&v[..50], 2, 4, 1).is_err());
    // at their bounds: a span of 2·4 + 1 = 9 samples fits 9 and not 8; on a span of 5 a
    // cubic (4 coefficients) is determined and a quartic (5, through every point) refused
    assert!(smooth_periodic(&v[..9], 4, 2, 1).is_ok());
    assert!(smooth_periodic(&v[..8], 4, 2, 1).is_err());
    assert!(smooth_periodic(&v[..50], 2, 3, 1).is_ok());
}

#[test]
fn pchip_resampling_keeps_data_and_monotony() {
    let data = vec![0.0, 0.0, 0.1, 0.5, 2.0, 5.0, 5.5, 5.6, 5.6, 3.0, 1.0, 0.0];
    let r = resample_periodic(&data, 120).unwrap();
    for (k, d) in data.iter().enumerate() {
        assert!((r[10 * k] - d).abs() < 1e-15, "data point {k}");
    }
    // rising from sample 1 to 7, falling from 8 to 11: so is the resample, with no overshoot
    for i in 10..70 {
        assert!(r[i + 1] >= r[i] - 1e-15, "{i}");
    }
    for i in 80..110 {
        assert!(r[i + 1] <= r[i] + 1e-15, "{i}");
    }
    let (lo, hi) = (0.0, 5.6);
    assert!(r.iter().all(|v| *v >= lo - 1e-15 && *v <= hi + 1e-15));
    // a straight ramp's interior is reproduced exactly
    let ramp: Vec<f64> = (0..20).map(|k| k as f64).collect();
    let rr = resample_periodic(&ramp, 200).unwrap();
    for (i, v) in rr.iter().enumerate().take(180).skip(20) {
        assert!((v - i as f64 / 10.0).abs() < 1e-12, "{i}");
    }
    // a strict peak and a strict trough, each steeper on one side (where the secants'
    // harmonic mean would tilt the tangent and overshoot): level tangents there, so the
    // resample stays within the data's range
    let peaked = vec![0.0, 1.0, 3.0, 2.5, 0.5, -1.0, -0.8, 0.0];
    let rp = resample_periodic(&peaked, 800).unwrap();
    assert!(rp.iter().all(|v| *v >= -1.0 - 1e-15 && *v <= 3.0 + 1e-15));
    assert!(resample_periodic(&[1.0, 2.0], 10).is_err());
}

/// The weights against the published closed forms for every span up to 1001 samples
/// (quadratic = cubic and quartic = quintic, Savitzky and Golay 1964, in Madden's 1978
/// closed form for half span m).
#[test]
fn savitzky_golay_weights_are_the_closed_forms() {
    for m in 2..=500usize {
        let mf = m as f64;
        let quadratic = |j: f64| {
            3.0 * (3.0 * mf * mf + 3.0 * mf - 1.0 - 5.0 * j * j)
                / ((2.0 * mf + 3.0) * (2.0 * mf + 1.0) * (2.0 * mf - 1.0))
        };
        let quartic = |j: f64| {
            15.0 / 4.0
                * ((15.0 * mf.powi(4) + 30.0 * mf.powi(3) - 35.0 * mf * mf - 50.0 * mf + 12.0)
                    - 35.0 * (2.0 * mf * mf + 2.0 * mf - 3.0) * j * j
                    + 63.0 * j.powi(4))
                / ((2.0 * mf + 5.0)
                    * (2.0 * mf + 3.0)
                    * (2.0 * mf + 1.0)
                    * (2.0 * mf - 1.0)
                    * (2.0 * mf - 3.0))
        };
        for (degree, form) in [
            (2, &quadratic as &dyn Fn(f64) -> f64),
            (3, &quadratic),
            (4, &quartic),
            (5, &quartic),
        ] {
            if degree >= 2 * m {
                continue;
            }
            let w = savitzky_golay_weights(m, degree).unwrap();
            let centre = form(0.0);
            for (i, w) in w.iter().enumerate() {
                let j = i as f64 - mf;
                assert!(
                    (w - form(j)).abs() <= 1e-13 * centre,
                    "m {m}, degree {degree}, j {j}: {w} against {}",
                    form(j)
                );
            }
        }
    }
}

/// Any degree below the span: the weights pass every polynomial up to their degree
/// (Σ w_j·x_jᵖ = 1 for p = 0, else 0, on x_j = j/m) and are symmetric. The normal equations in
/// the powers of j, solved directly as the smoothing did before, missed a weight by 0.06 (of
/// 0.32) at degree 28 on 61 samples (measured against 200-digit arithmetic; a regression). At the
/// highest degree, 2m − 1 on 2m + 1 samples, the least-squares projection is fixed by a
/// construction of its own: the polynomials are then everything orthogonal to the 2m-th
/// difference d, so the weights are e_m − d_m·d/‖d‖².
#[test]
fn savitzky_golay_weights_pass_polynomials_at_any_degree() {
    for m in 1..=40usize {
        for degree in 0..2 * m {
            let w = savitzky_golay_weights(m, degree).unwrap();
            let x: Vec<f64> = (0..=2 * m)
                .map(|i| (i as f64 - m as f64) / m as f64)
                .collect();
            for p in 0..=degree {
                let moment: f64 = w.iter().zip(&x).map(|(w, x)| w * x.powi(p as i32)).sum();
                let expected = if p == 0 { 1.0 } else { 0.0 };
                assert!(
                    (moment - expected).abs() < 1e-12,
                    "m {m}, degree {degree}, power {p}: moment {moment}"
                );
            }
            // symmetric (the samples are)
            for i in 0..=m {
                assert!(
                    (w[i] - w[2 * m - i]).abs() < 1e-13,
                    "m {m}, degree {degree}"
                );
            }
        }
    }
    // degree 2m − 1: the projection away from the 2m-th difference
    for m in 1..=12usize {
        let w = savitzky_golay_weights(m, 2 * m - 1).unwrap();
        let n = 2 * m;
        // the 2m-th difference's weights, (−1)^(i+m)·C(2m, i), normalised to unit length
        let mut binomial = vec![1.0f64; n + 1];
        for i in 1..=n {
            binomial[i] = binomial[i - 1] * (n + 1 - i) as f64 / i as f64;
        }
        let d: Vec<f64> = binomial
            .iter()
            .enumerate()
            .map(|(i, b)| if (i + m) % 2 == 0 { *b } else { -b })
            .collect();
        let norm2: f64 = d.iter().map(|v| v * v).sum();
        for (i, w) in w.iter().enumerate() {
            let expected = if i == m { 1.0 } else { 0.0 } - d[m] * d[i] / norm2;
            assert!(
                (w - expected).abs() < 1e-13,
                "m {m}, sample {i}: {w} against {expected}"
            );
        }
    }
}
