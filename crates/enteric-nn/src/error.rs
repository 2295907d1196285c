//! Error types of the crate.

use std::path::PathBuf;

/// Why reading or writing a versioned JSON file failed. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The operating system refused to read, write or rename the file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid JSON of the expected shape (truncated, corrupted, edited).
    #[error("{path}: corrupt or truncated file: {reason}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What the parser found (with line and column).
        reason: String,
    },
    /// The file holds another kind of document (e.g. a checkpoint where a network was expected).
    #[error("{path}: expected a \"{expected}\" file, found \"{found}\"")]
    WrongFormat {
        /// The file.
        path: PathBuf,
        /// The format tag this reader understands.
        expected: String,
        /// The format tag in the file.
        found: String,
    },
    /// The file was written by another version of the format.
    #[error("{path}: format \"{format}\" version {found} is not supported (expected version {expected})")]
    UnsupportedVersion {
        /// The file.
        path: PathBuf,
        /// The format tag.
        format: String,
        /// The version this reader understands.
        expected: u32,
        /// The version in the file.
        found: u32,
    },
    /// The content cannot be written faithfully (JSON has no NaN or infinity).
    #[error("{path}: refusing to write non-finite values ({what})")]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// Which values are not finite.
        what: String,
    },
}

/// Why a network operation failed.
#[derive(Debug, thiserror::Error)]
pub enum NnError {
    /// A configuration field is out of its valid range.
    #[error("invalid configuration: {field}: {reason}")]
    InvalidConfig {
        /// The field (e.g. `"hidden[1]"`, `"adam.learning_rate"`).
        field: String,
        /// What is wrong and what range is valid.
        reason: String,
    },
    /// An input vector has the wrong length.
    #[error("input has {found} values, the network expects {expected}")]
    InputLength {
        /// Inputs the network was built for.
        expected: usize,
        /// Inputs given.
        found: usize,
    },
    /// An input value is NaN or infinite.
    #[error("input value {index} of sample {sample} is not finite ({value})")]
    NonFiniteInput {
        /// Sample (column) index.
        sample: usize,
        /// Input index within the sample.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A target class is not one of the network's outputs.
    #[error("target of sample {sample} is class {class}, the network has {classes} classes")]
    TargetOutOfRange {
        /// Sample index.
        sample: usize,
        /// The class given.
        class: usize,
        /// Number of output classes.
        classes: usize,
    },
    /// Inputs and targets differ in number.
    #[error("{inputs} inputs but {targets} targets")]
    LengthMismatch {
        /// Number of input samples.
        inputs: usize,
        /// Number of targets.
        targets: usize,
    },
    /// Training was asked to fit no data.
    #[error("cannot fit an empty data set")]
    EmptyDataset,
    /// A parameter vector has the wrong length.
    #[error("parameter vector has {found} values, the network has {expected}")]
    ParameterLength {
        /// Parameters of the network.
        expected: usize,
        /// Values given.
        found: usize,
    },
    /// Training diverged: the loss or a parameter became NaN or infinite.
    #[error("training diverged: non-finite {what} in epoch {epoch}")]
    Diverged {
        /// `"loss"` or `"parameters"`.
        what: &'static str,
        /// Epoch (0-based).
        epoch: usize,
    },
    /// A degree of inflammation outside `0 ≤ φ < 100`.
    #[error("inflammation degree φ = {degree} % is outside 0 ≤ φ < 100")]
    InvalidInflammation {
        /// The degree given, percent.
        degree: f64,
    },
    /// A network file's layers do not match its configuration.
    #[error("{path}: layer {layer} is {found}, the configuration implies {expected}")]
    InconsistentFile {
        /// The file.
        path: PathBuf,
        /// Layer index.
        layer: usize,
        /// Shape the configuration implies, e.g. `"100x1 weights, 100 biases"`.
        expected: String,
        /// Shape found.
        found: String,
    },
    /// Reading or writing a file failed.
    #[error(transparent)]
    File(#[from] FileError),
}
