//! Processing a measured cam profile (thesis Ch. 5.1.3): periodic shape-preserving resampling
//! and periodic Savitzky–Golay smoothing, for evenly spaced samples over one revolution.

use crate::error::AnalyticError;

/// Periodic Savitzky–Golay smoothing: each sample replaced by the value at its centre of the
/// least-squares polynomial of `degree` through the `2·half_span + 1` samples around it (the
/// revolution wraps), repeated `passes` times. Polynomials up to `degree` pass unchanged.
///
/// ```
/// use vengine_analytic::smooth_periodic;
/// // a constant passes unchanged (the weights sum to 1, to rounding)
/// let flat = vec![2.0; 12];
/// let smoothed = smooth_periodic(&flat, 2, 2, 3).unwrap();
/// assert!(smoothed.iter().all(|v| (v - 2.0).abs() < 1e-12));
/// // a one-sample spike of 35 under the 5-point quadratic filter: its centre weight,
/// // (3·(3m² + 3m − 1) − 5·0)/((2m + 3)(2m + 1)(2m − 1)) at m = 2, is 17/35
/// let mut spike = vec![0.0; 12];
/// spike[6] = 35.0;
/// assert!((smooth_periodic(&spike, 2, 2, 1).unwrap()[6] - 17.0).abs() < 1e-12);
/// ```
pub fn smooth_periodic(
    values: &[f64],
    half_span: usize,
    degree: usize,
    passes: usize,
) -> Result<Vec<f64>, AnalyticError> {
    let n = values.len();
    let span = 2 * half_span + 1;
    let bad = |reason: String| AnalyticError::OutOfRange {
        parameter: "smoothing",
        value: f64::NAN,
        reason,
    };
    if half_span == 0 || span > n {
        return Err(bad(format!(
            "a span of {span} samples needs 1 ≤ half span and span ≤ {n} samples"
        )));
    }
    let weights = savitzky_golay_weights(half_span, degree)?;
    let mut current = values.to_vec();
    for _ in 0..passes {
        current = (0..n)
            .map(|k| {
                weights
                    .iter()
                    .enumerate()
                    .map(|(i, w)| w * current[(k + n + i - half_span) % n])
                    .sum()
            })
            .collect();
    }
    Ok(current)
}

/// The Savitzky–Golay smoothing weights: the value at its centre of the least-squares
/// polynomial of `degree` through `2·half_span + 1` evenly spaced samples, as weights on the
/// samples (from the first to the last).
///
/// `w_j = Σ_k p_k(0)·p_k(x_j) / Σ_i p_k(x_i)²` over `k = 0 … degree`, where `x_j = j/half_span`
/// for `j = −half_span … half_span` and the `p_k` are the polynomials orthogonal on those points
/// (Gram's), built by multiplying the last by `x` and orthogonalising it against all before it
/// twice (Gram–Schmidt with re-orthogonalisation). This is the least-squares projection
/// (Savitzky and Golay 1964; the thesis smooths its measured profiles with it, Ch. 5.1.3)
/// written so that it stays exact to rounding at any degree below the span: the normal
/// equations in the powers of `j`, solved directly, lose accuracy as the degree grows (a
/// weight 2e-5 off at degree 20, and 0.06 off one of 0.32 at degree 28, on 61 samples).
///
/// Arguments: `half_span` (samples either side, at least 1), `degree` (below `2·half_span`).
///
/// ```
/// use vengine_analytic::savitzky_golay_weights;
/// // the 5-point quadratic filter of Savitzky and Golay's first table: (−3, 12, 17, 12, −3)/35
/// let w = savitzky_golay_weights(2, 2).unwrap();
/// for (w, table) in w.iter().zip([-3.0, 12.0, 17.0, 12.0, -3.0]) {
///     assert!((w - table / 35.0).abs() < 1e-15);
/// }
/// // degree 0 is the moving average
/// assert!(savitzky_golay_weights(3, 0).unwrap().iter().all(|w| (w - 1.0 / 7.0).abs() < 1e-15));
/// ```
pub fn savitzky_golay_weights(half_span: usize, degree: usize) -> Result<Vec<f64>, AnalyticError> {
    let span = 2 * half_span + 1;
    let bad = |reason: String| AnalyticError::OutOfRange {
        parameter: "smoothing",
        value: f64::NAN,
        reason,
    };
    if half_span == 0 {
        return Err(bad("a half span of 0 samples smooths nothing".into()));
    }
    if degree + 1 >= span {
        return Err(bad(format!(
            "degree {degree} needs a span of more than {} samples",
            degree + 1
        )));
    }
    let x: Vec<f64> = (0..span)
        .map(|i| (i as f64 - half_span as f64) / half_span as f64)
        .collect();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| a * b).sum::<f64>();
    // each polynomial's values on the samples and at the centre, x = 0
    let mut basis: Vec<(Vec<f64>, f64)> = Vec::with_capacity(degree + 1);
    let mut weights = vec![0.0; span];
    let (mut next, mut next_at_centre) = (vec![1.0; span], 1.0);
    for _ in 0..=degree {
        for _ in 0..2 {
            for (p, p_centre) in &basis {
                let c = dot(&next, p) / dot(p, p);
                for (v, p) in next.iter_mut().zip(p) {
                    *v -= c * p;
                }
                next_at_centre -= c * p_centre;
            }
        }
        let norm = dot(&next, &next);
        for (w, p) in weights.iter_mut().zip(&next) {
            *w += next_at_centre * p / norm;
        }
        let times_x: Vec<f64> = next.iter().zip(&x).map(|(p, x)| p * x).collect();
        basis.push((std::mem::replace(&mut next, times_x), next_at_centre));
        next_at_centre = 0.0;
    }
    Ok(weights)
}

/// Periodic monotone cubic (PCHIP, Fritsch–Carlson) resampling of `values`, evenly spaced over
/// one period, onto `points` evenly spaced samples: it passes through the data, keeps monotone
/// stretches monotone and adds no overshoot at a flank's foot.
///
/// ```
/// use vengine_analytic::resample_periodic;
/// let v = vec![1.0, 2.0, 3.0, 2.0];
/// let r = resample_periodic(&v, 8).unwrap();
/// assert_eq!(r[0], 1.0);
/// assert_eq!(r[2], 2.0); // the data points are kept
/// ```
pub fn resample_periodic(values: &[f64], points: usize) -> Result<Vec<f64>, AnalyticError> {
    let n = values.len();
    if n < 3 || points < 1 || values.iter().any(|v| !v.is_finite()) {
        return Err(AnalyticError::OutOfRange {
            parameter: "resample",
            value: f64::NAN,
            reason: "needs at least 3 finite samples and 1 output point".into(),
        });
    }
    let y = |k: i64| values[k.rem_euclid(n as i64) as usize];
    // secants per unit sample spacing
    let delta = |k: i64| y(k + 1) - y(k);
    let slope = |k: i64| {
        let (a, b) = (delta(k - 1), delta(k));
        if a * b <= 0.0 {
            0.0
        } else {
            2.0 * a * b / (a + b)
        }
    };
    let slopes: Vec<f64> = (0..n as i64).map(slope).collect();
    Ok((0..points)
        .map(|i| {
            let x = i as f64 * n as f64 / points as f64;
            let k = x.floor() as i64;
            let t = x - k as f64;
            let (y0, y1) = (y(k), y(k + 1));
            let (m0, m1) = (
                slopes[k.rem_euclid(n as i64) as usize],
                slopes[(k + 1).rem_euclid(n as i64) as usize],
            );
            let (t2, t3) = (t * t, t * t * t);
            (2.0 * t3 - 3.0 * t2 + 1.0) * y0
                + (t3 - 2.0 * t2 + t) * m0
                + (-2.0 * t3 + 3.0 * t2) * y1
                + (t3 - t2) * m1
        })
        .collect())
}
