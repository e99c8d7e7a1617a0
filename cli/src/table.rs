//! A compact aligned text table for the human-readable output.

/// Rows of cells printed with columns padded to their widest cell. The first row is the header
/// when `header` is set (it is underlined).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TextTable {
    rows: Vec<Vec<String>>,
    header: bool,
    right: Vec<bool>,
}

impl TextTable {
    /// A table whose first row is a header.
    pub fn with_header<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Self {
        let row: Vec<String> = header.into_iter().map(Into::into).collect();
        Self { right: vec![false; row.len()], rows: vec![row], header: true }
    }

    /// A table without a header (e.g. label/value pairs).
    pub fn plain() -> Self {
        Self::default()
    }

    /// Right-aligns column `i` (numbers).
    pub fn align_right(mut self, i: usize) -> Self {
        if self.right.len() <= i {
            self.right.resize(i + 1, false);
        }
        self.right[i] = true;
        self
    }

    /// Appends a row.
    pub fn row<S: Into<String>>(&mut self, cells: impl IntoIterator<Item = S>) -> &mut Self {
        self.rows.push(cells.into_iter().map(Into::into).collect());
        self
    }

    /// The table as text, each line indented by `indent` spaces and ending in a newline.
    pub fn render(&self, indent: usize) -> String {
        let ncol = self.rows.iter().map(Vec::len).max().unwrap_or(0);
        let mut width = vec![0; ncol];
        for r in &self.rows {
            for (i, c) in r.iter().enumerate() {
                width[i] = width[i].max(c.chars().count());
            }
        }
        let pad = " ".repeat(indent);
        let mut out = String::new();
        for (k, r) in self.rows.iter().enumerate() {
            let mut line = pad.clone();
            for (i, c) in r.iter().enumerate() {
                let fill = " ".repeat(width[i] - c.chars().count());
                if self.right.get(i).copied().unwrap_or(false) {
                    line.push_str(&fill);
                    line.push_str(c);
                } else {
                    line.push_str(c);
                    if i + 1 < r.len() {
                        line.push_str(&fill);
                    }
                }
                if i + 1 < r.len() {
                    line.push_str("  ");
                }
            }
            out.push_str(line.trim_end());
            out.push('\n');
            if k == 0 && self.header {
                let total: usize = width.iter().sum::<usize>() + 2 * ncol.saturating_sub(1);
                out.push_str(&pad);
                out.push_str(&"-".repeat(total));
                out.push('\n');
            }
        }
        out
    }
}

/// `v` with at most `decimals` decimals and no trailing zeros (`2.5`, `0.15`, `3`).
pub fn num(v: f64, decimals: usize) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { &s };
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_alignment() {
        assert_eq!(
            (num(2.5, 4), num(3.0, 4), num(-0.00001, 3), num(0.15, 4)),
            ("2.5".into(), "3".into(), "0".into(), "0.15".into())
        );
        let mut t = TextTable::with_header(["a", "bb"]).align_right(1);
        t.row(["xyz", "1"]);
        assert_eq!(t.render(1), " a    bb\n -------\n xyz   1\n");
    }
}
