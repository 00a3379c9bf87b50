//! The offset crank mechanism of the thesis' Table 4.1 (its ADAMS validation case): dead
//! centres, the offset stroke, the unequal stroke durations and the piston motion at 9000 rpm.
//!
//! `cargo run --example offset_crank [-- ENGINE.toml]` (default: examples/engines/table-4-1.toml)

use std::path::PathBuf;
use vengine::analytic::rpm_to_rad_s;
use vengine::engine_file::EngineFile;

fn main() -> anyhow::Result<()> {
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("examples/engines/table-4-1.toml"));
    let file = EngineFile::load(&path)?;
    let engine = file.engine("the offset_crank example")?;
    let m = engine.mechanism();
    let g = m.geometry();
    println!("{} ({})", file.name, path.display());
    println!(
        "K = {} m, L = {} m, total offset O_t = {} m",
        g.crank_radius,
        g.rod_length,
        m.total_offset()
    );
    println!(
        "phi_TDC = {:.4}°  (Eq. 4.2)",
        m.obliquity_tdc().to_degrees()
    );
    println!(
        "phi_BDC = {:.4}°  (Eq. 4.3)",
        m.obliquity_bdc().to_degrees()
    );
    println!(
        "stroke  = {:.7} m (2K would be {:.7} m)  (Eq. 4.4)",
        m.stroke(),
        2.0 * g.crank_radius
    );
    println!(
        "TDC→BDC lasts {:.4}°, BDC→TDC {:.4}°  (Eq. 4.5–4.6)",
        m.stroke_duration_down().to_degrees(),
        m.stroke_duration_up().to_degrees()
    );
    let omega = rpm_to_rad_s(9000.0);
    let (mut v_max, mut a_max, mut a_min) = (0.0f64, f64::MIN, f64::MAX);
    for i in 0..3600 {
        let s = m.evaluate((i as f64 * 0.1).to_radians(), omega, 0.0);
        v_max = v_max.max(s.piston_velocity.abs());
        a_max = a_max.max(s.piston_acceleration);
        a_min = a_min.min(s.piston_acceleration);
    }
    println!(
        "at 9000 rpm: peak piston speed {v_max:.3} m/s, acceleration {a_min:.0} to {a_max:.0} m/s²"
    );
    Ok(())
}
