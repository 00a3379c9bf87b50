//! Harmonic orders of periodic engine signals (torque, forces) by FFT.

use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

/// One harmonic order of a signal sampled over one engine cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Order {
    /// Cycles per crank revolution (0.5, 1, 1.5, … for a four-stroke cycle of 720°).
    pub order: f64,
    /// Amplitude, in the signal's unit (the mean for order 0).
    pub amplitude: f64,
    /// Phase φ (rad) in A·cos(order·θ + φ), θ the engine angle.
    pub phase: f64,
}

/// The harmonic orders of `samples`, taken at θ = k·cycle/N, k = 0..N, over one cycle of
/// `revolutions_per_cycle` crank revolutions (2 for a four-stroke, 1 for a two-stroke):
/// signal(θ) = Σ A_j·cos(order_j·θ + φ_j). Orders up to `max_order` (and below the Nyquist
/// limit).
///
/// ```
/// use vengine_analytic::harmonic_orders;
/// // 3·cos(2θ + 0.5) sampled over 720° (two revolutions)
/// let n = 720;
/// let s: Vec<f64> = (0..n).map(|k| 3.0 * (2.0 * (k as f64 * 4.0 * std::f64::consts::PI / n as f64) + 0.5).cos()).collect();
/// let orders = harmonic_orders(&s, 2, 4.0);
/// let second = orders.iter().find(|o| o.order == 2.0).unwrap();
/// assert!((second.amplitude - 3.0).abs() < 1e-12 && (second.phase - 0.5).abs() < 1e-12);
/// ```
pub fn harmonic_orders(samples: &[f64], revolutions_per_cycle: u32, max_order: f64) -> Vec<Order> {
    let n = samples.len();
    if n == 0 {
        return Vec::new();
    }
    let mut buffer: Vec<Complex<f64>> = samples.iter().map(|&x| Complex::new(x, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buffer);
    let per = revolutions_per_cycle.max(1) as f64;
    (0..=n / 2)
        .map(|j| {
            let c = buffer[j] / n as f64;
            // a real signal's bins j and n − j pair up (except 0 and n/2)
            let scale = if j == 0 || (n.is_multiple_of(2) && j == n / 2) {
                1.0
            } else {
                2.0
            };
            Order {
                order: j as f64 / per,
                amplitude: scale * c.norm(),
                phase: if c.norm() > 0.0 {
                    c.im.atan2(c.re)
                } else {
                    0.0
                },
            }
        })
        .filter(|o| o.order <= max_order + 1e-12)
        .collect()
}
