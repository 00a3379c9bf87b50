//! Reading the logs and component files the inertia commands take.

use serde::Deserialize;
use std::path::Path;
use vengine_analytic::{AnalyticError, DrivenComponent, RunUp};

/// Reads a run-up log: CSV with a header naming `time_s` and `speed_rpm` (other columns
/// ignored, `#` lines skipped). Errors name the file, the line and the reason.
pub fn read_run_up(path: &Path) -> Result<RunUp, String> {
    let shown = path.display();
    let (mut columns, lines) = read_csv_columns_with_lines(path, &["time_s", "speed_rpm"])?;
    let speed: Vec<f64> = columns
        .pop()
        .expect("two columns")
        .into_iter()
        .map(|rpm| rpm * std::f64::consts::PI / 30.0)
        .collect();
    let time = columns.pop().expect("two columns");
    RunUp::new(time, speed).map_err(|e| match e {
        AnalyticError::InvalidSample { sample, reason, .. } => {
            format!("{shown}: line {}: {reason}", lines[sample - 1])
        }
        AnalyticError::OutOfRange { reason, .. } => format!("{shown}: {reason}"),
        e => format!("{shown}: {e}"),
    })
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawComponents {
    crankshaft_inertia_kg_m2: f64,
    chain: Option<RawChain>,
    #[serde(default)]
    component: Vec<RawComponent>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawChain {
    mass_kg: f64,
    crank_sprocket_radius_m: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawComponent {
    name: String,
    inertia_kg_m2: f64,
    speed_ratio: f64,
}

/// A drive's parts: the crankshaft, a chain or belt, and the components it drives.
#[derive(Debug, Clone, PartialEq)]
pub struct Components {
    /// Crankshaft (and flywheel) inertia (kg·m²).
    pub crankshaft_inertia: f64,
    /// Chain or belt mass (kg) and the crank sprocket's radius (m).
    pub chain: Option<(f64, f64)>,
    /// Everything turning at a fixed ratio.
    pub components: Vec<DrivenComponent>,
}

/// Reads a components file (TOML):
/// `crankshaft_inertia_kg_m2`, optional `[chain] mass_kg, crank_sprocket_radius_m`, and
/// `[[component]] name, inertia_kg_m2, speed_ratio`.
pub fn read_components(path: &Path) -> Result<Components, String> {
    let shown = path.display();
    let text =
        read_text(path, INPUT_LIMIT_BYTES).map_err(|e| format!("{shown}: cannot read: {e}"))?;
    let raw: RawComponents = toml::from_str(&text).map_err(|e| {
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1)
            .unwrap_or(1);
        format!(
            "{shown}:{line}: {}",
            e.message().lines().next().unwrap_or("invalid TOML")
        )
    })?;
    // each value against its key, as the file names it
    let check = |key: String, value: f64| {
        if value.is_finite() && value >= 0.0 {
            Ok(())
        } else {
            Err(format!(
                "{shown}: {key} = {value}: must be a finite number, not negative"
            ))
        }
    };
    check(
        "crankshaft_inertia_kg_m2".into(),
        raw.crankshaft_inertia_kg_m2,
    )?;
    if let Some(c) = &raw.chain {
        check("chain.mass_kg".into(), c.mass_kg)?;
        check(
            "chain.crank_sprocket_radius_m".into(),
            c.crank_sprocket_radius_m,
        )?;
    }
    for (k, c) in raw.component.iter().enumerate() {
        let key = |field: &str| format!("component {} ({:?}): {field}", k + 1, c.name);
        check(key("inertia_kg_m2"), c.inertia_kg_m2)?;
        if !c.speed_ratio.is_finite() {
            return Err(format!(
                "{shown}: {} = {}: must be a finite number",
                key("speed_ratio"),
                c.speed_ratio
            ));
        }
    }
    Ok(Components {
        crankshaft_inertia: raw.crankshaft_inertia_kg_m2,
        chain: raw.chain.map(|c| (c.mass_kg, c.crank_sprocket_radius_m)),
        components: raw
            .component
            .into_iter()
            .map(|c| DrivenComponent {
                name: c.name,
                inertia: c.inertia_kg_m2,
                speed_ratio: c.speed_ratio,
            })
            .collect(),
    })
}

/// The most a hand-written or tool-written input (an engine file, a scenario, a cam
/// profile, a fit, a URDF) is read to: 64 MiB, some hundred times the largest a real one is.
pub const INPUT_LIMIT_BYTES: u64 = 64 << 20;

/// The most a log or a table (a test-bed log, a lift file, a pressure trace, a map being
/// resumed) is read to: 1 GiB.
pub const LOG_LIMIT_BYTES: u64 = 1 << 30;

/// Reads a whole text file, refusing one longer than `limit` bytes.
///
/// Every reader here goes through this: a file may name another (an engine file its cam
/// profiles, a scenario its engine), so a path may be a device's endless stream such as
/// `/dev/zero`, which `read_to_string` would read until memory ran out. Past the limit the
/// error (kind `InvalidData`) says "longer than N MiB".
pub fn read_text(path: &Path, limit: u64) -> std::io::Result<String> {
    use std::io::Read;
    let mut text = String::new();
    std::fs::File::open(path)?
        .take(limit + 1)
        .read_to_string(&mut text)?;
    if text.len() as u64 > limit {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("longer than {} MiB", limit >> 20),
        ));
    }
    Ok(text)
}

/// Reads a cam profile: two columns, cam angle (degrees, evenly stepped from 0 over one
/// revolution; a closing 360 is allowed) and radius (mm), separated by tabs, commas or spaces
/// (the thesis' contact-solver input format, or CSV with an optional header line). Returns
/// (angle (rad), radius (m)) points. Errors name the file, the line and the reason.
pub fn read_cam_profile(path: &Path) -> Result<Vec<(f64, f64)>, String> {
    let shown = path.display();
    // a million points is some 20 MB
    let text = read_text(path, INPUT_LIMIT_BYTES)
        .map_err(|e| format!("{shown}: cannot read the profile: {e}"))?;
    let mut rows: Vec<(usize, f64, f64)> = Vec::new();
    for (index, line) in text.lines().enumerate() {
        let line_no = index + 1;
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = trimmed
            .split(['\t', ',', ' '])
            .filter(|s| !s.is_empty())
            .collect();
        if rows.is_empty()
            && fields.iter().any(|f| f.parse::<f64>().is_err())
            && fields.iter().all(|f| f.chars().any(|c| c.is_alphabetic()))
        {
            continue; // a header line
        }
        if fields.len() != 2 {
            return Err(format!("{shown}: line {line_no}: {} columns, a profile has 2 (cam angle in degrees, radius in mm)", fields.len()));
        }
        let number = |s: &str, what: &str| {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    format!("{shown}: line {line_no}: {what} {s:?} is not a finite number")
                })
        };
        let angle = number(fields[0], "the angle")?;
        let radius = number(fields[1], "the radius")?;
        if radius <= 0.0 {
            return Err(format!(
                "{shown}: line {line_no}: the radius {radius} mm must be positive"
            ));
        }
        rows.push((line_no, angle, radius));
    }
    if rows.len() < 8 {
        return Err(format!(
            "{shown}: {} points do not describe a lobe (at least 8 are needed)",
            rows.len()
        ));
    }
    if rows[0].1.abs() > 1e-9 {
        return Err(format!(
            "{shown}: line {}: the first angle is {}°, the profile must start at 0°",
            rows[0].0, rows[0].1
        ));
    }
    let step = rows[1].1 - rows[0].1;
    if step <= 0.0 {
        return Err(format!(
            "{shown}: line {}: the angles must increase",
            rows[1].0
        ));
    }
    for w in rows.windows(2) {
        if ((w[1].1 - w[0].1) - step).abs() > 1e-6 * step.max(1.0) {
            return Err(format!(
                "{shown}: line {}: the angle steps by {}° where the profile steps by {step}° (the steps must be constant)",
                w[1].0,
                w[1].1 - w[0].1
            ));
        }
    }
    let last = rows[rows.len() - 1];
    if (last.1 - 360.0).abs() < 1e-6 {
        rows.pop(); // a closing 360° repeats 0°
    } else if ((last.1 + step) - 360.0).abs() > 1e-6 * 360.0 {
        return Err(format!(
            "{shown}: line {}: the profile ends at {}°; with its {step}° step it must end at {}° to cover one revolution",
            last.0,
            last.1,
            360.0 - step
        ));
    }
    Ok(rows
        .into_iter()
        .map(|(_, a, r)| (a.to_radians(), r * 1e-3))
        .collect())
}

/// A follower lift curve over the 720° cycle: crank angles (deg, evenly stepped from 0), lifts
/// (m) and effective radii (m).
#[derive(Debug, Clone, PartialEq)]
pub struct LiftFile {
    /// Crank angles (deg).
    pub crank_deg: Vec<f64>,
    /// Lifts (m).
    pub lift: Vec<f64>,
    /// Effective radii (m).
    pub radius: Vec<f64>,
}

/// Reads a lift file: the thesis' contact-solver output (tab-delimited, no header: crank angle in
/// degrees, lift in mm, effective radius in mm) or `vengine cam solve`'s CSV (`crank_deg, lift_m,
/// …, effective_radius_m`). Angles must start at 0 and step evenly to cover 720°.
pub fn read_lift_file(path: &Path) -> Result<LiftFile, String> {
    let shown = path.display();
    let text = read_text(path, LOG_LIMIT_BYTES)
        .map_err(|e| format!("{shown}: cannot read the lift file: {e}"))?;
    let mut lines = data_lines(&text).peekable();
    let (first_index, first) = lines
        .peek()
        .map(|(i, l)| (*i, l.to_string()))
        .ok_or_else(|| format!("{shown}: the file is empty"))?;
    // a header is a line with a field that is not a number (a letter alone would take a
    // row written with exponents, `0.000000e+00`, for one)
    let csv = first
        .split([',', '\t', ' '])
        .filter(|s| !s.is_empty())
        .any(|f| f.parse::<f64>().is_err());
    let (columns, scale) = if csv {
        let names: Vec<String> = first.split(',').map(|s| s.trim().to_string()).collect();
        let find = |n: &str| {
            names
                .iter()
                .position(|x| x == n)
                .ok_or_else(|| format!("{shown}: line {}: no {n} column", first_index + 1))
        };
        let cols = (
            find("crank_deg")?,
            find("lift_m")?,
            find("effective_radius_m")?,
        );
        lines.next();
        ((cols.0, cols.1, cols.2, names.len()), 1.0)
    } else {
        ((0, 1, 2, 3), 1e-3)
    };
    let mut out = LiftFile {
        crank_deg: Vec::new(),
        lift: Vec::new(),
        radius: Vec::new(),
    };
    // each point's line in the file, for the errors found after reading
    let mut rows = Vec::new();
    for (index, line) in lines {
        let fields: Vec<&str> = line
            .split([',', '\t', ' '])
            .filter(|s| !s.is_empty())
            .collect();
        if fields.len() != columns.3 {
            return Err(format!(
                "{shown}: line {}: {} columns, expected {}",
                index + 1,
                fields.len(),
                columns.3
            ));
        }
        let num = |i: usize| {
            fields[i]
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    format!(
                        "{shown}: line {}: {:?} is not a finite number",
                        index + 1,
                        fields[i]
                    )
                })
        };
        out.crank_deg.push(num(columns.0)?);
        out.lift.push(num(columns.1)? * scale);
        out.radius.push(num(columns.2)? * scale);
        rows.push(index + 1);
    }
    let n = out.crank_deg.len();
    if n < 8 {
        return Err(format!("{shown}: {n} points do not describe a lift curve"));
    }
    let angle = &out.crank_deg;
    if angle[0] != 0.0 {
        return Err(format!(
            "{shown}: line {}: the first crank angle is {}°, a lift curve starts at 0°",
            rows[0], angle[0]
        ));
    }
    let step = angle[1] - angle[0];
    if step <= 0.0 {
        return Err(format!(
            "{shown}: line {}: the crank angles must increase",
            rows[1]
        ));
    }
    if let Some(k) = (1..n).find(|&k| ((angle[k] - angle[k - 1]) - step).abs() > 1e-6) {
        return Err(format!(
            "{shown}: line {}: the crank angle steps by {}° where the curve steps by {step}° (the steps must be constant)",
            rows[k],
            angle[k] - angle[k - 1]
        ));
    }
    if ((n as f64) * step - 720.0).abs() > 1e-6 {
        return Err(format!(
            "{shown}: {n} points of {step}° do not cover the 720° cycle"
        ));
    }
    if let Some(k) = out.lift.iter().position(|l| *l < 0.0) {
        return Err(format!("{shown}: line {}: the lift is negative", rows[k]));
    }
    Ok(out)
}

/// Reads named columns of a CSV file (a log, a table; header line naming them, other columns ignored, `#`
/// lines skipped) as finite numbers. Errors name the file, the line and the reason.
pub fn read_csv_columns(path: &Path, names: &[&str]) -> Result<Vec<Vec<f64>>, String> {
    read_csv_columns_with_lines(path, names).map(|(columns, _)| columns)
}

/// The lines of a CSV file the readers take, each with its index (0-based): those neither
/// blank nor a `#` comment. The first is the header.
fn data_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
}

/// The column names of a CSV file's header as [`read_csv_columns`] takes it (its first line
/// neither blank nor a `#` comment), trimmed; `None` if the file cannot be read or has no
/// header.
pub fn read_csv_header(path: &Path) -> Option<Vec<String>> {
    let text = read_text(path, LOG_LIMIT_BYTES).ok()?;
    let (_, header) = data_lines(&text).next()?;
    Some(header.split(',').map(|s| s.trim().to_string()).collect())
}

/// [`read_csv_columns`], and the file's line number (1-based) of each row, for errors a
/// reader finds in the rows later.
pub fn read_csv_columns_with_lines(
    path: &Path,
    names: &[&str],
) -> Result<(Vec<Vec<f64>>, Vec<usize>), String> {
    let shown = path.display();
    let text = read_text(path, LOG_LIMIT_BYTES)
        .map_err(|e| format!("{shown}: cannot read the file: {e}"))?;
    let mut lines = data_lines(&text);
    let (header_index, header) = lines
        .next()
        .ok_or_else(|| format!("{shown}: the file is empty"))?;
    let header: Vec<&str> = header.split(',').map(|s| s.trim()).collect();
    let indices = names
        .iter()
        .map(|name| {
            header.iter().position(|n| n == name).ok_or_else(|| {
                format!(
                    "{shown}: line {}: the header has no {name} column (it has {})",
                    header_index + 1,
                    header.join(", ")
                )
            })
        })
        .collect::<Result<Vec<usize>, String>>()?;
    let mut columns = vec![Vec::new(); names.len()];
    let mut numbers = Vec::new();
    for (index, line) in lines {
        numbers.push(index + 1);
        let fields: Vec<&str> = line.split(',').map(|s| s.trim()).collect();
        if fields.len() != header.len() {
            return Err(format!(
                "{shown}: line {}: {} fields, the header has {}",
                index + 1,
                fields.len(),
                header.len()
            ));
        }
        for (column, (&i, name)) in columns.iter_mut().zip(indices.iter().zip(names)) {
            let value = fields[i]
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    format!(
                        "{shown}: line {}: {name} {:?} is not a finite number",
                        index + 1,
                        fields[i]
                    )
                })?;
            column.push(value);
        }
    }
    if columns[0].is_empty() {
        return Err(format!("{shown}: the file has a header but no rows"));
    }
    Ok((columns, numbers))
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::scratch::ScratchDir;

    /// A file with `text` in `dir`.
    fn file(dir: &ScratchDir, name: &str, text: &str) -> std::path::PathBuf {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    /// A file is read up to its limit and refused one byte past it, the refusal saying how
    /// long it may be; an endless device stops at the limit.
    #[test]
    fn a_file_is_read_to_its_limit_and_no_further() {
        let dir = ScratchDir::new("logs-limit");
        let limit = 3 << 20;
        let exact = file(&dir, "exact.txt", &"x".repeat(limit as usize));
        assert_eq!(read_text(&exact, limit).unwrap().len() as u64, limit);
        let over = file(&dir, "over.txt", &"x".repeat(limit as usize + 1));
        let e = read_text(&over, limit).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::InvalidData);
        assert_eq!(e.to_string(), "longer than 3 MiB");
        if Path::new("/dev/zero").exists() {
            assert_eq!(
                read_text(Path::new("/dev/zero"), limit)
                    .unwrap_err()
                    .to_string(),
                "longer than 3 MiB"
            );
        }
    }

    /// Regression: a header missing a column was said to be on line 1 whatever comments and
    /// blank lines came before it.
    #[test]
    fn a_missing_column_is_named_on_the_headers_own_line() {
        let dir = ScratchDir::new("logs-missing-column");
        let log = file(
            &dir,
            "log.csv",
            "# a run-up\n\n# logged at 1 kHz\ntime_s,rpm\n0,800\n",
        );
        let e = read_csv_columns(&log, &["time_s", "speed_rpm"]).unwrap_err();
        assert!(
            e.contains("line 4: the header has no speed_rpm column (it has time_s, rpm)"),
            "{e}"
        );
        let bare = file(&dir, "bare.csv", "time_s,rpm\n0,800\n");
        let e = read_csv_columns(&bare, &["speed_rpm"]).unwrap_err();
        assert!(e.contains("line 1: the header"), "{e}");
        // a row's line is the file's too
        let row = file(&dir, "row.csv", "# comment\ntime_s,speed_rpm\n0,800\n1,x\n");
        let e = read_csv_columns(&row, &["time_s", "speed_rpm"]).unwrap_err();
        assert!(
            e.contains("line 4: speed_rpm \"x\" is not a finite number"),
            "{e}"
        );

        let lift = file(
            &dir,
            "lift.csv",
            "# from the cam solver\ncrank_deg,lift_m\n0,0\n",
        );
        let e = read_lift_file(&lift).unwrap_err();
        assert!(e.contains("line 2: no effective_radius_m column"), "{e}");
    }

    /// `read` of `text` written as `name` in a fresh directory; its error with the directory
    /// taken out (so that the messages compare whole).
    fn read_as<T>(
        name: &str,
        text: &str,
        read: impl Fn(&Path) -> Result<T, String>,
    ) -> Result<T, String> {
        // a directory of its own for each call: the tests run at once in one process
        static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let dir = ScratchDir::new(&format!("logs-read-{call}"));
        let path = file(&dir, name, text);
        read(&path).map_err(|e| e.replace(&format!("{}/", dir.path().display()), ""))
    }

    /// A run-up's speeds are read in rev/min and kept in rad/s (3000 rev/min is 100π rad/s),
    /// its other columns ignored and in any order; a bad sample is named by its line in the
    /// file, comments and blank lines counted. Regression: the errors named the sample, one
    /// line early after the header and more after comments.
    #[test]
    fn a_run_up_is_kept_in_radians_per_second_and_its_bad_samples_named_by_line() {
        let rows = "0,0.5,3000\n0.1,0.5,3030\n0.2,0.5,3060\n0.3,0.5,3090\n0.4,0.5,3120\n";
        let header = "# logged at 10 Hz\nspeed_rpm,x,time_s\n";
        let swapped: String = rows
            .lines()
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                format!("{},{},{}\n", f[2], f[1], f[0])
            })
            .collect();
        let run = read_as("run.csv", &format!("{header}{swapped}"), read_run_up).unwrap();
        assert_eq!(run.time(), &[0.0, 0.1, 0.2, 0.3, 0.4]);
        let pi = std::f64::consts::PI;
        for (w, rpm) in run
            .speed()
            .iter()
            .zip([3000.0, 3030.0, 3060.0, 3090.0, 3120.0])
        {
            // 1 rev/min = 2π rad / 60 s
            assert!((w - rpm / 60.0 * 2.0 * pi).abs() < 1e-12 * w, "{w}");
        }
        assert!((run.speed()[0] - 100.0 * pi).abs() < 1e-12);

        let log = |body: &str| read_as("log.csv", body, read_run_up).map(|_| ());
        // the third sample is on line 7: two comments, a blank line and the header before it
        let backwards = "# a run-up\n\ntime_s,speed_rpm\n0,1000\n0.1,1100\n# a gap\n0.1,1200\n0.3,1300\n0.4,1400\n";
        assert_eq!(
            log(backwards).unwrap_err(),
            "log.csv: line 7: the time 0.1 s does not increase (the sample before is at 0.1 s)"
        );
        let glitch = "time_s,speed_rpm\n0,1000\n\n0.1,1100\n0.2,2e36\n0.3,1300\n0.4,1400\n";
        assert_eq!(
            log(glitch).unwrap_err(),
            "log.csv: line 5: a speed of 2.000e36 rev/min is beyond 100 000 rev/min, no crankshaft's (a logging glitch?)"
        );
        assert_eq!(
            log("time_s,speed_rpm\n0,1000\n0.1,1100\n").unwrap_err(),
            "log.csv: 2 samples is too short (at least 5 are needed)"
        );
        assert_eq!(
            log("time_s,rpm\n0,1000\n").unwrap_err(),
            "log.csv: line 1: the header has no speed_rpm column (it has time_s, rpm)"
        );
    }

    /// A components file's crankshaft, chain and components are read as written; without a
    /// chain or components there are none; a TOML error names its line.
    #[test]
    fn a_components_file_is_read_as_written() {
        let text = "crankshaft_inertia_kg_m2 = 0.15\n\n[chain]\nmass_kg = 0.4\ncrank_sprocket_radius_m = 0.02\n\n[[component]]\nname = \"camshaft\"\ninertia_kg_m2 = 0.002\nspeed_ratio = 0.5\n\n[[component]]\nname = \"alternator\"\ninertia_kg_m2 = 0.0003\nspeed_ratio = 2.5\n";
        let c = read_as("parts.toml", text, read_components).unwrap();
        assert_eq!(
            c,
            Components {
                crankshaft_inertia: 0.15,
                chain: Some((0.4, 0.02)),
                components: vec![
                    DrivenComponent {
                        name: "camshaft".into(),
                        inertia: 0.002,
                        speed_ratio: 0.5,
                    },
                    DrivenComponent {
                        name: "alternator".into(),
                        inertia: 0.0003,
                        speed_ratio: 2.5,
                    },
                ],
            }
        );
        let bare = read_as(
            "bare.toml",
            "crankshaft_inertia_kg_m2 = 0.1\n",
            read_components,
        );
        assert_eq!(
            bare.unwrap(),
            Components {
                crankshaft_inertia: 0.1,
                chain: None,
                components: vec![],
            }
        );
        let e = read_as(
            "typo.toml",
            "crankshaft_inertia_kg_m2 = 0.1\n\n[chain]\nmass = 0.4\n",
            read_components,
        )
        .unwrap_err();
        assert!(e.starts_with("typo.toml:4: unknown field `mass`"), "{e}");
        assert!(!e.contains('\n'), "{e}");
        // each value refused alone, naming its key (and the component by number and name)
        for (line, value, key) in [
            (1, "-0.1", "crankshaft_inertia_kg_m2 = -0.1"),
            (1, "nan", "crankshaft_inertia_kg_m2 = NaN"),
            (4, "-0.4", "chain.mass_kg = -0.4"),
            (5, "inf", "chain.crank_sprocket_radius_m = inf"),
            (
                9,
                "-0.002",
                "component 1 (\"camshaft\"): inertia_kg_m2 = -0.002",
            ),
            (
                15,
                "-inf",
                "component 2 (\"alternator\"): speed_ratio = -inf",
            ),
        ] {
            let mut lines: Vec<String> = text.lines().map(String::from).collect();
            let (name, _) = lines[line - 1].split_once(" = ").unwrap();
            lines[line - 1] = format!("{name} = {value}");
            let e = read_as("parts.toml", &(lines.join("\n") + "\n"), read_components).unwrap_err();
            let rule = if key.contains("speed_ratio") {
                "must be a finite number"
            } else {
                "must be a finite number, not negative"
            };
            assert_eq!(e, format!("parts.toml: {key}: {rule}"));
        }
        // an inertia of 0 and a gear turning backwards are a drive's
        let still = text.replace("= 0.002", "= 0").replace("= 2.5", "= -2.5");
        assert!(read_as("parts.toml", &still, read_components).is_ok());
        let e = read_as("none.toml", "", read_components).unwrap_err();
        assert!(
            e.starts_with("none.toml:1: missing field `crankshaft_inertia_kg_m2`"),
            "{e}"
        );
    }

    /// Eight points every 45° from 0 (the fewest the reader takes), radii in mm.
    const EIGHT: [(f64, f64); 8] = [
        (0.0, 20.0),
        (45.0, 21.0),
        (90.0, 24.0),
        (135.0, 21.0),
        (180.0, 20.0),
        (225.0, 20.0),
        (270.0, 20.0),
        (315.0, 20.0),
    ];

    /// `EIGHT` written with `separator`, one point a line.
    fn eight(separator: &str) -> String {
        EIGHT
            .iter()
            .map(|(a, r)| format!("{a}{separator}{r}\n"))
            .collect()
    }

    /// A cam profile is read in radians and metres from tab-, comma- or space-separated
    /// columns, after comments and a header line, a closing 360° dropped (it repeats 0°).
    #[test]
    fn a_cam_profile_is_read_in_any_of_its_layouts() {
        let expected: Vec<(f64, f64)> = EIGHT
            .iter()
            .enumerate()
            .map(|(k, &(_, r))| (k as f64 * std::f64::consts::FRAC_PI_4, r / 1000.0))
            .collect();
        let profile = |text: &str| read_as("cam.txt", text, read_cam_profile);
        for text in [
            eight("\t"),
            eight(","),
            eight("  "),
            format!("# from the drawing\n\ncam_deg,radius_mm\n{}", eight(", ")),
            format!("angle radius\n{}360 20\n", eight(" ")),
        ] {
            let points = profile(&text).unwrap();
            assert_eq!(points.len(), 8, "{text}");
            for (&(a, r), &(ea, er)) in points.iter().zip(&expected) {
                assert!(
                    (a - ea).abs() < 4e-15 && (r - er).abs() < 1e-17,
                    "{text}: {a} {r}"
                );
            }
        }
    }

    /// Each of a cam profile's rules refused alone, naming the line where it has one.
    #[test]
    fn each_rule_of_a_cam_profile_is_refused_alone() {
        let refused = |text: String| read_as("cam.txt", &text, read_cam_profile).unwrap_err();
        let with = |line: usize, row: &str| {
            let mut rows: Vec<String> = eight(" ").lines().map(String::from).collect();
            rows[line - 1] = row.to_string();
            rows.join("\n") + "\n"
        };
        assert_eq!(
            refused(with(3, "90 24 1")),
            "cam.txt: line 3: 3 columns, a profile has 2 (cam angle in degrees, radius in mm)"
        );
        assert_eq!(
            refused(with(3, "90")),
            "cam.txt: line 3: 1 columns, a profile has 2 (cam angle in degrees, radius in mm)"
        );
        assert_eq!(
            refused(with(4, "inf 21")),
            "cam.txt: line 4: the angle \"inf\" is not a finite number"
        );
        assert_eq!(
            refused(with(4, "135 NaN")),
            "cam.txt: line 4: the radius \"NaN\" is not a finite number"
        );
        // a header only before the first point: after it, a word is a bad number
        assert_eq!(
            refused(with(2, "angle radius")),
            "cam.txt: line 2: the angle \"angle\" is not a finite number"
        );
        // one number among words is not a header
        assert_eq!(
            refused(format!("0 twenty\n{}", eight(" "))),
            "cam.txt: line 1: the radius \"twenty\" is not a finite number"
        );
        for radius in ["0", "-20"] {
            assert_eq!(
                refused(with(5, &format!("180 {radius}"))),
                format!("cam.txt: line 5: the radius {radius} mm must be positive")
            );
        }
        let seven: String = eight(" ")
            .lines()
            .take(7)
            .map(|l| format!("{l}\n"))
            .collect();
        assert_eq!(
            refused(format!("# seven\n{seven}")),
            "cam.txt: 7 points do not describe a lobe (at least 8 are needed)"
        );
        assert_eq!(
            refused(format!("# c\n{}", with(1, "1e-8 20"))),
            "cam.txt: line 2: the first angle is 0.00000001°, the profile must start at 0°"
        );
        // within 1e-9° of 0 is 0 (1e-9 itself too)
        for first in ["1e-10 20", "1e-9 20", "-1e-9 20"] {
            assert!(read_as("cam.txt", &with(1, first), read_cam_profile).is_ok());
        }
        assert_eq!(
            refused(with(2, "0 21")),
            "cam.txt: line 2: the angles must increase"
        );
        assert_eq!(
            refused(with(2, "-45 21")),
            "cam.txt: line 2: the angles must increase"
        );
        assert_eq!(
            refused(with(6, "226 20")),
            "cam.txt: line 6: the angle steps by 46° where the profile steps by 45° (the steps must be constant)"
        );
        // the steps' slack is a millionth of the step (of a degree on a step below 1°)
        assert!(read_as("cam.txt", &with(6, "225.00004 20"), read_cam_profile).is_ok());
        assert!(read_as("cam.txt", &with(6, "225.00005 20"), read_cam_profile).is_err());
        let fine: String = (0..720)
            .map(|k| format!("{} 20\n", k as f64 * 0.5))
            .collect();
        assert!(read_as("fine.txt", &fine, read_cam_profile).is_ok());
        let off = fine.replace("\n100 20\n", "\n100.0000015 20\n");
        assert!(read_as("fine.txt", &off, read_cam_profile).is_err());
        let off = fine.replace("\n100 20\n", "\n100.0000008 20\n");
        assert!(read_as("fine.txt", &off, read_cam_profile).is_ok());
        // a step a little off 45° (a digitiser's scale) drifts round the turn: 8e-5° in
        // eight steps is within the turn's slack of a millionth of 360°, 8e-4° is not
        let drifting = |step: f64| -> String {
            (0..8)
                .map(|k| format!("{} 20\n", k as f64 * step))
                .collect()
        };
        assert!(read_as("cam.txt", &drifting(45.00001), read_cam_profile).is_ok());
        let e = read_as("cam.txt", &drifting(45.0001), read_cam_profile).unwrap_err();
        assert!(
            e.starts_with("cam.txt: line 8: the profile ends at 315.0007"),
            "{e}"
        );
        // a closing angle past 315° that is not 360°, or a profile short of one turn
        assert_eq!(
            refused(format!("{}360.5 20\n", eight(" "))),
            "cam.txt: line 9: the angle steps by 45.5° where the profile steps by 45° (the steps must be constant)"
        );
        let twelve: String = (0..12).map(|k| format!("{} 20\n", k * 45)).collect();
        assert_eq!(
            refused(twelve),
            "cam.txt: line 12: the profile ends at 495°; with its 45° step it must end at 315° to cover one revolution"
        );
        let short: String = (0..9).map(|k| format!("{} 20\n", k * 30)).collect();
        assert_eq!(
            refused(short),
            "cam.txt: line 9: the profile ends at 240°; with its 30° step it must end at 330° to cover one revolution"
        );
    }

    /// Eight points every 90° of the 720° cycle in the contact solver's layout (tabs; lift and
    /// radius in mm).
    fn solver_lift() -> String {
        (0..8)
            .map(|k| format!("{}\t{}\t{}\n", k * 90, [0, 2, 8, 2, 0, 0, 0, 0][k], 17 + k))
            .collect()
    }

    /// A lift file is read from the contact solver's layout (mm) or from `vengine cam solve`'s
    /// CSV (m, its columns found by name in any order, others ignored).
    #[test]
    fn a_lift_file_is_read_in_either_layout() {
        let lifts = [0.0, 0.002, 0.008, 0.002, 0.0, 0.0, 0.0, 0.0];
        let radii: Vec<f64> = (0..8).map(|k| (17 + k) as f64 / 1000.0).collect();
        let angles: Vec<f64> = (0..8).map(|k| k as f64 * 90.0).collect();
        let check = |l: LiftFile| {
            assert_eq!(l.crank_deg, angles);
            for ((a, b), (c, d)) in l.lift.iter().zip(lifts).zip(l.radius.iter().zip(&radii)) {
                assert!((a - b).abs() < 1e-18 && (c - d).abs() < 1e-17, "{a} {c}");
            }
        };
        check(read_as("lift.txt", &solver_lift(), read_lift_file).unwrap());
        let spaced = format!("# solver output\n\n{}", solver_lift().replace('\t', "  "));
        check(read_as("lift.txt", &spaced, read_lift_file).unwrap());
        // regression: a first row written with exponents was taken for a CSV header
        // ("line 1: no crank_deg column")
        let exponents: String = solver_lift()
            .lines()
            .map(|l| {
                let f: Vec<f64> = l.split('\t').map(|x| x.parse().unwrap()).collect();
                format!("{:e}\t{:.6e}\t{:E}\n", f[0], f[1], f[2])
            })
            .collect();
        assert!(
            exponents.starts_with("0e0\t0.000000e0\t1.7E1\n"),
            "{exponents}"
        );
        check(read_as("lift.txt", &exponents, read_lift_file).unwrap());
        let csv: String = (0..8)
            .map(|k| format!("{},9,{},{}\n", radii[k], lifts[k], angles[k]))
            .collect();
        let csv =
            format!("# from vengine cam solve\neffective_radius_m, x, lift_m, crank_deg\n{csv}");
        check(read_as("lift.csv", &csv, read_lift_file).unwrap());
    }

    /// Each of a lift file's rules refused alone.
    #[test]
    fn each_rule_of_a_lift_file_is_refused_alone() {
        let refused = |text: &str| read_as("lift.txt", text, read_lift_file).unwrap_err();
        let with = |line: usize, row: &str| {
            let mut rows: Vec<String> = solver_lift().lines().map(String::from).collect();
            rows[line - 1] = row.to_string();
            rows.join("\n") + "\n"
        };
        assert_eq!(refused("# nothing\n\n"), "lift.txt: the file is empty");
        assert_eq!(
            refused(&with(3, "180\t8")),
            "lift.txt: line 3: 2 columns, expected 3"
        );
        assert_eq!(
            refused("lift_m,crank_deg,effective_radius_m\n0,0\n"),
            "lift.txt: line 2: 2 columns, expected 3"
        );
        assert_eq!(
            refused(&with(4, "270\tinf\t20")),
            "lift.txt: line 4: \"inf\" is not a finite number"
        );
        assert_eq!(
            refused(&with(4, "270\t2\tNaN")),
            "lift.txt: line 4: \"NaN\" is not a finite number"
        );
        let seven: String = solver_lift()
            .lines()
            .take(7)
            .map(|l| format!("{l}\n"))
            .collect();
        assert_eq!(
            refused(&seven),
            "lift.txt: 7 points do not describe a lift curve"
        );
        assert_eq!(
            refused(&format!("# solver\n{}", with(1, "0.5\t0\t17"))),
            "lift.txt: line 2: the first crank angle is 0.5°, a lift curve starts at 0°"
        );
        let increase = "lift.txt: line 2: the crank angles must increase";
        assert_eq!(refused(&with(2, "0\t2\t18")), increase);
        let backwards: String = (0..8).map(|k| format!("{}\t0\t17\n", -90 * k)).collect();
        assert_eq!(refused(&backwards), increase);
        assert_eq!(
            refused(&with(5, "361\t0\t21")),
            "lift.txt: line 5: the crank angle steps by 91° where the curve steps by 90° (the steps must be constant)"
        );
        // the steps' slack is 1e-6°
        assert!(read_as("lift.txt", &with(5, "360.0000009\t0\t21"), read_lift_file).is_ok());
        let e = refused(&format!("\n{}", with(5, "360.0000011\t0\t21")));
        assert!(
            e.starts_with("lift.txt: line 6: the crank angle steps by 90.0000011"),
            "{e}"
        );
        let nine: String = (0..9).map(|k| format!("{}\t0\t17\n", 90 * k)).collect();
        assert_eq!(
            refused(&nine),
            "lift.txt: 9 points of 90° do not cover the 720° cycle"
        );
        let ten: String = (0..10).map(|k| format!("{}\t0\t17\n", 80 * k)).collect();
        assert_eq!(
            refused(&ten),
            "lift.txt: 10 points of 80° do not cover the 720° cycle"
        );
        let nine_of_80: String = (0..9).map(|k| format!("{}\t0\t17\n", 80 * k)).collect();
        assert!(read_as("lift.txt", &nine_of_80, read_lift_file).is_ok());
        assert_eq!(
            refused(&format!("# a\n# b\n{}", with(3, "180\t-0.001\t19"))),
            "lift.txt: line 5: the lift is negative"
        );
        // a lift of nothing is a lift
        assert!(read_as("lift.txt", &with(3, "180\t0\t19"), read_lift_file).is_ok());
    }

    /// The named columns of a CSV file, with each row's line in the file; each refusal names
    /// the line; the header alone as the readers take it.
    #[test]
    fn csv_columns_are_read_by_name_with_their_lines() {
        let text = "# a table\n\nb, a ,c\n1,2,3\n# between\n4,5,6\n\n7,8,9\n";
        let dir = ScratchDir::new("logs-csv-columns");
        let path = file(&dir, "t.csv", text);
        let (columns, lines) = read_csv_columns_with_lines(&path, &["a", "c"]).unwrap();
        assert_eq!(columns, vec![vec![2.0, 5.0, 8.0], vec![3.0, 6.0, 9.0]]);
        assert_eq!(lines, vec![4, 6, 8]);
        assert_eq!(
            read_csv_columns(&path, &["c", "b"]).unwrap(),
            vec![vec![3.0, 6.0, 9.0], vec![1.0, 4.0, 7.0]]
        );
        assert_eq!(
            read_csv_header(&path).unwrap(),
            vec!["b".to_string(), "a".into(), "c".into()]
        );
        assert_eq!(read_csv_header(&dir.join("absent.csv")), None);
        assert_eq!(
            read_csv_header(&file(&dir, "blank.csv", "# only\n\n")),
            None
        );

        let columns = |text: &str| read_as("t.csv", text, |p| read_csv_columns(p, &["a"]));
        assert_eq!(
            columns("# only\n \n").unwrap_err(),
            "t.csv: the file is empty"
        );
        assert_eq!(
            columns("a,b\n# none\n").unwrap_err(),
            "t.csv: the file has a header but no rows"
        );
        assert_eq!(
            columns("a,b\n1,2\n\n3\n").unwrap_err(),
            "t.csv: line 4: 1 fields, the header has 2"
        );
        assert_eq!(
            columns("a,b\n1,2\n3,4,5\n").unwrap_err(),
            "t.csv: line 3: 3 fields, the header has 2"
        );
        assert_eq!(
            columns("b,a\n1,2\n3,-inf\n").unwrap_err(),
            "t.csv: line 3: a \"-inf\" is not a finite number"
        );
        // a column not asked for is not read
        assert_eq!(columns("b,a\n1,2\nx,4\n").unwrap(), vec![vec![2.0, 4.0]]);
    }
}
