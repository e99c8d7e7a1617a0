//! The compatibility package (`dist/compatibility/`) as the rust-fmi importer test replays it: the
//! reference result `BipedWalker_ref.csv` (the native core's), its settings `BipedWalker_ref.opt`
//! and the input `BipedWalker_in.csv`, read as plain text so the test depends on nothing of the
//! project but the packaged files.

#![forbid(unsafe_code)]

use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The repository's root directory.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Whether a missing artefact fails the tests (`BIPED_REQUIRE_ARTEFACTS=1`, as scripts/test.sh
/// sets it, and as tests/python reads it) instead of skipping them.
pub fn artefacts_required() -> bool {
    std::env::var_os("BIPED_REQUIRE_ARTEFACTS").is_some_and(|v| v == "1")
}

/// The packaged file at `relative` (to the repository root), or `None` when it has not been
/// built: then the test is skipped, and says so on stderr; with `BIPED_REQUIRE_ARTEFACTS=1` a
/// missing file fails the test instead.
pub fn artefact(relative: &str) -> Option<PathBuf> {
    let path = root().join(relative);
    if path.is_file() {
        return Some(path);
    }
    let missing = format!("{} is missing: build it with `cargo xtask fmu`", path.display());
    assert!(!artefacts_required(), "{missing} (BIPED_REQUIRE_ARTEFACTS=1: a missing artefact is a failure)");
    // Written to the process's stderr, not with eprintln!, which the test harness captures and
    // shows only for failing tests: the skip must be visible in a passing run.
    let _ = writeln!(std::io::stderr(), "SKIPPED (the harness reports it as ok): {missing}");
    None
}

/// A CSV of numbers under a header row of quoted names: the names and the rows.
pub fn parse_csv(text: &str) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let mut lines = text.lines();
    let header = lines.next().ok_or("an empty CSV file")?;
    let names = header.split(',').map(|s| s.trim().trim_matches('"').to_owned()).collect::<Vec<_>>();
    let rows = lines
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            let row = l
                .split(',')
                .map(|v| v.trim().parse::<f64>().map_err(|e| format!("row {}: `{v}`: {e}", i + 1)))
                .collect::<Result<Vec<_>, _>>()?;
            if row.len() == names.len() {
                Ok(row)
            } else {
                Err(format!("row {} has {} values for {} columns", i + 1, row.len(), names.len()))
            }
        })
        .collect::<Result<_, _>>()?;
    Ok((names, rows))
}

/// The reference run's start, stop and communication step, s (`StartTime`, `StopTime`,
/// `StepSize` of a `_ref.opt` file).
pub fn parse_settings(text: &str) -> Result<(f64, f64, f64), String> {
    let get = |key: &str| -> Result<f64, String> {
        let value = text
            .lines()
            .find_map(|l| l.strip_prefix(key).and_then(|r| r.trim_start().strip_prefix(',')))
            .ok_or_else(|| format!("{key} is missing"))?;
        value.trim().parse().map_err(|e| format!("{key}: `{}`: {e}", value.trim()))
    };
    Ok((get("StartTime")?, get("StopTime")?, get("StepSize")?))
}

/// The compatibility package: the reference columns (without `time`) and rows (with it), the
/// input's name and its (time s, value) rows, and the settings (start, stop, step; s).
pub struct Compatibility {
    /// Names of the reference result's columns after `time`.
    pub columns: Vec<String>,
    /// Rows of the reference result: time, s, then one value per column.
    pub reference: Vec<Vec<f64>>,
    /// Name of the input variable (`step_down_height`).
    pub input_name: String,
    /// The input's rows: (time s, value in the variable's unit).
    pub input: Vec<(f64, f64)>,
    /// Start, stop and communication step of the reference run, s.
    pub settings: (f64, f64, f64),
}

impl Compatibility {
    /// Reads the package from `dir`.
    pub fn read(dir: &Path) -> Result<Self, String> {
        let text = |name: &str| {
            std::fs::read_to_string(dir.join(name)).map_err(|e| format!("{}: {e}", dir.join(name).display()))
        };
        let (mut columns, reference) = parse_csv(&text("BipedWalker_ref.csv")?)?;
        let (input_columns, input_rows) = parse_csv(&text("BipedWalker_in.csv")?)?;
        if columns.first().map(String::as_str) != Some("time") || input_columns.len() != 2 {
            return Err("the reference and the input start with a `time` column; the input has one more".into());
        }
        columns.remove(0);
        Ok(Self {
            columns,
            reference,
            input_name: input_columns[1].clone(),
            input: input_rows.iter().map(|r| (r[0], r[1])).collect(),
            settings: parse_settings(&text("BipedWalker_ref.opt")?)?,
        })
    }

    /// The input's value for the step from `t`, s: the value of the last row at or before `t`, so
    /// a step in the input at `t` takes effect from `t` (0 before the first row).
    pub fn input_at(&self, t: f64) -> f64 {
        self.input.iter().rev().find(|(ti, _)| *ti <= t).map_or(0.0, |(_, v)| *v)
    }

    /// Communication points t_n = start + n·h up to stop, s, as the reference was made.
    pub fn points(&self) -> Vec<f64> {
        let (start, stop, h) = self.settings;
        let n = ((stop - start) / h).round() as usize;
        (0..=n).map(|k| start + k as f64 * h).collect()
    }

    /// Checks that `rows` (time s, then the columns) equal the reference bit for bit; the error
    /// names the host, the first column and time that differ.
    pub fn check(&self, host: &str, rows: &[Vec<f64>]) -> Result<(), String> {
        if rows.len() != self.reference.len() {
            return Err(format!(
                "{host}: {} communication points, the reference has {}",
                rows.len(),
                self.reference.len()
            ));
        }
        let names = std::iter::once("time").chain(self.columns.iter().map(String::as_str));
        for (mine, theirs) in rows.iter().zip(&self.reference) {
            if mine.len() != theirs.len() {
                return Err(format!(
                    "{host}: {} values at t = {:?}, the reference has {}",
                    mine.len(),
                    theirs[0],
                    theirs.len()
                ));
            }
            for ((name, a), b) in names.clone().zip(mine).zip(theirs) {
                if a.to_bits() != b.to_bits() {
                    return Err(format!("{host}: {name} at t = {:?} is {a:?}, the reference {b:?}", theirs[0]));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn package() -> Compatibility {
        let (columns, reference) = parse_csv("\"time\",\"x\"\n0.0,1.0\n0.5,2.0\n").unwrap();
        let (_, input) = parse_csv("\"time\",\"u\"\n0.0,0.0\n0.5,0.0\n0.5,3.0\n1.0,3.0\n").unwrap();
        Compatibility {
            columns: columns[1..].to_vec(),
            reference,
            input_name: "u".into(),
            input: input.iter().map(|r| (r[0], r[1])).collect(),
            settings: parse_settings("StartTime, 0.0\nStopTime, 1.0\nStepSize, 0.25\nRelTol, 1e-9\n").unwrap(),
        }
    }

    #[test]
    fn a_step_in_the_input_takes_effect_at_its_time() {
        let p = package();
        assert_eq!([p.input_at(0.25), p.input_at(0.5), p.input_at(0.75)], [0.0, 3.0, 3.0]);
        assert_eq!(p.points(), [0.0, 0.25, 0.5, 0.75, 1.0]);
    }

    #[test]
    fn check_names_the_first_difference_down_to_the_last_bit() {
        let p = package();
        assert_eq!(p.check("host", &[vec![0.0, 1.0], vec![0.5, 2.0]]), Ok(()));
        let off = vec![vec![0.0, 1.0], vec![0.5, f64::from_bits(2.0f64.to_bits() + 1)]];
        assert_eq!(p.check("host", &off), Err("host: x at t = 0.5 is 2.0000000000000004, the reference 2.0".into()));
        assert!(p.check("host", &[vec![0.0, 1.0]]).unwrap_err().contains("1 communication points"));
    }

    #[test]
    fn malformed_files_are_errors_that_say_where() {
        assert_eq!(parse_csv("\"time\",\"x\"\n0.0\n").unwrap_err(), "row 1 has 1 values for 2 columns");
        assert!(parse_csv("\"time\"\nzero\n").unwrap_err().starts_with("row 1: `zero`"));
        assert_eq!(parse_settings("StartTime, 0\nStepSize, 1\n").unwrap_err(), "StopTime is missing");
    }
}
