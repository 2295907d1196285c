//! Evaluating a policy: greedy (argmax) or sampled.

use crate::env::EnvironmentFactory;
use crate::error::RlError;
use crate::executor::{Phase, RolloutBatch};
use crate::policy::{ActionSelection, Policy};
use serde::{Deserialize, Serialize};

/// How to evaluate a policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct EvaluationConfig {
    /// Episodes. Default 10. Range ≥ 1.
    pub episodes: usize,
    /// Seed of the evaluation; episode `i` resets with `Stream::EvaluationReset(seed, i)`
    /// and samples with `Stream::EvaluationActions(seed, i)`. Default 0.
    pub seed: u64,
    /// Greedy (argmax) or sampled actions. Default greedy.
    pub selection: ActionSelection,
    /// Decisions per episode at most. Default 1000. Range ≥ 1.
    pub max_steps: usize,
}

impl Default for EvaluationConfig {
    fn default() -> Self {
        Self { episodes: 10, seed: 0, selection: ActionSelection::Greedy, max_steps: 1000 }
    }
}

/// Returns of an evaluation, in episode order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Return of each episode.
    pub returns: Vec<f64>,
    /// Decisions of each episode.
    pub lengths: Vec<usize>,
}

impl Evaluation {
    /// Mean return.
    pub fn mean(&self) -> f64 {
        self.returns.iter().sum::<f64>() / self.returns.len() as f64
    }

    /// Lowest return.
    pub fn min(&self) -> f64 {
        self.returns.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Highest return.
    pub fn max(&self) -> f64 {
        self.returns.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Runs `config.episodes` episodes of `policy` under `context`, in parallel; the result
/// does not depend on the thread count.
pub fn evaluate<P, F>(policy: &P, factory: &F, context: &F::Context, config: &EvaluationConfig) -> Result<Evaluation, RlError>
where
    P: Policy + ?Sized,
    F: EnvironmentFactory,
{
    for (field, v) in [("episodes", config.episodes), ("max_steps", config.max_steps)] {
        if v == 0 {
            return Err(RlError::InvalidConfig { field: format!("evaluation.{field}"), reason: "must be at least 1".into() });
        }
    }
    let batch = RolloutBatch {
        phase: Phase::Evaluation { seed: config.seed },
        episodes: config.episodes,
        max_steps: config.max_steps,
        selection: config.selection,
    };
    let episodes = batch.run(policy, factory, context, 0..config.episodes)?;
    Ok(Evaluation { returns: episodes.iter().map(|e| e.total_reward).collect(), lengths: episodes.iter().map(|e| e.len()).collect() })
}
