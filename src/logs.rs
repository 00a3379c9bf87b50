//! Reading the logs and component files the inertia commands take.

use serde::Deserialize;
use std::path::Path;
use vengine_analytic::{DrivenComponent, RunUp};

/// Reads a run-up log: CSV with a header naming `time_s` and `speed_rpm` (other columns
/// ignored, `#` lines skipped). Errors name the file, the line and the reason.
pub fn read_run_up(path: &Path) -> Result<RunUp, String> {
    let shown = path.display();
    let text =
        std::fs::read_to_string(path).map_err(|e| format!("{shown}: cannot read the log: {e}"))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines
        .next()
        .ok_or_else(|| format!("{shown}: the log is empty"))?;
    let names: Vec<&str> = header.split(',').map(|s| s.trim()).collect();
    let column = |name: &str| {
        names.iter().position(|n| *n == name).ok_or_else(|| {
            format!(
                "{shown}: line 1: the header has no {name} column (it has {})",
                names.join(", ")
            )
        })
    };
    let (ti, si) = (column("time_s")?, column("speed_rpm")?);
    let (mut time, mut speed) = (Vec::new(), Vec::new());
    for (index, line) in lines {
        let fields: Vec<&str> = line.split(',').map(|s| s.trim()).collect();
        if fields.len() != names.len() {
            return Err(format!(
                "{shown}: line {}: {} fields, the header has {}",
                index + 1,
                fields.len(),
                names.len()
            ));
        }
        let number = |i: usize, name: &str| {
            fields[i]
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    format!(
                        "{shown}: line {}: {name} {:?} is not a finite number",
                        index + 1,
                        fields[i]
                    )
                })
        };
        time.push(number(ti, "time_s")?);
        speed.push(number(si, "speed_rpm")? * std::f64::consts::PI / 30.0);
    }
    RunUp::new(time, speed).map_err(|e| {
        format!(
            "{shown}: {}",
            e.to_string().trim_start_matches("run_up = NaN: ")
        )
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
    let text = std::fs::read_to_string(path).map_err(|e| format!("{shown}: cannot read: {e}"))?;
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
