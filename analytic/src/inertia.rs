//! Engine inertia (thesis Ch. 7): the effective inertia of everything turning with the
//! crankshaft, and its measurement from two run-ups.

use crate::error::{finite, AnalyticError};

/// A part driven by the crankshaft at a fixed speed ratio (gear, chain or belt without slip).
#[derive(Debug, Clone, PartialEq)]
pub struct DrivenComponent {
    /// Its name (for reports).
    pub name: String,
    /// Moment of inertia about its own axis (kg·m²), ≥ 0.
    pub inertia: f64,
    /// Its speed over the crankshaft's, ω_i/ω_crank (0.5 for a four-stroke camshaft).
    pub speed_ratio: f64,
}

/// Effective inertia at the crankshaft, J_eff = J_crank + Σ (ω_i/ω_crank)²·J_i + m_chain·R_crank²
/// (kg·m²), from the kinetic energy ½·J_eff·ω_crank² of the whole drive (Eq. 7.1–7.7,
/// corrected: the thesis reflects inertias by the plain radius ratio and adds camshafts at half
/// speed as 2·(J_int + J_exh); kinetic energy gives the square of the speed ratio, 1/4).
///
/// `chain_mass` (kg) moves at the crank sprocket's rim speed ω·`crank_sprocket_radius` (m).
///
/// ```
/// use vengine_analytic::{effective_inertia, DrivenComponent};
/// let cams = [
///     DrivenComponent { name: "intake cam".into(), inertia: 0.004, speed_ratio: 0.5 },
///     DrivenComponent { name: "exhaust cam".into(), inertia: 0.004, speed_ratio: 0.5 },
/// ];
/// // 0.1 + 0.25·0.008 + 0.3·0.02² = 0.10212 kg·m²
/// let j = effective_inertia(0.1, &cams, 0.3, 0.02).unwrap();
/// assert!((j - 0.10212).abs() < 1e-15);
/// ```
pub fn effective_inertia(
    crank_inertia: f64,
    components: &[DrivenComponent],
    chain_mass: f64,
    crank_sprocket_radius: f64,
) -> Result<f64, AnalyticError> {
    let non_negative = |parameter: &'static str, value: f64| {
        finite(parameter, value)?;
        if value < 0.0 {
            return Err(AnalyticError::OutOfRange {
                parameter,
                value,
                reason: "must not be negative".into(),
            });
        }
        Ok(value)
    };
    let mut j = non_negative("crank_inertia", crank_inertia)?;
    for c in components {
        non_negative("inertia", c.inertia)?;
        finite("speed_ratio", c.speed_ratio)?;
        j += c.speed_ratio * c.speed_ratio * c.inertia;
    }
    j += non_negative("chain_mass", chain_mass)?
        * non_negative("crank_sprocket_radius", crank_sprocket_radius)?.powi(2);
    Ok(j)
}

/// The fastest crank speed a run-up log may hold (rad/s): 100 000 rev/min, beyond any
/// crankshaft's (a model aero engine's turns at some 30 000), so that a sample past it is a
/// logging glitch, refused naming it, rather than a bin range the estimate cannot hold.
pub const MAX_RUN_UP_SPEED: f64 = 100_000.0 * std::f64::consts::PI / 30.0;

/// A logged run-up: time (s, strictly increasing) and crank speed (rad/s).
#[derive(Debug, Clone, PartialEq)]
pub struct RunUp {
    time: Vec<f64>,
    speed: Vec<f64>,
}

impl RunUp {
    /// Checks the log: at least 2·`MIN_HALF_WINDOW` + 1 samples, finite, time strictly
    /// increasing, every speed within ±[`MAX_RUN_UP_SPEED`].
    ///
    /// A bad sample is refused as [`AnalyticError::InvalidSample`] naming the first one (from
    /// 1), so that a reader can name its line; a log too short or of two lengths as
    /// [`AnalyticError::OutOfRange`].
    pub fn new(time: Vec<f64>, speed: Vec<f64>) -> Result<Self, AnalyticError> {
        let bad = |reason: String| AnalyticError::OutOfRange {
            parameter: "run_up",
            value: f64::NAN,
            reason,
        };
        if time.len() != speed.len() {
            return Err(bad("time and speed differ in length".into()));
        }
        if time.len() < 2 * MIN_HALF_WINDOW + 1 {
            return Err(bad(format!(
                "{} samples is too short (at least {} are needed)",
                time.len(),
                2 * MIN_HALF_WINDOW + 1
            )));
        }
        let bad_sample = |index: usize, reason: String| AnalyticError::InvalidSample {
            series: "run_up",
            sample: index + 1,
            reason,
        };
        if let Some(i) = (0..time.len()).find(|&i| !(time[i].is_finite() && speed[i].is_finite())) {
            let what = if time[i].is_finite() { "speed" } else { "time" };
            return Err(bad_sample(i, format!("the {what} is not a finite number")));
        }
        if let Some(i) = time.windows(2).position(|w| w[1] <= w[0]) {
            return Err(bad_sample(
                i + 1,
                format!(
                    "the time {} s does not increase (the sample before is at {} s)",
                    time[i + 1],
                    time[i]
                ),
            ));
        }
        if let Some(i) = speed.iter().position(|w| w.abs() > MAX_RUN_UP_SPEED) {
            return Err(bad_sample(
                i,
                format!(
                    "a speed of {:.3e} rev/min is beyond 100 000 rev/min, no crankshaft's (a logging glitch?)",
                    speed[i] * 30.0 / std::f64::consts::PI
                ),
            ));
        }
        Ok(Self { time, speed })
    }

    /// Sample times (s).
    pub fn time(&self) -> &[f64] {
        &self.time
    }

    /// Sampled speeds (rad/s).
    pub fn speed(&self) -> &[f64] {
        &self.speed
    }
}

/// Smallest half window of the smoothing derivative (samples each side).
pub const MIN_HALF_WINDOW: usize = 2;

/// Savitzky–Golay smoothing and first derivative: at each sample, a least-squares polynomial of
/// `degree` through the samples within `half_window` on each side (fewer at the ends, where the
/// window is shifted inside), evaluated at the sample: returns (smoothed values, derivatives).
/// Works for uneven time steps (the fit is done in the samples' own times).
///
/// For a straight line through noise of standard deviation σ on an even step Δt, the slope of a
/// degree-1 or degree-2 fit over n = 2·half_window + 1 points has standard deviation
/// σ·√(12 / (n·(n² − 1)))/Δt: the noise the derivative carries.
pub fn savitzky_golay(
    time: &[f64],
    values: &[f64],
    half_window: usize,
    degree: usize,
) -> (Vec<f64>, Vec<f64>) {
    let n = time.len();
    let w = half_window.max(1);
    let degree = degree.clamp(1, 4);
    let mut smooth = vec![0.0; n];
    let mut slope = vec![0.0; n];
    for i in 0..n {
        let lo = i.saturating_sub(w).min(n.saturating_sub(2 * w + 1));
        let hi = (lo + 2 * w + 1).min(n);
        let t0 = time[i];
        // normal equations of the polynomial in (t − t0), scaled for conditioning
        let scale = (time[hi - 1] - time[lo]).max(f64::MIN_POSITIVE);
        let m = degree + 1;
        let mut a = [[0.0f64; 5]; 5];
        let mut b = [0.0f64; 5];
        for k in lo..hi {
            let x = (time[k] - t0) / scale;
            let mut p = [1.0f64; 9];
            for e in 1..9 {
                p[e] = p[e - 1] * x;
            }
            for r in 0..m {
                b[r] += p[r] * values[k];
                for c in 0..m {
                    a[r][c] += p[r + c];
                }
            }
        }
        let coef = solve(&mut a, &mut b, m);
        smooth[i] = coef[0];
        slope[i] = coef[1] / scale;
    }
    (smooth, slope)
}

/// Gaussian elimination with partial pivoting on the leading m×m block.
fn solve(a: &mut [[f64; 5]; 5], b: &mut [f64; 5], m: usize) -> [f64; 5] {
    for col in 0..m {
        let pivot = (col..m)
            .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
            .unwrap_or(col);
        a.swap(col, pivot);
        b.swap(col, pivot);
        let d = a[col][col];
        if d == 0.0 {
            continue;
        }
        let pivot_row = a[col];
        for row in col + 1..m {
            let f = a[row][col] / d;
            for (x, p) in a[row][col..m].iter_mut().zip(&pivot_row[col..m]) {
                *x -= f * p;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 5];
    for row in (0..m).rev() {
        let mut s = b[row];
        for (coefficient, value) in a[row][row + 1..m].iter().zip(&x[row + 1..m]) {
            s -= coefficient * value;
        }
        x[row] = if a[row][row] == 0.0 {
            0.0
        } else {
            s / a[row][row]
        };
    }
    x
}

/// The estimate in one speed bin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BinEstimate {
    /// Bin centre (rad/s).
    pub speed: f64,
    /// Acceleration of the baseline run at the bin centre, α_e (rad/s²).
    pub baseline_acceleration: f64,
    /// Acceleration of the run with the added inertia at the bin centre, α_a (rad/s²).
    pub added_acceleration: f64,
    /// I_e = α_a·I_a/(α_e − α_a) (kg·m²) (Eq. 7.12).
    pub inertia: f64,
    /// Samples of each run in the bin.
    pub samples: (usize, usize),
}

/// Engine inertia from two run-ups.
#[derive(Debug, Clone, PartialEq)]
pub struct InertiaEstimate {
    /// One estimate per speed bin that both runs cover.
    pub bins: Vec<BinEstimate>,
    /// Mean over the bins (kg·m²).
    pub mean: f64,
    /// Standard deviation over the bins (kg·m²).
    pub spread: f64,
}

/// The most speed bins [`estimate_inertia`] divides the runs' shared speed range into.
pub const MAX_BINS: usize = 10_000;

/// Estimates the engine inertia I_e from a run-up of the engine alone (`baseline`) and one with
/// an added inertia I_a (`added`), both under the same speed-dependent torque (Eq. 7.8–7.12).
///
/// Both logs are differentiated by [`savitzky_golay`] (degree 2, `half_window` samples each
/// side); in speed bins `bin_width` (rad/s) wide over the range both runs cover, each run's
/// acceleration at the bin centre is a least-squares line α(ω) through its samples in the bin;
/// then I_e = α_a·I_a/(α_e − α_a). At most [`MAX_BINS`] bins: a range that holds more (an
/// outlier speed in a log, a bin far too narrow) is refused, naming `bin_width`. A bin where
/// the added inertia does not slow the run (α_a/α_e outside (0, 1), where the estimate would
/// be infinite or negative: the same log twice, the two swapped, an added inertia the noise
/// hides) is refused, naming its speed.
pub fn estimate_inertia(
    baseline: &RunUp,
    added: &RunUp,
    added_inertia: f64,
    bin_width: f64,
    half_window: usize,
) -> Result<InertiaEstimate, AnalyticError> {
    let bad = |parameter: &'static str, value: f64, reason: &str| AnalyticError::OutOfRange {
        parameter,
        value,
        reason: reason.to_string(),
    };
    if !(added_inertia.is_finite() && added_inertia > 0.0) {
        return Err(bad(
            "added_inertia",
            added_inertia,
            "must be a positive inertia",
        ));
    }
    if !(bin_width.is_finite() && bin_width > 0.0) {
        return Err(bad("bin_width", bin_width, "must be positive"));
    }
    if half_window < MIN_HALF_WINDOW {
        return Err(bad("half_window", half_window as f64, "must be at least 2"));
    }
    let (sb, ab) = savitzky_golay(&baseline.time, &baseline.speed, half_window, 2);
    let (sa, aa) = savitzky_golay(&added.time, &added.speed, half_window, 2);
    // Stay clear of the ends, where the shifted window is less reliable.
    let inner = |s: &[f64]| {
        let k = half_window.min(s.len() / 4);
        let v = &s[k..s.len() - k];
        (
            v.iter().cloned().fold(f64::INFINITY, f64::min),
            v.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let (b_lo, b_hi) = inner(&sb);
    let (a_lo, a_hi) = inner(&sa);
    let lo = b_lo.max(a_lo);
    let hi = b_hi.min(a_hi);
    if hi - lo < bin_width {
        return Err(bad(
            "added",
            f64::NAN,
            &format!(
                "the two runs share no speed range a bin wide (baseline {:.0}–{:.0} rpm, added {:.0}–{:.0} rpm)",
                b_lo * 30.0 / std::f64::consts::PI,
                b_hi * 30.0 / std::f64::consts::PI,
                a_lo * 30.0 / std::f64::consts::PI,
                a_hi * 30.0 / std::f64::consts::PI
            ),
        ));
    }
    // (an outlier speed in a log, or a bin far narrower than the runs' speed steps, would
    // ask for more bins than there is memory: a capacity overflow before this check)
    let in_range = (hi - lo) / bin_width;
    if in_range > MAX_BINS as f64 {
        return Err(bad(
            "bin_width",
            bin_width,
            &format!(
                "the runs' shared speed range, {:.0}–{:.0} rpm, holds {in_range:.3e} bins of it; at most {MAX_BINS}",
                lo * 30.0 / std::f64::consts::PI,
                hi * 30.0 / std::f64::consts::PI,
            ),
        ));
    }
    let count = in_range.floor() as usize;
    let mut bins = Vec::with_capacity(count);
    for k in 0..count {
        let from = lo + k as f64 * bin_width;
        let to = from + bin_width;
        let centre = 0.5 * (from + to);
        // Acceleration at the bin centre: a least-squares line α(ω) through the run's samples
        // in the bin, so the two runs compare at the same speed although their samples fall
        // at different speeds inside it (the torque, hence α, changes across a bin).
        let at_centre = |s: &[f64], a: &[f64]| {
            let (mut n, mut sw, mut sa, mut sww, mut swa) = (0usize, 0.0, 0.0, 0.0, 0.0);
            for (w, acc) in s.iter().zip(a) {
                if *w >= from && *w < to {
                    let x = w - centre;
                    n += 1;
                    sw += x;
                    sa += acc;
                    sww += x * x;
                    swa += x * acc;
                }
            }
            if n == 0 {
                return (f64::NAN, 0);
            }
            let nf = n as f64;
            let det = nf * sww - sw * sw;
            let value = if n >= 2 && det > 1e-12 * nf * sww.max(f64::MIN_POSITIVE) {
                let slope = (nf * swa - sw * sa) / det;
                (sa - slope * sw) / nf
            } else {
                sa / nf
            };
            (value, n)
        };
        let (alpha_e, ne) = at_centre(&sb, &ab);
        let (alpha_a, na) = at_centre(&sa, &aa);
        if ne == 0 || na == 0 {
            continue;
        }
        // Eq. 7.12 holds where the added inertia slows the run: α_a/α_e in (0, 1) (a run-up
        // or a coast-down alike); elsewhere its estimate is infinite or negative
        let ratio = alpha_a / alpha_e;
        if !(ratio > 0.0 && ratio < 1.0) {
            return Err(bad(
                "added",
                alpha_a,
                &format!(
                    "at {:.0} rpm the run with the added inertia accelerates at {alpha_a:.6} rad/s², \
                     the baseline at {alpha_e:.6}: the added inertia must slow it (the same sign, \
                     smaller), or it does not show in the runs (the same log twice, or the two \
                     swapped?)",
                    centre * 30.0 / std::f64::consts::PI
                ),
            ));
        }
        bins.push(BinEstimate {
            speed: centre,
            baseline_acceleration: alpha_e,
            added_acceleration: alpha_a,
            inertia: alpha_a * added_inertia / (alpha_e - alpha_a),
            samples: (ne, na),
        });
    }
    if bins.is_empty() {
        return Err(bad(
            "added",
            f64::NAN,
            "no speed bin holds samples of both runs",
        ));
    }
    let mean = bins.iter().map(|b| b.inertia).sum::<f64>() / bins.len() as f64;
    let spread = if bins.len() > 1 {
        (bins.iter().map(|b| (b.inertia - mean).powi(2)).sum::<f64>() / (bins.len() - 1) as f64)
            .sqrt()
    } else {
        0.0
    };
    Ok(InertiaEstimate { bins, mean, spread })
}

/// Simulates a wide-open-throttle run-up of inertia `inertia` (kg·m²) under `torque(ω)` (N·m)
/// from `from` to `to` (rad/s), sampled every `sample_period` s (RK4 with 20 substeps per
/// sample): the thesis' simulated experiment (Ch. 7.4). Returns (time, speed).
pub fn simulate_run_up(
    inertia: f64,
    torque: impl Fn(f64) -> f64,
    from: f64,
    to: f64,
    sample_period: f64,
) -> (Vec<f64>, Vec<f64>) {
    let h = sample_period / 20.0;
    let f = |w: f64| torque(w) / inertia;
    let (mut t, mut w) = (0.0, from);
    let (mut times, mut speeds) = (vec![t], vec![w]);
    while w < to && times.len() < 10_000_000 {
        for _ in 0..20 {
            let k1 = f(w);
            let k2 = f(w + 0.5 * h * k1);
            let k3 = f(w + 0.5 * h * k2);
            let k4 = f(w + h * k3);
            w += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        t += sample_period;
        times.push(t);
        speeds.push(w);
    }
    (times, speeds)
}

/// A plausible wide-open-throttle torque curve of a small SI engine over 2000–7000 rpm (N·m):
/// 95 N·m at 2000 rpm, a 118 N·m peak near 4700 rpm, 100 N·m at 7000 rpm (the thesis' Fig. 7.4
/// is not recoverable from the text; this shape stands for it).
pub fn example_wot_torque(speed: f64) -> f64 {
    let rpm = speed * 30.0 / std::f64::consts::PI;
    let x = (rpm - 4700.0) / 2700.0;
    118.0 - 23.0 * x * x
}
