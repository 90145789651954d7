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

    /// CSV, written by [`crate::io::csv_records`] (RFC 4180 quoting where needed).
    pub fn csv(&self) -> String {
        let header: Vec<&str> = self.header.iter().map(String::as_str).collect();
        // Writing text cells to memory cannot fail, and the cells are UTF-8.
        crate::io::csv_records("table", &header, &self.rows)
            .ok()
            .and_then(|bytes| String::from_utf8(bytes).ok())
            .unwrap_or_default()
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

    /// The hand-written CSV of earlier versions, kept here to show the shared writer gives the same bytes.
    fn hand_written_csv(t: &Table) -> String {
        let quote = |c: &String| {
            if c.contains([',', '"', '\n']) {
                format!("\"{}\"", c.replace('"', "\"\""))
            } else {
                c.clone()
            }
        };
        let line = |cells: &[String]| format!("{}\n", cells.iter().map(quote).collect::<Vec<_>>().join(","));
        let mut s = line(&t.header);
        for r in &t.rows {
            s.push_str(&line(r));
        }
        s
    }

    #[test]
    fn csv_bytes_are_those_of_the_hand_written_writer() {
        let mut t = Table::new(&["setting", "mean ± CI", "note"]);
        for cells in [
            ["a", "1.5", ""],
            ["b,c", "say \"hi\"", "two\nlines"],
            ["–", "12.3 %", "µ ä 東京"],
            [" spaced ", "'single'", "#hash"],
            ["", "", ""],
        ] {
            t.push(cells.iter().map(|c| c.to_string()).collect());
        }
        assert_eq!(t.csv(), hand_written_csv(&t));
        // A carriage return is now quoted too (RFC 4180), which the hand-written writer missed.
        let mut cr = Table::new(&["a"]);
        cr.push(vec!["x\ry".into()]);
        assert_eq!(cr.csv(), "a\n\"x\ry\"\n");
    }
}
