//! A table rendered to Markdown and CSV.

/// A table: a header and rows of cells, all text.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Table {
    /// Column titles.
    pub header: Vec<String>,
    /// Rows, each as long as the header.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column titles.
    pub fn new(header: &[&str]) -> Self {
        Table { header: header.iter().map(|s| s.to_string()).collect(), rows: Vec::new() }
    }

    /// Appends a row.
    ///
    /// # Panics
    /// A row of another length than the header (a bug in the caller).
    pub fn push(&mut self, row: Vec<String>) {
        assert_eq!(row.len(), self.header.len(), "table row length");
        self.rows.push(row);
    }

    /// GitHub-flavoured Markdown (`|` in cells escaped).
    pub fn markdown(&self) -> String {
        let line = |cells: &[String]| {
            format!("| {} |\n", cells.iter().map(|c| c.replace('|', "\\|")).collect::<Vec<_>>().join(" | "))
        };
        let mut s = line(&self.header);
        s.push_str(&format!("|{}\n", "---|".repeat(self.header.len())));
        for r in &self.rows {
            s.push_str(&line(r));
        }
        s
    }

    /// CSV (RFC 4180 quoting where needed).
    pub fn csv(&self) -> String {
        let quote = |c: &String| {
            if c.contains([',', '"', '\n']) {
                format!("\"{}\"", c.replace('"', "\"\""))
            } else {
                c.clone()
            }
        };
        let line = |cells: &[String]| format!("{}\n", cells.iter().map(quote).collect::<Vec<_>>().join(","));
        let mut s = line(&self.header);
        for r in &self.rows {
            s.push_str(&line(r));
        }
        s
    }
}

/// A number with `digits` decimals, or `–` when absent.
pub fn num(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(|| "–".to_string(), |v| format!("{v:.digits$}"))
}

/// A number with 6 decimals for CSV, or an empty cell when absent.
pub fn cell(x: Option<f64>) -> String {
    x.map_or_else(String::new, |v| format!("{v:.6}"))
}

/// A share as a percentage with one decimal, or `–`.
pub fn pct(x: Option<f64>) -> String {
    x.map_or_else(|| "–".to_string(), |v| format!("{:.1} %", 100.0 * v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_and_csv() {
        let mut t = Table::new(&["a", "b"]);
        t.push(vec!["1|2".into(), "x,\"y\"".into()]);
        assert_eq!(t.markdown(), "| a | b |\n|---|---|\n| 1\\|2 | x,\"y\" |\n");
        assert_eq!(t.csv(), "a,b\n1|2,\"x,\"\"y\"\"\"\n");
        assert_eq!((num(Some(1.234), 2), num(None, 1), pct(Some(0.5))), ("1.23".into(), "–".into(), "50.0 %".into()));
    }
}
