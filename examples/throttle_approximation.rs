//! How good is the thesis' approximate throttle model (Eq. 6.12–6.15)? The thesis claims 1–3%
//! "for common throttle parameters". This scans bores of 30–80 mm, shafts of 5–25% of the bore
//! and closed angles of 0–15° over the whole opening, and prints the worst error of the area
//! relative to the maximum area and relative to the local area (from 10% open), and of C_th
//! relative to its peak, for each shaft ratio.
//!
//! `cargo run --release --example throttle_approximation`

use vengine::analytic::{Throttle, ThrottleGeometry};

fn main() {
    println!("shaft_over_bore,max_area_error_of_max,max_area_error_of_local_from_10pct,max_rate_error_of_peak");
    for shaft_ratio in [0.05, 0.1, 0.15, 0.2, 0.25] {
        let (mut of_max, mut of_local, mut of_rate) = (0.0f64, 0.0f64, 0.0f64);
        for bore_mm in [30.0, 40.0, 50.0, 60.0, 70.0, 80.0] {
            for closed_deg in [0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 15.0] {
                let bore = bore_mm / 1000.0;
                let t = Throttle::new(ThrottleGeometry {
                    bore,
                    shaft_diameter: shaft_ratio * bore,
                    closed_angle: f64::to_radians(closed_deg),
                })
                .unwrap();
                let peak_rate = (0..=2000)
                    .map(|i| t.area_rate_coefficient(i as f64 / 2000.0 * t.wide_open_angle()))
                    .fold(0.0f64, f64::max);
                for i in 0..=2000 {
                    let a = i as f64 / 2000.0 * t.wide_open_angle();
                    let (exact, approx) = (t.area(a), t.approximate_area(a));
                    of_max = of_max.max((approx - exact).abs() / t.max_area());
                    if i >= 200 {
                        of_local = of_local.max((approx - exact).abs() / exact);
                    }
                    let rate =
                        (t.approximate_rate_coefficient(a) - t.area_rate_coefficient(a)).abs();
                    of_rate = of_rate.max(rate / peak_rate);
                }
            }
        }
        println!("{shaft_ratio},{of_max:.4},{of_local:.4},{of_rate:.4}");
    }
}
