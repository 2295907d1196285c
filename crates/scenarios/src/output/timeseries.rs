//! CSV time series: streamed to `<path>.partial`, renamed to `<path>` by
//! [`TimeSeriesWriter::finish`].

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::{fmt_f64, OutputError};
use peristalsis_core::table::Table;

/// A CSV time series with a fixed header, one row of numbers per sample.
///
/// Rows are streamed to `<path>.partial`; [`finish`](Self::finish) flushes, fsyncs and renames it
/// to `<path>`. A writer dropped without `finish` (an interrupted run, an error) leaves the rows
/// written so far in `<path>.partial` for inspection and nothing new under `<path>`, so a reader
/// of `<path>` never sees a truncated series.
///
/// Numbers are written so that they parse back to the same `f64`; NaN and infinities as `nan`,
/// `inf`, `-inf`.
#[derive(Debug)]
pub struct TimeSeriesWriter {
    path: PathBuf,
    partial: PathBuf,
    out: BufWriter<File>,
    columns: usize,
    rows: usize,
    line: String,
}

impl TimeSeriesWriter {
    /// Creates `<path>.partial` (replacing a stale one) and writes the header.
    ///
    /// Errors if `columns` is empty, a name is empty or contains a comma, quote, or line break
    /// (names are written unquoted), or the file cannot be created.
    pub fn create<S: AsRef<str>>(path: impl AsRef<Path>, columns: &[S]) -> Result<Self, OutputError> {
        let path = path.as_ref().to_path_buf();
        if columns.is_empty() {
            return Err(OutputError::invalid(&path, "a time series needs at least one column"));
        }
        for (i, c) in columns.iter().enumerate() {
            let c = c.as_ref();
            if c.trim().is_empty() || c.contains([',', '"', '\n', '\r']) {
                return Err(OutputError::invalid(
                    &path,
                    format!("column {i} name {c:?} must be non-empty and contain no comma, quote or line break"),
                ));
            }
        }
        let partial = partial_path(&path)?;
        let file = File::create(&partial).map_err(|e| OutputError::io(&partial, "create", e))?;
        let mut out = BufWriter::new(file);
        let header = Table::new(columns.iter().map(|c| c.as_ref().trim())).to_csv();
        out.write_all(header.as_bytes()).map_err(|e| OutputError::io(&partial, "write", e))?;
        Ok(Self { path, partial, out, columns: columns.len(), rows: 0, line: String::new() })
    }

    /// Appends one row; errors (writing nothing) if its length differs from the header's.
    pub fn push_row(&mut self, values: &[f64]) -> Result<(), OutputError> {
        if values.len() != self.columns {
            return Err(OutputError::RowLength { path: self.path.clone(), row: self.rows, got: values.len(), expected: self.columns });
        }
        self.line.clear();
        for (i, &v) in values.iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            fmt_f64(&mut self.line, v);
        }
        self.line.push('\n');
        self.out.write_all(self.line.as_bytes()).map_err(|e| OutputError::io(&self.partial, "write", e))?;
        self.rows += 1;
        Ok(())
    }

    /// Number of rows pushed so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns of the header.
    pub fn columns(&self) -> usize {
        self.columns
    }

    /// The final path (where [`finish`](Self::finish) puts the file).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flushes, fsyncs and renames `<path>.partial` to `<path>`; returns `<path>`.
    pub fn finish(self) -> Result<PathBuf, OutputError> {
        let Self { path, partial, out, .. } = self;
        let file = out.into_inner().map_err(|e| OutputError::io(&partial, "flush", e.into_error()))?;
        file.sync_all().map_err(|e| OutputError::io(&partial, "sync", e))?;
        drop(file);
        fs::rename(&partial, &path).map_err(|e| OutputError::io(&path, "rename", e))?;
        // Best effort: makes the rename durable (not every platform can open a directory).
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            if let Ok(d) = File::open(dir) {
                let _ = d.sync_all();
            }
        }
        Ok(path)
    }
}

/// `<path>.partial` (the extension appended, not replaced).
fn partial_path(path: &Path) -> Result<PathBuf, OutputError> {
    let name = path.file_name().ok_or_else(|| OutputError::invalid(path, "the path has no file name"))?;
    let mut partial = name.to_os_string();
    partial.push(".partial");
    Ok(path.with_file_name(partial))
}

/// Reads a CSV of numbers with a header line, as written by [`TimeSeriesWriter`]: returns the
/// column names and the rows. Blank lines are skipped; `nan`, `inf`, `-inf` parse to the
/// non-finite values. Errors name the line of a non-number or a row whose length differs from the
/// header's.
pub fn read_csv(path: impl AsRef<Path>) -> Result<(Vec<String>, Vec<Vec<f64>>), OutputError> {
    let path = path.as_ref();
    let text = fs::read_to_string(path).map_err(|e| OutputError::io(path, "read", e))?;
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        return Err(OutputError::Parse { path: path.to_path_buf(), line: 1, reason: "no header line".into() });
    };
    let header: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
    let mut rows = Vec::new();
    for (i, line) in lines {
        let parse_err = |reason: String| OutputError::Parse { path: path.to_path_buf(), line: i + 1, reason };
        let row = line
            .split(',')
            .map(|f| f.trim().parse::<f64>().map_err(|_| parse_err(format!("{f:?} is not a number"))))
            .collect::<Result<Vec<f64>, _>>()?;
        if row.len() != header.len() {
            return Err(parse_err(format!("{} values but the header has {} columns", row.len(), header.len())));
        }
        rows.push(row);
    }
    Ok((header, rows))
}
