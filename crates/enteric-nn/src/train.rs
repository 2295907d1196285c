//! Minibatch training (Keras `fit`): shuffled minibatches, one Adam step each.

use crate::adam::Adam;
use crate::error::NnError;
use crate::network::Network;
use nalgebra::DMatrix;
use rand::seq::SliceRandom;
use rand::Rng;
use serde::{Deserialize, Serialize};

/// How [`Network::fit`] iterates over the data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct FitOptions {
    /// Passes over the data. Default 1. Range ≥ 1.
    pub epochs: usize,
    /// Samples per Adam step; the last minibatch of an epoch may be smaller. Default 10
    /// (the paper). Range ≥ 1.
    pub batch_size: usize,
    /// Shuffle the samples before every epoch (Keras's default). Default true.
    pub shuffle: bool,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self { epochs: 1, batch_size: 10, shuffle: true }
    }
}

impl FitOptions {
    /// Checks every field against its valid range.
    pub fn validate(&self) -> Result<(), NnError> {
        for (field, v) in [("fit.epochs", self.epochs), ("fit.batch_size", self.batch_size)] {
            if v == 0 {
                return Err(NnError::InvalidConfig { field: field.into(), reason: "must be at least 1".into() });
            }
        }
        Ok(())
    }
}

/// What a call to [`Network::fit`] did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitReport {
    /// Per epoch, the mean of the minibatch losses weighted by minibatch size, each loss
    /// taken before its update (what Keras reports as the epoch's `loss`).
    pub epoch_losses: Vec<f64>,
}

impl FitReport {
    /// Loss of the last epoch.
    pub fn final_loss(&self) -> f64 {
        self.epoch_losses.last().copied().unwrap_or(f64::NAN)
    }
}

impl Network {
    /// Fits the network to `(input, class)` pairs by minimising the categorical
    /// cross-entropy with `optimizer`, minibatch by minibatch. The shuffling draws from `rng`.
    pub fn fit<S: AsRef<[f64]>>(
        &mut self,
        optimizer: &mut Adam,
        inputs: &[S],
        targets: &[usize],
        options: &FitOptions,
        rng: &mut impl Rng,
    ) -> Result<FitReport, NnError> {
        options.validate()?;
        optimizer.check_fits(self)?;
        // Validate everything once up front (input lengths and values, counts, classes), so
        // an error never leaves a half-trained network.
        let all = self.batch_matrix(inputs)?;
        self.loss(&all, targets)?;
        let mut order: Vec<usize> = (0..inputs.len()).collect();
        let mut epoch_losses = Vec::with_capacity(options.epochs);
        for epoch in 0..options.epochs {
            if options.shuffle {
                order.shuffle(rng);
            }
            let mut total = 0.0;
            for chunk in order.chunks(options.batch_size) {
                let x = DMatrix::from_fn(all.nrows(), chunk.len(), |i, j| all[(i, chunk[j])]);
                let y: Vec<usize> = chunk.iter().map(|&k| targets[k]).collect();
                let (loss, grads) = self.loss_and_gradient(&x, &y)?;
                if !loss.is_finite() {
                    return Err(NnError::Diverged { what: "loss", epoch });
                }
                optimizer.step(self, &grads)?;
                total += loss * chunk.len() as f64;
            }
            if !self.is_finite() {
                return Err(NnError::Diverged { what: "parameters", epoch });
            }
            epoch_losses.push(total / inputs.len() as f64);
        }
        Ok(FitReport { epoch_losses })
    }
}
