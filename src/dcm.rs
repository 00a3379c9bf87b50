//! Calibration tables in the DCM format (ETAS and Bosch's *Konservierungsformat* 2.0), the
//! text exchange format that calibration tools (INCA, CANape, MDA) import: `vengine map
//! --dcm` writes the map's tables as characteristic maps (`KENNFELD`) over speed × throttle.
//!
//! A characteristic map is written as
//!
//! ```text
//! KENNFELD name nx ny
//!   LANGNAME "description"
//!   EINHEIT_X "unit of x"
//!   EINHEIT_Y "unit of y"
//!   EINHEIT_W "unit of the values"
//!   ST/X x1 x2 … (at most six a line, the line repeated)
//!   ST/Y y1
//!   WERT z(x1, y1) z(x2, y1) …
//!   ST/Y y2
//!   WERT …
//! END
//! ```
//!
//! after the file's `KONSERVIERUNG_FORMAT 2.0` line; lines starting with `*` are comments.
//! Numbers are written in Rust's shortest round-trip decimal form, so that a reader gets back
//! the very numbers of the map's CSV. The same maps can be written as CSV matrices
//! ([`CharacteristicMap::to_csv`], `vengine map --tables-dir`) for tools that read no DCM.

use std::fmt::Write as _;

/// One characteristic map: a value at every point of a rectangular grid x × y.
#[derive(Debug, Clone, PartialEq)]
pub struct CharacteristicMap {
    /// The label (letters, digits, `_` and `.`, starting with a letter).
    pub name: String,
    /// What it is (`LANGNAME`; no double quote).
    pub description: String,
    /// Unit of x, of y and of the values (`EINHEIT_X`, `_Y`, `_W`; no double quote).
    pub units: [String; 3],
    /// The x axis (`ST/X`), finite and strictly increasing.
    pub x: Vec<f64>,
    /// The y axis (`ST/Y`), finite and strictly increasing.
    pub y: Vec<f64>,
    /// `values[j][i]` at (x\[i\], y\[j\]), all finite.
    pub values: Vec<Vec<f64>>,
}

/// How many numbers a line holds, as calibration tools write them.
const PER_LINE: usize = 6;

impl CharacteristicMap {
    /// Checks the map can be written: a label, quotable texts, increasing finite axes and a
    /// finite value at every point; the reason in one line if not.
    pub fn check(&self) -> Result<(), String> {
        let label_ok = self
            .name
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic())
            && self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.');
        if !label_ok {
            return Err(format!(
                "{:?}: a DCM label is letters, digits, _ and ., starting with a letter",
                self.name
            ));
        }
        for text in std::iter::once(&self.description).chain(&self.units) {
            if text.contains('"') || text.contains('\n') {
                return Err(format!(
                    "{}: {text:?} cannot be quoted in DCM (a double quote or a line break)",
                    self.name
                ));
            }
        }
        for (axis, values) in [("x", &self.x), ("y", &self.y)] {
            if values.is_empty()
                || values.iter().any(|v| !v.is_finite())
                || values.windows(2).any(|w| w[0] >= w[1])
            {
                return Err(format!(
                    "{}: its {axis} axis must be finite, strictly increasing and not empty",
                    self.name
                ));
            }
        }
        if self.values.len() != self.y.len() || self.values.iter().any(|r| r.len() != self.x.len())
        {
            return Err(format!(
                "{}: needs {} × {} values (x × y)",
                self.name,
                self.x.len(),
                self.y.len()
            ));
        }
        for (j, row) in self.values.iter().enumerate() {
            if let Some(i) = row.iter().position(|v| !v.is_finite()) {
                return Err(format!(
                    "{}: {} at x = {}, y = {}: DCM holds finite numbers only",
                    self.name, row[i], self.x[i], self.y[j]
                ));
            }
        }
        Ok(())
    }

    /// The map's `KENNFELD … END` block (checked first, see [`CharacteristicMap::check`]).
    pub fn to_dcm(&self) -> Result<String, String> {
        self.check()?;
        let mut s = String::new();
        let [ux, uy, uw] = &self.units;
        let _ = writeln!(
            s,
            "KENNFELD {} {} {}",
            self.name,
            self.x.len(),
            self.y.len()
        );
        let _ = writeln!(s, "  LANGNAME \"{}\"", self.description);
        let _ = writeln!(s, "  EINHEIT_X \"{ux}\"");
        let _ = writeln!(s, "  EINHEIT_Y \"{uy}\"");
        let _ = writeln!(s, "  EINHEIT_W \"{uw}\"");
        numbers(&mut s, "ST/X", &self.x);
        for (y, row) in self.y.iter().zip(&self.values) {
            let _ = writeln!(s, "  ST/Y {y}");
            numbers(&mut s, "WERT", row);
        }
        s.push_str("END\n");
        Ok(s)
    }

    /// The map as a CSV matrix (checked first, see [`CharacteristicMap::check`]): a header of
    /// `y_name\rpm` and the x axis, then a row at each y, its value first, then the values
    /// at each x; numbers in the shortest round-trip form, as the DCM's.
    ///
    /// ```
    /// use vengine::dcm::CharacteristicMap;
    /// let m = CharacteristicMap {
    ///     name: "torque_nm".into(),
    ///     description: "torque".into(),
    ///     units: ["1/min".into(), "deg".into(), "Nm".into()],
    ///     x: vec![1000.0, 2000.0],
    ///     y: vec![10.0, 20.0],
    ///     values: vec![vec![50.0, 45.5], vec![60.0, 70.25]],
    /// };
    /// assert_eq!(
    ///     m.to_csv("throttle_deg").unwrap(),
    ///     "throttle_deg\\rpm,1000,2000\n10,50,45.5\n20,60,70.25\n"
    /// );
    /// ```
    pub fn to_csv(&self, y_name: &str) -> Result<String, String> {
        self.check()?;
        let mut s = format!("{y_name}\\rpm");
        for x in &self.x {
            let _ = write!(s, ",{x}");
        }
        s.push('\n');
        for (y, row) in self.y.iter().zip(&self.values) {
            let _ = write!(s, "{y}");
            for v in row {
                let _ = write!(s, ",{v}");
            }
            s.push('\n');
        }
        Ok(s)
    }
}

/// `keyword` and `values`, at most [`PER_LINE`] a line, the keyword starting each.
fn numbers(s: &mut String, keyword: &str, values: &[f64]) {
    for line in values.chunks(PER_LINE) {
        let _ = write!(s, "  {keyword}");
        for v in line {
            let _ = write!(s, " {v}");
        }
        s.push('\n');
    }
}

/// A whole DCM file: `comments` (one `*` line each), the format line, and the maps, each
/// checked; the first map that cannot be written says why.
pub fn file(comments: &[String], maps: &[CharacteristicMap]) -> Result<String, String> {
    let mut s = String::new();
    for c in comments {
        for line in c.lines() {
            let _ = writeln!(s, "* {line}");
        }
    }
    s.push_str("KONSERVIERUNG_FORMAT 2.0\n");
    for m in maps {
        s.push('\n');
        s.push_str(&m.to_dcm()?);
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_by_three() -> CharacteristicMap {
        CharacteristicMap {
            name: "torque_nm".into(),
            description: "Torque".into(),
            units: ["1/min".into(), "deg".into(), "Nm".into()],
            x: vec![1000.0, 2000.0],
            y: vec![5.0, 10.0, 86.0],
            values: vec![vec![1.5, 2.0], vec![3.0, 4.25], vec![-5.0, 0.1]],
        }
    }

    #[test]
    fn a_map_is_written_row_by_row_of_y() {
        let text = two_by_three().to_dcm().unwrap();
        assert_eq!(
            text,
            "KENNFELD torque_nm 2 3\n  LANGNAME \"Torque\"\n  EINHEIT_X \"1/min\"\n  \
             EINHEIT_Y \"deg\"\n  EINHEIT_W \"Nm\"\n  ST/X 1000 2000\n  ST/Y 5\n  WERT 1.5 2\n  \
             ST/Y 10\n  WERT 3 4.25\n  ST/Y 86\n  WERT -5 0.1\nEND\n"
        );
    }

    #[test]
    fn long_axes_wrap_at_six_numbers_a_line() {
        let mut m = two_by_three();
        m.x = (1..=8).map(f64::from).collect();
        m.values = vec![vec![0.0; 8]; 3];
        let text = m.to_dcm().unwrap();
        assert!(text.contains("  ST/X 1 2 3 4 5 6\n  ST/X 7 8\n"), "{text}");
        assert!(text.contains("  WERT 0 0 0 0 0 0\n  WERT 0 0\n"), "{text}");
    }

    #[test]
    fn what_dcm_cannot_hold_is_refused() {
        let mut nan = two_by_three();
        nan.values[1][0] = f64::NAN;
        let mut unsorted = two_by_three();
        unsorted.y = vec![5.0, 5.0, 86.0];
        let mut ragged = two_by_three();
        ragged.values[2].pop();
        let mut label = two_by_three();
        label.name = "2 torque".into();
        let mut quote = two_by_three();
        quote.units[2] = "N\"m".into();
        for (m, says) in [
            (nan, "NaN at x = 1000, y = 10"),
            (unsorted, "y axis"),
            (ragged, "2 × 3"),
            (label, "label"),
            (quote, "quoted"),
        ] {
            let e = m.to_dcm().unwrap_err();
            assert!(e.contains(says), "{e}");
        }
    }

    /// Each of the label's two rules and each of an axis' three refuses alone: a label of
    /// valid characters that starts with a digit, one that starts with a letter and holds a
    /// space; an axis empty, one increasing to an infinity, one not increasing.
    #[test]
    fn each_rule_of_a_label_and_an_axis_refuses_alone() {
        let named = |name: &str| CharacteristicMap {
            name: name.into(),
            ..two_by_three()
        };
        let mut empty = two_by_three();
        empty.x.clear();
        empty.values = vec![Vec::new(); 3];
        let mut infinite = two_by_three();
        infinite.x[1] = f64::INFINITY;
        let mut falling = two_by_three();
        falling.x = vec![2000.0, 1000.0];
        for (m, says) in [
            (named("2torque"), "label"),
            (named("torque nm"), "label"),
            (named(""), "label"),
            (empty, "x axis"),
            (infinite, "x axis"),
            (falling, "x axis"),
        ] {
            let e = m.to_dcm().unwrap_err();
            assert!(e.contains(says), "{e}");
        }
        // and what they allow: a label of every kind of character it may hold
        assert!(named("t.orque_2").to_dcm().is_ok());
    }

    #[test]
    fn a_file_has_its_comments_the_format_line_and_its_maps() {
        let text = file(&["one\ntwo".into()], &[two_by_three()]).unwrap();
        assert!(text.starts_with("* one\n* two\nKONSERVIERUNG_FORMAT 2.0\n\nKENNFELD torque_nm"));
    }
}
