//! The shape of a network: sensors, pooling, hidden layers, outputs.

use crate::error::NnError;
use serde::{Deserialize, Serialize};

/// How the sensor layer is reduced before the first dense layer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Pooling {
    /// The inputs feed the first dense layer unchanged (the omniscient variant).
    None,
    /// The inputs are averaged into one feature, `x̄ = (1/N) Σ xᵢ` (the ENS sensor layer:
    /// 250 particle–neuron duals pooled into the mean stretch).
    Mean,
}

/// Activation of the hidden layers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activation {
    /// `max(0, z)`; its derivative at `z = 0` is taken as 0 (as TensorFlow does).
    Relu,
    /// `tanh(z)`.
    Tanh,
}

impl Activation {
    #[inline]
    pub(crate) fn apply(self, z: f64) -> f64 {
        match self {
            Activation::Relu => z.max(0.0),
            Activation::Tanh => z.tanh(),
        }
    }

    /// Derivative with respect to the pre-activation `z`.
    #[inline]
    pub(crate) fn derivative(self, z: f64) -> f64 {
        match self {
            Activation::Relu => {
                if z > 0.0 {
                    1.0
                } else {
                    0.0
                }
            }
            Activation::Tanh => {
                let t = z.tanh();
                1.0 - t * t
            }
        }
    }
}

/// The architecture of a [`Network`](crate::Network). Serialised into every network file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct NetworkConfig {
    /// Length of the input vector (sensors). ENS: 250 stretches of the receiving segment.
    /// Range ≥ 1.
    pub inputs: usize,
    /// Reduction of the inputs before the first dense layer. ENS: [`Pooling::Mean`].
    pub pooling: Pooling,
    /// Widths of the hidden dense layers, input side first. ENS: `[100, 100]`. Each ≥ 1;
    /// may be empty (softmax regression).
    pub hidden: Vec<usize>,
    /// Activation of every hidden layer. ENS: [`Activation::Relu`].
    pub activation: Activation,
    /// Number of output classes of the softmax layer. ENS: 3 (increase, keep, decrease the
    /// wave speed). Range ≥ 2.
    pub outputs: usize,
}

impl NetworkConfig {
    /// The ENS network of the paper: `sensors` stretches → mean → Dense(100, relu) →
    /// Dense(100, relu) → Dense(3, softmax).
    pub fn ens(sensors: usize) -> Self {
        Self { inputs: sensors, pooling: Pooling::Mean, hidden: vec![100, 100], activation: Activation::Relu, outputs: 3 }
    }

    /// The omniscient baseline: the same hidden layers and outputs, fed `inputs` raw values
    /// (e.g. the luminal content's position relative to the wave, see
    /// [`omniscient_input`](crate::omniscient_input)) without pooling.
    pub fn omniscient(inputs: usize) -> Self {
        Self { pooling: Pooling::None, ..Self::ens(inputs) }
    }

    /// Number of features entering the first dense layer (1 with mean pooling).
    pub fn features(&self) -> usize {
        match self.pooling {
            Pooling::None => self.inputs,
            Pooling::Mean => 1,
        }
    }

    /// `(inputs, outputs)` of each dense layer, input side first.
    pub fn layer_shapes(&self) -> Vec<(usize, usize)> {
        let mut widths = vec![self.features()];
        widths.extend(&self.hidden);
        widths.push(self.outputs);
        widths.windows(2).map(|w| (w[0], w[1])).collect()
    }

    /// Checks every field against its valid range.
    pub fn validate(&self) -> Result<(), NnError> {
        let invalid = |field: String, reason: &str| Err(NnError::InvalidConfig { field, reason: reason.to_owned() });
        if self.inputs == 0 {
            return invalid("inputs".into(), "must be at least 1");
        }
        if self.outputs < 2 {
            return invalid("outputs".into(), &format!("must be at least 2, found {}", self.outputs));
        }
        if let Some(i) = self.hidden.iter().position(|&w| w == 0) {
            return invalid(format!("hidden[{i}]"), "a hidden layer must have at least 1 unit");
        }
        Ok(())
    }
}
