//! Rust errors as Python exceptions, and the guard that keeps a panic from reaching Python.
//!
//! * an I/O failure anywhere in the error's source chain: `OSError` (`FileNotFoundError`,
//!   `PermissionError` for those kinds), with the whole message, which names the file;
//! * bad input (a field out of its range, an unknown field or preset, a corrupt file):
//!   `ValueError` carrying the Rust message (the field, its value and its valid range);
//! * a failure of the computation itself (the physics stopped while settling): `RuntimeError`;
//! * a panic: caught before it unwinds into Python ([`guarded`]) and raised as `RuntimeError`.

use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyPermissionError, PyRuntimeError, PyValueError};
use pyo3::PyErr;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// What kind of failure an error is, when no I/O error is behind it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// The caller's input: `ValueError`.
    Input,
    /// The computation: `RuntimeError`.
    Runtime,
}

/// The error's full message: itself and every source not already part of it.
fn message(error: &(dyn std::error::Error + 'static)) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        let part = cause.to_string();
        if !text.contains(&part) {
            text.push_str(": ");
            text.push_str(&part);
        }
        source = cause.source();
    }
    text
}

/// The I/O error in `error`'s source chain, if any.
fn io_cause<'a>(error: &'a (dyn std::error::Error + 'static)) -> Option<&'a std::io::Error> {
    let mut current = Some(error);
    while let Some(e) = current {
        if let Some(io) = e.downcast_ref::<std::io::Error>() {
            return Some(io);
        }
        current = e.source();
    }
    None
}

/// The Python exception for a Rust error (module docs).
pub fn to_py(error: &(dyn std::error::Error + 'static), kind: Kind) -> PyErr {
    let text = message(error);
    match io_cause(error).map(std::io::Error::kind) {
        Some(std::io::ErrorKind::NotFound) => PyFileNotFoundError::new_err(text),
        Some(std::io::ErrorKind::PermissionDenied) => PyPermissionError::new_err(text),
        Some(_) => PyOSError::new_err(text),
        None => match kind {
            Kind::Input => PyValueError::new_err(text),
            Kind::Runtime => PyRuntimeError::new_err(text),
        },
    }
}

/// [`to_py`] for an `anyhow` error (the studies crate's set-up functions).
pub fn anyhow_to_py(error: &anyhow::Error, kind: Kind) -> PyErr {
    let root: &(dyn std::error::Error + 'static) = error.as_ref();
    // anyhow's own chain walks context layers that `source()` of the root may not show.
    if let Some(io) = error.chain().find_map(|e| e.downcast_ref::<std::io::Error>()) {
        let text = format!("{error:#}");
        return match io.kind() {
            std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(text),
            std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(text),
            _ => PyOSError::new_err(text),
        };
    }
    to_py(root, kind)
}

/// A `ValueError` with `text`.
pub fn value_error(text: impl Into<String>) -> PyErr {
    PyValueError::new_err(text.into())
}

/// Runs `f`, turning a panic into a `RuntimeError` naming what was being done, so no panic
/// unwinds into the interpreter.
pub fn guarded<T>(what: &str, f: impl FnOnce() -> Result<T, PyErr>) -> Result<T, PyErr> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(payload) => {
            let reason = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            Err(PyRuntimeError::new_err(format!("internal error in {what}: {reason} (please report it)")))
        }
    }
}
