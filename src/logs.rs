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
    let csv = first.chars().any(|c| c.is_alphabetic());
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
    }
    let n = out.crank_deg.len();
    if n < 8 {
        return Err(format!("{shown}: {n} points do not describe a lift curve"));
    }
    let step = out.crank_deg[1] - out.crank_deg[0];
    if out.crank_deg[0] != 0.0
        || step <= 0.0
        || out
            .crank_deg
            .windows(2)
            .any(|w| ((w[1] - w[0]) - step).abs() > 1e-6)
    {
        return Err(format!(
            "{shown}: the crank angles must start at 0 and step evenly"
        ));
    }
    if ((n as f64) * step - 720.0).abs() > 1e-6 {
        return Err(format!(
            "{shown}: {n} points of {step}° do not cover the 720° cycle"
        ));
    }
    if out.lift.iter().any(|l| *l < 0.0) {
        return Err(format!("{shown}: a lift is negative"));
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
}
