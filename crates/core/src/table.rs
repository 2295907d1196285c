//! One table type for every CSV file and Markdown table the workspace writes.
//!
//! CSV follows RFC 4180: a field holding a comma, a quote or a line break is quoted and its
//! quotes doubled; rows end in `\n`. Markdown escapes `|` in cells. Numbers are formatted by the
//! caller (so each column keeps the precision its meaning needs) and passed as strings.

use std::fmt::Write as _;

/// A table: a header and rows of already formatted cells.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// Rows; each has as many cells as the header (shorter rows are padded with empty cells).
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// An empty table with these column names.
    pub fn new<S: AsRef<str>>(header: impl IntoIterator<Item = S>) -> Self {
        Self { header: header.into_iter().map(|s| s.as_ref().to_string()).collect(), rows: Vec::new() }
    }

    /// Appends one row.
    pub fn push<S: Into<String>>(&mut self, row: impl IntoIterator<Item = S>) {
        self.rows.push(row.into_iter().map(Into::into).collect());
    }

    /// The table as CSV text (header line first).
    pub fn to_csv(&self) -> String {
        let mut s = String::new();
        for row in std::iter::once(&self.header).chain(&self.rows) {
            let cells: Vec<String> =
                (0..self.header.len().max(row.len())).map(|i| csv_field(row.get(i).map_or("", |c| c.as_str()))).collect();
            let _ = writeln!(s, "{}", cells.join(","));
        }
        s
    }

    /// The table as a GitHub-flavoured Markdown table.
    pub fn to_markdown(&self) -> String {
        let n = self.header.len();
        let line = |row: &[String]| {
            let cells: Vec<String> =
                (0..n).map(|i| row.get(i).map_or(String::new(), |c| c.replace('|', "\\|").replace('\n', " "))).collect();
            format!("| {} |\n", cells.join(" | "))
        };
        let mut s = line(&self.header);
        let _ = writeln!(s, "|{}", "---|".repeat(n));
        for row in &self.rows {
            s.push_str(&line(row));
        }
        s
    }
}

/// One CSV field: quoted (quotes doubled) if it holds a comma, a quote or a line break.
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes_and_markdown_escapes() {
        let mut t = Table::new(["name", "value"]);
        t.push(["a,b", "1"]);
        t.push(["say \"hi\"", "x|y"]);
        assert_eq!(t.to_csv(), "name,value\n\"a,b\",1\n\"say \"\"hi\"\"\",x|y\n");
        assert_eq!(t.to_markdown(), "| name | value |\n|---|---|\n| a,b | 1 |\n| say \"hi\" | x\\|y |\n");
    }
}
