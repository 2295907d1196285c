//! The network: forward pass, backward pass, parameters, files.

use crate::config::{NetworkConfig, Pooling};
use crate::error::{FileError, NnError};
use crate::file::{read_versioned_json, write_versioned_json};
use crate::normalisation::InputNormalisation;
use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Format tag of a network file.
pub const NETWORK_FORMAT: &str = "peristalsis-enteric-nn/network";
/// Version of the network file format this crate reads and writes.
pub const NETWORK_FORMAT_VERSION: u32 = 1;

/// One dense layer, `z = W a + b`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Dense {
    /// Weights `W`, `outputs × inputs` (the transpose of a Keras kernel).
    pub weights: DMatrix<f64>,
    /// Biases `b`, one per output.
    pub bias: DVector<f64>,
}

impl Dense {
    /// Glorot-uniform weights (`U(−l, l)`, `l = √(6/(fan_in + fan_out))`) and zero biases,
    /// as Keras initialises a `Dense` layer.
    pub fn glorot(inputs: usize, outputs: usize, rng: &mut impl Rng) -> Self {
        let limit = (6.0 / (inputs + outputs) as f64).sqrt();
        // Filled in a fixed order (column-major) so a seed always gives the same layer.
        let weights = DMatrix::from_fn(outputs, inputs, |_, _| rng.random_range(-limit..limit));
        Self { weights, bias: DVector::zeros(outputs) }
    }
}

/// Gradient of the loss with respect to one dense layer's parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseGradient {
    /// `∂L/∂W`, same shape as the weights.
    pub weights: DMatrix<f64>,
    /// `∂L/∂b`.
    pub bias: DVector<f64>,
}

/// Gradient of the loss with respect to every parameter, one entry per dense layer.
#[derive(Debug, Clone, PartialEq)]
pub struct Gradients {
    /// Per-layer gradients, input side first.
    pub layers: Vec<DenseGradient>,
}

impl Gradients {
    /// The gradient flattened in the order of [`Network::parameters`].
    pub fn to_flat(&self) -> Vec<f64> {
        let mut out = Vec::new();
        for g in &self.layers {
            out.extend_from_slice(g.weights.as_slice());
            out.extend_from_slice(g.bias.as_slice());
        }
        out
    }
}

/// Intermediate values of a batched forward pass (samples are columns).
#[derive(Debug, Clone)]
pub struct Trace {
    /// Input of each dense layer (`features × batch` for the first: the pooled inputs).
    pub layer_inputs: Vec<DMatrix<f64>>,
    /// Pre-activation `z` of each dense layer (the last one holds the logits).
    pub pre_activations: Vec<DMatrix<f64>>,
    /// Softmax probabilities, `outputs × batch`.
    pub probabilities: DMatrix<f64>,
}

/// The ENS-shaped network: optional mean pooling, dense hidden layers, a softmax output.
///
/// Forward pass for one sample `x` (length `inputs`):
/// `a₀ = n(x)` (or `n([x̄])` with mean pooling, `n` the [`InputNormalisation`]),
/// `aₗ = g(Wₗ aₗ₋₁ + bₗ)` for the hidden layers, `p = softmax(W_L a_{L−1} + b_L)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Network {
    config: NetworkConfig,
    layers: Vec<Dense>,
    /// Absent from files written before it existed: the identity.
    #[serde(default, skip_serializing_if = "InputNormalisation::is_identity")]
    normalisation: InputNormalisation,
}

impl Network {
    /// A network of the given shape, Glorot-uniform initialised from `seed` (biases zero).
    pub fn new(config: NetworkConfig, seed: u64) -> Result<Self, NnError> {
        config.validate()?;
        let mut rng = StdRng::seed_from_u64(seed);
        let layers = config.layer_shapes().into_iter().map(|(i, o)| Dense::glorot(i, o, &mut rng)).collect();
        Ok(Self { config, layers, normalisation: InputNormalisation::identity() })
    }

    /// The same network with `normalisation` of its (pooled) features; checked against the
    /// number of features.
    pub fn with_normalisation(mut self, normalisation: InputNormalisation) -> Result<Self, NnError> {
        normalisation.validate(self.config.features())?;
        self.normalisation = normalisation;
        Ok(self)
    }

    /// The same mean-pooled network for a scene with `sensors` stretch sensors: with mean
    /// pooling the first dense layer sees only the mean of the inputs, so the function the
    /// network computes does not depend on how many sensors feed the mean, and this copy
    /// gives exactly the same action probabilities for any input vector with the same mean.
    /// Used to evaluate a policy trained on a cheap scene (20 sensors on the 2D channel) on
    /// the paper's (250). Errors for an unpooled network (its inputs are positional) and
    /// for `sensors = 0`.
    pub fn with_sensor_count(&self, sensors: usize) -> Result<Self, NnError> {
        if self.config.pooling != Pooling::Mean {
            return Err(NnError::InvalidConfig {
                field: "inputs".into(),
                reason: format!("only a mean-pooled network can change its sensor count ({} positional inputs)", self.config.inputs),
            });
        }
        let mut config = self.config.clone();
        config.inputs = sensors;
        config.validate()?;
        Ok(Self { config, layers: self.layers.clone(), normalisation: self.normalisation.clone() })
    }

    /// The input normalisation (the identity for networks without one).
    pub fn normalisation(&self) -> &InputNormalisation {
        &self.normalisation
    }

    /// A network from explicit layers, checked against the configuration.
    pub fn from_layers(config: NetworkConfig, layers: Vec<Dense>) -> Result<Self, NnError> {
        config.validate()?;
        let net = Self { config, layers, normalisation: InputNormalisation::identity() };
        net.check_shapes().map_err(|(layer, expected, found)| NnError::InvalidConfig {
            field: format!("layers[{layer}]"),
            reason: format!("expected {expected}, found {found}"),
        })?;
        Ok(net)
    }

    fn check_shapes(&self) -> Result<(), (usize, String, String)> {
        let shapes = self.config.layer_shapes();
        let describe = |rows: usize, cols: usize, b: usize| format!("{rows}x{cols} weights, {b} biases");
        if shapes.len() != self.layers.len() {
            return Err((self.layers.len().min(shapes.len()), format!("{} layers", shapes.len()), format!("{} layers", self.layers.len())));
        }
        for (l, (&(i, o), layer)) in shapes.iter().zip(&self.layers).enumerate() {
            let (r, c, b) = (layer.weights.nrows(), layer.weights.ncols(), layer.bias.len());
            if (r, c, b) != (o, i, o) {
                return Err((l, describe(o, i, o), describe(r, c, b)));
            }
        }
        Ok(())
    }

    /// The architecture.
    pub fn config(&self) -> &NetworkConfig {
        &self.config
    }

    /// The dense layers, input side first.
    pub fn layers(&self) -> &[Dense] {
        &self.layers
    }

    /// Number of trainable parameters.
    pub fn num_parameters(&self) -> usize {
        self.layers.iter().map(|l| l.weights.len() + l.bias.len()).sum()
    }

    /// All parameters flattened: per layer, the weights (column-major) then the biases.
    pub fn parameters(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.num_parameters());
        for l in &self.layers {
            out.extend_from_slice(l.weights.as_slice());
            out.extend_from_slice(l.bias.as_slice());
        }
        out
    }

    /// Sets all parameters from a vector in the order of [`Network::parameters`].
    pub fn set_parameters(&mut self, values: &[f64]) -> Result<(), NnError> {
        if values.len() != self.num_parameters() {
            return Err(NnError::ParameterLength { expected: self.num_parameters(), found: values.len() });
        }
        let mut offset = 0;
        for slice in self.parameter_slices_mut() {
            slice.copy_from_slice(&values[offset..offset + slice.len()]);
            offset += slice.len();
        }
        Ok(())
    }

    /// Mutable views of the parameter tensors in the order of [`Network::parameters`].
    pub(crate) fn parameter_slices_mut(&mut self) -> impl Iterator<Item = &mut [f64]> {
        self.layers.iter_mut().flat_map(|l| [l.weights.as_mut_slice(), l.bias.as_mut_slice()])
    }

    /// Whether every parameter is finite.
    pub fn is_finite(&self) -> bool {
        self.layers.iter().all(|l| l.weights.iter().chain(l.bias.iter()).all(|v| v.is_finite()))
    }

    /// Packs samples (each of length `inputs`) into a `inputs × batch` matrix, checking them.
    pub fn batch_matrix<S: AsRef<[f64]>>(&self, samples: &[S]) -> Result<DMatrix<f64>, NnError> {
        let n = self.config.inputs;
        let mut m = DMatrix::zeros(n, samples.len());
        for (j, s) in samples.iter().enumerate() {
            let s = s.as_ref();
            if s.len() != n {
                return Err(NnError::InputLength { expected: n, found: s.len() });
            }
            m.column_mut(j).copy_from_slice(s);
        }
        Ok(m)
    }

    fn check_inputs(&self, inputs: &DMatrix<f64>) -> Result<(), NnError> {
        if inputs.nrows() != self.config.inputs {
            return Err(NnError::InputLength { expected: self.config.inputs, found: inputs.nrows() });
        }
        for (sample, col) in inputs.column_iter().enumerate() {
            if let Some((index, &value)) = col.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(NnError::NonFiniteInput { sample, index, value });
            }
        }
        Ok(())
    }

    /// Batched forward pass keeping every intermediate; `inputs` is `inputs × batch`.
    pub fn forward_trace(&self, inputs: &DMatrix<f64>) -> Result<Trace, NnError> {
        self.check_inputs(inputs)?;
        let batch = inputs.ncols();
        let mut a = match self.config.pooling {
            Pooling::None => inputs.clone(),
            Pooling::Mean => {
                let n = inputs.nrows() as f64;
                DMatrix::from_fn(1, batch, |_, j| inputs.column(j).sum() / n)
            }
        };
        self.normalisation.apply(&mut a);
        let last = self.layers.len() - 1;
        let mut layer_inputs = Vec::with_capacity(self.layers.len());
        let mut pre_activations = Vec::with_capacity(self.layers.len());
        for (l, layer) in self.layers.iter().enumerate() {
            let mut z = &layer.weights * &a;
            for mut col in z.column_iter_mut() {
                col += &layer.bias;
            }
            layer_inputs.push(a);
            a = if l == last { softmax_columns(&z) } else { z.map(|v| self.config.activation.apply(v)) };
            pre_activations.push(z);
        }
        Ok(Trace { layer_inputs, pre_activations, probabilities: a })
    }

    /// Softmax probabilities for a batch (`inputs × batch` in, `outputs × batch` out).
    pub fn predict_batch(&self, inputs: &DMatrix<f64>) -> Result<DMatrix<f64>, NnError> {
        Ok(self.forward_trace(inputs)?.probabilities)
    }

    /// Softmax probabilities (one per class, summing to 1) for one input vector.
    pub fn probabilities(&self, input: &[f64]) -> Result<Vec<f64>, NnError> {
        let x = DMatrix::from_column_slice(input.len(), 1, input);
        Ok(self.predict_batch(&x)?.as_slice().to_vec())
    }

    /// Mean categorical cross-entropy of a batch and its gradient.
    ///
    /// `L = −(1/B) Σ_b log p_{b, y_b}`, computed as a log-softmax (stable, no clipping).
    /// Backward: `∂L/∂z_L = (p − onehot(y))/B`, `∂L/∂Wₗ = δₗ aₗ₋₁ᵀ`, `∂L/∂bₗ = Σ_b δₗ`,
    /// `δₗ₋₁ = (Wₗᵀ δₗ) ⊙ g'(zₗ₋₁)`.
    pub fn loss_and_gradient(&self, inputs: &DMatrix<f64>, targets: &[usize]) -> Result<(f64, Gradients), NnError> {
        let trace = self.forward_trace(inputs)?;
        let loss = cross_entropy_of_trace(&trace, targets, self.config.outputs)?;
        let batch = inputs.ncols() as f64;
        let mut delta = trace.probabilities.clone();
        for (b, &y) in targets.iter().enumerate() {
            delta[(y, b)] -= 1.0;
        }
        delta /= batch;
        let mut layers = Vec::with_capacity(self.layers.len());
        for l in (0..self.layers.len()).rev() {
            let a_prev = &trace.layer_inputs[l];
            let weights = &delta * a_prev.transpose();
            let bias = DVector::from_iterator(delta.nrows(), delta.row_iter().map(|r| r.sum()));
            if l > 0 {
                let mut back = self.layers[l].weights.transpose() * &delta;
                back.zip_apply(&trace.pre_activations[l - 1], |d, z| *d *= self.config.activation.derivative(z));
                delta = back;
            }
            layers.push(DenseGradient { weights, bias });
        }
        layers.reverse();
        Ok((loss, Gradients { layers }))
    }

    /// Mean categorical cross-entropy of a batch (no gradient).
    pub fn loss(&self, inputs: &DMatrix<f64>, targets: &[usize]) -> Result<f64, NnError> {
        let trace = self.forward_trace(inputs)?;
        cross_entropy_of_trace(&trace, targets, self.config.outputs)
    }

    /// Writes the network to a versioned JSON file, atomically.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), NnError> {
        let path = path.as_ref();
        if !self.is_finite() {
            return Err(FileError::NonFinite { path: path.to_path_buf(), what: "network parameters".into() }.into());
        }
        Ok(write_versioned_json(path, NETWORK_FORMAT, NETWORK_FORMAT_VERSION, self)?)
    }

    /// Reads a network written by [`Network::save`]; a wrong format tag or version, a
    /// truncated or corrupt file, or layers that do not match the configuration give an
    /// error naming the file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, NnError> {
        let path = path.as_ref();
        let net: Network = read_versioned_json(path, NETWORK_FORMAT, NETWORK_FORMAT_VERSION)?;
        net.validate_loaded(path)?;
        Ok(net)
    }

    /// Checks a deserialised network (from a network file or a checkpoint) for consistency.
    pub fn validate_loaded(&self, path: &Path) -> Result<(), NnError> {
        self.config.validate()?;
        self.normalisation
            .validate(self.config.features())
            .map_err(|e| FileError::Corrupt { path: path.to_path_buf(), reason: e.to_string() })?;
        self.check_shapes().map_err(|(layer, expected, found)| NnError::InconsistentFile {
            path: path.to_path_buf(),
            layer,
            expected,
            found,
        })?;
        if !self.is_finite() {
            return Err(FileError::Corrupt { path: path.to_path_buf(), reason: "non-finite parameters".into() }.into());
        }
        Ok(())
    }
}

fn softmax_columns(z: &DMatrix<f64>) -> DMatrix<f64> {
    let mut p = z.clone();
    for mut col in p.column_iter_mut() {
        let max = col.max();
        col.apply(|v| *v = (*v - max).exp());
        let sum = col.sum();
        col /= sum;
    }
    p
}

fn cross_entropy_of_trace(trace: &Trace, targets: &[usize], classes: usize) -> Result<f64, NnError> {
    let logits = trace.pre_activations.last().expect("a network has at least one layer");
    if targets.len() != logits.ncols() {
        return Err(NnError::LengthMismatch { inputs: logits.ncols(), targets: targets.len() });
    }
    if targets.is_empty() {
        return Err(NnError::EmptyDataset);
    }
    let mut total = 0.0;
    for (b, &y) in targets.iter().enumerate() {
        if y >= classes {
            return Err(NnError::TargetOutOfRange { sample: b, class: y, classes });
        }
        let col = logits.column(b);
        let max = col.max();
        let log_sum = col.iter().map(|v| (v - max).exp()).sum::<f64>().ln() + max;
        total += log_sum - col[y];
    }
    Ok(total / targets.len() as f64)
}
