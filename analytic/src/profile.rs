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
    if degree + 1 >= span {
        return Err(bad(format!(
            "degree {degree} needs a span of more than {} samples",
            degree + 1
        )));
    }
    // convolution weights: first row of (AᵀA)⁻¹Aᵀ, A_jp = j^p
    let m = degree + 1;
    let mut ata = vec![vec![0.0f64; m]; m];
    for j in -(half_span as i64)..=half_span as i64 {
        for (r, row) in ata.iter_mut().enumerate() {
            for (c, cell) in row.iter_mut().enumerate() {
                *cell += (j as f64).powi((r + c) as i32);
            }
        }
    }
    // solve (AᵀA)·x = e₀ for the first row of its inverse (symmetric)
    let mut rhs = vec![0.0; m];
    rhs[0] = 1.0;
    let first_row = solve_dense(ata, rhs);
    let weights: Vec<f64> = (-(half_span as i64)..=half_span as i64)
        .map(|j| {
            (0..m)
                .map(|p| first_row[p] * (j as f64).powi(p as i32))
                .sum()
        })
        .collect();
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

fn solve_dense(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let m = b.len();
    for col in 0..m {
        let pivot = (col..m)
            .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
            .unwrap_or(col);
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..m {
            let f = a[row][col] / a[col][col];
            let pivot_row = a[col].clone();
            for (x, p) in a[row][col..].iter_mut().zip(&pivot_row[col..]) {
                *x -= f * p;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = vec![0.0; m];
    for row in (0..m).rev() {
        let s: f64 = (row + 1..m).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - s) / a[row][row];
    }
    x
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
