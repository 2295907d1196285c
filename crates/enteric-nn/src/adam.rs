//! Adam, as Keras implements it.

use crate::error::NnError;
use crate::network::{Gradients, Network};
use serde::{Deserialize, Serialize};

/// Adam hyper-parameters; the defaults are Keras's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct AdamParams {
    /// Step size α. Default 1e-3 (Keras). Range > 0, finite.
    pub learning_rate: f64,
    /// Decay of the first-moment estimate β₁. Default 0.9. Range [0, 1).
    pub beta1: f64,
    /// Decay of the second-moment estimate β₂. Default 0.999. Range [0, 1).
    pub beta2: f64,
    /// ε̂ added to `√v` (Keras's placement, see [`Adam`]). Default 1e-7. Range > 0.
    pub epsilon: f64,
}

impl Default for AdamParams {
    fn default() -> Self {
        Self { learning_rate: 1e-3, beta1: 0.9, beta2: 0.999, epsilon: 1e-7 }
    }
}

impl AdamParams {
    /// Checks every field against its valid range.
    pub fn validate(&self) -> Result<(), NnError> {
        let bad = |field: &str, reason: String| Err(NnError::InvalidConfig { field: format!("adam.{field}"), reason });
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return bad("learning_rate", format!("must be finite and > 0, found {}", self.learning_rate));
        }
        for (name, b) in [("beta1", self.beta1), ("beta2", self.beta2)] {
            if !(0.0..1.0).contains(&b) {
                return bad(name, format!("must be in [0, 1), found {b}"));
            }
        }
        if !(self.epsilon.is_finite() && self.epsilon > 0.0) {
            return bad("epsilon", format!("must be finite and > 0, found {}", self.epsilon));
        }
        Ok(())
    }
}

/// The Adam optimiser with its moment estimates (Kingma & Ba 2015, in Keras's form).
///
/// At step `t` (from 1), for every parameter θ with gradient g:
/// `m ← m + (1 − β₁)(g − m)`, `v ← v + (1 − β₂)(g² − v)`,
/// `α_t = α √(1 − β₂ᵗ)/(1 − β₁ᵗ)`, `θ ← θ − α_t m/(√v + ε̂)`.
/// This is Keras's update (bias correction folded into the step size, ε̂ outside the
/// correction), so ε = 1e-7 means what it means in Keras.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Adam {
    /// Hyper-parameters.
    pub params: AdamParams,
    m: Vec<f64>,
    v: Vec<f64>,
    t: u64,
}

impl Adam {
    /// A fresh optimiser (zero moments) for a network's parameters.
    pub fn new(params: AdamParams, network: &Network) -> Result<Self, NnError> {
        params.validate()?;
        let n = network.num_parameters();
        Ok(Self { params, m: vec![0.0; n], v: vec![0.0; n], t: 0 })
    }

    /// Number of updates applied so far.
    pub fn steps(&self) -> u64 {
        self.t
    }

    /// First- and second-moment estimates, in the order of [`Network::parameters`].
    pub fn moments(&self) -> (&[f64], &[f64]) {
        (&self.m, &self.v)
    }

    /// Checks that the moments fit a network (e.g. after loading a checkpoint).
    pub fn check_fits(&self, network: &Network) -> Result<(), NnError> {
        self.params.validate()?;
        let n = network.num_parameters();
        for found in [self.m.len(), self.v.len()] {
            if found != n {
                return Err(NnError::ParameterLength { expected: n, found });
            }
        }
        Ok(())
    }

    /// Applies one update to `network` with `gradients`.
    pub fn step(&mut self, network: &mut Network, gradients: &Gradients) -> Result<(), NnError> {
        self.check_fits(network)?;
        let flat_len: usize = gradients.layers.iter().map(|g| g.weights.len() + g.bias.len()).sum();
        if flat_len != self.m.len() {
            return Err(NnError::ParameterLength { expected: self.m.len(), found: flat_len });
        }
        self.t += 1;
        let AdamParams { learning_rate, beta1, beta2, epsilon } = self.params;
        let t = self.t as f64;
        let alpha = learning_rate * (1.0 - beta2.powf(t)).sqrt() / (1.0 - beta1.powf(t));
        let grads = gradients.layers.iter().flat_map(|g| [g.weights.as_slice(), g.bias.as_slice()]);
        let mut offset = 0;
        for (theta, g) in network.parameter_slices_mut().zip(grads) {
            let m = &mut self.m[offset..offset + g.len()];
            let v = &mut self.v[offset..offset + g.len()];
            for i in 0..g.len() {
                m[i] += (g[i] - m[i]) * (1.0 - beta1);
                v[i] += (g[i] * g[i] - v[i]) * (1.0 - beta2);
                theta[i] -= alpha * m[i] / (v[i].sqrt() + epsilon);
            }
            offset += g.len();
        }
        Ok(())
    }
}
