//! A follower lift curve from the bytes, given to the engine file as its intake cam's
//! `lift = "FILE"` (examples/engines/appendix-a-lift-files.toml, its exhaust on the measured
//! lobe's lift): a one-line error naming the file, or an engine whose valve areas are finite
//! and not negative, whose drawn lobe has finite, positive radii, and which (the first byte
//! odd) fires one cycle checked as [`cycle_checks`] does.
//!
//! The bytes: the first picks whether to fire (bit 0), the lobe's sense of rotation (bit 1)
//! and the burn (bit 2: following the mixture); the second the lift's scale,
//! 1e-3 m × 10^((b − 128)/32), about 1e-7 to 10 m; each following pair a sample, a fraction
//! of that scale, at evenly stepped crank angles over 720°.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vengine::analytic::sies::Valvetrain;
use vengine::engine_file::EngineFile;

mod cycle_checks;

const ENGINE: &str = include_str!("../../examples/engines/appendix-a-lift-files.toml");

fuzz_target!(|data: &[u8]| {
    let [flags, scale, samples @ ..] = data else {
        return;
    };
    let scale = 1e-3 * 10f64.powf((f64::from(*scale) - 128.0) / 32.0);
    let lift: Vec<f64> = samples
        .chunks_exact(2)
        .map(|p| scale * (f64::from(p[0]) * 256.0 + f64::from(p[1])) / 65535.0)
        .collect();
    let n = lift.len();
    if n == 0 {
        return;
    }
    let step = 720.0 / n as f64;
    let mut csv = String::from("crank_deg,lift_m,velocity_m_rad,effective_radius_m,acceleration_m_rad2\n");
    for (k, l) in lift.iter().enumerate() {
        csv += &format!("{:?},{l:?},0,0,0\n", k as f64 * step);
    }
    let path = std::env::temp_dir().join(format!("vengine-fuzz-lift-{}.csv", std::process::id()));
    std::fs::write(&path, csv).expect("the scratch lift file");
    let shown = path.display().to_string();
    let direction = if flags & 2 == 2 { "direction = \"cw\"\n" } else { "" };
    let text = ENGINE.replacen(
        "lift = \"../cams/measured-lobe-lift.csv\"\n",
        &format!("lift = {shown:?}\n{direction}"),
        1,
    );
    // resolved against examples/engines, run from the repository root
    let source = "examples/engines/fuzz.toml";
    let parsed = EngineFile::parse(&text, source);
    // read by the parse: removed now, not left behind by every forked run
    let _ = std::fs::remove_file(&path);
    let file = match parsed {
        Ok(file) => file,
        Err(e) => {
            let message = e.to_string();
            assert!(!message.contains('\n'), "two lines: {message}");
            assert!(message.starts_with(source), "unnamed: {message}");
            return;
        }
    };
    let cam = file.intake_cam.as_ref().expect("the intake cam");
    let outline = cam.shape.outline(720);
    assert_eq!(outline.len(), 720);
    for (angle, radius) in &outline {
        assert!(
            angle.is_finite() && radius.is_finite() && *radius > 0.0,
            "drawn lobe: ({angle}, {radius})"
        );
    }
    let valvetrain = match vengine::valvetrain::valvetrain(&file, "fuzz") {
        Ok(v) => v,
        Err(e) => {
            assert!(!e.contains('\n'), "two lines: {e}");
            return;
        }
    };
    let omega = 3000.0 * std::f64::consts::PI / 30.0;
    for k in 0..1440 {
        let angle = (k as f64 * 0.5).to_radians();
        let (a_in, a_ex) = valvetrain.areas(angle, omega);
        assert!(a_in.is_finite() && a_in >= 0.0, "intake area {a_in} at {angle}");
        assert!(a_ex.is_finite() && a_ex >= 0.0, "exhaust area {a_ex} at {angle}");
    }
    if flags & 1 == 1 {
        cycle_checks::fire_one_cycle(&file, flags & 4 == 4);
    }
});
