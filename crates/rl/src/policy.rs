//! The policy contract, action selection, and the ENS network as a policy.

use crate::env::Observation;
use peristalsis_enteric_nn::{Adam, AdamParams, FitOptions, Network, NetworkConfig, NnError};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A stochastic policy over a finite set of actions.
pub trait Policy: Send + Sync {
    /// What can go wrong evaluating an observation.
    type Error: std::error::Error + Send + Sync + 'static;

    /// Number of actions the policy chooses from.
    fn num_actions(&self) -> usize;

    /// `π(a | observation)` for every action `a`, summing to 1.
    fn action_probabilities(&self, observation: &[f64]) -> Result<Vec<f64>, Self::Error>;
}

/// A policy the cross-entropy method can train and checkpoint.
///
/// The serialised form must hold everything training changes (for the ENS network: the
/// weights and Adam's moments), so a resumed run continues exactly.
pub trait TrainablePolicy: Policy + Clone + Serialize + DeserializeOwned {
    /// Fits the policy to `(observation, action)` pairs by supervised learning; returns the
    /// training loss (for the learning curve). All randomness derives from `seed`.
    fn fit(&mut self, observations: &[&[f64]], actions: &[usize], options: &FitOptions, seed: u64) -> Result<f64, Self::Error>;

    /// Checks a policy read from `path` (shapes, finiteness). Default: nothing to check.
    fn validate_loaded(&self, path: &Path) -> Result<(), Self::Error> {
        let _ = path;
        Ok(())
    }
}

/// How an action is chosen from the policy's probabilities.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionSelection {
    /// Draw from the distribution (training rollouts; stochastic evaluation).
    Sample,
    /// The most probable action, lowest index on ties (as `numpy.argmax`).
    Greedy,
}

/// Chooses an action: by inverse-CDF sampling with one uniform draw `u ∈ [0, 1)` (the first
/// `a` with `u < Σ_{k≤a} pₖ`), or greedily.
pub fn select_action(probabilities: &[f64], selection: ActionSelection, rng: &mut impl Rng) -> usize {
    match selection {
        ActionSelection::Greedy => argmax(probabilities),
        ActionSelection::Sample => {
            let u: f64 = rng.random();
            let mut cumulative = 0.0;
            for (a, &p) in probabilities.iter().enumerate() {
                cumulative += p;
                if u < cumulative {
                    return a;
                }
            }
            // Rounding left the sum just under u: the last action with non-zero probability.
            probabilities.iter().rposition(|&p| p > 0.0).unwrap_or(0)
        }
    }
}

/// Index of the largest value, lowest index on ties.
pub fn argmax(values: &[f64]) -> usize {
    (0..values.len()).fold(0, |best, k| if values[k] > values[best] { k } else { best })
}

impl Policy for Network {
    type Error = NnError;

    fn num_actions(&self) -> usize {
        self.config().outputs
    }

    fn action_probabilities(&self, observation: &[f64]) -> Result<Vec<f64>, NnError> {
        self.probabilities(observation)
    }
}

/// The ENS network with its Adam state: the trainable policy of the peristalsis model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EntericPolicy {
    /// The network.
    pub network: Network,
    /// Its optimiser (moments persist across iterations, as one Keras model fitted
    /// repeatedly keeps its optimiser).
    pub optimizer: Adam,
}

impl EntericPolicy {
    /// A freshly initialised network (Glorot from `seed`) with a fresh optimiser.
    pub fn new(config: NetworkConfig, adam: AdamParams, seed: u64) -> Result<Self, NnError> {
        Self::from_network(Network::new(config, seed)?, adam)
    }

    /// Wraps a network (e.g. loaded from a file) with a fresh optimiser.
    pub fn from_network(network: Network, adam: AdamParams) -> Result<Self, NnError> {
        let optimizer = Adam::new(adam, &network)?;
        Ok(Self { network, optimizer })
    }
}

impl Policy for EntericPolicy {
    type Error = NnError;

    fn num_actions(&self) -> usize {
        self.network.num_actions()
    }

    fn action_probabilities(&self, observation: &[f64]) -> Result<Vec<f64>, NnError> {
        self.network.probabilities(observation)
    }
}

impl TrainablePolicy for EntericPolicy {
    fn fit(&mut self, observations: &[&[f64]], actions: &[usize], options: &FitOptions, seed: u64) -> Result<f64, NnError> {
        let mut rng = StdRng::seed_from_u64(seed);
        let report = self.network.fit(&mut self.optimizer, observations, actions, options, &mut rng)?;
        Ok(report.final_loss())
    }

    fn validate_loaded(&self, path: &Path) -> Result<(), NnError> {
        self.network.validate_loaded(path)?;
        self.optimizer.check_fits(&self.network)
    }
}

/// Observations paired with the actions taken on them (what the elite contributes).
pub(crate) fn pairs<'a>(episodes: impl Iterator<Item = (&'a [Observation], &'a [usize])>) -> (Vec<&'a [f64]>, Vec<usize>) {
    let mut obs = Vec::new();
    let mut actions = Vec::new();
    for (o, a) in episodes {
        obs.extend(o.iter().map(|v| v.as_slice()));
        actions.extend_from_slice(a);
    }
    (obs, actions)
}

/// The uniformly random policy: every action equally likely (a baseline).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UniformPolicy {
    /// Number of actions.
    pub actions: usize,
}

impl Policy for UniformPolicy {
    type Error = std::convert::Infallible;

    fn num_actions(&self) -> usize {
        self.actions
    }

    fn action_probabilities(&self, _: &[f64]) -> Result<Vec<f64>, Self::Error> {
        Ok(vec![1.0 / self.actions as f64; self.actions])
    }
}
