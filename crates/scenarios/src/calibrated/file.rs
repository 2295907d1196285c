//! The calibration file: a versioned JSON envelope `{"format", "version", "data"}` holding
//! the fitted model, the wall model it was fitted for, the runs it was fitted on and held out,
//! and its qualification. Written atomically; read back with every field checked, and a
//! refusal names the file and the field.

use super::model::ReducedModel;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The format tag of a calibration file.
pub const CALIBRATION_FORMAT: &str = "peristalsis-calibration";
/// The version this build reads and writes. Version 2: the model form has the windowed
/// mean speeds and the elapsed time (`speed_windows`, `window_knots`, `time_knots`) and may
/// have no output lags. A version-1 file holds a model of the older form, refused with a
/// pointer to the refit.
pub const CALIBRATION_VERSION: u32 = 2;

/// One held-out run of the qualification: the model's 0.5-s means against the paper scene's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeldOutRow {
    /// Run name.
    pub run: String,
    /// Viscosity, Pa·s.
    pub viscosity: f64,
    /// Duration, s.
    pub duration: f64,
    /// RMS difference of the 0.5-s means of ε, percentage points.
    pub strain_rms_pp: f64,
    /// RMS difference of the 0.5-s means of v_COM, cm/s.
    pub velocity_rms: f64,
    /// The tolerance on it: 20% of the RMS of the paper scene's 0.5-s means, or 0.1 cm/s where
    /// that is larger, cm/s.
    pub velocity_tolerance: f64,
    /// Mean v_COM of the paper scene over the run, cm/s.
    pub paper_velocity: f64,
    /// Mean v_COM of the model over the run, cm/s.
    pub model_velocity: f64,
    /// Both within tolerance (ε: 2 percentage points).
    pub passed: bool,
}

/// The fixed-wave optimum at one viscosity: the model's v* against the paper scene's sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimumRow {
    /// Viscosity, Pa·s.
    pub viscosity: f64,
    /// The paper scene's v* (10-s sweep, plateau over the last 3 s), cm/s.
    pub paper_optimum: f64,
    /// The model's v* over the same grid and windows, cm/s.
    pub model_optimum: f64,
    /// The model's plateau v_COM at each grid speed, cm/s.
    pub model_curve: Vec<f64>,
    /// Whether the two v* are the same grid speed.
    pub passed: bool,
}

/// A policy trained on the model, evaluated greedily on the paper scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransferRow {
    /// The policy.
    pub policy: String,
    /// Viscosity, Pa·s.
    pub viscosity: f64,
    /// Episode duration, s.
    pub duration: f64,
    /// v_COM the model predicts for the greedy policy, cm/s.
    pub predicted: f64,
    /// v_COM the paper scene gives, cm/s.
    pub measured: f64,
    /// Within 20% of the prediction (or 0.1 cm/s where that is larger).
    pub passed: bool,
}

/// The qualification of a calibration (the criteria in docs/learning.md).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Qualification {
    /// Held-out runs.
    pub held_out: Vec<HeldOutRow>,
    /// Fixed-wave optima.
    pub optima: Vec<OptimumRow>,
    /// Transfer of trained policies (empty until a policy was evaluated on the paper scene).
    pub transfer: Vec<TransferRow>,
}

impl Qualification {
    /// Whether every held-out run and every optimum passed (and every transfer row, if any).
    pub fn passed(&self) -> bool {
        !self.held_out.is_empty()
            && self.held_out.iter().all(|r| r.passed)
            && self.optima.iter().all(|r| r.passed)
            && self.transfer.iter().all(|r| r.passed)
    }
}

/// A calibration: what `peristalsis calibrate` writes and `train --scene calibrated` reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    /// The wall model it was fitted for: `paper` or `sealed`.
    pub wall: String,
    /// The training scenario the runs were recorded with.
    pub scenario: String,
    /// Stretch sensors of the scene's receiving segment (the observation's length).
    pub sensors: usize,
    /// Ridge λ of the fit.
    pub ridge: f64,
    /// The runs it was fitted on (names of the recorded runs).
    pub fitted_on: Vec<String>,
    /// The held-out runs of the qualification.
    pub held_out: Vec<String>,
    /// The fitted model.
    pub model: ReducedModel,
    /// Its qualification.
    pub qualification: Qualification,
}

/// Why a calibration file was refused; every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    /// The file could not be read or written.
    #[error("calibration file {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Not JSON, truncated, or a field is missing or of the wrong type.
    #[error("calibration file {path}: {reason}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What serde said (names the field, line and column).
        reason: String,
    },
    /// A field has a value this build does not accept.
    #[error("calibration file {path}: field `{field}`: {reason}")]
    Field {
        /// The file.
        path: PathBuf,
        /// The field.
        field: String,
        /// Why.
        reason: String,
    },
}

#[derive(Serialize)]
struct EnvelopeOut<'a> {
    format: &'a str,
    version: u32,
    data: &'a Calibration,
}

impl Calibration {
    /// Writes the calibration atomically.
    pub fn save(&self, path: &Path) -> Result<(), CalibrationError> {
        let bytes = serde_json::to_vec_pretty(&EnvelopeOut { format: CALIBRATION_FORMAT, version: CALIBRATION_VERSION, data: self })
            .map_err(|e| CalibrationError::Corrupt { path: path.to_path_buf(), reason: format!("cannot serialise: {e}") })?;
        peristalsis_core::io::write_atomic(path, &bytes).map_err(|source| CalibrationError::Io { path: path.to_path_buf(), source })
    }

    /// Reads a calibration and checks it is one for `wall` (`paper` or `sealed`; `None`
    /// accepts either): the format tag, the version, every field of the data, and the model's
    /// coefficient counts and ranges.
    pub fn load(path: &Path, wall: Option<&str>) -> Result<Self, CalibrationError> {
        let field = |field: &str, reason: String| CalibrationError::Field { path: path.to_path_buf(), field: field.into(), reason };
        let bytes = std::fs::read(path).map_err(|source| CalibrationError::Io { path: path.to_path_buf(), source })?;
        let value: serde_json::Value = serde_json::from_slice(&bytes).map_err(|e| CalibrationError::Corrupt {
            path: path.to_path_buf(),
            reason: format!("not a complete JSON document (truncated?): {e}"),
        })?;
        match value.get("format").and_then(|v| v.as_str()) {
            Some(CALIBRATION_FORMAT) => {}
            Some(other) => return Err(field("format", format!("`{other}`, expected `{CALIBRATION_FORMAT}`"))),
            None => return Err(field("format", format!("missing; expected `{CALIBRATION_FORMAT}`"))),
        }
        match value.get("version").and_then(serde_json::Value::as_u64) {
            Some(v) if v == u64::from(CALIBRATION_VERSION) => {}
            Some(1) => {
                return Err(field(
                    "version",
                    format!(
                        "1: a model of the autoregressive form without `data.model.form.speed_windows`; this build reads \
                         version {CALIBRATION_VERSION}: refit it with `peristalsis calibrate`"
                    ),
                ))
            }
            Some(v) => return Err(field("version", format!("{v}; this build reads version {CALIBRATION_VERSION}"))),
            None => return Err(field("version", format!("missing; expected {CALIBRATION_VERSION}"))),
        }
        let data = value.get("data").ok_or_else(|| field("data", "missing".into()))?;
        let calibration: Calibration = serde_json::from_value(data.clone())
            .map_err(|e| CalibrationError::Corrupt { path: path.to_path_buf(), reason: format!("data: {e}") })?;
        if let Some(wall) = wall {
            if calibration.wall != wall {
                return Err(field("data.wall", format!("fitted for the `{}` wall, but the `{wall}` wall was asked for", calibration.wall)));
            }
        }
        if !["paper", "sealed"].contains(&calibration.wall.as_str()) {
            return Err(field("data.wall", format!("`{}`: must be `paper` or `sealed`", calibration.wall)));
        }
        if calibration.sensors == 0 {
            return Err(field("data.sensors", "0: the observation needs at least one sensor".into()));
        }
        calibration.model.validate().map_err(|e| field("data.model", e))?;
        Ok(calibration)
    }
}
