//! The thesis' simulated inertia experiment (Ch. 7.4), as logs: two wide-open-throttle run-ups
//! from 2000 to 7000 rpm under the same torque curve, one of the engine alone (I_e = 0.3 kg·m²),
//! one with 0.5 kg·m² added, logged at 100 Hz with 3 rpm of Gaussian noise.
//!
//! `cargo run --example inertia_experiment -- DIR` writes `runup-baseline.csv` and
//! `runup-added.csv` (the committed copies in examples/inertia/ were made by it), then
//! `vengine inertia estimate --baseline DIR/runup-baseline.csv --added DIR/runup-added.csv
//! --added-inertia-kg-m2 0.5` recovers 0.3.

use std::f64::consts::PI;
use std::io::Write;
use vengine::analytic::{example_wot_torque, simulate_run_up};

/// xorshift64* with Box–Muller: repeatable noise without a dependency.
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

fn main() -> anyhow::Result<()> {
    let dir = std::path::PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "examples/inertia".into()),
    );
    let rpm = |n: f64| n * PI / 30.0;
    let mut noise = Noise(2009);
    for (name, inertia) in [("runup-baseline.csv", 0.3), ("runup-added.csv", 0.8)] {
        let (t, w) = simulate_run_up(inertia, example_wot_torque, rpm(2000.0), rpm(7000.0), 0.01);
        let mut out = std::io::BufWriter::new(std::fs::File::create(dir.join(name))?);
        writeln!(out, "# simulated WOT run-up, inertia {inertia} kg m^2, 100 Hz, 3 rpm noise (examples/inertia_experiment.rs)")?;
        writeln!(out, "time_s,speed_rpm")?;
        for (t, w) in t.iter().zip(&w) {
            writeln!(out, "{:.2},{:.3}", t, w * 30.0 / PI + 3.0 * noise.gauss())?;
        }
        println!("wrote {} ({} samples)", dir.join(name).display(), t.len());
    }
    Ok(())
}
