//! A small CSV writer (RFC 4180 quoting) for figure data and sweep results.
//!
//! Numbers are written with Rust's shortest round-trip formatting (scientific notation for very
//! small or large magnitudes), so a CSV is a deterministic function of the values (identical
//! bytes for identical results); non-finite values are written as `NaN`, `inf`, `-inf`, which
//! pandas, numpy and R read.
//!
//! ```
//! use biped_cli::csv::CsvTable;
//! let mut t = CsvTable::new(["kp", "kd", "stable"]);
//! t.row([3.0.into(), 0.3.into(), true.into()]);
//! t.row([2.5e-17.into(), f64::NAN.into(), false.into()]);
//! assert_eq!(t.to_csv_string(), "kp,kd,stable\n3.0,0.3,true\n2.5e-17,NaN,false\n");
//! ```

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One value of a CSV row.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A floating-point number.
    Float(f64),
    /// An integer.
    Int(i64),
    /// A boolean (`true`/`false`).
    Bool(bool),
    /// Text (quoted when needed).
    Text(String),
    /// An empty field.
    Empty,
}

impl From<f64> for Cell {
    fn from(v: f64) -> Self {
        Self::Float(v)
    }
}
impl From<u32> for Cell {
    fn from(v: u32) -> Self {
        Self::Int(i64::from(v))
    }
}
impl From<i64> for Cell {
    fn from(v: i64) -> Self {
        Self::Int(v)
    }
}
impl From<usize> for Cell {
    fn from(v: usize) -> Self {
        Self::Int(i64::try_from(v).unwrap_or(i64::MAX))
    }
}
impl From<bool> for Cell {
    fn from(v: bool) -> Self {
        Self::Bool(v)
    }
}
impl From<&str> for Cell {
    fn from(v: &str) -> Self {
        Self::Text(v.to_string())
    }
}
impl From<String> for Cell {
    fn from(v: String) -> Self {
        Self::Text(v)
    }
}
impl<T: Into<Cell>> From<Option<T>> for Cell {
    fn from(v: Option<T>) -> Self {
        v.map_or(Self::Empty, Into::into)
    }
}

/// A CSV table built in memory: a header and rows of the same width.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CsvTable {
    columns: usize,
    text: String,
}

impl CsvTable {
    /// A table with the given column names.
    pub fn new<S: AsRef<str>>(header: impl IntoIterator<Item = S>) -> Self {
        let mut t = Self { columns: 0, text: String::new() };
        let cells: Vec<Cell> = header.into_iter().map(|s| Cell::Text(s.as_ref().to_string())).collect();
        t.columns = cells.len();
        t.push(&cells);
        t
    }

    /// Appends a row; it must have as many cells as the header (checked in debug builds).
    pub fn row(&mut self, cells: impl IntoIterator<Item = Cell>) -> &mut Self {
        let cells: Vec<Cell> = cells.into_iter().collect();
        debug_assert_eq!(cells.len(), self.columns, "CSV row width differs from the header");
        self.push(&cells);
        self
    }

    fn push(&mut self, cells: &[Cell]) {
        for (i, c) in cells.iter().enumerate() {
            if i > 0 {
                self.text.push(',');
            }
            write_cell(&mut self.text, c);
        }
        self.text.push('\n');
    }

    /// The CSV text.
    pub fn to_csv_string(&self) -> String {
        self.text.clone()
    }

    /// Writes the table to `path` (creating its directory).
    pub fn write(&self, path: &Path) -> std::io::Result<PathBuf> {
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)?;
        }
        std::fs::write(path, &self.text)?;
        Ok(path.to_path_buf())
    }
}

/// Formats a float as in the CSV (shortest round-trip, e.g. `3.0`, `0.1`, `2.5e-17`; `NaN`,
/// `inf`, `-inf`).
pub fn format_float(v: f64) -> String {
    if v.is_nan() {
        "NaN".to_string()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.to_string()
    } else {
        // Debug is Display with scientific notation outside 1e-5..1e16.
        format!("{v:?}")
    }
}

fn write_cell(out: &mut String, c: &Cell) {
    match c {
        Cell::Float(v) => out.push_str(&format_float(*v)),
        Cell::Int(v) => {
            let _ = write!(out, "{v}");
        }
        Cell::Bool(v) => out.push_str(if *v { "true" } else { "false" }),
        Cell::Text(s) if s.contains([',', '"', '\n', '\r']) => {
            out.push('"');
            out.push_str(&s.replace('"', "\"\""));
            out.push('"');
        }
        Cell::Text(s) => out.push_str(s),
        Cell::Empty => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoting_and_special_values() {
        let mut t = CsvTable::new(["a", "b,c"]);
        t.row([f64::NAN.into(), "say \"hi\"".into()]);
        t.row([Cell::Empty, None::<f64>.into()]);
        assert_eq!(t.to_csv_string(), "a,\"b,c\"\nNaN,\"say \"\"hi\"\"\"\n,\n");
    }
}
