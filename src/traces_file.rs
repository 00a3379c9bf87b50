//! The reduced engine's tables as a CSV file, for a real-time or powertrain model to read
//! (`vengine transient --traced-tables FILE` writes them; `--traced-from FILE` runs from them).
//!
//! One row per speed, manifold pressure and step of the cycle, in that order (speeds rising,
//! then pressures rising, then steps from 0):
//!
//! `rpm, speed_rad_s, map_pa, step, cycle_angle_deg, trapped, work_j, inducted_kg, cylinder_pa,
//! firing_mean, conditions`
//!
//! - `rpm` and `speed_rad_s`: the speed the cylinder's cycle was run at (the reader takes
//!   `speed_rad_s`, exact; `rpm` must agree with it);
//! - `map_pa`: the manifold pressure it breathed;
//! - `step`: k, the step from cycle angle k·720°/n to (k+1)·720°/n (0 at firing TDC), and
//!   `cycle_angle_deg` its start;
//! - `trapped`: 1 where the charge is trapped (from the intake's closing to the exhaust's
//!   opening; there a cylinder's work follows the pressure and speed its charge was trapped
//!   at), else 0;
//! - `work_j`: the gas's work on the piston over the step, ∫p·dV (J);
//! - `inducted_kg`: the net mass in through the intake over the step (kg);
//! - `cylinder_pa`: the cylinder's pressure at the step's end (Pa);
//! - `firing_mean`: 1 where `map_pa` is the whole engine's settled cycle-mean manifold
//!   pressure and the reduced engine reads the tables at the mean over its last firing
//!   interval ([`TracesIndex::FiringMean`]), 0 where it is the pressure one cylinder breathed
//!   from a manifold held there and the tables are read at the pressure of the moment
//!   ([`TracesIndex::Instantaneous`]); the same in every row;
//! - `conditions`: a digest of everything else the tables were made from (a whole number
//!   from 1 to 2^53 − 1, exact in a double; [`conditions_digest`]), so that a run can refuse
//!   tables made under other conditions than its own; 0 where they are not recorded (tables
//!   made by hand or by another tool); the same in every row.
//!
//! Numbers are written in their shortest round-trip form, so a file read back gives the same
//! tables to the bit.

use std::io::{self, Write};
use std::path::Path;
use vengine_analytic::{CycleTraces, SpeedTraces, TracesIndex};

/// The file's columns, in order.
pub const COLUMNS: [&str; 11] = [
    "rpm",
    "speed_rad_s",
    "map_pa",
    "step",
    "cycle_angle_deg",
    "trapped",
    "work_j",
    "inducted_kg",
    "cylinder_pa",
    "firing_mean",
    "conditions",
];

/// The `conditions` of tables whose conditions are not recorded.
pub const UNRECORDED: u64 = 0;

/// The largest `conditions` a file holds, 2^53 − 1: every whole number up to it is exact in a
/// double, so the column reads back to the bit.
pub const LARGEST_CONDITIONS: u64 = (1 << 53) - 1;

/// The digest of a description of what tables were made from, for the file's `conditions`
/// column: the 64-bit FNV-1a hash of its bytes folded to 53 bits (the top 11 bits XORed into
/// the rest), 1 where that gives 0 ([`UNRECORDED`]). Equal descriptions give equal digests on
/// every machine; a different description gives a different digest but for a chance of 1 in
/// 2^53.
///
/// ```
/// use vengine::traces_file::conditions_digest;
/// // FNV-1a of "a" is 0xaf63dc4c8601ec8c (the published test vector): its top 11 bits,
/// // 0x57b, XORed into its low 53, 0x3dc4c8601ec8c, give 0x3dc4c8601e9f7
/// assert_eq!(conditions_digest("a"), 0x3dc4c8601e9f7);
/// assert_eq!(conditions_digest("a"), 1_086_646_154_029_559);
/// ```
pub fn conditions_digest(description: &str) -> u64 {
    let hash = description.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    match (hash ^ (hash >> 53)) & LARGEST_CONDITIONS {
        UNRECORDED => 1,
        d => d,
    }
}

/// A tables file read back: the tables and the digest of their conditions
/// ([`conditions_digest`]; [`UNRECORDED`] where the file does not record them).
#[derive(Debug, Clone, PartialEq)]
pub struct TracesFile {
    /// The tables.
    pub traces: SpeedTraces,
    /// The digest of what they were made from, or [`UNRECORDED`].
    pub conditions: u64,
}

/// Writes `traces` as the file's CSV (header and rows) to `out`, made under `conditions` (a
/// [`conditions_digest`], or [`UNRECORDED`]; at most [`LARGEST_CONDITIONS`]).
pub fn write(out: &mut dyn Write, traces: &SpeedTraces, conditions: u64) -> io::Result<()> {
    if conditions > LARGEST_CONDITIONS {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("conditions {conditions} beyond 2^53 − 1: not exact in the file"),
        ));
    }
    writeln!(out, "{}", COLUMNS.join(","))?;
    for t in traces.traces() {
        let n = t.steps();
        for (j, &p) in t.pressures.iter().enumerate() {
            for k in 0..n {
                crate::tables::write_row(
                    out,
                    &[
                        t.speed * 30.0 / std::f64::consts::PI,
                        t.speed,
                        p,
                        k as f64,
                        k as f64 * 720.0 / n as f64,
                        if t.trapped(k) { 1.0 } else { 0.0 },
                        t.work[j][k],
                        t.inducted[j][k],
                        t.cylinder_pressure[j][k],
                        if t.index == TracesIndex::FiringMean {
                            1.0
                        } else {
                            0.0
                        },
                        conditions as f64,
                    ],
                )?;
            }
        }
    }
    Ok(())
}

/// Whether the file's header (as the CSV reader takes it) is the ten columns a file was
/// written with before the tables recorded their conditions: the one file that gets the hint
/// to make them again. Read from the header itself, not from the reader's error's wording.
fn written_before_conditions(path: &Path) -> bool {
    crate::logs::read_csv_header(path).is_some_and(|h| {
        h.iter()
            .map(String::as_str)
            .eq(COLUMNS[..10].iter().copied())
    })
}

/// Reads a file [`write()`] wrote (or one laid out the same way) into the tables, checked as
/// [`SpeedTraces::new`] checks them, and the digest of their conditions. Errors name the file
/// and what is wrong, in one line.
pub fn read(path: &Path) -> Result<TracesFile, String> {
    let shown = path.display();
    let (columns, lines) =
        crate::logs::read_csv_columns_with_lines(path, &COLUMNS).map_err(|e| {
            if written_before_conditions(path) {
                format!(
                    "{e}: tables written before vengine recorded the conditions they were made under; make them again (--traced K --traced-tables FILE), or add a conditions column of 0 to run them unchecked"
                )
            } else {
                e
            }
        })?;
    let [rpm, speed, map, step, _angle, trapped, work, inducted, cylinder, firing_mean, conditions] =
        &columns[..]
    else {
        unreachable!("eleven columns asked for");
    };
    let rows = rpm.len();
    // the rows' blocks: a run of one speed and pressure
    let mut traces: Vec<CycleTraces> = Vec::new();
    let mut trapped_steps: Option<Vec<bool>> = None;
    let mut r = 0;
    while r < rows {
        let (w, p) = (speed[r], map[r]);
        let n = (r..rows)
            .take_while(|&i| speed[i] == w && map[i] == p)
            .count();
        let line = |i: usize| lines[i];
        if !((rpm[r] * std::f64::consts::PI / 30.0) / w - 1.0)
            .abs()
            .lt(&1e-9)
        {
            return Err(format!(
                "{shown}: line {}: rpm {} and speed_rad_s {w} disagree",
                line(r),
                rpm[r]
            ));
        }
        for k in 0..n {
            if step[r + k] != k as f64 {
                return Err(format!(
                    "{shown}: line {}: step {} where the block of {} rpm and {p} Pa has step {k}: each speed and pressure needs its steps from 0 in order",
                    line(r + k),
                    step[r + k],
                    rpm[r]
                ));
            }
            if trapped[r + k] != 0.0 && trapped[r + k] != 1.0 {
                return Err(format!(
                    "{shown}: line {}: trapped {} must be 0 or 1",
                    line(r + k),
                    trapped[r + k]
                ));
            }
            let c = conditions[r + k];
            if c != conditions[0]
                || !(c >= 0.0 && c <= LARGEST_CONDITIONS as f64 && c.fract() == 0.0)
            {
                return Err(format!(
                    "{shown}: line {}: conditions {c} must be a whole number from 0 to 2^53 − 1, the same in every row (line {} has {})",
                    line(r + k),
                    line(0),
                    conditions[0]
                ));
            }
            if firing_mean[r + k] != firing_mean[0]
                || !(firing_mean[0] == 0.0 || firing_mean[0] == 1.0)
            {
                return Err(format!(
                    "{shown}: line {}: firing_mean {} must be 0 or 1, the same in every row (line {} has {})",
                    line(r + k),
                    firing_mean[r + k],
                    line(0),
                    firing_mean[0]
                ));
            }
        }
        let flags: Vec<bool> = trapped[r..r + n].iter().map(|&t| t == 1.0).collect();
        match &trapped_steps {
            None => trapped_steps = Some(flags),
            Some(f) if *f != flags => {
                return Err(format!(
                    "{shown}: line {}: the block of {} rpm and {p} Pa is trapped over other steps than the first block: every block needs the same intake closing and exhaust opening",
                    line(r),
                    rpm[r]
                ));
            }
            Some(_) => {}
        }
        let block = |c: &[f64]| c[r..r + n].to_vec();
        match traces.last_mut() {
            Some(t) if t.speed == w => {
                t.pressures.push(p);
                t.work.push(block(work));
                t.inducted.push(block(inducted));
                t.cylinder_pressure.push(block(cylinder));
            }
            _ => traces.push(CycleTraces {
                speed: w,
                pressures: vec![p],
                work: vec![block(work)],
                inducted: vec![block(inducted)],
                cylinder_pressure: vec![block(cylinder)],
                closing_step: 0,
                opening_step: 0,
                index: if firing_mean[0] == 1.0 {
                    TracesIndex::FiringMean
                } else {
                    TracesIndex::Instantaneous
                },
            }),
        }
        r += n;
    }
    // the intake's closing and the exhaust's opening: where the trapped steps start and end
    let flags = trapped_steps.expect("a file with rows has a block");
    let n = flags.len();
    let edge = |to: bool| (0..n).find(|&k| flags[k] == to && flags[(k + n - 1) % n] != to);
    let (Some(closing_step), Some(opening_step)) = (edge(true), edge(false)) else {
        return Err(format!(
            "{shown}: trapped is {} at every step: the charge must be trapped from the intake's closing to the exhaust's opening",
            u8::from(flags[0])
        ));
    };
    for t in &mut traces {
        (t.closing_step, t.opening_step) = (closing_step, opening_step);
    }
    Ok(TracesFile {
        traces: SpeedTraces::new(traces).map_err(|e| format!("{shown}: {e}"))?,
        conditions: conditions[0] as u64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn traces() -> SpeedTraces {
        traces_indexed(TracesIndex::Instantaneous)
    }

    fn traces_indexed(index: TracesIndex) -> SpeedTraces {
        let at = |speed: f64, scale: f64| CycleTraces {
            speed,
            pressures: vec![4e4, 8e4],
            work: vec![
                vec![1.0, -2.5, 3.0, 0.1 * scale],
                vec![2.0, 6.0, -1e-3, scale],
            ],
            inducted: vec![vec![0.0, 1e-4, 2e-5, 0.0]; 2],
            cylinder_pressure: vec![vec![1e5, 2e5, 3e6, 4e5]; 2],
            closing_step: 2,
            opening_step: 3,
            index,
        };
        SpeedTraces::new(vec![at(200.0, 1.0), at(314.159, 3.0)]).unwrap()
    }

    #[test]
    fn a_file_written_reads_back_to_the_bit() {
        let dir = crate::scratch::ScratchDir::new("traces-read-back");
        let path = dir.join("t.csv");
        let mut out = Vec::new();
        // the largest digest the column holds, every bit of it set
        write(&mut out, &traces(), LARGEST_CONDITIONS).unwrap();
        std::fs::write(&path, &out).unwrap();
        assert_eq!(
            read(&path).unwrap(),
            TracesFile {
                traces: traces(),
                conditions: LARGEST_CONDITIONS
            }
        );
        // 2 speeds × 2 pressures × 4 steps and the header; the digest a whole number
        let text = String::from_utf8(out).unwrap();
        assert_eq!(text.lines().count(), 17);
        assert!(text
            .lines()
            .nth(1)
            .unwrap()
            .ends_with(",0,9007199254740991"));
        // what the reader leaves out or only checks: each step's start, k·720°/4 (0, 180,
        // 360, 540 in every block), and the rpm, 30·ω/π (1909.8593171027442 for 200 rad/s,
        // 2999.997466008405 for 314.159, in their shortest round-trip decimals)
        for (row, line) in text.lines().skip(1).enumerate() {
            let cells: Vec<&str> = line.split(',').collect();
            assert_eq!(cells[4], ["0", "180", "360", "540"][row % 4], "{line}");
            let rpm = if row < 8 {
                "1909.8593171027442"
            } else {
                "2999.997466008405"
            };
            assert_eq!(cells[0], rpm, "{line}");
        }
        // the whole engine's tables, indexed by the firing interval's mean, their conditions
        // unrecorded
        let whole = traces_indexed(TracesIndex::FiringMean);
        let mut out = Vec::new();
        write(&mut out, &whole, UNRECORDED).unwrap();
        std::fs::write(&path, &out).unwrap();
        assert_eq!(
            read(&path).unwrap(),
            TracesFile {
                traces: whole,
                conditions: UNRECORDED
            }
        );
        // a digest beyond 2^53 − 1 is not written (it would not read back exact)
        assert!(write(&mut Vec::new(), &traces(), LARGEST_CONDITIONS + 1).is_err());
    }

    /// The digest against the published FNV-1a test vectors (64 bits) folded by hand, and
    /// never the unrecorded 0.
    #[test]
    fn the_digest_is_fnv_1a_folded_to_53_bits() {
        for (text, fnv) in [
            ("", 0xcbf2_9ce4_8422_2325u64),
            ("a", 0xaf63_dc4c_8601_ec8c),
            ("foobar", 0x8594_4171_f739_67e8),
        ] {
            let folded = (fnv & LARGEST_CONDITIONS) ^ (fnv >> 53);
            assert_eq!(conditions_digest(text), folded, "{text:?}");
            assert!(conditions_digest(text) <= LARGEST_CONDITIONS);
        }
        assert_ne!(conditions_digest("a"), conditions_digest("b"));
    }

    #[test]
    fn a_broken_file_is_refused_in_one_line() {
        let dir = crate::scratch::ScratchDir::new("traces-refused");
        let mut out = Vec::new();
        write(&mut out, &traces(), 12345).unwrap();
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let edit = |line: usize, column: usize, value: &str| {
            let mut l = lines.clone();
            let mut fields: Vec<String> = l[line].split(',').map(String::from).collect();
            fields[column] = value.into();
            let joined = fields.join(",");
            l[line] = &joined;
            l.join("\n")
        };
        // the file as written before the conditions were recorded: their column taken off
        let ten: Vec<&str> = lines
            .iter()
            .map(|l| l.rsplit_once(',').unwrap().0)
            .collect();
        for (name, text, needle) in [
            ("step", edit(3, 3, "5"), "step 5"),
            ("trapped", edit(2, 5, "2"), "must be 0 or 1"),
            ("flags", edit(7, 5, "0"), "trapped over other steps"),
            ("rpm", edit(1, 0, "1000"), "disagree"),
            (
                "index",
                edit(6, 9, "1"),
                "line 7: firing_mean 1 must be 0 or 1, the same in every row (line 2 has 0)",
            ),
            (
                "index-value",
                edit(1, 9, "2"),
                "firing_mean 2 must be 0 or 1",
            ),
            (
                "conditions",
                edit(5, 10, "12346"),
                "line 6: conditions 12346 must be a whole number from 0 to 2^53 − 1, the same in every row (line 2 has 12345)",
            ),
            (
                "conditions-fraction",
                lines.join("\n").replace(",12345", ",0.5"),
                "conditions 0.5 must be a whole number",
            ),
            (
                "conditions-beyond",
                lines.join("\n").replace(",12345", ",9007199254740992"),
                "conditions 9007199254740992 must be a whole number from 0 to 2^53 − 1",
            ),
            (
                "conditions-negative",
                lines.join("\n").replace(",12345", ",-1"),
                "conditions -1 must be",
            ),
            ("nan", edit(4, 6, "nan"), "not a finite number"),
            ("missing", lines[..1].join("\n"), "no rows"),
            // a file of ten columns, written before the conditions were recorded
            (
                "ten-columns",
                ten.join("\n"),
                "line 1: the header has no conditions column (it has rpm, speed_rad_s, map_pa, step, cycle_angle_deg, trapped, work_j, inducted_kg, cylinder_pa, firing_mean): tables written before vengine recorded the conditions they were made under; make them again",
            ),
            // the line named is the file's, comments and blank lines counted
            (
                "commented",
                format!("# tables\n\n{}", edit(3, 3, "5")),
                "line 6: step 5",
            ),
            (
                "all-trapped",
                lines
                    .iter()
                    .enumerate()
                    .map(|(i, l)| {
                        if i == 0 {
                            l.to_string()
                        } else {
                            let mut f: Vec<&str> = l.split(',').collect();
                            f[5] = "1";
                            f.join(",")
                        }
                    })
                    .collect::<Vec<_>>()
                    .join("\n"),
                "at every step",
            ),
        ] {
            let path = dir.join(format!("{name}.csv"));
            std::fs::write(&path, text).unwrap();
            let e = read(&path).unwrap_err();
            assert!(e.contains(needle) && !e.contains('\n'), "{name}: {e}");
            assert!(e.starts_with(&path.display().to_string()), "{name}: {e}");
        }
        // the hint to make the tables again is for the ten columns of before the conditions
        // alone, found from the header itself: after a comment too, but not for a file that
        // lacks another column, nor for one without conditions but with other columns besides
        let hint = "tables written before vengine recorded the conditions";
        let drop_column = |k: usize| -> String {
            lines
                .iter()
                .map(|l| {
                    let mut f: Vec<&str> = l.split(',').collect();
                    f.remove(k);
                    f.join(",")
                })
                .collect::<Vec<_>>()
                .join("\n")
        };
        // (and the line named is the header's, comments and blank lines counted)
        for (name, text, hinted, line) in [
            (
                "ten-commented",
                format!("# old tables\n\n{}", ten.join("\n")),
                true,
                "line 3:",
            ),
            ("no-firing-mean", drop_column(9), false, "line 1:"),
            (
                "ten-and-more",
                ten.iter()
                    .map(|l| format!("{l},0"))
                    .collect::<Vec<_>>()
                    .join("\n")
                    .replacen("firing_mean,0", "firing_mean,extra", 1),
                false,
                "line 1:",
            ),
        ] {
            let path = dir.join(format!("{name}.csv"));
            std::fs::write(&path, text).unwrap();
            let e = read(&path).unwrap_err();
            assert_eq!(e.contains(hint), hinted, "{name}: {e}");
            assert!(e.contains("column") && e.contains(line), "{name}: {e}");
        }
    }
}
