//! The reduced engine's tables as a CSV file, for a real-time or powertrain model to read
//! (`vengine transient --traced-tables FILE` writes them; `--traced-from FILE` runs from them).
//!
//! One row per speed, manifold pressure and step of the cycle, in that order (speeds rising,
//! then pressures rising, then steps from 0):
//!
//! `rpm, speed_rad_s, map_pa, step, cycle_angle_deg, trapped, work_j, inducted_kg, cylinder_pa,
//! firing_mean`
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
//!   ([`TracesIndex::Instantaneous`]); the same in every row.
//!
//! Numbers are written in their shortest round-trip form, so a file read back gives the same
//! tables to the bit.

use std::io::{self, Write};
use std::path::Path;
use vengine_analytic::{CycleTraces, SpeedTraces, TracesIndex};

/// The file's columns, in order.
pub const COLUMNS: [&str; 10] = [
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
];

/// Writes `traces` as the file's CSV (header and rows) to `out`.
pub fn write(out: &mut dyn Write, traces: &SpeedTraces) -> io::Result<()> {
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
                    ],
                )?;
            }
        }
    }
    Ok(())
}

/// Reads a file [`write()`] wrote (or one laid out the same way) into the tables, checked as
/// [`SpeedTraces::new`] checks them. Errors name the file and what is wrong, in one line.
pub fn read(path: &Path) -> Result<SpeedTraces, String> {
    let shown = path.display();
    let (columns, lines) = crate::logs::read_csv_columns_with_lines(path, &COLUMNS)?;
    let [rpm, speed, map, step, _angle, trapped, work, inducted, cylinder, firing_mean] =
        &columns[..]
    else {
        unreachable!("ten columns asked for");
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
    SpeedTraces::new(traces).map_err(|e| format!("{shown}: {e}"))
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
        let dir = std::env::temp_dir().join(format!("vengine-traces-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.csv");
        let mut out = Vec::new();
        write(&mut out, &traces()).unwrap();
        std::fs::write(&path, &out).unwrap();
        assert_eq!(read(&path).unwrap(), traces());
        // 2 speeds × 2 pressures × 4 steps and the header
        assert_eq!(String::from_utf8(out).unwrap().lines().count(), 17);
        // the whole engine's tables, indexed by the firing interval's mean
        let whole = traces_indexed(TracesIndex::FiringMean);
        let mut out = Vec::new();
        write(&mut out, &whole).unwrap();
        std::fs::write(&path, &out).unwrap();
        assert_eq!(read(&path).unwrap(), whole);
    }

    #[test]
    fn a_broken_file_is_refused_in_one_line() {
        let dir = std::env::temp_dir().join(format!("vengine-traces-bad-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut out = Vec::new();
        write(&mut out, &traces()).unwrap();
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
            ("nan", edit(4, 6, "nan"), "not a finite number"),
            ("missing", lines[..1].join("\n"), "no rows"),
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
    }
}
