//! Versioned JSON files, written atomically.
//!
//! Every file this workspace's learning crates write is an envelope
//! `{"format": "<tag>", "version": <n>, "data": ...}`: the reader checks the tag and the
//! version before it interprets the data, so a checkpoint given where a network is expected,
//! or a file from a future version, fails with an error that says so and names the file.
//!
//! Files are written by the workspace's one atomic writer ([`peristalsis_core::io`]): a
//! temporary file in the destination's directory, renamed over the destination, so a reader
//! (or a crash) never sees a half-written file.

use crate::error::FileError;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::Path;

#[derive(Serialize)]
struct EnvelopeOut<'a, T> {
    format: &'a str,
    version: u32,
    data: &'a T,
}

#[derive(Deserialize)]
struct Header {
    format: String,
    version: u32,
}

#[derive(Deserialize)]
struct EnvelopeIn<T> {
    data: T,
}

/// Writes `bytes` to `path` atomically ([`peristalsis_core::io::write_atomic`]: a temporary
/// file in the same directory, flushed to disk, then renamed over `path`).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    peristalsis_core::io::write_atomic(path, bytes).map_err(|source| FileError::Io { path: path.to_path_buf(), source })
}

/// Serialises `data` in a `{format, version, data}` envelope and writes it atomically.
pub fn write_versioned_json<T: Serialize>(path: &Path, format: &str, version: u32, data: &T) -> Result<(), FileError> {
    let bytes = serde_json::to_vec(&EnvelopeOut { format, version, data })
        .map_err(|e| FileError::Corrupt { path: path.to_path_buf(), reason: format!("cannot serialise: {e}") })?;
    write_atomic(path, &bytes)
}

/// Reads a file written by [`write_versioned_json`], checking its format tag and version.
pub fn read_versioned_json<T: DeserializeOwned>(path: &Path, format: &str, version: u32) -> Result<T, FileError> {
    let bytes = std::fs::read(path).map_err(|source| FileError::Io { path: path.to_path_buf(), source })?;
    let corrupt = |e: serde_json::Error| FileError::Corrupt { path: path.to_path_buf(), reason: e.to_string() };
    let header: Header = serde_json::from_slice(&bytes).map_err(corrupt)?;
    if header.format != format {
        return Err(FileError::WrongFormat { path: path.to_path_buf(), expected: format.to_owned(), found: header.format });
    }
    if header.version != version {
        return Err(FileError::UnsupportedVersion {
            path: path.to_path_buf(),
            format: header.format,
            expected: version,
            found: header.version,
        });
    }
    let envelope: EnvelopeIn<T> = serde_json::from_slice(&bytes).map_err(corrupt)?;
    Ok(envelope.data)
}
