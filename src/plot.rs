//! `--plot FILE.svg|png`: the table a command wrote, drawn as curves with labelled axes.
//!
//! A plot is made from the very CSV the command wrote (so the picture and the numbers cannot
//! disagree): one panel per physical quantity, the panels stacked, every selected column a
//! curve against the table's first (or a named) column. Text is set in DejaVu Sans, bundled
//! (`assets/fonts`, Bitstream Vera licence), so PNG output needs no system fonts.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Why a plot could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The file name does not end in `.svg` or `.png`.
    #[error("--plot {path}: the file name must end in .svg or .png")]
    Format {
        /// The path given.
        path: String,
    },
    /// The file's directory does not exist.
    #[error("--plot {path}: no directory {directory} to write it in")]
    Directory {
        /// The path given.
        path: String,
        /// Its directory.
        directory: String,
    },
    /// The table has no column the plot asks for, or no rows.
    #[error("--plot: {reason}")]
    Table {
        /// What is missing.
        reason: String,
    },
    /// The drawing backend failed (usually: the file cannot be written).
    #[error("--plot {path}: cannot draw: {reason}")]
    Draw {
        /// The path given.
        path: String,
        /// The backend's message.
        reason: String,
    },
}

/// One panel: a y axis and the columns drawn on it.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// The y-axis label, with its unit ("piston position x_cyl (m)").
    pub y_label: String,
    /// Column names, or patterns with one `*` ("cyl*_nm"); matches keep the table's order.
    pub columns: Vec<String>,
    /// Factor the column values are multiplied by for display (unit conversion at the edge).
    pub scale: f64,
}

impl Panel {
    /// A panel of `columns` labelled `y_label`, values unscaled.
    pub fn new(y_label: &str, columns: &[&str]) -> Self {
        Panel {
            y_label: y_label.to_string(),
            columns: columns.iter().map(|c| c.to_string()).collect(),
            scale: 1.0,
        }
    }

    /// The same panel with its values multiplied by `scale` for display.
    pub fn scaled(mut self, scale: f64) -> Self {
        self.scale = scale;
        self
    }
}

/// What to draw from a table.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSpec {
    /// Figure title.
    pub title: String,
    /// The x column's name.
    pub x_column: String,
    /// The x-axis label, with its unit.
    pub x_label: String,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
}

fn matches(pattern: &str, name: &str) -> bool {
    match pattern.split_once('*') {
        None => pattern == name,
        Some((head, tail)) => {
            name.len() >= head.len() + tail.len() && name.starts_with(head) && name.ends_with(tail)
        }
    }
}

/// A CSV table read back: its header and its columns of numbers.
struct Table {
    header: Vec<String>,
    columns: Vec<Vec<f64>>,
}

fn read_table(csv: &str) -> Result<Table, PlotError> {
    let mut lines = csv.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<String> = lines
        .next()
        .ok_or_else(|| PlotError::Table {
            reason: "the table is empty".into(),
        })?
        .split(',')
        .map(|h| h.trim().to_string())
        .collect();
    let mut columns = vec![Vec::new(); header.len()];
    for line in lines {
        for (column, cell) in columns.iter_mut().zip(line.split(',')) {
            // non-numeric cells (a label column) plot as gaps
            column.push(cell.trim().parse::<f64>().unwrap_or(f64::NAN));
        }
    }
    if columns.first().is_none_or(|c| c.is_empty()) {
        return Err(PlotError::Table {
            reason: "the table has no rows".into(),
        });
    }
    Ok(Table { header, columns })
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn register_font() {
    static FONT: std::sync::Once = std::sync::Once::new();
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
        // the font is bundled and known good; a failure would only mean text is not drawn
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

/// Refuses a `--plot` path whose extension is not `.svg` or `.png`, or whose directory does
/// not exist (before any work is done).
pub fn check_path(path: &Path) -> Result<(), PlotError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("svg" | "png") => {}
        _ => {
            return Err(PlotError::Format {
                path: path.display().to_string(),
            })
        }
    }
    match crate::tables::missing_directory(path) {
        Some(directory) => Err(PlotError::Directory {
            path: path.display().to_string(),
            directory: directory.display().to_string(),
        }),
        None => Ok(()),
    }
}

/// Draws `spec` from the CSV text `csv` into `path` (`.svg` or `.png`), 1000 pixels wide and
/// 300 high per panel.
pub fn plot_csv(csv: &str, spec: &PlotSpec, path: &Path) -> Result<(), PlotError> {
    let name = path.display().to_string();
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let table = read_table(csv)?;
    let x_index = table
        .header
        .iter()
        .position(|h| *h == spec.x_column)
        .ok_or_else(|| PlotError::Table {
            reason: format!("the table has no column {}", spec.x_column),
        })?;
    let mut panels = Vec::new();
    for panel in &spec.panels {
        let series: Vec<(String, Vec<(f64, f64)>)> = table
            .header
            .iter()
            .enumerate()
            .filter(|(_, h)| panel.columns.iter().any(|p| matches(p, h)))
            .map(|(j, h)| {
                let points = table.columns[x_index]
                    .iter()
                    .zip(&table.columns[j])
                    .map(|(&x, &y)| (x, y * panel.scale))
                    .filter(|(x, y)| x.is_finite() && y.is_finite())
                    .collect();
                (h.clone(), points)
            })
            .collect();
        if series.is_empty() {
            return Err(PlotError::Table {
                reason: format!("the table has no column {}", panel.columns.join(" or ")),
            });
        }
        panels.push((panel, series));
    }
    let height = 40 + 300 * panels.len() as u32;
    let size = (1000, height);
    register_font();
    let draw_error = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: name.clone(),
        reason: e.to_string(),
    };
    match extension.as_deref() {
        Some("svg") => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            draw(&root, spec, &panels).map_err(|e| draw_error(&e))?;
            root.present().map_err(|e| draw_error(&e))
        }
        Some("png") => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            draw(&root, spec, &panels).map_err(|e| draw_error(&e))?;
            root.present().map_err(|e| draw_error(&e))
        }
        _ => Err(PlotError::Format { path: name }),
    }
}

type Series = (String, Vec<(f64, f64)>);

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let pad = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return (lo - pad, hi + pad);
    }
    (lo - 0.04 * span, hi + 0.04 * span)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    spec: &PlotSpec,
    panels: &[(&Panel, Vec<Series>)],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let root = root.titled(&spec.title, ("sans-serif", 24))?;
    let areas = root.split_evenly((panels.len(), 1));
    for (area, (panel, series)) in areas.iter().zip(panels) {
        let (x0, x1) = range(series.iter().flat_map(|s| s.1.iter().map(|p| p.0)));
        let (y0, y1) = range(series.iter().flat_map(|s| s.1.iter().map(|p| p.1)));
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(90)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc(&spec.x_label)
            .y_desc(&panel.y_label)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        for (k, (name, points)) in series.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            chart
                .draw_series(LineSeries::new(
                    points.iter().copied(),
                    colour.stroke_width(2),
                ))?
                .label(name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        // one curve is named by its axis; several get a legend
        if series.len() > 1 {
            chart
                .configure_series_labels()
                .label_font(("sans-serif", 13))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(180, 180, 180))
                .position(SeriesLabelPosition::UpperRight)
                .draw()?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn star_patterns_match_head_and_tail() {
        assert!(matches("cyl*_nm", "cyl1_nm"));
        assert!(matches("cyl*_nm", "cyl12_nm"));
        assert!(!matches("cyl*_nm", "total_nm"));
        assert!(!matches("cyl*_nm", "cyl_n"));
        assert!(matches("x_m", "x_m"));
        assert!(!matches("x_m", "x_m2"));
    }

    #[test]
    fn ranges_pad_and_survive_flat_series() {
        let (lo, hi) = range([0.0, 10.0].into_iter());
        assert!((lo + 0.4).abs() < 1e-12 && (hi - 10.4).abs() < 1e-12);
        let (lo, hi) = range([3.0, 3.0].into_iter());
        assert!(lo < 3.0 && hi > 3.0);
        assert_eq!(range(std::iter::empty()), (0.0, 1.0));
    }
}
