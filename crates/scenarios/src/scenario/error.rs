//! [`ScenarioError`] and the field checks that produce it.

use super::{AUTO_TIME_STEP_FRACTION, AUTO_TIME_STEP_MAX};
use peristalsis_coupling::{CouplingError, StepError};
use std::fmt;
use std::path::PathBuf;

/// Why a scenario could not be read, checked, written or built.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// A field is out of its valid range.
    #[error("invalid {field} = {value}{}: valid range {range}", unit_suffix(.unit))]
    Invalid {
        /// Dotted path of the field, e.g. `liquid.viscosity`.
        field: String,
        /// The offending value as written.
        value: String,
        /// Its unit (empty for dimensionless values, flags and names).
        unit: &'static str,
        /// The valid range, with its unit.
        range: String,
    },
    /// A fixed time step past the binding stability limit of the built world (docs/model.md §6).
    #[error(
        "invalid time_step = {time_step} s: past the {binding} stability limit {limit:.4e} s of the built world \
         (valid range (0, {limit:.4e}] s; \"auto\" takes {AUTO_TIME_STEP_FRACTION} × the limit, at most {AUTO_TIME_STEP_MAX} s)"
    )]
    UnstableTimeStep {
        /// Requested time step, s.
        time_step: f64,
        /// Which limit binds (`"CFL"`, `"viscous"`, `"body force"`, `"spring"`, `"contact"`).
        binding: &'static str,
        /// Its value, s.
        limit: f64,
    },
    /// Not valid TOML, or not a scenario (the toml crate's message names the key, line and
    /// column; unknown fields and unknown variants come through here).
    #[error("{0}")]
    Parse(#[from] toml::de::Error),
    /// The scenario could not be written as TOML.
    #[error("cannot write the scenario as TOML: {0}")]
    Serialize(#[from] toml::ser::Error),
    /// A file could not be read or written.
    #[error("{}: {source}", .file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// An error in a scenario file (parse or validation), with the file's name.
    #[error("scenario file {}: {source}", .file.display())]
    File {
        /// The file.
        file: PathBuf,
        /// What was wrong in it.
        source: Box<ScenarioError>,
    },
    /// An `extends` that names no base, or a chain that comes back to a file of it.
    #[error("{origin}: extends = {base:?}: {problem} (chain: {})", .chain.join(" → "))]
    Extends {
        /// The file (or preset) whose `extends` it is.
        origin: String,
        /// The value of its `extends`.
        base: String,
        /// The files (and presets) from the first to the one that failed.
        chain: Vec<String>,
        /// What is wrong.
        problem: String,
    },
    /// The coupled world refused the parameters (the scenario's own checks should catch
    /// every such case first).
    #[error("cannot build the world: {0}")]
    Build(#[from] CouplingError),
    /// The settling phase stopped (see [`Scenario::build_settled`]).
    #[error("settling failed: {0}")]
    Settle(#[from] StepError),
}

fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

impl ScenarioError {
    /// The dotted path of the offending field, where the error is about one field.
    pub fn field(&self) -> Option<&str> {
        match self {
            ScenarioError::Invalid { field, .. } => Some(field),
            ScenarioError::UnstableTimeStep { .. } => Some("time_step"),
            ScenarioError::File { source, .. } => source.field(),
            ScenarioError::Extends { .. } => Some("extends"),
            _ => None,
        }
    }
}

pub(super) fn invalid(field: &str, value: impl fmt::Display, unit: &'static str, range: &str) -> ScenarioError {
    ScenarioError::Invalid { field: field.to_string(), value: value.to_string(), unit, range: range.to_string() }
}

/// Checks that `value` is finite and lies in the interval; `range` describes it for the error.
pub(super) fn check(field: &str, value: f64, unit: &'static str, range: &str, ok: impl Fn(f64) -> bool) -> Result<(), ScenarioError> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else {
        Err(invalid(field, value, unit, range))
    }
}
