//! CSV tables written by the command line (column names as `shared/interfaces.md` defines).

use std::f64::consts::PI;
use std::io::{self, Write};
use vengine_analytic::{Cranktrain, CylinderState, Engine};

/// Columns of `vengine kinematics`, in order.
pub const KINEMATICS_COLUMNS: [&str; 18] = [
    "theta_deg",
    "psi_deg",
    "x_m",
    "v_m_s",
    "a_m_s2",
    "volume_m3",
    "dvolume_m3_s",
    "d2volume_m3_s2",
    "area_m2",
    "rod_cg_x_m",
    "rod_cg_y_m",
    "rod_cg_vx_m_s",
    "rod_cg_vy_m_s",
    "rod_cg_ax_m_s2",
    "rod_cg_ay_m_s2",
    "rod_angle_rad",
    "rod_omega_rad_s",
    "rod_alpha_rad_s2",
];

/// The directory a file at `path` would be written in (the working directory for a bare
/// name), if it does not exist: for refusing an output before the work that makes it.
///
/// ```
/// use std::path::Path;
/// assert_eq!(vengine::tables::missing_directory(Path::new("out.csv")), None);
/// assert_eq!(
///     vengine::tables::missing_directory(Path::new("/nonexistent/out.csv")),
///     Some(Path::new("/nonexistent"))
/// );
/// ```
pub fn missing_directory(path: &std::path::Path) -> Option<&std::path::Path> {
    let directory = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    (!directory.is_dir()).then_some(directory)
}

/// The largest table a command writes, in rows (a guard against a mistyped step).
pub const MAX_ROWS: usize = 10_000_000;

/// Number of rows θ = 0, Δ, 2Δ, … strictly below one cycle of `cycle_deg` degrees.
///
/// Errors (as a reason) when the step is not a positive finite number or makes more than
/// [`MAX_ROWS`] rows.
pub fn row_count(cycle_deg: f64, step_deg: f64) -> Result<usize, String> {
    if !step_deg.is_finite() || step_deg <= 0.0 {
        return Err(format!(
            "--step-deg {step_deg}: must be a positive number of degrees"
        ));
    }
    if step_deg > cycle_deg {
        return Err(format!(
            "--step-deg {step_deg}: must not exceed one cycle ({cycle_deg}°)"
        ));
    }
    let rows = ((cycle_deg / step_deg) * (1.0 - 1e-12)).ceil();
    if rows > MAX_ROWS as f64 {
        return Err(format!(
            "--step-deg {step_deg}: would write {rows:.0} rows, more than the limit of {MAX_ROWS}"
        ));
    }
    Ok(rows as usize)
}

/// An angle in degrees reduced to [0, 360).
pub fn wrap_degrees(angle_deg: f64) -> f64 {
    let w = angle_deg.rem_euclid(360.0);
    if w >= 360.0 {
        0.0
    } else {
        w
    }
}

/// Writes one cylinder's kinematics over one cycle as CSV: θ = i·`step_deg` for i < `rows`.
///
/// `cylinder`: 0-based index; `omega` (rad/s) and `alpha` (rad/s²) constant over the table.
pub fn write_kinematics(
    out: &mut dyn Write,
    engine: &Engine,
    cylinder: usize,
    omega: f64,
    alpha: f64,
    step_deg: f64,
    rows: usize,
) -> io::Result<()> {
    writeln!(out, "{}", KINEMATICS_COLUMNS.join(","))?;
    let phase = engine.phases()[cylinder];
    let mechanism = engine.mechanism();
    let step = step_deg * PI / 180.0;
    let mut states = vec![CylinderState::default(); rows.min(4096)];
    let mut first = 0;
    while first < rows {
        let count = (rows - first).min(states.len());
        let block = &mut states[..count];
        mechanism.evaluate_uniform(first as f64 * step - phase, step, omega, alpha, block);
        for (j, s) in block.iter().enumerate() {
            let theta_deg = (first + j) as f64 * step_deg;
            let psi_deg = wrap_degrees(s.crank_angle * 180.0 / PI);
            write_row(
                out,
                &[
                    theta_deg,
                    psi_deg,
                    s.piston_position,
                    s.piston_velocity,
                    s.piston_acceleration,
                    s.volume,
                    s.volume_rate,
                    s.volume_acceleration,
                    s.area,
                    s.rod_cg_x,
                    s.rod_cg_y,
                    s.rod_cg_vx,
                    s.rod_cg_vy,
                    s.rod_cg_ax,
                    s.rod_cg_ay,
                    s.rod_angle,
                    s.rod_angular_velocity,
                    s.rod_angular_acceleration,
                ],
            )?;
        }
        first += count;
    }
    Ok(())
}

/// Writes one CSV row of numbers, each as [`push_number`] formats it.
pub fn write_row(out: &mut dyn Write, values: &[f64]) -> io::Result<()> {
    let mut line = String::with_capacity(values.len() * 24);
    for (i, &v) in values.iter().enumerate() {
        if i > 0 {
            line.push(',');
        }
        push_number(&mut line, v);
    }
    line.push('\n');
    out.write_all(line.as_bytes())
}

/// Appends a number in its shortest round-trip form (`ryu`); integral values up to 2^53 (every
/// whole number there exact in a double) as whole numbers, without ".0" or an exponent (an
/// angle column reads 90, not 90.0).
pub fn push_number(line: &mut String, v: f64) {
    if v == v.trunc() && v.abs() <= (1u64 << 53) as f64 {
        let _ = std::fmt::Write::write_fmt(line, format_args!("{}", v as i64));
    } else {
        line.push_str(ryu::Buffer::new().format(v));
    }
}

/// Writes one CSV row of optional numbers: `None` is an empty cell (a model undefined there).
pub fn write_optional_row(out: &mut dyn Write, values: &[Option<f64>]) -> io::Result<()> {
    let mut line = String::with_capacity(values.len() * 24);
    for (i, v) in values.iter().enumerate() {
        if i > 0 {
            line.push(',');
        }
        if let Some(v) = v {
            push_number(&mut line, *v);
        }
    }
    line.push('\n');
    out.write_all(line.as_bytes())
}

/// Column names of `vengine torque` for `cylinders` cylinders:
/// `theta_deg, cyl1_nm, …, cylN_nm, total_nm`.
pub fn torque_columns(cylinders: usize) -> Vec<String> {
    let mut columns = vec!["theta_deg".to_string()];
    columns.extend((1..=cylinders).map(|i| format!("cyl{i}_nm")));
    columns.push("total_nm".into());
    columns
}

/// Writes the inertia torque of every cylinder and their sum over one cycle as CSV:
/// θ = i·`step_deg` for i < `rows`, at constant `omega` (rad/s) and `alpha` (rad/s²).
pub fn write_torque(
    out: &mut dyn Write,
    train: &Cranktrain,
    omega: f64,
    alpha: f64,
    step_deg: f64,
    rows: usize,
) -> io::Result<()> {
    let n = train.engine().cylinder_count();
    writeln!(out, "{}", torque_columns(n).join(","))?;
    let mut row = vec![0.0; n + 2];
    for i in 0..rows {
        let theta_deg = i as f64 * step_deg;
        let theta = theta_deg * PI / 180.0;
        row[0] = theta_deg;
        let mut total = 0.0;
        for c in 0..n {
            let t = train.cylinder_inertia_torque(c, theta, omega, alpha);
            row[1 + c] = t;
            total += t;
        }
        row[n + 1] = total;
        write_row(out, &row)?;
    }
    Ok(())
}

/// Writes a verification report as CSV:
/// `quantity, max_abs_error, max_rel_error, tolerance, passed`.
pub fn write_verify(out: &mut dyn Write, report: &vengine_verify::Report) -> io::Result<()> {
    writeln!(out, "quantity,max_abs_error,max_rel_error,tolerance,passed")?;
    let mut buffer = ryu::Buffer::new();
    for q in &report.quantities {
        let abs = buffer.format(q.max_abs_error).to_string();
        let rel = buffer.format(q.max_rel_error).to_string();
        let tol = buffer.format(q.tolerance).to_string();
        writeln!(out, "{},{abs},{rel},{tol},{}", q.name, q.passed())?;
    }
    Ok(())
}

/// A verification report as JSON (`shared/interfaces.md`): `passed`, `quantities` (each
/// `name, max_abs_error, max_rel_error, tolerance, passed`), plus the run's settings, the
/// loop-closure residual and the run time.
pub fn verify_json(
    report: &vengine_verify::Report,
    engine: &str,
    settings: &vengine_verify::Settings,
) -> String {
    // JSON has no NaN: a NaN error (a diverged run) is written as null, and fails.
    let num = |v: f64| {
        if v.is_finite() {
            serde_json::json!(v)
        } else {
            serde_json::Value::Null
        }
    };
    let quantities: Vec<serde_json::Value> = report
        .quantities
        .iter()
        .map(|q| {
            serde_json::json!({
                "name": q.name,
                "max_abs_error": num(q.max_abs_error),
                "max_rel_error": num(q.max_rel_error),
                "tolerance": q.tolerance,
                "passed": q.passed(),
            })
        })
        .collect();
    serde_json::json!({
        "passed": report.passed(),
        "engine": engine,
        "rpm": settings.rpm,
        "alpha_rad_s2": settings.alpha,
        "revolutions": settings.revolutions,
        "free_torque_nm": settings.free_torque,
        "time_step_s": report.time_step,
        "steps": report.steps,
        "steps_per_revolution": report.attempts.last(),
        "attempted_steps_per_revolution": report.attempts,
        "closure_residual_m": num(report.closure_residual),
        "run_time_s": report.run_time,
        "quantities": quantities,
    })
    .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_that_divides_the_cycle_gives_its_quotient_of_rows_and_no_more() {
        assert_eq!(row_count(720.0, 1.0), Ok(720));
        assert_eq!(row_count(720.0, 0.5), Ok(1440));
        assert_eq!(row_count(360.0, 0.1), Ok(3600));
        // a step of 360°/161 written as a double: 360 over it is 161.00000000000003, still
        // 161 rows (the 162nd would be θ = 360° again)
        assert_eq!(360.0 / 2.2360248447204967, 161.00000000000003);
        assert_eq!(row_count(360.0, 2.2360248447204967), Ok(161));
        assert_eq!(row_count(720.0, 720.0), Ok(1));
        // 720/0.7 = 1028.57…: θ = 0 … 1028·0.7 = 719.6°, 1029 rows
        assert_eq!(row_count(720.0, 0.7), Ok(1029));
    }

    #[test]
    fn a_step_that_is_not_a_positive_number_or_makes_too_many_rows_is_refused() {
        for step in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let reason = row_count(720.0, step).unwrap_err();
            assert!(reason.starts_with(&format!("--step-deg {step}: must be a positive")));
        }
        assert!(row_count(720.0, 721.0)
            .unwrap_err()
            .contains("must not exceed one cycle (720°)"));
        // 720/7.2e-5 = 1e7 rows, the limit itself, is allowed; 720/7e-5 is not
        assert_eq!(row_count(720.0, 7.2e-5), Ok(MAX_ROWS));
        assert!(row_count(720.0, 7e-5)
            .unwrap_err()
            .contains("would write 10285715 rows, more than the limit of 10000000"));
    }

    #[test]
    fn an_angle_wraps_into_0_to_360_and_never_to_360_itself() {
        assert_eq!(wrap_degrees(725.0), 5.0);
        assert_eq!(wrap_degrees(-90.0), 270.0);
        assert_eq!(wrap_degrees(360.0), 0.0);
        // −1e-14 + 360 rounds to 360 in doubles (its ulp is 5.7e-14)
        assert_eq!((-1e-14f64).rem_euclid(360.0), 360.0);
        assert_eq!(wrap_degrees(-1e-14), 0.0);
    }

    #[test]
    fn numbers_are_written_whole_where_whole_and_round_trip_otherwise() {
        let written = |v: f64| {
            let mut line = String::new();
            push_number(&mut line, v);
            line
        };
        assert_eq!(written(90.0), "90");
        assert_eq!(written(-3.0), "-3");
        assert_eq!(written(0.0), "0");
        assert_eq!(written(9007199254740992.0), "9007199254740992");
        assert_eq!(written(0.1), "0.1");
        assert_eq!(written(-2.5e-7), "-2.5e-7");
        // past 2^53 a double is no longer every whole number: the shortest round trip
        let big = 2f64.powi(60);
        assert_eq!(written(big).parse::<f64>(), Ok(big));
        assert!(written(big).contains('e'));
        assert_eq!(written(f64::NAN), "NaN");
        assert_eq!(written(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn rows_are_comma_separated_lines_and_a_missing_value_an_empty_cell() {
        let mut out = Vec::new();
        write_row(&mut out, &[1.0, 0.25, -4.0]).unwrap();
        write_optional_row(&mut out, &[Some(1.0), None, Some(2.5)]).unwrap();
        write_optional_row(&mut out, &[None, None]).unwrap();
        assert_eq!(String::from_utf8(out).unwrap(), "1,0.25,-4\n1,,2.5\n,\n");
        assert_eq!(
            torque_columns(3),
            ["theta_deg", "cyl1_nm", "cyl2_nm", "cyl3_nm", "total_nm"]
        );
    }
}
