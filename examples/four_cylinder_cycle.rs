//! A whole cycle of the thesis' Appendix A four-cylinder (1-3-4-2): every cylinder's volume and
//! the crankcase volume (Eq. 4.28, 4.36), from one cycle table.
//!
//! `cargo run --example four_cylinder_cycle` prints CSV every 30°.

use vengine::analytic::rpm_to_rad_s;
use vengine::engine_file::EngineFile;

fn main() -> anyhow::Result<()> {
    let file = EngineFile::builtin();
    let engine = file.engine("the four_cylinder_cycle example")?;
    let crankcase_tdc = file.crank.crankcase_volume_tdc.unwrap_or(0.004);
    let step = 30f64.to_radians();
    let table = engine.cycle_table(step, rpm_to_rad_s(3000.0), 0.0)?;
    println!("theta_deg,cyl1_m3,cyl2_m3,cyl3_m3,cyl4_m3,crankcase_m3");
    for p in 0..table.len() {
        let theta = table.engine_angle(p);
        let volumes: Vec<String> = (0..engine.cylinder_count())
            .map(|c| format!("{:.6e}", table.state(p, c).volume))
            .collect();
        println!(
            "{:.0},{},{:.6e}",
            theta.to_degrees(),
            volumes.join(","),
            engine.crankcase_volume(crankcase_tdc, theta)
        );
    }
    Ok(())
}
