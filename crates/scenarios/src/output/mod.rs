//! Output writers: CSV time series, charts (PNG + SVG), particle snapshots (VTK `.vtp` with a
//! `.pvd` collection, LAMMPS dump).
//!
//! Every file is written atomically by the workspace's one writer, [`peristalsis_core::io`]
//! (a temporary name in the target's directory, flushed to disk, then renamed over the target),
//! so an interrupted run leaves either the previous file or the complete new one under the final
//! name, never a truncated one. Time series stream to `<path>.partial` and are renamed when
//! finished ([`TimeSeriesWriter`]).
//!
//! ```
//! use peristalsis_scenarios::output::{read_csv, TimeSeriesWriter};
//! # fn main() -> Result<(), peristalsis_scenarios::output::OutputError> {
//! let dir = std::env::temp_dir().join(format!("peristalsis-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let path = dir.join("series.csv");
//! let mut w = TimeSeriesWriter::create(&path, &["t", "v_wave"])?;
//! w.push_row(&[0.0, 1.5e-3])?;
//! w.push_row(&[0.1, f64::NAN])?;
//! w.finish()?;
//! let (header, rows) = read_csv(&path)?;
//! assert_eq!(header, ["t", "v_wave"]);
//! assert_eq!(rows[0], [0.0, 1.5e-3]);
//! assert!(rows[1][1].is_nan());
//! # std::fs::remove_dir_all(&dir).unwrap();
//! # Ok(())
//! # }
//! ```

use std::io;
use std::path::{Path, PathBuf};

pub mod lammps;
pub mod plot;
mod timeseries;
pub mod vtk;

pub use lammps::write_lammps_dump;
pub use plot::{line_chart, multi_panel, Chart, ReferenceLine, Series, SeriesStyle};
pub use timeseries::{read_csv, TimeSeriesWriter};
pub use vtk::{write_pvd, write_vtp};

/// What went wrong while writing or reading an output file; every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// An operating-system call on the file failed.
    #[error("{op} {}: {source}", path.display())]
    Io {
        /// The file (or its temporary sibling) the operation was on.
        path: PathBuf,
        /// What was being done: "create", "write", "rename", ...
        op: &'static str,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
    /// A file being read back is malformed.
    #[error("{}: line {line}: {reason}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What was wrong.
        reason: String,
    },
    /// A row pushed to a [`TimeSeriesWriter`] has the wrong number of values.
    #[error("{}: row {row} has {got} values but the header has {expected} columns", path.display())]
    RowLength {
        /// The final path of the series.
        path: PathBuf,
        /// 0-based index of the offending row.
        row: usize,
        /// Values given.
        got: usize,
        /// Columns in the header.
        expected: usize,
    },
    /// The data to write is unusable (bad column name, inconsistent snapshot, bad axis range, ...).
    #[error("{}: {reason}", path.display())]
    Invalid {
        /// The file that was to be written.
        path: PathBuf,
        /// What was wrong, naming the field and the limit.
        reason: String,
    },
    /// The plotting library failed while drawing.
    #[error("{}: drawing failed: {reason}", path.display())]
    Plot {
        /// The image being drawn.
        path: PathBuf,
        /// The plotting library's message.
        reason: String,
    },
}

impl OutputError {
    pub(crate) fn io(path: &Path, op: &'static str, source: io::Error) -> Self {
        Self::Io { path: path.to_path_buf(), op, source }
    }

    pub(crate) fn invalid(path: &Path, reason: impl Into<String>) -> Self {
        Self::Invalid { path: path.to_path_buf(), reason: reason.into() }
    }
}

/// Writes `bytes` to `path` atomically ([`peristalsis_core::io::write_atomic`]: a temporary
/// sibling, fsync, rename over `path`; on failure `path` is untouched). The directory must
/// exist. The error names the file.
pub fn write_atomic(path: impl AsRef<Path>, bytes: &[u8]) -> Result<(), OutputError> {
    let path = path.as_ref();
    peristalsis_core::io::write_atomic(path, bytes).map_err(|e| OutputError::io(path, "write", e))
}

/// Formats a number so that parsing it gives the same `f64` back (Rust's shortest round-trip
/// formatting), in plain notation for moderate magnitudes and exponent notation otherwise;
/// non-finite values as `nan`, `inf`, `-inf`.
pub(crate) fn fmt_f64(out: &mut String, x: f64) {
    use std::fmt::Write as _;
    if x.is_nan() {
        out.push_str("nan");
    } else if x.is_infinite() {
        out.push_str(if x > 0.0 { "inf" } else { "-inf" });
    } else if x == 0.0 || (1e-4..1e15).contains(&x.abs()) {
        let _ = write!(out, "{x}");
    } else {
        let _ = write!(out, "{x:e}");
    }
}
